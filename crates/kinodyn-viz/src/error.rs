//! The crate's one error type.

use std::path::PathBuf;

/// Everything that can go wrong when a figure is checked, drawn or written.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum VizError {
    /// The figure has no panel to draw.
    #[error("figure '{figure}' has no panels")]
    NoPanels {
        /// The figure's title.
        figure: String,
    },
    /// `columns` is zero.
    #[error("figure '{figure}' has columns = 0; it needs at least one column")]
    NoColumns {
        /// The figure's title.
        figure: String,
    },
    /// The requested image is too small to hold the figure readably.
    #[error(
        "image size {width}x{height} is too small; each panel needs at least {min_panel_width}x{min_panel_height} pixels"
    )]
    ImageTooSmall {
        /// Requested width in pixels.
        width: u32,
        /// Requested height in pixels.
        height: u32,
        /// Minimum width of one panel in pixels.
        min_panel_width: u32,
        /// Minimum height of one panel in pixels.
        min_panel_height: u32,
    },
    /// A series' x and y have different lengths.
    #[error("series '{series}' in panel '{panel}': x has {x_len} values but y has {y_len}")]
    LengthMismatch {
        /// The panel's title.
        panel: String,
        /// The series' label.
        series: String,
        /// Length of x.
        x_len: usize,
        /// Length of y.
        y_len: usize,
    },
    /// A series has no point whose x and y are both finite (it is empty, or all NaN/inf).
    #[error(
        "series '{series}' in panel '{panel}' has no point with finite x and y ({len} values given)"
    )]
    NoFiniteData {
        /// The panel's title.
        panel: String,
        /// The series' label.
        series: String,
        /// How many values the series has.
        len: usize,
    },
    /// A panel's explicit y range is not finite or not increasing.
    #[error("panel '{panel}': y range [{min}, {max}] must be finite with min < max")]
    BadRange {
        /// The panel's title.
        panel: String,
        /// Lower end.
        min: f64,
        /// Upper end.
        max: f64,
    },
    /// Inputs to a figure helper do not fit together.
    #[error("{0}")]
    BadInput(String),
    /// The embedded font could not be registered with plotters.
    #[error("cannot register the embedded DejaVu Sans font with plotters")]
    Font,
    /// plotters failed while drawing.
    #[error("drawing failed: {0}")]
    Draw(String),
    /// PNG encoding failed.
    #[error("PNG encoding of {path} failed: {msg}")]
    Png {
        /// The file being written.
        path: PathBuf,
        /// The encoder's message.
        msg: String,
    },
    /// A file could not be written or renamed into place.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The file being written.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
}
