//! 2-D polygons of a layer on an integer grid, and the polygon operations
//! the slicer needs (union with the positive fill rule, difference,
//! intersection, offsets, clipping open paths), all done by `i_overlay`:
//! no clipping or offsetting is written here. (Straight infill lines are
//! hatched by scan lines, `slice::hatch`, as slicers do.)
//!
//! Coordinates are integers of [`UNIT_MM`] (0.1 µm): far below any tolerance
//! the slicer works to, and a 250 mm bed stays within 2.5·10⁶ units, well
//! inside the i32 engine's safe range of ±2³⁰.

use i_overlay::core::fill_rule::FillRule;
use i_overlay::core::overlay::{Overlay, ShapeType};
use i_overlay::core::overlay_rule::OverlayRule;
use i_overlay::i_float::int::angle::Angle;
use i_overlay::i_float::int::point::IntPoint;
use i_overlay::mesh::int::arc::ArcOptions;
use i_overlay::mesh::int::outline::offset::IntOutlineOffset;
use i_overlay::mesh::int::style::{IntLineJoin, IntOutlineStyle};
use i_overlay::string::clip::{ClipRule, IntClip};

/// One grid unit, mm.
pub const UNIT_MM: f64 = 1e-4;
/// Largest coordinate magnitude accepted, mm (i_overlay's i32 range is
/// ±2³⁰ units = ±107 m; a printer bed is far smaller).
pub const MAX_COORD_MM: f64 = 10_000.0;
/// Miter joins on offsets down to this interior angle; sharper corners are
/// clipped: a corner sticks out at most 1/sin(0.34) ≈ 3 offsets, PrusaSlicer's
/// miter limit.
const MITER_MIN_ANGLE_RAD: f64 = 0.68;

pub type Point = IntPoint<i32>;
/// A closed contour (the last point joins the first).
pub type Contour = Vec<Point>;
/// An outer contour (counter-clockwise) and its holes (clockwise).
pub type Shape = Vec<Contour>;
/// Disjoint shapes: the material of a layer region.
pub type Shapes = Vec<Shape>;
/// An open polyline.
pub type Path = Vec<Point>;

/// mm → grid units.
pub fn units(mm: f64) -> i32 {
    (mm / UNIT_MM).round() as i32
}

/// Grid units → mm.
pub fn mm(u: i32) -> f64 {
    f64::from(u) * UNIT_MM
}

/// A point from mm.
pub fn pt(x_mm: f64, y_mm: f64) -> Point {
    Point::new(units(x_mm), units(y_mm))
}

/// A point in mm.
pub fn xy_mm(p: Point) -> [f64; 2] {
    [mm(p.x), mm(p.y)]
}

/// Twice the signed area of a contour in units² (positive counter-clockwise).
fn area2(c: &[Point]) -> i128 {
    let n = c.len();
    let mut s = 0i128;
    for i in 0..n {
        let a = c[i];
        let b = c[(i + 1) % n];
        s += i128::from(a.x) * i128::from(b.y) - i128::from(b.x) * i128::from(a.y);
    }
    s
}

/// Signed area of a contour, mm² (positive counter-clockwise).
pub fn contour_area_mm2(c: &[Point]) -> f64 {
    area2(c) as f64 * 0.5 * UNIT_MM * UNIT_MM
}

/// Area of shapes, mm² (holes subtracted).
pub fn area_mm2(shapes: &[Shape]) -> f64 {
    shapes
        .iter()
        .flat_map(|s| s.iter())
        .map(|c| contour_area_mm2(c))
        .sum()
}

/// Length of a closed contour, mm.
pub fn contour_length_mm(c: &[Point]) -> f64 {
    let n = c.len();
    (0..n).map(|i| dist_mm(c[i], c[(i + 1) % n])).sum()
}

/// Length of an open path, mm.
pub fn path_length_mm(p: &[Point]) -> f64 {
    p.windows(2).map(|w| dist_mm(w[0], w[1])).sum()
}

pub fn dist_mm(a: Point, b: Point) -> f64 {
    let dx = f64::from(b.x) - f64::from(a.x);
    let dy = f64::from(b.y) - f64::from(a.y);
    dx.hypot(dy) * UNIT_MM
}

/// Bounding box `(min, max)` of shapes, or `None` when empty.
pub fn bounds(shapes: &[Shape]) -> Option<(Point, Point)> {
    let mut it = shapes.iter().flat_map(|s| s.iter()).flat_map(|c| c.iter());
    let first = *it.next()?;
    let (mut lo, mut hi) = (first, first);
    for p in it {
        lo = Point::new(lo.x.min(p.x), lo.y.min(p.y));
        hi = Point::new(hi.x.max(p.x), hi.y.max(p.y));
    }
    Some((lo, hi))
}

/// The shapes of `shapes` whose bounding box meets the box `(lo, hi)`: a
/// cheap cut before an intersection with a small region.
pub fn near(shapes: &[Shape], lo: Point, hi: Point) -> Shapes {
    shapes
        .iter()
        .filter(|s| {
            bounds(std::slice::from_ref(*s))
                .is_some_and(|(a, b)| a.x <= hi.x && b.x >= lo.x && a.y <= hi.y && b.y >= lo.y)
        })
        .cloned()
        .collect()
}

/// Intersection that first drops the shapes of `b` far from `a`.
pub fn intersection_near(a: &[Shape], b: &[Shape]) -> Shapes {
    match bounds(a) {
        Some((lo, hi)) => intersection(a, &near(b, lo, hi)),
        None => Vec::new(),
    }
}

/// Union of closed contours of any orientation and overlap under the
/// positive fill rule: a point is material where the contours wind around it
/// counter-clockwise at least once (overlapping whorls fuse; a clockwise
/// hole loop inside its outer loop cancels it).
pub fn union_contours(contours: &[Contour]) -> Shapes {
    if contours.is_empty() {
        return Vec::new();
    }
    let mut o = Overlay::new(contours.iter().map(Vec::len).sum());
    for c in contours {
        o.add_contour(c, ShapeType::Subject);
    }
    o.overlay(OverlayRule::Subject, FillRule::Positive)
}

fn boolean(a: &[Shape], b: &[Shape], rule: OverlayRule) -> Shapes {
    let cap = a.iter().chain(b).flatten().map(Vec::len).sum();
    let mut o = Overlay::new(cap);
    o.add_source(a, ShapeType::Subject);
    o.add_source(b, ShapeType::Clip);
    o.overlay(rule, FillRule::Positive)
}

pub fn union(a: &[Shape], b: &[Shape]) -> Shapes {
    if b.is_empty() {
        return a.to_vec();
    }
    if a.is_empty() {
        return b.to_vec();
    }
    boolean(a, b, OverlayRule::Union)
}

/// Union of many regions at once.
pub fn union_all<'a>(parts: impl IntoIterator<Item = &'a Shapes>) -> Shapes {
    let mut o = Overlay::new(0);
    let mut any = false;
    for s in parts {
        o.add_source(s, ShapeType::Subject);
        any = true;
    }
    if !any {
        return Vec::new();
    }
    o.overlay(OverlayRule::Subject, FillRule::Positive)
}

pub fn difference(a: &[Shape], b: &[Shape]) -> Shapes {
    if a.is_empty() || b.is_empty() {
        return a.to_vec();
    }
    boolean(a, b, OverlayRule::Difference)
}

pub fn intersection(a: &[Shape], b: &[Shape]) -> Shapes {
    if a.is_empty() || b.is_empty() {
        return Vec::new();
    }
    boolean(a, b, OverlayRule::Intersect)
}

/// Grows (`delta_mm` > 0) or shrinks (< 0) shapes, with clipped miter joins.
pub fn offset(shapes: &[Shape], delta_mm: f64) -> Shapes {
    let join =
        Angle::from_radians(MITER_MIN_ANGLE_RAD).map_or(IntLineJoin::Bevel, IntLineJoin::Miter);
    outline(shapes, delta_mm, join)
}

/// Grows or shrinks shapes with round joins: for large distances (skirt,
/// support gaps), where miters would grow spikes at sharp corners.
pub fn offset_round(shapes: &[Shape], delta_mm: f64) -> Shapes {
    outline(shapes, delta_mm, IntLineJoin::Round(ArcOptions::default()))
}

fn outline(shapes: &[Shape], delta_mm: f64, join: IntLineJoin) -> Shapes {
    if shapes.is_empty() {
        return Vec::new();
    }
    let d = units(delta_mm);
    if d == 0 {
        return shapes.to_vec();
    }
    let style = IntOutlineStyle::new(d).line_join(join);
    // Out-of-range input was refused when the layer was built (MAX_COORD_MM).
    shapes.outline(&style).unwrap_or_default()
}

/// Every contour simplified to `tol_mm` (see [`simplify_closed`]).
pub fn simplify_shapes(shapes: &[Shape], tol_mm: f64) -> Shapes {
    shapes
        .iter()
        .map(|s| s.iter().map(|c| simplify_closed(c, tol_mm)).collect())
        .collect()
}

/// Shrinks then grows by `radius_mm`: drops parts narrower than twice the
/// radius (slivers) and keeps the rest as it was.
pub fn opening(shapes: &[Shape], radius_mm: f64) -> Shapes {
    offset(&offset(shapes, -radius_mm), radius_mm)
}

/// The parts of open `lines` inside `shapes`: the general clipping that
/// `slice::hatch` is tested against (the slicer itself hatches).
#[cfg(test)]
pub fn clip_lines(shapes: &[Shape], lines: &[[Point; 2]]) -> Vec<Path> {
    if shapes.is_empty() || lines.is_empty() {
        return Vec::new();
    }
    let rule = ClipRule {
        invert: false,
        boundary_included: false,
    };
    shapes.clip_lines(lines, FillRule::Positive, rule)
}

/// The parts of open `paths` inside `shapes`.
pub fn clip_paths(shapes: &[Shape], paths: &[Path]) -> Vec<Path> {
    if shapes.is_empty() || paths.is_empty() {
        return Vec::new();
    }
    let rule = ClipRule {
        invert: false,
        boundary_included: false,
    };
    shapes.clip_paths(paths, FillRule::Positive, rule)
}

/// Drops points of a closed contour closer than `tol_mm` to the chord of
/// their neighbours (Douglas–Peucker on the ring), keeping its shape within
/// `tol_mm`. G-code gets fewer, longer moves; the planner needs no segments
/// shorter than the firmware can follow.
pub fn simplify_closed(c: &[Point], tol_mm: f64) -> Contour {
    if c.len() <= 4 {
        return c.to_vec();
    }
    // Split the ring at its first point and the point farthest from it.
    let far = (1..c.len())
        .max_by_key(|&i| {
            let dx = i64::from(c[i].x - c[0].x);
            let dy = i64::from(c[i].y - c[0].y);
            dx * dx + dy * dy
        })
        .unwrap_or(1);
    let mut ring: Vec<Point> = c.to_vec();
    ring.push(c[0]);
    let tol = tol_mm / UNIT_MM;
    let mut keep = vec![false; ring.len()];
    keep[0] = true;
    keep[far] = true;
    keep[ring.len() - 1] = true;
    dp(&ring, 0, far, tol, &mut keep);
    dp(&ring, far, ring.len() - 1, tol, &mut keep);
    let out: Contour = ring[..ring.len() - 1]
        .iter()
        .zip(&keep)
        .filter(|(_, k)| **k)
        .map(|(p, _)| *p)
        .collect();
    if out.len() >= 3 { out } else { c.to_vec() }
}

/// Douglas–Peucker on an open path.
pub fn simplify_open(p: &[Point], tol_mm: f64) -> Path {
    if p.len() <= 2 {
        return p.to_vec();
    }
    let mut keep = vec![false; p.len()];
    keep[0] = true;
    keep[p.len() - 1] = true;
    dp(p, 0, p.len() - 1, tol_mm / UNIT_MM, &mut keep);
    p.iter()
        .zip(&keep)
        .filter(|(_, k)| **k)
        .map(|(q, _)| *q)
        .collect()
}

/// Iterative Douglas–Peucker between `i` and `j` (an explicit stack: no
/// recursion depth to run out of on long contours).
fn dp(p: &[Point], i: usize, j: usize, tol: f64, keep: &mut [bool]) {
    let mut stack = vec![(i, j)];
    while let Some((a, b)) = stack.pop() {
        if b <= a + 1 {
            continue;
        }
        let (ax, ay) = (f64::from(p[a].x), f64::from(p[a].y));
        let (bx, by) = (f64::from(p[b].x), f64::from(p[b].y));
        let (dx, dy) = (bx - ax, by - ay);
        let len = dx.hypot(dy);
        let mut worst = (0.0, a);
        for (k, q) in p.iter().enumerate().take(b).skip(a + 1) {
            let (qx, qy) = (f64::from(q.x) - ax, f64::from(q.y) - ay);
            let d = if len > 0.0 {
                (qx * dy - qy * dx).abs() / len
            } else {
                qx.hypot(qy)
            };
            if d > worst.0 {
                worst = (d, k);
            }
        }
        if worst.0 > tol {
            keep[worst.1] = true;
            stack.push((a, worst.1));
            stack.push((worst.1, b));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(x0: f64, y0: f64, side: f64) -> Contour {
        vec![
            pt(x0, y0),
            pt(x0 + side, y0),
            pt(x0 + side, y0 + side),
            pt(x0, y0 + side),
        ]
    }

    #[test]
    fn overlapping_loops_unite_and_a_clockwise_loop_is_a_hole() {
        let a = square(0.0, 0.0, 10.0);
        let b = square(5.0, 0.0, 10.0);
        let u = union_contours(&[a.clone(), b]);
        assert_eq!(u.len(), 1);
        assert!((area_mm2(&u) - 150.0).abs() < 1e-6);
        let mut hole = square(2.0, 2.0, 4.0);
        hole.reverse();
        let ring = union_contours(&[a, hole]);
        assert!((area_mm2(&ring) - 84.0).abs() < 1e-6);
        assert_eq!(ring[0].len(), 2);
    }

    #[test]
    fn offsets_of_a_square_have_the_exact_area() {
        let s = union_contours(&[square(0.0, 0.0, 10.0)]);
        // Miter joins keep square corners: (10 − 2d)².
        assert!((area_mm2(&offset(&s, -1.0)) - 64.0).abs() < 1e-3);
        assert!((area_mm2(&offset(&s, 1.0)) - 144.0).abs() < 1e-3);
        assert!(offset(&s, -5.1).is_empty());
    }

    #[test]
    fn lines_are_clipped_to_the_region() {
        let s = union_contours(&[square(0.0, 0.0, 10.0)]);
        let got = clip_lines(&s, &[[pt(-5.0, 5.0), pt(15.0, 5.0)]]);
        assert_eq!(got.len(), 1);
        assert!((path_length_mm(&got[0]) - 10.0).abs() < 1e-6);
    }

    #[test]
    fn simplification_keeps_the_shape_within_tolerance() {
        // A circle of radius 10 with 2000 points: chords of 0.0314 mm.
        let c: Contour = (0..2000)
            .map(|i| {
                let a = i as f64 * std::f64::consts::TAU / 2000.0;
                pt(10.0 * a.cos(), 10.0 * a.sin())
            })
            .collect();
        let s = simplify_closed(&c, 0.01);
        assert!(s.len() < 200, "{}", s.len());
        // Chord deviation R(1 − cos(Δ/2)) ≤ tol for every kept chord.
        for i in 0..s.len() {
            let (a, b) = (xy_mm(s[i]), xy_mm(s[(i + 1) % s.len()]));
            let m = [(a[0] + b[0]) / 2.0, (a[1] + b[1]) / 2.0];
            assert!(10.0 - m[0].hypot(m[1]) <= 0.0101);
        }
    }
}
