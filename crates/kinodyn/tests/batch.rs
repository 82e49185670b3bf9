//! Batch evaluation equals the per-state loop bit for bit, in every layout,
//! on the sequential and the parallel path; and the kernel timer.

use crate::support::{random_dh_robot, random_q, rng, scara};
use kinodyn::batch::{
    BLOCK, Layout, PARALLEL_MIN, States, StatesMut, aba_batch, fk_batch, lagrange_batch,
    rnea_batch, trajectory_states,
};
use kinodyn::dynamics::{aba, lagrange, rnea};
use kinodyn::kinematics::fk;
use kinodyn::model::DhConvention;
use kinodyn::study::{StudySpec, run_study};
use kinodyn::trajectory::{TrajectoryPoint, sample};
use kinodyn::{Data, Model, Se3};
use rand::Rng;

/// `len` random states, state-major.
fn states(model: &Model, len: usize, seed: u64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut r = rng(seed);
    let (mut q, mut qd, mut qdd) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..len {
        q.extend(random_q(&mut r, model));
        for _ in 0..model.dof() {
            qd.push(r.random_range(-2.0..2.0));
            qdd.push(r.random_range(-2.0..2.0));
        }
    }
    (q, qd, qdd)
}

/// State-major `rows` in `layout`.
pub(crate) fn arrange(rows: &[f64], n: usize, layout: Layout) -> Vec<f64> {
    match layout {
        Layout::StateMajor => rows.to_vec(),
        Layout::JointMajor => {
            let len = rows.len() / n;
            let mut c = vec![0.0; rows.len()];
            for k in 0..len {
                for i in 0..n {
                    c[i * len + k] = rows[k * n + i];
                }
            }
            c
        }
    }
}

pub(crate) type Kernel3 =
    for<'d> fn(&Model, &'d mut Data, &[f64], &[f64], &[f64]) -> &'d kinodyn::math::DVec;

/// The per-state loop, state-major.
pub(crate) fn reference(
    model: &Model,
    kernel: Kernel3,
    a: &[f64],
    b: &[f64],
    c: &[f64],
) -> Vec<f64> {
    let n = model.dof();
    let mut d = Data::new(model);
    let mut out = Vec::with_capacity(a.len());
    for k in 0..a.len() / n {
        let r = k * n..(k + 1) * n;
        out.extend_from_slice(
            kernel(model, &mut d, &a[r.clone()], &b[r.clone()], &c[r.clone()]).as_slice(),
        );
    }
    out
}

/// The bit patterns, for exact comparisons (signed zeros included).
pub(crate) fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn batches_equal_the_loop_bit_for_bit_in_every_layout() {
    let layouts = [Layout::JointMajor, Layout::StateMajor];
    for (seed, model) in [
        (1, scara()),
        (2, random_dh_robot(&mut rng(2), 7, DhConvention::Standard)),
        (3, random_dh_robot(&mut rng(3), 3, DhConvention::Modified)),
    ] {
        let n = model.dof();
        // below the parallel threshold, above it, and not a whole number of blocks
        for len in [1, 5, BLOCK + 3, PARALLEL_MIN + 2 * BLOCK + 17] {
            let (q, qd, qdd) = states(&model, len, seed);
            let want_rnea = reference(&model, rnea, &q, &qd, &qdd);
            let want_lag = reference(&model, lagrange::inverse_dynamics, &q, &qd, &qdd);
            let want_aba = reference(&model, aba, &q, &qd, &want_rnea);
            for lin in layouts {
                let (cq, cqd, cqdd, ctau) = (
                    arrange(&q, n, lin),
                    arrange(&qd, n, lin),
                    arrange(&qdd, n, lin),
                    arrange(&want_rnea, n, lin),
                );
                let (sq, sqd, sqdd, stau) = (
                    States::new(&cq, n, lin),
                    States::new(&cqd, n, lin),
                    States::new(&cqdd, n, lin),
                    States::new(&ctau, n, lin),
                );
                for lout in layouts {
                    let mut out = vec![f64::NAN; n * len];
                    rnea_batch(&model, sq, sqd, sqdd, StatesMut::new(&mut out, n, lout)).unwrap();
                    assert_eq!(
                        bits(&out),
                        bits(&arrange(&want_rnea, n, lout)),
                        "rnea {len}"
                    );
                    lagrange_batch(&model, sq, sqd, sqdd, StatesMut::new(&mut out, n, lout))
                        .unwrap();
                    assert_eq!(
                        bits(&out),
                        bits(&arrange(&want_lag, n, lout)),
                        "lagrange {len}"
                    );
                    aba_batch(&model, sq, sqd, stau, StatesMut::new(&mut out, n, lout)).unwrap();
                    assert_eq!(bits(&out), bits(&arrange(&want_aba, n, lout)), "aba {len}");
                }
                let mut poses = vec![Se3::identity(); len];
                fk_batch(&model, sq, &mut poses).unwrap();
                let mut d = Data::new(&model);
                for (k, p) in poses.iter().enumerate() {
                    let want = *fk(&model, &mut d, &q[k * n..(k + 1) * n]);
                    assert_eq!(p.rotation, want.rotation);
                    assert_eq!(p.translation, want.translation);
                }
            }
        }
    }
}

#[test]
fn batches_in_a_local_pool_equal_the_loop() {
    let model = random_dh_robot(&mut rng(9), 6, DhConvention::Standard);
    let n = model.dof();
    let len = 3 * PARALLEL_MIN + 1;
    let (q, qd, qdd) = states(&model, len, 9);
    let want = reference(&model, rnea, &q, &qd, &qdd);
    for threads in [1, 2, 3] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let mut out = vec![0.0; n * len];
        pool.install(|| {
            rnea_batch(
                &model,
                States::state_major(&q, n),
                States::state_major(&qd, n),
                States::state_major(&qdd, n),
                StatesMut::state_major(&mut out, n),
            )
        })
        .unwrap();
        assert_eq!(bits(&out), bits(&want), "{threads} threads");
    }
}

#[test]
fn mismatched_batches_are_refused_and_nothing_is_written() {
    let model = scara();
    let q = vec![0.0; 8];
    let short = vec![0.0; 4];
    let mut out = vec![7.0; 8];
    let e = rnea_batch(
        &model,
        States::joint_major(&q, 4),
        States::joint_major(&short, 4),
        States::joint_major(&q, 4),
        StatesMut::joint_major(&mut out, 4),
    )
    .unwrap_err();
    assert!(e.to_string().contains("qd has 4 values"), "{e}");
    assert!(out.iter().all(|&x| x == 7.0));
    let e = rnea_batch(
        &model,
        States::joint_major(&q, 2),
        States::joint_major(&q, 2),
        States::joint_major(&q, 2),
        StatesMut::joint_major(&mut out, 2),
    )
    .unwrap_err();
    assert!(e.to_string().contains("expected 4 joints"), "{e}");
    let mut poses = vec![Se3::identity(); 3];
    assert!(fk_batch(&model, States::state_major(&q, 4), &mut poses).is_err());
    // an empty batch is fine
    rnea_batch(
        &model,
        States::joint_major(&[], 4),
        States::joint_major(&[], 4),
        States::joint_major(&[], 4),
        StatesMut::joint_major(&mut [], 4),
    )
    .unwrap();
}

#[test]
fn the_study_forces_are_the_per_sample_kernels() {
    let model = scara();
    let spec = StudySpec {
        samples: 20_001,
        ..StudySpec::report()
    };
    let r = run_study(&model, &spec, &mut |_, _| {}).unwrap();
    let traj = sample(
        &kinodyn::study::reference_trajectory(&spec).unwrap(),
        spec.samples,
    )
    .unwrap();
    assert_eq!(traj, r.trajectory);
    let mut d = Data::new(&model);
    let mut p = TrajectoryPoint::zeros(4);
    for k in 0..traj.len() {
        traj.point(k, &mut p);
        let (q, qd, qdd) = (p.q.as_slice(), p.qd.as_slice(), p.qdd.as_slice());
        let t = rnea(&model, &mut d, q, qd, qdd).clone();
        let l = lagrange::inverse_dynamics(&model, &mut d, q, qd, qdd).clone();
        for j in 0..4 {
            assert_eq!(
                r.tau_rnea(j)[k].to_bits(),
                t[j].to_bits(),
                "rnea {j} at {k}"
            );
            assert_eq!(
                r.tau_lagrange(j)[k].to_bits(),
                l[j].to_bits(),
                "lagrange {j} at {k}"
            );
        }
    }
    // the trajectory's columns feed a batch directly
    let [q, qd, qdd] = trajectory_states(&traj);
    assert_eq!(
        (q.len(), qd.len(), qdd.len()),
        (traj.len(), traj.len(), traj.len())
    );
}
