//! Trajectory and time-series CSV files (format: `docs/file-formats.md`).
//!
//! A trajectory file has one header line naming every column with its SI
//! unit in brackets, then one row per sample:
//!
//! ```text
//! t [s],q1 b1 [m],q2 theta2 [rad],...,qd1 b1 [m/s],...,qdd1 b1 [m/s^2],...,jerk1 b1 [m/s^3],...
//! 0.0,0.0,0.0,...
//! 1e-5,...
//! ```
//!
//! Numbers are written in the shortest form that reads back to the same
//! `f64` (the `ryu` algorithm), so writing and reading is lossless. The
//! reader matches columns by their key (`t`, `q<i>`, `qd<i>`, `qdd<i>`,
//! `jerk<i>`, 1-based joint numbers), checks the joint name and unit where
//! given, and reports the line (and column) of every problem. A time series
//! (e.g. a torque input) has `t [s]` and a given number of further columns.

use crate::error::{Error, Result};
use crate::model::{JointKind, Model};
use crate::trajectory::{JointTrajectory, SampledTrajectory};
use std::io::Write;
use std::path::Path;

/// The four per-joint quantities, their column keys and unit suffixes.
const QUANTITIES: [(&str, &str); 4] = [("q", ""), ("qd", "/s"), ("qdd", "/s^2"), ("jerk", "/s^3")];

fn unit(kind: JointKind, quantity: usize) -> String {
    format!("{}{}", kind.si_unit(), QUANTITIES[quantity].1)
}

/// The header line of a trajectory file for `model` (no newline):
/// `t [s],q1 b1 [m],...,qd1 b1 [m/s],...,qdd1 b1 [m/s^2],...,jerk1 b1 [m/s^3],...`.
pub fn trajectory_csv_header(model: &Model) -> String {
    let mut cells = vec!["t [s]".to_string()];
    for (k, (key, _)) in QUANTITIES.iter().enumerate() {
        for (i, j) in model.joints().iter().enumerate() {
            cells.push(format!("{key}{} {} [{}]", i + 1, j.name, unit(j.kind, k)));
        }
    }
    cells.join(",")
}

/// Writes `traj` as CSV to `out` (header line, then one row per sample;
/// shortest round-trip numbers). Errors if `traj` is not for `model`'s
/// number of joints, has a non-finite value, or writing fails.
pub fn write_trajectory_csv_to(
    traj: &SampledTrajectory,
    model: &Model,
    out: &mut dyn Write,
    file: &str,
) -> Result<()> {
    let n = model.dof();
    if traj.dof() != n {
        return Err(Error::InvalidArgument(format!(
            "the trajectory has {} joints, model `{}` {n}",
            traj.dof(),
            model.name()
        )));
    }
    let cols: Vec<&[f64]> = std::iter::once(traj.times())
        .chain((0..n).map(|i| traj.q(i)))
        .chain((0..n).map(|i| traj.qd(i)))
        .chain((0..n).map(|i| traj.qdd(i)))
        .chain((0..n).map(|i| traj.jerk(i)))
        .collect();
    super::columns::write_columns_to(out, &trajectory_csv_header(model), &cols, file)
}

/// Writes `traj` to `path` as a trajectory CSV file (see the module docs).
/// Refuses to replace an existing file unless `overwrite`; writes a
/// temporary file in the same directory and moves it into place.
///
/// ```
/// use kinodyn::trajectory::{sample, PolynomialProfile, PolynomialTrajectory};
/// use kinodyn::io::trajectory_csv::{read_trajectory_csv, write_trajectory_csv};
/// let m = kinodyn::library::scara();
/// let tr = PolynomialTrajectory::new(PolynomialProfile::Septic4567, &[0.0; 4], &[0.5, 1.0, -0.5, -0.05], 1.0)?;
/// let s = sample(&tr, 11)?;
/// let path = std::env::temp_dir().join(format!("kinodyn-doc-{}.csv", std::process::id()));
/// write_trajectory_csv(&s, &m, &path, true)?;
/// assert_eq!(read_trajectory_csv(&path, &m)?, s);
/// # std::fs::remove_file(&path).ok();
/// # Ok::<(), kinodyn::Error>(())
/// ```
pub fn write_trajectory_csv(
    traj: &SampledTrajectory,
    model: &Model,
    path: &Path,
    overwrite: bool,
) -> Result<()> {
    super::write_atomically(path, overwrite, |w, name| {
        write_trajectory_csv_to(traj, model, w, name)
    })
}

/// A cell of the header: its text, key, joint name and unit, as written.
struct HeaderCell<'a> {
    text: &'a str,
    key: &'a str,
    name: Option<&'a str>,
    unit: Option<&'a str>,
}

fn header_cell(text: &str) -> HeaderCell<'_> {
    let t = text.trim();
    let (head, unit) = match (t.rfind('['), t.ends_with(']')) {
        (Some(i), true) => (t[..i].trim(), Some(t[i + 1..t.len() - 1].trim())),
        _ => (t, None),
    };
    let mut words = head.split_whitespace();
    HeaderCell {
        text: t,
        key: words.next().unwrap_or(""),
        name: words.next(),
        unit,
    }
}

/// A numeric CSV table: header cells and columns, with the file line of each row.
struct Table<'a> {
    file: &'a str,
    header_line: usize,
    header: Vec<&'a str>,
    columns: Vec<Vec<f64>>,
}

fn parse_err(file: &str, line: usize, msg: impl Into<String>) -> Error {
    Error::Parse {
        file: file.to_string(),
        line: Some(line),
        msg: msg.into(),
    }
}

/// Reads the header and every row: the cell count of each row, numbers,
/// finiteness, strictly increasing time in the first column, >= 2 rows.
/// Blank lines and lines starting with `#` are skipped.
fn parse_table<'a>(text: &'a str, file: &'a str) -> Result<Table<'a>> {
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim_end_matches('\r')))
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let Some((header_line, header_text)) = lines.next() else {
        return Err(Error::Parse {
            file: file.to_string(),
            line: None,
            msg: "the file is empty (expected a header line such as `t [s],q1 ...`)".into(),
        });
    };
    let header: Vec<&str> = header_text.split(',').map(str::trim).collect();
    let ncol = header.len();
    let mut columns: Vec<Vec<f64>> = vec![Vec::new(); ncol];
    let mut prev: Option<(usize, f64)> = None;
    for (line, l) in lines {
        let mut count = 0;
        for (c, cell) in l.split(',').enumerate() {
            count += 1;
            if c >= ncol {
                continue;
            }
            let cell = cell.trim();
            let v: f64 = cell.parse().map_err(|_| {
                let what = if cell.is_empty() {
                    "the cell is empty (every cell needs a number)".to_string()
                } else {
                    format!("`{cell}` is not a number")
                };
                parse_err(
                    file,
                    line,
                    format!("column {} (`{}`): {what}", c + 1, header[c]),
                )
            })?;
            if !v.is_finite() {
                return Err(parse_err(
                    file,
                    line,
                    format!(
                        "column {} (`{}`): `{cell}` is not finite (NaN and infinity are not allowed)",
                        c + 1,
                        header[c]
                    ),
                ));
            }
            columns[c].push(v);
        }
        if count != ncol {
            return Err(parse_err(
                file,
                line,
                format!("{count} cells, but the header (line {header_line}) has {ncol} columns"),
            ));
        }
        let t = columns[0][columns[0].len() - 1];
        if let Some((pl, pt)) = prev {
            if t == pt {
                return Err(parse_err(
                    file,
                    line,
                    format!("time {t} s repeats the time of line {pl}; times must increase"),
                ));
            }
            if t < pt {
                return Err(parse_err(
                    file,
                    line,
                    format!("time {t} s is earlier than {pt} s on line {pl}; times must increase"),
                ));
            }
        }
        prev = Some((line, t));
    }
    let rows = columns[0].len();
    if rows < 2 {
        let found = match prev {
            None => format!("only a header line (line {header_line}), no data rows"),
            Some((l, _)) => format!("only 1 data row (line {l})"),
        };
        return Err(Error::Parse {
            file: file.to_string(),
            line: None,
            msg: format!("{found}; a trajectory or time series needs at least 2"),
        });
    }
    Ok(Table {
        file,
        header_line,
        header,
        columns,
    })
}

impl Table<'_> {
    fn err(&self, msg: impl Into<String>) -> Error {
        parse_err(self.file, self.header_line, msg)
    }
    /// The first column must be `t` (unit `s` if given).
    fn check_time_column(&self) -> Result<()> {
        let h = header_cell(self.header[0]);
        if h.key != "t" || h.name.is_some() {
            return Err(self.err(format!(
                "the first column must be the time `t [s]`, found `{}`",
                h.text
            )));
        }
        if let Some(u) = h.unit {
            if u != "s" {
                return Err(self.err(format!(
                    "column 1 (`{}`): time must be in s (the file is SI), found [{u}]",
                    h.text
                )));
            }
        }
        Ok(())
    }
}

/// Parses trajectory CSV text (see [`read_trajectory_csv`]); `file` names it in errors.
pub fn parse_trajectory_csv(text: &str, file: &str, model: &Model) -> Result<SampledTrajectory> {
    let table = parse_table(text, file)?;
    table.check_time_column()?;
    let n = model.dof();
    let joints = model.joints();
    // slot[k][i]: column index of quantity k of joint i
    let mut slot: Vec<Vec<Option<usize>>> = vec![vec![None; n]; 4];
    for (c, text) in table.header.iter().enumerate().skip(1) {
        let h = header_cell(text);
        let parsed = QUANTITIES
            .iter()
            .enumerate()
            .rev()
            .find_map(|(k, (key, _))| {
                let num = h.key.strip_prefix(key)?;
                let i: usize = num.parse().ok()?;
                (i >= 1 && i <= n).then(|| (k, i - 1))
            });
        let Some((k, i)) = parsed else {
            return Err(table.err(format!(
                "column {} (`{}`) is not a trajectory column: expected t, q1..q{n}, qd1..qd{n}, qdd1..qdd{n} or jerk1..jerk{n} \
                 for the {n} joints of `{}`",
                c + 1,
                h.text,
                model.name()
            )));
        };
        if let Some(name) = h.name {
            if name != joints[i].name {
                return Err(table.err(format!(
                    "column {} (`{}`): joint {} of `{}` is `{}`, not `{name}`",
                    c + 1,
                    h.text,
                    i + 1,
                    model.name(),
                    joints[i].name
                )));
            }
        }
        let want = unit(joints[i].kind, k);
        if let Some(u) = h.unit {
            if u != want {
                return Err(table.err(format!(
                    "column {} (`{}`): the unit must be {want} (the file is SI), found [{u}]",
                    c + 1,
                    h.text
                )));
            }
        }
        if let Some(first) = slot[k][i] {
            return Err(table.err(format!(
                "column {} (`{}`) repeats column {}",
                c + 1,
                h.text,
                first + 1
            )));
        }
        slot[k][i] = Some(c);
    }
    let name_of = |k: usize, i: usize| {
        format!(
            "{}{} {} [{}]",
            QUANTITIES[k].0,
            i + 1,
            joints[i].name,
            unit(joints[i].kind, k)
        )
    };
    let has_jerk = slot[3].iter().any(Option::is_some);
    let missing: Vec<String> = (0..if has_jerk { 4 } else { 3 })
        .flat_map(|k| (0..n).map(move |i| (k, i)))
        .filter(|&(k, i)| slot[k][i].is_none())
        .map(|(k, i)| format!("`{}`", name_of(k, i)))
        .collect();
    if !missing.is_empty() {
        return Err(table.err(format!("missing columns: {}", missing.join(", "))));
    }
    let rows = table.columns[0].len();
    let mut cols: [Vec<f64>; 4] = Default::default();
    for (k, col) in cols.iter_mut().enumerate() {
        col.reserve(n * rows);
        for c in &slot[k] {
            match c {
                Some(c) => col.extend_from_slice(&table.columns[*c]),
                None => col.resize(col.len() + rows, 0.0),
            }
        }
    }
    let [q, qd, qdd, jerk] = cols;
    let mut columns = table.columns;
    let t = std::mem::take(&mut columns[0]);
    SampledTrajectory::from_columns(n, t, q, qd, qdd, jerk)
}

/// Reads a trajectory CSV file for `model`: the columns `t`, `q<i>`, `qd<i>`,
/// `qdd<i>` for every joint are required, in any order; the `jerk<i>` columns
/// are optional (all or none; zero when absent). Headers may give the joint
/// name and the SI unit (`q2 theta2 [rad]`); both are checked where given.
///
/// Errors ([`Error::Parse`] with the file and, where it applies, the line):
/// missing columns (named), unknown or repeated columns, a wrong joint name
/// or unit, a row with the wrong number of cells (its line), a cell that is
/// not a number or not finite (line and column), a time that repeats or
/// goes back (its line), fewer than 2 rows; [`Error::Io`] if the file cannot
/// be read.
pub fn read_trajectory_csv(path: &Path, model: &Model) -> Result<SampledTrajectory> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|cause| Error::Io {
        path: name.clone(),
        cause,
    })?;
    parse_trajectory_csv(&text, &name, model)
}

/// A table of values over time, e.g. joint torques for a simulation: times
/// and `columns` series of the same length (column storage).
#[derive(Clone, Debug, PartialEq)]
pub struct TimeSeries {
    names: Vec<String>,
    t: Vec<f64>,
    values: Vec<f64>,
}

impl TimeSeries {
    /// Number of rows.
    pub fn len(&self) -> usize {
        self.t.len()
    }
    /// True when there are no rows (never, for a series read from a file).
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
    /// Number of value columns (not counting `t`).
    pub fn columns(&self) -> usize {
        self.names.len()
    }
    /// The header cells of the value columns, as written.
    pub fn names(&self) -> &[String] {
        &self.names
    }
    /// The times, s, strictly increasing.
    pub fn times(&self) -> &[f64] {
        &self.t
    }
    /// Value column `c` (0-based, not counting `t`). Panics if `c >= columns()`.
    pub fn column(&self, c: usize) -> &[f64] {
        let n = self.t.len();
        &self.values[c * n..(c + 1) * n]
    }
    /// Linear interpolation of every column at time `t` into `out` (sized
    /// `columns()`); before the first time or after the last, the end row is
    /// held. Does not allocate. Panics if `out` has the wrong length.
    pub fn value_at(&self, t: f64, out: &mut [f64]) {
        assert_eq!(out.len(), self.names.len(), "value_at: wrong output length");
        let n = self.t.len();
        let (k, u) = if t.is_nan() || t <= self.t[0] {
            (0, 0.0)
        } else if t >= self.t[n - 1] {
            (n - 2, 1.0)
        } else {
            let k = self.t.partition_point(|&tk| tk <= t) - 1;
            (k, (t - self.t[k]) / (self.t[k + 1] - self.t[k]))
        };
        for (c, o) in out.iter_mut().enumerate() {
            let col = &self.values[c * n..(c + 1) * n];
            *o = (1.0 - u) * col[k] + u * col[k + 1];
        }
    }
}

/// Parses time-series CSV text (see [`read_time_series_csv`]); `file` names it in errors.
pub fn parse_time_series_csv(
    text: &str,
    file: &str,
    expected_columns: usize,
) -> Result<TimeSeries> {
    let table = parse_table(text, file)?;
    table.check_time_column()?;
    let found = table.header.len() - 1;
    if found != expected_columns {
        return Err(Error::ColumnCount {
            file: file.to_string(),
            line: table.header_line,
            expected: expected_columns,
            found,
            header: table.header.join(","),
            columns: None,
        });
    }
    let names = table.header[1..].iter().map(|s| s.to_string()).collect();
    let mut columns = table.columns.into_iter();
    let t = columns.next().unwrap_or_default();
    let values = columns.flatten().collect();
    Ok(TimeSeries { names, t, values })
}

/// Reads a time-series CSV file: a header whose first column is `t [s]` (or
/// `t`) followed by exactly `expected_columns` value columns (any names, SI
/// values; e.g. one torque per joint, `tau1 [N],tau2 [N m],...`), then rows.
///
/// Errors: those of [`read_trajectory_csv`] for rows, cells and times, a
/// first column that is not the time, and a wrong number of value columns
/// ([`Error::ColumnCount`]).
pub fn read_time_series_csv(path: &Path, expected_columns: usize) -> Result<TimeSeries> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|cause| Error::Io {
        path: name.clone(),
        cause,
    })?;
    parse_time_series_csv(&text, &name, expected_columns)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn joint_number_zero_is_an_unknown_column_not_an_overflow() {
        // found by the trajectory_csv fuzz target: `qdd0` subtracted 1 from 0
        let m = crate::library::scara();
        let text = "t [s],q1 b1 [m],qdd0 b1 [m/s^2]\n0,0,0\n1,0,0\n";
        let e = parse_trajectory_csv(text, "t.csv", &m)
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("column 3 (`qdd0 b1 [m/s^2]`) is not a trajectory column"),
            "{e}"
        );
    }
}
