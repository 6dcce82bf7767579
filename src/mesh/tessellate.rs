//! Parameter grids for tessellation: samples along the aperture chosen from
//! a chord tolerance, and steps along growth chosen so triangles stay near
//! equilateral from apex to lip.

use crate::error::{Error, Result};
use crate::shell::spec::{MeshSpec, ShellSpec};
use crate::shell::surface::Surface;
use rayon::prelude::*;

/// Shortest edge the θ-step planning assumes, in mm; keeps a zero-radius
/// apex from asking for infinitely many rows.
const MIN_EDGE_MM: f64 = 0.005;
/// Fine samples used to measure curvature along the aperture: ten or more
/// per interval of a loop of 200 points (4096 gave the same columns on the
/// bare presets and every preset's edges within the tolerance either way,
/// at half the cost of planning a relieved wall).
const CURVATURE_SAMPLES: usize = 2048;
/// θ samples per turn used to plan the rows: a rib 6° wide is seen by 17
/// (ribs and nodules are given per turn, so the planner's resolution is an
/// angle), within [`ROW_PLAN_SAMPLES_MIN`, `ROW_PLAN_SAMPLES_MAX`].
const ROW_PLAN_SAMPLES_PER_TURN: f64 = 1024.0;
const ROW_PLAN_SAMPLES_MIN: usize = 4096;
const ROW_PLAN_SAMPLES_MAX: usize = 8192;
/// Aperture samples per parallel task when planning s (a few tasks per
/// thread, each walking the rows).
const APERTURE_CHUNK: usize = 256;
/// θ samples of the first, rough row plan (it only picks the rows the
/// aperture samples are planned on).
const ROUGH_ROW_PLAN_SAMPLES: usize = 2048;
/// Share of the chord tolerance each direction of the grid may use: a
/// quad's diagonal bends by about the sum of its two sides' sagittas (on a
/// convex patch), and the diagonal must keep within the tolerance too.
const DIRECTION_SHARE: f64 = 0.5;
/// Rows the aperture samples are planned from: a subsample of the planned
/// rows (which crowd where relief bends the surface along growth), so relief
/// anywhere along growth is seen.
const S_PLAN_ROWS: usize = 128;

/// How finely to tessellate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TessellationOptions {
    /// Largest distance between a chord and the analytic curve, in mm.
    pub chord_tol_mm: f64,
    /// Refuse to build more triangles than this...
    pub max_triangles: u64,
    /// ...unless a coarser tolerance (up to
    /// [`MAX_COARSENED_CHORD_TOL_MM`](crate::tolerances::MAX_COARSENED_CHORD_TOL_MM))
    /// brings the mesh within it.
    pub coarsen: bool,
}

impl TessellationOptions {
    pub const DEFAULT: TessellationOptions = TessellationOptions {
        chord_tol_mm: crate::tolerances::DEFAULT_CHORD_TOL_MM,
        max_triangles: crate::shell::spec::DEFAULT_MAX_TRIANGLES,
        coarsen: true,
    };

    pub fn from_spec(spec: &ShellSpec) -> Self {
        let MeshSpec {
            chord_tol_mm: _,
            max_triangles,
            coarsen,
        } = spec.mesh;
        TessellationOptions {
            chord_tol_mm: spec.mesh.chord_tol(),
            max_triangles,
            coarsen,
        }
    }

    pub fn with_tolerance(self, chord_tol_mm: f64) -> Self {
        TessellationOptions {
            chord_tol_mm,
            ..self
        }
    }
}

impl Default for TessellationOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// The sampling of a surface's parameter domain.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// Samples of s along the aperture. For an open curve both ends are
    /// included; for a closed one the last sample precedes the wrap.
    pub s: Vec<f64>,
    /// Points inserted on the straight chord that closes an open aperture
    /// (0 for closed apertures).
    pub chord_points: usize,
    /// Rows along growth, from θ start to θ end inclusive.
    pub theta: Vec<f64>,
}

impl Grid {
    /// Points around one closed loop (aperture samples + chord points).
    pub fn loop_len(&self) -> usize {
        self.s.len() + self.chord_points
    }
}

/// Plans the grid of `surface` for the given tolerance.
pub fn plan_grid(surface: &dyn Surface, opts: &TessellationOptions) -> Result<Grid> {
    if !(opts.chord_tol_mm.is_finite() && opts.chord_tol_mm > 0.0) {
        return Err(Error::spec(
            "mesh.chord_tol_mm",
            "must be a positive number",
        ));
    }
    let tol = DIRECTION_SHARE * opts.chord_tol_mm;
    let (t0, t1) = surface.theta_range();
    let closed = surface.s_closed();
    // Two passes: a first plan of the rows from samples planned on three
    // rows, then the samples again from a spread of those rows, then the
    // rows for the final samples.
    let first = aperture_samples(surface, &[t1, t0 + 0.5 * (t1 - t0), t0], tol, closed);
    let rough = row_samples(
        surface,
        &first,
        loop_len(surface, &first, t1),
        (t0, t1),
        opts.chord_tol_mm,
        ROUGH_ROW_PLAN_SAMPLES,
    )?;
    let stride = rough.len().div_ceil(S_PLAN_ROWS).max(1);
    let mut plan_rows: Vec<f64> = rough.iter().copied().step_by(stride).collect();
    plan_rows.push(t1);
    let s = aperture_samples(surface, &plan_rows, tol, closed);
    let chord_points = chord_points(surface, &s, t1);
    let loop_len = s.len() + chord_points;
    let theta = row_samples(
        surface,
        &s,
        loop_len,
        (t0, t1),
        opts.chord_tol_mm,
        row_plan_samples(t1 - t0),
    )?;

    // The outer wall alone: two triangles per grid point (the solid adds
    // the inner wall's share once it knows where the cavity runs).
    check_triangle_budget(2 * loop_len as u64 * theta.len() as u64, opts)?;
    Ok(Grid {
        s,
        chord_points,
        theta,
    })
}

/// θ samples of the final row plan over a θ span (radians).
fn row_plan_samples(span: f64) -> usize {
    (span / std::f64::consts::TAU * ROW_PLAN_SAMPLES_PER_TURN)
        .ceil()
        .clamp(ROW_PLAN_SAMPLES_MIN as f64, ROW_PLAN_SAMPLES_MAX as f64) as usize
}

/// Points on the chord of an open aperture: spaced like the aperture's.
fn chord_points(surface: &dyn Surface, s: &[f64], theta: f64) -> usize {
    if surface.s_closed() {
        return 0;
    }
    let (a, b) = (
        surface.point(s[0], theta),
        surface.point(s[s.len() - 1], theta),
    );
    let spacing = mean_spacing(surface, s, theta);
    let segments = (a.distance(b) / spacing.max(1e-12)).ceil().max(2.0);
    segments as usize - 1
}

/// The largest x ≥ 0 with a·x² + b·x + c ≤ 0 (a, b ≥ 0, c < 0): the
/// longest step along θ that keeps the bend within the budget.
fn max_theta_step(a: f64, b: f64, c: f64) -> f64 {
    if a <= 1e-300 {
        return if b <= 1e-300 { f64::INFINITY } else { -c / b };
    }
    // The root of the quadratic, in the cancellation-free form.
    let disc = (b * b - 4.0 * a * c).sqrt();
    -2.0 * c / (b + disc)
}

fn loop_len(surface: &dyn Surface, s: &[f64], theta: f64) -> usize {
    s.len() + chord_points(surface, s, theta)
}

/// Refuses a mesh of `estimate` triangles over the budget, naming the knobs.
pub fn check_triangle_budget(estimate: u64, opts: &TessellationOptions) -> Result<()> {
    if estimate > opts.max_triangles {
        return Err(Error::TriangleBudget {
            chord_tol_mm: opts.chord_tol_mm,
            estimate,
            max_triangles: opts.max_triangles,
        });
    }
    Ok(())
}

/// s samples that keep every chord within `tol` of the curve on the given
/// rows: a chord over Δs misses the curve's point at the parameter midpoint
/// by |∂²p/∂s²|·Δs²/8 (the sagitta, plus the drift of an uneven parameter),
/// so samples are spread with density √(|∂²p/∂s²| / 8tol) per unit of s.
fn aperture_samples(surface: &dyn Surface, rows: &[f64], tol: f64, closed: bool) -> Vec<f64> {
    let (s0, s1) = surface.s_range();
    let n = CURVATURE_SAMPLES;
    let h = (s1 - s0) / n as f64;
    // Chunks of s in parallel, each visiting the rows one at a time: a
    // surface's per-row work (θ factors, rib trains, the spines a row
    // meets) is then done once per row and chunk, not once per sample.
    let mut density = vec![0.0f64; n + 1];
    density
        .par_chunks_mut(APERTURE_CHUNK)
        .enumerate()
        .for_each(|(c, chunk)| {
            for &t in rows {
                for (i, d) in chunk.iter_mut().enumerate() {
                    let s = s0 + h * (c * APERTURE_CHUNK + i) as f64;
                    let pss = surface.plan_jet(s, t).dss;
                    *d = d.max((pss.length() / (8.0 * tol)).sqrt());
                }
            }
        });
    // Flat stretches still get points: at least as many as a circle of the
    // same perimeter would need.
    let perimeter: f64 = rows
        .par_iter()
        .map(|&t| crate::shell::surface::aperture_perimeter(surface, t, 512))
        .reduce(|| 0.0, f64::max);
    let floor = if perimeter > 0.0 {
        let kappa = std::f64::consts::TAU / perimeter;
        (kappa / (8.0 * tol)).sqrt() * perimeter / (s1 - s0)
    } else {
        0.0
    };
    let mut cum = vec![0.0; n + 1];
    for k in 1..=n {
        let (a, b) = (density[k - 1].max(floor), density[k].max(floor));
        cum[k] = cum[k - 1] + 0.5 * (a + b) * h;
    }
    let total = cum[n];
    let min_segments = if closed { 12 } else { 6 };
    let segments = (total.ceil() as usize).max(min_segments);
    let count = if closed { segments } else { segments + 1 };
    invert_cumulative(&cum, s0, h, segments, count)
}

/// `count` parameters spaced evenly in the cumulative measure `cum`
/// (sampled every `h` from `x0`), `segments` intervals in all.
fn invert_cumulative(cum: &[f64], x0: f64, h: f64, segments: usize, count: usize) -> Vec<f64> {
    let total = cum[cum.len() - 1];
    let mut out = Vec::with_capacity(count);
    let mut k = 0;
    for i in 0..count {
        let target = total * i as f64 / segments as f64;
        while k + 2 < cum.len() && cum[k + 1] < target {
            k += 1;
        }
        let span = cum[k + 1] - cum[k];
        let f = if span > 0.0 {
            ((target - cum[k]) / span).clamp(0.0, 1.0)
        } else {
            0.0
        };
        out.push(x0 + h * (k as f64 + f));
    }
    out
}

fn mean_spacing(surface: &dyn Surface, s: &[f64], theta: f64) -> f64 {
    let pts: Vec<_> = s.iter().map(|&si| surface.point(si, theta)).collect();
    let len: f64 = pts.windows(2).map(|w| w[0].distance(w[1])).sum();
    len / (s.len() - 1).max(1) as f64
}

/// Rows along θ: the step at each θ is the mean edge along the aperture
/// divided by the mean speed |∂p/∂θ|, so quads are near square everywhere;
/// where the surface bends along growth or twists (ribs, nodules), rows are
/// added until every edge of a quad — along θ and the diagonal — keeps
/// within the tolerance: |p_ss|Δs² + 2|p_sθ|ΔsΔθ + |p_θθ|Δθ² ≤ 8·tol, with
/// Δs the grid's own spacing at that column.
fn row_samples(
    surface: &dyn Surface,
    s: &[f64],
    loop_len: usize,
    (t0, t1): (f64, f64),
    tol: f64,
    n: usize,
) -> Result<Vec<f64>> {
    let h = (t1 - t0) / n as f64;
    let stride = (s.len() / 32).max(1);
    // Columns, with the parameter spacing of the grid around each.
    let cols: Vec<(f64, f64)> = (0..s.len())
        .step_by(stride)
        .map(|i| {
            let (a, b) = (s[i.saturating_sub(1)], s[(i + 1).min(s.len() - 1)]);
            let steps = (i + 1).min(s.len() - 1) - i.saturating_sub(1);
            (s[i], (b - a) / steps.max(1) as f64)
        })
        .collect();
    let rows_per_radian: Vec<f64> = (0..=n)
        .into_par_iter()
        .map(|k| {
            let t = t0 + h * k as f64;
            // One jet per column: the point, the speed along θ and the
            // second derivatives the bend budget needs.
            let jets: Vec<_> = cols
                .iter()
                .map(|&(si, _)| surface.plan_jet(si, t))
                .collect();
            let mut perimeter: f64 = jets.windows(2).map(|w| w[0].p.distance(w[1].p)).sum();
            if let (Some(a), Some(b)) = (jets.first(), jets.last()) {
                // The wrap (closed) or the chord (open): either way the loop closes.
                perimeter += a.p.distance(b.p);
            }
            let speed = jets.iter().map(|q| q.dtheta.length()).sum::<f64>() / jets.len() as f64;
            let edge = (perimeter / loop_len as f64).max(MIN_EDGE_MM);
            let bending = cols
                .iter()
                .zip(&jets)
                .map(|(&(_, ds), jet)| {
                    let ptt = jet.dthetatheta.length();
                    let pst = jet.dstheta.length();
                    let pss = jet.dss.length();
                    // A column already over budget along s gets an eighth of
                    // the budget along θ: a fine step rather than none.
                    let left = (pss * ds * ds - 8.0 * tol).min(-tol);
                    1.0 / max_theta_step(ptt, 2.0 * pst * ds.abs(), left)
                })
                .fold(0.0, f64::max);
            (speed / edge).max(bending)
        })
        .collect();
    if rows_per_radian.iter().any(|r| !r.is_finite()) {
        return Err(Error::Geometry(
            "the surface is not finite over its θ range".into(),
        ));
    }
    let mut cum = vec![0.0; n + 1];
    for k in 1..=n {
        cum[k] = cum[k - 1] + 0.5 * (rows_per_radian[k - 1] + rows_per_radian[k]) * h;
    }
    let segments = (cum[n].ceil() as usize).max(2);
    let mut theta = invert_cumulative(&cum, t0, h, segments, segments + 1);
    // Exact ends, whatever rounding did.
    theta[0] = t0;
    theta[segments] = t1;
    Ok(theta)
}
