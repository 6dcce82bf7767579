//! Generating curves: the aperture shape, in its own plane, as a function of
//! the aperture parameter `s` (and of `theta`, for relief such as nodules).

use std::f64::consts::TAU;

/// A point of a generating curve and its exact partial derivatives.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CurvePoint {
    pub x: f64,
    pub y: f64,
    pub dx_ds: f64,
    pub dy_ds: f64,
    pub dx_dtheta: f64,
    pub dy_dtheta: f64,
}

/// A plane curve that sweeps along a spiral to make a shell.
pub trait GeneratingCurve: Send + Sync {
    fn eval(&self, s: f64, theta: f64) -> CurvePoint;
    fn s_range(&self) -> (f64, f64);
    fn closed(&self) -> bool;
}

/// Cortie's nodules: radial bumps repeating `count` times per turn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Nodules {
    /// Height L, in model units.
    pub height: f64,
    /// Position P along the aperture (radians).
    pub position: f64,
    /// Width W1 along the aperture (radians).
    pub width_s: f64,
    /// Width W2 along growth (radians).
    pub width_theta: f64,
    /// N, nodules per turn.
    pub count: f64,
}

impl Nodules {
    /// Radial offset and its partial derivatives (value, d/ds, d/dθ).
    ///
    /// The published form uses f(θ) = (2π/N)(Nθ/2π − round(Nθ/2π)), which
    /// jumps where `round` steps and leaves a crack in the surface whenever
    /// the Gaussian has not died out. Summing the Gaussian over every
    /// neighbouring nodule it reaches (to 3 widths, where it is e^−36) keeps
    /// the same bumps and the same period, and makes the surface smooth.
    pub fn eval(&self, s: f64, theta: f64) -> (f64, f64, f64) {
        let ws = self.width_s;
        let gs_arg = 2.0 * (s - self.position) / ws;
        let g = (-gs_arg * gs_arg).exp();
        let dg = g * (-2.0 * gs_arg) * (2.0 / ws);

        let period = TAU / self.count;
        let f = theta - period * (theta / period).round();
        let (mut h, mut dh) = (0.0, 0.0);
        let reach = (3.0 * self.width_theta / period).ceil() as i64 + 1;
        for k in -reach..=reach {
            let fk = f + k as f64 * period;
            let arg = 2.0 * fk / self.width_theta;
            let e = (-arg * arg).exp();
            h += e;
            dh += e * (-2.0 * arg) * (2.0 / self.width_theta);
        }
        (
            self.height * g * h,
            self.height * dg * h,
            self.height * g * dh,
        )
    }
}

/// Cortie's generating curve: an ellipse with semi-axes `a`, `b` in polar
/// form, rotated by φ, plus optional nodules.
#[derive(Debug, Clone, PartialEq)]
pub struct Ellipse {
    pub a: f64,
    pub b: f64,
    pub phi: f64,
    pub s_range: (f64, f64),
    pub nodules: Option<Nodules>,
}

impl Ellipse {
    /// Polar radius of the ellipse and its derivative in s.
    fn radius(&self, s: f64) -> (f64, f64) {
        let (sn, cs) = s.sin_cos();
        let (ia2, ib2) = (1.0 / (self.a * self.a), 1.0 / (self.b * self.b));
        let q = cs * cs * ia2 + sn * sn * ib2;
        let r = q.powf(-0.5);
        let dq = 2.0 * sn * cs * (ib2 - ia2);
        (r, -0.5 * r / q * dq)
    }
}

impl GeneratingCurve for Ellipse {
    fn eval(&self, s: f64, theta: f64) -> CurvePoint {
        let (mut r, mut dr_ds) = self.radius(s);
        let mut dr_dt = 0.0;
        if let Some(n) = &self.nodules {
            let (v, vs, vt) = n.eval(s, theta);
            r += v;
            dr_ds += vs;
            dr_dt = vt;
        }
        let (su, cu) = (s + self.phi).sin_cos();
        CurvePoint {
            x: r * cu,
            y: r * su,
            dx_ds: dr_ds * cu - r * su,
            dy_ds: dr_ds * su + r * cu,
            dx_dtheta: dr_dt * cu,
            dy_dtheta: dr_dt * su,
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
    fn eval(&self, s: f64, _theta: f64) -> CurvePoint {
        let (sn, cs) = s.sin_cos();
        CurvePoint {
            x: cs,
            y: sn,
            dx_ds: -sn,
            dy_ds: cs,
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
    fn eval(&self, s: f64, theta: f64) -> CurvePoint {
        let c = self.curve.eval(s, theta);
        let (sn, cs) = self.angle.sin_cos();
        let rot = |x: f64, y: f64| {
            let (x, y) = (x * self.sx, y * self.sy);
            (x * cs - y * sn, x * sn + y * cs)
        };
        let (x, y) = rot(c.x, c.y);
        let (dx_ds, dy_ds) = rot(c.dx_ds, c.dy_ds);
        let (dx_dtheta, dy_dtheta) = rot(c.dx_dtheta, c.dy_dtheta);
        CurvePoint {
            x,
            y,
            dx_ds,
            dy_ds,
            dx_dtheta,
            dy_dtheta,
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
