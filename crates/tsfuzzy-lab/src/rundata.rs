//! A finished (or diverged) run folder read back: `trajectory.csv` as
//! columns, `summary.json`, and `scenario.toml`. Plots and reports are
//! drawn from this, so they work for any run folder, old or new.

use crate::rundir::{SCENARIO, SUMMARY, TRAJECTORY};
use std::collections::HashMap;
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
    /// Each column's index by name: [`RunData::col`] is asked for every
    /// rule's columns, thousands with many rules, and a search along the
    /// header each time made drawing quadratic in the rule count.
    index: HashMap<String, usize>,
}

/// Why `dir`, which has no `trajectory.csv`, is not a run folder: an
/// interrupted run, a comparison's or a sweep's folder, or another folder.
fn not_a_run(dir: &Path) -> String {
    let d = dir.display();
    let has = |name: &str| dir.join(name).exists();
    let partial = std::fs::read_dir(dir).is_ok_and(|it| {
        it.flatten().any(|e| {
            let n = e.file_name();
            let n = n.to_string_lossy();
            n.starts_with(".trajectory.csv.") && n.ends_with(".partial")
        })
    });
    if partial {
        format!("{d} holds an interrupted run (only its temporary .trajectory.csv.*.partial): run it again")
    } else if has("compare.csv") {
        format!("{d} is a comparison's folder: give one of its variants' folders ({d}/adaptive)")
    } else if has("sweep.csv") {
        format!("{d} is a sweep's folder, not a run's")
    } else {
        format!(
            "{d} is not a run folder (no trajectory.csv): give a folder written by `tsfuzzy run`"
        )
    }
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
        if dir.is_dir() && !tp.exists() {
            return Err(RunDataError::Read {
                path: tp.display().to_string(),
                source: std::io::Error::new(std::io::ErrorKind::NotFound, not_a_run(dir)),
            });
        }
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
        // a run records its first row at least, in time order
        let format = |message: String| RunDataError::Format {
            path: tp.display().to_string(),
            message,
        };
        let t = columns
            .iter()
            .position(|c| c == "t")
            .map(|j| &data[j])
            .ok_or_else(|| format("has no `t` column".into()))?;
        if t.is_empty() {
            return Err(format("has a header but no rows".into()));
        }
        let in_order = |w: &[f64]| w[0].partial_cmp(&w[1]) == Some(std::cmp::Ordering::Less);
        if let Some(i) = t.windows(2).position(|w| !in_order(w)) {
            return Err(format(format!(
                "line {}: t = {} does not come after the line before's t = {}",
                i + 3,
                t[i + 1],
                t[i]
            )));
        }
        let sp = dir.join(SUMMARY);
        let summary: Summary =
            serde_json::from_str(&read(&sp)?).map_err(|e| RunDataError::Format {
                path: sp.display().to_string(),
                message: e.to_string(),
            })?;
        // the rows the run wrote: a trajectory cut short (or grown) since
        // was read as the whole run (`model export --at end` took its last
        // row for the run's end)
        let rows = t.len() as u64;
        if rows != summary.rows {
            return Err(format(format!(
                "has {rows} rows, but summary.json says the run recorded {}: the file was changed after the run; run it again",
                summary.rows
            )));
        }
        let cp = dir.join(SCENARIO);
        let scenario = Scenario::from_toml(&read(&cp)?).map_err(|e| RunDataError::Format {
            path: cp.display().to_string(),
            message: e.to_string(),
        })?;
        let run = RunData::new(dir.to_path_buf(), columns, data, summary, scenario);
        // the scenario must be the trajectory's: a scenario.toml copied in
        // from another run drew (and exported) this run's numbers under
        // that one's states and rules
        if let Ok(setup) = tsfuzzy::Setup::new(&run.scenario) {
            let (n, r) = (setup.n(), setup.r());
            if (run.n(), run.r()) != (n, r) {
                return Err(RunDataError::Format {
                    path: cp.display().to_string(),
                    message: format!(
                        "describes a run of {n} states and {r} rules, but trajectory.csv has {} and {}: the two files are from different runs; run the scenario again",
                        run.n(),
                        run.r()
                    ),
                });
            }
        }
        Ok(run)
    }

    /// A run's data from its parts (`data` column-major, one column per
    /// name of `columns`).
    pub fn new(
        dir: PathBuf,
        columns: Vec<String>,
        data: Vec<Vec<f64>>,
        summary: Summary,
        scenario: Scenario,
    ) -> RunData {
        let mut index = HashMap::with_capacity(columns.len());
        for (j, c) in columns.iter().enumerate() {
            // the first of a repeated name, as a search would find
            index.entry(c.clone()).or_insert(j);
        }
        RunData {
            dir,
            columns,
            data,
            summary,
            scenario,
            index,
        }
    }

    /// The values of column `name`.
    pub fn col(&self, name: &str) -> Option<&[f64]> {
        let j = match self.index.get(name) {
            Some(&j) if self.columns.get(j).is_some_and(|c| c == name) => j,
            // the columns were changed after the index was made
            _ => self.columns.iter().position(|c| c == name)?,
        };
        self.data.get(j).map(Vec::as_slice)
    }

    /// The number of recorded rows (`data` is column-major: its length is
    /// the column count).
    pub fn rows(&self) -> usize {
        self.data.first().map_or(0, Vec::len)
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

#[cfg(test)]
mod tests {
    use super::*;

    /// `RunData::load`'s error for a folder holding only `trajectory.csv`
    /// with `text` (the trajectory is read and checked first).
    fn trajectory_error(name: &str, text: &str) -> String {
        let dir =
            std::env::temp_dir().join(format!("tsfuzzy-rundata-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join(TRAJECTORY), text).unwrap();
        let e = RunData::load(&dir).unwrap_err().to_string();
        let _ = std::fs::remove_dir_all(&dir);
        e
    }

    #[test]
    fn columns_are_found_by_name_as_a_search_finds_them() {
        let names = ["t", "z1", "h_1", "z1"].map(String::from).to_vec();
        let data = vec![vec![0.0], vec![1.0], vec![2.0], vec![3.0]];
        // a summary of any run will do: two steps of the paper's
        let mut sc = Scenario::paper();
        sc.simulation.duration = 2.0 * sc.simulation.step;
        let setup = tsfuzzy::Setup::new(&sc).unwrap();
        let summary = tsfuzzy::sim::run(&setup, &mut tsfuzzy::output::NullSink).unwrap();
        let mut run = RunData::new(PathBuf::new(), names, data, summary, sc);
        assert_eq!(run.col("h_1"), Some(&[2.0][..]));
        assert_eq!(
            run.col("z1"),
            Some(&[1.0][..]),
            "the first of a repeated name"
        );
        assert_eq!(run.col("h_2"), None);
        // columns renamed after the index was made: still found by name
        run.columns.swap(1, 2);
        run.data.swap(1, 2);
        assert_eq!(run.col("z1"), Some(&[1.0][..]));
        assert_eq!(run.col("h_1"), Some(&[2.0][..]));
    }

    /// A `scenario.toml` from another run (the inverted pendulum's, two
    /// states and nine rules, in the paper run's folder) is refused, with
    /// both counts; the run's own reads back.
    #[test]
    fn a_scenario_of_another_run_is_refused() {
        let dir = std::env::temp_dir().join(format!("tsfuzzy-rundata-mix-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let short = |mut s: Scenario| {
            s.simulation.duration = 0.05;
            s
        };
        let paper = short(Scenario::paper());
        let pendulum = short(
            Scenario::from_path(
                &Path::new(env!("CARGO_MANIFEST_DIR"))
                    .join("../../scenarios/inverted-pendulum.toml"),
            )
            .unwrap(),
        );
        for (name, s) in [("paper", &paper), ("pendulum", &pendulum)] {
            crate::run_to_dir(&tsfuzzy::Setup::new(s).unwrap(), &dir.join(name)).unwrap();
        }
        assert!(RunData::load(&dir.join("paper")).is_ok());
        std::fs::copy(
            dir.join("pendulum").join(SCENARIO),
            dir.join("paper").join(SCENARIO),
        )
        .unwrap();
        let e = RunData::load(&dir.join("paper")).unwrap_err().to_string();
        let _ = std::fs::remove_dir_all(&dir);
        assert!(
            e.contains("describes a run of 2 states and 9 rules, but trajectory.csv has 4 and 9"),
            "{e}"
        );
    }

    #[test]
    fn a_trajectory_no_run_writes_is_refused_by_what_is_wrong() {
        let e = trajectory_error("header", "t,z1\n");
        assert!(e.ends_with("has a header but no rows"), "{e}");
        let e = trajectory_error("no-t", "time,z1\n0,1\n");
        assert!(e.ends_with("has no `t` column"), "{e}");
        let e = trajectory_error("back", "t,z1\n0,1\n0.01,1\n0.005,1\n");
        assert!(
            e.ends_with("line 4: t = 0.005 does not come after the line before's t = 0.01"),
            "{e}"
        );
        let e = trajectory_error("same", "t,z1\n0,1\n0,1\n");
        assert!(e.contains("line 3: t = 0 does not come after"), "{e}");
        // rows in time order get past the trajectory to the summary
        let e = trajectory_error("good", "t,z1\n0,1\n0.01,1\n");
        assert!(e.contains("summary.json"), "{e}");
    }
}
