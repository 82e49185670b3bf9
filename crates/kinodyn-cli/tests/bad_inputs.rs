//! The bad-input catalogue: every case under `tests/bad_inputs/*.toml` is a
//! command line (and the files it reads) with the exact error it must give.
//! Each case runs the `kinodyn` binary in a fresh scratch folder holding its
//! files, and must exit with its code, print exactly its `error:` line (and
//! its `hint:` line, when the case names one) on stderr and nothing more,
//! never a panic, a backtrace or a NaN. See `tests/bad_inputs/README.md`.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Catalogue {
    case: Vec<Case>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Case {
    /// Unique across the catalogue; names the scratch folder.
    name: String,
    /// The command line after `kinodyn`, run in the scratch folder.
    args: Vec<String>,
    /// The exit code (2: invalid input, 1: no solution).
    exit: i32,
    /// The whole first line of stderr.
    error: String,
    /// The whole second line of stderr; none means there is no second line.
    hint: Option<String>,
    /// Text files to write first, by name (relative to the scratch folder).
    #[serde(default)]
    files: BTreeMap<String, String>,
    /// Binary files to write first, by name: the bytes in hexadecimal.
    #[serde(default)]
    binary: BTreeMap<String, String>,
}

fn catalogue_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/bad_inputs")
}

fn cases() -> Vec<(String, Case)> {
    let mut out = Vec::new();
    let mut paths: Vec<PathBuf> = std::fs::read_dir(catalogue_dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    paths.sort();
    for path in paths {
        let text = std::fs::read_to_string(&path).unwrap();
        let cat: Catalogue =
            toml::from_str(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let file = path.file_name().unwrap().to_string_lossy().into_owned();
        out.extend(cat.case.into_iter().map(|c| (file.clone(), c)));
    }
    out
}

fn hex_bytes(hex: &str) -> Vec<u8> {
    let digits: Vec<u8> = hex.bytes().filter(|b| !b.is_ascii_whitespace()).collect();
    assert!(digits.len() % 2 == 0, "odd number of hex digits");
    digits
        .chunks(2)
        .map(|d| u8::from_str_radix(std::str::from_utf8(d).unwrap(), 16).unwrap())
        .collect()
}

/// Runs one case; the reasons it fails, if any.
fn run(case: &Case, root: &Path) -> Vec<String> {
    let dir = root.join(&case.name);
    std::fs::create_dir_all(&dir).unwrap();
    for (name, text) in &case.files {
        let path = dir.join(name);
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(path, text).unwrap();
    }
    for (name, hex) in &case.binary {
        std::fs::write(dir.join(name), hex_bytes(hex)).unwrap();
    }
    let out = Command::new(env!("CARGO_BIN_EXE_kinodyn"))
        .args(&case.args)
        .current_dir(&dir)
        .env("NO_COLOR", "1")
        .env_remove("RUST_BACKTRACE")
        .output()
        .expect("the binary runs");
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    let lines: Vec<&str> = stderr.lines().collect();
    let mut wrong = Vec::new();
    if out.status.code() != Some(case.exit) {
        wrong.push(format!("exit {:?}, want {}", out.status.code(), case.exit));
    }
    if lines.first().copied() != Some(case.error.as_str()) {
        wrong.push(format!(
            "error line\n      got: {:?}\n     want: {:?}",
            lines.first(),
            case.error
        ));
    }
    match &case.hint {
        Some(h) if lines.get(1).copied() != Some(h.as_str()) => wrong.push(format!(
            "hint line\n      got: {:?}\n     want: {h:?}",
            lines.get(1)
        )),
        None if lines.len() > 1 => wrong.push(format!("more than one line: {stderr:?}")),
        _ => {}
    }
    if lines.len() > 2 {
        wrong.push(format!("more than two lines: {stderr:?}"));
    }
    for bad in ["panicked", "backtrace", "RUST_BACKTRACE"] {
        if stderr.contains(bad) {
            wrong.push(format!("stderr contains `{bad}`"));
        }
    }
    // a failed command prints no numbers, so no NaN or infinity either
    for bad in ["NaN", "inf"] {
        if stdout.contains(bad) {
            wrong.push(format!("stdout contains `{bad}`: {stdout:?}"));
        }
    }
    wrong
}

#[test]
fn every_bad_input_gives_its_error() {
    let cases = cases();
    let root = std::env::temp_dir().join(format!("kinodyn-bad-inputs-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&root);
    let mut names = std::collections::BTreeSet::new();
    let mut failures = Vec::new();
    for (file, case) in &cases {
        assert!(
            names.insert(case.name.clone()),
            "{file}: duplicate case `{}`",
            case.name
        );
        let wrong = run(case, &root);
        if !wrong.is_empty() {
            failures.push(format!("{file}: {}:\n  {}", case.name, wrong.join("\n  ")));
        }
    }
    let _ = std::fs::remove_dir_all(&root);
    assert!(
        failures.is_empty(),
        "{} of {} cases failed:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n")
    );
    assert!(
        cases.len() >= 40,
        "the catalogue has {} cases, at least 40 wanted",
        cases.len()
    );
}
