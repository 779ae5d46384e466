//! The set-up's problem collector: every check reports into one list, so a
//! scenario's problems are all shown at once, each with its key path.

use crate::error::Issue;
use crate::scenario::Gains;

/// Collects every problem found, each with its key path.
#[derive(Default)]
pub(super) struct Checker {
    pub(super) issues: Vec<Issue>,
    /// Set by the `[fuzzy]` check when the rule count is not known (a
    /// premise without a valid list of peaks): the per-rule lists are then
    /// not checked against a count, which would only repeat that error.
    pub(super) rules_unknown: bool,
    /// Where the rule count comes from (`fuzzy.peaks has 3 x 3 sets`), for
    /// the per-rule lists' messages.
    pub(super) rule_note: Option<String>,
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
    /// The rule count's origin for a message: `one per rule` and, when
    /// known, where the count comes from.
    pub(super) fn per_rule(&self) -> String {
        match &self.rule_note {
            Some(note) => format!("one per rule: {note}"),
            None => "one per rule".into(),
        }
    }
    /// A per-rule list: one number for all rules or exactly `r`. When the
    /// rule count is not known, the numbers as given (one, or the list),
    /// with no length check: their own values (a negative gain) are still
    /// checked, but not against a count that means nothing.
    pub(super) fn gains(&mut self, key: &str, g: &Gains, r: usize) -> Option<Vec<f64>> {
        let expanded = if self.rules_unknown {
            Some(match g {
                Gains::All(x) => vec![*x],
                Gains::PerRule(v) => v.clone(),
            })
        } else {
            g.expand(r)
        };
        match expanded {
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
                let per_rule = self.per_rule();
                self.bad(
                    key,
                    format!("must be one number or a list of {r} numbers ({per_rule}), got {got} numbers"),
                );
                None
            }
        }
    }
}
