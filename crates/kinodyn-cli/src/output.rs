//! The one place that prints: aligned tables, display units, JSON.

use kinodyn::JointKind;
use std::io::Write;

/// How human-readable output shows lengths and angles (JSON is always SI).
#[derive(Clone, Copy, Debug)]
pub struct Display {
    /// Metres per shown length unit (0.001 for mm).
    pub length_scale: f64,
    /// Name of the shown length unit.
    pub length_unit: &'static str,
    /// Show angles in degrees (else radians).
    pub degrees: bool,
}

impl Display {
    /// mm and deg, the report's units, unless `si`.
    pub fn new(si: bool) -> Self {
        if si {
            Display {
                length_scale: 1.0,
                length_unit: "m",
                degrees: false,
            }
        } else {
            Display {
                length_scale: 1e-3,
                length_unit: "mm",
                degrees: true,
            }
        }
    }
    /// A length in the shown unit.
    pub fn length(&self, m: f64) -> f64 {
        m / self.length_scale
    }
    /// An angle in the shown unit.
    pub fn angle(&self, rad: f64) -> f64 {
        if self.degrees { rad.to_degrees() } else { rad }
    }
    /// The shown angle unit.
    pub fn angle_unit(&self) -> &'static str {
        if self.degrees { "deg" } else { "rad" }
    }
    /// A joint value in its shown unit.
    pub fn joint(&self, kind: JointKind, v: f64) -> f64 {
        self.coordinate(kind, 0, v)
    }
    /// The shown unit of a joint.
    pub fn joint_unit(&self, kind: JointKind) -> &'static str {
        self.coordinate_unit(kind, 0)
    }
    /// Configuration coordinate `k` of a joint in its shown unit (lengths
    /// and angles converted, quaternion and `cos`, `sin` parts as they are).
    pub fn coordinate(&self, kind: JointKind, k: usize, v: f64) -> f64 {
        match kind.coordinate_unit(k) {
            "m" => self.length(v),
            "rad" => self.angle(v),
            _ => v,
        }
    }
    /// The shown unit of configuration coordinate `k` of a joint (`""` for a
    /// pure number).
    pub fn coordinate_unit(&self, kind: JointKind, k: usize) -> &'static str {
        match kind.coordinate_unit(k) {
            "m" => self.length_unit,
            "rad" => self.angle_unit(),
            _ => "",
        }
    }
}

/// A number with `decimals` places, never `-0.0000`.
pub fn num(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_string()
    } else {
        s
    }
}

/// A number in scientific notation, for small residuals.
pub fn sci(v: f64) -> String {
    format!("{v:.3e}")
}

/// An aligned text table: a column whose body cells are all numbers is
/// right-aligned, any other column left-aligned.
pub struct Table {
    rows: Vec<Vec<String>>,
}

impl Table {
    /// A table with a header row.
    pub fn new<S: Into<String>>(header: impl IntoIterator<Item = S>) -> Self {
        Table {
            rows: vec![header.into_iter().map(Into::into).collect()],
        }
    }
    /// Appends a row.
    pub fn row<S: Into<String>>(&mut self, cells: impl IntoIterator<Item = S>) {
        self.rows.push(cells.into_iter().map(Into::into).collect());
    }
    /// The table as text lines, with a rule under the header.
    pub fn render(&self) -> String {
        let ncol = self.rows.iter().map(Vec::len).max().unwrap_or(0);
        let mut width = vec![0; ncol];
        for r in &self.rows {
            for (c, cell) in r.iter().enumerate() {
                width[c] = width[c].max(cell.chars().count());
            }
        }
        let numeric: Vec<bool> = (0..ncol)
            .map(|c| {
                self.rows[1..].iter().filter_map(|r| r.get(c)).all(|cell| {
                    let t = cell.trim();
                    t.is_empty() || t.parse::<f64>().is_ok() || t == "-"
                })
            })
            .collect();
        let mut out = String::new();
        for (k, r) in self.rows.iter().enumerate() {
            let mut line = String::new();
            for (c, cell) in r.iter().enumerate() {
                let pad = width[c] - cell.chars().count();
                if c > 0 {
                    line.push_str("  ");
                }
                if numeric[c] {
                    line.push_str(&" ".repeat(pad));
                    line.push_str(cell);
                } else {
                    line.push_str(cell);
                    line.push_str(&" ".repeat(pad));
                }
            }
            out.push_str(line.trim_end());
            out.push('\n');
            if k == 0 {
                let total: usize = width.iter().sum::<usize>() + 2 * ncol.saturating_sub(1);
                out.push_str(&"-".repeat(total));
                out.push('\n');
            }
        }
        out
    }
}

/// Writes text to stdout. A closed pipe (`| head`) is not an error.
pub fn print(text: &str) -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    match out.write_all(text.as_bytes()).and_then(|_| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        r => Ok(r?),
    }
}

/// Writes `warning: TEXT` to stderr (never to stdout, so `--json` stays parseable).
pub fn warn(text: &str) {
    let mut err = std::io::stderr().lock();
    let _ = writeln!(err, "warning: {text}");
}

/// Prints a JSON value, pretty, with a trailing newline.
pub fn print_json(value: &serde_json::Value) -> anyhow::Result<()> {
    print(&(serde_json::to_string_pretty(value)? + "\n"))
}

/// JSON of a matrix as row-major nested arrays.
pub fn json_matrix(m: &kinodyn::math::DMat) -> serde_json::Value {
    serde_json::Value::from(
        (0..m.nrows())
            .map(|r| {
                (0..m.ncols())
                    .map(|c| m[(r, c)] + 0.0)
                    .collect::<Vec<f64>>()
            })
            .collect::<Vec<_>>(),
    )
}

/// A matrix as an aligned block with row and column labels.
pub fn matrix_table(
    m: &kinodyn::math::DMat,
    rows: &[String],
    cols: &[String],
    decimals: usize,
) -> String {
    let mut t = Table::new(std::iter::once(String::new()).chain(cols.iter().cloned()));
    for r in 0..m.nrows() {
        t.row(
            std::iter::once(rows[r].clone())
                .chain((0..m.ncols()).map(|c| num(m[(r, c)], decimals))),
        );
    }
    t.render()
}
