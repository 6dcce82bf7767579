//! The corners where an open aperture's chord meets its arc, rounded.
//!
//! Cortie's and Picado's apertures are arcs of an ellipse closed by a
//! chord, often a quarter of it or less: a lens whose corners are wedges
//! of 40–50° (terebra: 46°). Inside the shell the next whorl buries them,
//! but two stretches stay in the open: the first turn after the apex is
//! cut, whose suture corner no earlier whorl covers (a ridge round the top
//! of the spire), and the body whorl's columellar corner below the
//! columella (a fin along the anterior canal). A wedge is thinner than the
//! wall within a wall's width of its tip; those fins read 0.00 mm in the
//! check on every fused shell whose aperture is such a lens (terebra,
//! conus, achatina, ancilla, lyria).
//!
//! So each convex corner of the outer loop is rounded: the loop's points
//! within `d` of the corner, on the arc and on the chord, are moved onto a
//! cubic from the arc's point at arc length `d` (leaving along its exact
//! tangent) to the chord's point at `d`, with `d` such that the nose is a
//! wall thick across (2·d·sin β a little over the wall, β half the corner's angle). The
//! inner loop is left alone: its corner lies a wall from both sides, so
//! the rounding never comes nearer to it than the wall. The moved points
//! are [`Sheet::Derived`] (on neither the arc nor the chord: the slicer
//! keeps them where the mesh has them), with the corner's s.

use crate::mesh::{RowVertex, Sheet, VertexParam};
use crate::shell::body::Section;
use glam::DVec3;

/// At most this share of the chord's length, and of the arc's, is rounded
/// at each corner (the two corners must not meet).
const MAX_SHARE: f64 = 0.4;
/// Corners wider than this (radians, between the arc and the chord) are
/// left sharp: nearly straight, and a wall thick anyway.
const MAX_CORNER: f64 = 150.0 * std::f64::consts::PI / 180.0;
/// The columellar corner's rounding comes in along growth as its loop
/// grows from the room the rounding needs to this much more (a share of
/// it). Coming in below that room, short, it failed turritella on
/// hp-mjf-color (see `round_corner`); over a tenth more, epitonium's
/// strips still crossed (27 743 pairs).
const COLUMELLAR_RAMP: f64 = 0.5;
/// The cubic's handles, as a share of the rounded length (about a
/// circle's for the corners met).
const HANDLE: f64 = 0.55;
/// How wide the nose is across, in walls: a little over one, because the
/// moved points' rays cross it obliquely (their normals turn from the
/// arc's to the chord's along the cubic). At exactly one wall the way in
/// across terebra's lip read 1.574 mm for a 1.6 mm wall.
const NOSE_OF_WALL: f64 = 1.1;

/// Rounds both chord corners of one outer loop: `ns` arc samples (s from
/// the start to the end of the aperture), then the chord's points from
/// the arc's end back to its start.
pub(crate) fn round_chord_corners(out: &mut [RowVertex], ns: usize, sec: &Section<'_>) {
    let Some(chord) = sec.chord else { return };
    if ns < 3 || out.len() < ns + 1 {
        return;
    }
    let wall = sec.thickness_mm();
    let len = out.len();
    let radial = |p: DVec3| p.x.hypot(p.y);
    let end_is_columellar = radial(out[ns - 1].p) < radial(out[0].p);
    // Corner at the arc's end: the arc runs back from it (ns−2, ns−3, …),
    // the chord on (ns, ns+1, …) towards its far end.
    let arc_end: Vec<usize> = (0..ns - 1).rev().collect();
    let chord_from_end: Vec<usize> = (ns..len).collect();
    let t_end = -sec.outer_tangent(out[ns - 1].param.s);
    let end = Corner {
        at: ns - 1,
        arc: &arc_end,
        chord: &chord_from_end,
        arc_dir: t_end,
        columellar: end_is_columellar,
    };
    round_corner(out, &end, chord.normal, sec, wall);
    // Corner at the arc's start: the arc runs on (1, 2, …), the chord back
    // (len−1, len−2, …).
    let arc_start: Vec<usize> = (1..ns).collect();
    let chord_to_start: Vec<usize> = (ns..len).rev().collect();
    let t0 = sec.outer_tangent(out[0].param.s);
    let start = Corner {
        at: 0,
        arc: &arc_start,
        chord: &chord_to_start,
        arc_dir: t0,
        columellar: !end_is_columellar,
    };
    round_corner(out, &start, chord.normal, sec, wall);
}

/// One corner of an outer loop: its index, the arc's points leaving it
/// (nearest first) and the chord's, the arc's tangent leaving it, and
/// whether it is the corner on the axis side.
struct Corner<'a> {
    at: usize,
    arc: &'a [usize],
    chord: &'a [usize],
    arc_dir: DVec3,
    columellar: bool,
}

/// Rounds one corner (`chord_normal`: the chord's outward normal). The
/// corner on the axis side is rounded only where the loop is long enough
/// for the whole rounding: near the apex that corner lies in the
/// columella, and rounded short it moved the first whorls' corners to
/// where the core's top left a roof 0.70 mm thick (turritella,
/// hp-mjf-color). The other, the suture corner, is rounded as far as the
/// loop allows: right after a cut apex it is the open ridge.
fn round_corner(
    out: &mut [RowVertex],
    k: &Corner<'_>,
    chord_normal: DVec3,
    sec: &Section<'_>,
    wall: f64,
) {
    let (c, arc, chord) = (k.at, k.arc, k.chord);
    let corner = out[c].p;
    let u1 = k.arc_dir.normalize_or_zero();
    let Some(&far) = chord.last() else { return };
    let chord_len = corner.distance(out[far].p);
    let u2 = (out[far].p - corner).normalize_or_zero();
    if u1 == DVec3::ZERO || u2 == DVec3::ZERO {
        return;
    }
    // Convex: the arc leaves the corner on the chord's inner side.
    let angle = u1.dot(u2).clamp(-1.0, 1.0).acos();
    if u1.dot(chord_normal) >= 0.0 || angle > MAX_CORNER || angle <= 1e-6 {
        return;
    }
    let arc_len = polyline_length(out, c, arc);
    let d_full = NOSE_OF_WALL * wall / (2.0 * (0.5 * angle).sin());
    let room = (MAX_SHARE * chord_len).min(MAX_SHARE * arc_len);
    let d = d_full.min(room);
    if d <= 0.0 {
        return;
    }
    // How far the points move onto the rounding: all the way, except that
    // the columellar corner's rounding comes in gradually along growth
    // once the loop has room for all of it. Switched on from one row to
    // the next, it moved epitonium's corner 0.25 mm between rows 0.01 mm
    // apart near the axis, and that strip crossed itself in 10 triangle
    // pairs.
    let w = if k.columellar {
        smoothstep((room / d_full - 1.0) / COLUMELLAR_RAMP)
    } else {
        1.0
    };
    if w <= 0.0 {
        return;
    }
    // The arc's point at arc length d from the corner (on the exact arc,
    // at the s interpolated between the samples that straddle it).
    let (s_t, arc_moved) = arc_point_at(out, c, arc, d);
    let (p1, n1) = sec.outer_arc(s_t);
    let mut t1 = sec.outer_tangent(s_t).normalize_or_zero();
    if t1.dot(corner - p1) < 0.0 {
        t1 = -t1;
    }
    let p2 = corner + d * u2;
    let n2 = chord_normal;
    let handle = HANDLE * d;
    let (c1, c2) = (p1 + handle * t1, p2 - handle * u2);
    let s_corner = out[c].param.s;
    let theta = out[c].param.theta;
    // Each moved point's place along the way from p1 through the corner to
    // p2: (d − its distance from the corner along the arc) on the arc side,
    // d + its distance along the chord on the other.
    let mut moved: Vec<(usize, f64, f64)> = Vec::new();
    let mut walked = 0.0;
    let mut prev = corner;
    for &i in &arc[..arc_moved] {
        walked += prev.distance(out[i].p);
        prev = out[i].p;
        moved.push((i, (d - walked) / (2.0 * d), out[i].param.s));
    }
    moved.push((c, 0.5, s_corner));
    for &i in chord {
        let along = corner.distance(out[i].p);
        if along >= d {
            break;
        }
        moved.push((i, (d + along) / (2.0 * d), s_corner));
    }
    for (i, u, s) in moved {
        let u = u.clamp(0.0, 1.0);
        let v = 1.0 - u;
        let p = v * v * v * p1 + 3.0 * v * v * u * c1 + 3.0 * v * u * u * c2 + u * u * u * p2;
        let n = (v * n1 + u * n2).normalize_or_zero();
        let (p0, n0) = (out[i].p, out[i].n);
        out[i] = RowVertex {
            p: p0 + w * (p - p0),
            n: (n0 + w * (n - n0)).normalize_or_zero(),
            param: VertexParam {
                sheet: Sheet::Derived,
                s,
                theta,
            },
        };
    }
}

/// 0 below 0, 1 above 1, and the cubic smoothstep between.
fn smoothstep(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * (3.0 - 2.0 * x)
}

/// The length of the polyline from `out[c]` through the points `path`.
fn polyline_length(out: &[RowVertex], c: usize, path: &[usize]) -> f64 {
    let mut prev = out[c].p;
    let mut total = 0.0;
    for &i in path {
        total += prev.distance(out[i].p);
        prev = out[i].p;
    }
    total
}

/// The s at arc length `d` from the corner along the arc's samples, and
/// how many of them lie nearer the corner than that.
fn arc_point_at(out: &[RowVertex], c: usize, arc: &[usize], d: f64) -> (f64, usize) {
    let mut prev = &out[c];
    let mut walked = 0.0;
    for (k, &i) in arc.iter().enumerate() {
        let step = prev.p.distance(out[i].p);
        if walked + step >= d && step > 0.0 {
            let f = (d - walked) / step;
            return (prev.param.s + f * (out[i].param.s - prev.param.s), k);
        }
        walked += step;
        prev = &out[i];
    }
    (prev.param.s, arc.len())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shell::body::ShellBody;
    use crate::shell::presets::shell_preset;
    use glam::DVec2;

    /// The outer loop of `body` at θ, sampled finely (arc, then chord), in
    /// the order the mesh builds it.
    fn dense_loop(sec: &Section<'_>, s_range: (f64, f64), ns: usize, nc: usize) -> Vec<RowVertex> {
        let mut out = Vec::new();
        for j in 0..ns {
            let s = s_range.0 + (s_range.1 - s_range.0) * j as f64 / (ns - 1) as f64;
            let (p, n) = sec.outer_arc(s);
            let param = VertexParam {
                sheet: Sheet::Outer,
                s,
                theta: sec.theta,
            };
            out.push(RowVertex { p, n, param });
        }
        for k in 1..=nc {
            let lambda = k as f64 / (nc + 1) as f64;
            let (p, n) = sec.outer_chord(lambda).expect("an open aperture");
            let param = VertexParam {
                sheet: Sheet::OuterChord,
                s: lambda,
                theta: sec.theta,
            };
            out.push(RowVertex { p, n, param });
        }
        out
    }

    /// Where a ray from `o` along `d` first leaves the closed polygon, or
    /// None (2-D, the polygon's own edges at `o` skipped by a small start).
    fn exit_distance(poly: &[DVec2], o: DVec2, d: DVec2) -> Option<f64> {
        let mut best: Option<f64> = None;
        for i in 0..poly.len() {
            let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
            let e = b - a;
            let den = d.perp_dot(e);
            if den.abs() < 1e-15 {
                continue;
            }
            let t = (a - o).perp_dot(e) / den;
            let u = (a - o).perp_dot(d) / den;
            if t > 1e-6 && (0.0..=1.0).contains(&u) {
                best = Some(best.map_or(t, |x: f64| x.min(t)));
            }
        }
        best
    }

    /// Terebra's aperture is a lens: an arc of its ellipse closed by the
    /// chord, with wedges of about 46° at the corners. Rounded, the loop
    /// stays within the lens (nothing is added), and from every moved point
    /// the way straight in across the section is at least a wall: what the
    /// check's rays measure, here on the exact section in its plane.
    #[test]
    fn a_lens_corners_are_rounded_inside_it_to_a_wall_across() {
        let body = ShellBody::from_spec(&shell_preset("terebra").unwrap()).unwrap();
        let theta = body.theta_range().1;
        let sec = body.section(theta);
        let wall = sec.thickness_mm();
        let ns = 400;
        let lens = dense_loop(&sec, body.outer().s_range(), ns, 200);
        let mut rounded = lens.clone();
        round_chord_corners(&mut rounded, ns, &sec);

        // The section's plane, in 2-D.
        let n = sec.plane_normal;
        let e1 = (lens[ns].p - lens[ns - 1].p).normalize();
        let e2 = n.cross(e1);
        let flat = |p: DVec3| DVec2::new(p.dot(e1), p.dot(e2));
        let lens2: Vec<DVec2> = lens.iter().map(|v| flat(v.p)).collect();
        let round2: Vec<DVec2> = rounded.iter().map(|v| flat(v.p)).collect();
        let moved: Vec<usize> = (0..rounded.len())
            .filter(|&i| rounded[i].param.sheet == Sheet::Derived)
            .collect();
        // Both corners, on the arc and on the chord.
        assert!(moved.contains(&0) && moved.contains(&(ns - 1)), "{moved:?}");
        assert!(moved.len() >= 8, "{} moved", moved.len());
        for &i in &moved {
            let q = round2[i];
            // Inside the lens: a ray from q leaves it an odd number of times.
            let crossings = (0..lens2.len())
                .filter(|&k| {
                    let (a, b) = (lens2[k], lens2[(k + 1) % lens2.len()]);
                    (a.y > q.y) != (b.y > q.y)
                        && q.x < a.x + (q.y - a.y) / (b.y - a.y) * (b.x - a.x)
                })
                .count();
            let on_lens = lens2.iter().any(|p| p.distance(q) < 1e-9);
            // (Leaving the arc along its tangent, the cubic stands out of
            // the convex arc by a second-order sliver.)
            if !on_lens && crossings % 2 == 0 {
                let out_by = (0..lens2.len())
                    .map(|k| {
                        let (a, b) = (lens2[k], lens2[(k + 1) % lens2.len()]);
                        let t = ((q - a).dot(b - a) / (b - a).length_squared()).clamp(0.0, 1.0);
                        q.distance(a + t * (b - a))
                    })
                    .fold(f64::INFINITY, f64::min);
                assert!(
                    out_by < 1e-3 * wall,
                    "point {i} lies {out_by:.2e} mm outside the lens"
                );
            }
            // A wall across, along the inward normal (its in-plane part).
            let inward = -flat(rounded[i].n).normalize();
            let across = exit_distance(&round2, q, inward).expect("the ray leaves the section");
            assert!(
                across >= 0.99 * wall,
                "point {i}: {across:.3} mm across, wall {wall:.3}"
            );
        }
        // The loop is still simple: no two of its edges cross.
        let m = round2.len();
        for i in 0..m {
            for k in i + 2..m {
                if (k + 1) % m == i {
                    continue;
                }
                let (a, b, c, d) = (
                    round2[i],
                    round2[(i + 1) % m],
                    round2[k],
                    round2[(k + 1) % m],
                );
                let side = |p: DVec2, q: DVec2, r: DVec2| (q - p).perp_dot(r - p);
                let crosses =
                    side(a, b, c) * side(a, b, d) < 0.0 && side(c, d, a) * side(c, d, b) < 0.0;
                assert!(!crosses, "edges {i} and {k} cross");
            }
        }
    }

    /// The columellar corner is rounded once its loop has room for the
    /// whole rounding; along growth the rounding comes in gradually, so
    /// sections a small step apart differ by a small step. Switched on
    /// from one row to the next (as it was), epitonium's corner jumped by
    /// 0.254 mm (a sixth of its wall) between sections 0.09 rad apart.
    #[test]
    fn the_columellar_rounding_comes_in_gradually_along_growth() {
        let body = ShellBody::from_spec(&shell_preset("epitonium").unwrap()).unwrap();
        let (t0, t1) = body.theta_range();
        let (ns, nc) = (400, 200);
        let steps = 600;
        let depth = |theta: f64| {
            let sec = body.section(theta);
            let sharp = dense_loop(&sec, body.outer().s_range(), ns, nc);
            let mut rounded = sharp.clone();
            round_chord_corners(&mut rounded, ns, &sec);
            // The columellar corner: the arc's end nearer the axis.
            let radial = |p: DVec3| p.x.hypot(p.y);
            let c = if radial(sharp[0].p) < radial(sharp[ns - 1].p) {
                0
            } else {
                ns - 1
            };
            sharp
                .iter()
                .zip(&rounded)
                .filter(|(a, _)| a.p.distance(sharp[c].p) < 0.5 * a.p.distance(sharp[ns - 1 - c].p))
                .map(|(a, b)| a.p.distance(b.p))
                .fold(0.0, f64::max)
        };
        let depths: Vec<f64> = (0..=steps)
            .map(|k| depth(t0 + (t1 - t0) * k as f64 / steps as f64))
            .collect();
        let wall = body.thickness_mm();
        // The corner is rounded somewhere, and nowhere in one step.
        assert!(depths.iter().any(|&d| d > 0.1 * wall), "{depths:?}");
        let (k, jump) = depths
            .windows(2)
            .map(|w| (w[1] - w[0]).abs())
            .enumerate()
            .fold((0, 0.0), |a, (k, j)| if j > a.1 { (k, j) } else { a });
        assert!(
            jump < 0.05 * wall,
            "the corner moved {jump:.3} mm between steps {k} and {} (wall {wall} mm)",
            k + 1
        );
    }
}
