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
