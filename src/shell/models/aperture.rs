//! User-given aperture curves: a list of 2-D points, or an SVG path `d`
//! string traced from a photo, smoothed into a uniform cubic B-spline
//! (periodic when the curve is closed).

use super::curve::{CurveJet, GeneratingCurve};
use crate::error::{Error, Result};
use std::f64::consts::TAU;

/// Points per flattened Bézier segment of an SVG path.
const SVG_FLATTEN_STEPS: usize = 32;
/// Control points an SVG outline is resampled to (uniform in arc length).
const SVG_CONTROL_POINTS: usize = 96;

/// A smoothed aperture curve, normalised to its centroid with a largest
/// radius of 1, so the shell model sets its size.
///
/// Closed curves run over s ∈ [0, 2π); open ones over s ∈ [0, 1].
#[derive(Debug, Clone, PartialEq)]
pub struct SplineAperture {
    control: Vec<[f64; 2]>,
    closed: bool,
}

impl SplineAperture {
    /// Builds the spline from control points; `field` names the spec field
    /// for error messages.
    pub fn from_points(points: &[[f64; 2]], closed: bool, field: &str) -> Result<Self> {
        let mut pts: Vec<[f64; 2]> = Vec::with_capacity(points.len());
        for (i, p) in points.iter().enumerate() {
            if !p[0].is_finite() || !p[1].is_finite() {
                return Err(Error::spec(
                    format!("{field}[{i}]"),
                    "must be finite numbers",
                ));
            }
            // Consecutive duplicates would make a zero-length span.
            if pts.last() != Some(p) {
                pts.push(*p);
            }
        }
        if closed && pts.len() > 1 && pts.first() == pts.last() {
            pts.pop();
        }
        let min = if closed { 3 } else { 2 };
        if pts.len() < min {
            return Err(Error::spec(
                field,
                format!(
                    "needs at least {min} distinct points for a {} curve",
                    kind(closed)
                ),
            ));
        }
        let n = pts.len() as f64;
        let (cx, cy) = pts
            .iter()
            .fold((0.0, 0.0), |(x, y), p| (x + p[0] / n, y + p[1] / n));
        let rmax = pts
            .iter()
            .map(|p| (p[0] - cx).hypot(p[1] - cy))
            .fold(0.0, f64::max);
        if rmax <= 0.0 {
            return Err(Error::spec(field, "all points coincide"));
        }
        let control = pts
            .iter()
            .map(|p| [(p[0] - cx) / rmax, (p[1] - cy) / rmax])
            .collect();
        let spline = SplineAperture { control, closed };
        spline.check_not_degenerate(field)?;
        Ok(spline)
    }

    /// Parses the first subpath of an SVG path `d` string. The SVG y axis
    /// points down; it is flipped so the curve looks as drawn.
    pub fn from_svg_path(d: &str, field: &str) -> Result<Self> {
        let mut poly: Vec<[f64; 2]> = Vec::new();
        let mut closed = false;
        let mut cur = [0.0, 0.0];
        for seg in svgtypes::SimplifyingPathParser::from(d) {
            let seg = seg.map_err(|e| Error::spec(field, format!("invalid SVG path: {e}")))?;
            use svgtypes::SimplePathSegment as S;
            match seg {
                S::MoveTo { x, y } => {
                    if !poly.is_empty() {
                        return Err(Error::spec(
                            field,
                            "only one subpath is supported (a second `M` was found)",
                        ));
                    }
                    cur = [x, y];
                    poly.push(cur);
                }
                S::LineTo { x, y } => {
                    cur = [x, y];
                    poly.push(cur);
                }
                S::CurveTo {
                    x1,
                    y1,
                    x2,
                    y2,
                    x,
                    y,
                } => {
                    let p0 = cur;
                    for k in 1..=SVG_FLATTEN_STEPS {
                        let t = k as f64 / SVG_FLATTEN_STEPS as f64;
                        let u = 1.0 - t;
                        let b = [u * u * u, 3.0 * u * u * t, 3.0 * u * t * t, t * t * t];
                        poly.push([
                            b[0] * p0[0] + b[1] * x1 + b[2] * x2 + b[3] * x,
                            b[0] * p0[1] + b[1] * y1 + b[2] * y2 + b[3] * y,
                        ]);
                    }
                    cur = [x, y];
                }
                S::Quadratic { x1, y1, x, y } => {
                    let p0 = cur;
                    for k in 1..=SVG_FLATTEN_STEPS {
                        let t = k as f64 / SVG_FLATTEN_STEPS as f64;
                        let u = 1.0 - t;
                        let b = [u * u, 2.0 * u * t, t * t];
                        poly.push([
                            b[0] * p0[0] + b[1] * x1 + b[2] * x,
                            b[0] * p0[1] + b[1] * y1 + b[2] * y,
                        ]);
                    }
                    cur = [x, y];
                }
                S::ClosePath => {
                    closed = true;
                    break;
                }
            }
        }
        if poly.len() < 2 {
            return Err(Error::spec(field, "the SVG path draws no curve"));
        }
        for p in &mut poly {
            p[1] = -p[1];
        }
        let resampled = resample_by_length(&poly, closed, SVG_CONTROL_POINTS);
        Self::from_points(&resampled, closed, field)
    }

    fn check_not_degenerate(&self, field: &str) -> Result<()> {
        let (s0, s1) = self.s_range();
        let n = 64 * self.control.len();
        for i in 0..=n {
            let s = s0 + (s1 - s0) * i as f64 / n as f64;
            let c = self.eval(s, 0.0);
            if c.dx_ds.hypot(c.dy_ds) < 1e-9 {
                return Err(Error::spec(
                    field,
                    "the curve has a cusp (points fold back on themselves)",
                ));
            }
        }
        Ok(())
    }

    fn control_point(&self, i: isize) -> [f64; 2] {
        let n = self.control.len() as isize;
        if self.closed {
            return self.control[i.rem_euclid(n) as usize];
        }
        // Open curves: reflected ghost points make the spline pass through
        // the end points with a non-zero tangent.
        let get = |k: isize| self.control[k as usize];
        if i < 0 {
            let (p0, p1) = (get(0), get(1));
            [2.0 * p0[0] - p1[0], 2.0 * p0[1] - p1[1]]
        } else if i >= n {
            let (p0, p1) = (get(n - 1), get(n - 2));
            [2.0 * p0[0] - p1[0], 2.0 * p0[1] - p1[1]]
        } else {
            get(i)
        }
    }

    /// Spans of the spline and du/ds.
    fn spans(&self) -> (f64, f64) {
        let n = self.control.len() as f64;
        if self.closed {
            (n, n / TAU)
        } else {
            (n - 1.0, n - 1.0)
        }
    }
}

fn kind(closed: bool) -> &'static str {
    if closed { "closed" } else { "open" }
}

impl GeneratingCurve for SplineAperture {
    fn eval2(&self, s: f64, _theta: f64) -> CurveJet {
        let (spans, du_ds) = self.spans();
        let u = ((s - self.s_range().0) * du_ds).clamp(0.0, spans);
        let k = (u.floor() as isize).min(spans as isize - 1);
        let t = u - k as f64;
        // Uniform cubic B-spline basis and its first two derivatives (the
        // second is piecewise linear, continuous across knots).
        let (t2, t3) = (t * t, t * t * t);
        let w = [
            (1.0 - t).powi(3) / 6.0,
            (3.0 * t3 - 6.0 * t2 + 4.0) / 6.0,
            (-3.0 * t3 + 3.0 * t2 + 3.0 * t + 1.0) / 6.0,
            t3 / 6.0,
        ];
        let dw = [
            -(1.0 - t).powi(2) / 2.0,
            (3.0 * t2 - 4.0 * t) / 2.0,
            (-3.0 * t2 + 2.0 * t + 1.0) / 2.0,
            t2 / 2.0,
        ];
        let ddw = [1.0 - t, 3.0 * t - 2.0, 1.0 - 3.0 * t, t];
        let du2 = du_ds * du_ds;
        let mut c = CurveJet::default();
        for i in 0..4 {
            let p = self.control_point(k - 1 + i as isize);
            c.x += w[i] * p[0];
            c.y += w[i] * p[1];
            c.dx_ds += dw[i] * p[0] * du_ds;
            c.dy_ds += dw[i] * p[1] * du_ds;
            c.dx_dss += ddw[i] * p[0] * du2;
            c.dy_dss += ddw[i] * p[1] * du2;
        }
        c
    }
    fn s_range(&self) -> (f64, f64) {
        if self.closed { (0.0, TAU) } else { (0.0, 1.0) }
    }
    fn closed(&self) -> bool {
        self.closed
    }
}

/// Resamples a polyline to `n` points evenly spaced along its length.
fn resample_by_length(poly: &[[f64; 2]], closed: bool, n: usize) -> Vec<[f64; 2]> {
    let mut pts = poly.to_vec();
    if closed {
        pts.push(poly[0]);
    }
    let mut cum = vec![0.0];
    for w in pts.windows(2) {
        let d = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
        cum.push(cum.last().copied().unwrap_or(0.0) + d);
    }
    let total = *cum.last().unwrap_or(&0.0);
    if total <= 0.0 {
        return poly.to_vec();
    }
    let count = if closed { n } else { n + 1 };
    let denom = n as f64;
    let mut out = Vec::with_capacity(count);
    let mut seg = 0;
    for i in 0..count {
        let target = total * i as f64 / denom;
        while seg + 2 < cum.len() && cum[seg + 1] < target {
            seg += 1;
        }
        let span = cum[seg + 1] - cum[seg];
        let t = if span > 0.0 {
            ((target - cum[seg]) / span).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let (a, b) = (pts[seg], pts[seg + 1]);
        out.push([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn closed_spline_is_periodic_and_smooth() {
        let sq = [[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.0, -1.0]];
        let c = SplineAperture::from_points(&sq, true, "aperture.points").unwrap();
        let (a, b) = (c.eval(0.0, 0.0), c.eval(TAU - 1e-12, 0.0));
        assert!((a.x - b.x).abs() < 1e-9 && (a.y - b.y).abs() < 1e-9);
        assert!((a.dx_ds - b.dx_ds).abs() < 1e-6 && (a.dy_ds - b.dy_ds).abs() < 1e-6);
    }

    #[test]
    fn open_spline_passes_through_its_end_points() {
        let pts = [[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]];
        let c = SplineAperture::from_points(&pts, false, "p").unwrap();
        let (s0, s1) = c.s_range();
        let (a, b) = (c.eval(s0, 0.0), c.eval(s1, 0.0));
        // Normalised: centroid (1, 1/3), largest radius |(1, 1/3)|.
        let r = (1.0f64).hypot(1.0 / 3.0);
        assert!((a.x - (-1.0 / r)).abs() < 1e-12 && (a.y - (-1.0 / 3.0 / r)).abs() < 1e-12);
        assert!((b.x - (1.0 / r)).abs() < 1e-12);
    }

    #[test]
    fn svg_circle_path_gives_a_round_closed_curve() {
        // Four cubic arcs approximating a circle of radius 10.
        let k = 5.522847498;
        let d = format!(
            "M 10 0 C 10 {k} {k} 10 0 10 C -{k} 10 -10 {k} -10 0 C -10 -{k} -{k} -10 0 -10 C {k} -10 10 -{k} 10 0 Z"
        );
        let c = SplineAperture::from_svg_path(&d, "aperture.svg").unwrap();
        assert!(c.closed());
        for i in 0..100 {
            let p = c.eval(TAU * i as f64 / 100.0, 0.0);
            assert!(
                (p.x.hypot(p.y) - 1.0).abs() < 2e-3,
                "radius {}",
                p.x.hypot(p.y)
            );
        }
    }

    #[test]
    fn bad_svg_is_an_error_naming_the_field() {
        let e = SplineAperture::from_svg_path("M 0 0 L 1 x", "aperture.svg").unwrap_err();
        assert!(e.to_string().starts_with("aperture.svg:"), "{e}");
        let e =
            SplineAperture::from_svg_path("M 0 0 L 1 1 M 2 2 L 3 3", "aperture.svg").unwrap_err();
        assert!(e.to_string().contains("one subpath"), "{e}");
    }
}
