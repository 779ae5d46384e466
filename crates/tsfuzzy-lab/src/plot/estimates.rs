//! Estimate figures a reader can read: estimates that barely move drawn as
//! their change from the start, and rules that move identically as one line.

use super::{Figure, Series};

/// Estimates that move little next to their spread (every line would look
/// flat) drawn as their change from the start, `x(t) - x(0)`, each named
/// with its start value.
pub(super) fn changes_from_start(fig: &mut Figure) {
    let finite = |s: &Series| {
        s.y.iter()
            .copied()
            .filter(|v| v.is_finite())
            .collect::<Vec<_>>()
    };
    let range = |v: &[f64]| {
        v.iter().fold(0.0f64, |m, x| m.max(*x)) - v.iter().fold(0.0f64, |m, x| m.min(*x))
    };
    let all: Vec<f64> = fig.series.iter().flat_map(finite).collect();
    let spread = all.iter().fold(f64::NEG_INFINITY, |m, x| m.max(*x))
        - all.iter().fold(f64::INFINITY, |m, x| m.min(*x));
    let moved = fig
        .series
        .iter()
        .map(|s| {
            let v = finite(s);
            let start = v.first().copied().unwrap_or(0.0);
            range(&v.iter().map(|x| x - start).collect::<Vec<_>>())
        })
        .fold(0.0, f64::max);
    if !(spread > 0.0 && moved < 0.1 * spread) {
        return;
    }
    for s in &mut fig.series {
        let start = s.y.first().copied().unwrap_or(0.0);
        s.y.iter_mut().for_each(|y| *y -= start);
        s.name = format!("{} (from {})", s.name, tsfuzzy::output::readable(start));
    }
    fig.title = format!("{}: change from the start", fig.title);
    fig.y_label = format!("{}(t) - {}(0)", fig.y_label, fig.y_label);
}

/// Rules whose estimates move identically (often by symmetry) drawn as one
/// line, named by the rules that share it ("rules 1, 3, 7").
pub(super) fn merge_equal_series(fig: &mut Figure) {
    let mut groups: Vec<(Vec<String>, Series)> = Vec::new();
    for s in fig.series.drain(..) {
        let short = s.name.trim_start_matches("rule ").to_string();
        match groups.iter_mut().find(|(_, g)| g.y == s.y) {
            Some((names, _)) => names.push(short),
            None => groups.push((vec![short], s)),
        }
    }
    fig.series = groups
        .into_iter()
        .map(|(names, mut s)| {
            s.name = if names.len() == 1 {
                format!("rule {}", names[0])
            } else {
                // the rule numbers alone: their start values may differ
                let numbers: Vec<&str> = names
                    .iter()
                    .map(|n| n.split(' ').next().unwrap_or(n))
                    .collect();
                format!("rules {}", numbers.join(", "))
            };
            s
        })
        .collect();
}
