//! `tsfuzzy check`: the validation and design report, as text or JSON.

use super::load;
use crate::args::Format;
use crate::exit::{Done, Failure};
use std::path::Path;
use tsfuzzy::ScenarioError;

/// Runs the command: exit 0 valid, 2 invalid, 1 unreadable.
///
/// With `--format json` an unreadable file still gets its report on stdout
/// (`valid: false`, the read error under the key `""`), so that a script
/// parsing the output always has JSON to parse; the exit code stays 1 and
/// the error is on stderr too.
pub fn run(scenario: Option<&Path>, format: Format) -> Result<Done, Failure> {
    let report = match load(scenario) {
        Ok(sc) => tsfuzzy_lab::check::Report::new(&sc),
        Err(e @ ScenarioError::Read { .. }) => {
            let message = e.to_string();
            if let Format::Json = format {
                let report = tsfuzzy_lab::check::Report::unparsed(e);
                if let Ok(j) = serde_json::to_string_pretty(&report) {
                    crate::outln!("{j}");
                }
            }
            return Err(Failure::Other(message));
        }
        Err(e) => tsfuzzy_lab::check::Report::unparsed(e),
    };
    match format {
        Format::Text => crate::out!("{report}"),
        Format::Json => match serde_json::to_string_pretty(&report) {
            Ok(j) => crate::outln!("{j}"),
            Err(e) => return Err(Failure::Other(e.to_string())),
        },
    }
    if report.valid {
        Ok(Done::Success)
    } else {
        // the report has said what is wrong
        Err(Failure::Quiet(crate::exit::EXIT_INVALID))
    }
}
