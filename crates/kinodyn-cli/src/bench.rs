//! Timing the kernels on a model: what `kinodyn bench` prints.
//!
//! [`time_kernels`] times each [`Kernel`] over a fixed set of seeded random
//! states ([`BenchStates::random`]): a warm-up that also sizes the batches,
//! then `batches` batches of about `batch_time` each, cycling through the
//! states; the result is the median over the batches of the time per call.
//! Inputs and results pass through [`std::hint::black_box`], so the compiler
//! can neither hoist a call out of the loop nor drop it.

use kinodyn::ReferenceFrame;
use kinodyn::data::Data;
use kinodyn::dynamics::{aba, crba, lagrange, rnea};
use kinodyn::error::{Error, Result};
use kinodyn::kinematics::{fk, tool_jacobian};
use kinodyn::model::{JointKind, Model};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;
use std::hint::black_box;
use std::time::{Duration, Instant};

/// An algorithm [`time_kernels`] times.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Kernel {
    /// Forward kinematics: every link frame and the tool pose ([`fk`]).
    Fk,
    /// The tool's geometric Jacobian in world axes ([`tool_jacobian`], FK included).
    Jacobian,
    /// Inverse dynamics, recursive Newton–Euler ([`rnea`]).
    Rnea,
    /// The mass matrix, composite rigid bodies ([`crba`]).
    Crba,
    /// Forward dynamics, articulated bodies ([`aba`]).
    Aba,
    /// Inverse dynamics, Euler–Lagrange ([`lagrange::inverse_dynamics`]).
    Lagrange,
}

impl Kernel {
    /// Every kernel, in the order `kinodyn bench` prints them.
    pub const ALL: [Kernel; 6] = [
        Kernel::Fk,
        Kernel::Jacobian,
        Kernel::Rnea,
        Kernel::Crba,
        Kernel::Aba,
        Kernel::Lagrange,
    ];
    /// The short name (`fk`, `jacobian`, `rnea`, `crba`, `aba`, `lagrange`).
    pub fn name(self) -> &'static str {
        match self {
            Kernel::Fk => "fk",
            Kernel::Jacobian => "jacobian",
            Kernel::Rnea => "rnea",
            Kernel::Crba => "crba",
            Kernel::Aba => "aba",
            Kernel::Lagrange => "lagrange",
        }
    }
}

/// How to time the kernels.
#[derive(Clone, Debug, PartialEq)]
pub struct BenchOptions {
    /// Timed batches per kernel (>= 1); the result is their median.
    pub batches: usize,
    /// Target wall time of one batch.
    pub batch_time: Duration,
    /// Minimum warm-up time per kernel before the batches.
    pub warmup: Duration,
    /// Number of distinct random states the calls cycle through (>= 1).
    pub states: usize,
    /// Seed of the random states.
    pub seed: u64,
}

impl Default for BenchOptions {
    /// 15 batches of 20 ms after a 50 ms warm-up, over 256 states of seed 1.
    fn default() -> Self {
        BenchOptions {
            batches: 15,
            batch_time: Duration::from_millis(20),
            warmup: Duration::from_millis(50),
            states: 256,
            seed: 1,
        }
    }
}

/// Seeded random states, state-major (`q[k * dof + i]`).
#[derive(Clone, Debug, PartialEq)]
pub struct BenchStates {
    /// Joints per state.
    pub dof: usize,
    /// Positions: uniform within the position limits, else in +-pi (rad) or +-1 m.
    pub q: Vec<f64>,
    /// Velocities, uniform in +-1 (m/s or rad/s).
    pub qd: Vec<f64>,
    /// Accelerations, uniform in +-1 (m/s^2 or rad/s^2).
    pub qdd: Vec<f64>,
    /// Joint forces `rnea(q, qd, qdd)`, the input of forward dynamics.
    pub tau: Vec<f64>,
}

impl BenchStates {
    /// `count` random states for `model` from `seed`.
    pub fn random(model: &Model, count: usize, seed: u64) -> Self {
        let n = model.dof();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut s = BenchStates {
            dof: n,
            q: Vec::with_capacity(n * count),
            qd: Vec::with_capacity(n * count),
            qdd: Vec::with_capacity(n * count),
            tau: vec![0.0; n * count],
        };
        for _ in 0..count {
            for j in model.joints() {
                let (lo, hi) = match j.limits.position {
                    Some((lo, hi)) if lo.is_finite() && hi.is_finite() && lo < hi => (lo, hi),
                    _ => match j.kind {
                        JointKind::Prismatic => (-1.0, 1.0),
                        _ => (-PI, PI),
                    },
                };
                s.q.push(rng.random_range(lo..hi));
                s.qd.push(rng.random_range(-1.0..1.0));
                s.qdd.push(rng.random_range(-1.0..1.0));
            }
        }
        let mut data = Data::new(model);
        for k in 0..count {
            let r = k * n..(k + 1) * n;
            let tau = rnea(
                model,
                &mut data,
                &s.q[r.clone()],
                &s.qd[r.clone()],
                &s.qdd[r.clone()],
            );
            s.tau[r].copy_from_slice(tau.as_slice());
        }
        s
    }
    /// Number of states.
    pub fn len(&self) -> usize {
        self.q.len().checked_div(self.dof).unwrap_or(0)
    }
}

/// The timing of one kernel.
#[derive(Clone, Debug, PartialEq)]
pub struct KernelTiming {
    /// Which kernel.
    pub kernel: Kernel,
    /// Median over the batches of the time per call, ns.
    pub ns_per_call: f64,
    /// Fastest batch, ns per call.
    pub min_ns: f64,
    /// Slowest batch, ns per call.
    pub max_ns: f64,
    /// Calls per batch.
    pub calls_per_batch: u64,
}

/// The timings of [`time_kernels`].
#[derive(Clone, Debug, PartialEq)]
pub struct KernelTimings {
    /// The model's number of joints.
    pub dof: usize,
    /// One entry per kernel timed, in the order asked.
    pub kernels: Vec<KernelTiming>,
}

impl KernelTimings {
    /// The median ns per call of `kernel`, if it was timed.
    #[cfg(test)]
    pub fn ns_per_call(&self, kernel: Kernel) -> Option<f64> {
        self.kernels
            .iter()
            .find(|t| t.kernel == kernel)
            .map(|t| t.ns_per_call)
    }
}

/// Times every kernel of [`Kernel::ALL`] on `model`; see [`time_selected`].
pub fn time_kernels(
    model: &Model,
    options: &BenchOptions,
    progress: &mut dyn FnMut(Kernel, usize, usize),
) -> Result<KernelTimings> {
    time_selected(model, &Kernel::ALL, options, progress)
}

/// Times `kernels` on `model` over `options.states` random states of
/// `options.seed`. `progress(kernel, batches_done, batches)` is called
/// before each kernel's warm-up and after each batch.
///
/// Errors: [`Error::InvalidArgument`] for zero batches or states.
pub fn time_selected(
    model: &Model,
    kernels: &[Kernel],
    options: &BenchOptions,
    progress: &mut dyn FnMut(Kernel, usize, usize),
) -> Result<KernelTimings> {
    if options.batches == 0 || options.states == 0 {
        return Err(Error::InvalidArgument(format!(
            "bench: batches ({}) and states ({}) must be at least 1",
            options.batches, options.states
        )));
    }
    let states = BenchStates::random(model, options.states, options.seed);
    let mut data = Data::new(model);
    let mut out = Vec::with_capacity(kernels.len());
    for &kernel in kernels {
        progress(kernel, 0, options.batches);
        let mut report = |done: usize| progress(kernel, done, options.batches);
        let timing = time_one(model, &mut data, &states, kernel, options, &mut report);
        out.push(timing);
    }
    Ok(KernelTimings {
        dof: model.dof(),
        kernels: out,
    })
}

fn time_one(
    model: &Model,
    data: &mut Data,
    s: &BenchStates,
    kernel: Kernel,
    options: &BenchOptions,
    report: &mut dyn FnMut(usize),
) -> KernelTiming {
    let n = s.dof;
    let (q, qd, qdd, tau) = (&s.q[..], &s.qd[..], &s.qdd[..], &s.tau[..]);
    let r = |k: usize| k * n..(k + 1) * n;
    match kernel {
        Kernel::Fk => measure(s.len(), options, report, kernel, |k| {
            fk(model, data, black_box(&q[r(k)])).translation.x
        }),
        Kernel::Jacobian => measure(s.len(), options, report, kernel, |k| {
            tool_jacobian(model, data, black_box(&q[r(k)]), ReferenceFrame::World)[(0, 0)]
        }),
        Kernel::Rnea => measure(s.len(), options, report, kernel, |k| {
            rnea(
                model,
                data,
                black_box(&q[r(k)]),
                black_box(&qd[r(k)]),
                black_box(&qdd[r(k)]),
            )[0]
        }),
        Kernel::Crba => measure(s.len(), options, report, kernel, |k| {
            crba(model, data, black_box(&q[r(k)]))[(0, 0)]
        }),
        Kernel::Aba => measure(s.len(), options, report, kernel, |k| {
            aba(
                model,
                data,
                black_box(&q[r(k)]),
                black_box(&qd[r(k)]),
                black_box(&tau[r(k)]),
            )[0]
        }),
        Kernel::Lagrange => measure(s.len(), options, report, kernel, |k| {
            lagrange::inverse_dynamics(
                model,
                data,
                black_box(&q[r(k)]),
                black_box(&qd[r(k)]),
                black_box(&qdd[r(k)]),
            )[0]
        }),
    }
}

/// Runs `calls` calls of `f`, cycling through `states` states from `*next`.
fn run_calls(f: &mut impl FnMut(usize) -> f64, calls: u64, states: usize, next: &mut usize) {
    for _ in 0..calls {
        black_box(f(*next));
        *next += 1;
        if *next == states {
            *next = 0;
        }
    }
}

fn measure(
    states: usize,
    options: &BenchOptions,
    report: &mut dyn FnMut(usize),
    kernel: Kernel,
    mut f: impl FnMut(usize) -> f64,
) -> KernelTiming {
    let mut next = 0;
    // warm-up: double the calls until a round takes a tenth of the warm-up,
    // then repeat that round until the warm-up time is over; the last round
    // sizes the batches
    let started = Instant::now();
    let mut calls: u64 = 1;
    let per_call = loop {
        let t = Instant::now();
        run_calls(&mut f, calls, states, &mut next);
        let dt = t.elapsed();
        let long_enough = dt * 10 >= options.warmup || calls >= 1 << 40;
        if long_enough && started.elapsed() >= options.warmup {
            break dt.as_secs_f64() / calls as f64;
        }
        if !long_enough {
            calls *= 2;
        }
    };
    let per_batch = if per_call > 0.0 {
        (options.batch_time.as_secs_f64() / per_call).clamp(1.0, 1e12) as u64
    } else {
        1 << 20
    };
    let mut ns = Vec::with_capacity(options.batches);
    for b in 0..options.batches {
        let t = Instant::now();
        run_calls(&mut f, per_batch, states, &mut next);
        ns.push(t.elapsed().as_secs_f64() * 1e9 / per_batch as f64);
        report(b + 1);
    }
    ns.sort_by(f64::total_cmp);
    let m = ns.len();
    let median = if m % 2 == 1 {
        ns[m / 2]
    } else {
        0.5 * (ns[m / 2 - 1] + ns[m / 2])
    };
    KernelTiming {
        kernel,
        ns_per_call: median,
        min_ns: ns[0],
        max_ns: ns[m - 1],
        calls_per_batch: per_batch,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kernel_timer_gives_positive_times_for_every_kernel() {
        let model = kinodyn::library::scara();
        let options = BenchOptions {
            batches: 3,
            batch_time: Duration::from_millis(2),
            warmup: Duration::from_millis(2),
            states: 16,
            seed: 5,
        };
        let mut calls = Vec::new();
        let t = time_kernels(&model, &options, &mut |k, done, total| {
            calls.push((k, done, total))
        })
        .unwrap();
        assert_eq!(t.dof, 4);
        for k in Kernel::ALL {
            let ns = t.ns_per_call(k).unwrap();
            assert!(ns.is_finite() && ns > 0.0, "{k:?}: {ns}");
            assert!(calls.contains(&(k, 0, 3)) && calls.contains(&(k, 3, 3)));
        }
        let k = &t.kernels[0];
        assert!(k.min_ns <= k.ns_per_call && k.ns_per_call <= k.max_ns && k.calls_per_batch >= 1);
        let one = time_selected(&model, &[Kernel::Crba], &options, &mut |_, _, _| {}).unwrap();
        assert_eq!(one.kernels.len(), 1);
        assert!(one.ns_per_call(Kernel::Rnea).is_none());
        let bad = BenchOptions {
            batches: 0,
            ..options
        };
        assert!(time_kernels(&model, &bad, &mut |_, _, _| {}).is_err());
        // the states are seeded
        let a = BenchStates::random(&model, 4, 1);
        assert_eq!(a, BenchStates::random(&model, 4, 1));
        assert_ne!(a, BenchStates::random(&model, 4, 2));
        model.check_q_limits(&a.q[..4]).unwrap();
    }
}
