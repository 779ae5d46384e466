//! Errors of the simulator library. A scenario error lists every problem
//! found, each naming its key path (`controller.poles[2]`) and what is
//! allowed; the CLI maps [`ScenarioError`] to exit code 2.

use std::fmt;

/// One problem with a scenario: the key path (TOML dotted path with
/// 0-based `[index]`, empty for the whole file) and what is wrong.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Issue {
    /// TOML key path, e.g. `controller.poles[2]`.
    pub key: String,
    /// What is wrong and what is allowed.
    pub message: String,
}

impl Issue {
    /// A new issue.
    pub fn new(key: &str, message: &str) -> Issue {
        Issue {
            key: key.to_string(),
            message: message.to_string(),
        }
    }
}

impl fmt::Display for Issue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.key.is_empty() {
            f.write_str(&self.message)
        } else {
            write!(f, "{}: {}", self.key, self.message)
        }
    }
}

/// Why a scenario cannot be run.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("cannot read scenario {path}: {source}")]
    Read {
        /// The path.
        path: String,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },
    /// TOML syntax, unknown key, wrong type or missing key.
    #[error("{}", list(issues))]
    Parse {
        /// The problems (usually one: parsing stops at the first).
        issues: Vec<Issue>,
    },
    /// The values are well-formed but do not make a valid scenario.
    #[error("{}", list(issues))]
    Invalid {
        /// Every problem found.
        issues: Vec<Issue>,
    },
}

impl ScenarioError {
    /// The individual issues (empty for a read error).
    pub fn issues(&self) -> &[Issue] {
        match self {
            ScenarioError::Read { .. } => &[],
            ScenarioError::Parse { issues } | ScenarioError::Invalid { issues } => issues,
        }
    }
}

fn list(issues: &[Issue]) -> String {
    issue_list("invalid scenario:", issues)
}

/// `heading`, then each issue on its own `  - ` line (its own lines
/// indented under it): how scenario errors, and the tools' errors about
/// other files of issues (a sweep file), are written.
pub fn issue_list(heading: &str, issues: &[Issue]) -> String {
    let mut s = heading.to_string();
    for i in issues {
        s.push_str("\n  - ");
        s.push_str(&i.to_string().replace('\n', "\n    "));
    }
    s
}

/// Why a run failed: the one error type of the simulation library (an
/// invalid scenario, a row sink that failed, a core set-up step).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RunError {
    /// The scenario is invalid.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// Writing outputs failed.
    #[error("I/O error on {path}: {source}")]
    Io {
        /// The file or folder.
        path: String,
        /// The OS error.
        source: std::io::Error,
    },
    /// A core set-up step failed (should have been caught by validation).
    #[error("set-up failed: {0}")]
    Core(#[source] tsfuzzy_core::CoreError),
    /// The scenario has a value with no TOML form.
    #[error("the scenario cannot be written as TOML: {0}")]
    Toml(#[source] toml::ser::Error),
    /// The caller stopped the run ([`crate::sim::run_cancellable`]) at
    /// step `at`.
    #[error("the run was interrupted at step {at}")]
    Interrupted {
        /// The step at which it stopped.
        at: u64,
    },
}

impl RunError {
    /// Whether the scenario itself is invalid (parse or validation: exit
    /// code 2 in the CLI), as opposed to a file that cannot be read or
    /// written.
    pub fn is_invalid_scenario(&self) -> bool {
        matches!(
            self,
            RunError::Scenario(ScenarioError::Parse { .. } | ScenarioError::Invalid { .. })
        )
    }
}

/// 1-based line and column of byte offset `at` in `text`.
pub fn line_col(text: &str, at: usize) -> (usize, usize) {
    let at = at.min(text.len());
    let before = &text[..at];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}

/// Levenshtein distance (for "did you mean" suggestions).
pub fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, cb) in b.iter().enumerate() {
            let sub = prev[j] + usize::from(ca != *cb);
            cur[j + 1] = sub.min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}

/// The candidate nearest to `word`, if it is near enough to be a typo.
pub fn nearest<'a>(word: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let lw = word.to_lowercase();
    // a word cut short (`gauss` for `gaussian`) is as near as its edit
    // distance says, however many letters are missing
    let cut_short = |c: &str| lw.chars().count() >= 3 && c.to_lowercase().starts_with(&lw);
    candidates
        .into_iter()
        .map(|c| (edit_distance(&lw, &c.to_lowercase()), c))
        .filter(|(d, c)| *d <= 2.max(c.len() / 3) || cut_short(c))
        .min_by_key(|(d, _)| *d)
        .map(|(_, c)| c)
}

/// Serde's words for Rust types (`expected f64`, `expected struct
/// DeadZoneSpec`, `a sequence`, `map`) in the words of a TOML file.
fn in_toml_words(message: &str) -> String {
    if message == "wanted string or table" {
        return "expected a name in quotes (a string)".into();
    }
    if message == "u64 value was too large" {
        return "is a whole number above 9223372036854775807, the largest a TOML file holds".into();
    }
    let mut out = message.to_string();
    for (rust, toml) in [
        ("expected u64", "expected a whole number >= 0"),
        ("expected u32", "expected a whole number >= 0"),
        ("expected usize", "expected a whole number >= 0"),
        ("expected i64", "expected a whole number"),
        ("expected f64", "expected a number"),
        ("expected f32", "expected a number"),
        ("expected a sequence", "expected a list"),
        ("invalid type: sequence", "invalid type: list"),
        ("invalid type: map", "invalid type: table"),
    ] {
        if let Some(at) = out.find(rust) {
            let end = at + rust.len();
            // whole words only: `expected u64` but not `expected u64s`
            if !out[end..].starts_with(|c: char| c.is_alphanumeric() || c == '_') {
                out.replace_range(at..end, toml);
            }
        }
    }
    if let Some(at) = out.find("expected struct ") {
        let name_start = at + "expected struct ".len();
        let name_len = out[name_start..]
            .find(|c: char| !(c.is_alphanumeric() || c == '_'))
            .unwrap_or(out.len() - name_start);
        out.replace_range(at..name_start + name_len, "expected a table");
    }
    out
}

/// [`with_suggestion`] for the value at `key`, whose type error says the
/// key's own lower limit where the type's (`>= 0`) is not the one the
/// check asks: `simulation.record_every` and a sweep's `samples` count
/// from 1, and `fuzzy.premises` names states from 1.
pub fn with_suggestion_at(key: &str, message: &str) -> String {
    let message = with_suggestion(message);
    let own = match key {
        "simulation.record_every" => Some("a whole number >= 1 (1 records every step)"),
        "samples" => Some("a whole number >= 1"),
        k if k.starts_with("fuzzy.premises[") => Some("a state's number, a whole number from 1"),
        _ => None,
    };
    match own {
        Some(words) => message.replacen("a whole number >= 0", words, 1),
        None => message,
    }
}

/// Adds "did you mean" to serde's "unknown field `x`, expected one of `a`,
/// `b`" and "unknown variant" messages, and puts serde's Rust type names in
/// TOML's words (`expected a number`, not `expected f64`).
pub fn with_suggestion(message: &str) -> String {
    let message = &in_toml_words(message);
    let ticked = |s: &str| -> Vec<String> {
        s.split('`')
            .enumerate()
            .filter(|(i, _)| i % 2 == 1)
            .map(|(_, w)| w.to_string())
            .collect()
    };
    if message.starts_with("unknown field") || message.starts_with("unknown variant") {
        let words = ticked(message);
        if let Some((bad, expected)) = words.split_first() {
            if let Some(s) = nearest(bad, expected.iter().map(String::as_str)) {
                return format!("{message}; did you mean `{s}`?");
            }
        }
    }
    message.to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_count_that_starts_at_one_says_so() {
        let serde = "invalid value: integer `-5`, expected u64";
        assert_eq!(
            with_suggestion_at("simulation.record_every", serde),
            "invalid value: integer `-5`, expected a whole number >= 1 (1 records every step)"
        );
        assert!(with_suggestion_at("samples", serde).ends_with("expected a whole number >= 1"));
        assert!(with_suggestion_at("fuzzy.premises[0]", serde).contains("from 1"));
        // other keys keep the type's own limit
        assert!(with_suggestion_at("seed", serde).ends_with("expected a whole number >= 0"));
    }

    #[test]
    fn suggestions() {
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(nearest("duraton", ["duration", "step"]), Some("duration"));
        assert_eq!(nearest("zzzzzz", ["duration", "step"]), None);
        // a name cut short, from three letters on
        let shapes = ["triangle", "trapezoid", "gaussian", "bell"];
        assert_eq!(nearest("gauss", shapes), Some("gaussian"));
        assert_eq!(nearest("Trap", shapes), Some("trapezoid"));
        assert_eq!(nearest("ga", shapes), None);
        let m = with_suggestion(
            "unknown field `recordevery`, expected one of `duration`, `record_every`",
        );
        assert!(m.ends_with("did you mean `record_every`?"), "{m}");
        for (serde, plain) in [
            (
                "invalid type: integer `5`, expected struct DeadZoneSpec",
                "invalid type: integer `5`, expected a table",
            ),
            (
                "invalid type: string \"a\", expected f64",
                "invalid type: string \"a\", expected a number",
            ),
            (
                "invalid value: integer `-1`, expected u64",
                "invalid value: integer `-1`, expected a whole number >= 0",
            ),
            (
                "invalid type: map, expected a sequence",
                "invalid type: table, expected a list",
            ),
            (
                "wanted string or table",
                "expected a name in quotes (a string)",
            ),
            ("expected u64s", "expected u64s"),
            (
                "u64 value was too large",
                "is a whole number above 9223372036854775807, the largest a TOML file holds",
            ),
        ] {
            assert_eq!(with_suggestion(serde), plain);
        }
        assert_eq!(line_col("a\nbc\nd", 4), (2, 3));
    }
}
