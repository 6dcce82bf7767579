//! Binary STL output through `stl_io`, written atomically.

use crate::atomic::write_atomic;
use crate::error::Result;
use crate::mesh::Mesh;
use std::path::Path;

/// Writes `mesh` as binary STL to `path` (temp file + rename).
pub fn write_stl(mesh: &Mesh, path: &Path) -> Result<()> {
    write_atomic(path, |w| write_stl_to(mesh, w))
}

/// Writes binary STL to any writer. Facet normals come from the triangle
/// winding (what slicers recompute anyway). The facets are made as they are
/// written, not gathered first: that array would be 48 bytes a triangle,
/// more than the mesh itself, for a few milliseconds saved.
pub fn write_stl_to(mesh: &Mesh, w: &mut dyn std::io::Write) -> std::io::Result<()> {
    let facets = mesh.triangles.iter().map(|&[a, b, c]| {
        let (a, b, c) = (
            mesh.positions[a as usize],
            mesh.positions[b as usize],
            mesh.positions[c as usize],
        );
        let n = (b - a).cross(c - a).normalize_or_zero().as_vec3();
        let v = |p: glam::DVec3| stl_io::Vertex::new(p.as_vec3().to_array());
        stl_io::Triangle {
            normal: stl_io::Normal::new(n.to_array()),
            vertices: [v(a), v(b), v(c)],
        }
    });
    let mut w = w;
    stl_io::write_stl(&mut w, facets)
}

/// Size of the binary STL of `mesh`: an 80-byte header, a 4-byte count and
/// 50 bytes per triangle.
pub fn binary_stl_bytes(mesh: &Mesh) -> u64 {
    84 + 50 * mesh.triangles.len() as u64
}
