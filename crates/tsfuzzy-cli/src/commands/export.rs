//! `tsfuzzy export`: a scenario's controller as Rust constants or a C
//! header, written through a temporary name.

use super::load;
use crate::args::Lang;
use crate::exit::{Done, Failure};
use std::path::Path;
use tsfuzzy::Setup;

/// Runs the command: exit 0 written, 2 invalid scenario or flag or a
/// feature the target lacks, 1 the output cannot be written.
pub fn run(
    scenario: Option<&Path>,
    lang: Lang,
    out: Option<&Path>,
    prefix: Option<&str>,
) -> Result<Done, Failure> {
    let setup = Setup::new(&load(scenario)?)?;
    if prefix.is_some() && lang != Lang::C {
        return Err(Failure::Invalid("--prefix: only used with --lang c".into()));
    }
    let text = match lang {
        Lang::Rust => tsfuzzy_lab::export::rust_module(&setup),
        Lang::C => {
            let prefix = prefix.map_or_else(
                || tsfuzzy_lab::export::c_prefix(&setup.scenario().name),
                String::from,
            );
            if prefix.is_empty()
                || !prefix
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '_')
                || prefix.starts_with(|c: char| c.is_ascii_digit())
            {
                return Err(Failure::Invalid(format!("--prefix: `{prefix}` is not a C identifier (letters, digits, _; not starting with a digit)")));
            }
            tsfuzzy_lab::export::c_header(&setup, &prefix)
        }
    }?;
    let Some(out) = out else {
        crate::out!("{text}");
        return Ok(Done::Success);
    };
    // a temporary name of our own next to the output, renamed into place
    let mut tmp_name = out.file_name().unwrap_or_default().to_os_string();
    tmp_name.push(format!(".{}.tsfuzzy-tmp", std::process::id()));
    let tmp = out.with_file_name(tmp_name);
    match std::fs::write(&tmp, &text).and_then(|()| std::fs::rename(&tmp, out)) {
        Ok(()) => {
            eprintln!("wrote {}", out.display());
            Ok(Done::Success)
        }
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(Failure::Other(format!("writing {}: {e}", out.display())))
        }
    }
}
