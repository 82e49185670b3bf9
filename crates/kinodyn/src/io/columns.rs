//! Column-oriented CSV writing: a header line and equal-length f64 columns,
//! shortest round-trip numbers (`ryu`), formatted in blocks on several threads.

use crate::error::{Error, Result};
use std::io::Write;
use std::path::Path;

/// Writes `header` then one row per index of `cols` (all the same length) to
/// `out`. Errors on a non-finite value (naming column and row), on columns of
/// different lengths, or when writing fails (`file` names it).
pub fn write_columns_to(
    out: &mut dyn Write,
    header: &str,
    cols: &[&[f64]],
    file: &str,
) -> Result<()> {
    let rows = cols.first().map_or(0, |c| c.len());
    if let Some(c) = cols.iter().position(|c| c.len() != rows) {
        return Err(Error::InvalidArgument(format!(
            "column {} has {} rows, column 1 has {rows}",
            c + 1,
            cols[c].len()
        )));
    }
    for (c, col) in cols.iter().enumerate() {
        if let Some(k) = col.iter().position(|v| !v.is_finite()) {
            return Err(Error::NotFinite {
                what: format!("column {} of row {}", c + 1, k + 1),
                value: col[k],
            });
        }
    }
    let io = |cause| Error::Io {
        path: file.to_string(),
        cause,
    };
    out.write_all(header.as_bytes()).map_err(io)?;
    out.write_all(b"\n").map_err(io)?;
    // Rounds of `threads` blocks of rows: each block is formatted into its
    // own reused buffer (in parallel when the machine has several cores),
    // then the buffers are written in order.
    const BLOCK: usize = 8192;
    let threads = std::thread::available_parallelism()
        .map_or(1, |t| t.get())
        .clamp(1, 8)
        .min(rows.div_ceil(BLOCK))
        .max(1);
    let mut bufs: Vec<Vec<u8>> = (0..threads)
        .map(|_| Vec::with_capacity(BLOCK * 20 * cols.len()))
        .collect();
    let mut k0 = 0;
    while k0 < rows {
        if threads == 1 {
            format_rows(cols, k0, (k0 + BLOCK).min(rows), &mut bufs[0]);
        } else {
            std::thread::scope(|scope| {
                for (j, buf) in bufs.iter_mut().enumerate() {
                    let a = (k0 + j * BLOCK).min(rows);
                    let b = (a + BLOCK).min(rows);
                    scope.spawn(move || format_rows(cols, a, b, buf));
                }
            });
        }
        for buf in &bufs {
            out.write_all(buf).map_err(io)?;
        }
        k0 += threads * BLOCK;
    }
    Ok(())
}

/// Rows `a..b` of `cols` as CSV lines into `buf` (cleared first).
fn format_rows(cols: &[&[f64]], a: usize, b: usize, buf: &mut Vec<u8>) {
    buf.clear();
    let mut num = ryu::Buffer::new();
    for k in a..b {
        for (c, col) in cols.iter().enumerate() {
            if c > 0 {
                buf.push(b',');
            }
            buf.extend_from_slice(num.format_finite(col[k]).as_bytes());
        }
        buf.push(b'\n');
    }
}

/// Writes a column CSV file atomically (temporary file renamed into place);
/// refuses to replace an existing file unless `overwrite`.
pub fn write_columns_csv(
    path: &Path,
    header: &str,
    cols: &[&[f64]],
    overwrite: bool,
) -> Result<()> {
    super::write_atomically(path, overwrite, |w, name| {
        write_columns_to(w, header, cols, name)
    })
}
