//! What a figure is: plain data, no drawing.

use std::borrow::Cow;

/// The Okabe–Ito colour-blind-safe palette, in the order series use it
/// (blue, vermillion, bluish green, orange, reddish purple, sky blue, black,
/// yellow). [`SeriesStyle::color`] indexes it, wrapping around.
pub const PALETTE: [(u8, u8, u8); 8] = [
    (0, 114, 178),
    (213, 94, 0),
    (0, 158, 115),
    (230, 159, 0),
    (204, 121, 167),
    (86, 180, 233),
    (0, 0, 0),
    (240, 228, 66),
];

/// How one series is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeriesStyle {
    /// Index into [`PALETTE`] (taken modulo its length).
    pub color: usize,
    /// Dashed line; use it for a series drawn on top of another, so that two
    /// curves lying exactly on each other both stay visible.
    pub dashed: bool,
    /// Line width in pixels for a 1600 x 1200 image; scaled with the image size.
    pub width: f64,
}

impl SeriesStyle {
    /// A solid line of the normal width (2.5 px at 1600 x 1200).
    pub fn solid(color: usize) -> Self {
        Self {
            color,
            dashed: false,
            width: 2.5,
        }
    }

    /// A thick solid line (5 px), meant to lie under a dashed one.
    pub fn solid_thick(color: usize) -> Self {
        Self {
            color,
            dashed: false,
            width: 5.0,
        }
    }

    /// A dashed line of the normal width (2.5 px).
    pub fn dashed(color: usize) -> Self {
        Self {
            color,
            dashed: true,
            width: 2.5,
        }
    }
}

impl Default for SeriesStyle {
    /// Solid, first palette colour, normal width.
    fn default() -> Self {
        Self::solid(0)
    }
}

/// One curve: y against x, with a legend label.
///
/// `x` and `y` are borrowed from the caller's columns or owned (a computed
/// difference, say); both must have the same length.
#[derive(Debug, Clone, PartialEq)]
pub struct Series<'a> {
    /// Legend label (shown when the panel has more than one series).
    pub label: String,
    /// Abscissae, usually time in seconds; non-decreasing for decimation to apply.
    pub x: Cow<'a, [f64]>,
    /// Ordinates; NaN and infinite values are skipped.
    pub y: Cow<'a, [f64]>,
    /// Colour, dash and width.
    pub style: SeriesStyle,
}

impl<'a> Series<'a> {
    /// A series with the given label, data and style.
    pub fn new(
        label: impl Into<String>,
        x: impl Into<Cow<'a, [f64]>>,
        y: impl Into<Cow<'a, [f64]>>,
        style: SeriesStyle,
    ) -> Self {
        Self {
            label: label.into(),
            x: x.into(),
            y: y.into(),
            style,
        }
    }
}

/// How tick labels of an axis are written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TickFormat {
    /// Plain decimals, switching to scientific notation for very large or small values.
    #[default]
    Auto,
    /// Always scientific (`-2.5e-12`), for differences near round-off.
    Scientific,
}

/// One plot of a figure: its own y axis, title and series.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel<'a> {
    /// Title above the plot.
    pub title: String,
    /// y axis label with its unit, e.g. `"tau2 [N m]"`.
    pub y_label: String,
    /// The curves.
    pub series: Vec<Series<'a>>,
    /// Fixed y range; `None` fits the data with a small margin.
    pub y_range: Option<(f64, f64)>,
    /// Tick label format of the y axis.
    pub y_ticks: TickFormat,
    /// A short note written inside the plot, top left (e.g. `"identically 0"`).
    pub note: Option<String>,
    /// Height of this panel's row relative to a normal row (1.0); a row takes
    /// the largest value of its panels.
    pub relative_height: f64,
}

impl<'a> Panel<'a> {
    /// A panel with automatic y range, plain ticks, no note and normal height.
    pub fn new(
        title: impl Into<String>,
        y_label: impl Into<String>,
        series: Vec<Series<'a>>,
    ) -> Self {
        Self {
            title: title.into(),
            y_label: y_label.into(),
            series,
            y_range: None,
            y_ticks: TickFormat::Auto,
            note: None,
            relative_height: 1.0,
        }
    }

    /// An empty cell of the grid: nothing is drawn there.
    pub fn blank() -> Self {
        Self::new("", "", Vec::new())
    }

    /// True for a panel made by [`Panel::blank`] (no series, no title, no label, no note).
    pub fn is_blank(&self) -> bool {
        self.series.is_empty()
            && self.title.is_empty()
            && self.y_label.is_empty()
            && self.note.is_none()
    }
}

/// A grid of panels sharing one x quantity (and one x range, so time axes line up).
#[derive(Debug, Clone, PartialEq)]
pub struct Figure<'a> {
    /// Title at the top of the image.
    pub title: String,
    /// x axis label with its unit, e.g. `"t [s]"`; written under the bottom row.
    pub x_label: String,
    /// Panels, filled in row by row.
    pub panels: Vec<Panel<'a>>,
    /// Number of panel columns (at least 1).
    pub columns: usize,
}

impl<'a> Figure<'a> {
    /// A figure with the given title, x label, panels and column count.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        panels: Vec<Panel<'a>>,
        columns: usize,
    ) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            panels,
            columns,
        }
    }

    /// Number of panel rows.
    pub fn rows(&self) -> usize {
        if self.columns == 0 {
            0
        } else {
            self.panels.len().div_ceil(self.columns)
        }
    }
}
