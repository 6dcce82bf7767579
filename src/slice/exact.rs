//! Layer contours on the exact surface of a [`ShellBody`].
//!
//! The tessellation's cut gives each loop its topology and a first point
//! per crossed edge, and each point its place on the body: the sheet and
//! (s, θ) of the edge's two vertices, interpolated. Every point is then
//! moved onto the exact sheet in its layer plane (Newton on z(s, θ) = h,
//! the minimum-norm step in the parameter plane), and points are added
//! between neighbours on the same sheet until the polyline lies within the
//! tolerance of the true section: the chordal error of the mesh does not
//! reach the toolpaths.
//!
//! Sheets with an exact point function are refined: the outer wall (with
//! relief), the inner wall (the exact offset of the base, where it is not
//! trimmed) and the outer chord of an open aperture. Points on the inner
//! chord, the trims, caps, the lip and vertices made after meshing keep
//! the mesh's point (those sheets are flat or ruled across a loop, so the
//! mesh is exact or nearly so there).

use super::contours::{Crossing, CrossingLoop};
use super::poly::{Contour, pt, xy_mm};
use crate::mesh::{Sheet, VertexParam};
use crate::shell::body::ShellBody;
use glam::{DQuat, DVec2, DVec3};

/// Default largest distance of a contour's polyline from the true section, mm.
pub const CONTOUR_TOLERANCE_MM: f64 = 0.005;
/// Newton steps onto the layer plane (each converges quadratically from a
/// point within the mesh's chord tolerance: 3–4 suffice).
const NEWTON_STEPS: usize = 12;
/// A point is on the plane when its height is within this, mm.
const ON_PLANE_MM: f64 = 1e-7;
/// Halvings of one segment at most (≤ 2¹⁰ points added per mesh segment).
const MAX_SPLIT_DEPTH: u32 = 10;
/// Points added to one loop at most, per point cut from the mesh (and a
/// floor for small loops): the work and memory stay bounded whatever the
/// surface does between the mesh's points.
const MAX_ADDED_PER_POINT: usize = 8;
const MIN_ADDED_BUDGET: usize = 1024;
/// Steps for the derivatives of sheets without exact ones, in parameter units.
const DIFF_STEP: f64 = 1e-6;
/// A Newton point further than this many mesh-edge lengths from its start
/// has jumped to another part of the sheet: the mesh's point is kept.
const MAX_DRIFT_EDGES: f64 = 4.0;

/// What refinement did over a slice.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ExactStats {
    /// Contour points moved onto the exact surface.
    pub exact_points: usize,
    /// Points that kept the mesh's position (sheets without an exact
    /// point, edges across sheets, a Newton step that did not converge).
    pub mesh_points: usize,
    /// Points added so the polyline follows the true section.
    pub added_points: usize,
}

impl ExactStats {
    pub fn add(&mut self, o: &ExactStats) {
        self.exact_points += o.exact_points;
        self.mesh_points += o.mesh_points;
        self.added_points += o.added_points;
    }
}

/// A point of a sheet: (sheet, s, θ) with s unwrapped where the aperture is
/// closed.
#[derive(Debug, Clone, Copy, PartialEq)]
struct SheetParam {
    sheet: Sheet,
    s: f64,
    theta: f64,
}

/// A loop's points as refinement adds them, with what it may still add.
struct Sink<'a> {
    out: Vec<(DVec3, Option<Placed>)>,
    budget: usize,
    stats: &'a mut ExactStats,
}

/// A point on the bed with its parameter.
#[derive(Debug, Clone, Copy)]
struct Placed {
    p: DVec3,
    u: SheetParam,
}

/// The exact sheets of a body, placed on the bed: model point `p` prints
/// at `rotation · (p + body placement) + translation`.
pub struct ExactSections<'a> {
    body: &'a ShellBody,
    params: &'a [VertexParam],
    rotation: DQuat,
    translation: DVec3,
    /// The aperture's s period when it is closed.
    s_period: Option<f64>,
    s_range: (f64, f64),
    tol_mm: f64,
}

impl<'a> ExactSections<'a> {
    /// `params` are the mesh's per-vertex parameters (the mesh the
    /// crossings were cut from); `rotation` and `translation` take the
    /// body's placed coordinates (its mesh) to the bed.
    pub fn new(
        body: &'a ShellBody,
        params: &'a [VertexParam],
        rotation: DQuat,
        translation: DVec3,
        tol_mm: f64,
    ) -> Self {
        let s_range = body.outer().s_range();
        ExactSections {
            body,
            params,
            rotation,
            translation: rotation * body.placement() + translation,
            s_period: body.closed().then_some(s_range.1 - s_range.0),
            s_range,
            tol_mm,
        }
    }

    fn bed_point(&self, u: &SheetParam) -> Option<DVec3> {
        self.body
            .sheet_point(u.sheet, u.s, u.theta)
            .map(|p| self.rotation * p + self.translation)
    }

    /// The parameter of a crossing, when both ends of its edge lie on one
    /// exact sheet.
    fn crossing_param(&self, c: &Crossing) -> Option<SheetParam> {
        let (pa, pb) = (
            self.params.get(c.a as usize)?,
            self.params.get(c.b as usize)?,
        );
        if pa.sheet != pb.sheet
            || !matches!(pa.sheet, Sheet::Outer | Sheet::Inner | Sheet::OuterChord)
        {
            return None;
        }
        let mut sb = pb.s;
        if let (Some(period), true) = (self.s_period, pa.sheet != Sheet::OuterChord) {
            if sb - pa.s > 0.5 * period {
                sb -= period;
            } else if pa.s - sb > 0.5 * period {
                sb += period;
            }
        }
        Some(SheetParam {
            sheet: pa.sheet,
            s: pa.s + c.t * (sb - pa.s),
            theta: pa.theta + c.t * (pb.theta - pa.theta),
        })
    }

    /// Newton on z(u) = h from `u`, no further than `reach` (mm) from `near`.
    fn onto_plane(&self, mut u: SheetParam, h: f64, near: DVec3, reach: f64) -> Option<Placed> {
        let hs = DIFF_STEP * (self.s_range.1 - self.s_range.0).max(1.0);
        let ht = DIFF_STEP;
        for _ in 0..NEWTON_STEPS {
            let p = self.bed_point(&u)?;
            let f = p.z - h;
            if f.abs() <= ON_PLANE_MM {
                return (p.distance(near) <= reach).then_some(Placed { p, u });
            }
            let ps = self.bed_point(&SheetParam { s: u.s + hs, ..u })?;
            let pt_ = self.bed_point(&SheetParam {
                theta: u.theta + ht,
                ..u
            })?;
            let g = DVec2::new((ps.z - p.z) / hs, (pt_.z - p.z) / ht);
            let g2 = g.length_squared();
            if !(g2 > 0.0 && g2.is_finite()) {
                return None;
            }
            let step = g * (f / g2);
            u.s -= step.x;
            u.theta -= step.y;
            if !(u.s.is_finite() && u.theta.is_finite()) {
                return None;
            }
        }
        None
    }

    /// One loop on the exact surface at height `h`.
    pub fn refine_loop(&self, lp: &CrossingLoop, h: f64, stats: &mut ExactStats) -> Contour {
        self.refine_points(lp, h, stats)
            .iter()
            .map(|(p, _)| pt(p.x, p.y))
            .collect()
    }

    /// Each crossing on its exact sheet (where it has one), with the points
    /// added between neighbours.
    fn refine_points(
        &self,
        lp: &CrossingLoop,
        h: f64,
        stats: &mut ExactStats,
    ) -> Vec<(DVec3, Option<Placed>)> {
        let placed: Vec<Option<Placed>> = lp
            .iter()
            .map(|c| {
                let u = self.crossing_param(c)?;
                let reach = MAX_DRIFT_EDGES * c.edge_mm.max(self.tol_mm);
                self.onto_plane(u, h, mesh_point(c, h), reach)
            })
            .collect();
        let n = lp.len();
        let mut sink = Sink {
            out: Vec::with_capacity(n),
            budget: MAX_ADDED_PER_POINT * n + MIN_ADDED_BUDGET,
            stats,
        };
        for i in 0..n {
            match placed[i] {
                Some(q) => {
                    sink.stats.exact_points += 1;
                    sink.out.push((q.p, Some(q)));
                }
                None => {
                    sink.stats.mesh_points += 1;
                    sink.out.push((mesh_point(&lp[i], h), None));
                }
            }
            if let (Some(a), Some(b)) = (placed[i], placed[(i + 1) % n])
                && a.u.sheet == b.u.sheet
            {
                self.split(a, b, h, 0, &mut sink);
            }
        }
        sink.out
    }

    /// The largest distance, mm, between the loop's polyline and the true
    /// section, sampled at a quarter, half and three quarters of every
    /// segment whose ends lie on one exact sheet (and, unrefined, at each
    /// point): the loop as cut from the mesh, or refined when `refine`.
    pub fn max_deviation_mm(&self, lp: &CrossingLoop, h: f64, refine: bool) -> f64 {
        let pts: Vec<(DVec3, Option<Placed>)> = if refine {
            self.refine_points(lp, h, &mut ExactStats::default())
        } else {
            lp.iter()
                .map(|c| {
                    let p = mesh_point(c, h);
                    let u = self.crossing_param(c).map(|u| Placed { p, u });
                    (p, u)
                })
                .collect()
        };
        let mut worst: f64 = 0.0;
        let n = pts.len();
        for i in 0..n {
            let (pa, a) = pts[i];
            let (pb, b) = pts[(i + 1) % n];
            let (Some(a), Some(b)) = (a, b) else { continue };
            if a.u.sheet != b.u.sheet {
                continue;
            }
            let reach = pa.distance(pb).max(self.tol_mm);
            for f in [0.25, 0.5, 0.75] {
                let u = SheetParam {
                    sheet: a.u.sheet,
                    s: a.u.s + f * (b.u.s - a.u.s),
                    theta: a.u.theta + f * (b.u.theta - a.u.theta),
                };
                if let Some(q) = self.onto_plane(u, h, pa.lerp(pb, f), reach) {
                    worst = worst.max(distance_to_segment(q.p, pa, pb));
                }
            }
            if !refine && let Some(q) = self.onto_plane(a.u, h, pa, reach) {
                worst = worst.max(q.p.distance(pa));
            }
        }
        worst
    }

    /// Adds points between `a` and `b` (same sheet, both on the plane)
    /// until each piece's middle lies within the tolerance of its chord.
    fn split(&self, a: Placed, b: Placed, h: f64, depth: u32, sink: &mut Sink<'_>) {
        if depth >= MAX_SPLIT_DEPTH || sink.budget == 0 {
            return;
        }
        let mid = SheetParam {
            sheet: a.u.sheet,
            s: 0.5 * (a.u.s + b.u.s),
            theta: 0.5 * (a.u.theta + b.u.theta),
        };
        let chord = a.p.distance(b.p);
        let centre = 0.5 * (a.p + b.p);
        let Some(m) = self.onto_plane(mid, h, centre, chord.max(self.tol_mm)) else {
            return;
        };
        if distance_to_segment(m.p, a.p, b.p) <= self.tol_mm {
            return;
        }
        sink.budget -= 1;
        self.split(a, m, h, depth + 1, sink);
        sink.out.push((m.p, Some(m)));
        sink.stats.added_points += 1;
        self.split(m, b, h, depth + 1, sink);
    }
}

/// Distance from `p` to the segment `a`–`b`, in the layer plane.
fn distance_to_segment(p: DVec3, a: DVec3, b: DVec3) -> f64 {
    let (p, a, b) = (p.truncate(), a.truncate(), b.truncate());
    let ab = b - a;
    let l2 = ab.length_squared();
    let t = if l2 > 0.0 {
        ((p - a).dot(ab) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    p.distance(a + t * ab)
}

/// A crossing's mesh point, at height `h`.
fn mesh_point(c: &Crossing, h: f64) -> DVec3 {
    let [x, y] = xy_mm(c.point);
    DVec3::new(x, y, h)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distance_to_a_segment_clamps_to_its_ends() {
        let a = DVec3::new(0.0, 0.0, 1.0);
        let b = DVec3::new(2.0, 0.0, 1.0);
        assert!((distance_to_segment(DVec3::new(1.0, 0.5, 1.0), a, b) - 0.5).abs() < 1e-15);
        assert!((distance_to_segment(DVec3::new(3.0, 0.0, 1.0), a, b) - 1.0).abs() < 1e-15);
        assert!((distance_to_segment(DVec3::new(-3.0, 4.0, 1.0), a, b) - 5.0).abs() < 1e-15);
    }
}
