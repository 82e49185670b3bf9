//! Writers produce valid files; decimation keeps extremes; bad input is an error.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::io::Cursor;
use std::path::PathBuf;

use kinodyn_viz::{
    Compared, Figure, Panel, Series, SeriesStyle, VizError, comparison_figure, decimate_min_max,
    render_png, render_svg, write_both, write_png, write_svg,
};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("kinodyn-viz-tests-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn torque_like(n: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let t: Vec<f64> = (0..n).map(|i| i as f64 / (n - 1) as f64).collect();
    let a: Vec<f64> = t.iter().map(|t| 3.0 * (6.0 * t).sin()).collect();
    let b: Vec<f64> = t.iter().map(|t| 2.0 * (6.0 * t).cos()).collect();
    (t, a, b)
}

fn two_panel_figure<'a>(t: &'a [f64], a: &'a [f64], b: &'a [f64]) -> Figure<'a> {
    Figure::new(
        "Test figure",
        "t [s]",
        vec![
            Panel::new(
                "Joint 2",
                "tau2 [N m]",
                vec![
                    Series::new("Lagrange", t, a, SeriesStyle::solid_thick(0)),
                    Series::new("RNEA", t, a, SeriesStyle::dashed(1)),
                ],
            ),
            Panel::new(
                "Joint 3",
                "tau3 [N m]",
                vec![Series::new("cos", t, b, SeriesStyle::solid(2))],
            ),
        ],
        1,
    )
}

/// Width and height from the PNG's IHDR, after checking the signature; and a full decode.
fn png_size(bytes: &[u8]) -> (u32, u32) {
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    assert_eq!(&bytes[12..16], b"IHDR");
    let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
    let reader = png::Decoder::new(Cursor::new(bytes)).read_info().unwrap();
    assert_eq!((reader.info().width, reader.info().height), (w, h));
    (w, h)
}

#[test]
fn png_writer_makes_a_decodable_png_of_the_requested_size() {
    let (t, a, b) = torque_like(5001);
    let fig = two_panel_figure(&t, &a, &b);
    let path = scratch("two.png");
    write_png(&fig, &path, 900, 700).unwrap();
    let bytes = std::fs::read(&path).unwrap();
    assert_eq!(png_size(&bytes), (900, 700));
    assert_eq!(png_size(&render_png(&fig, 640, 480).unwrap()), (640, 480));
    // Not all white: something was drawn.
    let mut reader = png::Decoder::new(Cursor::new(bytes)).read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    reader.next_frame(&mut buf).unwrap();
    assert!(buf.iter().any(|&v| v < 128));
}

#[test]
fn svg_writer_has_labels_and_legend() {
    let (t, a, b) = torque_like(2001);
    let fig = two_panel_figure(&t, &a, &b);
    let path = scratch("two.svg");
    write_svg(&fig, &path, 900, 700).unwrap();
    let svg = std::fs::read_to_string(&path).unwrap();
    assert!(svg.trim_start().starts_with("<svg"), "{}", &svg[..80]);
    assert!(svg.trim_end().ends_with("</svg>"));
    for text in [
        "tau2 [N m]",
        "tau3 [N m]",
        "t [s]",
        "Lagrange",
        "RNEA",
        "Joint 2",
        "Test figure",
    ] {
        assert!(svg.contains(text), "missing {text}");
    }
    assert_eq!(render_svg(&fig, 900, 700).unwrap(), svg);
}

#[test]
fn write_both_appends_extensions_and_leaves_no_temporary_files() {
    let (t, a, b) = torque_like(101);
    let fig = two_panel_figure(&t, &a, &b);
    let stem = scratch("fig6.torques");
    let (png_path, svg_path) = write_both(&fig, &stem, 800, 600).unwrap();
    assert!(png_path.ends_with("fig6.torques.png") && svg_path.ends_with("fig6.torques.svg"));
    assert!(png_path.exists() && svg_path.exists());
    let dir = stem.parent().unwrap();
    let leftovers: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".tmp"))
        .collect();
    assert!(leftovers.is_empty());
}

#[test]
fn decimation_keeps_the_min_and_max_of_every_bucket() {
    let n = 100_001;
    let x: Vec<f64> = (0..n).map(|i| i as f64 * 1e-5).collect();
    // A smooth curve with a one-sample spike that must survive.
    let mut y: Vec<f64> = x
        .iter()
        .map(|t| (13.0 * t).sin() + 0.1 * (900.0 * t).sin())
        .collect();
    y[54_321] = 7.0;
    let buckets = 1000;
    let d = decimate_min_max(&x, &y, buckets);
    assert!(d.len() <= 2 * buckets + 2, "{}", d.len());
    assert!(d.windows(2).all(|w| w[0].0 <= w[1].0), "order kept");
    let span = x[n - 1] - x[0];
    for b in 0..buckets {
        let inside: Vec<usize> = (0..n)
            .filter(|&i| (((x[i] - x[0]) / span * buckets as f64) as usize).min(buckets - 1) == b)
            .collect();
        let min = inside.iter().map(|&i| y[i]).fold(f64::INFINITY, f64::min);
        let max = inside
            .iter()
            .map(|&i| y[i])
            .fold(f64::NEG_INFINITY, f64::max);
        assert!(d.iter().any(|p| p.1 == min), "bucket {b} lost its min");
        assert!(d.iter().any(|p| p.1 == max), "bucket {b} lost its max");
    }
    assert!(d.contains(&(x[54_321], 7.0)));
    assert_eq!(d.first(), Some(&(x[0], y[0])));
    assert_eq!(d.last(), Some(&(x[n - 1], y[n - 1])));
}

#[test]
fn decimation_skips_non_finite_and_leaves_short_or_unsorted_data_alone() {
    let x = [0.0, 1.0, 2.0, 3.0];
    let y = [1.0, f64::NAN, f64::INFINITY, 4.0];
    assert_eq!(decimate_min_max(&x, &y, 10), vec![(0.0, 1.0), (3.0, 4.0)]);
    let x: Vec<f64> = (0..100).map(|i| ((i * 37) % 100) as f64).collect();
    let y = x.clone();
    assert_eq!(decimate_min_max(&x, &y, 5).len(), 100);
    assert!(decimate_min_max(&[], &[], 5).is_empty());
}

#[test]
fn awkward_but_valid_data_draws() {
    let one_x = [0.5];
    let one_y = [2.0];
    let flat_x = [0.0, 1.0, 2.0];
    let flat_y = [1.4715, 1.4715, 1.4715];
    let zero_y = [0.0, 0.0, 0.0];
    let nan_y = [1.0, f64::NAN, 3.0];
    let fig = Figure::new(
        "",
        "t [s]",
        vec![
            Panel::new(
                "single point",
                "y [1]",
                vec![Series::new(
                    "p",
                    &one_x[..],
                    &one_y[..],
                    SeriesStyle::default(),
                )],
            ),
            Panel::new(
                "constant",
                "y [N]",
                vec![Series::new(
                    "c",
                    &flat_x[..],
                    &flat_y[..],
                    SeriesStyle::default(),
                )],
            ),
            Panel::new(
                "zero",
                "y [N]",
                vec![Series::new(
                    "z",
                    &flat_x[..],
                    &zero_y[..],
                    SeriesStyle::default(),
                )],
            ),
            Panel::new(
                "with NaN",
                "y [N]",
                vec![Series::new(
                    "n",
                    &flat_x[..],
                    &nan_y[..],
                    SeriesStyle::default(),
                )],
            ),
            Panel::new("no series", "y [N]", vec![]),
        ],
        2,
    );
    assert_eq!(png_size(&render_png(&fig, 800, 900).unwrap()), (800, 900));
    assert!(render_svg(&fig, 800, 900).unwrap().contains("single point"));
}

#[test]
fn bad_input_is_an_error_with_context() {
    let x = [0.0, 1.0, 2.0];
    let y = [0.0, 1.0];
    let fig = Figure::new(
        "f",
        "t [s]",
        vec![Panel::new(
            "p",
            "y",
            vec![Series::new("s", &x[..], &y[..], SeriesStyle::default())],
        )],
        1,
    );
    let err = render_png(&fig, 800, 600).unwrap_err();
    assert!(
        matches!(
            err,
            VizError::LengthMismatch {
                x_len: 3,
                y_len: 2,
                ..
            }
        ),
        "{err}"
    );
    assert!(err.to_string().contains("series 's' in panel 'p'"));

    let nan = [f64::NAN; 3];
    let fig = Figure::new(
        "f",
        "t [s]",
        vec![Panel::new(
            "p",
            "y",
            vec![Series::new("s", &x[..], &nan[..], SeriesStyle::default())],
        )],
        1,
    );
    assert!(matches!(
        render_svg(&fig, 800, 600),
        Err(VizError::NoFiniteData { len: 3, .. })
    ));

    let empty: [f64; 0] = [];
    let fig = Figure::new(
        "f",
        "t [s]",
        vec![Panel::new(
            "p",
            "y",
            vec![Series::new(
                "s",
                &empty[..],
                &empty[..],
                SeriesStyle::default(),
            )],
        )],
        1,
    );
    assert!(matches!(
        render_svg(&fig, 800, 600),
        Err(VizError::NoFiniteData { len: 0, .. })
    ));

    let fig = Figure::new("f", "t [s]", vec![], 1);
    assert!(matches!(
        render_png(&fig, 800, 600),
        Err(VizError::NoPanels { .. })
    ));
    let fig = Figure::new("f", "t [s]", vec![Panel::new("p", "y", vec![])], 0);
    assert!(matches!(
        render_png(&fig, 800, 600),
        Err(VizError::NoColumns { .. })
    ));
    let fig = Figure::new("f", "t [s]", vec![Panel::new("p", "y", vec![])], 1);
    assert!(matches!(
        render_png(&fig, 50, 40),
        Err(VizError::ImageTooSmall { .. })
    ));
    let mut panel = Panel::new("p", "y", vec![]);
    panel.y_range = Some((1.0, 1.0));
    let fig = Figure::new("f", "t [s]", vec![panel], 1);
    assert!(matches!(
        render_png(&fig, 800, 600),
        Err(VizError::BadRange { .. })
    ));

    let missing_dir = scratch("no/such/dir/fig.png");
    let fig = Figure::new("f", "t [s]", vec![Panel::new("p", "y", vec![])], 1);
    assert!(matches!(
        write_png(&fig, &missing_dir, 800, 600),
        Err(VizError::Io { .. })
    ));

    let t = [0.0, 1.0];
    let a = [1.0, 2.0];
    let short = [1.0];
    let q = Compared {
        name: "tau1",
        unit: "N m",
        a: &a,
        b: &short,
    };
    assert!(matches!(
        comparison_figure("c", "t [s]", &t, "A", "B", &[q], 1),
        Err(VizError::BadInput(_))
    ));
    assert!(matches!(
        comparison_figure("c", "t [s]", &t, "A", "B", &[], 1),
        Err(VizError::BadInput(_))
    ));
}

#[test]
fn comparison_figure_puts_each_difference_under_its_quantity() {
    let (t, a, _) = torque_like(10_001);
    let b: Vec<f64> = a
        .iter()
        .enumerate()
        .map(|(i, v)| v + 1e-12 * ((i % 7) as f64 - 3.0))
        .collect();
    let q = [
        Compared {
            name: "tau1",
            unit: "N m",
            a: &a,
            b: &b,
        },
        Compared {
            name: "tau2",
            unit: "N m",
            a: &a,
            b: &a,
        },
        Compared {
            name: "f3",
            unit: "N",
            a: &b,
            b: &a,
        },
    ];
    let fig = comparison_figure("Torques", "t [s]", &t, "Lagrange", "RNEA", &q, 2).unwrap();
    assert_eq!(fig.columns, 2);
    // Row 1: tau1, tau2; row 2: their differences; row 3: f3, blank; row 4: f3 difference, blank.
    assert_eq!(fig.panels.len(), 8);
    assert_eq!(fig.panels[2].y_label, "Δ [N m]");
    assert_eq!(fig.panels[3].note.as_deref(), Some("identically 0"));
    assert_eq!(fig.panels[3].y_range, Some((-1e-15, 1e-15)));
    assert!(
        fig.panels[2]
            .note
            .as_deref()
            .unwrap()
            .starts_with("max |Δ| = 3.0e-12")
    );
    assert!(fig.panels[5].is_blank() && fig.panels[7].is_blank());
    assert_eq!(fig.panels[6].y_label, "Δ [N]");
    let svg = render_svg(&fig, 1600, 1200).unwrap();
    for text in ["identically 0", "Lagrange", "RNEA", "tau1 [N m]", "Δ [N m]"] {
        assert!(svg.contains(text), "missing {text}");
    }
    assert_eq!(
        png_size(&render_png(&fig, 1600, 1200).unwrap()),
        (1600, 1200)
    );
}
