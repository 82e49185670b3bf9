//! The O(n^2) Euler–Lagrange inverse dynamics (`lagrange::inverse_dynamics`,
//! `Mdot qd - dT/dq` from velocity-level quantities) against the O(n^4) route
//! through the Christoffel symbols (`inverse_dynamics_christoffel`) and
//! against RNEA, on random D-H robots (both conventions, 1-7 joints,
//! prismatic joints, friction, armature, payloads) and random trees; and
//! the body frames its own forward-kinematics pass leaves against `fk`.

use crate::support::{
    close, random_dh_robot, random_drive, random_inertial, random_payload, random_q,
    random_tree_robot, rng, scara,
};
use kinodyn::dynamics::{lagrange, rnea};
use kinodyn::model::dh::DhConvention;
use kinodyn::{Data, Model};
use rand::Rng;
use rand_chacha::ChaCha8Rng;

/// Every link massive (trees may have massless links), random drives
/// (friction, armature) on most joints, and a payload some of the time.
fn with_drives(r: &mut ChaCha8Rng, m: Model) -> Model {
    let mut parts = m.parts().clone();
    for l in &mut parts.links {
        if l.inertial.is_none() {
            l.inertial = Some(random_inertial(r));
        }
    }
    for j in &mut parts.joints {
        j.drive = random_drive(r);
    }
    parts.payload = r.random_bool(0.4).then(|| random_payload(r));
    Model::from_parts(parts).expect("valid")
}

fn random_vec(r: &mut ChaCha8Rng, n: usize, s: f64) -> Vec<f64> {
    (0..n).map(|_| r.random_range(-s..s)).collect()
}

fn check(m: &Model, r: &mut ChaCha8Rng, states: usize, what: &str) {
    let n = m.dof();
    let mut d = Data::new(m);
    for s in 0..states {
        let q = random_q(r, m);
        let mut qd = random_vec(r, n, 3.0);
        let qdd = random_vec(r, n, 5.0);
        if s == 0 {
            // a joint at rest: friction's sign is 0 there
            qd[0] = 0.0;
        }
        let fast = lagrange::inverse_dynamics(m, &mut d, &q, &qd, &qdd).clone();
        let slow = lagrange::inverse_dynamics_christoffel(m, &mut d, &q, &qd, &qdd).clone();
        let newton = rnea(m, &mut d, &q, &qd, &qdd).clone();
        close(
            fast.as_slice(),
            slow.as_slice(),
            1e-10,
            &format!("{what} state {s}: fast vs Christoffel"),
        );
        close(
            fast.as_slice(),
            newton.as_slice(),
            1e-10,
            &format!("{what} state {s}: fast vs RNEA"),
        );
    }
}

#[test]
fn fast_lagrange_matches_christoffel_and_rnea_on_dh_robots() {
    let mut r = rng(6101);
    for n in 1..=7 {
        for convention in [DhConvention::Standard, DhConvention::Modified] {
            for case in 0..12 {
                let m = random_dh_robot(&mut r, n, convention);
                let m = with_drives(&mut r, m);
                check(&m, &mut r, 4, &format!("{convention:?} n={n} case {case}"));
            }
        }
    }
}

#[test]
fn fast_lagrange_matches_christoffel_and_rnea_on_trees() {
    let mut r = rng(6102);
    for n in 1..=7 {
        for case in 0..20 {
            let m = random_tree_robot(&mut r, n);
            let m = with_drives(&mut r, m);
            check(&m, &mut r, 4, &format!("tree n={n} case {case}"));
        }
    }
}

#[test]
fn fast_lagrange_matches_on_the_scara() {
    let mut r = rng(6103);
    check(&scara(), &mut r, 200, "scara");
}

/// With qd = 0 the velocity terms vanish: tau = M qdd + g + friction(0).
#[test]
fn fast_lagrange_at_rest_is_m_qdd_plus_g() {
    let mut r = rng(6104);
    for case in 0..50 {
        let m = random_tree_robot(&mut r, 1 + case % 7);
        let m = with_drives(&mut r, m);
        let n = m.dof();
        let mut d = Data::new(&m);
        let q = random_q(&mut r, &m);
        let qdd = random_vec(&mut r, n, 5.0);
        let tau = lagrange::inverse_dynamics(&m, &mut d, &q, &vec![0.0; n], &qdd).clone();
        let mm = lagrange::mass_matrix(&m, &mut d, &q).clone();
        let g = lagrange::gravity_vector(&m, &mut d, &q).clone();
        let want = &mm * kinodyn::math::DVec::from_column_slice(&qdd) + g;
        close(
            tau.as_slice(),
            want.as_slice(),
            1e-10,
            &format!("case {case}: at rest"),
        );
    }
}

/// The pass's own forward kinematics (D-H shaped steps, general placements)
/// leaves exactly `fk`'s body frames, on D-H robots of both conventions and trees.
#[test]
fn fast_lagrange_leaves_the_body_frames_of_fk() {
    let mut r = rng(6105);
    for case in 0..60 {
        let n = 1 + case % 7;
        let m = match case % 3 {
            0 => random_dh_robot(&mut r, n, DhConvention::Standard),
            1 => random_dh_robot(&mut r, n, DhConvention::Modified),
            _ => random_tree_robot(&mut r, n),
        };
        let m = with_drives(&mut r, m);
        let mut d = Data::new(&m);
        let mut e = Data::new(&m);
        let q = random_q(&mut r, &m);
        let qd = random_vec(&mut r, n, 3.0);
        let qdd = random_vec(&mut r, n, 5.0);
        lagrange::inverse_dynamics(&m, &mut d, &q, &qd, &qdd);
        kinodyn::kinematics::fk(&m, &mut e, &q);
        assert_eq!(d.t_world_body, e.t_world_body, "case {case}: body frames");
    }
}
