//! One writer per run folder: an advisory lock on `<run>/.lock`, held while a process trains
//! into the folder. The operating system releases it when the process exits, however it exits
//! (Ctrl-C, a panic, SIGKILL), so a stale lock cannot outlive its holder. The file keeps the
//! holder's pid so that a refused second writer can say who holds the folder.

use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use anyhow::Result;

use crate::settings::{InputError, create_out};

/// Name of the lock file inside a run folder.
pub const LOCK_FILE: &str = ".lock";

/// The lock of one run folder; released when dropped (or when the process ends).
#[derive(Debug)]
pub struct RunLock {
    _file: File,
    folder: PathBuf,
}

impl RunLock {
    /// Creates `folder` if needed and takes its lock. A folder held by another process is an
    /// input error naming the folder and the holder's pid.
    pub fn acquire(folder: &Path) -> Result<Self> {
        create_out(folder)?;
        let path = folder.join(LOCK_FILE);
        let cannot =
            |e: std::io::Error| InputError(format!("{}: cannot lock: {e}", path.display()));
        let mut file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .map_err(cannot)?;
        match file.try_lock() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => {
                return Err(InputError(format!(
                    "{}: in use by another hmappo process ({}); wait for it to end or stop it",
                    folder.display(),
                    holder(&mut file)
                ))
                .into());
            }
            Err(TryLockError::Error(e)) => return Err(cannot(e).into()),
        }
        file.set_len(0).map_err(cannot)?;
        file.write_all(format!("{}\n", std::process::id()).as_bytes())
            .and_then(|()| file.flush())
            .map_err(cannot)?;
        Ok(Self {
            _file: file,
            folder: folder.to_path_buf(),
        })
    }

    /// The folder this lock holds.
    pub fn folder(&self) -> &Path {
        &self.folder
    }
}

/// "pid N" as the holder wrote it, or a note that it has not written it yet.
fn holder(file: &mut File) -> String {
    let mut text = String::new();
    let read = file
        .seek(SeekFrom::Start(0))
        .and_then(|_| file.read_to_string(&mut text));
    match (read, text.trim().parse::<u32>()) {
        (Ok(_), Ok(pid)) => format!("pid {pid}"),
        _ => "pid not yet written".to_owned(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_lock_on_the_same_folder_is_refused_until_the_first_is_dropped() {
        let dir = tempfile::tempdir().unwrap();
        let first = RunLock::acquire(dir.path()).unwrap();
        let e = RunLock::acquire(dir.path()).unwrap_err().to_string();
        assert!(e.contains(&dir.path().display().to_string()), "{e}");
        assert!(e.contains(&format!("pid {}", std::process::id())), "{e}");
        drop(first);
        let again = RunLock::acquire(dir.path()).unwrap();
        assert_eq!(again.folder(), dir.path());
    }
}
