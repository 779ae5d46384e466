//! `tsfuzzy sweep merge`: shards' `sweep.csv` files merged into one, in run
//! order, streaming (flat memory), read with a CSV reader (quoted fields
//! with commas or newlines included), failing loudly on a mismatched,
//! missing or repeated shard, a row with the wrong number of fields, a run
//! duplicated or out of order, and on every run missing (each gap named
//! by its run numbers).

use super::exec::{field, lock_sweep_dir, Manifest};
use crate::outdir::Replace;
use crate::Error;
use std::fs;
use std::io::{BufReader, BufWriter, Write};
use std::path::{Path, PathBuf};

fn fail(path: &Path, msg: String) -> Error {
    Error::Io {
        path: path.display().to_string(),
        source: std::io::Error::other(msg),
    }
}

fn invalid(msg: String) -> Error {
    Error::sweep(msg)
}

struct Shard {
    path: PathBuf,
    rdr: csv::Reader<BufReader<fs::File>>,
    fields: usize,
    rec: csv::StringRecord,
    head: Option<u64>,
}

impl Shard {
    /// Reads the next row: its run index, after checking its field count
    /// and that it comes after the previous one.
    fn advance(&mut self) -> Result<(), Error> {
        let prev = self.head;
        self.head = match self.rdr.read_record(&mut self.rec) {
            Ok(false) => None,
            Err(e) => {
                let line = e.position().map_or(0, csv::Position::line);
                return Err(invalid(format!(
                    "{} line {line}: not readable as CSV: {e}",
                    self.path.display()
                )));
            }
            Ok(true) => {
                let line = self.rec.position().map_or(0, csv::Position::line);
                if self.rec.len() != self.fields {
                    return Err(invalid(format!(
                        "{} line {line}: {} fields where the header has {}; a shard killed while it wrote ends in such a row: resume it (tsfuzzy sweep FILE --shard K/N --out DIR --resume) and merge again",
                        self.path.display(),
                        self.rec.len(),
                        self.fields
                    )));
                }
                let idx = self.rec[0].parse::<u64>().map_err(|_| {
                    invalid(format!(
                        "{} line {line}: `{}` is not a run index",
                        self.path.display(),
                        &self.rec[0]
                    ))
                })?;
                match prev {
                    Some(p) if idx == p => {
                        return Err(invalid(format!(
                            "{} line {line}: run {idx} appears twice in this shard",
                            self.path.display()
                        )))
                    }
                    Some(p) if idx < p => {
                        return Err(invalid(format!(
                            "{} line {line}: run {idx} comes after run {p} (out of order)",
                            self.path.display()
                        )))
                    }
                    _ => {}
                }
                Some(idx)
            }
        };
        Ok(())
    }

    fn row(&self) -> String {
        self.rec.iter().map(field).collect::<Vec<_>>().join(",")
    }
}

/// Runs `from..=to` missing, as text.
fn range(from: u64, to: u64) -> String {
    if from == to {
        format!("run {from}")
    } else {
        format!("runs {from} to {to}")
    }
}

/// The folders' manifests, checked to be the shards of one sweep, each
/// once, and all of them.
fn check_shards(dirs: &[PathBuf]) -> Result<Vec<Manifest>, Error> {
    let mut manifests: Vec<Manifest> = Vec::new();
    for d in dirs {
        let p = d.join("sweep.json");
        // a folder that is not a sweep's is the user's input (exit 2),
        // not a file that failed
        if d.is_dir() && !p.exists() {
            return Err(invalid(format!(
                "{}: not a sweep shard's folder (it has no sweep.json): give the folders that `tsfuzzy sweep FILE --shard K/N --out DIR` wrote",
                d.display()
            )));
        }
        let m: Manifest = fs::read_to_string(&p)
            .map_err(|e| fail(&p, e.to_string()))
            .and_then(|t| serde_json::from_str(&t).map_err(|e| fail(&p, e.to_string())))?;
        if !m.complete {
            return Err(invalid(format!(
                "{}: this shard did not finish: resume it first (tsfuzzy sweep ... --resume)",
                p.display()
            )));
        }
        manifests.push(m);
    }
    let first = &manifests[0];
    for (d, m) in dirs.iter().zip(&manifests) {
        if m.fingerprint != first.fingerprint
            || m.total != first.total
            || m.axes != first.axes
            || m.shard[1] != first.shard[1]
        {
            return Err(invalid(format!(
                "{} belongs to another sweep than {}",
                d.display(),
                dirs[0].display()
            )));
        }
    }
    let n = first.shard[1];
    for (d, m) in dirs.iter().zip(&manifests) {
        // (more shards than runs is fine: the shards past the last run
        // hold none, as a job array wider than the sweep leaves them)
        if !(m.shard[1] >= 1 && m.shard[0] < m.shard[1]) {
            return Err(invalid(format!(
                "{}: its sweep.json names shard {}/{}, which is not a shard of {} runs",
                d.display(),
                m.shard[0],
                m.shard[1],
                first.total
            )));
        }
    }
    let mut given: Vec<Option<&Path>> = vec![None; n as usize];
    for (d, m) in dirs.iter().zip(&manifests) {
        let slot = &mut given[m.shard[0] as usize];
        if let Some(other) = slot {
            return Err(invalid(format!(
                "{} and {} are both shard {}/{n}",
                other.display(),
                d.display(),
                m.shard[0]
            )));
        }
        *slot = Some(d);
    }
    let missing: Vec<String> = (0..n)
        .filter(|&k| given[k as usize].is_none() && k < first.total)
        .map(|k| format!("{k}/{n}"))
        .collect();
    if !missing.is_empty() {
        return Err(invalid(format!(
            "shard{} {} of the sweep {} missing (shard k of {n} holds runs k, k + {n}, k + 2 x {n}, ...): give all {n} shard folders",
            if missing.len() == 1 { "" } else { "s" },
            missing.join(", "),
            if missing.len() == 1 { "is" } else { "are" },
        )));
    }
    Ok(manifests)
}

/// Merges the sweep folders `dirs` into `out/sweep.csv` (and
/// `out/sweep.json`); returns the number of rows. `out` is locked while it
/// is written; it may not be one of the shards, and without `force` it
/// may hold no sweep (with it, only a sweep's files are replaced).
pub fn merge(dirs: &[PathBuf], out: &Path, force: bool) -> Result<u64, Error> {
    if dirs.is_empty() {
        return Err(invalid("sweep merge: no shard folders given".into()));
    }
    if let Some(d) = dirs.iter().find(|d| crate::outdir::same_file(d, out)) {
        return Err(invalid(format!(
            "--out: {} is one of the shards being merged; merge into another folder",
            d.display()
        )));
    }
    let manifests = check_shards(dirs)?;
    let first = &manifests[0];
    let mut header: Option<Vec<String>> = None;
    let mut shards = Vec::new();
    for d in dirs {
        let p = d.join("sweep.csv");
        let f = fs::File::open(&p).map_err(|e| fail(&p, e.to_string()))?;
        let mut rdr = csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .from_reader(BufReader::new(f));
        let mut rec = csv::StringRecord::new();
        if !rdr
            .read_record(&mut rec)
            .map_err(|e| invalid(format!("{}: {e}", p.display())))?
        {
            return Err(invalid(format!("{}: empty file", p.display())));
        }
        let h: Vec<String> = rec.iter().map(String::from).collect();
        match &header {
            None => header = Some(h.clone()),
            Some(h0) if *h0 != h => {
                return Err(invalid(format!(
                    "{}: its columns differ from the first shard's{}",
                    p.display(),
                    super::column_difference(h0, &h)
                )))
            }
            Some(_) => {}
        }
        let mut s = Shard {
            path: p,
            rdr,
            fields: h.len(),
            rec,
            head: None,
        };
        s.advance()?;
        shards.push(s);
    }
    let mut dir = lock_sweep_dir(out)?;
    let replace = if force {
        Replace::Own
    } else {
        Replace::Nothing
    };
    dir.claim(&super::exec::SWEEP_FILES, "sweep", replace)?;
    let tmp = dir.temporary("sweep.csv");
    let mut w = BufWriter::new(fs::File::create(&tmp).map_err(|e| fail(&tmp, e.to_string()))?);
    let result = (|| -> Result<u64, Error> {
        let wr = |w: &mut BufWriter<fs::File>, s: &str| {
            writeln!(w, "{s}").map_err(|e| fail(&tmp, e.to_string()))
        };
        wr(&mut w, &header.clone().unwrap_or_default().join(","))?;
        let mut expected = 0u64;
        let mut rows = 0u64;
        let mut gaps: Vec<String> = Vec::new();
        let mut gap_count = 0usize;
        while let Some(pos) = shards
            .iter()
            .enumerate()
            .filter_map(|(k, s)| s.head.map(|i| (i, k)))
            .min()
            .map(|(_, k)| k)
        {
            let idx = shards[pos].head.unwrap_or_default();
            if let Some(other) = shards
                .iter()
                .enumerate()
                .find(|(k, s)| *k != pos && s.head == Some(idx))
            {
                return Err(invalid(format!(
                    "run {idx} appears in more than one shard ({} and {})",
                    shards[pos].path.display(),
                    other.1.path.display()
                )));
            }
            if idx >= first.total {
                return Err(invalid(format!(
                    "{}: run {idx} is beyond the sweep's {} runs",
                    shards[pos].path.display(),
                    first.total
                )));
            }
            if idx > expected {
                gap_count += 1;
                if gaps.len() < 20 {
                    gaps.push(range(expected, idx - 1));
                }
            }
            wr(&mut w, &shards[pos].row())?;
            rows += 1;
            expected = idx + 1;
            shards[pos].advance()?;
        }
        if expected < first.total {
            gap_count += 1;
            if gaps.len() < 20 {
                gaps.push(range(expected, first.total - 1));
            }
        }
        if gap_count > 0 {
            let more = gap_count - gaps.len();
            return Err(invalid(format!(
                "missing from every shard: {}{}",
                gaps.join(", "),
                if more > 0 {
                    format!(", and {more} more gaps")
                } else {
                    String::new()
                }
            )));
        }
        w.flush().map_err(|e| fail(&tmp, e.to_string()))?;
        Ok(rows)
    })();
    drop(w);
    let rows = match result {
        Ok(r) => r,
        Err(e) => {
            let _ = fs::remove_file(&tmp);
            return Err(e);
        }
    };
    dir.record("sweep", &["sweep.csv", "sweep.json"])?;
    fs::rename(&tmp, out.join("sweep.csv")).map_err(|e| fail(out, e.to_string()))?;
    let m = Manifest {
        shard: [0, 1],
        complete: true,
        ..first.clone()
    };
    dir.write(
        "sweep.json",
        (serde_json::to_string_pretty(&m).unwrap_or_default() + "\n").as_bytes(),
    )?;
    if cfg!(feature = "parquet") {
        dir.record("sweep", &["sweep.parquet"])?;
    }
    super::write_parquet_if_enabled(out).map_err(|e| fail(out, e))?;
    Ok(rows)
}
