//! The excitation–inhibition ("neural") shell model of Boettiger, Ermentrout
//! & Oster (patterns.md §4): the mantle edge fires where net input
//! x = ae·Ge∗Se − ai·Gi∗Si lies between two thresholds; Se, Si are its
//! slowly decaying memories.

use super::detmath;
use super::engine::{Engine, resize_arrays, stream};
use super::rng::Rng;
use super::spec::{Boundary, ExcitationInhibition, PatternSpec};

pub(crate) struct Neural {
    se: Vec<f64>,
    si: Vec<f64>,
    p: Vec<f64>,
    ke: Vec<f64>,
    ki: Vec<f64>,
    m: ExcitationInhibition,
    boundary: Boundary,
    /// Kernel widths are σ·√factor (growth by scaling).
    factor: f64,
}

/// Row-normalised Gaussian kernel exp(−d²/σ²), n×n, row-major.
fn kernel(n: usize, sigma: f64, boundary: Boundary) -> Vec<f64> {
    let mut k = vec![0.0; n * n];
    for j in 0..n {
        let row = &mut k[j * n..(j + 1) * n];
        let mut sum = 0.0;
        for (i, w) in row.iter_mut().enumerate() {
            let mut d = j.abs_diff(i) as f64;
            if boundary == Boundary::Periodic {
                d = d.min(n as f64 - d);
            }
            *w = detmath::exp(-(d * d) / (sigma * sigma));
            sum += *w;
        }
        for w in row.iter_mut() {
            *w /= sum;
        }
    }
    k
}

fn sigmoid(x: f64) -> f64 {
    1.0 / (1.0 + detmath::exp(-x))
}

impl Neural {
    pub(crate) fn new(m: &ExcitationInhibition, spec: &PatternSpec, n: usize, seed: u64) -> Self {
        let mut rng = Rng::stream(seed, stream::INIT);
        let se: Vec<f64> = (0..n).map(|_| m.init * rng.uniform()).collect();
        let si = se.clone();
        Neural {
            p: se.clone(),
            se,
            si,
            ke: kernel(n, m.sigma_e, spec.boundary),
            ki: kernel(n, m.sigma_i, spec.boundary),
            m: m.clone(),
            boundary: spec.boundary,
            factor: 1.0,
        }
    }

    fn rebuild_kernels(&mut self) {
        let (n, w) = (self.se.len(), self.factor.sqrt());
        self.ke = kernel(n, self.m.sigma_e * w, self.boundary);
        self.ki = kernel(n, self.m.sigma_i * w, self.boundary);
    }

    fn step(&mut self) {
        let n = self.se.len();
        let m = &self.m;
        for j in 0..n {
            let (kej, kij) = (&self.ke[j * n..(j + 1) * n], &self.ki[j * n..(j + 1) * n]);
            let mut xe = 0.0;
            let mut xi = 0.0;
            for ((&we, &wi), (&se, &si)) in kej.iter().zip(kij).zip(self.se.iter().zip(&self.si)) {
                xe += we * se;
                xi += wi * si;
            }
            let x = m.ae * xe - m.ai * xi;
            self.p[j] = sigmoid(m.v * (x - m.theta)) * sigmoid(-m.v2 * (x - m.theta2));
        }
        for ((se, si), &p) in self.se.iter_mut().zip(self.si.iter_mut()).zip(&self.p) {
            *se = (1.0 - m.b1) * p + m.b1 * *se;
            *si = (1.0 - m.b2) * p + m.b2 * *si;
        }
    }
}

impl Engine for Neural {
    fn len(&self) -> usize {
        self.se.len()
    }
    fn advance(&mut self, steps: usize) {
        for _ in 0..steps {
            self.step();
        }
    }
    fn emit(&self, species: usize, out: &mut Vec<f64>) {
        out.extend_from_slice(match species {
            0 => &self.p,
            1 => &self.se,
            _ => &self.si,
        });
    }
    fn resize(&mut self, n: usize, rng: &mut Rng) {
        let n = n.max(3);
        resize_arrays(
            &mut [&mut self.se, &mut self.si, &mut self.p],
            &[0.0; 3],
            n,
            rng,
        );
        self.rebuild_kernels();
    }
    fn set_diffusion_factor(&mut self, factor: f64) {
        if factor != self.factor {
            self.factor = factor;
            self.rebuild_kernels();
        }
    }
}
