//! The user guide's commands (`docs/guide.md`), run as a user runs them.
//!
//! Every ```` ```console ```` block of the guide holds `$ kinodyn ARGS` lines,
//! each followed by the output the guide shows. They run in the guide's
//! order (later commands read files earlier ones write) in one scratch copy
//! of the files the guide reads, and each must exit 0 and print what is
//! shown: its stderr then its stdout, line by line (trailing spaces
//! ignored), a line `...` standing for any number of lines left out. The
//! guide's Rust blocks run as doctests of `kinodyn-viz`.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::{kinodyn_in, stderr, stdout, tmpdir};
use std::path::Path;

fn workspace_root() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let target = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &target);
        } else {
            std::fs::copy(e.path(), target).unwrap();
        }
    }
}

/// One `$ kinodyn ...` line of the guide and the output shown under it.
struct Shown {
    line: usize,
    command: String,
    output: Vec<String>,
}

/// The commands of the guide's console blocks, in order.
fn shown_commands(guide: &str) -> Vec<Shown> {
    let mut shown: Vec<Shown> = Vec::new();
    let mut in_console = false;
    for (i, line) in guide.lines().enumerate() {
        if !in_console {
            in_console = line.trim_end() == "```console";
            continue;
        }
        if line.trim_end() == "```" {
            in_console = false;
        } else if let Some(command) = line.strip_prefix("$ ") {
            shown.push(Shown {
                line: i + 1,
                command: command.trim().to_string(),
                output: Vec::new(),
            });
        } else {
            let last = shown
                .last_mut()
                .unwrap_or_else(|| panic!("docs/guide.md:{}: output before any `$ ` line", i + 1));
            last.output.push(line.trim_end().to_string());
        }
    }
    assert!(!in_console, "docs/guide.md: a console block is not closed");
    for s in &mut shown {
        while s.output.last().is_some_and(|l| l.is_empty()) {
            s.output.pop();
        }
    }
    shown
}

/// Whether `actual` is `expected` with each `...` line standing for any
/// number of lines.
fn matches(expected: &[String], actual: &[&str]) -> bool {
    match expected.split_first() {
        None => actual.is_empty(),
        Some((e, rest)) if e == "..." => (0..=actual.len()).any(|k| matches(rest, &actual[k..])),
        Some((e, rest)) => actual
            .split_first()
            .is_some_and(|(a, more)| a == e && matches(rest, more)),
    }
}

#[test]
fn the_guides_commands_print_what_the_guide_shows() {
    let root = workspace_root();
    let guide = std::fs::read_to_string(root.join("docs/guide.md")).unwrap();
    let shown = shown_commands(&guide);
    assert!(
        shown.len() >= 25,
        "only {} commands in the guide",
        shown.len()
    );
    // the files the guide reads, at the same paths
    let dir = tmpdir("guide");
    copy_dir(&root.join("models"), &dir.join("models"));
    let urdf = "crates/kinodyn/tests/fixtures/urdf";
    copy_dir(&root.join(urdf), &dir.join(urdf));
    for s in &shown {
        let words: Vec<&str> = s.command.split_whitespace().collect();
        assert_eq!(
            words.first(),
            Some(&"kinodyn"),
            "docs/guide.md:{}: `{}` is not a kinodyn command",
            s.line,
            s.command
        );
        assert!(
            !s.output.is_empty(),
            "docs/guide.md:{}: `{}` shows no output",
            s.line,
            s.command
        );
        let o = kinodyn_in(&dir, &words[1..]);
        let printed = format!("{}{}", stderr(&o), stdout(&o));
        assert!(
            o.status.success(),
            "docs/guide.md:{}: `{}` failed:\n{printed}",
            s.line,
            s.command
        );
        let lines: Vec<&str> = printed.lines().map(str::trim_end).collect();
        assert!(
            matches(&s.output, &lines),
            "docs/guide.md:{}: `{}` printed\n{printed}\nbut the guide shows\n{}",
            s.line,
            s.command,
            s.output.join("\n")
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_line_patterns_match_as_documented() {
    let e = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    assert!(matches(&e(&["a", "b"]), &["a", "b"]));
    assert!(!matches(&e(&["a"]), &["a", "b"]));
    assert!(matches(&e(&["a", "..."]), &["a", "b", "c"]));
    assert!(matches(&e(&["...", "c"]), &["a", "b", "c"]));
    assert!(matches(&e(&["a", "...", "c"]), &["a", "c"]));
    assert!(!matches(&e(&["a", "...", "c"]), &["a", "b"]));
}
