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
use boolmesh::prelude::{Manifold, OpType, compute_boolean};
use glam::DVec3;
use rayon::prelude::*;

/// Most triangles a mesh may have to be fused (the boolean holds several
/// copies of its input and output: about 1.1 KB a triangle at its peak,
/// 3 GB for 2.6 M).
pub const MAX_FUSE_TRIANGLES: usize = 4_000_000;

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
    let positions: Vec<DVec3> = united
        .ps
        .iter()
        .map(|p| DVec3::new(p.x, p.y, p.z))
        .collect();
    let triangles: Vec<[u32; 3]> = united
        .hs
        .chunks_exact(3)
        .map(|h| [h[0].tail as u32, h[1].tail as u32, h[2].tail as u32])
        .collect();
    Ok(Fused {
        mesh: Mesh::new(positions, triangles),
        parts: n,
        triangles_in,
    })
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
fn unite(mut level: Vec<Manifold>) -> Result<Manifold> {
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
