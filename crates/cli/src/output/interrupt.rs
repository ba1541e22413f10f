//! Temporary files in flight and what an interrupted run does with them: on SIGINT or SIGTERM
//! every registered temporary file is removed and the process exits with 128 + the signal
//! (130 for SIGINT, 143 for SIGTERM), so a killed run leaves the previous outputs as they were
//! and nothing half-written beside them.
//!
//! A rename into place ([`rename_into_place`]) and the cleanup take the same lock: a signal
//! that arrives during a rename waits for it, and then removes only what is still temporary.
//! The outcome at any moment is therefore the previous file or the complete new one (the rename
//! is atomic), never a partial file and never a leftover temporary — except under SIGKILL, which
//! no process can catch (its temporaries are named `.NAME.tunnelvis-PID-N.tmp`).
//!
//! [`install`] starts the handler (`main` does, for every verb but `term`, which stops on the
//! signals by itself and saves its snapshots).

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, MutexGuard, OnceLock};

/// The exit status a received SIGINT/SIGTERM asks for (130/143), 0 while none has arrived. Set
/// from the signal handler itself (an atomic store, async-signal-safe), so [`exit_with`] sees a
/// signal even when the handler thread has not run yet.
static PENDING: OnceLock<Arc<AtomicUsize>> = OnceLock::new();

/// The temporaries being written, by full path.
static IN_FLIGHT: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn in_flight() -> MutexGuard<'static, Vec<PathBuf>> {
    // a panic while holding the lock leaves a valid Vec: keep using it
    IN_FLIGHT.lock().unwrap_or_else(|e| e.into_inner())
}

/// Record a temporary file (before it is created, so that a signal right after creation
/// still finds it).
pub fn register(temp: &Path) {
    in_flight().push(temp.to_path_buf());
}

/// Forget a temporary file that was removed.
pub fn unregister(temp: &Path) {
    in_flight().retain(|p| p != temp);
}

/// Rename `temp` to `target` and forget it, under the lock the signal handler takes.
pub fn rename_into_place(temp: &Path, target: &Path) -> std::io::Result<()> {
    let mut list = in_flight();
    std::fs::rename(temp, target)?;
    list.retain(|p| p != temp);
    Ok(())
}

/// Rename several temporaries into place under one hold of the lock: a signal arrives before
/// the first rename or after the last, never between two (all-or-nothing for multi-file
/// outputs, [`super::group::FileGroup`]). Stops at the first failure and returns how many
/// were renamed before it.
pub fn rename_all_into_place(pairs: &[(&Path, &Path)]) -> Result<(), (usize, std::io::Error)> {
    let mut list = in_flight();
    for (n, (temp, target)) in pairs.iter().enumerate() {
        std::fs::rename(temp, target).map_err(|e| (n, e))?;
        list.retain(|p| p != temp);
    }
    Ok(())
}

/// Remove the registered temporaries for which `which` holds (the signal handler: all of
/// them, before it exits), returning the held lock.
pub fn remove_where(which: impl Fn(&Path) -> bool) -> MutexGuard<'static, Vec<PathBuf>> {
    let mut list = in_flight();
    list.retain(|p| {
        if which(p) {
            let _ = std::fs::remove_file(p);
            false
        } else {
            true
        }
    });
    list
}

/// Start the handler thread (once; later calls do nothing): on SIGINT or SIGTERM, remove the
/// temporaries and exit with 128 + the signal.
pub fn install() -> anyhow::Result<()> {
    static INSTALLED: OnceLock<Result<(), String>> = OnceLock::new();
    INSTALLED
        .get_or_init(|| {
            use signal_hook::consts::{SIGINT, SIGTERM};
            let pending = PENDING.get_or_init(|| Arc::new(AtomicUsize::new(0)));
            for signal in [SIGINT, SIGTERM] {
                signal_hook::flag::register_usize(
                    signal,
                    Arc::clone(pending),
                    128 + signal as usize,
                )
                .map_err(|e| e.to_string())?;
            }
            let mut signals = signal_hook::iterator::Signals::new([SIGINT, SIGTERM])
                .map_err(|e| e.to_string())?;
            std::thread::Builder::new()
                .name("signals".into())
                .spawn(move || {
                    if let Some(signal) = signals.forever().next() {
                        let _held = remove_where(|_| true);
                        std::process::exit(128 + signal);
                    }
                })
                .map_err(|e| e.to_string())?;
            Ok(())
        })
        .clone()
        .map_err(|e| anyhow::anyhow!("cannot handle signals: {e}"))
}

/// End the process with `code`, unless a SIGINT/SIGTERM has arrived: then remove what is still
/// temporary and end with 130/143, as the handler thread would. The check and the exit happen
/// under the lock the handler takes, so a signal that came before the end of the run always
/// gives 130/143 — even when the main thread finishes before the handler thread wakes — and one
/// that comes after the check finds the process already exiting.
pub fn exit_with(code: u8) -> ! {
    let mut held = in_flight();
    let signalled = PENDING.get().map_or(0, |p| p.load(Ordering::SeqCst));
    if signalled != 0 {
        // as the handler thread would, without letting go of the lock in between
        for temp in held.drain(..) {
            let _ = std::fs::remove_file(temp);
        }
        std::process::exit(signalled as i32);
    }
    std::process::exit(i32::from(code));
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::output::scratch;

    #[test]
    fn cleanup_removes_only_what_is_still_temporary() {
        let dir = scratch("interrupt");
        let (a, b, done) = (dir.join(".a.tmp"), dir.join(".b.tmp"), dir.join("done.png"));
        for p in [&a, &b] {
            register(p);
            std::fs::write(p, b"partial").unwrap();
        }
        rename_into_place(&a, &done).unwrap();
        {
            let _held = remove_where(|p| p.starts_with(&dir));
        }
        assert!(done.is_file() && !a.exists() && !b.exists());
        assert!(!in_flight().iter().any(|p| p.starts_with(&dir)));
    }

    #[test]
    fn a_group_renames_until_the_first_failure() {
        let dir = scratch("interrupt-group");
        let pairs: Vec<(PathBuf, PathBuf)> = (0..3)
            .map(|n| (dir.join(format!(".{n}.tmp")), dir.join(format!("{n}.png"))))
            .collect();
        for (t, _) in &pairs {
            register(t);
            std::fs::write(t, b"new").unwrap();
        }
        // the third target is a non-empty directory: the rename fails there
        std::fs::create_dir_all(dir.join("2.png/x")).unwrap();
        let borrowed: Vec<(&Path, &Path)> = pairs
            .iter()
            .map(|(t, p)| (t.as_path(), p.as_path()))
            .collect();
        let (n, _) = rename_all_into_place(&borrowed).unwrap_err();
        assert_eq!(n, 2);
        assert!(dir.join("0.png").is_file() && dir.join("1.png").is_file());
        {
            let _held = remove_where(|p| p.starts_with(&dir));
        }
        assert!(!pairs[2].0.exists());
    }
}
