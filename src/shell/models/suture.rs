//! Burying the suture end of Cortie's generating curve in the whorl before.
//!
//! An open aperture is closed by its chord, which meets the curve at a
//! corner. At the columellar end that corner lies on the axis side, inside
//! the shell; at the other end it should lie inside the previous whorl,
//! where the whorls overlap. With Cortie's and Picado's s-ranges it often
//! does not quite: the corner stands out of the previous whorl's surface as
//! a fin along every suture, a wedge of the curve and the chord 0.3–0.8 mm
//! high on an 80 mm shell, and its tip is thinner than any process prints
//! (the check measured 94 mm² of achatina's spire and 205 mm² of terebra's
//! below 0.8 mm, almost all of it along the sutures).
//!
//! In a plane through the coiling axis (Cortie with μ = Ω = 0) the previous
//! whorl's section is this one scaled by e^(−2π cot α) about the apex, so
//! whether the corner is inside it is a question in the plane. Where it is
//! not, the curve is carried on past its end (an ellipse simply continues)
//! until its end lies inside the previous section, a little deep; the chord
//! then closes from there. What is added lies inside the previous whorl,
//! so the union shows none of it: the suture becomes the groove where the
//! two outer walls cross.

use super::clearance::Trimmed;
use super::curve::GeneratingCurve;
use std::f64::consts::TAU;

/// How deep inside the previous section the end must lie, as a share of
/// the aperture's height (the corner clears the union's surface by that).
/// Measured: 2% deep, terebra's union kept 4 crossing triangle pairs
/// through three cuts (the corner ran close under the previous whorl's
/// surface); 4% deep it is clean at the first.
pub const BURIED_OF_HEIGHT: f64 = 0.04;
/// The longest the curve is carried on, as a share of a full turn of s.
const MAX_EXTENSION_OF_TURN: f64 = 0.25;
/// Samples of the previous section's outline, and steps of the extension.
const OUTLINE_SAMPLES: usize = 512;
const EXTENSION_STEPS: usize = 256;

/// The section's frame in a plane through the axis: radial u = A sin β + X,
/// axial w = −A cos β + Y (Cortie at θ = 0 with μ = Ω = 0), and the scale
/// of the previous whorl, e^(−2π cot α).
#[derive(Debug, Clone, Copy)]
pub struct MeridianFrame {
    pub u0: f64,
    pub w0: f64,
    pub previous_scale: f64,
}

/// Carries the curve's suture end (the end farther from the axis) on until
/// it lies inside the previous whorl's section; the curve is given back
/// untouched where that end already does, where no extension within a
/// quarter turn of s reaches inside, or where the whorls do not overlap.
pub fn bury_suture_end(
    curve: Box<dyn GeneratingCurve>,
    frame: MeridianFrame,
) -> (Box<dyn GeneratingCurve>, Option<String>) {
    let Some(s_range) = buried_range(curve.as_ref(), frame) else {
        return (curve, None);
    };
    let (s0, s1) = curve.s_range();
    let note = format!(
        "aperture's suture end carried on into the previous whorl (s {:.1}°–{:.1}° of {:.1}°–{:.1}°): its chord corner stood out of the suture as a thin fin",
        s_range.0.to_degrees(),
        s_range.1.to_degrees(),
        s0.to_degrees(),
        s1.to_degrees()
    );
    (Box::new(Trimmed { curve, s_range }), Some(note))
}

/// The extended s-range, or `None` when nothing is to be done.
fn buried_range(curve: &dyn GeneratingCurve, frame: MeridianFrame) -> Option<(f64, f64)> {
    let (s0, s1) = curve.s_range();
    let q = |s: f64| {
        let c = curve.eval(s, 0.0);
        (frame.u0 + c.x, frame.w0 + c.y)
    };
    let lambda = frame.previous_scale;
    if curve.closed() || !(lambda > 0.0 && lambda < 1.0) {
        return None;
    }
    // The previous whorl's closed section: its curve, scaled, and the chord
    // back to the start (implicit in the polygon).
    let outline: Vec<(f64, f64)> = (0..=OUTLINE_SAMPLES)
        .map(|i| {
            let (u, w) = q(s0 + (s1 - s0) * i as f64 / OUTLINE_SAMPLES as f64);
            (lambda * u, lambda * w)
        })
        .collect();
    let (w_lo, w_hi) = outline
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.1 / lambda), b.max(p.1 / lambda))
        });
    let depth = BURIED_OF_HEIGHT * (w_hi - w_lo);
    let buried = |s: f64| {
        let p = q(s);
        inside(&outline, p) && distance_to_outline(&outline, p) >= depth
    };
    // The suture end: the one farther from the axis.
    let at_end = q(s1).0.abs() >= q(s0).0.abs();
    let (end, dir) = if at_end { (s1, 1.0) } else { (s0, -1.0) };
    if buried(end) {
        return None;
    }
    let reach = MAX_EXTENSION_OF_TURN * TAU;
    let found = (1..=EXTENSION_STEPS)
        .map(|k| end + dir * reach * k as f64 / EXTENSION_STEPS as f64)
        .find(|&s| buried(s))?;
    Some(if at_end { (s0, found) } else { (found, s1) })
}

/// Even-odd point in polygon (closed by its last edge back to the first).
fn inside(poly: &[(f64, f64)], p: (f64, f64)) -> bool {
    let mut c = false;
    let n = poly.len();
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        if (a.1 > p.1) != (b.1 > p.1) {
            let x = a.0 + (p.1 - a.1) * (b.0 - a.0) / (b.1 - a.1);
            if p.0 < x {
                c = !c;
            }
        }
    }
    c
}

/// Distance from `p` to the polygon's boundary.
fn distance_to_outline(poly: &[(f64, f64)], p: (f64, f64)) -> f64 {
    let n = poly.len();
    (0..n)
        .map(|i| {
            let (a, b) = (poly[i], poly[(i + 1) % n]);
            let (dx, dy) = (b.0 - a.0, b.1 - a.1);
            let len2 = dx * dx + dy * dy;
            let t = if len2 > 0.0 {
                (((p.0 - a.0) * dx + (p.1 - a.1) * dy) / len2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let (x, y) = (a.0 + t * dx - p.0, a.1 + t * dy - p.1);
            (x * x + y * y).sqrt()
        })
        .fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shell::models::curve::Ellipse;
    use std::f64::consts::PI;

    /// A unit circle about (u, w) = (1.3, −3) over s ∈ [−π, `s1`]; the
    /// previous whorl 0.8 of it about the apex: a circle of radius 0.8
    /// about (1.04, −2.4), over the same s, closed by its chord.
    fn circle(s1: f64) -> (Box<dyn GeneratingCurve>, MeridianFrame) {
        let curve = Box::new(Ellipse::new(1.0, 1.0, 0.0, (-PI, s1)));
        let frame = MeridianFrame {
            u0: 1.3,
            w0: -3.0,
            previous_scale: 0.8,
        };
        (curve, frame)
    }

    /// Inside the previous section, independently: in its disk and on the
    /// disk's side of its chord (from its s-end back to its s-start).
    fn in_previous(u: f64, w: f64, s1: f64) -> bool {
        let (cu, cw, r) = (1.04, -2.4, 0.8);
        let start = (cu + r * (-PI).cos(), cw + r * (-PI).sin());
        let end = (cu + r * s1.cos(), cw + r * s1.sin());
        let side = |p: (f64, f64)| {
            (end.0 - start.0) * (p.1 - start.1) - (end.1 - start.1) * (p.0 - start.0)
        };
        let in_disk = (u - cu).powi(2) + (w - cw).powi(2) < r * r;
        in_disk && side((u, w)) * side((cu, cw - r)) > 0.0
    }

    /// The suture end at s = 0.5 lies outside the previous section: the
    /// curve is carried on, every added point the circle's own, until its
    /// end lies inside it; the columellar end stays.
    #[test]
    fn a_suture_end_outside_the_previous_whorl_is_carried_into_it() {
        let (curve, frame) = circle(0.5);
        assert!(!in_previous(1.3 + 0.5f64.cos(), -3.0 + 0.5f64.sin(), 0.5));
        let range = buried_range(curve.as_ref(), frame).expect("extended");
        assert_eq!(range.0, -PI);
        assert!(range.1 > 0.5 && range.1 < 0.5 + 0.25 * TAU, "{range:?}");
        let (u, w) = (1.3 + range.1.cos(), -3.0 + range.1.sin());
        assert!(in_previous(u, w, 0.5), "end at ({u}, {w})");
        let (held, note) = bury_suture_end(curve, frame);
        assert_eq!(held.s_range(), range);
        assert!(note.unwrap().contains("suture end"));
    }

    /// Ending at s = 1.2 the end is inside already: nothing changes.
    #[test]
    fn a_buried_end_is_left() {
        let (curve, frame) = circle(1.2);
        assert!(in_previous(1.3 + 1.2f64.cos(), -3.0 + 1.2f64.sin(), 1.2));
        assert!(buried_range(curve.as_ref(), frame).is_none());
    }

    /// Whorls that do not overlap (the previous one half the size, no
    /// offset along the axis): no extension within a quarter turn reaches
    /// it, and the curve is left.
    #[test]
    fn an_end_that_cannot_reach_the_previous_whorl_is_left() {
        let curve = Box::new(Ellipse::new(1.0, 1.0, 0.0, (-PI, 0.5)));
        let frame = MeridianFrame {
            u0: 2.0,
            w0: 0.0,
            previous_scale: 0.5,
        };
        let (_, note) = bury_suture_end(curve, frame);
        assert!(note.is_none());
    }
}
