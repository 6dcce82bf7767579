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
/// Leaf boxes cached by the self-overlap traversal (leaves hold at most
/// `2 * LEAF_MAX`; larger ones, from coincident centroids, take the slow path).
const LEAF_BOXES: usize = 2 * LEAF_MAX;
/// Nodes with at most this many triangles split at the spatial median.
const SAH_MIN: usize = 2048;
/// SAH bins per axis.
const BINS: usize = 16;
/// Subtrees with more triangles than this are built in parallel.
const PARALLEL_MIN: usize = 32 * 1024;
/// Barycentric slack of closest-hit rays, so a ray through a shared edge or
/// vertex cannot slip between the triangles by rounding.
const EDGE_EPS: f64 = 1e-9;
/// Tree levels of the self-overlap traversal that fork parallel tasks.
const PARALLEL_DEPTH: u32 = 10;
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
        let mut prims: Vec<Prim> = (0..n)
            .into_par_iter()
            .map(|t| {
                let b = Aabb::of_triangle(&mesh.triangle(t));
                Prim {
                    bounds: b,
                    centroid: (b.min + b.max) * 0.5,
                    id: t as u32,
                }
            })
            .collect();
        let nodes = if n == 0 {
            vec![Node {
                bounds: Aabb::EMPTY,
                a: 0,
                count: 0,
            }]
        } else {
            let (bounds, cbounds) = bounds_of(&prims);
            build_rec(&mut prims, 0, bounds, cbounds)
        };
        let order: Vec<u32> = prims.par_iter().map(|p| p.id).collect();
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
        let mut stack = Stack::new();
        let mut node = 0usize;
        slab(&self.nodes[0].bounds, origin, inv, t_min, t_best)?;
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
                let tl = slab(&self.nodes[l].bounds, origin, inv, t_min, t_best);
                let tr = slab(&self.nodes[r].bounds, origin, inv, t_min, t_best);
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
                if slab(&self.nodes[cand].bounds, origin, inv, t_min, t_best).is_some() {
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
            if slab(&nd.bounds, origin, inv, 0.0, f64::INFINITY).is_none() {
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
        let mut stack = Stack::new();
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

    /// Every pair of distinct triangles whose boxes overlap, once each, as
    /// (smaller id, larger id), kept when `test` says so. Traverses the
    /// tree against itself (in parallel near the root).
    pub fn overlapping_pairs(&self, test: &(dyn Fn(u32, u32) -> bool + Sync)) -> Vec<(u32, u32)> {
        if self.is_empty() {
            return Vec::new();
        }
        self.self_par(0, 0, test)
    }

    #[inline]
    fn slot_box(&self, k: usize) -> Aabb {
        let [a, e1, e2] = self.tri[k];
        Aabb::of_triangle(&[a, a + e1, a + e2])
    }

    #[inline]
    fn emit(
        &self,
        k: usize,
        l: usize,
        test: &(dyn Fn(u32, u32) -> bool + Sync),
        out: &mut Vec<(u32, u32)>,
    ) {
        if self.slot_box(k).overlaps(&self.slot_box(l)) {
            let (i, j) = (self.order[k], self.order[l]);
            let (i, j) = (i.min(j), i.max(j));
            if test(i, j) {
                out.push((i, j));
            }
        }
    }

    fn self_par(
        &self,
        a: usize,
        depth: u32,
        test: &(dyn Fn(u32, u32) -> bool + Sync),
    ) -> Vec<(u32, u32)> {
        let nd = &self.nodes[a];
        if depth >= PARALLEL_DEPTH || nd.count > 0 {
            let mut out = Vec::new();
            self.self_seq(a, test, &mut out);
            return out;
        }
        let (l, r) = (a + 1, a + nd.a as usize);
        let ((mut x, y), z) = rayon::join(
            || {
                rayon::join(
                    || self.self_par(l, depth + 1, test),
                    || self.self_par(r, depth + 1, test),
                )
            },
            || self.cross_par(l, r, depth + 1, test),
        );
        x.extend(y);
        x.extend(z);
        x
    }

    fn self_seq(
        &self,
        a: usize,
        test: &(dyn Fn(u32, u32) -> bool + Sync),
        out: &mut Vec<(u32, u32)>,
    ) {
        let nd = &self.nodes[a];
        if nd.count > 0 {
            let first = nd.a as usize;
            let end = first + nd.count as usize;
            for k in first..end {
                for l in k + 1..end {
                    self.emit(k, l, test, out);
                }
            }
            return;
        }
        let (l, r) = (a + 1, a + nd.a as usize);
        self.self_seq(l, test, out);
        self.self_seq(r, test, out);
        self.cross_seq(l, r, test, out);
    }

    /// Which node of an overlapping pair to open: the inner one with the
    /// larger box.
    fn open_second(&self, a: usize, b: usize) -> bool {
        let (na, nb) = (&self.nodes[a], &self.nodes[b]);
        na.count > 0 || (nb.count == 0 && nb.bounds.half_area() > na.bounds.half_area())
    }

    fn cross_par(
        &self,
        a: usize,
        b: usize,
        depth: u32,
        test: &(dyn Fn(u32, u32) -> bool + Sync),
    ) -> Vec<(u32, u32)> {
        let (na, nb) = (&self.nodes[a], &self.nodes[b]);
        if depth >= PARALLEL_DEPTH || (na.count > 0 && nb.count > 0) {
            let mut out = Vec::new();
            self.cross_seq(a, b, test, &mut out);
            return out;
        }
        if !na.bounds.overlaps(&nb.bounds) {
            return Vec::new();
        }
        let (mut x, y) = if self.open_second(a, b) {
            let (l, r) = (b + 1, b + nb.a as usize);
            rayon::join(
                || self.cross_par(a, l, depth + 1, test),
                || self.cross_par(a, r, depth + 1, test),
            )
        } else {
            let (l, r) = (a + 1, a + na.a as usize);
            rayon::join(
                || self.cross_par(l, b, depth + 1, test),
                || self.cross_par(r, b, depth + 1, test),
            )
        };
        x.extend(y);
        x
    }

    fn cross_seq(
        &self,
        a: usize,
        b: usize,
        test: &(dyn Fn(u32, u32) -> bool + Sync),
        out: &mut Vec<(u32, u32)>,
    ) {
        let (na, nb) = (&self.nodes[a], &self.nodes[b]);
        if !na.bounds.overlaps(&nb.bounds) {
            return;
        }
        if na.count > 0 && nb.count > 0 {
            let (fa, fb) = (na.a as usize, nb.a as usize);
            let nb_count = nb.count as usize;
            if nb_count > LEAF_BOXES {
                for k in fa..fa + na.count as usize {
                    for l in fb..fb + nb_count {
                        self.emit(k, l, test, out);
                    }
                }
                return;
            }
            // Boxes of the second leaf once; each of the first tested
            // against the second leaf's box before its triangles.
            let mut boxes = [Aabb::EMPTY; LEAF_BOXES];
            for (i, b) in boxes.iter_mut().take(nb_count).enumerate() {
                *b = self.slot_box(fb + i);
            }
            for k in fa..fa + na.count as usize {
                let kb = self.slot_box(k);
                if !kb.overlaps(&nb.bounds) {
                    continue;
                }
                for (i, lb) in boxes.iter().take(nb_count).enumerate() {
                    if kb.overlaps(lb) {
                        let (x, y) = (self.order[k], self.order[fb + i]);
                        let (x, y) = (x.min(y), x.max(y));
                        if test(x, y) {
                            out.push((x, y));
                        }
                    }
                }
            }
        } else if self.open_second(a, b) {
            self.cross_seq(a, b + 1, test, out);
            self.cross_seq(a, b + nb.a as usize, test, out);
        } else {
            self.cross_seq(a + 1, b, test, out);
            self.cross_seq(a + na.a as usize, b, test, out);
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

/// Traversal stack: 64 entries inline, more on the heap (deep trees only).
struct Stack {
    inline: [u32; 64],
    len: usize,
    spill: Vec<u32>,
}

impl Stack {
    #[inline]
    fn new() -> Stack {
        Stack {
            inline: [0; 64],
            len: 0,
            spill: Vec::new(),
        }
    }
    #[inline]
    fn push(&mut self, x: u32) {
        if self.len < self.inline.len() {
            self.inline[self.len] = x;
            self.len += 1;
        } else {
            self.spill.push(x);
        }
    }
    #[inline]
    fn pop(&mut self) -> Option<u32> {
        if let Some(x) = self.spill.pop() {
            return Some(x);
        }
        if self.len == 0 {
            return None;
        }
        self.len -= 1;
        Some(self.inline[self.len])
    }
}

/// 1/dir, with a zero component (either sign) mapped to +1e300: a ray
/// lying in a slab's plane then gets the interval (−huge, +huge) when its
/// origin is inside the slab and none when outside, never NaN from 0·∞.
fn safe_inverse(dir: DVec3) -> DVec3 {
    let inv = |d: f64| if d == 0.0 { 1e300 } else { 1.0 / d };
    DVec3::new(inv(dir.x), inv(dir.y), inv(dir.z))
}

/// Rounding allowance of the slab test (PBRT's 1 + 2γ₃), so a ray grazing
/// a box corner is not lost.
const SLAB_SLACK: f64 = 1.0 + 2.0 * (3.0 * f64::EPSILON / 2.0) / (1.0 - 3.0 * f64::EPSILON / 2.0);

/// Entry distance of the ray into the closed box, if its stretch inside
/// overlaps `[t_min, t_max]`.
#[inline]
fn slab(b: &Aabb, o: DVec3, inv: DVec3, t_min: f64, t_max: f64) -> Option<f64> {
    let ta = (b.min - o) * inv;
    let tb = (b.max - o) * inv;
    let near = ta.min(tb);
    let far = ta.max(tb);
    let t0 = near.x.max(near.y).max(near.z).max(t_min);
    let t1 = (far.x.min(far.y).min(far.z) * SLAB_SLACK).min(t_max);
    (t0 <= t1).then_some(t0)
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

/// A triangle during the build, kept contiguous so partitioning streams.
#[derive(Clone, Copy)]
struct Prim {
    bounds: Aabb,
    centroid: DVec3,
    id: u32,
}

/// Box of the primitives and box of their centroids.
fn bounds_of(prims: &[Prim]) -> (Aabb, Aabb) {
    use rayon::prelude::*;
    let fold = |(b, c): (Aabb, Aabb), p: &Prim| (b.union(p.bounds), c.grow(p.centroid));
    let merge = |x: (Aabb, Aabb), y: (Aabb, Aabb)| (x.0.union(y.0), x.1.union(y.1));
    if prims.len() > PARALLEL_MIN {
        prims
            .par_chunks(PARALLEL_MIN / 4)
            .map(|c| c.iter().fold((Aabb::EMPTY, Aabb::EMPTY), fold))
            .reduce(|| (Aabb::EMPTY, Aabb::EMPTY), merge)
    } else {
        prims.iter().fold((Aabb::EMPTY, Aabb::EMPTY), fold)
    }
}

/// Per axis and bin: primitive box, centroid box, count.
#[derive(Clone, Copy)]
struct Bins {
    b: [[Aabb; BINS]; 3],
    c: [[Aabb; BINS]; 3],
    n: [[u32; BINS]; 3],
}

impl Bins {
    fn empty() -> Bins {
        Bins {
            b: [[Aabb::EMPTY; BINS]; 3],
            c: [[Aabb::EMPTY; BINS]; 3],
            n: [[0; BINS]; 3],
        }
    }
    fn merge(mut self, o: &Bins) -> Bins {
        for a in 0..3 {
            for k in 0..BINS {
                self.b[a][k] = self.b[a][k].union(o.b[a][k]);
                self.c[a][k] = self.c[a][k].union(o.c[a][k]);
                self.n[a][k] += o.n[a][k];
            }
        }
        self
    }
}

/// Bin of a centroid along each axis (the same formula bins and partitions).
#[inline]
fn bin_of(c: DVec3, lo: DVec3, scale: DVec3) -> [usize; 3] {
    let f = (c - lo) * scale;
    [
        (f.x.max(0.0) as usize).min(BINS - 1),
        (f.y.max(0.0) as usize).min(BINS - 1),
        (f.z.max(0.0) as usize).min(BINS - 1),
    ]
}

fn fill_bins(prims: &[Prim], lo: DVec3, scale: DVec3) -> Bins {
    let mut bins = Bins::empty();
    for p in prims {
        let k = bin_of(p.centroid, lo, scale);
        for (a, &ka) in k.iter().enumerate() {
            bins.b[a][ka] = bins.b[a][ka].union(p.bounds);
            bins.c[a][ka] = bins.c[a][ka].grow(p.centroid);
            bins.n[a][ka] += 1;
        }
    }
    bins
}

/// How to split a node: a leaf, or at `mid` with the children's boxes.
enum Split {
    Leaf,
    At(usize, (Aabb, Aabb), (Aabb, Aabb)),
}

/// Chooses the binned-SAH split and partitions `prims` for it.
fn split(prims: &mut [Prim], bounds: Aabb, cbounds: Aabb) -> Split {
    use rayon::prelude::*;
    let n = prims.len();
    if n <= LEAF_MAX {
        return Split::Leaf;
    }
    let extent = cbounds.max - cbounds.min;
    if n <= SAH_MIN {
        return midpoint_split(prims, cbounds, extent);
    }
    let scale = DVec3::new(
        if extent.x > 0.0 {
            BINS as f64 / extent.x
        } else {
            0.0
        },
        if extent.y > 0.0 {
            BINS as f64 / extent.y
        } else {
            0.0
        },
        if extent.z > 0.0 {
            BINS as f64 / extent.z
        } else {
            0.0
        },
    );
    let bins = if n > PARALLEL_MIN {
        prims
            .par_chunks(PARALLEL_MIN / 4)
            .map(|c| fill_bins(c, cbounds.min, scale))
            .reduce(Bins::empty, |a, b| a.merge(&b))
    } else {
        fill_bins(prims, cbounds.min, scale)
    };
    // Best split: (cost, axis, first bin of the right side, left and right boxes).
    let mut best: Option<(f64, usize, usize, [Aabb; 4])> = None;
    for axis in 0..3 {
        if scale[axis] == 0.0 {
            continue;
        }
        let mut right = [(Aabb::EMPTY, Aabb::EMPTY, 0u32); BINS];
        let mut acc = (Aabb::EMPTY, Aabb::EMPTY, 0u32);
        for k in (1..BINS).rev() {
            acc = (
                acc.0.union(bins.b[axis][k]),
                acc.1.union(bins.c[axis][k]),
                acc.2 + bins.n[axis][k],
            );
            right[k] = acc;
        }
        let mut left = (Aabb::EMPTY, Aabb::EMPTY, 0u32);
        for k in 0..BINS - 1 {
            left = (
                left.0.union(bins.b[axis][k]),
                left.1.union(bins.c[axis][k]),
                left.2 + bins.n[axis][k],
            );
            let r = right[k + 1];
            if left.2 == 0 || r.2 == 0 {
                continue;
            }
            let cost = left.0.half_area() * left.2 as f64 + r.0.half_area() * r.2 as f64;
            if best.as_ref().is_none_or(|b| cost < b.0) {
                best = Some((cost, axis, k + 1, [left.0, left.1, r.0, r.1]));
            }
        }
    }
    let Some((cost, axis, split, boxes)) = best else {
        // All centroids in one bin (coincident): halve the list.
        let mid = n / 2;
        let (l, r) = prims.split_at(mid);
        return Split::At(mid, bounds_of(l), bounds_of(r));
    };
    let sah = TRAVERSAL_COST + cost / bounds.half_area().max(f64::MIN_POSITIVE);
    if n <= LEAF_MAX * 2 && sah >= n as f64 {
        return Split::Leaf;
    }
    // Partition by the same bin formula, so the boxes above are exact.
    let goes_left = |p: &Prim| bin_of(p.centroid, cbounds.min, scale)[axis] < split;
    let mut i = 0;
    let mut j = n;
    while i < j {
        if goes_left(&prims[i]) {
            i += 1;
        } else {
            j -= 1;
            prims.swap(i, j);
        }
    }
    Split::At(i, (boxes[0], boxes[1]), (boxes[2], boxes[3]))
}

/// Spatial-median split on the longest centroid axis (small nodes, where
/// binning costs more than it saves).
fn midpoint_split(prims: &mut [Prim], cbounds: Aabb, extent: DVec3) -> Split {
    let n = prims.len();
    let axis = if extent.x >= extent.y && extent.x >= extent.z {
        0
    } else if extent.y >= extent.z {
        1
    } else {
        2
    };
    let mid_value = 0.5 * (cbounds.min[axis] + cbounds.max[axis]);
    let mut i = 0;
    let mut j = n;
    while i < j {
        if prims[i].centroid[axis] < mid_value {
            i += 1;
        } else {
            j -= 1;
            prims.swap(i, j);
        }
    }
    if i == 0 || i == n {
        i = n / 2;
    }
    let (l, r) = prims.split_at(i);
    Split::At(i, bounds_of(l), bounds_of(r))
}

fn leaf(bounds: Aabb, base: usize, n: usize) -> Node {
    Node {
        bounds,
        a: base as u32,
        count: n as u32,
    }
}

/// Builds the subtree over `prims` (whose first element is slot `base` of
/// the final order); returns its nodes, root first. Large subtrees build
/// their two halves in parallel, small ones in place in one vector.
fn build_rec(prims: &mut [Prim], base: usize, bounds: Aabb, cbounds: Aabb) -> Vec<Node> {
    let n = prims.len();
    if n <= PARALLEL_MIN {
        let mut out = Vec::with_capacity(2 * n / LEAF_MAX + 1);
        build_into(prims, base, bounds, cbounds, &mut out);
        return out;
    }
    match split(prims, bounds, cbounds) {
        Split::Leaf => vec![leaf(bounds, base, n)],
        Split::At(mid, lb, rb) => {
            let (l, r) = prims.split_at_mut(mid);
            let (left, right) = rayon::join(
                || build_rec(l, base, lb.0, lb.1),
                || build_rec(r, base + mid, rb.0, rb.1),
            );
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
    }
}

fn build_into(prims: &mut [Prim], base: usize, bounds: Aabb, cbounds: Aabb, out: &mut Vec<Node>) {
    let n = prims.len();
    match split(prims, bounds, cbounds) {
        Split::Leaf => out.push(leaf(bounds, base, n)),
        Split::At(mid, lb, rb) => {
            let me = out.len();
            out.push(Node {
                bounds,
                a: 0,
                count: 0,
            });
            let (l, r) = prims.split_at_mut(mid);
            build_into(l, base, lb.0, lb.1, out);
            out[me].a = (out.len() - me) as u32;
            build_into(r, base + mid, rb.0, rb.1, out);
        }
    }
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
    fn self_overlap_pairs_match_brute_force() {
        let mut m = grid(12);
        // A second, tilted grid crossing the first.
        let other = grid(6);
        let base = m.positions.len() as u32;
        m.positions.extend(
            other
                .positions
                .iter()
                .map(|p| DVec3::new(p.x + 2.5, p.z + 3.0, p.y - 3.0)),
        );
        m.triangles
            .extend(other.triangles.iter().map(|t| t.map(|v| v + base)));
        let bvh = Bvh::build(&m);
        let mut got = bvh.overlapping_pairs(&|_, _| true);
        got.sort();
        let boxes: Vec<Aabb> = (0..m.triangles.len())
            .map(|t| Aabb::of_triangle(&m.triangle(t)))
            .collect();
        let mut want = Vec::new();
        for i in 0..boxes.len() {
            for j in i + 1..boxes.len() {
                if boxes[i].overlaps(&boxes[j]) {
                    want.push((i as u32, j as u32));
                }
            }
        }
        assert_eq!(got, want);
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
