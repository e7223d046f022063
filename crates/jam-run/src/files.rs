//! File helpers: atomic writes, the run-directory lock, CSV of statics.

use std::fs::{self, File, OpenOptions};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::hooks;

/// Write `contents` to `path` atomically: a temporary file in the same
/// directory, flushed to disk, then renamed over `path`. A failure leaves
/// the previous file as it was.
pub fn write_atomic(
    path: &Path,
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), String> {
    let tmp = path.with_extension(format!(
        "{}.tmp",
        path.extension().and_then(|e| e.to_str()).unwrap_or("")
    ));
    // Test-only faults and waiting points (feature `fault-hooks`; no-ops
    // in any other build): see `crate::hooks`.
    let fault = hooks::WriteFault::for_file(path);
    let result = (|| -> std::io::Result<()> {
        fault.at_create()?;
        let file = File::create(&tmp)?;
        let mut w = BufWriter::new(file);
        write(&mut w)?;
        let file = w.into_inner().map_err(|e| e.into_error())?;
        fault.after_data()?;
        file.sync_all()?;
        hooks::before_rename(path);
        fs::rename(&tmp, path)?;
        Ok(())
    })();
    result.map_err(|e| {
        let _ = fs::remove_file(&tmp);
        format!("cannot write {}: {e}", path.display())
    })
}

/// Write a JSON value atomically, pretty-printed.
pub fn write_json(path: &Path, value: &serde_json::Value) -> Result<(), String> {
    write_atomic(path, |w| {
        serde_json::to_writer_pretty(&mut *w, value).map_err(std::io::Error::other)?;
        writeln!(w)
    })
}

/// Read a JSON file.
pub fn read_json<T: serde::de::DeserializeOwned>(path: &Path) -> Result<T, String> {
    let text =
        fs::read_to_string(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    serde_json::from_str(&text)
        .map_err(|e| format!("{} is not a valid jam file: {e}", path.display()))
}

/// A lock on a run directory, held for the life of the run: an OS advisory
/// lock (`flock`, which NFSv4 and Lustre mounted with `flock` honour across
/// nodes) on `DIR/.lock`, whose text names the holder (`host pid start
/// boot`) for the message of a refused run. The OS releases the lock when
/// the holder dies, so a lock file that nobody holds is never a stale lock
/// to clear by hand; a lock held by a live process, on this host or
/// another, is never taken over (docs/cluster.md, "Locks"). The file is
/// removed on drop.
pub struct DirLock {
    path: PathBuf,
    /// The open lock file; closing it releases the lock.
    _file: fs::File,
}

impl DirLock {
    /// Take the lock, or explain in one line who holds it.
    ///
    /// # Errors
    /// The directory is locked by a live process (named from the lock
    /// file), or the lock file cannot be opened or locked.
    pub fn acquire(dir: &Path) -> Result<Self, String> {
        let path = dir.join(".lock");
        // A holder may remove the file between our open and our lock (its
        // drop): then we hold a lock on an unlinked file, so check that
        // the path still names the file we locked, and retry if not.
        for _ in 0..8 {
            let mut file = OpenOptions::new()
                .read(true)
                .write(true)
                .create(true)
                .truncate(false)
                .open(&path)
                .map_err(|e| format!("cannot lock {}: {e}", dir.display()))?;
            match file.try_lock() {
                Ok(()) => {}
                Err(fs::TryLockError::WouldBlock) => {
                    let owner = fs::read_to_string(&path).unwrap_or_default();
                    return Err(format!(
                        "{} is in use by another jam process ({}); wait for it or choose another --out",
                        dir.display(),
                        describe_owner(owner.trim())
                    ));
                }
                Err(fs::TryLockError::Error(e)) => {
                    return Err(format!("cannot lock {}: {e}", dir.display()));
                }
            }
            if !same_file(&file, &path) {
                continue;
            }
            file.set_len(0)
                .and_then(|()| writeln!(file, "{}", holder_identity()))
                .and_then(|()| file.sync_all())
                .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
            return Ok(Self { path, _file: file });
        }
        Err(format!(
            "cannot lock {}: the lock file keeps changing",
            dir.display()
        ))
    }
}

/// Whether `path` still names the open `file` (same device and inode).
fn same_file(file: &fs::File, path: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    match (file.metadata(), fs::metadata(path)) {
        (Ok(a), Ok(b)) => a.dev() == b.dev() && a.ino() == b.ino(),
        _ => false,
    }
}

/// `HOST PID START BOOT`: the host name, the PID, the process's start time
/// in clock ticks since boot (`/proc/PID/stat`, field 22) and the kernel's
/// boot id; fields that cannot be read are `-`.
fn holder_identity() -> String {
    let pid = std::process::id();
    let read = |p: &str| fs::read_to_string(p).map(|s| s.trim().to_string()).ok();
    let host = read("/proc/sys/kernel/hostname").unwrap_or_else(|| "-".into());
    let boot = read("/proc/sys/kernel/random/boot_id").unwrap_or_else(|| "-".into());
    // The command name (field 2) is in parentheses and may hold spaces:
    // count the fields after its closing parenthesis.
    let start = read(&format!("/proc/{pid}/stat"))
        .and_then(|s| {
            let rest = s.rsplit_once(')')?.1.to_string();
            rest.split_whitespace().nth(19).map(String::from)
        })
        .unwrap_or_else(|| "-".into());
    format!("{host} {pid} {start} {boot}")
}

/// The holder as the lock file names it, for a message.
fn describe_owner(owner: &str) -> String {
    let f: Vec<&str> = owner.split_whitespace().collect();
    match f.as_slice() {
        [host, pid, ..] => format!("host {host}, pid {pid}"),
        _ if owner.is_empty() => "a holder that has not written its name yet".into(),
        _ => format!("holder {owner}"),
    }
}

impl Drop for DirLock {
    fn drop(&mut self) {
        // Removed while still locked (the file closes after this), so a
        // process that opened it meanwhile finds it unlinked and retries.
        let _ = fs::remove_file(&self.path);
    }
}
