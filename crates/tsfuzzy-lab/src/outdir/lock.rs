//! The folder's lock file, `DIR/.tsfuzzy.lock`: taken by one writer for
//! its life (an advisory `flock`), holding that writer's process id, and
//! asked (shared) by readers that must not read a folder being written.

use super::{io, LOCK};
use crate::Error;
use std::fs::{self, File, OpenOptions};
use std::io::Read;
use std::path::Path;

/// Opens (creating it where it is missing) and locks `DIR/.tsfuzzy.lock`;
/// says whether this call created it.
pub(super) fn open_lock(dir: &Path, lock_path: &Path) -> Result<(File, bool), Error> {
    if fs::symlink_metadata(lock_path).is_ok_and(|m| !m.is_file()) {
        return Err(Error::Exists {
            path: lock_path.display().to_string(),
            why: "is not a plain file (a link?); tsfuzzy will not write through it".into(),
        });
    }
    let (mut file, made) = match OpenOptions::new()
        .read(true)
        .write(true)
        .create_new(true)
        .open(lock_path)
    {
        Ok(f) => (f, true),
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => (
            OpenOptions::new()
                .read(true)
                .write(true)
                .open(lock_path)
                .map_err(io(lock_path))?,
            false,
        ),
        Err(e) => return Err(Error::io(lock_path, e)),
    };
    match file.try_lock() {
        Ok(()) => Ok((file, made)),
        Err(fs::TryLockError::WouldBlock) => Err(Error::Busy {
            dir: dir.display().to_string(),
            pid: holder(&mut file),
        }),
        Err(fs::TryLockError::Error(e)) => Err(Error::io(lock_path, e)),
    }
}

/// Whether `path` still names the file `file` has open.
#[cfg(unix)]
pub(super) fn same_inode(file: &File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (file.metadata(), fs::metadata(path)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

/// Whether `path` still names the file `file` has open. Off Unix there is
/// no inode to compare here, and a name that is still a file is taken for
/// the same one: a lock file removed and made again between another
/// writer's open and its lock goes unnoticed there.
#[cfg(not(unix))]
pub(super) fn same_inode(_file: &File, path: &Path) -> bool {
    path.is_file()
}

/// The process id the holder of a folder's lock wrote into it, when it
/// can be read.
pub(super) fn holder(lock: &mut File) -> Option<u32> {
    let mut text = String::new();
    lock.read_to_string(&mut text).ok()?;
    text.trim().parse().ok()
}

/// Refuses to read `dir` while another process writes it (holds its lock):
/// `plot`, `report` and `model export` of a run folder that a `run --force`
/// is still writing would read the run it is replacing, or call it
/// interrupted. A folder never locked, or one this process holds, reads.
pub fn not_in_use(dir: &Path) -> Result<(), Error> {
    let Ok(mut file) = File::open(dir.join(LOCK)) else {
        return Ok(());
    };
    match file.try_lock_shared() {
        Err(fs::TryLockError::WouldBlock) => {
            let pid = holder(&mut file);
            if pid == Some(std::process::id()) {
                return Ok(());
            }
            Err(Error::Busy {
                dir: dir.display().to_string(),
                pid,
            })
        }
        // unlocked at once (the file closes); an error tells nothing
        Ok(()) | Err(fs::TryLockError::Error(_)) => Ok(()),
    }
}
