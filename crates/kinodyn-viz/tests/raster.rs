//! The software rasteriser: coverage, depth test, lines, camera fitting, errors, PNG output.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::io::Cursor;

use kinodyn_viz::{
    Camera, Ground, IDENTITY_POSE, Scene, SceneLine, SceneMesh, VizError, frame_lines, render_rgb,
    write_scene_png,
};

const W: u32 = 200;
const H: u32 = 150;

fn px(img: &[u8], x: u32, y: u32) -> [u8; 3] {
    let i = 3 * (y * W + x) as usize;
    [img[i], img[i + 1], img[i + 2]]
}

fn translate(t: [f64; 3]) -> [[f64; 4]; 4] {
    let mut p = IDENTITY_POSE;
    for k in 0..3 {
        p[k][3] = t[k];
    }
    p
}

fn unit_cube(color: [f32; 3], centre: [f64; 3]) -> SceneMesh {
    SceneMesh::cuboid([-0.5; 3], [0.5; 3], color, translate(centre))
}

/// Looking along +y from (0, -5, 0), z up, 30 deg vertical field of view.
fn front_camera() -> Camera {
    Camera {
        eye: [0.0, -5.0, 0.0],
        target: [0.0, 0.0, 0.0],
        up: [0.0, 0.0, 1.0],
        fov_y_deg: 30.0,
    }
}

fn background() -> Vec<u8> {
    render_rgb(&Scene::default(), &front_camera(), W, H).unwrap()
}

fn differing(a: &[u8], b: &[u8]) -> usize {
    a.chunks_exact(3)
        .zip(b.chunks_exact(3))
        .filter(|(p, q)| p != q)
        .count()
}

fn scene_of(meshes: Vec<SceneMesh>) -> Scene {
    Scene {
        meshes,
        ..Scene::default()
    }
}

#[test]
fn empty_scene_is_a_vertical_gradient() {
    let bg = background();
    assert_eq!(bg.len(), (3 * W * H) as usize);
    assert_eq!(px(&bg, 0, 10), px(&bg, W - 1, 10));
    assert_ne!(px(&bg, 0, 0), px(&bg, 0, H - 1));
}

#[test]
fn cube_covers_the_expected_area() {
    let bg = background();
    let img = render_rgb(
        &scene_of(vec![unit_cube([0.9, 0.2, 0.2], [0.0; 3])]),
        &front_camera(),
        W,
        H,
    )
    .unwrap();
    // The front face (distance 4.5) is a square of side f / 4.5 pixels.
    let f = f64::from(H) / 2.0 / (15.0_f64.to_radians()).tan();
    let side = f / 4.5;
    let expected = side * side;
    let got = differing(&img, &bg) as f64;
    assert!(
        (got - expected).abs() < 0.08 * expected,
        "{got} pixels, expected ~{expected}"
    );
    // Centre is a shade of red; corners are background.
    let c = px(&img, W / 2, H / 2);
    assert!(c[0] > 60 && c[0] > c[1] + 40 && c[1] == c[2], "{c:?}");
    for (x, y) in [(0, 0), (W - 1, 0), (0, H - 1), (W - 1, H - 1)] {
        assert_eq!(px(&img, x, y), px(&bg, x, y));
    }
}

#[test]
fn either_winding_draws_the_same() {
    let cube = unit_cube([0.3, 0.6, 0.9], [0.2, 0.0, 0.1]);
    let mut flipped = cube.clone();
    for t in &mut flipped.triangles {
        t.swap(1, 2);
    }
    let cam = Camera::fit([-1.0; 3], [1.0; 3], [1.0, 2.0, -0.7], [0.0, 0.0, 1.0]);
    let a = render_rgb(&scene_of(vec![cube.clone()]), &cam, W, H).unwrap();
    let b = render_rgb(&scene_of(vec![flipped]), &cam, W, H).unwrap();
    assert_eq!(a, b);
    // An open mesh (one face missing) is drawn two-sided: the inside shows.
    let mut open = cube;
    open.triangles.truncate(10);
    let c = render_rgb(&scene_of(vec![open]), &cam, W, H).unwrap();
    assert!(differing(&c, &background()) > 100);
}

#[test]
fn nearer_cube_hides_farther_one() {
    let red = unit_cube([1.0, 0.0, 0.0], [0.0, 0.0, 0.0]);
    let blue = unit_cube([0.0, 0.0, 1.0], [0.0, 2.0, 0.0]);
    for meshes in [vec![red.clone(), blue.clone()], vec![blue, red]] {
        let img = render_rgb(&scene_of(meshes), &front_camera(), W, H).unwrap();
        let c = px(&img, W / 2, H / 2);
        assert!(c[0] > 50 && c[2] == 0, "centre {c:?} should be red");
    }
}

#[test]
fn lines_appear_and_are_depth_tested() {
    let bg = background();
    let line = SceneLine {
        a: [-1.0, 0.0, 0.0],
        b: [1.0, 0.0, 0.0],
        color: [0.0, 0.8, 0.0],
        width_px: 3.0,
    };
    let scene = Scene {
        lines: vec![line.clone()],
        ..Scene::default()
    };
    let img = render_rgb(&scene, &front_camera(), W, H).unwrap();
    let c = px(&img, W / 2, H / 2);
    assert!(c[1] > 150 && c[0] < 60, "{c:?}");
    assert!(differing(&img, &bg) > 80);
    // Behind a cube the middle of the line is hidden.
    let mut hidden = line;
    hidden.a[1] = 3.0;
    hidden.b[1] = 3.0;
    let scene = Scene {
        meshes: vec![unit_cube([1.0, 0.0, 0.0], [0.0; 3])],
        lines: vec![hidden],
        ..Scene::default()
    };
    let img = render_rgb(&scene, &front_camera(), W, H).unwrap();
    assert_eq!(px(&img, W / 2, H / 2)[1], 0);
    // Frame lines: x red, y green, z blue.
    let f = frame_lines(&IDENTITY_POSE, 0.5, 2.0);
    assert_eq!(f.len(), 3);
    assert!(
        f[0].color[0] > f[0].color[1]
            && f[1].color[1] > f[1].color[0]
            && f[2].color[2] > f[2].color[0]
    );
    assert_eq!(f[2].b, [0.0, 0.0, 0.5]);
}

#[test]
fn ground_grid_is_drawn_under_the_scene() {
    let mut scene = scene_of(vec![unit_cube([0.5, 0.5, 0.5], [0.0; 3])]);
    let g = Ground::below(&scene, [0.0, 0.0, 1.0], 0.25, 0.5).unwrap();
    assert!((g.height + 0.5).abs() < 1e-9);
    let cam = Camera::fit([-1.0; 3], [1.0; 3], [0.3, 1.0, -0.6], [0.0, 0.0, 1.0]);
    let without = render_rgb(&scene, &cam, W, H).unwrap();
    scene.ground = Some(g);
    let with = render_rgb(&scene, &cam, W, H).unwrap();
    assert!(differing(&with, &without) > 200);
    assert!(Ground::below(&Scene::default(), [0.0, 0.0, 1.0], 0.25, 0.5).is_none());
    let mut bad = scene.clone();
    bad.ground.as_mut().unwrap().spacing = 0.0;
    assert!(matches!(
        render_rgb(&bad, &cam, W, H),
        Err(VizError::BadInput(_))
    ));
    bad.ground.as_mut().unwrap().spacing = 1e-6;
    assert!(matches!(
        render_rgb(&bad, &cam, W, H),
        Err(VizError::BadInput(_))
    ));
}

#[test]
fn fit_keeps_all_corners_in_the_image() {
    let (lo, hi) = ([-0.3, 1.0, -2.0], [2.5, 1.4, 0.2]);
    for dir in [
        [1.0, 1.0, -1.0],
        [0.0, 1.0, 0.0],
        [0.0, 0.0, -1.0],
        [-0.2, -3.0, 0.5],
    ] {
        let cam = Camera::fit(lo, hi, dir, [0.0, 0.0, 1.0]);
        let bg = render_rgb(&Scene::default(), &cam, W, H).unwrap();
        let mut corners = Vec::new();
        for i in 0..8 {
            let c = [
                if i & 1 == 0 { lo[0] } else { hi[0] },
                if i & 2 == 0 { lo[1] } else { hi[1] },
                if i & 4 == 0 { lo[2] } else { hi[2] },
            ];
            corners.push(SceneMesh::cuboid(
                [-0.02; 3],
                [0.02; 3],
                [0.0, 0.0, 0.0],
                translate(c),
            ));
        }
        for (k, corner) in corners.into_iter().enumerate() {
            let img = render_rgb(&scene_of(vec![corner]), &cam, W, H).unwrap();
            let n = differing(&img, &bg);
            assert!(n > 0, "corner {k} not visible looking along {dir:?}");
            // Nothing touches the border: the corner is well inside.
            for x in 0..W {
                assert_eq!(px(&img, x, 0), px(&bg, x, 0));
                assert_eq!(px(&img, x, H - 1), px(&bg, x, H - 1));
            }
            for y in 0..H {
                assert_eq!(px(&img, 0, y), px(&bg, 0, y));
                assert_eq!(px(&img, W - 1, y), px(&bg, W - 1, y));
            }
        }
    }
}

#[test]
fn meshes_through_the_near_plane_are_clipped_not_lost() {
    // A big floor under and behind the eye: the part in front still shows.
    let floor = SceneMesh {
        positions: vec![
            [-50.0, -50.0, -1.0],
            [50.0, -50.0, -1.0],
            [50.0, 50.0, -1.0],
            [-50.0, 50.0, -1.0],
        ],
        triangles: vec![[0, 1, 2], [0, 2, 3], [0, 0, 1]],
        color: [0.5, 0.5, 0.5],
        pose: IDENTITY_POSE,
    };
    let img = render_rgb(&scene_of(vec![floor]), &front_camera(), W, H).unwrap();
    let bg = background();
    assert_ne!(px(&img, W / 2, H - 1), px(&bg, W / 2, H - 1));
    assert_eq!(px(&img, W / 2, 0), px(&bg, W / 2, 0));
}

#[test]
fn bad_input_is_an_error() {
    let cam = front_camera();
    let mut m = unit_cube([1.0, 0.0, 0.0], [0.0; 3]);
    m.positions[3][1] = f32::NAN;
    assert!(matches!(
        render_rgb(&scene_of(vec![m]), &cam, W, H),
        Err(VizError::BadInput(_))
    ));
    let mut m = unit_cube([1.0, 0.0, 0.0], [0.0; 3]);
    m.pose[0][3] = f64::INFINITY;
    assert!(matches!(
        render_rgb(&scene_of(vec![m]), &cam, W, H),
        Err(VizError::BadInput(_))
    ));
    let mut m = unit_cube([1.0, 0.0, 0.0], [0.0; 3]);
    m.triangles.push([0, 1, 8]);
    assert!(matches!(
        render_rgb(&scene_of(vec![m]), &cam, W, H),
        Err(VizError::BadInput(_))
    ));
    let line = SceneLine {
        a: [f64::NAN, 0.0, 0.0],
        b: [0.0; 3],
        color: [1.0; 3],
        width_px: 1.0,
    };
    let scene = Scene {
        lines: vec![line],
        ..Scene::default()
    };
    assert!(matches!(
        render_rgb(&scene, &cam, W, H),
        Err(VizError::BadInput(_))
    ));
    let mut c = cam;
    c.eye[2] = f64::NAN;
    assert!(render_rgb(&Scene::default(), &c, W, H).is_err());
    c = cam;
    c.eye = c.target;
    assert!(render_rgb(&Scene::default(), &c, W, H).is_err());
    c = cam;
    c.fov_y_deg = 180.0;
    assert!(render_rgb(&Scene::default(), &c, W, H).is_err());
    assert!(render_rgb(&Scene::default(), &cam, 0, H).is_err());
}

#[test]
fn png_file_has_the_right_size() {
    let dir = std::env::temp_dir().join(format!("kinodyn-raster-tests-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("cube.png");
    let mut scene = scene_of(vec![unit_cube([0.2, 0.7, 0.3], [0.0; 3])]);
    scene.lines = frame_lines(&IDENTITY_POSE, 1.0, 2.0);
    scene.title = Some("cube".into());
    let cam = Camera::fit([-1.0; 3], [1.0; 3], [1.0, 1.5, -0.8], [0.0, 0.0, 1.0]);
    write_scene_png(&scene, &cam, &path, 321, 123).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    let decoder = png::Decoder::new(Cursor::new(bytes));
    let reader = decoder.read_info().unwrap();
    let info = reader.info();
    assert_eq!((info.width, info.height), (321, 123));
    assert_eq!(info.color_type, png::ColorType::Rgb);
    std::fs::remove_dir_all(&dir).unwrap();
}
