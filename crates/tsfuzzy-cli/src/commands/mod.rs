//! One file per command; each returns a [`crate::exit::Done`] or a
//! [`crate::exit::Failure`] and prints its own report.

pub mod check;
pub mod compare;
pub mod export;
pub mod plot;
pub mod report;
pub mod run;
pub mod sweep;

use std::path::{Path, PathBuf};
use tsfuzzy::{Scenario, ScenarioError};

/// The scenario file, or the built-in paper scenario without one.
pub fn load(path: Option<&Path>) -> Result<Scenario, ScenarioError> {
    match path {
        Some(p) => Scenario::from_path(p),
        None => Ok(Scenario::paper()),
    }
}

/// A folder name from a scenario name: letters, digits, `.`, `-`, `_` kept.
pub fn folder_name(name: &str) -> String {
    let s: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || "-_.".contains(c) {
                c
            } else {
                '-'
            }
        })
        .collect();
    let s = s.trim_matches('.').to_string();
    if s.is_empty() {
        "run".into()
    } else {
        s
    }
}

/// `out`, or `runs/<default_name>` without it.
pub fn out_dir(out: Option<&Path>, default_name: &str) -> PathBuf {
    out.map(Path::to_path_buf)
        .unwrap_or_else(|| Path::new("runs").join(default_name))
}
