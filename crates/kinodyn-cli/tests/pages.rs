//! Pages are safe: every string from a model file that reaches the study's
//! HTML and SVG outputs is escaped. A model whose name, description and
//! joint names carry markup (`<script>`, `&`, quotes, `]]>`) is studied;
//! the viewer page runs none of it and shows it as text, every SVG parses as
//! XML with no element but the drawing's own, and names that would break a
//! CSV header or a table row are refused when the model is read.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};
use std::process::Command;

const EVIL: &str = "<script>alert(1)</script>&']]><!--";

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("kinodyn-pages-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn scara_toml() -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/scara.toml"))
        .unwrap()
}

/// `s` as a TOML basic string's contents.
fn toml_escaped(s: &str) -> String {
    s.replace('\\', "\\\\").replace('"', "\\\"")
}

#[test]
fn hostile_names_are_escaped_in_the_viewer_and_the_svgs() {
    let dir = scratch("study");
    let model_name = format!("m{EVIL}\"");
    let mut text = scara_toml()
        .replacen(
            "name = \"scara\"",
            &format!("name = \"{}\"", toml_escaped(&model_name)),
            1,
        )
        .replacen(
            "description = \"",
            &format!("description = \"{} ", toml_escaped(EVIL)),
            1,
        );
    for j in ["b1", "theta2", "theta3", "b4"] {
        text = text.replacen(
            &format!("name = \"{j}\""),
            &format!("name = \"{j}{EVIL}\""),
            1,
        );
    }
    std::fs::write(dir.join("evil.toml"), &text).unwrap();
    let o = Command::new(env!("CARGO_BIN_EXE_kinodyn"))
        .args([
            "study",
            "--robot",
            "evil.toml",
            "--samples",
            "1001",
            "--out",
            "out",
        ])
        .current_dir(&dir)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = dir.join("out");
    let html = std::fs::read_to_string(out.join("viewer.html")).unwrap();
    assert!(!html.contains("<script>alert"), "markup reached the page");
    assert!(
        !html.contains("]]><!--"),
        "a comment opener reached the page"
    );
    assert_eq!(
        html.to_lowercase().matches("<script").count(),
        2,
        "the page's own two scripts only"
    );
    for name in ["trajectory", "torques", "tracking"] {
        let svg = std::fs::read_to_string(out.join(format!("{name}.svg"))).unwrap();
        let doc = roxmltree::Document::parse(&svg)
            .unwrap_or_else(|e| panic!("{name}.svg is not XML: {e}"));
        for node in doc.descendants().filter(|n| n.is_element()) {
            let tag = node.tag_name().name();
            assert!(
                !matches!(tag, "script" | "foreignObject" | "iframe" | "a"),
                "{name}.svg has a <{tag}> element"
            );
        }
        // the joint names are there as text (the trajectory's and the
        // tracking's panels name the joints), escaped in the file
        assert!(
            !svg.contains("<script>alert"),
            "{name}.svg carries raw markup"
        );
        if name != "torques" {
            assert!(
                svg.contains("&lt;script&gt;alert(1)&lt;/script&gt;&amp;"),
                "{name}.svg does not show the joint names escaped"
            );
        }
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert!(
        summary.to_string().contains("alert(1)"),
        "the summary keeps the names as data"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn names_that_would_break_a_csv_header_or_a_line_are_refused() {
    let dir = scratch("names");
    for (name, bad) in [("b1,x", "','"), ("b1\\\"x", "'\"'"), ("b1\\nx", "'\\n'")] {
        let text = scara_toml().replacen("name = \"b1\"", &format!("name = \"{name}\""), 1);
        std::fs::write(dir.join("bad.toml"), &text).unwrap();
        let o = Command::new(env!("CARGO_BIN_EXE_kinodyn"))
            .args(["fk", "--robot", "bad.toml", "--q", "0,0,0,0"])
            .current_dir(&dir)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(
            err.contains(&format!("name contains {bad}; it heads CSV columns")),
            "{name}: {err}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
