//! Indexed triangle meshes: the mesh type, tessellation of the shell, the
//! mesher, spatial queries (BVH, exact intersection tests) and file I/O.

pub mod beads;
pub mod build;
pub mod bvh;
mod columella;
mod corners;
mod fan;
pub mod fuse;
pub mod intersect;
pub mod io;
mod lip;
mod lip_dome;
pub use lip::{APEX_DOME_RINGS, BEAD_POINTS as LIP_BEAD_POINTS};
pub use lip_dome::LIP_DOME_RINGS;
mod pieces;
pub mod repair;
mod strips;
pub mod tessellate;
mod whorls;
pub mod written;

use glam::DVec3;
use rayon::prelude::*;

/// Indexed triangle mesh in millimetres. Triangles are counter-clockwise seen
/// from outside (outward normals by the right-hand rule).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Mesh {
    pub positions: Vec<DVec3>,
    pub triangles: Vec<[u32; 3]>,
    /// Optional channels the writers read; each, when present, has one entry
    /// per vertex (or per corner, or per triangle, as its docs say).
    pub attributes: Attributes,
}

/// Which sheet of the printed solid a vertex lies on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Sheet {
    /// The outer surface (with relief): parameters (s, θ).
    Outer,
    /// The inner wall, offset from the base surface: parameters (s, θ).
    Inner,
    /// The straight chord closing an open aperture on the outer loop:
    /// parameters (λ, θ), λ ∈ [0, 1] from the aperture's s-end to its s-start.
    OuterChord,
    /// The chord's offset on the inner loop: (λ, θ) along the same chord.
    InnerChord,
    /// The middle of the round join at a reflex corner of the inner loop:
    /// (s of the corner, θ).
    InnerJoint,
    /// The centre of the cap closing the outer wall at the apex: (s, θ) of
    /// the cap's row (s the middle of the aperture's range).
    ApexCap,
    /// A ring of the apex cap's dome, between the first loop and the cap's
    /// centre: (s of its column, θ of the apex).
    ApexDome,
    /// The centre of the cap closing the cavity where it starts.
    InnerCap,
    /// The centre of the cap closing the lip of a shell with no cavity.
    LipCap,
    /// A ring of that cap, between the last loop and its centre: (s or λ
    /// of its column, θ of the lip).
    LipDome,
    /// The lip's bead across its band (a shell with a cavity): (s or λ of its
    /// column, θ of the lip).
    LipBead,
    /// The centre of a cap across a section where the shell was cut into
    /// pieces for fusion (the union removes these caps).
    Cut,
    /// A vertex made by an operation after meshing (fusion); its
    /// parameters are interpolated from the vertices it was made between.
    Derived,
}

impl Sheet {
    /// The inner wall and what closes it: the sheets that bound the cavity.
    pub fn bounds_cavity(self) -> bool {
        matches!(
            self,
            Sheet::Inner | Sheet::InnerChord | Sheet::InnerJoint | Sheet::InnerCap
        )
    }
}

/// One vertex as the rows produce it: position (model mm, before
/// placement), exact outward normal (zero where there is none) and its
/// place on the body.
#[derive(Debug, Clone, Copy)]
pub struct RowVertex {
    pub p: DVec3,
    pub n: DVec3,
    pub param: VertexParam,
}

/// A vertex's place on the solid: its sheet and its parameters there.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VertexParam {
    pub sheet: Sheet,
    /// s (or λ on a chord).
    pub s: f64,
    pub theta: f64,
}

/// Per-vertex, per-corner and per-triangle channels of a mesh.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Attributes {
    /// Per vertex: where on the analytic solid the vertex lies.
    pub params: Option<Vec<VertexParam>>,
    /// Per vertex: the exact outward unit normal (zero where undefined).
    pub normals: Option<Vec<DVec3>>,
    /// Per vertex: sRGB colour.
    pub colours: Option<Vec<[u8; 3]>>,
    /// Per corner: texture coordinates, three per triangle in triangle order.
    pub uvs: Option<Vec<[f32; 2]>>,
    /// Per triangle: a material or filament index.
    pub materials: Option<Vec<u32>>,
}

/// Edge-based topology of a mesh.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Topology {
    pub vertices_used: usize,
    pub edges: usize,
    pub faces: usize,
    /// Edges used by exactly one triangle.
    pub boundary_edges: usize,
    /// Edges used by three or more triangles.
    pub nonmanifold_edges: usize,
    /// Two-triangle edges traversed in the same direction by both triangles.
    pub misoriented_edges: usize,
    /// Connected components (by shared edges).
    pub components: usize,
}

impl Topology {
    /// Closed, 2-manifold, consistently oriented.
    pub fn is_closed_oriented(&self) -> bool {
        self.boundary_edges == 0 && self.nonmanifold_edges == 0 && self.misoriented_edges == 0
    }

    /// V − E + F over the used vertices.
    pub fn euler_characteristic(&self) -> i64 {
        self.vertices_used as i64 - self.edges as i64 + self.faces as i64
    }
}

impl Mesh {
    /// A mesh with no attribute channels.
    pub fn new(positions: Vec<DVec3>, triangles: Vec<[u32; 3]>) -> Mesh {
        Mesh {
            positions,
            triangles,
            attributes: Attributes::default(),
        }
    }

    pub fn triangle(&self, t: usize) -> [DVec3; 3] {
        let [a, b, c] = self.triangles[t];
        [
            self.positions[a as usize],
            self.positions[b as usize],
            self.positions[c as usize],
        ]
    }

    /// Signed enclosed volume (divergence theorem); positive for outward normals.
    pub fn signed_volume(&self) -> f64 {
        self.triangles
            .par_iter()
            .map(|&[a, b, c]| {
                let (a, b, c) = (
                    self.positions[a as usize],
                    self.positions[b as usize],
                    self.positions[c as usize],
                );
                a.dot(b.cross(c)) / 6.0
            })
            .sum()
    }

    pub fn area(&self) -> f64 {
        self.triangles
            .par_iter()
            .map(|&[a, b, c]| {
                let (a, b, c) = (
                    self.positions[a as usize],
                    self.positions[b as usize],
                    self.positions[c as usize],
                );
                0.5 * (b - a).cross(c - a).length()
            })
            .sum()
    }

    /// Axis-aligned bounds (min, max); `None` for an empty mesh.
    pub fn bounds(&self) -> Option<(DVec3, DVec3)> {
        let first = *self.positions.first()?;
        Some(
            self.positions
                .iter()
                .fold((first, first), |(lo, hi), &p| (lo.min(p), hi.max(p))),
        )
    }

    /// The mesh of `triangles` (indices into this mesh) with only the vertices
    /// they use, and those vertices' attributes.
    pub fn sub_mesh(&self, mut triangles: Vec<[u32; 3]>) -> Mesh {
        let mut map = vec![u32::MAX; self.positions.len()];
        for t in &triangles {
            for &v in t {
                map[v as usize] = 0;
            }
        }
        let mut next = 0u32;
        let mut kept = Vec::with_capacity(self.positions.len());
        for (k, slot) in map.iter_mut().enumerate() {
            if *slot == 0 {
                *slot = next;
                next += 1;
                kept.push(k);
            }
        }
        fn pick<T: Copy>(v: &[T], kept: &[usize]) -> Vec<T> {
            kept.iter().map(|&k| v[k]).collect()
        }
        triangles
            .par_iter_mut()
            .for_each(|t| *t = t.map(|v| map[v as usize]));
        let mut mesh = Mesh::new(pick(&self.positions, &kept), triangles);
        let (a, b) = (&self.attributes, &mut mesh.attributes);
        b.normals = a.normals.as_deref().map(|v| pick(v, &kept));
        b.params = a.params.as_deref().map(|v| pick(v, &kept));
        b.colours = a.colours.as_deref().map(|v| pick(v, &kept));
        mesh
    }

    /// Appends a vertex at `p` with vertex `v`'s per-vertex attributes.
    pub fn push_copy(&mut self, v: u32, p: DVec3) {
        self.positions.push(p);
        let a = &mut self.attributes;
        let v = v as usize;
        if let Some(n) = a.normals.as_mut() {
            n.push(n[v]);
        }
        if let Some(q) = a.params.as_mut() {
            q.push(q[v]);
        }
        if let Some(c) = a.colours.as_mut() {
            c.push(c[v]);
        }
    }

    /// Reverses every triangle (turns the mesh inside out).
    pub fn flip(&mut self) {
        for t in &mut self.triangles {
            t.swap(1, 2);
        }
        if let Some(uv) = &mut self.attributes.uvs {
            for corners in uv.chunks_exact_mut(3) {
                corners.swap(1, 2);
            }
        }
    }

    /// Appends another mesh's vertices and triangles. A channel survives
    /// only when both meshes have it.
    pub fn append(&mut self, other: &Mesh) {
        let base = self.positions.len() as u32;
        self.positions.extend_from_slice(&other.positions);
        self.triangles.extend(
            other
                .triangles
                .iter()
                .map(|t| [t[0] + base, t[1] + base, t[2] + base]),
        );
        fn join<T: Clone>(a: &mut Option<Vec<T>>, b: &Option<Vec<T>>) {
            match (a.as_mut(), b) {
                (Some(a), Some(b)) => a.extend_from_slice(b),
                _ => *a = None,
            }
        }
        let (a, b) = (&mut self.attributes, &other.attributes);
        join(&mut a.params, &b.params);
        join(&mut a.normals, &b.normals);
        join(&mut a.colours, &b.colours);
        join(&mut a.uvs, &b.uvs);
        join(&mut a.materials, &b.materials);
    }

    /// Every half-edge as (lower vertex, higher vertex, whether it runs
    /// low → high, face), sorted: the two sides of an edge end up adjacent,
    /// so edge checks run in O(n log n) with no hash map, even for meshes of
    /// millions of triangles.
    pub fn sorted_half_edges(&self) -> Vec<(u32, u32, bool, u32)> {
        let mut half: Vec<(u32, u32, bool, u32)> = self
            .triangles
            .par_iter()
            .enumerate()
            .flat_map_iter(|(f, t)| {
                (0..3).map(move |k| {
                    let (a, b) = (t[k], t[(k + 1) % 3]);
                    (a.min(b), a.max(b), a < b, f as u32)
                })
            })
            .collect();
        half.par_sort_unstable();
        half
    }

    /// Edge topology by vertex index (see [`Mesh::sorted_half_edges`]).
    pub fn topology(&self) -> Topology {
        let half = self.sorted_half_edges();

        let mut dsu = Dsu::new(self.triangles.len());
        let (mut edges, mut boundary, mut nonmanifold, mut misoriented) = (0, 0, 0, 0);
        let mut i = 0;
        while i < half.len() {
            let mut j = i + 1;
            while j < half.len() && half[j].0 == half[i].0 && half[j].1 == half[i].1 {
                j += 1;
            }
            edges += 1;
            match j - i {
                1 => boundary += 1,
                2 => {
                    if half[i].2 == half[i + 1].2 {
                        misoriented += 1;
                    }
                }
                _ => nonmanifold += 1,
            }
            for k in i + 1..j {
                dsu.union(half[i].3 as usize, half[k].3 as usize);
            }
            i = j;
        }

        let mut used = vec![false; self.positions.len()];
        for t in &self.triangles {
            for &v in t {
                used[v as usize] = true;
            }
        }
        let components = (0..self.triangles.len())
            .filter(|&f| dsu.find(f) == f)
            .count();
        Topology {
            vertices_used: used.iter().filter(|&&u| u).count(),
            edges,
            faces: self.triangles.len(),
            boundary_edges: boundary,
            nonmanifold_edges: nonmanifold,
            misoriented_edges: misoriented,
            components,
        }
    }
}

/// Union–find over face indices (path halving, union by size).
struct Dsu {
    parent: Vec<usize>,
    size: Vec<usize>,
}

impl Dsu {
    fn new(n: usize) -> Self {
        Dsu {
            parent: (0..n).collect(),
            size: vec![1; n],
        }
    }
    fn find(&mut self, mut x: usize) -> usize {
        while self.parent[x] != x {
            self.parent[x] = self.parent[self.parent[x]];
            x = self.parent[x];
        }
        x
    }
    fn union(&mut self, a: usize, b: usize) {
        let (mut a, mut b) = (self.find(a), self.find(b));
        if a == b {
            return;
        }
        if self.size[a] < self.size[b] {
            std::mem::swap(&mut a, &mut b);
        }
        self.parent[b] = a;
        self.size[a] += self.size[b];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tetra() -> Mesh {
        Mesh::new(
            vec![DVec3::ZERO, DVec3::X, DVec3::Y, DVec3::Z],
            vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]],
        )
    }

    #[test]
    fn tetrahedron_is_closed_with_volume_one_sixth() {
        let m = tetra();
        let t = m.topology();
        assert!(t.is_closed_oriented(), "{t:?}");
        assert_eq!(t.euler_characteristic(), 2);
        assert_eq!(t.components, 1);
        assert!((m.signed_volume() - 1.0 / 6.0).abs() < 1e-15);
    }

    #[test]
    fn flipped_face_and_hole_are_found() {
        let mut m = tetra();
        m.triangles[1].swap(1, 2);
        let t = m.topology();
        assert_eq!(t.misoriented_edges, 3);
        m.triangles.pop();
        let t = m.topology();
        assert_eq!(t.boundary_edges, 3);
    }
}
