//! Writers: the pattern as a PNG (aperture along x, growth along y, first
//! row at the top) and the raw pigment field as tab-separated text.

use super::colour::ColourMap;
use super::field::Field;
use crate::atomic::write_atomic;
use crate::error::Result;
use std::io::Write;
use std::path::Path;

/// Background of the PNG outside a narrower (younger) row.
pub const PNG_BACKGROUND: [u8; 3] = [255, 255, 255];

/// RGB pixels of the field, `pixel_size` pixels per cell each way; rows
/// narrower than the widest are centred. Returns (width, height, bytes).
pub fn render_rgb(field: &Field, map: &ColourMap, pixel_size: usize) -> (usize, usize, Vec<u8>) {
    let k = pixel_size.max(1);
    let wc = field.max_cells();
    let (w, h) = (wc * k, field.rows() * k);
    let mut out = Vec::with_capacity(w * h * 3);
    let mut line = Vec::with_capacity(w * 3);
    for r in 0..field.rows() {
        line.clear();
        let n = field.cells(r);
        let pad = (wc - n) / 2;
        let (vals, second, rgb) = (field.row(r), field.second_row(r), field.rgb_row(r));
        for x in 0..wc {
            let c = if x < pad || x >= pad + n {
                PNG_BACKGROUND
            } else {
                let i = x - pad;
                map.colour(vals[i], second.map(|s| s[i]), rgb.map(|c| c[i]))
            };
            for _ in 0..k {
                line.extend_from_slice(&c);
            }
        }
        for _ in 0..k {
            out.extend_from_slice(&line);
        }
    }
    (w, h, out)
}

/// Encodes 8-bit RGB as PNG into `w` (the crate's one encoder).
pub use crate::render::png::encode_rgb as encode_png;

/// Writes the field as a PNG file (atomically).
pub fn write_png(path: &Path, field: &Field, map: &ColourMap, pixel_size: usize) -> Result<()> {
    let (w, h, rgb) = render_rgb(field, map, pixel_size);
    write_atomic(path, |out| encode_png(out, w, h, &rgb))
}

/// One row per displayed time step, values tab-separated, each written as
/// `{:.9e}` (Rust's exact, platform-independent formatting), `\n` line ends.
pub fn write_tsv_to(w: &mut dyn Write, field: &Field) -> std::io::Result<()> {
    for r in 0..field.rows() {
        let mut first = true;
        for v in field.row(r) {
            if !first {
                w.write_all(b"\t")?;
            }
            first = false;
            write!(w, "{v:.9e}")?;
        }
        w.write_all(b"\n")?;
    }
    Ok(())
}

/// Writes the raw pigment field as TSV (atomically).
pub fn write_tsv(path: &Path, field: &Field) -> Result<()> {
    write_atomic(path, |out| write_tsv_to(out, field))
}
