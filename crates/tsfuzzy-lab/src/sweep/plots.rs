//! Pictures of a finished sweep, from its `sweep.csv`: with one axis, each
//! chosen metric against the axis; with two value axes, a heat map per
//! metric (the mean over the samples of each grid cell) — the stability
//! map. `diverged` counts as 1 for a diverged run and 0 otherwise.

use crate::plot::{Figure, HeatMap, Series};
use std::path::Path;

/// Splits one CSV line, honouring double quotes.
pub fn split_csv_line(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut cur = String::new();
    let mut quoted = false;
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match (c, quoted) {
            ('"', true) if chars.peek() == Some(&'"') => {
                cur.push('"');
                chars.next();
            }
            ('"', _) => quoted = !quoted,
            (',', false) => out.push(std::mem::take(&mut cur)),
            _ => cur.push(c),
        }
    }
    out.push(cur);
    out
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

/// Line figures (one axis) and heat maps (two value axes) of the sweep in
/// `dir`. `grid` says for each axis whether it is a value axis.
pub fn sweep_figures(
    dir: &Path,
    axes: &[String],
    grid: &[bool],
    metrics: &[String],
) -> Result<(Vec<Figure>, Vec<HeatMap>), String> {
    let text = std::fs::read_to_string(dir.join("sweep.csv")).map_err(|e| e.to_string())?;
    let mut lines = text.lines();
    let header = split_csv_line(lines.next().unwrap_or(""));
    let col = |name: &str| header.iter().position(|h| h == name);
    let rows: Vec<Vec<String>> = lines.map(split_csv_line).collect();
    let axis_cols: Vec<usize> = axes.iter().filter_map(|a| col(a)).collect();
    let numeric = |row: &Vec<String>, j: usize| row.get(j).and_then(|v| v.parse::<f64>().ok());
    let mut figs = Vec::new();
    let mut heats = Vec::new();
    match axis_cols.as_slice() {
        [a] => {
            for m in metrics {
                let Some(mj) = col(m) else { continue };
                let mut pts: Vec<(f64, f64)> = rows
                    .iter()
                    .filter_map(|r| Some((numeric(r, *a)?, metric_value(m, r.get(mj)?))))
                    .collect();
                pts.sort_by(|p, q| p.0.total_cmp(&q.0));
                figs.push(Figure {
                    file: format!("sweep-{m}"),
                    title: format!("{m} against {}", axes[0]),
                    x_label: axes[0].clone(),
                    y_label: m.clone(),
                    series: vec![Series {
                        name: m.clone(),
                        x: pts.iter().map(|p| p.0).collect(),
                        y: pts.iter().map(|p| p.1).collect(),
                        dashed: false,
                    }],
                    band: None,
                    stacked: false,
                    scatter: !grid.first().copied().unwrap_or(true),
                });
            }
        }
        [a, b] if grid.len() == 2 && grid.iter().all(|g| *g) => {
            let (xs, x_names) = categories(&rows, *a);
            let (ys, y_names) = categories(&rows, *b);
            for m in metrics {
                let Some(mj) = col(m) else { continue };
                let mut sum = vec![0.0; xs.len() * ys.len()];
                let mut count = vec![0u32; xs.len() * ys.len()];
                for r in &rows {
                    let (Some(x), Some(y)) = (r.get(*a), r.get(*b)) else {
                        continue;
                    };
                    let v = metric_value(m, r.get(mj).map_or("", String::as_str));
                    let (Some(ix), Some(iy)) = (
                        xs.iter().position(|p| p == x),
                        ys.iter().position(|p| p == y),
                    ) else {
                        continue;
                    };
                    if v.is_finite() {
                        sum[iy * xs.len() + ix] += v;
                        count[iy * xs.len() + ix] += 1;
                    }
                }
                let values = sum
                    .iter()
                    .zip(&count)
                    .map(|(s, c)| if *c > 0 { s / *c as f64 } else { f64::NAN })
                    .collect();
                heats.push(HeatMap {
                    file: format!("sweep-{m}"),
                    title: format!("{m} over {} and {}", axes[0], axes[1]),
                    x_label: axes[0].clone(),
                    y_label: axes[1].clone(),
                    z_label: if m == "diverged" {
                        "diverged (share)".into()
                    } else {
                        format!("mean {m}")
                    },
                    xs: x_names.clone(),
                    ys: y_names.clone(),
                    values,
                });
            }
        }
        _ => {}
    }
    Ok((figs, heats))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_quotes() {
        assert_eq!(
            split_csv_line("1,\"[-5, -5]\",x"),
            vec!["1", "[-5, -5]", "x"]
        );
        assert_eq!(split_csv_line("\"a \"\"b\"\"\",,"), vec!["a \"b\"", "", ""]);
    }
}
