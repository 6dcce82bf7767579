//! VRML 2.0 (`.wrl`): one IndexedFaceSet with a colour per vertex, as
//! HP Jet Fusion, GrabCAD Print and sandstone printers import it. VRML has
//! no unit; coordinates are millimetres, as the file's WorldInfo says (the
//! printers' importers ask for or assume mm).

use super::chunks::write_records;
use super::text::{COORD_DECIMALS, UNIT_COLOUR_DECIMALS, push_fixed, push_u32};
use crate::atomic::write_atomic;
use crate::error::Result;
use crate::mesh::Mesh;
use std::io::{self, Write};
use std::path::Path;

/// Writes `mesh` as VRML 2.0 to `path` (temp file + rename).
pub fn write_vrml(mesh: &Mesh, title: &str, path: &Path) -> Result<()> {
    super::check_channels(mesh)?;
    write_atomic(path, |w| write_vrml_to(mesh, title, w))
}

/// A VRML string literal: quotes and backslashes escaped, one line.
fn quoted(s: &str) -> String {
    let mut out = String::from("\"");
    for ch in s.chars() {
        match ch {
            '"' | '\\' => {
                out.push('\\');
                out.push(ch);
            }
            c if c.is_control() => out.push(' '),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// Writes VRML 2.0 to any writer: colours per vertex when the mesh has them.
pub fn write_vrml_to(mesh: &Mesh, title: &str, w: &mut dyn Write) -> io::Result<()> {
    let colours = mesh.attributes.colours.as_deref();
    writeln!(w, "#VRML V2.0 utf8")?;
    writeln!(
        w,
        "WorldInfo {{ title {} info [ {} \"units: millimetres\" ] }}",
        quoted(title),
        quoted(concat!("shellprint ", env!("CARGO_PKG_VERSION")))
    )?;
    writeln!(w, "Shape {{")?;
    writeln!(
        w,
        "  appearance Appearance {{ material Material {{ diffuseColor 0.8 0.8 0.8 }} }}"
    )?;
    writeln!(w, "  geometry IndexedFaceSet {{")?;
    writeln!(w, "    solid TRUE\n    ccw TRUE\n    convex TRUE")?;
    writeln!(w, "    coord Coordinate {{ point [")?;
    let positions = &mesh.positions;
    write_records(w, positions.len(), |r, buf| {
        for p in &positions[r] {
            push_fixed(buf, p.x, COORD_DECIMALS);
            buf.push(b' ');
            push_fixed(buf, p.y, COORD_DECIMALS);
            buf.push(b' ');
            push_fixed(buf, p.z, COORD_DECIMALS);
            buf.extend_from_slice(b",\n");
        }
    })?;
    writeln!(w, "    ] }}")?;
    if let Some(colours) = colours {
        writeln!(w, "    colorPerVertex TRUE")?;
        writeln!(w, "    color Color {{ color [")?;
        write_records(w, colours.len(), |r, buf| {
            for c in &colours[r] {
                for (k, &x) in c.iter().enumerate() {
                    if k > 0 {
                        buf.push(b' ');
                    }
                    push_fixed(buf, x as f64 / 255.0, UNIT_COLOUR_DECIMALS);
                }
                buf.extend_from_slice(b",\n");
            }
        })?;
        writeln!(w, "    ] }}")?;
    }
    writeln!(w, "    coordIndex [")?;
    let triangles = &mesh.triangles;
    write_records(w, triangles.len(), |r, buf| {
        for t in &triangles[r] {
            for &v in t {
                push_u32(buf, v);
                buf.extend_from_slice(b", ");
            }
            buf.extend_from_slice(b"-1,\n");
        }
    })?;
    writeln!(w, "    ]\n  }}\n}}")
}
