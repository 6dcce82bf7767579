//! Whorl overlap: where a whorl's cross-section reaches into the previous
//! whorl's. The solid stays one closed surface there but self-intersects;
//! the report says where so a later union can resolve it.

use crate::shell::surface::Surface;
use rayon::prelude::*;

/// Rows sampled for the overlap report.
const SAMPLED_ROWS: usize = 128;
/// Points per loop in the overlap test.
const LOOP_POINTS: usize = 96;

#[derive(Debug, Clone, PartialEq, Default)]
pub struct WhorlOverlap {
    /// Rows at least one whorl past the apex that were tested.
    pub sampled_rows: usize,
    /// Of those, rows whose loop reaches into the previous whorl's.
    pub overlapping_rows: usize,
    /// Largest share of a loop's points inside the previous whorl's loop.
    pub max_fraction: f64,
    /// First θ (radians) where an overlap was seen.
    pub first_theta: Option<f64>,
}

impl WhorlOverlap {
    pub fn any(&self) -> bool {
        self.overlapping_rows > 0
    }
}

/// Compares each sampled loop with the loop one whorl earlier, both in
/// meridional coordinates (distance from the axis, height).
pub fn whorl_overlap(surface: &dyn Surface, (t0, t1): (f64, f64)) -> WhorlOverlap {
    let period = surface.whorl_period();
    if t1 - period <= t0 {
        return WhorlOverlap::default();
    }
    let (s0, s1) = surface.s_range();
    let meridional = |theta: f64| -> Vec<[f64; 2]> {
        (0..LOOP_POINTS)
            .map(|k| {
                let s = s0 + (s1 - s0) * k as f64 / (LOOP_POINTS - 1) as f64;
                let p = surface.point(s, theta);
                [p.x.hypot(p.y), p.z]
            })
            .collect()
    };
    let results: Vec<(f64, f64)> = (0..SAMPLED_ROWS)
        .into_par_iter()
        .map(|k| {
            let theta = t0 + period + (t1 - t0 - period) * k as f64 / (SAMPLED_ROWS - 1) as f64;
            let now = meridional(theta);
            let before = meridional(theta - period);
            let inside = now.iter().filter(|q| inside_polygon(q, &before)).count();
            (theta, inside as f64 / now.len() as f64)
        })
        .collect();
    let mut report = WhorlOverlap {
        sampled_rows: results.len(),
        ..Default::default()
    };
    for (theta, frac) in results {
        if frac > 0.0 {
            report.overlapping_rows += 1;
            report.max_fraction = report.max_fraction.max(frac);
            report.first_theta.get_or_insert(theta);
        }
    }
    report
}

/// Even–odd point-in-polygon test (the polygon closes on itself).
fn inside_polygon(q: &[f64; 2], poly: &[[f64; 2]]) -> bool {
    let mut inside = false;
    let n = poly.len();
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        if (a[1] > q[1]) != (b[1] > q[1]) {
            let x = a[0] + (q[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if q[0] < x {
                inside = !inside;
            }
        }
    }
    inside
}
