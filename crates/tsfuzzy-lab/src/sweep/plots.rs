//! Pictures of a finished sweep, from its `sweep.csv`: with one axis, each
//! chosen metric against the axis; with two value axes, a heat map per
//! metric (the mean over the samples of each grid cell) — the stability
//! map. `diverged` counts as 1 for a diverged run and 0 otherwise.

use crate::plot::{Figure, HeatMap, Series};
use std::path::Path;

/// The header and the records of a `sweep.csv`, read with a CSV reader
/// (quoted fields holding commas, quotes or newlines included). A record
/// that cannot be read is an error naming its line.
pub fn read_table(path: &Path) -> Result<(Vec<String>, Vec<Vec<String>>), String> {
    let mut header = Vec::new();
    let mut rows = Vec::new();
    for_each_record(path, &mut |h| header = h.to_vec(), &mut |r| {
        rows.push(r);
        Ok(())
    })?;
    Ok((header, rows))
}

/// A record of a CSV file and the line it starts on.
pub type Line = (u64, Vec<String>);

/// [`read_table`], each record with the line of the file it starts on
/// (line 1 is the header; blank lines, which the reader skips, count, and
/// so do the lines of a CRLF file), for errors that name where a bad value
/// is. The file is read whole.
pub fn read_table_lines(path: &Path) -> Result<(Vec<String>, Vec<Line>), String> {
    let bytes = std::fs::read(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut header = Vec::new();
    let mut rows = Vec::new();
    // the reader's record position is where it began to look for the
    // record: before the blank lines it skips, and on the '\n' of the
    // last record's "\r\n". The line is that of the first byte after
    // those, counted from the newlines before it (the records come in
    // order, so the count goes on from the last one).
    let (mut counted, mut newlines) = (0usize, 0u64);
    let mut line_of = |p: &csv::Position| {
        let mut at = usize::try_from(p.byte())
            .unwrap_or(usize::MAX)
            .min(bytes.len());
        while at < bytes.len() && matches!(bytes[at], b'\r' | b'\n') {
            at += 1;
        }
        newlines += bytes[counted.min(at)..at]
            .iter()
            .filter(|&&b| b == b'\n')
            .count() as u64;
        counted = counted.max(at);
        newlines + 1
    };
    records(
        path,
        &bytes[..],
        &mut line_of,
        &mut |h| header = h.to_vec(),
        &mut |line, r| {
            rows.push((line, r));
            Ok(())
        },
    )?;
    Ok((header, rows))
}

/// Streams the records of a CSV file: `head` gets the header, `row` every
/// record after it (flat memory). Errors name the file and line.
pub fn for_each_record(
    path: &Path,
    head: &mut dyn FnMut(&[String]),
    row: &mut dyn FnMut(Vec<String>) -> Result<(), String>,
) -> Result<(), String> {
    let f = std::fs::File::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
    records(
        path,
        std::io::BufReader::new(f),
        &mut |p| p.line(),
        head,
        &mut |_, r| row(r),
    )
}

/// The records of `input` (the file `path`), each with the line
/// `line_of` makes of its position.
fn records<R: std::io::Read>(
    path: &Path,
    input: R,
    line_of: &mut dyn FnMut(&csv::Position) -> u64,
    head: &mut dyn FnMut(&[String]),
    row: &mut dyn FnMut(u64, Vec<String>) -> Result<(), String>,
) -> Result<(), String> {
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .from_reader(input);
    let mut rec = csv::StringRecord::new();
    let mut first = true;
    loop {
        match rdr.read_record(&mut rec) {
            Ok(false) => break,
            Ok(true) => {
                let fields: Vec<String> = rec.iter().map(String::from).collect();
                let line = rec.position().map_or(0, &mut *line_of);
                if first {
                    head(&fields);
                    first = false;
                } else {
                    row(line, fields)?;
                }
            }
            Err(e) => {
                let line = e.position().map_or(0, &mut *line_of);
                return Err(format!("{} line {line}: {e}", path.display()));
            }
        }
    }
    if first {
        return Err(format!("{}: empty file", path.display()));
    }
    Ok(())
}

fn metric_value(name: &str, field: &str) -> f64 {
    if name == "diverged" {
        return match field {
            "true" => 1.0,
            "false" => 0.0,
            _ => f64::NAN,
        };
    }
    field.parse().unwrap_or(f64::NAN)
}

/// The distinct values of column `j` as written in the CSV, with their
/// labels: numbers in ascending order (labelled as numbers), any other
/// values (lists, booleans, text) in the order they first occur.
fn categories(rows: &[Vec<String>], j: usize) -> (Vec<String>, Vec<String>) {
    let mut seen: Vec<String> = Vec::new();
    for r in rows {
        if let Some(v) = r.get(j) {
            if !seen.contains(v) {
                seen.push(v.clone());
            }
        }
    }
    let nums: Option<Vec<f64>> = seen.iter().map(|v| v.parse::<f64>().ok()).collect();
    match nums {
        Some(nums) => {
            let mut pairs: Vec<(f64, String)> = nums.into_iter().zip(seen).collect();
            pairs.sort_by(|p, q| p.0.total_cmp(&q.0));
            let names = pairs.iter().map(|(x, _)| format!("{x}")).collect();
            (pairs.into_iter().map(|(_, s)| s).collect(), names)
        }
        None => (seen.clone(), seen),
    }
}

/// The default metrics to draw.
pub const DEFAULT_METRICS: [&str; 4] = ["iae_z1", "final_z_norm", "settling_time_z1", "diverged"];

/// What [`sweep_figures`] drew, and why it drew nothing else.
#[derive(Debug, Default)]
pub struct SweepPictures {
    /// Metric-against-value figures (one value axis).
    pub figures: Vec<Figure>,
    /// Heat maps (two value axes).
    pub heat_maps: Vec<HeatMap>,
    /// Why a picture was not drawn, for the user.
    pub notes: Vec<String>,
}

/// The `p`-quantile (0..=1) of sorted finite values, linearly interpolated.
fn quantile(sorted: &[f64], p: f64) -> f64 {
    if sorted.is_empty() {
        return f64::NAN;
    }
    let x = p * (sorted.len() - 1) as f64;
    let (i, f) = (x.floor() as usize, x - x.floor());
    let next = sorted.get(i + 1).copied().unwrap_or(sorted[i]);
    sorted[i] + f * (next - sorted[i])
}

/// Pictures of the sweep in `dir`: with one value axis (any distribution
/// axes drawn over it), each metric against the axis, the median over the
/// draws with their 10-90 % spread; with two value axes a heat map per
/// metric (the mean over the draws of each cell). A diverged run is never
/// averaged in: a cell whose runs all diverged is drawn in its own colour,
/// and the lines say how many runs they left out. A metric whose positive
/// values span more than two decades gets a log colour scale. `grid` says
/// for each axis whether it is a value axis; `notes` say what was skipped.
pub fn sweep_figures(
    dir: &Path,
    axes: &[String],
    grid: &[bool],
    metrics: &[String],
) -> Result<SweepPictures, String> {
    let (header, rows) = read_table(&dir.join("sweep.csv"))?;
    let col = |name: &str| header.iter().position(|h| h == name);
    // a sweep whose every run was invalid has nothing to draw: say so, not
    // empty pictures
    if let Some(e) = col("error") {
        let invalid = rows
            .iter()
            .filter(|r| r.get(e).is_some_and(|v| !v.is_empty()))
            .count();
        if !rows.is_empty() && invalid == rows.len() {
            return Ok(SweepPictures {
                notes: vec![format!(
                    "every one of the {invalid} runs was invalid (sweep.csv's error column says why): no pictures drawn"
                )],
                ..SweepPictures::default()
            });
        }
    }
    let div_col = col("diverged");
    let diverged = |r: &Vec<String>| div_col.and_then(|j| r.get(j)).is_some_and(|v| v == "true");
    // a value axis of one value (a key held fixed: `values = [30.0]`) is
    // no dimension of a picture
    let varies = |j: usize| {
        let mut seen = rows.iter().filter_map(|r| r.get(j));
        let first = seen.next();
        seen.any(|v| Some(v) != first)
    };
    let value_axes: Vec<(usize, &String)> = axes
        .iter()
        .zip(grid)
        .filter(|(_, g)| **g)
        .filter_map(|(a, _)| col(a).map(|j| (j, a)))
        .filter(|(j, _)| varies(*j))
        .collect();
    let mut out = SweepPictures::default();
    let metrics: Vec<(&String, usize)> = metrics
        .iter()
        .filter_map(|m| match col(m) {
            // a column empty in every run (a tracking metric without a
            // [reference], saturated_share without deadzone.u_max,
            // diverged_at where nothing diverged) would be a blank picture
            Some(j)
                if !rows
                    .iter()
                    .any(|r| r.get(j).is_some_and(|v| metric_value(m, v).is_finite())) =>
            {
                out.notes.push(format!(
                    "{m} has no value in any run (sweep.csv leaves it empty): not drawn"
                ));
                None
            }
            Some(j) => Some((m, j)),
            None => {
                out.notes
                    .push(format!("no column {m} in sweep.csv: not drawn"));
                None
            }
        })
        .collect();
    match value_axes.as_slice() {
        [] if axes.len() == 1 && !grid.first().copied().unwrap_or(false) => {
            // one distribution axis: each run a point
            let a = col(&axes[0]).unwrap_or(0);
            for (m, mj) in &metrics {
                let pts: Vec<(f64, f64)> = rows
                    .iter()
                    .filter(|r| !diverged(r) || *m == "diverged")
                    .filter_map(|r| Some((r.get(a)?.parse().ok()?, metric_value(m, r.get(*mj)?))))
                    .collect();
                out.figures.push(Figure {
                    file: format!("sweep-{m}"),
                    title: format!("{m} against {} (one point per run)", axes[0]),
                    x_label: axes[0].clone(),
                    y_label: (*m).clone(),
                    series: vec![Series {
                        name: (*m).clone(),
                        x: pts.iter().map(|p| p.0).collect(),
                        y: pts.iter().map(|p| p.1).collect(),
                        dashed: false,
                    }],
                    scatter: true,
                    ..Figure::default()
                });
            }
        }
        [] => out.notes.push(
            "no value axis: the pictures need one or two axes with values = [...]; the draws are in sweep.csv".into(),
        ),
        [(a, name)] => {
            let (xs, _) = categories(&rows, *a);
            let nums: Option<Vec<f64>> = xs.iter().map(|v| v.parse().ok()).collect();
            let Some(nums) = nums else {
                out.notes.push(format!(
                    "{name} is not a numeric axis: a line needs numbers (add a second value axis for a heat map)"
                ));
                return Ok(out);
            };
            for (m, mj) in &metrics {
                out.figures.push(line_figure(&rows, *a, name, m, *mj, &xs, &nums, &diverged));
            }
        }
        [(a, an), (b, bn)] => {
            let (xs, x_names) = categories(&rows, *a);
            let (ys, y_names) = categories(&rows, *b);
            for (m, mj) in &metrics {
                let mut h = heat_map(&rows, (*a, &xs), (*b, &ys), m, *mj, &diverged);
                h.title = format!("{m} over {an} and {bn}");
                h.x_label = (*an).clone();
                h.y_label = (*bn).clone();
                h.xs = x_names.clone();
                h.ys = y_names.clone();
                out.heat_maps.push(h);
            }
        }
        more => out.notes.push(format!(
            "{} value axes: the pictures take one (lines) or two (heat maps); the runs are in sweep.csv",
            more.len()
        )),
    }
    Ok(out)
}

/// One metric against one numeric value axis: the median over the other
/// axes' draws, with the 10 % and 90 % quantiles when there are several.
#[allow(clippy::too_many_arguments)]
fn line_figure(
    rows: &[Vec<String>],
    a: usize,
    axis: &str,
    m: &str,
    mj: usize,
    xs: &[String],
    nums: &[f64],
    diverged: &dyn Fn(&Vec<String>) -> bool,
) -> Figure {
    let mut med = Vec::new();
    let (mut p10, mut p90) = (Vec::new(), Vec::new());
    let mut left_out = 0;
    let mut many = false;
    for x in xs {
        let mut v: Vec<f64> = Vec::new();
        for r in rows.iter().filter(|r| r.get(a) == Some(x)) {
            if diverged(r) && m != "diverged" {
                left_out += 1;
                continue;
            }
            let y = metric_value(m, r.get(mj).map_or("", String::as_str));
            if y.is_finite() {
                v.push(y);
            }
        }
        v.sort_by(f64::total_cmp);
        many |= v.len() > 1;
        med.push(quantile(&v, 0.5));
        p10.push(quantile(&v, 0.1));
        p90.push(quantile(&v, 0.9));
    }
    let mut series = vec![Series {
        name: if many {
            format!("{m} (median)")
        } else {
            m.to_string()
        },
        x: nums.to_vec(),
        y: med,
        dashed: false,
    }];
    if many {
        for (name, y) in [("10 %", p10), ("90 %", p90)] {
            series.push(Series {
                name: format!("{m} ({name} of the draws)"),
                x: nums.to_vec(),
                y,
                dashed: true,
            });
        }
    }
    let title = if left_out > 0 {
        format!("{m} against {axis} ({left_out} diverged runs left out)")
    } else {
        format!("{m} against {axis}")
    };
    Figure {
        file: format!("sweep-{m}"),
        title,
        x_label: axis.to_string(),
        y_label: m.to_string(),
        series,
        ..Figure::default()
    }
}

/// A heat map of metric `m` over the categories of two value axes: the
/// mean over each cell's runs that did not diverge; cells whose runs all
/// diverged marked.
fn heat_map(
    rows: &[Vec<String>],
    (a, xs): (usize, &[String]),
    (b, ys): (usize, &[String]),
    m: &str,
    mj: usize,
    diverged: &dyn Fn(&Vec<String>) -> bool,
) -> HeatMap {
    let cells = xs.len() * ys.len();
    let (mut sum, mut count, mut runs, mut div) = (
        vec![0.0; cells],
        vec![0u32; cells],
        vec![0u32; cells],
        vec![0u32; cells],
    );
    for r in rows {
        let (Some(x), Some(y)) = (r.get(a), r.get(b)) else {
            continue;
        };
        let (Some(ix), Some(iy)) = (
            xs.iter().position(|p| p == x),
            ys.iter().position(|p| p == y),
        ) else {
            continue;
        };
        let k = iy * xs.len() + ix;
        runs[k] += 1;
        if diverged(r) && m != "diverged" {
            div[k] += 1;
            continue;
        }
        let v = metric_value(m, r.get(mj).map_or("", String::as_str));
        if v.is_finite() {
            sum[k] += v;
            count[k] += 1;
        }
    }
    let values: Vec<f64> = sum
        .iter()
        .zip(&count)
        .map(|(s, c)| if *c > 0 { s / *c as f64 } else { f64::NAN })
        .collect();
    let positive: Vec<f64> = values
        .iter()
        .copied()
        .filter(|v| v.is_finite() && *v > 0.0)
        .collect();
    let (lo, hi) = positive
        .iter()
        .fold((f64::INFINITY, 0.0f64), |(l, h), v| (l.min(*v), h.max(*v)));
    let finite = values.iter().filter(|v| v.is_finite()).count();
    let log = m != "diverged" && finite > 0 && positive.len() == finite && hi / lo > 100.0;
    HeatMap {
        file: format!("sweep-{m}"),
        title: String::new(),
        x_label: String::new(),
        y_label: String::new(),
        z_label: if m == "diverged" {
            "diverged (share)".into()
        } else {
            format!("mean {m}")
        },
        xs: Vec::new(),
        ys: Vec::new(),
        values,
        diverged: runs
            .iter()
            .zip(&div)
            .map(|(r, d)| *r > 0 && d == r)
            .collect(),
        marks: runs
            .iter()
            .zip(&div)
            .map(|(r, d)| {
                if *d > 0 && d < r {
                    format!("{d}/{r} div.")
                } else {
                    String::new()
                }
            })
            .collect(),
        log,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_metric_over_more_than_two_decades_gets_a_log_scale() {
        let row = |x: &str, v: &str, d: &str| {
            vec![x.to_string(), "a".to_string(), v.to_string(), d.to_string()]
        };
        let never = |_: &Vec<String>| false;
        let xs = ["1".to_string(), "2".to_string()];
        let ys = ["a".to_string()];
        let wide = [row("1", "3.6e-5", "false"), row("2", "2.6e3", "false")];
        let h = heat_map(&wide, (0, &xs), (1, &ys), "final_z_norm", 2, &never);
        assert!(h.log);
        let narrow = [row("1", "1.0", "false"), row("2", "50.0", "false")];
        assert!(!heat_map(&narrow, (0, &xs), (1, &ys), "final_z_norm", 2, &never).log);
        // a diverged run is left out of its cell's mean, and a cell of only
        // diverged runs is marked
        let div = |r: &Vec<String>| r[3] == "true";
        let mixed = [
            row("1", "1.0", "false"),
            row("1", "1e9", "true"),
            row("2", "5.0", "true"),
        ];
        let h = heat_map(&mixed, (0, &xs), (1, &ys), "final_z_norm", 2, &div);
        assert_eq!(h.values[0], 1.0);
        assert!(h.values[1].is_nan());
        assert_eq!(h.diverged, vec![false, true]);
        // a cell where some runs diverged says how many, in the picture
        assert_eq!(h.marks, vec!["1/2 div.".to_string(), String::new()]);
        let svg = crate::plot::render_heat_svg(&h, crate::plot::SIZE).unwrap();
        assert!(svg.contains("1/2 div."), "no mark in the picture");
        assert!(svg.contains("runs diverged; the"), "no legend for the mark");
    }

    #[test]
    fn csv_quotes_and_newlines_inside_fields() {
        let d = std::env::temp_dir().join(format!("tsfuzzy-csvq-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        let p = d.join("t.csv");
        std::fs::write(
            &p,
            "run,a,b\n1,\"[-5, -5]\",x\n\"a \"\"b\"\"\",\"two\nlines\",\n",
        )
        .unwrap();
        let (h, rows) = read_table(&p).unwrap();
        assert_eq!(h, vec!["run", "a", "b"]);
        assert_eq!(rows[0], vec!["1", "[-5, -5]", "x"]);
        assert_eq!(rows[1], vec!["a \"b\"", "two\nlines", ""]);
        let _ = std::fs::remove_dir_all(&d);
    }
}
