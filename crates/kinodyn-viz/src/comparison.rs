//! The comparison figure: two methods overlaid, their difference beneath.

use std::borrow::Cow;

use crate::error::VizError;
use crate::figure::{Figure, Panel, Series, SeriesStyle, TickFormat};

/// One quantity computed by two methods, e.g. the torque of one joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Compared<'a> {
    /// Symbol of the quantity, e.g. `"tau2"` or `"f1"`.
    pub name: &'a str,
    /// Its unit, e.g. `"N m"` or `"N"`.
    pub unit: &'a str,
    /// Values by method A, one per x sample.
    pub a: &'a [f64],
    /// Values by method B, one per x sample.
    pub b: &'a [f64],
}

/// Half-width of the y range of a difference that is exactly zero everywhere.
pub const ZERO_DIFFERENCE_HALF_RANGE: f64 = 1e-15;

/// Build the figure that compares methods A and B: for every quantity a panel
/// with A (solid, thick) and B (dashed, thin, on top) overlaid, and directly
/// beneath it a smaller panel with A − B on its own axis with scientific tick
/// labels and a note giving max |A − B| (in the unit of the y label), or "identically 0" (then the range is
/// ±[`ZERO_DIFFERENCE_HALF_RANGE`]).
///
/// `columns` quantities sit side by side; an incomplete last row is padded
/// with blank cells so each difference stays under its own quantity.
///
/// Errors: no quantities, `columns == 0`, or an `a`/`b` whose length is not `x.len()`.
///
/// ```
/// let t = [0.0, 0.5, 1.0];
/// let a = [1.0, 2.0, 3.0];
/// let b = [1.0, 2.0, 3.0 + 1e-12];
/// let q = kinodyn_viz::Compared { name: "tau2", unit: "N m", a: &a, b: &b };
/// let fig = kinodyn_viz::comparison_figure("Torques", "t [s]", &t, "Lagrange", "RNEA", &[q], 1)?;
/// assert_eq!(fig.panels.len(), 2);
/// assert_eq!(fig.panels[1].y_label, "Δ [N m]");
/// # Ok::<(), kinodyn_viz::VizError>(())
/// ```
pub fn comparison_figure<'a>(
    title: &str,
    x_label: &str,
    x: &'a [f64],
    method_a: &str,
    method_b: &str,
    quantities: &[Compared<'a>],
    columns: usize,
) -> Result<Figure<'a>, VizError> {
    if quantities.is_empty() {
        return Err(VizError::BadInput(format!(
            "comparison figure '{title}' has no quantities"
        )));
    }
    if columns == 0 {
        return Err(VizError::NoColumns {
            figure: title.to_string(),
        });
    }
    for q in quantities {
        if q.a.len() != x.len() || q.b.len() != x.len() {
            return Err(VizError::BadInput(format!(
                "comparison of '{}': x has {} values, {method_a} has {}, {method_b} has {}",
                q.name,
                x.len(),
                q.a.len(),
                q.b.len()
            )));
        }
    }

    let columns = columns.min(quantities.len());
    let mut panels = Vec::new();
    for chunk in quantities.chunks(columns) {
        let mut diffs = Vec::new();
        for q in chunk {
            panels.push(overlay_panel(q, x, method_a, method_b));
            diffs.push(difference_panel(q, x, method_a, method_b));
        }
        for _ in chunk.len()..columns {
            panels.push(Panel::blank());
            diffs.push(Panel::blank());
        }
        panels.extend(diffs);
    }
    Ok(Figure::new(title, x_label, panels, columns))
}

fn overlay_panel<'a>(q: &Compared<'a>, x: &'a [f64], method_a: &str, method_b: &str) -> Panel<'a> {
    Panel::new(
        format!("{}: {method_a} and {method_b}", q.name),
        format!("{} [{}]", q.name, q.unit),
        vec![
            Series::new(method_a, x, q.a, SeriesStyle::solid_thick(0)),
            Series::new(method_b, x, q.b, SeriesStyle::dashed(1)),
        ],
    )
}

fn difference_panel<'a>(
    q: &Compared<'a>,
    x: &'a [f64],
    method_a: &str,
    method_b: &str,
) -> Panel<'a> {
    let diff: Vec<f64> = q.a.iter().zip(q.b).map(|(a, b)| a - b).collect();
    let max_abs = diff
        .iter()
        .filter(|d| d.is_finite())
        .fold(0.0_f64, |m, d| m.max(d.abs()));
    let label = format!("{method_a} − {method_b}");
    let mut panel = Panel::new(
        format!("{}: {label}", q.name),
        format!("Δ [{}]", q.unit),
        vec![Series::new(
            label,
            x,
            Cow::Owned(diff),
            SeriesStyle::solid(2),
        )],
    );
    panel.y_ticks = TickFormat::Scientific;
    panel.relative_height = 0.6;
    if max_abs == 0.0 {
        panel.y_range = Some((-ZERO_DIFFERENCE_HALF_RANGE, ZERO_DIFFERENCE_HALF_RANGE));
        panel.note = Some("identically 0".to_string());
    } else {
        panel.note = Some(format!("max |Δ| = {max_abs:.1e}"));
    }
    panel
}
