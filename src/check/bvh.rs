//! A compact bounding-volume hierarchy over the triangles of a mesh, in f64:
//! binned SAH build (parallel at the top levels), closest-hit ray casting with
//! a skip predicate, and box-overlap queries for triangle–triangle tests.
//!
//! Hand-written rather than taken from a crate: `bvh` and `parry3d-f64` bring
//! nalgebra and its tree of crates, `obvhs` is f32 with its own dependencies;
//! this needs neither and works on `glam::DVec3` directly.

use crate::mesh::Mesh;
use glam::DVec3;

/// Most triangles in a leaf.
const LEAF_MAX: usize = 4;
/// SAH bins per axis.
const BINS: usize = 16;
/// Subtrees with more triangles than this are built in parallel.
const PARALLEL_MIN: usize = 32 * 1024;
/// Barycentric slack of closest-hit rays, so a ray through a shared edge or
/// vertex cannot slip between the triangles by rounding.
const EDGE_EPS: f64 = 1e-9;
/// Relative cost of a traversal step against one triangle test.
const TRAVERSAL_COST: f64 = 1.0;

#[derive(Debug, Clone, Copy)]
pub struct Aabb {
    pub min: DVec3,
    pub max: DVec3,
}

impl Aabb {
    pub const EMPTY: Aabb = Aabb {
        min: DVec3::splat(f64::INFINITY),
        max: DVec3::splat(f64::NEG_INFINITY),
    };

    pub fn of_triangle(t: &[DVec3; 3]) -> Aabb {
        Aabb {
            min: t[0].min(t[1]).min(t[2]),
            max: t[0].max(t[1]).max(t[2]),
        }
    }

    pub fn union(self, o: Aabb) -> Aabb {
        Aabb {
            min: self.min.min(o.min),
            max: self.max.max(o.max),
        }
    }

    pub fn grow(self, p: DVec3) -> Aabb {
        Aabb {
            min: self.min.min(p),
            max: self.max.max(p),
        }
    }

    fn half_area(&self) -> f64 {
        let d = (self.max - self.min).max(DVec3::ZERO);
        d.x * d.y + d.y * d.z + d.z * d.x
    }

    /// Closed boxes: touching counts as overlapping.
    pub fn overlaps(&self, o: &Aabb) -> bool {
        self.min.x <= o.max.x
            && o.min.x <= self.max.x
            && self.min.y <= o.max.y
            && o.min.y <= self.max.y
            && self.min.z <= o.max.z
            && o.min.z <= self.max.z
    }
}

/// Flat node: the left child follows its parent; `a` is the first triangle
/// of a leaf (`count > 0`) or the right child's offset from this node.
#[derive(Debug, Clone, Copy)]
struct Node {
    bounds: Aabb,
    a: u32,
    count: u32,
}

/// A ray hit: distance along the (unit) direction and the triangle index.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hit {
    pub t: f64,
    pub triangle: u32,
}

pub struct Bvh {
    nodes: Vec<Node>,
    /// Triangle indices in leaf order.
    order: Vec<u32>,
    /// Per triangle in leaf order: vertex 0, edge 1 and edge 2 (Möller–Trumbore).
    tri: Vec<[DVec3; 3]>,
}

impl Bvh {
    pub fn build(mesh: &Mesh) -> Bvh {
        use rayon::prelude::*;
        let n = mesh.triangles.len();
        let boxes: Vec<Aabb> = (0..n)
            .into_par_iter()
            .map(|t| Aabb::of_triangle(&mesh.triangle(t)))
            .collect();
        let centroids: Vec<DVec3> = boxes.par_iter().map(|b| (b.min + b.max) * 0.5).collect();
        let mut order: Vec<u32> = (0..n as u32).collect();
        let nodes = if n == 0 {
            vec![Node {
                bounds: Aabb::EMPTY,
                a: 0,
                count: 0,
            }]
        } else {
            build_rec(&mut order, 0, &boxes, &centroids)
        };
        let tri = order
            .par_iter()
            .map(|&t| {
                let [a, b, c] = mesh.triangle(t as usize);
                [a, b - a, c - a]
            })
            .collect();
        Bvh { nodes, order, tri }
    }

    pub fn is_empty(&self) -> bool {
        self.order.is_empty()
    }

    /// Closest hit with `t_min < t < t_max` along `origin + t·dir`, ignoring
    /// triangles for which `skip` is true. Backfaces count.
    pub fn closest_hit(
        &self,
        origin: DVec3,
        dir: DVec3,
        t_min: f64,
        t_max: f64,
        skip: impl Fn(u32) -> bool,
    ) -> Option<Hit> {
        if self.is_empty() {
            return None;
        }
        let inv = safe_inverse(dir);
        let mut best: Option<Hit> = None;
        let mut t_best = t_max;
        let mut stack: Vec<u32> = Vec::with_capacity(64);
        let mut node = 0usize;
        slab(&self.nodes[0].bounds, origin, inv, t_best)?;
        loop {
            let nd = &self.nodes[node];
            if nd.count > 0 {
                let first = nd.a as usize;
                for k in first..first + nd.count as usize {
                    let id = self.order[k];
                    if skip(id) {
                        continue;
                    }
                    if let Some(t) = intersect(&self.tri[k], origin, dir, EDGE_EPS)
                        && t > t_min
                        && t < t_best
                    {
                        t_best = t;
                        best = Some(Hit { t, triangle: id });
                    }
                }
            } else {
                let (l, r) = (node + 1, node + nd.a as usize);
                let tl = slab(&self.nodes[l].bounds, origin, inv, t_best);
                let tr = slab(&self.nodes[r].bounds, origin, inv, t_best);
                match (tl, tr) {
                    (Some(a), Some(b)) => {
                        let (near, far) = if a <= b { (l, r) } else { (r, l) };
                        stack.push(far as u32);
                        node = near;
                        continue;
                    }
                    (Some(_), None) => {
                        node = l;
                        continue;
                    }
                    (None, Some(_)) => {
                        node = r;
                        continue;
                    }
                    (None, None) => {}
                }
            }
            // Pop, skipping subtrees that are now farther than the best hit.
            loop {
                let Some(cand) = stack.pop() else {
                    return best;
                };
                let cand = cand as usize;
                if slab(&self.nodes[cand].bounds, origin, inv, t_best).is_some() {
                    node = cand;
                    break;
                }
            }
        }
    }

    /// Calls `f` with every hit at `t > 0` along the ray, in no order.
    pub fn for_each_hit(&self, origin: DVec3, dir: DVec3, mut f: impl FnMut(Hit)) {
        if self.is_empty() {
            return;
        }
        let inv = safe_inverse(dir);
        let mut stack: Vec<u32> = vec![0];
        while let Some(node) = stack.pop() {
            let node = node as usize;
            let nd = &self.nodes[node];
            if slab(&nd.bounds, origin, inv, f64::INFINITY).is_none() {
                continue;
            }
            if nd.count > 0 {
                let first = nd.a as usize;
                for k in first..first + nd.count as usize {
                    if let Some(t) = intersect(&self.tri[k], origin, dir, 0.0)
                        && t > 0.0
                    {
                        f(Hit {
                            t,
                            triangle: self.order[k],
                        });
                    }
                }
            } else {
                stack.push((node + nd.a as usize) as u32);
                stack.push((node + 1) as u32);
            }
        }
    }

    /// Calls `f` with every triangle whose box overlaps `query`.
    pub fn for_each_overlap(&self, query: &Aabb, mut f: impl FnMut(u32)) {
        if self.is_empty() {
            return;
        }
        let mut stack: Vec<u32> = Vec::with_capacity(64);
        stack.push(0);
        while let Some(node) = stack.pop() {
            let node = node as usize;
            let nd = &self.nodes[node];
            if !nd.bounds.overlaps(query) {
                continue;
            }
            if nd.count > 0 {
                let first = nd.a as usize;
                for k in first..first + nd.count as usize {
                    let [a, e1, e2] = self.tri[k];
                    let b = Aabb::of_triangle(&[a, a + e1, a + e2]);
                    if b.overlaps(query) {
                        f(self.order[k]);
                    }
                }
            } else {
                stack.push((node + nd.a as usize) as u32);
                stack.push((node + 1) as u32);
            }
        }
    }

    pub fn depth(&self) -> usize {
        fn rec(nodes: &[Node], i: usize) -> usize {
            let n = &nodes[i];
            if n.count > 0 {
                1
            } else {
                1 + rec(nodes, i + 1).max(rec(nodes, i + n.a as usize))
            }
        }
        rec(&self.nodes, 0)
    }
}

/// 1/dir; zero components become ±∞, which `slab` treats apart.
fn safe_inverse(dir: DVec3) -> DVec3 {
    DVec3::ONE / dir
}

/// Rounding allowance of the slab test (PBRT's 1 + 2γ₃), so a ray grazing
/// a box corner is not lost.
const SLAB_SLACK: f64 = 1.0 + 2.0 * (3.0 * f64::EPSILON / 2.0) / (1.0 - 3.0 * f64::EPSILON / 2.0);

/// Entry distance of the ray into the closed box, if it enters before
/// `t_max`. A ray parallel to a slab is inside it iff its origin is.
#[inline]
fn slab(b: &Aabb, o: DVec3, inv: DVec3, t_max: f64) -> Option<f64> {
    let mut t0 = 0.0f64;
    let mut t1 = t_max;
    for a in 0..3 {
        let i = inv[a];
        if i.is_infinite() {
            if o[a] < b.min[a] || o[a] > b.max[a] {
                return None;
            }
            continue;
        }
        let ta = (b.min[a] - o[a]) * i;
        let tb = (b.max[a] - o[a]) * i;
        let (near, far) = if ta <= tb { (ta, tb) } else { (tb, ta) };
        t0 = t0.max(near);
        t1 = t1.min(far * SLAB_SLACK);
        if t0 > t1 {
            return None;
        }
    }
    Some(t0)
}

/// Möller–Trumbore; `tri` is (vertex 0, edge 1, edge 2). Distance along `dir`.
#[inline]
fn intersect(tri: &[DVec3; 3], o: DVec3, dir: DVec3, eps: f64) -> Option<f64> {
    let [v0, e1, e2] = *tri;
    let p = dir.cross(e2);
    let det = e1.dot(p);
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let inv = 1.0 / det;
    let s = o - v0;
    let u = s.dot(p) * inv;
    if u < -eps || u > 1.0 + eps {
        return None;
    }
    let q = s.cross(e1);
    let v = dir.dot(q) * inv;
    if v < -eps || u + v > 1.0 + eps {
        return None;
    }
    Some(e2.dot(q) * inv)
}

/// Builds the subtree over `idx` (whose first element is triangle slot
/// `base` of the final order) and returns its nodes, root first.
fn build_rec(idx: &mut [u32], base: usize, boxes: &[Aabb], cent: &[DVec3]) -> Vec<Node> {
    let bounds = idx
        .iter()
        .fold(Aabb::EMPTY, |b, &i| b.union(boxes[i as usize]));
    let leaf = |idx: &[u32]| {
        vec![Node {
            bounds,
            a: base as u32,
            count: idx.len() as u32,
        }]
    };
    if idx.len() <= LEAF_MAX {
        return leaf(idx);
    }
    let cbounds = idx
        .iter()
        .fold(Aabb::EMPTY, |b, &i| b.grow(cent[i as usize]));
    let extent = cbounds.max - cbounds.min;
    let mut best: Option<(f64, usize, f64)> = None; // cost, axis, split position
    for axis in 0..3 {
        let lo = cbounds.min[axis];
        let ext = extent[axis];
        if ext.is_nan() || ext <= 0.0 {
            continue;
        }
        let mut bin_box = [Aabb::EMPTY; BINS];
        let mut bin_n = [0usize; BINS];
        let scale = BINS as f64 / ext;
        for &i in idx.iter() {
            let b = (((cent[i as usize][axis] - lo) * scale) as usize).min(BINS - 1);
            bin_box[b] = bin_box[b].union(boxes[i as usize]);
            bin_n[b] += 1;
        }
        // Sweep from the right, then from the left.
        let mut right_area = [0.0; BINS];
        let mut right_n = [0usize; BINS];
        let (mut acc, mut n) = (Aabb::EMPTY, 0);
        for b in (1..BINS).rev() {
            acc = acc.union(bin_box[b]);
            n += bin_n[b];
            right_area[b] = acc.half_area();
            right_n[b] = n;
        }
        let (mut acc, mut n) = (Aabb::EMPTY, 0);
        for b in 0..BINS - 1 {
            acc = acc.union(bin_box[b]);
            n += bin_n[b];
            if n == 0 || right_n[b + 1] == 0 {
                continue;
            }
            let cost = acc.half_area() * n as f64 + right_area[b + 1] * right_n[b + 1] as f64;
            if best.is_none_or(|(c, _, _)| cost < c) {
                best = Some((cost, axis, lo + (b + 1) as f64 / scale));
            }
        }
    }
    let leaf_cost = idx.len() as f64;
    let Some((cost, axis, split)) = best else {
        // All centroids coincide: split in the middle of the list.
        return split_at(idx, idx.len() / 2, base, bounds, boxes, cent);
    };
    let sah = TRAVERSAL_COST + cost / bounds.half_area().max(f64::MIN_POSITIVE);
    if idx.len() <= LEAF_MAX * 2 && sah >= leaf_cost {
        return leaf(idx);
    }
    // Partition in place by the chosen plane.
    let mut i = 0;
    let mut j = idx.len();
    while i < j {
        if cent[idx[i] as usize][axis] < split {
            i += 1;
        } else {
            j -= 1;
            idx.swap(i, j);
        }
    }
    let mid = if i == 0 || i == idx.len() {
        idx.len() / 2
    } else {
        i
    };
    split_at(idx, mid, base, bounds, boxes, cent)
}

fn split_at(
    idx: &mut [u32],
    mid: usize,
    base: usize,
    bounds: Aabb,
    boxes: &[Aabb],
    cent: &[DVec3],
) -> Vec<Node> {
    let n = idx.len();
    let (l, r) = idx.split_at_mut(mid);
    let (left, right) = if n > PARALLEL_MIN {
        rayon::join(
            || build_rec(l, base, boxes, cent),
            || build_rec(r, base + mid, boxes, cent),
        )
    } else {
        (
            build_rec(l, base, boxes, cent),
            build_rec(r, base + mid, boxes, cent),
        )
    };
    let mut nodes = Vec::with_capacity(1 + left.len() + right.len());
    nodes.push(Node {
        bounds,
        a: 1 + left.len() as u32,
        count: 0,
    });
    nodes.extend(left);
    nodes.extend(right);
    nodes
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(n: usize) -> Mesh {
        // A flat n×n grid of unit squares in z = 0.
        let mut m = Mesh::default();
        for j in 0..=n {
            for i in 0..=n {
                m.positions.push(DVec3::new(i as f64, j as f64, 0.0));
            }
        }
        let id = |i: usize, j: usize| (j * (n + 1) + i) as u32;
        for j in 0..n {
            for i in 0..n {
                m.triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                m.triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        m
    }

    #[test]
    fn rays_hit_the_triangle_below_them() {
        let m = grid(40);
        let bvh = Bvh::build(&m);
        assert!(bvh.depth() < 40);
        for k in 0..500 {
            let x = (k as f64 * 0.618_033_988_7).fract() * 40.0;
            let y = (k as f64 * 0.414_213_562_3).fract() * 40.0;
            let o = DVec3::new(x, y, 5.0);
            let hit = bvh
                .closest_hit(o, -DVec3::Z, 0.0, f64::INFINITY, |_| false)
                .expect("hit");
            assert!((hit.t - 5.0).abs() < 1e-12);
            // Brute force agrees on which triangle (up to shared edges).
            let [a, b, c] = m.triangle(hit.triangle as usize);
            let lo = a.min(b).min(c);
            let hi = a.max(b).max(c);
            assert!(x >= lo.x - 1e-9 && x <= hi.x + 1e-9 && y >= lo.y - 1e-9 && y <= hi.y + 1e-9);
            // Skipping that triangle can only find a neighbour at the same
            // distance (on a shared edge) or nothing.
            if let Some(h2) =
                bvh.closest_hit(o, -DVec3::Z, 0.0, f64::INFINITY, |t| t == hit.triangle)
            {
                assert!((h2.t - 5.0).abs() < 1e-12);
            }
        }
        assert!(
            bvh.closest_hit(
                DVec3::new(50.0, 1.0, 1.0),
                -DVec3::Z,
                0.0,
                f64::INFINITY,
                |_| false
            )
            .is_none()
        );
    }

    #[test]
    fn overlap_query_matches_brute_force() {
        let m = grid(20);
        let bvh = Bvh::build(&m);
        let q = Aabb {
            min: DVec3::new(3.2, 4.5, -1.0),
            max: DVec3::new(7.9, 5.1, 1.0),
        };
        let mut found = Vec::new();
        bvh.for_each_overlap(&q, |t| found.push(t));
        found.sort();
        let brute: Vec<u32> = (0..m.triangles.len() as u32)
            .filter(|&t| Aabb::of_triangle(&m.triangle(t as usize)).overlaps(&q))
            .collect();
        assert_eq!(found, brute);
    }
}
