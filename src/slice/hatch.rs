//! Rectilinear hatching: the parts of evenly spaced parallel lines that lie
//! inside a layer region, found the way slicers lay line infill
//! (libslic3r's `FillRectilinear`, Cura's line infill): each scan line's
//! crossings with the region's edges, sorted along the line, kept where the
//! winding number is positive (the same positive fill rule the regions were
//! made with).
//!
//! This is not a general clipper: the lines are parallel and straight, so
//! each edge is bucketed to the lines it spans and every line is one sort
//! and one sweep. It replaced `i_overlay`'s general line clipping here,
//! which spent a sixth of the whole slice's time splitting every line
//! against every edge; a test holds it to that clipping's answer.

use super::poly::{Path, Point, Shapes, UNIT_MM};

/// Segments shorter than this, in grid units, are dropped (a line grazing a
/// corner).
const MIN_SEGMENT_UNITS: f64 = 1.0;

/// Lines `spacing_mm` apart at `angle_rad` from +x, offset k·spacing from
/// the bed origin along the normal (so layers line up), inside `region`.
/// At most `max_lines` lines are laid; a region needing more gets none.
pub fn hatch(region: &Shapes, spacing_mm: f64, angle_rad: f64, max_lines: usize) -> Vec<Path> {
    let spacing = spacing_mm / UNIT_MM;
    if region.is_empty() || spacing.is_nan() || spacing <= 0.0 {
        return Vec::new();
    }
    let (u, n) = (
        [angle_rad.cos(), angle_rad.sin()],
        [-angle_rad.sin(), angle_rad.cos()],
    );
    let along = |p: Point, d: [f64; 2]| f64::from(p.x) * d[0] + f64::from(p.y) * d[1];
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for p in region.iter().flatten().flatten() {
        let o = along(*p, n);
        lo = lo.min(o);
        hi = hi.max(o);
    }
    let k0 = (lo / spacing).ceil() as i64;
    let k1 = (hi / spacing).floor() as i64;
    if k1 < k0 || (k1 - k0) as usize >= max_lines {
        return Vec::new();
    }
    let offset = |k: i64| k as f64 * spacing;
    // Per line: (position along the line, winding change).
    let mut crossings: Vec<Vec<(f64, i32)>> = vec![Vec::new(); (k1 - k0 + 1) as usize];
    for contour in region.iter().flatten() {
        let m = contour.len();
        for i in 0..m {
            let (a, b) = (contour[i], contour[(i + 1) % m]);
            let (na, nb) = (along(a, n), along(b, n));
            if na == nb {
                continue;
            }
            let (ua, ub) = (along(a, u), along(b, u));
            // Counter-clockwise contours wind +1 inside: an edge going
            // down the normal enters them along +u.
            let dir = if nb > na { -1 } else { 1 };
            let (e_lo, e_hi) = (na.min(nb), na.max(nb));
            // Half-open in the normal: a line through a vertex counts the
            // edges on one side of it only. The test below decides, on the
            // same products k·spacing for every edge; the start is one line
            // early so rounding in the division cannot skip a line.
            let mut k = ((e_lo / spacing).ceil() as i64 - 1).max(k0);
            while k <= k1 && offset(k) < e_hi {
                let o = offset(k);
                if o >= e_lo {
                    let t = (o - na) / (nb - na);
                    crossings[(k - k0) as usize].push((ua + t * (ub - ua), dir));
                }
                k += 1;
            }
        }
    }
    let mut out = Vec::new();
    for (line, cs) in crossings.iter_mut().enumerate() {
        if cs.len() < 2 {
            continue;
        }
        cs.sort_unstable_by(|x, y| x.0.total_cmp(&y.0).then(y.1.cmp(&x.1)));
        let o = offset(k0 + line as i64);
        let at = |s: f64| {
            Point::new(
                (n[0] * o + u[0] * s).round() as i32,
                (n[1] * o + u[1] * s).round() as i32,
            )
        };
        let (mut winding, mut start) = (0i32, 0.0);
        for &(s, dir) in cs.iter() {
            let before = winding;
            winding += dir;
            if before <= 0 && winding > 0 {
                start = s;
            } else if before > 0 && winding <= 0 && s - start >= MIN_SEGMENT_UNITS {
                out.push(vec![at(start), at(s)]);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::slice::poly::{self, clip_lines, path_length_mm, pt, union_contours};

    /// The same lines clipped by i_overlay's general line clipping.
    fn by_i_overlay(region: &Shapes, spacing_mm: f64, angle: f64) -> Vec<Path> {
        let (u, n) = ([angle.cos(), angle.sin()], [-angle.sin(), angle.cos()]);
        let lines: Vec<[Point; 2]> = (-400..=400)
            .map(|k| {
                let o = k as f64 * spacing_mm;
                let a = [n[0] * o - u[0] * 200.0, n[1] * o - u[1] * 200.0];
                let b = [n[0] * o + u[0] * 200.0, n[1] * o + u[1] * 200.0];
                [pt(a[0], a[1]), pt(b[0], b[1])]
            })
            .collect();
        clip_lines(region, &lines)
    }

    /// A region with overlapping parts and a hole: a ring of jagged
    /// polygons (from a fixed sequence), united.
    fn jagged_region(seed: u64) -> Shapes {
        let mut x = seed;
        let mut rnd = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x % 10_000) as f64 / 10_000.0
        };
        let mut contours = Vec::new();
        for c in 0..5 {
            let (cx, cy) = (10.0 + 8.0 * c as f64, 20.0 + 6.0 * rnd());
            let k = 7 + (rnd() * 9.0) as usize;
            contours.push(
                (0..k)
                    .map(|i| {
                        let a = i as f64 / k as f64 * std::f64::consts::TAU;
                        let r = 4.0 + 5.0 * rnd();
                        pt(cx + r * a.cos(), cy + r * a.sin())
                    })
                    .collect(),
            );
        }
        let mut shapes = union_contours(&contours);
        // Punch a hole: a clockwise square inside the first part.
        let hole = vec![pt(9.0, 22.0), pt(9.0, 23.0), pt(10.0, 23.0), pt(10.0, 22.0)];
        shapes = poly::difference(&shapes, &union_contours(&[hole]));
        shapes
    }

    #[test]
    fn hatching_matches_general_line_clipping() {
        for seed in [1u64, 7, 42, 99, 12345] {
            let region = jagged_region(seed);
            for angle in [0.0, 0.3, std::f64::consts::FRAC_PI_4, 2.0, -0.7] {
                let ours = hatch(&region, 0.45, angle, 10_000);
                let theirs = by_i_overlay(&region, 0.45, angle);
                let len = |ps: &[Path]| ps.iter().map(|p| path_length_mm(p)).sum::<f64>();
                let (a, b) = (len(&ours), len(&theirs));
                assert!(b > 100.0, "seed {seed}: region too small ({b} mm)");
                assert!(
                    (a - b).abs() < 1e-3 * b,
                    "seed {seed} angle {angle}: {a} mm vs {b} mm"
                );
                assert_eq!(ours.len(), theirs.len(), "seed {seed} angle {angle}");
                // Every segment of ours has a twin within 5 µm (the reference
                // lines' ends are rounded to the grid 200 mm out, which moves
                // their crossings with edges nearly along them by a few µm).
                let key = |p: &Path| {
                    let (s, e) = (p[0], p[p.len() - 1]);
                    if (s.x, s.y) <= (e.x, e.y) {
                        (s, e)
                    } else {
                        (e, s)
                    }
                };
                let mut theirs_ends: Vec<(Point, Point)> = theirs.iter().map(key).collect();
                for p in &ours {
                    let (s, e) = key(p);
                    let near =
                        |q: Point, r: Point| (q.x - r.x).abs() <= 50 && (q.y - r.y).abs() <= 50;
                    let k = theirs_ends
                        .iter()
                        .position(|&(ts, te)| near(s, ts) && near(e, te))
                        .unwrap_or_else(|| {
                            let d = |q: Point, r: Point| (q.x - r.x).abs().max((q.y - r.y).abs());
                            let best = theirs_ends.iter().min_by_key(|&&(ts, te)| d(s, ts) + d(e, te));
                            panic!("seed {seed} angle {angle}: no twin for {s:?}–{e:?}, nearest {best:?}")
                        });
                    theirs_ends.swap_remove(k);
                }
            }
        }
    }

    #[test]
    fn too_many_lines_lay_none() {
        let region = jagged_region(3);
        assert!(!hatch(&region, 0.45, 0.0, 10_000).is_empty());
        assert!(hatch(&region, 0.45, 0.0, 5).is_empty());
    }
}
