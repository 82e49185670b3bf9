//! Canonical kernel frames (`docs/ARCHITECTURE.md`, "Kernel frames"): the
//! kernels on random URDF-like trees (rpy origins, axes of any direction and
//! sign, prismatic joints, branches) against a plain reference written here
//! in the user's frames, and the placements the UR5 and Panda chains get.

use crate::support;
use kinodyn::dynamics::{
    aba, crba, gravity_torques, kinetic_energy, lagrange, potential_energy, rnea, rnea_with_wrench,
};
use kinodyn::io::{UrdfOptions, model_to_urdf, parse_urdf_str, read_urdf};
use kinodyn::kinematics::{fk, link_jacobian, tool_jacobian};
use kinodyn::math::{DMat, DVec, Mat3, Vec3, Vec6};
use kinodyn::{Data, Joint, JointKind, Link, Model, ModelParts, ReferenceFrame, Se3};
use rand::Rng;
use std::f64::consts::{FRAC_PI_2, PI};
use std::path::PathBuf;

/// `rot(a, t)` by Rodrigues' formula, `a` a unit vector.
fn rodrigues(a: &Vec3, t: f64) -> Mat3 {
    let k = Mat3::new(0.0, -a.z, a.y, a.z, 0.0, -a.x, -a.y, a.x, 0.0);
    Mat3::identity() * t.cos() + a * a.transpose() * (1.0 - t.cos()) + k * t.sin()
}

/// The user's frames at `q`, by plain products (the model docs' definition).
struct Frames {
    /// Body frame of each joint (joint frame after the motion).
    body: Vec<Se3>,
    link: Vec<Se3>,
    /// The user's joint axis (unsigned by the flip) in the world.
    axis: Vec<Vec3>,
    tool: Se3,
}

fn reference_frames(m: &Model, q: &[f64]) -> Frames {
    let n = m.dof();
    let mut f = Frames {
        body: vec![Se3::identity(); n],
        link: vec![Se3::identity(); n],
        axis: vec![Vec3::zeros(); n],
        tool: Se3::identity(),
    };
    for (i, j) in m.joints().iter().enumerate() {
        let above = match j.parent {
            Some(p) => f.link[p],
            None => *m.t_world_base(),
        };
        let joint = above * j.t_parent_joint;
        let theta = j.motion_value(q[i]);
        let motion = match j.kind {
            JointKind::Prismatic => Se3::new(Mat3::identity(), j.axis * theta),
            _ => Se3::new(rodrigues(&j.axis, theta), Vec3::zeros()),
        };
        f.body[i] = joint * motion;
        f.axis[i] = joint.rotation * j.axis;
        f.link[i] = f.body[i] * m.links()[i].t_joint_link;
    }
    f.tool = f.link[m.tool_link()] * *m.t_flange_tool();
    f
}

/// The 6 x n Jacobian (world axes, rows v then w) of the world point `p`
/// moving with `link`.
fn reference_jacobian(m: &Model, f: &Frames, link: usize, p: &Vec3) -> DMat {
    let mut jac = DMat::zeros(6, m.dof());
    for j in m.support(link) {
        let joint = &m.joints()[j];
        let z = f.axis[j] * joint.sign();
        let (v, w) = match joint.kind {
            JointKind::Prismatic => (z, Vec3::zeros()),
            _ => (z.cross(&(p - f.body[j].translation)), z),
        };
        for r in 0..3 {
            jac[(r, j)] = v[r];
            jac[(r + 3, j)] = w[r];
        }
    }
    jac
}

/// `[R^T 0; 0 R^T] jac`: the same Jacobian in the axes of a frame with rotation `r`.
fn in_axes(jac: &DMat, r: &Mat3) -> DMat {
    let mut out = jac.clone();
    for c in 0..jac.ncols() {
        let v = r.transpose() * Vec3::new(jac[(0, c)], jac[(1, c)], jac[(2, c)]);
        let w = r.transpose() * Vec3::new(jac[(3, c)], jac[(4, c)], jac[(5, c)]);
        for k in 0..3 {
            out[(k, c)] = v[k];
            out[(k + 3, c)] = w[k];
        }
    }
    out
}

/// Each link's centre of mass (world) and world inertia about it.
fn mass_points(m: &Model, f: &Frames) -> Vec<(Vec3, Mat3)> {
    (0..m.dof())
        .map(|i| {
            let b = m.link_inertial(i);
            let t = &f.link[i];
            (
                t.transform_point(&b.com),
                t.rotation * b.inertia * t.rotation.transpose(),
            )
        })
        .collect()
}

/// `M = sum m Jv^T Jv + Jw^T I Jw` plus the armatures (Spong 2e eq 6.46).
fn reference_mass_matrix(m: &Model, f: &Frames) -> DMat {
    let n = m.dof();
    let mut mm = DMat::zeros(n, n);
    for (i, (c, iw)) in mass_points(m, f).iter().enumerate() {
        let jac = reference_jacobian(m, f, i, c);
        let jv = jac.rows(0, 3).into_owned();
        let jw = jac.rows(3, 3).into_owned();
        let iw = DMat::from_column_slice(3, 3, iw.as_slice());
        mm += jv.transpose() * &jv * m.link_inertial(i).mass + jw.transpose() * iw * &jw;
    }
    for (k, j) in m.joints().iter().enumerate() {
        mm[(k, k)] += j.drive.armature();
    }
    mm
}

/// Newton-Euler in world axes about each body's centre of mass (Craig 3e
/// sec. 6.5 written with world vectors): velocities and accelerations of the
/// body origins outwards, then forces and moments about the origins inwards.
fn reference_rnea(m: &Model, f: &Frames, qd: &[f64], qdd: &[f64]) -> DVec {
    let n = m.dof();
    let g = m.gravity();
    let points = mass_points(m, f);
    let (mut w, mut dw, mut ao) = (
        vec![Vec3::zeros(); n],
        vec![Vec3::zeros(); n],
        vec![Vec3::zeros(); n],
    );
    let (mut force, mut moment) = (vec![Vec3::zeros(); n], vec![Vec3::zeros(); n]);
    for (i, j) in m.joints().iter().enumerate() {
        let o = f.body[i].translation;
        let a = f.axis[i] * j.sign();
        let (wp, dwp, aop, d) = match j.parent {
            Some(p) => (w[p], dw[p], ao[p], o - f.body[p].translation),
            None => (Vec3::zeros(), Vec3::zeros(), Vec3::zeros(), Vec3::zeros()),
        };
        w[i] = wp;
        dw[i] = dwp;
        ao[i] = aop + dwp.cross(&d) + wp.cross(&wp.cross(&d));
        match j.kind {
            JointKind::Revolute => {
                w[i] += a * qd[i];
                dw[i] += wp.cross(&(a * qd[i])) + a * qdd[i];
            }
            JointKind::Prismatic => {
                ao[i] += wp.cross(&(a * qd[i])) * 2.0 + a * qdd[i];
            }
            other => panic!("the reference covers revolute and prismatic joints, not {other:?}"),
        }
        let (c, iw) = &points[i];
        let mass = m.link_inertial(i).mass;
        let r = c - o;
        let ac = ao[i] + dw[i].cross(&r) + w[i].cross(&w[i].cross(&r));
        force[i] = (ac - g) * mass;
        moment[i] = iw * dw[i] + w[i].cross(&(iw * w[i])) + r.cross(&force[i]);
    }
    let mut tau = DVec::zeros(n);
    for i in (0..n).rev() {
        let j = &m.joints()[i];
        let a = f.axis[i] * j.sign();
        tau[i] = match j.kind {
            JointKind::Prismatic => a.dot(&force[i]),
            _ => a.dot(&moment[i]),
        } + j.drive.armature() * qdd[i]
            + j.drive.friction(qd[i]);
        if let Some(p) = j.parent {
            let d = f.body[i].translation - f.body[p].translation;
            let (fi, ni) = (force[i], moment[i]);
            force[p] += fi;
            moment[p] += ni + d.cross(&fi);
        }
    }
    tau
}

/// `Rz(y) Ry(p) Rx(r)` (URDF's rpy), by Rodrigues about the coordinate axes.
fn rpy(r: f64, p: f64, y: f64) -> Mat3 {
    rodrigues(&Vec3::z(), y) * rodrigues(&Vec3::y(), p) * rodrigues(&Vec3::x(), r)
}

/// An angle as URDF files write them: 0, a multiple of pi/2 (exact or to
/// 11 digits, as ur_description does), or anything.
fn urdf_angle(rng: &mut impl Rng) -> f64 {
    match rng.random_range(0..5) {
        0 | 1 => 0.0,
        2 => FRAC_PI_2 * rng.random_range(-2..=2) as f64,
        // ur_description's 11-digit pi/2, deliberately not the constant
        3 => "1.57079632679".parse::<f64>().unwrap() * rng.random_range(-1..=1) as f64,
        _ => rng.random_range(-PI..PI),
    }
}

/// A random URDF-like tree: link frames are body frames (now and then a
/// general link frame, as the native format allows), joint origins with rpy
/// rotations, axes along or against a coordinate axis or anywhere, about a
/// quarter prismatic, a branch in most models, flips, offsets, drives.
fn random_urdf_tree(rng: &mut impl Rng, n: usize) -> Model {
    let axes = [
        Vec3::x(),
        Vec3::y(),
        Vec3::z(),
        -Vec3::x(),
        -Vec3::y(),
        -Vec3::z(),
    ];
    let mut joints = Vec::new();
    let mut links = Vec::new();
    let branch_at = (n >= 3 && rng.random_bool(0.8)).then(|| rng.random_range(2..n));
    for i in 0..n {
        let kind = if rng.random_bool(0.25) {
            JointKind::Prismatic
        } else {
            JointKind::Revolute
        };
        let parent = match i {
            0 => None,
            _ if Some(i) == branch_at => Some(rng.random_range(0..i - 1)),
            _ => Some(i - 1),
        };
        let axis = if rng.random_bool(0.7) {
            axes[rng.random_range(0..6)]
        } else {
            support::random_unit(rng)
        };
        let t_parent_joint = Se3::new(
            rpy(urdf_angle(rng), urdf_angle(rng), urdf_angle(rng)),
            Vec3::new(
                rng.random_range(-0.4..0.4),
                rng.random_range(-0.4..0.4),
                rng.random_range(-0.4..0.4),
            ) * if rng.random_bool(0.2) { 0.0 } else { 1.0 },
        );
        let t_joint_link = if rng.random_bool(0.15) {
            support::random_pose(rng)
        } else {
            Se3::identity()
        };
        joints.push(Joint {
            name: format!("j{}", i + 1),
            kind,
            parent,
            t_parent_joint,
            axis,
            flip: rng.random_bool(0.3),
            offset: if rng.random_bool(0.5) {
                0.0
            } else {
                rng.random_range(-1.0..1.0)
            },
            limits: Default::default(),
            drive: support::random_drive(rng),
            mimic: None,
        });
        links.push(Link {
            name: format!("l{}", i + 1),
            t_joint_link,
            inertial: Some(support::random_inertial(rng)),
            visuals: Vec::new(),
        });
    }
    let parts = ModelParts {
        name: format!("urdf-tree{n}"),
        description: String::new(),
        source: String::new(),
        joints,
        links,
        gravity: Vec3::new(0.3, -0.2, -9.81),
        t_world_base: if rng.random_bool(0.5) {
            Se3::identity()
        } else {
            support::random_pose(rng)
        },
        t_flange_tool: support::random_pose(rng),
        tool_link: rng.random_range(0..n),
        task: None,
        payload: rng.random_bool(0.3).then(|| support::random_payload(rng)),
        frames: Vec::new(),
        base_visuals: Vec::new(),
    };
    Model::from_parts(parts).expect("random URDF-like trees are valid")
}

/// `|a - b| <= tol (1 + max |b|)`, elementwise, with a message.
fn assert_close(a: &[f64], b: &[f64], tol: f64, what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: lengths");
    let scale = 1.0 + b.iter().fold(0.0f64, |s, x| s.max(x.abs()));
    let err = a
        .iter()
        .zip(b)
        .fold(0.0f64, |s, (x, y)| s.max((x - y).abs()));
    assert!(
        err <= tol * scale,
        "{what}: error {err:e} (scale {scale:e})\n{a:?}\n{b:?}"
    );
}

fn assert_pose(a: &Se3, b: &Se3, what: &str) {
    let err = a.max_abs_diff(b);
    assert!(err <= 1e-12, "{what}: pose error {err:e}\n{a:?}\n{b:?}");
}

const TOL: f64 = 1e-12;

#[test]
fn kernels_in_kernel_frames_match_the_users_frames_on_urdf_like_trees() {
    let mut rng = support::rng(2026);
    let mut structured = 0;
    let mut placements = 0;
    for case in 0..300 {
        let n = rng.random_range(1..=8);
        let m = random_urdf_tree(&mut rng, n);
        let what = format!("case {case} ({n} joints)");
        let mut d = Data::new(&m);
        let kinds = m.kernel_placements();
        for (i, j) in m.joints().iter().enumerate() {
            if j.parent.is_some() {
                // every non-root placement has the D-H structure
                assert!(
                    ["identity", "x", "zx"].contains(&kinds[i]),
                    "{what}: joint {i} placement {}",
                    kinds[i]
                );
                placements += 1;
                structured += usize::from(kinds[i] != "zx");
            }
        }
        for _ in 0..3 {
            let q = support::random_q(&mut rng, &m);
            let qd: Vec<f64> = (0..n).map(|_| rng.random_range(-1.5..1.5)).collect();
            let qdd: Vec<f64> = (0..n).map(|_| rng.random_range(-1.5..1.5)).collect();
            let f = reference_frames(&m, &q);

            fk(&m, &mut d, &q);
            for i in 0..n {
                assert_pose(&d.t_world_link[i], &f.link[i], &format!("{what}: link {i}"));
                assert_close(d.axis_world[i].as_slice(), f.axis[i].as_slice(), TOL, &what);
                // the kernel frame: the body origin, z along the user's axis
                let k = &d.t_world_body[i];
                assert_close(
                    k.translation.as_slice(),
                    f.body[i].translation.as_slice(),
                    TOL,
                    &what,
                );
                let z = k.rotation.column(2).into_owned();
                assert!(
                    (z.cross(&f.axis[i])).norm() < 1e-12,
                    "{what}: kernel z of {i}"
                );
            }
            assert_pose(&d.t_world_tool, &f.tool, &format!("{what}: tool"));

            let want = reference_jacobian(&m, &f, m.tool_link(), &f.tool.translation);
            let got = tool_jacobian(&m, &mut d, &q, ReferenceFrame::World).clone();
            assert_close(
                got.as_slice(),
                want.as_slice(),
                TOL,
                &format!("{what}: J world"),
            );
            assert_pose(&d.t_world_tool, &f.tool, &format!("{what}: tool after J"));
            let got = tool_jacobian(&m, &mut d, &q, ReferenceFrame::Local).clone();
            let want_local = in_axes(&want, &f.tool.rotation);
            assert_close(
                got.as_slice(),
                want_local.as_slice(),
                TOL,
                &format!("{what}: J local"),
            );
            for l in 0..n {
                let want = reference_jacobian(&m, &f, l, &f.link[l].translation);
                let got = link_jacobian(&m, &mut d, &q, l, ReferenceFrame::World).clone();
                assert_close(
                    got.as_slice(),
                    want.as_slice(),
                    TOL,
                    &format!("{what}: J link {l}"),
                );
                assert_pose(
                    &d.t_world_link[l],
                    &f.link[l],
                    &format!("{what}: link {l} after J"),
                );
                let got = link_jacobian(&m, &mut d, &q, l, ReferenceFrame::Local).clone();
                let want = in_axes(&want, &f.link[l].rotation);
                assert_close(
                    got.as_slice(),
                    want.as_slice(),
                    TOL,
                    &format!("{what}: J link {l} local"),
                );
            }

            let mm = reference_mass_matrix(&m, &f);
            let got = crba(&m, &mut d, &q).clone();
            assert_close(got.as_slice(), mm.as_slice(), TOL, &format!("{what}: crba"));
            let got = lagrange::mass_matrix(&m, &mut d, &q).clone();
            assert_close(
                got.as_slice(),
                mm.as_slice(),
                TOL,
                &format!("{what}: lagrange M"),
            );

            let tau = reference_rnea(&m, &f, &qd, &qdd);
            let got = rnea(&m, &mut d, &q, &qd, &qdd).clone();
            assert_close(
                got.as_slice(),
                tau.as_slice(),
                TOL,
                &format!("{what}: rnea"),
            );
            let zeros = vec![0.0; n];
            let g = reference_rnea(&m, &f, &zeros, &zeros);
            let got = gravity_torques(&m, &mut d, &q).clone();
            assert_close(
                got.as_slice(),
                g.as_slice(),
                TOL,
                &format!("{what}: gravity"),
            );

            // an external wrench on the tool: tau - J^T w
            let wrench = Vec6::from_iterator((0..6).map(|_| rng.random_range(-5.0..5.0)));
            let jt = reference_jacobian(&m, &f, m.tool_link(), &f.tool.translation);
            let want = &tau - jt.transpose() * DVec::from_column_slice(wrench.as_slice());
            let got = rnea_with_wrench(&m, &mut d, &q, &qd, &qdd, &wrench).clone();
            assert_close(
                got.as_slice(),
                want.as_slice(),
                TOL,
                &format!("{what}: wrench"),
            );

            // ABA: M qdd + h reproduces the applied forces
            let h = reference_rnea(&m, &f, &qd, &zeros);
            let acc = aba(&m, &mut d, &q, &qd, tau.as_slice()).clone();
            let back = &mm * &acc + &h;
            assert_close(
                back.as_slice(),
                tau.as_slice(),
                TOL,
                &format!("{what}: aba"),
            );

            let qdv = DVec::from_column_slice(&qd);
            let ke = 0.5 * qdv.dot(&(&mm * &qdv));
            let got = kinetic_energy(&m, &mut d, &q, &qd);
            assert_close(&[got], &[ke], TOL, &format!("{what}: kinetic energy"));
            let pe: f64 = mass_points(&m, &f)
                .iter()
                .enumerate()
                .map(|(i, (c, _))| -m.link_inertial(i).mass * m.gravity().dot(c))
                .sum();
            let got = potential_energy(&m, &mut d, &q);
            assert_close(&[got], &[pe], TOL, &format!("{what}: potential energy"));
        }
    }
    // the x-only form is the rule, the z-x form the exception (branches,
    // children of prismatic joints)
    assert!(
        structured * 2 > placements,
        "{structured} of {placements} placements are Rx"
    );
}

#[test]
fn a_chain_of_revolute_joints_gets_rx_placements() {
    // Any serial chain of revolute joints has modified-D-H frames, whatever
    // its rpy origins and axes.
    let mut rng = support::rng(7);
    for case in 0..200 {
        let n = rng.random_range(2..=7);
        let mut m = random_urdf_tree(&mut rng, n);
        let mut parts = m.parts().clone();
        for (i, j) in parts.joints.iter_mut().enumerate() {
            j.kind = JointKind::Revolute;
            j.parent = i.checked_sub(1);
        }
        m = Model::from_parts(parts).unwrap();
        let kinds = m.kernel_placements();
        let axes: Vec<_> = m
            .joints()
            .iter()
            .map(|j| (j.axis, j.t_parent_joint.rotation))
            .collect();
        assert!(
            kinds[1..].iter().all(|k| *k == "x" || *k == "identity"),
            "case {case}: {kinds:?}\n{axes:?}"
        );
    }
}

/// example-robot-data's directory, where scripts/pinocchio-bench.sh installs it.
fn example_robot_data() -> Option<PathBuf> {
    if let Some(dir) = std::env::var_os("EXAMPLE_ROBOT_DATA") {
        return Some(PathBuf::from(dir));
    }
    let lib = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../.cache/venv-pin/lib");
    std::fs::read_dir(lib).ok()?.flatten().find_map(|e| {
        let dir = e
            .path()
            .join("site-packages/cmeel.prefix/share/example-robot-data");
        dir.is_dir().then_some(dir)
    })
}

fn assert_rx_chain(m: &Model, what: &str) {
    let kinds = m.kernel_placements();
    assert!(
        kinds[1..].iter().all(|k| *k == "x" || *k == "identity"),
        "{what}: {kinds:?}"
    );
}

#[test]
fn ur5_and_panda_urdf_chains_get_rx_placements() {
    // the built-in arms exported as URDF (rpy origins, body = link frames)
    for name in ["ur5", "panda", "puma560"] {
        let m = kinodyn::library::builtin(name).unwrap();
        let text = model_to_urdf(&m).unwrap();
        let back = parse_urdf_str(&text, None, &UrdfOptions::default())
            .unwrap()
            .model;
        assert_rx_chain(&back, &format!("{name} exported as URDF"));
    }
    // example-robot-data's files, which the Pinocchio comparison reads
    let Some(erd) = example_robot_data() else {
        eprintln!("example-robot-data not installed (scripts/pinocchio-bench.sh --setup): skipped");
        return;
    };
    let package = |opts: UrdfOptions| UrdfOptions {
        package_paths: vec![("example-robot-data".into(), erd.clone())],
        ..opts
    };
    let ur5 = read_urdf(
        &erd.join("robots/ur_description/urdf/ur5_robot.urdf"),
        &package(UrdfOptions::default()),
    )
    .unwrap()
    .model;
    assert_eq!(ur5.dof(), 6);
    assert_rx_chain(&ur5, "example-robot-data ur5");
    let panda = read_urdf(
        &erd.join("robots/panda_description/urdf/panda.urdf"),
        &package(UrdfOptions {
            tip_link: Some("panda_hand".into()),
            ..Default::default()
        }),
    )
    .unwrap()
    .model;
    assert_eq!(panda.dof(), 7);
    assert_rx_chain(&panda, "example-robot-data panda");
}

#[test]
fn dh_models_keep_their_frames() {
    // A D-H table's body frames already have the structure: the kernel
    // frames are the body frames (the kernels' D-H fast path is unchanged).
    for b in kinodyn::library::BUILTINS {
        let m = kinodyn::library::builtin(b.name).unwrap();
        if m.dh_table().is_none() {
            continue;
        }
        let mut d = Data::new(&m);
        let q = vec![0.3; m.dof()];
        let f = reference_frames(&m, &q);
        fk(&m, &mut d, &q);
        for i in 0..m.dof() {
            assert_pose(
                &d.t_world_body[i],
                &f.body[i],
                &format!("{}: body {i}", b.name),
            );
        }
    }
}
