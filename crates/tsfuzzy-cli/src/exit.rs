//! The one place that turns a command's outcome into a message and an exit
//! code (`docs/format.md`): 0 done, 2 an invalid scenario or flag, 3 the
//! run diverged, 1 anything else (a file that cannot be read included).

use std::process::ExitCode;

/// Exit code 2: the scenario or a flag is invalid.
pub const EXIT_INVALID: u8 = 2;
/// Exit code 3: the run diverged.
pub const EXIT_DIVERGED: u8 = 3;

/// How a command that did its work ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Done {
    /// Everything asked for was done.
    Success,
    /// The run diverged; what it recorded is written.
    Diverged,
}

impl Done {
    /// `Diverged` when `diverged`, else `Success`.
    pub fn of_run(diverged: bool) -> Done {
        if diverged {
            Done::Diverged
        } else {
            Done::Success
        }
    }
}

/// Why a command failed.
#[derive(Debug)]
pub enum Failure {
    /// A flag, or what the command was asked, is invalid (exit 2).
    Invalid(String),
    /// The library or the tools failed: exit 2 for an invalid scenario,
    /// sweep or export request, 1 otherwise.
    Lab(tsfuzzy_lab::Error),
    /// Anything else (exit 1), with its message.
    Other(String),
    /// A failure after which the command still ends as a run does: the
    /// run is written (exit 3 when it diverged), but a later step failed
    /// (exit 1 otherwise).
    After(Done, String),
    /// The command has already said what is wrong (e.g. `check`'s report
    /// of an invalid scenario); only the exit code is left.
    Quiet(u8),
}

impl<E: Into<tsfuzzy_lab::Error>> From<E> for Failure {
    fn from(e: E) -> Failure {
        Failure::Lab(e.into())
    }
}

/// Prints the failure, if any, on stderr and returns the exit code.
pub fn exit_code(result: Result<Done, Failure>) -> ExitCode {
    match result {
        Ok(Done::Success) => ExitCode::SUCCESS,
        Ok(Done::Diverged) => ExitCode::from(EXIT_DIVERGED),
        Err(Failure::Invalid(m)) => {
            crate::errln!("error: {m}");
            ExitCode::from(EXIT_INVALID)
        }
        Err(Failure::Lab(e)) => {
            crate::errln!("error: {e}");
            if e.is_invalid_input() {
                ExitCode::from(EXIT_INVALID)
            } else {
                ExitCode::FAILURE
            }
        }
        Err(Failure::Other(m)) => {
            crate::errln!("error: {m}");
            ExitCode::FAILURE
        }
        Err(Failure::Quiet(code)) => ExitCode::from(code),
        Err(Failure::After(done, m)) => {
            crate::errln!("error: {m}");
            match done {
                Done::Diverged => ExitCode::from(EXIT_DIVERGED),
                Done::Success => ExitCode::FAILURE,
            }
        }
    }
}
