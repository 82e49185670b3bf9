//! The viewer page: self-contained, carries the data, escapes untrusted text.

use kinodyn_viz::{
    ViewerJoint, ViewerMesh, ViewerPlot, ViewerScene, VizError, viewer_html, write_viewer,
};

const EVIL: &str = "<script>alert(1)</script>";
const IDENTITY: [f32; 12] = [1., 0., 0., 0., 0., 1., 0., 0., 0., 0., 1., 0.];

/// Two links, one prismatic and one revolute joint, three frames.
fn scene(title: &str, link_name: &str) -> ViewerScene {
    let times = vec![0.0, 0.5, 1.0];
    let mut joint_values = vec![];
    let mut link_poses = vec![];
    let mut tool_poses = vec![];
    for (f, &t) in times.iter().enumerate() {
        joint_values.extend([0.25 * t, 0.125 * f as f64]);
        for l in 0..2 {
            let mut p = IDENTITY;
            p[3] = (0.25 * t) as f32 + l as f32;
            link_poses.extend(p);
        }
        let mut p = IDENTITY;
        p[11] = 0.75;
        tool_poses.extend(p);
    }
    ViewerScene {
        title: title.into(),
        links: vec![link_name.into(), "link two".into()],
        joints: vec![
            ViewerJoint {
                name: link_name.into(),
                unit: "m".into(),
            },
            ViewerJoint {
                name: "theta2".into(),
                unit: "rad".into(),
            },
        ],
        meshes: vec![ViewerMesh {
            link: 1,
            positions: vec![[0., 0., 0.], [1., 0., 0.], [0., 1., 0.]],
            triangles: vec![[0, 1, 2]],
            color: [0.5, 0.25, 1.0],
        }],
        times,
        joint_values,
        link_poses,
        tool_poses,
        base_pose: IDENTITY,
        up: [0.0, 0.0, 1.0],
        plots: vec![ViewerPlot {
            title: link_name.into(),
            unit: "N m".into(),
            values: vec![1.5, f64::NAN, -2.5],
            second: Some((link_name.into(), vec![1.0, 2.0, 3.0])),
        }],
    }
}

/// The text of the `<script type="application/json">` block.
fn json_block(html: &str) -> &str {
    let open = "<script type=\"application/json\" id=\"scene-data\">";
    let start = html.find(open).map(|i| i + open.len()).unwrap_or(0);
    let end = html[start..]
        .find("</script>")
        .map_or(html.len(), |i| start + i);
    &html[start..end]
}

#[test]
fn page_is_self_contained() -> Result<(), VizError> {
    let html = viewer_html(&scene("SCARA", "b1"))?;
    let lower = html.to_ascii_lowercase();
    assert!(lower.starts_with("<!doctype html>"));
    for banned in [
        "src=",
        "href=",
        "http://",
        "https://",
        "fetch(",
        "xmlhttprequest",
        "import(",
        "@import",
        "url(",
        "websocket",
        "file://",
    ] {
        assert!(!lower.contains(banned), "the page contains {banned:?}");
    }
    // exactly the data block and the page's own script
    assert_eq!(lower.matches("<script").count(), 2);
    assert_eq!(lower.matches("</script>").count(), 2);
    assert!(html.contains("getContext('webgl2'"));
    assert!(html.contains("WebGL2 is not available"));
    Ok(())
}

#[test]
fn page_carries_the_data() -> Result<(), VizError> {
    let html = viewer_html(&scene("SCARA", "b1"))?;
    let json = json_block(&html);
    assert!(json.starts_with("{\"title\":\"SCARA\""));
    assert!(json.contains("\"times\":[0,0.5,1]"));
    assert!(json.contains("\"jointValues\":[0,0,0.125,0.125,0.25,0.25]"));
    assert!(json.contains("\"triangles\":[0,1,2]"));
    assert!(json.contains("\"color\":[0.5,0.25,1]"));
    assert!(json.contains("\"values\":[1.5,null,-2.5]"));
    assert!(json.contains("\"second\":{\"label\":\"b1\",\"values\":[1,2,3]}"));
    assert!(json.contains("\"unit\":\"rad\""));
    assert!(html.contains("<title>SCARA \u{2014} kinodyn viewer</title>"));
    Ok(())
}

#[test]
fn untrusted_names_stay_text() -> Result<(), VizError> {
    let html = viewer_html(&scene(EVIL, EVIL))?;
    assert!(!html.contains(EVIL), "the raw string is in the page");
    assert!(!html.contains("<script>alert"));
    assert!(
        html.contains(
            "<title>&lt;script&gt;alert(1)&lt;/script&gt; \u{2014} kinodyn viewer</title>"
        )
    );
    let json = json_block(&html);
    let escaped = r"\u003cscript\u003ealert(1)\u003c/script\u003e";
    // title, link, joint, plot title and second label
    assert_eq!(json.matches(escaped).count(), 5);
    // outside the title and the JSON block the name does not appear at all
    let outside = html.replace(json, "");
    assert_eq!(outside.matches("alert(1)").count(), 1);
    // the page's script puts names into the DOM as text only
    assert!(!html.contains("innerHTML"));
    assert!(!html.contains("outerHTML"));
    assert!(!html.contains("insertAdjacentHTML"));
    assert!(!html.contains("document.write"));
    Ok(())
}

#[test]
fn other_dangerous_characters_are_escaped() -> Result<(), VizError> {
    let html = viewer_html(&scene("a&b \u{2028}\u{2029} \"q\" <!-- x", "</SCRIPT >"))?;
    let json = json_block(&html);
    assert!(json.contains(r#""a\u0026b \u2028\u2029 \"q\" \u003c!-- x""#));
    assert!(json.contains(r#""\u003c/SCRIPT \u003e""#));
    assert!(!json.contains('\u{2028}') && !json.contains('\u{2029}'));
    assert!(!html.to_ascii_lowercase().contains("</script >"));
    Ok(())
}

/// A change that makes a scene invalid.
type Spoil = fn(&mut ViewerScene);

#[test]
fn bad_scenes_are_errors() {
    let cases: Vec<(Spoil, &str)> = vec![
        (|s| s.times.clear(), "no frame times"),
        (|s| s.times[1] = 0.0, "increase strictly"),
        (|s| s.times[2] = f64::NAN, "not finite"),
        (
            |s| s.joint_values.pop().map_or((), drop),
            "joint_values has 5 values, expected 6",
        ),
        (
            |s| s.link_poses.push(0.0),
            "link_poses has 73 values, expected 72",
        ),
        (
            |s| s.tool_poses.clear(),
            "tool_poses has 0 values, expected 36",
        ),
        (|s| s.meshes[0].link = 2, "attached to link 2"),
        (|s| s.meshes[0].triangles[0][2] = 3, "vertex 3"),
        (|s| s.plots[0].values.push(0.0), "one per frame"),
        (
            |s| s.joint_values[0] = f64::INFINITY,
            "joint value is not finite",
        ),
        (|s| s.base_pose[3] = f32::NAN, "non-finite"),
    ];
    for (spoil, message) in cases {
        let mut s = scene("t", "l");
        spoil(&mut s);
        match viewer_html(&s) {
            Err(VizError::BadInput(m)) => assert!(m.contains(message), "{m:?} lacks {message:?}"),
            other => panic!("expected BadInput({message}), got {other:?}"),
        }
    }
}

#[test]
fn write_viewer_writes_the_page() -> Result<(), VizError> {
    let dir = std::env::temp_dir().join(format!("kinodyn-viewer-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|source| VizError::Io {
        path: dir.clone(),
        source,
    })?;
    let path = dir.join("viewer.html");
    let s = scene("on disk", "b1");
    write_viewer(&s, &path)?;
    let read = std::fs::read_to_string(&path).map_err(|source| VizError::Io {
        path: path.clone(),
        source,
    })?;
    assert_eq!(read, viewer_html(&s)?);
    let leftovers = std::fs::read_dir(&dir)
        .map(|d| d.filter_map(Result::ok).count())
        .unwrap_or(0);
    assert_eq!(leftovers, 1, "a temporary file was left behind");
    let _ = std::fs::remove_dir_all(&dir);
    Ok(())
}
