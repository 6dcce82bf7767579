//! Supports, per layer in 2-D. A layer overhangs where it reaches further
//! out than the layer below grown by h·tan(limit) (the limit measured from
//! the vertical). Overhangs are projected down to the bed, keeping a gap of
//! `z_gap_layers` under the part and over any part they land on, and a
//! horizontal gap from the part; the regions are filled with a grid of lines.

use super::poly::{self, Shapes};

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SupportParams {
    /// Steepest unsupported wall, from the vertical, rad.
    pub overhang_max_rad: f64,
    pub xy_gap_mm: f64,
    pub z_gap_layers: usize,
    /// Slivers of overhang narrower than this are ignored, mm.
    pub min_width_mm: f64,
}

/// Where one layer overhangs.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Overhang {
    pub region: Shapes,
    pub area_mm2: f64,
}

/// The overhang of every layer (the first rests on the bed).
pub fn overhangs(slices: &[Shapes], heights_mm: &[f64], p: &SupportParams) -> Vec<Overhang> {
    use rayon::prelude::*;
    (0..slices.len())
        .into_par_iter()
        .map(|i| {
            if i == 0 || slices[i].is_empty() {
                return Overhang::default();
            }
            let reach = heights_mm[i] * p.overhang_max_rad.tan();
            let below = poly::offset(&slices[i - 1], reach);
            // Slivers are dropped once, from the support regions.
            let region = poly::difference(&slices[i], &below);
            let area_mm2 = poly::area_mm2(&region).max(0.0);
            Overhang { region, area_mm2 }
        })
        .collect()
}

/// The support region of every layer, top down.
pub fn regions(
    slices: &[Shapes],
    overhangs: &[Overhang],
    p: &SupportParams,
    resolution_mm: f64,
) -> Vec<Shapes> {
    use rayon::prelude::*;
    let n = slices.len();
    let gap = p.z_gap_layers;
    // Keep clear of the part in each layer and the `gap` layers below
    // (support that lands on the part stops a gap above it): independent
    // per layer, so computed in parallel before the top-down pass.
    let keep_out: Vec<Shapes> = (0..n)
        .into_par_iter()
        .map(|i| {
            let below = (1..=gap.min(i)).map(|k| &slices[i - k]);
            let part = poly::union_all(std::iter::once(&slices[i]).chain(below));
            poly::offset(&part, p.xy_gap_mm)
        })
        .collect();
    let mut out: Vec<Shapes> = vec![Vec::new(); n];
    let mut carried: Shapes = Vec::new();
    for i in (0..n).rev() {
        // Overhangs of layer j need support up to layer j − 1 − gap.
        let j = i + 1 + gap;
        if j < n && !overhangs[j].region.is_empty() {
            carried = poly::union(&carried, &overhangs[j].region);
        }
        if carried.is_empty() {
            continue;
        }
        carried = poly::simplify_shapes(&poly::difference(&carried, &keep_out[i]), resolution_mm);
        // Pieces smaller than a line's square hold no support line.
        carried
            .retain(|s| poly::area_mm2(std::slice::from_ref(s)) >= p.min_width_mm * p.min_width_mm);
        out[i] = carried.clone();
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::slice::poly::{area_mm2, pt, union_contours};

    fn rect(x0: f64, x1: f64) -> Shapes {
        union_contours(&[vec![pt(x0, 0.0), pt(x1, 0.0), pt(x1, 10.0), pt(x0, 10.0)]])
    }

    fn params() -> SupportParams {
        SupportParams {
            overhang_max_rad: 45f64.to_radians(),
            xy_gap_mm: 0.5,
            z_gap_layers: 1,
            min_width_mm: 0.45,
        }
    }

    #[test]
    fn a_ledge_is_supported_down_to_the_bed_with_gaps() {
        // A 10 mm post with a 10 mm ledge from layer 20 on (a T).
        let slices: Vec<Shapes> = (0..30)
            .map(|i| {
                if i < 20 {
                    rect(0.0, 10.0)
                } else {
                    rect(0.0, 20.0)
                }
            })
            .collect();
        let h = vec![0.2; 30];
        let o = overhangs(&slices, &h, &params());
        // The ledge overhangs by 10 mm less the 0.2 mm a 45° wall may step.
        assert!((o[20].area_mm2 - 98.0).abs() < 0.1, "{}", o[20].area_mm2);
        assert!(o[21].area_mm2 < 1e-6);
        let s = regions(&slices, &o, &params(), 0.0125);
        // Support up to layer 18 (layer 19 is the z gap), 0.5 mm clear of the post.
        assert!(s[19].is_empty());
        let a = area_mm2(&s[18]);
        assert!((a - 10.0 * 9.5).abs() < 0.1, "{a}");
        assert!((area_mm2(&s[0]) - a).abs() < 1e-6);
        assert!(s[25].is_empty());
    }
}
