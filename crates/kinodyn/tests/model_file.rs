//! The TOML model format: lossless round trips, the hand-written SCARA file,
//! and every error message.

use crate::support::{self, rng};
use kinodyn::io::{model_to_toml, parse_model_str, read_model_file, write_model_file};
use kinodyn::library::load_robot;
use kinodyn::math::{Mat3, Vec3};
use kinodyn::model::DhConvention;
use kinodyn::{Error, Inertial, Model, Rpy, Se3};
use std::path::PathBuf;

fn workspace_file(rel: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(rel)
}

fn round_trip(m: &Model) {
    let text = model_to_toml(m);
    let back =
        parse_model_str(&text, "<round trip>").unwrap_or_else(|e| panic!("{e}\n---\n{text}"));
    assert_eq!(&back, m, "round trip changed the model:\n{text}");
    assert_eq!(back.dh_table(), m.dh_table());
    // Writing again gives the same text.
    assert_eq!(model_to_toml(&back), text);
}

/// Parses `text` expecting a Parse error; returns (line, msg).
fn parse_err(text: &str) -> (Option<usize>, String) {
    match parse_model_str(text, "t.toml") {
        Err(Error::Parse { file, line, msg }) => {
            assert_eq!(file, "t.toml");
            (line, msg)
        }
        Err(e) => panic!("expected a parse error, got {e}"),
        Ok(_) => panic!("expected a parse error, got a model"),
    }
}

const MINIMAL_DH: &str = r#"
name = "two"
[dh]
convention = "standard"
[[joints]]
name = "q1"
type = "revolute"
a = "300 mm"
[[joints]]
name = "q2"
type = "prismatic"
alpha = "90 deg"
[joints.inertial]
mass = "2 kg"
com = [0, 0, "-50 mm"]
inertia = { xx = 0.1, yy = 0.1, zz = 0.05 }
"#;

#[test]
fn builtin_scara_round_trips() {
    round_trip(&support::scara());
}

#[test]
fn hand_written_scara_file_equals_the_builtin() {
    let m = read_model_file(&workspace_file("models/scara.toml")).unwrap();
    assert_eq!(m, kinodyn::library::scara());
    assert_eq!(m.dh_table(), kinodyn::library::scara().dh_table());
    let path = workspace_file("models/scara.toml");
    assert_eq!(load_robot(path.to_str().unwrap()).unwrap(), m);
}

#[test]
fn random_dh_models_round_trip() {
    let mut r = rng(11);
    for k in 0..300 {
        let conv = if k % 2 == 0 {
            DhConvention::Standard
        } else {
            DhConvention::Modified
        };
        let n = 1 + k % 7;
        round_trip(&support::random_full_dh_robot(&mut r, n, conv));
        round_trip(&support::random_dh_robot(&mut r, n, conv));
    }
}

#[test]
fn random_tree_models_round_trip() {
    let mut r = rng(12);
    for k in 0..300 {
        round_trip(&support::random_tree_robot(&mut r, 1 + k % 8));
    }
}

mod prop {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(64))]
        #[test]
        fn any_seeded_model_round_trips(seed in any::<u64>(), n in 1usize..8, tree in any::<bool>(), modified in any::<bool>()) {
            let mut r = rng(seed);
            let m = if tree {
                support::random_tree_robot(&mut r, n)
            } else {
                let c = if modified { DhConvention::Modified } else { DhConvention::Standard };
                support::random_full_dh_robot(&mut r, n, c)
            };
            let back = parse_model_str(&model_to_toml(&m), "<prop>").unwrap();
            prop_assert_eq!(back, m);
        }
    }
}

#[test]
fn minimal_dh_file_uses_defaults() {
    let m = parse_model_str(MINIMAL_DH, "t.toml").unwrap();
    assert_eq!(m.dof(), 2);
    assert_eq!(m.links()[0].name, "link1");
    assert_eq!(m.links()[1].name, "link2");
    assert_eq!(m.gravity(), Vec3::new(0.0, 0.0, -9.81));
    let dh = m.dh_table().unwrap();
    assert_eq!(dh.rows[0].a, 0.3);
    assert_eq!(dh.rows[1].alpha, std::f64::consts::FRAC_PI_2);
    assert_eq!(
        m.links()[1].inertial.unwrap().com,
        Vec3::new(0.0, 0.0, -0.05)
    );
    assert!(m.task_space().is_none());
}

#[test]
fn offsets_go_into_the_variable_column() {
    let text = MINIMAL_DH
        .replace(
            "a = \"300 mm\"",
            "a = \"300 mm\"\nd = 0.1\noffset = \"90 deg\"",
        )
        .replace(
            "alpha = \"90 deg\"",
            "alpha = \"90 deg\"\ntheta = \"-90 deg\"\noffset = \"20 mm\"\nflip = true",
        );
    let m = parse_model_str(&text, "t.toml").unwrap();
    let rows = &m.dh_table().unwrap().rows;
    assert_eq!(
        (rows[0].d, rows[0].theta),
        (0.1, std::f64::consts::FRAC_PI_2)
    );
    assert_eq!(
        (rows[1].d, rows[1].theta, rows[1].flip),
        (0.02, -std::f64::consts::FRAC_PI_2, true)
    );
    assert_eq!(m.joints()[0].offset, std::f64::consts::FRAC_PI_2);
}

#[test]
fn inertial_frame_is_converted_to_the_link_frame() {
    let text = MINIMAL_DH.replace(
        "inertia = { xx = 0.1, yy = 0.1, zz = 0.05 }",
        "inertia = { xx = 0.1, yy = 0.2, zz = 0.15, xy = 0.01 }\nframe = { xyz = [\"10 mm\", 0, 0], rpy = [0, 0, \"90 deg\"] }",
    );
    let m = parse_model_str(&text, "t.toml").unwrap();
    let i_c = Mat3::new(0.1, 0.01, 0.0, 0.01, 0.2, 0.0, 0.0, 0.0, 0.15);
    let t = Se3::new(
        Rpy {
            roll: 0.0,
            pitch: 0.0,
            yaw: std::f64::consts::FRAC_PI_2,
        }
        .to_rotation(),
        Vec3::new(0.01, 0.0, 0.0),
    );
    let want = Inertial::from_frame(2.0, Vec3::new(0.0, 0.0, -0.05), i_c, &t);
    assert_eq!(m.links()[1].inertial.unwrap(), want);
    assert_eq!(want.com, Vec3::new(0.01, 0.0, -0.05));
    assert_eq!(want.inertia[(0, 0)], 0.2);
}

#[test]
fn general_form_tree_with_branch() {
    let text = r#"
name = "tree"
tool_link = "left"
tool = { xyz = ["10 mm", 0, 0] }
[[joints]]
name = "waist"
type = "revolute"
axis = [0, 0, 1]
[[joints]]
name = "left_j"
link = "left"
parent = "waist"
type = "prismatic"
origin = { xyz = [0, "100 mm", 0], rpy = ["90 deg", 0, 0] }
axis = [1, 0, 0]
limits = { position = ["-10 mm", "20 mm"], velocity = "500 mm/s", effort = "2 kN" }
[[joints]]
name = "right_j"
parent = "waist"
type = "revolute"
origin = { xyz = [0, -0.1, 0], rotation = [[1, 0, 0], [0, 0, -1], [0, 1, 0]] }
axis = [0, 1, 0]
link_frame = { xyz = ["5 cm", 0, 0] }
limits = { position = ["-90 deg", "90 deg"], velocity = "180 deg/s", effort = "3 N m" }
"#;
    let m = parse_model_str(text, "t.toml").unwrap();
    assert!(m.dh_table().is_none());
    assert_eq!(m.tool_link(), 1);
    assert_eq!(m.joints()[1].parent, Some(0));
    assert_eq!(m.joints()[2].parent, Some(0));
    assert_eq!(m.joints()[1].limits.velocity, Some(0.5));
    assert_eq!(m.joints()[1].limits.effort, Some(2000.0));
    assert_eq!(m.joints()[2].limits.velocity, Some(std::f64::consts::PI));
    assert_eq!(
        m.joints()[1].t_parent_joint.translation,
        Vec3::new(0.0, 0.1, 0.0)
    );
    assert_eq!(
        m.joints()[1].t_parent_joint.rotation,
        Rpy {
            roll: std::f64::consts::FRAC_PI_2,
            pitch: 0.0,
            yaw: 0.0
        }
        .to_rotation()
    );
    assert_eq!(
        m.joints()[2].t_parent_joint.rotation,
        Se3::rot_x(std::f64::consts::FRAC_PI_2).rotation
    );
    assert_eq!(
        m.links()[2].t_joint_link.translation,
        Vec3::new(0.05, 0.0, 0.0)
    );
    assert_eq!(m.links()[2].name, "link3");
    round_trip(&m);
}

#[test]
fn syntax_errors_have_file_and_line() {
    let (line, msg) = parse_err("name = \"x\"\n\n[dh\nconvention = 1\n");
    assert_eq!(
        (line, msg.as_str()),
        (Some(3), "unclosed table, expected `]`")
    );
    let e = parse_model_str("name = \"x\"\nname = \"y\"\n", "f.toml")
        .unwrap_err()
        .to_string();
    assert_eq!(e, "f.toml:2: duplicate key `name`");
}

#[test]
fn unknown_keys_are_rejected_with_a_suggestion_and_line() {
    let text = MINIMAL_DH.replace("mass = \"2 kg\"", "maas = \"2 kg\"");
    let (line, msg) = parse_err(&text);
    assert_eq!(
        msg,
        "unknown key \"maas\" in joints[2].inertial; did you mean \"mass\"? (accepted: mass, com, inertia, frame, density)"
    );
    assert_eq!(
        line,
        Some(text.lines().position(|l| l.starts_with("maas")).unwrap() + 1)
    );
    let (line, msg) = parse_err(&format!("nmae = 1\n{MINIMAL_DH}"));
    assert_eq!(
        msg,
        "unknown key \"nmae\" at the top level; did you mean \"name\"? (accepted: name, description, source, gravity, base, tool, tool_link, dh, joints, task_space, payload, frames, base_visual)"
    );
    assert_eq!(line, Some(1));
    let (_, msg) = parse_err(&MINIMAL_DH.replace("a = \"300 mm\"", "zzzzzz = 1"));
    assert_eq!(
        msg,
        "unknown key \"zzzzzz\" in joints[1] (accepted: name, link, type, a, alpha, d, theta, offset, flip, limits, inertial, drive, visual)"
    );
    let (_, msg) = parse_err(&MINIMAL_DH.replace("a = \"300 mm\"", "axis = [0, 0, 1]"));
    assert!(
        msg.starts_with("unknown key \"axis\" in joints[1]; \"axis\" belongs to the general form"),
        "{msg}"
    );
    let tree = "name = \"t\"\n[[joints]]\nname = \"j\"\ntype = \"revolute\"\naxis = [0, 0, 1]\nalpha = 0\n";
    let (line, msg) = parse_err(tree);
    assert_eq!(
        msg,
        "unknown key \"alpha\" in joints[1]; \"alpha\" is a D-H parameter and needs a [dh] table with the convention"
    );
    assert_eq!(line, Some(6));
    let (_, msg) = parse_err(&MINIMAL_DH.replace("xx = 0.1,", "xx = 0.1, xq = 0,"));
    assert_eq!(
        msg,
        "unknown key \"xq\" in joints[2].inertial.inertia; did you mean \"xx\"? (accepted: xx, yy, zz, xy, xz, yz, yx, zx, zy)"
    );
    let (_, msg) = parse_err(&format!(
        "base = {{ xyz = [0, 0, 0], rp = [0, 0, 0] }}\n{MINIMAL_DH}"
    ));
    assert_eq!(
        msg,
        "unknown key \"rp\" in base; did you mean \"rpy\"? (accepted: xyz, rpy, rotation)"
    );
    let (_, msg) =
        parse_err(&MINIMAL_DH.replace("a = \"300 mm\"", "limits = { positon = [0, 1] }"));
    assert_eq!(
        msg,
        "unknown key \"positon\" in joints[1].limits; did you mean \"position\"? (accepted: position, velocity, effort)"
    );
    let (_, msg) = parse_err(&MINIMAL_DH.replace(
        "convention = \"standard\"",
        "convention = \"standard\"\nconvension = 1",
    ));
    assert_eq!(
        msg,
        "unknown key \"convension\" in dh; did you mean \"convention\"? (accepted: convention)"
    );
}

#[test]
fn missing_required_keys() {
    let (line, msg) = parse_err(&MINIMAL_DH.replace("name = \"two\"", ""));
    assert_eq!(
        (line, msg.as_str()),
        (None, "missing required key \"name\" (the model's name)")
    );
    let (line, msg) = parse_err(&MINIMAL_DH.replace("type = \"prismatic\"", ""));
    assert_eq!(
        msg,
        "joints[2]: missing required key \"type\" (\"revolute\" or \"prismatic\")"
    );
    assert!(line.is_some());
    let (_, msg) = parse_err(&MINIMAL_DH.replace("name = \"q1\"", ""));
    assert_eq!(
        msg,
        "joints[1]: missing required key \"name\" (the joint's name)"
    );
    let (_, msg) = parse_err(&MINIMAL_DH.replace("convention = \"standard\"", ""));
    assert_eq!(
        msg,
        "dh: missing required key \"convention\" (\"standard\" or \"modified\")"
    );
    let (_, msg) = parse_err(&MINIMAL_DH.replace("mass = \"2 kg\"", ""));
    assert_eq!(
        msg,
        "joints[2].inertial: missing required key \"mass\" (kg)"
    );
    let (_, msg) = parse_err(&MINIMAL_DH.replace("com = [0, 0, \"-50 mm\"]", ""));
    assert_eq!(
        msg,
        "joints[2].inertial: missing required key \"com\" (centre of mass [x, y, z])"
    );
    let (_, msg) = parse_err(&MINIMAL_DH.replace("xx = 0.1, ", ""));
    assert_eq!(
        msg,
        "joints[2].inertial.inertia: missing required key \"xx\" (kg m^2)"
    );
    let (_, msg) = parse_err("name = \"x\"\n");
    assert_eq!(
        msg,
        "missing required key \"joints\" (one [[joints]] entry per joint)"
    );
    let (_, msg) = parse_err("name = \"t\"\n[[joints]]\nname = \"j\"\ntype = \"revolute\"\n");
    assert_eq!(
        msg,
        "joints[1]: missing required key \"axis\" (the unit joint axis [x, y, z] in the joint frame)"
    );
}

#[test]
fn wrong_units_and_types_name_the_key() {
    let (line, msg) = parse_err(&MINIMAL_DH.replace("a = \"300 mm\"", "a = \"90 deg\""));
    assert_eq!(
        msg,
        "joints[1].a: \"90 deg\" is an angle, but a length is expected"
    );
    assert_eq!(line, Some(8));
    let (_, msg) = parse_err(&MINIMAL_DH.replace("alpha = \"90 deg\"", "alpha = \"90 mm\""));
    assert_eq!(
        msg,
        "joints[2].alpha: \"90 mm\" is a length, but an angle is expected"
    );
    let (_, msg) = parse_err(&MINIMAL_DH.replace("\"-50 mm\"", "\"-50 mmm\""));
    assert!(
        msg.starts_with(
            "joints[2].inertial.com[3]: unknown unit \"mmm\" for a length; did you mean \"mm\"?"
        ),
        "{msg}"
    );
    let (_, msg) = parse_err(&MINIMAL_DH.replace("zz = 0.05", "zz = \"0.05 kg\""));
    assert_eq!(
        msg,
        "joints[2].inertial.inertia.zz: \"0.05 kg\" is a mass, but a moment of inertia is expected"
    );
    let (_, msg) = parse_err(&MINIMAL_DH.replace("a = \"300 mm\"", "a = true"));
    assert_eq!(
        msg,
        "joints[1].a: expected a length (a number, or a string with a unit such as \"800 mm\"), found boolean"
    );
    let (_, msg) = parse_err(&MINIMAL_DH.replace("a = \"300 mm\"", "a = nan"));
    assert_eq!(msg, "joints[1].a: \"nan\" is not finite");
    let (_, msg) = parse_err(&MINIMAL_DH.replace("a = \"300 mm\"", "flip = \"yes\""));
    assert_eq!(msg, "joints[1].flip: expected true or false, found string");
    let (_, msg) = parse_err(&MINIMAL_DH.replace("type = \"revolute\"", "type = \"revolut\""));
    assert_eq!(
        msg,
        "joints[1].type: expected \"revolute\" or \"prismatic\", found \"revolut\"; did you mean \"revolute\"?"
    );
    let (_, msg) =
        parse_err(&MINIMAL_DH.replace("convention = \"standard\"", "convention = \"standart\""));
    assert_eq!(
        msg,
        "dh.convention: expected \"standard\" or \"modified\", found \"standart\"; did you mean \"standard\"?"
    );
    let (_, msg) = parse_err(&MINIMAL_DH.replace("com = [0, 0, \"-50 mm\"]", "com = [0, 0]"));
    assert_eq!(msg, "joints[2].inertial.com: expected 3 values, found 2");
    let (_, msg) = parse_err(&MINIMAL_DH.replace("a = \"300 mm\"", "limits = { position = [0] }"));
    assert_eq!(
        msg,
        "joints[1].limits.position: expected [min, max], found 1 values"
    );
    let (_, msg) =
        parse_err(&MINIMAL_DH.replace("a = \"300 mm\"", "limits = { position = [0, \"1 mm\"] }"));
    assert_eq!(
        msg,
        "joints[1].limits.position[2]: \"1 mm\" is a length, but an angle is expected"
    );
    let (_, msg) =
        parse_err(&MINIMAL_DH.replace("a = \"300 mm\"", "limits = { velocity = \"1 m/s\" }"));
    assert_eq!(
        msg,
        "joints[1].limits.velocity: \"1 m/s\" is a linear velocity, but an angular velocity is expected"
    );
    let (_, msg) = parse_err(&format!("gravity = [0, 0, \"-9.81 m/s\"]\n{MINIMAL_DH}"));
    assert_eq!(
        msg,
        "gravity[3]: \"-9.81 m/s\" is a linear velocity, but an acceleration is expected"
    );
    let (_, msg) = parse_err(&format!(
        "base = {{ rpy = [0, 0, 0], rotation = [[1, 0, 0], [0, 1, 0], [0, 0, 1]] }}\n{MINIMAL_DH}"
    ));
    assert_eq!(msg, "base: give either rpy or rotation, not both");
    let (_, msg) = parse_err(&format!(
        "tool = {{ rotation = [[1, 0, 0], [0, 1, 0]] }}\n{MINIMAL_DH}"
    ));
    assert_eq!(msg, "tool.rotation: expected 3 rows of 3 numbers");
    let (_, msg) = parse_err("name = \"x\"\njoints = 3\n");
    assert_eq!(msg, "joints: expected [[joints]] entries, found integer");
}

#[test]
fn the_variable_column_is_rejected() {
    let (line, msg) = parse_err(&MINIMAL_DH.replace("a = \"300 mm\"", "theta = 0.5"));
    assert_eq!(
        msg,
        "joints[1].theta: theta is the variable of a revolute joint; give its constant part as offset (and d for the fixed column)"
    );
    assert_eq!(line, Some(8));
    let (_, msg) = parse_err(&MINIMAL_DH.replace("alpha = \"90 deg\"", "d = \"10 mm\""));
    assert_eq!(
        msg,
        "joints[2].d: d is the variable of a prismatic joint; give its constant part as offset (and theta for the fixed column)"
    );
}

#[test]
fn tree_references_are_checked() {
    let base = "name = \"t\"\n[[joints]]\nname = \"waist\"\ntype = \"revolute\"\naxis = [0, 0, 1]\n[[joints]]\nname = \"j2\"\ntype = \"revolute\"\naxis = [0, 0, 1]\n";
    let (line, msg) = parse_err(&format!("{base}parent = \"wiast\"\n"));
    assert_eq!(
        msg,
        "joints[2].parent: no earlier joint is called \"wiast\"; did you mean \"waist\"? (a parent must be listed before its children; omit parent for a joint on the base)"
    );
    assert_eq!(line, Some(10));
    let (_, msg) =
        parse_err(&base.replace("name = \"t\"\n", "name = \"t\"\ntool_link = \"lnk1\"\n"));
    assert_eq!(
        msg,
        "tool_link: no link is called \"lnk1\"; did you mean \"link1\"? (links: link1, link2)"
    );
    let (_, msg) =
        parse_err(&MINIMAL_DH.replace("name = \"two\"", "name = \"two\"\ntool_link = \"link1\""));
    assert_eq!(
        msg,
        "tool_link: a D-H model carries its tool on the last link (\"link2\"), not \"link1\""
    );
}

#[test]
fn task_space_errors() {
    let with = |ts: &str| format!("{MINIMAL_DH}\n{ts}");
    let ok = parse_model_str(&with("[task_space]\ncoords = [\"z\", \"x\"]\n"), "t.toml").unwrap();
    assert_eq!(ok.task_space().unwrap().coords.len(), 2);
    let (_, msg) = parse_err(&with("[task_space]\ncoords = [\"x\", \"w\"]\n"));
    assert_eq!(
        msg,
        "task_space: coordinate \"w\" needs a [task_space.w] table with type = \"angle\" or \"position\" (only x, y, z default to positions)"
    );
    let (_, msg) = parse_err(&with(
        "[task_space]\ncoords = [\"x\", \"phi\"]\n[task_space.ph]\ntype = \"angle\"\n",
    ));
    assert_eq!(
        msg,
        "unknown key \"ph\" in task_space; did you mean \"phi\"? (accepted: coords, x, phi)"
    );
    let (_, msg) = parse_err(&with(
        "[task_space]\ncoords = [\"phi\"]\n[task_space.phi]\ntype = \"angle\"\naxis = [0, 0, 1]\n",
    ));
    assert_eq!(
        msg,
        "task_space.phi: missing required key \"reference\" (the world zero direction)"
    );
    let (_, msg) = parse_err(&with(
        "[task_space]\ncoords = [\"phi\"]\n[task_space.phi]\ntype = \"angel\"\n",
    ));
    assert_eq!(
        msg,
        "task_space.phi.type: expected \"angle\" or \"position\", found \"angel\""
    );
    let (_, msg) = parse_err(&with(
        "[task_space]\ncoords = [\"h\"]\n[task_space.h]\ntype = \"position\"\naxis = \"w\"\n",
    ));
    assert_eq!(
        msg,
        "task_space.h.axis: expected \"x\", \"y\" or \"z\", found \"w\""
    );
    let (_, msg) = parse_err(&with("[task_space]\n"));
    assert_eq!(
        msg,
        "task_space: missing required key \"coords\" (the ordered coordinate names)"
    );
    let (_, msg) = parse_err(&with("[task_space]\ncoords = [\"x\", 3]\n"));
    assert_eq!(
        msg,
        "task_space.coords[2]: expected a string, found integer"
    );
    // Validation errors pass through: a duplicate name.
    let e =
        parse_model_str(&with("[task_space]\ncoords = [\"x\", \"x\"]\n"), "t.toml").unwrap_err();
    assert!(matches!(e, Error::InvalidModel { .. }), "{e}");
    assert_eq!(
        e.to_string(),
        "invalid model: task coordinate `x`: name is used twice"
    );
}

#[test]
fn validation_errors_pass_through() {
    let e = parse_model_str(
        &MINIMAL_DH.replace("mass = \"2 kg\"", "mass = \"-2 kg\""),
        "t.toml",
    )
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "invalid model: link 2 (link2): mass must be > 0 kg, got -2"
    );
    let tree = "name = \"t\"\n[[joints]]\nname = \"j\"\ntype = \"revolute\"\naxis = [0, 0, 2]\n";
    let e = parse_model_str(tree, "t.toml").unwrap_err();
    assert_eq!(
        e.to_string(),
        "invalid model: joint 1 (j): axis must be a unit vector, its norm is 2"
    );
    let e = parse_model_str(
        &MINIMAL_DH.replace("name = \"q2\"", "name = \"q1\""),
        "t.toml",
    )
    .unwrap_err();
    assert!(matches!(e, Error::InvalidModel { .. }), "{e}");
}

#[test]
fn write_model_file_refuses_to_overwrite() {
    let dir = std::env::temp_dir().join(format!("kinodyn-model-file-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("scara.toml");
    let _ = std::fs::remove_file(&path);
    let m = support::scara();
    write_model_file(&m, &path, false).unwrap();
    assert_eq!(read_model_file(&path).unwrap(), m);
    let e = write_model_file(&m, &path, false).unwrap_err();
    assert!(
        matches!(&e, Error::Io { cause, .. } if cause.kind() == std::io::ErrorKind::AlreadyExists),
        "{e}"
    );
    assert!(
        e.to_string()
            .ends_with("the file exists and was left unchanged")
    );
    let other = support::random_full_dh_robot(&mut rng(5), 3, DhConvention::Modified);
    write_model_file(&other, &path, true).unwrap();
    assert_eq!(read_model_file(&path).unwrap(), other);
    // No temporary files are left behind.
    let names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 1, "{names:?}");
    let e = read_model_file(&dir.join("missing.toml")).unwrap_err();
    assert!(matches!(e, Error::Io { .. }));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn documented_floating_base_example_parses() {
    let doc = std::fs::read_to_string(workspace_file("docs/model-format.md")).unwrap();
    let block = doc
        .split("name = \"floating_arm\"")
        .nth(1)
        .unwrap()
        .split("```")
        .next()
        .unwrap();
    let m = parse_model_str(&format!("name = \"floating_arm\"{block}"), "floating.toml").unwrap();
    assert_eq!((m.n_joints(), m.nq(), m.nv()), (4, 12, 10));
    assert_eq!(m.joints()[0].kind, kinodyn::JointKind::FreeFlyer);
    assert_eq!(m.joints()[3].mimic.unwrap().joint, 2);
    assert_eq!(m.idx_v(3), m.idx_v(2));
    let q = kinodyn::io::parse_joint_vector("0,0,1,1,0,0,0,1,0,0,0,20mm", &m).unwrap();
    m.check_q_limits(q.as_slice()).unwrap();
    round_trip(&m);
}

#[test]
fn documented_example_parses() {
    let doc = std::fs::read_to_string(workspace_file("docs/model-format.md")).unwrap();
    let example = doc.split("## Example").nth(1).unwrap();
    let block = example
        .split("```toml\n")
        .nth(1)
        .unwrap()
        .split("```")
        .next()
        .unwrap();
    let m = parse_model_str(block, "docs/model-format.md").unwrap();
    assert_eq!(m.name(), "planar2");
    assert_eq!(m.joints()[1].parent, Some(0));
    assert_eq!(m.joints()[0].limits.effort, Some(20.0));
    let fore = m.links()[1].inertial.unwrap();
    assert_eq!(fore.com, Vec3::new(0.1, 0.0, 0.0));
    assert!(
        (fore.inertia[(0, 0)] - 0.004).abs() < 1e-15
            && (fore.inertia[(1, 1)] - 0.001).abs() < 1e-15
    );
    round_trip(&m);
    // Every other toml block of the document parses as a fragment or is the task-space example.
    let ts = doc
        .split("## `[task_space]`")
        .nth(1)
        .unwrap()
        .split("```toml\n")
        .nth(1)
        .unwrap();
    let ts = ts.split("```").next().unwrap();
    let with_ts = format!("{}\n{ts}", block);
    assert_eq!(
        parse_model_str(&with_ts, "doc")
            .unwrap()
            .task_space()
            .unwrap()
            .len(),
        4
    );
}

#[test]
fn unknown_keys_suggest_prefixes_and_misplaced_top_level_keys() {
    let tree = |extra: &str| {
        format!(
            "name = \"t\"\n[[joints]]\nname = \"j\"\ntype = \"revolute\"\naxis = [0, 0, 1]\n{extra}\n"
        )
    };
    let (line, msg) = parse_err(&tree("drive = { gear = 2 }"));
    assert_eq!(
        msg,
        "unknown key \"gear\" in joints[1].drive; did you mean \"gear_ratio\"? (accepted: rotor_inertia, gear_ratio, viscous, coulomb)"
    );
    assert_eq!(line, Some(6));
    // "com" and "co" are too short for a prefix guess
    let (_, msg) = parse_err(&tree("limits = { v = 1 }"));
    assert_eq!(
        msg,
        "unknown key \"v\" in joints[1].limits (accepted: position, velocity, effort)"
    );
    let (line, msg) = parse_err(&tree("gravity = [0, 0, -9.81]"));
    assert_eq!(
        msg,
        "unknown key \"gravity\" in joints[1]; \"gravity\" is a top-level key, and top-level keys must come before the first [table] header (accepted: name, link, type, parent, origin, axis, link_frame, offset, flip, limits, inertial, drive, visual, pitch, axis2, mimic)"
    );
    assert_eq!(line, Some(6));
}

#[test]
fn limits_rotations_and_empty_models_are_reported_with_their_line() {
    let tree = |extra: &str| {
        format!(
            "name = \"t\"\n[[joints]]\nname = \"j\"\ntype = \"revolute\"\naxis = [0, 0, 1]\n{extra}\n"
        )
    };
    let (line, msg) = parse_err(&tree("limits = { position = [\"10 deg\", \"-10 deg\"] }"));
    assert_eq!(
        msg,
        "joints[1].limits.position: min \"10 deg\" is above max \"-10 deg\" (give [min, max])"
    );
    assert_eq!(line, Some(6));
    let (_, msg) = parse_err(&tree("limits = { velocity = 0 }"));
    assert_eq!(
        msg,
        "joints[1].limits.velocity: must be > 0, got 0 (leave it out for no limit)"
    );
    let (line, msg) = parse_err(&tree(
        "origin = { rotation = [[1, 0, 0], [0, 1, 0], [0, 0, -1]] }",
    ));
    assert!(
        msg.starts_with("joints[1].origin.rotation: not a proper rotation ("),
        "{msg}"
    );
    assert_eq!(line, Some(6));
    let (line, msg) = parse_err("name = \"t\"\njoints = []\n");
    assert_eq!(
        msg,
        "joints: the model has no joints (give one [[joints]] entry per joint)"
    );
    assert_eq!(line, Some(2));
    let (line, msg) = parse_err("name = \"t\"\nname = \"u\"\n");
    assert_eq!(msg, "duplicate key `name`");
    assert_eq!(line, Some(2));
}

#[test]
fn a_file_that_is_not_utf8_is_a_parse_error() {
    let dir = std::env::temp_dir().join(format!("kinodyn-utf8-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad.toml");
    std::fs::write(&path, b"name = \"x\"\n\xff\n").unwrap();
    let e = read_model_file(&path).unwrap_err();
    let _ = std::fs::remove_dir_all(&dir);
    match e {
        Error::Parse { line, msg, .. } => {
            assert_eq!(line, Some(2));
            assert_eq!(
                msg,
                "not UTF-8 text (byte 12 is not valid UTF-8); a model file is TOML text"
            );
        }
        other => panic!("expected a parse error, got {other}"),
    }
}
