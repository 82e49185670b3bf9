//! PNG and SVG files, written to a temporary name and renamed into place.

use std::ffi::OsString;
use std::fs;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use multiversion::multiversion;
use plotters::prelude::{BitMapBackend, IntoDrawingArea, SVGBackend};

use crate::error::VizError;
use crate::figure::Figure;
use crate::render::{self, Prepared};
use crate::stroke::FastLines;

/// Default image width in pixels (for a figure of about four panels).
pub const DEFAULT_WIDTH: u32 = 1600;
/// Default image height in pixels.
pub const DEFAULT_HEIGHT: u32 = 1200;

/// Draw `fig` as a `width` x `height` RGB PNG at `path`.
///
/// The file appears complete or not at all: it is written under a temporary
/// name in the same folder and renamed over `path`.
pub fn write_png(fig: &Figure, path: &Path, width: u32, height: u32) -> Result<(), VizError> {
    let prep = render::prepare(fig, width, height)?;
    png_file(fig, &prep, path)
}

/// Draw `fig` as an SVG of `width` x `height` user units (pixels) at `path`,
/// written to a temporary name and renamed into place like [`write_png`].
pub fn write_svg(fig: &Figure, path: &Path, width: u32, height: u32) -> Result<(), VizError> {
    let prep = render::prepare(fig, width, height)?;
    svg_file(fig, &prep, path)
}

/// Write `stem.png` and `stem.svg` (the extensions are appended, so
/// `out/fig6.torques` gives `out/fig6.torques.png`); the data is checked and
/// decimated once for both. Returns the two paths.
pub fn write_both(
    fig: &Figure,
    stem: &Path,
    width: u32,
    height: u32,
) -> Result<(PathBuf, PathBuf), VizError> {
    let prep = render::prepare(fig, width, height)?;
    let png = with_suffix(stem, ".png");
    let svg = with_suffix(stem, ".svg");
    png_file(fig, &prep, &png)?;
    svg_file(fig, &prep, &svg)?;
    Ok((png, svg))
}

/// Image buffers to reuse across figures drawn one after another (from any
/// thread): a fresh 2x bitmap is tens of MB of new pages for the kernel to
/// fault in and zero, a reused one is only painted white again. Holds at
/// most two spare buffers, freed with the `BitmapPool`.
#[derive(Debug, Default)]
pub struct BitmapPool {
    spare: std::sync::Mutex<Vec<Vec<u8>>>,
}

impl BitmapPool {
    /// An empty pool.
    pub fn new() -> Self {
        Self::default()
    }

    /// A buffer of `len` bytes, all 255 (white).
    fn take_white(&self, len: usize) -> Vec<u8> {
        let spare = self.spare.lock().ok().and_then(|mut s| {
            let k = s.iter().position(|b| b.capacity() >= len)?;
            Some(s.swap_remove(k))
        });
        match spare {
            Some(mut b) => {
                b.clear();
                b.resize(len, 255);
                b
            }
            None => vec![255u8; len],
        }
    }

    fn give_back(&self, buf: Vec<u8>) {
        if let Ok(mut s) = self.spare.lock()
            && s.len() < 2
        {
            s.push(buf);
        }
    }
}

/// [`write_both`], drawing the PNG in a buffer from `pool` (and returning
/// it there); the files are the same.
pub fn write_both_pooled(
    fig: &Figure,
    stem: &Path,
    width: u32,
    height: u32,
    pool: &BitmapPool,
) -> Result<(PathBuf, PathBuf), VizError> {
    let prep = render::prepare(fig, width, height)?;
    let png = with_suffix(stem, ".png");
    let svg = with_suffix(stem, ".svg");
    atomic_write(&png, |file| {
        let mut w = BufWriter::new(file);
        encode_png_in(fig, &prep, &mut w, &png, Some(pool))?;
        w.flush().map_err(|source| VizError::Io {
            path: png.clone(),
            source,
        })
    })?;
    svg_file(fig, &prep, &svg)?;
    Ok((png, svg))
}

/// The figure as PNG bytes, without touching the file system.
pub fn render_png(fig: &Figure, width: u32, height: u32) -> Result<Vec<u8>, VizError> {
    let prep = render::prepare(fig, width, height)?;
    let mut out = Vec::new();
    encode_png(fig, &prep, &mut out, Path::new("<memory>"))?;
    Ok(out)
}

/// The figure as an SVG document, without touching the file system.
pub fn render_svg(fig: &Figure, width: u32, height: u32) -> Result<String, VizError> {
    let prep = render::prepare(fig, width, height)?;
    svg_string(fig, &prep)
}

/// PNGs are drawn this many times larger and averaged down, which smooths
/// the edges of lines (plotters' bitmap backend draws them without anti-aliasing).
fn supersampling(width: u32, height: u32) -> u32 {
    if u64::from(width) * u64::from(height) <= 8_000_000 {
        render::MAX_SCALE
    } else {
        1
    }
}

/// Average 2 x 2 blocks of an RGB image of `w` x `h` pixels, in place: the
/// `w/2` x `h/2` result is the start of `buf`, which is truncated to it (no
/// second image is allocated, so no fresh pages are touched). Each output
/// byte is `(a + b + c + d + 2) >> 2` of its four input bytes (a box filter
/// rounded half up); an odd last column or row is dropped.
///
/// Per output row, with `t`, `b` the two input rows: `g[k]` is the rounded
/// mean of `t[k], t[k+3], b[k], b[k+3]` for every byte `k` of the row (a
/// straight loop of byte lanes that the compiler vectorises), and output
/// pixel `j` is `g[6j..6j+3]`. Output row `oy` ends at byte `3 (oy + 1) w/2`,
/// at or before input row `2 oy` begins (from `oy = 1`), and row 0 is read
/// into `g` before it is written, so no input is overwritten before it is
/// read. An AVX2 clone is picked at run time where the CPU has it.
pub(crate) fn halve_in_place(buf: &mut Vec<u8>, w: usize, h: usize) {
    let (ow, oh) = (w / 2, h / 2);
    let row = 3 * w;
    // `g` has room for whole blocks of `HALVE_BLOCK` output pixels.
    let mut g = vec![0u8; row + 6 * HALVE_BLOCK];
    if ow > 0 {
        halve_rows(&mut buf[..2 * oh * row], w, &mut g);
    }
    buf.truncate(ow * oh * 3);
}

/// Output pixels gathered per block of [`halve_rows`] (fixed offsets, no
/// bounds checks inside a block).
const HALVE_BLOCK: usize = 16;

/// The rows of [`halve_in_place`]: `buf` holds `2 oh` input rows of `w >= 2`
/// pixels, `g` is scratch of at least `3 w + 6 HALVE_BLOCK` bytes.
#[multiversion(targets("x86_64+avx2"))]
fn halve_rows(buf: &mut [u8], w: usize, g: &mut [u8]) {
    halve_rows_body(buf, w, g);
}

/// [`halve_rows`]' body, compiled into each of its clones (and called as is,
/// for the baseline CPU, by the tests).
#[inline(always)]
fn halve_rows_body(buf: &mut [u8], w: usize, g: &mut [u8]) {
    const LANES: usize = 64;
    let row = 3 * w;
    let ow = w / 2;
    let n = row - 3;
    for oy in 0..buf.len() / (2 * row) {
        {
            let (top, bot) = buf[2 * oy * row..(2 * oy + 2) * row].split_at(row);
            let (t0, t3, b0, b3) = (&top[..n], &top[3..], &bot[..n], &bot[3..]);
            let mut chunks = g[..n].chunks_exact_mut(LANES);
            let mut i = 0;
            for gc in &mut chunks {
                let (a, b, c, d) = (
                    &t0[i..i + LANES],
                    &t3[i..i + LANES],
                    &b0[i..i + LANES],
                    &b3[i..i + LANES],
                );
                for k in 0..LANES {
                    gc[k] = mean4(a[k], b[k], c[k], d[k]);
                }
                i += LANES;
            }
            let rest = chunks.into_remainder().iter_mut();
            for ((((g, &a), &b), &c), &d) in
                rest.zip(&t0[i..]).zip(&t3[i..]).zip(&b0[i..]).zip(&b3[i..])
            {
                *g = mean4(a, b, c, d);
            }
        }
        // Gather pixel j = g[6j..6j+3]; inside a block each pixel is copied
        // as 4 bytes, the 4th overwritten by the next pixel.
        let out = &mut buf[oy * ow * 3..(oy + 1) * ow * 3];
        let mut blocks = out.chunks_exact_mut(3 * HALVE_BLOCK);
        for (o, s) in (&mut blocks).zip(g.chunks_exact(6 * HALVE_BLOCK)) {
            for j in 0..HALVE_BLOCK - 1 {
                o[3 * j..3 * j + 4].copy_from_slice(&s[6 * j..6 * j + 4]);
            }
            let j = HALVE_BLOCK - 1;
            o[3 * j..3 * j + 3].copy_from_slice(&s[6 * j..6 * j + 3]);
        }
        let done = ow / HALVE_BLOCK * HALVE_BLOCK;
        let tail = blocks.into_remainder().chunks_exact_mut(3);
        for (o, s) in tail.zip(g[6 * done..].chunks_exact(6)) {
            o.copy_from_slice(&s[..3]);
        }
    }
}

/// `(a + b + 1) >> 1` without overflow (what SIMD `pavgb` computes).
#[inline(always)]
fn mean2_up(a: u8, b: u8) -> u8 {
    ((u16::from(a) + u16::from(b) + 1) >> 1) as u8
}

/// `(a + b + c + d + 2) >> 2` in byte arithmetic: the rounded-up mean of the
/// rounded-up means `p` of `a, c` and `q` of `b, d` is one too large exactly
/// when `p + q` is odd and `a + c` or `b + d` was odd (both rounded up, or
/// one did and `p + q + 1` is even), so that bit is subtracted.
#[inline(always)]
fn mean4(a: u8, b: u8, c: u8, d: u8) -> u8 {
    let p = mean2_up(a, c);
    let q = mean2_up(b, d);
    mean2_up(p, q) - (((a ^ c) | (b ^ d)) & (p ^ q) & 1)
}

fn with_suffix(stem: &Path, suffix: &str) -> PathBuf {
    let mut s = OsString::from(stem.as_os_str());
    s.push(suffix);
    PathBuf::from(s)
}

fn encode_png(
    fig: &Figure,
    prep: &Prepared,
    out: &mut dyn Write,
    path: &Path,
) -> Result<(), VizError> {
    encode_png_in(fig, prep, out, path, None)
}

fn encode_png_in(
    fig: &Figure,
    prep: &Prepared,
    out: &mut dyn Write,
    path: &Path,
    pool: Option<&BitmapPool>,
) -> Result<(), VizError> {
    let (w, h) = prep.size();
    let k = supersampling(w, h);
    let (big_w, big_h) = (w * k, h * k);
    // White from the start: cheaper than plotters filling the background.
    let len = (big_w as usize) * (big_h as usize) * 3;
    let mut buf = match pool {
        Some(p) => p.take_white(len),
        None => vec![255u8; len],
    };
    {
        let root =
            FastLines(BitMapBackend::with_buffer(&mut buf, (big_w, big_h))).into_drawing_area();
        render::draw(&root, fig, prep, k, render::Target::Bitmap)?;
        root.present().map_err(|e| VizError::Draw(e.to_string()))?;
    }
    if k == 2 {
        halve_in_place(&mut buf, big_w as usize, big_h as usize);
    }
    let png_err = |e: png::EncodingError| VizError::Png {
        path: path.to_path_buf(),
        msg: e.to_string(),
    };
    let mut encoder = png::Encoder::new(out, w, h);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    encoder.set_compression(png::Compression::Fast);
    // One filter for every row instead of trying all five per row: Paeth
    // suits lines and text on white (files ~3 % larger, encoding ~35 % faster).
    encoder.set_filter(png::Filter::Paeth);
    let mut writer = encoder.write_header().map_err(png_err)?;
    writer.write_image_data(&buf).map_err(png_err)?;
    writer.finish().map_err(png_err)?;
    if let Some(p) = pool {
        p.give_back(buf);
    }
    Ok(())
}

fn svg_string(fig: &Figure, prep: &Prepared) -> Result<String, VizError> {
    let mut s = String::new();
    {
        let root = SVGBackend::with_string(&mut s, prep.size()).into_drawing_area();
        render::draw(&root, fig, prep, 1, render::Target::Vector)?;
        root.present().map_err(|e| VizError::Draw(e.to_string()))?;
    }
    Ok(s)
}

fn png_file(fig: &Figure, prep: &Prepared, path: &Path) -> Result<(), VizError> {
    atomic_write(path, |file| {
        let mut w = BufWriter::new(file);
        encode_png(fig, prep, &mut w, path)?;
        w.flush().map_err(|source| VizError::Io {
            path: path.to_path_buf(),
            source,
        })
    })
}

fn svg_file(fig: &Figure, prep: &Prepared, path: &Path) -> Result<(), VizError> {
    let s = svg_string(fig, prep)?;
    atomic_write(path, |file| {
        file.write_all(s.as_bytes()).map_err(|source| VizError::Io {
            path: path.to_path_buf(),
            source,
        })
    })
}

/// The temporary files [`atomic_write`] is writing.
static UNFINISHED: std::sync::Mutex<Vec<std::path::PathBuf>> = std::sync::Mutex::new(Vec::new());

fn unfinished() -> std::sync::MutexGuard<'static, Vec<std::path::PathBuf>> {
    UNFINISHED.lock().unwrap_or_else(|e| e.into_inner())
}

/// Removes the temporary file of every plot or page being written, for a
/// program about to exit on an interrupt (its destructors do not run
/// then): the files they would have replaced stay as they were.
pub fn remove_unfinished_outputs() {
    for tmp in unfinished().drain(..) {
        let _ = fs::remove_file(tmp);
    }
}

/// Create `path`'s temporary sibling, let `fill` write it, and rename it over
/// `path`: readers see the old file or the whole new one. (No fsync: a plot
/// is cheap to redraw, and an fsync costs more than drawing it.) While it is
/// written, [`remove_unfinished_outputs`] removes the temporary file.
pub(crate) fn atomic_write(
    path: &Path,
    fill: impl FnOnce(&mut fs::File) -> Result<(), VizError>,
) -> Result<(), VizError> {
    let io_err = |source| VizError::Io {
        path: path.to_path_buf(),
        source,
    };
    let name = path.file_name().ok_or_else(|| {
        io_err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "the path has no file name",
        ))
    })?;
    let mut tmp_name = OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".{}.tmp", std::process::id()));
    let tmp = path.with_file_name(tmp_name);
    unfinished().push(tmp.clone());
    let result = (|| {
        let mut file = fs::File::create(&tmp).map_err(io_err)?;
        fill(&mut file)?;
        drop(file);
        fs::rename(&tmp, path).map_err(io_err)
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    unfinished().retain(|p| *p != tmp);
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An interrupt while a file is written removes its temporary file, so
    /// nothing is left beside the old file, which stays as it was. (It
    /// empties the process-wide registry: no other unit test of this crate
    /// writes files; the file-writing tests are in `tests/`, each its own
    /// process.)
    #[test]
    fn an_interrupted_write_leaves_the_old_file() {
        let dir = std::env::temp_dir().join(format!("kinodyn-viz-int-{}", std::process::id()));
        fs::create_dir_all(&dir).unwrap();
        let path = dir.join("plot.svg");
        fs::write(&path, "old").unwrap();
        let r = atomic_write(&path, |file| {
            use std::io::Write;
            let _ = file.write_all(b"half");
            // the interrupt handler, mid-write
            remove_unfinished_outputs();
            Ok(())
        });
        assert!(r.is_err(), "the rename of a removed file must fail");
        assert_eq!(fs::read_to_string(&path).unwrap(), "old");
        let left: Vec<_> = fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(left, vec![std::ffi::OsString::from("plot.svg")]);
        fs::remove_dir_all(&dir).unwrap();
    }

    /// The plain implementation (sum the two rows in `u16`, then add the
    /// neighbouring pixels of the sums), the reference for `halve_in_place`.
    fn halve_reference(buf: &mut Vec<u8>, w: usize, h: usize) {
        let (ow, oh) = (w / 2, h / 2);
        let mut sum = vec![0u16; w * 3];
        for oy in 0..oh {
            {
                let (top, bottom) = buf[2 * oy * w * 3..(2 * oy + 2) * w * 3].split_at(w * 3);
                for ((s, &t), &b) in sum.iter_mut().zip(top).zip(bottom) {
                    *s = u16::from(t) + u16::from(b);
                }
            }
            let line = &mut buf[oy * ow * 3..(oy + 1) * ow * 3];
            for (o, p) in line.chunks_exact_mut(3).zip(sum.chunks_exact(6)) {
                o[0] = ((p[0] + p[3] + 2) >> 2) as u8;
                o[1] = ((p[1] + p[4] + 2) >> 2) as u8;
                o[2] = ((p[2] + p[5] + 2) >> 2) as u8;
            }
        }
        buf.truncate(ow * oh * 3);
    }

    /// xorshift64* bytes (a fixed seed per case).
    fn noise(len: usize, seed: u64) -> Vec<u8> {
        let mut x = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
        (0..len)
            .map(|_| {
                x ^= x >> 12;
                x ^= x << 25;
                x ^= x >> 27;
                (x.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 56) as u8
            })
            .collect()
    }

    #[test]
    fn mean4_is_the_rounded_box_mean() {
        // every (a, c) against a spread of (b, d), and the extremes
        let probe: Vec<u8> = (0..=255u8).step_by(7).chain([1, 2, 254, 255]).collect();
        for a in 0..=255u8 {
            for c in 0..=255u8 {
                for &b in &probe {
                    for &d in &probe {
                        let want = ((u16::from(a) + u16::from(b) + u16::from(c) + u16::from(d) + 2)
                            >> 2) as u8;
                        assert_eq!(mean4(a, b, c, d), want, "{a} {b} {c} {d}");
                    }
                }
            }
        }
    }

    #[test]
    fn halving_matches_the_reference_on_random_bitmaps() {
        let sizes = [
            (0, 0),
            (1, 1),
            (1, 5),
            (5, 1),
            (2, 2),
            (3, 3),
            (4, 2),
            (7, 9),
            (31, 2),
            (32, 4),
            (33, 7),
            (34, 6),
            (63, 5),
            (64, 64),
            (65, 3),
            (97, 11),
            (200, 150),
            (321, 17),
            (640, 2),
        ];
        for (case, &(w, h)) in sizes.iter().enumerate() {
            let img = noise(w * h * 3, case as u64 + 1);
            let mut want = img.clone();
            halve_reference(&mut want, w, h);
            let mut got = img.clone();
            halve_in_place(&mut got, w, h);
            assert_eq!(got, want, "{w} x {h}");
            // the baseline body too (the dispatcher may pick the AVX2 clone)
            let mut got = img.clone();
            let mut g = vec![0u8; 3 * w + 6 * HALVE_BLOCK];
            if w >= 2 {
                halve_rows_body(&mut got[..h / 2 * 6 * w], w, &mut g);
            }
            got.truncate(w / 2 * (h / 2) * 3);
            assert_eq!(got, want, "baseline {w} x {h}");
        }
        // flat and saturated images, where rounding ties are everywhere
        for fill in [0u8, 1, 2, 3, 127, 128, 254, 255] {
            let (w, h) = (130, 6);
            let mut img = vec![fill; w * h * 3];
            for (k, v) in img.iter_mut().enumerate().filter(|(k, _)| k % 5 == 0) {
                *v = fill ^ (k as u8 & 3);
            }
            let mut want = img.clone();
            halve_reference(&mut want, w, h);
            halve_in_place(&mut img, w, h);
            assert_eq!(img, want, "fill {fill}");
        }
    }
}
