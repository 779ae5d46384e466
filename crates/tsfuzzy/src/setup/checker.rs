//! The set-up's problem collector: every check reports into one list, so a
//! scenario's problems are all shown at once, each with its key path.

use crate::error::Issue;
use crate::scenario::Gains;

/// Collects every problem found, each with its key path.
#[derive(Default)]
pub(super) struct Checker {
    pub(super) issues: Vec<Issue>,
}

impl Checker {
    pub(super) fn bad(&mut self, key: impl AsRef<str>, msg: impl AsRef<str>) {
        self.issues.push(Issue::new(key.as_ref(), msg.as_ref()));
    }
    /// Finite, else an issue; returns whether it was.
    pub(super) fn finite(&mut self, key: &str, v: f64) -> bool {
        if !v.is_finite() {
            self.bad(key, format!("must be a finite number, got {v}"));
            return false;
        }
        true
    }
    pub(super) fn positive(&mut self, key: &str, v: f64) -> bool {
        if self.finite(key, v) && v <= 0.0 {
            self.bad(key, format!("must be > 0, got {v}"));
            return false;
        }
        v.is_finite() && v > 0.0
    }
    pub(super) fn all_finite(&mut self, key: &str, v: &[f64]) -> bool {
        let mut ok = true;
        for (i, x) in v.iter().enumerate() {
            ok &= self.finite(&format!("{key}[{i}]"), *x);
        }
        ok
    }
    pub(super) fn length(&mut self, key: &str, v: &[f64], n: usize, what: &str) -> bool {
        if v.len() != n {
            self.bad(
                key,
                format!("must have {n} entries ({what}), got {}", v.len()),
            );
            return false;
        }
        self.all_finite(key, v)
    }
    pub(super) fn gains(&mut self, key: &str, g: &Gains, r: usize) -> Option<Vec<f64>> {
        match g.expand(r) {
            Some(v) => {
                if let Gains::All(x) = g {
                    if !self.finite(key, *x) {
                        return None;
                    }
                } else if !self.all_finite(key, &v) {
                    return None;
                }
                Some(v)
            }
            None => {
                let got = match g {
                    Gains::PerRule(v) => v.len(),
                    Gains::All(_) => 1,
                };
                self.bad(
                    key,
                    format!("must be one number or a list of {r} numbers (one per rule), got {got} numbers"),
                );
                None
            }
        }
    }
}
