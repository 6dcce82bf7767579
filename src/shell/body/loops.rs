//! One cross-section loop of the solid: the aperture (closed by its chord
//! when open) with exact outward normals, and its inward offset.

use crate::mesh::tessellate::Grid;
use crate::shell::surface::Surface;
use crate::tolerances::OFFSET_CURVATURE_MARGIN;
use glam::DVec3;

/// A row takes an inner wall only if fewer than 1/this of its offset points
/// collapse into corners: thinner cavities are slivers, left solid.
const MAX_COLLAPSED_SHARE_INV: usize = 4;
/// Smallest cavity cross-section, as a share of the loop's, given a wall.
const MIN_CAVITY_AREA_SHARE: f64 = 0.05;
/// Step in θ (radians) for the curvature across growth.
const THETA_CURVATURE_STEP: f64 = 1e-3;

/// A corner where an open aperture meets its closing chord.
#[derive(Debug, Clone, Copy)]
pub struct Corner {
    pub j: usize,
    pub n_arc: DVec3,
    pub n_chord: DVec3,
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
    /// False when an arc's offset never met the chord's before mid-arc:
    /// the wall is too thick for this loop.
    pub trimmed: bool,
}

/// Evaluates the loop at `theta`; `sigma` (±1) orients normals outward.
pub fn eval_loop(surface: &dyn Surface, grid: &Grid, theta: f64, sigma: f64) -> LoopFrame {
    let ns = grid.s.len();
    let mut points = Vec::with_capacity(grid.loop_len());
    let mut normals = Vec::with_capacity(grid.loop_len());
    for &s in &grid.s {
        let sp = surface.eval(s, theta);
        points.push(sp.p);
        normals.push(sigma * sp.normal());
    }
    let mut corners = None;
    if grid.chord_points > 0 || !surface.s_closed() {
        // The chord lies in the aperture's plane, and its wall is offset in
        // that plane: the ruled surface the chords sweep twists where the
        // aperture's ends move along the chord, and its normal there says
        // little about the wall.
        let (a, b) = (points[ns - 1], points[0]);
        let chord = b - a;
        let plane_normal = LoopPlane::of(&points).normal;
        let mut n_chord = plane_normal.cross(chord).normalize_or_zero();
        let mid_arc = points[ns / 2];
        if n_chord.dot(mid_arc - (a + 0.5 * chord)) > 0.0 {
            n_chord = -n_chord;
        }
        let nc = grid.chord_points;
        for k in 1..=nc {
            let lambda = k as f64 / (nc + 1) as f64;
            points.push(a + lambda * chord);
            normals.push(n_chord);
        }
        corners = Some([
            Corner {
                j: 0,
                n_arc: normals[0],
                n_chord,
            },
            Corner {
                j: ns - 1,
                n_arc: normals[ns - 1],
                n_chord,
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
    /// the offsets of the arc and of the chord cross: the corner's inner
    /// point is their crossing (the exact inward offset of the corner), and
    /// offset points between the corner and the crossing collapse onto it.
    pub fn offset_inward(&self, t: f64) -> InnerLoop {
        let m = self.points.len();
        let mut points: Vec<DVec3> = (0..m)
            .map(|j| self.points[j] - t * self.normals[j])
            .collect();
        let mut normals: Vec<DVec3> = self.normals.iter().map(|&n| -n).collect();
        let mut collapsed = Vec::new();
        let mut trimmed = true;
        if let Some(corners) = &self.corners {
            let plane = LoopPlane::of(&self.points);
            let loop_sign = plane.signed_area(&self.points).signum();
            let ns = self.arc_len;
            let nc = m - ns;
            for (ci, c) in corners.iter().enumerate() {
                let p = self.points[c.j];
                // A reflex corner (the loop turns outward there): the offsets
                // part instead of crossing, and the exact offset is the arc
                // of radius t about the corner; its midpoint stands for it.
                let chord_dir = plane.project(self.points[0]) - plane.project(self.points[ns - 1]);
                let (t_in, t_out) = if ci == 0 {
                    (chord_dir, plane.project(self.points[1]) - plane.project(p))
                } else {
                    (
                        plane.project(p) - plane.project(self.points[ns - 2]),
                        chord_dir,
                    )
                };
                if cross2(t_in, t_out) * loop_sign < 0.0 {
                    points[c.j] = p - t * (c.n_arc + c.n_chord).normalize_or_zero();
                    normals[c.j] = -(c.n_arc + c.n_chord).normalize_or_zero();
                    continue;
                }
                // Arc columns walking away from the corner, up to mid-arc.
                let arc: Vec<usize> = if ci == 0 {
                    (1..ns / 2).collect()
                } else {
                    (ns / 2..ns - 1).rev().collect()
                };
                // Chord columns walking away from the corner, up to mid-chord.
                let chord: Vec<usize> = if ci == 0 {
                    (0..nc / 2).map(|k| m - 1 - k).collect()
                } else {
                    (0..nc.div_ceil(2)).map(|k| ns + k).collect()
                };
                // Signed distance past the chord's offset line, in the
                // loop's plane (> 0: inside the chord's wall). The offsets
                // leave the plane a little (normals tilt along growth), so
                // the crossing is found in projection.
                let line_start = plane.project(p - t * c.n_chord);
                let line_end = match chord.last() {
                    Some(&j) => plane.project(points[j]),
                    None => plane.project(self.points[if ci == 0 { ns - 1 } else { 0 }]),
                };
                let dir = line_end - line_start;
                let lumen = plane.project(points[arc.last().copied().unwrap_or(c.j)]);
                let side = if cross2(dir, lumen - line_start) > 0.0 {
                    -1.0
                } else {
                    1.0
                };
                let past = |q: DVec3| side * cross2(dir, plane.project(q) - line_start);
                let start = p - t * c.n_arc;
                let mut prev = (start, past(start));
                let mut crossing = None;
                for &j in &arc {
                    let g = past(points[j]);
                    if g <= 0.0 {
                        let f = if prev.1 > 0.0 {
                            prev.1 / (prev.1 - g)
                        } else {
                            0.0
                        };
                        crossing = Some(prev.0 + f * (points[j] - prev.0));
                        break;
                    }
                    collapsed.push((j as u32, c.j as u32));
                    prev = (points[j], g);
                }
                trimmed &= crossing.is_some();
                let x = crossing.unwrap_or(prev.0);
                // The corner's inner point is where the trimmed boundary
                // leaves the chord's offset line, which stays in the plane;
                // the step to the arc's offset (which leaves the plane along
                // the 3-D normal) comes after it, on the arc side.
                let along = (plane.project(x) - line_start).dot(dir) / dir.length_squared();
                let line_start_3d = p - t * c.n_chord;
                let line_end_3d = match chord.last() {
                    Some(&j) => points[j],
                    None => self.points[if ci == 0 { ns - 1 } else { 0 }],
                };
                points[c.j] = line_start_3d + along * (line_end_3d - line_start_3d);
                normals[c.j] = -(c.n_arc + c.n_chord).normalize_or_zero();
                let x2 = plane.project(x);
                for &j in &chord {
                    if (plane.project(points[j]) - x2).dot(dir) > 0.0 {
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
            trimmed,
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
    if f.normals[..ns].contains(&DVec3::ZERO) {
        return false;
    }
    let inner = f.offset_inward(t);
    let m = f.points.len();
    if !inner.trimmed || inner.collapsed.len() * MAX_COLLAPSED_SHARE_INV >= m {
        return false;
    }
    // The cavity's cross-section must keep the loop's orientation and a
    // share of its area; a thin lens of an aperture inverts instead.
    let plane = LoopPlane::of(&f.points);
    let (outer_area, inner_area) = (
        plane.signed_area(&f.points),
        plane.signed_area(&inner.points),
    );
    if inner_area * outer_area <= 0.0 || inner_area.abs() < MIN_CAVITY_AREA_SHARE * outer_area.abs()
    {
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
        if skip[j]
            || skip[k]
            || f.corners
                .is_some_and(|cs| cs.iter().any(|c| c.j == j || c.j == k))
        {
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
        let (ql, qh) = (
            lo.p - t * sigma * lo.normal(),
            hi.p - t * sigma * hi.normal(),
        );
        if !keeps_direction(lo.p, hi.p, ql, qh) {
            return false;
        }
    }
    true
}

/// 2-D cross product (z of the 3-D one).
fn cross2(a: glam::DVec2, b: glam::DVec2) -> f64 {
    a.x * b.y - a.y * b.x
}

/// The mean plane of a loop (Newell's normal through the centroid).
pub struct LoopPlane {
    origin: DVec3,
    normal: DVec3,
    u: DVec3,
    v: DVec3,
}

impl LoopPlane {
    pub fn of(points: &[DVec3]) -> Self {
        let n = points.len();
        let origin = points.iter().copied().sum::<DVec3>() / n as f64;
        let normal = (0..n)
            .map(|i| (points[i] - origin).cross(points[(i + 1) % n] - origin))
            .sum::<DVec3>()
            .normalize_or_zero();
        let u = normal.any_orthonormal_vector();
        LoopPlane {
            origin,
            normal,
            u,
            v: normal.cross(u),
        }
    }

    /// Shoelace area of a loop projected on the plane.
    pub fn signed_area(&self, loop_points: &[DVec3]) -> f64 {
        let n = loop_points.len();
        (0..n)
            .map(|i| {
                cross2(
                    self.project(loop_points[i]),
                    self.project(loop_points[(i + 1) % n]),
                )
            })
            .sum::<f64>()
            / 2.0
    }

    pub fn project(&self, q: DVec3) -> glam::DVec2 {
        let d = q - self.origin;
        glam::DVec2::new(d.dot(self.u), d.dot(self.v))
    }
}
