//! Writes a viewer page of a crude rail-mounted SCARA-like robot made of
//! boxes (rail, carriage, two arms, a quill) moving over 2 s in 200 frames,
//! with two torque-like plots, and optionally the trajectory CSV of its joint
//! values (the format of `docs/file-formats.md`: t, q, qd, qdd).
//!
//! ```sh
//! cargo run -p kinodyn-viz --example viewer_demo -- viewer.html [trajectory.csv]
//! ```

#![allow(clippy::print_stdout)]

use std::fmt::Write as _;
use std::path::PathBuf;

use kinodyn_viz::{ViewerJoint, ViewerMesh, ViewerPlot, ViewerScene, VizError, write_viewer};

const FRAMES: usize = 200;
const DURATION: f64 = 2.0;
const GOAL: [f64; 4] = [
    0.8,
    std::f64::consts::FRAC_PI_2,
    -std::f64::consts::FRAC_PI_3,
    0.1,
];
const NAMES: [&str; 4] = ["b1", "theta2", "theta3", "b4"];
const UNITS: [&str; 4] = ["m", "rad", "rad", "m"];

/// A homogeneous transform as a row-major 3x4 `[R | p]`.
type Pose = [f64; 12];

const IDENTITY: Pose = [1., 0., 0., 0., 0., 1., 0., 0., 0., 0., 1., 0.];

fn mul(a: &Pose, b: &Pose) -> Pose {
    let mut r = [0.0; 12];
    for i in 0..3 {
        for j in 0..4 {
            let mut s = if j == 3 { a[4 * i + 3] } else { 0.0 };
            for k in 0..3 {
                s += a[4 * i + k] * b[4 * k + j];
            }
            r[4 * i + j] = s;
        }
    }
    r
}

fn trans(x: f64, y: f64, z: f64) -> Pose {
    [1., 0., 0., x, 0., 1., 0., y, 0., 0., 1., z]
}

fn rot_z(a: f64) -> Pose {
    let (s, c) = a.sin_cos();
    [c, -s, 0., 0., s, c, 0., 0., 0., 0., 1., 0.]
}

/// An axis-aligned box between `lo` and `hi` in the link frame.
fn cuboid(link: usize, lo: [f32; 3], hi: [f32; 3], color: [f32; 3]) -> ViewerMesh {
    let positions = (0..8)
        .map(|i| {
            [
                if i & 1 == 0 { lo[0] } else { hi[0] },
                if i & 2 == 0 { lo[1] } else { hi[1] },
                if i & 4 == 0 { lo[2] } else { hi[2] },
            ]
        })
        .collect();
    // two counter-clockwise (seen from outside) triangles per face
    let faces: [[u32; 4]; 6] = [
        [0, 2, 3, 1], // z-
        [4, 5, 7, 6], // z+
        [0, 1, 5, 4], // y-
        [2, 6, 7, 3], // y+
        [0, 4, 6, 2], // x-
        [1, 3, 7, 5], // x+
    ];
    let triangles = faces
        .iter()
        .flat_map(|f| [[f[0], f[1], f[2]], [f[0], f[2], f[3]]])
        .collect();
    ViewerMesh {
        link,
        positions,
        triangles,
        color,
    }
}

/// Quintic rest-to-rest blend: s, s', s'' at time t of duration T.
fn blend(t: f64) -> (f64, f64, f64) {
    let u = t / DURATION;
    let s = u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
    let ds = 30.0 * u * u * (1.0 - u) * (1.0 - u) / DURATION;
    let dds = (60.0 * u - 180.0 * u * u + 120.0 * u * u * u) / (DURATION * DURATION);
    (s, ds, dds)
}

/// Link poses (rail, carriage, arm 1, arm 2, quill) and the tool pose at q.
fn poses(q: &[f64; 4]) -> ([Pose; 5], Pose) {
    let carriage = trans(q[0], 0.0, 0.0);
    let arm1 = mul(&trans(q[0], 0.0, 0.8), &rot_z(q[1]));
    let arm2 = mul(&mul(&arm1, &trans(0.4, 0.0, 0.0)), &rot_z(q[2]));
    let quill = mul(&arm2, &trans(0.3, 0.0, -q[3]));
    let tool = mul(&quill, &trans(0.0, 0.0, -0.3));
    ([IDENTITY, carriage, arm1, arm2, quill], tool)
}

fn main() -> Result<(), VizError> {
    let mut args = std::env::args_os().skip(1);
    let html = PathBuf::from(args.next().unwrap_or_else(|| "viewer_demo.html".into()));
    let csv = args.next().map(PathBuf::from);

    let mut scene = ViewerScene {
        title: "Demo: rail-mounted SCARA (boxes)".into(),
        links: ["rail", "carriage", "arm 1", "arm 2", "quill"]
            .map(String::from)
            .to_vec(),
        joints: (0..4)
            .map(|j| ViewerJoint {
                name: NAMES[j].into(),
                unit: UNITS[j].into(),
            })
            .collect(),
        meshes: vec![
            cuboid(0, [-0.1, -0.08, 0.0], [1.1, 0.08, 0.08], [0.45, 0.47, 0.5]),
            cuboid(1, [-0.1, -0.1, 0.08], [0.1, 0.1, 0.85], [0.9, 0.6, 0.0]),
            cuboid(2, [-0.06, -0.06, 0.0], [0.46, 0.06, 0.08], [0.0, 0.45, 0.7]),
            cuboid(
                3,
                [-0.05, -0.05, 0.08],
                [0.35, 0.05, 0.14],
                [0.0, 0.62, 0.45],
            ),
            cuboid(
                4,
                [-0.025, -0.025, -0.3],
                [0.025, 0.025, 0.2],
                [0.8, 0.4, 0.65],
            ),
        ],
        base_pose: [1., 0., 0., 0., 0., 1., 0., 0., 0., 0., 1., 0.],
        ..ViewerScene::default()
    };
    let mut text = String::from("t [s]");
    for key in ["q", "qd", "qdd"] {
        for j in 0..4 {
            let unit = match (UNITS[j], key) {
                (u, "q") => u.to_string(),
                (u, "qd") => format!("{u}/s"),
                (u, _) => format!("{u}/s^2"),
            };
            let _ = write!(text, ",{key}{} {} [{unit}]", j + 1, NAMES[j]);
        }
    }
    text.push('\n');
    let (mut force, mut force_b, mut torque, mut torque_b) = (vec![], vec![], vec![], vec![]);
    for i in 0..FRAMES {
        let t = DURATION * i as f64 / (FRAMES - 1) as f64;
        let (s, ds, dds) = blend(t);
        let q = GOAL.map(|g| g * s);
        let (links, tool) = poses(&q);
        scene.times.push(t);
        scene.joint_values.extend_from_slice(&q);
        scene
            .link_poses
            .extend(links.iter().flatten().map(|&v| v as f32));
        scene.tool_poses.extend(tool.iter().map(|&v| v as f32));
        // torque-like: inertia x acceleration plus gravity and friction-ish terms
        force.push(25.0 * GOAL[0] * dds + 3.0 * GOAL[0] * ds);
        force_b.push(25.0 * GOAL[0] * dds + 3.0 * GOAL[0] * ds + 0.4 * (9.0 * t).sin());
        torque.push(1.8 * GOAL[1] * dds + 0.6 * (q[2]).cos() * GOAL[2] * dds);
        torque_b.push(1.8 * GOAL[1] * dds + 0.5 * (q[2]).cos() * GOAL[2] * dds);
        let _ = write!(text, "{t}");
        for v in q
            .iter()
            .chain(&GOAL.map(|g| g * ds))
            .chain(&GOAL.map(|g| g * dds))
        {
            let _ = write!(text, ",{v}");
        }
        text.push('\n');
    }
    scene.plots = vec![
        ViewerPlot {
            title: "tau1 b1".into(),
            unit: "N".into(),
            values: force,
            second: Some(("method B".into(), force_b)),
        },
        ViewerPlot {
            title: "tau2 theta2".into(),
            unit: "N m".into(),
            values: torque,
            second: Some(("method B".into(), torque_b)),
        },
    ];
    write_viewer(&scene, &html)?;
    println!("wrote {}", html.display());
    if let Some(csv) = csv {
        std::fs::write(&csv, text).map_err(|source| VizError::Io {
            path: csv.clone(),
            source,
        })?;
        println!("wrote {}", csv.display());
    }
    Ok(())
}
