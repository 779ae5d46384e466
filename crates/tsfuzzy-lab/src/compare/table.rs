//! A comparison's table: `compare.csv` and the one printed and put in the
//! report.

use super::Row;
use std::fmt::Write as _;

/// The `compare.csv` header for `n` states.
pub fn csv_header(n: usize) -> Vec<String> {
    let mut c = vec![
        "variant".to_string(),
        "diverged".into(),
        "diverged_at".into(),
    ];
    c.extend((1..=n).map(|j| format!("final_z{j}")));
    c.extend((1..=n).map(|j| format!("final_e{j}")));
    c.extend(
        tsfuzzy::METRICS
            .iter()
            .filter(|m| m.quality)
            .map(|m| m.name.to_string()),
    );
    c.push("laws".into());
    c
}

use tsfuzzy::output::shortest as num;

/// One `compare.csv` line.
pub fn csv_line(row: &Row) -> String {
    let s = &row.summary;
    let opt = |v: Option<f64>| v.map(num).unwrap_or_default();
    let mut f = vec![
        row.variant.clone(),
        s.diverged.to_string(),
        opt(s.diverged_at),
    ];
    f.extend(s.final_z.iter().map(|v| num(*v)));
    f.extend(s.final_e.iter().map(|v| num(*v)));
    f.extend(
        tsfuzzy::METRICS
            .iter()
            .filter(|m| m.quality)
            .map(|m| m.csv_field(s)),
    );
    f.push(format!("\"{}\"", row.laws.replace('"', "\"\"")));
    f.join(",")
}

/// The comparison as a table for people: the header and one row of cells
/// per variant, numbers to 4 significant digits. A tracking comparison (the
/// rows carry `ey` metrics) leads with the tracking error; a regulation one
/// shows `|z|`, IAE and settling of `z1`. The markdown table and the
/// report's HTML table are this one.
pub fn table(rows: &[Row]) -> (Vec<&'static str>, Vec<Vec<String>>) {
    let r = tsfuzzy::output::readable;
    let tracking = rows.iter().any(|row| row.summary.rms_ey.is_some());
    let header = if tracking {
        vec![
            "variant",
            "diverged",
            "RMS ey",
            "max |ey|",
            "IAE ey",
            "RMS ey, 2nd half",
            "max |u|",
            "TV u",
            "laws",
        ]
    } else {
        vec![
            "variant",
            "diverged",
            "final |z|",
            "RMS z1, 2nd half",
            "max |u|",
            "IAE z1",
            "ISE z1",
            "TV u",
            "settling z1 [s]",
            "laws",
        ]
    };
    // with a saturation, after max |u|: how often the plant got u_max
    let saturation = rows.iter().any(|row| row.summary.saturated_share.is_some());
    let mut header = header;
    let after_u = header
        .iter()
        .position(|h| *h == "max |u|")
        .map_or(2, |p| p + 1);
    if saturation {
        header.insert(after_u, "saturated");
    }
    let opt = |v: Option<f64>| v.map_or("n/a".into(), r);
    let cells = rows
        .iter()
        .map(|row| {
            let s = &row.summary;
            let div = if s.diverged {
                format!("yes, t = {}", s.diverged_at.map_or("?".into(), r))
            } else {
                "no".into()
            };
            let numbers = if tracking {
                vec![
                    opt(s.rms_ey),
                    opt(s.max_abs_ey),
                    opt(s.iae_ey),
                    opt(s.rms_ey_last_half),
                    r(s.max_abs_u),
                    r(s.total_variation_u),
                ]
            } else {
                vec![
                    r(s.final_z_norm),
                    opt(s.rms_z1_last_half),
                    r(s.max_abs_u),
                    r(s.iae_z1),
                    r(s.ise_z1),
                    r(s.total_variation_u),
                    s.settling_time_z1.map_or("never".into(), r),
                ]
            };
            let mut c = vec![row.variant.clone(), div];
            c.extend(numbers);
            if saturation {
                let share = s
                    .saturated_share
                    .map_or("n/a".into(), |x| format!("{:.1} %", 100.0 * x));
                c.insert(after_u, share);
            }
            c.push(row.laws.clone());
            c
        })
        .collect();
    (header, cells)
}

/// The comparison as a markdown table ([`table`]).
pub fn markdown_table(rows: &[Row]) -> String {
    let (header, cells) = table(rows);
    let esc = |c: &str| c.replace('|', "\\|");
    let mut t = format!(
        "| {} |\n|{}\n",
        header
            .iter()
            .map(|h| esc(h))
            .collect::<Vec<_>>()
            .join(" | "),
        "---|".repeat(header.len())
    );
    for row in cells {
        let _ = writeln!(t, "| {} |", row.join(" | "));
    }
    t
}
