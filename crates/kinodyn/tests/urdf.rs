//! URDF import and export: round trips of random models and the SCARA,
//! a hand-written fixture (merge of fixed links, frames, chain selection,
//! default tool, visuals), and one test per malformed input.

use crate::support;
use kinodyn::dynamics::{crba, rnea};
use kinodyn::io::urdf::{UrdfOptions, model_to_urdf, parse_urdf_str, read_urdf};
use kinodyn::kinematics::{fk, tool_jacobian};
use kinodyn::math::{Mat3, Vec3};
use kinodyn::model::dh::DhConvention;
use kinodyn::{Data, Error, Model, ReferenceFrame, Se3};
use rand::Rng;
use std::path::{Path, PathBuf};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/urdf")
        .join(name)
}

fn import(text: &str) -> Model {
    parse_urdf_str(text, None, &UrdfOptions::default())
        .unwrap_or_else(|e| panic!("{e}\n---\n{text}"))
        .model
}

/// World pose of every link and frame, by name.
fn named_poses(m: &Model, d: &Data) -> Vec<(String, Se3)> {
    let mut out: Vec<(String, Se3)> = m
        .links()
        .iter()
        .zip(&d.t_world_link)
        .map(|(l, t)| (l.name.clone(), *t))
        .collect();
    for f in m.frames() {
        let parent = match f.link {
            Some(i) => d.t_world_link[i],
            None => *m.t_world_base(),
        };
        out.push((f.name.clone(), parent * f.t_link_frame));
    }
    out
}

fn close(a: f64, b: f64, scale: f64) -> bool {
    (a - b).abs() <= 1e-12 * scale.max(1.0)
}

/// `b` is `a` written as URDF and read back: same tool pose, link and frame
/// poses, Jacobian, M(q), RNEA, with joints matched by name.
fn assert_same_physics(a: &Model, b: &Model, rng: &mut impl Rng, what: &str) {
    assert_eq!(a.dof(), b.dof(), "{what}: dof");
    let perm: Vec<usize> = b
        .joints()
        .iter()
        .map(|jb| {
            a.joints()
                .iter()
                .position(|ja| ja.name == jb.name)
                .unwrap_or_else(|| panic!("{what}: joint {} is new", jb.name))
        })
        .collect();
    assert_eq!(a.gravity(), b.gravity(), "{what}: gravity");
    let (mut da, mut db) = (Data::new(a), Data::new(b));
    let n = a.dof();
    for _ in 0..3 {
        let q = support::random_q(rng, a);
        let qd: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
        let qdd: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
        let pb = |v: &[f64]| perm.iter().map(|&k| v[k]).collect::<Vec<f64>>();
        let (qb, qdb, qddb) = (pb(&q), pb(&qd), pb(&qdd));
        let ta = *fk(a, &mut da, &q);
        let tb = *fk(b, &mut db, &qb);
        assert!(
            ta.max_abs_diff(&tb) < 1e-12,
            "{what}: tool {ta:?} vs {tb:?}"
        );
        let poses_a = named_poses(a, &da);
        for (name, t) in named_poses(b, &db) {
            if let Some((_, s)) = poses_a.iter().find(|(n, _)| *n == name) {
                assert!(s.max_abs_diff(&t) < 1e-12, "{what}: pose of {name}");
            }
        }
        for (name, _) in &poses_a {
            assert!(
                b.links().iter().any(|l| l.name == *name)
                    || b.frames().iter().any(|f| f.name == *name),
                "{what}: {name} is lost"
            );
        }
        let ja = tool_jacobian(a, &mut da, &q, ReferenceFrame::World).clone();
        let jb = tool_jacobian(b, &mut db, &qb, ReferenceFrame::World).clone();
        for (cb, &ca) in perm.iter().enumerate() {
            for r in 0..6 {
                assert!(close(ja[(r, ca)], jb[(r, cb)], 1.0), "{what}: J[{r}][{ca}]");
            }
        }
        let ma = crba(a, &mut da, &q).clone();
        let mb = crba(b, &mut db, &qb).clone();
        let scale = ma.abs().max();
        for (rb, &ra) in perm.iter().enumerate() {
            for (cb, &ca) in perm.iter().enumerate() {
                assert!(
                    close(ma[(ra, ca)], mb[(rb, cb)], scale),
                    "{what}: M[{ra}][{ca}] {} vs {}",
                    ma[(ra, ca)],
                    mb[(rb, cb)]
                );
            }
        }
        let tau_a = rnea(a, &mut da, &q, &qd, &qdd).clone();
        let tau_b = rnea(b, &mut db, &qb, &qdb, &qddb).clone();
        let scale = tau_a.abs().max();
        for (kb, &ka) in perm.iter().enumerate() {
            assert!(
                close(tau_a[ka], tau_b[kb], scale),
                "{what}: tau[{ka}] {} vs {}",
                tau_a[ka],
                tau_b[kb]
            );
        }
    }
}

fn round_trip(m: &Model, rng: &mut impl Rng, what: &str) -> Model {
    let text = model_to_urdf(m).unwrap();
    let imp = parse_urdf_str(&text, None, &UrdfOptions::default())
        .unwrap_or_else(|e| panic!("{what}: {e}\n---\n{text}"));
    assert!(imp.warnings.is_empty(), "{what}: {:?}", imp.warnings);
    assert_same_physics(m, &imp.model, rng, what);
    imp.model
}

#[test]
fn random_models_round_trip_through_urdf() {
    let mut r = support::rng(77);
    for k in 0..60 {
        let n = 1 + k % 7;
        let conv = if k % 2 == 0 {
            DhConvention::Standard
        } else {
            DhConvention::Modified
        };
        let m = support::random_full_dh_robot(&mut r, n, conv);
        round_trip(&m, &mut r, &format!("dh {k}"));
        let m = support::random_dh_robot(&mut r, n, conv);
        round_trip(&m, &mut r, &format!("dh plain {k}"));
        let m = support::random_tree_robot(&mut r, n);
        let back = round_trip(&m, &mut r, &format!("tree {k}"));
        // a second trip adds nothing
        let again = round_trip(&back, &mut r, &format!("tree {k} again"));
        assert_eq!(
            again.frames().len(),
            back.frames().len(),
            "tree {k}: frames"
        );
    }
}

#[test]
fn scara_round_trips_with_the_reports_pose() {
    let m = support::scara();
    let mut r = support::rng(5);
    let back = round_trip(&m, &mut r, "scara");
    assert_eq!(back.gravity(), Vec3::new(0.0, 9.81, 0.0));
    assert_eq!(back.joint_names(), "b1, theta2, theta3, b4");
    let names: Vec<&str> = back.links().iter().map(|l| l.name.as_str()).collect();
    assert_eq!(names, ["carriage", "upper_arm", "forearm", "quill"]);
    let mut d = Data::new(&back);
    let t = fk(&back, &mut d, &[0.8, 0.0, std::f64::consts::FRAC_PI_2, 0.1]).to_homogeneous();
    let expected = kinodyn::math::Mat4::new(
        0.0, 1.0, 0.0, 0.4, 0.0, 0.0, 1.0, -0.1577, 1.0, 0.0, 0.0, 1.05, 0.0, 0.0, 0.0, 1.0,
    );
    for i in 0..3 {
        for j in 0..3 {
            assert_eq!(t[(i, j)], expected[(i, j)], "R[{i}][{j}]");
        }
        assert!((t[(i, 3)] - expected[(i, 3)]).abs() < 1e-15, "p[{i}]");
    }
    // written twice, the file is the same
    assert_eq!(
        model_to_urdf(&back).unwrap(),
        model_to_urdf(&round_trip(&back, &mut r, "scara 2")).unwrap()
    );
}

fn fixture_opts(tip: Option<&str>) -> UrdfOptions {
    UrdfOptions {
        base_link: None,
        tip_link: tip.map(String::from),
        package_paths: vec![("testpkg".into(), fixture("pkg"))],
        floating_base: false,
    }
}

/// Mass, centre of mass and inertia about it of point-free bodies given as
/// (mass, com, inertia about own com), by the parallel-axis theorem.
fn by_hand(bodies: &[(f64, Vec3, Mat3)]) -> (f64, Vec3, Mat3) {
    let m: f64 = bodies.iter().map(|b| b.0).sum();
    let c = bodies.iter().map(|b| b.1 * b.0).sum::<Vec3>() / m;
    let mut i = Mat3::zeros();
    for (mb, cb, ib) in bodies {
        let d = cb - c;
        i += ib + (Mat3::identity() * d.dot(&d) - d * d.transpose()) * *mb;
    }
    (m, c, i)
}

#[test]
fn fixture_merges_fixed_links_keeps_frames_and_selects_the_chain() {
    let imp = read_urdf(&fixture("branched.urdf"), &fixture_opts(Some("flange"))).unwrap();
    let m = &imp.model;
    assert_eq!(m.name(), "branched");
    assert_eq!(m.joint_names(), "shoulder, elbow, wrist");
    let links: Vec<&str> = m.links().iter().map(|l| l.name.as_str()).collect();
    assert_eq!(links, ["upper", "fore", "hand"]);
    // joints
    let sh = &m.joints()[0];
    assert_eq!(sh.kind, kinodyn::JointKind::Revolute);
    assert_eq!(sh.axis, Vec3::z());
    assert_eq!(sh.limits.position, Some((-3.0, 3.0)));
    assert_eq!((sh.drive.viscous, sh.drive.coulomb), (0.5, 0.1));
    // placed in the base frame through the fixed pedestal
    assert!((sh.t_parent_joint.translation - Vec3::new(0.0, 0.0, 0.6)).norm() < 1e-15);
    assert_eq!(m.joints()[1].kind, kinodyn::JointKind::Prismatic);
    assert_eq!(m.joints()[1].axis, Vec3::x(), "default axis");
    let wrist = &m.joints()[2];
    assert_eq!(wrist.limits.position, None, "continuous");
    // frames: the base links, the sensor on fore, the flange and fingers on hand
    let frames: Vec<(&str, Option<usize>)> = m
        .frames()
        .iter()
        .map(|f| (f.name.as_str(), f.link))
        .collect();
    assert_eq!(
        frames,
        [
            ("world", None),
            ("pedestal", None),
            ("sensor", Some(1)),
            ("flange", Some(2)),
            ("finger1", Some(2)),
            ("finger2", Some(2))
        ]
    );
    let sensor = &m.frames()[2].t_link_frame.translation;
    assert_eq!(*sensor, Vec3::new(0.1, 0.05, 0.0));
    // the tool is the tip, a frame on hand
    assert_eq!(m.tool_link(), 2);
    assert_eq!(m.t_flange_tool().translation, Vec3::new(0.05, 0.0, 0.0));
    // fore + sensor (rotated by 90 deg about z) merged
    let rz = kinodyn::spatial::rotation_about(&Vec3::z(), std::f64::consts::FRAC_PI_2);
    let (mass, com, inertia) = by_hand(&[
        (
            1.0,
            Vec3::new(0.1, 0.0, 0.0),
            Mat3::from_diagonal(&Vec3::new(0.001, 0.004, 0.004)),
        ),
        (
            0.5,
            Vec3::new(0.1, 0.05, 0.01),
            rz * Mat3::from_diagonal(&Vec3::new(0.0002, 0.0001, 0.0001)) * rz.transpose(),
        ),
    ]);
    let fore = m.link_inertial(1);
    assert!((fore.mass - mass).abs() < 1e-15 && mass == 1.5);
    assert!((fore.com - com).norm() < 1e-15, "{:?}", fore.com);
    assert!(
        (fore.inertia - inertia).abs().max() < 1e-15,
        "{}",
        fore.inertia
    );
    // hand + two locked fingers (one a mimic joint, fine off the chain)
    let (mass, com, inertia) = by_hand(&[
        (0.4, Vec3::zeros(), Mat3::identity() * 0.0004),
        (0.1, Vec3::new(0.08, 0.01, 0.0), Mat3::zeros()),
        (0.1, Vec3::new(0.08, -0.02, 0.0), Mat3::zeros()),
    ]);
    let hand = m.link_inertial(2);
    assert!((hand.mass - mass).abs() < 1e-15);
    assert!((hand.com - com).norm() < 1e-15);
    assert!((hand.inertia - inertia).abs().max() < 1e-15);
    // the pedestal's mass rides on the fixed base and does not count
    assert!((m.total_mass() - (2.0 + 1.5 + 0.6)).abs() < 1e-12);
    // visuals: pedestal on the base with the named material's colour
    assert_eq!(m.base_visuals().len(), 1);
    assert_eq!(m.base_visuals()[0].color, Some([0.5, 0.5, 0.5]));
    assert_eq!(
        m.base_visuals()[0].origin.translation,
        Vec3::new(0.0, 0.0, 0.5)
    );
    use kinodyn::geometry::Shape;
    let upper = &m.links()[0].visuals;
    assert_eq!(upper.len(), 2);
    assert_eq!(upper[0].color, Some([1.0, 0.5, 0.0]));
    let elbow_stl = fixture("pkg/meshes/elbow.stl");
    assert_eq!(
        upper[1].shape,
        Shape::Mesh {
            path: elbow_stl.display().to_string(),
            scale: 0.001
        }
    );
    assert!(matches!(m.links()[1].visuals[0].shape, Shape::Sphere { radius } if radius == 0.04));
    assert_eq!(m.links()[1].visuals.len(), 1, "non-uniform scale skipped");
    match &m.links()[2].visuals[0].shape {
        Shape::Mesh { path, scale } => {
            assert_eq!(Path::new(path), fixture("meshes/hand.stl"));
            assert!(Path::new(path).is_absolute() && *scale == 1.0);
        }
        other => panic!("{other:?}"),
    }
    // warnings: the .dae replaced, the non-uniform scale skipped
    assert_eq!(imp.warnings.len(), 2, "{:?}", imp.warnings);
    assert!(
        imp.warnings[0].contains("elbow.dae\" is not STL; the collision mesh"),
        "{:?}",
        imp.warnings
    );
    assert!(
        imp.warnings[1].contains("scale 1 2 1"),
        "{:?}",
        imp.warnings
    );
    // meshes load for the viewer
    kinodyn::visuals::link_meshes(m, None).unwrap();
    // the same robot written and read back
    let mut r = support::rng(9);
    round_trip(m, &mut r, "fixture");
}

#[test]
fn fixture_chain_options_and_mimic_on_the_chain() {
    let path = fixture("branched.urdf");
    // every moving joint: the mimic finger follows finger1 and adds no
    // coordinate of its own
    let all = read_urdf(&path, &fixture_opts(None)).unwrap().model;
    assert_eq!((all.n_joints(), all.nq(), all.nv()), (5, 4, 4));
    let f2 = &all.joints()[4];
    assert_eq!(f2.name, "finger2_joint");
    let mimic = f2.mimic.unwrap();
    assert_eq!(all.joints()[mimic.joint].name, "finger1_joint");
    assert_eq!((mimic.multiplier, mimic.offset), (1.0, 0.0));
    assert_eq!(all.idx_v(4), all.idx_v(3));
    // tip at finger1: finger2 is locked
    let m = read_urdf(&path, &fixture_opts(Some("finger1")))
        .unwrap()
        .model;
    assert_eq!(m.joint_names(), "shoulder, elbow, wrist, finger1_joint");
    assert_eq!(m.tool_link(), 3);
    // base at upper: the pedestal is dropped, upper is the world
    let opts = UrdfOptions {
        base_link: Some("upper".into()),
        ..fixture_opts(Some("hand"))
    };
    let imp = read_urdf(&path, &opts).unwrap();
    assert_eq!(imp.model.joint_names(), "elbow, wrist");
    assert_eq!(
        imp.model.joints()[0].t_parent_joint.translation,
        Vec3::new(0.4, 0.0, 0.0)
    );
    assert!(
        imp.warnings
            .iter()
            .any(|w| w.contains("2 link(s) above or beside it are dropped"))
    );
    // unknown names, tip not below base
    let e = read_urdf(&path, &fixture_opts(Some("flang")))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("tip link \"flang\"") && e.contains("did you mean \"flange\"?"),
        "{e}"
    );
    let opts = UrdfOptions {
        base_link: Some("fore".into()),
        ..fixture_opts(Some("upper"))
    };
    let e = read_urdf(&path, &opts).unwrap_err().to_string();
    assert_eq!(
        e,
        format!(
            "tip link \"upper\" is not below base link \"fore\" in {}",
            path.display()
        )
    );
    // unknown package
    let e = read_urdf(
        &path,
        &UrdfOptions {
            tip_link: Some("flange".into()),
            ..Default::default()
        },
    )
    .unwrap_err();
    assert!(matches!(e, Error::InvalidArgument(_)));
    let e = e.to_string();
    assert!(
        e.contains("unknown package \"testpkg\"") && e.contains("--package-path testpkg=DIR"),
        "{e}"
    );
}

#[test]
fn default_tool_follows_single_fixed_children() {
    let text = r#"<robot name="t">
  <link name="a"/><link name="b"/><link name="c"/><link name="d"/><link name="e1"/><link name="e2"/>
  <joint name="j" type="continuous"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/></joint>
  <joint name="f1" type="fixed"><origin xyz="1 0 0"/><parent link="b"/><child link="c"/></joint>
  <joint name="f2" type="fixed"><origin xyz="0 1 0"/><parent link="c"/><child link="d"/></joint>
  <joint name="g1" type="fixed"><parent link="d"/><child link="e1"/></joint>
  <joint name="g2" type="fixed"><parent link="d"/><child link="e2"/></joint>
</robot>"#;
    let m = import(text);
    assert_eq!(m.tool_link(), 0);
    assert_eq!(
        m.t_flange_tool().translation,
        Vec3::new(1.0, 1.0, 0.0),
        "stops at d, a branch"
    );
    assert_eq!(m.gravity(), Vec3::new(0.0, 0.0, -9.81));
    // the extension element wins
    let m = import(&text.replace(
        "<link name=\"a\"/>",
        "<kinodyn tool=\"c\" gravity=\"0 0 -1\"/><link name=\"a\"/>",
    ));
    assert_eq!(m.t_flange_tool().translation, Vec3::new(1.0, 0.0, 0.0));
    assert_eq!(m.gravity(), Vec3::new(0.0, 0.0, -1.0));
    // with_tool_frame picks links and frames
    let t = m.with_tool_frame("e2").unwrap();
    assert_eq!(t.t_flange_tool().translation, Vec3::new(1.0, 1.0, 0.0));
    let t = m.with_tool_frame("b").unwrap();
    assert_eq!(*t.t_flange_tool(), Se3::identity());
    let e = m.with_tool_frame("a").unwrap_err().to_string();
    assert!(e.contains("fixed to the base"), "{e}");
    let e = m.with_tool_frame("e3").unwrap_err();
    assert!(matches!(e, Error::InvalidArgument(_)));
    assert!(e.to_string().contains("did you mean \"e1\"?"), "{e}");
}

/// The error text of a malformed URDF.
fn bad(text: &str) -> String {
    parse_urdf_str(text, None, &UrdfOptions::default())
        .map(|_| ())
        .unwrap_err()
        .to_string()
}

fn robot(body: &str) -> String {
    format!("<robot name=\"r\">\n{body}\n</robot>")
}

const ARM: &str = r#"<link name="a"/>
<link name="b"/>
<joint name="j" type="revolute"><parent link="a"/><child link="b"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>"#;

#[test]
fn non_physical_urdf_inertias_are_kept_with_a_warning_naming_the_link() {
    for (inertia, want) in [
        (
            "ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"-1\" iyz=\"0\" izz=\"1\"",
            "<urdf>: link \"b\" (line 3): inertia is not positive semi-definite",
        ),
        (
            "ixx=\"3\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"",
            "<urdf>: link \"b\" (line 3): inertia breaks the triangle inequality",
        ),
    ] {
        let text = robot(&format!(
            "<link name=\"a\"/>\n<link name=\"b\"><inertial><mass value=\"1\"/><inertia {inertia}/></inertial></link>\n{}",
            &ARM[30..]
        ));
        let imp = parse_urdf_str(&text, None, &UrdfOptions::default()).unwrap();
        assert!(
            imp.warnings
                .iter()
                .any(|w| w.contains(want) && w.contains("kept as given")),
            "{:?}",
            imp.warnings
        );
        // computed with as given: M is the inertia about the axis
        let mut d = Data::new(&imp.model);
        let m = kinodyn::dynamics::crba(&imp.model, &mut d, &[0.0])[(0, 0)];
        assert!(m.is_finite());
    }
}

#[test]
fn malformed_urdf_errors_name_element_and_line() {
    let cases: Vec<(String, &str)> = vec![
        (
            "<robot name=\"r\"><link name=\"a\"></robot>".into(),
            "<urdf>:1: not a valid XML document",
        ),
        (
            "<model name=\"r\"/>".into(),
            "<urdf>:1: the root element is <model>, but a URDF file has <robot>",
        ),
        (
            robot("<link/>"),
            "<urdf>:2: <link>: missing attribute \"name\"",
        ),
        (
            robot("<link name=\"a\"/>\n<link name=\"a\"/>"),
            "<urdf>:3: <link name=\"a\">: the name is used by an earlier link (line 2)",
        ),
        (
            robot(&format!(
                "{ARM}\n<link name=\"c\"/><joint name=\"j\" type=\"fixed\"><parent link=\"b\"/><child link=\"c\"/></joint>"
            )),
            "<urdf>:5: <joint name=\"j\">: the name is used by an earlier joint (line 4)",
        ),
        (
            robot(
                "<link name=\"a\"/><link name=\"b\"/>\n<joint name=\"j\" type=\"fixed\"><child link=\"b\"/></joint>",
            ),
            "<urdf>:3: joint \"j\": missing <parent link=\"...\">",
        ),
        (
            robot(
                "<link name=\"arm\"/><link name=\"b\"/>\n<joint name=\"j\" type=\"fixed\"><parent link=\"arn\"/><child link=\"b\"/></joint>",
            ),
            "<urdf>:3: joint \"j\": <parent link=\"arn\">: no link is called \"arn\"; did you mean \"arm\"?",
        ),
        (
            robot(&format!(
                "{ARM}\n<link name=\"c\"/>\n<joint name=\"k\" type=\"fixed\"><parent link=\"c\"/><child link=\"b\"/></joint>"
            )),
            "<urdf>:6: link \"b\" has two parent joints: \"j\" (line 4) and \"k\" (line 6)",
        ),
        (
            robot(
                "<link name=\"a\"/>\n<link name=\"b\"/>\n<joint name=\"j\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>\n<joint name=\"k\" type=\"fixed\"><parent link=\"b\"/><child link=\"a\"/></joint>",
            ),
            "<urdf>:1: the joints form a cycle: every link has a parent joint, so there is no root link",
        ),
        (
            robot(&format!(
                "{ARM}\n<link name=\"c\"/><link name=\"d\"/>\n<joint name=\"k\" type=\"fixed\"><parent link=\"c\"/><child link=\"d\"/></joint>\n<joint name=\"l\" type=\"fixed\"><parent link=\"d\"/><child link=\"c\"/></joint>"
            )),
            "<urdf>:7: the joints form a cycle through link \"c\" (line 5) and joint \"l\"",
        ),
        (
            robot(&format!("{ARM}\n<link name=\"c\"/>")),
            "<urdf>:1: no unique root link: \"a\" (line 2), \"c\" (line 5) have no parent joint",
        ),
        (
            robot(
                "<link name=\"a\"/><link name=\"b\"/>\n<joint name=\"j\" type=\"ball\"><parent link=\"a\"/><child link=\"b\"/></joint>",
            ),
            "<urdf>:3: joint \"j\": unknown type \"ball\" (valid types: revolute, continuous, prismatic, fixed, floating, planar)",
        ),
        (
            robot(
                "<link name=\"a\"/><link name=\"b\"/>\n<joint name=\"j\" type=\"fixed\">\n<origin xyz=\"1 2 x\"/><parent link=\"a\"/><child link=\"b\"/></joint>",
            ),
            "<urdf>:4: joint \"j\": <origin xyz=\"1 2 x\">: \"x\" is not a number",
        ),
        (
            robot(
                "<link name=\"a\"/><link name=\"b\"/>\n<joint name=\"j\" type=\"fixed\">\n<origin xyz=\"1 2\"/><parent link=\"a\"/><child link=\"b\"/></joint>",
            ),
            "<urdf>:4: joint \"j\": <origin xyz=\"1 2\">: expected 3 numbers, found 2",
        ),
        (
            robot(
                "<link name=\"a\"/><link name=\"b\"/>\n<joint name=\"j\" type=\"fixed\">\n<origin rpy=\"0 NaN 0\"/><parent link=\"a\"/><child link=\"b\"/></joint>",
            ),
            "<urdf>:4: joint \"j\": <origin rpy=\"0 NaN 0\">: \"NaN\" is not a finite number",
        ),
        (
            robot(
                "<link name=\"a\"/><link name=\"b\"/>\n<joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/>\n<axis xyz=\"0 0 0\"/></joint>",
            ),
            "<urdf>:4: joint \"j\": <axis xyz=\"0 0 0\">: the axis must not be zero",
        ),
        (
            robot(
                "<link name=\"a\"/><link name=\"b\"/>\n<joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/>\n<limit lower=\"1\" upper=\"-1\"/></joint>",
            ),
            "<urdf>:4: joint \"j\": <limit lower=\"1\" upper=\"-1\">: lower is above upper",
        ),
        (
            robot(&format!(
                "<link name=\"a\"/><link name=\"b\">\n<inertial><mass value=\"-1\"/></inertial></link>\n{}",
                &ARM[30..]
            )),
            "<urdf>:3: link \"b\": <mass value=\"-1\">: a mass cannot be negative",
        ),
        (
            robot(&format!(
                "<link name=\"a\"/><link name=\"b\">\n<inertial><mass value=\"0\"/><inertia ixx=\"1\" ixy=\"0\" ixz=\"0\" iyy=\"1\" iyz=\"0\" izz=\"1\"/></inertial></link>\n{}",
                &ARM[30..]
            )),
            "<urdf>:3: link \"b\": <mass value=\"0\"> with a non-zero inertia",
        ),
        (
            robot(
                "<link name=\"a\"/><link name=\"b\"/>\n<joint name=\"j\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>",
            ),
            "<urdf>: no moving joint between base link \"a\" and the leaves",
        ),
    ];
    for (text, want) in cases {
        let got = bad(&text);
        assert!(
            got.starts_with(want),
            "expected `{want}`\n     got `{got}`\n---\n{text}"
        );
    }
}

#[test]
fn rpy_export_is_robust_at_gimbal_lock() {
    // poses at and near pitch = +-90 deg survive the round trip
    let mut r = support::rng(3);
    for pitch in [
        std::f64::consts::FRAC_PI_2,
        -std::f64::consts::FRAC_PI_2,
        std::f64::consts::FRAC_PI_2 - 1e-9,
        -std::f64::consts::FRAC_PI_2 + 1e-7,
    ] {
        let mut m = support::random_tree_robot(&mut r, 3);
        let mut parts = m.parts().clone();
        let rot = kinodyn::Rpy {
            roll: 0.3,
            pitch,
            yaw: -1.2,
        }
        .to_rotation();
        for j in &mut parts.joints {
            j.t_parent_joint = Se3::new(rot, j.t_parent_joint.translation);
        }
        parts.t_flange_tool = Se3::new(rot.transpose(), Vec3::new(0.1, 0.0, 0.0));
        m = Model::from_parts(parts).unwrap();
        round_trip(&m, &mut r, &format!("pitch {pitch}"));
    }
}

#[test]
fn write_urdf_file_refuses_to_overwrite_and_load_robot_reads_it() {
    let dir = std::env::temp_dir().join(format!("kinodyn-urdf-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("scara.urdf");
    let _ = std::fs::remove_file(&path);
    let m = support::scara();
    kinodyn::io::write_urdf_file(&m, &path, false).unwrap();
    assert!(kinodyn::io::write_urdf_file(&m, &path, false).is_err());
    kinodyn::io::write_urdf_file(&m, &path, true).unwrap();
    let spec = path.display().to_string();
    let back = kinodyn::library::load_robot(&spec).unwrap();
    assert_eq!(back.dof(), 4);
    let (_, warnings) = kinodyn::library::load_robot_with(
        &fixture("branched.urdf").display().to_string(),
        &kinodyn::library::LoadOptions {
            urdf: fixture_opts(Some("flange")),
        },
    )
    .unwrap();
    assert_eq!(warnings.len(), 2);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn every_builtin_round_trips_through_urdf() {
    let mut r = support::rng(11);
    for b in kinodyn::library::BUILTINS {
        let m = kinodyn::library::builtin(b.name).unwrap();
        round_trip(&m, &mut r, b.name);
    }
}

#[test]
fn models_scara_urdf_is_the_export_of_the_builtin() {
    // `kinodyn convert scara models/scara.urdf` wrote it; the --help examples use it
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/scara.urdf");
    let text = std::fs::read_to_string(&path).unwrap();
    assert_eq!(
        text,
        model_to_urdf(&kinodyn::library::scara()).unwrap(),
        "regenerate with `kinodyn convert scara models/scara.urdf --force`"
    );
    let back = read_urdf(&path, &UrdfOptions::default()).unwrap();
    assert!(back.warnings.is_empty(), "{:?}", back.warnings);
    assert_eq!(back.model.dof(), 4);
}

/// A URDF read from a file must have its STL meshes: the error names the
/// element's line, the file name as written and the path looked for.
#[test]
fn missing_mesh_file_is_an_error() {
    let dir = std::env::temp_dir().join(format!("kinodyn-urdf-mesh-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text = r#"<robot name="r">
  <link name="base"/>
  <link name="l1">
    <visual>
      <geometry><mesh filename="meshes/l1.stl"/></geometry>
    </visual>
  </link>
  <joint name="j1" type="continuous">
    <parent link="base"/>
    <child link="l1"/>
  </joint>
</robot>
"#;
    let path = dir.join("r.urdf");
    std::fs::write(&path, text).unwrap();
    let e = read_urdf(&path, &UrdfOptions::default())
        .unwrap_err()
        .to_string();
    assert_eq!(
        e,
        format!(
            "{}:5: link \"l1\": mesh \"meshes/l1.stl\": no such file: {} (relative mesh paths start at the URDF file's folder)",
            path.display(),
            dir.join("meshes/l1.stl").display()
        )
    );
    // parsed from a string there is no folder to look in: kept as written
    let imp = parse_urdf_str(text, None, &UrdfOptions::default()).unwrap();
    assert_eq!(imp.model.links()[0].visuals.len(), 1);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn an_inertial_origins_rpy_turns_the_tensor_not_the_centre_of_mass() {
    // as tiago_pro's head_2_link: the inertia frame turned a quarter about x
    let m = import(
        r#"<robot name="r">
  <link name="base"/>
  <link name="head">
    <inertial>
      <origin xyz="0.01 0.2 -0.03" rpy="1.5707963267948966 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.1" iyy="0.2" izz="0.3" ixy="0.01" ixz="0.02" iyz="0.03"/>
    </inertial>
  </link>
  <joint name="j" type="revolute">
    <parent link="base"/><child link="head"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/>
  </joint>
</robot>"#,
    );
    let b = m.link_inertial(0);
    assert_eq!(b.com, kinodyn::math::Vec3::new(0.01, 0.2, -0.03));
    let r = kinodyn::Rpy {
        roll: std::f64::consts::FRAC_PI_2,
        pitch: 0.0,
        yaw: 0.0,
    }
    .to_rotation();
    let i = kinodyn::math::Mat3::new(0.1, 0.01, 0.02, 0.01, 0.2, 0.03, 0.02, 0.03, 0.3);
    assert!(
        (b.inertia - r * i * r.transpose()).abs().max() < 1e-15,
        "{}",
        b.inertia
    );
}
