//! `tsfuzzy model export | import | identify`: T-S models out as MATLAB
//! `.fis` or fuzzylite FLL, in from them, and identified from data
//! (`docs/models.md`).

use super::write_file;
use crate::args::{ConsequentKind, IdentifyMethod, ModelAt, ModelCommand, ModelFormat};
use crate::exit::{Done, Failure};
use std::path::Path;
use tsfuzzy::models::identify::Method;
use tsfuzzy_lab::models::{At, Format};

/// The first line of a scenario that `model import` or `identify` wrote.
const WRITTEN: &str = "# Written by `tsfuzzy model";

fn scenario_ours(text: &str) -> bool {
    text.starts_with(WRITTEN)
}

/// What ends the first line of an FLL written to `--out`, before the
/// checksum of the rest of the file.
const CHECKSUM: &str = "; checksum ";

/// FNV-1a of `text` ([`tsfuzzy_lab::sweep::fnv1a`]), in hex.
fn checksum(text: &str) -> String {
    format!("{:016x}", tsfuzzy_lab::sweep::fnv1a(text))
}

/// An FLL export with the checksum of its lines after the first at the
/// end of its first line (a comment), for [`model_ours`].
fn with_checksum(text: &str) -> String {
    let (first, rest) = text.split_once('\n').unwrap_or((text, ""));
    format!("{first}{CHECKSUM}{}\n{rest}", checksum(rest))
}

/// An earlier export, unchanged: an FLL whose first line is the export's
/// comment with the checksum of the rest, or a `.fis` that reads back and
/// writes out to the very same text. A file edited elsewhere is the
/// user's: a copy re-saved by MATLAB, an FLL with a coefficient tuned by
/// hand, and an FLL without a checksum (written to standard output, or by
/// an earlier version: a hand edit in tsfuzzy's own number form could not
/// be told from an export). A `.fis` holds no comment to carry a checksum,
/// so such an edit is not told from an export there.
fn model_ours(text: &str) -> bool {
    if text.starts_with(tsfuzzy::models::fll::EXPORT_COMMENT) {
        let (first, rest) = text.split_once('\n').unwrap_or((text, ""));
        return first
            .rsplit_once(CHECKSUM)
            .is_some_and(|(_, sum)| sum == checksum(rest));
    }
    tsfuzzy::models::TsModel::from_fis(text, &mut Vec::new()).is_ok_and(|m| m.to_fis() == text)
}

/// Refuses an `--out` that is the input itself.
fn not_the_input(out: &Path, input: &Path) -> Result<(), Failure> {
    if tsfuzzy_lab::outdir::same_file(out, input) {
        return Err(Failure::Invalid(format!(
            "--out: {} is the file being read; write the new one elsewhere",
            out.display()
        )));
    }
    Ok(())
}

/// Runs the command.
pub fn run(cmd: ModelCommand) -> Result<Done, Failure> {
    match cmd {
        ModelCommand::Export {
            source,
            format,
            at,
            out,
            force,
        } => {
            // `--out -` is standard output, as for most tools
            let out = out.filter(|o| *o != Path::new("-"));
            let by_ext = out.as_deref().and_then(|o| {
                match o.extension()?.to_str()?.to_lowercase().as_str() {
                    "fis" => Some(ModelFormat::Fis),
                    "fll" => Some(ModelFormat::Fll),
                    _ => None,
                }
            });
            let format = match (format, by_ext) {
                // a .fis holding FLL text (or the reverse) reads back as
                // neither: `model import` refused it at line 1
                (Some(f), Some(e)) if f != e => {
                    return Err(Failure::Invalid(format!(
                        "--format {}: --out {} ends in .{}; give the matching extension or leave --format out",
                        f.ext(),
                        out.as_deref().unwrap_or(Path::new("")).display(),
                        e.ext()
                    )))
                }
                (Some(f), _) | (None, Some(f)) => f,
                (None, None) => {
                    return Err(Failure::Invalid(
                        "--format: give fis or fll (or an --out ending in .fis or .fll)".into(),
                    ))
                }
            };
            let at = match at {
                ModelAt::Start => At::Start,
                ModelAt::End => At::End,
            };
            let f = match format {
                ModelFormat::Fis => Format::Fis,
                ModelFormat::Fll => Format::Fll,
            };
            let mut warnings = Vec::new();
            let text = tsfuzzy_lab::models::export_noting(&source, f, at, &mut warnings)?;
            for w in &warnings {
                crate::errln!("warning: {w}");
            }
            match out {
                None => crate::out!("{text}"),
                Some(out) => {
                    let text = match f {
                        Format::Fll => with_checksum(&text),
                        Format::Fis => text,
                    };
                    write_file(&out, &text, force, model_ours, "tsfuzzy model export")?;
                    crate::errln!("wrote {}", out.display());
                }
            }
            Ok(Done::Success)
        }
        ModelCommand::Import {
            file,
            scenario,
            out,
            force,
        } => {
            not_the_input(&out, &scenario)?;
            let (text, warnings) = tsfuzzy_lab::models::import(&file, &scenario)?;
            for w in &warnings {
                crate::errln!("warning: {}: {w}", file.display());
            }
            let header = format!(
                "{WRITTEN} import` from {} and {}\n",
                tsfuzzy::output::printable(&file.display().to_string()),
                tsfuzzy::output::printable(&scenario.display().to_string())
            );
            write_file(
                &out,
                &(header + &text),
                force,
                scenario_ours,
                "tsfuzzy model import or identify",
            )?;
            crate::errln!("wrote {}", out.display());
            Ok(Done::Success)
        }
        ModelCommand::Identify {
            data,
            scenario,
            out,
            method,
            consequents,
            u_column,
            force,
        } => {
            not_the_input(&out, &scenario)?;
            let method = match method {
                IdentifyMethod::Global => Method::Global,
                IdentifyMethod::Local => Method::Local,
            };
            let affine = consequents == ConsequentKind::Affine;
            let id =
                tsfuzzy_lab::models::identify_file(&data, &scenario, method, affine, &u_column)?;
            crate::out!("{}", tsfuzzy_lab::models::fit_report(&id, method));
            for w in &id.warnings {
                crate::errln!("warning: {w}");
            }
            let header = format!(
                "{WRITTEN} identify` from {} over the rule base of {}: RMS residual {}\n",
                tsfuzzy::output::printable(&data.display().to_string()),
                tsfuzzy::output::printable(&scenario.display().to_string()),
                tsfuzzy::output::readable(id.fit.rms)
            );
            write_file(
                &out,
                &(header + &id.scenario),
                force,
                scenario_ours,
                "tsfuzzy model import or identify",
            )?;
            crate::errln!("wrote {}", out.display());
            Ok(Done::Success)
        }
    }
}
