//! Fractal Brownian motion: octaves of value noise on the (cell, row)
//! lattice, from an integer hash, with basic float operations only.

use super::engine::{Engine, stream};
use super::field::Field;
use super::rng::{Rng, hash01};
use super::spec::{Fbm, NoiseMode, NoiseSpec};

fn smooth(t: f64) -> f64 {
    t * t * (3.0 - 2.0 * t)
}

fn value_noise(seed: u64, x: f64, y: f64) -> f64 {
    let (xf, yf) = (x.floor(), y.floor());
    let (ix, iy) = (xf as i64, yf as i64);
    let (tx, ty) = (smooth(x - xf), smooth(y - yf));
    let v00 = hash01(seed, ix, iy);
    let v10 = hash01(seed, ix + 1, iy);
    let v01 = hash01(seed, ix, iy + 1);
    let v11 = hash01(seed, ix + 1, iy + 1);
    let a = v00 + (v10 - v00) * tx;
    let b = v01 + (v11 - v01) * tx;
    a + (b - a) * ty
}

/// fBm at lattice point (x, y) (in cells and rows), in [0, 1).
pub fn fbm(f: &Fbm, seed: u64, x: f64, y: f64) -> f64 {
    let mut sum = 0.0;
    let mut norm = 0.0;
    let mut amp = 1.0;
    let mut freq = 1.0 / f.scale;
    for o in 0..f.octaves {
        sum += amp
            * value_noise(
                seed.wrapping_add(o as u64 * 0x1000_0001),
                x * freq,
                y * freq,
            );
        norm += amp;
        amp *= f.gain;
        freq *= f.lacunarity;
    }
    sum / norm
}

/// Lays `spec`'s noise onto the pigment values of `field`. Rows narrower
/// than the widest are centred, so the noise stays put as cells are added.
pub(crate) fn apply(spec: &NoiseSpec, seed: u64, field: &mut Field) {
    let seed = Rng::stream(seed, stream::NOISE).next_u64();
    let f = spec.fbm();
    let (lo, hi) = field.min_max();
    let span = if hi > lo { hi - lo } else { 1.0 };
    let widest = field.max_cells();
    let rows: Vec<(usize, usize)> = (0..field.rows()).map(|r| (r, field.cells(r))).collect();
    let values = field.values_mut();
    let mut k = 0;
    for (r, n) in rows {
        let offset = (widest - n) as f64 / 2.0;
        for i in 0..n {
            let nz = fbm(&f, seed, offset + i as f64, r as f64);
            let v = &mut values[k];
            *v = match spec.mode {
                NoiseMode::Multiply => *v * (1.0 - spec.amplitude + spec.amplitude * nz),
                NoiseMode::Add => *v + spec.amplitude * (nz - 0.5) * span,
            };
            k += 1;
        }
    }
}

/// fBm as a model of its own: each row samples the next lattice row.
pub(crate) struct FbmEngine {
    f: Fbm,
    seed: u64,
    n: usize,
    row: usize,
}

impl FbmEngine {
    pub(crate) fn new(f: Fbm, n: usize, seed: u64) -> Self {
        FbmEngine {
            f,
            seed: Rng::stream(seed, stream::NOISE).next_u64(),
            n,
            row: 0,
        }
    }
}

impl Engine for FbmEngine {
    fn len(&self) -> usize {
        self.n
    }
    fn advance(&mut self, steps: usize) {
        self.row += steps;
    }
    fn emit(&self, _species: usize, out: &mut Vec<f64>) {
        out.extend((0..self.n).map(|i| fbm(&self.f, self.seed, i as f64, self.row as f64)));
    }
    fn resize(&mut self, n: usize, _rng: &mut Rng) {
        self.n = n;
    }
}
