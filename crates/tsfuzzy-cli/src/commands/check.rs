//! `tsfuzzy check`: the validation and design report, as text or JSON.

use super::load;
use crate::args::Format;
use crate::exit::{Done, Failure};
use std::path::Path;
use tsfuzzy::ScenarioError;

/// Runs the command: exit 0 valid, 2 invalid, 1 unreadable.
pub fn run(scenario: Option<&Path>, format: Format) -> Result<Done, Failure> {
    let report = match load(scenario) {
        Ok(sc) => tsfuzzy_lab::check::Report::new(&sc),
        Err(e @ ScenarioError::Read { .. }) => return Err(Failure::Other(e.to_string())),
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
