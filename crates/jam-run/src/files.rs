//! File helpers: atomic writes, the run-directory lock, CSV of statics.

use std::fs::{self, File, OpenOptions};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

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
    let result = (|| -> std::io::Result<()> {
        let file = File::create(&tmp)?;
        let mut w = BufWriter::new(file);
        write(&mut w)?;
        let file = w.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        // Test hook: widen the window between writing and renaming, so that
        // tests can kill the process inside a checkpoint write.
        if let Some(ms) = std::env::var("JAM_TEST_SLOW_WRITE_MS")
            .ok()
            .and_then(|v| v.parse::<u64>().ok())
        {
            std::thread::sleep(std::time::Duration::from_millis(ms));
        }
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

/// A lock on a run directory: `DIR/.lock` holding the owner's identity
/// (the process id with its start time), removed on drop.
pub struct DirLock {
    path: PathBuf,
}

impl DirLock {
    /// Take the lock, or explain who holds it. A lock left by a process that
    /// no longer exists (killed) is taken over.
    pub fn acquire(dir: &Path) -> Result<Self, String> {
        let path = dir.join(".lock");
        for _ in 0..2 {
            match OpenOptions::new().write(true).create_new(true).open(&path) {
                Ok(mut f) => {
                    let _ = writeln!(f, "{}", process_identity(std::process::id()));
                    let _ = f.sync_all();
                    return Ok(Self { path });
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    let owner = fs::read_to_string(&path).unwrap_or_default();
                    let mut fields = owner.split_whitespace();
                    let pid: Option<u32> = fields.next().and_then(|p| p.parse().ok());
                    // The same PID in a later boot (or a recycled PID) is
                    // another process: compare the whole identity when the
                    // lock holds one (older locks hold the PID alone).
                    let alive = pid.is_some_and(|p| {
                        !written_before_boot(&path)
                            && Path::new(&format!("/proc/{p}")).exists()
                            && (fields.next().is_none() || process_identity(p) == owner.trim())
                    });
                    if alive {
                        return Err(format!(
                            "{} is in use by another jam process (pid {}); wait for it or choose another --out",
                            dir.display(),
                            pid.map_or_else(String::new, |p| p.to_string())
                        ));
                    }
                    // Stale lock from a killed process.
                    let _ = fs::remove_file(&path);
                }
                Err(e) => return Err(format!("cannot lock {}: {e}", dir.display())),
            }
        }
        Err(format!("cannot lock {}", dir.display()))
    }
}

/// `PID BOOT START`: the PID, the kernel's boot id and the process's start
/// time in clock ticks since boot (`/proc/PID/stat`, field 22), which
/// together name one process even across reboots and PID reuse. Where
/// `/proc` lacks them the missing fields read `-`.
fn process_identity(pid: u32) -> String {
    let boot = fs::read_to_string("/proc/sys/kernel/random/boot_id")
        .map(|b| b.trim().to_string())
        .unwrap_or_else(|_| "-".into());
    // The command name (field 2) is in parentheses and may hold spaces:
    // count the fields after its closing parenthesis.
    let start = fs::read_to_string(format!("/proc/{pid}/stat"))
        .ok()
        .and_then(|s| {
            let rest = s.rsplit_once(')')?.1.to_string();
            rest.split_whitespace().nth(19).map(String::from)
        })
        .unwrap_or_else(|| "-".into());
    format!("{pid} {boot} {start}")
}

/// Whether `path` was last written before the machine booted (`btime` of
/// `/proc/stat`): such a lock's owner cannot be running, whatever its PID.
fn written_before_boot(path: &Path) -> bool {
    let boot = fs::read_to_string("/proc/stat").ok().and_then(|s| {
        s.lines()
            .find_map(|l| l.strip_prefix("btime "))
            .and_then(|t| t.trim().parse::<u64>().ok())
    });
    let written = fs::metadata(path).and_then(|m| m.modified()).ok();
    match (boot, written) {
        (Some(boot), Some(written)) => {
            written < std::time::UNIX_EPOCH + std::time::Duration::from_secs(boot)
        }
        _ => false,
    }
}

impl Drop for DirLock {
    fn drop(&mut self) {
        let _ = fs::remove_file(&self.path);
    }
}
