//! Generating curves: the aperture shape, in its own plane, as a function of
//! the aperture parameter `s` (and of `theta`, for curves that change as the
//! shell grows; relief such as nodules lives in `shell::relief` instead).

use std::f64::consts::TAU;

/// A point of a generating curve and its exact first partial derivatives.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CurvePoint {
    pub x: f64,
    pub y: f64,
    pub dx_ds: f64,
    pub dy_ds: f64,
    pub dx_dtheta: f64,
    pub dy_dtheta: f64,
}

/// A point of a generating curve with first and second partial derivatives.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CurveJet {
    pub x: f64,
    pub y: f64,
    pub dx_ds: f64,
    pub dy_ds: f64,
    pub dx_dtheta: f64,
    pub dy_dtheta: f64,
    pub dx_dss: f64,
    pub dy_dss: f64,
    pub dx_dstheta: f64,
    pub dy_dstheta: f64,
    pub dx_dthetatheta: f64,
    pub dy_dthetatheta: f64,
}

impl CurveJet {
    pub fn first(&self) -> CurvePoint {
        CurvePoint {
            x: self.x,
            y: self.y,
            dx_ds: self.dx_ds,
            dy_ds: self.dy_ds,
            dx_dtheta: self.dx_dtheta,
            dy_dtheta: self.dy_dtheta,
        }
    }
}

/// A plane curve that sweeps along a spiral to make a shell.
pub trait GeneratingCurve: Send + Sync {
    /// The point with first and second derivatives.
    fn eval2(&self, s: f64, theta: f64) -> CurveJet;

    /// The point with first derivatives: exactly `eval2`'s first part.
    fn eval(&self, s: f64, theta: f64) -> CurvePoint {
        self.eval2(s, theta).first()
    }

    fn s_range(&self) -> (f64, f64);
    fn closed(&self) -> bool;
}

/// Cortie's generating curve: an ellipse with semi-axes `a`, `b` in polar
/// form, rotated by φ. It keeps what its evaluation needs (the curve is
/// evaluated millions of times): sin φ, cos φ, 1/a², 1/b².
#[derive(Debug, Clone, PartialEq)]
pub struct Ellipse {
    sin_phi: f64,
    cos_phi: f64,
    inv_a2: f64,
    inv_b2: f64,
    s_range: (f64, f64),
}

impl Ellipse {
    pub fn new(a: f64, b: f64, phi: f64, s_range: (f64, f64)) -> Ellipse {
        let (sin_phi, cos_phi) = phi.sin_cos();
        Ellipse {
            sin_phi,
            cos_phi,
            inv_a2: 1.0 / (a * a),
            inv_b2: 1.0 / (b * b),
            s_range,
        }
    }

    /// Polar radius r(s) = (cos²s/a² + sin²s/b²)^(−1/2) and its first two
    /// derivatives in s, from sin s and cos s.
    fn radius(&self, sn: f64, cs: f64) -> (f64, f64, f64) {
        let (ia2, ib2) = (self.inv_a2, self.inv_b2);
        let q = cs * cs * ia2 + sn * sn * ib2;
        let r = 1.0 / q.sqrt();
        // q' = sin 2s (1/b² − 1/a²), q'' = 2 cos 2s (1/b² − 1/a²).
        let dq = 2.0 * sn * cs * (ib2 - ia2);
        let ddq = 2.0 * (cs * cs - sn * sn) * (ib2 - ia2);
        let dr = -0.5 * r / q * dq;
        let ddr = r * (0.75 * (dq / q) * (dq / q) - 0.5 * ddq / q);
        (r, dr, ddr)
    }
}

impl GeneratingCurve for Ellipse {
    fn eval2(&self, s: f64, _theta: f64) -> CurveJet {
        let (sn, cs) = s.sin_cos();
        let (r, dr, ddr) = self.radius(sn, cs);
        // sin and cos of s + φ by the addition formulas: one sin/cos pair
        // per point instead of two.
        let (sp, cp) = (self.sin_phi, self.cos_phi);
        let (su, cu) = (sn * cp + cs * sp, cs * cp - sn * sp);
        CurveJet {
            x: r * cu,
            y: r * su,
            dx_ds: dr * cu - r * su,
            dy_ds: dr * su + r * cu,
            dx_dss: ddr * cu - 2.0 * dr * su - r * cu,
            dy_dss: ddr * su + 2.0 * dr * cu - r * su,
            ..Default::default()
        }
    }
    fn s_range(&self) -> (f64, f64) {
        self.s_range
    }
    fn closed(&self) -> bool {
        is_full_turn(self.s_range)
    }
}

/// True when an s-range covers a whole turn (the curve closes on itself).
pub fn is_full_turn((s0, s1): (f64, f64)) -> bool {
    (s1 - s0) >= TAU - 1e-9
}

/// The unit circle, the aperture of Raup's model.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Circle;

impl GeneratingCurve for Circle {
    fn eval2(&self, s: f64, _theta: f64) -> CurveJet {
        let (sn, cs) = s.sin_cos();
        CurveJet {
            x: cs,
            y: sn,
            dx_ds: -sn,
            dy_ds: cs,
            dx_dss: -cs,
            dy_dss: -sn,
            ..Default::default()
        }
    }
    fn s_range(&self) -> (f64, f64) {
        (0.0, TAU)
    }
    fn closed(&self) -> bool {
        true
    }
}

/// A curve scaled by (sx, sy) and rotated by `angle` in its plane.
#[derive(Debug, Clone, PartialEq)]
pub struct Transformed<C> {
    pub curve: C,
    pub sx: f64,
    pub sy: f64,
    pub angle: f64,
}

impl<C: GeneratingCurve> GeneratingCurve for Transformed<C> {
    fn eval2(&self, s: f64, theta: f64) -> CurveJet {
        let c = self.curve.eval2(s, theta);
        let (sn, cs) = self.angle.sin_cos();
        // A linear map: every derivative transforms like the point.
        let map = |x: f64, y: f64| {
            let (x, y) = (x * self.sx, y * self.sy);
            (x * cs - y * sn, x * sn + y * cs)
        };
        let (x, y) = map(c.x, c.y);
        let (dx_ds, dy_ds) = map(c.dx_ds, c.dy_ds);
        let (dx_dtheta, dy_dtheta) = map(c.dx_dtheta, c.dy_dtheta);
        let (dx_dss, dy_dss) = map(c.dx_dss, c.dy_dss);
        let (dx_dstheta, dy_dstheta) = map(c.dx_dstheta, c.dy_dstheta);
        let (dx_dthetatheta, dy_dthetatheta) = map(c.dx_dthetatheta, c.dy_dthetatheta);
        CurveJet {
            x,
            y,
            dx_ds,
            dy_ds,
            dx_dtheta,
            dy_dtheta,
            dx_dss,
            dy_dss,
            dx_dstheta,
            dy_dstheta,
            dx_dthetatheta,
            dy_dthetatheta,
        }
    }
    fn s_range(&self) -> (f64, f64) {
        self.curve.s_range()
    }
    fn closed(&self) -> bool {
        self.curve.closed()
    }
}

impl GeneratingCurve for Box<dyn GeneratingCurve> {
    fn eval2(&self, s: f64, theta: f64) -> CurveJet {
        (**self).eval2(s, theta)
    }
    fn eval(&self, s: f64, theta: f64) -> CurvePoint {
        (**self).eval(s, theta)
    }
    fn s_range(&self) -> (f64, f64) {
        (**self).s_range()
    }
    fn closed(&self) -> bool {
        (**self).closed()
    }
}
