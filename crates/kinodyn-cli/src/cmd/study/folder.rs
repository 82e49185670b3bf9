//! The study's output folder is never half-written. It is built under a
//! hidden name next to `--out` (`.<out>.partial-<pid>`), holding a file
//! `INCOMPLETE` until every result is in, then swapped into place in one
//! step (Linux: `renameat2(RENAME_EXCHANGE)`, so `--out` is at every instant
//! either the previous results or the new ones). An interrupt (Ctrl-C,
//! SIGTERM, SIGHUP) removes the hidden folder and exits with status 130,
//! leaving `--out` as it was; a swap under way is finished first. A run
//! killed outright (SIGKILL, power loss) leaves only the hidden folder,
//! marked `INCOMPLETE`, which the next run names in a warning.

use crate::output::warn;
use anyhow::Context;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The file that marks a folder of results as unfinished.
pub const MARKER: &str = "INCOMPLETE";

/// The folder being built, for the interrupt handler; held while the
/// folder is swapped into place, so an interrupt waits for the swap.
static ACTIVE: Mutex<Option<Active>> = Mutex::new(None);

struct Active {
    partial: PathBuf,
    out: PathBuf,
    bar: indicatif::ProgressBar,
}

/// A study's results being built for `out`. Dropped without
/// [`Staging::commit`] (an error, a panic), it removes them.
pub struct Staging {
    partial: PathBuf,
    out: PathBuf,
    done: bool,
}

/// `.<name>.partial-<pid>` next to `out`.
fn partial_name(out: &Path, pid: u32) -> PathBuf {
    out.with_file_name(format!(".{}.partial-{pid}", folder_name(out)))
}

fn folder_name(out: &Path) -> String {
    out.file_name()
        .map_or("study".into(), |n| n.to_string_lossy().into_owned())
}

impl Staging {
    /// Creates the hidden folder for `out` (marked incomplete), which the
    /// interrupt handler removes (clearing `bar`) until it is committed.
    pub fn create(out: &Path, bar: &indicatif::ProgressBar) -> anyhow::Result<Self> {
        warn_about_leftovers(out);
        let partial = partial_name(out, std::process::id());
        if partial.exists() {
            std::fs::remove_dir_all(&partial)
                .with_context(|| format!("removing {}", partial.display()))?;
        }
        std::fs::create_dir_all(&partial)
            .with_context(|| format!("creating {}", partial.display()))?;
        let note = format!(
            "kinodyn study into {} did not finish (pid {}); this folder is not a result and may be removed\n",
            out.display(),
            std::process::id()
        );
        std::fs::write(partial.join(MARKER), note)
            .with_context(|| format!("writing {}", partial.join(MARKER).display()))?;
        *lock() = Some(Active {
            partial: partial.clone(),
            out: out.to_path_buf(),
            bar: bar.clone(),
        });
        Ok(Staging {
            partial,
            out: out.to_path_buf(),
            done: false,
        })
    }

    /// The folder the results are written into.
    pub fn dir(&self) -> &Path {
        &self.partial
    }

    /// Moves the finished results to `out`, replacing what is there (an
    /// empty folder, or anything with `force`; checked again now, as
    /// another program may have written there meanwhile).
    /// On an error before the swap the results are removed (by `drop`).
    pub fn commit(mut self, force: bool) -> anyhow::Result<()> {
        let mut active = lock();
        let (partial, out) = (&self.partial, &self.out);
        if out.exists() && !force && !is_empty_dir(out) {
            drop(active);
            anyhow::bail!(
                "{} was written to by another program during the study; left as it is (pass --force to replace it)",
                out.display()
            );
        }
        if let Err(e) = std::fs::remove_file(partial.join(MARKER)) {
            drop(active);
            return Err(e).context("finishing the results");
        }
        // from here on the results are kept, wherever they end up
        self.done = true;
        let swapped = if out.exists() {
            replace(partial, out)
        } else {
            std::fs::rename(partial, out).map(|_| None)
        };
        // the results stay where they are when they cannot be moved: say where
        *active = None;
        let old = swapped.with_context(|| {
            format!(
                "moving the results to {} (they are in {})",
                out.display(),
                partial.display()
            )
        })?;
        if let Some(old) = old {
            std::fs::remove_dir_all(&old).with_context(|| {
                format!("removing the previous results, now in {}", old.display())
            })?;
        }
        Ok(())
    }
}

impl Drop for Staging {
    fn drop(&mut self) {
        if !self.done {
            let mut active = lock();
            *active = None;
            let _ = std::fs::remove_dir_all(&self.partial);
        }
    }
}

fn lock() -> std::sync::MutexGuard<'static, Option<Active>> {
    ACTIVE.lock().unwrap_or_else(|e| e.into_inner())
}

fn is_empty_dir(p: &Path) -> bool {
    std::fs::read_dir(p).is_ok_and(|mut d| d.next().is_none())
}

/// Puts `new` at `out` in place of the folder there; returns where the
/// previous folder now is, to be removed.
fn replace(new: &Path, out: &Path) -> std::io::Result<Option<PathBuf>> {
    #[cfg(target_os = "linux")]
    {
        use rustix::fs::{CWD, RenameFlags, renameat_with};
        match renameat_with(CWD, new, CWD, out, RenameFlags::EXCHANGE) {
            // the previous results are now under the hidden name
            Ok(()) => return Ok(Some(new.to_path_buf())),
            // a file system or kernel without the exchange: two renames
            Err(e) if e == rustix::io::Errno::INVAL || e == rustix::io::Errno::NOSYS => {}
            Err(e) => return Err(e.into()),
        }
    }
    let old = out.with_file_name(format!(
        ".{}.previous-{}",
        folder_name(out),
        std::process::id()
    ));
    std::fs::rename(out, &old)?;
    if let Err(e) = std::fs::rename(new, out) {
        // put the previous results back
        let _ = std::fs::rename(&old, out);
        return Err(e);
    }
    Ok(Some(old))
}

/// For the interrupt handler ([`crate::interrupt`]), which exits next:
/// removes the folder being built (retrying while the study's threads
/// still write into it) and says what became of `--out`. Waits for a swap
/// under way to finish.
pub fn abandon_on_interrupt() -> Option<String> {
    let active = lock();
    let a = active.as_ref()?;
    a.bar.finish_and_clear();
    for _ in 0..50 {
        match std::fs::remove_dir_all(&a.partial) {
            Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                std::thread::sleep(std::time::Duration::from_millis(10));
            }
            _ => break,
        }
    }
    Some(if a.out.exists() {
        format!(
            "nothing of this run was kept, {} was left as it was",
            a.out.display()
        )
    } else {
        format!(
            "nothing of this run was kept, {} was not created",
            a.out.display()
        )
    })
}

/// Warns about hidden folders of earlier runs into `out` that did not finish.
fn warn_about_leftovers(out: &Path) {
    let parent = out
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let prefix = format!(".{}.partial-", folder_name(out));
    let own = partial_name(out, std::process::id());
    let Ok(entries) = std::fs::read_dir(parent) else {
        return;
    };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let path = e.path();
        let numbered = name
            .strip_prefix(&prefix)
            .is_some_and(|pid| !pid.is_empty() && pid.bytes().all(|b| b.is_ascii_digit()));
        if numbered && path != own && path.join(MARKER).is_file() {
            warn(&format!(
                "{} holds the unfinished results of an earlier run (see its {MARKER}); remove it when no study is running",
                path.display()
            ));
        }
    }
}
