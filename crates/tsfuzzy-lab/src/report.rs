//! `tsfuzzy report`: one self-contained `report.html` for a run folder (no
//! network, no scripts, figures as inline SVG): the scenario, the check of
//! its design (eigenvalues, `P`, `p1`), the metrics, and every figure.

use crate::check::Report;
use crate::plot::{figures, model_error_maps, render_heat_svg, render_svg, PlotError, SIZE};
use crate::rundata::RunData;
use std::fmt::Write;

/// Escapes text for HTML (and XML) content and attributes.
pub fn escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            _ => out.push(c),
        }
    }
    out
}

/// What the columns of a comparison's table measure, without and with a
/// reference.
const COLUMNS: [&str; 2] = [
    "final |z|: the norm of z at the end (one instant); RMS z1, 2nd half: the RMS of z1 over the recorded rows of the second half, the regulation error a load or noise leaves; max |u|: the largest command, before any saturation; saturated (with a saturation): the share of the recorded rows whose command exceeded u_max; IAE and ISE z1: integrals of |z1| and z1^2 over the run, mostly its start; TV u: the total variation of u over the recorded rows, the chattering (it grows with the recording rate); settling z1: when z1 enters and stays in 2% of |z1(0)|. Each variant's name links to its own report.",
    "RMS ey: the RMS of the tracking error ey = z1 - yd over the run; max |ey|: its largest value; IAE ey: the integral of |ey|; RMS ey, 2nd half: its RMS over the recorded rows of the second half; max |u|: the largest command, before any saturation; saturated (with a saturation): the share of the recorded rows whose command exceeded u_max; TV u: the total variation of u over the recorded rows, the chattering (it grows with the recording rate). Each variant's name links to its own report.",
];

/// The world every variant of a comparison faces, from the base scenario:
/// its description, and its plant, the nominal model the designs were made
/// for, the actuator, the disturbance, the noise, the reference and the
/// run's timing, as the scenario writes them.
fn world(h: &mut String, base: &tsfuzzy::Scenario) {
    let _ = writeln!(h, "<h2 id=\"world\">What every variant faces</h2>");
    if let Some(d) = base.description.as_deref().filter(|d| !d.is_empty()) {
        let _ = writeln!(h, "<p>{}</p>", escape(d));
    }
    let _ = writeln!(
        h,
        "<p>Every variant runs on this plant from this start for this long; they differ in the controller only (the laws column). The designs use the nominal model where <code>[model]</code> gives one, never the true plant's parameters.</p>"
    );
    let Ok(toml::Value::Table(all)) = toml::Value::try_from(base) else {
        return;
    };
    let mut shown = toml::Table::new();
    for section in [
        "simulation",
        "plant",
        "model",
        "deadzone",
        "disturbance",
        "noise",
        "reference",
    ] {
        if let Some(v) = all.get(section) {
            shown.insert(section.into(), v.clone());
        }
    }
    if let Ok(text) = toml::to_string(&shown) {
        let text = tsfuzzy::scenario::toml_floats::shorten(&text);
        let _ = writeln!(h, "<pre>{}</pre>", escape(text.trim_end()));
    }
}

/// A number for reading (4 significant digits, no exponent from 1e-3 to
/// 1e4), or "none".
fn fmt_opt(v: Option<f64>) -> String {
    v.map_or("none".into(), tsfuzzy::output::readable)
}

fn fmt_vec(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|x| tsfuzzy::output::readable(*x)).collect();
    format!("[{}]", items.join(", "))
}

const STYLE: &str = "body{font-family:sans-serif;max-width:1000px;margin:2em auto;color:#222}\
table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:4px 10px;text-align:left}\
pre{background:#f6f6f6;padding:1em;overflow-x:auto}figure{margin:2em 0}\
figcaption{color:#555}.bad{color:#b00;font-weight:bold}";

/// The report as an HTML (and well-formed XML) document.
pub fn report_html(run: &RunData) -> Result<String, PlotError> {
    let s = &run.summary;
    let name = escape(&s.name);
    let mut h = String::new();
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html xmlns=\"http://www.w3.org/1999/xhtml\" lang=\"en\">\n<head>\n<meta charset=\"utf-8\"/>\n\
         <title>tsfuzzy report: {name}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n<h1>tsfuzzy report: {name}</h1>\n"
    );
    if let Some(d) = &run.scenario.description {
        let _ = writeln!(h, "<p>{}</p>", escape(d));
    }
    let status = if s.diverged {
        format!(
            "<span class=\"bad\">diverged</span> at t = {} s ({} {})",
            fmt_opt(s.diverged_at),
            escape(s.diverged_component.as_deref().unwrap_or("?")),
            escape(
                s.diverged_reason
                    .as_deref()
                    .unwrap_or("left the allowed range")
            )
        )
    } else {
        "completed".into()
    };
    let _ = writeln!(h, "<h2 id=\"metrics\">Metrics</h2>\n<table>");
    let mut rows: Vec<(&str, String)> = vec![
        ("run", status),
        ("steps / rows", format!("{} / {}", s.steps, s.rows)),
        ("final z", fmt_vec(&s.final_z)),
        ("final e", fmt_vec(&s.final_e)),
    ];
    // the one metrics list; a tracking run leads with its tracking error
    let tracking = s.rms_ey.is_some();
    let mut metrics: Vec<&tsfuzzy::MetricDef> = tsfuzzy::METRICS
        .iter()
        .filter(|m| m.quality && (tracking || !m.tracking) && !(tracking && m.regulation))
        .filter(|m| !m.saturation || s.saturated_share.is_some())
        .collect();
    metrics.sort_by_key(|m| !(m.tracking && tracking));
    for m in metrics {
        rows.push((m.label, fmt_opt(m.value(s))));
    }
    rows.push(("wall time", format!("{:.4} s", s.wall_time_s)));
    for (k, v) in rows {
        let _ = writeln!(h, "<tr><th>{}</th><td>{v}</td></tr>", escape(k));
    }
    let _ = writeln!(h, "</table>");
    let check = Report::new(&run.scenario);
    let _ = writeln!(
        h,
        "<h2 id=\"check\">Design check</h2>\n<pre>{}</pre>",
        escape(&check.to_string())
    );
    let _ = writeln!(h, "<h2 id=\"figures\">Figures</h2>");
    for fig in figures(run) {
        let svg = render_svg(&fig, SIZE)?;
        let svg = match svg.find("<svg") {
            Some(i) => &svg[i..],
            None => svg.as_str(),
        };
        let _ = writeln!(
            h,
            "<figure id=\"{}\">\n{svg}\n<figcaption>{}</figcaption>\n</figure>",
            escape(&fig.file),
            escape(&fig.title)
        );
    }
    for map in model_error_maps(run) {
        let svg = render_heat_svg(&map, SIZE)?;
        let svg = svg.find("<svg").map_or(svg.as_str(), |i| &svg[i..]);
        let _ = writeln!(
            h,
            "<figure id=\"{}\">\n{svg}\n<figcaption>{}</figcaption>\n</figure>",
            escape(&map.file),
            escape(&map.title)
        );
    }
    let _ = writeln!(
        h,
        "<h2 id=\"scenario\">Scenario</h2>\n<pre>{}</pre>\n</body>\n</html>",
        escape(&run.scenario.to_toml().unwrap_or_else(|e| format!("({e})")))
    );
    Ok(h)
}

/// The comparison report: the table of every variant and the overlays of
/// `z1` and `u`, self-contained like [`report_html`].
pub fn compare_html(
    base: &tsfuzzy::Scenario,
    rows: &[crate::compare::Row],
    overlays: &[crate::plot::Figure],
) -> Result<String, PlotError> {
    let name = escape(&base.name);
    let mut h = String::new();
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html xmlns=\"http://www.w3.org/1999/xhtml\" lang=\"en\">\n<head>\n<meta charset=\"utf-8\"/>\n\
         <title>tsfuzzy compare: {name}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n<h1>tsfuzzy compare: {name}</h1>\n"
    );
    world(&mut h, base);
    let _ = write!(h, "<h2 id=\"table\">Variants</h2>\n<table>\n");
    let (header, cells) = crate::compare::table(rows);
    let _ = writeln!(
        h,
        "<tr>{}</tr>",
        header
            .iter()
            .map(|c| format!("<th>{}</th>", escape(c)))
            .collect::<String>()
    );
    for (r, row) in rows.iter().zip(cells) {
        let mut tds = String::new();
        for (k, c) in row.iter().enumerate() {
            let cell = match k {
                0 => format!("<a href=\"{v}/report.html\">{v}</a>", v = escape(c)),
                1 if r.summary.diverged => format!("<span class=\"bad\">{}</span>", escape(c)),
                _ => escape(c),
            };
            tds.push_str(&format!("<td>{cell}</td>"));
        }
        let _ = writeln!(h, "<tr>{tds}</tr>");
    }
    let _ = writeln!(h, "</table>");
    let tracking = rows.iter().any(|row| row.summary.rms_ey.is_some());
    let _ = writeln!(h, "<p>{}</p>", COLUMNS[usize::from(tracking)]);
    let _ = writeln!(h, "<h2 id=\"figures\">Overlays</h2>");
    for fig in overlays {
        let svg = render_svg(fig, SIZE)?;
        let svg = svg.find("<svg").map_or(svg.as_str(), |i| &svg[i..]);
        let _ = writeln!(
            h,
            "<figure id=\"{}\">\n{svg}\n<figcaption>{}</figcaption>\n</figure>",
            escape(&fig.file),
            escape(&fig.title)
        );
    }
    h.push_str("</body>\n</html>\n");
    Ok(h)
}
