//! Renders a crude robot (rail, carriage, two arms, quill, frames, ground
//! grid) with the software rasteriser and reports the render time:
//!
//! ```text
//! cargo run --release -p kinodyn-viz --example raster_demo -- /tmp/raster_demo.png
//! ```
//!
//! A second picture with ~20k triangles (finely divided prisms) is written
//! next to it (`..._dense.png`) to time a heavier scene.
#![allow(clippy::print_stdout)]

use std::path::PathBuf;
use std::time::Instant;

use kinodyn_viz::{
    Camera, Ground, Scene, SceneMesh, VizError, frame_lines, render_rgb, write_scene_png,
};

/// Row-major pose: rotation about z by `angle`, then translation `t`.
fn rot_z(angle: f64, t: [f64; 3]) -> [[f64; 4]; 4] {
    let (s, c) = angle.sin_cos();
    [
        [c, -s, 0.0, t[0]],
        [s, c, 0.0, t[1]],
        [0.0, 0.0, 1.0, t[2]],
        [0.0, 0.0, 0.0, 1.0],
    ]
}

/// Split every triangle of a cuboid-like mesh into `4^levels` (a stand-in for
/// a finely meshed CAD part: same picture, many more triangles).
fn subdivide(mut m: SceneMesh, levels: u32) -> SceneMesh {
    for _ in 0..levels {
        let mut tris = Vec::with_capacity(4 * m.triangles.len());
        for t in &m.triangles {
            let mid = |a: u32, b: u32, pos: &mut Vec<[f32; 3]>| {
                let (p, q) = (pos[a as usize], pos[b as usize]);
                pos.push([
                    (p[0] + q[0]) / 2.0,
                    (p[1] + q[1]) / 2.0,
                    (p[2] + q[2]) / 2.0,
                ]);
                (pos.len() - 1) as u32
            };
            let ab = mid(t[0], t[1], &mut m.positions);
            let bc = mid(t[1], t[2], &mut m.positions);
            let ca = mid(t[2], t[0], &mut m.positions);
            tris.extend([[t[0], ab, ca], [ab, t[1], bc], [ca, bc, t[2]], [ab, bc, ca]]);
        }
        m.triangles = tris;
    }
    m
}

fn robot(sides: u32) -> Scene {
    let steel = [0.62, 0.65, 0.70];
    let orange = [0.95, 0.55, 0.15];
    let blue = [0.25, 0.45, 0.80];
    let dark = [0.30, 0.32, 0.36];
    let mut meshes = Vec::new();
    // Rail along x on the floor, carriage riding on it.
    meshes.push(SceneMesh::cuboid(
        [-1.2, -0.12, 0.0],
        [1.2, 0.12, 0.10],
        steel,
        rot_z(0.0, [0.0; 3]),
    ));
    let carriage_x = 0.3;
    meshes.push(SceneMesh::cuboid(
        [-0.2, -0.18, 0.10],
        [0.2, 0.18, 0.22],
        dark,
        rot_z(0.0, [carriage_x, 0.0, 0.0]),
    ));
    // Column on the carriage.
    meshes.push(SceneMesh::prism(
        0.09,
        0.22,
        0.75,
        sides,
        dark,
        rot_z(0.0, [carriage_x, 0.0, 0.0]),
    ));
    // Arm 1 about the column, arm 2 at the end of arm 1.
    let (q1, q2) = (0.6_f64, -1.1_f64);
    let (l1, l2) = (0.55_f64, 0.45_f64);
    let base = [carriage_x, 0.0, 0.75];
    meshes.push(SceneMesh::cuboid(
        [-0.08, -0.07, 0.0],
        [l1 as f32 + 0.08, 0.07, 0.10],
        orange,
        rot_z(q1, base),
    ));
    let elbow = [
        base[0] + l1 * q1.cos(),
        base[1] + l1 * q1.sin(),
        base[2] + 0.10,
    ];
    meshes.push(SceneMesh::cuboid(
        [-0.07, -0.06, 0.0],
        [l2 as f32 + 0.07, 0.06, 0.08],
        blue,
        rot_z(q1 + q2, elbow),
    ));
    // Vertical quill through the end of arm 2.
    let wrist = [
        elbow[0] + l2 * (q1 + q2).cos(),
        elbow[1] + l2 * (q1 + q2).sin(),
        0.0,
    ];
    let (z_lo, z_hi) = (0.35_f32, 1.05_f32);
    meshes.push(SceneMesh::prism(
        0.035,
        z_lo,
        z_hi,
        sides,
        steel,
        rot_z(0.0, wrist),
    ));
    let mut lines = frame_lines(&rot_z(0.0, [-1.2, -0.5, 0.0]), 0.3, 3.0);
    lines.extend(frame_lines(
        &rot_z(q1 + q2, [wrist[0], wrist[1], f64::from(z_lo)]),
        0.2,
        3.0,
    ));
    let mut scene = Scene {
        meshes,
        lines,
        ground: None,
        title: Some("raster demo: rail, carriage, two arms, quill".into()),
    };
    scene.ground = Ground::below(&scene, [0.0, 0.0, 1.0], 0.2, 0.15);
    scene
}

fn main() -> Result<(), VizError> {
    let path = PathBuf::from(
        std::env::args()
            .nth(1)
            .unwrap_or_else(|| "/tmp/raster_demo.png".into()),
    );
    let (w, h) = (1200, 900);
    for (sides, levels, suffix) in [(24, 0, ""), (2480, 0, "_slivers"), (1000, 4, "_dense")] {
        let mut scene = robot(sides);
        for m in &mut scene.meshes {
            if m.triangles.len() == 12 {
                *m = subdivide(m.clone(), levels);
            }
        }
        let tris: usize = scene.meshes.iter().map(|m| m.triangles.len()).sum();
        let (lo, hi) = scene.bounds().unwrap_or(([0.0; 3], [1.0; 3]));
        let camera = Camera::fit(lo, hi, [-0.9, 1.4, -0.8], [0.0, 0.0, 1.0]);
        // The first call also registers the font; time the best of three.
        let mut dt = std::time::Duration::MAX;
        let mut img = Vec::new();
        for _ in 0..3 {
            let t0 = Instant::now();
            img = render_rgb(&scene, &camera, w, h)?;
            dt = dt.min(t0.elapsed());
        }
        let mut bare = scene.clone();
        bare.title = None;
        bare.ground = None;
        let t0 = Instant::now();
        render_rgb(&bare, &camera, w, h)?;
        let dt_bare = t0.elapsed();
        bare.meshes.clear();
        bare.lines.clear();
        let t0 = Instant::now();
        render_rgb(&bare, &camera, w, h)?;
        let dt_empty = t0.elapsed();
        println!(
            "  without title and ground {:.1} ms, empty scene {:.1} ms",
            dt_bare.as_secs_f64() * 1e3,
            dt_empty.as_secs_f64() * 1e3
        );
        let out = path.with_file_name(format!(
            "{}{suffix}.png",
            path.file_stem()
                .and_then(|s| s.to_str())
                .unwrap_or("raster_demo")
        ));
        write_scene_png(&scene, &camera, &out, w, h)?;
        println!(
            "{tris} triangles, {w}x{h}: render_rgb {:.1} ms ({} bytes); wrote {}",
            dt.as_secs_f64() * 1e3,
            img.len(),
            out.display()
        );
    }
    // A second view from the other side, lower down.
    let scene = robot(24);
    let (lo, hi) = scene.bounds().unwrap_or(([0.0; 3], [1.0; 3]));
    let camera = Camera::fit(lo, hi, [1.0, 0.8, -0.35], [0.0, 0.0, 1.0]);
    let out = path.with_file_name(format!(
        "{}_side.png",
        path.file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("raster_demo")
    ));
    write_scene_png(&scene, &camera, &out, 800, 600)?;
    println!("wrote {}", out.display());
    Ok(())
}
