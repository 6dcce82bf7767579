//! A pattern laid on a shell: simulated in step with the shell's growth
//! ([`GrowthMap`]) and looked up by surface parameters (s, θ).

use super::colour::ColourMap;
use super::field::Field;
use super::growth::GrowthMap;
use super::spec::{Boundary, PatternSpec};
use crate::error::Result;
use crate::shell::surface::Surface;

/// A pattern laid on a surface in step with its growth, for the colour
/// writers and relief.
#[derive(Debug, Clone)]
pub struct SurfacePattern {
    field: Field,
    map: ColourMap,
    growth: GrowthMap,
    s_range: (f64, f64),
    wrap: bool,
}

impl SurfacePattern {
    /// Simulates `spec` with the aperture of `surface` (cells follow its
    /// perimeter, rows its arc length).
    pub fn new(spec: &PatternSpec, surface: &dyn Surface) -> Result<Self> {
        spec.validate()?;
        let growth = GrowthMap::new(surface, spec.rows, spec.cells)?;
        let field = super::sim::simulate_grown(spec, &growth)?;
        let map = ColourMap::new(&spec.colour, &field)?;
        Ok(SurfacePattern {
            field,
            map,
            growth,
            s_range: surface.s_range(),
            wrap: surface.s_closed() && spec.boundary == Boundary::Periodic,
        })
    }

    pub fn field(&self) -> &Field {
        &self.field
    }

    pub fn growth(&self) -> &GrowthMap {
        &self.growth
    }

    pub fn colour_map(&self) -> &ColourMap {
        &self.map
    }

    fn u(&self, s: f64) -> f64 {
        let (s0, s1) = self.s_range;
        let u = (s - s0) / (s1 - s0);
        if self.wrap {
            u.rem_euclid(1.0)
        } else {
            u.clamp(0.0, 1.0)
        }
    }

    fn nearest(&self, s: f64, theta: f64) -> (usize, usize) {
        let rows = self.field.rows();
        let r = (self.growth.row_at_theta(theta).round() as usize).min(rows - 1);
        let n = self.field.cells(r);
        let i = ((self.u(s) * n as f64).floor() as usize).min(n - 1);
        (r, i)
    }

    /// sRGB colour at (s, θ): the nearest cell of the nearest row.
    pub fn colour_at(&self, s: f64, theta: f64) -> [u8; 3] {
        let (r, i) = self.nearest(s, theta);
        self.map.colour(
            self.field.row(r)[i],
            self.field.second_row(r).map(|w| w[i]),
            self.field.rgb_row(r).map(|c| c[i]),
        )
    }

    /// Pigment at (s, θ) scaled to [0, 1] by the colour range, bilinear
    /// between cells and rows (for relief).
    pub fn value_at(&self, s: f64, theta: f64) -> f64 {
        let rows = self.field.rows();
        let rf = self
            .growth
            .row_at_theta(theta)
            .clamp(0.0, (rows - 1) as f64);
        let r0 = (rf.floor() as usize).min(rows - 1);
        let r1 = (r0 + 1).min(rows - 1);
        let f = rf - r0 as f64;
        let u = self.u(s);
        let at = |r: usize| {
            let row = self.field.row(r);
            let n = row.len();
            let x = u * n as f64 - 0.5;
            let (i0, i1, t) = if self.wrap {
                let x = x.rem_euclid(n as f64);
                let i0 = (x.floor() as usize).min(n - 1);
                (i0, (i0 + 1) % n, x - i0 as f64)
            } else {
                let x = x.clamp(0.0, (n - 1) as f64);
                let i0 = (x.floor() as usize).min(n - 1);
                (i0, (i0 + 1).min(n - 1), x - i0 as f64)
            };
            row[i0] * (1.0 - t) + row[i1] * t
        };
        let v = at(r0) * (1.0 - f) + at(r1) * f;
        self.map.normalise(v)
    }
}
