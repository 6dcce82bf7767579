//! Colour 3MF output (3MF core + Materials and Properties extension): the
//! package — content types, the model and texture relationships, the
//! texture and thumbnail images, slicer configs for multi-material paint —
//! streamed into a zip archive. The model part is in `model.rs`, the
//! options in `options.rs`.

mod model;
mod options;

use crate::atomic::write_atomic;
use crate::error::Result;
use crate::mesh::Mesh;
use crate::mesh::io::deflate::ParallelDeflate;
use crate::render;
use flate2::Compression;
use flate2::write::DeflateEncoder;
use model::{Properties, write_model};
pub use options::{Colour3mf, ColourMode, Paint3mf, ThreeMfOptions, today_utc};
use rawzip::time::UtcDateTime;
use rawzip::{CompressionMethod, DataDescriptorOutput, ZipArchiveWriter};
use std::io::{self, Write};
use std::path::Path;

pub const MODEL_PART: &str = "3D/3dmodel.model";
pub use options::TEXTURE_PART;
pub const THUMBNAIL_PART: &str = "Metadata/thumbnail.png";
/// PrusaSlicer reads its print config (here: the filament colours) from here.
pub const PRUSA_CONFIG_PART: &str = "Metadata/Slic3r_PE.config";
/// Bambu Studio and OrcaSlicer read project settings (filament colours) here.
pub const BAMBU_CONFIG_PART: &str = "Metadata/project_settings.config";

const REL_MODEL: &str = "http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel";
const REL_TEXTURE: &str = "http://schemas.microsoft.com/3dmanufacturing/2013/01/3dtexture";
const REL_THUMBNAIL: &str =
    "http://schemas.openxmlformats.org/package/2006/relationships/metadata/thumbnail";

/// Deflate level of the model part: the fastest. XML of meshes compresses
/// about 4:1 even so; higher levels cost several times the time for 30–50%
/// smaller files.
pub const MODEL_DEFLATE_LEVEL: u32 = 1;
/// Deflate level of the small XML and config parts.
const SMALL_DEFLATE_LEVEL: u32 = 6;

/// Writes `mesh` as 3MF to `path` (temp file + rename).
pub fn write_3mf(mesh: &Mesh, opts: &ThreeMfOptions<'_>, path: &Path) -> Result<()> {
    crate::mesh::io::check_channels(mesh)?;
    write_atomic(path, |w| write_3mf_to(mesh, opts, w).map(|_| ()))
}

fn zip_err(e: rawzip::Error) -> io::Error {
    match e.into_kind() {
        rawzip::ErrorKind::IO(e) => e,
        other => io::Error::other(format!("{other:?}")),
    }
}

/// How a part is stored in the archive.
#[derive(Clone, Copy)]
enum Part {
    /// Deflated at this level.
    Deflated(u32),
    /// As is (PNG images are compressed already).
    Stored,
}

/// One part of the package: `write` gets the part's uncompressed stream.
fn put_part<W: Write>(
    zip: &mut ZipArchiveWriter<W>,
    name: &str,
    part: Part,
    modified: UtcDateTime,
    write: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> io::Result<()> {
    let method = match part {
        Part::Deflated(_) => CompressionMethod::DEFLATE,
        Part::Stored => CompressionMethod::STORE,
    };
    let (mut entry, config) = zip
        .new_file(name)
        .compression_method(method)
        .last_modified(modified)
        .start()
        .map_err(zip_err)?;
    let descriptor = match part {
        Part::Deflated(level) => {
            let mut w = config.wrap(DeflateEncoder::new(&mut entry, Compression::new(level)));
            write(&mut w)?;
            let (encoder, descriptor) = w.finish().map_err(zip_err)?;
            encoder.finish()?;
            descriptor
        }
        Part::Stored => {
            let mut w = config.wrap(&mut entry);
            write(&mut w)?;
            w.finish().map_err(zip_err)?.1
        }
    };
    entry.finish(descriptor).map_err(zip_err)?;
    Ok(())
}

/// Writes the 3MF package into any writer; returns it.
pub fn write_3mf_to<W: Write>(mesh: &Mesh, opts: &ThreeMfOptions<'_>, w: W) -> io::Result<W> {
    let props = Properties::of(mesh, opts.colour.mode());
    let texture = match (&props, opts.colour) {
        (Properties::Texture { .. }, Colour3mf::Texture { image, .. }) => Some(image),
        _ => None,
    };
    let modified = UtcDateTime::from_unix(options::unix_now_secs());
    let mut zip = ZipArchiveWriter::new(w);
    let xml = Part::Deflated(SMALL_DEFLATE_LEVEL);

    put_part(&mut zip, "[Content_Types].xml", xml, modified, |w| {
        w.write_all(content_types(opts).as_bytes())
    })?;
    let mut rels = vec![("rel0", REL_MODEL, format!("/{MODEL_PART}"))];
    if opts.thumbnail.is_some() {
        rels.push(("rel1", REL_THUMBNAIL, format!("/{THUMBNAIL_PART}")));
    }
    put_part(&mut zip, "_rels/.rels", xml, modified, |w| {
        w.write_all(relationships(&rels).as_bytes())
    })?;
    if texture.is_some() {
        let rels = [("rel0", REL_TEXTURE, format!("/{TEXTURE_PART}"))];
        put_part(
            &mut zip,
            "3D/_rels/3dmodel.model.rels",
            xml,
            modified,
            |w| w.write_all(relationships(&rels).as_bytes()),
        )?;
    }

    // The model part: millions of records, deflated on every core.
    let (mut entry, _) = zip
        .new_file(MODEL_PART)
        .compression_method(CompressionMethod::DEFLATE)
        .last_modified(modified)
        .start()
        .map_err(zip_err)?;
    let mut model = ParallelDeflate::new(&mut entry, MODEL_DEFLATE_LEVEL);
    write_model(&mut model, mesh, opts, &props)?;
    let (_, crc, len) = model.finish()?;
    entry
        .finish(DataDescriptorOutput::new(crc, len))
        .map_err(zip_err)?;

    if let Some(image) = texture {
        put_part(&mut zip, TEXTURE_PART, Part::Stored, modified, |w| {
            render::png::encode(w, image)
        })?;
    }
    if let Some(image) = opts.thumbnail {
        put_part(&mut zip, THUMBNAIL_PART, Part::Stored, modified, |w| {
            render::png::encode(w, image)
        })?;
    }
    if let Some(paint) = &opts.paint {
        let hex: Vec<String> = paint
            .filament_colours
            .iter()
            .map(|&c| crate::mesh::io::text::hex_colour(c))
            .collect();
        if paint.prusa {
            let list = hex.join(";");
            put_part(&mut zip, PRUSA_CONFIG_PART, xml, modified, |w| {
                write!(
                    w,
                    "; generated by {}\n; extruder_colour = {list}\n; filament_colour = {list}\n",
                    opts.application
                )
            })?;
        }
        if paint.bambu {
            let json = serde_json::json!({ "filament_colour": hex });
            put_part(&mut zip, BAMBU_CONFIG_PART, xml, modified, |w| {
                w.write_all(json.to_string().as_bytes())
            })?;
        }
    }
    zip.finish().map_err(zip_err)
}

fn content_types(opts: &ThreeMfOptions<'_>) -> String {
    let mut s = String::from(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n\
         <Types xmlns=\"http://schemas.openxmlformats.org/package/2006/content-types\">\
         <Default Extension=\"rels\" ContentType=\"application/vnd.openxmlformats-package.relationships+xml\"/>\
         <Default Extension=\"model\" ContentType=\"application/vnd.ms-package.3dmanufacturing-3dmodel+xml\"/>\
         <Default Extension=\"png\" ContentType=\"image/png\"/>",
    );
    if opts.paint.is_some() {
        s.push_str("<Default Extension=\"config\" ContentType=\"text/plain\"/>");
    }
    s.push_str("</Types>\n");
    s
}

fn relationships(rels: &[(&str, &str, String)]) -> String {
    let mut s = String::from(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n\
         <Relationships xmlns=\"http://schemas.openxmlformats.org/package/2006/relationships\">",
    );
    for (id, kind, target) in rels {
        s.push_str(&format!(
            "<Relationship Id=\"{id}\" Type=\"{kind}\" Target=\"{target}\"/>"
        ));
    }
    s.push_str("</Relationships>\n");
    s
}
