//! A small software rasteriser for still pictures of a robot: shaded
//! triangle meshes, coordinate-frame lines and a ground grid, seen through a
//! perspective camera, with a z-buffer and 2x2 supersampling.
//!
//! The input is plain data (positions, triangles, 4x4 poses), so the crate
//! stays independent of `kinodyn`. Triangles are lit from both sides (the
//! normal is turned towards the camera); closed meshes are back-face culled
//! with their winding found from their signed volume, open meshes are drawn
//! two-sided, so meshes of either winding look the same. Triangles and lines
//! crossing the near plane (at 1e-3 of the eye-target distance) are clipped
//! against it, not discarded.

use std::collections::HashMap;
use std::io::{BufWriter, Write};
use std::path::Path;

use plotters::prelude::{BitMapBackend, IntoDrawingArea};
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{FontStyle, IntoFont, RGBColor, TextStyle};

use crate::error::VizError;
use crate::render::{FAMILY, ensure_fonts};
use crate::write::{atomic_write, halve_in_place};

/// Largest accepted image side in pixels.
const MAX_SIDE: u32 = 16_384;

/// Supersampled images above this many pixels are rendered without supersampling.
const MAX_SUPERSAMPLED_PIXELS: u64 = 40_000_000;

/// Near-plane distance as a fraction of the eye-to-target distance.
const NEAR_FRACTION: f64 = 1e-3;

/// Lines win depth ties against surfaces they lie on by this relative margin
/// of `1/z`.
const LINE_DEPTH_BIAS: f32 = 2e-3;

/// A triangle mesh placed in the world.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneMesh {
    /// Vertex positions in the mesh's own frame.
    pub positions: Vec<[f32; 3]>,
    /// Triangles as indices into `positions`; either winding is fine.
    pub triangles: Vec<[u32; 3]>,
    /// Base colour, 0..1 per channel (sRGB), as shown where fully lit.
    pub color: [f32; 3],
    /// World <- mesh transform, row-major homogeneous (the last row is ignored).
    pub pose: [[f64; 4]; 4],
}

/// A straight line segment drawn with a constant screen width.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneLine {
    /// Start point in world coordinates.
    pub a: [f64; 3],
    /// End point in world coordinates.
    pub b: [f64; 3],
    /// Colour, 0..1 per channel.
    pub color: [f32; 3],
    /// Width in pixels of the final image.
    pub width_px: f32,
}

/// Most grid lines on each side of a [`Ground`] grid's centre.
pub const MAX_GRID_LINES: f64 = 1000.0;

/// A square grid of lines on the plane `dot(p, up) = height`, drawn with
/// depth test (so the scene hides it). `spacing` must be positive and
/// `half_extent / spacing` at most [`MAX_GRID_LINES`].
#[derive(Debug, Clone, PartialEq)]
pub struct Ground {
    /// Normal of the ground plane (need not be unit length).
    pub up: [f64; 3],
    /// Height of the plane along the unit `up`.
    pub height: f64,
    /// Distance between grid lines.
    pub spacing: f64,
    /// The grid is centred on this point's projection onto the plane
    /// (snapped to the spacing).
    pub centre: [f64; 3],
    /// Half the side of the square grid.
    pub half_extent: f64,
}

/// Everything drawn in one picture.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Scene {
    /// Shaded triangle meshes.
    pub meshes: Vec<SceneMesh>,
    /// Lines (e.g. coordinate frames: x red, y green, z blue; see [`frame_lines`]).
    pub lines: Vec<SceneLine>,
    /// An optional ground grid, drawn with depth test.
    pub ground: Option<Ground>,
    /// An optional title, drawn at the top centre in DejaVu Sans.
    pub title: Option<String>,
}

/// A perspective pin-hole camera.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Position of the eye.
    pub eye: [f64; 3],
    /// The point looked at (centre of the image).
    pub target: [f64; 3],
    /// Approximate up direction of the image (need not be perpendicular to the view).
    pub up: [f64; 3],
    /// Vertical field of view in degrees, in (0, 180).
    pub fov_y_deg: f64,
}

/// Vertical field of view used by [`Camera::fit`], degrees.
pub const FIT_FOV_Y_DEG: f64 = 30.0;

/// Fraction of extra room [`Camera::fit`] leaves around the box.
const FIT_MARGIN: f64 = 1.08;

impl Camera {
    /// A camera looking along `view_dir` at the box `[bounds_min, bounds_max]`,
    /// far enough away that all eight corners are inside the vertical field of
    /// view [`FIT_FOV_Y_DEG`] with a margin (and so inside any image at least
    /// as wide as tall). If `up` is parallel to `view_dir` another up is chosen;
    /// a zero `view_dir` looks along -y. A box of zero size gets distance 1.
    pub fn fit(
        bounds_min: [f64; 3],
        bounds_max: [f64; 3],
        view_dir: [f64; 3],
        up: [f64; 3],
    ) -> Camera {
        let centre = scale(add(bounds_min, bounds_max), 0.5);
        let f = normalize(view_dir).unwrap_or([0.0, -1.0, 0.0]);
        let up = pick_up(f, up);
        let (r, u) = side_and_up(f, up);
        let t = (FIT_FOV_Y_DEG.to_radians() / 2.0).tan() / FIT_MARGIN;
        let mut d: f64 = 0.0;
        for i in 0..8 {
            let corner = [
                if i & 1 == 0 {
                    bounds_min[0]
                } else {
                    bounds_max[0]
                },
                if i & 2 == 0 {
                    bounds_min[1]
                } else {
                    bounds_max[1]
                },
                if i & 4 == 0 {
                    bounds_min[2]
                } else {
                    bounds_max[2]
                },
            ];
            let c = sub(corner, centre);
            let (x, y, z) = (dot(c, r), dot(c, u), dot(c, f));
            // Need |x| <= t (d + z) and |y| <= t (d + z), and the corner in front.
            d = d.max(x.abs() / t - z).max(y.abs() / t - z).max(-z * 1.5);
        }
        if !(d.is_finite() && d > 0.0) {
            d = 1.0;
        }
        Camera {
            eye: sub(centre, scale(f, d)),
            target: centre,
            up,
            fov_y_deg: FIT_FOV_Y_DEG,
        }
    }
}

/// The identity pose (world = mesh frame).
pub const IDENTITY_POSE: [[f64; 4]; 4] = [
    [1.0, 0.0, 0.0, 0.0],
    [0.0, 1.0, 0.0, 0.0],
    [0.0, 0.0, 1.0, 0.0],
    [0.0, 0.0, 0.0, 1.0],
];

impl SceneMesh {
    /// An axis-aligned box (in the mesh frame) from `min` to `max`: 8 vertices, 12 triangles.
    pub fn cuboid(min: [f32; 3], max: [f32; 3], color: [f32; 3], pose: [[f64; 4]; 4]) -> SceneMesh {
        let positions = (0..8)
            .map(|i| {
                [
                    if i & 1 == 0 { min[0] } else { max[0] },
                    if i & 2 == 0 { min[1] } else { max[1] },
                    if i & 4 == 0 { min[2] } else { max[2] },
                ]
            })
            .collect();
        let quads: [[u32; 4]; 6] = [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ];
        let triangles = quads
            .iter()
            .flat_map(|q| [[q[0], q[1], q[2]], [q[0], q[2], q[3]]])
            .collect();
        SceneMesh {
            positions,
            triangles,
            color,
            pose,
        }
    }

    /// A closed prism with a regular `sides`-gon (at least 3) of circumradius
    /// `radius` in the mesh x-y plane, from z = `z0` to z = `z1`: a cylinder
    /// look-alike.
    pub fn prism(
        radius: f32,
        z0: f32,
        z1: f32,
        sides: u32,
        color: [f32; 3],
        pose: [[f64; 4]; 4],
    ) -> SceneMesh {
        let n = sides.max(3);
        let mut positions = Vec::with_capacity(2 * n as usize + 2);
        for i in 0..n {
            let a = std::f32::consts::TAU * i as f32 / n as f32;
            let (x, y) = (radius * a.cos(), radius * a.sin());
            positions.push([x, y, z0]);
            positions.push([x, y, z1]);
        }
        positions.push([0.0, 0.0, z0]);
        positions.push([0.0, 0.0, z1]);
        let (c0, c1) = (2 * n, 2 * n + 1);
        let mut triangles = Vec::with_capacity(4 * n as usize);
        for i in 0..n {
            let j = (i + 1) % n;
            let (a0, a1, b0, b1) = (2 * i, 2 * i + 1, 2 * j, 2 * j + 1);
            triangles.push([a0, b0, b1]);
            triangles.push([a0, b1, a1]);
            triangles.push([c0, b0, a0]);
            triangles.push([c1, a1, b1]);
        }
        SceneMesh {
            positions,
            triangles,
            color,
            pose,
        }
    }
}

impl Ground {
    /// A grid under the scene's meshes: on the plane through their lowest point
    /// along `up`, centred under their bounding box and reaching `margin`
    /// times its size beyond it on every side. `None` if the scene has no vertex.
    pub fn below(scene: &Scene, up: [f64; 3], spacing: f64, margin: f64) -> Option<Ground> {
        let (lo, hi) = scene.bounds()?;
        let n = normalize(up)?;
        let mut height = f64::INFINITY;
        for m in &scene.meshes {
            for p in &m.positions {
                height = height.min(dot(transform(&m.pose, p), n));
            }
        }
        let size = norm(sub(hi, lo));
        Some(Ground {
            up: n,
            height,
            spacing,
            centre: scale(add(lo, hi), 0.5),
            half_extent: size * (0.5 + margin),
        })
    }
}

impl Scene {
    /// The world-space bounding box of all mesh vertices and line end points,
    /// or `None` if there are none.
    pub fn bounds(&self) -> Option<([f64; 3], [f64; 3])> {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        let mut any = false;
        let mut grow = |p: [f64; 3]| {
            any = true;
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        };
        for m in &self.meshes {
            for p in &m.positions {
                grow(transform(&m.pose, p));
            }
        }
        for l in &self.lines {
            grow(l.a);
            grow(l.b);
        }
        any.then_some((lo, hi))
    }
}

/// Three lines of a coordinate frame with origin and axes taken from the
/// row-major homogeneous `pose` (world <- frame): x red, y green, z blue,
/// each `length` long and `width_px` wide.
pub fn frame_lines(pose: &[[f64; 4]; 4], length: f64, width_px: f32) -> Vec<SceneLine> {
    let o = [pose[0][3], pose[1][3], pose[2][3]];
    let colors = [[0.85, 0.1, 0.1], [0.1, 0.65, 0.15], [0.1, 0.25, 0.9]];
    (0..3)
        .map(|k| {
            let axis = [pose[0][k], pose[1][k], pose[2][k]];
            SceneLine {
                a: o,
                b: add(o, scale(axis, length)),
                color: colors[k],
                width_px,
            }
        })
        .collect()
}

/// Render `scene` as a `width` x `height` RGB8 image (row-major, top row first).
///
/// An empty scene gives the background gradient (plus ground and title if
/// set). Errors: non-finite coordinates, poses or camera values, triangle
/// indices out of range, a camera whose eye equals its target or whose field
/// of view is outside (0, 180) degrees, and image sides of 0 or above 16384.
/// Degenerate triangles are skipped.
pub fn render_rgb(
    scene: &Scene,
    camera: &Camera,
    width: u32,
    height: u32,
) -> Result<Vec<u8>, VizError> {
    let mut target = None;
    render_into(scene, camera, width, height, &mut target)?;
    Ok(target.map(|t| t.color).unwrap_or_default())
}

/// [`render_rgb`] into `target`'s buffers (reused when they have the size
/// of this image, so a second image of the same size touches no fresh
/// memory); the image is `target.color` afterwards.
fn render_into(
    scene: &Scene,
    camera: &Camera,
    width: u32,
    height: u32,
    target: &mut Option<Target>,
) -> Result<(), VizError> {
    validate(scene, camera, width, height)?;
    let ss: u32 = if u64::from(width) * u64::from(height) * 4 <= MAX_SUPERSAMPLED_PIXELS {
        2
    } else {
        1
    };
    let view = View::new(camera, width * ss, height * ss)?;
    let (w, h) = ((width * ss) as usize, (height * ss) as usize);
    let target = match target {
        Some(t) if t.w == w && t.h == h => {
            t.reset();
            t
        }
        other => other.insert(Target::new(width * ss, height * ss)),
    };
    if let Some(g) = &scene.ground {
        draw_ground(target, &view, g, ss as f32);
    }
    for m in &scene.meshes {
        draw_mesh(target, &view, m);
    }
    for l in &scene.lines {
        draw_line(target, &view, l.a, l.b, l.color, l.width_px * ss as f32);
    }
    if ss == 2 {
        halve_in_place(&mut target.color, target.w, target.h);
    }
    if let Some(title) = scene.title.as_deref().filter(|t| !t.is_empty()) {
        draw_title(&mut target.color, width, height, title)?;
    }
    Ok(())
}

/// Render `scene` (see [`render_rgb`]) and write it as a PNG at `path`,
/// under a temporary name renamed into place.
pub fn write_scene_png(
    scene: &Scene,
    camera: &Camera,
    path: &Path,
    width: u32,
    height: u32,
) -> Result<(), VizError> {
    let rgb = render_rgb(scene, camera, width, height)?;
    atomic_write(path, |file| {
        let mut w = BufWriter::new(file);
        encode_rgb_png(&rgb, width, height, &mut w, path)?;
        w.flush().map_err(|source| VizError::Io {
            path: path.to_path_buf(),
            source,
        })
    })
}

/// Render `scene` (see [`render_rgb`]) as PNG bytes, without touching the
/// file system (so a caller can draw it early and write it later).
pub fn render_scene_png(
    scene: &Scene,
    camera: &Camera,
    width: u32,
    height: u32,
) -> Result<Vec<u8>, VizError> {
    let rgb = render_rgb(scene, camera, width, height)?;
    let mut out = Vec::with_capacity(rgb.len() / 8);
    encode_rgb_png(&rgb, width, height, &mut out, Path::new("<memory>"))?;
    Ok(out)
}

/// [`render_scene_png`] of several scenes of the same size, drawn one after
/// the other in the same buffers (the bytes are the same as one call each).
pub fn render_scene_pngs(
    scenes: &[(&Scene, &Camera)],
    width: u32,
    height: u32,
) -> Result<Vec<Vec<u8>>, VizError> {
    let mut target = None;
    let mut pngs = Vec::with_capacity(scenes.len());
    for (scene, camera) in scenes {
        render_into(scene, camera, width, height, &mut target)?;
        let rgb = target.as_ref().map_or(&[][..], |t| &t.color[..]);
        let mut out = Vec::with_capacity(rgb.len() / 8);
        encode_rgb_png(rgb, width, height, &mut out, Path::new("<memory>"))?;
        pngs.push(out);
    }
    Ok(pngs)
}

fn encode_rgb_png(
    rgb: &[u8],
    width: u32,
    height: u32,
    out: &mut dyn Write,
    path: &Path,
) -> Result<(), VizError> {
    let png_err = |e: png::EncodingError| VizError::Png {
        path: path.to_path_buf(),
        msg: e.to_string(),
    };
    let mut encoder = png::Encoder::new(out, width, height);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_compression(png::Compression::Fast);
    // Sub suits the smooth shading and gradient (files ~1 % larger than
    // adaptive filtering, encoding about twice as fast).
    encoder.set_filter(png::Filter::Sub);
    let mut writer = encoder.write_header().map_err(png_err)?;
    writer.write_image_data(rgb).map_err(png_err)?;
    writer.finish().map_err(png_err)
}

// ---------------------------------------------------------------- checks

fn finite3(p: [f64; 3]) -> bool {
    p.iter().all(|v| v.is_finite())
}

fn validate(scene: &Scene, camera: &Camera, width: u32, height: u32) -> Result<(), VizError> {
    let bad = |s: String| Err(VizError::BadInput(s));
    if width == 0 || height == 0 || width > MAX_SIDE || height > MAX_SIDE {
        return bad(format!(
            "image size {width}x{height}: each side must be 1 to {MAX_SIDE} pixels"
        ));
    }
    if !(finite3(camera.eye) && finite3(camera.target) && finite3(camera.up)) {
        return bad("camera eye, target and up must be finite".into());
    }
    if !(camera.fov_y_deg > 0.0 && camera.fov_y_deg < 180.0) {
        return bad(format!(
            "camera field of view {} deg must be in (0, 180)",
            camera.fov_y_deg
        ));
    }
    for (i, m) in scene.meshes.iter().enumerate() {
        if !m.pose.iter().flatten().all(|v| v.is_finite()) {
            return bad(format!("mesh {i}: pose is not finite"));
        }
        if !m.color.iter().all(|v| v.is_finite()) {
            return bad(format!("mesh {i}: colour is not finite"));
        }
        if let Some(k) = m
            .positions
            .iter()
            .position(|p| !p.iter().all(|v| v.is_finite()))
        {
            return bad(format!("mesh {i}: vertex {k} is not finite"));
        }
        let n = m.positions.len();
        if let Some(k) = m
            .triangles
            .iter()
            .position(|t| t.iter().any(|&v| v as usize >= n))
        {
            return bad(format!(
                "mesh {i}: triangle {k} indexes past the {n} vertices"
            ));
        }
    }
    for (i, l) in scene.lines.iter().enumerate() {
        if !(finite3(l.a)
            && finite3(l.b)
            && l.width_px.is_finite()
            && l.color.iter().all(|v| v.is_finite()))
        {
            return bad(format!(
                "line {i}: end points, width and colour must be finite"
            ));
        }
    }
    if let Some(g) = &scene.ground {
        if !(finite3(g.up)
            && finite3(g.centre)
            && g.height.is_finite()
            && g.spacing.is_finite()
            && g.half_extent.is_finite())
        {
            return bad("ground: all values must be finite".into());
        }
        if normalize(g.up).is_none() || g.spacing <= 0.0 || g.half_extent < 0.0 {
            return bad(format!(
                "ground: up must be non-zero, spacing ({}) positive and half extent ({}) >= 0",
                g.spacing, g.half_extent
            ));
        }
        if g.half_extent / g.spacing > MAX_GRID_LINES {
            return bad(format!(
                "ground: half extent / spacing = {} exceeds {MAX_GRID_LINES} lines",
                g.half_extent / g.spacing
            ));
        }
    }
    Ok(())
}

// ---------------------------------------------------------------- vectors

fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn scale(a: [f64; 3], s: f64) -> [f64; 3] {
    [a[0] * s, a[1] * s, a[2] * s]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

fn normalize(a: [f64; 3]) -> Option<[f64; 3]> {
    let n = norm(a);
    (n > 1e-300 && n.is_finite()).then(|| scale(a, 1.0 / n))
}

fn transform(pose: &[[f64; 4]; 4], p: &[f32; 3]) -> [f64; 3] {
    let p = [f64::from(p[0]), f64::from(p[1]), f64::from(p[2])];
    let row = |r: &[f64; 4]| r[0] * p[0] + r[1] * p[1] + r[2] * p[2] + r[3];
    [row(&pose[0]), row(&pose[1]), row(&pose[2])]
}

/// `up` unless it is (nearly) parallel to the unit `f`; then a world axis that is not.
fn pick_up(f: [f64; 3], up: [f64; 3]) -> [f64; 3] {
    if let Some(u) = normalize(up) {
        if norm(cross(f, u)) > 1e-6 {
            return u;
        }
    }
    [[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]]
        .into_iter()
        .find(|a| norm(cross(f, *a)) > 0.5)
        .unwrap_or([0.0, 0.0, 1.0])
}

/// Image right and up for the unit view direction `f` and a non-parallel `up`.
fn side_and_up(f: [f64; 3], up: [f64; 3]) -> ([f64; 3], [f64; 3]) {
    let r = normalize(cross(f, up)).unwrap_or([1.0, 0.0, 0.0]);
    (r, cross(r, f))
}

// ---------------------------------------------------------------- camera

/// The camera as a world -> image mapping, with the lights in world space.
struct View {
    eye: [f64; 3],
    right: [f64; 3],
    up: [f64; 3],
    fwd: [f64; 3],
    focal: f64,
    cx: f64,
    cy: f64,
    near: f64,
    key: [f64; 3],
    fill: [f64; 3],
}

/// A vertex after the view transform: image-space x, y and depth z (> near).
#[derive(Clone, Copy, Debug)]
struct Cam {
    x: f64,
    y: f64,
    z: f64,
}

/// A projected vertex: pixel coordinates and 1/z.
#[derive(Clone, Copy, Debug)]
struct Screen {
    x: f32,
    y: f32,
    iz: f32,
}

impl View {
    fn new(c: &Camera, w: u32, h: u32) -> Result<View, VizError> {
        let dist = norm(sub(c.target, c.eye));
        let fwd = normalize(sub(c.target, c.eye))
            .filter(|_| dist > 0.0)
            .ok_or_else(|| VizError::BadInput("camera eye and target coincide".into()))?;
        let (right, up) = side_and_up(fwd, pick_up(fwd, c.up));
        let focal = f64::from(h) / 2.0 / (c.fov_y_deg.to_radians() / 2.0).tan();
        // Key light from above, front and a little right of the camera; fill
        // from the lower left. Directions point towards the lights.
        let key = normalize(add(
            add(scale(up, 0.8), scale(fwd, -0.5)),
            scale(right, 0.35),
        ))
        .unwrap_or(up);
        let fill = normalize(add(
            add(scale(up, -0.2), scale(fwd, -0.6)),
            scale(right, -0.8),
        ))
        .unwrap_or(up);
        Ok(View {
            eye: c.eye,
            right,
            up,
            fwd,
            focal,
            cx: f64::from(w) / 2.0,
            cy: f64::from(h) / 2.0,
            near: dist * NEAR_FRACTION,
            key,
            fill,
        })
    }

    fn to_cam(&self, p: [f64; 3]) -> Cam {
        let d = sub(p, self.eye);
        Cam {
            x: dot(d, self.right),
            y: dot(d, self.up),
            z: dot(d, self.fwd),
        }
    }

    fn project(&self, c: Cam) -> Screen {
        let iz = 1.0 / c.z;
        Screen {
            x: (self.cx + self.focal * c.x * iz) as f32,
            y: (self.cy - self.focal * c.y * iz) as f32,
            iz: iz as f32,
        }
    }

    /// Two-sided Lambert shading of a face with unit normal `n` seen from `to_eye`.
    fn shade(&self, n: [f64; 3], to_eye: [f64; 3], base: [f32; 3]) -> [u8; 3] {
        let n = if dot(n, to_eye) < 0.0 {
            scale(n, -1.0)
        } else {
            n
        };
        let light = 0.22 + 0.75 * dot(n, self.key).max(0.0) + 0.25 * dot(n, self.fill).max(0.0);
        // Light in linear space, shown in (approximate) sRGB.
        let out = |c: f32| {
            let lin = f64::from(c.clamp(0.0, 1.0)).powf(2.2) * light;
            to_u8(lin.min(1.0).powf(1.0 / 2.2))
        };
        [out(base[0]), out(base[1]), out(base[2])]
    }
}

fn to_u8(v: f64) -> u8 {
    (v * 255.0 + 0.5).clamp(0.0, 255.0) as u8
}

fn rgb8(c: [f32; 3]) -> [u8; 3] {
    [
        to_u8(f64::from(c[0])),
        to_u8(f64::from(c[1])),
        to_u8(f64::from(c[2])),
    ]
}

// ---------------------------------------------------------------- target

/// Colour and depth (1/z, 0 = nothing drawn) buffers.
struct Target {
    w: usize,
    h: usize,
    color: Vec<u8>,
    depth: Vec<f32>,
}

/// Background gradient: light blue-grey at the top to near-white at the bottom.
fn background(y: usize, h: usize) -> [u8; 3] {
    let t = y as f64 / (h.max(2) - 1) as f64;
    let top = [0.80, 0.85, 0.91];
    let bottom = [0.97, 0.97, 0.96];
    let mix = |k: usize| to_u8(top[k] + (bottom[k] - top[k]) * t);
    [mix(0), mix(1), mix(2)]
}

impl Target {
    fn new(w: u32, h: u32) -> Target {
        let (w, h) = (w as usize, h as usize);
        let mut t = Target {
            w,
            h,
            color: Vec::with_capacity(w * h * 3),
            depth: vec![0.0; w * h],
        };
        t.paint_background();
        t
    }

    /// Back to the state of [`Target::new`] (after an image was drawn and
    /// perhaps halved in place), in the same memory.
    fn reset(&mut self) {
        self.paint_background();
        self.depth.fill(0.0);
    }

    /// `color` becomes the [`background`] gradient (of `w * h * 3` bytes, in
    /// its existing memory). A row repeats the row above when their colours
    /// agree (most rows: the gradient has few steps), else its first pixel
    /// is copied into it in doubling runs; so every byte is written once, by
    /// `memcpy`.
    fn paint_background(&mut self) {
        let (w, h) = (self.w, self.h);
        let row = 3 * w;
        let color = &mut self.color;
        color.clear();
        color.reserve_exact(row * h);
        let mut above = None;
        for y in 0..h {
            let c = background(y, h);
            let start = color.len();
            if above == Some(c) {
                color.extend_from_within(start - row..start);
                continue;
            }
            above = Some(c);
            if row > 0 {
                color.extend_from_slice(&c);
            }
            while color.len() - start < row {
                let have = color.len() - start;
                color.extend_from_within(start..start + have.min(row - have));
            }
        }
    }

    /// Fill a triangle with a constant colour where it is nearer than what is
    /// drawn (larger 1/z, after multiplying by `1 + bias`).
    fn fill(&mut self, v: [Screen; 3], color: [u8; 3], bias: f32) {
        let [a, mut b, mut c] = v;
        let mut area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
        if area.is_nan() || area.abs() <= 1e-6 {
            return;
        }
        if area < 0.0 {
            std::mem::swap(&mut b, &mut c);
            area = -area;
        }
        let min_x = a.x.min(b.x).min(c.x).floor().max(0.0);
        let max_x = a.x.max(b.x).max(c.x).ceil().min(self.w as f32);
        let min_y = a.y.min(b.y).min(c.y).floor().max(0.0);
        let max_y = a.y.max(b.y).max(c.y).ceil().min(self.h as f32);
        if !(min_x < max_x && min_y < max_y) {
            return;
        }
        let (x0, x1, y0, y1) = (
            min_x as usize,
            max_x as usize,
            min_y as usize,
            max_y as usize,
        );
        let inv = 1.0 / area;
        let scale_bias = 1.0 + bias;
        // Edge function of the edge p -> q at point (x, y), and its steps.
        let edge = |p: Screen, q: Screen, x: f32, y: f32| {
            (q.x - p.x) * (y - p.y) - (q.y - p.y) * (x - p.x)
        };
        let edges = [(b, c), (c, a), (a, b)];
        let dx = edges.map(|(p, q)| -(q.y - p.y));
        let dy = edges.map(|(p, q)| q.x - p.x);
        let rdx = dx.map(|d| if d != 0.0 { 1.0 / d } else { 0.0 });
        let izs = [a.iz, b.iz, c.iz];
        let k_iz = inv * scale_bias;
        let diz = (dx[0] * izs[0] + dx[1] * izs[1] + dx[2] * izs[2]) * k_iz;
        let (px, py) = (x0 as f32 + 0.5, y0 as f32 + 0.5);
        let mut e_row = edges.map(|(p, q)| edge(p, q, px, py));
        let span = (x1 - x0) as f32;
        for y in y0..y1 {
            let e0 = e_row;
            e_row = [e_row[0] + dy[0], e_row[1] + dy[1], e_row[2] + dy[2]];
            // Each edge function is linear along the row: find the span of
            // columns where all three are >= 0, then walk only that span.
            let (mut lo, mut hi) = (0.0f32, span);
            for k in 0..3 {
                if dx[k] > 0.0 {
                    lo = lo.max(-e0[k] * rdx[k]);
                } else if dx[k] < 0.0 {
                    hi = hi.min(-e0[k] * rdx[k]);
                } else if e0[k] < 0.0 {
                    hi = -1.0;
                }
            }
            if lo.is_nan() || hi.is_nan() || lo > hi {
                continue;
            }
            let start = x0 + (lo.ceil() as usize).saturating_sub(1);
            let end = (x0 + hi.floor() as usize + 2).min(x1);
            if start >= end {
                continue;
            }
            let off = (start - x0) as f32;
            let mut e = [
                e0[0] + dx[0] * off,
                e0[1] + dx[1] * off,
                e0[2] + dx[2] * off,
            ];
            let mut iz = (e[0] * izs[0] + e[1] * izs[1] + e[2] * izs[2]) * k_iz;
            let row = y * self.w;
            let depth = &mut self.depth[row + start..row + end];
            let pixels = &mut self.color[3 * (row + start)..3 * (row + end)];
            for (d, px) in depth.iter_mut().zip(pixels.chunks_exact_mut(3)) {
                if e[0] >= 0.0 && e[1] >= 0.0 && e[2] >= 0.0 && iz > *d {
                    *d = iz;
                    px.copy_from_slice(&color);
                }
                e[0] += dx[0];
                e[1] += dx[1];
                e[2] += dx[2];
                iz += diz;
            }
        }
    }
}

// ---------------------------------------------------------------- drawing

/// Clip a polygon against the near plane z = near (keeping z >= near).
fn clip_near(poly: &[Cam], near: f64) -> Vec<Cam> {
    let mut out = Vec::with_capacity(poly.len() + 1);
    for i in 0..poly.len() {
        let p = poly[i];
        let q = poly[(i + 1) % poly.len()];
        let (pin, qin) = (p.z >= near, q.z >= near);
        if pin {
            out.push(p);
        }
        if pin != qin {
            let t = (near - p.z) / (q.z - p.z);
            out.push(Cam {
                x: p.x + (q.x - p.x) * t,
                y: p.y + (q.y - p.y) * t,
                z: near,
            });
        }
    }
    out
}

fn draw_mesh(target: &mut Target, view: &View, m: &SceneMesh) {
    let world: Vec<[f64; 3]> = m.positions.iter().map(|p| transform(&m.pose, p)).collect();
    let cam: Vec<Cam> = world.iter().map(|&p| view.to_cam(p)).collect();
    let screen: Vec<Option<Screen>> = cam
        .iter()
        .map(|&c| (c.z >= view.near).then(|| view.project(c)))
        .collect();
    let outward = outward_sign(m);
    for t in &m.triangles {
        let [i, j, k] = t.map(|v| v as usize);
        let Some(n) = normalize(cross(sub(world[j], world[i]), sub(world[k], world[i]))) else {
            continue;
        };
        if let Some(sign) = outward {
            if sign * dot(n, sub(view.eye, world[i])) <= 0.0 {
                continue;
            }
        }
        let color = view.shade(n, sub(view.eye, world[i]), m.color);
        match (screen[i], screen[j], screen[k]) {
            (Some(a), Some(b), Some(c)) => target.fill([a, b, c], color, 0.0),
            _ => {
                let poly = clip_near(&[cam[i], cam[j], cam[k]], view.near);
                fill_polygon(target, view, &poly, color, 0.0);
            }
        }
    }
}

/// For a closed mesh (every directed edge `i -> j` matched by exactly one
/// `j -> i`), +1 if its triangles wind counter-clockwise seen from outside in
/// the world (after the pose, which may mirror), -1 if clockwise; `None` for
/// open or inconsistent meshes, which are then drawn without culling.
fn outward_sign(m: &SceneMesh) -> Option<f64> {
    if m.triangles.is_empty() {
        return None;
    }
    let mut edges: HashMap<(u32, u32), u32> = HashMap::with_capacity(3 * m.triangles.len());
    for t in &m.triangles {
        for (a, b) in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
            *edges.entry((a, b)).or_insert(0) += 1;
        }
    }
    if !edges
        .iter()
        .all(|(&(a, b), &count)| count == 1 && edges.get(&(b, a)) == Some(&1))
    {
        return None;
    }
    let p = |i: u32| {
        let q = m.positions[i as usize];
        [f64::from(q[0]), f64::from(q[1]), f64::from(q[2])]
    };
    let volume: f64 = m
        .triangles
        .iter()
        .map(|t| dot(p(t[0]), cross(p(t[1]), p(t[2]))))
        .sum();
    let r = |i: usize| [m.pose[i][0], m.pose[i][1], m.pose[i][2]];
    let det = dot(r(0), cross(r(1), r(2)));
    let sign = volume * det;
    (sign.abs() > 0.0 && sign.is_finite()).then_some(sign.signum())
}

fn fill_polygon(target: &mut Target, view: &View, poly: &[Cam], color: [u8; 3], bias: f32) {
    if poly.len() < 3 {
        return;
    }
    let s: Vec<Screen> = poly.iter().map(|&c| view.project(c)).collect();
    for k in 1..s.len() - 1 {
        target.fill([s[0], s[k], s[k + 1]], color, bias);
    }
}

/// A line `width` pixels wide (of the supersampled image), with square caps.
fn draw_line(
    target: &mut Target,
    view: &View,
    a: [f64; 3],
    b: [f64; 3],
    color: [f32; 3],
    width: f32,
) {
    let (mut ca, mut cb) = (view.to_cam(a), view.to_cam(b));
    if ca.z < view.near && cb.z < view.near {
        return;
    }
    let cut = |p: Cam, q: Cam| {
        let t = (view.near - p.z) / (q.z - p.z);
        Cam {
            x: p.x + (q.x - p.x) * t,
            y: p.y + (q.y - p.y) * t,
            z: view.near,
        }
    };
    if ca.z < view.near {
        ca = cut(ca, cb);
    } else if cb.z < view.near {
        cb = cut(cb, ca);
    }
    let (pa, pb) = (view.project(ca), view.project(cb));
    let (dx, dy) = (pb.x - pa.x, pb.y - pa.y);
    let len = (dx * dx + dy * dy).sqrt();
    let half = (width.max(1.0)) / 2.0;
    let (ux, uy) = if len > 1e-6 {
        (dx / len, dy / len)
    } else {
        (1.0, 0.0)
    };
    let (nx, ny) = (-uy * half, ux * half);
    let (ex, ey) = (ux * half, uy * half);
    let corner = |p: Screen, sx: f32, sy: f32, s: f32| Screen {
        x: p.x + sx * nx + s * ex,
        y: p.y + sy * ny + s * ey,
        iz: p.iz,
    };
    let q = [
        corner(pa, 1.0, 1.0, -1.0),
        corner(pb, 1.0, 1.0, 1.0),
        corner(pb, -1.0, -1.0, 1.0),
        corner(pa, -1.0, -1.0, -1.0),
    ];
    let c = rgb8(color);
    target.fill([q[0], q[1], q[2]], c, LINE_DEPTH_BIAS);
    target.fill([q[0], q[2], q[3]], c, LINE_DEPTH_BIAS);
}

fn draw_ground(target: &mut Target, view: &View, g: &Ground, ss: f32) {
    let Some(up) = normalize(g.up) else { return };
    let n = (g.half_extent / g.spacing)
        .ceil()
        .clamp(0.0, MAX_GRID_LINES) as i64;
    // The grid follows the first world axis that is not close to up.
    let axis = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
        .into_iter()
        .find(|a| dot(*a, up).abs() < 0.9)
        .unwrap_or([1.0, 0.0, 0.0]);
    let Some(e1) = normalize(sub(axis, scale(up, dot(axis, up)))) else {
        return;
    };
    let e2 = cross(up, e1);
    let snap = |v: f64| (v / g.spacing).round() * g.spacing;
    let base = add(
        add(
            scale(e1, snap(dot(g.centre, e1))),
            scale(e2, snap(dot(g.centre, e2))),
        ),
        scale(up, g.height),
    );
    let reach = n as f64 * g.spacing;
    let color = [0.62, 0.64, 0.67];
    for i in -n..=n {
        let off = i as f64 * g.spacing;
        let w = if i == 0 { 1.6 } else { 1.0 } * ss;
        let a = add(base, add(scale(e1, off), scale(e2, -reach)));
        let b = add(base, add(scale(e1, off), scale(e2, reach)));
        draw_line(target, view, a, b, color, w);
        let a = add(base, add(scale(e2, off), scale(e1, -reach)));
        let b = add(base, add(scale(e2, off), scale(e1, reach)));
        draw_line(target, view, a, b, color, w);
    }
}

fn draw_title(rgb: &mut [u8], width: u32, height: u32, title: &str) -> Result<(), VizError> {
    ensure_fonts()?;
    let size = (f64::from(height) / 28.0).clamp(12.0, 48.0);
    let style: TextStyle = (FAMILY, size, FontStyle::Bold)
        .into_font()
        .color(&RGBColor(30, 30, 35))
        .pos(Pos::new(HPos::Center, VPos::Top));
    let root = BitMapBackend::with_buffer(rgb, (width, height)).into_drawing_area();
    let x = (width / 2) as i32;
    let y = (size * 0.5) as i32;
    root.draw_text(title, &style, (x, y))
        .map_err(|e| VizError::Draw(e.to_string()))?;
    root.present().map_err(|e| VizError::Draw(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The gradient pixel by pixel (the definition `paint_background` must keep).
    fn background_reference(w: usize, h: usize) -> Vec<u8> {
        (0..h)
            .flat_map(|y| (0..w).flat_map(move |_| background(y, h)))
            .collect()
    }

    #[test]
    fn background_is_the_gradient_when_new_and_after_reset() {
        for (w, h) in [
            (0, 0),
            (1, 1),
            (1, 7),
            (7, 1),
            (2, 3),
            (5, 300),
            (333, 64),
            (2400, 40),
        ] {
            let mut t = Target::new(w as u32, h as u32);
            assert_eq!(t.color, background_reference(w, h), "new {w} x {h}");
            t.color.iter_mut().step_by(7).for_each(|v| *v = 0);
            halve_in_place(&mut t.color, w, h);
            t.depth.iter_mut().for_each(|d| *d = 1.0);
            t.reset();
            assert_eq!(t.color, background_reference(w, h), "reset {w} x {h}");
            assert!(t.depth.iter().all(|&d| d == 0.0));
        }
    }

    #[test]
    fn closed_meshes_get_a_winding_sign() {
        let cube = SceneMesh::cuboid([0.0; 3], [1.0; 3], [1.0; 3], IDENTITY_POSE);
        let prism = SceneMesh::prism(1.0, 0.0, 2.0, 7, [1.0; 3], IDENTITY_POSE);
        let (a, b) = (outward_sign(&cube), outward_sign(&prism));
        assert!(a.is_some() && b.is_some());
        let mut flipped = cube.clone();
        flipped.triangles.iter_mut().for_each(|t| t.swap(0, 1));
        assert_eq!(outward_sign(&flipped), a.map(|s| -s));
        let mut mirrored = cube.clone();
        mirrored.pose[0][0] = -1.0;
        assert_eq!(outward_sign(&mirrored), a.map(|s| -s));
        let mut open = cube;
        open.triangles.pop();
        assert_eq!(outward_sign(&open), None);
    }
}
