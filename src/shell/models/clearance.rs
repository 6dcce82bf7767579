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
//! What folds is not always the axis. A section's points move, as θ grows,
//! by a rotation about the axis and a scaling about the apex; where that
//! motion lies in the section's own plane the sweep turns back through
//! itself. In a plane through the axis (μ = Ω = 0) that is the axis itself;
//! a tilted plane (μ or Ω ≠ 0) folds along another line of the plane
//! ([`FoldLine`]), and natalina's aperture, which keeps 12% of its height
//! from the axis, reaches 9.6% across its fold line: every piece of it
//! crossed itself.
//!
//! So the curve is kept at least `clear` from the fold line, in the
//! coordinate u = the in-plane distance from it (in a plane through the
//! axis the radial coordinate, u = A sin β + X), or from the axis where
//! the fold line asks nothing. Where an open curve reaches the line
//! (touches or crosses it) only near an end (its columellar end: tonna,
//! conus), the curve is trimmed there, at the s where u = clear, and the chord closes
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

/// The line of a Cortie section's plane about which growth folds the
/// sweep, as the in-plane distance of the curve's point (X, Y) from it:
/// u = offset + dx·X + dy·Y (model units; the sign says the side).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FoldLine {
    pub offset: f64,
    pub dx: f64,
    pub dy: f64,
}

impl FoldLine {
    /// The axis's own trace in Cortie's rotating frame: the radial
    /// coordinate u = A sin β + X cos Ω (`offset` A sin β). In a plane
    /// through the axis (Ω = μ = 0) it is the fold line too.
    pub fn radial(offset: f64, cos_omega: f64) -> FoldLine {
        FoldLine {
            offset,
            dx: cos_omega,
            dy: 0.0,
        }
    }

    /// For Cortie's section at θ = 0 (angles in radians, `distance` A):
    /// p(X, Y) = (A sin β + X cos Ω, −X sin Ω − Y sin μ, −A cos β + Y cos μ),
    /// moving per radian of θ by v = −ẑ × p + p·cot α (the rotation and the
    /// growth; mirroring x mirrors the fold with it). The fold is where
    /// v·n = 0, n the plane's normal: v·n is affine in (X, Y); divided by
    /// its gradient's length in the plane (whose X and Y axes meet at
    /// cos⁻¹(sin Ω sin μ)) it is the distance from the line.
    pub fn cortie(distance: f64, alpha: f64, beta: f64, mu: f64, omega: f64) -> FoldLine {
        let (sb, cb) = beta.sin_cos();
        let (sm, cm) = mu.sin_cos();
        let (so, co) = omega.sin_cos();
        let k = alpha.cos() / alpha.sin();
        let a = distance;
        // v·n with n = e_X × e_Y = (−sin Ω cos μ, −cos Ω cos μ, −cos Ω sin μ).
        let gx = cm;
        let gy = cm * sm * so;
        let g0 = cm * a * sb * co + k * a * (cb * co * sm - sb * so * cm);
        // The gradient as a vector c = p·e_X + q·e_Y of the plane:
        // c·e_X = gx, c·e_Y = gy, with e_X·e_Y = sin Ω sin μ.
        let e = so * sm;
        let det = 1.0 - e * e;
        let (p, q) = ((gx - e * gy) / det, (gy - e * gx) / det);
        let norm = (p * gx + q * gy).sqrt();
        FoldLine {
            offset: g0 / norm,
            dx: gx / norm,
            dy: gy / norm,
        }
    }

    fn u(&self, x: f64, y: f64) -> f64 {
        self.offset + self.dx * x + self.dy * y
    }
}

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

/// Holds an open curve off the first of `lines` it comes near (the last is
/// the axis's own; see the module): trimmed where only its ends come near,
/// held by the soft maximum where the rest does, given back untouched where
/// it keeps
/// [`HOLD_WITHIN_OF_HEIGHT`] of its height from every line. `cos_mu`
/// projects Y onto the axis (for the aperture's height). Returns the curve
/// and what was done, for the summary.
///
/// A Cortie shell passes its fold line, then its radial line (the axis's
/// trace in the rotating frame, u = A sin β + X cos Ω): the two are one in
/// a plane through the axis; in a tilted one, tonna's columellar end lies
/// on the axis but 1.7% of its height from its fold line, and trimmed at
/// the axis its first piece crossed itself in 3 triangle pairs, untrimmed
/// in 7.
pub fn hold_off_axis(
    curve: Box<dyn GeneratingCurve>,
    lines: &[FoldLine],
    cos_mu: f64,
) -> (Box<dyn GeneratingCurve>, Option<String>) {
    let Some((fold, reach)) = lines
        .iter()
        .find_map(|&line| Reach::of(curve.as_ref(), line, cos_mu).map(|r| (line, r)))
    else {
        return (curve, None);
    };
    let off_axis = Some(&fold) != lines.last();
    let line = if off_axis {
        "the line its tilted plane folds about as it grows"
    } else {
        "the coiling axis"
    };
    let (s0, s1) = curve.s_range();
    let v = |s: f64| {
        let c = curve.eval(s, 0.0);
        reach.side * fold.u(c.x, c.y)
    };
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
            "aperture's columellar end trimmed where it comes within {:.0} % of its height of {line} (s {:.1}°–{:.1}° of {:.1}°–{:.1}°; it reached {:.1} % {}): a section on it sweeps through itself",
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
    let held = AxisClearance::held(curve, fold, &reach);
    let note = held.note(line);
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
    /// from the fold line (or the geometry gives nothing to hold: no
    /// height, a fold line that X does not cross).
    fn of(curve: &dyn GeneratingCurve, fold: FoldLine, cos_mu: f64) -> Option<Reach> {
        let (s0, s1) = curve.s_range();
        let (mut u, mut z_lo, mut z_hi) = (Vec::new(), f64::INFINITY, f64::NEG_INFINITY);
        for i in 0..=SAMPLES {
            let c = curve.eval(s0 + (s1 - s0) * i as f64 / SAMPLES as f64, 0.0);
            u.push(fold.u(c.x, c.y));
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
        (near && fold.dx > 0.0 && clear.is_finite() && clear > 0.0).then_some(Reach {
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

/// A generating curve kept from its fold line, by moving X alone.
pub struct AxisClearance<C> {
    pub curve: C,
    /// u, the distance from the fold line, in X and Y.
    pub fold: FoldLine,
    /// Which side of the line the curve lies on (+1, or −1 where u < 0
    /// over most of it: natalina's β = −40°).
    pub side: f64,
    /// The least u on that side (model units).
    pub clear: f64,
    /// Half-width of the blend (model units).
    pub blend: f64,
    /// The curve's least u as modelled, on its side (negative: past the
    /// line).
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
    pub fn around(curve: C, fold: FoldLine, cos_mu: f64) -> Result<Self, C> {
        match Reach::of(&curve, fold, cos_mu) {
            Some(reach) => Ok(AxisClearance::held(curve, fold, &reach)),
            None => Err(curve),
        }
    }

    /// Held by the soft maximum at `reach`'s clearance (blend as wide).
    fn held(curve: C, fold: FoldLine, reach: &Reach) -> Self {
        AxisClearance {
            curve,
            fold,
            side: reach.side,
            clear: reach.clear,
            blend: reach.clear,
            reach: reach.least,
        }
    }
}

impl<C> AxisClearance<C> {
    /// What holding the curve changed, for the summary.
    pub fn note(&self, line: &str) -> String {
        let height = self.clear / CLEARANCE_OF_HEIGHT;
        format!(
            "aperture's columellar end held {:.0} % of its height off {line} (it reached {:.1} % {}): a section on it sweeps through itself",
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
        let FoldLine { offset, dx, dy } = self.fold;
        // On the curve's side: v = side·u, held as ṽ = clear + blend·φ.
        let v = self.side * (offset + dx * c.x + dy * c.y);
        if v >= self.clear + self.blend {
            return c;
        }
        let (f, f1, f2) = soft_max((v - self.clear) / self.blend);
        // X̃ = (side·ṽ − offset − dy·Y) / dx. With w = dx·X + dy·Y (so
        // v = side·(offset + w)), dṽ/dv = φ′ and d²ṽ/dv² = φ″/blend:
        // X̃′ = (φ′·w′ − dy·Y′)/dx, X̃″ = (side·φ″/blend·w′² + φ′·w″ − dy·Y″)/dx
        // (and the mixed terms alike). With dy = 0 (a plane through the
        // axis) only X's own derivatives scale, as they did before.
        let w = |x: f64, y: f64| dx * x + dy * y;
        let (ws, wt) = (w(c.dx_ds, c.dy_ds), w(c.dx_dtheta, c.dy_dtheta));
        let k2 = self.side * f2 / self.blend;
        let first = |wd: f64, yd: f64| (f1 * wd - dy * yd) / dx;
        let second =
            |wa: f64, wb: f64, wd2: f64, yd2: f64| (k2 * wa * wb + f1 * wd2 - dy * yd2) / dx;
        CurveJet {
            x: (self.side * (self.clear + self.blend * f) - offset - dy * c.y) / dx,
            dx_ds: first(ws, c.dy_ds),
            dx_dtheta: first(wt, c.dy_dtheta),
            dx_dss: second(ws, ws, w(c.dx_dss, c.dy_dss), c.dy_dss),
            dx_dstheta: second(ws, wt, w(c.dx_dstheta, c.dy_dstheta), c.dy_dstheta),
            dx_dthetatheta: second(
                wt,
                wt,
                w(c.dx_dthetatheta, c.dy_dthetatheta),
                c.dy_dthetatheta,
            ),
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
        let Ok(held) = AxisClearance::around(raw, FoldLine::radial(offset, 1.0), 1.0) else {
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
        let (held, note) = hold_off_axis(curve, &[FoldLine::radial(0.0, 1.0)], 1.0);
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

    /// The fold line is where the section's own motion (the Cortie surface's
    /// analytic ∂p/∂θ) lies in its plane, and u is the in-plane distance from
    /// it: over sections of several tilts, u is proportional to the normal
    /// speed with one factor for every point, and its gradient in the plane
    /// (fitted through three points of the section, in 3-D) has length 1.
    #[test]
    fn the_fold_line_is_where_growth_runs_in_the_plane() {
        use crate::shell::models::cortie::{Cortie, CortieAngles};
        use crate::shell::surface::Surface;
        for (alpha, beta, mu, omega) in [
            (80.0, -40.0, 10.0, 30.0),
            (86.0, 11.0, 0.0, 24.0),
            (82.4, 0.0, 10.0, 0.0),
            (70.0, 25.0, -20.0, 45.0),
        ] {
            let r = |d: f64| f64::to_radians(d);
            let (distance, range) = (25.0, (r(-270.0), r(62.0)));
            let curve = Ellipse::new(12.0, 16.0, r(55.0), range);
            let shell = Cortie::new(
                CortieAngles {
                    alpha: r(alpha),
                    beta: r(beta),
                    mu: r(mu),
                    omega: r(omega),
                },
                distance,
                1.0,
                (0.0, 10.0),
                Ellipse::new(12.0, 16.0, r(55.0), range),
            );
            let fold = FoldLine::cortie(distance, r(alpha), r(beta), r(mu), r(omega));
            let at = |i: usize| range.0 + (range.1 - range.0) * i as f64 / 40.0;
            let point = |i: usize| shell.eval(at(i), 0.0);
            let u = |i: usize| {
                let c = curve.eval(at(i), 0.0);
                fold.u(c.x, c.y)
            };
            let (p1, p2, p3) = (point(3).p, point(17).p, point(29).p);
            let n = (p2 - p1).cross(p3 - p1).normalize();
            let ratios: Vec<f64> = (0..=40)
                .filter(|&i| u(i).abs() > 0.5)
                .map(|i| point(i).dtheta.dot(n) / u(i))
                .collect();
            assert!(ratios.len() > 20);
            for q in &ratios {
                assert!((q - ratios[0]).abs() < 1e-9 * ratios[0].abs(), "{ratios:?}");
            }
            let (e1, e2) = (p2 - p1, p3 - p1);
            let (d1, d2) = (u(17) - u(3), u(29) - u(3));
            let (g11, g12, g22) = (e1.dot(e1), e1.dot(e2), e2.dot(e2));
            let det = g11 * g22 - g12 * g12;
            let (a, b) = ((d1 * g22 - d2 * g12) / det, (d2 * g11 - d1 * g12) / det);
            let gradient = (a * d1 + b * d2).sqrt();
            assert!((gradient - 1.0).abs() < 1e-9, "|∇u| = {gradient}");
        }
    }

    /// A curve well clear of the axis, on either side of it, comes back
    /// unwrapped.
    #[test]
    fn a_curve_far_from_the_axis_is_untouched() {
        let raw = || Ellipse::new(1.0, 1.0, 0.0, (-3.0, 3.0));
        assert!(AxisClearance::around(raw(), FoldLine::radial(5.0, 1.0), 1.0).is_err());
        assert!(AxisClearance::around(raw(), FoldLine::radial(-5.0, 1.0), 1.0).is_err());
    }

    /// A curve on the negative side reaching past the axis is held on its
    /// own side.
    #[test]
    fn the_negative_side_is_held_too() {
        let Ok(held) = AxisClearance::around(
            Ellipse::new(1.0, 1.0, 0.0, (-3.0, 3.0)),
            FoldLine::radial(-0.9, 1.0),
            1.0,
        ) else {
            panic!("must be wrapped");
        };
        assert_eq!(held.side, -1.0);
        for i in 0..=600 {
            let c = held.eval2(-3.0 + i as f64 / 100.0, 0.0);
            assert!(-0.9 + c.x <= -held.clear + 1e-12);
        }
    }
}
