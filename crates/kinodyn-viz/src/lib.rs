//! Plots of kinodyn results: figures as grids of panels, written as PNG and SVG.
//!
//! The API is data-oriented: a [`Figure`] holds [`Panel`]s, a panel holds
//! [`Series`] of plain `f64` columns (borrowed or owned), so the case study,
//! the CLI and tests hand over their columns without conversion. Drawing uses
//! plotters with the DejaVu Sans font compiled in (no system fonts needed),
//! the Okabe–Ito colour-blind-safe [`PALETTE`], and min/max decimation
//! ([`decimate_min_max`]) so 100001-sample series draw fast and look the same.
//!
//! [`viewer_html`] and [`write_viewer`] make a self-contained HTML/WebGL2 page
//! that plays a robot's motion with plots synchronised to its time slider.
//! Still pictures of a robot come from a small software rasteriser: a
//! [`Scene`] of [`SceneMesh`]es, [`SceneLine`]s (e.g. [`frame_lines`]) and an
//! optional [`Ground`] grid, seen by a [`Camera`] (see [`Camera::fit`]), drawn
//! by [`render_rgb`] or [`write_scene_png`].
//!
//! ```no_run
//! use kinodyn_viz::{Figure, Panel, Series, SeriesStyle, write_both, DEFAULT_WIDTH, DEFAULT_HEIGHT};
//! let t: Vec<f64> = (0..=1000).map(|i| i as f64 / 1000.0).collect();
//! let tau: Vec<f64> = t.iter().map(|t| (6.0 * t).sin()).collect();
//! let panel = Panel::new("Joint 2", "tau2 [N m]", vec![Series::new("RNEA", &t, &tau, SeriesStyle::solid(0))]);
//! let fig = Figure::new("Joint torques", "t [s]", vec![panel], 1);
//! write_both(&fig, std::path::Path::new("torques"), DEFAULT_WIDTH, DEFAULT_HEIGHT)?;
//! # Ok::<(), kinodyn_viz::VizError>(())
//! ```

mod comparison;
mod decimate;
mod error;
mod figure;
mod raster;
mod render;
mod stroke;
mod viewer;
mod write;

/// The user guide's Rust blocks (`docs/guide.md`), run as doctests: this
/// crate has `kinodyn` as a dev-dependency, so they can use both crates.
/// Its command lines are checked by `crates/kinodyn-cli/tests/guide.rs`.
#[cfg(doctest)]
#[doc = include_str!("../../../docs/guide.md")]
pub struct UserGuide;

pub use comparison::{Compared, ZERO_DIFFERENCE_HALF_RANGE, comparison_figure};
pub use decimate::decimate_min_max;
pub use error::VizError;
pub use figure::{Figure, PALETTE, Panel, Series, SeriesStyle, TickFormat};
pub use raster::{
    Camera, FIT_FOV_Y_DEG, Ground, IDENTITY_POSE, MAX_GRID_LINES, Scene, SceneLine, SceneMesh,
    frame_lines, render_rgb, render_scene_png, render_scene_pngs, write_scene_png,
};
pub use viewer::{ViewerJoint, ViewerMesh, ViewerPlot, ViewerScene, viewer_html, write_viewer};
pub use write::{
    BitmapPool, DEFAULT_HEIGHT, DEFAULT_WIDTH, remove_unfinished_outputs, render_png, render_svg,
    write_both, write_both_pooled, write_png, write_svg,
};
