//! The generated closed forms (`benches/generated/`) against the generic
//! algorithms on the same random states: SCARA and PUMA 560 inverse
//! dynamics (closed form vs `rnea`) and FK (closed form vs `fk`), and the
//! time to derive the dynamics symbolically.
//! `cargo bench -p kinodyn --bench closed_form`
#![allow(clippy::expect_used, clippy::unwrap_used)]

use criterion::{Criterion, criterion_group, criterion_main};
use kinodyn::Data;
use kinodyn::dynamics::rnea;
use kinodyn::kinematics::fk;
use kinodyn::symbolic::{Symbols, dynamics, sym_chain};
use rand::{Rng, SeedableRng};
use std::hint::black_box;

#[allow(dead_code)]
#[rustfmt::skip]
#[path = "generated/scara.rs"]
mod scara_closed;

#[allow(dead_code)]
#[rustfmt::skip]
#[path = "generated/puma560.rs"]
mod puma560_closed;

/// 64 random states `(q, qd, qdd)` of `n` joints.
fn states<const N: usize>(seed: u64) -> Vec<([f64; N], [f64; N], [f64; N])> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut v = || std::array::from_fn(|_| rng.random_range(-1.5..1.5));
    (0..64).map(|_| (v(), v(), v())).collect()
}

fn bench(c: &mut Criterion) {
    let scara = kinodyn::library::scara();
    let puma = kinodyn::library::builtin("puma560").expect("built-in");
    let s4 = states::<4>(1);
    let s6 = states::<6>(2);
    let mut g = c.benchmark_group("inverse_dynamics");
    let mut data = Data::new(&scara);
    let mut k = 0;
    g.bench_function("scara/rnea", |b| {
        b.iter(|| {
            let (q, qd, qdd) = &s4[k % 64];
            k += 1;
            black_box(rnea(&scara, &mut data, q, qd, qdd)[0])
        })
    });
    g.bench_function("scara/closed_form", |b| {
        let mut tau = [0.0; 4];
        b.iter(|| {
            let (q, qd, qdd) = &s4[k % 64];
            k += 1;
            scara_closed::scara_inverse_dynamics(q, qd, qdd, &mut tau);
            black_box(tau[0])
        })
    });
    let mut data = Data::new(&puma);
    g.bench_function("puma560/rnea", |b| {
        b.iter(|| {
            let (q, qd, qdd) = &s6[k % 64];
            k += 1;
            black_box(rnea(&puma, &mut data, q, qd, qdd)[0])
        })
    });
    g.bench_function("puma560/closed_form", |b| {
        let mut tau = [0.0; 6];
        b.iter(|| {
            let (q, qd, qdd) = &s6[k % 64];
            k += 1;
            puma560_closed::puma560_inverse_dynamics(q, qd, qdd, &mut tau);
            black_box(tau[0])
        })
    });
    g.finish();
    let mut g = c.benchmark_group("fk");
    let mut data = Data::new(&scara);
    g.bench_function("scara/fk", |b| {
        b.iter(|| {
            let (q, _, _) = &s4[k % 64];
            k += 1;
            black_box(fk(&scara, &mut data, q).translation.x)
        })
    });
    g.bench_function("scara/closed_form", |b| {
        let mut pose = [0.0; 12];
        b.iter(|| {
            let (q, _, _) = &s4[k % 64];
            k += 1;
            scara_closed::scara_fk(q, &mut pose);
            black_box(pose[0])
        })
    });
    let mut data = Data::new(&puma);
    g.bench_function("puma560/fk", |b| {
        b.iter(|| {
            let (q, _, _) = &s6[k % 64];
            k += 1;
            black_box(fk(&puma, &mut data, q).translation.x)
        })
    });
    g.bench_function("puma560/closed_form", |b| {
        let mut pose = [0.0; 12];
        b.iter(|| {
            let (q, _, _) = &s6[k % 64];
            k += 1;
            puma560_closed::puma560_fk(q, &mut pose);
            black_box(pose[0])
        })
    });
    g.finish();
    let mut g = c.benchmark_group("derive_dynamics");
    g.sample_size(10);
    for (name, model) in [("scara", &scara), ("puma560", &puma)] {
        g.bench_function(name, |b| {
            b.iter(|| {
                let mut s = Symbols::numeric();
                let chain = sym_chain(model, &mut s).unwrap();
                black_box(dynamics(model, &chain, &mut s).unwrap().tau.len())
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
