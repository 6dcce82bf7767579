//! Mesh files: reading STL and 3MF; writing STL, colour 3MF (per-vertex
//! colour, texture, multi-material paint), PLY, VRML 2.0 and OBJ. Every
//! writer reads the one [`Mesh`] with its attribute channels and is generic
//! over `io::Write`; files are written atomically.

pub(crate) mod chunks;
mod deflate;
pub mod obj;
pub mod paint_code;
pub mod ply;
pub mod read;
pub mod stl;
pub mod text;
pub mod threemf;

pub mod vrml;

pub use read::load_mesh;

use crate::error::{Error, Result};
use crate::mesh::Mesh;
use std::path::Path;

/// The mesh formats written, by file extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MeshFormat {
    Stl,
    ThreeMf,
    Ply,
    Vrml,
    Obj,
}

impl MeshFormat {
    /// Every format with the extension it is chosen by.
    pub const ALL: [(MeshFormat, &'static str); 5] = [
        (MeshFormat::Stl, "stl"),
        (MeshFormat::ThreeMf, "3mf"),
        (MeshFormat::Ply, "ply"),
        (MeshFormat::Vrml, "wrl"),
        (MeshFormat::Obj, "obj"),
    ];

    /// The format a path's extension names (case-insensitive).
    pub fn from_path(path: &Path) -> Option<MeshFormat> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        Self::ALL.iter().find(|(_, e)| *e == ext).map(|(f, _)| *f)
    }

    /// Whether the format can carry colour.
    pub fn has_colour(self) -> bool {
        self != MeshFormat::Stl
    }
}

/// Checks what every writer relies on: indices in range, finite
/// coordinates, and each attribute channel the length its docs say.
pub fn check_channels(mesh: &Mesh) -> Result<()> {
    let nv = mesh.positions.len();
    let nt = mesh.triangles.len();
    let bad = |m: String| Err(Error::Geometry(format!("cannot write the mesh: {m}")));
    if u32::try_from(nv).is_err() {
        return bad(format!("{nv} vertices do not fit 32-bit indices"));
    }
    if let Some(i) = mesh.positions.iter().position(|p| !p.is_finite()) {
        return bad(format!("vertex {i} is not finite"));
    }
    if let Some(t) = mesh
        .triangles
        .iter()
        .position(|t| t.iter().any(|&v| v as usize >= nv))
    {
        return bad(format!("triangle {t} names a vertex past the last ({nv})"));
    }
    let a = &mesh.attributes;
    let lengths = [
        ("colours", a.colours.as_ref().map(Vec::len), nv),
        ("normals", a.normals.as_ref().map(Vec::len), nv),
        ("params", a.params.as_ref().map(Vec::len), nv),
        ("uvs", a.uvs.as_ref().map(Vec::len), 3 * nt),
        ("materials", a.materials.as_ref().map(Vec::len), nt),
    ];
    for (name, got, want) in lengths {
        if let Some(got) = got
            && got != want
        {
            return bad(format!("{name} has {got} entries, expected {want}"));
        }
    }
    if let Some(uv) = &a.uvs
        && let Some(i) = uv
            .iter()
            .position(|c| !(c[0].is_finite() && c[1].is_finite()))
    {
        return bad(format!("texture coordinate {i} is not finite"));
    }
    Ok(())
}

/// Texture coordinates shared between corners where they agree: one per
/// vertex (its first corner's), then one more for each corner that differs
/// (across the seam of a closed aperture); and each corner's index. `None`
/// without a `uvs` channel.
pub(crate) fn shared_uvs(mesh: &Mesh) -> Option<(Vec<[f32; 2]>, Vec<u32>)> {
    let uvs = mesh.attributes.uvs.as_ref()?;
    let unset = [f32::NAN; 2];
    let mut coords = vec![unset; mesh.positions.len()];
    let mut corner = Vec::with_capacity(uvs.len());
    for (t, uv) in mesh.triangles.iter().zip(uvs.chunks_exact(3)) {
        for k in 0..3 {
            let v = t[k] as usize;
            if coords[v][0].is_nan() {
                coords[v] = uv[k];
            }
            if coords[v] == uv[k] {
                corner.push(v as u32);
            } else {
                coords.push(uv[k]);
                corner.push(coords.len() as u32 - 1);
            }
        }
    }
    // Vertices no triangle uses still get an entry.
    for c in &mut coords {
        if c[0].is_nan() {
            *c = [0.0, 0.0];
        }
    }
    Some((coords, corner))
}
