//! How the recursive algorithms grow with the number of joints: random
//! chains (revolute and prismatic joints, random D-H parameters and
//! inertias, `tests/support.rs`) of 4, 8, 16, 32 and 64 joints. Prints a
//! table of the median ns per call (`kinodyn bench`'s timer,
//! `crates/kinodyn-cli/src/bench.rs`) and the fitted exponent of each algorithm, the least-squares
//! slope of log t against log n (RNEA and ABA should be ~1, CRBA ~2), with
//! the ns per joint of the linear ones (slope of t against n); then
//! criterion's figures. `cargo bench -p kinodyn --bench scaling`
#![allow(clippy::expect_used, clippy::print_stdout)]

/// The kernel timer of `kinodyn bench`.
#[path = "../../kinodyn-cli/src/bench.rs"]
#[allow(dead_code, unused_imports)]
mod bench;
#[path = "../tests/support.rs"]
mod support;

use bench::{BenchOptions, BenchStates, Kernel, time_selected};
use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use kinodyn::Data;
use kinodyn::dynamics::{aba, crba, rnea};
use kinodyn::model::DhConvention;
use std::hint::black_box;

const SIZES: [usize; 5] = [4, 8, 16, 32, 64];
const KERNELS: [Kernel; 3] = [Kernel::Rnea, Kernel::Aba, Kernel::Crba];

fn chain(n: usize) -> kinodyn::Model {
    support::random_dh_robot(&mut support::rng(n as u64), n, DhConvention::Standard)
}

/// Least-squares slope and intercept of y against x.
fn fit(x: &[f64], y: &[f64]) -> (f64, f64) {
    let m = x.len() as f64;
    let (mx, my) = (x.iter().sum::<f64>() / m, y.iter().sum::<f64>() / m);
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
    let slope = sxy / sxx;
    (slope, my - slope * mx)
}

fn slopes() {
    let options = BenchOptions::default();
    let mut t = vec![Vec::new(); KERNELS.len()];
    println!(
        "median ns per call, random D-H chains (seed n), {} batches of ~20 ms",
        options.batches
    );
    println!(
        "{:>6} {:>12} {:>12} {:>12}",
        "joints", "rnea", "aba", "crba"
    );
    for n in SIZES {
        let model = chain(n);
        let r = time_selected(&model, &KERNELS, &options, &mut |_, _, _| {}).expect("timed");
        for (k, kernel) in KERNELS.iter().enumerate() {
            t[k].push(r.ns_per_call(*kernel).expect("timed"));
        }
        println!(
            "{n:>6} {:>12.1} {:>12.1} {:>12.1}",
            t[0].last().unwrap_or(&0.0),
            t[1].last().unwrap_or(&0.0),
            t[2].last().unwrap_or(&0.0)
        );
    }
    let n: Vec<f64> = SIZES.iter().map(|&n| n as f64).collect();
    let ln: Vec<f64> = n.iter().map(|v| v.ln()).collect();
    for (k, kernel) in KERNELS.iter().enumerate() {
        let lt: Vec<f64> = t[k].iter().map(|v| v.ln()).collect();
        let (exponent, _) = fit(&ln, &lt);
        let (per_joint, fixed) = fit(&n, &t[k]);
        let (tail, _) = fit(&ln[2..], &lt[2..]);
        let last = (lt[4] - lt[3]) / (ln[4] - ln[3]);
        println!(
            "{:<5} exponent {exponent:.2} (16-64 joints: {tail:.2}, 32-64: {last:.2}); linear fit {per_joint:.1} ns/joint + {fixed:.0} ns",
            kernel.name()
        );
    }
}

fn scaling(c: &mut Criterion) {
    slopes();
    let mut g = c.benchmark_group("scaling");
    g.sample_size(20);
    g.warm_up_time(std::time::Duration::from_millis(300));
    g.measurement_time(std::time::Duration::from_millis(800));
    for n in SIZES {
        let model = chain(n);
        let s = BenchStates::random(&model, 1, 1);
        let mut d = Data::new(&model);
        g.bench_with_input(BenchmarkId::new("rnea", n), &n, |b, _| {
            b.iter(|| rnea(&model, &mut d, black_box(&s.q), &s.qd, &s.qdd)[0])
        });
        g.bench_with_input(BenchmarkId::new("aba", n), &n, |b, _| {
            b.iter(|| aba(&model, &mut d, black_box(&s.q), &s.qd, &s.tau)[0])
        });
        g.bench_with_input(BenchmarkId::new("crba", n), &n, |b, _| {
            b.iter(|| crba(&model, &mut d, black_box(&s.q))[(0, 0)])
        });
    }
    g.finish();
}

criterion_group!(benches, scaling);
criterion_main!(benches);
