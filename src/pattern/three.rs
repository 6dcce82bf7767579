//! Meinhardt's three-component program (patterns.md §3): activator a,
//! inhibitor b and a slow second inhibitor c.

use super::engine::{Engine, resize_arrays, stream};
use super::rd::upper_root;
use super::rng::Rng;
use super::spec::{Boundary, PatternSpec, ThreeComponent};
use crate::error::{Error, Result};

/// The three-component model on a row of cells. `a`, `b`, `c` and the
/// per-cell source `s` are public so tests can set any state.
pub struct Three {
    pub a: Vec<f64>,
    pub b: Vec<f64>,
    pub c: Vec<f64>,
    pub s: Vec<f64>,
    an: Vec<f64>,
    bn: Vec<f64>,
    cn: Vec<f64>,
    p: ThreeComponent,
    d: [f64; 3],
    dt: f64,
    boundary: Boundary,
    base: (f64, [f64; 3]),
    substeps: usize,
}

/// Homogeneous steady state with s = ra: b = ra a²/rb, c = a if rc > 0
/// (else c stays 0), and a from ra(a² + ba)/(b + c) = ra a.
pub fn three_steady_state(p: &ThreeComponent) -> Option<(f64, f64, f64)> {
    let c_of = |a: f64| if p.rc > 0.0 { a } else { 0.0 };
    let k = |a: f64| (a * a + p.ba) - a * (p.ra * a * a / p.rb + c_of(a));
    // k(a) < 0 once (ra/rb)a³ > a² + ba, e.g. a > rb/ra + 1 + ba.
    let hi = p.rb / p.ra + 1.0 + p.ba;
    let a = upper_root(k, hi)?;
    Some((a, p.ra * a * a / p.rb, c_of(a)))
}

impl Three {
    pub(crate) fn new(p: &ThreeComponent, spec: &PatternSpec, n: usize, seed: u64) -> Result<Self> {
        Self::with_grid(p, n, spec.dt, spec.dx, spec.boundary, seed)
    }

    /// At the homogeneous steady state, `n ≥ 3` cells.
    pub fn with_grid(
        p: &ThreeComponent,
        n: usize,
        dt: f64,
        dx: f64,
        boundary: Boundary,
        seed: u64,
    ) -> Result<Self> {
        assert!(n >= 3, "three-component grid needs at least 3 cells");
        let (a0, b0, c0) = three_steady_state(p).ok_or_else(|| {
            Error::spec(
                "pattern.model",
                "the three-component rates have no steady state",
            )
        })?;
        let mut rng = Rng::stream(seed, stream::SOURCE);
        let s = (0..n)
            .map(|_| p.ra * (1.0 - 0.5 * p.source_noise + p.source_noise * rng.uniform()))
            .collect();
        let dx2 = dx * dx;
        let d = [dt * p.da / dx2, dt * p.db / dx2, dt * p.dc / dx2];
        Ok(Three {
            a: vec![a0; n],
            b: vec![b0; n],
            c: vec![c0; n],
            s,
            an: vec![0.0; n],
            bn: vec![0.0; n],
            cn: vec![0.0; n],
            p: p.clone(),
            d,
            dt,
            boundary,
            base: (dt, d),
            substeps: 1,
        })
    }

    /// One explicit Euler step.
    pub fn step(&mut self) {
        let n = self.a.len();
        let (dt, [da, db, dc]) = (self.dt, self.d);
        let (ba, ra, rb, rc) = (self.p.ba, self.p.ra, self.p.rb, self.p.rc);
        let (a, b, c, s) = (&self.a[..], &self.b[..], &self.c[..], &self.s[..]);
        let ghost = |x: &[f64], left: bool| match (self.boundary, left) {
            (Boundary::ZeroFlux, true) => x[0],
            (Boundary::ZeroFlux, false) => x[n - 1],
            (Boundary::Periodic, true) => x[n - 1],
            (Boundary::Periodic, false) => x[0],
        };
        for i in 0..n {
            let l = |x: &[f64]| if i == 0 { ghost(x, true) } else { x[i - 1] };
            let r = |x: &[f64]| {
                if i == n - 1 {
                    ghost(x, false)
                } else {
                    x[i + 1]
                }
            };
            let (ai, bi, ci) = (a[i], b[i], c[i]);
            self.an[i] = ai
                + dt * (s[i] * (ai * ai + ba) / (bi + ci) - ra * ai)
                + da * ((l(a) + r(a)) - 2.0 * ai);
            self.bn[i] = bi + dt * (s[i] * ai * ai - rb * bi) + db * ((l(b) + r(b)) - 2.0 * bi);
            self.cn[i] = ci + dt * rc * (ai - ci) + dc * ((l(c) + r(c)) - 2.0 * ci);
        }
        std::mem::swap(&mut self.a, &mut self.an);
        std::mem::swap(&mut self.b, &mut self.bn);
        std::mem::swap(&mut self.c, &mut self.cn);
    }
}

impl Engine for Three {
    fn len(&self) -> usize {
        self.a.len()
    }
    fn advance(&mut self, steps: usize) {
        for _ in 0..steps * self.substeps {
            self.step();
        }
    }
    fn set_diffusion_factor(&mut self, factor: f64) {
        let (dt0, d0) = self.base;
        let (k, dt, d) = super::engine::substeps(dt0, d0, factor);
        (self.substeps, self.dt, self.d) = (k, dt, d);
    }
    fn emit(&self, species: usize, out: &mut Vec<f64>) {
        out.extend_from_slice(match species {
            0 => &self.a,
            1 => &self.b,
            _ => &self.c,
        });
    }
    fn resize(&mut self, n: usize, rng: &mut Rng) {
        let n = n.max(3);
        let j = self.p.source_noise;
        resize_arrays(
            &mut [&mut self.a, &mut self.b, &mut self.c, &mut self.s],
            &[0.0, 0.0, 0.0, j],
            n,
            rng,
        );
        self.an.resize(n, 0.0);
        self.bn.resize(n, 0.0);
        self.cn.resize(n, 0.0);
    }
}
