//! A finished (or diverged) run folder read back: `trajectory.csv` as
//! columns, `summary.json`, and `scenario.toml`. Plots and reports are
//! drawn from this, so they work for any run folder, old or new.

use crate::rundir::{SCENARIO, SUMMARY, TRAJECTORY};
use std::path::{Path, PathBuf};
use tsfuzzy::scenario::Scenario;
use tsfuzzy::sim::Summary;

/// Why a run folder could not be read.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RunDataError {
    /// A file is missing or unreadable.
    #[error("cannot read {path}: {source}")]
    Read {
        /// The file.
        path: String,
        /// The OS error.
        #[source]
        source: std::io::Error,
    },
    /// A file's content is not what a run writes.
    #[error("{path}: {message}")]
    Format {
        /// The file.
        path: String,
        /// What is wrong.
        message: String,
    },
}

/// One run folder's data.
#[derive(Clone, Debug)]
pub struct RunData {
    /// The folder.
    pub dir: PathBuf,
    /// Trajectory column names.
    pub columns: Vec<String>,
    /// Trajectory values, column-major: `data[j][row]`.
    pub data: Vec<Vec<f64>>,
    /// `summary.json`.
    pub summary: Summary,
    /// `scenario.toml`.
    pub scenario: Scenario,
}

fn read(path: &Path) -> Result<String, RunDataError> {
    std::fs::read_to_string(path).map_err(|e| RunDataError::Read {
        path: path.display().to_string(),
        source: e,
    })
}

impl RunData {
    /// Reads `dir/trajectory.csv`, `dir/summary.json`, `dir/scenario.toml`.
    pub fn load(dir: &Path) -> Result<RunData, RunDataError> {
        let tp = dir.join(TRAJECTORY);
        let text = read(&tp)?;
        let mut lines = text.lines();
        let columns: Vec<String> = lines
            .next()
            .ok_or_else(|| RunDataError::Format {
                path: tp.display().to_string(),
                message: "empty file".into(),
            })?
            .split(',')
            .map(str::to_string)
            .collect();
        let mut data = vec![Vec::new(); columns.len()];
        for (i, line) in lines.enumerate() {
            let mut count = 0;
            for (j, field) in line.split(',').enumerate() {
                let v: f64 = field.parse().map_err(|_| RunDataError::Format {
                    path: tp.display().to_string(),
                    message: format!("line {}: `{field}` is not a number", i + 2),
                })?;
                if let Some(col) = data.get_mut(j) {
                    col.push(v);
                }
                count += 1;
            }
            if count != columns.len() {
                return Err(RunDataError::Format {
                    path: tp.display().to_string(),
                    message: format!(
                        "line {} has {count} fields, the header {}",
                        i + 2,
                        columns.len()
                    ),
                });
            }
        }
        let sp = dir.join(SUMMARY);
        let summary: Summary =
            serde_json::from_str(&read(&sp)?).map_err(|e| RunDataError::Format {
                path: sp.display().to_string(),
                message: e.to_string(),
            })?;
        let cp = dir.join(SCENARIO);
        let scenario = Scenario::from_toml(&read(&cp)?).map_err(|e| RunDataError::Format {
            path: cp.display().to_string(),
            message: e.to_string(),
        })?;
        Ok(RunData {
            dir: dir.to_path_buf(),
            columns,
            data,
            summary,
            scenario,
        })
    }

    /// The values of column `name`.
    pub fn col(&self, name: &str) -> Option<&[f64]> {
        let j = self.columns.iter().position(|c| c == name)?;
        Some(&self.data[j])
    }

    /// The state dimension (number of `z` columns).
    pub fn n(&self) -> usize {
        self.columns
            .iter()
            .filter(|c| c.starts_with('z') && c[1..].parse::<usize>().is_ok())
            .count()
    }

    /// The rule count (number of `b_hat` columns).
    pub fn r(&self) -> usize {
        self.columns
            .iter()
            .filter(|c| c.starts_with("b_hat_"))
            .count()
    }
}
