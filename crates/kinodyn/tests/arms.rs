//! The real 6- and 7-joint built-in arms (`puma560`, `ur5`, `panda`), shared by the IK
//! tests (`tests/ik_arms.rs`) and the IK benchmark (`benches/ik.rs`, which
//! includes this file with `#[path]`).
//! Their parameters and sources are in `src/model/library/*.toml`.
#![allow(dead_code, clippy::expect_used)]

use kinodyn::kinematics::fk::fk;
use kinodyn::math::DVec;
use kinodyn::{Data, Model, Se3};
use rand::Rng;

fn builtin(name: &str) -> Model {
    kinodyn::library::builtin(name).expect("a built-in model")
}

/// The built-in Puma 560 (standard D-H, Corke's `mdl_puma560` limits).
pub fn puma560() -> Model {
    builtin("puma560")
}

/// The built-in UR5 (standard D-H, every joint +-360 deg).
pub fn ur5() -> Model {
    builtin("ur5")
}

/// The built-in Panda (modified D-H, flange 107 mm as the tool).
pub fn panda() -> Model {
    builtin("panda")
}

pub fn arms() -> Vec<Model> {
    vec![puma560(), ur5(), panda()]
}

/// A random joint vector uniformly inside the limits.
pub fn q_within_limits(rng: &mut impl Rng, model: &Model) -> DVec {
    DVec::from_iterator(
        model.dof(),
        model.joints().iter().map(|j| {
            let (lo, hi) = j.limits.position.expect("limited arm");
            rng.random_range(lo..hi)
        }),
    )
}

/// Position (m) and rotation (rad) error of the tool at `q` against `target`.
pub fn pose_errors(model: &Model, data: &mut Data, q: &[f64], target: &Se3) -> (f64, f64) {
    let t = *fk(model, data, q);
    let dp = (target.translation - t.translation).norm();
    let r = target.rotation * t.rotation.transpose();
    let c = ((r.trace() - 1.0) * 0.5).clamp(-1.0, 1.0);
    // Small angles from the skew part (acos loses half the digits near 0).
    let s = 0.5
        * kinodyn::math::Vec3::new(
            r[(2, 1)] - r[(1, 2)],
            r[(0, 2)] - r[(2, 0)],
            r[(1, 0)] - r[(0, 1)],
        )
        .norm();
    (dp, s.atan2(c))
}

/// `q` inside every limit.
pub fn in_limits(model: &Model, q: &[f64]) -> bool {
    model.joints().iter().zip(q).all(|(j, v)| {
        j.limits
            .position
            .is_none_or(|(lo, hi)| *v >= lo && *v <= hi)
    })
}

/// What [`measure`] found over a set of random reachable poses.
#[derive(Clone, Debug)]
pub struct IkStats {
    pub robot: String,
    pub poses: usize,
    /// Poses solved: residual < 1e-9 m and 1e-9 rad, inside the limits.
    pub solved: usize,
    /// Iterations of the solving start, per solved pose, sorted.
    pub iterations: Vec<usize>,
    /// Iterations of every start run, per solved pose, sorted.
    pub total_iterations: Vec<usize>,
    /// The failures: generating q and the error.
    pub failures: Vec<(DVec, String)>,
}

impl IkStats {
    pub fn success_rate(&self) -> f64 {
        self.solved as f64 / self.poses as f64
    }
    pub fn percentile(v: &[usize], p: f64) -> usize {
        if v.is_empty() {
            return 0;
        }
        let k = ((v.len() - 1) as f64 * p).round() as usize;
        v[k]
    }
    pub fn line(&self) -> String {
        format!(
            "{:<8} {} poses: success {:.1} %, iterations median {} p95 {} max {}; all starts median {} p95 {}",
            self.robot,
            self.poses,
            100.0 * self.success_rate(),
            Self::percentile(&self.iterations, 0.5),
            Self::percentile(&self.iterations, 0.95),
            self.iterations.last().copied().unwrap_or(0),
            Self::percentile(&self.total_iterations, 0.5),
            Self::percentile(&self.total_iterations, 0.95),
        )
    }
}

/// Numeric IK of `poses` targets FK(q), q uniform in the limits (seeded),
/// with `options` (method numeric).
pub fn measure(
    model: &Model,
    poses: usize,
    seed: u64,
    options: &kinodyn::kinematics::ik::IkOptions,
) -> IkStats {
    use kinodyn::kinematics::ik::{IkMethod, IkTarget, solve};
    use rand::SeedableRng;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut data = Data::new(model);
    let mut stats = IkStats {
        robot: model.name().to_string(),
        poses,
        solved: 0,
        iterations: Vec::new(),
        total_iterations: Vec::new(),
        failures: Vec::new(),
    };
    for _ in 0..poses {
        let q = q_within_limits(&mut rng, model);
        let target = *fk(model, &mut data, q.as_slice());
        match solve(model, &IkTarget::Pose(target), IkMethod::Numeric, options) {
            Ok(sols) => {
                let good = sols.iter().find(|s| {
                    let (dp, dr) = pose_errors(model, &mut data, s.q.as_slice(), &target);
                    dp < 1e-9 && dr < 1e-9 && in_limits(model, s.q.as_slice())
                });
                match good {
                    Some(s) => {
                        stats.solved += 1;
                        stats.iterations.push(s.iterations);
                        stats.total_iterations.push(s.total_iterations);
                    }
                    None => stats
                        .failures
                        .push((q, format!("no accurate solution in {sols:?}"))),
                }
            }
            Err(e) => stats.failures.push((q, e.to_string())),
        }
    }
    stats.iterations.sort_unstable();
    stats.total_iterations.sort_unstable();
    stats
}
