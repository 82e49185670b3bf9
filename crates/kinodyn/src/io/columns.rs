//! Column-oriented CSV writing: a header line and equal-length f64 columns,
//! shortest round-trip numbers (`zmij`, in `ryu`'s format), formatted in blocks
//! on several threads.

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
    // each block's bytes at most: per number ROOM, plus a comma or newline
    let block_bytes = BLOCK * cols.len().max(1) * (ROOM + 1);
    let mut bufs: Vec<(Vec<u8>, usize)> = (0..threads).map(|_| (Vec::new(), 0)).collect();
    let mut k0 = 0;
    while k0 < rows {
        if threads == 1 {
            let (buf, len) = &mut bufs[0];
            *len = format_rows(cols, k0, (k0 + BLOCK).min(rows), buf, block_bytes);
        } else {
            std::thread::scope(|scope| {
                for (j, (buf, len)) in bufs.iter_mut().enumerate() {
                    let a = (k0 + j * BLOCK).min(rows);
                    let b = (a + BLOCK).min(rows);
                    scope.spawn(move || *len = format_rows(cols, a, b, buf, block_bytes));
                }
            });
        }
        for (buf, len) in &bufs {
            out.write_all(&buf[..*len]).map_err(io)?;
        }
        k0 += threads * BLOCK;
    }
    Ok(())
}

/// The most bytes a number takes (`-2.2250738585072014e-308` is 24).
const ROOM: usize = 24;

/// Rows `a..b` of `cols` as CSV lines into `buf` (grown to `bytes` once and
/// kept at that length, so it is zero-filled only the first time); returns
/// the length written. Numbers are copied in fixed-size pieces, not by a
/// `memcpy` call per number.
fn format_rows(cols: &[&[f64]], a: usize, b: usize, buf: &mut Vec<u8>, bytes: usize) -> usize {
    if buf.len() < bytes {
        buf.resize(bytes, 0);
    }
    let mut num = zmij::Buffer::new();
    let mut pos = 0;
    for k in a..b {
        for col in cols {
            pos += put_number(&mut buf[pos..], &mut num, col[k]);
            buf[pos] = b',';
            pos += 1;
        }
        if !cols.is_empty() {
            // the last comma becomes the line end
            buf[pos - 1] = b'\n';
        } else {
            buf[pos] = b'\n';
            pos += 1;
        }
    }
    pos
}

/// `s` (at most [`ROOM`] bytes) to the start of `dst` (at least [`ROOM`]
/// long) by two or three overlapping fixed-size copies.
#[inline(always)]
fn put(dst: &mut [u8], s: &[u8]) {
    let l = s.len();
    if l >= 8 {
        dst[..8].copy_from_slice(&s[..8]);
        if l > 16 {
            dst[8..16].copy_from_slice(&s[8..16]);
        }
        dst[l - 8..l].copy_from_slice(&s[l - 8..]);
    } else if l >= 4 {
        dst[..4].copy_from_slice(&s[..4]);
        dst[l - 4..l].copy_from_slice(&s[l - 4..]);
    } else {
        for (d, &c) in dst.iter_mut().zip(s) {
            *d = c;
        }
    }
}

/// The shortest round-trip decimal of a finite `v` at the start of `dst` (at
/// least [`ROOM`] bytes), exactly as `ryu` writes it (`0.00001`, `2.5e-8`,
/// `1e16`); returns its length. zmij finds the same digits ~1.7 times
/// faster but writes a positive exponent as `e+16`; the `+` is dropped.
#[inline(always)]
fn put_number(dst: &mut [u8], num: &mut zmij::Buffer, v: f64) -> usize {
    let s = num.format_finite(v).as_bytes();
    // Only numbers of magnitude >= 1e16 get a positive exponent.
    if v.abs() >= 1e15
        && let Some(p) = s.iter().position(|&c| c == b'+')
    {
        dst[..p].copy_from_slice(&s[..p]);
        dst[p..s.len() - 1].copy_from_slice(&s[p + 1..]);
        s.len() - 1
    } else {
        put(dst, s);
        s.len()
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

#[cfg(test)]
mod tests {
    use super::{ROOM, put_number};

    /// Every number is written exactly as ryu writes it.
    #[test]
    fn numbers_are_written_as_ryu_writes_them() {
        let mut num = zmij::Buffer::new();
        let mut check = |v: f64| {
            if !v.is_finite() {
                return;
            }
            let mut buf = vec![0u8; ROOM];
            let len = put_number(&mut buf, &mut num, v);
            buf.truncate(len);
            let mut r = ryu::Buffer::new();
            assert_eq!(
                std::str::from_utf8(&buf).ok(),
                Some(r.format_finite(v)),
                "{v:e}"
            );
        };
        for v in [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.1,
            1e-5,
            0.00001,
            1e-7,
            2.5e-8,
            1e15,
            1e16,
            -1e16,
            1e17,
            1.2345678901234568e17,
            1e21,
            1e22,
            5e-324,
            1.7976931348623157e308,
            2.2250738585072014e-308,
            0.3,
            100.0,
            123456.789,
            9_999_999_999_999_998.0,
        ] {
            check(v);
        }
        let mut seed = 0x9e37_79b9_7f4a_7c15_u64;
        for i in 0..200_000u64 {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            check(f64::from_bits(seed));
            let decimal = (seed % 10_000_000) as f64 * 10f64.powi((seed >> 40) as i32 % 40 - 20);
            check(if i % 2 == 0 { decimal } else { -decimal });
        }
    }
}
