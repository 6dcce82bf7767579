//! Colour 3MF output (3MF core + Materials and Properties extension): the
//! package — content types, the model and texture relationships, the
//! texture and thumbnail images, slicer configs for multi-material paint —
//! streamed into a zip archive. The model part is in
//! [`super::threemf_model`].

use super::threemf_model::{Properties, write_model};
use crate::atomic::write_atomic_seekable;
use crate::error::Result;
use crate::mesh::Mesh;
use crate::render::{self, Image};
use std::io::{self, Seek, Write};
use std::path::Path;
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, ZipWriter};

pub const MODEL_PART: &str = "3D/3dmodel.model";
pub const TEXTURE_PART: &str = "3D/Textures/pattern.png";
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
pub const MODEL_DEFLATE_LEVEL: i64 = 1;
/// Zip64 is used when the model part may pass this size (4 GiB − margin).
const ZIP64_BYTES: u64 = 0xF000_0000;
/// Upper bounds of one record's XML, bytes (for the zip64 decision).
const VERTEX_XML_MAX: u64 = 90;
const TRIANGLE_XML_MAX: u64 = 200;

/// How the mesh's colour is written.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ColourMode {
    /// Geometry only.
    #[default]
    None,
    /// Per-vertex colour (`m:colorgroup`) from `attributes.colours`.
    Vertex,
    /// A texture (`m:texture2d`, `m:texture2dgroup`) with `attributes.uvs`.
    Texture,
}

/// The colour to write and what it needs.
#[derive(Debug, Clone, Copy, Default)]
pub enum Colour3mf<'a> {
    #[default]
    None,
    Vertex,
    Texture {
        image: &'a Image,
        /// The texture repeats across u (closed aperture).
        wrap_u: bool,
    },
}

impl Colour3mf<'_> {
    pub fn mode(&self) -> ColourMode {
        match self {
            Colour3mf::None => ColourMode::None,
            Colour3mf::Vertex => ColourMode::Vertex,
            Colour3mf::Texture { .. } => ColourMode::Texture,
        }
    }
}

/// Multi-material paint: `attributes.materials` (0-based filaments) written
/// per triangle for the slicers chosen.
#[derive(Debug, Clone, Copy)]
pub struct Paint3mf<'a> {
    pub filament_colours: &'a [[u8; 3]],
    /// `slic3rpe:mmu_segmentation` (PrusaSlicer); valid 3MF.
    pub prusa: bool,
    /// `paint_color` (Bambu Studio, OrcaSlicer). Unprefixed, so outside the
    /// 3MF schema: lib3mf's strict mode refuses it.
    pub bambu: bool,
}

#[derive(Debug, Clone)]
pub struct ThreeMfOptions<'a> {
    pub title: &'a str,
    pub application: &'a str,
    /// ISO 8601 date, e.g. "2026-12-16".
    pub creation_date: String,
    pub colour: Colour3mf<'a>,
    pub paint: Option<Paint3mf<'a>>,
    /// A picture of the part for file browsers and slicers.
    pub thumbnail: Option<&'a Image>,
}

impl<'a> ThreeMfOptions<'a> {
    /// Geometry only, dated today.
    pub fn new(title: &'a str) -> Self {
        ThreeMfOptions {
            title,
            application: concat!("shellprint ", env!("CARGO_PKG_VERSION")),
            creation_date: today_utc(),
            colour: Colour3mf::None,
            paint: None,
            thumbnail: None,
        }
    }
}

/// Today's date (UTC) as YYYY-MM-DD.
pub fn today_utc() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    civil_date((secs / 86_400) as i64)
}

/// The proleptic Gregorian date of a day count since 1970-01-01.
fn civil_date(days: i64) -> String {
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!("{year:04}-{month:02}-{day:02}")
}

/// Writes `mesh` as 3MF to `path` (temp file + rename).
pub fn write_3mf(mesh: &Mesh, opts: &ThreeMfOptions<'_>, path: &Path) -> Result<()> {
    super::check_channels(mesh)?;
    write_atomic_seekable(path, |w| write_3mf_to(mesh, opts, w).map(|_| ()))
}

fn zip_err(e: zip::result::ZipError) -> io::Error {
    match e {
        zip::result::ZipError::Io(e) => e,
        other => io::Error::other(other),
    }
}

/// Writes the 3MF package into any seekable writer; returns it.
pub fn write_3mf_to<W: Write + Seek>(
    mesh: &Mesh,
    opts: &ThreeMfOptions<'_>,
    w: W,
) -> io::Result<W> {
    let props = Properties::of(mesh, opts.colour.mode());
    let texture = match (&props, opts.colour) {
        (Properties::Texture { .. }, Colour3mf::Texture { image, .. }) => Some(image),
        _ => None,
    };
    let mut zip = ZipWriter::new(w);
    let xml = SimpleFileOptions::default()
        .compression_method(CompressionMethod::Deflated)
        .compression_level(Some(6));
    let stored = SimpleFileOptions::default().compression_method(CompressionMethod::Stored);

    zip.start_file("[Content_Types].xml", xml)
        .map_err(zip_err)?;
    zip.write_all(content_types(opts).as_bytes())?;

    zip.start_file("_rels/.rels", xml).map_err(zip_err)?;
    let mut rels = vec![("rel0", REL_MODEL, format!("/{MODEL_PART}"))];
    if opts.thumbnail.is_some() {
        rels.push(("rel1", REL_THUMBNAIL, format!("/{THUMBNAIL_PART}")));
    }
    zip.write_all(relationships(&rels).as_bytes())?;

    if texture.is_some() {
        zip.start_file("3D/_rels/3dmodel.model.rels", xml)
            .map_err(zip_err)?;
        let rels = [("rel0", REL_TEXTURE, format!("/{TEXTURE_PART}"))];
        zip.write_all(relationships(&rels).as_bytes())?;
    }

    let estimate = VERTEX_XML_MAX * mesh.positions.len() as u64
        + TRIANGLE_XML_MAX * mesh.triangles.len() as u64;
    let model = SimpleFileOptions::default()
        .compression_method(CompressionMethod::Deflated)
        .compression_level(Some(MODEL_DEFLATE_LEVEL))
        .large_file(estimate >= ZIP64_BYTES);
    zip.start_file(MODEL_PART, model).map_err(zip_err)?;
    write_model(&mut zip, mesh, opts, &props)?;

    if let Some(image) = texture {
        zip.start_file(TEXTURE_PART, stored).map_err(zip_err)?;
        render::png::encode(&mut zip, image)?;
    }
    if let Some(image) = opts.thumbnail {
        zip.start_file(THUMBNAIL_PART, stored).map_err(zip_err)?;
        render::png::encode(&mut zip, image)?;
    }
    if let Some(paint) = &opts.paint {
        let hex: Vec<String> = paint
            .filament_colours
            .iter()
            .map(|&c| super::text::hex_colour(c))
            .collect();
        if paint.prusa {
            zip.start_file(PRUSA_CONFIG_PART, xml).map_err(zip_err)?;
            let list = hex.join(";");
            write!(
                zip,
                "; generated by {}\n; extruder_colour = {list}\n; filament_colour = {list}\n",
                opts.application
            )?;
        }
        if paint.bambu {
            zip.start_file(BAMBU_CONFIG_PART, xml).map_err(zip_err)?;
            let json = serde_json::json!({ "filament_colour": hex });
            zip.write_all(json.to_string().as_bytes())?;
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn civil_dates() {
        assert_eq!(civil_date(0), "1970-01-01");
        assert_eq!(civil_date(11_016), "2000-02-29");
        assert_eq!(civil_date(19_723), "2024-01-01");
        assert_eq!(civil_date(-1), "1969-12-31");
    }
}
