//! # tsfuzzy
//!
//! The simulation library on top of [`tsfuzzy_core`]: the scenario
//! format, its validation into a runnable [`Setup`], plants and their
//! local models, expressions, references, the reference design, the RK4
//! closed loop with its row sinks and [`Summary`], and the metrics. The
//! scheme is described in `docs/scheme.md`, the files and columns in
//! `docs/format.md`.
//!
//! No plotting, thread pool, terminal or file output lives here: run
//! folders, figures, reports, comparisons and sweeps are in the
//! `tsfuzzy-lab` crate.
//!
//! ```no_run
//! use tsfuzzy::{output::MemorySink, run, Scenario, Setup};
//! let setup = Setup::new(&Scenario::paper()).expect("valid");
//! let mut rows = MemorySink::default();
//! let summary = run(&setup, &mut rows).expect("ran");
//! assert!(!summary.diverged);
//! ```
#![warn(missing_docs)]
#![deny(unsafe_code)]

pub mod controller_data;
pub mod design;
pub mod error;
pub mod expr;
pub mod metrics;
pub mod models;
pub mod noise;
pub mod output;
pub mod plant;
pub mod reference;
pub mod scenario;
pub mod setup;
pub mod sim;
pub mod summary;

pub use error::{Issue, RunError, ScenarioError};
pub use scenario::Scenario;
pub use setup::Setup;
pub use sim::run;
pub use summary::{MetricDef, Summary, METRICS};
pub use tsfuzzy_core as core;
