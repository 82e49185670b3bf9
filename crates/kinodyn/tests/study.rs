//! The case study as a library call: both methods agree, the simulation
//! closes the loop, and the numbers match the Pinocchio oracle.

use crate::support::scara;
use kinodyn::study::{StudySpec, StudyStage, run_study};

fn oracle() -> serde_json::Value {
    serde_json::from_str(include_str!("fixtures/scara_pinocchio.json")).expect("fixture parses")
}

#[test]
fn report_study_agrees_with_itself_and_the_oracle() {
    let m = scara();
    let spec = StudySpec {
        samples: 2001,
        ..StudySpec::report()
    };
    let mut stages = Vec::new();
    let r = run_study(&m, &spec, &mut |s, f| stages.push((s, f))).expect("study runs");
    assert_eq!(r.samples(), 2001);
    for stage in StudyStage::ALL {
        assert!(
            stages.contains(&(stage, 0.0)) && stages.contains(&(stage, 1.0)),
            "{stage:?} reported"
        );
        assert!(r.timings.iter().any(|(s, t)| *s == stage && *t >= 0.0));
    }
    for j in 0..4 {
        let peak = r.stats.peak_abs_tau_rnea[j];
        assert!(
            r.stats.max_abs_difference[j] <= 1e-9 * peak.max(1.0),
            "joint {j}: {:?}",
            r.stats
        );
        assert!(
            r.stats.max_tracking_error[j] < 1e-6,
            "joint {j}: {:?}",
            r.stats.max_tracking_error
        );
        assert!((r.stats.peak_abs_tau_lagrange[j] - peak).abs() <= 1e-9 * peak.max(1.0));
        assert!(r.stats.rms_tau_rnea[j] > 0.0 && r.stats.rms_tau_rnea[j] <= peak);
    }
    // the force on joint 4 never drops the static -m4 g entirely: it oscillates about it
    let f4 = r.tau_rnea(3);
    assert!((f4[0] + 1.4715).abs() < 1e-12 && (f4[2000] + 1.4715).abs() < 1e-12);
    // the oracle's 11 samples of the same trajectory (t = 0, 0.1, ..., 1.0 -> k = 0, 200, ..., 2000)
    let o = oracle();
    for (i, s) in o["trajectory_4567"]["samples_11"]
        .as_array()
        .expect("samples")
        .iter()
        .enumerate()
    {
        let k = 200 * i;
        assert!((r.trajectory.times()[k] - s["t"].as_f64().unwrap()).abs() < 1e-15);
        for j in 0..4 {
            let want = s["tau_rnea"][j].as_f64().unwrap();
            let scale = want.abs().max(1.0);
            assert!(
                (r.tau_rnea(j)[k] - want).abs() < 1e-9 * scale,
                "t={} joint {j}",
                s["t"]
            );
            assert!(
                (r.tau_lagrange(j)[k] - want).abs() < 1e-9 * scale,
                "t={} joint {j}",
                s["t"]
            );
            assert!((r.trajectory.q(j)[k] - s["q"][j].as_f64().unwrap()).abs() < 1e-12);
        }
    }
}

#[test]
fn invalid_studies_are_refused() {
    let m = scara();
    let e = run_study(
        &m,
        &StudySpec {
            samples: 1,
            ..StudySpec::report()
        },
        &mut |_, _| {},
    )
    .unwrap_err();
    assert!(e.to_string().contains("at least 2 samples"), "{e}");
    let mut spec = StudySpec::report();
    spec.q_end[0] = 5.0;
    let e = run_study(&m, &spec, &mut |_, _| {}).unwrap_err();
    assert!(
        e.to_string()
            .contains("joint 1 (b1) = 5 is outside its limits"),
        "{e}"
    );
    let e = run_study(
        &m,
        &StudySpec {
            duration: 0.0,
            ..StudySpec::report()
        },
        &mut |_, _| {},
    )
    .unwrap_err();
    assert!(e.to_string().contains("duration"), "{e}");
}

/// The study's numbers are those of the library's kernels called one by
/// one, in another order (the simulation before the inverse dynamics, its
/// output times given as the samples' times): sampling, RNEA, Euler–Lagrange,
/// the feed-forward simulation, the tracking errors and the statistics.
#[test]
fn the_study_is_its_kernels_called_by_hand() {
    use kinodyn::batch::{StatesMut, lagrange_batch, rnea_batch, trajectory_states};
    use kinodyn::simulation::{
        FeedForward, Integrator, Outputs, SimOptions, simulate_with_progress,
    };
    use kinodyn::study::{
        check_study, reference_trajectory, study_statistics, tracking_errors_into,
    };
    use kinodyn::trajectory::sample;
    let m = scara();
    let spec = StudySpec {
        samples: 501,
        ..StudySpec::report()
    };
    let whole = run_study(&m, &spec, &mut |_, _| {}).expect("study runs");
    check_study(&m, &spec).expect("valid");
    let reference = reference_trajectory(&spec).expect("plan");
    let trajectory = sample(&reference, spec.samples).expect("samples");
    let mut options = SimOptions::new(
        Integrator::dormand_prince(spec.rtol, spec.atol),
        spec.duration,
    );
    options.outputs = Outputs::Times(trajectory.times().to_vec());
    let mut fractions = Vec::new();
    let mut report = |f: f64| fractions.push(f);
    let simulation = simulate_with_progress(
        &m,
        &mut FeedForward::new(&reference),
        spec.q_start.as_slice(),
        &[0.0; 4],
        &options,
        Some(&mut report),
    )
    .expect("simulates");
    assert!(!fractions.is_empty() && fractions.iter().all(|f| (0.0..=1.0).contains(f)));
    let forces = |batch: kinodyn::batch::InverseDynamicsBatch| {
        let mut tau = vec![0.0; 4 * trajectory.len()];
        let [q, qd, qdd] = trajectory_states(&trajectory);
        batch(&m, q, qd, qdd, StatesMut::joint_major(&mut tau, 4)).expect("forces");
        tau
    };
    let tau_lagrange = forces(lagrange_batch);
    let tau_rnea = forces(rnea_batch);
    let mut sim_error = vec![0.0; 4 * trajectory.len()];
    tracking_errors_into(&trajectory, &simulation.q, &mut sim_error);
    let stats = study_statistics(4, &tau_rnea, &tau_lagrange, &sim_error);
    assert_eq!(stats, whole.stats);
    assert_eq!(trajectory, whole.trajectory);
    assert_eq!(simulation.times, whole.simulation.times);
    assert_eq!(simulation.q, whole.simulation.q);
    assert_eq!(simulation.qd, whole.simulation.qd);
    assert_eq!(simulation.tau, whole.simulation.tau);
    assert_eq!(simulation.stats, whole.simulation.stats);
    assert_eq!(simulation.events, whole.simulation.events);
    let n = trajectory.len();
    for j in 0..4 {
        assert_eq!(&tau_rnea[j * n..(j + 1) * n], whole.tau_rnea(j));
        assert_eq!(&tau_lagrange[j * n..(j + 1) * n], whole.tau_lagrange(j));
        assert_eq!(&sim_error[j * n..(j + 1) * n], whole.tracking_error(j));
    }
    let bad = StudySpec {
        samples: 1,
        ..StudySpec::report()
    };
    assert!(check_study(&m, &bad).is_err());
}

/// Checks every block the pipeline hands over against a whole run: in
/// order, each sample once, the trajectory and forces told before the
/// complete block, and every number equal to the whole run's.
struct AgainstWhole<'a> {
    whole: &'a kinodyn::study::StudyReport,
    n: usize,
    /// Samples told so far by each of the three calls.
    seen: [usize; 3],
    /// Blocks kept (their buffers stay shared with the observer).
    kept: Vec<kinodyn::study::StudyBlock>,
    keep: bool,
}

impl kinodyn::study::StudyObserver for AgainstWhole<'_> {
    fn trajectory_block(&mut self, b: &kinodyn::study::TrajectoryBlock) -> kinodyn::Result<()> {
        assert_eq!(b.first, self.seen[0], "trajectory blocks in order");
        assert_eq!(self.seen[0], self.seen[2], "told before the block is done");
        let range = b.first..b.first + b.len();
        let w = &self.whole.trajectory;
        assert_eq!(b.trajectory.times(), &w.times()[range.clone()]);
        for j in 0..self.n {
            assert_eq!(b.trajectory.q(j), &w.q(j)[range.clone()]);
            assert_eq!(b.trajectory.qd(j), &w.qd(j)[range.clone()]);
            assert_eq!(b.trajectory.qdd(j), &w.qdd(j)[range.clone()]);
            assert_eq!(b.trajectory.jerk(j), &w.jerk(j)[range.clone()]);
        }
        self.seen[0] += b.len();
        Ok(())
    }
    fn forces_block(&mut self, b: &kinodyn::study::ForcesBlock) -> kinodyn::Result<()> {
        assert_eq!(b.first, self.seen[1], "force blocks in order");
        assert_eq!(self.seen[0], self.seen[1] + b.len(), "after the trajectory");
        let range = b.first..b.first + b.len();
        assert_eq!(
            b.trajectory.times(),
            &self.whole.trajectory.times()[range.clone()]
        );
        for j in 0..self.n {
            assert_eq!(
                b.joint(&b.tau_rnea, j),
                &self.whole.tau_rnea(j)[range.clone()]
            );
            assert_eq!(
                b.joint(&b.tau_lagrange, j),
                &self.whole.tau_lagrange(j)[range.clone()]
            );
        }
        self.seen[1] += b.len();
        Ok(())
    }
    fn block_done(&mut self, b: &kinodyn::study::StudyBlock) -> kinodyn::Result<()> {
        let (whole, n) = (self.whole, self.n);
        assert_eq!(b.first(), self.seen[2], "blocks in order");
        assert_eq!(self.seen[1], self.seen[2] + b.len(), "after the forces");
        let range = b.first()..b.first() + b.len();
        assert_eq!(
            b.forces.trajectory.times(),
            &whole.trajectory.times()[range.clone()]
        );
        for j in 0..n {
            assert_eq!(
                b.forces.trajectory.q(j),
                &whole.trajectory.q(j)[range.clone()]
            );
            assert_eq!(
                b.forces.trajectory.jerk(j),
                &whole.trajectory.jerk(j)[range.clone()]
            );
            assert_eq!(
                b.joint(&b.forces.tau_rnea, j),
                &whole.tau_rnea(j)[range.clone()]
            );
            assert_eq!(
                b.joint(&b.forces.tau_lagrange, j),
                &whole.tau_lagrange(j)[range.clone()]
            );
            assert_eq!(
                b.joint(&b.tracking_error, j),
                &whole.tracking_error(j)[range.clone()]
            );
        }
        let flat = range.start * n..range.end * n;
        assert_eq!(b.simulation.times, &whole.simulation.times[range.clone()]);
        assert_eq!(b.simulation.q, &whole.simulation.q[flat.clone()]);
        assert_eq!(b.simulation.qd, &whole.simulation.qd[flat.clone()]);
        assert_eq!(b.simulation.tau, &whole.simulation.tau[flat]);
        self.seen[2] += b.len();
        if self.keep {
            self.kept.push(b.clone());
        }
        Ok(())
    }
}

/// The study in blocks gives `run_study`'s numbers bit for bit, whatever
/// the block size (one sample, not dividing the samples, all of them), on
/// the SCARA and on random arms; every sample is handed over once, in order,
/// and blocks an observer keeps are left as they were handed over while the
/// study goes on.
#[test]
fn the_streamed_study_gives_run_studys_numbers_bit_for_bit() {
    use kinodyn::study::{run_study_observed, whole_block};
    use kinodyn::trajectory::PolynomialProfile;
    let mut rng = crate::support::rng(71);
    let mut cases = vec![(
        scara(),
        StudySpec {
            samples: 1001,
            ..StudySpec::report()
        },
    )];
    for n in [2, 5] {
        let m = crate::support::random_dh_robot(&mut rng, n, kinodyn::DhConvention::Standard);
        let q_end = crate::support::random_q(&mut rng, &m);
        cases.push((
            m.clone(),
            StudySpec {
                q_start: kinodyn::math::DVec::zeros(n),
                q_end: kinodyn::math::DVec::from_column_slice(&q_end),
                profile: PolynomialProfile::Quintic345,
                duration: 0.7,
                samples: 301,
                rtol: 1e-9,
                atol: 1e-11,
            },
        ));
    }
    for (m, spec) in &cases {
        let n = m.dof();
        let whole = run_study(m, spec, &mut |_, _| {}).expect("study runs");
        for block in [1, 64, 97, spec.samples, spec.samples + 5, whole_block(spec)] {
            for keep in [false, true] {
                let mut check = AgainstWhole {
                    whole: &whole,
                    n,
                    seen: [0; 3],
                    kept: Vec::new(),
                    keep,
                };
                let summary =
                    run_study_observed(m, spec, block, &mut check).expect("streamed study runs");
                assert_eq!(check.seen, [spec.samples; 3], "block {block}");
                assert_eq!(summary.samples, spec.samples);
                assert_eq!(summary.stats, whole.stats, "block {block}");
                assert_eq!(summary.simulation.stats, whole.simulation.stats);
                assert_eq!(summary.simulation.events, whole.simulation.events);
                // the kept blocks were not refilled by the blocks after them
                let blocks = std::mem::take(&mut check.kept);
                check.keep = false;
                for b in &blocks {
                    check.seen = [b.first() + b.len(), b.first() + b.len(), b.first()];
                    kinodyn::study::StudyObserver::block_done(&mut check, b).expect("same");
                }
                let count = spec.samples.div_ceil(block.min(spec.samples));
                assert_eq!(blocks.len(), if keep { count } else { 0 });
            }
        }
    }
}

/// An observer's error stops the study, and the simulation thread with
/// it, from any of its calls; a block size of 0 is refused.
#[test]
fn an_observer_error_stops_the_streamed_study() {
    use kinodyn::study::{
        ForcesBlock, StudyBlock, StudyObserver, TrajectoryBlock, run_study_observed,
    };
    /// Fails at the `fail_at`-th call of kind `which` (0 trajectory, 1 forces, 2 done).
    struct FailAt {
        which: usize,
        fail_at: usize,
        calls: [usize; 3],
    }
    impl FailAt {
        fn call(&mut self, which: usize) -> kinodyn::Result<()> {
            self.calls[which] += 1;
            if which == self.which && self.calls[which] == self.fail_at {
                Err(kinodyn::Error::Interrupted)
            } else {
                Ok(())
            }
        }
    }
    impl StudyObserver for FailAt {
        fn trajectory_block(&mut self, _: &TrajectoryBlock) -> kinodyn::Result<()> {
            self.call(0)
        }
        fn forces_block(&mut self, _: &ForcesBlock) -> kinodyn::Result<()> {
            self.call(1)
        }
        fn block_done(&mut self, _: &StudyBlock) -> kinodyn::Result<()> {
            self.call(2)
        }
    }
    let m = scara();
    let spec = StudySpec {
        samples: 100_001,
        ..StudySpec::report()
    };
    for which in 0..3 {
        let mut observer = FailAt {
            which,
            fail_at: 3,
            calls: [0; 3],
        };
        let e = run_study_observed(&m, &spec, 1000, &mut observer).unwrap_err();
        assert!(matches!(e, kinodyn::Error::Interrupted), "{e}");
        let want = [[3, 2, 2], [3, 3, 2], [3, 3, 3]][which];
        assert_eq!(observer.calls, want, "failing call {which}");
    }
    let mut observer = FailAt {
        which: 0,
        fail_at: 0,
        calls: [0; 3],
    };
    let e = run_study_observed(&m, &spec, 0, &mut observer).unwrap_err();
    assert_eq!(e.to_string(), "the study's block size must be > 0");
}

/// The RMS values keep the small samples a plain sum would drop: one force
/// of 1 then 10^6 of 1e-8 have a sum of squares of 1 + 1e-10, not 1.
#[test]
fn rms_sums_are_compensated() {
    use kinodyn::study::StudyStatsAccumulator;
    let mut acc = StudyStatsAccumulator::new(1);
    let mut tau = vec![1e-8; 1_000_001];
    tau[0] = 1.0;
    let zeros = vec![0.0; tau.len()];
    // in two blocks, as a stream would give them
    acc.add(&tau[..1000], &tau[..1000], &zeros[..1000]);
    acc.add(&tau[1000..], &tau[1000..], &zeros[1000..]);
    let s = acc.finish();
    let squares = s.rms_tau_rnea[0].powi(2) * tau.len() as f64;
    assert!((squares - (1.0 + 1e-10)).abs() < 1e-15, "{squares}");
    assert_eq!(s.rms_tau_rnea, s.rms_tau_lagrange);
    assert_eq!(s.peak_abs_tau_rnea, vec![1.0]);
    assert_eq!(s.max_abs_difference, vec![0.0]);
}

/// A stage's index is its place in `StudyStage::ALL` (timings and progress
/// bars are arrays in that order).
#[test]
fn stage_indices_follow_the_order_of_all() {
    for (i, stage) in StudyStage::ALL.iter().enumerate() {
        assert_eq!(stage.index(), i, "{stage:?}");
    }
}
