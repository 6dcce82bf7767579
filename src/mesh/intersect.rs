//! Exact triangle–triangle intersection on f64 coordinates, with Shewchuk's
//! adaptive predicates (`robust`). Closed triangles: touching counts. Pairs
//! that share vertices (by index) are tested for intersection *beyond* what
//! they share, so neighbours in a mesh are not reported.

use glam::DVec3;
use robust::{Coord, Coord3D};

#[inline]
fn c3(p: DVec3) -> Coord3D<f64> {
    Coord3D {
        x: p.x,
        y: p.y,
        z: p.z,
    }
}

/// Sign of the orientation of `d` against the plane through `a, b, c`.
#[inline]
fn o3(a: DVec3, b: DVec3, c: DVec3, d: DVec3) -> i8 {
    let v = robust::orient3d(c3(a), c3(b), c3(c), c3(d));
    (v > 0.0) as i8 - (v < 0.0) as i8
}

#[inline]
fn o2(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> i8 {
    let v = robust::orient2d(
        Coord { x: a[0], y: a[1] },
        Coord { x: b[0], y: b[1] },
        Coord { x: c[0], y: c[1] },
    );
    (v > 0.0) as i8 - (v < 0.0) as i8
}

/// No two of the signs are strictly opposite.
#[inline]
fn same_side(s: &[i8]) -> bool {
    !(s.contains(&1) && s.contains(&-1))
}

/// Projection dropping the axis along which the triangle's normal is largest
/// (exact: coordinates are only dropped, never computed).
fn projector(t: &[DVec3; 3]) -> impl Fn(DVec3) -> [f64; 2] + use<> {
    let n = (t[1] - t[0]).cross(t[2] - t[0]).abs();
    let drop = if n.x >= n.y && n.x >= n.z {
        0
    } else if n.y >= n.z {
        1
    } else {
        2
    };
    move |p: DVec3| match drop {
        0 => [p.y, p.z],
        1 => [p.z, p.x],
        _ => [p.x, p.y],
    }
}

fn on_segment_2d(a: [f64; 2], b: [f64; 2], p: [f64; 2]) -> bool {
    // p is collinear with a–b; inside the closed segment's box?
    p[0] >= a[0].min(b[0])
        && p[0] <= a[0].max(b[0])
        && p[1] >= a[1].min(b[1])
        && p[1] <= a[1].max(b[1])
}

fn seg_seg_2d(p: [f64; 2], q: [f64; 2], a: [f64; 2], b: [f64; 2]) -> bool {
    let d1 = o2(p, q, a);
    let d2 = o2(p, q, b);
    let d3 = o2(a, b, p);
    let d4 = o2(a, b, q);
    if d1 * d2 < 0 && d3 * d4 < 0 {
        return true;
    }
    (d1 == 0 && on_segment_2d(p, q, a))
        || (d2 == 0 && on_segment_2d(p, q, b))
        || (d3 == 0 && on_segment_2d(a, b, p))
        || (d4 == 0 && on_segment_2d(a, b, q))
}

fn point_in_tri_2d(p: [f64; 2], a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> bool {
    same_side(&[o2(a, b, p), o2(b, c, p), o2(c, a, p)])
}

/// Closed segment `p–q` against closed triangle `t` (non-degenerate).
pub fn segment_triangle(p: DVec3, q: DVec3, t: &[DVec3; 3]) -> bool {
    let [a, b, c] = *t;
    let sp = o3(a, b, c, p);
    let sq = o3(a, b, c, q);
    if sp == sq && sp != 0 {
        return false;
    }
    if sp == 0 && sq == 0 {
        let pr = projector(t);
        let (p2, q2, a2, b2, c2) = (pr(p), pr(q), pr(a), pr(b), pr(c));
        return point_in_tri_2d(p2, a2, b2, c2)
            || point_in_tri_2d(q2, a2, b2, c2)
            || seg_seg_2d(p2, q2, a2, b2)
            || seg_seg_2d(p2, q2, b2, c2)
            || seg_seg_2d(p2, q2, c2, a2);
    }
    // The segment meets the plane in one point; it lies in the triangle iff
    // the line p–q passes on the same side of all three edges.
    same_side(&[o3(p, q, a, b), o3(p, q, b, c), o3(p, q, c, a)])
}

/// Whether two non-degenerate closed triangles intersect anywhere (no shared
/// vertex indices assumed).
pub fn triangles_intersect(t1: &[DVec3; 3], t2: &[DVec3; 3]) -> bool {
    let s = t2.map(|p| o3(t1[0], t1[1], t1[2], p));
    if s[0] != 0 && s[0] == s[1] && s[1] == s[2] {
        return false;
    }
    let s = t1.map(|p| o3(t2[0], t2[1], t2[2], p));
    if s[0] != 0 && s[0] == s[1] && s[1] == s[2] {
        return false;
    }
    (0..3).any(|k| segment_triangle(t1[k], t1[(k + 1) % 3], t2))
        || (0..3).any(|k| segment_triangle(t2[k], t2[(k + 1) % 3], t1))
}

/// Intersection test for two mesh triangles given by vertex indices:
/// what they share by index is not an intersection. Three shared vertices
/// (a duplicated face) return `false`: duplicates are reported apart.
pub fn mesh_triangles_intersect(positions: &[DVec3], i1: [u32; 3], i2: [u32; 3]) -> bool {
    let p = |i: u32| positions[i as usize];
    let mut shared = [(0usize, 0usize); 3];
    let mut n_shared = 0;
    for (a, va) in i1.iter().enumerate() {
        for (b, vb) in i2.iter().enumerate() {
            if va == vb && n_shared < 3 {
                shared[n_shared] = (a, b);
                n_shared += 1;
            }
        }
    }
    let shared = &shared[..n_shared];
    match shared.len() {
        0 => triangles_intersect(&i1.map(p), &i2.map(p)),
        1 => {
            // t1 = (V, A, B), t2 = (V, C, D): they meet beyond V iff an
            // opposite edge meets the other triangle.
            let (a, b) = shared[0];
            let t1 = [p(i1[a]), p(i1[(a + 1) % 3]), p(i1[(a + 2) % 3])];
            let t2 = [p(i2[b]), p(i2[(b + 1) % 3]), p(i2[(b + 2) % 3])];
            segment_triangle(t1[1], t1[2], &t2) || segment_triangle(t2[1], t2[2], &t1)
        }
        2 => {
            // Shared edge A–B with third vertices C and D: only coplanar
            // triangles folded onto the same side of A–B overlap.
            let c = (0..3)
                .find(|&k| shared.iter().all(|s| s.0 != k))
                .unwrap_or(0);
            let d = (0..3)
                .find(|&k| shared.iter().all(|s| s.1 != k))
                .unwrap_or(0);
            let (a, b) = (p(i1[shared[0].0]), p(i1[shared[1].0]));
            let (pc, pd) = (p(i1[c]), p(i2[d]));
            if o3(a, b, pc, pd) != 0 {
                return false;
            }
            let pr = projector(&[a, b, pc]);
            let sc = o2(pr(a), pr(b), pr(pc));
            let sd = o2(pr(a), pr(b), pr(pd));
            sc != 0 && sc == sd
        }
        _ => false,
    }
}

/// The pairs of triangles of `mesh` that cross (found over `bvh`), leaving
/// out those marked degenerate.
pub fn crossing_pairs(
    mesh: &crate::mesh::Mesh,
    bvh: &crate::mesh::bvh::Bvh,
    degenerate: &[bool],
) -> Vec<(u32, u32)> {
    bvh.overlapping_pairs(&|i, j| {
        !degenerate[i as usize]
            && !degenerate[j as usize]
            && mesh_triangles_intersect(
                &mesh.positions,
                mesh.triangles[i as usize],
                mesh.triangles[j as usize],
            )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64, z: f64) -> DVec3 {
        DVec3::new(x, y, z)
    }

    #[test]
    fn crossing_and_separate_triangles() {
        let t1 = [v(0., 0., 0.), v(2., 0., 0.), v(0., 2., 0.)];
        let pierce = [v(0.5, 0.5, -1.), v(0.5, 0.5, 1.), v(3., 3., 0.5)];
        assert!(triangles_intersect(&t1, &pierce));
        let above = [v(0., 0., 0.1), v(2., 0., 0.1), v(0., 2., 0.1)];
        assert!(!triangles_intersect(&t1, &above));
        // Coplanar overlap and coplanar disjoint.
        let cop = [v(0.5, 0.5, 0.), v(3., 0.5, 0.), v(0.5, 3., 0.)];
        assert!(triangles_intersect(&t1, &cop));
        let far = [v(5., 5., 0.), v(6., 5., 0.), v(5., 6., 0.)];
        assert!(!triangles_intersect(&t1, &far));
        // Touching at a point counts.
        let touch = [v(2., 0., 0.), v(3., 0., 1.), v(3., 1., -1.)];
        assert!(triangles_intersect(&t1, &touch));
    }

    #[test]
    fn neighbours_are_not_intersections_but_folds_are() {
        let pos = vec![
            v(0., 0., 0.),
            v(1., 0., 0.),
            v(0., 1., 0.),
            v(1., 1., 0.3),
            v(0.2, 0.2, 0.),  // folded back over triangle 0, coplanar
            v(-1., -1., 0.5), // shares only vertex 0
            v(0.3, 0.3, -1.),
            v(0.3, 0.3, 1.),
        ];
        assert!(!mesh_triangles_intersect(&pos, [0, 1, 2], [1, 3, 2]));
        assert!(mesh_triangles_intersect(&pos, [0, 1, 2], [1, 2, 4]));
        // Shares vertex 0 and meets the plane z = 0 only there.
        assert!(!mesh_triangles_intersect(&pos, [0, 1, 2], [0, 5, 6]));
        // Shares vertex 0 and pierces triangle 0 with its opposite edge 6–7.
        assert!(mesh_triangles_intersect(&pos, [0, 1, 2], [0, 6, 7]));
        assert!(!mesh_triangles_intersect(&pos, [0, 1, 2], [2, 1, 0]));
    }
}
