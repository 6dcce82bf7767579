//! Where a spire is wide enough to print: the first θ at which the outer
//! loop is at least a given width. A solid tip narrower than the process's
//! minimum wall cannot print, so a profile cuts the spire there and the
//! apex cap closes the cut.

use super::section::length_weighted_centroid;
use crate::shell::surface::Surface;

/// Samples around the loop when measuring its width.
const WIDTH_SAMPLES: usize = 256;
/// Rows per turn scanned for the first wide-enough row.
const SCAN_ROWS_PER_TURN: f64 = 64.0;
/// At most this many rows are scanned.
const SCAN_MAX_ROWS: usize = 4096;
/// Bisection steps refining the cut between two scanned rows.
const CUT_BISECTIONS: usize = 40;

/// Twice the smallest distance from the loop's centroid to the loop: the
/// narrowest extent of the aperture at θ (its diameter when round, the
/// minor axis of an ellipse), in the surface's units.
pub fn loop_width(surface: &dyn Surface, theta: f64) -> f64 {
    let (s0, s1) = surface.s_range();
    let denom = if surface.s_closed() {
        WIDTH_SAMPLES
    } else {
        WIDTH_SAMPLES - 1
    } as f64;
    let pts: Vec<_> = (0..WIDTH_SAMPLES)
        .map(|k| surface.point(s0 + (s1 - s0) * k as f64 / denom, theta))
        .collect();
    let c = length_weighted_centroid(&pts);
    2.0 * pts
        .iter()
        .map(|p| p.distance(c))
        .fold(f64::INFINITY, f64::min)
}

/// The first θ (from the apex) at which the loop is at least `width` wide;
/// `None` when the apex already is (nothing to cut) or no row is (the
/// shell is narrower than that everywhere: left whole, for the check to
/// refuse).
pub fn first_theta_with_width(surface: &dyn Surface, width: f64) -> Option<f64> {
    let (t0, t1) = surface.theta_range();
    let wide = |t: f64| loop_width(surface, t) >= width;
    if wide(t0) {
        return None;
    }
    let turns = (t1 - t0) / surface.whorl_period();
    let rows = ((turns * SCAN_ROWS_PER_TURN).ceil() as usize).clamp(2, SCAN_MAX_ROWS);
    let theta_of = |k: usize| t0 + (t1 - t0) * k as f64 / rows as f64;
    let k = (1..=rows).find(|&k| wide(theta_of(k)))?;
    let (mut lo, mut hi) = (theta_of(k - 1), theta_of(k));
    for _ in 0..CUT_BISECTIONS {
        let mid = 0.5 * (lo + hi);
        if wide(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Some(hi)
}
