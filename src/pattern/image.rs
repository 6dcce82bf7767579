//! A PNG laid over the shell's (s, t) domain: x along the aperture, y along
//! growth (top row first), sampled bilinearly at each row's cells.

use super::engine::Engine;
use super::rng::Rng;
use super::spec::ImageModel;
use crate::error::{Error, Result};
use std::path::Path;

/// An 8-bit RGB image.
#[derive(Debug, Clone)]
pub struct Image {
    pub width: usize,
    pub height: usize,
    pub rgb: Vec<[u8; 3]>,
}

/// Reads any PNG (grey, grey+alpha, RGB, RGBA, palette; alpha dropped).
pub fn read_png(path: &Path) -> Result<Image> {
    let file = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let bad = |m: String| Error::Parse {
        file: path.display().to_string(),
        message: m,
    };
    let mut dec = png::Decoder::new(std::io::BufReader::new(file));
    dec.set_transformations(png::Transformations::normalize_to_color8());
    let mut reader = dec.read_info().map_err(|e| bad(e.to_string()))?;
    let size = reader
        .output_buffer_size()
        .ok_or_else(|| bad("image too large".into()))?;
    let mut buf = vec![0; size];
    let info = reader
        .next_frame(&mut buf)
        .map_err(|e| bad(e.to_string()))?;
    let (w, h) = (info.width as usize, info.height as usize);
    let ch = match info.color_type {
        png::ColorType::Grayscale => 1,
        png::ColorType::GrayscaleAlpha => 2,
        png::ColorType::Rgb => 3,
        png::ColorType::Rgba => 4,
        png::ColorType::Indexed => return Err(bad("indexed colour was not expanded".into())),
    };
    let mut rgb = Vec::with_capacity(w * h);
    for y in 0..h {
        let line = &buf[y * info.line_size..];
        for x in 0..w {
            let p = &line[x * ch..x * ch + ch];
            rgb.push(if ch < 3 {
                [p[0]; 3]
            } else {
                [p[0], p[1], p[2]]
            });
        }
    }
    if w == 0 || h == 0 {
        return Err(bad("empty image".into()));
    }
    Ok(Image {
        width: w,
        height: h,
        rgb,
    })
}

impl Image {
    /// Bilinear sample at fractional pixel coordinates (clamped).
    pub fn sample(&self, x: f64, y: f64) -> [f64; 3] {
        let x = x.clamp(0.0, (self.width - 1) as f64);
        let y = y.clamp(0.0, (self.height - 1) as f64);
        let (x0, y0) = (x.floor() as usize, y.floor() as usize);
        let (x1, y1) = ((x0 + 1).min(self.width - 1), (y0 + 1).min(self.height - 1));
        let (tx, ty) = (x - x0 as f64, y - y0 as f64);
        let px = |x: usize, y: usize| self.rgb[y * self.width + x];
        let mut out = [0.0; 3];
        for (c, o) in out.iter_mut().enumerate() {
            let a = px(x0, y0)[c] as f64 * (1.0 - tx) + px(x1, y0)[c] as f64 * tx;
            let b = px(x0, y1)[c] as f64 * (1.0 - tx) + px(x1, y1)[c] as f64 * tx;
            *o = a * (1.0 - ty) + b * ty;
        }
        out
    }
}

pub(crate) struct ImageEngine {
    img: Image,
    rows: usize,
    n: usize,
    row: usize,
}

impl ImageEngine {
    pub(crate) fn load(m: &ImageModel, rows: usize, n: usize) -> Result<Self> {
        Ok(ImageEngine {
            img: read_png(Path::new(&m.path))?,
            rows,
            n,
            row: 0,
        })
    }

    fn sample_row(&self) -> impl Iterator<Item = [f64; 3]> + '_ {
        let y = (self.row as f64 + 0.5) / self.rows as f64 * self.img.height as f64 - 0.5;
        (0..self.n).map(move |i| {
            let x = (i as f64 + 0.5) / self.n as f64 * self.img.width as f64 - 0.5;
            self.img.sample(x, y)
        })
    }
}

impl Engine for ImageEngine {
    fn len(&self) -> usize {
        self.n
    }
    fn advance(&mut self, _steps: usize) {
        self.row += 1;
    }
    fn emit(&self, _species: usize, out: &mut Vec<f64>) {
        // Rec. 709 luma of the sRGB values, in [0, 1].
        out.extend(
            self.sample_row()
                .map(|[r, g, b]| (0.2126 * r + 0.7152 * g + 0.0722 * b) / 255.0),
        );
    }
    fn emit_rgb(&self, out: &mut Vec<[u8; 3]>) {
        out.extend(
            self.sample_row()
                .map(|c| c.map(|x| x.round().clamp(0.0, 255.0) as u8)),
        );
    }
    fn resize(&mut self, n: usize, _rng: &mut Rng) {
        self.n = n;
    }
}
