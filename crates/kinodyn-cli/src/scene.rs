//! The robot as plain data for `kinodyn-viz`: its link meshes, its motion
//! frame by frame (the viewer page) and its pose at one time (still pictures).

use anyhow::Context;
use kinodyn::geometry::TriMesh;
use kinodyn::kinematics::fk;
use kinodyn::math::Vec3;
use kinodyn::trajectory::{SampledTrajectory, TrajectoryPoint};
use kinodyn::visuals::link_meshes;
use kinodyn::{Data, Model, Se3};
use kinodyn_viz::{
    Camera, Ground, Scene, SceneMesh, ViewerJoint, ViewerMesh, ViewerPlot, ViewerScene, frame_lines,
};
use std::path::Path;

/// Each link's meshes in its link frame, with colours, and then (one more
/// entry) the meshes fixed to the base, in the base frame.
pub type LinkMeshes = Vec<Vec<(TriMesh, [f32; 3])>>;

/// The link meshes of `model` (its visuals, or shapes derived from its D-H
/// table; mesh files are looked up relative to `base_dir`), followed by the
/// base's shapes (e.g. the rail under a prismatic first joint).
pub fn robot_meshes(model: &Model, base_dir: Option<&Path>) -> anyhow::Result<LinkMeshes> {
    let mut m = link_meshes(model, base_dir).context("building the robot's geometry")?;
    m.push(
        kinodyn::visuals::base_meshes_in(model, base_dir)
            .context("building the base's geometry")?,
    );
    Ok(m)
}

fn pose12(t: &Se3) -> [f32; 12] {
    let (r, p) = (&t.rotation, &t.translation);
    [
        r[(0, 0)] as f32,
        r[(0, 1)] as f32,
        r[(0, 2)] as f32,
        p.x as f32,
        r[(1, 0)] as f32,
        r[(1, 1)] as f32,
        r[(1, 2)] as f32,
        p.y as f32,
        r[(2, 0)] as f32,
        r[(2, 1)] as f32,
        r[(2, 2)] as f32,
        p.z as f32,
    ]
}

fn pose44(t: &Se3) -> [[f64; 4]; 4] {
    let (r, p) = (&t.rotation, &t.translation);
    [
        [r[(0, 0)], r[(0, 1)], r[(0, 2)], p.x],
        [r[(1, 0)], r[(1, 1)], r[(1, 2)], p.y],
        [r[(2, 0)], r[(2, 1)], r[(2, 2)], p.z],
        [0.0, 0.0, 0.0, 1.0],
    ]
}

fn f32s(v: &Vec3) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

/// Sample indices for at most `max_frames` viewer frames: every k-th sample
/// and the last, so every frame time is exactly a sample time.
pub fn frame_indices(samples: usize, max_frames: usize) -> Vec<usize> {
    let step = samples.div_ceil(max_frames.max(2) - 1).max(1);
    let mut idx: Vec<usize> = (0..samples).step_by(step).collect();
    if idx.last() != Some(&(samples - 1)) {
        idx.push(samples - 1);
    }
    idx
}

/// The viewer page's scene: `traj` at `frames` (sample indices), the meshes,
/// and `plots` (one value per frame).
pub fn viewer_scene(
    model: &Model,
    meshes: &LinkMeshes,
    traj: &SampledTrajectory,
    frames: &[usize],
    plots: Vec<ViewerPlot>,
) -> ViewerScene {
    let n = model.dof();
    let mut data = Data::new(model);
    let mut p = TrajectoryPoint::zeros(n);
    let mut scene = ViewerScene {
        title: model.name().to_string(),
        // the base's shapes ride on one more, fixed "link"
        links: model
            .links()
            .iter()
            .map(|l| l.name.clone())
            .chain(["base".to_string()])
            .collect(),
        joints: model
            .joints()
            .iter()
            .map(|j| ViewerJoint {
                name: j.name.clone(),
                unit: j.kind.si_unit().to_string(),
            })
            .collect(),
        meshes: meshes
            .iter()
            .enumerate()
            .flat_map(|(link, list)| {
                list.iter().map(move |(m, color)| ViewerMesh {
                    link,
                    positions: m.vertices.iter().map(f32s).collect(),
                    triangles: m.triangles.clone(),
                    color: *color,
                })
            })
            .collect(),
        base_pose: pose12(model.t_world_base()),
        up: f32s(&up_direction(model)),
        plots,
        ..ViewerScene::default()
    };
    for &k in frames {
        traj.point(k, &mut p);
        fk(model, &mut data, p.q.as_slice());
        scene.times.push(traj.times()[k]);
        scene.joint_values.extend_from_slice(p.q.as_slice());
        for t in &data.t_world_link {
            scene.link_poses.extend_from_slice(&pose12(t));
        }
        scene
            .link_poses
            .extend_from_slice(&pose12(model.t_world_base()));
        scene
            .tool_poses
            .extend_from_slice(&pose12(&data.t_world_tool));
    }
    scene
}

/// The world's up direction: against gravity, or +z without gravity.
pub fn up_direction(model: &Model) -> Vec3 {
    let g = model.gravity();
    if g.norm() > 0.0 {
        -g / g.norm()
    } else {
        Vec3::z()
    }
}

/// Where a still picture is taken from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CameraView {
    /// Oblique, from the front-right and above (the default).
    Iso,
    /// Level, from the front.
    Front,
    /// Level, from the side.
    Side,
    /// From above, looking down against the up direction.
    Top,
    /// Looking along this world direction.
    Direction(Vec3),
}

impl CameraView {
    /// `iso`, `front`, `side`, `top`, or a view direction `x,y,z` (world frame).
    pub fn parse(text: &str) -> anyhow::Result<CameraView> {
        Ok(match text.trim() {
            "iso" => CameraView::Iso,
            "front" => CameraView::Front,
            "side" => CameraView::Side,
            "top" => CameraView::Top,
            other => {
                let v: Vec<f64> = other
                    .split(',')
                    .map(|x| x.trim().parse::<f64>())
                    .collect::<Result<_, _>>()
                    .map_err(|_| anyhow::anyhow!("--camera: expected iso, front, side, top or a direction x,y,z, got `{other}`"))?;
                if v.len() != 3 || v.iter().any(|x| !x.is_finite()) || v.iter().all(|x| *x == 0.0) {
                    anyhow::bail!(
                        "--camera: a direction needs three finite numbers, not all zero, got `{other}`"
                    );
                }
                CameraView::Direction(Vec3::new(v[0], v[1], v[2]))
            }
        })
    }
}

/// A still picture of the robot at `q`: shaded links, base and tool frames,
/// a ground grid under the robot, seen from `view`.
pub fn still_scene(
    model: &Model,
    meshes: &LinkMeshes,
    q: &[f64],
    title: &str,
    view: CameraView,
) -> (Scene, Camera) {
    let mut data = Data::new(model);
    fk(model, &mut data, q);
    let mut scene = Scene {
        title: Some(title.to_string()),
        ..Scene::default()
    };
    for (link, list) in meshes.iter().enumerate() {
        for (m, color) in list {
            scene.meshes.push(SceneMesh {
                positions: m.vertices.iter().map(f32s).collect(),
                triangles: m.triangles.clone(),
                color: *color,
                pose: pose44(data.t_world_link.get(link).unwrap_or(model.t_world_base())),
            });
        }
    }
    let (lo, hi) = scene.bounds().unwrap_or(([-0.5; 3], [0.5; 3]));
    let size = (0..3)
        .map(|k| hi[k] - lo[k])
        .fold(0.0f64, f64::max)
        .max(0.1);
    scene
        .lines
        .extend(frame_lines(&pose44(model.t_world_base()), 0.15 * size, 3.0));
    scene
        .lines
        .extend(frame_lines(&pose44(&data.t_world_tool), 0.12 * size, 3.0));
    let up = up_direction(model);
    let upa = [up.x, up.y, up.z];
    scene.ground = Ground::below(&scene, upa, (size / 10.0).max(0.01), 0.3 * size);
    // a level direction and the one across it; the default looks from the front-right and above
    let side = if up.cross(&Vec3::x()).norm() > 0.5 {
        Vec3::x()
    } else {
        Vec3::y()
    };
    let across = up.cross(&side).normalize();
    let dir = match view {
        CameraView::Iso => -side * 0.8 - across * 1.0 - up * 0.6,
        CameraView::Front => -across,
        CameraView::Side => -side,
        CameraView::Top => -up + across * 1e-3,
        CameraView::Direction(d) => d,
    }
    .normalize();
    let camera = Camera::fit(lo, hi, [dir.x, dir.y, dir.z], upa);
    (scene, camera)
}
