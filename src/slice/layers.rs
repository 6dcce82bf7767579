//! Layer heights: where each layer is printed (its top, `print_z`) and where
//! the solid is cut for it (mid-layer, `slice_z`), as libslic3r names them.

use crate::error::{Error, Result};

/// Most layers a job may have (a 2 m tall part at 0.02 mm layers): bounds
/// the work before any is done.
pub const MAX_LAYERS: usize = 100_000;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Layer {
    pub index: usize,
    /// Top of the layer: the nozzle height while printing it, mm.
    pub print_z_mm: f64,
    /// Where the solid is cut for this layer (its middle), mm.
    pub slice_z_mm: f64,
    pub height_mm: f64,
}

/// Layers for a part `height_mm` tall standing on z = 0: the first
/// `first_mm` high, the rest `layer_mm`. The count is `height / layer`
/// rounded to the nearest layer (a part 10.05 mm tall at 0.2 mm gets 50
/// layers, the last cut at 9.9 mm), so the print is never more than half a
/// layer taller or shorter than the part.
pub fn plan(height_mm: f64, first_mm: f64, layer_mm: f64) -> Result<Vec<Layer>> {
    if !(height_mm.is_finite() && height_mm > 0.0) {
        return Err(Error::spec(
            "mesh",
            format!("the part has no height to slice ({height_mm} mm)"),
        ));
    }
    if !(first_mm > 0.0 && layer_mm > 0.0) {
        return Err(Error::spec("fdm.layer_height_mm", "must be positive"));
    }
    let rest = ((height_mm - first_mm) / layer_mm).round().max(0.0);
    let count = 1.0 + rest;
    if count > MAX_LAYERS as f64 {
        return Err(Error::spec(
            "fdm.layer_height_mm",
            format!(
                "{count} layers of {layer_mm} mm for a {height_mm:.1} mm tall part; at most {MAX_LAYERS}"
            ),
        ));
    }
    let mut out = Vec::with_capacity(count as usize);
    out.push(Layer {
        index: 0,
        print_z_mm: first_mm,
        slice_z_mm: 0.5 * first_mm.min(height_mm),
        height_mm: first_mm,
    });
    for i in 1..count as usize {
        let top = first_mm + i as f64 * layer_mm;
        out.push(Layer {
            index: i,
            print_z_mm: top,
            slice_z_mm: (top - 0.5 * layer_mm).min(height_mm - 1e-6),
            height_mm: layer_mm,
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layer_count_is_height_over_layer_height() {
        let l = plan(10.0, 0.2, 0.2).unwrap();
        assert_eq!(l.len(), 50);
        assert!((l[49].print_z_mm - 10.0).abs() < 1e-9);
        assert!((l[1].slice_z_mm - 0.3).abs() < 1e-12);
        let l = plan(10.05, 0.3, 0.2).unwrap();
        // 0.3 + 49 × 0.2 = 10.1.
        assert_eq!(l.len(), 50);
        assert!(plan(0.0, 0.2, 0.2).is_err());
        assert!(plan(1e9, 0.2, 0.2).is_err());
    }
}
