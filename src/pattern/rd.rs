//! Two-species reaction–diffusion (activator–substrate, activator–inhibitor)
//! by explicit Euler on a 1-D row of cells.
//!
//! The hot loop works on structure-of-arrays state with equal-length
//! sub-slices (no bounds checks, no allocation per step) so it vectorises.

use super::detmath;
use super::engine::{Engine, resize_arrays, stream};
use super::rng::Rng;
use super::spec::{ActivatorInhibitor, ActivatorSubstrate, Boundary, PatternSpec, Source};
use crate::error::{Error, Result};

/// Local kinetics: (f, g) = (u', v') without diffusion, given the cell's
/// production rate `r`.
pub trait Kinetics: Copy {
    fn rates(&self, u: f64, v: f64, r: f64) -> (f64, f64);
}

/// a' = r s (a²/(1+κa²) + ρ₀) − μa;  s' = σ − r s (a²/(1+κa²) + ρ₀) − νs.
#[derive(Debug, Clone, Copy)]
pub struct AsKinetics {
    pub kappa: f64,
    pub rho0: f64,
    pub mu: f64,
    pub sigma: f64,
    pub nu: f64,
}

impl Kinetics for AsKinetics {
    #[inline(always)]
    fn rates(&self, a: f64, s: f64, r: f64) -> (f64, f64) {
        let a2 = a * a;
        let p = r * s * (a2 / (1.0 + self.kappa * a2) + self.rho0);
        (p - self.mu * a, self.sigma - p - self.nu * s)
    }
}

/// a' = r (a²/((1+sa·a²) b) + ba) − ra·a;  b' = r a² − rb·b + bb.
#[derive(Debug, Clone, Copy)]
pub struct AiKinetics {
    pub sa: f64,
    pub ba: f64,
    pub ra: f64,
    pub rb: f64,
    pub bb: f64,
}

impl Kinetics for AiKinetics {
    #[inline(always)]
    fn rates(&self, a: f64, b: f64, r: f64) -> (f64, f64) {
        let a2 = a * a;
        (
            r * (a2 / ((1.0 + self.sa * a2) * b) + self.ba) - self.ra * a,
            r * a2 - self.rb * b + self.bb,
        )
    }
}

/// Two species u, v on `n` cells. `u`, `v` and `rate` are public so tests can
/// set any state; `du`, `dv` are dt·D/dx².
#[derive(Debug, Clone)]
pub struct TwoSpecies<K: Kinetics> {
    pub u: Vec<f64>,
    pub v: Vec<f64>,
    /// Per-cell production rate handed to the kinetics.
    pub rate: Vec<f64>,
    un: Vec<f64>,
    vn: Vec<f64>,
    pub kinetics: K,
    pub dt: f64,
    pub du: f64,
    pub dv: f64,
    pub boundary: Boundary,
    /// (dt, du, dv) of the spec, before any diffusion factor.
    base: (f64, f64, f64),
    /// Steps taken per model step (growth by diffusion scaling).
    substeps: usize,
    /// Relative fluctuation of the source rate given to inserted cells.
    pub source_jitter: f64,
}

impl<K: Kinetics> TwoSpecies<K> {
    /// Homogeneous state (u0, v0) and rate r on `n ≥ 3` cells.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        kinetics: K,
        n: usize,
        (u0, v0): (f64, f64),
        rate: f64,
        (diff_u, diff_v): (f64, f64),
        dt: f64,
        dx: f64,
        boundary: Boundary,
    ) -> Self {
        assert!(n >= 3, "two-species grid needs at least 3 cells");
        let (du, dv) = (dt * diff_u / (dx * dx), dt * diff_v / (dx * dx));
        TwoSpecies {
            u: vec![u0; n],
            v: vec![v0; n],
            rate: vec![rate; n],
            un: vec![0.0; n],
            vn: vec![0.0; n],
            kinetics,
            dt,
            du,
            dv,
            boundary,
            base: (dt, du, dv),
            substeps: 1,
            source_jitter: 0.0,
        }
    }

    /// One explicit Euler step: x ← x + dt·f(x) + dt·D/dx²·(x₋ + x₊ − 2x).
    pub fn step(&mut self) {
        let n = self.u.len();
        debug_assert!(n >= 3);
        let (k, dt, du, dv) = (self.kinetics, self.dt, self.du, self.dv);
        let cell = |ul: f64, uc: f64, ur: f64, vl: f64, vc: f64, vr: f64, r: f64| {
            let (f, g) = k.rates(uc, vc, r);
            (
                uc + dt * f + du * ((ul + ur) - 2.0 * uc),
                vc + dt * g + dv * ((vl + vr) - 2.0 * vc),
            )
        };
        {
            let (u, v, r) = (&self.u[..], &self.v[..], &self.rate[..]);
            // Ghost cells: mirror (zero flux) or wrap (periodic).
            let (ug0, vg0, ugn, vgn) = match self.boundary {
                Boundary::ZeroFlux => (u[0], v[0], u[n - 1], v[n - 1]),
                Boundary::Periodic => (u[n - 1], v[n - 1], u[0], v[0]),
            };
            let (a, b) = cell(ug0, u[0], u[1], vg0, v[0], v[1], r[0]);
            self.un[0] = a;
            self.vn[0] = b;
            let (a, b) = cell(u[n - 2], u[n - 1], ugn, v[n - 2], v[n - 1], vgn, r[n - 1]);
            self.un[n - 1] = a;
            self.vn[n - 1] = b;

            let m = n - 2;
            let (ul, uc, ur) = (&u[..m], &u[1..m + 1], &u[2..m + 2]);
            let (vl, vc, vr) = (&v[..m], &v[1..m + 1], &v[2..m + 2]);
            let rc = &r[1..m + 1];
            let un = &mut self.un[1..m + 1];
            let vn = &mut self.vn[1..m + 1];
            for i in 0..m {
                let (a, b) = cell(ul[i], uc[i], ur[i], vl[i], vc[i], vr[i], rc[i]);
                un[i] = a;
                vn[i] = b;
            }
        }
        std::mem::swap(&mut self.u, &mut self.un);
        std::mem::swap(&mut self.v, &mut self.vn);
    }

    pub fn steps(&mut self, count: usize) {
        for _ in 0..count {
            self.step();
        }
    }
}

impl<K: Kinetics> Engine for TwoSpecies<K> {
    fn len(&self) -> usize {
        self.u.len()
    }
    fn advance(&mut self, steps: usize) {
        self.steps(steps * self.substeps);
    }
    fn set_diffusion_factor(&mut self, factor: f64) {
        let (dt0, du0, dv0) = self.base;
        let (k, dt, [du, dv]) = super::engine::substeps(dt0, [du0, dv0], factor);
        (self.substeps, self.dt, self.du, self.dv) = (k, dt, du, dv);
    }
    fn emit(&self, species: usize, out: &mut Vec<f64>) {
        out.extend_from_slice(if species == 0 { &self.u } else { &self.v });
    }
    fn resize(&mut self, n: usize, rng: &mut Rng) {
        let n = n.max(3);
        let j = self.source_jitter;
        resize_arrays(
            &mut [&mut self.u, &mut self.v, &mut self.rate],
            &[0.0, 0.0, j],
            n,
            rng,
        );
        self.un.resize(n, 0.0);
        self.vn.resize(n, 0.0);
    }
}

/// Per-cell production rates: base·(1 + noise·(uᵢ − ½)) +
/// decay·(tau + nu·Σₖ sin(2π fₖ i/n + φₖ)) (Ye's fluctuating σ).
pub(crate) fn source_rates(src: &Source, base: f64, decay: f64, n: usize, seed: u64) -> Vec<f64> {
    let mut rng = Rng::stream(seed, stream::SOURCE);
    let sines: Vec<(f64, f64)> = (0..src.sines)
        .map(|_| {
            let f = rng.uniform() * src.frequency;
            let phase = rng.uniform() * std::f64::consts::TAU;
            (f, phase)
        })
        .collect();
    (0..n)
        .map(|i| {
            let mut r = base * (1.0 + src.noise * (rng.uniform() - 0.5));
            if src.sines > 0 {
                let x = i as f64 / n as f64;
                let sum: f64 = sines
                    .iter()
                    .map(|&(f, ph)| detmath::sin(std::f64::consts::TAU * f * x + ph))
                    .sum();
                r += decay * (src.tau + src.nu * sum);
            }
            r.max(0.0)
        })
        .collect()
}

/// Largest root of `f` on (0, hi], where f(hi) < 0 ≤ f(0+): scan down, then
/// bisect. Basic operations only, so the same bits everywhere.
pub(crate) fn upper_root(f: impl Fn(f64) -> f64, hi: f64) -> Option<f64> {
    const SCAN: usize = 4000;
    let mut x1 = hi;
    let mut f1 = f(x1);
    if f1.is_nan() || f1 >= 0.0 {
        return None;
    }
    for k in (0..SCAN).rev() {
        let x0 = hi * k as f64 / SCAN as f64;
        let x0 = if k == 0 { hi * 1e-12 } else { x0 };
        let f0 = f(x0);
        if f0 >= 0.0 {
            let (mut lo, mut up) = (x0, x1);
            for _ in 0..200 {
                let mid = 0.5 * (lo + up);
                if f(mid) >= 0.0 {
                    lo = mid;
                } else {
                    up = mid;
                }
            }
            return Some(0.5 * (lo + up));
        }
        x1 = x0;
        f1 = f0;
    }
    let _ = f1;
    None
}

/// Homogeneous steady state (a, s) of the activator–substrate model with
/// rate ρ everywhere (the upper branch when there are several).
pub fn as_steady_state(m: &ActivatorSubstrate) -> Result<(f64, f64)> {
    let f = |a: f64| a * a / (1.0 + m.kappa * a * a) + m.rho0;
    if m.rho == 0.0 {
        let s = if m.nu > 0.0 { m.sigma / m.nu } else { 0.0 };
        return Ok((0.0, s));
    }
    if m.nu == 0.0 {
        let a = m.sigma / m.mu;
        let fa = f(a);
        if fa <= 0.0 {
            return Err(no_steady("activator-substrate"));
        }
        return Ok((a, m.sigma / (m.rho * fa)));
    }
    let hi = m.sigma / m.mu;
    if hi <= 0.0 {
        return Ok((0.0, m.sigma / m.nu));
    }
    let g = |a: f64| m.rho * ((m.sigma - m.mu * a) / m.nu) * f(a) - m.mu * a;
    let a = upper_root(g, hi).ok_or_else(|| no_steady("activator-substrate"))?;
    Ok((a, (m.sigma - m.mu * a) / m.nu))
}

/// Homogeneous steady state (a, b) of the activator–inhibitor model.
pub fn ai_steady_state(m: &ActivatorInhibitor) -> Result<(f64, f64)> {
    let b_of = |a: f64| (m.s * a * a + m.bb) / m.rb;
    let h = |a: f64| {
        let b = b_of(a);
        m.s * (a * a / ((1.0 + m.sa * a * a) * b) + m.ba) - m.ra * a
    };
    // h(a) ≤ rb + s·ba − ra·a, so the root lies below (rb + s·ba)/ra.
    let hi = 2.0 * (m.rb + m.s * m.ba) / m.ra + 1e-9;
    let a = upper_root(h, hi).ok_or_else(|| no_steady("activator-inhibitor"))?;
    Ok((a, b_of(a)))
}

fn no_steady(kind: &str) -> Error {
    Error::spec(
        "pattern.model",
        format!("the {kind} rates have no positive homogeneous steady state"),
    )
}

fn perturb(u: &mut [f64], amplitude: f64, seed: u64) {
    if amplitude > 0.0 {
        let mut rng = Rng::stream(seed, stream::INIT);
        for x in u.iter_mut() {
            *x *= 1.0 + amplitude * (rng.uniform() - 0.5);
        }
    }
}

pub(crate) fn as_engine(
    m: &ActivatorSubstrate,
    spec: &PatternSpec,
    n: usize,
    seed: u64,
) -> Result<TwoSpecies<AsKinetics>> {
    let k = AsKinetics {
        kappa: m.kappa,
        rho0: m.rho0,
        mu: m.mu,
        sigma: m.sigma,
        nu: m.nu,
    };
    let ss = as_steady_state(m)?;
    let mut e = TwoSpecies::new(
        k,
        n,
        ss,
        m.rho,
        (m.da, m.ds),
        spec.dt,
        spec.dx,
        spec.boundary,
    );
    e.rate = source_rates(&m.source, m.rho, m.mu, n, seed);
    e.source_jitter = m.source.noise;
    perturb(&mut e.u, m.init_noise, seed);
    Ok(e)
}

pub(crate) fn ai_engine(
    m: &ActivatorInhibitor,
    spec: &PatternSpec,
    n: usize,
    seed: u64,
) -> Result<TwoSpecies<AiKinetics>> {
    let k = AiKinetics {
        sa: m.sa,
        ba: m.ba,
        ra: m.ra,
        rb: m.rb,
        bb: m.bb,
    };
    let ss = ai_steady_state(m)?;
    let mut e = TwoSpecies::new(k, n, ss, m.s, (m.da, m.db), spec.dt, spec.dx, spec.boundary);
    e.rate = source_rates(&m.source, m.s, m.ra, n, seed);
    e.source_jitter = m.source.noise;
    perturb(&mut e.u, m.init_noise, seed);
    Ok(e)
}
