//! Fault hooks for the tests: named points where a run waits for the test,
//! and injected write errors. Compiled only with the cargo feature
//! `fault-hooks` (which `jam-cli`'s tests turn on through a dev-dependency);
//! in any other build every function here is an empty inline function and
//! no environment variable is read.
//!
//! With the feature, three environment variables drive them:
//!
//! - `JAM_TEST_HOOK_DIR=D` and `JAM_TEST_HOOKS=P1,P2,...` arm the points
//!   `P1`, `P2`, ... A point is `NAME` (its first occurrence in the
//!   process) or `NAME#K` (its K-th). On reaching an armed point the process
//!   creates `D/P.reached` and waits (polling every millisecond) until
//!   `D/P.go` exists; if `P.go` holds the word `stop`, it then also waits
//!   until the run's stop flag is raised (by the SIGTERM the test sent),
//!   so that the stop lands at this point. A waiting process whose parent
//!   has died (the test is gone) exits with status 101. The names:
//!   - `step-N`: step `N` has been taken and observed, before the stop
//!     check and the checkpoint of that step;
//!   - `before-rename-FILE`: in [`write_atomic`](crate::files::write_atomic),
//!     the temporary file of `FILE` (a file name such as `checkpoint.json`)
//!     is written and fsynced, and not yet renamed over `FILE`.
//! - `JAM_TEST_FAIL_WRITE=FILE#K=ERR,...`: the K-th atomic write of `FILE`
//!   in the process fails with the OS error `ERR` (`ENOSPC`, `EROFS`,
//!   `EIO`, `EACCES`): `EROFS` and `EACCES` when the temporary file is
//!   created (as a read-only directory fails), the others after its data
//!   are written, before the fsync (as a full disk fails), so the
//!   temporary file is removed as on a real failure.

use std::path::Path;
use std::sync::atomic::AtomicBool;

/// The fault injected into one atomic write (nothing without the feature).
#[derive(Debug, Default)]
pub(crate) struct WriteFault {
    #[cfg(feature = "fault-hooks")]
    fault: Option<imp::Fault>,
}

impl WriteFault {
    /// Count an atomic write of `path` and look up its injected fault.
    #[inline]
    pub(crate) fn for_file(path: &Path) -> Self {
        #[cfg(feature = "fault-hooks")]
        {
            Self {
                fault: imp::write_fault(path),
            }
        }
        #[cfg(not(feature = "fault-hooks"))]
        {
            let _ = path;
            Self::default()
        }
    }

    /// The injected error due when the temporary file is created.
    #[inline]
    pub(crate) fn at_create(&self) -> std::io::Result<()> {
        #[cfg(feature = "fault-hooks")]
        if let Some(f) = &self.fault
            && f.at_create
        {
            return Err(std::io::Error::from_raw_os_error(f.errno));
        }
        Ok(())
    }

    /// The injected error due once the data are written.
    #[inline]
    pub(crate) fn after_data(&self) -> std::io::Result<()> {
        #[cfg(feature = "fault-hooks")]
        if let Some(f) = &self.fault
            && !f.at_create
        {
            return Err(std::io::Error::from_raw_os_error(f.errno));
        }
        Ok(())
    }
}

/// The point `before-rename-FILE` of an atomic write of `path`.
#[inline]
pub(crate) fn before_rename(path: &Path) {
    #[cfg(feature = "fault-hooks")]
    if imp::config().is_some() {
        let file = path.file_name().and_then(|f| f.to_str()).unwrap_or("");
        imp::point(&format!("before-rename-{file}"), None);
    }
    #[cfg(not(feature = "fault-hooks"))]
    let _ = path;
}

/// The point `step-N`, after step `step` is taken and observed; `stop` is
/// the run's stop flag.
#[inline]
pub(crate) fn step(step: u64, stop: Option<&AtomicBool>) {
    #[cfg(feature = "fault-hooks")]
    if let Some(c) = imp::config()
        && c.steps.contains(&step)
    {
        imp::point(&format!("step-{step}"), stop);
    }
    #[cfg(not(feature = "fault-hooks"))]
    let _ = (step, stop);
}

#[cfg(feature = "fault-hooks")]
mod imp {
    use std::collections::{HashMap, HashSet};
    use std::path::{Path, PathBuf};
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::sync::{Mutex, OnceLock, PoisonError};
    use std::time::Duration;

    /// An injected write error.
    #[derive(Clone, Copy, Debug)]
    pub(super) struct Fault {
        pub(super) errno: i32,
        pub(super) at_create: bool,
    }

    /// What the environment armed.
    pub(super) struct Config {
        dir: Option<PathBuf>,
        /// Armed points: (as written, name, occurrence).
        points: Vec<(String, String, u32)>,
        /// The N of every armed `step-N`, to pass other steps at once.
        pub(super) steps: HashSet<u64>,
        /// Injected write errors: (file name, occurrence, fault).
        faults: Vec<(String, u32, Fault)>,
        /// Occurrences so far, per point name and per written file.
        seen: Mutex<HashMap<String, u32>>,
        parent: u32,
    }

    /// `NAME#K` as (`NAME`, K); `NAME` alone is occurrence 1.
    fn occurrence(spec: &str) -> (String, u32) {
        match spec.rsplit_once('#') {
            Some((name, k)) => match k.parse() {
                Ok(k) => (name.to_string(), k),
                Err(_) => panic!("fault hooks: bad occurrence in {spec:?}"),
            },
            None => (spec.to_string(), 1),
        }
    }

    fn errno(name: &str) -> Fault {
        let (errno, at_create) = match name {
            "ENOSPC" => (28, false),
            "EIO" => (5, false),
            "EROFS" => (30, true),
            "EACCES" => (13, true),
            _ => panic!("fault hooks: unknown error {name:?} (ENOSPC, EIO, EROFS, EACCES)"),
        };
        Fault { errno, at_create }
    }

    /// The hooks armed by the environment, read once; `None` when none is.
    pub(super) fn config() -> Option<&'static Config> {
        static CONFIG: OnceLock<Option<Config>> = OnceLock::new();
        CONFIG
            .get_or_init(|| {
                let var = |k: &str| std::env::var(k).ok().filter(|v| !v.is_empty());
                let (dir, hooks, fails) = (
                    var("JAM_TEST_HOOK_DIR"),
                    var("JAM_TEST_HOOKS"),
                    var("JAM_TEST_FAIL_WRITE"),
                );
                if hooks.is_none() && fails.is_none() {
                    return None;
                }
                assert!(
                    hooks.is_none() || dir.is_some(),
                    "fault hooks: JAM_TEST_HOOKS needs JAM_TEST_HOOK_DIR"
                );
                let points: Vec<(String, String, u32)> = hooks
                    .iter()
                    .flat_map(|h| h.split(','))
                    .map(|spec| {
                        let (name, k) = occurrence(spec);
                        (spec.to_string(), name, k)
                    })
                    .collect();
                let steps = points
                    .iter()
                    .filter_map(|(_, name, _)| name.strip_prefix("step-")?.parse().ok())
                    .collect();
                let faults = fails
                    .iter()
                    .flat_map(|f| f.split(','))
                    .map(|spec| match spec.rsplit_once('=') {
                        Some((file, err)) => {
                            let (file, k) = occurrence(file);
                            (file, k, errno(err))
                        }
                        None => panic!("fault hooks: {spec:?} is not FILE#K=ERR"),
                    })
                    .collect();
                Some(Config {
                    dir: dir.map(PathBuf::from),
                    points,
                    steps,
                    faults,
                    seen: Mutex::new(HashMap::new()),
                    parent: std::os::unix::process::parent_id(),
                })
            })
            .as_ref()
    }

    impl Config {
        /// Count one more occurrence of `key`.
        fn count(&self, key: &str) -> u32 {
            let mut seen = self.seen.lock().unwrap_or_else(PoisonError::into_inner);
            let k = seen.entry(key.to_string()).or_insert(0);
            *k += 1;
            *k
        }

        /// Sleep a millisecond; exit if the test that armed us is gone.
        fn pause(&self) {
            if std::os::unix::process::parent_id() != self.parent {
                eprintln!("fault hooks: the test is gone; exiting");
                std::process::exit(101);
            }
            std::thread::sleep(Duration::from_millis(1));
        }
    }

    /// Count an atomic write of `path` and return its injected fault.
    pub(super) fn write_fault(path: &Path) -> Option<Fault> {
        let c = config()?;
        let file = path.file_name()?.to_str()?;
        if !c.faults.iter().any(|(f, _, _)| f == file) {
            return None;
        }
        let k = c.count(&format!("write {file}"));
        c.faults
            .iter()
            .find(|(f, at, _)| f == file && *at == k)
            .map(|&(_, _, fault)| fault)
    }

    /// Hook point `name`: when armed for this occurrence, report and wait.
    pub(super) fn point(name: &str, stop: Option<&AtomicBool>) {
        let Some(c) = config() else { return };
        if !c.points.iter().any(|(_, n, _)| n == name) {
            return;
        }
        let k = c.count(name);
        let Some((spec, _, _)) = c.points.iter().find(|(_, n, at)| n == name && *at == k) else {
            return;
        };
        let Some(dir) = &c.dir else { return };
        let reached = dir.join(format!("{spec}.reached"));
        if let Err(e) = std::fs::File::create(&reached) {
            panic!("fault hooks: cannot create {}: {e}", reached.display());
        }
        let go = dir.join(format!("{spec}.go"));
        while !go.exists() {
            c.pause();
        }
        let word = std::fs::read_to_string(&go).unwrap_or_default();
        if word.trim() == "stop" {
            let Some(stop) = stop else {
                panic!("fault hooks: {spec} has no stop flag to wait for");
            };
            while !stop.load(Ordering::SeqCst) {
                c.pause();
            }
        }
    }
}
