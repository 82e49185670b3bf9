//! Shared test helpers: seeded random D-H robots and states.
#![allow(dead_code)]

use kinodyn::math::{Mat3, Vec3};
use kinodyn::model::dh::{DhConvention, DhExtras, DhRow, DhTable};
use kinodyn::{Inertial, JointKind, Limits, Model};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

/// A seeded RNG.
pub fn rng(seed: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed)
}

/// A random physically valid inertial (principal moments of a box, rotated).
pub fn random_inertial(rng: &mut impl Rng) -> Inertial {
    let m = rng.random_range(0.1..5.0);
    let (a, b, c): (f64, f64, f64) = (
        rng.random_range(0.02..0.5),
        rng.random_range(0.02..0.5),
        rng.random_range(0.02..0.5),
    );
    let d = Vec3::new(b * b + c * c, a * a + c * c, a * a + b * b) * (m / 12.0);
    let axis = Vec3::new(
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
    )
    .normalize();
    let r = kinodyn::spatial::rotation_about(&axis, rng.random_range(-PI..PI));
    Inertial {
        mass: m,
        com: Vec3::new(
            rng.random_range(-0.3..0.3),
            rng.random_range(-0.3..0.3),
            rng.random_range(-0.3..0.3),
        ),
        inertia: r * Mat3::from_diagonal(&d) * r.transpose(),
    }
}

/// The D-H table of a random n-joint robot: random types, lengths, twists
/// (some at exact multiples of 90 deg), flips and offsets.
pub fn random_dh_table(rng: &mut impl Rng, n: usize, convention: DhConvention) -> DhTable {
    let rows = (0..n)
        .map(|i| {
            let kind = if rng.random_bool(0.3) {
                JointKind::Prismatic
            } else {
                JointKind::Revolute
            };
            let alpha = if rng.random_bool(0.4) {
                [0.0, PI / 2.0, -PI / 2.0, PI][rng.random_range(0..4)]
            } else {
                rng.random_range(-PI..PI)
            };
            DhRow {
                joint_name: format!("q{}", i + 1),
                link_name: format!("link{}", i + 1),
                kind,
                a: if rng.random_bool(0.3) {
                    0.0
                } else {
                    rng.random_range(-0.6..0.6)
                },
                alpha,
                d: rng.random_range(-0.4..0.4),
                theta: rng.random_range(-PI..PI),
                flip: rng.random_bool(0.3),
                limits: Limits::default(),
                inertial: Some(random_inertial(rng)),
                drive: kinodyn::Drive::default(),
                visuals: random_visuals(rng),
            }
        })
        .collect();
    DhTable { convention, rows }
}

/// A random n-joint D-H robot with random gravity, base and tool transforms.
pub fn random_dh_robot(rng: &mut impl Rng, n: usize, convention: DhConvention) -> Model {
    let table = random_dh_table(rng, n, convention);
    let extras = DhExtras {
        name: format!("random{n}"),
        gravity: Vec3::new(
            rng.random_range(-10.0..10.0),
            rng.random_range(-10.0..10.0),
            rng.random_range(-10.0..10.0),
        ),
        t_world_base: random_pose(rng),
        t_flange_tool: random_pose(rng),
        ..DhExtras::default()
    };
    table.to_model(extras).expect("random robots are valid")
}

/// A random pose.
pub fn random_pose(rng: &mut impl Rng) -> kinodyn::Se3 {
    let axis = Vec3::new(
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
    )
    .normalize();
    kinodyn::Se3::new(
        kinodyn::spatial::rotation_about(&axis, rng.random_range(-PI..PI)),
        Vec3::new(
            rng.random_range(-0.5..0.5),
            rng.random_range(-0.5..0.5),
            rng.random_range(-0.5..0.5),
        ),
    )
}

/// A random joint vector: angles in (-pi, pi), lengths in (-0.5, 0.5) m.
pub fn random_q(rng: &mut impl Rng, model: &Model) -> Vec<f64> {
    model
        .joints()
        .iter()
        .map(|j| match j.kind {
            JointKind::Prismatic => rng.random_range(-0.5..0.5),
            _ => rng.random_range(-PI..PI),
        })
        .collect()
}

/// The built-in SCARA.
pub fn scara() -> Model {
    kinodyn::library::scara()
}

/// Random limits for a joint of `kind` (each part present or not).
pub fn random_limits(rng: &mut impl Rng, kind: JointKind) -> Limits {
    let scale = if kind == JointKind::Revolute { PI } else { 0.5 };
    let position = rng.random_bool(0.6).then(|| {
        let a = rng.random_range(-1.0..0.0) * scale;
        (a, a + rng.random_range(0.0..2.0) * scale)
    });
    Limits {
        position,
        velocity: rng.random_bool(0.5).then(|| rng.random_range(0.1..10.0)),
        effort: rng.random_bool(0.5).then(|| rng.random_range(0.1..100.0)),
    }
}

/// A random unit vector.
pub fn random_unit(rng: &mut impl Rng) -> Vec3 {
    Vec3::new(
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
    )
    .normalize()
}

/// A random task space: some positions (possibly renamed) and an angle.
pub fn random_task_space(rng: &mut impl Rng) -> kinodyn::model::TaskSpace {
    use kinodyn::model::{TaskCoord, TaskEntry, TaskSpace};
    let mut coords = Vec::new();
    for (k, name) in ["x", "y", "z"].iter().enumerate() {
        if rng.random_bool(0.7) {
            let name = if rng.random_bool(0.2) {
                format!("p {name}")
            } else {
                name.to_string()
            };
            coords.push(TaskEntry {
                name,
                coord: TaskCoord::Position(k),
            });
        }
    }
    let axis = random_unit(rng);
    let reference = axis.cross(&random_unit(rng)).normalize();
    coords.insert(
        rng.random_range(0..=coords.len()),
        TaskEntry {
            name: "phi".into(),
            coord: TaskCoord::Angle {
                axis,
                reference,
                tool_axis: random_unit(rng),
            },
        },
    );
    TaskSpace { coords }
}

/// A random pose with a "nice" rotation (multiples of 90 deg, rpy-exact) or none.
pub fn random_nice_pose(rng: &mut impl Rng) -> kinodyn::Se3 {
    let q = [0.0, PI / 2.0, -PI / 2.0, PI];
    let rpy = kinodyn::Rpy {
        roll: q[rng.random_range(0..4)],
        pitch: q[rng.random_range(0..3)],
        yaw: q[rng.random_range(0..4)],
    };
    let mm = |rng: &mut dyn rand::RngCore| f64::from(rng.random_range(-500i32..500)) / 1000.0;
    kinodyn::Se3::new(rpy.to_rotation(), Vec3::new(mm(rng), mm(rng), mm(rng)))
}

/// A random D-H robot with limits, some link-frame inertias missing, random
/// description, base, tool and task space.
pub fn random_full_dh_robot(rng: &mut impl Rng, n: usize, convention: DhConvention) -> Model {
    let mut table = random_dh_table(rng, n, convention);
    for r in &mut table.rows {
        r.limits = random_limits(rng, r.kind);
        if rng.random_bool(0.2) {
            r.inertial = None;
        }
        if rng.random_bool(0.3) {
            r.a = f64::from(rng.random_range(-600i32..600)) / 1000.0;
        }
        r.drive = random_drive(rng);
    }
    let pose = |rng: &mut ChaCha8Rng| match rng.random_range(0..3) {
        0 => kinodyn::Se3::identity(),
        1 => random_nice_pose(rng),
        _ => random_pose(rng),
    };
    let mut r = ChaCha8Rng::seed_from_u64(rng.random());
    let extras = DhExtras {
        name: format!("random dh {n}"),
        description: "a \"random\" robot\nsecond line".into(),
        source: if r.random_bool(0.5) {
            "tests/support.rs".into()
        } else {
            String::new()
        },
        gravity: Vec3::new(
            r.random_range(-10.0..10.0),
            r.random_range(-10.0..10.0),
            r.random_range(-10.0..10.0),
        ),
        t_world_base: pose(&mut r),
        t_flange_tool: pose(&mut r),
        task: r.random_bool(0.5).then(|| random_task_space(&mut r)),
        payload: r.random_bool(0.3).then(|| random_payload(&mut r)),
        frames: random_frames(&mut r, n),
        base_visuals: if r.random_bool(0.5) {
            random_visuals(&mut r)
        } else {
            Vec::new()
        },
    };
    table.to_model(extras).expect("random robots are valid")
}

/// A random general-form tree model: branches, arbitrary unit axes, random
/// placements and link frames, flips, offsets, limits, inertias.
pub fn random_tree_robot(rng: &mut impl Rng, n: usize) -> Model {
    use kinodyn::{Joint, Link, ModelParts};
    let mut joints = Vec::new();
    let mut links = Vec::new();
    for i in 0..n {
        let kind = if rng.random_bool(0.3) {
            JointKind::Prismatic
        } else {
            JointKind::Revolute
        };
        let parent = if i == 0 || rng.random_bool(0.15) {
            None
        } else {
            Some(rng.random_range(0..i))
        };
        let axis = match rng.random_range(0..4) {
            0 => Vec3::z(),
            1 => -Vec3::y(),
            _ => random_unit(rng),
        };
        let t_parent_joint = match rng.random_range(0..3) {
            0 => kinodyn::Se3::identity(),
            1 => random_nice_pose(rng),
            _ => random_pose(rng),
        };
        let t_joint_link = if rng.random_bool(0.5) {
            kinodyn::Se3::identity()
        } else {
            random_pose(rng)
        };
        joints.push(Joint {
            name: format!("j{}", i + 1),
            kind,
            parent,
            t_parent_joint,
            axis,
            flip: rng.random_bool(0.3),
            offset: if rng.random_bool(0.5) {
                0.0
            } else {
                rng.random_range(-1.0..1.0)
            },
            limits: random_limits(rng, kind),
            drive: random_drive(rng),
            mimic: None,
        });
        links.push(Link {
            name: format!("link-{}", i + 1),
            t_joint_link,
            inertial: rng.random_bool(0.8).then(|| random_inertial(rng)),
            visuals: random_visuals(rng),
        });
    }
    let parts = ModelParts {
        name: format!("tree{n}"),
        description: String::new(),
        source: String::new(),
        joints,
        links,
        gravity: Vec3::new(0.0, 0.0, -9.81),
        t_world_base: random_pose(rng),
        t_flange_tool: random_nice_pose(rng),
        tool_link: rng.random_range(0..n),
        payload: rng.random_bool(0.3).then(|| random_payload(rng)),
        task: rng.random_bool(0.5).then(|| random_task_space(rng)),
        frames: random_frames(rng, n),
        base_visuals: if rng.random_bool(0.5) {
            random_visuals(rng)
        } else {
            Vec::new()
        },
    };
    Model::from_parts(parts).expect("random tree robots are valid")
}

/// A drive: ideal half of the time, else random rotor inertia, gear and friction.
pub fn random_drive(rng: &mut impl Rng) -> kinodyn::Drive {
    if rng.random_bool(0.5) {
        return kinodyn::Drive::default();
    }
    kinodyn::Drive {
        rotor_inertia: rng.random_range(0.0..1e-4),
        gear_ratio: rng.random_range(1.0..120.0),
        viscous: rng.random_range(0.0..2.0),
        coulomb: rng.random_range(0.0..1.0),
    }
}

/// A payload: a point mass or a small rigid body, in the tool frame.
pub fn random_payload(rng: &mut impl Rng) -> Inertial {
    if rng.random_bool(0.5) {
        Inertial::point_mass(
            rng.random_range(0.1..2.0),
            Vec3::new(0.0, 0.0, rng.random_range(0.0..0.1)),
        )
    } else {
        random_inertial(rng)
    }
}

/// 0 to 3 random visuals of every kind, some with origins and colours.
pub fn random_visuals(rng: &mut impl Rng) -> Vec<kinodyn::geometry::Visual> {
    use kinodyn::geometry::{Shape, Visual};
    let n = rng.random_range(0..4);
    (0..n)
        .map(|_| {
            let shape = match rng.random_range(0..4) {
                0 => Shape::Box {
                    size: Vec3::new(
                        rng.random_range(0.01..0.5),
                        rng.random_range(0.01..0.5),
                        rng.random_range(0.01..0.5),
                    ),
                },
                1 => Shape::Cylinder {
                    radius: rng.random_range(0.01..0.2),
                    length: if rng.random_bool(0.5) {
                        0.25
                    } else {
                        rng.random_range(0.01..1.0)
                    },
                },
                2 => Shape::Sphere {
                    radius: rng.random_range(0.01..0.2),
                },
                _ => Shape::Mesh {
                    path: format!("meshes/part \"{}\".stl", rng.random_range(0..100)),
                    scale: if rng.random_bool(0.5) {
                        0.001
                    } else {
                        rng.random_range(0.1..2.0)
                    },
                },
            };
            Visual {
                shape,
                origin: if rng.random_bool(0.3) {
                    kinodyn::Se3::identity()
                } else {
                    random_pose(rng)
                },
                color: rng.random_bool(0.5).then(|| {
                    [
                        rng.random_range(0.0..=1.0f32),
                        rng.random_range(0.0..=1.0f32),
                        0.25,
                    ]
                }),
            }
        })
        .collect()
}

/// 0 to 3 named frames on random links of an `n`-link model or on the base,
/// some at identity, some at "nice" poses, some at random ones.
pub fn random_frames(rng: &mut impl Rng, n: usize) -> Vec<kinodyn::model::Frame> {
    let count = rng.random_range(0..4);
    (0..count)
        .map(|k| kinodyn::model::Frame {
            name: format!("frame {k} <&\"'>"),
            link: if rng.random_bool(0.25) {
                None
            } else {
                Some(rng.random_range(0..n))
            },
            t_link_frame: match rng.random_range(0..3) {
                0 => kinodyn::Se3::identity(),
                1 => random_nice_pose(rng),
                _ => random_pose(rng),
            },
        })
        .collect()
}

/// A random joint type for [`random_mixed_robot`]: every type the joint
/// model has, one-coordinate ones more often.
pub fn random_joint_kind(rng: &mut impl Rng) -> JointKind {
    match rng.random_range(0..12) {
        0..=2 => JointKind::Revolute,
        3 | 4 => JointKind::Prismatic,
        5 => JointKind::Helical {
            pitch: rng.random_range(-0.3..0.3),
        },
        6 => JointKind::Universal {
            axis2: random_unit(rng),
        },
        7 | 8 => JointKind::Spherical,
        9 => JointKind::Planar,
        10 => JointKind::Translation,
        _ => JointKind::FreeFlyer,
    }
}

/// A random tree of `n` joints mixing every joint type (with `root` as the
/// first joint's type when given, e.g. a free-flyer for a floating base),
/// branches, mimic joints (with `mimic`), random placements, link frames,
/// inertias, flips, offsets and, with `drives`, drives on the
/// one-coordinate joints.
pub fn random_mixed_robot(
    rng: &mut impl Rng,
    n: usize,
    root: Option<JointKind>,
    mimic: bool,
    drives: bool,
) -> Model {
    random_robot_of(
        rng,
        n,
        |rng, i| match (i, root) {
            (0, Some(k)) => k,
            _ => random_joint_kind(rng),
        },
        mimic,
        drives,
    )
}

/// A random tree of `n` revolute, prismatic and helical joints (the
/// one-coordinate joints whose axis is fixed in the parent), with drives.
pub fn random_screw_robot(rng: &mut impl Rng, n: usize) -> Model {
    random_robot_of(
        rng,
        n,
        |rng, _| match rng.random_range(0..3) {
            0 => JointKind::Revolute,
            1 => JointKind::Prismatic,
            _ => JointKind::Helical {
                pitch: rng.random_range(-0.3..0.3),
            },
        },
        false,
        true,
    )
}

/// [`random_mixed_robot`] with joint i of type `kind(rng, i)`.
pub fn random_robot_of<R: Rng>(
    rng: &mut R,
    n: usize,
    mut kind_of: impl FnMut(&mut R, usize) -> JointKind,
    mimic: bool,
    drives: bool,
) -> Model {
    use kinodyn::model::{Link, Mimic, ModelParts};
    use kinodyn::{Joint, Se3};
    let mut joints: Vec<Joint> = Vec::new();
    let mut links = Vec::new();
    for i in 0..n {
        let kind = kind_of(rng, i);
        let parent = if i == 0 {
            None
        } else if rng.random_bool(0.6) {
            Some(i - 1)
        } else {
            Some(rng.random_range(0..i))
        };
        let scalar = kind.is_scalar();
        let follows: Vec<usize> = (0..i)
            .filter(|&k| joints[k].kind.is_scalar() && joints[k].mimic.is_none())
            .collect();
        let mimic =
            (mimic && scalar && !follows.is_empty() && rng.random_bool(0.3)).then(|| Mimic {
                joint: follows[rng.random_range(0..follows.len())],
                multiplier: rng.random_range(-2.0..2.0),
                offset: rng.random_range(-0.5..0.5),
            });
        joints.push(Joint {
            name: format!("j{}", i + 1),
            kind,
            parent,
            t_parent_joint: if rng.random_bool(0.2) {
                Se3::identity()
            } else {
                random_pose(rng)
            },
            axis: random_unit(rng),
            flip: scalar && rng.random_bool(0.3),
            offset: if scalar && rng.random_bool(0.5) {
                rng.random_range(-1.0..1.0)
            } else {
                0.0
            },
            limits: Limits::default(),
            drive: if scalar && drives {
                random_drive(rng)
            } else {
                kinodyn::Drive::default()
            },
            mimic,
        });
        links.push(Link {
            name: format!("l{}", i + 1),
            t_joint_link: if rng.random_bool(0.5) {
                Se3::identity()
            } else {
                random_pose(rng)
            },
            inertial: Some(random_inertial(rng)),
            visuals: Vec::new(),
        });
    }
    let tool_link = n - 1;
    Model::from_parts(ModelParts {
        name: "mixed".into(),
        description: String::new(),
        source: String::new(),
        joints,
        links,
        gravity: Vec3::new(0.3, -0.2, -9.81),
        t_world_base: random_pose(rng),
        t_flange_tool: random_pose(rng),
        tool_link,
        task: None,
        payload: None,
        frames: Vec::new(),
        base_visuals: Vec::new(),
    })
    .expect("random mixed robots are valid")
}

/// `|a - b| <= tol * max(1, max |b|)` entry by entry, else a panic naming `what`.
pub fn close(a: &[f64], b: &[f64], tol: f64, what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: lengths");
    let scale = b.iter().fold(1.0f64, |m, x| m.max(x.abs()));
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (x - y).abs() <= tol * scale,
            "{what}[{k}]: {x} vs {y} (tolerance {tol} x {scale})\n{a:?}\n{b:?}"
        );
    }
}
