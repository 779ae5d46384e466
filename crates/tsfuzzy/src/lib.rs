//! # tsfuzzy
//!
//! The simulator on top of [`tsfuzzy_core`]: plants, local models, the
//! scenario format, RK4 closed-loop runs, metrics and outputs. The
//! contract is `shared/spec/scheme.md` (the scheme) and
//! `shared/spec/scenario-format.md` (files and columns).
//!
//! ```no_run
//! use tsfuzzy::{output::MemorySink, run, Scenario, Setup};
//! let setup = Setup::new(&Scenario::paper()).expect("valid");
//! let mut rows = MemorySink::default();
//! let summary = run(&setup, &mut rows).expect("ran");
//! assert!(!summary.diverged);
//! ```
#![warn(missing_docs)]
#![forbid(unsafe_code)]

pub mod check;
pub mod design;
pub mod error;
pub mod metrics;
pub mod output;
pub mod plant;
pub mod scenario;
pub mod setup;
pub mod sim;

pub use error::{Issue, RunError, ScenarioError};
pub use scenario::Scenario;
pub use setup::Setup;
pub use sim::{run, Summary};
pub use tsfuzzy_core as core;

use std::path::Path;

/// Runs `setup` and writes `trajectory.csv`, `summary.json` and
/// `scenario.toml` into `dir` through temporary names, renamed into place
/// at the end (a diverged run included). On an error the temporary files
/// are removed and whatever was in `dir` before is left as it was.
pub fn run_to_dir(setup: &Setup, dir: &Path) -> Result<Summary, RunError> {
    let out = output::RunDir::create(dir)?;
    let mut sink = match out.trajectory_sink() {
        Ok(s) => s,
        Err(e) => {
            out.abandon();
            return Err(e);
        }
    };
    let summary = match run(setup, &mut sink) {
        Ok(s) => s,
        Err(e) => {
            drop(sink);
            out.abandon();
            return Err(e);
        }
    };
    drop(sink);
    let toml = setup.scenario.to_toml();
    match out.commit(&summary, &toml) {
        Ok(()) => Ok(summary),
        Err(e) => Err(e),
    }
}
