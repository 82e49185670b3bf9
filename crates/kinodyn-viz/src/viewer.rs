//! The self-contained HTML/WebGL2 viewer: one file with the page's own
//! script and the scene as inline JSON, opened from disk without a server.
//!
//! Everything the caller names (title, links, joints, plots) is untrusted
//! text: it reaches the page only as JSON strings inside a
//! `<script type="application/json">` block, with `<`, `>`, `&`, U+2028 and
//! U+2029 written as `\u` escapes (no text can close the script tag), and the
//! page puts it into the DOM with `textContent` only. The `<title>` text is
//! HTML-escaped.

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::Path;

use crate::error::VizError;
use crate::write::atomic_write;

/// The page's own JavaScript (WebGL2, no library).
const VIEWER_JS: &str = include_str!("viewer.js");

/// A triangle mesh attached to one link, drawn with Lambert + ambient light.
#[derive(Debug, Clone, PartialEq)]
pub struct ViewerMesh {
    /// Index into [`ViewerScene::links`] of the link the mesh moves with.
    pub link: usize,
    /// Vertex positions in the link frame, m.
    pub positions: Vec<[f32; 3]>,
    /// Triangles as indices into `positions`, counter-clockwise seen from outside.
    pub triangles: Vec<[u32; 3]>,
    /// Linear RGB colour, each channel in 0..=1.
    pub color: [f32; 3],
}

/// One joint shown in the page's table.
#[derive(Debug, Clone, PartialEq)]
pub struct ViewerJoint {
    /// The joint's name (untrusted text).
    pub name: String,
    /// `"m"` or `"rad"`: the SI unit of its values; the page shows mm and deg.
    /// Any other unit is shown as given.
    pub unit: String,
}

/// A time series shown under the 3D view, with a cursor that follows the slider.
#[derive(Debug, Clone, PartialEq)]
pub struct ViewerPlot {
    /// The plot's title (untrusted text).
    pub title: String,
    /// The unit of the values, shown with the title.
    pub unit: String,
    /// One value per frame (at [`ViewerScene::times`]); non-finite values leave a gap.
    pub values: Vec<f64>,
    /// An optional second series overlaid dashed (e.g. a second method): its label and values.
    pub second: Option<(String, Vec<f64>)>,
}

/// Everything the viewer page shows: the robot's meshes, its motion frame by
/// frame, and plots synchronised with the time slider.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ViewerScene {
    /// The page title, e.g. the model's name (untrusted text).
    pub title: String,
    /// Link names (untrusted text); `link_poses` has one pose per link and frame.
    pub links: Vec<String>,
    /// The joints whose values the table shows.
    pub joints: Vec<ViewerJoint>,
    /// Meshes, each attached to a link.
    pub meshes: Vec<ViewerMesh>,
    /// Frame times, s, finite and strictly increasing; at least one.
    pub times: Vec<f64>,
    /// Joint values, frames x joints, row-major, SI (m, rad).
    pub joint_values: Vec<f64>,
    /// Link poses, frames x links x 12: row-major 3x4 `[R | p]`, world <- link, p in m.
    pub link_poses: Vec<f32>,
    /// Tool poses, frames x 12, as `link_poses`.
    pub tool_poses: Vec<f32>,
    /// The base frame's pose (world <- base), row-major 3x4 `[R | p]`.
    pub base_pose: [f32; 12],
    /// Plots synchronised with the slider, e.g. the study's joint torques.
    pub plots: Vec<ViewerPlot>,
    /// The world's up direction (against gravity); the page shows it up and
    /// lays the ground grid across it. All zero means +z.
    pub up: [f32; 3],
}

/// The viewer page of `scene` as one self-contained HTML document (no
/// network, no external file): the scene is checked first.
///
/// # Errors
/// [`VizError::BadInput`] when the scene's lengths do not fit together
/// (frames x joints, frames x links x 12, frames x 12, one plot value per
/// frame), a mesh names a missing link or vertex, the times are not finite and
/// strictly increasing, or a joint value, pose or vertex is not finite.
pub fn viewer_html(scene: &ViewerScene) -> Result<String, VizError> {
    check(scene)?;
    let json = scene_json(scene);
    let mut html = String::with_capacity(json.len() + VIEWER_JS.len() + 4096);
    html.push_str(PAGE_HEAD);
    html.push_str("<title>");
    html.push_str(&html_escape(&scene.title));
    html.push_str(" \u{2014} kinodyn viewer</title>\n");
    html.push_str(PAGE_STYLE);
    html.push_str(PAGE_BODY);
    html.push_str("<script type=\"application/json\" id=\"scene-data\">");
    html.push_str(&json);
    html.push_str("</script>\n<script>\n");
    html.push_str(VIEWER_JS);
    html.push_str("\n</script>\n</body>\n</html>\n");
    Ok(html)
}

/// Write [`viewer_html`] of `scene` to `path`, under a temporary name in the
/// same folder renamed into place (readers see the old file or the new one).
///
/// # Errors
/// As [`viewer_html`], and [`VizError::Io`] when the file cannot be written.
pub fn write_viewer(scene: &ViewerScene, path: &Path) -> Result<(), VizError> {
    let html = viewer_html(scene)?;
    atomic_write(path, |file| {
        file.write_all(html.as_bytes())
            .map_err(|source| VizError::Io {
                path: path.to_path_buf(),
                source,
            })
    })
}

fn bad(msg: String) -> VizError {
    VizError::BadInput(format!("viewer scene: {msg}"))
}

fn check(scene: &ViewerScene) -> Result<(), VizError> {
    let frames = scene.times.len();
    if frames == 0 {
        return Err(bad("no frame times".into()));
    }
    if let Some(i) = scene.times.iter().position(|t| !t.is_finite()) {
        return Err(bad(format!("time {i} is not finite")));
    }
    if let Some(i) = scene.times.windows(2).position(|w| w[1] <= w[0]) {
        return Err(bad(format!(
            "times must increase strictly, but time {} = {} follows {}",
            i + 1,
            scene.times[i + 1],
            scene.times[i]
        )));
    }
    let expect = |what: &str, len: usize, want: usize, shape: &str| {
        if len == want {
            Ok(())
        } else {
            Err(bad(format!(
                "{what} has {len} values, expected {want} ({shape})"
            )))
        }
    };
    let (nj, nl) = (scene.joints.len(), scene.links.len());
    expect(
        "joint_values",
        scene.joint_values.len(),
        frames * nj,
        &format!("{frames} frames x {nj} joints"),
    )?;
    expect(
        "link_poses",
        scene.link_poses.len(),
        frames * nl * 12,
        &format!("{frames} frames x {nl} links x 12"),
    )?;
    expect(
        "tool_poses",
        scene.tool_poses.len(),
        frames * 12,
        &format!("{frames} frames x 12"),
    )?;
    if scene.joint_values.iter().any(|v| !v.is_finite()) {
        return Err(bad("a joint value is not finite".into()));
    }
    let poses = scene.link_poses.iter().chain(&scene.tool_poses);
    if poses.chain(&scene.base_pose).any(|v| !v.is_finite()) {
        return Err(bad("a pose has a non-finite entry".into()));
    }
    for (k, mesh) in scene.meshes.iter().enumerate() {
        if mesh.link >= nl {
            return Err(bad(format!(
                "mesh {k} is attached to link {} but there are {nl} links",
                mesh.link
            )));
        }
        let nv = mesh.positions.len();
        if let Some(t) = mesh.triangles.iter().flatten().find(|&&i| i as usize >= nv) {
            return Err(bad(format!(
                "mesh {k} has a triangle with vertex {t} but only {nv} vertices"
            )));
        }
        if mesh.positions.iter().flatten().any(|v| !v.is_finite()) {
            return Err(bad(format!("mesh {k} has a non-finite vertex")));
        }
        if mesh.color.iter().any(|c| !c.is_finite()) {
            return Err(bad(format!("mesh {k} has a non-finite colour")));
        }
    }
    for plot in &scene.plots {
        expect(
            &format!("plot '{}'", plot.title),
            plot.values.len(),
            frames,
            "one per frame",
        )?;
        if let Some((label, values)) = &plot.second {
            expect(
                &format!("plot '{}', series '{label}'", plot.title),
                values.len(),
                frames,
                "one per frame",
            )?;
        }
    }
    Ok(())
}

/// `&`, `<`, `>`, `"` and `'` as character references.
fn html_escape(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// A JSON string literal that is also safe inside an HTML `<script>` element.
fn json_str(out: &mut String, s: &str) {
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '<' => out.push_str("\\u003c"),
            '>' => out.push_str("\\u003e"),
            '&' => out.push_str("\\u0026"),
            '\u{2028}' => out.push_str("\\u2028"),
            '\u{2029}' => out.push_str("\\u2029"),
            c if (c as u32) < 0x20 => {
                let _ = write!(out, "\\u{:04x}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
}

/// A number in its shortest round-trip form; `null` when not finite.
fn json_f64(out: &mut String, v: f64) {
    if !v.is_finite() {
        out.push_str("null");
    } else if v == 0.0 || (1e-5..1e16).contains(&v.abs()) {
        let _ = write!(out, "{v}");
    } else {
        let _ = write!(out, "{v:e}");
    }
}

fn json_f32(out: &mut String, v: f32) {
    if !v.is_finite() {
        out.push_str("null");
    } else if v == 0.0 || (1e-5..1e16).contains(&v.abs()) {
        let _ = write!(out, "{v}");
    } else {
        let _ = write!(out, "{v:e}");
    }
}

fn json_list<T>(out: &mut String, items: &[T], mut each: impl FnMut(&mut String, &T)) {
    out.push('[');
    for (i, item) in items.iter().enumerate() {
        if i > 0 {
            out.push(',');
        }
        each(out, item);
    }
    out.push(']');
}

fn json_f64s(out: &mut String, v: &[f64]) {
    json_list(out, v, |o, &x| json_f64(o, x));
}

fn json_f32s(out: &mut String, v: &[f32]) {
    json_list(out, v, |o, &x| json_f32(o, x));
}

fn scene_json(scene: &ViewerScene) -> String {
    let mut o = String::with_capacity(
        64 + 20 * (scene.joint_values.len() + scene.link_poses.len() + scene.tool_poses.len()),
    );
    o.push_str("{\"title\":");
    json_str(&mut o, &scene.title);
    o.push_str(",\"links\":");
    json_list(&mut o, &scene.links, |o, s| json_str(o, s));
    o.push_str(",\"joints\":");
    json_list(&mut o, &scene.joints, |o, j| {
        o.push_str("{\"name\":");
        json_str(o, &j.name);
        o.push_str(",\"unit\":");
        json_str(o, &j.unit);
        o.push('}');
    });
    o.push_str(",\"meshes\":");
    json_list(&mut o, &scene.meshes, |o, m| {
        let _ = write!(o, "{{\"link\":{},\"positions\":", m.link);
        let flat: Vec<f32> = m.positions.iter().flatten().copied().collect();
        json_f32s(o, &flat);
        o.push_str(",\"triangles\":");
        json_list(o, &m.triangles, |o, t| {
            let _ = write!(o, "{},{},{}", t[0], t[1], t[2]);
        });
        o.push_str(",\"color\":");
        json_f32s(o, &m.color);
        o.push('}');
    });
    o.push_str(",\"up\":");
    json_f32s(&mut o, &scene.up);
    o.push_str(",\"times\":");
    json_f64s(&mut o, &scene.times);
    o.push_str(",\"jointValues\":");
    json_f64s(&mut o, &scene.joint_values);
    o.push_str(",\"linkPoses\":");
    json_f32s(&mut o, &scene.link_poses);
    o.push_str(",\"toolPoses\":");
    json_f32s(&mut o, &scene.tool_poses);
    o.push_str(",\"basePose\":");
    json_f32s(&mut o, &scene.base_pose);
    o.push_str(",\"plots\":");
    json_list(&mut o, &scene.plots, |o, p| {
        o.push_str("{\"title\":");
        json_str(o, &p.title);
        o.push_str(",\"unit\":");
        json_str(o, &p.unit);
        o.push_str(",\"values\":");
        json_f64s(o, &p.values);
        o.push_str(",\"second\":");
        match &p.second {
            None => o.push_str("null"),
            Some((label, values)) => {
                o.push_str("{\"label\":");
                json_str(o, label);
                o.push_str(",\"values\":");
                json_f64s(o, values);
                o.push('}');
            }
        }
        o.push('}');
    });
    o.push('}');
    o
}

const PAGE_HEAD: &str = r#"<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<meta http-equiv="Content-Security-Policy" content="default-src 'none'; script-src 'unsafe-inline'; style-src 'unsafe-inline'; img-src data: blob:">
"#;

const PAGE_STYLE: &str = r#"<style>
html, body { margin: 0; height: 100%; font: 13px/1.35 system-ui, sans-serif; color: #222; background: #f4f4f2; }
#app { display: flex; flex-direction: column; height: 100%; }
#bar { display: flex; flex-wrap: wrap; gap: 10px; align-items: center; padding: 6px 10px; background: #fff; border-bottom: 1px solid #ccc; }
#bar h1 { font-size: 15px; margin: 0 12px 0 0; }
#slider { flex: 1; min-width: 160px; }
#time { font-variant-numeric: tabular-nums; min-width: 6em; }
#main { display: flex; flex: 1; min-height: 0; }
#view { position: relative; flex: 1; min-width: 0; }
#gl { display: block; width: 100%; height: 100%; background: #e8ecef; }
#glmsg { position: absolute; inset: 20px; padding: 20px; background: #fff3f0; border: 2px solid #c33; color: #800; font-size: 16px; }
#hint { position: absolute; left: 8px; bottom: 6px; color: #666; font-size: 11px; pointer-events: none; }
#side { width: 360px; overflow-y: auto; padding: 8px 10px; background: #fff; border-left: 1px solid #ccc; }
#side h2 { font-size: 13px; margin: 8px 0 4px; }
table { border-collapse: collapse; width: 100%; font-variant-numeric: tabular-nums; }
td { padding: 1px 4px; border-bottom: 1px solid #eee; }
td.v { text-align: right; white-space: nowrap; }
.plot { margin: 6px 0; }
.plot canvas { display: block; width: 100%; height: 140px; }
.plot .ptitle { font-weight: 600; }
</style>
</head>
"#;

const PAGE_BODY: &str = r#"<body>
<div id="app">
<div id="bar">
<h1 id="title"></h1>
<button id="play" type="button">Pause</button>
<label>speed <select id="speed"><option value="0.1">0.1x</option><option value="0.25">0.25x</option><option value="0.5">0.5x</option><option value="1" selected>1x</option><option value="2">2x</option><option value="4">4x</option></select></label>
<input id="slider" type="range" step="any" aria-label="time">
<span id="time"></span>
<label><input id="frames" type="checkbox"> link frames</label>
</div>
<div id="main">
<div id="view"><canvas id="gl"></canvas><div id="glmsg" hidden></div><div id="hint">drag: orbit, wheel: zoom, shift-drag or right-drag: pan</div></div>
<div id="side">
<h2>Joints</h2>
<table id="joints"></table>
<h2>Tool</h2>
<table id="tool"></table>
<div id="plots"></div>
</div>
</div>
</div>
"#;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn script_cannot_close_its_element() {
        let js = VIEWER_JS.to_ascii_lowercase();
        assert!(!js.contains("</script"));
        assert!(!js.contains("<!--"));
    }

    #[test]
    fn json_strings_escape_markup() {
        let mut o = String::new();
        json_str(&mut o, "</script>&\u{2028}\u{2029}\"\\\n");
        assert_eq!(o, r#""\u003c/script\u003e\u0026\u2028\u2029\"\\\u000a""#);
    }

    #[test]
    fn numbers_round_trip() {
        let mut o = String::new();
        json_f64s(&mut o, &[0.0, -0.0, 0.1, 1e-20, 1e300, f64::NAN]);
        assert_eq!(o, "[0,-0,0.1,1e-20,1e300,null]");
    }
}
