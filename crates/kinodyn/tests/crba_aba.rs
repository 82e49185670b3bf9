//! The body-frame CRBA and ABA (elementary-rotation transforms of
//! `spatial::elementary`) against independent algorithms: the mass matrix against the
//! Euler-Lagrange `lagrange::mass_matrix`, forward dynamics against the
//! Cholesky route and against RNEA, on the built-in D-H arms (the fast
//! `Rx(alpha) Rz(theta)` path) and on random chains and branched trees with
//! prismatic joints and general axes (the general path).
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "support.rs"]
mod support;

use kinodyn::dynamics::{aba, crba, forward_dynamics_cholesky, lagrange, rnea};
use kinodyn::model::dh::DhConvention;
use kinodyn::{Data, Model};
use rand::Rng;
use support::{random_dh_robot, random_q, random_tree_robot, rng};

/// max |a - b| <= tol * max(1, max |b|).
fn close(a: &[f64], b: &[f64], tol: f64, what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: lengths");
    let scale = b.iter().fold(1.0f64, |m, x| m.max(x.abs()));
    let err = a
        .iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    assert!(
        err <= tol * scale,
        "{what}: error {err:.3e} (scale {scale})\n{a:?}\n{b:?}"
    );
}

fn vec(r: &mut impl Rng, n: usize, s: f64) -> Vec<f64> {
    (0..n).map(|_| r.random_range(-s..s)).collect()
}

/// Every link gets mass, so M(q) is regular.
fn massive(m: Model, r: &mut impl Rng) -> Model {
    let mut parts = m.parts().clone();
    for l in &mut parts.links {
        if l.inertial.is_none() {
            l.inertial = Some(support::random_inertial(r));
        }
    }
    Model::from_parts(parts).expect("valid")
}

fn check(m: &Model, r: &mut impl Rng, what: &str) {
    let n = m.dof();
    let mut d = Data::new(m);
    let q = random_q(r, m);
    let qd = vec(r, n, 2.0);
    let qdd = vec(r, n, 3.0);
    let mm = crba(m, &mut d, &q).clone();
    assert_eq!((&mm - mm.transpose()).amax(), 0.0, "{what}: M symmetric");
    let ml = lagrange::mass_matrix(m, &mut d, &q).clone();
    close(
        mm.as_slice(),
        ml.as_slice(),
        1e-12,
        &format!("{what}: CRBA vs Lagrange"),
    );
    let tau = rnea(m, &mut d, &q, &qd, &qdd).clone();
    let back = aba(m, &mut d, &q, &qd, tau.as_slice()).clone();
    close(back.as_slice(), &qdd, 1e-9, &format!("{what}: ABA(RNEA)"));
    let chol = forward_dynamics_cholesky(m, &mut d, &q, &qd, tau.as_slice()).clone();
    close(
        back.as_slice(),
        chol.as_slice(),
        1e-9,
        &format!("{what}: ABA vs Cholesky"),
    );
    // a second call on the same Data gives the same result (no stale scratch)
    let again = crba(m, &mut d, &q).clone();
    assert_eq!(again, mm, "{what}: CRBA repeatable");
}

#[test]
fn builtin_arms_match_lagrange_and_cholesky() {
    let mut r = rng(71);
    for name in ["scara", "ur5", "panda", "puma560", "stanford", "planar2r"] {
        let m = kinodyn::library::builtin(name).expect("built in");
        for case in 0..40 {
            check(&m, &mut r, &format!("{name} case {case}"));
        }
    }
}

#[test]
fn random_chains_and_trees_match_lagrange_and_cholesky() {
    let mut r = rng(73);
    for case in 0..300 {
        let n = r.random_range(1..=10);
        let m = match case % 3 {
            0 => random_dh_robot(&mut r, n, DhConvention::Standard),
            1 => random_dh_robot(&mut r, n, DhConvention::Modified),
            _ => random_tree_robot(&mut r, n),
        };
        let m = massive(m, &mut r);
        check(&m, &mut r, &format!("case {case}"));
    }
}
