//! Where a flat cap's fan is centred. A fan closes a loop with one
//! triangle per edge from a centre; it lies flat only if every edge turns
//! the same way about that centre (the loop is star-shaped from it). The
//! loop's centroid is that point for every convex section, but not for a
//! loop with a spike: epitonium's inner loop where its cavity starts
//! reaches 0.8 mm past the chord's offset at the columellar corner (the
//! offset of a surface curved tighter than the wall near the axis), and
//! the fan from the centroid folded over it and crossed the wall in 12
//! triangle pairs. Any point of the loop's kernel (the points that see
//! every edge from its inner side) serves instead.

use crate::shell::body::polygon_normal;
use glam::{DVec2, DVec3};

/// `guess` if the loop `points` is star-shaped from it, else the centroid
/// of the loop's kernel (within the loop's plane, at `guess`'s height
/// above it); `guess` when the kernel is empty.
pub(crate) fn star_centre(points: &[DVec3], guess: DVec3) -> DVec3 {
    let normal = polygon_normal(points);
    if normal == DVec3::ZERO {
        return guess;
    }
    let u = normal.any_orthonormal_vector();
    let v = normal.cross(u);
    // Counter-clockwise about `normal` in (u, v).
    let flat: Vec<DVec2> = points
        .iter()
        .map(|&p| DVec2::new((p - guess).dot(u), (p - guess).dot(v)))
        .collect();
    if sees_every_edge(&flat, DVec2::ZERO) {
        return guess;
    }
    match kernel_centroid(&flat) {
        Some(c) if sees_every_edge(&flat, c) => guess + c.x * u + c.y * v,
        _ => guess,
    }
}

/// Whether `c` lies strictly on the inner (left) side of every edge of the
/// counter-clockwise polygon `flat` of non-zero length.
fn sees_every_edge(flat: &[DVec2], c: DVec2) -> bool {
    let n = flat.len();
    (0..n).all(|i| {
        let (a, b) = (flat[i], flat[(i + 1) % n]);
        a == b || (b - a).perp_dot(c - a) > 0.0
    })
}

/// The area centroid of the kernel of the counter-clockwise polygon
/// `flat`: its bounding box clipped by the inner half-plane of every edge.
fn kernel_centroid(flat: &[DVec2]) -> Option<DVec2> {
    let (lo, hi) = flat.iter().fold(
        (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
        |(lo, hi), &p| (lo.min(p), hi.max(p)),
    );
    let mut kernel = vec![lo, DVec2::new(hi.x, lo.y), hi, DVec2::new(lo.x, hi.y)];
    let n = flat.len();
    for i in 0..n {
        let (a, b) = (flat[i], flat[(i + 1) % n]);
        if a == b {
            continue;
        }
        kernel = clip_left_of(&kernel, a, b);
        if kernel.len() < 3 {
            return None;
        }
    }
    let (mut area, mut sum) = (0.0, DVec2::ZERO);
    for i in 0..kernel.len() {
        let (p, q) = (kernel[i], kernel[(i + 1) % kernel.len()]);
        let w = p.perp_dot(q);
        area += w;
        sum += w * (p + q);
    }
    (area > 0.0).then(|| sum / (3.0 * area))
}

/// The convex polygon `poly` clipped to the left of the line a → b
/// (Sutherland–Hodgman against one line).
fn clip_left_of(poly: &[DVec2], a: DVec2, b: DVec2) -> Vec<DVec2> {
    let side = |p: DVec2| (b - a).perp_dot(p - a);
    let mut out = Vec::with_capacity(poly.len() + 1);
    for i in 0..poly.len() {
        let (p, q) = (poly[i], poly[(i + 1) % poly.len()]);
        let (sp, sq) = (side(p), side(q));
        if sp >= 0.0 {
            out.push(p);
        }
        if (sp >= 0.0) != (sq >= 0.0) {
            out.push(p + (q - p) * (sp / (sp - sq)));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at_z(points: &[(f64, f64)], z: f64) -> Vec<DVec3> {
        points.iter().map(|&(x, y)| DVec3::new(x, y, z)).collect()
    }

    #[test]
    fn a_convex_loop_keeps_its_centre() {
        let square = at_z(&[(0.0, 0.0), (2.0, 0.0), (2.0, 2.0), (0.0, 2.0)], 3.0);
        let guess = DVec3::new(0.5, 1.5, 3.0);
        assert_eq!(star_centre(&square, guess), guess);
    }

    #[test]
    fn a_spiked_loop_is_fanned_from_inside_its_kernel() {
        // An L: its centroid (about (1.17, 1.17)) does not see the inside of
        // the notch's edges; the kernel is the square [0, 1]².
        let l = at_z(
            &[
                (0.0, 0.0),
                (3.0, 0.0),
                (3.0, 1.0),
                (1.0, 1.0),
                (1.0, 3.0),
                (0.0, 3.0),
            ],
            -2.0,
        );
        let guess = DVec3::new(1.3, 1.3, -2.0);
        let c = star_centre(&l, guess);
        assert!((c.x - 0.5).abs() < 1e-9 && (c.y - 0.5).abs() < 1e-9, "{c}");
        assert!((c.z + 2.0).abs() < 1e-12);
        // Either orientation of the loop.
        let mut reversed = l.clone();
        reversed.reverse();
        assert!(star_centre(&reversed, guess).distance(c) < 1e-9);
    }

    #[test]
    fn a_loop_without_a_kernel_keeps_the_guess() {
        // Two arms of a U: no point sees the inside of both arms' edges.
        let u = at_z(
            &[
                (0.0, 0.0),
                (3.0, 0.0),
                (3.0, 3.0),
                (2.0, 3.0),
                (2.0, 1.0),
                (1.0, 1.0),
                (1.0, 3.0),
                (0.0, 3.0),
            ],
            0.0,
        );
        let guess = DVec3::new(1.5, 0.5, 0.0);
        assert_eq!(star_centre(&u, guess), guess);
    }
}
