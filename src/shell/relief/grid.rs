//! A height field given on a grid — a pattern's cells across the aperture
//! and its rows along growth — made smooth: a uniform bicubic B-spline whose
//! control values are the grid values. The spline is C², so the displaced
//! surface has exact first and second derivatives of this interpolant
//! (not of the bilinear cells the colour writers use).

use crate::shell::relief::{HeightJet, HeightSource};

/// Values of the uniform cubic B-spline basis (the four weights of control
/// points i−1 … i+2 at fraction t of span i) and their first and second
/// derivatives in t.
fn basis(t: f64) -> ([f64; 4], [f64; 4], [f64; 4]) {
    let (t2, t3, u) = (t * t, t * t * t, 1.0 - t);
    (
        [
            u * u * u / 6.0,
            (3.0 * t3 - 6.0 * t2 + 4.0) / 6.0,
            (-3.0 * t3 + 3.0 * t2 + 3.0 * t + 1.0) / 6.0,
            t3 / 6.0,
        ],
        [
            -u * u / 2.0,
            (3.0 * t2 - 4.0 * t) / 2.0,
            (-3.0 * t2 + 2.0 * t + 1.0) / 2.0,
            t2 / 2.0,
        ],
        [u, 3.0 * t - 2.0, 1.0 - 3.0 * t, t],
    )
}

/// A bicubic B-spline over (s, θ): `cols` control values across s (cell
/// centres, periodic when `s_periodic`) and `rows` along θ (row j at
/// θ0 + j·(θ1 − θ0)/(rows − 1)), clamped beyond the ends.
#[derive(Debug, Clone)]
pub struct GridField {
    values: Vec<f64>,
    cols: usize,
    rows: usize,
    s_range: (f64, f64),
    theta_range: (f64, f64),
    s_periodic: bool,
}

impl GridField {
    /// `values` row-major (`rows` × `cols`); both at least 1.
    pub fn new(
        values: Vec<f64>,
        cols: usize,
        s_range: (f64, f64),
        theta_range: (f64, f64),
        s_periodic: bool,
    ) -> GridField {
        assert!(cols > 0 && !values.is_empty() && values.len().is_multiple_of(cols));
        let rows = values.len() / cols;
        GridField {
            values,
            cols,
            rows,
            s_range,
            theta_range,
            s_periodic,
        }
    }

    /// (columns, rows) of control values.
    pub fn dims(&self) -> (usize, usize) {
        (self.cols, self.rows)
    }

    /// True when control (i, j) exists (any i when s is periodic).
    pub fn has_control(&self, i: i64, j: i64) -> bool {
        (0..self.rows as i64).contains(&j)
            && (self.s_periodic || (0..self.cols as i64).contains(&i))
    }

    /// Control value (i, j), i wrapped or clamped as the spline reads it.
    pub fn control(&self, i: i64, j: i64) -> f64 {
        self.values[self.row(j) * self.cols + self.col(i)]
    }

    /// (s, θ) where control (i, j) sits.
    pub fn control_position(&self, i: i64, j: i64) -> (f64, f64) {
        let (s0, s1) = self.s_range;
        let (t0, t1) = self.theta_range;
        let s = s0 + (s1 - s0) * (i as f64 + 0.5) / self.cols as f64;
        let t = t0 + (t1 - t0) * j as f64 / (self.rows.max(2) - 1) as f64;
        (s, t)
    }

    /// Span index, fraction and d(grid)/d(parameter) along s.
    fn locate_s(&self, s: f64) -> (i64, f64, f64) {
        let (s0, s1) = self.s_range;
        let scale = self.cols as f64 / (s1 - s0);
        // Control value i sits at the centre of cell i.
        let x = (s - s0) * scale - 0.5;
        let xf = x.floor();
        (xf as i64, x - xf, scale)
    }

    fn locate_theta(&self, theta: f64) -> (i64, f64, f64) {
        let (t0, t1) = self.theta_range;
        let scale = (self.rows.max(2) - 1) as f64 / (t1 - t0);
        let y = (theta - t0) * scale;
        let yf = y.floor();
        (yf as i64, y - yf, scale)
    }

    fn col(&self, i: i64) -> usize {
        let n = self.cols as i64;
        if self.s_periodic {
            i.rem_euclid(n) as usize
        } else {
            i.clamp(0, n - 1) as usize
        }
    }

    fn row(&self, j: i64) -> usize {
        j.clamp(0, self.rows as i64 - 1) as usize
    }
}

impl HeightSource for GridField {
    fn height(&self, s: f64, theta: f64) -> HeightJet {
        let (i, tx, kx) = self.locate_s(s);
        let (j, ty, ky) = self.locate_theta(theta);
        let (bx, dbx, ddbx) = basis(tx);
        let (by, dby, ddby) = basis(ty);
        let mut jet = HeightJet::default();
        for (b, &wy) in by.iter().enumerate() {
            let row = self.row(j - 1 + b as i64) * self.cols;
            let (mut v, mut vx, mut vxx) = (0.0, 0.0, 0.0);
            for a in 0..4 {
                let c = self.values[row + self.col(i - 1 + a as i64)];
                v += bx[a] * c;
                vx += dbx[a] * c;
                vxx += ddbx[a] * c;
            }
            jet.h += wy * v;
            jet.ds += wy * vx;
            jet.dss += wy * vxx;
            jet.dtheta += dby[b] * v;
            jet.dstheta += dby[b] * vx;
            jet.dthetatheta += ddby[b] * v;
        }
        HeightJet {
            h: jet.h,
            ds: jet.ds * kx,
            dtheta: jet.dtheta * ky,
            dss: jet.dss * kx * kx,
            dstheta: jet.dstheta * kx * ky,
            dthetatheta: jet.dthetatheta * ky * ky,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn basis_is_a_partition_of_unity_with_zero_derivative_sums() {
        for k in 0..=10 {
            let (b, db, ddb) = basis(k as f64 / 10.0);
            assert!((b.iter().sum::<f64>() - 1.0).abs() < 1e-15);
            assert!(db.iter().sum::<f64>().abs() < 1e-14);
            assert!(ddb.iter().sum::<f64>().abs() < 1e-14);
        }
    }

    #[test]
    fn a_constant_grid_gives_that_constant_and_no_slope() {
        let g = GridField::new(vec![0.7; 5 * 4], 5, (0.0, 1.0), (0.0, 2.0), true);
        let h = g.height(0.33, 1.1);
        assert!((h.h - 0.7).abs() < 1e-14);
        assert!(h.ds.abs() < 1e-13 && h.dtheta.abs() < 1e-13);
    }

    #[test]
    fn a_linear_ramp_along_theta_is_reproduced_inside_the_grid() {
        // Cubic B-splines reproduce linear functions exactly away from the
        // clamped ends.
        let (cols, rows) = (3, 11);
        let values: Vec<f64> = (0..rows)
            .flat_map(|j| std::iter::repeat_n(j as f64 * 0.5, cols))
            .collect();
        let g = GridField::new(values, cols, (0.0, 1.0), (0.0, 10.0), false);
        let h = g.height(0.5, 4.3);
        assert!((h.h - 4.3 * 0.5).abs() < 1e-13, "{}", h.h);
        assert!((h.dtheta - 0.5).abs() < 1e-13);
        assert!(h.dthetatheta.abs() < 1e-12);
    }

    #[test]
    fn derivatives_agree_with_central_differences() {
        let values: Vec<f64> = (0..7 * 9)
            .map(|k| ((k * 37 % 11) as f64 * 0.3).sin())
            .collect();
        let g = GridField::new(values, 7, (-1.0, 2.0), (0.0, 5.0), true);
        for (s, t) in [(0.1, 1.3), (1.7, 3.9), (-0.8, 0.6)] {
            crate::shell::relief::assert_jet_matches_differences(&g, s, t, 1e-5, 1e-6);
        }
    }
}
