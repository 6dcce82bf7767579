//! Perimeters of one layer, a pure function of the layer's material and the
//! line geometry (libslic3r's perimeter generator, simplified): the outer
//! loop's centre line is the contour offset inward by half a line, each next
//! one a line spacing further in. An island too narrow for all loops gets
//! what fits, and the shortfall is reported; what is left inside the last
//! loop (less the infill overlap) is the region infill fills.

use super::poly::{self, Contour, Point, Shape, Shapes};

/// Line geometry for perimeters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PerimeterParams {
    pub loops: u32,
    /// Extrusion width of every loop, mm.
    pub width_mm: f64,
    /// Centre-to-centre distance of neighbouring loops, mm.
    pub spacing_mm: f64,
    /// How far infill reaches into the innermost loop, share of a spacing.
    pub infill_overlap: f64,
}

/// One perimeter loop.
#[derive(Debug, Clone, PartialEq)]
pub struct Loop {
    pub points: Contour,
    /// 0 = outermost.
    pub depth: u32,
    /// A loop around a hole (clockwise).
    pub hole: bool,
}

/// An island that holds fewer loops than asked.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shortfall {
    pub loops: u32,
    /// A point of the island (its bounding-box centre), mm.
    pub at_mm: [f64; 2],
    pub area_mm2: f64,
}

/// The perimeters of one island (one outer contour with its holes).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct IslandPerimeters {
    /// Loops from the outermost inward.
    pub loops: Vec<Loop>,
    /// Where infill lines may run (their centre lines).
    pub fill: Shapes,
}

#[derive(Debug, Clone, PartialEq, Default)]
pub struct LayerPerimeters {
    pub islands: Vec<IslandPerimeters>,
    pub shortfalls: Vec<Shortfall>,
    /// Material narrower than one line, which no loop covers, mm².
    pub uncovered_mm2: f64,
}

fn centre_mm(s: &Shape) -> [f64; 2] {
    match poly::bounds(std::slice::from_ref(s)) {
        Some((lo, hi)) => [
            0.5 * (poly::mm(lo.x) + poly::mm(hi.x)),
            0.5 * (poly::mm(lo.y) + poly::mm(hi.y)),
        ],
        None => [0.0, 0.0],
    }
}

/// Perimeters of every island of `slices`; loop points are simplified to
/// `resolution_mm`.
pub fn generate(slices: &Shapes, p: &PerimeterParams, resolution_mm: f64) -> LayerPerimeters {
    let mut out = LayerPerimeters::default();
    let mut covered_mm2 = 0.0;
    for island in slices {
        let island = vec![island.clone()];
        let mut ip = IslandPerimeters::default();
        let mut got = 0;
        let mut last = Vec::new();
        for k in 0..p.loops {
            let inset = 0.5 * p.width_mm + f64::from(k) * p.spacing_mm;
            let region = poly::offset(&island, -inset);
            if region.is_empty() {
                break;
            }
            for shape in &region {
                for (ci, c) in shape.iter().enumerate() {
                    let points = poly::simplify_closed(c, resolution_mm);
                    ip.loops.push(Loop {
                        points,
                        depth: k,
                        hole: ci > 0,
                    });
                }
            }
            if k == 0 {
                // What the outer loop's bead covers: its centre line's
                // region grown back by half a line (Steiner's formula:
                // area + length·d, exact for convex loops, close otherwise).
                let length: f64 = region
                    .iter()
                    .flatten()
                    .map(|c| poly::contour_length_mm(c))
                    .sum();
                covered_mm2 += poly::area_mm2(&region) + 0.5 * p.width_mm * length;
            }
            got = k + 1;
            last = region;
        }
        if got == p.loops {
            ip.fill = poly::offset(&last, -p.spacing_mm * (1.0 - p.infill_overlap));
        } else {
            out.shortfalls.push(Shortfall {
                loops: got,
                at_mm: centre_mm(&island[0]),
                area_mm2: poly::area_mm2(&island),
            });
        }
        out.islands.push(ip);
    }
    out.uncovered_mm2 = (poly::area_mm2(slices) - covered_mm2).max(0.0);
    out
}

/// The point of `c` where a loop should start: the vertex nearest `target`.
pub fn nearest_vertex(c: &[Point], target: Point) -> usize {
    let d2 = |p: &Point| {
        let dx = i64::from(p.x) - i64::from(target.x);
        let dy = i64::from(p.y) - i64::from(target.y);
        dx * dx + dy * dy
    };
    (0..c.len()).min_by_key(|&i| d2(&c[i])).unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::slice::poly::{contour_length_mm, pt, union_contours};

    fn params(loops: u32) -> PerimeterParams {
        PerimeterParams {
            loops,
            width_mm: 0.45,
            spacing_mm: 0.45 - 0.2 * (1.0 - std::f64::consts::FRAC_PI_4),
            infill_overlap: 0.25,
        }
    }

    #[test]
    fn a_square_gets_nested_loops_at_the_line_spacing() {
        let sq = vec![pt(0.0, 0.0), pt(20.0, 0.0), pt(20.0, 20.0), pt(0.0, 20.0)];
        let s = union_contours(&[sq]);
        let p = params(3);
        let r = generate(&s, &p, 0.0125);
        let isl = &r.islands[0];
        assert_eq!(isl.loops.len(), 3);
        for (k, l) in isl.loops.iter().enumerate() {
            let side = 20.0 - 2.0 * (0.225 + k as f64 * p.spacing_mm);
            assert!((contour_length_mm(&l.points) - 4.0 * side).abs() < 1e-3);
        }
        assert!(r.shortfalls.is_empty());
        // Fill boundary: last loop centre + spacing·(1 − overlap).
        let inset = 0.225 + 2.0 * p.spacing_mm + 0.75 * p.spacing_mm;
        let side = 20.0 - 2.0 * inset;
        assert!((poly::area_mm2(&isl.fill) - side * side).abs() < 1e-2);
        // The estimate of what the outer bead covers leaves out the four
        // d × d corner squares of a mitred square: 4 · 0.225² ≈ 0.2 mm².
        assert!(r.uncovered_mm2 < 0.25, "{}", r.uncovered_mm2);
    }

    #[test]
    fn a_thin_strip_gets_what_fits_and_says_so() {
        // 1.0 mm wide: the second loop's centre line, 0.632 mm in from both
        // edges, does not exist (it would need 1.26 mm).
        let strip = vec![pt(0.0, 0.0), pt(30.0, 0.0), pt(30.0, 1.0), pt(0.0, 1.0)];
        let r = generate(&union_contours(&[strip]), &params(3), 0.0125);
        assert_eq!(r.shortfalls.len(), 1);
        assert_eq!(r.shortfalls[0].loops, 1);
        assert!(r.islands[0].fill.is_empty());
        // A 0.3 mm strip holds no loop at all; its whole area is uncovered.
        let thin = vec![pt(0.0, 0.0), pt(30.0, 0.0), pt(30.0, 0.3), pt(0.0, 0.3)];
        let r = generate(&union_contours(&[thin]), &params(3), 0.0125);
        assert_eq!(r.shortfalls[0].loops, 0);
        assert!((r.uncovered_mm2 - 9.0).abs() < 1e-3);
    }
}
