//! The stages of the case study (SCARA.md's trajectory, 100001 samples) and
//! the whole study without files or plots; the inverse-dynamics stages both
//! as a single-threaded loop and as the study runs them (`kinodyn::batch`).
//! `cargo bench -p kinodyn --bench study`
#![allow(clippy::expect_used)] // a benchmark has nothing to do with an error but stop

use criterion::{Criterion, criterion_group, criterion_main};
use kinodyn::Data;
use kinodyn::batch::{
    InverseDynamicsBatch, StatesMut, lagrange_batch, rnea_batch, trajectory_states,
};
use kinodyn::dynamics::{lagrange, rnea};
use kinodyn::simulation::{FeedForward, Integrator, Outputs, SimOptions, simulate};
use kinodyn::study::{StudySpec, run_study};
use kinodyn::trajectory::{SampledTrajectory, TrajectoryPoint, sample, sample_into};
use std::hint::black_box;

fn stages(c: &mut Criterion) {
    let model = kinodyn::library::scara();
    let spec = StudySpec::report();
    let reference = kinodyn::study::reference_trajectory(&spec).expect("valid");
    let traj = sample(&reference, spec.samples).expect("valid");
    let mut g = c.benchmark_group("study");
    g.sample_size(10);
    let mut buf = SampledTrajectory::zeros(4, spec.samples);
    g.bench_function("trajectory_sampling_100001", |b| {
        b.iter(|| sample_into(&reference, &mut buf))
    });
    let mut d = Data::new(&model);
    let mut p = TrajectoryPoint::zeros(4);
    g.bench_function("rnea_100001_samples", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for k in 0..traj.len() {
                traj.point(k, &mut p);
                acc += rnea(
                    &model,
                    &mut d,
                    p.q.as_slice(),
                    p.qd.as_slice(),
                    p.qdd.as_slice(),
                )[0];
            }
            black_box(acc)
        })
    });
    // the study's inverse-dynamics stages as it runs them: batches on rayon's pool
    let mut tau = vec![0.0; 4 * traj.len()];
    for (name, f) in [
        (
            "rnea_stage_batch_100001",
            rnea_batch as InverseDynamicsBatch,
        ),
        ("lagrange_stage_batch_100001", lagrange_batch),
    ] {
        g.bench_function(name, |b| {
            b.iter(|| {
                let [q, qd, qdd] = trajectory_states(&traj);
                f(&model, q, qd, qdd, StatesMut::joint_major(&mut tau, 4)).expect("sizes");
                black_box(tau[0])
            })
        });
    }
    g.bench_function("lagrange_100001_samples", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for k in 0..traj.len() {
                traj.point(k, &mut p);
                acc += lagrange::inverse_dynamics(
                    &model,
                    &mut d,
                    p.q.as_slice(),
                    p.qd.as_slice(),
                    p.qdd.as_slice(),
                )[0];
            }
            black_box(acc)
        })
    });
    g.bench_function("crba_100001_samples", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for k in 0..traj.len() {
                traj.point(k, &mut p);
                acc += kinodyn::dynamics::crba(&model, &mut d, p.q.as_slice())[(0, 0)];
            }
            black_box(acc)
        })
    });
    g.bench_function("aba_100001_samples", |b| {
        let tau = [1.0, 0.5, -0.2, -1.0];
        b.iter(|| {
            let mut acc = 0.0;
            for k in 0..traj.len() {
                traj.point(k, &mut p);
                acc +=
                    kinodyn::dynamics::aba(&model, &mut d, p.q.as_slice(), p.qd.as_slice(), &tau)
                        [0];
            }
            black_box(acc)
        })
    });
    g.bench_function("simulation_dp_feed_forward_1s", |b| {
        b.iter(|| {
            let mut ctl = FeedForward::new(&reference);
            let mut o = SimOptions::new(
                Integrator::dormand_prince(spec.rtol, spec.atol),
                spec.duration,
            );
            o.outputs = Outputs::Count(1001);
            simulate(&model, &mut ctl, spec.q_start.as_slice(), &[0.0; 4], &o)
                .expect("simulates")
                .len()
        })
    });
    g.bench_function("whole_study_without_plots", |b| {
        b.iter(|| {
            run_study(&model, &spec, &mut |_, _| {})
                .expect("study")
                .samples()
        })
    });
    g.finish();
}

criterion_group!(benches, stages);
criterion_main!(benches);
