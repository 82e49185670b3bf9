//! Writes demo figures (PNG + SVG) into a directory, default `target/plot_demo`:
//!
//! ```text
//! cargo run --release -p kinodyn-viz --example plot_demo -- out/
//! ```
//!
//! The data are shaped like the SCARA case study (4-5-6-7 profile, 100001
//! samples over 1 s) but are made up here; the real figures come from the study.
#![allow(clippy::print_stdout)]

use std::path::PathBuf;
use std::time::Instant;

use kinodyn_viz::{
    Compared, DEFAULT_HEIGHT, DEFAULT_WIDTH, Figure, Panel, Series, SeriesStyle, VizError,
    comparison_figure, write_both,
};

const N: usize = 100_001;

/// s(tau) of the 4-5-6-7 profile and its first two derivatives.
fn profile(tau: f64) -> (f64, f64, f64) {
    let t4 = tau.powi(4);
    let s = t4 * (35.0 - 84.0 * tau + 70.0 * tau * tau - 20.0 * tau.powi(3));
    let ds = 140.0 * tau.powi(3) * (1.0 - tau).powi(3);
    let dds = 420.0 * tau * tau * (1.0 - tau).powi(2) * (1.0 - 2.0 * tau);
    (s, ds, dds)
}

fn main() -> Result<(), VizError> {
    let dir = std::env::args()
        .nth(1)
        .map_or_else(|| PathBuf::from("target/plot_demo"), PathBuf::from);
    std::fs::create_dir_all(&dir).map_err(|source| VizError::Io {
        path: dir.clone(),
        source,
    })?;

    let t: Vec<f64> = (0..N).map(|i| i as f64 / (N - 1) as f64).collect();
    let delta = [
        0.5,
        std::f64::consts::FRAC_PI_3,
        -std::f64::consts::FRAC_PI_6,
        -0.05,
    ];
    let mut q = vec![Vec::<f64>::new(); 4];
    let mut qd = vec![Vec::<f64>::new(); 4];
    let mut qdd = vec![Vec::<f64>::new(); 4];
    for &ti in &t {
        let (s, ds, dds) = profile(ti);
        for j in 0..4 {
            q[j].push(delta[j] * s);
            qd[j].push(delta[j] * ds);
            qdd[j].push(delta[j] * dds);
        }
    }
    // Torque-like signals: inertia * qdd + a velocity coupling + gravity.
    let inertia = [7.35, 0.9, 0.2, 0.15];
    let gravity = [0.0, 0.0, 0.0, -1.4715];
    let mut lagrange = vec![Vec::<f64>::new(); 4];
    let mut rnea = vec![Vec::<f64>::new(); 4];
    let mut grav = vec![Vec::<f64>::new(); 4];
    for i in 0..N {
        for j in 0..4 {
            let coupling = if j == 1 || j == 2 {
                -0.3 * qd[1][i] * qd[2][i] * q[2][i].sin()
            } else {
                0.0
            };
            let tau = inertia[j] * qdd[j][i] + coupling + gravity[j];
            lagrange[j].push(tau);
            // Round-off sized disagreement, exactly zero for the quill.
            let wobble = if j == 3 {
                0.0
            } else {
                1e-12 * (j as f64 + 1.0) * (37.0 * t[i]).sin() * qdd[j][i] / 10.0
            };
            rnea[j].push(tau - wobble);
            grav[j].push(gravity[j]);
        }
    }

    let names = ["f1", "tau2", "tau3", "f4"];
    let units = ["N", "N m", "N m", "N"];
    let titles = [
        "Joint 1 (rail, P)",
        "Joint 2 (shoulder, R)",
        "Joint 3 (elbow, R)",
        "Joint 4 (quill, P)",
    ];

    // 1. Four panels, three series of 100001 points each.
    let panels = (0..4)
        .map(|j| {
            Panel::new(
                titles[j],
                format!("{} [{}]", names[j], units[j]),
                vec![
                    Series::new(
                        "Euler–Lagrange",
                        &t,
                        &lagrange[j],
                        SeriesStyle::solid_thick(0),
                    ),
                    Series::new("RNEA", &t, &rnea[j], SeriesStyle::dashed(1)),
                    Series::new("gravity part", &t, &grav[j], SeriesStyle::solid(2)),
                ],
            )
        })
        .collect();
    let fig = Figure::new(
        "Joint forces and torques, pick-and-place (4-5-6-7, T = 1 s)",
        "t [s]",
        panels,
        1,
    );
    let start = Instant::now();
    let (png, svg) = write_both(&fig, &dir.join("torques"), DEFAULT_WIDTH, DEFAULT_HEIGHT)?;
    println!(
        "{} and {} in {:.1} ms",
        png.display(),
        svg.display(),
        start.elapsed().as_secs_f64() * 1e3
    );

    // 2. States: 4 rows (joints) x 3 columns (q, qd, qdd).
    let mut panels = Vec::new();
    let q_units = ["m", "rad", "rad", "m"];
    for j in 0..4 {
        let u = q_units[j];
        let n = j + 1;
        panels.push(Panel::new(
            format!("q{n}"),
            format!("q{n} [{u}]"),
            vec![Series::new("q", &t, &q[j], SeriesStyle::solid(0))],
        ));
        panels.push(Panel::new(
            format!("q{n}'"),
            format!("q{n}' [{u}/s]"),
            vec![Series::new("qd", &t, &qd[j], SeriesStyle::solid(2))],
        ));
        panels.push(Panel::new(
            format!("q{n}''"),
            format!("q{n}'' [{u}/s²]"),
            vec![Series::new("qdd", &t, &qdd[j], SeriesStyle::solid(1))],
        ));
    }
    let fig = Figure::new("Joint trajectories (4-5-6-7 profile)", "t [s]", panels, 3);
    let start = Instant::now();
    let (png, _) = write_both(&fig, &dir.join("states"), DEFAULT_WIDTH, DEFAULT_HEIGHT)?;
    println!(
        "{} in {:.1} ms",
        png.display(),
        start.elapsed().as_secs_f64() * 1e3
    );

    // 3. The report's Fig. 6: both methods overlaid, difference beneath.
    let quantities: Vec<Compared> = (0..4)
        .map(|j| Compared {
            name: names[j],
            unit: units[j],
            a: &lagrange[j],
            b: &rnea[j],
        })
        .collect();
    let fig = comparison_figure(
        "Joint forces and torques: Euler–Lagrange vs RNEA",
        "t [s]",
        &t,
        "Euler–Lagrange",
        "RNEA",
        &quantities,
        2,
    )?;
    let start = Instant::now();
    let (png, _) = write_both(&fig, &dir.join("comparison"), DEFAULT_WIDTH, DEFAULT_HEIGHT)?;
    println!(
        "{} in {:.1} ms",
        png.display(),
        start.elapsed().as_secs_f64() * 1e3
    );
    Ok(())
}
