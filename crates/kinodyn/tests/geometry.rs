//! Geometry: tessellation, STL, mass properties against closed forms, default shapes.

use kinodyn::geometry::{
    MassProperties, Shape, TriMesh, check_closed, mass_properties, read_stl, stl_binary_bytes,
    tessellate,
};
use kinodyn::math::{Mat3, Vec3};
use kinodyn::spatial::rotation_about;
use kinodyn::visuals::{default_visuals, link_meshes};
use kinodyn::{Error, Se3};
use std::f64::consts::PI;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

fn close_mat(a: &Mat3, b: &Mat3, tol: f64) {
    let scale = b.abs().max();
    assert!((a - b).abs().max() <= tol * scale, "{a} vs {b}");
}

fn diag(v: [f64; 3]) -> Mat3 {
    Mat3::from_diagonal(&Vec3::from(v))
}

#[test]
fn box_matches_closed_form() {
    let (x, y, z, rho) = (0.3, 0.2, 0.1, 2700.0);
    let m = tessellate(
        &Shape::Box {
            size: Vec3::new(x, y, z),
        },
        3,
    )
    .unwrap();
    let p = mass_properties(&m, rho).unwrap();
    let mass = rho * x * y * z;
    assert!(rel(p.volume, x * y * z) < 1e-12);
    assert!(rel(p.mass, mass) < 1e-12);
    assert!(p.com.norm() < 1e-15);
    let want = diag([y * y + z * z, x * x + z * z, x * x + y * y]) * (mass / 12.0);
    close_mat(&p.inertia, &want, 1e-12);
}

#[test]
fn translated_and_rotated_box() {
    let size = Vec3::new(0.3, 0.2, 0.1);
    let rho = 1000.0;
    let m = tessellate(&Shape::Box { size }, 3).unwrap();
    let t = Se3::new(
        rotation_about(&Vec3::new(1.0, 2.0, 3.0).normalize(), 0.8),
        Vec3::new(1.5, -2.0, 0.7),
    );
    let p = mass_properties(&m.transformed(&t), rho).unwrap();
    let mass = rho * size.x * size.y * size.z;
    let i_c = diag([0.05, 0.1, 0.13]) * (mass / 12.0);
    assert!(rel(p.mass, mass) < 1e-12);
    assert!((p.com - t.translation).norm() < 1e-12);
    close_mat(
        &p.inertia,
        &(t.rotation * i_c * t.rotation.transpose()),
        1e-9,
    );
}

#[test]
fn cylinder_matches_the_polygon_and_the_circle() {
    let (r, l, rho, n) = (0.05, 0.4, 7800.0, 2048);
    let m = tessellate(
        &Shape::Cylinder {
            radius: r,
            length: l,
        },
        n,
    )
    .unwrap();
    check_closed(&m).unwrap();
    let p = mass_properties(&m, rho).unwrap();
    // the regular n-gon prism exactly: area n r^2 sin(2 pi / n) / 2,
    // polar second moment of area (A r^2 / 6)(2 + cos(2 pi / n))
    let a = n as f64 * r * r * (2.0 * PI / n as f64).sin() / 2.0;
    let j = a * r * r / 6.0 * (2.0 + (2.0 * PI / n as f64).cos());
    let mass = rho * a * l;
    assert!(rel(p.volume, a * l) < 1e-9);
    assert!(rel(p.inertia[(2, 2)], rho * l * j) < 1e-9);
    assert!(rel(p.inertia[(0, 0)], rho * l * j / 2.0 + mass * l * l / 12.0) < 1e-9);
    // and the circle, to the tessellation error O(1/n^2)
    let mc = rho * PI * r * r * l;
    assert!(rel(p.mass, mc) < 1e-5);
    assert!(rel(p.inertia[(2, 2)], mc * r * r / 2.0) < 1e-5);
    let exact = Shape::Cylinder {
        radius: r,
        length: l,
    }
    .mass_properties(rho, None)
    .unwrap();
    assert!(rel(exact.inertia[(0, 0)], mc * (3.0 * r * r + l * l) / 12.0) < 1e-12);
}

#[test]
fn sphere_converges_to_the_closed_form() {
    let (r, rho) = (0.1, 1000.0);
    let m = tessellate(&Shape::Sphere { radius: r }, 1024).unwrap();
    let p = mass_properties(&m, rho).unwrap();
    let mass = rho * 4.0 / 3.0 * PI * r * r * r;
    assert!(rel(p.mass, mass) < 1e-4, "{}", rel(p.mass, mass));
    assert!(p.com.norm() < 1e-12);
    close_mat(&p.inertia, &diag([1.0; 3]).scale(0.4 * mass * r * r), 1e-4);
}

/// The tessellation error of a UV sphere falls as 1/N^2 in the segment count,
/// so one Richardson step on N = 256 and 512 leaves the integration itself:
/// it must meet the sphere's closed forms to 1e-6.
#[test]
fn sphere_richardson_extrapolation_meets_the_closed_form_to_1e_6() {
    let (r, rho) = (0.3, 2700.0);
    let p1 = mass_properties(&tessellate(&Shape::Sphere { radius: r }, 256).unwrap(), rho).unwrap();
    let p2 = mass_properties(&tessellate(&Shape::Sphere { radius: r }, 512).unwrap(), rho).unwrap();
    let extrapolate = |a: f64, b: f64| (4.0 * b - a) / 3.0;
    let mass = rho * 4.0 / 3.0 * PI * r * r * r;
    let volume = 4.0 / 3.0 * PI * r * r * r;
    assert!(rel(extrapolate(p1.volume, p2.volume), volume) < 1e-6);
    assert!(
        rel(extrapolate(p1.mass, p2.mass), mass) < 1e-6,
        "{}",
        rel(extrapolate(p1.mass, p2.mass), mass)
    );
    for k in 0..3 {
        let i = extrapolate(p1.inertia[(k, k)], p2.inertia[(k, k)]);
        assert!(
            rel(i, 0.4 * mass * r * r) < 1e-6,
            "I{k}{k}: {}",
            rel(i, 0.4 * mass * r * r)
        );
    }
}

#[test]
fn open_mesh_is_rejected_with_its_edge_count() {
    let mut m = tessellate(
        &Shape::Box {
            size: Vec3::repeat(1.0),
        },
        3,
    )
    .unwrap();
    m.triangles.pop();
    let e = check_closed(&m).unwrap_err();
    assert!(matches!(e, Error::InvalidMesh(_)));
    assert_eq!(e.to_string(), "mesh is not closed: 3 open edges");
    assert!(mass_properties(&m, 1.0).is_err());
}

#[test]
fn flipped_and_inconsistent_meshes_are_rejected() {
    let m = tessellate(
        &Shape::Box {
            size: Vec3::repeat(1.0),
        },
        3,
    )
    .unwrap();
    let flipped = TriMesh {
        vertices: m.vertices.clone(),
        triangles: m.triangles.iter().map(|t| [t[0], t[2], t[1]]).collect(),
    };
    let e = check_closed(&flipped).unwrap_err().to_string();
    assert!(e.contains("point inward"), "{e}");
    let mut one = m.clone();
    one.triangles[0] = [
        one.triangles[0][0],
        one.triangles[0][2],
        one.triangles[0][1],
    ];
    let e = check_closed(&one).unwrap_err().to_string();
    assert!(e.contains("not consistently oriented"), "{e}");
    assert!(mass_properties(&m, 0.0).is_err());
}

#[test]
fn every_primitive_and_default_mesh_is_closed() {
    for n in [3, 4, 7, 32] {
        for s in [
            Shape::Box {
                size: Vec3::new(1.0, 2.0, 3.0),
            },
            Shape::Cylinder {
                radius: 0.5,
                length: 2.0,
            },
            Shape::Sphere { radius: 0.5 },
        ] {
            check_closed(&tessellate(&s, n).unwrap()).unwrap();
        }
    }
    let mut rng = crate::support::rng(7);
    let mut models = vec![crate::support::scara()];
    for n in 1..5 {
        models.push(crate::support::random_tree_robot(&mut rng, n));
        models.push(crate::support::random_dh_robot(
            &mut rng,
            n,
            kinodyn::DhConvention::Modified,
        ));
    }
    for model in &models {
        let stripped = strip_visuals(model);
        let meshes = link_meshes(&stripped, None).unwrap();
        assert_eq!(meshes.len(), model.dof());
        for link in &meshes {
            assert!(!link.is_empty());
            for (m, _) in link {
                check_closed(m).unwrap();
            }
        }
    }
}

fn strip_visuals(model: &kinodyn::Model) -> kinodyn::Model {
    if let Some(dh) = model.dh_table() {
        let mut dh = dh.clone();
        for r in &mut dh.rows {
            r.visuals.clear();
        }
        let p = model.parts();
        let extras = kinodyn::model::dh::DhExtras {
            name: p.name.clone(),
            t_world_base: p.t_world_base,
            t_flange_tool: p.t_flange_tool,
            ..Default::default()
        };
        return dh.to_model(extras).unwrap();
    }
    let mut parts = model.parts().clone();
    for l in &mut parts.links {
        l.visuals.clear();
    }
    kinodyn::Model::from_parts(parts).unwrap()
}

#[test]
fn scara_defaults_show_rail_arms_and_quill() {
    let m = crate::support::scara();
    let v = default_visuals(&m);
    assert_eq!(v.len(), 4);
    // the carriage slides on a fixed rail on the base, as long as joint 1's
    // travel (1.7 m) plus the carriage (3 r, r = 5 % of the 400 mm link)
    let rail = kinodyn::visuals::default_base_visuals(&m);
    assert_eq!(rail.len(), 1);
    assert!(
        matches!(rail[0].shape, Shape::Box { size } if (size.z - (1.7 + 3.0 * 0.02)).abs() < 1e-12),
        "{rail:?}"
    );
    // the rail runs along the base's z (the report's rail along z1)
    assert!((rail[0].origin.rotation.column(2).into_owned() - Vec3::z()).norm() < 1e-12);
    // no ram trails the carriage; the quill (joint 4) keeps its sleeve
    assert!(
        !v[0]
            .iter()
            .any(|x| matches!(x.shape, Shape::Box { size } if size.z > 1.0))
    );
    assert!(
        v[3].iter()
            .any(|x| matches!(x.shape, Shape::Box { size } if (size.z - 0.3).abs() < 1e-12))
    );
    assert!(
        kinodyn::visuals::base_meshes(&m)
            .unwrap()
            .iter()
            .all(|(mesh, _)| check_closed(mesh).is_ok())
    );
    // the arm rods are 400 mm and 250 mm long
    for (link, len) in [(1, 0.4), (2, 0.25)] {
        assert!(v[link].iter().any(
            |x| matches!(x.shape, Shape::Cylinder { length, .. } if (length - len).abs() < 1e-12)
        ));
    }
}

#[test]
fn stl_round_trip_and_errors() {
    let dir = std::env::temp_dir().join(format!("kinodyn-geom-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cube = tessellate(
        &Shape::Box {
            size: Vec3::repeat(10.0),
        },
        3,
    )
    .unwrap();
    let path = dir.join("cube.stl");
    std::fs::write(&path, stl_binary_bytes(&cube)).unwrap();
    let back = read_stl(&path, 0.001).unwrap();
    assert_eq!(back.vertices.len(), 8);
    let p: MassProperties = mass_properties(&back, 2700.0).unwrap();
    assert!(rel(p.volume, 1e-6) < 1e-12);
    // ASCII
    let mut ascii = String::from("solid t\n");
    for t in &cube.triangles {
        ascii.push_str(" facet normal 0 0 0\n  outer loop\n");
        for &i in t {
            let v = cube.vertices[i as usize];
            ascii.push_str(&format!("   vertex {} {} {}\n", v.x, v.y, v.z));
        }
        ascii.push_str("  endloop\n endfacet\n");
    }
    ascii.push_str("endsolid t\n");
    let apath = dir.join("cube_ascii.stl");
    std::fs::write(&apath, ascii).unwrap();
    let a = read_stl(&apath, 1.0).unwrap();
    assert!(rel(mass_properties(&a, 1.0).unwrap().volume, 1000.0) < 1e-12);
    // truncated and missing files name the file
    let bytes = stl_binary_bytes(&cube);
    let tpath = dir.join("truncated.stl");
    std::fs::write(&tpath, &bytes[..bytes.len() - 20]).unwrap();
    let e = read_stl(&tpath, 1.0).unwrap_err().to_string();
    assert!(e.contains("truncated.stl"), "{e}");
    let e = read_stl(&dir.join("missing.stl"), 1.0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("missing.stl"), "{e}");
}

/// The shipped 10 mm cube is our own binary STL of the box tessellation
/// (set KINODYN_WRITE_FIXTURES=1 to rewrite it).
#[test]
fn shipped_cube_mesh_is_ours() {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../models/meshes/cube_10mm.stl");
    let bytes = stl_binary_bytes(
        &tessellate(
            &Shape::Box {
                size: Vec3::repeat(10.0),
            },
            3,
        )
        .unwrap(),
    );
    if std::env::var_os("KINODYN_WRITE_FIXTURES").is_some() {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(&path, &bytes).unwrap();
    }
    assert_eq!(std::fs::read(&path).unwrap(), bytes);
}

#[test]
fn inertia_from_geometry_in_a_model_file() {
    let text = r#"
name = "g"
[[joints]]
name = "q1"
type = "revolute"
axis = [0, 0, 1]
[joints.inertial]
inertia = "from geometry"
density = "2.7 g/cm^3"
[[joints.visual]]
type = "box"
size = ["100 mm", "200 mm", "300 mm"]
origin = { xyz = ["0 mm", "0 mm", "500 mm"], rpy = ["0 deg", "0 deg", "90 deg"] }
color = [0.5, 0.25, 1.0]
"#;
    let m = kinodyn::io::parse_model_str(text, "<string>").unwrap();
    let i = m.links()[0].inertial.unwrap();
    let mass = 2700.0 * 0.1 * 0.2 * 0.3;
    assert!(rel(i.mass, mass) < 1e-12);
    assert!((i.com - Vec3::new(0.0, 0.0, 0.5)).norm() < 1e-15);
    // rotated 90 deg about z: x and y swap
    let want = diag([0.1 * 0.1 + 0.09, 0.04 + 0.09, 0.01 + 0.04]) * (mass / 12.0);
    close_mat(&i.inertia, &want, 1e-12);
    assert_eq!(m.links()[0].visuals[0].color, Some([0.5, 0.25, 1.0]));
    let back = kinodyn::io::parse_model_str(&kinodyn::io::model_to_toml(&m), "<string>").unwrap();
    assert_eq!(back, m);
    let bad = text.replace("density = \"2.7 g/cm^3\"\n", "");
    let e = kinodyn::io::parse_model_str(&bad, "<string>")
        .unwrap_err()
        .to_string();
    assert!(e.contains("density"), "{e}");
}

/// The STL reader's messages: binary length against the triangle count,
/// ASCII line numbers, non-finite corners, a `solid` header in a binary file.
#[test]
fn stl_reader_errors_say_what_and_where() {
    let dir = std::env::temp_dir().join(format!("kinodyn-stl-errors-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cube = tessellate(
        &Shape::Box {
            size: Vec3::repeat(1.0),
        },
        3,
    )
    .unwrap();
    let bytes = stl_binary_bytes(&cube);
    let n = cube.triangles.len();
    let err = |name: &str, data: &[u8]| {
        let p = dir.join(name);
        std::fs::write(&p, data).unwrap();
        let e = read_stl(&p, 1.0).unwrap_err().to_string();
        e.strip_prefix(&format!("{}", dir.display()))
            .map(|s| s.trim_start_matches('/').to_string())
            .unwrap_or(e)
    };
    assert_eq!(
        err("cut.stl", &bytes[..bytes.len() - 20]),
        format!(
            "cut.stl: binary STL: the header says {n} triangles ({} bytes), but the file is truncated: {} bytes, which hold {} whole triangles",
            bytes.len(),
            bytes.len() - 20,
            n - 1
        )
    );
    let mut extra = bytes.clone();
    extra.extend_from_slice(&[0; 7]);
    assert!(err("extra.stl", &extra).ends_with("7 extra after the last triangle"));
    assert_eq!(
        err("empty.stl", b""),
        "empty.stl: the file is empty (not an STL file)"
    );
    // a binary file whose header starts with `solid` is still binary
    let mut solid = bytes.clone();
    solid[..6].copy_from_slice(b"solid ");
    let p = dir.join("solid_binary.stl");
    std::fs::write(&p, &solid).unwrap();
    assert_eq!(read_stl(&p, 1.0).unwrap().triangles.len(), n);
    // a NaN corner: triangle and corner named
    let mut nan = bytes.clone();
    nan[84 + 12 + 12 + 4..84 + 12 + 12 + 8].copy_from_slice(&f32::NAN.to_le_bytes());
    let v = cube.vertices[cube.triangles[0][1] as usize];
    assert_eq!(
        err("nan.stl", &nan),
        format!(
            "nan.stl: triangle 1, corner 2: a coordinate is not finite ({}, NaN, {})",
            v.x as f32, v.z as f32
        )
    );
    let facet = "facet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\n";
    assert_eq!(
        err(
            "word.stl",
            format!("solid x\n{}", facet.replace("outer", "inner")).as_bytes()
        ),
        "word.stl:3: ASCII STL: expected `outer`, found `inner`"
    );
    assert_eq!(
        err(
            "num.stl",
            format!("solid x\n{}", facet.replace("vertex 1 0 0", "vertex 1 0 z")).as_bytes()
        ),
        "num.stl:5: ASCII STL: `z` is not a number (expected a vertex coordinate)"
    );
    assert_eq!(
        err(
            "inf.stl",
            format!(
                "solid x\n{}endsolid x\n",
                facet.replace("vertex 0 1 0", "vertex 0 inf 0")
            )
            .as_bytes()
        ),
        "inf.stl:6: triangle 1, corner 3: a coordinate is not finite (0, inf, 0)"
    );
    assert!(
        err("open.stl", format!("solid x\n{facet}").as_bytes())
            .starts_with("open.stl:8: ASCII STL: the file ends where")
    );
    let ok = dir.join("ok.stl");
    std::fs::write(&ok, format!("solid x\n{facet}endsolid x\n")).unwrap();
    assert_eq!(read_stl(&ok, 1.0).unwrap().triangles.len(), 1);
    let _ = std::fs::remove_dir_all(&dir);
}
