//! `tsfuzzy report`: one self-contained `report.html` for a run folder (no
//! network, no scripts, figures as inline SVG): the scenario, the check of
//! its design (eigenvalues, `P`, `p1`), the metrics, and every figure.

use crate::check::Report;
use crate::plot::{figures, render_svg, PlotError, SIZE};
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

fn fmt_opt(v: Option<f64>) -> String {
    v.map_or("none".into(), |x| format!("{x:.6e}"))
}

fn fmt_vec(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|x| format!("{x:.4e}")).collect();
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
            "<span class=\"bad\">diverged</span> at t = {} s ({})",
            fmt_opt(s.diverged_at),
            escape(s.diverged_component.as_deref().unwrap_or("?"))
        )
    } else {
        "completed".into()
    };
    let _ = writeln!(h, "<h2 id=\"metrics\">Metrics</h2>\n<table>");
    let rows: Vec<(&str, String)> = vec![
        ("run", status),
        ("steps / rows", format!("{} / {}", s.steps, s.rows)),
        ("final z", fmt_vec(&s.final_z)),
        ("final |z|", format!("{:.6e}", s.final_z_norm)),
        ("final e", fmt_vec(&s.final_e)),
        ("max |u|", format!("{:.6e}", s.max_abs_u)),
        ("IAE of z1", format!("{:.6e}", s.iae_z1)),
        ("ISE of z1", format!("{:.6e}", s.ise_z1)),
        (
            "total variation of u",
            format!("{:.6e}", s.total_variation_u),
        ),
        ("settling time of z1 (2%)", fmt_opt(s.settling_time_z1)),
        ("wall time", format!("{:.4} s", s.wall_time_s)),
    ];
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
    name: &str,
    rows: &[crate::compare::Row],
    overlays: &[crate::plot::Figure],
) -> Result<String, PlotError> {
    let name = escape(name);
    let mut h = String::new();
    let _ = write!(
        h,
        "<!DOCTYPE html>\n<html xmlns=\"http://www.w3.org/1999/xhtml\" lang=\"en\">\n<head>\n<meta charset=\"utf-8\"/>\n\
         <title>tsfuzzy compare: {name}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n<h1>tsfuzzy compare: {name}</h1>\n\
         <h2 id=\"table\">Variants</h2>\n<table>\n<tr><th>variant</th><th>diverged</th><th>final |z|</th><th>max |u|</th>\
         <th>IAE z1</th><th>ISE z1</th><th>TV u</th><th>settling z1 [s]</th><th>laws</th></tr>\n"
    );
    for r in rows {
        let s = &r.summary;
        let div = if s.diverged {
            format!(
                "<span class=\"bad\">yes</span>, t = {}",
                fmt_opt(s.diverged_at)
            )
        } else {
            "no".into()
        };
        let _ = writeln!(
            h,
            "<tr><td><a href=\"{v}/report.html\">{v}</a></td><td>{div}</td><td>{:.3e}</td><td>{:.4}</td><td>{:.4}</td>\
             <td>{:.4}</td><td>{:.2}</td><td>{}</td><td>{}</td></tr>",
            s.final_z_norm,
            s.max_abs_u,
            s.iae_z1,
            s.ise_z1,
            s.total_variation_u,
            fmt_opt(s.settling_time_z1),
            escape(&r.laws),
            v = escape(&r.variant),
        );
    }
    let _ = writeln!(h, "</table>\n<h2 id=\"figures\">Overlays</h2>");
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
