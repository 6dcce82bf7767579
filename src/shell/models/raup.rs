//! Raup's model: the aperture centre on a logarithmic helico-spiral,
//! r(θ) = r0·k^(θ/2π), z(θ) = z0·k^(θ/2π), the aperture in the plane of the
//! radial direction and the axis, growing by the same factor.

use super::curve::GeneratingCurve;
use crate::shell::surface::{Surface, SurfacePoint};
use glam::DVec3;
use std::f64::consts::TAU;

pub struct Raup<C> {
    pub r0: f64,
    pub z0: f64,
    /// Growth per whorl.
    pub k: f64,
    /// Aperture size at θ = 0 (the curve is scaled by this).
    pub aperture_radius0: f64,
    /// +1 dextral, −1 sinistral (mirrors x).
    pub handedness: f64,
    pub theta_range: (f64, f64),
    pub curve: C,
}

impl<C> Raup<C> {
    /// The aperture radius at θ = 0 that makes whorls at θ and θ + 2π touch:
    /// √(r0² + z0²)·(k − 1)/(k + 1).
    pub fn tangent_radius(r0: f64, z0: f64, k: f64) -> f64 {
        r0.hypot(z0) * (k - 1.0) / (k + 1.0)
    }
}

impl<C: GeneratingCurve> Surface for Raup<C> {
    fn eval(&self, s: f64, theta: f64) -> SurfacePoint {
        let lambda = self.k.ln() / TAU;
        let g = (lambda * theta).exp();
        let (r, z, rho) = (self.r0 * g, self.z0 * g, self.aperture_radius0 * g);
        let c = self.curve.eval(s, theta);
        let (st, ct) = theta.sin_cos();
        let d = self.handedness;
        let e_r = DVec3::new(d * ct, st, 0.0);
        let e_t = DVec3::new(-d * st, ct, 0.0);
        let radial = r + rho * c.x;
        let axial = z + rho * c.y;
        SurfacePoint {
            p: e_r * radial + DVec3::Z * axial,
            ds: e_r * (rho * c.dx_ds) + DVec3::Z * (rho * c.dy_ds),
            dtheta: e_r * (lambda * radial + rho * c.dx_dtheta)
                + e_t * radial
                + DVec3::Z * (lambda * axial + rho * c.dy_dtheta),
        }
    }
    fn s_range(&self) -> (f64, f64) {
        self.curve.s_range()
    }
    fn theta_range(&self) -> (f64, f64) {
        self.theta_range
    }
    fn s_closed(&self) -> bool {
        self.curve.closed()
    }
}
