//! Concentrations to sRGB: a gradient (named palette or user stops)
//! quantised to a number of shades, and an optional second pigment laid over.

use super::field::{Field, min_max};
use super::spec::ColourSpec;
use crate::error::{Error, Result};

pub use super::palette::{named_palette, palette_names, parse_hex};

/// A ready colour map for one field.
#[derive(Debug, Clone)]
pub struct ColourMap {
    stops: Vec<[u8; 3]>,
    shades: usize,
    range: [f64; 2],
    second: Option<Second>,
    use_image_colours: bool,
}

#[derive(Debug, Clone)]
struct Second {
    colour: [u8; 3],
    range: [f64; 2],
    opacity: f64,
}

fn auto_range(v: &[f64]) -> [f64; 2] {
    let (lo, hi) = min_max(v);
    if hi > lo { [lo, hi] } else { [lo, lo + 1.0] }
}

impl ColourMap {
    /// From `[pattern.colour]`; ranges not given default to the field's
    /// min..max, so every run uses the full set of shades.
    pub fn new(spec: &ColourSpec, field: &Field) -> Result<Self> {
        let stops = match (&spec.palette, &spec.gradient) {
            (Some(p), _) => named_palette(p).ok_or_else(|| {
                Error::spec("pattern.colour.palette", format!("unknown palette `{p}`"))
            })?,
            (None, Some(g)) => g
                .iter()
                .map(|s| parse_hex(s).map_err(|m| Error::spec("pattern.colour.gradient", m)))
                .collect::<Result<_>>()?,
            (None, None) => named_palette("sepia").expect("built-in"),
        };
        let second = match (&spec.second, field.second_values()) {
            (Some(s), Some(values)) => Some(Second {
                colour: parse_hex(&s.colour)
                    .map_err(|m| Error::spec("pattern.colour.second.colour", m))?,
                range: s.range.unwrap_or_else(|| auto_range(values)),
                opacity: s.opacity,
            }),
            _ => None,
        };
        Ok(ColourMap {
            stops,
            shades: spec.shades.max(2),
            range: spec.range.unwrap_or_else(|| auto_range(field.values())),
            second,
            use_image_colours: field.has_rgb() && spec.palette.is_none() && spec.gradient.is_none(),
        })
    }

    /// Whether the field's own colours (image model) are used.
    pub fn uses_image_colours(&self) -> bool {
        self.use_image_colours
    }

    /// `v` scaled to [0, 1] by the range (clamped), unquantised.
    pub fn normalise(&self, v: f64) -> f64 {
        normalise(v, self.range)
    }

    /// `t` in [0, 1] to one of `shades` levels, as a value in [0, 1].
    pub fn quantise(&self, t: f64) -> f64 {
        quantise(t, self.shades)
    }

    /// Gradient colour at t in [0, 1] (not quantised).
    pub fn gradient(&self, t: f64) -> [f64; 3] {
        let segs = (self.stops.len() - 1) as f64;
        let x = t.clamp(0.0, 1.0) * segs;
        let i = (x.floor() as usize).min(self.stops.len() - 2);
        let f = x - i as f64;
        let (a, b) = (self.stops[i], self.stops[i + 1]);
        [0, 1, 2].map(|c| a[c] as f64 + (b[c] as f64 - a[c] as f64) * f)
    }

    /// The sRGB colour of a cell with pigment value `v`, second pigment `w`
    /// (if any) and original colour `rgb` (image model).
    pub fn colour(&self, v: f64, w: Option<f64>, rgb: Option<[u8; 3]>) -> [u8; 3] {
        let mut c = match (self.use_image_colours, rgb) {
            (true, Some(rgb)) => rgb.map(f64::from),
            _ => self.gradient(self.quantise(self.normalise(v))),
        };
        if let (Some(s), Some(w)) = (&self.second, w) {
            let a = quantise(normalise(w, s.range), self.shades) * s.opacity;
            for (ck, &sk) in c.iter_mut().zip(&s.colour) {
                *ck += (sk as f64 - *ck) * a;
            }
        }
        c.map(|x| x.round().clamp(0.0, 255.0) as u8)
    }
}

fn normalise(v: f64, [lo, hi]: [f64; 2]) -> f64 {
    ((v - lo) / (hi - lo)).clamp(0.0, 1.0)
}

fn quantise(t: f64, shades: usize) -> f64 {
    let q = ((t * shades as f64).floor() as usize).min(shades - 1);
    q as f64 / (shades - 1) as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hex_parses_and_rejects() {
        assert_eq!(parse_hex("#ff8000"), Ok([255, 128, 0]));
        assert!(parse_hex("#ff80").is_err());
        assert!(parse_hex("#gg0000").is_err());
    }

    #[test]
    fn shades_are_counted() {
        let field = Field::from_rows(1000, (0..1000).map(|i| i as f64).collect());
        let spec = ColourSpec {
            palette: Some("grey".into()),
            shades: 24,
            ..ColourSpec::default()
        };
        let map = ColourMap::new(&spec, &field).unwrap();
        let mut seen: Vec<[u8; 3]> = field
            .row(0)
            .iter()
            .map(|&v| map.colour(v, None, None))
            .collect();
        seen.dedup();
        assert_eq!(seen.len(), 24);
        assert_eq!(seen[0], [255, 255, 255]);
        assert_eq!(*seen.last().unwrap(), [0, 0, 0]);
    }
}
