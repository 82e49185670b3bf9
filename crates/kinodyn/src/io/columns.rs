//! Column-oriented CSV writing: a header line and equal-length f64 columns,
//! shortest round-trip numbers (`zmij`, in `ryu`'s format), formatted in blocks
//! on rayon's threads.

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
    write_columns_shared_to(out, header, cols, None, file)
}

/// The text of columns that several files write (the study's time column,
/// and its Newton–Euler forces, which are the simulation's applied forces):
/// each distinct column (bit for bit) is formatted once, by the first file
/// that asks, and copied by the others.
#[derive(Default)]
pub struct SharedColumns {
    entries: std::sync::Mutex<Vec<SharedEntry>>,
}

/// A column's values (as bits, for the lookup) and its text, formed once.
type SharedEntry = (Vec<u64>, std::sync::Arc<std::sync::OnceLock<ColumnText>>);

/// Columns of more rows are formatted per file (their text could pass 4 GB).
const MAX_SHARED_ROWS: usize = u32::MAX as usize / (ROOM + 1);

/// A column as text: `bytes[ends[k - 1]..ends[k]]` is row k's number.
struct ColumnText {
    bytes: Vec<u8>,
    ends: Vec<u32>,
}

impl SharedColumns {
    /// An empty set.
    pub fn new() -> Self {
        Self::default()
    }

    /// The text of `values`, formatted now unless an equal column was.
    fn text_of(&self, values: &[f64]) -> std::sync::Arc<std::sync::OnceLock<ColumnText>> {
        let slot = {
            let mut entries = self.entries.lock().unwrap_or_else(|e| e.into_inner());
            let same = |bits: &Vec<u64>| {
                bits.len() == values.len()
                    && bits.iter().zip(values).all(|(b, v)| *b == v.to_bits())
            };
            match entries.iter().find(|(bits, _)| same(bits)) {
                Some((_, slot)) => slot.clone(),
                None => {
                    let slot = std::sync::Arc::new(std::sync::OnceLock::new());
                    entries.push((values.iter().map(|v| v.to_bits()).collect(), slot.clone()));
                    slot
                }
            }
        };
        // a second file asking meanwhile waits for this text
        slot.get_or_init(|| {
            let mut num = zmij::Buffer::new();
            let mut bytes = vec![0u8; values.len() * ROOM + ROOM];
            let mut ends = Vec::with_capacity(values.len());
            let mut pos = 0;
            for &v in values {
                pos += put_number(&mut bytes[pos..], &mut num, v);
                // fits: shared columns are shorter than MAX_SHARED_ROWS
                ends.push(pos as u32);
            }
            bytes.truncate(pos);
            ColumnText { bytes, ends }
        });
        slot
    }
}

/// [`write_columns_to`] taking the text of the columns numbered in `shared`
/// from a [`SharedColumns`] (the same bytes).
pub fn write_columns_shared_to(
    out: &mut dyn Write,
    header: &str,
    cols: &[&[f64]],
    shared: Option<(&SharedColumns, &[usize])>,
    file: &str,
) -> Result<()> {
    check_columns(cols, 0)?;
    let io = |cause| Error::Io {
        path: file.to_string(),
        cause,
    };
    let slots: Vec<_> = match shared {
        Some((set, which)) => (0..cols.len())
            .map(|c| {
                // the text's row ends are u32
                let fits = cols[c].len() < MAX_SHARED_ROWS;
                (fits && which.contains(&c)).then(|| set.text_of(cols[c]))
            })
            .collect(),
        None => vec![None; cols.len()],
    };
    let texts: Vec<Option<&ColumnText>> = slots
        .iter()
        .map(|s| s.as_ref().and_then(|s| s.get()))
        .collect();
    out.write_all(header.as_bytes()).map_err(io)?;
    out.write_all(b"\n").map_err(io)?;
    write_rows(out, cols, &texts, &mut Vec::new()).map_err(io)
}

/// Errors on columns of different lengths or a non-finite value (naming
/// the column and the row, counted from `first_row`).
fn check_columns(cols: &[&[f64]], first_row: usize) -> Result<()> {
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
                what: format!("column {} of row {}", c + 1, first_row + k + 1),
                value: col[k],
            });
        }
    }
    Ok(())
}

/// The rows of `cols` (checked) as CSV lines to `out`, in rounds of
/// `threads` blocks of rows: each block is formatted into its own reused
/// buffer of `bufs` (on rayon's threads when the machine has several cores:
/// no thread is started per round), then the buffers are written in order.
/// Small blocks keep the buffers small (fewer fresh pages).
fn write_rows(
    out: &mut dyn Write,
    cols: &[&[f64]],
    texts: &[Option<&ColumnText>],
    bufs: &mut Vec<(Vec<u8>, usize)>,
) -> std::io::Result<()> {
    const BLOCK: usize = 2048;
    let rows = cols.first().map_or(0, |c| c.len());
    let threads = rayon::current_num_threads()
        .clamp(1, 8)
        .min(rows.div_ceil(BLOCK))
        .max(1);
    // each block's bytes at most: per number ROOM, plus a comma or newline
    let block_bytes = BLOCK * cols.len().max(1) * (ROOM + 1);
    if bufs.len() < threads {
        bufs.resize_with(threads, || (Vec::new(), 0));
    }
    let bufs = &mut bufs[..threads];
    let mut k0 = 0;
    while k0 < rows {
        let format = |(j, (buf, len)): (usize, &mut (Vec<u8>, usize))| {
            let a = (k0 + j * BLOCK).min(rows);
            let b = (a + BLOCK).min(rows);
            *len = format_rows(cols, texts, a, b, buf, block_bytes);
        };
        if threads == 1 {
            format((0, &mut bufs[0]));
        } else {
            use rayon::prelude::*;
            bufs.par_iter_mut().enumerate().for_each(format);
        }
        for (buf, len) in bufs.iter() {
            out.write_all(&buf[..*len])?;
        }
        k0 += threads * BLOCK;
    }
    Ok(())
}

/// A column CSV file written a block of rows at a time, in bounded memory:
/// the bytes are those [`write_columns_csv`] writes for all the rows at
/// once. It goes to a temporary file moved into place by
/// [`ColumnsWriter::finish`]; dropped unfinished, it leaves nothing behind.
pub struct ColumnsWriter {
    file: super::AtomicFile,
    columns: usize,
    rows: usize,
    bufs: Vec<(Vec<u8>, usize)>,
}

impl ColumnsWriter {
    /// Starts `path` with its `header` line, for rows of `columns` numbers.
    /// Refuses an existing `path` unless `overwrite`.
    pub fn create(path: &Path, header: &str, columns: usize, overwrite: bool) -> Result<Self> {
        let mut file = super::AtomicFile::create(path, overwrite)?;
        let line = [header.as_bytes(), b"\n"].concat();
        file.writer().write_all(&line).map_err(|cause| Error::Io {
            path: file.shown.clone(),
            cause,
        })?;
        Ok(ColumnsWriter {
            file,
            columns,
            rows: 0,
            bufs: Vec::new(),
        })
    }

    /// Appends one row per index of `cols` (`columns` columns of one
    /// length). Errors as [`write_columns_to`] does, rows counted from the
    /// file's first.
    pub fn write_rows(&mut self, cols: &[&[f64]]) -> Result<()> {
        if cols.len() != self.columns {
            return Err(Error::InvalidArgument(format!(
                "{} columns given to a file of {}",
                cols.len(),
                self.columns
            )));
        }
        check_columns(cols, self.rows)?;
        let texts = vec![None; cols.len()];
        write_rows(self.file.writer(), cols, &texts, &mut self.bufs).map_err(|cause| {
            Error::Io {
                path: self.file.shown.clone(),
                cause,
            }
        })?;
        self.rows += cols.first().map_or(0, |c| c.len());
        Ok(())
    }

    /// Rows written so far.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Moves the finished file into place.
    pub fn finish(self) -> Result<()> {
        self.file.commit()
    }
}

/// The most bytes a number takes (`-2.2250738585072014e-308` is 24).
const ROOM: usize = 24;

/// Rows `a..b` of `cols` as CSV lines into `buf` (grown to `bytes` once and
/// kept at that length, so it is zero-filled only the first time); returns
/// the length written. Numbers are copied in fixed-size pieces, not by a
/// `memcpy` call per number.
fn format_rows(
    cols: &[&[f64]],
    texts: &[Option<&ColumnText>],
    a: usize,
    b: usize,
    buf: &mut Vec<u8>,
    bytes: usize,
) -> usize {
    if buf.len() < bytes {
        buf.resize(bytes, 0);
    }
    let mut num = zmij::Buffer::new();
    let mut pos = 0;
    for k in a..b {
        for (col, text) in cols.iter().zip(texts) {
            pos += match text {
                Some(t) => {
                    let start = if k == 0 { 0 } else { t.ends[k - 1] as usize };
                    let s = &t.bytes[start..t.ends[k] as usize];
                    put(&mut buf[pos..], s);
                    s.len()
                }
                None => put_number(&mut buf[pos..], &mut num, col[k]),
            };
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
    write_columns_csv_shared(path, header, cols, None, overwrite)
}

/// [`write_columns_csv`] with the text of the columns numbered in `shared`
/// taken from a [`SharedColumns`] ([`write_columns_shared_to`]).
pub fn write_columns_csv_shared(
    path: &Path,
    header: &str,
    cols: &[&[f64]],
    shared: Option<(&SharedColumns, &[usize])>,
    overwrite: bool,
) -> Result<()> {
    super::write_atomically(path, overwrite, |w, name| {
        write_columns_shared_to(w, header, cols, shared, name)
    })
}

#[cfg(test)]
mod tests {
    use super::{ROOM, put_number};

    /// Shared columns give the same bytes as formatting each file alone, and
    /// columns equal as numbers but not bit for bit (0.0, -0.0) stay apart.
    #[test]
    fn shared_columns_write_the_same_bytes() {
        use super::{SharedColumns, write_columns_shared_to, write_columns_to};
        let a: Vec<f64> = (0..5000).map(|k| k as f64 * 1e-5).collect();
        let b: Vec<f64> = (0..5000).map(|k| (k as f64).sin() * 1e-20).collect();
        let zeros = vec![0.0; 5000];
        let negative_zeros = vec![-0.0; 5000];
        let set = SharedColumns::new();
        for cols in [
            vec![&a[..], &b[..], &zeros[..]],
            vec![&b[..], &a[..], &negative_zeros[..]],
            vec![&zeros[..], &negative_zeros[..], &a[..]],
        ] {
            let (mut alone, mut shared) = (Vec::new(), Vec::new());
            write_columns_to(&mut alone, "x,y,z", &cols, "f").unwrap();
            write_columns_shared_to(&mut shared, "x,y,z", &cols, Some((&set, &[0, 1, 2])), "f")
                .unwrap();
            assert_eq!(alone, shared);
        }
    }

    /// A file written a block of rows at a time has the bytes of one
    /// written at once, and counts the rows of its errors from the start.
    #[test]
    fn columns_writer_writes_the_bytes_of_the_whole_file() {
        use super::{ColumnsWriter, write_columns_csv};
        let dir = std::env::temp_dir().join(format!("kinodyn-colw-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let a: Vec<f64> = (0..10_000).map(|k| k as f64 * 1e-4).collect();
        let b: Vec<f64> = (0..10_000).map(|k| (k as f64).sin() * 3e7).collect();
        write_columns_csv(&dir.join("whole.csv"), "a,b", &[&a, &b], true).unwrap();
        let whole = std::fs::read(dir.join("whole.csv")).unwrap();
        for block in [1, 7, 2048, 4097, 10_000] {
            let path = dir.join(format!("blocks-{block}.csv"));
            let mut w = ColumnsWriter::create(&path, "a,b", 2, false).unwrap();
            for k0 in (0..a.len()).step_by(block) {
                let k1 = (k0 + block).min(a.len());
                w.write_rows(&[&a[k0..k1], &b[k0..k1]]).unwrap();
            }
            assert_eq!(w.rows(), a.len());
            assert!(!path.exists(), "the file appears only when finished");
            w.finish().unwrap();
            assert_eq!(std::fs::read(&path).unwrap(), whole, "blocks of {block}");
        }
        let path = dir.join("bad.csv");
        let mut w = ColumnsWriter::create(&path, "a", 1, false).unwrap();
        w.write_rows(&[&[1.0, 2.0]]).unwrap();
        let e = w.write_rows(&[&[3.0, f64::NAN]]).unwrap_err();
        assert_eq!(e.to_string(), "column 1 of row 4 is not finite (NaN)");
        drop(w);
        let left: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().starts_with(".bad.csv"))
            .collect();
        assert!(
            left.is_empty() && !path.exists(),
            "an unfinished file leaves nothing"
        );
        assert!(ColumnsWriter::create(&dir.join("whole.csv"), "a", 1, false).is_err());
        std::fs::remove_dir_all(&dir).unwrap();
    }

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
