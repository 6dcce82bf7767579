//! Fusing the overlapping parts of a mesh into one solid: the union of
//! everything its closed parts enclose, as one closed 2-manifold whose
//! triangles do not cross.
//!
//! Each part (an edge-connected shell) must be a closed, outward 2-manifold
//! on its own; the parts are united by `boolmesh`, a pure-Rust port of
//! Manifold's robust boolean (the algorithm OpenSCAD and Blender use), two
//! at a time in a balanced tree so each level runs in parallel. No boolean
//! is written here.
//!
//! A part that crosses itself is not a valid operand (the boolean assumes
//! each input is the boundary of a solid); nor is an inward shell (a void
//! inside a part, which belongs to its enclosing part). Both are refused,
//! named, rather than fused into something wrong.

use crate::error::{Error, Result};
use crate::mesh::Mesh;
use crate::mesh::{Sheet, VertexParam};
use boolmesh::Data;
use boolmesh::prelude::{Manifold, OpType, compute_boolean};
use glam::DVec3;
use rayon::prelude::*;
use std::collections::HashMap;

/// Most triangles a mesh may have to be fused (the boolean holds several
/// copies of its input and output: about 1.1 KB a triangle at its peak,
/// 3 GB for 2.6 M).
pub const MAX_FUSE_TRIANGLES: usize = 4_000_000;

/// Points of the union closer than this share of the solid's size are
/// merged, by default (1e-6: 0.1 µm on a 100 mm shell; single precision
/// resolves about 0.005 µm there). [`unite_pieces`] takes another where a
/// union is made again.
pub const MERGE_REL: f64 = 1e-6;

/// The union and what it took.
#[derive(Debug, Clone)]
pub struct Fused {
    pub mesh: Mesh,
    /// Parts united.
    pub parts: usize,
    pub triangles_in: usize,
}

/// Unites the closed parts of `mesh` (see the module's notes). A mesh of
/// one part comes back as it is.
pub fn unite_parts(mesh: &Mesh) -> Result<Fused> {
    let triangles_in = mesh.triangles.len();
    if triangles_in == 0 {
        return Err(Error::spec("mesh", "has no triangles"));
    }
    if triangles_in > MAX_FUSE_TRIANGLES {
        return Err(Error::spec(
            "mesh",
            format!("{triangles_in} triangles: more than the {MAX_FUSE_TRIANGLES} fusion takes"),
        ));
    }
    let topo = mesh.topology();
    if !topo.is_closed_oriented() {
        return Err(Error::spec(
            "mesh",
            format!(
                "only closed, consistently oriented parts can be fused: {} open, {} non-manifold and {} misoriented edges",
                topo.boundary_edges, topo.nonmanifold_edges, topo.misoriented_edges
            ),
        ));
    }
    let parts = split_parts(mesh);
    for (k, p) in parts.iter().enumerate() {
        let v = p.signed_volume();
        if v.is_nan() || v <= 0.0 {
            return Err(Error::spec(
                "mesh",
                format!(
                    "part {} of {} encloses {v:.3} mm³: an inward shell (a void inside another part) or an empty one cannot be fused",
                    k + 1,
                    parts.len()
                ),
            ));
        }
    }
    let n = parts.len();
    if n == 1 {
        return Ok(Fused {
            mesh: Mesh::new(mesh.positions.clone(), mesh.triangles.clone()),
            parts: 1,
            triangles_in,
        });
    }
    let operands: Vec<Manifold> = parts
        .par_iter()
        .enumerate()
        .map(|(k, p)| operand(p).map_err(|e: String| part_error(k, n, &e)))
        .collect::<Result<_>>()?;
    let united = unite(operands)?;
    Ok(Fused {
        mesh: to_mesh(&united),
        parts: n,
        triangles_in,
    })
}

/// Unites the pieces a shell was cut into (each a closed, outward solid
/// that does not cross itself; neighbours share their cut's cap exactly).
/// Every vertex keeps its parameters and exact normal: a vertex of the
/// union at a piece's vertex's position is that vertex; a new one (where
/// whorls meet) is [`Sheet::Derived`], its (s, θ) interpolated by the
/// boolean from the triangle it was made on, its normal the area-weighted
/// one of its triangles. Edges shorter than `merge_rel` of the solid's
/// size are collapsed ([`MERGE_REL`] by default).
pub fn unite_pieces(pieces: &[Mesh], merge_rel: f64) -> Result<Mesh> {
    let n = pieces.len();
    let triangles_in: usize = pieces.iter().map(|p| p.triangles.len()).sum();
    if triangles_in > MAX_FUSE_TRIANGLES {
        return Err(Error::Geometry(format!(
            "fusion: {triangles_in} triangles, more than the {MAX_FUSE_TRIANGLES} it takes; coarsen the mesh (--tolerance)"
        )));
    }
    let mut known: HashMap<[u64; 3], (VertexParam, DVec3)> = HashMap::new();
    for p in pieces {
        let params = p.attributes.params.as_deref().unwrap_or(&[]);
        let normals = p.attributes.normals.as_deref().unwrap_or(&[]);
        for (k, q) in p.positions.iter().enumerate() {
            if let (Some(&par), Some(&nor)) = (params.get(k), normals.get(k)) {
                known.insert(key(*q), (par, nor));
            }
        }
    }
    let operands: Vec<Manifold<Carried>> = pieces
        .par_iter()
        .enumerate()
        .map(|(k, p)| {
            let pos: Vec<f64> = p.positions.iter().flat_map(|q| q.to_array()).collect();
            let idx: Vec<usize> = p
                .triangles
                .iter()
                .flat_map(|t| t.map(|v| v as usize))
                .collect();
            let params = p.attributes.params.as_deref().unwrap_or(&[]);
            let vals: Vec<Carried> = idx
                .iter()
                .map(|&v| params.get(v).map_or(Carried::default(), Carried::of))
                .collect();
            let mut m = Manifold::new_with_values(&pos, &idx, &vals).map_err(|e| {
                Error::Geometry(format!(
                    "fusion: piece {} of {n} is not a valid solid ({e})",
                    k + 1
                ))
            })?;
            // Edges shorter than this are collapsed by the boolean: where two
            // pieces' walls cross at a shallow angle (the strip where they
            // overlap) it makes points a few nanometres apart, which a file's
            // single-precision coordinates would merge into non-manifold
            // edges (measured: 48 on nautilus). Far below any tolerance.
            m.eps = m.eps.max(merge_rel * m.bb.scale());
            Ok(m)
        })
        .collect::<Result<_>>()?;
    let united = unite(operands)?;
    let mut mesh = to_mesh(&united);
    // A new vertex's parameters: the boolean's value at one of its
    // corners, one made on a face of a single sheet where there is one.
    let mut carried: Vec<Option<Carried>> = vec![None; mesh.positions.len()];
    for (h, v) in united.hs.iter().zip(&united.vals) {
        let slot = &mut carried[h.tail];
        if slot.is_none_or(|c| c.param().sheet == Sheet::Derived) {
            *slot = Some(*v);
        }
    }
    let (params, mut normals): (Vec<VertexParam>, Vec<DVec3>) = mesh
        .positions
        .iter()
        .zip(&carried)
        .map(|(p, c)| {
            known
                .get(&key(*p))
                .copied()
                .unwrap_or_else(|| (c.unwrap_or_default().param(), DVec3::ZERO))
        })
        .unzip();
    drop_flat_shells_and_voids(&mut mesh);
    fill_missing_normals(&mesh, &mut normals);
    mesh.attributes.params = Some(params);
    mesh.attributes.normals = Some(normals);
    Ok(mesh)
}

/// Drops the shells of no volume the boolean may leave where several
/// surfaces meet (a flat fold of a few triangles: no solid, but a second
/// shell to every check), and the inward shells: voids the pieces enclose
/// between them (left between whorls and the columella's core), which a
/// real shell has solid and a print would fill with trapped powder or
/// resin. The vertices stay, unused.
fn drop_flat_shells_and_voids(mesh: &mut Mesh) {
    let (count, label) = crate::check::watertight::vertex_shell_labels(mesh);
    if count < 2 {
        return;
    }
    let mut volume = vec![0.0; count];
    let mut area = vec![0.0; count];
    for (t, &l) in mesh.triangles.iter().zip(&label) {
        let [a, b, c] = t.map(|v| mesh.positions[v as usize]);
        volume[l as usize] += a.dot(b.cross(c)) / 6.0;
        area[l as usize] += 0.5 * (b - a).cross(c - a).length();
    }
    // Flat: thinner on average than a micrometre; a void: inward.
    let flat: Vec<bool> = volume
        .iter()
        .zip(&area)
        .map(|(v, a)| v.abs() < 1e-3 * a || *v < 0.0)
        .collect();
    let mut l = label.iter();
    mesh.triangles
        .retain(|_| !flat[*l.next().expect("one label per triangle") as usize]);
}

/// Vertices with no exact normal (new ones, cap centres) get the
/// area-weighted normal of their triangles.
fn fill_missing_normals(mesh: &Mesh, normals: &mut [DVec3]) {
    let missing: Vec<bool> = normals.iter().map(|n| *n == DVec3::ZERO).collect();
    let mut acc = vec![DVec3::ZERO; normals.len()];
    for t in &mesh.triangles {
        let [a, b, c] = t.map(|v| mesh.positions[v as usize]);
        let area = (b - a).cross(c - a);
        for &v in t {
            if missing[v as usize] {
                acc[v as usize] += area;
            }
        }
    }
    for ((n, a), m) in normals.iter_mut().zip(acc).zip(missing) {
        if m {
            *n = a.normalize_or_zero();
        }
    }
}

fn key(p: DVec3) -> [u64; 3] {
    p.to_array().map(f64::to_bits)
}

/// The smooth sheets a new vertex may lie on (a face of one of them has
/// all three corners on it): the boolean interpolates each one's weight.
const CARRIED_SHEETS: [Sheet; 4] = [
    Sheet::Outer,
    Sheet::Inner,
    Sheet::OuterChord,
    Sheet::InnerChord,
];

/// (s, θ) and the sheets' weights, carried through the boolean per corner
/// and interpolated on new vertices.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Carried([f64; 6]);

impl Carried {
    fn of(p: &VertexParam) -> Carried {
        let mut v = [p.s, p.theta, 0.0, 0.0, 0.0, 0.0];
        if let Some(k) = CARRIED_SHEETS.iter().position(|&s| s == p.sheet) {
            v[2 + k] = 1.0;
        }
        Carried(v)
    }

    /// The new vertex's place: on a sheet when the face it was made on lies
    /// wholly on that sheet (its weight is 1), else [`Sheet::Derived`].
    fn param(&self) -> VertexParam {
        let [s, theta, w @ ..] = self.0;
        let sheet = w
            .iter()
            .position(|&x| (x - 1.0).abs() < 1e-9)
            .map_or(Sheet::Derived, |k| CARRIED_SHEETS[k]);
        VertexParam { sheet, s, theta }
    }
}

impl std::ops::Add for Carried {
    type Output = Carried;
    fn add(self, o: Carried) -> Carried {
        Carried(std::array::from_fn(|k| self.0[k] + o.0[k]))
    }
}

impl std::ops::Mul<f64> for Carried {
    type Output = Carried;
    fn mul(self, f: f64) -> Carried {
        Carried(self.0.map(|x| x * f))
    }
}

/// The boolean's result as a mesh (positions and triangles only).
fn to_mesh<S: Data>(m: &Manifold<S>) -> Mesh {
    let positions = m.ps.iter().map(|p| DVec3::new(p.x, p.y, p.z)).collect();
    let triangles =
        m.hs.chunks_exact(3)
            .map(|h| [h[0].tail as u32, h[1].tail as u32, h[2].tail as u32])
            .collect();
    Mesh::new(positions, triangles)
}

fn part_error(k: usize, n: usize, e: &str) -> Error {
    Error::spec(
        "mesh",
        format!(
            "part {} of {n} is not a valid solid for the union ({e})",
            k + 1
        ),
    )
}

/// The edge-connected parts of a closed mesh, each with its own vertices.
fn split_parts(mesh: &Mesh) -> Vec<Mesh> {
    let (count, label) = crate::check::watertight::vertex_shell_labels(mesh);
    let mut parts: Vec<(Vec<DVec3>, Vec<[u32; 3]>)> = vec![(Vec::new(), Vec::new()); count];
    let mut local = vec![u32::MAX; mesh.positions.len()];
    for (t, &l) in mesh.triangles.iter().zip(&label) {
        let (pos, tris) = &mut parts[l as usize];
        let tri = t.map(|v| {
            if local[v as usize] == u32::MAX {
                local[v as usize] = pos.len() as u32;
                pos.push(mesh.positions[v as usize]);
            }
            local[v as usize]
        });
        tris.push(tri);
    }
    parts.into_iter().map(|(p, t)| Mesh::new(p, t)).collect()
}

fn operand(part: &Mesh) -> std::result::Result<Manifold, String> {
    let pos: Vec<f64> = part.positions.iter().flat_map(|p| p.to_array()).collect();
    let idx: Vec<usize> = part
        .triangles
        .iter()
        .flat_map(|t| t.map(|v| v as usize))
        .collect();
    Manifold::new(&pos, &idx).map_err(|e| e.to_string())
}

/// The union of all operands, neighbours first (a balanced tree: each
/// level unites pairs in parallel).
fn unite<S: Data>(mut level: Vec<Manifold<S>>) -> Result<Manifold<S>> {
    while level.len() > 1 {
        let mut pairs = Vec::with_capacity(level.len().div_ceil(2));
        let mut it = level.into_iter();
        while let Some(a) = it.next() {
            pairs.push((a, it.next()));
        }
        level = pairs
            .into_par_iter()
            .map(|(a, b)| match b {
                None => Ok(a),
                Some(b) => compute_boolean(&a, &b, OpType::Add)
                    .map_err(|e| Error::Geometry(format!("fusion: the union failed ({e})"))),
            })
            .collect::<Result<_>>()?;
    }
    level
        .pop()
        .ok_or_else(|| Error::Geometry("fusion: no parts".into()))
}
