//! `tsfuzzy sweep merge`: shards' `sweep.csv` files merged into one, in run
//! order, streaming (flat memory), failing loudly on a mismatched shard, a
//! duplicated run or a missing one.

use super::exec::Manifest;
use crate::Error;
use std::fs;
use std::io::{BufRead, BufReader, BufWriter, Lines, Write};
use std::path::{Path, PathBuf};

fn fail(path: &Path, msg: String) -> Error {
    Error::Io {
        path: path.display().to_string(),
        source: std::io::Error::other(msg),
    }
}

struct Shard {
    path: PathBuf,
    lines: Lines<BufReader<fs::File>>,
    head: Option<(u64, String)>,
}

impl Shard {
    fn advance(&mut self) -> Result<(), Error> {
        let prev = self.head.as_ref().map(|(i, _)| *i);
        self.head = match self.lines.next() {
            None => None,
            Some(line) => {
                let line = line.map_err(|e| fail(&self.path, e.to_string()))?;
                let idx = line
                    .split(',')
                    .next()
                    .and_then(|f| f.parse::<u64>().ok())
                    .ok_or_else(|| {
                        fail(&self.path, format!("a row without a run index: `{line}`"))
                    })?;
                if prev.is_some_and(|p| idx <= p) {
                    return Err(fail(
                        &self.path,
                        format!("run {idx} is out of order or duplicated"),
                    ));
                }
                Some((idx, line))
            }
        };
        Ok(())
    }
}

/// Merges the sweep folders `dirs` into `out/sweep.csv` (and
/// `out/sweep.json`); returns the number of rows.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<u64, Error> {
    if dirs.is_empty() {
        return Err(fail(out, "no shard folders given".into()));
    }
    let mut manifests = Vec::new();
    for d in dirs {
        let p = d.join("sweep.json");
        let m: Manifest = fs::read_to_string(&p)
            .map_err(|e| fail(&p, e.to_string()))
            .and_then(|t| serde_json::from_str(&t).map_err(|e| fail(&p, e.to_string())))?;
        if !m.complete {
            return Err(fail(
                &p,
                "this shard did not finish: resume it first (tsfuzzy sweep ... --resume)".into(),
            ));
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
            return Err(fail(
                d,
                format!("belongs to another sweep than {}", dirs[0].display()),
            ));
        }
    }
    let mut header: Option<String> = None;
    let mut shards = Vec::new();
    for d in dirs {
        let p = d.join("sweep.csv");
        let f = fs::File::open(&p).map_err(|e| fail(&p, e.to_string()))?;
        let mut lines = BufReader::new(f).lines();
        let h = lines
            .next()
            .transpose()
            .map_err(|e| fail(&p, e.to_string()))?
            .ok_or_else(|| fail(&p, "empty file".into()))?;
        match &header {
            None => header = Some(h),
            Some(h0) if *h0 != h => {
                return Err(fail(&p, "its columns differ from the first shard's".into()))
            }
            Some(_) => {}
        }
        let mut s = Shard {
            path: p,
            lines,
            head: None,
        };
        s.advance()?;
        shards.push(s);
    }
    fs::create_dir_all(out).map_err(|e| fail(out, e.to_string()))?;
    let tmp = out.join(".sweep.csv.partial");
    let mut w = BufWriter::new(fs::File::create(&tmp).map_err(|e| fail(&tmp, e.to_string()))?);
    let wr = |w: &mut BufWriter<fs::File>, s: &str| {
        writeln!(w, "{s}").map_err(|e| fail(&tmp, e.to_string()))
    };
    wr(&mut w, header.as_deref().unwrap_or(""))?;
    let mut expected = 0u64;
    while let Some(pos) = shards
        .iter()
        .enumerate()
        .filter_map(|(k, s)| s.head.as_ref().map(|(i, _)| (*i, k)))
        .min()
        .map(|(_, k)| k)
    {
        let (idx, line) = shards[pos].head.take().unwrap_or_default();
        if shards
            .iter()
            .any(|s| s.head.as_ref().is_some_and(|(i, _)| *i == idx))
        {
            let _ = fs::remove_file(&tmp);
            return Err(fail(
                out,
                format!("run {idx} appears in more than one shard"),
            ));
        }
        if idx != expected {
            let _ = fs::remove_file(&tmp);
            return Err(fail(
                out,
                format!(
                    "runs {expected} to {} are missing from every shard",
                    idx - 1
                ),
            ));
        }
        wr(&mut w, &line)?;
        expected += 1;
        shards[pos].advance()?;
    }
    if expected != first.total {
        let _ = fs::remove_file(&tmp);
        return Err(fail(
            out,
            format!(
                "runs {expected} to {} are missing from every shard",
                first.total - 1
            ),
        ));
    }
    w.flush().map_err(|e| fail(&tmp, e.to_string()))?;
    drop(w);
    fs::rename(&tmp, out.join("sweep.csv")).map_err(|e| fail(out, e.to_string()))?;
    let m = Manifest {
        shard: [0, 1],
        complete: true,
        ..first.clone()
    };
    fs::write(
        out.join("sweep.json"),
        serde_json::to_string_pretty(&m).unwrap_or_default() + "\n",
    )
    .map_err(|e| fail(out, e.to_string()))?;
    super::write_parquet_if_enabled(out).map_err(|e| fail(out, e))?;
    Ok(expected)
}
