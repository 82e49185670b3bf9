//! Per-call cost of the kinematics and dynamics kernels on the built-in SCARA.
//! `cargo bench -p kinodyn --bench kernels`
#![allow(clippy::expect_used)] // a benchmark has nothing to do with an error but stop

use criterion::{Criterion, criterion_group, criterion_main};
use kinodyn::dynamics::{aba, crba, forward_dynamics_cholesky, lagrange, rnea};
use kinodyn::kinematics::{fk, tool_jacobian};
use kinodyn::{Data, ReferenceFrame};
use std::hint::black_box;

fn kernels(c: &mut Criterion) {
    let model = kinodyn::model::library::scara();
    let mut d = Data::new(&model);
    let q = [0.3, 0.4, -0.2, 0.05];
    let qd = [0.1, -0.5, 0.2, 0.3];
    let qdd = [0.2, 1.5, -0.3, 0.1];
    let tau = [1.0, 0.5, -0.2, -1.0];
    let mut g = c.benchmark_group("scara");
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
    g.bench_function("forward_dynamics_cholesky", |b| {
        b.iter(|| forward_dynamics_cholesky(&model, &mut d, black_box(&q), &qd, &tau)[0])
    });
    g.bench_function("lagrange_inverse_dynamics", |b| {
        b.iter(|| lagrange::inverse_dynamics(&model, &mut d, black_box(&q), &qd, &qdd)[0])
    });
    g.finish();
}

criterion_group!(benches, kernels);
criterion_main!(benches);
