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

/// The public stages, run by hand in another order (the simulation before
/// the inverse dynamics, as `kinodyn study` overlaps them), give exactly
/// `run_study`'s report.
#[test]
fn the_stages_by_hand_give_run_studys_report() {
    use kinodyn::batch::{lagrange_batch, rnea_batch};
    use kinodyn::study::{
        StudyReport, check_study, joint_force_columns, plan_study, simulate_study,
        study_statistics, tracking_errors,
    };
    let m = scara();
    let spec = StudySpec {
        samples: 501,
        ..StudySpec::report()
    };
    let whole = run_study(&m, &spec, &mut |_, _| {}).expect("study runs");
    check_study(&m, &spec).expect("valid");
    let (reference, trajectory) = plan_study(&spec).expect("plan");
    let mut fractions = Vec::new();
    let simulation = simulate_study(&m, &spec, &reference, &trajectory, &mut |f| {
        fractions.push(f)
    })
    .expect("simulates");
    assert!(!fractions.is_empty() && fractions.iter().all(|f| (0.0..=1.0).contains(f)));
    let tau_lagrange = joint_force_columns(&m, &trajectory, lagrange_batch).expect("lagrange");
    let tau_rnea = joint_force_columns(&m, &trajectory, rnea_batch).expect("rnea");
    let sim_error = tracking_errors(&trajectory, &simulation);
    let stats = study_statistics(4, &tau_rnea, &tau_lagrange, &sim_error);
    assert_eq!(stats, whole.stats);
    let r = StudyReport::from_parts(
        spec.clone(),
        trajectory,
        tau_rnea,
        tau_lagrange,
        simulation,
        sim_error,
        stats,
        Vec::new(),
    );
    assert_eq!(r.trajectory, whole.trajectory);
    assert_eq!(r.simulation.q, whole.simulation.q);
    for j in 0..4 {
        assert_eq!(r.tau_rnea(j), whole.tau_rnea(j));
        assert_eq!(r.tau_lagrange(j), whole.tau_lagrange(j));
        assert_eq!(r.tracking_error(j), whole.tracking_error(j));
    }
    let bad = StudySpec {
        samples: 1,
        ..StudySpec::report()
    };
    assert!(check_study(&m, &bad).is_err());
}

/// The study in blocks gives `run_study`'s numbers bit for bit, whatever
/// the block size (one sample, not dividing the samples, all of them), on
/// the SCARA and on random arms; every sample is handed over once, in order.
#[test]
fn the_streamed_study_gives_run_studys_numbers_bit_for_bit() {
    use kinodyn::study::{StudyBlock, run_study_streaming};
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
        for block in [1, 64, 97, spec.samples, spec.samples + 5] {
            let mut seen = 0;
            let mut check = |b: &StudyBlock<'_>| -> kinodyn::Result<()> {
                assert_eq!(b.first, seen, "blocks in order");
                let range = b.first..b.first + b.len();
                assert_eq!(
                    b.trajectory.times(),
                    &whole.trajectory.times()[range.clone()]
                );
                for j in 0..n {
                    assert_eq!(b.trajectory.q(j), &whole.trajectory.q(j)[range.clone()]);
                    assert_eq!(
                        b.trajectory.jerk(j),
                        &whole.trajectory.jerk(j)[range.clone()]
                    );
                    assert_eq!(b.joint(b.tau_rnea, j), &whole.tau_rnea(j)[range.clone()]);
                    assert_eq!(
                        b.joint(b.tau_lagrange, j),
                        &whole.tau_lagrange(j)[range.clone()]
                    );
                    assert_eq!(
                        b.joint(b.tracking_error, j),
                        &whole.tracking_error(j)[range.clone()]
                    );
                }
                let flat = range.start * n..range.end * n;
                assert_eq!(b.simulation.times, &whole.simulation.times[range.clone()]);
                assert_eq!(b.simulation.q, &whole.simulation.q[flat.clone()]);
                assert_eq!(b.simulation.qd, &whole.simulation.qd[flat.clone()]);
                assert_eq!(b.simulation.tau, &whole.simulation.tau[flat]);
                seen += b.len();
                Ok(())
            };
            let summary = run_study_streaming(m, spec, block, &|_, _| {}, &mut check)
                .expect("streamed study runs");
            assert_eq!(seen, spec.samples, "block {block}");
            assert_eq!(summary.samples, spec.samples);
            assert_eq!(summary.stats, whole.stats, "block {block}");
            assert_eq!(summary.simulation.stats, whole.simulation.stats);
            assert_eq!(summary.simulation.events, whole.simulation.events);
        }
    }
}

/// A sink's error stops the streamed study, and the simulation thread with
/// it; a block size of 0 is refused.
#[test]
fn a_sink_error_stops_the_streamed_study() {
    use kinodyn::study::run_study_streaming;
    let m = scara();
    let spec = StudySpec {
        samples: 100_001,
        ..StudySpec::report()
    };
    let mut blocks = 0;
    let e = run_study_streaming(&m, &spec, 1000, &|_, _| {}, &mut |_| {
        blocks += 1;
        if blocks == 3 {
            Err(kinodyn::Error::Interrupted)
        } else {
            Ok(())
        }
    })
    .unwrap_err();
    assert!(matches!(e, kinodyn::Error::Interrupted), "{e}");
    assert_eq!(blocks, 3);
    let e = run_study_streaming(&m, &spec, 0, &|_, _| {}, &mut |_| Ok(())).unwrap_err();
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
