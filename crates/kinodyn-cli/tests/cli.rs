//! The `kinodyn` binary, run as a user runs it.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::{kinodyn_in, stderr, stdout, tmpdir};
use serde_json::Value;
use std::path::Path;
use std::process::Output;

fn workspace_root() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn kinodyn(args: &[&str]) -> Output {
    kinodyn_in(&workspace_root(), args)
}

fn json(args: &[&str]) -> Value {
    let o = kinodyn(args);
    assert!(o.status.success(), "{args:?} failed: {}", stderr(&o));
    serde_json::from_str(&stdout(&o)).expect("valid JSON")
}

/// An error: exit `code`, one `error:` line (plus an optional `hint:` line), no panic.
fn fails(args: &[&str], code: i32, message: &str) -> String {
    let o = kinodyn(args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(code), "{args:?}: {err}");
    assert!(err.starts_with("error: "), "{args:?}: {err}");
    assert!(
        err.contains(message),
        "{args:?}: expected `{message}` in\n{err}"
    );
    assert!(
        !err.contains("panicked") && !err.contains("stack backtrace"),
        "{err}"
    );
    let lines: Vec<&str> = err.lines().collect();
    assert!(
        lines.len() == 1 || (lines.len() == 2 && lines[1].starts_with("hint: ")),
        "{err}"
    );
    err
}

#[test]
fn fk_json_at_the_report_initial_pose() {
    let v = json(&["fk", "--q", "800mm,0,90deg,100mm", "--json"]);
    let want = [
        [0.0, 1.0, 0.0, 0.4],
        [0.0, 0.0, 1.0, -0.1577],
        [1.0, 0.0, 0.0, 1.05],
        [0.0, 0.0, 0.0, 1.0],
    ];
    for r in 0..4 {
        for c in 0..4 {
            let got = v["T"][r][c].as_f64().expect("number");
            assert!((got - want[r][c]).abs() < 1e-15, "T[{r}][{c}] = {got}");
        }
    }
    assert!((v["angle_axis"]["angle"].as_f64().unwrap().to_degrees() - 120.0).abs() < 1e-12);
    assert_eq!(
        v["task"]["phi"].as_f64().unwrap(),
        std::f64::consts::FRAC_PI_2
    );
    assert!((v["task"]["y"].as_f64().unwrap() + 0.1577).abs() < 1e-15);
    for key in ["position", "rotation", "quaternion", "rpy", "links"] {
        assert!(!v[key].is_null(), "missing {key}");
    }
    assert_eq!(v["quaternion"].as_array().unwrap().len(), 4);
}

#[test]
fn fk_table_is_in_mm_and_deg_and_says_so() {
    let o = kinodyn(&["fk", "--q", "800mm,0,90deg,100mm"]);
    assert!(o.status.success());
    let s = stdout(&o);
    assert!(s.contains("in mm"), "{s}");
    assert!(
        s.contains("400.0000") && s.contains("-157.7000") && s.contains("1050.0000"),
        "{s}"
    );
    assert!(
        s.contains("angle-axis") && s.contains("120.0000 deg"),
        "{s}"
    );
    assert!(s.contains("phi 90.0000 deg"), "{s}");
    assert!(!s.contains("-0.000"), "no negative zeros: {s}");
    let si = stdout(&kinodyn(&["fk", "--q", "800mm,0,90deg,100mm", "--si"]));
    assert!(si.contains("1.0500") && si.contains("in m"), "{si}");
}

#[test]
fn jacobian_json_has_geometric_task_and_measures() {
    let v = json(&["jacobian", "--q", "800mm,30deg,90deg,100mm", "--json"]);
    assert_eq!(
        v["rows"],
        serde_json::json!(["vx", "vy", "vz", "wx", "wy", "wz"])
    );
    assert_eq!(v["geometric"].as_array().unwrap().len(), 6);
    assert_eq!(v["task_rows"], serde_json::json!(["phi", "x", "y", "z"]));
    // eq 16: the y row is (0, 0, 0, +1)
    assert_eq!(v["task"][2], serde_json::json!([0.0, 0.0, 0.0, 1.0]));
    let det = v["measures"]["determinant"].as_f64().unwrap();
    assert!((det.abs() - 0.4 * 0.5).abs() < 1e-12, "{det}");
    assert_eq!(v["measures"]["singular"], Value::Bool(false));
    // at theta2 = 0 the rail SCARA is singular
    let v = json(&["jacobian", "--q", "800mm,0,90deg,100mm", "--json"]);
    assert_eq!(v["measures"]["singular"], Value::Bool(true));
    assert!(
        v["measures"]["condition_number"].is_null()
            || v["measures"]["condition_number"].as_f64().unwrap() > 1e12
    );
}

#[test]
fn ik_report_target_gives_the_initial_pose() {
    let v = json(&[
        "ik",
        "--task",
        "x=400mm,y=-157.7mm,z=1050mm,phi=90deg",
        "--json",
    ]);
    let sols = v["solutions"].as_array().expect("solutions");
    assert_eq!(
        sols.len(),
        1,
        "the two branches coincide at theta2 = 0: {v}"
    );
    let q: Vec<f64> = sols[0]["q"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let want = [0.8, 0.0, std::f64::consts::FRAC_PI_2, 0.1];
    for (a, b) in q.iter().zip(want) {
        assert!((a - b).abs() < 1e-12, "{q:?}");
    }
    assert!(sols[0]["residual"].as_f64().unwrap() < 1e-12);
    assert!(sols[0]["branch"].is_string());
}

#[test]
fn ik_two_branches_round_trip_through_fk() {
    let v = json(&[
        "ik",
        "--task",
        "x=500mm,y=-200mm,z=900mm,phi=30deg",
        "--json",
    ]);
    let sols = v["solutions"].as_array().expect("solutions");
    assert_eq!(sols.len(), 2, "{v}");
    for s in sols {
        let q: Vec<String> = s["q"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| format!("{}", x.as_f64().unwrap()))
            .collect();
        let f = json(&["fk", "--q", &q.join(","), "--json"]);
        assert!((f["task"]["x"].as_f64().unwrap() - 0.5).abs() < 1e-12);
        assert!((f["task"]["z"].as_f64().unwrap() - 0.9).abs() < 1e-12);
        assert!((f["task"]["phi"].as_f64().unwrap() - 30f64.to_radians()).abs() < 1e-12);
    }
}

#[test]
fn ik_out_of_reach_exits_1_with_the_distance() {
    let err = fails(
        &["ik", "--task", "x=1000mm,y=0,z=0,phi=0"],
        1,
        "out of reach by",
    );
    // |x - a3 cos phi| - a2 = 1.0 - 0.25 - 0.4 = 0.35 m
    assert!(err.contains("0.35"), "{err}");
}

#[test]
fn bad_inputs_exit_2_with_one_clear_line() {
    fails(
        &["fk", "--q", "800mm,0,90deg"],
        2,
        "expected 4 joint values (b1, theta2, theta3, b4), got 3",
    );
    fails(&["fk", "--q", "800mmm,0,90deg,100mm"], 2, "mmm");
    fails(&["fk", "--q", "800mm,0,90mm,100mm"], 2, "theta3");
    fails(&["fk", "--q", "800mm,0,nan,100mm"], 2, "finite");
    fails(&["fk", "--robot", "scar", "--q", "0,0,0,0"], 2, "scara");
    fails(&["ik", "--task", "x=400mm,y=0,z=1m"], 2, "phi");
    fails(&["ik", "--task", "x=400mm,y=0,z=1m,phi=0,w=3"], 2, "w");
    fails(
        &["jacobian", "--q", "0,0,0,0", "--link", "9"],
        2,
        "--link 9 does not exist",
    );
    fails(
        &["ik", "--pose", "0.4,0,1,0,0,0", "--mask", "x,q"],
        2,
        "unknown component `q`",
    );
}

#[test]
fn model_write_never_overwrites_without_force() {
    let dir = tmpdir("write");
    let file = dir.join("scara.toml");
    let f = file.to_str().unwrap();
    let o = kinodyn(&["model", "--robot", "scara", "--write", f]);
    assert!(o.status.success(), "{}", stderr(&o));
    let first = std::fs::read_to_string(&file).unwrap();
    std::fs::write(&file, "# the user's own edits\n").unwrap();
    fails(&["model", "--robot", "scara", "--write", f], 2, "exists");
    assert_eq!(
        std::fs::read_to_string(&file).unwrap(),
        "# the user's own edits\n"
    );
    let o = kinodyn(&["model", "--robot", "scara", "--write", f, "--force"]);
    assert!(o.status.success());
    assert_eq!(std::fs::read_to_string(&file).unwrap(), first);
    // and the written file is a robot the CLI takes
    let a = json(&["fk", "--robot", f, "--q", "800mm,0,90deg,100mm", "--json"]);
    let b = json(&["fk", "--q", "800mm,0,90deg,100mm", "--json"]);
    assert_eq!(a["T"], b["T"]);
}

#[test]
fn robots_lists_the_scara() {
    let s = stdout(&kinodyn(&["robots"]));
    assert!(s.contains("scara") && s.contains("standard"), "{s}");
    let v = json(&["robots", "--json"]);
    assert_eq!(v[0]["name"], "scara");
    assert_eq!(v[0]["dof"], 4);
    assert_eq!(v[0]["joints"], "PRRP");
}

#[test]
fn robots_lists_the_classic_arms() {
    let s = stdout(&kinodyn(&["robots"]));
    for needle in [
        "puma560", "stanford", "ur5", "panda", "planar2r", "RRPRRR", "modified",
    ] {
        assert!(s.contains(needle), "{needle} missing:\n{s}");
    }
    let v = json(&["robots", "--json"]);
    let rows = v.as_array().unwrap();
    let row = |name: &str| rows.iter().find(|r| r["name"] == name).unwrap().clone();
    for (name, dof, joints, conv) in [
        ("puma560", 6, "RRRRRR", "standard"),
        ("stanford", 6, "RRPRRR", "standard"),
        ("ur5", 6, "RRRRRR", "standard"),
        ("panda", 7, "RRRRRRR", "modified"),
        ("planar2r", 2, "RR", "standard"),
    ] {
        let r = row(name);
        assert_eq!(r["dof"], dof, "{name}");
        assert_eq!(r["joints"], joints, "{name}");
        assert_eq!(r["convention"], conv, "{name}");
        assert!(!r["source_short"].as_str().unwrap().is_empty(), "{name}");
        assert!(r["source"].as_str().unwrap().len() > 40, "{name}");
    }
    // a built-in works everywhere a robot is taken
    let fk = json(&["fk", "--robot", "puma560", "--q", "0,0,0,0,0,0", "--json"]);
    let t = &fk["T"];
    assert!((t[0][3].as_f64().unwrap() - 0.4521).abs() < 1e-12, "{fk}");
    assert!((t[1][3].as_f64().unwrap() + 0.15005).abs() < 1e-12, "{fk}");
}

#[test]
fn model_shows_the_dh_table() {
    let s = stdout(&kinodyn(&["model"]));
    assert!(s.contains("standard convention"), "{s}");
    assert!(s.contains("257.7000") && s.contains("-q"), "{s}");
    let v = json(&["model", "--json"]);
    assert_eq!(v["dh"]["rows"][3]["flip"], Value::Bool(true));
}

/// Every example printed by `--help` runs as printed.
#[test]
fn help_examples_work_as_printed() {
    // run from a scratch copy of the workspace's models/, as a user in a checkout would
    let dir = tmpdir("help");
    std::fs::create_dir_all(dir.join("models")).unwrap();
    copy_dir(&workspace_root().join("models"), &dir.join("models"));
    let mut ran = 0;
    for sub in [
        None,
        Some("robots"),
        Some("model"),
        Some("fk"),
        Some("jacobian"),
        Some("ik"),
        Some("dynamics"),
        Some("study"),
        Some("view"),
        Some("traj"),
        Some("simulate"),
        Some("mass-properties"),
        Some("bench"),
        Some("convert"),
    ] {
        let args: Vec<&str> = sub.into_iter().chain(["--help"]).collect();
        let help = stdout(&kinodyn(&args));
        assert!(help.contains("Example"), "{args:?} has no example:\n{help}");
        assert!(
            help.to_lowercase().contains("unit") || sub == Some("robots"),
            "{args:?} says nothing of units"
        );
        for line in help
            .lines()
            .map(str::trim)
            .filter(|l| l.starts_with("kinodyn "))
        {
            let words: Vec<&str> = line.split_whitespace().skip(1).collect();
            let o = kinodyn_in(&dir, &words);
            assert!(o.status.success(), "`{line}` failed: {}", stderr(&o));
            ran += 1;
        }
    }
    assert!(ran >= 10, "only {ran} examples found");
}

#[test]
fn joint_values_outside_the_limits_are_refused_unless_asked() {
    fails(
        &["fk", "--q", "2m,0,0,0"],
        2,
        "joint 1 (b1) = 2 is outside its limits [-0.2, 1.5]",
    );
    let o = kinodyn(&["fk", "--q", "2m,0,0,0", "--ignore-limits"]);
    assert!(o.status.success());
}

#[test]
fn model_file_errors_name_the_file_line_and_key() {
    let dir = tmpdir("badmodel");
    let good = std::fs::read_to_string(workspace_root().join("models/scara.toml")).unwrap();
    let bad1 = dir.join("bad1.toml");
    std::fs::write(
        &bad1,
        good.replacen("mass = \"4 kg\"", "maas = \"4 kg\"", 1),
    )
    .unwrap();
    fails(
        &["fk", "--robot", bad1.to_str().unwrap(), "--q", "0,0,0,0"],
        2,
        "unknown key \"maas\" in joints[1].inertial; did you mean \"mass\"?",
    );
    let bad2 = dir.join("bad2.toml");
    std::fs::write(
        &bad2,
        good.replacen("mass = \"2 kg\"", "mass = \"-2 kg\"", 1),
    )
    .unwrap();
    let err = fails(
        &["fk", "--robot", bad2.to_str().unwrap(), "--q", "0,0,0,0"],
        2,
        "link 2 (upper_arm): mass must be > 0 kg, got -2",
    );
    assert!(err.contains("bad2.toml"), "{err}");
}

#[test]
fn traj_defaults_are_the_reports_motion() {
    let v = json(&["traj", "--json"]);
    assert_eq!(v["profile"], "4567");
    assert_eq!(v["duration"].as_f64(), Some(1.0));
    assert_eq!(v["samples"].as_u64(), Some(100_001));
    assert_eq!(v["dt"].as_f64(), Some(1e-5));
    let to: Vec<f64> = v["to"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    let want = [
        0.5,
        std::f64::consts::FRAC_PI_3,
        -std::f64::consts::FRAC_PI_6,
        -0.05,
    ];
    assert!(
        to.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-15),
        "{to:?}"
    );
    // peak speed of the 4-5-6-7 profile: 35/16 dq / T
    assert_eq!(v["peak_velocity"][0].as_f64(), Some(35.0 / 16.0 * 0.5));
    let table = stdout(&kinodyn(&["traj"]));
    assert!(table.contains("duration 1 s, 100001 samples"), "{table}");
    assert!(
        table.contains("1093.7500 mm/s") && table.contains("131.2500 deg/s"),
        "{table}"
    );
    assert!(
        table.contains("mm/s^2") && table.contains("deg/s^2"),
        "{table}"
    );
}

#[test]
fn traj_writes_csv_and_never_overwrites_without_force() {
    let dir = tmpdir("traj-out");
    let args = ["traj", "--samples", "101", "--out", "t.csv"];
    let o = kinodyn_in(&dir, &args);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stdout(&o).starts_with("wrote 101 samples"),
        "{}",
        stdout(&o)
    );
    let text = std::fs::read_to_string(dir.join("t.csv")).unwrap();
    assert!(
        text.starts_with("t [s],q1 b1 [m],q2 theta2 [rad]"),
        "{text}"
    );
    assert_eq!(text.lines().count(), 102);
    assert_eq!(text.lines().nth(51).unwrap().split(',').next(), Some("0.5"));
    let o = kinodyn_in(&dir, &args);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("exists") && stderr(&o).contains("--force"),
        "{}",
        stderr(&o)
    );
    let o = kinodyn_in(
        &dir,
        &["traj", "--samples", "11", "--out", "t.csv", "--force"],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(
        std::fs::read_to_string(dir.join("t.csv"))
            .unwrap()
            .lines()
            .count(),
        12
    );
}

#[test]
fn traj_lspb_and_time_scaling_reach_the_limits() {
    let v = json(&[
        "traj",
        "--profile",
        "lspb",
        "--max-vel",
        "1m/s,90deg/s,90deg/s,0.5m/s",
        "--max-acc",
        "2m/s^2,180deg/s^2,180deg/s^2,1m/s^2",
        "--samples",
        "20001",
        "--json",
    ]);
    // theta2 binds: T = 60/90 + (60/180)/(60/90) s
    assert!((v["duration"].as_f64().unwrap() - (2.0 / 3.0 + 0.5)).abs() < 1e-12);
    let peak_v = v["peak_velocity"][1].as_f64().unwrap();
    let peak_a = v["peak_acceleration"][1].as_f64().unwrap();
    assert!(
        (peak_v - std::f64::consts::FRAC_PI_2).abs() < 1e-9,
        "{peak_v}"
    );
    assert!((peak_a - std::f64::consts::PI).abs() < 1e-9, "{peak_a}");
    // a polynomial profile, auto duration from the speed limits alone
    let v = json(&[
        "traj",
        "--profile",
        "cubic",
        "--max-vel",
        "1m/s,inf,inf,inf",
        "--samples",
        "11",
        "--json",
    ]);
    assert_eq!(v["duration"].as_f64(), Some(0.75));
}

#[test]
fn traj_via_points_and_cartesian_paths() {
    let v = json(&[
        "traj",
        "--via",
        "250mm,30deg,0,-20mm",
        "--duration",
        "2s",
        "--samples",
        "201",
        "--json",
    ]);
    assert_eq!(v["profile"], "cubic");
    assert_eq!(v["path"], "via points");
    fails(
        &["traj", "--via", "250mm,30deg,0,-20mm", "--profile", "345"],
        2,
        "via-point paths use cubic segments",
    );
    let v = json(&[
        "traj",
        "--from",
        "500mm,30deg,60deg,0",
        "--to",
        "700mm,50deg,40deg,50mm",
        "--cartesian",
        "--samples",
        "101",
        "--json",
    ]);
    assert_eq!(v["path"], "Cartesian straight line");
    let err = fails(
        &[
            "traj",
            "--from",
            "500mm,150deg,130deg,0",
            "--to",
            "500mm,150deg,-70deg,0",
            "--cartesian",
            "--samples",
            "101",
        ],
        1,
        "the Cartesian path is unreachable at t = ",
    );
    assert!(err.contains("out of reach"), "{err}");
}

#[test]
fn traj_rejects_bad_durations_samples_and_limits() {
    fails(&["traj", "--duration", "0s"], 2, "--duration must be > 0");
    fails(
        &["traj", "--duration", "-500ms"],
        2,
        "--duration must be > 0",
    );
    fails(&["traj", "--duration", "1m"], 2, "--duration");
    fails(
        &["traj", "--samples", "1"],
        2,
        "--samples must be at least 2",
    );
    fails(
        &["traj", "--samples", "-3"],
        2,
        "--samples must be at least 2",
    );
    fails(&["traj", "--to", "2m,0,0,0"], 2, "outside its limits");
    fails(&["traj", "--from", "0,0,0"], 2, "expected 4 joint values");
    fails(
        &["traj", "--profile", "lspb", "--duration", "1s"],
        2,
        "--profile lspb needs --max-acc",
    );
    fails(
        &[
            "traj",
            "--profile",
            "lspb",
            "--duration",
            "0.1s",
            "--max-acc",
            "1,1,1,1",
        ],
        2,
        "the shortest duration they allow is",
    );
    fails(&["traj", "--max-vel", "0,1,1,1"], 2, "limits must be > 0");
    fails(&["traj", "--max-acc", "1m/s,1,1,1"], 2, "joint 1 (b1)");
    fails(&["traj", "--duration", "auto"], 2, "no duration to scale");
}

#[test]
fn dynamics_json_has_both_methods_and_the_static_force() {
    let v = json(&["dynamics", "--q", "800mm,0,90deg,100mm", "--json"]);
    for key in [
        "tau_rnea",
        "tau_lagrange",
        "M",
        "C",
        "g",
        "kinetic_energy",
        "potential_energy",
    ] {
        assert!(!v[key].is_null(), "missing {key}");
    }
    assert!((v["tau_rnea"][3].as_f64().unwrap() + 1.4715).abs() < 1e-12);
    assert!((v["tau_lagrange"][3].as_f64().unwrap() + 1.4715).abs() < 1e-12);
    assert_eq!(v["kinetic_energy"].as_f64().unwrap(), 0.0);
    let v = json(&[
        "dynamics",
        "--q",
        "800mm,30deg,90deg,100mm",
        "--qd",
        "0.5m/s,90deg/s,0,0",
        "--qdd",
        "1m/s^2,0,2rad/s^2,0",
        "--json",
    ]);
    let col = |k: &str| -> Vec<f64> {
        v[k].as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    let (a, b) = (col("tau_rnea"), col("tau_lagrange"));
    for (x, y) in a.iter().zip(&b) {
        assert!((x - y).abs() < 1e-9 * x.abs().max(1.0), "{a:?} vs {b:?}");
    }
    assert!(v["kinetic_energy"].as_f64().unwrap() > 0.0);
    fails(
        &["dynamics", "--q", "0,0,0,0", "--qd", "1m,0,0,0"],
        2,
        "joint 1 (b1)",
    );
    fails(
        &["dynamics", "--q", "0,0,0,0", "--wrench", "1,2,3"],
        2,
        "--wrench",
    );
}

fn json_in(dir: &Path, args: &[&str]) -> Value {
    let o = kinodyn_in(dir, args);
    assert!(o.status.success(), "{args:?} failed: {}", stderr(&o));
    serde_json::from_str(&stdout(&o)).expect("valid JSON")
}

fn f64s(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn simulate_passive_scara_quill_falls_freely_and_hits_its_stop() {
    // joint 4 (b4) falls freely: q4 = g t^2 / 2 at t = 0.2 s, the others stay
    let v = json(&[
        "simulate",
        "--passive",
        "--duration",
        "200ms",
        "--no-stops",
        "--json",
    ]);
    let q = f64s(&v["final"]["q"]);
    assert!((q[3] - 9.81 * 0.04 / 2.0).abs() < 1e-9, "{q:?}");
    assert!((q[3] - 0.19620).abs() < 1e-9);
    for qi in &q[..3] {
        assert!(qi.abs() < 1e-12, "{q:?}");
    }
    assert_eq!(v["final"]["t"].as_f64(), Some(0.2));
    assert_eq!(v["hard_stops"], Value::Bool(false));
    assert_eq!(v["events"].as_array().unwrap().len(), 0);
    assert!(v["steps"]["accepted"].as_u64().unwrap() > 0);
    assert_eq!(v["samples"].as_u64(), Some(1001));

    // with stops: it hits the 0.2 m limit at t = sqrt(2 * 0.2 / g) and stays there
    let v = json(&["simulate", "--passive", "--duration", "500ms", "--json"]);
    let events = v["events"].as_array().unwrap();
    assert_eq!(events.len(), 1, "{events:?}");
    let e = &events[0];
    assert_eq!(e["joint"].as_u64(), Some(4));
    assert_eq!(e["name"].as_str(), Some("b4"));
    assert_eq!(e["limit"].as_str(), Some("upper"));
    assert_eq!(e["kind"].as_str(), Some("stop"));
    assert_eq!(e["position"].as_f64(), Some(0.2));
    let t_hit = (2.0 * 0.2 / 9.81_f64).sqrt();
    assert!((e["time"].as_f64().unwrap() - t_hit).abs() < 1e-9, "{e}");
    assert!((e["velocity"].as_f64().unwrap() - 9.81 * t_hit).abs() < 1e-6);
    let q = f64s(&v["final"]["q"]);
    assert_eq!(q[3], 0.2);
    assert_eq!(f64s(&v["final"]["qd"])[3], 0.0);

    // the table lists the event
    let o = kinodyn(&["simulate", "--passive", "--duration", "500ms"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = stdout(&o);
    assert!(s.contains("1 limit events"), "{s}");
    assert!(
        s.contains("4 b4") && s.contains("stop") && s.contains("upper"),
        "{s}"
    );
    assert!(s.contains("0.201928") && s.contains("200.0000 mm"), "{s}");
    assert!(
        s.contains("Dormand-Prince") && s.contains("steps accepted"),
        "{s}"
    );

    // fixed-step integrators agree on the free fall
    for method in ["rk4", "euler"] {
        let v = json(&[
            "simulate",
            "--passive",
            "--duration",
            "200ms",
            "--no-stops",
            "--integrator",
            method,
            "--dt",
            "1ms",
            "--samples",
            "3",
            "--json",
        ]);
        let q4 = f64s(&v["final"]["q"])[3];
        let tol = if method == "rk4" { 1e-12 } else { 2e-3 };
        assert!((q4 - 0.1962).abs() < tol, "{method}: {q4}");
        assert_eq!(v["steps"]["accepted"].as_u64(), Some(200), "{method}");
    }
}

#[test]
fn simulate_tracks_a_trajectory_file() {
    let dir = tmpdir("simtrack");
    let o = kinodyn_in(
        &dir,
        &[
            "traj",
            "--to",
            "50mm,6deg,-3deg,-5mm",
            "--samples",
            "501",
            "--out",
            "traj.csv",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    for controller in ["computed-torque", "feed-forward"] {
        let v = json_in(
            &dir,
            &[
                "simulate",
                "--track",
                "traj.csv",
                "--controller",
                controller,
                "--samples",
                "101",
                "--json",
            ],
        );
        let err = f64s(&v["max_tracking_error"]);
        assert_eq!(err.len(), 4);
        assert!(err.iter().all(|e| *e < 1e-6), "{controller}: {err:?}");
        assert_eq!(v["duration"].as_f64(), Some(1.0));
        assert!((f64s(&v["final"]["q"])[0] - 0.05).abs() < 1e-6);
    }
    // the CSV has the study's simulation header, with the tracking error
    let o = kinodyn_in(
        &dir,
        &[
            "simulate",
            "--track",
            "traj.csv",
            "--samples",
            "11",
            "--omega",
            "30rad/s",
            "--out",
            "sim.csv",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stdout(&o).contains("max |tracking error|"));
    assert!(stdout(&o).contains("wrote 11 samples"));
    let text = std::fs::read_to_string(dir.join("sim.csv")).unwrap();
    let header = text.lines().next().unwrap();
    assert!(
        header.starts_with("t [s],q1 b1 [m],q2 theta2 [rad]"),
        "{header}"
    );
    assert!(
        header.contains(",qd4 b4 [m/s],f1 b1 applied [N],tau2 theta2 applied [N m],"),
        "{header}"
    );
    assert!(
        header.ends_with(",error3 theta3 [rad],error4 b4 [m]"),
        "{header}"
    );
    assert_eq!(text.lines().count(), 12);
    assert_eq!(header.split(',').count(), 17);
    // pd with gravity compensation runs and reports its gains
    let v = json_in(
        &dir,
        &[
            "simulate",
            "--track",
            "traj.csv",
            "--controller",
            "pd",
            "--kp",
            "1000",
            "--kd",
            "100,10,10,100",
            "--gravity-compensation",
            "--samples",
            "11",
            "--json",
        ],
    );
    assert_eq!(f64s(&v["gains"]["kd"]), vec![100.0, 10.0, 10.0, 100.0]);
    assert_eq!(f64s(&v["gains"]["kp"]), vec![1000.0; 4]);
}

#[test]
fn simulate_gravity_holding_torques_keep_the_robot_still() {
    let dir = tmpdir("simtorques");
    std::fs::write(
        dir.join("hold.csv"),
        "t [s],f1 b1 [N],tau2 theta2 [N m],tau3 theta3 [N m],f4 b4 [N]\n0,0,0,0,-1.4715\n0.5,0,0,0,-1.4715\n",
    )
    .unwrap();
    for extra in [&[][..], &["--hold"][..]] {
        let mut args = vec!["simulate", "--torques", "hold.csv", "--json"];
        args.extend_from_slice(extra);
        let v = json_in(&dir, &args);
        assert_eq!(v["duration"].as_f64(), Some(0.5), "the file's time span");
        for q in f64s(&v["final"]["q"]) {
            assert!(q.abs() < 1e-9, "{v}");
        }
        assert_eq!(f64s(&v["final"]["tau"])[3], -1.4715);
        assert!(v["max_tracking_error"].is_null());
    }
    let o = kinodyn_in(
        &dir,
        &[
            "simulate",
            "--torques",
            "hold.csv",
            "--out",
            "sim.csv",
            "--samples",
            "5",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(dir.join("sim.csv")).unwrap();
    assert_eq!(text.lines().next().unwrap().split(',').count(), 13);
    assert!(!text.contains("error1"));
}

#[test]
fn simulate_rejects_bad_inputs_with_one_clear_line() {
    let dir = tmpdir("simerrors");
    let file = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_string()
    };
    let back = file(
        "back.csv",
        "t [s],f1,tau2,tau3,f4\n0,0,0,0,0\n0.5,0,0,0,0\n0.4,0,0,0,0\n",
    );
    fails(
        &["simulate", "--torques", &back],
        2,
        "back.csv:4: time 0.4 s is earlier than 0.5 s",
    );
    let few = file("few.csv", "t [s],f1,tau2\n0,0,0\n1,0,0\n");
    fails(
        &["simulate", "--torques", &few],
        2,
        "expected `t [s]` and 4 value columns, found 2",
    );
    // a trajectory file without its qdd3 column
    let o = kinodyn_in(&dir, &["traj", "--samples", "11", "--out", "traj.csv"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(dir.join("traj.csv")).unwrap();
    let cut: String = text
        .lines()
        .map(|l| {
            let cells: Vec<&str> = l.split(',').collect();
            [&cells[..11], &cells[12..]].concat().join(",") + "\n"
        })
        .collect();
    let missing = file("missing.csv", &cut);
    fails(
        &["simulate", "--track", &missing],
        2,
        "missing columns: `qdd3 theta3 [rad/s^2]`",
    );
    fails(
        &["simulate", "--passive", "--duration", "0s"],
        2,
        "--duration must be > 0 s",
    );
    fails(
        &["simulate", "--passive", "--samples", "1"],
        2,
        "--samples must be at least 2",
    );
    fails(
        &["simulate", "--passive", "--rtol", "0"],
        2,
        "--rtol must be finite and > 0",
    );
    fails(
        &[
            "simulate",
            "--passive",
            "--integrator",
            "rk4",
            "--dt",
            "0ms",
        ],
        2,
        "--dt must be > 0 s",
    );
    fails(
        &["simulate", "--passive", "--dt", "1ms"],
        2,
        "--dt is the step of",
    );
    fails(
        &["simulate", "--passive", "--from", "0,0,0,300mm"],
        2,
        "--from",
    );
    fails(&["simulate", "--passive", "--from", "0,0"], 2, "--from");
    fails(
        &[
            "simulate",
            "--track",
            &missing.replace("missing", "traj"),
            "--kp",
            "1,2",
            "--kd",
            "1",
        ],
        2,
        "--kp has 2 gains",
    );
    fails(
        &[
            "simulate",
            "--track",
            &missing.replace("missing", "traj"),
            "--kp",
            "1",
        ],
        2,
        "give both --kp and --kd",
    );
    // clap: exactly one input
    for args in [
        &["simulate", "--torques", &back, "--passive"][..],
        &["simulate"][..],
    ] {
        let o = kinodyn(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = stderr(&o);
        assert!(
            err.contains("cannot be used with") || err.contains("required arguments"),
            "{err}"
        );
    }
    // an existing --out needs --force (checked before simulating)
    let exists = file("exists.csv", "keep me\n");
    let err = fails(
        &[
            "simulate",
            "--passive",
            "--duration",
            "10ms",
            "--out",
            &exists,
        ],
        2,
        "the file exists and was left unchanged",
    );
    assert!(err.contains("hint: --force"), "{err}");
    assert_eq!(std::fs::read_to_string(&exists).unwrap(), "keep me\n");
    let o = kinodyn(&[
        "simulate",
        "--passive",
        "--duration",
        "10ms",
        "--samples",
        "3",
        "--out",
        &exists,
        "--force",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        std::fs::read_to_string(&exists)
            .unwrap()
            .starts_with("t [s],q1 b1 [m]")
    );
}

#[test]
fn simulate_failures_pass_through_with_their_time() {
    let err = fails(
        &[
            "simulate",
            "--passive",
            "--qd0",
            "0,1000rad/s,-1000rad/s,0",
            "--no-stops",
            // below f64's rounding (1.1e-16): no step can meet it, whatever
            // the dynamics' last bits (1e-16 passed once ABA's rounding changed)
            "--rtol",
            "1e-18",
            "--atol",
            "1e-300",
            "--duration",
            "10ms",
            "--samples",
            "2",
        ],
        2,
        "integration stopped at t = ",
    );
    assert!(err.contains("below the minimum step"), "{err}");
    assert!(err.contains("hint: loosen --rtol/--atol"), "{err}");
    let err = fails(
        &[
            "simulate",
            "--passive",
            "--integrator",
            "euler",
            "--dt",
            "1s",
            "--qd0",
            "0,1e300rad/s,0,0",
            "--no-stops",
            "--duration",
            "10s",
            "--samples",
            "2",
        ],
        2,
        "the state became non-finite at t = ",
    );
    assert!(err.contains("(joint "), "{err}");
}

/// The report's case study from one command, default settings (100001 samples).
#[test]
fn study_writes_the_whole_case_study() {
    let dir = tmpdir("study");
    let o = kinodyn_in(&dir, &["study"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let out = dir.join("study");
    for f in [
        "trajectory.csv",
        "torques.csv",
        "simulation.csv",
        "summary.json",
        "trajectory.png",
        "trajectory.svg",
        "torques.png",
        "torques.svg",
        "tracking.png",
        "tracking.svg",
        "viewer.html",
        "initial.png",
        "final.png",
    ] {
        assert!(out.join(f).is_file(), "missing {f}");
    }
    for png in ["trajectory.png", "torques.png", "tracking.png"] {
        let bytes = std::fs::read(out.join(png)).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{png} is a PNG");
    }
    let v: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(v["samples"], 100_001);
    assert_eq!(v["duration"].as_f64(), Some(1.0));
    for method in ["rnea", "lagrange"] {
        assert_eq!(v["peak_abs_tau"][method].as_array().unwrap().len(), 4);
        assert_eq!(v["rms_tau"][method].as_array().unwrap().len(), 4);
    }
    for j in 0..4 {
        let peak = v["peak_abs_tau"]["rnea"][j].as_f64().unwrap();
        assert!(v["max_abs_difference"][j].as_f64().unwrap() <= 1e-9 * peak.max(1.0));
        assert!(v["max_tracking_error"][j].as_f64().unwrap() < 1e-6);
    }
    for stage in [
        "trajectory",
        "rnea",
        "lagrange",
        "simulation",
        "statistics",
        "files",
        "plots",
        "total",
    ] {
        assert!(
            v["wall_time_s"][stage].as_f64().is_some(),
            "timing of {stage}"
        );
    }
    let torques = std::fs::read_to_string(out.join("torques.csv")).unwrap();
    let header = torques.lines().next().unwrap();
    assert!(
        header.starts_with("t [s],f1 b1 rnea [N],tau2 theta2 rnea [N m]"),
        "{header}"
    );
    assert_eq!(torques.lines().count(), 100_002);
    let table = stdout(&o);
    assert!(
        table.contains("peak |tau| RNEA") && table.contains("N m"),
        "{table}"
    );
    // no partial folder is left behind
    assert!(
        std::fs::read_dir(&dir).unwrap().all(|e| !e
            .unwrap()
            .file_name()
            .to_string_lossy()
            .contains("partial"))
    );
}

#[test]
fn study_refuses_bad_settings() {
    // refusing and replacing a folder: tests/outputs.rs
    fails(
        &["study", "--samples", "1", "--out", "/nonexistent/x"],
        2,
        "--samples must be at least 2",
    );
    fails(
        &["study", "--duration", "0s", "--out", "/nonexistent/x"],
        2,
        "--duration must be > 0",
    );
    fails(
        &["study", "--profile", "lspb", "--out", "/nonexistent/x"],
        2,
        "continuous acceleration",
    );
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for f in std::fs::read_dir(from).unwrap() {
        let f = f.unwrap().path();
        let target = to.join(f.file_name().unwrap());
        if f.is_dir() {
            copy_dir(&f, &target);
        } else {
            std::fs::copy(&f, target).unwrap();
        }
    }
}

#[test]
fn mass_properties_of_the_10mm_cube() {
    let cube = "models/meshes/cube_10mm.stl";
    let v = json(&[
        "mass-properties",
        cube,
        "--density",
        "2700",
        "--unit",
        "mm",
        "--json",
    ]);
    let rel = |a: f64, b: f64| ((a - b) / b).abs();
    assert!(rel(v["volume"].as_f64().unwrap(), 1e-6) < 1e-9);
    assert!(rel(v["mass"].as_f64().unwrap(), 2.7e-3) < 1e-9);
    let i = 2.7e-3 * 0.01 * 0.01 / 6.0;
    for r in 0..3 {
        assert!(v["com"][r].as_f64().unwrap().abs() < 1e-12);
        for c in 0..3 {
            let x = v["inertia"][r][c].as_f64().unwrap();
            if r == c {
                assert!(rel(x, i) < 1e-9, "{x}");
            } else {
                assert!(x.abs() < 1e-15);
            }
        }
    }
    let g = json(&[
        "mass-properties",
        cube,
        "--density",
        "2.7 g/cm^3",
        "--unit",
        "mm",
        "--json",
    ]);
    assert!(rel(g["mass"].as_f64().unwrap(), 2.7e-3) < 1e-9);
    let o = kinodyn(&["mass-properties", cube, "--density", "2700", "--unit", "mm"]);
    assert!(o.status.success());
    let text = stdout(&o);
    assert!(
        text.contains("volume") && text.contains("m^3") && text.contains("kg m^2"),
        "{text}"
    );
}

#[test]
fn mass_properties_errors() {
    let cube = "models/meshes/cube_10mm.stl";
    fails(&["mass-properties", cube, "--density", "0"], 2, "density");
    fails(&["mass-properties", cube, "--density", "-5"], 2, "density");
    fails(
        &[
            "mass-properties",
            "models/meshes/nope.stl",
            "--density",
            "1",
        ],
        2,
        "nope.stl",
    );
    // an open mesh: the cube without its last triangle
    let dir = tmpdir("open-mesh");
    let bytes = std::fs::read(workspace_root().join(cube)).unwrap();
    let mut open = bytes[..bytes.len() - 50].to_vec();
    open[80..84].copy_from_slice(&11u32.to_le_bytes());
    let path = dir.join("open.stl");
    std::fs::write(&path, open).unwrap();
    fails(
        &["mass-properties", path.to_str().unwrap(), "--density", "1"],
        2,
        "mesh is not closed: 3 open edges",
    );
    let trunc = dir.join("trunc.stl");
    std::fs::write(&trunc, &bytes[..100]).unwrap();
    fails(
        &["mass-properties", trunc.to_str().unwrap(), "--density", "1"],
        2,
        "trunc.stl",
    );
}

#[test]
fn view_writes_a_page_and_stills_and_escapes_names() {
    let dir = tmpdir("view");
    let good = std::fs::read_to_string(workspace_root().join("models/scara.toml")).unwrap();
    let evil = good.replacen(
        "name = \"scara\"",
        "name = \"<script>alert(1)</script>\"",
        1,
    );
    assert!(evil.contains("<script>alert(1)</script>"));
    std::fs::write(dir.join("evil.toml"), evil).unwrap();
    let o = kinodyn_in(
        &dir,
        &[
            "view",
            "--robot",
            "evil.toml",
            "--out",
            "evil.html",
            "--png",
            "evil.png",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let html = std::fs::read_to_string(dir.join("evil.html")).unwrap();
    assert!(
        !html.contains("<script>alert(1)"),
        "the model name went into the page unescaped"
    );
    assert!(
        html.contains("&lt;script&gt;alert(1)&lt;/script&gt;")
            || html.contains("\\u003cscript\\u003ealert(1)")
    );
    let png = std::fs::read(dir.join("evil.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    // never overwrites without --force
    let o = kinodyn_in(&dir, &["view", "--out", "evil.html"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("exists; pass --force"));
    fails(&["view"], 2, "nothing to do");
    fails(
        &["view", "--q", "1,2", "--png", "/nonexistent/x.png"],
        2,
        "expected 4 joint values",
    );
}

#[test]
fn ik_rest_moves_a_redundant_target_toward_the_rest_posture() {
    // Position only on the SCARA: 4 joints for 3 rows, one self-motion.
    let base = [
        "ik",
        "--pose",
        "400mm,-157.7mm,1050mm,0,0,0",
        "--mask",
        "x,y,z",
        "--solver",
        "numeric",
        "--json",
    ];
    let rest = [0.7, 20f64.to_radians(), 60f64.to_radians(), 0.1];
    let distance = |v: &Value| {
        let q = v["solutions"][0]["q"].as_array().unwrap();
        q.iter()
            .zip(rest)
            .map(|(a, b)| (a.as_f64().unwrap() - b).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    let plain = json(&base);
    let mut args = base.to_vec();
    args.extend(["--rest", "700mm,20deg,60deg,100mm"]);
    let with_rest = json(&args);
    let s = &with_rest["solutions"][0];
    assert!(s["residual"].as_f64().unwrap() < 1e-10, "{with_rest}");
    assert!(
        s["start"].is_u64() && s["total_iterations"].is_u64(),
        "{with_rest}"
    );
    assert!(
        distance(&with_rest) < distance(&plain),
        "{with_rest} vs {plain}"
    );
    fails(
        &["ik", "--pose", "0.4,0,1,0,0,0", "--rest", "0,0"],
        2,
        "--rest",
    );
}

#[test]
fn convert_round_trips_through_urdf_and_toml() {
    let dir = tmpdir("convert");
    let run = |args: &[&str]| {
        let o = kinodyn_in(&dir, args);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        stdout(&o)
    };
    assert!(run(&["convert", "puma560", "puma.urdf"]).contains("as a URDF to puma.urdf"));
    run(&["convert", "puma.urdf", "puma.toml"]);
    // the same kinematics and dynamics from all three
    let q = "10deg,20deg,-30deg,40deg,50deg,60deg";
    let dynamics = |robot: &str| {
        let o = kinodyn_in(
            &dir,
            &[
                "dynamics",
                "--robot",
                robot,
                "--q",
                q,
                "--qd",
                "1,1,1,1,1,1",
                "--json",
            ],
        );
        assert!(o.status.success(), "{}", stderr(&o));
        let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
        f64s(&v["tau_rnea"])
    };
    let reference = dynamics("puma560");
    for robot in ["puma.urdf", "puma.toml"] {
        for (a, b) in dynamics(robot).iter().zip(&reference) {
            assert!(
                (a - b).abs() < 1e-12 * b.abs().max(1.0),
                "{robot}: {a} vs {b}"
            );
        }
    }
    // never overwritten without --force; the format comes from the extension
    let o = kinodyn_in(&dir, &["convert", "scara", "puma.urdf"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("the file exists and was left unchanged"));
    assert!(
        std::fs::read_to_string(dir.join("puma.urdf"))
            .unwrap()
            .contains("puma560")
    );
    run(&["convert", "scara", "puma.urdf", "--force"]);
    assert!(
        std::fs::read_to_string(dir.join("puma.urdf"))
            .unwrap()
            .contains("\"scara\"")
    );
    let o = kinodyn_in(&dir, &["convert", "scara", "scara.xml"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("the extension must be .toml or .urdf"));
}

#[test]
fn robot_options_tool_gravity_and_urdf_chain() {
    // --gravity replaces the model's (0, 9.81, 0), which loads only the quill
    // (b4): along -z it loads the rail with the whole mass, and no longer the quill
    let v = json(&[
        "dynamics",
        "--q",
        "800mm,0,90deg,100mm",
        "--gravity",
        "0,0,-9.81",
        "--json",
    ]);
    let g = f64s(&v["g"]);
    assert!(
        (g[0] - (4.0 + 2.0 + 1.2 + 0.15) * 9.81).abs() < 1e-9,
        "{g:?}"
    );
    assert!(g[1] > 0.0 && g[3] == 0.0, "{g:?}");
    // --tool picks a link frame
    let at_tool = json(&[
        "fk",
        "--q",
        "800mm,0,90deg,100mm",
        "--tool",
        "forearm",
        "--json",
    ]);
    let plain = json(&["fk", "--q", "800mm,0,90deg,100mm", "--json"]);
    assert_eq!(plain["links"][2]["name"], "forearm");
    assert_eq!(at_tool["T"], plain["links"][2]["T"]);
    assert_ne!(at_tool["T"], plain["T"]);
    fails(
        &["fk", "--q", "800mm,0,90deg,100mm", "--tool", "foreamr"],
        2,
        "--tool: no link or frame is called \"foreamr\"",
    );
    fails(
        &["fk", "--q", "0,0,0,0", "--tip-link", "quill"],
        2,
        "--tip-link applies to a URDF robot only",
    );
    fails(
        &[
            "fk",
            "--robot",
            "models/scara.urdf",
            "--q",
            "0,0,0,0",
            "--package-path",
            "nodir",
        ],
        2,
        "--package-path \"nodir\": expected NAME=DIR",
    );
    fails(
        &["fk", "--q", "0,0,0,0", "--gravity", "0,9.81"],
        2,
        "--gravity",
    );
    // a URDF chain: the SCARA's export cut at the forearm has 3 joints
    let v = json(&[
        "fk",
        "--robot",
        "models/scara.urdf",
        "--tip-link",
        "forearm",
        "--q",
        "800mm,0,90deg",
        "--json",
    ]);
    assert_eq!(f64s(&v["q"]).len(), 3);
}

#[test]
fn bench_json_has_every_kernel_in_ns() {
    let o = kinodyn(&[
        "bench",
        "--robot",
        "ur5",
        "--batches",
        "2",
        "--seed",
        "3",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    let v: Value = serde_json::from_str(&text).expect("valid JSON");
    let keys = [
        "robot", "dof", "fk", "jacobian", "rnea", "crba", "aba", "lagrange",
    ];
    assert_eq!(v.as_object().unwrap().len(), keys.len(), "{text}");
    // in this order
    let at: Vec<usize> = keys
        .iter()
        .map(|k| text.find(&format!("\"{k}\"")).unwrap())
        .collect();
    assert!(at.windows(2).all(|w| w[0] < w[1]), "{text}");
    assert_eq!(v["robot"], "ur5");
    assert_eq!(v["dof"], 6);
    for k in &keys[2..] {
        let ns = v[k].as_f64().unwrap_or(f64::NAN);
        assert!(ns.is_finite() && ns > 0.0, "{k}: {ns}");
    }
    assert!(stderr(&o).is_empty(), "no progress bar without a terminal");
}

#[test]
fn bench_table_lists_the_kernels_and_takes_the_robot_options() {
    let o = kinodyn(&[
        "bench",
        "--robot",
        "models/scara.urdf",
        "--tool",
        "quill",
        "--batches",
        "1",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = stdout(&o);
    assert!(s.contains("scara: 4 joints"), "{s}");
    assert!(
        s.contains("algorithm") && s.contains("ns/call") && s.contains("ns/joint"),
        "{s}"
    );
    for k in ["fk", "jacobian", "rnea", "crba", "aba", "lagrange"] {
        assert!(s.lines().any(|l| l.starts_with(k)), "{k} missing:\n{s}");
    }
    fails(
        &["bench", "--batches", "0"],
        2,
        "--batches must be between 1 and 100000, got 0",
    );
    fails(
        &["bench", "--robot", "scara", "--tip-link", "x"],
        2,
        "--tip-link applies to a URDF",
    );
}

/// `kinodyn symbolic` prints the report's closed forms exactly, with no
/// floating-point noise, and its code output is written where asked.
#[test]
fn symbolic_prints_the_reports_closed_forms() {
    let o = kinodyn(&["symbolic"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = stdout(&o);
    for line in [
        "x   = 400 cos(theta2) + 250 cos(theta2 + theta3)",
        "y   = b4 - 257.7",
        "z   = b1 + 400 sin(theta2) + 250 sin(theta2 + theta3)",
        "phi = theta2 + theta3",
        "R11 = cos(theta2 + theta3)",
    ] {
        assert!(
            text.lines().any(|l| l == line),
            "missing `{line}` in\n{text}"
        );
    }
    for args in [
        &["symbolic", "--what", "jacobian"][..],
        &["symbolic", "--what", "dynamics"],
        &["symbolic", "--robot", "puma560", "--what", "dynamics"],
    ] {
        let o = kinodyn(args);
        assert!(o.status.success(), "{args:?}: {}", stderr(&o));
        let text = stdout(&o);
        // no 1.5e-14 noise: no exponent anywhere
        assert!(
            !text
                .chars()
                .zip(text.chars().skip(1))
                .any(|(a, b)| a.is_ascii_digit() && b == 'e'),
            "{args:?}: {text}"
        );
    }
    let text = stdout(&kinodyn(&["symbolic", "--what", "dynamics"]));
    assert!(
        text.lines()
            .any(|l| l == "M22  = 0.3570525 + 0.15 cos(theta3)"),
        "{text}"
    );
    assert!(text.lines().any(|l| l == "g4   = -1.4715"), "{text}");
    let text = stdout(&kinodyn(&[
        "symbolic",
        "--what",
        "dynamics",
        "--symbolic-params",
    ]));
    assert!(
        text.lines().any(|l| l == "M11  = m1 + m2 + m3 + m4"),
        "{text}"
    );
    assert!(text.contains("  a2 = 0.4\n"), "{text}");
    let dir = tmpdir("symbolic");
    let o = kinodyn_in(
        &dir,
        &[
            "symbolic", "--what", "dynamics", "--format", "c", "--out", "scara.c",
        ],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let c = std::fs::read_to_string(dir.join("scara.c")).unwrap();
    assert!(c.contains("void scara_inverse_dynamics(const double q[4], const double qd[4], const double qdd[4], double out[4])"), "{c}");
    let latex = stdout(&kinodyn(&["symbolic", "--format", "latex"]));
    assert!(latex.contains("\\mathrm{x} &= 400 \\, \\cos(\\theta_{2}) + 250 \\, \\cos(\\theta_{2} + \\theta_{3}) \\\\"), "{latex}");
    // MATLAB: a file named otherwise than its entry function is named so
    let matlab = [
        "symbolic", "--what", "dynamics", "--format", "matlab", "--out",
    ];
    let o = kinodyn_in(&dir, &[&matlab[..], &["dyn.m"]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("save it as scara_dynamics.m"),
        "{}",
        stderr(&o)
    );
    let o = kinodyn_in(&dir, &[&matlab[..], &["scara_dynamics.m"]].concat());
    assert!(
        o.status.success() && stderr(&o).is_empty(),
        "{}",
        stderr(&o)
    );
    let m = std::fs::read_to_string(dir.join("scara_dynamics.m")).unwrap();
    let first = m.lines().find(|l| l.starts_with("function ")).unwrap();
    assert_eq!(
        first,
        "function [mass_matrix, coriolis, gravity, inverse_dynamics] = scara_dynamics(q, qd, qdd)"
    );
}

/// Two links and a hinge, no friction: a robot to drop.
const FREE_PAIR: &str = r#"<robot name="pair">
  <link name="body">
    <inertial><origin xyz="0.1 0 0"/><mass value="2"/>
      <inertia ixx="0.02" iyy="0.03" izz="0.04" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="arm">
    <inertial><origin xyz="0 0.2 0"/><mass value="1"/>
      <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="hinge" type="revolute">
    <parent link="body"/><child link="arm"/><origin xyz="0.3 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="5"/>
  </joint>
</robot>"#;

#[test]
fn a_floating_base_falls_freely_in_simulate() {
    let dir = tmpdir("simulate-floating");
    let urdf = dir.join("pair.urdf");
    std::fs::write(&urdf, FREE_PAIR).unwrap();
    let urdf = urdf.to_str().unwrap();
    // from rest in a uniform field nothing turns: the base falls g t^2 / 2
    let v = json(&[
        "simulate",
        "--passive",
        "--robot",
        urdf,
        "--floating-base",
        "--duration",
        "200ms",
        "--samples",
        "3",
        "--json",
    ]);
    let q = v["final"]["q"].as_array().unwrap();
    assert_eq!(q.len(), 8, "{v}");
    let z = q[2].as_f64().unwrap();
    assert!(
        (z + 0.5 * 9.80665 * 0.04).abs() < 1e-7 || (z + 0.5 * 9.81 * 0.04).abs() < 1e-7,
        "{z}"
    );
    assert!((q[3].as_f64().unwrap() - 1.0).abs() < 1e-9, "{v}");
    assert_eq!(v["joints"].as_array().unwrap().len(), 7, "{v}");
    // spinning, it keeps a unit quaternion; the CSV has a column per coordinate
    let out = dir.join("spin.csv");
    let o = kinodyn(&[
        "simulate",
        "--passive",
        "--robot",
        urdf,
        "--floating-base",
        "--duration",
        "300ms",
        "--qd0",
        "0,0,0,1rad/s,2rad/s,0.5rad/s,0",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&out).unwrap();
    let header = text.lines().next().unwrap();
    assert!(header.starts_with("t [s],q1 root_joint.x [m],"), "{header}");
    assert!(
        header.contains("q4 root_joint.qw [1]") && header.contains("tau7 hinge applied [N m]"),
        "{header}"
    );
    assert_eq!(header.split(',').count(), 1 + 8 + 7 + 7, "{header}");
    for line in text.lines().skip(1) {
        let x: Vec<f64> = line.split(',').map(|c| c.parse().unwrap()).collect();
        let norm = (x[4] * x[4] + x[5] * x[5] + x[6] * x[6] + x[7] * x[7]).sqrt();
        assert!((norm - 1.0).abs() < 1e-12, "{line}");
    }
    let text = stdout(&o);
    assert!(text.contains("root_joint.qw"), "{text}");
    assert!(
        text.contains("\nSI units") && !text.contains("mm"),
        "{text}"
    );
    // the wrong number of values: one line, and a hint per coordinate
    let err = fails(
        &[
            "simulate",
            "--passive",
            "--robot",
            urdf,
            "--floating-base",
            "--from",
            "1,2",
        ],
        2,
        "expected 8 joint values",
    );
    assert!(
        err.contains("hint: give one value per coordinate, in order: root_joint.x"),
        "{err}"
    );
    // following a trajectory needs one coordinate per joint
    fails(
        &[
            "simulate",
            "--robot",
            urdf,
            "--floating-base",
            "--track",
            out.to_str().unwrap(),
        ],
        2,
        "kinodyn simulate --track",
    );
}
