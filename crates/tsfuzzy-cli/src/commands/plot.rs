//! `tsfuzzy plot`: the figures of a run folder.

use crate::exit::{Done, Failure};
use std::path::Path;

/// Runs the command.
pub fn run(run_dir: &Path, out: Option<&Path>) -> Result<Done, Failure> {
    let out = out.map_or_else(|| run_dir.join("figures"), Path::to_path_buf);
    match tsfuzzy_lab::plot_run(run_dir, &out) {
        Ok(files) => {
            crate::outln!("drew {} figures into {}", files.len() / 2, out.display());
            Ok(Done::Success)
        }
        Err(e) => Err(Failure::Other(e.to_string())),
    }
}
