//! One `[[axis]]` of a sweep file checked against the base scenario when
//! the sweep is loaded: its key, its values or distribution, and the
//! values the key can hold.

use super::{
    as_integer, drawn, integer_key, parse_key, path_exists, scenario_from_value, set_path, whole,
    Axis, AxisSpec, Step,
};
use toml::Value;
use tsfuzzy::error::Issue;

/// The least probability a `normal` axis may give its `[lo, hi]`: its
/// draws are by rejection ([`super::rng::SplitMix64::normal`]), which
/// with this mass runs out of tries (and clamps) once in about 6e8 draws.
pub const MIN_NORMAL_MASS: f64 = 0.02;

/// `P(lo <= X <= hi)` for `X` normal with `mean` and `sd > 0`.
fn normal_mass(mean: f64, sd: f64, lo: f64, hi: f64) -> f64 {
    let cdf = |x: f64| 0.5 * libm::erfc(-(x - mean) / (sd * std::f64::consts::SQRT_2));
    cdf(hi) - cdf(lo)
}

/// An axis as [`super::Sweep::axes`] holds it: its key, the key's path, its
/// values or distribution.
pub(super) type Checked = (String, Vec<Step>, Axis);

/// One `[[axis]]` checked against the base scenario (`base` as read,
/// `typed` as its types write it back, for [`integer_key`]): its key, the
/// path the key leads to, its values or distribution, and whether the key
/// takes whole numbers only; problems go to `issues`.
pub(super) fn check_axis(
    k: usize,
    a: &AxisSpec,
    base: &Value,
    typed: &Value,
    grid_points: &mut u64,
    issues: &mut Vec<Issue>,
) -> Option<(Checked, bool)> {
    let key = format!("axis[{k}]");
    let steps = match parse_key(&a.key) {
        Ok(s) => s,
        Err(e) => {
            issues.push(Issue::new(&format!("{key}.key"), &e));
            return None;
        }
    };
    let given = [
        a.values.is_some(),
        a.uniform.is_some(),
        a.normal.is_some(),
        a.log_uniform.is_some(),
    ];
    if given.iter().filter(|g| **g).count() != 1 {
        issues.push(Issue::new(
            &key,
            "give exactly one of values, uniform = [lo, hi], normal = [mean, sd, lo, hi], log_uniform = [lo, hi]",
        ));
        return None;
    }
    let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
    let axis = if let Some(v) = &a.values {
        if v.is_empty() {
            issues.push(Issue::new(
                &format!("{key}.values"),
                "must list at least one value",
            ));
            return None;
        }
        *grid_points = grid_points.saturating_mul(v.len() as u64);
        Axis::Values(v.clone())
    } else if let Some([lo, hi]) = a.uniform {
        if !(finite(&[lo, hi]) && lo < hi) {
            issues.push(Issue::new(
                &format!("{key}.uniform"),
                "needs finite lo < hi",
            ));
            return None;
        }
        Axis::Uniform(lo, hi)
    } else if let Some([m, sd, lo, hi]) = a.normal {
        if !(finite(&[m, sd, lo, hi]) && sd > 0.0 && lo < hi) {
            issues.push(Issue::new(
                &format!("{key}.normal"),
                "needs finite [mean, sd, lo, hi] with sd > 0 and lo < hi",
            ));
            return None;
        }
        let mass = normal_mass(m, sd, lo, hi);
        if mass < MIN_NORMAL_MASS {
            issues.push(Issue::new(
                &format!("{key}.normal"),
                &format!(
                    "a normal with mean {m} and sd {sd} falls in [{lo}, {hi}] with probability {mass:.3e}; \
                     the draws (by rejection) need at least {MIN_NORMAL_MASS}: widen [lo, hi], or move the mean or widen sd"
                ),
            ));
            return None;
        }
        Axis::Normal(m, sd, lo, hi)
    } else if let Some([lo, hi]) = a.log_uniform {
        if !(finite(&[lo, hi]) && 0.0 < lo && lo < hi) {
            issues.push(Issue::new(
                &format!("{key}.log_uniform"),
                "needs finite 0 < lo < hi",
            ));
            return None;
        }
        Axis::LogUniform(lo, hi)
    } else {
        return None;
    };
    // the key must lead somewhere the scenario knows, and take the axis's
    // values: each grid value, or a distribution's lower bound (every draw
    // is a number like it); a value the key cannot hold would make every
    // run of it an error row
    let integer = integer_key(typed, base, &steps, &a.key);
    let probes: Vec<(String, Value)> = match &axis {
        // the first integer, boolean, whole float and other float stand
        // for the others of their kind (a key takes a kind, whatever the
        // number: an integer key takes `2.0` but not `2.5`); every other
        // value (a word, a list, a table) is tried itself
        Axis::Values(v) => {
            let mut kinds = Vec::new();
            v.iter()
                .enumerate()
                .filter(|(_, x)| match x {
                    Value::Integer(_) | Value::Float(_) | Value::Boolean(_) => {
                        let kind = match x {
                            Value::Float(f) if as_integer(*f).is_none() => "fraction",
                            _ => x.type_str(),
                        };
                        let first = !kinds.contains(&kind);
                        if first {
                            kinds.push(kind);
                        }
                        first
                    }
                    _ => true,
                })
                .map(|(i, x)| (format!("{key}.values[{i}]"), whole(x.clone(), integer)))
                .collect()
        }
        // a draw as the run gets it (rounded for an integer key)
        Axis::Uniform(lo, _) => vec![(format!("{key}.uniform"), drawn(integer, *lo))],
        Axis::LogUniform(lo, _) => {
            vec![(format!("{key}.log_uniform"), drawn(integer, *lo))]
        }
        Axis::Normal(_, _, lo, _) => vec![(format!("{key}.normal"), drawn(integer, *lo))],
    };
    for (n, (at, probe)) in probes.into_iter().enumerate() {
        let mut b = base.clone();
        if let Err(e) = set_path(&mut b, &steps, probe.clone()) {
            issues.push(Issue::new(
                &format!("{key}.key"),
                &format!("`{}`: {e}", a.key),
            ));
            break;
        }
        match scenario_from_value(b) {
            Err(e) => {
                let Some(i) = e.issues().first() else {
                    continue;
                };
                if i.message.contains("unknown field") {
                    issues.push(Issue::new(
                        &format!("{key}.key"),
                        &format!(
                            "`{}` is not a scenario key: {}: {}",
                            a.key, i.key, i.message
                        ),
                    ));
                    break;
                }
                // only what the value itself breaks, at the key or inside
                // it: a table another axis completes (a `reference` the
                // base lacks, one field per axis) is missing fields here
                let inside = i.key == a.key
                    || i.key
                        .strip_prefix(a.key.as_str())
                        .is_some_and(|rest| rest.starts_with(['.', '[']));
                if !inside || i.message.contains("missing field") {
                    continue;
                }
                let what = if i.key == a.key {
                    i.message.clone()
                } else {
                    format!("{}: {}", i.key, i.message)
                };
                issues.push(Issue::new(
                    &at,
                    &format!("`{}` cannot be {probe}: {what}", a.key),
                ));
                break;
            }
            // a key the base does not have (a plant parameter by name):
            // the set-up must take it, or the axis would change nothing
            Ok(sc) if n == 0 && !path_exists(base, &steps) => {
                if let Err(e) = tsfuzzy::Setup::new(&sc) {
                    if let Some(i) = e.issues().iter().find(|i| i.key == a.key) {
                        issues.push(Issue::new(
                            &format!("{key}.key"),
                            &format!(
                                "`{}` adds a key the base scenario does not have, and the scenario refuses it: {}",
                                a.key, i.message
                            ),
                        ));
                    }
                }
            }
            Ok(_) => {}
        }
    }
    Some(((a.key.clone(), steps, axis), integer))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normal_masses_are_the_tabulated_ones() {
        // one, two and three sd about the mean: 68.27 %, 95.45 %, 99.73 %
        for (k, p) in [
            (1.0, 0.682_689_492),
            (2.0, 0.954_499_736),
            (3.0, 0.997_300_204),
        ] {
            let m = normal_mass(5.0, 2.0, 5.0 - 2.0 * k, 5.0 + 2.0 * k);
            assert!((m - p).abs() < 1e-9, "{k}: {m}");
        }
        // one tail: P(X <= mean) = 1/2, and far beyond it nothing
        assert!((normal_mass(0.0, 1.0, -1e3, 0.0) - 0.5).abs() < 1e-15);
        assert!(normal_mass(0.0, 1e-3, 100.0, 101.0) < 1e-300);
    }
}
