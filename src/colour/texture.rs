//! The pattern as a texture: an image whose texels are the pattern's own
//! colour lookup at their centres, and the sampling rule of the 3MF
//! Materials extension (texels at cell centres, (0, 0) the lower-left
//! corner, bilinear in sRGB), which the vertex colours are taken from so
//! that the texture and the vertex colours agree wherever both are written.

use crate::error::{Error, Result};
use crate::pattern::SurfacePattern;
use crate::render::Image;
use rayon::prelude::*;

/// Longest side of a texture the writers produce by default, in pixels
/// (what every consumer of 3MF and OBJ textures loads).
pub const DEFAULT_MAX_TEXTURE_PX: usize = 4096;
/// Texels per pattern cell (each way) at most: enough that bilinear
/// filtering leaves cell edges crisp, no more.
pub const MAX_TEXELS_PER_CELL: usize = 4;
/// Smallest texture side accepted.
pub const MIN_TEXTURE_PX: usize = 16;

/// The pattern rasterised in (u, row) space: x across the aperture, y along
/// growth with the apex row at the top of the image.
#[derive(Debug, Clone, PartialEq)]
pub struct PatternTexture {
    pub image: Image,
    /// Rows of the pattern the image spans (its height maps onto these).
    pub rows: usize,
    /// True when u wraps (closed aperture: u = 0 and u = 1 meet on the
    /// shell, so texels across the seam blend): sample with `wrap` in u.
    pub wrap_u: bool,
}

impl PatternTexture {
    /// Rasterises `pattern` with up to [`MAX_TEXELS_PER_CELL`] texels per
    /// cell, no side longer than `max_px`.
    pub fn new(pattern: &SurfacePattern, max_px: usize) -> Result<Self> {
        if max_px < MIN_TEXTURE_PX {
            return Err(Error::spec(
                "texture",
                format!("the texture must be at least {MIN_TEXTURE_PX} pixels wide, got {max_px}"),
            ));
        }
        let field = pattern.field();
        let rows = field.rows();
        let cells = field.max_cells();
        let k = (max_px / rows.max(cells).max(1)).clamp(1, MAX_TEXELS_PER_CELL);
        let width = (k * cells).clamp(1, max_px);
        let height = (k * rows).clamp(1, max_px);
        let mut rgb = vec![0u8; 3 * width * height];
        rgb.par_chunks_mut(3 * width)
            .enumerate()
            .for_each(|(y, line)| {
                let row = texel_row(y, height, rows);
                for (x, px) in line.chunks_exact_mut(3).enumerate() {
                    let u = (x as f64 + 0.5) / width as f64;
                    px.copy_from_slice(&pattern.colour_at_coords(u, row));
                }
            });
        Ok(PatternTexture {
            image: Image { width, height, rgb },
            rows,
            wrap_u: pattern.aperture_closed(),
        })
    }

    /// Texture coordinates (3MF convention: v up from the bottom edge) of
    /// pattern coordinates `u ∈ [0, 1]` and fractional `row`.
    /// Without wrapping, coordinates stay between the outermost texel
    /// centres, where clamped and repeating sampling agree (OBJ has no tile
    /// style, and most viewers repeat).
    pub fn uv(&self, u: f64, row: f64) -> [f64; 2] {
        let (w, h) = (self.image.width as f64, self.image.height as f64);
        let u = if self.wrap_u {
            u
        } else {
            u.clamp(0.5 / w, 1.0 - 0.5 / w)
        };
        let v = 1.0 - (row + 0.5) / self.rows as f64;
        [u, v.clamp(0.5 / h, 1.0 - 0.5 / h)]
    }

    /// Bilinear sample at `uv` as the 3MF Materials extension defines it:
    /// texel centres at ((x + ½)/W, 1 − (y + ½)/H), u wrapped or clamped,
    /// v clamped; interpolated in sRGB and rounded.
    pub fn sample(&self, uv: [f64; 2]) -> [u8; 3] {
        sample_bilinear(&self.image, uv, self.wrap_u)
    }
}

/// The fractional pattern row at the centre of image row `y`.
fn texel_row(y: usize, height: usize, rows: usize) -> f64 {
    (y as f64 + 0.5) * rows as f64 / height as f64 - 0.5
}

/// Bilinear sample of `img` at 3MF texture coordinates `uv`.
pub fn sample_bilinear(img: &Image, [u, v]: [f64; 2], wrap_u: bool) -> [u8; 3] {
    let (w, h) = (img.width, img.height);
    let fx = u * w as f64 - 0.5;
    let fy = (1.0 - v) * h as f64 - 0.5;
    let (x0f, y0f) = (fx.floor(), fy.floor());
    let (tx, ty) = (fx - x0f, fy - y0f);
    let column = |x: f64| -> usize {
        if wrap_u {
            (x.rem_euclid(w as f64) as usize).min(w - 1)
        } else {
            x.clamp(0.0, (w - 1) as f64) as usize
        }
    };
    let line = |y: f64| -> usize { y.clamp(0.0, (h - 1) as f64) as usize };
    let (x0, x1) = (column(x0f), column(x0f + 1.0));
    let (y0, y1) = (line(y0f), line(y0f + 1.0));
    let mut out = [0u8; 3];
    for (c, o) in out.iter_mut().enumerate() {
        let at = |x: usize, y: usize| img.rgb[3 * (y * w + x) + c] as f64;
        let top = at(x0, y0) * (1.0 - tx) + at(x1, y0) * tx;
        let bottom = at(x0, y1) * (1.0 - tx) + at(x1, y1) * tx;
        *o = (top * (1.0 - ty) + bottom * ty).round().clamp(0.0, 255.0) as u8;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn checker() -> Image {
        // 2 × 2: red, green / blue, white (top row first).
        Image {
            width: 2,
            height: 2,
            rgb: vec![255, 0, 0, 0, 255, 0, 0, 0, 255, 255, 255, 255],
        }
    }

    #[test]
    fn texel_centres_return_the_texel_and_v_runs_up() {
        let img = checker();
        // Lower-left texel is the bottom row's first: blue.
        assert_eq!(sample_bilinear(&img, [0.25, 0.25], false), [0, 0, 255]);
        assert_eq!(sample_bilinear(&img, [0.25, 0.75], false), [255, 0, 0]);
        assert_eq!(sample_bilinear(&img, [0.75, 0.75], false), [0, 255, 0]);
        assert_eq!(sample_bilinear(&img, [0.75, 0.25], false), [255, 255, 255]);
    }

    #[test]
    fn halfway_between_texels_is_the_mean_and_u_wraps() {
        let img = checker();
        assert_eq!(sample_bilinear(&img, [0.5, 0.75], false), [128, 128, 0]);
        // Clamped at the left edge: the first texel; wrapped: half of each end.
        assert_eq!(sample_bilinear(&img, [0.0, 0.75], false), [255, 0, 0]);
        assert_eq!(sample_bilinear(&img, [0.0, 0.75], true), [128, 128, 0]);
        assert_eq!(
            sample_bilinear(&img, [1.25, 0.75], true),
            sample_bilinear(&img, [0.25, 0.75], true)
        );
    }
}
