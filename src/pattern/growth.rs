//! Growth coupling: pattern time runs along the shell in step with its
//! growth. Rows are spaced by equal arc length of the aperture's centre
//! curve, and each row has as many cells as the aperture's real perimeter
//! holds, so the aperture gains cells, and the pattern new stripes, as it
//! widens.

use crate::error::{Error, Result};
use crate::shell::surface::{Surface, aperture_perimeter};

/// θ samples of the arc-length table of the centre curve.
pub const ARC_SAMPLES: usize = 4096;
/// Aperture points averaged into the centre of the aperture.
pub const CENTRE_SAMPLES: usize = 64;
/// Chords used to measure the aperture perimeter.
pub const PERIMETER_CHORDS: usize = 256;

/// Pattern row ↔ coiling angle θ, and the cell count of each row.
#[derive(Debug, Clone)]
pub struct GrowthMap {
    theta_table: Vec<f64>,
    arc_table_mm: Vec<f64>,
    /// d(arc)/dθ at the table points, for cubic Hermite interpolation.
    speed_table: Vec<f64>,
    row_theta: Vec<f64>,
    row_cells: Vec<usize>,
    row_perimeter_mm: Vec<f64>,
}

/// Speed |c′(θ)| of the aperture's centre c(θ) = mean of p(sᵢ, θ); its
/// derivative is the mean of the exact ∂p/∂θ.
fn centre_speed(surface: &dyn Surface, theta: f64) -> f64 {
    let (s0, s1) = surface.s_range();
    let n = CENTRE_SAMPLES;
    let mut d = glam::DVec3::ZERO;
    for i in 0..n {
        // Closed curves: n distinct points; open ones: both ends included.
        let t = if surface.s_closed() {
            i as f64 / n as f64
        } else {
            i as f64 / (n - 1) as f64
        };
        d += surface.eval(s0 + (s1 - s0) * t, theta).dtheta;
    }
    (d / n as f64).length()
}

impl GrowthMap {
    /// `rows` pattern rows over the surface's θ range, with `cells_at_end`
    /// cells at the final (last-row) aperture.
    pub fn new(surface: &dyn Surface, rows: usize, cells_at_end: usize) -> Result<Self> {
        let (t0, t1) = surface.theta_range();
        if !(t0.is_finite() && t1.is_finite() && t1 > t0) {
            return Err(Error::Geometry(format!(
                "growth map needs a finite θ range, got [{t0}, {t1}]"
            )));
        }
        if rows == 0 || cells_at_end < 3 {
            return Err(Error::spec(
                "pattern.cells",
                "growth coupling needs at least one row and three cells",
            ));
        }
        let m = ARC_SAMPLES;
        let theta_table: Vec<f64> = (0..=m)
            .map(|k| t0 + (t1 - t0) * k as f64 / m as f64)
            .collect();
        let speed: Vec<f64> = theta_table
            .iter()
            .map(|&t| centre_speed(surface, t))
            .collect();
        let h = (t1 - t0) / m as f64;
        let mut arc = Vec::with_capacity(m + 1);
        arc.push(0.0);
        for k in 0..m {
            // Simpson on each interval with its midpoint.
            let mid = centre_speed(surface, theta_table[k] + 0.5 * h);
            arc.push(arc[k] + h / 6.0 * (speed[k] + 4.0 * mid + speed[k + 1]));
        }
        let total = arc[m];
        if !(total.is_finite() && total > 0.0) {
            return Err(Error::Geometry(
                "the aperture's centre does not move with θ; cannot map growth".into(),
            ));
        }
        let mut map = GrowthMap {
            theta_table,
            arc_table_mm: arc,
            speed_table: speed,
            row_theta: Vec::with_capacity(rows),
            row_cells: Vec::with_capacity(rows),
            row_perimeter_mm: Vec::with_capacity(rows),
        };
        for r in 0..rows {
            let target = if rows == 1 {
                total
            } else {
                total * r as f64 / (rows - 1) as f64
            };
            let th = map.theta_at_arc(target);
            map.row_theta.push(th);
            map.row_perimeter_mm
                .push(aperture_perimeter(surface, th, PERIMETER_CHORDS));
        }
        let p_end = *map.row_perimeter_mm.last().expect("rows > 0");
        if !(p_end.is_finite() && p_end > 0.0) {
            return Err(Error::Geometry("the final aperture has no length".into()));
        }
        map.row_cells = map
            .row_perimeter_mm
            .iter()
            .map(|&p| ((cells_at_end as f64 * p / p_end).round() as usize).max(3))
            .collect();
        Ok(map)
    }

    pub fn rows(&self) -> usize {
        self.row_theta.len()
    }

    /// Coiling angle of row `r`.
    pub fn theta_at_row(&self, r: usize) -> f64 {
        self.row_theta[r]
    }

    pub fn cells_at_row(&self, r: usize) -> usize {
        self.row_cells[r]
    }

    pub fn cells_per_row(&self) -> &[usize] {
        &self.row_cells
    }

    /// Aperture scale of row `r` relative to the last row, P(θ_r)/P(θ_end).
    pub fn scale_at_row(&self, r: usize) -> f64 {
        self.row_perimeter_mm[r] / self.row_perimeter_mm[self.rows() - 1]
    }

    /// Diffusion factors 1/scale² per row (for `growth = "scale-diffusion"`).
    pub fn diffusion_factors(&self) -> Vec<f64> {
        (0..self.rows())
            .map(|r| 1.0 / (self.scale_at_row(r) * self.scale_at_row(r)))
            .collect()
    }

    /// Aperture perimeter at row `r`, mm.
    pub fn perimeter_at_row_mm(&self, r: usize) -> f64 {
        self.row_perimeter_mm[r]
    }

    /// Arc length of the centre curve over the whole θ range, mm.
    pub fn total_arc_mm(&self) -> f64 {
        *self.arc_table_mm.last().expect("non-empty")
    }

    /// Arc length of the centre curve from the start to θ, mm (clamped).
    pub fn arc_at_theta_mm(&self, theta: f64) -> f64 {
        self.arc_and_speed(theta).0
    }

    /// Cubic Hermite interpolation of the arc table (exact derivatives at
    /// the nodes), and the interpolated speed.
    fn arc_and_speed(&self, theta: f64) -> (f64, f64) {
        let t = &self.theta_table;
        let (t0, t1) = (t[0], t[t.len() - 1]);
        let x = ((theta - t0) / (t1 - t0)).clamp(0.0, 1.0) * (t.len() - 1) as f64;
        let k = (x.floor() as usize).min(t.len() - 2);
        let f = x - k as f64;
        let h = t[k + 1] - t[k];
        let (p0, p1) = (self.arc_table_mm[k], self.arc_table_mm[k + 1]);
        let (m0, m1) = (self.speed_table[k] * h, self.speed_table[k + 1] * h);
        let (f2, f3) = (f * f, f * f * f);
        let arc = (2.0 * f3 - 3.0 * f2 + 1.0) * p0
            + (f3 - 2.0 * f2 + f) * m0
            + (-2.0 * f3 + 3.0 * f2) * p1
            + (f3 - f2) * m1;
        let d = (6.0 * f2 - 6.0 * f) * p0
            + (3.0 * f2 - 4.0 * f + 1.0) * m0
            + (-6.0 * f2 + 6.0 * f) * p1
            + (3.0 * f2 - 2.0 * f) * m1;
        (arc, d / h)
    }

    fn theta_at_arc(&self, arc: f64) -> f64 {
        let a = &self.arc_table_mm;
        let k = a.partition_point(|&x| x < arc).clamp(1, a.len() - 1);
        let (l0, l1) = (a[k - 1], a[k]);
        let f = if l1 > l0 { (arc - l0) / (l1 - l0) } else { 0.0 };
        let (lo, hi) = (self.theta_table[k - 1], self.theta_table[k]);
        let mut th = lo + f.clamp(0.0, 1.0) * (hi - lo);
        // Newton on the Hermite interpolant, kept inside the interval.
        for _ in 0..4 {
            let (v, d) = self.arc_and_speed(th);
            if d > 0.0 {
                th = (th - (v - arc) / d).clamp(lo, hi);
            }
        }
        th
    }

    /// Fractional pattern row at θ (0 at the apex, rows − 1 at the lip).
    pub fn row_at_theta(&self, theta: f64) -> f64 {
        let rows = self.rows();
        if rows <= 1 {
            return 0.0;
        }
        self.arc_at_theta_mm(theta) / self.total_arc_mm() * (rows - 1) as f64
    }
}
