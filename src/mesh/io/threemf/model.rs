//! The 3MF model part (`3D/3dmodel.model`): the document's frame through
//! quick-xml (namespaces, escaped metadata text, resources in the order the
//! spec requires: property groups before the object that uses them), the
//! millions of vertices, colours, texture coordinates and triangles as
//! records formatted and compressed in parallel (`mesh::io::deflate`).

use super::options::{Colour3mf, ColourMode, TEXTURE_PART, ThreeMfOptions};
use crate::mesh::Mesh;
use crate::mesh::io::deflate::ParallelDeflate;
use crate::mesh::io::paint_code;
use crate::mesh::io::text::{
    COORD_DECIMALS, UV_DECIMALS, hex_colour, push_fixed, push_hex_colour, push_u32,
};
use quick_xml::Writer;
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, BytesText, Event};
use std::collections::HashMap;
use std::io::{self, Write};

pub const NS_CORE: &str = "http://schemas.microsoft.com/3dmanufacturing/core/2015/02";
pub const NS_MATERIAL: &str = "http://schemas.microsoft.com/3dmanufacturing/material/2015/02";
/// PrusaSlicer's namespace (its paint attribute and version metadata).
pub const NS_SLIC3RPE: &str = "http://schemas.slic3r.org/3mf/2017/06";
/// This program's namespace, for its own metadata (filament colours).
pub const NS_SHELLPRINT: &str = "https://shellprint.invalid/3mf/2026";

/// Resource ids.
const ID_TEXTURE: u32 = 1;
const ID_PROPERTIES: u32 = 2;
const ID_OBJECT: u32 = 3;

/// The property indices each triangle corner refers to, and what they index.
pub(crate) enum Properties {
    None,
    /// Distinct colours, and each vertex's index into them.
    Colours {
        palette: Vec<[u8; 3]>,
        index: Vec<u32>,
    },
    /// Texture coordinates (one per vertex, then extra ones for corners on
    /// the seam), and each corner's index into them.
    Texture {
        coords: Vec<[f32; 2]>,
        corner: Vec<u32>,
    },
}

impl Properties {
    pub(crate) fn of(mesh: &Mesh, mode: ColourMode) -> Properties {
        match (mode, &mesh.attributes.colours, &mesh.attributes.uvs) {
            (ColourMode::Vertex, Some(colours), _) => {
                let mut seen: HashMap<[u8; 3], u32> = HashMap::new();
                let mut palette = Vec::new();
                let index = colours
                    .iter()
                    .map(|&c| {
                        *seen.entry(c).or_insert_with(|| {
                            palette.push(c);
                            palette.len() as u32 - 1
                        })
                    })
                    .collect();
                Properties::Colours { palette, index }
            }
            (ColourMode::Texture, _, Some(_)) => match crate::mesh::io::shared_uvs(mesh) {
                Some((coords, corner)) => Properties::Texture { coords, corner },
                None => Properties::None,
            },
            _ => Properties::None,
        }
    }
}

fn decl<W: Write>(w: &mut Writer<W>) -> io::Result<()> {
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))
}

fn metadata<W: Write>(w: &mut Writer<W>, name: &str, value: &str) -> io::Result<()> {
    w.create_element("metadata")
        .with_attribute(("name", name))
        .write_text_content(BytesText::new(value))?;
    Ok(())
}

/// Writes the whole model part.
pub(crate) fn write_model<W: Write>(
    out: &mut ParallelDeflate<W>,
    mesh: &Mesh,
    opts: &ThreeMfOptions<'_>,
    props: &Properties,
) -> io::Result<()> {
    let paint = opts.paint.as_ref();
    let mut head = Writer::new(Vec::new());
    decl(&mut head)?;
    head.get_mut().push(b'\n');
    let mut model = BytesStart::new("model");
    model.push_attribute(("unit", "millimeter"));
    model.push_attribute(("xml:lang", "en-US"));
    model.push_attribute(("xmlns", NS_CORE));
    model.push_attribute(("xmlns:m", NS_MATERIAL));
    if paint.is_some_and(|p| p.prusa) {
        model.push_attribute(("xmlns:slic3rpe", NS_SLIC3RPE));
    }
    model.push_attribute(("xmlns:shellprint", NS_SHELLPRINT));
    head.write_event(Event::Start(model))?;
    metadata(&mut head, "Title", opts.title)?;
    metadata(&mut head, "Application", opts.application)?;
    metadata(&mut head, "CreationDate", &opts.creation_date)?;
    if let Some(p) = paint {
        if p.prusa {
            metadata(&mut head, "slic3rpe:Version3mf", "1")?;
            metadata(&mut head, "slic3rpe:MmPaintingVersion", "1")?;
        }
        let list: Vec<String> = p.filament_colours.iter().map(|&c| hex_colour(c)).collect();
        metadata(&mut head, "shellprint:FilamentColours", &list.join(" "))?;
    }
    head.write_event(Event::Start(BytesStart::new("resources")))?;
    out.write_all(&head.into_inner())?;

    let pid = match props {
        Properties::None => None,
        Properties::Colours { palette, .. } => {
            let mut w = Writer::new(Vec::new());
            w.write_event(Event::Start(
                BytesStart::new("m:colorgroup")
                    .with_attributes([("id", ID_PROPERTIES.to_string().as_str())]),
            ))?;
            out.write_all(&w.into_inner())?;
            out.write_records(palette.len(), |r, buf| {
                for &c in &palette[r] {
                    buf.extend_from_slice(b"<m:color color=\"");
                    push_hex_colour(buf, c);
                    buf.extend_from_slice(b"\"/>\n");
                }
            })?;
            out.write_all(b"</m:colorgroup>\n")?;
            Some(ID_PROPERTIES)
        }
        Properties::Texture { coords, .. } => {
            let wrap_u = matches!(opts.colour, Colour3mf::Texture { wrap_u: true, .. });
            let mut w = Writer::new(Vec::new());
            let id = ID_TEXTURE.to_string();
            let tile_u = if wrap_u { "wrap" } else { "clamp" };
            w.write_event(Event::Empty(
                BytesStart::new("m:texture2d").with_attributes([
                    ("id", id.as_str()),
                    ("path", format!("/{TEXTURE_PART}").as_str()),
                    ("contenttype", "image/png"),
                    ("tilestyleu", tile_u),
                    ("tilestylev", "clamp"),
                    ("filter", "linear"),
                ]),
            ))?;
            let gid = ID_PROPERTIES.to_string();
            w.write_event(Event::Start(
                BytesStart::new("m:texture2dgroup")
                    .with_attributes([("id", gid.as_str()), ("texid", id.as_str())]),
            ))?;
            out.write_all(&w.into_inner())?;
            out.write_records(coords.len(), |r, buf| {
                for &[u, v] in &coords[r] {
                    buf.extend_from_slice(b"<m:tex2coord u=\"");
                    push_fixed(buf, u as f64, UV_DECIMALS);
                    buf.extend_from_slice(b"\" v=\"");
                    push_fixed(buf, v as f64, UV_DECIMALS);
                    buf.extend_from_slice(b"\"/>\n");
                }
            })?;
            out.write_all(b"</m:texture2dgroup>\n")?;
            Some(ID_PROPERTIES)
        }
    };

    let mut w = Writer::new(Vec::new());
    let oid = ID_OBJECT.to_string();
    let mut object = BytesStart::new("object");
    object.push_attribute(("id", oid.as_str()));
    object.push_attribute(("type", "model"));
    object.push_attribute(("name", opts.title));
    let pid_text = pid.map(|p| p.to_string());
    if let Some(p) = &pid_text {
        object.push_attribute(("pid", p.as_str()));
        object.push_attribute(("pindex", "0"));
    }
    w.write_event(Event::Start(object))?;
    w.write_event(Event::Start(BytesStart::new("mesh")))?;
    w.write_event(Event::Start(BytesStart::new("vertices")))?;
    out.write_all(&w.into_inner())?;

    let positions = &mesh.positions;
    out.write_records(positions.len(), |r, buf| {
        for p in &positions[r] {
            buf.extend_from_slice(b"<vertex x=\"");
            push_fixed(buf, p.x, COORD_DECIMALS);
            buf.extend_from_slice(b"\" y=\"");
            push_fixed(buf, p.y, COORD_DECIMALS);
            buf.extend_from_slice(b"\" z=\"");
            push_fixed(buf, p.z, COORD_DECIMALS);
            buf.extend_from_slice(b"\"/>\n");
        }
    })?;
    out.write_all(b"</vertices>\n<triangles>\n")?;

    let codes: Vec<String> = paint
        .map(|p| {
            (1..=p.filament_colours.len() as u32)
                .map(paint_code::encode)
                .collect()
        })
        .unwrap_or_default();
    let materials = mesh.attributes.materials.as_deref();
    let (prusa, bambu) = paint.map_or((false, false), |p| (p.prusa, p.bambu));
    let pid_bytes = pid_text.unwrap_or_default();
    let triangles = &mesh.triangles;
    out.write_records(triangles.len(), |r, buf| {
        for t in r {
            let [a, b, c] = triangles[t];
            buf.extend_from_slice(b"<triangle v1=\"");
            push_u32(buf, a);
            buf.extend_from_slice(b"\" v2=\"");
            push_u32(buf, b);
            buf.extend_from_slice(b"\" v3=\"");
            push_u32(buf, c);
            buf.push(b'"');
            let corners = match props {
                Properties::None => None,
                Properties::Colours { index, .. } => Some([a, b, c].map(|v| index[v as usize])),
                Properties::Texture { corner, .. } => {
                    Some([corner[3 * t], corner[3 * t + 1], corner[3 * t + 2]])
                }
            };
            if let Some([p1, p2, p3]) = corners {
                buf.extend_from_slice(b" pid=\"");
                buf.extend_from_slice(pid_bytes.as_bytes());
                buf.extend_from_slice(b"\" p1=\"");
                push_u32(buf, p1);
                buf.extend_from_slice(b"\" p2=\"");
                push_u32(buf, p2);
                buf.extend_from_slice(b"\" p3=\"");
                push_u32(buf, p3);
                buf.push(b'"');
            }
            if let Some(m) = materials.filter(|_| !codes.is_empty()) {
                let code = codes[(m[t] as usize).min(codes.len() - 1)].as_bytes();
                if prusa {
                    buf.extend_from_slice(b" slic3rpe:mmu_segmentation=\"");
                    buf.extend_from_slice(code);
                    buf.push(b'"');
                }
                if bambu {
                    buf.extend_from_slice(b" paint_color=\"");
                    buf.extend_from_slice(code);
                    buf.push(b'"');
                }
            }
            buf.extend_from_slice(b"/>\n");
        }
    })?;

    let mut w = Writer::new(Vec::new());
    w.write_event(Event::End(BytesEnd::new("triangles")))?;
    w.write_event(Event::End(BytesEnd::new("mesh")))?;
    w.write_event(Event::End(BytesEnd::new("object")))?;
    w.write_event(Event::End(BytesEnd::new("resources")))?;
    w.write_event(Event::Start(BytesStart::new("build")))?;
    w.write_event(Event::Empty(
        BytesStart::new("item").with_attributes([("objectid", oid.as_str())]),
    ))?;
    w.write_event(Event::End(BytesEnd::new("build")))?;
    w.write_event(Event::End(BytesEnd::new("model")))?;
    w.get_mut().push(b'\n');
    out.write_all(&w.into_inner())
}
