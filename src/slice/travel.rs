//! Print order within a layer, seams, and which travels leave the material.
//!
//! Islands are visited nearest first from where the nozzle is; in each,
//! perimeters go from the innermost loop out (the outer wall is laid
//! against the inner ones, as PrusaSlicer does by default), then skin,
//! then sparse infill, each nearest first with lines taken in whichever
//! direction starts closer. A travel that crosses a contour of the layer
//! leaves the material (and retracts); [`EdgeGrid`] answers that quickly.

use super::nearest::nearest_first;
use super::perimeters::{Loop, nearest_vertex};
use super::poly::{self, Path, Point, Shapes};
use super::toolpath::{Extrusion, Role};
use crate::printer::SeamPosition;

/// Most cells of a layer's edge grid.
const MAX_GRID_CELLS: f64 = 1e6;
/// Smallest cell of the edge grid, mm.
const MIN_GRID_CELL_MM: f64 = 1.0;

/// One island's toolpaths before ordering.
#[derive(Debug, Clone, Default)]
pub struct IslandPaths {
    pub loops: Vec<Loop>,
    pub skin: Vec<Path>,
    pub infill: Vec<Path>,
}

/// Everything a layer prints, before ordering.
#[derive(Debug, Clone, Default)]
pub struct LayerItems {
    /// Skirt and brim loops (first layer), printed first, outermost first.
    pub skirt: Vec<Path>,
    pub support: Vec<Path>,
    pub islands: Vec<IslandPaths>,
}

/// Widths of each role's lines, mm.
#[derive(Debug, Clone, Copy)]
pub struct Widths {
    pub perimeter_mm: f64,
    pub fill_mm: f64,
}

fn d2(a: Point, b: Point) -> i64 {
    let dx = i64::from(a.x) - i64::from(b.x);
    let dy = i64::from(a.y) - i64::from(b.y);
    dx * dx + dy * dy
}

/// Orders open paths nearest first from `*at`, reversing those that start
/// closer at their end; moves `*at` to where the last one ends.
fn order_open(
    mut paths: Vec<Path>,
    at: &mut Point,
    role: Role,
    width_mm: f64,
    out: &mut Vec<Extrusion>,
) {
    paths.retain(|p| p.len() >= 2);
    out.extend(
        nearest_first(paths, at)
            .into_iter()
            .map(|points| Extrusion {
                role,
                points,
                closed: false,
                width_mm,
            }),
    );
}

/// Rotates a loop to start at vertex `k`.
fn start_at(points: &[Point], k: usize) -> Path {
    let mut p = Vec::with_capacity(points.len());
    p.extend_from_slice(&points[k..]);
    p.extend_from_slice(&points[..k]);
    p
}

/// Seam choice for a layer.
#[derive(Debug, Clone, Copy)]
pub struct Seams {
    pub position: SeamPosition,
    /// Behind the part (largest y), for `rear` and the first aligned layer.
    pub rear: Point,
    /// The previous layer's first outer-wall seam.
    pub previous: Option<Point>,
}

/// Orders a layer's items from nozzle position `at`; returns the
/// extrusions in print order and updates `seams.previous`.
pub fn order_layer(
    items: LayerItems,
    at: &mut Point,
    seams: &mut Seams,
    w: Widths,
) -> Vec<Extrusion> {
    let mut out = Vec::new();
    for p in items.skirt {
        let k = nearest_vertex(&p, *at);
        let points = start_at(&p, k);
        *at = points[0];
        out.push(Extrusion {
            role: Role::Skirt,
            points,
            closed: true,
            width_mm: w.perimeter_mm,
        });
    }
    order_open(items.support, at, Role::Support, w.fill_mm, &mut out);
    let mut islands: Vec<Option<IslandPaths>> = items.islands.into_iter().map(Some).collect();
    let target = match seams.position {
        SeamPosition::Aligned => seams.previous.unwrap_or(seams.rear),
        SeamPosition::Rear => seams.rear,
        SeamPosition::Nearest => *at,
    };
    let mut first_outer_seam = None;
    for _ in 0..islands.len() {
        // Nearest island by its outermost loop's nearest vertex (or any path).
        let mut best = (i64::MAX, usize::MAX);
        for (i, isl) in islands.iter().enumerate() {
            let Some(isl) = isl else { continue };
            let probe = isl
                .loops
                .first()
                .map(|l| l.points[nearest_vertex(&l.points, *at)])
                .or_else(|| isl.skin.first().map(|p| p[0]))
                .or_else(|| isl.infill.first().map(|p| p[0]));
            if let Some(p) = probe
                && d2(*at, p) < best.0
            {
                best = (d2(*at, p), i);
            }
        }
        if best.1 == usize::MAX {
            break;
        }
        let Some(isl) = islands[best.1].take() else {
            break;
        };
        let max_depth = isl.loops.iter().map(|l| l.depth).max().unwrap_or(0);
        for depth in (0..=max_depth).rev() {
            let mut ring: Vec<&Loop> = isl.loops.iter().filter(|l| l.depth == depth).collect();
            while !ring.is_empty() {
                let (i, _) = ring
                    .iter()
                    .enumerate()
                    .map(|(i, l)| (i, d2(*at, l.points[nearest_vertex(&l.points, *at)])))
                    .min_by_key(|x| x.1)
                    .unwrap_or((0, 0));
                let l = ring.swap_remove(i);
                let aim = if seams.position == SeamPosition::Nearest {
                    *at
                } else {
                    target
                };
                let points = start_at(&l.points, nearest_vertex(&l.points, aim));
                if depth == 0 && first_outer_seam.is_none() {
                    first_outer_seam = Some(points[0]);
                }
                *at = points[0];
                let role = if depth == 0 {
                    Role::OuterWall
                } else {
                    Role::InnerWall
                };
                out.push(Extrusion {
                    role,
                    points,
                    closed: true,
                    width_mm: w.perimeter_mm,
                });
            }
        }
        order_open(isl.skin, at, Role::Skin, w.fill_mm, &mut out);
        order_open(isl.infill, at, Role::Infill, w.fill_mm, &mut out);
    }
    if first_outer_seam.is_some() {
        seams.previous = first_outer_seam;
    }
    out
}

/// The contour edges of a layer in a uniform grid, to tell whether a
/// travel crosses one.
pub struct EdgeGrid {
    origin: [f64; 2],
    cell_mm: f64,
    nx: usize,
    ny: usize,
    cells: Vec<Vec<u32>>,
    edges: Vec<[[f64; 2]; 2]>,
}

impl EdgeGrid {
    pub fn new(slices: &Shapes) -> EdgeGrid {
        let mut edges = Vec::new();
        for c in slices.iter().flatten() {
            for i in 0..c.len() {
                edges.push([poly::xy_mm(c[i]), poly::xy_mm(c[(i + 1) % c.len()])]);
            }
        }
        let (lo, hi) = match poly::bounds(slices) {
            Some((lo, hi)) => (poly::xy_mm(lo), poly::xy_mm(hi)),
            None => ([0.0, 0.0], [0.0, 0.0]),
        };
        let area = ((hi[0] - lo[0]) * (hi[1] - lo[1])).max(1.0);
        let cell_mm = MIN_GRID_CELL_MM.max((area / MAX_GRID_CELLS).sqrt());
        let nx = ((hi[0] - lo[0]) / cell_mm).ceil() as usize + 1;
        let ny = ((hi[1] - lo[1]) / cell_mm).ceil() as usize + 1;
        let mut g = EdgeGrid {
            origin: lo,
            cell_mm,
            nx,
            ny,
            cells: vec![Vec::new(); nx * ny],
            edges: Vec::new(),
        };
        for (k, e) in edges.iter().enumerate() {
            let (i0, j0) = g.cell_of(e[0]);
            let (i1, j1) = g.cell_of(e[1]);
            for j in j0.min(j1)..=j0.max(j1) {
                for i in i0.min(i1)..=i0.max(i1) {
                    g.cells[j * nx + i].push(k as u32);
                }
            }
        }
        g.edges = edges;
        g
    }

    fn cell_of(&self, p: [f64; 2]) -> (usize, usize) {
        let i = ((p[0] - self.origin[0]) / self.cell_mm).floor();
        let j = ((p[1] - self.origin[1]) / self.cell_mm).floor();
        (
            (i.max(0.0) as usize).min(self.nx - 1),
            (j.max(0.0) as usize).min(self.ny - 1),
        )
    }

    /// Whether segment a–b crosses a contour edge of the layer.
    pub fn crosses(&self, a: [f64; 2], b: [f64; 2]) -> bool {
        if self.edges.is_empty() {
            return false;
        }
        let (i0, j0) = self.cell_of(a);
        let (i1, j1) = self.cell_of(b);
        for j in j0.min(j1)..=j0.max(j1) {
            for i in i0.min(i1)..=i0.max(i1) {
                // Cells of the segment's box that the segment cannot reach
                // are skipped by the exact test below anyway.
                for &k in &self.cells[j * self.nx + i] {
                    let [c, d] = self.edges[k as usize];
                    if segments_cross(a, b, c, d) {
                        return true;
                    }
                }
            }
        }
        false
    }
}

fn orient(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

/// Proper crossing of segments a–b and c–d (touching counts).
fn segments_cross(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> bool {
    let (d1, d2) = (orient(c, d, a), orient(c, d, b));
    let (d3, d4) = (orient(a, b, c), orient(a, b, d));
    (d1 * d2 <= 0.0) && (d3 * d4 <= 0.0) && !(d1 == 0.0 && d2 == 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::slice::poly::{pt, union_contours};

    #[test]
    fn travels_inside_do_not_cross_and_travels_out_do() {
        let s = union_contours(&[vec![
            pt(0.0, 0.0),
            pt(10.0, 0.0),
            pt(10.0, 10.0),
            pt(0.0, 10.0),
        ]]);
        let g = EdgeGrid::new(&s);
        assert!(!g.crosses([1.0, 1.0], [9.0, 9.0]));
        assert!(g.crosses([5.0, 5.0], [15.0, 5.0]));
        assert!(g.crosses([-1.0, 5.0], [11.0, 5.0]));
    }

    #[test]
    fn open_paths_are_taken_nearest_first_and_turned_round() {
        let paths = vec![
            vec![pt(0.0, 10.0), pt(10.0, 10.0)],
            vec![pt(10.0, 0.0), pt(0.0, 0.0)],
        ];
        let mut at = pt(0.0, -1.0);
        let mut out = Vec::new();
        order_open(paths, &mut at, Role::Infill, 0.45, &mut out);
        assert_eq!(out[0].points, vec![pt(0.0, 0.0), pt(10.0, 0.0)]);
        assert_eq!(out[1].points, vec![pt(10.0, 10.0), pt(0.0, 10.0)]);
        assert_eq!(at, pt(0.0, 10.0));
    }
}
