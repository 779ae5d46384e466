//! An output folder held by one writer (`docs/format.md`, "Files tsfuzzy
//! writes"):
//!
//! - an exclusive advisory lock on `DIR/.tsfuzzy.lock` for the writer's
//!   whole life, so that a second writer into the same folder (another
//!   `run`, a `sweep --resume` of a sweep still running) stops at once with
//!   "DIR is in use by process PID" instead of mixing its files with the
//!   first one's;
//! - temporary names unique to the process (`.NAME.PID.partial`), renamed
//!   into place;
//! - a manifest, `DIR/.tsfuzzy-manifest.json`, naming each file or folder
//!   in `DIR` that tsfuzzy wrote and which command wrote it. A command
//!   never replaces or deletes a name the manifest does not give to it: a
//!   user's `scenario.toml` or a folder of other results stays as it was,
//!   `--force` or not.

mod lock;

use crate::Error;
pub use lock::not_in_use;
use lock::{open_lock, same_inode};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fs::{self, File};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

/// The lock file's name.
pub const LOCK: &str = ".tsfuzzy.lock";
/// The manifest's name.
pub const MANIFEST: &str = ".tsfuzzy-manifest.json";

/// What the manifest holds: each name in the folder that tsfuzzy wrote,
/// with the command that wrote it (`run`, `sweep`, `compare`, `plot`, ...).
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Manifest {
    /// Name (inside the folder) to command.
    pub written: BTreeMap<String, String>,
}

/// A folder this process writes into, locked for the value's life.
#[derive(Debug)]
pub struct OutDir {
    dir: PathBuf,
    // held for the value's life: the lock goes with the file
    lock: File,
    manifest: Manifest,
    // what [`OutDir::lock`] made that was not there: removed again on drop
    // when the command recorded nothing (a refusal leaves the folder as
    // it found it)
    made_lock: bool,
    made_dir: bool,
}

/// How a command may treat a name that is already in the folder.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Replace {
    /// Never (without `--force`): any existing name is refused.
    Nothing,
    /// Only names a previous run of the same command wrote (`--force`, and
    /// derived outputs such as figures that are drawn again).
    Own,
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> Error + '_ {
    move |e| Error::io(path, e)
}

impl OutDir {
    /// Creates `dir` (and parents) and takes its lock; fails with
    /// [`Error::Busy`] when another process holds it. Stale temporary files
    /// of killed writers (`.*.partial`) are removed: holding the lock, no
    /// other writer can be using them.
    pub fn lock(dir: &Path) -> Result<OutDir, Error> {
        if let Some(file) = dir
            .ancestors()
            .find(|a| fs::metadata(a).is_ok_and(|m| !m.is_dir()))
        {
            return Err(Error::Exists {
                path: file.display().to_string(),
                why: format!(
                    "is a file, not a folder, so {} cannot be written; it is left as it is: choose another output folder",
                    dir.display()
                ),
            });
        }
        // the folder itself when this call makes it (only it: its parents
        // may be shared, as a sweep's runs/ is by the runs it writes)
        let made_dir = fs::symlink_metadata(dir).is_err();
        let lock_path = dir.join(LOCK);
        let mut tries = 0;
        let (mut file, made_lock) = loop {
            tries += 1;
            fs::create_dir_all(dir).map_err(io(dir))?;
            match open_lock(dir, &lock_path) {
                // a holder that found nothing to write removes the lock
                // file it made (on drop) while still holding it: a lock
                // taken on that unlinked file locks nothing, so take the
                // new one
                Ok((file, made)) if same_inode(&file, &lock_path) => break (file, made),
                Ok(_) => {}
                // removed, with its folder, between our steps: again
                Err(Error::Io { ref source, .. })
                    if source.kind() == std::io::ErrorKind::NotFound => {}
                Err(e) => return Err(e),
            }
            if tries == 100 {
                return Err(Error::io(
                    &lock_path,
                    std::io::Error::other(
                        "the lock file kept being replaced while it was taken (100 tries)",
                    ),
                ));
            }
        };
        // a user's file of that name is not tsfuzzy's: a process id, or
        // empty (read as bytes: a file that is not UTF-8 is not ours either)
        let mut previous = Vec::new();
        let read = (&mut file).take(65).read_to_end(&mut previous);
        if read.is_err()
            || previous.len() > 64
            || !previous.trim_ascii().iter().all(u8::is_ascii_digit)
        {
            return Err(Error::Exists {
                path: lock_path.display().to_string(),
                why: "holds something other than a process id, so it is not tsfuzzy's lock file; it is left as it is: move it away or use another --out".into(),
            });
        }
        // the holder's process id, for the message a second writer gets
        let pid = std::process::id().to_string();
        file.set_len(0)
            .and_then(|()| file.seek(SeekFrom::Start(0)))
            .and_then(|_| file.write_all(pid.as_bytes()))
            .map_err(io(&lock_path))?;
        remove_stale_partials(dir);
        let manifest = read_manifest(dir)?;
        Ok(OutDir {
            dir: dir.to_path_buf(),
            lock: file,
            manifest,
            made_lock,
            made_dir,
        })
    }

    /// The folder.
    pub fn path(&self) -> &Path {
        &self.dir
    }

    /// The command that wrote `name`, if tsfuzzy wrote it.
    pub fn written_by(&self, name: &str) -> Option<&str> {
        self.manifest.written.get(name).map(String::as_str)
    }

    /// Counts `name` as written by `command` when the manifest does not
    /// say (a folder written before manifests existed, recognised by the
    /// caller from its contents).
    pub fn adopt(&mut self, name: &str, command: &str) {
        if self.dir.join(name).exists() {
            self.manifest
                .written
                .entry(name.to_string())
                .or_insert_with(|| command.to_string());
        }
    }

    /// Checks that `command` may write every name of `names`: each is
    /// absent, or (with [`Replace::Own`]) was written by `command`. The
    /// error names the first file that may not be replaced and why.
    pub fn claim<S: AsRef<str>>(
        &self,
        names: &[S],
        command: &str,
        replace: Replace,
    ) -> Result<(), Error> {
        for name in names {
            let name = name.as_ref();
            if let Some(e) = refusal(&self.dir, name, self.written_by(name), command, replace) {
                return Err(e);
            }
        }
        Ok(())
    }

    /// A temporary name for `name`, unique to this process.
    pub fn temporary(&self, name: &str) -> PathBuf {
        temporary(&self.dir, name)
    }

    /// Records `names` as written by `command` (the manifest is rewritten
    /// through a temporary name).
    pub fn record<S: AsRef<str>>(&mut self, command: &str, names: &[S]) -> Result<(), Error> {
        for n in names {
            self.manifest
                .written
                .insert(n.as_ref().to_string(), command.to_string());
        }
        self.save()
    }

    /// Forgets `names` (after the command removed them).
    pub fn forget<S: AsRef<str>>(&mut self, names: &[S]) -> Result<(), Error> {
        if names.is_empty() {
            return Ok(());
        }
        for n in names {
            self.manifest.written.remove(n.as_ref());
        }
        self.save()
    }

    fn save(&self) -> Result<(), Error> {
        let path = self.dir.join(MANIFEST);
        let text = serde_json::to_string_pretty(&self.manifest).unwrap_or_default() + "\n";
        write_replacing(&self.dir, MANIFEST, text.as_bytes()).map_err(io(&path))
    }

    /// Writes `bytes` to `name` through a temporary name renamed into
    /// place (the caller has claimed `name`).
    pub fn write(&self, name: &str, bytes: &[u8]) -> Result<(), Error> {
        write_replacing(&self.dir, name, bytes).map_err(io(&self.dir.join(name)))
    }
}

impl Drop for OutDir {
    /// A command that recorded nothing here (it was refused, or failed
    /// before its first file) takes away the lock file and the folder it
    /// made, so that a refusal leaves a user's folder as it was. Parent
    /// folders it made stay (`--out new/a/b` leaves `new/a`): others may
    /// share them, as the runs of a sweep share its `runs/`.
    fn drop(&mut self) {
        if self.made_lock && fs::symlink_metadata(self.dir.join(MANIFEST)).is_err() {
            // still held: a writer that opened it meanwhile sees, once it
            // has the lock, that the name no longer leads to its file
            let _ = self.lock.set_len(0);
            let _ = fs::remove_file(self.dir.join(LOCK));
            if self.made_dir {
                // only if empty
                let _ = fs::remove_dir(&self.dir);
            }
        }
    }
}

/// Why `command` may not write `name` in `dir` (`writer`: who the manifest
/// says wrote it), or `None` where it may: the answer of
/// [`OutDir::claim`] for one name.
fn refusal(
    dir: &Path,
    name: &str,
    writer: Option<&str>,
    command: &str,
    replace: Replace,
) -> Option<Error> {
    // `report` writes into the run folder it reads: it has no --out
    let elsewhere = if command == "report" {
        "move it away, or copy the run folder and report on the copy"
    } else {
        "use another --out"
    };
    let path = dir.join(name);
    fs::symlink_metadata(&path).ok()?;
    let why = match (writer, replace) {
        (Some(c), Replace::Own) if c == command => return None,
        (Some(c), Replace::Nothing) if c == command => format!(
            "already holds the output of an earlier `tsfuzzy {command}`; pass --force to replace it or --out to write elsewhere"
        ),
        (Some(c), _) => format!(
            "was written by `tsfuzzy {c}`, not `tsfuzzy {command}`; it is left as it is: {elsewhere}"
        ),
        (None, _) => format!(
            "exists and was not written by tsfuzzy; it is left as it is: {}",
            if command == "report" {
                elsewhere.to_string()
            } else {
                format!("move it away or {elsewhere}")
            }
        ),
    };
    Some(Error::Exists {
        path: path.display().to_string(),
        why,
    })
}

/// What `command` will refuse in `dir` once it writes there, asked before
/// a long job whose last part writes into it (`run --plot` draws into
/// `figures/` after the run, `compare --report` writes each variant's
/// `report.html` after the runs): each entry of `dir` whose name `writes`
/// picks must be one `command` wrote (it is replaced, as it would be
/// then). Takes no lock and creates nothing; a folder that is not there
/// yet passes, and a file where the folder should be is refused.
pub fn precheck(dir: &Path, command: &str, writes: impl Fn(&str) -> bool) -> Result<(), Error> {
    let Ok(meta) = fs::metadata(dir) else {
        return Ok(());
    };
    if !meta.is_dir() {
        return Err(Error::Exists {
            path: dir.display().to_string(),
            why: format!("is a file, not a folder, so `tsfuzzy {command}` cannot write there; it is left as it is: move it away"),
        });
    }
    not_in_use(dir)?;
    let manifest = read_manifest(dir)?;
    let entries = fs::read_dir(dir).map_err(io(dir))?;
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        if writes(&name) {
            let writer = manifest.written.get(&name).map(String::as_str);
            if let Some(e) = refusal(dir, &name, writer, command, Replace::Own) {
                return Err(e);
            }
        }
    }
    Ok(())
}

/// `DIR/.NAME.PID.partial`.
pub fn temporary(dir: &Path, name: &str) -> PathBuf {
    dir.join(format!(".{name}.{}.partial", std::process::id()))
}

fn write_replacing(dir: &Path, name: &str, bytes: &[u8]) -> std::io::Result<()> {
    let tmp = temporary(dir, name);
    let r = fs::write(&tmp, bytes).and_then(|()| fs::rename(&tmp, dir.join(name)));
    if r.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    r
}

fn read_manifest(dir: &Path) -> Result<Manifest, Error> {
    let path = dir.join(MANIFEST);
    match fs::read_to_string(&path) {
        Ok(text) => serde_json::from_str(&text).map_err(|e| Error::Exists {
            path: path.display().to_string(),
            why: format!("cannot be read ({e}); tsfuzzy will not write into this folder until it is fixed or removed"),
        }),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(Manifest::default()),
        Err(e) => Err(Error::io(&path, e)),
    }
}

/// Names that earlier versions wrote as `.NAME.partial` (without a PID).
const OLD_PARTIALS: [&str; 6] = [
    "trajectory.csv",
    "summary.json",
    "scenario.toml",
    "sweep.csv",
    "sweep.json",
    "compare.csv",
];

/// Whether `name` is a temporary name of tsfuzzy's: `.NAME.PID.partial`,
/// or an earlier version's `.NAME.partial` for one of its own files.
fn is_our_partial(name: &str) -> bool {
    if temporary_base(name, ".partial").is_some() {
        return true;
    }
    name.strip_prefix('.')
        .and_then(|n| n.strip_suffix(".partial"))
        .is_some_and(|inner| OLD_PARTIALS.contains(&inner))
}

/// `BASE` of a file named `.BASE.PID{suffix}`, tsfuzzy's form for the
/// files a writer keeps beside the one it writes (`.partial`, `.aside`);
/// `None` for any other name.
pub(crate) fn temporary_base<'a>(name: &'a str, suffix: &str) -> Option<&'a str> {
    let inner = name.strip_prefix('.')?.strip_suffix(suffix)?;
    let (base, pid) = inner.rsplit_once('.')?;
    (!base.is_empty() && !pid.is_empty() && pid.bytes().all(|b| b.is_ascii_digit())).then_some(base)
}

/// Removes tsfuzzy's temporary files ([`is_our_partial`], regular files
/// only): holding the lock, no other writer can be using them.
fn remove_stale_partials(dir: &Path) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let name = e.file_name();
        let Some(name) = name.to_str() else { continue };
        if is_our_partial(name) && e.file_type().is_ok_and(|t| t.is_file()) {
            let _ = fs::remove_file(e.path());
        }
    }
}

/// Removes what `command` wrote into `dir` as its manifest says, and the
/// folder's lock and manifest when nothing else is left, then the folder
/// itself if it is empty; a file of anyone else's (a figure a later `plot`
/// drew, a user's note) stays, and so does its folder. Returns whether the
/// folder is gone.
pub fn remove_written(dir: &Path, command: &str) -> Result<bool, Error> {
    if !dir.is_dir() {
        return Ok(true);
    }
    // a folder with neither a manifest nor a lock holds nothing tsfuzzy
    // wrote: it is not even locked (that would leave a lock file in a
    // user's folder); one a killed writer left (a lock and its .partial
    // files, no manifest yet) is cleared as before
    if fs::symlink_metadata(dir.join(MANIFEST)).is_err()
        && fs::symlink_metadata(dir.join(LOCK)).is_err()
    {
        return Ok(false);
    }
    let out = OutDir::lock(dir)?;
    let mine: Vec<String> = out
        .manifest
        .written
        .iter()
        .filter(|(_, c)| *c == command)
        .map(|(n, _)| n.clone())
        .collect();
    for name in &mine {
        let p = dir.join(name);
        let r = match fs::symlink_metadata(&p) {
            Ok(m) if m.is_dir() => fs::remove_dir_all(&p),
            Ok(_) => fs::remove_file(&p),
            Err(_) => Ok(()),
        };
        r.map_err(|e| Error::io(&p, e))?;
    }
    let mut out = out;
    out.forget(&mine)?;
    let others = fs::read_dir(dir)
        .map_err(|e| Error::io(dir, e))?
        .flatten()
        .any(|e| {
            let n = e.file_name();
            n != LOCK && n != MANIFEST
        });
    if others || !out.manifest.written.is_empty() {
        return Ok(false);
    }
    // removed while still held (as on drop): a writer that took the lock
    // file meanwhile finds its name gone once it has the lock, and retakes
    let _ = fs::remove_file(dir.join(MANIFEST));
    let _ = fs::remove_file(dir.join(LOCK));
    // gone already: the drop must not remove a lock file that another
    // writer has made since
    out.made_lock = false;
    drop(out);
    Ok(fs::remove_dir(dir).is_ok())
}

/// Whether `a` and `b` name the same existing file (hard links and
/// symbolic links included).
pub fn same_file(a: &Path, b: &Path) -> bool {
    match (fs::canonicalize(a), fs::canonicalize(b)) {
        (Ok(x), Ok(y)) if x == y => return true,
        (Ok(_), Ok(_)) => {}
        _ => return false,
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if let (Ok(x), Ok(y)) = (fs::metadata(a), fs::metadata(b)) {
            return x.dev() == y.dev() && x.ino() == y.ino();
        }
    }
    false
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tmp(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("tsfuzzy-outdir-{name}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        d
    }

    #[test]
    fn a_second_lock_is_refused_with_the_holders_pid() {
        let d = tmp("busy");
        let first = OutDir::lock(&d).unwrap();
        let e = OutDir::lock(&d).unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.contains(&format!("in use by process {}", std::process::id())),
            "{msg}"
        );
        assert!(e.is_invalid_input());
        drop(first);
        OutDir::lock(&d).expect("free again once the first holder is gone");
        let _ = fs::remove_dir_all(&d);
    }

    #[test]
    fn claims_follow_the_manifest() {
        let d = tmp("claim");
        let mut o = OutDir::lock(&d).unwrap();
        fs::write(d.join("mine.txt"), "user's").unwrap();
        o.claim(&["new.csv"], "run", Replace::Nothing).unwrap();
        let e = o.claim(&["mine.txt"], "run", Replace::Own).unwrap_err();
        assert!(e.to_string().contains("not written by tsfuzzy"), "{e}");
        o.write("out.csv", b"1\n").unwrap();
        o.record("run", &["out.csv"]).unwrap();
        // another command's file, and the same command's without --force
        let e = o.claim(&["out.csv"], "sweep", Replace::Own).unwrap_err();
        assert!(e.to_string().contains("written by `tsfuzzy run`"), "{e}");
        let e = o.claim(&["out.csv"], "run", Replace::Nothing).unwrap_err();
        assert!(e.to_string().contains("--force"), "{e}");
        o.claim(&["out.csv"], "run", Replace::Own).unwrap();
        drop(o);
        // the manifest survives the process's hold
        let o = OutDir::lock(&d).unwrap();
        assert_eq!(o.written_by("out.csv"), Some("run"));
        assert_eq!(o.written_by("mine.txt"), None);
        assert_eq!(fs::read_to_string(d.join("mine.txt")).unwrap(), "user's");
        let _ = fs::remove_dir_all(&d);
    }

    #[test]
    fn a_file_where_the_folder_goes_is_named_and_left_alone() {
        let d = tmp("file");
        fs::create_dir_all(&d).unwrap();
        let file = d.join("results");
        fs::write(&file, "a user's").unwrap();
        for dir in [file.clone(), file.join("run1")] {
            let e = OutDir::lock(&dir).unwrap_err();
            let msg = e.to_string();
            assert!(
                msg.starts_with(&format!("{} is a file, not a folder", file.display()))
                    && msg.contains("choose another output folder"),
                "{msg}"
            );
            assert!(e.is_invalid_input());
        }
        assert_eq!(fs::read_to_string(&file).unwrap(), "a user's");
        // `report` has no --out to suggest
        let o = OutDir::lock(&d.join("run")).unwrap();
        fs::write(d.join("run/report.html"), "a user's").unwrap();
        let e = o
            .claim(&["report.html"], "report", Replace::Own)
            .unwrap_err();
        assert!(
            e.to_string()
                .ends_with("move it away, or copy the run folder and report on the copy"),
            "{e}"
        );
        let _ = fs::remove_dir_all(&d);
    }

    #[test]
    fn a_holder_that_wrote_nothing_leaves_the_folder_as_it_was() {
        let d = tmp("nothing");
        fs::create_dir_all(&d).unwrap();
        // the folder it made goes again; its parents, which others may
        // share (a sweep's runs/), stay
        drop(OutDir::lock(&d.join("a/b")).unwrap());
        assert!(d.join("a").is_dir() && !d.join("a/b").exists());
        // a user's folder: no lock file left beside the user's file
        fs::write(d.join("notes.txt"), "a user's").unwrap();
        drop(OutDir::lock(&d).unwrap());
        assert!(!d.join(LOCK).exists());
        assert_eq!(fs::read_to_string(d.join("notes.txt")).unwrap(), "a user's");
        // a folder it made but something else wrote into stays
        let o = OutDir::lock(&d.join("c")).unwrap();
        fs::write(d.join("c/other.txt"), "x").unwrap();
        drop(o);
        assert!(d.join("c/other.txt").is_file() && !d.join("c").join(LOCK).exists());
        // once it records a file, the lock and manifest stay
        let mut o = OutDir::lock(&d).unwrap();
        o.write("out.csv", b"1\n").unwrap();
        o.record("run", &["out.csv"]).unwrap();
        drop(o);
        assert!(d.join(LOCK).is_file() && d.join(MANIFEST).is_file());
        // and a lock file that was there before is not removed
        let e = d.join("e");
        fs::create_dir_all(&e).unwrap();
        fs::write(e.join(LOCK), "").unwrap();
        drop(OutDir::lock(&e).unwrap());
        assert!(e.join(LOCK).is_file());
        let _ = fs::remove_dir_all(&d);
    }

    #[test]
    fn a_users_file_named_like_the_lock_is_not_overwritten() {
        let d = tmp("userlock");
        fs::create_dir_all(&d).unwrap();
        // text, and bytes that are not UTF-8 (which read as no text at all)
        for mine in [&b"my notes"[..], b"caf\xe9", b"12 34"] {
            fs::write(d.join(LOCK), mine).unwrap();
            let e = OutDir::lock(&d).unwrap_err();
            assert!(
                e.to_string().contains("is not tsfuzzy's lock file") && e.is_invalid_input(),
                "{e}"
            );
            assert_eq!(fs::read(d.join(LOCK)).unwrap(), mine);
        }
        // a lock with a (stale) process id in it is tsfuzzy's
        fs::write(d.join(LOCK), "12345").unwrap();
        drop(OutDir::lock(&d).unwrap());
        let _ = fs::remove_dir_all(&d);
    }

    #[test]
    fn stale_partials_go_and_nothing_else() {
        let d = tmp("stale");
        fs::create_dir_all(&d).unwrap();
        fs::write(d.join(".trajectory.csv.12345.partial"), "killed").unwrap();
        fs::write(d.join(".summary.json.partial"), "an older version's").unwrap();
        for mine in ["keep.partial", ".notes.partial", ".a.b12.partial"] {
            fs::write(d.join(mine), "a user's").unwrap();
        }
        let _o = OutDir::lock(&d).unwrap();
        assert!(!d.join(".trajectory.csv.12345.partial").exists());
        assert!(!d.join(".summary.json.partial").exists());
        for mine in ["keep.partial", ".notes.partial", ".a.b12.partial"] {
            assert!(d.join(mine).exists(), "{mine}");
        }
        let _ = fs::remove_dir_all(&d);
    }
}
