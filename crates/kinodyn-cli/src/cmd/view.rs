//! `kinodyn view`: the robot in a self-contained 3D viewer page, or a still picture.

use super::load_robot;
use crate::cli::ViewArgs;
use crate::output::print;
use crate::scene::{frame_indices, robot_meshes, still_scene, viewer_scene};
use anyhow::Context;
use kinodyn::io::parse_joint_vector;
use kinodyn::io::trajectory_csv::read_trajectory_csv;
use kinodyn::trajectory::{SampledTrajectory, TrajectoryPoint};
use kinodyn::units::{Dimension, parse};

pub fn run(args: &ViewArgs) -> anyhow::Result<()> {
    let model = load_robot(&args.robot)?;
    model.require_simple_joints("kinodyn view")?;
    let meshes = robot_meshes(&model, super::model_dir(&args.robot.robot))?;
    let n = model.dof();
    let traj = match (&args.traj, &args.q) {
        (Some(path), _) => read_trajectory_csv(path, &model)?,
        (None, q) => {
            let q = match q {
                Some(text) => parse_joint_vector(text, &model).context("--q")?,
                None => model.zero_q(),
            };
            model.check_q(q.as_slice())?;
            let mut cols = vec![0.0; 2 * n];
            for j in 0..n {
                cols[2 * j] = q[j];
                cols[2 * j + 1] = q[j];
            }
            SampledTrajectory::from_columns(
                n,
                vec![0.0, 1.0],
                cols,
                vec![0.0; 2 * n],
                vec![0.0; 2 * n],
                vec![0.0; 2 * n],
            )?
        }
    };
    let mut said = String::new();
    if let Some(png) = &args.png {
        let t = match &args.at {
            Some(text) => parse(text, Dimension::Time).context("--at")?,
            None => 0.0,
        };
        let (t0, t1) = (traj.times()[0], traj.times()[traj.len() - 1]);
        if !(t0..=t1).contains(&t) {
            anyhow::bail!("--at {t} s is outside the trajectory's time span [{t0}, {t1}] s");
        }
        if png.exists() && !args.force {
            anyhow::bail!("{} exists; pass --force to replace it", png.display());
        }
        let mut p = TrajectoryPoint::zeros(n);
        kinodyn::trajectory::JointTrajectory::eval(&traj, t, &mut p);
        let view = crate::scene::CameraView::parse(&args.camera)?;
        let (scene, camera) = still_scene(
            &model,
            &meshes,
            p.q.as_slice(),
            &format!("{} at t = {t} s", model.name()),
            view,
        );
        kinodyn_viz::write_scene_png(&scene, &camera, png, 1200, 900)?;
        said += &format!("wrote {} (the robot at t = {t} s)\n", png.display());
    }
    if let Some(out) = &args.out {
        if out.exists() && !args.force {
            anyhow::bail!("{} exists; pass --force to replace it", out.display());
        }
        let frames = frame_indices(traj.len(), args.frames.max(2));
        let scene = viewer_scene(&model, &meshes, &traj, &frames, Vec::new());
        kinodyn_viz::write_viewer(&scene, out)?;
        said += &format!(
            "wrote {} ({} frames; open it in a browser, no server needed)\n",
            out.display(),
            frames.len()
        );
    }
    if said.is_empty() {
        anyhow::bail!(
            "nothing to do: give --out FILE.html for the viewer page and/or --png FILE.png for a still picture"
        );
    }
    print(&said)
}
