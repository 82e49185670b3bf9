//! The trajectory CSV reader on arbitrary text, for the built-in scara, and
//! the time-series reader (4 value columns, as for a simulation's torques):
//! Ok or Err, never a panic. An accepted table has finite, increasing
//! times, and interpolating it does not panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::sync::OnceLock;

fn scara() -> &'static kinodyn::Model {
    static MODEL: OnceLock<kinodyn::Model> = OnceLock::new();
    MODEL.get_or_init(kinodyn::library::scara)
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let model = scara();
    if let Ok(traj) = kinodyn::io::trajectory_csv::parse_trajectory_csv(text, "fuzz.csv", model) {
        let t = traj.times();
        assert_eq!(t.len(), traj.len());
        assert!(t.iter().all(|x| x.is_finite()));
        assert!(t.windows(2).all(|w| w[0] < w[1]), "{t:?}");
        for i in 0..model.dof() {
            assert_eq!(traj.q(i).len(), traj.len());
        }
    }
    if let Ok(series) = kinodyn::io::trajectory_csv::parse_time_series_csv(text, "fuzz.csv", 4) {
        let t = series.times();
        assert!(t.iter().all(|x| x.is_finite()));
        let mut out = vec![0.0; series.columns()];
        for probe in [f64::NEG_INFINITY, -1.0, 0.0, 0.5, 1e9, f64::NAN] {
            series.value_at(probe, &mut out);
        }
        if let (Some(a), Some(b)) = (t.first(), t.last()) {
            series.value_at(0.5 * (a + b), &mut out);
        }
    }
});
