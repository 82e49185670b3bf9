//! Shared test helpers: seeded random D-H robots and states.
#![allow(dead_code)]

use kinodyn::math::{Mat3, Vec3};
use kinodyn::model::dh::{DhConvention, DhExtras, DhRow, DhTable};
use kinodyn::{Inertial, JointKind, Limits, Model};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

/// A seeded RNG.
pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// A random physically valid inertial (principal moments of a box, rotated).
pub fn random_inertial(rng: &mut impl Rng) -> Inertial {
    let m = rng.random_range(0.1..5.0);
    let (a, b, c): (f64, f64, f64) = (
        rng.random_range(0.02..0.5),
        rng.random_range(0.02..0.5),
        rng.random_range(0.02..0.5),
    );
    let d = Vec3::new(b * b + c * c, a * a + c * c, a * a + b * b) * (m / 12.0);
    let axis = Vec3::new(
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
    )
    .normalize();
    let r = kinodyn::spatial::rotation_about(&axis, rng.random_range(-PI..PI));
    Inertial {
        mass: m,
        com: Vec3::new(
            rng.random_range(-0.3..0.3),
            rng.random_range(-0.3..0.3),
            rng.random_range(-0.3..0.3),
        ),
        inertia: r * Mat3::from_diagonal(&d) * r.transpose(),
    }
}

/// The D-H table of a random n-joint robot: random types, lengths, twists
/// (some at exact multiples of 90 deg), flips and offsets.
pub fn random_dh_table(rng: &mut impl Rng, n: usize, convention: DhConvention) -> DhTable {
    let rows = (0..n)
        .map(|i| {
            let kind = if rng.random_bool(0.3) {
                JointKind::Prismatic
            } else {
                JointKind::Revolute
            };
            let alpha = if rng.random_bool(0.4) {
                [0.0, PI / 2.0, -PI / 2.0, PI][rng.random_range(0..4)]
            } else {
                rng.random_range(-PI..PI)
            };
            DhRow {
                joint_name: format!("q{}", i + 1),
                link_name: format!("link{}", i + 1),
                kind,
                a: if rng.random_bool(0.3) {
                    0.0
                } else {
                    rng.random_range(-0.6..0.6)
                },
                alpha,
                d: rng.random_range(-0.4..0.4),
                theta: rng.random_range(-PI..PI),
                flip: rng.random_bool(0.3),
                limits: Limits::default(),
                inertial: Some(random_inertial(rng)),
            }
        })
        .collect();
    DhTable { convention, rows }
}

/// A random n-joint D-H robot with random gravity, base and tool transforms.
pub fn random_dh_robot(rng: &mut impl Rng, n: usize, convention: DhConvention) -> Model {
    let table = random_dh_table(rng, n, convention);
    let extras = DhExtras {
        name: format!("random{n}"),
        gravity: Vec3::new(
            rng.random_range(-10.0..10.0),
            rng.random_range(-10.0..10.0),
            rng.random_range(-10.0..10.0),
        ),
        t_world_base: random_pose(rng),
        t_flange_tool: random_pose(rng),
        ..DhExtras::default()
    };
    table.to_model(extras).expect("random robots are valid")
}

/// A random pose.
pub fn random_pose(rng: &mut impl Rng) -> kinodyn::Se3 {
    let axis = Vec3::new(
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
    )
    .normalize();
    kinodyn::Se3::new(
        kinodyn::spatial::rotation_about(&axis, rng.random_range(-PI..PI)),
        Vec3::new(
            rng.random_range(-0.5..0.5),
            rng.random_range(-0.5..0.5),
            rng.random_range(-0.5..0.5),
        ),
    )
}

/// A random joint vector: angles in (-pi, pi), lengths in (-0.5, 0.5) m.
pub fn random_q(rng: &mut impl Rng, model: &Model) -> Vec<f64> {
    model
        .joints()
        .iter()
        .map(|j| match j.kind {
            JointKind::Revolute => rng.random_range(-PI..PI),
            JointKind::Prismatic => rng.random_range(-0.5..0.5),
        })
        .collect()
}

/// The built-in SCARA.
pub fn scara() -> Model {
    kinodyn::model::library::scara()
}
