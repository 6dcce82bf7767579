//! Mike Williams' modified torus (eq. 6 of the seed 000_010e8915e0ba794d.txt):
//! w(u) = (u/2π)^p; x = w[c + a cos v] cos(Nu); y = w[c + a cos v] sin(Nu);
//! z = w a sin v + H w². Here s = v (around the tube) and θ = u (growth).
//! Optional ridges modulate the tube radius: a(u) = a + A_r sin(f_r u).

use crate::shell::surface::{Surface, SurfacePoint};
use glam::DVec3;
use std::f64::consts::TAU;

#[derive(Debug, Clone, PartialEq)]
pub struct ModifiedTorus {
    pub a: f64,
    pub c: f64,
    pub n: f64,
    pub h: f64,
    /// Exponent p of w(u) = (u/2π)^p (1 for the periwinkle, 2 for the wentletrap).
    pub power: f64,
    pub ridge_amplitude: f64,
    pub ridge_frequency: f64,
    /// +1 dextral, −1 sinistral (mirrors x).
    pub handedness: f64,
    pub theta_range: (f64, f64),
}

impl Surface for ModifiedTorus {
    fn eval(&self, v: f64, u: f64) -> SurfacePoint {
        let q = (u / TAU).max(0.0);
        let w = q.powf(self.power);
        let dw = if q > 0.0 {
            self.power * q.powf(self.power - 1.0) / TAU
        } else if self.power == 1.0 {
            1.0 / TAU
        } else {
            0.0
        };
        let (sr, cr) = (self.ridge_frequency * u).sin_cos();
        let a = self.a + self.ridge_amplitude * sr;
        let da = self.ridge_amplitude * self.ridge_frequency * cr;
        let (sv, cv) = v.sin_cos();
        let (snu, cnu) = (self.n * u).sin_cos();
        let ring = self.c + a * cv;
        let rho = w * ring;
        let drho = dw * ring + w * da * cv;
        let d = self.handedness;
        SurfacePoint {
            p: DVec3::new(d * rho * cnu, rho * snu, w * a * sv + self.h * w * w),
            ds: DVec3::new(-d * w * a * sv * cnu, -w * a * sv * snu, w * a * cv),
            dtheta: DVec3::new(
                d * (drho * cnu - rho * self.n * snu),
                drho * snu + rho * self.n * cnu,
                (dw * a + w * da) * sv + 2.0 * self.h * w * dw,
            ),
        }
    }
    fn s_range(&self) -> (f64, f64) {
        (0.0, TAU)
    }
    fn theta_range(&self) -> (f64, f64) {
        self.theta_range
    }
    fn s_closed(&self) -> bool {
        true
    }
    fn whorl_period(&self) -> f64 {
        TAU / self.n
    }
}
