//! Infill patterns: straight lines (rectilinear, for solid skins and sparse
//! infill) and the gyroid's section at the layer height. Lines are laid on
//! a grid fixed to the bed, so layers line up, then clipped to the region.

use super::hatch;
use super::poly::{self, Path, Point, Shapes, pt};
use std::f64::consts::{PI, TAU};

/// A gyroid of period P fills a share 3.0939·t/P of space with a sheet of
/// thickness t (its surface area per unit cube of period 1 is 3.0939), so
/// the period for density ρ at line spacing s is 3.0939·s/ρ.
const GYROID_AREA_PER_VOLUME: f64 = 3.0939;
/// Gyroid curve samples per period along each axis.
const GYROID_SAMPLES_PER_PERIOD: f64 = 24.0;
/// Most lines a pattern may lay in one layer (bounds the work for any region).
pub const MAX_LINES_PER_LAYER: usize = 200_000;

/// Parallel lines `spacing_mm` apart at `angle_rad` from +x, clipped to `region`.
pub fn rectilinear(region: &Shapes, spacing_mm: f64, angle_rad: f64) -> Vec<Path> {
    hatch::hatch(region, spacing_mm, angle_rad, MAX_LINES_PER_LAYER)
}

/// Period of the gyroid for `density` at line spacing `spacing_mm`, mm.
pub fn gyroid_period_mm(spacing_mm: f64, density: f64) -> f64 {
    GYROID_AREA_PER_VOLUME * spacing_mm / density
}

/// The gyroid sin X cos Y + sin Y cos Z + sin Z cos X = 0 (X = 2πx/P …)
/// cut at height `z_mm`, traced by marching squares over the region's
/// bounding box and clipped to the region.
pub fn gyroid(region: &Shapes, period_mm: f64, z_mm: f64) -> Vec<Path> {
    let Some((lo, hi)) = poly::bounds(region) else {
        return Vec::new();
    };
    let step = period_mm / GYROID_SAMPLES_PER_PERIOD;
    let (x0, y0) = (
        (poly::mm(lo.x) / step).floor() * step - step,
        (poly::mm(lo.y) / step).floor() * step - step,
    );
    let nx = ((poly::mm(hi.x) - x0) / step).ceil() as usize + 2;
    let ny = ((poly::mm(hi.y) - y0) / step).ceil() as usize + 2;
    if nx.saturating_mul(ny) > 50 * MAX_LINES_PER_LAYER {
        return Vec::new();
    }
    let k = TAU / period_mm;
    let zz = k * z_mm;
    let (sz, cz) = zz.sin_cos();
    let f = |x: f64, y: f64| {
        let (sx, cx) = (k * x).sin_cos();
        let (sy, cy) = (k * y).sin_cos();
        sx * cy + sy * cz + sz * cx
    };
    let mut grid = vec![0.0; nx * ny];
    for j in 0..ny {
        for i in 0..nx {
            let v = f(x0 + i as f64 * step, y0 + j as f64 * step);
            // No exact zeros at corners: no degenerate cells.
            grid[j * nx + i] = if v == 0.0 { 1e-12 } else { v };
        }
    }
    let curves = march(&grid, nx, ny, |i, j| [x0 + i * step, y0 + j * step], &f);
    poly::clip_paths(region, &curves)
}

/// Marching squares on a sampled field: the zero curves as polylines.
/// Crossings on cell edges are found by linear interpolation and one
/// secant step on the exact function; segments chain through the cell
/// edges they share. Saddles are resolved by the cell centre's value.
fn march(
    grid: &[f64],
    nx: usize,
    ny: usize,
    at: impl Fn(f64, f64) -> [f64; 2],
    f: &impl Fn(f64, f64) -> f64,
) -> Vec<Path> {
    use std::collections::HashMap;
    let g = |i: usize, j: usize| grid[j * nx + i];
    // Edge ids: horizontal edge (i, j)-(i+1, j) = 2(j nx + i), vertical
    // (i, j)-(i, j+1) = 2(j nx + i) + 1.
    let h_edge = |i: usize, j: usize| 2 * (j * nx + i);
    let v_edge = |i: usize, j: usize| 2 * (j * nx + i) + 1;
    let point_on = |e: usize| -> Point {
        let cell = e / 2;
        let (i, j) = (cell % nx, cell / nx);
        let (a, b, di, dj) = if e.is_multiple_of(2) {
            (g(i, j), g(i + 1, j), 1.0, 0.0)
        } else {
            (g(i, j), g(i, j + 1), 0.0, 1.0)
        };
        let mut t = a / (a - b);
        let (p0, p1) = (at(i as f64, j as f64), at(i as f64 + di, j as f64 + dj));
        let eval = |t: f64| f(p0[0] + (p1[0] - p0[0]) * t, p0[1] + (p1[1] - p0[1]) * t);
        // One secant step between the interpolated point and the nearer end.
        let ft = eval(t);
        let (t2, f2) = if (ft < 0.0) == (a < 0.0) {
            (1.0, b)
        } else {
            (0.0, a)
        };
        if (f2 - ft).abs() > 1e-15 {
            t = (t - ft * (t2 - t) / (f2 - ft)).clamp(0.0, 1.0);
        }
        pt(p0[0] + (p1[0] - p0[0]) * t, p0[1] + (p1[1] - p0[1]) * t)
    };
    let mut links: HashMap<usize, Vec<usize>> = HashMap::new();
    for j in 0..ny - 1 {
        for i in 0..nx - 1 {
            let c = [g(i, j), g(i + 1, j), g(i + 1, j + 1), g(i, j + 1)];
            let s = c.map(|v| v > 0.0);
            // Cell edges in order: bottom, right, top, left.
            let edges = [
                h_edge(i, j),
                v_edge(i + 1, j),
                h_edge(i, j + 1),
                v_edge(i, j),
            ];
            let crossing: Vec<usize> = (0..4).filter(|&k| s[k] != s[(k + 1) % 4]).collect();
            let pairs: Vec<(usize, usize)> = match crossing.len() {
                2 => vec![(crossing[0], crossing[1])],
                4 => {
                    let centre = 0.25 * (c[0] + c[1] + c[2] + c[3]) > 0.0;
                    if centre == s[0] {
                        vec![(0, 1), (2, 3)]
                    } else {
                        vec![(3, 0), (1, 2)]
                    }
                }
                _ => Vec::new(),
            };
            for (a, b) in pairs {
                links.entry(edges[a]).or_default().push(edges[b]);
                links.entry(edges[b]).or_default().push(edges[a]);
            }
        }
    }
    // Walk chains: start at edges with one link (open ends), then loops.
    let mut seen: std::collections::HashSet<usize> = std::collections::HashSet::new();
    let mut starts: Vec<usize> = links
        .iter()
        .filter(|(_, l)| l.len() == 1)
        .map(|(e, _)| *e)
        .collect();
    starts.sort_unstable();
    let mut rest: Vec<usize> = links.keys().copied().collect();
    rest.sort_unstable();
    starts.extend(rest);
    let mut out = Vec::new();
    for s in starts {
        if seen.contains(&s) {
            continue;
        }
        let mut path = vec![point_on(s)];
        seen.insert(s);
        let mut cur = s;
        loop {
            let next = links[&cur].iter().copied().find(|e| !seen.contains(e));
            match next {
                Some(e) => {
                    seen.insert(e);
                    path.push(point_on(e));
                    cur = e;
                }
                None => {
                    // Close a loop back to its start.
                    if links[&cur].contains(&s) && path.len() > 2 {
                        path.push(path[0]);
                    }
                    break;
                }
            }
        }
        if path.len() >= 2 {
            out.push(path);
        }
    }
    out
}

/// Angle of sparse rectilinear lines on layer `index`: 45° and 135°, alternating.
pub fn sparse_angle(index: usize) -> f64 {
    if index.is_multiple_of(2) {
        PI / 4.0
    } else {
        3.0 * PI / 4.0
    }
}

/// Angle of solid lines on layer `index`: ±45°, alternating.
pub fn solid_angle(index: usize) -> f64 {
    if index.is_multiple_of(2) {
        PI / 4.0
    } else {
        -PI / 4.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::slice::poly::{path_length_mm, union_contours};

    fn sq(side: f64) -> Shapes {
        union_contours(&[vec![
            pt(0.0, 0.0),
            pt(side, 0.0),
            pt(side, side),
            pt(0.0, side),
        ]])
    }

    #[test]
    fn rectilinear_line_length_is_area_over_spacing() {
        let r = sq(20.0);
        for angle in [0.0, 0.3, PI / 4.0] {
            let lines = rectilinear(&r, 0.5, angle);
            let len: f64 = lines.iter().map(|l| path_length_mm(l)).sum();
            // Lines fill 400 mm² at 0.5 mm: 800 mm, less a line's worth at the edges.
            assert!((len - 800.0).abs() < 25.0, "angle {angle}: {len}");
        }
    }

    #[test]
    fn gyroid_points_lie_on_the_surface_and_fill_at_the_density() {
        let (s, rho) = (0.43, 0.15);
        let p = gyroid_period_mm(s, rho);
        let z = 1.7;
        let r = sq(40.0);
        let curves = gyroid(&r, p, z);
        let k = TAU / p;
        let f = |x: f64, y: f64| {
            (k * x).sin() * (k * y).cos()
                + (k * y).sin() * (k * z).cos()
                + (k * z).sin() * (k * x).cos()
        };
        let mut worst = 0.0f64;
        for c in &curves {
            for q in &c[1..c.len() - 1] {
                let [x, y] = poly::xy_mm(*q);
                worst = worst.max(f(x, y).abs());
            }
        }
        // |∇f| ≤ √2·k: |f| < 0.01 is within 0.01/k·… of the curve (µm scale).
        assert!(worst < 0.01, "{worst}");
        // The layer's line length per area is ρ/s, give or take the
        // variation of the section with z (about ±25%).
        let len: f64 = curves.iter().map(|c| path_length_mm(c)).sum();
        let expect = 1600.0 * rho / s;
        assert!((len / expect - 1.0).abs() < 0.3, "{len} vs {expect}");
    }
}
