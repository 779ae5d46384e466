//! Reading back an existing `sweep.csv` for `--resume`: which rows are
//! whole and in the shard's order, and where a kill tore the last one.

use super::exec::io;
use crate::Error;
use std::fs;
use std::io::BufReader;
use std::path::Path;

/// What the complete part of an existing `sweep.csv` holds.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(super) struct Scanned {
    /// The last run index written.
    pub(super) last: Option<u64>,
    /// The byte length of the complete part.
    pub(super) good: u64,
    /// Rows that are invalid runs.
    pub(super) invalid: u64,
    /// Rows of runs that diverged.
    pub(super) diverged: u64,
}

/// Reads an existing `sweep.csv` with a CSV reader (quoted fields with
/// commas or newlines included): checks the header, then keeps the rows
/// that are whole, in the shard's order (`first`, `first + step`, ...),
/// with the header's number of fields and a consistent `diverged` and
/// `error`, and ending in a newline. The first row that is not is cut off
/// and run again if it is the last record (a kill tears only the last
/// line); with records after it the file was edited, and it is refused.
pub(super) fn scan_existing(
    path: &Path,
    head: &[String],
    first: u64,
    step: u64,
) -> Result<Scanned, Error> {
    let file = fs::File::open(path).map_err(io(path))?;
    let len = file.metadata().map_err(io(path))?.len();
    let mut rdr = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .from_reader(BufReader::new(file));
    let mut rec = csv::StringRecord::new();
    let header_ok = matches!(rdr.read_record(&mut rec), Ok(true))
        && rec.iter().eq(head.iter().map(String::as_str));
    if !header_ok {
        let old: Vec<String> = rec.iter().map(String::from).collect();
        return Err(Error::sweep(format!(
            "{}: its header is not this sweep's{}; use another --out or --force",
            path.display(),
            super::column_difference(&old, head)
        )));
    }
    let mut at = Scanned {
        good: rdr.position().byte(),
        ..Scanned::default()
    };
    let mut before = at;
    let (diverged_col, error_col) = (head.len() - 2, head.len() - 1);
    // the line of the first record that is not the next row, if one is
    let mut stopped_at: Option<u64> = None;
    while let Ok(true) = rdr.read_record(&mut rec) {
        let line = rec.position().map_or(0, |p| p.line());
        stopped_at = Some(line);
        if rec.len() != head.len() {
            break;
        }
        let expected = at.last.map_or(first, |l| l + step);
        if rec.get(0).and_then(|f| f.parse::<u64>().ok()) != Some(expected) {
            break;
        }
        let (div, err) = (&rec[diverged_col], &rec[error_col]);
        let next = match (div, err.is_empty()) {
            ("true", true) => Scanned {
                diverged: at.diverged + 1,
                ..at
            },
            ("false", true) => at,
            ("", false) => Scanned {
                invalid: at.invalid + 1,
                ..at
            },
            _ => break,
        };
        before = at;
        at = Scanned {
            last: Some(expected),
            good: rdr.position().byte(),
            ..next
        };
        stopped_at = None;
    }
    // a kill tears the last line only (rows are appended whole, the
    // newline last): a record that is not the next row, with another
    // record after it, means the file was changed, and cutting there
    // would drop the rows after it
    if let Some(line) = stopped_at {
        if matches!(rdr.read_record(&mut rec), Ok(true)) {
            return Err(Error::sweep(format!(
                "{}: line {line} is not the next row of this sweep, and rows follow it; \
                 a killed sweep tears only its last line, so the file was changed: restore it, or start again with --force",
                path.display()
            )));
        }
    }
    // a last row without its newline may be cut short: run it again
    if at.good == len && at.last.is_some() && !ends_with_newline(path, len)? {
        at = before;
    }
    Ok(at)
}

fn ends_with_newline(path: &Path, len: u64) -> Result<bool, Error> {
    use std::io::{Read, Seek, SeekFrom};
    if len == 0 {
        return Ok(false);
    }
    let mut f = fs::File::open(path).map_err(io(path))?;
    let mut b = [0u8];
    f.seek(SeekFrom::Start(len - 1))
        .and_then(|_| f.read_exact(&mut b))
        .map_err(io(path))?;
    Ok(b[0] == b'\n')
}
