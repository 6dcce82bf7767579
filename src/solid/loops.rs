//! One cross-section loop of the solid: the aperture (closed by its chord
//! when open) with exact outward normals, and its inward offset.

use crate::geometry::Surface;
use crate::tessellate::Grid;
use crate::tolerances::OFFSET_CURVATURE_MARGIN;
use glam::DVec3;

/// Floor of 1 + n_a·n_c in the miter at a chord corner; caps the miter
/// length at 8 t for very sharp corners.
const MITER_FLOOR: f64 = 0.125;
/// Step in θ (radians) for the curvature across growth.
const THETA_CURVATURE_STEP: f64 = 1e-3;

/// A corner where an open aperture meets its closing chord.
#[derive(Debug, Clone, Copy)]
pub struct Corner {
    pub j: usize,
    pub n_arc: DVec3,
    pub n_chord: DVec3,
}

impl Corner {
    /// Direction whose offset by t lands on both offset lines.
    fn miter(&self) -> DVec3 {
        (self.n_arc + self.n_chord) / (1.0 + self.n_arc.dot(self.n_chord)).max(MITER_FLOOR)
    }
}

/// Points and exact outward normals of one loop.
#[derive(Debug, Clone)]
pub struct LoopFrame {
    pub points: Vec<DVec3>,
    /// Outward unit normals (zero where the surface degenerates); at the
    /// chord corners, the arc's own normal.
    pub normals: Vec<DVec3>,
    /// Number of aperture samples; chord points follow them.
    pub arc_len: usize,
    /// [corner at s start (j = 0), corner at s end (j = arc_len − 1)].
    pub corners: Option<[Corner; 2]>,
}

/// The inner wall's loop.
pub struct InnerLoop {
    pub points: Vec<DVec3>,
    /// Unit normals facing the cavity (outward of the solid).
    pub normals: Vec<DVec3>,
    /// (column, corner column) for offset points that fold past a corner.
    pub collapsed: Vec<(u32, u32)>,
}

/// Evaluates the loop at `theta`; `sigma` (±1) orients normals outward.
pub fn eval_loop(surface: &dyn Surface, grid: &Grid, theta: f64, sigma: f64) -> LoopFrame {
    let ns = grid.s.len();
    let mut points = Vec::with_capacity(grid.loop_len());
    let mut normals = Vec::with_capacity(grid.loop_len());
    let mut dthetas = Vec::with_capacity(2);
    for (j, &s) in grid.s.iter().enumerate() {
        let sp = surface.eval(s, theta);
        points.push(sp.p);
        normals.push(sigma * sp.normal());
        if j == 0 || j == ns - 1 {
            dthetas.push(sp.dtheta);
        }
    }
    let mut corners = None;
    if grid.chord_points > 0 || !surface.s_closed() {
        let (a, b) = (points[ns - 1], points[0]);
        let (da, db) = (dthetas[dthetas.len() - 1], dthetas[0]);
        let chord = b - a;
        let nc = grid.chord_points;
        for k in 1..=nc {
            let lambda = k as f64 / (nc + 1) as f64;
            points.push(a + lambda * chord);
            normals.push(sigma * chord.cross(da + lambda * (db - da)).normalize_or_zero());
        }
        corners = Some([
            Corner {
                j: 0,
                n_arc: normals[0],
                n_chord: sigma * chord.cross(db).normalize_or_zero(),
            },
            Corner {
                j: ns - 1,
                n_arc: normals[ns - 1],
                n_chord: sigma * chord.cross(da).normalize_or_zero(),
            },
        ]);
    }
    LoopFrame {
        points,
        normals,
        arc_len: ns,
        corners,
    }
}

impl LoopFrame {
    /// Normals to report for the outer wall: at the corners the mean of
    /// the two sides.
    pub fn outer_normals(&self) -> Vec<DVec3> {
        let mut n = self.normals.clone();
        if let Some(cs) = &self.corners {
            for c in cs {
                n[c.j] = (c.n_arc + c.n_chord).normalize_or_zero();
            }
        }
        n
    }

    /// Offsets the loop by `t` along the inward normal. Near a chord corner
    /// the offsets of the two sides cross; points past the other side's
    /// offset line collapse onto the corner's miter point (the exact inward
    /// offset of a convex corner).
    pub fn offset_inward(&self, t: f64) -> InnerLoop {
        let m = self.points.len();
        let mut points: Vec<DVec3> = (0..m).map(|j| self.points[j] - t * self.normals[j]).collect();
        let mut normals: Vec<DVec3> = self.normals.iter().map(|&n| -n).collect();
        let mut collapsed = Vec::new();
        if let Some(corners) = &self.corners {
            let ns = self.arc_len;
            let nc = m - ns;
            for (ci, c) in corners.iter().enumerate() {
                let p = self.points[c.j];
                points[c.j] = p - t * c.miter();
                normals[c.j] = -c.miter().normalize_or_zero();
                let miter_point = points[c.j];
                // A point collapses when its offset crossed the other side's
                // offset line, or fell behind the miter point (a fold where
                // the aperture is sharper than the wall near its end).
                let folded = |j: usize, side: DVec3| {
                    let q = points[j];
                    (q - (p - t * side)).dot(side) > 0.0
                        || (q - miter_point).dot(self.points[j] - p) <= 0.0
                };
                // Arc side, walking away from the corner up to mid-arc.
                let arc: Vec<usize> = if ci == 0 {
                    (1..ns / 2).collect()
                } else {
                    (ns / 2..ns - 1).rev().collect()
                };
                for j in arc {
                    if !folded(j, c.n_chord) {
                        break;
                    }
                    collapsed.push((j as u32, c.j as u32));
                }
                // Chord side, up to mid-chord.
                let chord: Vec<usize> = if ci == 0 {
                    (0..nc / 2).map(|k| m - 1 - k).collect()
                } else {
                    (0..nc.div_ceil(2)).map(|k| ns + k).collect()
                };
                for j in chord {
                    if !folded(j, c.n_arc) {
                        break;
                    }
                    collapsed.push((j as u32, c.j as u32));
                }
            }
        }
        for &(j, c) in &collapsed {
            points[j as usize] = points[c as usize];
        }
        InnerLoop {
            points,
            normals,
            collapsed,
        }
    }
}

/// ±1: the sign that makes ∂p/∂s × ∂p/∂θ point out of the shell, judged on
/// the lip, where the loop is largest: outward normals point away from the
/// loop's centroid.
pub fn orientation(surface: &dyn Surface, grid: &Grid) -> f64 {
    let theta = grid.theta[grid.theta.len() - 1];
    let f = eval_loop(surface, grid, theta, 1.0);
    let c = f.points.iter().copied().sum::<DVec3>() / f.points.len() as f64;
    let score: f64 = (0..f.arc_len)
        .map(|j| (f.points[j] - c).dot(f.normals[j]))
        .sum();
    if score < 0.0 { -1.0 } else { 1.0 }
}

/// True when every point of the row coincides (a zero-radius apex).
pub fn is_point(row: &[DVec3]) -> bool {
    let first = row[0];
    let scale = 1.0 + first.length();
    row.iter().all(|p| p.distance(first) <= 1e-12 * scale)
}

/// Whether the offset by `t` stays free of folds on this row: no edge of
/// the inner loop may shrink below `1 − 1/margin` of its outer edge or turn
/// back (t·κ < 1 along the aperture), and likewise across growth.
pub fn offset_fits(surface: &dyn Surface, grid: &Grid, theta: f64, sigma: f64, t: f64) -> bool {
    let f = eval_loop(surface, grid, theta, sigma);
    let ns = f.arc_len;
    if f.normals[..ns].iter().any(|n| *n == DVec3::ZERO) {
        return false;
    }
    let inner = f.offset_inward(t);
    let m = f.points.len();
    if inner.collapsed.len() * 2 >= m {
        return false;
    }
    let min_ratio = 1.0 - 1.0 / OFFSET_CURVATURE_MARGIN;
    let mut skip = vec![false; m];
    for &(j, c) in &inner.collapsed {
        skip[j as usize] = true;
        skip[c as usize] = true;
    }
    let keeps_direction = |pa: DVec3, pb: DVec3, qa: DVec3, qb: DVec3| {
        let d = pb - pa;
        (qb - qa).dot(d) >= min_ratio * d.length_squared()
    };
    for j in 0..m {
        let k = (j + 1) % m;
        if skip[j] || skip[k] || f.corners.is_some_and(|cs| cs.iter().any(|c| c.j == j || c.j == k)) {
            continue;
        }
        if !keeps_direction(f.points[j], f.points[k], inner.points[j], inner.points[k]) {
            return false;
        }
    }
    // Across growth, away from the chord corners.
    let h = THETA_CURVATURE_STEP;
    let margin = if f.corners.is_some() { ns / 8 } else { 0 };
    let stride = (ns / 64).max(1);
    for &s in grid.s[margin..ns - margin].iter().step_by(stride) {
        let (lo, hi) = (surface.eval(s, theta - h), surface.eval(s, theta + h));
        let (ql, qh) = (lo.p - t * sigma * lo.normal(), hi.p - t * sigma * hi.normal());
        if !keeps_direction(lo.p, hi.p, ql, qh) {
            return false;
        }
    }
    true
}

