//! Meinhardt's Oliva porphyria program (patterns.md §2): activator a,
//! non-diffusing inhibitor b whose decay is controlled by a global hormone c
//! that follows the mean activator. Travelling waves branch and end.

use super::engine::{Engine, resize_arrays, stream};
use super::rng::Rng;
use super::spec::{Boundary, OlivaPorphyria, PatternSpec};

pub(crate) struct Oliva {
    a: Vec<f64>,
    b: Vec<f64>,
    z: Vec<f64>,
    an: Vec<f64>,
    bn: Vec<f64>,
    c: f64,
    p: OlivaPorphyria,
    /// dt·D/dx² for a and b.
    da: f64,
    db: f64,
    dt: f64,
    boundary: Boundary,
    base: (f64, f64, f64),
    substeps: usize,
}

impl Oliva {
    pub(crate) fn new(p: &OlivaPorphyria, spec: &PatternSpec, n: usize, seed: u64) -> Self {
        let mut rng = Rng::stream(seed, stream::SOURCE);
        let z = (0..n)
            .map(|_| p.ra * (1.0 - 0.5 * p.source_noise + p.source_noise * rng.uniform()))
            .collect();
        let mut a = vec![p.a0; n];
        // Seed cells, spaced min + span·rnd apart, as in the BASIC listing.
        let mut init = Rng::stream(seed, stream::INIT);
        let mut x = 0.0f64;
        for _ in 0..p.seeds.min(n) {
            x += p.seed_spacing[0] + p.seed_spacing[1] * init.uniform();
            let i = (x as usize) % n;
            a[i] = 1.0;
        }
        let dx2 = spec.dx * spec.dx;
        let (da, db) = (spec.dt * p.da / dx2, spec.dt * p.db / dx2);
        Oliva {
            a,
            b: vec![p.b0; n],
            z,
            an: vec![0.0; n],
            bn: vec![0.0; n],
            c: p.c0,
            p: p.clone(),
            da,
            db,
            dt: spec.dt,
            boundary: spec.boundary,
            base: (spec.dt, da, db),
            substeps: 1,
        }
    }

    fn step(&mut self) {
        let n = self.a.len();
        let (dt, da, db) = (self.dt, self.da, self.db);
        let (sa, sb, ra, ba) = (self.p.sa, self.p.sb, self.p.ra, self.p.ba);
        // Decay of b per step, dt·rb/c, at most all of b: when every wave has
        // died (c → 0, which the fixed grid of the listing never reaches but a
        // tiny young aperture can) b must fall to zero, not turn negative.
        let rbc = (self.p.rb / self.c).min(1.0 / dt);
        let cell = |al: f64, ac: f64, ar: f64, bl: f64, bc: f64, br: f64, z: f64| {
            let aq = z * (ac * ac / (1.0 + sa * ac * ac) + ba);
            (
                ac + dt * (aq / (sb + bc) - ra * ac) + da * ((al + ar) - 2.0 * ac),
                bc + dt * (aq - rbc * bc) + db * ((bl + br) - 2.0 * bc),
            )
        };
        let (a, b, z) = (&self.a[..], &self.b[..], &self.z[..]);
        let (ga, gb, ha, hb) = match self.boundary {
            Boundary::ZeroFlux => (a[0], b[0], a[n - 1], b[n - 1]),
            Boundary::Periodic => (a[n - 1], b[n - 1], a[0], b[0]),
        };
        (self.an[0], self.bn[0]) = cell(ga, a[0], a[1], gb, b[0], b[1], z[0]);
        (self.an[n - 1], self.bn[n - 1]) =
            cell(a[n - 2], a[n - 1], ha, b[n - 2], b[n - 1], hb, z[n - 1]);
        let m = n - 2;
        let (al, ac, ar) = (&a[..m], &a[1..m + 1], &a[2..m + 2]);
        let (bl, bc, br) = (&b[..m], &b[1..m + 1], &b[2..m + 2]);
        let zc = &z[1..m + 1];
        let an = &mut self.an[1..m + 1];
        let bn = &mut self.bn[1..m + 1];
        for i in 0..m {
            (an[i], bn[i]) = cell(al[i], ac[i], ar[i], bl[i], bc[i], br[i], zc[i]);
        }
        // The hormone follows the mean activator (old values), summed in order.
        let mut sum = 0.0;
        for &x in a {
            sum += x;
        }
        let rc = self.p.rc * dt;
        self.c = self.c * (1.0 - rc) + rc * sum / n as f64;
        std::mem::swap(&mut self.a, &mut self.an);
        std::mem::swap(&mut self.b, &mut self.bn);
    }
}

impl Engine for Oliva {
    fn len(&self) -> usize {
        self.a.len()
    }
    fn advance(&mut self, steps: usize) {
        for _ in 0..steps * self.substeps {
            self.step();
        }
    }
    fn set_diffusion_factor(&mut self, factor: f64) {
        let (dt0, da0, db0) = self.base;
        let (k, dt, [da, db]) = super::engine::substeps(dt0, [da0, db0], factor);
        (self.substeps, self.dt, self.da, self.db) = (k, dt, da, db);
    }
    fn emit(&self, species: usize, out: &mut Vec<f64>) {
        out.extend_from_slice(if species == 0 { &self.a } else { &self.b });
    }
    fn resize(&mut self, n: usize, rng: &mut Rng) {
        let n = n.max(3);
        let j = self.p.source_noise;
        resize_arrays(
            &mut [&mut self.a, &mut self.b, &mut self.z],
            &[0.0, 0.0, j],
            n,
            rng,
        );
        self.an.resize(n, 0.0);
        self.bn.resize(n, 0.0);
    }
}
