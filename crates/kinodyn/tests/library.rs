//! The built-in robots: every one loads, validates and round-trips; forward
//! kinematics at published reference configurations; M(q) symmetric positive
//! definite; RNEA against the independent Euler–Lagrange model; the planar 2R
//! arm against its textbook closed forms; the PUMA's drive conversions.

use crate::support::rng;
use kinodyn::dynamics::{crba, gravity_torques, lagrange, rnea};
use kinodyn::io::{model_to_toml, parse_model_str};
use kinodyn::kinematics::fk;
use kinodyn::library::load_robot;
use kinodyn::library::{self, BUILTINS};
use kinodyn::math::{DMat, Mat3, Vec3};
use kinodyn::{Data, JointKind, Model};
use rand::Rng;
use std::f64::consts::{FRAC_PI_2, PI};

fn workspace_file(rel: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(rel)
}

/// A random joint vector inside the limits (angles without limits in (-pi, pi)).
fn random_q_in_limits(r: &mut impl Rng, m: &Model) -> Vec<f64> {
    m.joints()
        .iter()
        .map(|j| {
            let (lo, hi) = j.limits.position.unwrap_or(match j.kind {
                JointKind::Prismatic => (-0.5, 0.5),
                _ => (-PI, PI),
            });
            r.random_range(lo..hi)
        })
        .collect()
}

fn random_vec(r: &mut impl Rng, n: usize, s: f64) -> Vec<f64> {
    (0..n).map(|_| r.random_range(-s..s)).collect()
}

fn assert_pose(m: &Model, q: &[f64], p: [f64; 3], rot: Option<[[f64; 3]; 3]>, tol: f64) {
    let mut d = Data::new(m);
    let t = *fk(m, &mut d, q);
    let e = (t.translation - Vec3::from(p)).norm();
    assert!(
        e < tol,
        "{} at {q:?}: tool at {:?}, expected {p:?}",
        m.name(),
        t.translation
    );
    if let Some(r) = rot {
        let r = Mat3::from_row_slice(&r.concat());
        assert!(
            (t.rotation - r).abs().max() < 1e-12,
            "{} at {q:?}: R = {}, expected {r}",
            m.name(),
            t.rotation
        );
    }
}

#[test]
fn every_builtin_loads_validates_and_names_itself() {
    let names: Vec<&str> = BUILTINS.iter().map(|b| b.name).collect();
    assert_eq!(
        names,
        ["scara", "puma560", "stanford", "ur5", "panda", "planar2r"]
    );
    for b in BUILTINS {
        let m = load_robot(b.name).unwrap();
        assert_eq!(m, (b.build)());
        assert_eq!(m.name(), b.name);
        assert!(!m.source().is_empty(), "{}: no source", b.name);
        assert!(!b.source_short.is_empty() && !b.summary.is_empty());
        // the embedded file is the model (parsed again, with validation)
        if let Some(text) = b.toml {
            assert_eq!(parse_model_str(text, b.name).unwrap(), m);
        }
        // every link has physical mass properties (checked by the builder;
        // here the principal moments' triangle inequality margin is shown)
        for (i, l) in m.links().iter().enumerate() {
            let inertial = l.inertial.as_ref().expect("every built-in link has mass");
            assert!(inertial.mass > 0.0);
            let e = inertial.inertia.symmetric_eigenvalues();
            assert!(e.min() >= 0.0, "{} link {}: {e}", b.name, i + 1);
            let margin = e.sum() - 2.0 * e.max();
            assert!(
                margin >= -1e-15,
                "{} link {}: margin {margin}",
                b.name,
                i + 1
            );
        }
        if b.name != "scara" {
            assert!(m.dh_table().is_some(), "{}: a D-H model", b.name);
        }
    }
}

#[test]
fn panda_inertias_are_strictly_physical() {
    // Gaz et al. retrieved their parameters under feasibility constraints:
    // every tensor is positive definite and strictly inside the triangle
    // inequality, link 2 only just (margin 1.7e-6 kg m^2).
    let m = library::panda();
    for (i, l) in m.links().iter().enumerate() {
        let inertial = l.inertial.as_ref().unwrap();
        let e = inertial.inertia.symmetric_eigenvalues();
        let margin = e.sum() - 2.0 * e.max();
        println!(
            "panda link {}: principal moments {:.4e} {:.4e} {:.4e}, triangle margin {margin:.2e} kg m^2",
            i + 1,
            e[0],
            e[1],
            e[2]
        );
        assert!(
            e.min() > 1e-4,
            "panda link {}: principal moments {e}",
            i + 1
        );
        assert!(
            margin > 1e-6,
            "panda link {}: triangle margin {margin}",
            i + 1
        );
    }
}

#[test]
fn model_files_in_models_equal_the_builtins() {
    for b in BUILTINS {
        let Some(text) = b.toml else { continue };
        let path = workspace_file(&format!("models/{}.toml", b.name));
        let on_disk = std::fs::read_to_string(&path).unwrap();
        assert_eq!(
            on_disk,
            text,
            "{} differs from the built-in's file (copy crates/kinodyn/src/model/library/{}.toml)",
            path.display(),
            b.name
        );
        assert_eq!(load_robot(path.to_str().unwrap()).unwrap(), (b.build)());
    }
}

#[test]
fn every_builtin_round_trips_through_the_writer() {
    for b in BUILTINS {
        let m = (b.build)();
        let text = model_to_toml(&m);
        let back = parse_model_str(&text, "written.toml").unwrap();
        assert_eq!(back, m, "{}", b.name);
        assert_eq!(back.dh_table(), m.dh_table(), "{}", b.name);
    }
}

#[test]
fn puma560_fk_at_qz_and_qr_is_corkes() {
    let m = library::puma560();
    // qz: Corke, Robotics, Vision and Control: tool at (0.4521, -0.15005, 0.4318), R = I
    assert_pose(
        &m,
        &[0.0; 6],
        [0.4318 + 0.0203, -0.15005, 0.4318],
        Some([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]),
        1e-15,
    );
    // qr = (0, 90, -90, 0, 0, 0) deg, the arm up: (a3, -d3, a2 + d4)
    assert_pose(
        &m,
        &[0.0, FRAC_PI_2, -FRAC_PI_2, 0.0, 0.0, 0.0],
        [0.0203, -0.15005, 0.8636],
        Some([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]),
        1e-15,
    );
}

#[test]
fn puma560_gravity_at_qz_is_corkes() {
    // Corke, Robotics, Vision and Control, sec. 9.2: p560.gravload(qz) =
    // (0, 37.4837, 0.2489, 0, 0, 0) N m (masses and centres of mass only).
    let m = library::puma560();
    let mut d = Data::new(&m);
    let g = gravity_torques(&m, &mut d, &[0.0; 6]).clone();
    let expected = [0.0, 37.4837, 0.2489, 0.0, 0.0, 0.0];
    for (k, (x, y)) in g.iter().zip(expected).enumerate() {
        assert!((x - y).abs() < 5e-5, "g[{k}] = {x}, expected {y}: {g}");
    }
}

#[test]
fn puma560_drives_are_the_published_motor_values_at_the_joint() {
    // (Jm, G, B, Tc+, Tc-) of mdl_puma560, measured at the motor
    let published: [(f64, f64, f64, f64, f64); 6] = [
        (200e-6, -62.6111, 1.48e-3, 0.395, -0.435),
        (200e-6, 107.815, 0.817e-3, 0.126, -0.071),
        (200e-6, -53.7063, 1.38e-3, 0.132, -0.105),
        (33e-6, 76.0364, 71.2e-6, 11.2e-3, -16.9e-3),
        (33e-6, 71.923, 82.6e-6, 9.26e-3, -14.5e-3),
        (33e-6, 76.686, 36.7e-6, 3.96e-3, -10.5e-3),
    ];
    let m = library::puma560();
    for (j, (jm, g, b, tp, tn)) in m.joints().iter().zip(published) {
        let d = &j.drive;
        let rel = |x: f64, y: f64| (x - y).abs() <= 1e-15 * y.abs();
        assert!(rel(d.rotor_inertia, jm), "{}", j.name);
        assert!(rel(d.gear_ratio, g.abs()), "{}", j.name);
        assert!(
            rel(d.viscous, b * g * g),
            "{}: {} vs {}",
            j.name,
            d.viscous,
            b * g * g
        );
        let coulomb = g.abs() * ((tp.abs() + tn.abs()) / 2.0);
        assert!(
            rel(d.coulomb, coulomb),
            "{}: {} vs {coulomb}",
            j.name,
            d.coulomb
        );
        assert!(rel(d.armature(), jm * g * g), "{}", j.name);
    }
}

#[test]
fn puma560_link1_mass_does_not_enter_the_dynamics() {
    // m1 = 0 in the tabulation; the built-in's 1 g disk on the joint axis is
    // dynamically identical to any other mass there.
    let m = library::puma560();
    let mut parts = m.parts().clone();
    parts.links[0].inertial.as_mut().unwrap().mass = 25.0;
    let heavy = Model::from_parts(parts).unwrap();
    let (mut d1, mut d2) = (Data::new(&m), Data::new(&heavy));
    let mut r = rng(560);
    for _ in 0..20 {
        let q = random_q_in_limits(&mut r, &m);
        let qd = random_vec(&mut r, 6, 2.0);
        let qdd = random_vec(&mut r, 6, 5.0);
        let a = rnea(&m, &mut d1, &q, &qd, &qdd).clone();
        let b = rnea(&heavy, &mut d2, &q, &qd, &qdd).clone();
        assert!((a - b).amax() < 1e-12);
    }
}

#[test]
fn stanford_fk_at_zero_angles() {
    let m = library::stanford();
    // theta = 0, d3 = 0.5 m: tool straight up above the shoulder offset,
    // at (0, d2, d1 + d3 + d6); x6 = -y0, y6 = x0, z6 = z0.
    for d3 in [0.0, 0.5, 1.2] {
        assert_pose(
            &m,
            &[0.0, 0.0, d3, 0.0, 0.0, 0.0],
            [0.0, 0.154, 0.412 + d3 + 0.263],
            Some([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]),
            1e-15,
        );
    }
}

#[test]
fn ur5_fk_at_zero_is_the_stretched_arm() {
    let m = library::ur5();
    let (d1, a2, a3, d4, d5, d6) = (0.089159, -0.425, -0.39225, 0.10915, 0.09465, 0.0823);
    assert_pose(
        &m,
        &[0.0; 6],
        [a2 + a3, -(d4 + d6), d1 - d5],
        Some([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]]),
        1e-15,
    );
    // shoulder lift -90 deg: the arm straight up (x2 = -z0), the wrist
    // offsets d5 along -x0 and d4 + d6 along -y0
    assert_pose(
        &m,
        &[0.0, -FRAC_PI_2, 0.0, 0.0, 0.0, 0.0],
        [-d5, -(d4 + d6), d1 - a2 - a3],
        None,
        1e-15,
    );
}

#[test]
fn panda_flange_at_zero_and_at_franka_ready_pose() {
    let m = library::panda();
    // q = 0: flange at (a7, 0, d1 + d3 + d5 - d_F) = (0.088, 0, 0.926), z pointing down
    assert_pose(
        &m,
        &[0.0; 7],
        [0.088, 0.0, 0.926],
        Some([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]]),
        1e-15,
    );
    // q4 = -90 deg, q6 = 90 deg (inside the limits): the forearm horizontal
    // along +x, the flange pointing down: x = a4 + d5 + a7, z = d1 + d3 + a4 - d_F.
    assert_pose(
        &m,
        &[0.0, 0.0, 0.0, -FRAC_PI_2, 0.0, FRAC_PI_2, 0.0],
        [0.0825 + 0.384 + 0.088, 0.0, 0.649 + 0.0825 - 0.107],
        Some([[1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, -1.0]]),
        1e-15,
    );
}

#[test]
fn mass_matrices_are_symmetric_positive_definite() {
    let mut r = rng(2024);
    for b in BUILTINS {
        let m = (b.build)();
        let mut d = Data::new(&m);
        for _ in 0..50 {
            let q = random_q_in_limits(&mut r, &m);
            let mm: DMat = crba(&m, &mut d, &q).clone();
            let scale = mm.amax();
            assert!(
                (&mm - mm.transpose()).amax() <= 1e-14 * scale,
                "{}: M not symmetric",
                b.name
            );
            let e = mm.clone().symmetric_eigenvalues();
            assert!(e.min() > 0.0, "{} at {q:?}: eigenvalues {e}", b.name);
            assert!(mm.clone().cholesky().is_some(), "{}", b.name);
            let ml = lagrange::mass_matrix(&m, &mut d, &q).clone();
            assert!(
                (&ml - &mm).amax() <= 1e-12 * scale,
                "{}: CRBA vs Lagrange",
                b.name
            );
        }
    }
}

#[test]
fn rnea_agrees_with_euler_lagrange_on_every_builtin() {
    let mut r = rng(77);
    for b in BUILTINS {
        let m = (b.build)();
        let n = m.dof();
        let mut d = Data::new(&m);
        let mut worst = 0.0f64;
        for _ in 0..50 {
            let q = random_q_in_limits(&mut r, &m);
            let qd = random_vec(&mut r, n, 2.0);
            let qdd = random_vec(&mut r, n, 5.0);
            let a = rnea(&m, &mut d, &q, &qd, &qdd).clone();
            let l = lagrange::inverse_dynamics(&m, &mut d, &q, &qd, &qdd).clone();
            let scale = a.amax().max(1.0);
            let e = (&a - &l).amax() / scale;
            worst = worst.max(e);
            assert!(e <= 1e-10, "{}: RNEA {a} vs Lagrange {l}", b.name);
        }
        println!(
            "{}: max |RNEA - Lagrange| / max(1, |tau|) = {worst:.1e}",
            b.name
        );
    }
}

/// Spong, Hutchinson & Vidyasagar, the planar elbow manipulator:
/// `d11 = m1 lc1^2 + m2 (l1^2 + lc2^2 + 2 l1 lc2 c2) + I1 + I2`,
/// `d12 = m2 (lc2^2 + l1 lc2 c2) + I2`, `d22 = m2 lc2^2 + I2`,
/// `h = -m2 l1 lc2 s2`, `C = [[h qd2, h (qd1 + qd2)], [-h qd1, 0]]`,
/// `g1 = (m1 lc1 + m2 l1) g c1 + m2 lc2 g c12`, `g2 = m2 lc2 g c12`.
#[test]
fn planar2r_matches_the_textbook_closed_forms() {
    let m = library::planar2r();
    let (m1, m2, l1, lc1, lc2) = (1.0, 1.0, 1.0, 0.5, 0.5);
    let (i1, i2) = (1.0 / 12.0, 1.0 / 12.0);
    let g0 = 9.81;
    let mut d = Data::new(&m);
    let mut r = rng(2);
    for _ in 0..100 {
        let q = random_vec(&mut r, 2, PI);
        let qd = random_vec(&mut r, 2, 3.0);
        let qdd = random_vec(&mut r, 2, 5.0);
        let (c1, c2, s2, c12) = (q[0].cos(), q[1].cos(), q[1].sin(), (q[0] + q[1]).cos());
        let d11 = m1 * lc1 * lc1 + m2 * (l1 * l1 + lc2 * lc2 + 2.0 * l1 * lc2 * c2) + i1 + i2;
        let d12 = m2 * (lc2 * lc2 + l1 * lc2 * c2) + i2;
        let d22 = m2 * lc2 * lc2 + i2;
        let h = -m2 * l1 * lc2 * s2;
        let cm = [[h * qd[1], h * (qd[0] + qd[1])], [-h * qd[0], 0.0]];
        let g = [
            (m1 * lc1 + m2 * l1) * g0 * c1 + m2 * lc2 * g0 * c12,
            m2 * lc2 * g0 * c12,
        ];
        let mm = [[d11, d12], [d12, d22]];

        let mk = crba(&m, &mut d, &q).clone();
        let ck = lagrange::coriolis_matrix(&m, &mut d, &q, &qd).clone();
        let gk = gravity_torques(&m, &mut d, &q).clone();
        let tk = rnea(&m, &mut d, &q, &qd, &qdd).clone();
        for i in 0..2 {
            for j in 0..2 {
                assert!(
                    (mk[(i, j)] - mm[i][j]).abs() < 1e-14,
                    "M[{i}][{j}] at {q:?}"
                );
                assert!(
                    (ck[(i, j)] - cm[i][j]).abs() < 1e-13,
                    "C[{i}][{j}] at {q:?}"
                );
            }
            assert!((gk[i] - g[i]).abs() < 1e-13, "g[{i}] at {q:?}");
            let tau =
                mm[i][0] * qdd[0] + mm[i][1] * qdd[1] + cm[i][0] * qd[0] + cm[i][1] * qd[1] + g[i];
            assert!((tk[i] - tau).abs() < 1e-12, "tau[{i}] at {q:?}");
        }
    }
    // and its forward kinematics: the tip at (c1 + c12, s1 + s12, 0)
    for q in [[0.3, -1.1], [2.0, 0.5], [-PI / 3.0, PI / 2.0]] {
        let p = [
            q[0].cos() + (q[0] + q[1]).cos(),
            q[0].sin() + (q[0] + q[1]).sin(),
            0.0,
        ];
        assert_pose(&m, &q, p, None, 1e-15);
    }
}
