//! Keeping Cortie's generating curve clear of the coiling axis.
//!
//! Several of Cortie's and Picado's parameter sets put part of the aperture
//! on, or past, the coiling axis (conus by 0.5% of the aperture's height,
//! ancilla by 6.5%, achatina's columellar corner 0.9% short of it). A
//! section that reaches the axis sweeps through itself there: every
//! section meets every other on the axis, and one that crosses it lies
//! half a turn later in the same half-plane as its own far side. No piece
//! of such a shell is a solid a boolean can take, so none of it fuses. A
//! real shell's columella stands at the axis, not across it.
//!
//! So the curve is kept at least `clear` from the axis in its radial
//! coordinate u (distance from the axis in the section's rotating frame,
//! u = A sin β + X cos Ω). Where an open curve reaches the axis (touches
//! or crosses it) only near an end (its columellar end: tonna, conus), the
//! curve is trimmed there, at the s where u = clear, and the chord closes
//! it from that point: the rest of the surface stays exactly as modelled.
//! Where it only comes near the axis (achatina, oxystele), or reaches it
//! away from its ends, ([`AxisClearance`]) u is held by a C² soft maximum
//! instead (measured: trimmed, achatina's union came out of the boolean
//! crossing itself in 62 triangle pairs at every cut tried; held, it is
//! clean): unchanged where
//! u ≥ clear + blend, `clear` where u ≤ clear − blend, a quartic between;
//! only X changes, so the derivatives follow by the chain rule and stay
//! exact. (The soft maximum alone flattened tonna's end, which meets the
//! axis head-on, into a cluster of nearly coincident points whose normals
//! folded its inner wall.)

use super::curve::{CurveJet, GeneratingCurve};

/// An open curve with its s-range shortened (its ends trimmed).
pub struct Trimmed<C> {
    pub curve: C,
    pub s_range: (f64, f64),
}

impl<C: GeneratingCurve> GeneratingCurve for Trimmed<C> {
    fn eval2(&self, s: f64, theta: f64) -> CurveJet {
        self.curve.eval2(s, theta)
    }
    fn s_range(&self) -> (f64, f64) {
        self.s_range
    }
    fn closed(&self) -> bool {
        false
    }
}

/// Bisection steps for a trim's s (to 2⁻⁶⁰ of a sample interval).
const TRIM_STEPS: usize = 60;

/// Holds an open curve off the axis (see the module): trimmed where only its
/// ends come near, held by the soft maximum where the rest does, given back
/// untouched where it keeps [`HOLD_WITHIN_OF_HEIGHT`] of its height from the
/// axis. `cos_mu` projects Y onto the axis (for the aperture's height).
/// Returns the curve and what was done, for the summary.
pub fn hold_off_axis(
    curve: Box<dyn GeneratingCurve>,
    offset: f64,
    cos_omega: f64,
    cos_mu: f64,
) -> (Box<dyn GeneratingCurve>, Option<String>) {
    let Some(reach) = Reach::of(curve.as_ref(), offset, cos_omega, cos_mu) else {
        return (curve, None);
    };
    let (s0, s1) = curve.s_range();
    let v = |s: f64| reach.side * (offset + curve.eval(s, 0.0).x * cos_omega);
    // The clear point between samples i (too near) and i + 1 (clear), or
    // the other way round.
    let root = |near: f64, far: f64| {
        let (mut a, mut b) = (near, far);
        for _ in 0..TRIM_STEPS {
            let m = 0.5 * (a + b);
            if v(m) < reach.clear {
                a = m;
            } else {
                b = m;
            }
        }
        b
    };
    let n = reach.v.len() - 1;
    let at = |i: usize| s0 + (s1 - s0) * i as f64 / n as f64;
    let near = |i: usize| reach.v[i] < reach.clear;
    let head = (0..=n).take_while(|&i| near(i)).count();
    let tail = (0..=n).rev().take_while(|&i| near(i)).count();
    let interior = (head..=n.saturating_sub(tail)).any(near);
    let reaches = reach.least < REACHES_OF_HEIGHT * reach.height;
    if reaches && !interior && head + tail <= n / 2 && !curve.closed() {
        let lo = if head > 0 {
            root(at(head - 1), at(head))
        } else {
            s0
        };
        let hi = if tail > 0 {
            root(at(n + 1 - tail), at(n - tail))
        } else {
            s1
        };
        let note = format!(
            "aperture's columellar end trimmed where it comes within {:.0} % of its height of the coiling axis (s {:.1}°–{:.1}° of {:.1}°–{:.1}°; it reached {:.1} % {}): a section on the axis sweeps through itself",
            100.0 * CLEARANCE_OF_HEIGHT,
            lo.to_degrees(),
            hi.to_degrees(),
            s0.to_degrees(),
            s1.to_degrees(),
            100.0 * reach.least.abs() / reach.height,
            if reach.least < 0.0 {
                "past it"
            } else {
                "from it"
            }
        );
        return (
            Box::new(Trimmed {
                curve,
                s_range: (lo, hi),
            }),
            Some(note),
        );
    }
    let held = AxisClearance::held(curve, offset, cos_omega, &reach);
    let note = held.note();
    (Box::new(held), Some(note))
}

/// How near a curve comes to the axis, from samples at θ = 0 (the curve's
/// shape does not change with θ but by relief, which lives elsewhere).
struct Reach {
    /// side·u at the samples, s0 to s1.
    v: Vec<f64>,
    side: f64,
    least: f64,
    height: f64,
    clear: f64,
}

impl Reach {
    /// `None` when the curve keeps [`HOLD_WITHIN_OF_HEIGHT`] of its height
    /// from the axis (or the geometry gives nothing to hold: no height,
    /// Ω at 90° or more).
    fn of(curve: &dyn GeneratingCurve, offset: f64, cos_omega: f64, cos_mu: f64) -> Option<Reach> {
        let (s0, s1) = curve.s_range();
        let (mut u, mut z_lo, mut z_hi) = (Vec::new(), f64::INFINITY, f64::NEG_INFINITY);
        for i in 0..=SAMPLES {
            let c = curve.eval(s0 + (s1 - s0) * i as f64 / SAMPLES as f64, 0.0);
            u.push(offset + c.x * cos_omega);
            z_lo = z_lo.min(c.y * cos_mu);
            z_hi = z_hi.max(c.y * cos_mu);
        }
        let farthest = u
            .iter()
            .copied()
            .fold(0.0, |a: f64, b| if b.abs() > a.abs() { b } else { a });
        let side = if farthest < 0.0 { -1.0 } else { 1.0 };
        let v: Vec<f64> = u.iter().map(|x| side * x).collect();
        let least = v.iter().copied().fold(f64::INFINITY, f64::min);
        let height = z_hi - z_lo;
        let clear = CLEARANCE_OF_HEIGHT * height;
        let near = least < HOLD_WITHIN_OF_HEIGHT * height;
        (near && cos_omega > 0.0 && clear.is_finite() && clear > 0.0).then_some(Reach {
            v,
            side,
            least,
            height,
            clear,
        })
    }
}

/// Clearance from the axis, as a share of the aperture's height (also the
/// blend's half-width). Measured on achatina, whose columellar corner is
/// 0.9% of its height from the axis: held 0.75% off, its first pieces still
/// crossed themselves at that corner; 2% off, it fuses.
pub const CLEARANCE_OF_HEIGHT: f64 = 0.02;
/// Curves that come nearer the axis than this share of their height are
/// held off it; the rest are left exactly as modelled (oliva at 1.8% and
/// lyria at 3% fuse as they are, and oliva's union came out with crossing
/// triangles when held).
pub const HOLD_WITHIN_OF_HEIGHT: f64 = 0.01;
/// A curve nearer the axis than this share of its height reaches it (tonna's
/// touches it exactly): such an end is trimmed rather than held.
pub const REACHES_OF_HEIGHT: f64 = 0.001;
/// Samples of the curve when deciding whether it comes near the axis.
const SAMPLES: usize = 1024;

/// A generating curve whose radial coordinate is kept from the axis.
pub struct AxisClearance<C> {
    pub curve: C,
    /// A sin β: the curve's origin's distance from the axis.
    pub offset: f64,
    /// cos Ω: how X projects onto the radial direction.
    pub cos_omega: f64,
    /// Which side of the axis the curve lies on (+1, or −1 where u < 0
    /// over most of it: natalina's β = −40°).
    pub side: f64,
    /// The least radial coordinate on that side (model units).
    pub clear: f64,
    /// Half-width of the blend (model units).
    pub blend: f64,
    /// The curve's least radial coordinate as modelled, on its side
    /// (negative: past the axis).
    pub reach: f64,
}

/// The soft maximum's shape on x = (u − clear) / blend: 0 below −1, x
/// above 1, (x+1)³(3−x)/16 between (value, slope and curvature match at
/// both ends). Returns (φ, φ′, φ″).
fn soft_max(x: f64) -> (f64, f64, f64) {
    if x >= 1.0 {
        (x, 1.0, 0.0)
    } else if x <= -1.0 {
        (0.0, 0.0, 0.0)
    } else {
        let p = x + 1.0;
        (
            p * p * p * (3.0 - x) / 16.0,
            p * p * (2.0 - x) / 4.0,
            0.75 * (1.0 - x * x),
        )
    }
}

impl<C: GeneratingCurve> AxisClearance<C> {
    /// Wraps `curve` by the soft maximum alone if it comes within
    /// [`HOLD_WITHIN_OF_HEIGHT`] of its height of the axis, or crosses it;
    /// otherwise gives it back untouched (the tests' way in: the shell's
    /// model goes through [`hold_off_axis`], which trims where it can).
    #[cfg(test)]
    pub fn around(curve: C, offset: f64, cos_omega: f64, cos_mu: f64) -> Result<Self, C> {
        match Reach::of(&curve, offset, cos_omega, cos_mu) {
            Some(reach) => Ok(AxisClearance::held(curve, offset, cos_omega, &reach)),
            None => Err(curve),
        }
    }

    /// Held by the soft maximum at `reach`'s clearance (blend as wide).
    fn held(curve: C, offset: f64, cos_omega: f64, reach: &Reach) -> Self {
        AxisClearance {
            curve,
            offset,
            cos_omega,
            side: reach.side,
            clear: reach.clear,
            blend: reach.clear,
            reach: reach.least,
        }
    }
}

impl<C> AxisClearance<C> {
    /// What holding the curve changed, for the summary.
    pub fn note(&self) -> String {
        let height = self.clear / CLEARANCE_OF_HEIGHT;
        format!(
            "aperture's columellar end held {:.0} % of its height off the coiling axis (it reached {:.1} % {}): a section on the axis sweeps through itself",
            100.0 * CLEARANCE_OF_HEIGHT,
            100.0 * self.reach.abs() / height,
            if self.reach < 0.0 {
                "past it"
            } else {
                "from it"
            }
        )
    }
}

impl<C: GeneratingCurve> GeneratingCurve for AxisClearance<C> {
    fn eval2(&self, s: f64, theta: f64) -> CurveJet {
        let c = self.curve.eval2(s, theta);
        // On the curve's side: v = side·u, held as ṽ = clear + blend·φ.
        let v = self.side * (self.offset + c.x * self.cos_omega);
        if v >= self.clear + self.blend {
            return c;
        }
        let (f, f1, f2) = soft_max((v - self.clear) / self.blend);
        // X̃ = (side·ṽ − A sin β) / cos Ω; dṽ/dv = φ′, d²ṽ/dv² = φ″ / blend,
        // dv/dX = side·cos Ω: so dX̃/dX = φ′, d²X̃/dX² = side·cos Ω·φ″/blend.
        let k2 = self.side * self.cos_omega * f2 / self.blend;
        CurveJet {
            x: (self.side * (self.clear + self.blend * f) - self.offset) / self.cos_omega,
            dx_ds: f1 * c.dx_ds,
            dx_dtheta: f1 * c.dx_dtheta,
            dx_dss: k2 * c.dx_ds * c.dx_ds + f1 * c.dx_dss,
            dx_dstheta: k2 * c.dx_ds * c.dx_dtheta + f1 * c.dx_dstheta,
            dx_dthetatheta: k2 * c.dx_dtheta * c.dx_dtheta + f1 * c.dx_dthetatheta,
            ..c
        }
    }
    fn s_range(&self) -> (f64, f64) {
        self.curve.s_range()
    }
    fn closed(&self) -> bool {
        self.curve.closed()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shell::models::curve::Ellipse;

    #[test]
    fn soft_max_is_c2_at_its_joins() {
        for x in [-1.0, 1.0] {
            let (a, b) = (soft_max(x - 1e-9), soft_max(x + 1e-9));
            assert!((a.0 - b.0).abs() < 1e-8 && (a.1 - b.1).abs() < 1e-8);
            assert!((a.2 - b.2).abs() < 1e-6, "curvature jumps at {x}");
        }
        // Monotone, and never below the identity's clamp max(x, 0).
        let mut last = -1.0;
        for i in 0..=200 {
            let x = -1.5 + 3.0 * i as f64 / 200.0;
            let (f, f1, _) = soft_max(x);
            assert!(f >= x.max(0.0) - 1e-12 && f1 >= 0.0 && f >= last);
            last = f;
        }
    }

    /// Conus's curve (Cortie's Table 1) reaches past the axis: wrapped, no
    /// point of it comes nearer than the clearance, and the derivatives
    /// match central differences of the wrapped curve's own points.
    #[test]
    fn conus_curve_is_held_off_the_axis() {
        let (a, b, phi) = (4.3, 1.0, 78f64.to_radians());
        let range = ((-180f64).to_radians(), 2f64.to_radians());
        let offset = 7.0 * 7f64.to_radians().sin();
        let raw = Ellipse::new(a, b, phi, range);
        let raw_min = (0..=1000)
            .map(|i| {
                offset
                    + raw
                        .eval(range.0 + (range.1 - range.0) * i as f64 / 1000.0, 0.0)
                        .x
            })
            .fold(f64::INFINITY, f64::min);
        assert!(raw_min < 0.0, "the raw curve crosses the axis: {raw_min}");
        let Ok(held) = AxisClearance::around(raw, offset, 1.0, 1.0) else {
            panic!("conus's curve must be wrapped");
        };
        let h = 1e-5;
        for i in 0..=1000 {
            let s = range.0 + (range.1 - range.0) * i as f64 / 1000.0;
            let c = held.eval2(s, 0.0);
            assert!(offset + c.x >= held.clear - 1e-12);
            let raw_u = offset + held.curve.eval(s, 0.0).x;
            if raw_u >= 2.0 * held.clear {
                assert_eq!(c.x, held.curve.eval(s, 0.0).x, "changed away from the axis");
            }
            let (lo, hi) = (held.eval2(s - h, 0.0), held.eval2(s + h, 0.0));
            let d = (hi.x - lo.x) / (2.0 * h);
            assert!((d - c.dx_ds).abs() < 1e-4 * (1.0 + d.abs()), "x_s at {s}");
            let dd = (hi.dx_ds - lo.dx_ds) / (2.0 * h);
            assert!(
                (dd - c.dx_dss).abs() < 1e-3 * (1.0 + dd.abs()),
                "x_ss at {s}"
            );
        }
    }

    /// Tonna's curve (Cortie's Table 1: β = 0, so its s-start lies on the
    /// axis, and it leaves it head-on) is trimmed at its columellar end:
    /// the new end is the clearance from the axis, every point kept is the
    /// modelled curve's, and the end moved by about clearance / radius.
    #[test]
    fn an_end_on_the_axis_is_trimmed_not_flattened() {
        let (a, b) = (58.0, 50.0);
        let range = ((-90f64).to_radians(), 60f64.to_radians());
        let curve: Box<dyn GeneratingCurve> = Box::new(Ellipse::new(a, b, 0.0, range));
        let (held, note) = hold_off_axis(curve, 0.0, 1.0, 1.0);
        let note = note.expect("tonna's curve is held");
        assert!(note.contains("trimmed"), "{note}");
        let (s0, s1) = held.s_range();
        assert_eq!(s1, range.1);
        let raw = Ellipse::new(a, b, 0.0, range);
        let height = b + raw.eval(range.1, 0.0).y; // from Y = −b up to the s-end
        let clear = CLEARANCE_OF_HEIGHT * height;
        assert!((held.eval(s0, 0.0).x - clear).abs() < 1e-9 * height);
        // X = R cos s leaves the axis at speed b per radian.
        assert!(((s0 - range.0) - clear / b).abs() < 0.01 * clear / b);
        for i in 0..=100 {
            let s = s0 + (s1 - s0) * i as f64 / 100.0;
            assert_eq!(held.eval2(s, 0.0), raw.eval2(s, 0.0));
        }
    }

    /// A curve well clear of the axis, on either side of it, comes back
    /// unwrapped.
    #[test]
    fn a_curve_far_from_the_axis_is_untouched() {
        let raw = || Ellipse::new(1.0, 1.0, 0.0, (-3.0, 3.0));
        assert!(AxisClearance::around(raw(), 5.0, 1.0, 1.0).is_err());
        assert!(AxisClearance::around(raw(), -5.0, 1.0, 1.0).is_err());
    }

    /// A curve on the negative side reaching past the axis is held on its
    /// own side.
    #[test]
    fn the_negative_side_is_held_too() {
        let Ok(held) =
            AxisClearance::around(Ellipse::new(1.0, 1.0, 0.0, (-3.0, 3.0)), -0.9, 1.0, 1.0)
        else {
            panic!("must be wrapped");
        };
        assert_eq!(held.side, -1.0);
        for i in 0..=600 {
            let c = held.eval2(-3.0 + i as f64 / 100.0, 0.0);
            assert!(-0.9 + c.x <= -held.clear + 1e-12);
        }
    }
}
