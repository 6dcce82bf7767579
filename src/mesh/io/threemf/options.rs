//! What a 3MF file carries besides geometry, and its date.

use crate::render::Image;

/// Where the pattern texture goes in the package.
pub const TEXTURE_PART: &str = "3D/Textures/pattern.png";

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
    civil_date(unix_now_secs().div_euclid(86_400))
}

/// Seconds since 1970-01-01 UTC (0 if the clock is before it).
pub(crate) fn unix_now_secs() -> i64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs() as i64)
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
