//! Outputs are never half-written: `kinodyn study` streams in bounded
//! memory without plots and writes the files of the run that keeps every
//! sample; an interrupted study leaves the previous folder as it was; a
//! refused `--out` is not touched.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::{kinodyn_in, stderr, tmpdir};
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// Every file under `dir` (hidden ones too) and its bytes.
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut files = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                files.insert(
                    p.strip_prefix(dir).unwrap().into(),
                    std::fs::read(&p).unwrap(),
                );
            }
        }
    }
    files
}

/// Names in `dir` that a study leaves only while it runs.
fn leftovers(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".partial-") || n.contains(".previous-") || n.ends_with(".tmp"))
        .collect()
}

fn summary(dir: &Path) -> Value {
    let mut v: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    let o = v.as_object_mut().unwrap();
    o.remove("wall_time_s");
    o.remove("peak_memory_bytes");
    v
}

/// Without plots the study streams its blocks to the files; they are byte
/// for byte those of the study that keeps every sample (with plots), for
/// the SCARA and a 6-joint arm, over several blocks and a short last one.
#[test]
fn the_streamed_study_writes_the_files_of_the_whole_study() {
    let dir = tmpdir("stream-same");
    for (robot, extra) in [
        ("scara", vec![]),
        (
            "ur5",
            vec![
                "--from",
                "0,0,0,0,0,0",
                "--to",
                "30deg,-20deg,40deg,10deg,20deg,-30deg",
            ],
        ),
    ] {
        let mut runs = Vec::new();
        for plots in [true, false] {
            let out = format!("{robot}-{plots}");
            let mut args = vec![
                "study",
                "--robot",
                robot,
                "--samples",
                "40001",
                "--out",
                &out,
            ];
            args.extend(&extra);
            if !plots {
                args.push("--no-plots");
            }
            let o = kinodyn_in(&dir, &args);
            assert!(o.status.success(), "{args:?}: {}", stderr(&o));
            runs.push(dir.join(&out));
        }
        for f in ["trajectory.csv", "torques.csv", "simulation.csv"] {
            let (a, b) = (
                std::fs::read(runs[0].join(f)).unwrap(),
                std::fs::read(runs[1].join(f)).unwrap(),
            );
            assert!(a.len() > 40_000 && a == b, "{robot}: {f} differs");
        }
        assert_eq!(summary(&runs[0]), summary(&runs[1]), "{robot}");
        assert!(!runs[1].join("torques.png").exists(), "no plots streamed");
    }
    assert!(leftovers(&dir).is_empty(), "{:?}", leftovers(&dir));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The streamed study's memory does not grow with its samples: 300001
/// samples (about 250 MB of CSV) within 60 MB of peak resident memory,
/// where keeping the columns alone would take 120 MB.
#[test]
#[cfg(target_os = "linux")]
fn the_streamed_study_runs_in_bounded_memory() {
    let dir = tmpdir("stream-memory");
    let o = kinodyn_in(
        &dir,
        &["study", "--no-plots", "--samples", "300001", "--json"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    let peak = v["peak_memory_bytes"]
        .as_f64()
        .expect("peak memory known on Linux");
    assert!(peak < 60e6, "peak resident memory {:.1} MB", peak / 1e6);
    let rows = std::fs::read_to_string(dir.join("study/simulation.csv"))
        .unwrap()
        .lines()
        .count();
    assert_eq!(rows, 300_002);
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A refused `--out` (not empty, no `--force`) is left exactly as it was,
/// hidden files included, and nothing is left beside it.
#[test]
fn a_refused_out_folder_is_left_untouched() {
    let dir = tmpdir("refused");
    let out = dir.join("results");
    std::fs::create_dir_all(out.join("sub")).unwrap();
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    std::fs::write(out.join(".hidden"), [0u8, 1, 2]).unwrap();
    std::fs::write(out.join("sub/trajectory.csv"), "t [s]\n0\n").unwrap();
    let before = snapshot(&out);
    for plots in [true, false] {
        let mut args = vec!["study", "--out", "results", "--samples", "101"];
        if !plots {
            args.push("--no-plots");
        }
        let o = kinodyn_in(&dir, &args);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(stderr(&o).contains("exists and is not empty; pass --force"));
        assert_eq!(snapshot(&out), before);
        assert!(leftovers(&dir).is_empty(), "{:?}", leftovers(&dir));
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A hidden folder left by a run that was killed outright is named in a
/// warning, not removed, and the study goes on.
#[test]
fn a_killed_runs_leftover_is_named() {
    let dir = tmpdir("leftover");
    let stale = dir.join(".study.partial-4000000000");
    std::fs::create_dir_all(&stale).unwrap();
    std::fs::write(stale.join("INCOMPLETE"), "killed").unwrap();
    let o = kinodyn_in(&dir, &["study", "--no-plots", "--samples", "101"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o)
            .contains(".study.partial-4000000000 holds the unfinished results of an earlier run"),
        "{}",
        stderr(&o)
    );
    assert!(stale.join("INCOMPLETE").is_file());
    assert!(!dir.join("study/INCOMPLETE").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Runs `kinodyn ARGS` in `dir`, waits until `mid_run(pid)` holds (it is
/// writing), sends `signal`, and returns its exit status and stderr.
#[cfg(unix)]
fn interrupt(
    dir: &Path,
    args: &[&str],
    signal: &str,
    mid_run: impl Fn(u32) -> bool,
) -> (Option<i32>, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_kinodyn"))
        .args(args)
        .current_dir(dir)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let started = Instant::now();
    while !mid_run(child.id()) {
        assert!(
            child.try_wait().unwrap().is_none(),
            "{args:?} ended before it could be interrupted"
        );
        assert!(started.elapsed() < Duration::from_secs(60));
        std::thread::sleep(Duration::from_millis(5));
    }
    std::thread::sleep(Duration::from_millis(100));
    let sent = Command::new("sh")
        .args(["-c", &format!("kill -{signal} {}", child.id())])
        .status()
        .unwrap();
    assert!(sent.success());
    let out = child.wait_with_output().unwrap();
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// [`interrupt`] of a study replacing `results` in `dir`, once it writes
/// its hidden folder (which must be marked INCOMPLETE).
#[cfg(unix)]
fn interrupt_study(dir: &Path, extra: &[&str], signal: &str) -> (Option<i32>, String) {
    let mut args = vec!["study", "--out", "results", "--force"];
    args.extend(extra);
    interrupt(dir, &args, signal, |pid| {
        let partial = dir.join(format!(".results.partial-{pid}"));
        let writing = std::fs::read_dir(&partial).is_ok_and(|d| {
            d.flatten()
                .any(|e| e.file_name().to_string_lossy().contains("csv"))
        });
        if writing {
            assert!(partial.join("INCOMPLETE").is_file(), "marked while it runs");
        }
        writing
    })
}

/// An interrupted `kinodyn traj --out FILE --force` leaves the previous
/// file as it was and no temporary file.
#[test]
#[cfg(unix)]
fn an_interrupted_file_output_leaves_the_previous_file() {
    let dir = tmpdir("interrupt-file");
    std::fs::write(dir.join("motion.csv"), "previous").unwrap();
    let args = [
        "traj",
        "--samples",
        "3000001",
        "--out",
        "motion.csv",
        "--force",
    ];
    let (code, err) = interrupt(&dir, &args, "INT", |pid| {
        dir.join(format!(".motion.csv.{pid}.tmp")).exists()
    });
    assert_eq!(code, Some(130), "{err}");
    assert_eq!(err.trim(), "error: interrupted");
    assert_eq!(
        std::fs::read_to_string(dir.join("motion.csv")).unwrap(),
        "previous"
    );
    assert!(leftovers(&dir).is_empty(), "{:?}", leftovers(&dir));
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Ctrl-C (SIGINT) or SIGTERM in the middle of a study replacing a folder:
/// exit status 130, the previous results untouched, byte for byte, and no
/// hidden folder left; with and without plots (the two pipelines).
#[test]
#[cfg(unix)]
fn an_interrupted_study_leaves_the_previous_results() {
    let dir = tmpdir("interrupt");
    let o = kinodyn_in(
        &dir,
        &[
            "study",
            "--out",
            "results",
            "--samples",
            "101",
            "--no-plots",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let before = snapshot(&dir.join("results"));
    for (signal, extra) in [
        ("INT", &["--no-plots", "--samples", "20000001"][..]),
        ("TERM", &["--no-plots", "--samples", "20000001"][..]),
        ("INT", &["--samples", "3000001"][..]),
    ] {
        let (code, err) = interrupt_study(&dir, extra, signal);
        assert_eq!(code, Some(130), "SIG{signal} {extra:?}: {err}");
        assert!(
            err.contains(
                "error: interrupted; nothing of this run was kept, results was left as it was"
            ),
            "{err}"
        );
        assert!(!err.contains("panicked"), "{err}");
        assert_eq!(
            snapshot(&dir.join("results")),
            before,
            "SIG{signal} {extra:?}"
        );
        assert!(leftovers(&dir).is_empty(), "{:?}", leftovers(&dir));
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// A study that replaces a folder swaps the new results in whole: what was
/// in the folder is gone, and nothing is left beside it.
#[test]
fn a_replaced_folder_holds_only_the_new_results() {
    let dir = tmpdir("replace");
    let out = dir.join("results");
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("old.txt"), "old").unwrap();
    let o = kinodyn_in(
        &dir,
        &[
            "study",
            "--out",
            "results",
            "--samples",
            "101",
            "--no-plots",
            "--force",
            "--json",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["samples"], 101);
    let names: Vec<String> = snapshot(&out)
        .keys()
        .map(|p| p.to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        names,
        [
            "simulation.csv",
            "summary.json",
            "torques.csv",
            "trajectory.csv"
        ]
    );
    assert!(leftovers(&dir).is_empty(), "{:?}", leftovers(&dir));
    std::fs::remove_dir_all(&dir).unwrap();
}
