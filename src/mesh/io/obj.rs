//! Wavefront OBJ with its material (MTL) and texture (PNG) beside it:
//! `x.obj`, `x.mtl`, `x.png`. Texture coordinates as in the 3MF (v up);
//! vertex colours also on the `v` lines (`v x y z r g b`, read by MeshLab,
//! Blender, trimesh; ignored by readers that do not know it).

use super::chunks::write_records;
use super::text::{COORD_DECIMALS, UNIT_COLOUR_DECIMALS, UV_DECIMALS, push_fixed, push_u32};
use crate::atomic::write_atomic;
use crate::error::Result;
use crate::mesh::Mesh;
use crate::render::{self, Image};
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// The material name the OBJ uses.
pub const MATERIAL: &str = "pattern";

/// The MTL and PNG files written beside an OBJ file.
pub fn companion_paths(obj: &Path) -> (PathBuf, PathBuf) {
    (obj.with_extension("mtl"), obj.with_extension("png"))
}

fn file_name(p: &Path) -> String {
    p.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// Writes `x.obj` and, with a texture, `x.mtl` and `x.png` beside it (each
/// atomically; the OBJ last, so it never names files that are not there).
pub fn write_obj(mesh: &Mesh, texture: Option<&Image>, path: &Path) -> Result<()> {
    super::check_channels(mesh)?;
    let (mtl, png) = companion_paths(path);
    let textured = texture.is_some() && mesh.attributes.uvs.is_some();
    if let (true, Some(image)) = (textured, texture) {
        write_atomic(&png, |w| render::png::encode(w, image))?;
        write_atomic(&mtl, |w| write_mtl_to(&file_name(&png), w))?;
    }
    let mtl_name = textured.then(|| file_name(&mtl));
    write_atomic(path, |w| write_obj_to(mesh, mtl_name.as_deref(), w))
}

/// The material file: the texture as diffuse colour, no specular.
pub fn write_mtl_to(texture_file: &str, w: &mut dyn Write) -> io::Result<()> {
    writeln!(w, "# shellprint {}", env!("CARGO_PKG_VERSION"))?;
    writeln!(w, "newmtl {MATERIAL}")?;
    writeln!(w, "Ka 1 1 1\nKd 1 1 1\nKs 0 0 0\nd 1\nillum 1")?;
    writeln!(w, "map_Kd {texture_file}")
}

/// Writes the OBJ text; `mtl_file` names the material library when the
/// mesh is textured (texture coordinates are written only then).
pub fn write_obj_to(mesh: &Mesh, mtl_file: Option<&str>, w: &mut dyn Write) -> io::Result<()> {
    writeln!(
        w,
        "# shellprint {}; units: millimetres",
        env!("CARGO_PKG_VERSION")
    )?;
    let uv = mtl_file.and_then(|_| super::shared_uvs(mesh));
    if let (Some(m), Some(_)) = (mtl_file, &uv) {
        writeln!(w, "mtllib {m}")?;
    }
    writeln!(w, "o shell")?;
    let positions = &mesh.positions;
    let colours = mesh.attributes.colours.as_deref();
    write_records(w, positions.len(), |r, buf| {
        for v in r {
            let p = positions[v];
            buf.extend_from_slice(b"v ");
            push_fixed(buf, p.x, COORD_DECIMALS);
            buf.push(b' ');
            push_fixed(buf, p.y, COORD_DECIMALS);
            buf.push(b' ');
            push_fixed(buf, p.z, COORD_DECIMALS);
            if let Some(c) = colours {
                for x in c[v] {
                    buf.push(b' ');
                    push_fixed(buf, x as f64 / 255.0, UNIT_COLOUR_DECIMALS);
                }
            }
            buf.push(b'\n');
        }
    })?;
    let triangles = &mesh.triangles;
    match &uv {
        Some((coords, corner)) => {
            write_records(w, coords.len(), |r, buf| {
                for &[u, v] in &coords[r] {
                    buf.extend_from_slice(b"vt ");
                    push_fixed(buf, u as f64, UV_DECIMALS);
                    buf.push(b' ');
                    push_fixed(buf, v as f64, UV_DECIMALS);
                    buf.push(b'\n');
                }
            })?;
            writeln!(w, "usemtl {MATERIAL}")?;
            write_records(w, triangles.len(), |r, buf| {
                for t in r {
                    buf.push(b'f');
                    for k in 0..3 {
                        buf.push(b' ');
                        push_u32(buf, triangles[t][k] + 1);
                        buf.push(b'/');
                        push_u32(buf, corner[3 * t + k] + 1);
                    }
                    buf.push(b'\n');
                }
            })
        }
        None => write_records(w, triangles.len(), |r, buf| {
            for t in &triangles[r] {
                buf.push(b'f');
                for &v in t {
                    buf.push(b' ');
                    push_u32(buf, v + 1);
                }
                buf.push(b'\n');
            }
        }),
    }
}
