//! The one error type of the tools: each variant keeps its source, so a
//! caller can tell an invalid scenario (exit code 2 in the CLI) from a
//! file that cannot be written (exit code 1).

use std::io;

/// Why a tool failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The scenario is invalid, or the library's run failed.
    #[error(transparent)]
    Run(#[from] tsfuzzy::RunError),
    /// Reading or writing a file or folder failed.
    #[error("I/O error on {path}: {source}")]
    Io {
        /// The file or folder.
        path: String,
        /// The OS error.
        #[source]
        source: io::Error,
    },
    /// A run folder could not be read back.
    #[error(transparent)]
    RunData(#[from] crate::rundata::RunDataError),
    /// A figure could not be drawn or saved.
    #[error(transparent)]
    Plot(#[from] crate::plot::PlotError),
    /// The scenario uses a feature the export target lacks.
    #[error(transparent)]
    Export(#[from] crate::export::ExportError),
    /// Another process is writing into the folder (it holds the folder's
    /// lock, `docs/format.md`).
    #[error("{dir} is in use by {}; wait for it to finish or use another --out", .pid.map_or("another process".to_string(), |p| format!("process {p}")))]
    Busy {
        /// The folder.
        dir: String,
        /// The process holding the lock, when it could be read.
        pid: Option<u32>,
    },
    /// A file the command would replace or delete is not its own (or it
    /// is, but `--force` was not given).
    #[error("{path} {why}")]
    Exists {
        /// The file or folder.
        path: String,
        /// Why it is left alone, and what to do.
        why: String,
    },
    /// A sweep file, sweep folder or shard set is not usable (the user's
    /// input: exit code 2 in the CLI).
    #[error("{message}")]
    Sweep {
        /// What is wrong (naming the key or file).
        message: String,
    },
    /// A flag's value does not fit the data it is applied to (the user's
    /// input: exit code 2 in the CLI), such as a plot window past a run's
    /// end.
    #[error("{flag}: {message}")]
    Flag {
        /// The flag, as typed (`--from`).
        flag: String,
        /// What is wrong.
        message: String,
    },
}

impl From<tsfuzzy::ScenarioError> for Error {
    fn from(e: tsfuzzy::ScenarioError) -> Error {
        Error::Run(e.into())
    }
}

impl Error {
    /// An I/O error on `path`.
    pub fn io(path: &std::path::Path, source: io::Error) -> Error {
        Error::Io {
            path: path.display().to_string(),
            source,
        }
    }

    /// A sweep error with its message.
    pub fn sweep(message: impl Into<String>) -> Error {
        Error::Sweep {
            message: message.into(),
        }
    }

    /// Whether the error is the user's input (an invalid scenario, sweep
    /// or export request: exit code 2 in the CLI) rather than the
    /// machine's (exit code 1).
    pub fn is_invalid_input(&self) -> bool {
        match self {
            Error::Run(e) => e.is_invalid_scenario(),
            Error::Export(_)
            | Error::Busy { .. }
            | Error::Exists { .. }
            | Error::Sweep { .. }
            | Error::Flag { .. } => true,
            _ => false,
        }
    }
}
