//! Overhangs: the area whose outward normal points down more steeply than
//! the profile allows, for a build direction `up`. A surface tilted by α
//! from the vertical has a downward normal component sin α; it overhangs
//! when α exceeds the limit. Triangles resting on the bed do not count.

use super::options::BED_CONTACT_MM;
use crate::mesh::Mesh;
use glam::DVec3;
use rayon::prelude::*;

/// Per-triangle unit normal, area and centroid, computed once.
pub struct TriangleGeometry {
    pub normal: Vec<DVec3>,
    pub area: Vec<f64>,
    pub centroid: Vec<DVec3>,
}

impl TriangleGeometry {
    pub fn new(mesh: &Mesh) -> TriangleGeometry {
        let (normal, (area, centroid)): (Vec<DVec3>, (Vec<f64>, Vec<DVec3>)) =
            (0..mesh.triangles.len())
                .into_par_iter()
                .map(|t| {
                    let [a, b, c] = mesh.triangle(t);
                    let w = (b - a).cross(c - a);
                    (w.normalize_or_zero(), (0.5 * w.length(), (a + b + c) / 3.0))
                })
                .unzip();
        TriangleGeometry {
            normal,
            area,
            centroid,
        }
    }

    pub fn total_area(&self) -> f64 {
        self.area.par_iter().sum()
    }
}

/// Overhang area and part height for one build direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Score {
    pub up: DVec3,
    pub area_mm2: f64,
    pub height_mm: f64,
}

/// Lowest and highest point along `up`.
pub fn extent_along(mesh: &Mesh, up: DVec3) -> (f64, f64) {
    mesh.positions
        .par_iter()
        .map(|p| {
            let h = p.dot(up);
            (h, h)
        })
        .reduce(
            || (f64::INFINITY, f64::NEG_INFINITY),
            |a, b| (a.0.min(b.0), a.1.max(b.1)),
        )
}

/// Whether triangle `t` overhangs for `up` (unit), given the lowest height.
#[inline]
fn overhangs(g: &TriangleGeometry, t: usize, up: DVec3, sin_limit: f64, lowest: f64) -> bool {
    -g.normal[t].dot(up) > sin_limit && g.centroid[t].dot(up) - lowest > BED_CONTACT_MM
}

/// Overhang area for `up`, over every `stride`-th triangle (scaled back up),
/// with `max_rad` the limit from the vertical (`None`: no limit, area 0).
pub fn score(
    mesh: &Mesh,
    g: &TriangleGeometry,
    up: DVec3,
    max_rad: Option<f64>,
    stride: usize,
) -> Score {
    let up = up.normalize();
    let (lo, hi) = extent_along(mesh, up);
    let area_mm2 = match max_rad {
        None => 0.0,
        Some(limit) => {
            let s = limit.sin();
            let stride = stride.max(1);
            let sum: f64 = (0..g.area.len().div_ceil(stride))
                .into_par_iter()
                .map(|k| k * stride)
                .filter(|&t| overhangs(g, t, up, s, lo))
                .map(|t| g.area[t])
                .sum();
            sum * stride as f64
        }
    };
    Score {
        up,
        area_mm2,
        height_mm: hi - lo,
    }
}

/// Which triangles overhang for `up` (all false without a limit).
pub fn flags(mesh: &Mesh, g: &TriangleGeometry, up: DVec3, max_rad: Option<f64>) -> Vec<bool> {
    let up = up.normalize();
    let (lo, _) = extent_along(mesh, up);
    match max_rad {
        None => vec![false; g.area.len()],
        Some(limit) => {
            let s = limit.sin();
            (0..g.area.len())
                .into_par_iter()
                .map(|t| overhangs(g, t, up, s, lo))
                .collect()
        }
    }
}
