//! `[fuzzy]`: premises, partitions, set shapes with their widths and
//! slopes, and so the rule count (scheme §3, eq. 1, 2, 17).

use super::checker::Checker;
use super::MAX_RULES;
use crate::scenario::{FuzzySpec, Scenario};
use tsfuzzy_core::membership::Shape;
use tsfuzzy_core::MAX_STATES;

/// The rule base's storage, as far as it is valid.
pub(super) struct Fuzzy {
    /// Premise state indices, 0-based.
    pub(super) premises: Vec<usize>,
    /// All partitions' peaks, back to back.
    pub(super) peaks: Vec<f64>,
    /// Peaks per premise.
    pub(super) counts: Vec<usize>,
    /// Set shape per premise.
    pub(super) shapes: Vec<Shape>,
    /// Widths aligned with `peaks`.
    pub(super) widths: Vec<f64>,
    /// Bell slopes aligned with `peaks`.
    pub(super) slopes: Vec<f64>,
    /// Rule count `R` (saturated product of the partition sizes).
    pub(super) r: usize,
    /// Whether every part is valid.
    pub(super) ok: bool,
}

/// Checks `[fuzzy]` for a plant of `n` states.
pub(super) fn check(sc: &Scenario, n: usize, c: &mut Checker) -> Fuzzy {
    let fz = &sc.fuzzy;
    let mut fuzzy_ok = true;
    let premises = premises(fz, n, c, &mut fuzzy_ok);
    let (peaks, counts, r) = partitions(fz, c, &mut fuzzy_ok);
    // The rule count is known when there are premises and every one has a
    // list of peaks that was read; otherwise an error above says why, and the per-rule lists
    // are not measured against a count that means nothing.
    if fz.premises.is_empty()
        || fz.peaks.len() != fz.premises.len()
        || counts.len() != fz.peaks.len()
    {
        c.rules_unknown = true;
    } else {
        let sizes: Vec<String> = counts.iter().map(usize::to_string).collect();
        c.rule_note = Some(format!("fuzzy.peaks has {} sets", sizes.join(" x ")));
    }
    let shapes = shapes(fz, c, &mut fuzzy_ok);
    let (widths, slopes) = widths_and_slopes(fz, &shapes, c, &mut fuzzy_ok);
    if r > MAX_RULES {
        c.bad(
            "fuzzy.peaks",
            format!("gives {r} rules; at most {MAX_RULES} are supported"),
        );
        fuzzy_ok = false;
    }
    Fuzzy {
        premises,
        peaks,
        counts,
        shapes,
        widths,
        slopes,
        r,
        ok: fuzzy_ok,
    }
}

/// `fuzzy.premises`: 1-based, in range, each once; returned 0-based.
fn premises(fz: &FuzzySpec, n: usize, c: &mut Checker, fuzzy_ok: &mut bool) -> Vec<usize> {
    let mut premises = Vec::new();
    if fz.premises.is_empty() {
        c.bad(
            "fuzzy.premises",
            "must list at least one state component (1-based)",
        );
        *fuzzy_ok = false;
    }
    if fz.premises.len() > MAX_STATES {
        c.bad(
            "fuzzy.premises",
            format!("at most {MAX_STATES} premises are supported"),
        );
        *fuzzy_ok = false;
    }
    for (i, &p) in fz.premises.iter().enumerate() {
        let key = format!("fuzzy.premises[{i}]");
        if p < 1 || p > n {
            c.bad(
                &key,
                format!("must be a state component between 1 and {n}, got {p}"),
            );
            *fuzzy_ok = false;
        } else if fz.premises[..i].contains(&p) {
            c.bad(
                &key,
                format!("z{p} is already a premise; each component may appear once"),
            );
            *fuzzy_ok = false;
        } else {
            premises.push(p - 1);
        }
    }
    if fz.peaks.len() != fz.premises.len() {
        c.bad(
            "fuzzy.peaks",
            format!(
                "must have one list of peaks per premise ({}), got {}",
                fz.premises.len(),
                fz.peaks.len()
            ),
        );
        *fuzzy_ok = false;
    }
    premises
}

/// `fuzzy.peaks`: one strictly increasing list of at least two per premise.
fn partitions(
    fz: &FuzzySpec,
    c: &mut Checker,
    fuzzy_ok: &mut bool,
) -> (Vec<f64>, Vec<usize>, usize) {
    let mut peaks = Vec::new();
    let mut counts = Vec::new();
    let mut r: usize = 1;
    for (i, part) in fz.peaks.iter().enumerate() {
        let key = format!("fuzzy.peaks[{i}]");
        if part.len() < 2 {
            c.bad(&key, format!("needs at least 2 peaks, got {}", part.len()));
            *fuzzy_ok = false;
            continue;
        }
        if !c.all_finite(&key, part) {
            *fuzzy_ok = false;
            continue;
        }
        if let Some(j) = part.windows(2).position(|w| w[0] >= w[1]) {
            c.bad(
                format!("{key}[{}]", j + 1),
                format!(
                    "peaks must be strictly increasing, but {} follows {}",
                    part[j + 1],
                    part[j]
                ),
            );
            *fuzzy_ok = false;
        }
        peaks.extend_from_slice(part);
        counts.push(part.len());
        r = r.saturating_mul(part.len());
    }
    (peaks, counts, r)
}

/// `fuzzy.shapes`: one per premise, triangles by default.
fn shapes(fz: &FuzzySpec, c: &mut Checker, fuzzy_ok: &mut bool) -> Vec<Shape> {
    let np = fz.premises.len();
    match &fz.shapes {
        None => vec![Shape::Triangle; np],
        Some(v) => {
            if v.len() != np {
                c.bad(
                    "fuzzy.shapes",
                    format!("must give one shape per premise ({np}), got {}", v.len()),
                );
                *fuzzy_ok = false;
            }
            v.iter().map(|s| Shape::from(*s)).collect()
        }
    }
}

/// `fuzzy.widths` and `fuzzy.slopes`: given exactly where the shape takes
/// them, one number per set.
fn widths_and_slopes(
    fz: &FuzzySpec,
    shapes: &[Shape],
    c: &mut Checker,
    fuzzy_ok: &mut bool,
) -> (Vec<f64>, Vec<f64>) {
    let mut widths = Vec::new();
    let mut slopes = Vec::new();
    for (p, part) in fz.peaks.iter().enumerate() {
        let shape = shapes.get(p).copied().unwrap_or_default();
        let name = match shape {
            Shape::Triangle => "triangle",
            Shape::Trapezoid => "trapezoid",
            Shape::Gaussian => "gaussian",
            Shape::Bell => "bell",
        };
        for (key, list, out, needed) in [
            ("widths", &fz.widths, &mut widths, shape != Shape::Triangle),
            ("slopes", &fz.slopes, &mut slopes, shape == Shape::Bell),
        ] {
            let given = list.as_ref().and_then(|l| l.get(p));
            match given {
                Some(v) if needed => {
                    let k = format!("fuzzy.{key}[{p}]");
                    if v.len() != part.len() {
                        c.bad(
                            &k,
                            format!(
                                "a {name} premise needs one number per set ({}), got {}",
                                part.len(),
                                v.len()
                            ),
                        );
                        *fuzzy_ok = false;
                    } else if c.all_finite(&k, v) {
                        let mut signs_ok = true;
                        for (j, x) in v.iter().enumerate() {
                            let bad = if shape == Shape::Trapezoid {
                                *x < 0.0
                            } else {
                                *x <= 0.0
                            };
                            if bad {
                                c.bad(
                                    format!("{k}[{j}]"),
                                    format!(
                                        "must be {} 0, got {x}",
                                        if shape == Shape::Trapezoid { ">=" } else { ">" }
                                    ),
                                );
                                *fuzzy_ok = false;
                                signs_ok = false;
                            }
                        }
                        if signs_ok && key == "widths" && shape == Shape::Trapezoid {
                            trapezoid_tops(&k, part, v, c, fuzzy_ok);
                        }
                    } else {
                        *fuzzy_ok = false;
                    }
                    out.extend_from_slice(v);
                }
                None if needed => {
                    c.bad(
                        format!("fuzzy.{key}[{p}]"),
                        format!("missing: a {name} premise needs {key}, one number per set"),
                    );
                    *fuzzy_ok = false;
                    out.extend(std::iter::repeat_n(0.0, part.len()));
                }
                Some(v) if !v.is_empty() => {
                    // numbers the shape has no use for are a mistake, not a no-op
                    c.bad(
                        format!("fuzzy.{key}[{p}]"),
                        format!("a {name} premise takes no {key}; give [] (or change fuzzy.shapes[{p}])"),
                    );
                    *fuzzy_ok = false;
                    out.extend(std::iter::repeat_n(0.0, part.len()));
                }
                _ => out.extend(std::iter::repeat_n(0.0, part.len())),
            }
        }
    }
    (widths, slopes)
}

/// A trapezoid partition's tops, `[c_j - w_j, c_j + w_j]`, must leave a
/// slope between neighbours (the test `RuleBase::with_shapes` makes, with
/// the same arithmetic), named at the width of the set on the left.
fn trapezoid_tops(key: &str, peaks: &[f64], widths: &[f64], c: &mut Checker, ok: &mut bool) {
    for j in 0..peaks.len().saturating_sub(1) {
        let right_end = peaks[j] + widths[j];
        let next_start = peaks[j + 1] - widths[j + 1];
        if right_end >= next_start {
            c.bad(
                format!("{key}[{j}]"),
                format!(
                    "the tops of sets {j} and {} leave no slope between them: peak + width = {right_end} must be < the next peak - its width = {next_start}",
                    j + 1
                ),
            );
            *ok = false;
        }
    }
}
