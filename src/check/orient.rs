//! Build orientation search: the up direction with the least overhang area
//! (ties within `ORIENT_TIE_REL` of the surface area: the lower part).
//! Candidates are the six axis directions and a Fibonacci sphere, then the
//! best is refined by a shrinking local search.

use super::options::{
    ORIENT_REFINE_STEPS, ORIENT_SAMPLES, ORIENT_SEARCH_TRIANGLES, ORIENT_TIE_REL,
};
use super::overhang::{Score, TriangleGeometry, score};
use crate::mesh::Mesh;
use glam::DVec3;

/// Unit directions spread evenly over the sphere (golden-angle spiral).
pub fn fibonacci_sphere(n: usize) -> Vec<DVec3> {
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    (0..n)
        .map(|i| {
            let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
            let r = (1.0 - z * z).max(0.0).sqrt();
            let phi = golden * i as f64;
            DVec3::new(r * phi.cos(), r * phi.sin(), z)
        })
        .collect()
}

/// Whether `a` is a better orientation than `b`.
fn better(a: &Score, b: &Score, tie_mm2: f64) -> bool {
    if a.area_mm2 < b.area_mm2 - tie_mm2 {
        return true;
    }
    if a.area_mm2 > b.area_mm2 + tie_mm2 {
        return false;
    }
    a.height_mm < b.height_mm - 1e-9
}

/// Result of the search: the chosen orientation (scored on every triangle)
/// and how many directions were tried.
pub struct Search {
    pub best: Score,
    pub searched: usize,
}

pub fn search(mesh: &Mesh, g: &TriangleGeometry, max_rad: Option<f64>) -> Search {
    let stride = mesh
        .triangles
        .len()
        .div_ceil(ORIENT_SEARCH_TRIANGLES)
        .max(1);
    let tie = ORIENT_TIE_REL * g.total_area();
    let mut candidates = vec![
        DVec3::Z,
        -DVec3::Z,
        DVec3::X,
        -DVec3::X,
        DVec3::Y,
        -DVec3::Y,
    ];
    candidates.extend(fibonacci_sphere(ORIENT_SAMPLES));
    let mut searched = 0;
    let mut best: Option<Score> = None;
    for up in candidates {
        let s = score(mesh, g, up, max_rad, stride);
        searched += 1;
        if best.is_none_or(|b| better(&s, &b, tie)) {
            best = Some(s);
        }
    }
    let mut best = best.unwrap_or(Score {
        up: DVec3::Z,
        area_mm2: 0.0,
        height_mm: 0.0,
    });
    // Local refinement around the best direction.
    let mut step = (4.0 * std::f64::consts::PI / ORIENT_SAMPLES as f64).sqrt();
    for _ in 0..ORIENT_REFINE_STEPS {
        let (e1, e2) = best.up.any_orthonormal_pair();
        let mut improved = best;
        for k in 0..8 {
            let a = k as f64 * std::f64::consts::FRAC_PI_4;
            let up =
                (best.up * step.cos() + (e1 * a.cos() + e2 * a.sin()) * step.sin()).normalize();
            let s = score(mesh, g, up, max_rad, stride);
            searched += 1;
            if better(&s, &improved, tie) {
                improved = s;
            }
        }
        if improved.up == best.up {
            step *= 0.5;
        }
        best = improved;
    }
    // Final figures on every triangle.
    Search {
        best: score(mesh, g, best.up, max_rad, 1),
        searched,
    }
}
