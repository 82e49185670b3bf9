//! Per-call cost of the kinematics and dynamics kernels on the built-in
//! SCARA (4 joints), UR5 (6) and Panda (7): one criterion group per robot.
//! `cargo bench -p kinodyn --bench kernels` (`-- scara/rnea` for one).
#![allow(clippy::expect_used)] // a benchmark has nothing to do with an error but stop

use criterion::{Criterion, criterion_group, criterion_main};
use kinodyn::dynamics::{aba, crba, forward_dynamics_cholesky, lagrange, rnea};
use kinodyn::kinematics::{fk, tool_jacobian};
use kinodyn::{Data, ReferenceFrame};
use std::hint::black_box;
use std::time::Duration;

/// A fixed, generic state (no joint at a multiple of 90 degrees), the same
/// formula as `examples/kernel_profile.rs`.
fn state(n: usize, k: f64) -> Vec<f64> {
    (0..n)
        .map(|i| 0.1 + 0.37 * k * ((i as f64 + 1.0) * 0.7).sin())
        .collect()
}

fn kernels(c: &mut Criterion) {
    for name in ["scara", "ur5", "panda"] {
        let model = kinodyn::library::builtin(name).expect("a built-in robot");
        let n = model.dof();
        let mut d = Data::new(&model);
        let (q, qd, qdd, tau) = (state(n, 1.0), state(n, 2.0), state(n, 3.0), state(n, -1.5));
        let mut g = c.benchmark_group(name);
        g.warm_up_time(Duration::from_millis(500))
            .measurement_time(Duration::from_secs(2));
        g.bench_function("fk", |b| {
            b.iter(|| fk(&model, &mut d, black_box(&q)).translation.x)
        });
        g.bench_function("jacobian", |b| {
            b.iter(|| tool_jacobian(&model, &mut d, black_box(&q), ReferenceFrame::World)[(0, 0)])
        });
        g.bench_function("rnea", |b| {
            b.iter(|| rnea(&model, &mut d, black_box(&q), &qd, &qdd)[0])
        });
        g.bench_function("crba", |b| {
            b.iter(|| crba(&model, &mut d, black_box(&q))[(0, 0)])
        });
        g.bench_function("aba", |b| {
            b.iter(|| aba(&model, &mut d, black_box(&q), &qd, &tau)[0])
        });
        g.bench_function("cholesky", |b| {
            b.iter(|| forward_dynamics_cholesky(&model, &mut d, black_box(&q), &qd, &tau)[0])
        });
        g.bench_function("lagrange", |b| {
            b.iter(|| lagrange::inverse_dynamics(&model, &mut d, black_box(&q), &qd, &qdd)[0])
        });
        g.finish();
    }
}

criterion_group!(benches, kernels);
criterion_main!(benches);
