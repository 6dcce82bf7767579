//! Axial ribs and varices: ridges across the aperture that repeat along
//! growth, as wentletraps and murexes lay them down at rest stops.
//!
//! One rib is ((1 + cos φ)/2)^p with φ = N·θ: smooth everywhere, its crest
//! at φ = 0 mod 2π, its width at half height set by p. A varix is the same
//! profile on every k-th rib, as a function of φ/k with k² times the power
//! so that it is as narrow as a rib.

use crate::shell::relief::gaussian::gaussian_train;
use crate::shell::relief::{HeightJet, HeightSource};

/// Below this the crest's value and slopes are under 1e−16 of its height.
const NEGLIGIBLE_LN: f64 = -37.0;

/// ((1 + cos x)/2)^p and its first two derivatives in x.
pub(crate) fn crest(x: f64, p: f64) -> (f64, f64, f64) {
    let (sn, cs) = x.sin_cos();
    let c = 0.5 * (1.0 + cs);
    // c^p with p ≥ 1 is negligible once p·ln c is; narrow ribs spend most
    // of the turn there, so skip the pow (c > 0 also keeps c^(p−2) finite).
    if c <= 0.0 || p * c.ln() < NEGLIGIBLE_LN {
        return (0.0, 0.0, 0.0);
    }
    let (dc, ddc) = (-0.5 * sn, -0.5 * cs);
    let f = c.powf(p);
    // f' = p c^(p−1) c', f'' = p (p−1) c^(p−2) c'² + p c^(p−1) c''.
    let d = p * f / c * dc;
    let dd = p * (p - 1.0) * f / (c * c) * dc * dc + p * f / c * ddc;
    (f, d, dd)
}

/// The power p for which ((1 + cos x)/2)^p is ½ at x = `half_width`
/// (radians of phase, 0 < half_width < π).
pub(crate) fn power_for_half_width(half_width: f64) -> f64 {
    // cos²(x/2)^p = ½  ⇔  p = −ln 2 / (2 ln cos(x/2)).
    -std::f64::consts::LN_2 / (2.0 * (0.5 * half_width).cos().ln())
}

/// A Gaussian window across the aperture, e^−(2(σ − P)/W)², σ = s·scale,
/// summed over its images a turn of σ apart on a closed aperture so it has
/// no seam.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SWindow {
    pub position: f64,
    pub width: f64,
    pub s_scale: f64,
    /// Some(2π) on a closed aperture.
    pub period: Option<f64>,
}

impl SWindow {
    pub(crate) fn eval(&self, s: f64) -> (f64, f64, f64) {
        let (g, dg, ddg) =
            gaussian_train(s * self.s_scale - self.position, self.width, self.period);
        (g, dg * self.s_scale, ddg * self.s_scale * self.s_scale)
    }

    /// [`SWindow::eval`] through this thread's memo: the mesher's rows
    /// share their columns' s, so each window value is an exp computed once
    /// per column rather than once per vertex. A slot holds its window too,
    /// so shells evaluated side by side on one thread cannot mix values.
    fn eval_memo(&self, s: f64) -> (f64, f64, f64) {
        let bits = s.to_bits();
        // Fibonacci hashing of the bits picks the slot.
        let slot = (bits.wrapping_mul(0x9E37_79B9_7F4A_7C15) >> (64 - WINDOW_MEMO_BITS)) as usize;
        WINDOW_MEMO.with(|memo| {
            let mut memo = memo.borrow_mut();
            if memo.is_empty() {
                memo.resize(1 << WINDOW_MEMO_BITS, None);
            }
            if let Some((w, b, v)) = memo[slot]
                && b == bits
                && w == *self
            {
                return v;
            }
            let v = self.eval(s);
            memo[slot] = Some((*self, bits, v));
            v
        })
    }
}

/// Slots in the window memo: 2^12, more than twice a loop's columns (the
/// mesher's checks also ask between columns).
const WINDOW_MEMO_BITS: u32 = 12;

/// A window, an s (its bits) and its value there.
type WindowAt = (SWindow, u64, (f64, f64, f64));

thread_local! {
    static WINDOW_MEMO: std::cell::RefCell<Vec<Option<WindowAt>>> =
        const { std::cell::RefCell::new(Vec::new()) };
}

/// Ribs `per_turn` times per turn of θ, crests at θ = phase + j·2π/N.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ribs {
    pub per_turn: f64,
    pub height: f64,
    /// p of the rib profile.
    pub power: f64,
    /// θ of the first crest.
    pub phase: f64,
    /// Every k-th rib (from the first) is a varix of `varix_height`.
    pub varix_every: Option<u32>,
    pub varix_height: f64,
    pub window: Option<SWindow>,
}

impl Ribs {
    /// The rib train alone, as a function of θ.
    fn along(&self, theta: f64) -> (f64, f64, f64) {
        let n = self.per_turn;
        let phi = n * (theta - self.phase);
        let (f, d, dd) = crest(phi, self.power);
        let (mut h, mut dh, mut ddh) = (
            self.height * f,
            self.height * n * d,
            self.height * n * n * dd,
        );
        if let Some(k) = self.varix_every {
            let k = f64::from(k);
            let extra = self.varix_height - self.height;
            let (g, dg, ddg) = crest(phi / k, self.power * k * k);
            let m = n / k;
            h += extra * g;
            dh += extra * m * dg;
            ddh += extra * m * m * ddg;
        }
        (h, dh, ddh)
    }

    /// θ of the crests of the varices in `[t0, t1]`.
    pub fn varix_thetas(&self, t0: f64, t1: f64) -> Vec<f64> {
        let Some(k) = self.varix_every else {
            return Vec::new();
        };
        let step = std::f64::consts::TAU * f64::from(k) / self.per_turn;
        let first = ((t0 - self.phase) / step).ceil() as i64;
        let last = ((t1 - self.phase) / step).floor() as i64;
        (first..=last)
            .map(|j| self.phase + j as f64 * step)
            .collect()
    }
}

/// A rib train, a θ and its `along(θ)`.
type AlongAt = (Ribs, f64, (f64, f64, f64));

thread_local! {
    /// The last (ribs, θ) → along(θ) of this thread: the mesher evaluates a
    /// whole row at one θ, and the rib train depends on θ alone. Keyed by
    /// the ribs' own values, so another train never reads it.
    static LAST_ALONG: std::cell::Cell<Option<AlongAt>> =
        const { std::cell::Cell::new(None) };
}

impl Ribs {
    fn along_cached(&self, theta: f64) -> (f64, f64, f64) {
        LAST_ALONG.with(|last| {
            if let Some((ribs, t, v)) = last.get()
                && ribs == *self
                && t.to_bits() == theta.to_bits()
            {
                return v;
            }
            let v = self.along(theta);
            last.set(Some((*self, theta, v)));
            v
        })
    }
}

impl HeightSource for Ribs {
    fn height(&self, s: f64, theta: f64) -> HeightJet {
        let (h, dh, ddh) = self.along_cached(theta);
        if (h, dh, ddh) == (0.0, 0.0, 0.0) {
            return HeightJet::default();
        }
        let (w, dw, ddw) = self.window.map_or((1.0, 0.0, 0.0), |win| win.eval_memo(s));
        HeightJet {
            h: h * w,
            ds: h * dw,
            dtheta: dh * w,
            dss: h * ddw,
            dstheta: dh * dw,
            dthetatheta: ddh * w,
        }
    }
    fn value(&self, s: f64, theta: f64) -> f64 {
        let h = self.along_cached(theta).0;
        if h == 0.0 {
            return 0.0;
        }
        h * self.window.map_or(1.0, |win| win.eval_memo(s).0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_power_gives_half_height_at_the_half_width() {
        for hw in [0.05, 0.3, 1.0, 2.5] {
            let p = power_for_half_width(hw);
            assert!((crest(hw, p).0 - 0.5).abs() < 1e-12);
        }
    }

    #[test]
    fn crest_derivatives_agree_with_central_differences() {
        let e = 1e-6;
        for &(x, p) in &[(0.3, 2.0), (1.1, 17.5), (-2.0, 3.3)] {
            let (_, d, dd) = crest(x, p);
            let fd = (crest(x + e, p).0 - crest(x - e, p).0) / (2.0 * e);
            let fdd = (crest(x + e, p).1 - crest(x - e, p).1) / (2.0 * e);
            assert!((d - fd).abs() < 1e-7 * (1.0 + fd.abs()));
            assert!((dd - fdd).abs() < 1e-6 * (1.0 + fdd.abs()));
        }
    }

    #[test]
    fn banded_ribs_with_varices_have_exact_derivatives() {
        let ribs = Ribs {
            per_turn: 9.0,
            height: 0.7,
            power: power_for_half_width(0.5),
            phase: 0.3,
            varix_every: Some(3),
            varix_height: 1.9,
            window: Some(SWindow {
                position: 0.4,
                width: 1.5,
                s_scale: 1.0,
                period: Some(std::f64::consts::TAU),
            }),
        };
        for (s, t) in [(0.2, 0.31), (2.9, 1.0), (-2.5, 0.33), (3.1, 2.4)] {
            crate::shell::relief::assert_jet_matches_differences(&ribs, s, t, 1e-6, 1e-5);
        }
    }

    #[test]
    fn varices_stand_on_every_kth_rib_at_their_own_height() {
        let ribs = Ribs {
            per_turn: 12.0,
            height: 0.5,
            power: power_for_half_width(0.4),
            phase: 0.0,
            varix_every: Some(4),
            varix_height: 2.0,
            window: None,
        };
        let step = std::f64::consts::TAU / 12.0;
        for j in 0..12 {
            let h = ribs.height(0.0, j as f64 * step).h;
            let want = if j % 4 == 0 { 2.0 } else { 0.5 };
            assert!((h - want).abs() < 1e-9, "rib {j}: {h}");
        }
        assert_eq!(ribs.varix_thetas(0.0, std::f64::consts::TAU).len(), 4);
    }
}
