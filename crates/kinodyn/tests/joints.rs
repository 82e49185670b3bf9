//! The joint model: every joint type, mimic joints and floating bases.
//! The algorithms over every joint type against the one-coordinate kernels
//! (random trees), against the identities of rigid-body dynamics and against
//! finite differences on the configuration manifold (random trees mixing
//! every joint type); the configuration operations; model files.

use crate::support::{self, close, random_mixed_robot, random_tree_robot, rng};
use kinodyn::dynamics::{
    aba, crba, forward_dynamics_cholesky, gravity_torques, kinetic_energy, nonlinear_effects,
    potential_energy, rnea,
};
use kinodyn::kinematics::{fk, tool_jacobian};
use kinodyn::math::{DMat, DVec};
use kinodyn::model::DhConvention;
use kinodyn::spatial::AngleAxis;
use kinodyn::{Data, JointKind, Model, ReferenceFrame};
use rand::Rng;

fn random_vec(r: &mut impl Rng, n: usize) -> DVec {
    DVec::from_fn(n, |_, _| r.random_range(-1.0..1.0))
}

/// Every algorithm's result at one state, for comparing two models.
struct Results {
    tool: Vec<f64>,
    jacobian: Vec<f64>,
    tau: Vec<f64>,
    mass: Vec<f64>,
    qdd: Vec<f64>,
    gravity: Vec<f64>,
    kinetic: f64,
}

fn results(m: &Model, q: &DVec, qd: &DVec, qdd: &DVec, tau: &DVec) -> Results {
    let mut d = Data::new(m);
    let tool = fk(m, &mut d, q.as_slice())
        .to_homogeneous()
        .as_slice()
        .to_vec();
    let jacobian = tool_jacobian(m, &mut d, q.as_slice(), ReferenceFrame::World)
        .as_slice()
        .to_vec();
    let tau_out = rnea(m, &mut d, q.as_slice(), qd.as_slice(), qdd.as_slice())
        .as_slice()
        .to_vec();
    let mass = crba(m, &mut d, q.as_slice()).as_slice().to_vec();
    let qdd_out = aba(m, &mut d, q.as_slice(), qd.as_slice(), tau.as_slice())
        .as_slice()
        .to_vec();
    let gravity = gravity_torques(m, &mut d, q.as_slice()).as_slice().to_vec();
    let kinetic = kinetic_energy(m, &mut d, q.as_slice(), qd.as_slice());
    Results {
        tool,
        jacobian,
        tau: tau_out,
        mass,
        qdd: qdd_out,
        gravity,
        kinetic,
    }
}

#[test]
fn the_general_algorithms_equal_the_one_coordinate_kernels() {
    let mut r = rng(150);
    let mut models: Vec<Model> = Vec::new();
    for n in 1..=9 {
        models.push(random_tree_robot(&mut r, n));
        models.push(support::random_full_dh_robot(
            &mut r,
            n,
            DhConvention::Standard,
        ));
        models.push(support::random_full_dh_robot(
            &mut r,
            n,
            DhConvention::Modified,
        ));
    }
    for lib in ["scara", "puma560", "stanford", "ur5"] {
        models.push(kinodyn::library::builtin(lib).unwrap());
    }
    for (k, fast) in models.iter().enumerate() {
        assert!(!fast.uses_general_algorithms());
        let general = fast.with_general_algorithms();
        for s in 0..5 {
            let n = fast.dof();
            let q = DVec::from_vec(support::random_q(&mut r, fast));
            let (qd, qdd, tau) = (
                random_vec(&mut r, n),
                random_vec(&mut r, n),
                random_vec(&mut r, n),
            );
            let a = results(fast, &q, &qd, &qdd, &tau);
            let b = results(&general, &q, &qd, &qdd, &tau);
            let what = format!("model {k} ({}), state {s}", fast.name());
            let tol = 1e-10;
            close(&b.tool, &a.tool, tol, &format!("{what}: tool pose"));
            close(&b.jacobian, &a.jacobian, tol, &format!("{what}: Jacobian"));
            close(&b.tau, &a.tau, tol, &format!("{what}: rnea"));
            close(&b.mass, &a.mass, tol, &format!("{what}: crba"));
            close(&b.gravity, &a.gravity, tol, &format!("{what}: gravity"));
            close(
                &[b.kinetic],
                &[a.kinetic],
                tol,
                &format!("{what}: kinetic energy"),
            );
            // ABA divides by the articulated inertias: relative to M's
            // conditioning; a model whose M is singular gives no finite qdd
            // either way
            if a.qdd.iter().all(|x| x.is_finite()) {
                close(&b.qdd, &a.qdd, 1e-7, &format!("{what}: aba"));
            } else {
                assert!(b.qdd.iter().any(|x| !x.is_finite()), "{what}: aba");
            }
        }
    }
}

/// Random mixed trees: every joint type, branches, floating and fixed roots.
fn mixed_models(seed: u64, count: usize, mimic: bool, drives: bool) -> Vec<Model> {
    let mut r = rng(seed);
    (0..count)
        .map(|k| {
            let n = 1 + k % 12;
            let root = match k % 4 {
                0 => Some(JointKind::FreeFlyer),
                1 => Some(JointKind::Planar),
                _ => None,
            };
            random_mixed_robot(&mut r, n, root, mimic, drives)
        })
        .collect()
}

fn has_mimic(m: &Model) -> bool {
    m.joints().iter().any(|j| j.mimic.is_some())
}

#[test]
fn mixed_trees_hold_the_identities_of_rigid_body_dynamics() {
    let mut r = rng(151);
    let models = mixed_models(152, 72, true, true);
    let mut kinds_seen = std::collections::BTreeSet::new();
    let mut mimics = 0;
    for (k, m) in models.iter().enumerate() {
        for j in m.joints() {
            kinds_seen.insert(j.kind.as_str());
        }
        mimics += usize::from(has_mimic(m));
        let mut d = Data::new(m);
        let nv = m.nv();
        for s in 0..4 {
            let what = format!("model {k} (nq {}, nv {nv}), state {s}", m.nq());
            let q = m.random_configuration(&mut r);
            m.check_q(q.as_slice()).unwrap();
            let (qd, qdd) = (random_vec(&mut r, nv), random_vec(&mut r, nv));
            let mass = crba(m, &mut d, q.as_slice()).clone();
            // M symmetric positive definite
            close(
                mass.as_slice(),
                mass.transpose().as_slice(),
                1e-12,
                &format!("{what}: M symmetric"),
            );
            assert!(
                mass.clone().cholesky().is_some(),
                "{what}: M not positive definite"
            );
            // tau = M qdd + nle
            let tau = rnea(m, &mut d, q.as_slice(), qd.as_slice(), qdd.as_slice()).clone();
            let nle = nonlinear_effects(m, &mut d, q.as_slice(), qd.as_slice()).clone();
            close(
                tau.as_slice(),
                (&mass * &qdd + &nle).as_slice(),
                1e-9,
                &format!("{what}: rnea = M qdd + nle"),
            );
            // forward dynamics inverts inverse dynamics, both routes
            let back = aba(m, &mut d, q.as_slice(), qd.as_slice(), tau.as_slice()).clone();
            close(
                back.as_slice(),
                qdd.as_slice(),
                1e-7,
                &format!("{what}: aba"),
            );
            let chol =
                forward_dynamics_cholesky(m, &mut d, q.as_slice(), qd.as_slice(), tau.as_slice())
                    .clone();
            close(
                chol.as_slice(),
                qdd.as_slice(),
                1e-7,
                &format!("{what}: cholesky"),
            );
            // kinetic energy 1/2 qd^T M qd
            let t = kinetic_energy(m, &mut d, q.as_slice(), qd.as_slice());
            close(
                &[t],
                &[0.5 * qd.dot(&(&mass * &qd))],
                1e-10,
                &format!("{what}: kinetic energy"),
            );
        }
    }
    assert_eq!(kinds_seen.len(), 8, "every joint type: {kinds_seen:?}");
    assert!(mimics >= 10, "{mimics} models with mimic joints");
}

#[test]
fn mixed_trees_agree_with_finite_differences_on_the_manifold() {
    let mut r = rng(153);
    let models = mixed_models(154, 48, true, false);
    let h = 1e-6;
    for (k, m) in models.iter().enumerate() {
        let mut d = Data::new(m);
        let nv = m.nv();
        for s in 0..3 {
            let what = format!("model {k} (nq {}, nv {nv}), state {s}", m.nq());
            let q = m.random_configuration(&mut r);
            let jac = tool_jacobian(m, &mut d, q.as_slice(), ReferenceFrame::World).clone();
            let g = gravity_torques(m, &mut d, q.as_slice()).clone();
            let qd = random_vec(&mut r, nv);
            let mass = crba(m, &mut d, q.as_slice()).clone();
            let nle = nonlinear_effects(m, &mut d, q.as_slice(), qd.as_slice()).clone();
            let mut fd_jac = DMat::zeros(6, nv);
            let mut fd_g = DVec::zeros(nv);
            for c in 0..nv {
                let mut e = DVec::zeros(nv);
                e[c] = 1.0;
                let qp = m.integrate(q.as_slice(), e.as_slice(), h);
                let qm = m.integrate(q.as_slice(), e.as_slice(), -h);
                let tp = *fk(m, &mut d, qp.as_slice());
                let tm = *fk(m, &mut d, qm.as_slice());
                let v = (tp.translation - tm.translation) / (2.0 * h);
                let w = AngleAxis::from_rotation(&(tp.rotation * tm.rotation.transpose()))
                    .rotation_vector()
                    / (2.0 * h);
                for a in 0..3 {
                    fd_jac[(a, c)] = v[a];
                    fd_jac[(a + 3, c)] = w[a];
                }
                let up = potential_energy(m, &mut d, qp.as_slice());
                let um = potential_energy(m, &mut d, qm.as_slice());
                fd_g[c] = (up - um) / (2.0 * h);
            }
            close(
                jac.as_slice(),
                fd_jac.as_slice(),
                1e-6,
                &format!("{what}: Jacobian against FK differences"),
            );
            close(
                g.as_slice(),
                fd_g.as_slice(),
                1e-6,
                &format!("{what}: g against the potential's gradient"),
            );
            // the velocity terms: qd^T (nle - g) = 1/2 qd^T dM/dt qd
            let mp = crba(
                m,
                &mut d,
                m.integrate(q.as_slice(), qd.as_slice(), h).as_slice(),
            )
            .clone();
            let mm = crba(
                m,
                &mut d,
                m.integrate(q.as_slice(), qd.as_slice(), -h).as_slice(),
            )
            .clone();
            let mdot = (mp - mm) / (2.0 * h);
            let lhs = qd.dot(&(&nle - &g));
            let rhs = 0.5 * qd.dot(&(&mdot * &qd));
            close(
                &[lhs],
                &[rhs],
                1e-6,
                &format!("{what}: power of the velocity terms"),
            );
            let _ = mass;
        }
    }
}

#[test]
fn configuration_operations_stay_on_the_manifold() {
    let mut r = rng(155);
    for (k, m) in mixed_models(156, 36, true, false).iter().enumerate() {
        let what = format!("model {k}");
        let q0 = m.neutral_q();
        m.check_q(q0.as_slice()).unwrap();
        let q = m.random_configuration(&mut r);
        // small enough that no rotation passes pi
        let v = random_vec(&mut r, m.nv()) * 0.5;
        let q1 = m.integrate(q.as_slice(), v.as_slice(), 1.0);
        m.check_q(q1.as_slice()).unwrap();
        let back = m.difference(q.as_slice(), q1.as_slice());
        close(
            back.as_slice(),
            v.as_slice(),
            1e-9,
            &format!("{what}: difference"),
        );
        let zero = m.difference(q.as_slice(), q.as_slice());
        close(
            zero.as_slice(),
            &vec![0.0; m.nv()],
            1e-12,
            &format!("{what}: q - q"),
        );
        for (i, j) in m.joints().iter().enumerate() {
            if j.mimic.is_some() {
                continue;
            }
            let a = m.idx_q(i);
            let unit = match j.kind {
                JointKind::Spherical => Some(a..a + 4),
                JointKind::FreeFlyer => Some(a + 3..a + 7),
                JointKind::Planar => Some(a + 2..a + 4),
                _ => None,
            };
            if let Some(range) = unit {
                let norm = q1.as_slice()[range]
                    .iter()
                    .map(|x| x * x)
                    .sum::<f64>()
                    .sqrt();
                assert!((norm - 1.0).abs() < 1e-12, "{what}: joint {i} norm {norm}");
            }
        }
    }
    // a quaternion that is not unit is refused, naming the joint
    let m = random_mixed_robot(&mut r, 2, Some(JointKind::FreeFlyer), false, false);
    let mut q = m.neutral_q();
    q[3] = 2.0;
    let e = m.check_q(q.as_slice()).unwrap_err().to_string();
    assert!(e.contains("j1") && e.contains("quaternion"), "{e}");
}

#[test]
fn mixed_models_round_trip_through_the_model_file() {
    let mut r = rng(157);
    for (k, m) in mixed_models(158, 24, true, true).iter().enumerate() {
        let text = kinodyn::io::model_to_toml(m);
        let back = kinodyn::io::parse_model_str(&text, "mixed.toml")
            .unwrap_or_else(|e| panic!("model {k}: {e}\n{text}"));
        assert_eq!(back.nq(), m.nq());
        assert_eq!(back.nv(), m.nv());
        let q = m.random_configuration(&mut r);
        let (qd, qdd, tau) = (
            random_vec(&mut r, m.nv()),
            random_vec(&mut r, m.nv()),
            random_vec(&mut r, m.nv()),
        );
        let a = results(m, &q, &qd, &qdd, &tau);
        let b = results(&back, &q, &qd, &qdd, &tau);
        let what = format!("model {k} through TOML");
        close(&b.tool, &a.tool, 1e-12, &what);
        close(&b.tau, &a.tau, 1e-10, &what);
        close(&b.mass, &a.mass, 1e-10, &what);
    }
}

/// A two-link URDF robot: a base with mass, an arm on a revolute joint, a
/// finger pair on a prismatic joint and its mimic, and a wheel on a
/// planar joint.
const URDF: &str = r#"<robot name="rover">
  <link name="base"><inertial><mass value="2"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="arm"><inertial><origin xyz="0.2 0 0"/><mass value="1"/><inertia ixx="0.01" iyy="0.02" izz="0.02" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="f1"><inertial><mass value="0.1"/><inertia ixx="1e-4" iyy="1e-4" izz="1e-4" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="f2"><inertial><mass value="0.1"/><inertia ixx="1e-4" iyy="1e-4" izz="1e-4" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="puck"><inertial><mass value="0.5"/><inertia ixx="1e-3" iyy="1e-3" izz="1e-3" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="arm"/><origin xyz="0 0 0.3"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="10" velocity="1"/></joint>
  <joint name="finger1" type="prismatic"><parent link="arm"/><child link="f1"/><origin xyz="0.4 0 0"/><axis xyz="0 1 0"/><limit lower="0" upper="0.04" effort="10" velocity="1"/></joint>
  <joint name="finger2" type="prismatic"><parent link="arm"/><child link="f2"/><origin xyz="0.4 0 0"/><axis xyz="0 -1 0"/><limit lower="0" upper="0.04" effort="10" velocity="1"/><mimic joint="finger1" multiplier="1" offset="0"/></joint>
  <joint name="slide" type="planar"><parent link="base"/><child link="puck"/><origin xyz="0 0 -0.1"/><axis xyz="1 0 0"/></joint>
</robot>"#;

#[test]
fn urdf_floating_bases_planar_joints_and_mimic_joints_load() {
    use kinodyn::io::urdf::{UrdfOptions, parse_urdf_str};
    let fixed = parse_urdf_str(URDF, None, &UrdfOptions::default())
        .unwrap()
        .model;
    // shoulder 1, finger1 1, finger2 mimics it, the planar slide 4 / 3
    assert_eq!((fixed.nq(), fixed.nv()), (6, 5));
    let opts = UrdfOptions {
        floating_base: true,
        ..UrdfOptions::default()
    };
    let floating = parse_urdf_str(URDF, None, &opts).unwrap().model;
    assert_eq!((floating.nq(), floating.nv()), (13, 11));
    assert_eq!(floating.joints()[0].name, "root_joint");
    assert_eq!(floating.joints()[0].kind, JointKind::FreeFlyer);
    // at the neutral base pose both give the same tool pose and, with the
    // base held (zero base acceleration), the same joint forces
    let mut r = rng(159);
    let qf = fixed.random_configuration(&mut r);
    let mut q = floating.neutral_q();
    q.as_mut_slice()[7..].copy_from_slice(qf.as_slice());
    let (mut df, mut dd) = (Data::new(&fixed), Data::new(&floating));
    let a = *fk(&fixed, &mut df, qf.as_slice());
    let b = *fk(&floating, &mut dd, q.as_slice());
    assert!(a.max_abs_diff(&b) < 1e-14);
    let tf = rnea(&fixed, &mut df, qf.as_slice(), &[0.0; 5], &[0.0; 5]).clone();
    let tb = rnea(&floating, &mut dd, q.as_slice(), &[0.0; 11], &[0.0; 11]).clone();
    close(&tb.as_slice()[6..], tf.as_slice(), 1e-12, "joint forces");
    // the base's wrench holds the whole robot up: total weight along z
    let total: f64 = floating.total_mass();
    close(&[tb[2]], &[total * 9.81], 1e-12, "base force");
    // the planar joint's plane is normal to its URDF axis (x): it moves in y-z
    let j = fixed
        .joints()
        .iter()
        .position(|j| j.name == "slide")
        .unwrap();
    let mut qs = fixed.neutral_q();
    qs[fixed.idx_q(j)] = 0.25;
    fk(&fixed, &mut df, qs.as_slice());
    let moved = df.t_world_link[j].translation;
    fk(&fixed, &mut df, fixed.neutral_q().as_slice());
    let rest = df.t_world_link[j].translation;
    let delta = moved - rest;
    assert!(
        delta.x.abs() < 1e-15 && (delta.norm() - 0.25).abs() < 1e-15,
        "{delta:?}"
    );
    // the mimic finger follows: writing the URDF back keeps it
    let text = kinodyn::io::urdf::model_to_urdf(&fixed).unwrap();
    assert!(text.contains("<mimic joint=\"finger1\""), "{text}");
    let back = parse_urdf_str(&text, None, &UrdfOptions::default())
        .unwrap()
        .model;
    assert_eq!((back.nq(), back.nv()), (6, 5));
}

/// The world position of the whole robot's centre of mass at `q`.
fn centre_of_mass(m: &Model, d: &mut Data, q: &[f64]) -> kinodyn::math::Vec3 {
    fk(m, d, q);
    let mut c = kinodyn::math::Vec3::zeros();
    for i in 0..m.n_joints() {
        let b = m.link_inertial(i);
        c += d.t_world_link[i].transform_point(&b.com) * b.mass;
    }
    c / m.total_mass()
}

#[test]
fn floating_bases_simulate_on_the_manifold() {
    use kinodyn::simulation::{Integrator, SimOptions, ZeroTorque, simulate};
    let mut r = rng(177);
    for (case, n) in [1, 1, 3, 5, 8].into_iter().enumerate() {
        let m = random_mixed_robot(&mut r, n, Some(JointKind::FreeFlyer), false, false);
        let mut d = Data::new(&m);
        let q0 = m.random_configuration(&mut r);
        let qd0 = random_vec(&mut r, m.nv());
        let t_end = 0.4;
        let mut options = SimOptions::new(Integrator::dormand_prince(1e-11, 1e-11), t_end);
        options.hard_stops = false;
        let sim = simulate(&m, &mut ZeroTorque, q0.as_slice(), qd0.as_slice(), &options).unwrap();
        let last = sim.len() - 1;
        for k in 0..sim.len() {
            let q = sim.q_at(k);
            let norm = (q[3] * q[3] + q[4] * q[4] + q[5] * q[5] + q[6] * q[6]).sqrt();
            assert!(
                (norm - 1.0).abs() < 1e-12,
                "case {case}: |quaternion| = {norm}"
            );
        }
        // no friction, no stops: T + V is conserved
        let energy = |q: &[f64], qd: &[f64], d: &mut Data| {
            kinetic_energy(&m, d, q, qd) + potential_energy(&m, d, q)
        };
        let e0 = energy(q0.as_slice(), qd0.as_slice(), &mut d);
        let e1 = energy(sim.q_at(last), sim.qd_at(last), &mut d);
        let scale = kinetic_energy(&m, &mut d, q0.as_slice(), qd0.as_slice()).max(1.0);
        assert!(
            (e1 - e0).abs() < 1e-7 * scale,
            "case {case}: energy {e0} -> {e1}"
        );
        // no external force but gravity: the centre of mass falls freely,
        // c(t) = c0 + c'0 t + g t^2 / 2 (c'0 by a central difference in time)
        let h = 1e-6;
        let ahead = m.integrate(q0.as_slice(), qd0.as_slice(), h);
        let behind = m.integrate(q0.as_slice(), qd0.as_slice(), -h);
        let c0 = centre_of_mass(&m, &mut d, q0.as_slice());
        let cd0 = (centre_of_mass(&m, &mut d, ahead.as_slice())
            - centre_of_mass(&m, &mut d, behind.as_slice()))
            / (2.0 * h);
        let t = sim.times[last];
        let expected = c0 + cd0 * t + m.gravity() * (0.5 * t * t);
        let c1 = centre_of_mass(&m, &mut d, sim.q_at(last));
        assert!(
            (c1 - expected).norm() < 1e-6 * (1.0 + cd0.norm()),
            "case {case}: centre of mass {c1} against {expected}"
        );
    }
}

#[test]
fn planar_and_spherical_roots_simulate_conserving_energy() {
    use kinodyn::simulation::{Integrator, SimOptions, ZeroTorque, simulate};
    let mut r = rng(178);
    for root in [JointKind::Planar, JointKind::Spherical] {
        for n in [1, 4] {
            let m = random_mixed_robot(&mut r, n, Some(root), false, false);
            let mut d = Data::new(&m);
            let q0 = m.random_configuration(&mut r);
            let qd0 = random_vec(&mut r, m.nv());
            let mut options = SimOptions::new(Integrator::dormand_prince(1e-11, 1e-11), 0.3);
            options.hard_stops = false;
            let sim =
                simulate(&m, &mut ZeroTorque, q0.as_slice(), qd0.as_slice(), &options).unwrap();
            let last = sim.len() - 1;
            let q = sim.q_at(last);
            let unit = match root {
                JointKind::Planar => q[2].hypot(q[3]),
                _ => (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt(),
            };
            assert!((unit - 1.0).abs() < 1e-12, "{root:?}: unit part {unit}");
            let e0 = kinetic_energy(&m, &mut d, q0.as_slice(), qd0.as_slice())
                + potential_energy(&m, &mut d, q0.as_slice());
            let e1 =
                kinetic_energy(&m, &mut d, q, sim.qd_at(last)) + potential_energy(&m, &mut d, q);
            let scale = kinetic_energy(&m, &mut d, q0.as_slice(), qd0.as_slice()).max(1.0);
            assert!(
                (e1 - e0).abs() < 1e-7 * scale,
                "{root:?} n {n}: energy {e0} -> {e1}"
            );
        }
    }
}

#[test]
fn euler_lagrange_covers_helical_joints() {
    use kinodyn::dynamics::lagrange;
    let mut r = rng(179);
    let mut helical = 0;
    for n in 1..=7 {
        for _ in 0..4 {
            let m = support::random_screw_robot(&mut r, n);
            assert!(lagrange::covers(&m));
            helical += m
                .joints()
                .iter()
                .filter(|j| matches!(j.kind, JointKind::Helical { .. }))
                .count();
            let mut d = Data::new(&m);
            let q = m.random_configuration(&mut r);
            let (qd, qdd) = (random_vec(&mut r, n), random_vec(&mut r, n));
            let ne = rnea(&m, &mut d, q.as_slice(), qd.as_slice(), qdd.as_slice()).clone();
            let el =
                lagrange::inverse_dynamics(&m, &mut d, q.as_slice(), qd.as_slice(), qdd.as_slice())
                    .clone();
            close(
                el.as_slice(),
                ne.as_slice(),
                1e-10,
                "Euler–Lagrange O(n^2) against RNEA",
            );
            let ch = lagrange::inverse_dynamics_christoffel(
                &m,
                &mut d,
                q.as_slice(),
                qd.as_slice(),
                qdd.as_slice(),
            )
            .clone();
            close(
                ch.as_slice(),
                ne.as_slice(),
                1e-10,
                "Euler–Lagrange by Christoffel against RNEA",
            );
            let ml = lagrange::mass_matrix(&m, &mut d, q.as_slice()).clone();
            let mc = crba(&m, &mut d, q.as_slice()).clone();
            close(
                ml.as_slice(),
                mc.as_slice(),
                1e-10,
                "Lagrange M against CRBA",
            );
        }
    }
    assert!(helical > 10, "{helical} helical joints");
    // no other multi-coordinate or mimic joint
    let m = random_mixed_robot(&mut r, 3, Some(JointKind::Spherical), false, false);
    assert!(!lagrange::covers(&m));
}
