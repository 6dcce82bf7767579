//! Where the cavity can run: a row takes an inner wall only where the
//! offset by the wall thickness neither folds nor leaves a sliver. Judged
//! on the body's own sampling of the exact section, so the decision does
//! not depend on how finely a mesh is later drawn.

use super::section::{Section, Walls, inner_section, loop_plane_normal};
use crate::tolerances::OFFSET_CURVATURE_MARGIN;
use glam::DVec3;
use rayon::prelude::*;
use std::f64::consts::TAU;

/// Points along the aperture the fit is judged on.
const FIT_ARC_SAMPLES: usize = 256;
/// Points along the chord.
const FIT_CHORD_SAMPLES: usize = 32;
/// Rows per turn scanned for the cavity's start before it is refined.
const FIT_ROWS_PER_TURN: f64 = 128.0;
/// At most this many rows are scanned (long, fast-coiling shells).
const FIT_MAX_ROWS: usize = 4096;
/// Bisection steps that refine the cavity's start between two rows.
const START_BISECTIONS: usize = 40;
/// A row takes an inner wall only if less than this share of its loop
/// (by length) is trimmed away at the corners: thinner cavities are
/// slivers, left solid.
const MAX_TRIMMED_SHARE: f64 = 0.25;
/// Smallest cavity cross-section, as a share of the loop's, given a wall.
const MIN_CAVITY_AREA_SHARE: f64 = 0.05;
/// Step in θ (radians) for the fold test across growth.
const THETA_FOLD_STEP: f64 = 1e-3;
/// Points along the aperture for the fold test across growth.
const THETA_FOLD_SAMPLES: usize = 64;

/// Whether the inner wall fits at θ.
pub fn fits(body: &Walls<'_>, theta: f64) -> bool {
    let plane_normal = loop_plane_normal(body.base(), theta);
    if inner_section(body, theta, plane_normal).is_err() {
        return false;
    }
    let sec = Section::new(*body, theta, true);
    let base = body.base();
    let (s0, s1) = base.s_range();
    let closed = body.closed();
    let n = FIT_ARC_SAMPLES;
    let denom = if closed { n } else { n - 1 } as f64;
    let arc_s: Vec<f64> = (0..n).map(|k| s0 + (s1 - s0) * k as f64 / denom).collect();
    let mut outer = Vec::with_capacity(n + FIT_CHORD_SAMPLES);
    let mut inner = Vec::with_capacity(n + FIT_CHORD_SAMPLES);
    let mut trimmed = Vec::with_capacity(n + FIT_CHORD_SAMPLES);
    let mut corner = Vec::with_capacity(n + FIT_CHORD_SAMPLES);
    for (k, &s) in arc_s.iter().enumerate() {
        let e = base.eval(s, theta);
        if e.normal() == DVec3::ZERO {
            return false;
        }
        outer.push(e.p);
        let Some((q, _)) = sec.inner_arc(s) else {
            return false;
        };
        inner.push(q);
        trimmed.push(sec.arc_trimmed_to(s).is_some());
        corner.push(!closed && (k == 0 || k == n - 1));
    }
    if let Some(chord) = sec.inner.and_then(|i| i.chord) {
        for k in 1..=FIT_CHORD_SAMPLES {
            let lambda = k as f64 / (FIT_CHORD_SAMPLES + 1) as f64;
            outer.push(chord.point(lambda));
            let Some((q, _)) = sec.inner_chord(lambda) else {
                return false;
            };
            inner.push(q);
            trimmed.push(sec.chord_trimmed_to(lambda).is_some());
            corner.push(false);
        }
    }
    let m = outer.len();
    // The trimmed share, by length of the base loop.
    let (mut total, mut cut) = (0.0, 0.0);
    for j in 0..m {
        let l = outer[j].distance(outer[(j + 1) % m]);
        total += l;
        if trimmed[j] {
            cut += l;
        }
    }
    if cut >= MAX_TRIMMED_SHARE * total {
        return false;
    }
    // The cavity's cross-section keeps the loop's orientation and a share
    // of its area; a thin lens of an aperture inverts instead.
    let area = |pts: &[DVec3]| -> f64 {
        (0..m)
            .map(|i| pts[i].cross(pts[(i + 1) % m]))
            .sum::<DVec3>()
            .dot(sec.plane_normal)
            / 2.0
    };
    let (outer_area, inner_area) = (area(&outer), area(&inner));
    if inner_area * outer_area <= 0.0 || inner_area.abs() < MIN_CAVITY_AREA_SHARE * outer_area.abs()
    {
        return false;
    }
    // No fold along the aperture: no inner edge may shrink below
    // 1 − 1/margin of its outer edge or turn back (t·κ < 1).
    let min_ratio = 1.0 - 1.0 / OFFSET_CURVATURE_MARGIN;
    let keeps_direction = |pa: DVec3, pb: DVec3, qa: DVec3, qb: DVec3| {
        let d = pb - pa;
        (qb - qa).dot(d) >= min_ratio * d.length_squared()
    };
    for j in 0..m {
        let k = (j + 1) % m;
        if trimmed[j] || trimmed[k] || corner[j] || corner[k] {
            continue;
        }
        if !keeps_direction(outer[j], outer[k], inner[j], inner[k]) {
            return false;
        }
    }
    // Nor across growth, away from the chord's corners.
    let t = body.thickness_mm();
    let sigma = body.sigma();
    let h = THETA_FOLD_STEP;
    let margin = if closed { 0.0 } else { (s1 - s0) / 8.0 };
    (0..THETA_FOLD_SAMPLES).all(|k| {
        let s = s0 + margin + (s1 - s0 - 2.0 * margin) * k as f64 / (THETA_FOLD_SAMPLES - 1) as f64;
        let (lo, hi) = (base.eval(s, theta - h), base.eval(s, theta + h));
        let (ql, qh) = (
            lo.p - t * sigma * lo.normal(),
            hi.p - t * sigma * hi.normal(),
        );
        keeps_direction(lo.p, hi.p, ql, qh)
    })
}

/// Where the cavity starts: the smallest θ from which the wall fits all
/// the way to the lip, no earlier than `inner_turns` before it, and far
/// enough from the apex that the two caps do not touch. `None` when the
/// wall does not fit even at the lip: the shell is solid.
pub fn cavity_start(
    body: &Walls<'_>,
    (t0, t1): (f64, f64),
    inner_turns: Option<f64>,
) -> Option<f64> {
    let rows = (((t1 - t0) / TAU * FIT_ROWS_PER_TURN).ceil() as usize).clamp(2, FIT_MAX_ROWS);
    let theta_of = |k: usize| t1 - (t1 - t0) * k as f64 / rows as f64;
    let ok: Vec<bool> = (0..=rows)
        .into_par_iter()
        .map(|k| fits(body, theta_of(k)))
        .collect();
    if !ok[0] {
        return None;
    }
    let first_bad = ok.iter().position(|&f| !f);
    let mut start = match first_bad {
        None => t0,
        Some(k) => {
            // Between row k − 1 (fits) and row k (does not).
            let (mut good, mut bad) = (theta_of(k - 1), theta_of(k));
            for _ in 0..START_BISECTIONS {
                let mid = 0.5 * (good + bad);
                if fits(body, mid) {
                    good = mid;
                } else {
                    bad = mid;
                }
            }
            good
        }
    };
    if let Some(turns) = inner_turns {
        start = start.max(t1 - TAU * turns);
    }
    // The inner cap must stand a wall's thickness from the apex cap.
    let apex_centre = body.loop_centroid(t0);
    let t = body.thickness_mm();
    if body.loop_centroid(start).distance(apex_centre) < t {
        let (mut near, mut far) = (start, t1);
        if body.loop_centroid(far).distance(apex_centre) < t {
            return None;
        }
        for _ in 0..START_BISECTIONS {
            let mid = 0.5 * (near + far);
            if body.loop_centroid(mid).distance(apex_centre) < t {
                near = mid;
            } else {
                far = mid;
            }
        }
        start = far;
    }
    (start < t1).then_some(start)
}
