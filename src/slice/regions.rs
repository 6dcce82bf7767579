//! Which part of each layer's infill region is solid (skin) and which is
//! sparse. A point is sparse only when the material of the `top` layers
//! above and the `bottom` layers below all cover it; anything nearer an
//! exposed surface (or within the first/last layers) is solid. Solid bits
//! narrower than a line are left sparse (slivers along sloped walls).

use super::poly::{self, Shapes};
use rayon::prelude::*;

/// A layer's infill split.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FillRegions {
    pub solid: Shapes,
    pub sparse: Shapes,
}

/// Splits each layer's `fill` into solid and sparse, from the layers'
/// material `slices`.
pub fn classify(
    slices: &[Shapes],
    fill: &[Shapes],
    top_layers: usize,
    bottom_layers: usize,
    spacing_mm: f64,
) -> Vec<FillRegions> {
    let n = slices.len();
    (0..n)
        .into_par_iter()
        .map(|i| {
            let f = &fill[i];
            if f.is_empty() {
                return FillRegions::default();
            }
            // Layers outside the part are empty: the core is empty there.
            let above_ok = i + top_layers < n;
            let below_ok = i >= bottom_layers;
            let core = if above_ok && below_ok {
                let mut core = f.clone();
                for k in (1..=top_layers)
                    .map(|k| i + k)
                    .chain((1..=bottom_layers).map(|k| i - k))
                {
                    core = poly::intersection_near(&core, &slices[k]);
                    if core.is_empty() {
                        break;
                    }
                }
                core
            } else {
                Vec::new()
            };
            let solid = poly::difference(f, &core);
            if solid.is_empty() {
                return FillRegions {
                    solid,
                    sparse: f.clone(),
                };
            }
            let solid = poly::opening(&solid, 0.5 * spacing_mm);
            let solid = poly::intersection(&solid, f);
            let sparse = poly::difference(f, &solid);
            FillRegions { solid, sparse }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::slice::poly::{area_mm2, pt, union_contours};

    fn sq(side: f64) -> Shapes {
        union_contours(&[vec![
            pt(0.0, 0.0),
            pt(side, 0.0),
            pt(side, side),
            pt(0.0, side),
        ]])
    }

    #[test]
    fn a_column_is_solid_at_both_ends_and_sparse_between() {
        let slices: Vec<Shapes> = (0..10).map(|_| sq(10.0)).collect();
        let fill = slices.clone();
        let r = classify(&slices, &fill, 3, 2, 0.4);
        let solid: Vec<bool> = r.iter().map(|x| area_mm2(&x.solid) > 99.0).collect();
        assert_eq!(
            solid,
            [
                true, true, false, false, false, false, false, true, true, true
            ]
        );
        assert!(area_mm2(&r[4].sparse) > 99.0);
    }

    #[test]
    fn an_overhanging_step_makes_the_layer_under_it_uncovered_part_solid() {
        // Layers 0..5 are 10 mm squares, 5..10 are 20 mm squares: the wider
        // layers' first `bottom` layers are solid outside the 10 mm square.
        let slices: Vec<Shapes> = (0..10)
            .map(|i| sq(if i < 5 { 10.0 } else { 20.0 }))
            .collect();
        let r = classify(&slices, &slices, 1, 2, 0.4);
        assert!((area_mm2(&r[5].solid) - 300.0).abs() < 1e-3);
        assert!((area_mm2(&r[6].solid) - 300.0).abs() < 1e-3);
        assert!(area_mm2(&r[7].solid) < 1e-6);
        // The layer under the step is covered above: sparse.
        assert!(area_mm2(&r[3].solid) < 1e-6);
    }
}
