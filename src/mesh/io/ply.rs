//! Binary PLY (little-endian) with per-vertex RGB: what full-colour
//! sandstone printers (ProJet CJP) and bureaus take. Coordinates in mm as
//! 32-bit floats, triangles as `list uchar int`.

use super::chunks::write_records;
use crate::atomic::write_atomic;
use crate::error::Result;
use crate::mesh::Mesh;
use std::io::{self, Write};
use std::path::Path;

/// Writes `mesh` as binary PLY to `path` (temp file + rename).
pub fn write_ply(mesh: &Mesh, path: &Path) -> Result<()> {
    super::check_channels(mesh)?;
    write_atomic(path, |w| write_ply_to(mesh, w))
}

/// Writes binary PLY to any writer: colours when the mesh has them.
pub fn write_ply_to(mesh: &Mesh, w: &mut dyn Write) -> io::Result<()> {
    let colours = mesh.attributes.colours.as_deref();
    let mut header = String::from("ply\nformat binary_little_endian 1.0\n");
    header.push_str(concat!(
        "comment shellprint ",
        env!("CARGO_PKG_VERSION"),
        "; units: millimetres\n"
    ));
    header.push_str(&format!("element vertex {}\n", mesh.positions.len()));
    header.push_str("property float x\nproperty float y\nproperty float z\n");
    if colours.is_some() {
        header.push_str("property uchar red\nproperty uchar green\nproperty uchar blue\n");
    }
    header.push_str(&format!("element face {}\n", mesh.triangles.len()));
    header.push_str("property list uchar int vertex_indices\nend_header\n");
    w.write_all(header.as_bytes())?;
    let positions = &mesh.positions;
    write_records(w, positions.len(), |r, buf| {
        for v in r {
            let p = positions[v].as_vec3();
            for x in [p.x, p.y, p.z] {
                buf.extend_from_slice(&x.to_le_bytes());
            }
            if let Some(c) = colours {
                buf.extend_from_slice(&c[v]);
            }
        }
    })?;
    let triangles = &mesh.triangles;
    write_records(w, triangles.len(), |r, buf| {
        for t in &triangles[r] {
            buf.push(3);
            for &v in t {
                buf.extend_from_slice(&(v as i32).to_le_bytes());
            }
        }
    })
}
