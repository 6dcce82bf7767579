//! A pattern grown on the shell as a relief field: its values resampled on
//! a regular (s, θ) grid, normalised to [0, 1], and the grid's peaks as
//! sites for spines.

use crate::error::{Error, Result};
use crate::pattern::SurfacePattern;
use crate::shell::relief::grid::GridField;
use crate::shell::surface::Surface;

/// Largest grid the relief samples a pattern on (cells across × rows
/// along); finer patterns are resampled down to it.
pub const MAX_GRID_COLS: usize = 1024;
pub const MAX_GRID_ROWS: usize = 4096;

/// Which simulated species raises the wall.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Species {
    /// The pigment (the activator of reaction–diffusion models).
    #[default]
    First,
    /// The second recorded species (the inhibitor or substrate).
    Second,
}

/// How the normalised values are shaped before they become heights.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shaping {
    pub species: Species,
    /// Values below `clamp[0]` count as 0 and above `clamp[1]` as 1.
    pub clamp: [f64; 2],
    /// 1 − v: the pigment's gaps are raised, as the first seed preferred.
    pub invert: bool,
}

/// The pattern's values of `species` on a grid over `surface`'s (s, θ)
/// ranges, each in [0, 1] after `shaping`.
pub fn pattern_grid(
    pattern: &SurfacePattern,
    surface: &dyn Surface,
    shaping: Shaping,
) -> Result<GridField> {
    let field = pattern.field();
    let values = match shaping.species {
        Species::First => field.values(),
        Species::Second => field.second_values().ok_or_else(|| {
            Error::spec(
                "relief.pattern.species",
                "this pattern model records one species only; use \"first\"",
            )
        })?,
    };
    let (lo, hi) = values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let span = if hi > lo { hi - lo } else { 1.0 };
    let [c0, c1] = shaping.clamp;
    let shape = |v: f64| {
        let x = (((v - lo) / span - c0) / (c1 - c0)).clamp(0.0, 1.0);
        if shaping.invert { 1.0 - x } else { x }
    };
    let cols = field.max_cells().clamp(4, MAX_GRID_COLS);
    let rows = field.rows().clamp(4, MAX_GRID_ROWS);
    let (t0, t1) = surface.theta_range();
    let wrap = pattern.wraps();
    let starts: Vec<usize> = (0..field.rows())
        .scan(0, |acc, r| {
            let start = *acc;
            *acc += field.cells(r);
            Some(start)
        })
        .collect();
    let row_of = |r: usize| &values[starts[r]..starts[r] + field.cells(r)];
    let mut grid = Vec::with_capacity(cols * rows);
    for j in 0..rows {
        let theta = t0 + (t1 - t0) * j as f64 / (rows - 1) as f64;
        let (_, rf) = pattern.coords(surface.s_range().0, theta);
        let r0 = rf.floor() as usize;
        let r1 = (r0 + 1).min(field.rows() - 1);
        let f = rf - r0 as f64;
        for i in 0..cols {
            let u = (i as f64 + 0.5) / cols as f64;
            let v = row_value(row_of(r0), u, wrap) * (1.0 - f) + row_value(row_of(r1), u, wrap) * f;
            grid.push(shape(v));
        }
    }
    // On a closed aperture the spline wraps even when the pattern's cells
    // do not (zero-flux ends): its last and first cells are then blended
    // over a cell or two rather than torn apart at the seam.
    Ok(GridField::new(
        grid,
        cols,
        surface.s_range(),
        (t0, t1),
        surface.s_closed(),
    ))
}

/// Linear interpolation of a row's cell-centred values at u ∈ [0, 1].
fn row_value(row: &[f64], u: f64, wrap: bool) -> f64 {
    let n = row.len();
    let x = u * n as f64 - 0.5;
    if wrap {
        let x = x.rem_euclid(n as f64);
        let i0 = (x.floor() as usize).min(n - 1);
        let t = x - i0 as f64;
        row[i0] * (1.0 - t) + row[(i0 + 1) % n] * t
    } else {
        let x = x.clamp(0.0, (n - 1) as f64);
        let i0 = (x.floor() as usize).min(n - 1);
        let t = x - i0 as f64;
        row[i0] * (1.0 - t) + row[(i0 + 1).min(n - 1)] * t
    }
}

/// Local maxima of a grid at or above `threshold` (strictly above their
/// eight neighbours on the left/up side and at least equal on the others,
/// so a plateau yields one peak), highest first, as (s, θ, value).
pub fn grid_peaks(grid: &GridField, threshold: f64) -> Vec<(f64, f64, f64)> {
    let (cols, rows) = grid.dims();
    let v = |i: i64, j: i64| grid.control(i, j);
    let mut peaks = Vec::new();
    for j in 0..rows as i64 {
        for i in 0..cols as i64 {
            let c = v(i, j);
            if c < threshold {
                continue;
            }
            let mut is_peak = true;
            'n: for dj in -1..=1 {
                for di in -1..=1 {
                    if (di, dj) == (0, 0) || !grid.has_control(i + di, j + dj) {
                        continue;
                    }
                    let o = v(i + di, j + dj);
                    let before = (dj, di) < (0, 0);
                    if o > c || (before && o == c) {
                        is_peak = false;
                        break 'n;
                    }
                }
            }
            if is_peak {
                let (s, t) = grid.control_position(i, j);
                peaks.push((s, t, c));
            }
        }
    }
    peaks.sort_by(|a, b| b.2.total_cmp(&a.2));
    peaks
}
