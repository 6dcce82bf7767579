//! Mike Williams' modified torus (eq. 6 of the seed 000_010e8915e0ba794d.txt):
//! w(u) = (u/2π)^p; x = w[c + a cos v] cos(Nu); y = w[c + a cos v] sin(Nu);
//! z = w a sin v + H w². Here s = v (around the tube) and θ = u (growth).
//! The wentletrap's ridges are relief (`models::nodules::TorusRidges`).

use crate::shell::surface::{Growth, Surface, SurfaceJet, SurfacePoint};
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
    /// +1 dextral, −1 sinistral (mirrors x).
    pub handedness: f64,
    pub theta_range: (f64, f64),
}

impl ModifiedTorus {
    /// w(u) = (max(u, 0)/2π)^p and its first two derivatives in u.
    ///
    /// For u < 0 the clamp makes w ≡ 0 (all derivatives 0). At u = 0 the
    /// derivatives are the one-sided limits from above where they are
    /// finite (p = 1: w' = 1/2π; p = 2: w'' = 2/(2π)²; p > 2: 0) and 0
    /// where they are not (p < 1 for w', p < 2 for w''): the apex is a
    /// point there and no normal exists anyway.
    pub fn w(&self, u: f64) -> Growth {
        let p = self.power;
        let q = u / TAU;
        if q > 0.0 {
            return Growth {
                factor: q.powf(p),
                dtheta: p * q.powf(p - 1.0) / TAU,
                dthetatheta: p * (p - 1.0) * q.powf(p - 2.0) / (TAU * TAU),
            };
        }
        let at_zero = q == 0.0;
        Growth {
            factor: 0.0,
            dtheta: if at_zero && p == 1.0 { 1.0 / TAU } else { 0.0 },
            dthetatheta: if at_zero && p == 2.0 {
                2.0 / (TAU * TAU)
            } else {
                0.0
            },
        }
    }
}

/// The u-dependent quantities of one evaluation.
struct Frame {
    w: Growth,
    sv: f64,
    cv: f64,
    snu: f64,
    cnu: f64,
    /// c + a cos v, the ring radius before scaling.
    ring: f64,
}

impl ModifiedTorus {
    fn frame(&self, v: f64, u: f64) -> Frame {
        let (sv, cv) = v.sin_cos();
        let (snu, cnu) = (self.n * u).sin_cos();
        Frame {
            w: self.w(u),
            sv,
            cv,
            snu,
            cnu,
            ring: self.c + self.a * cv,
        }
    }

    fn first_order(&self, f: &Frame) -> SurfacePoint {
        let (a, d) = (self.a, self.handedness);
        let (w, dw) = (f.w.factor, f.w.dtheta);
        let (sv, cv, snu, cnu) = (f.sv, f.cv, f.snu, f.cnu);
        let rho = w * f.ring;
        let drho = dw * f.ring;
        SurfacePoint {
            p: DVec3::new(d * rho * cnu, rho * snu, w * a * sv + self.h * w * w),
            ds: DVec3::new(-d * w * a * sv * cnu, -w * a * sv * snu, w * a * cv),
            dtheta: DVec3::new(
                d * (drho * cnu - rho * self.n * snu),
                drho * snu + rho * self.n * cnu,
                dw * a * sv + 2.0 * self.h * w * dw,
            ),
        }
    }
}

impl Surface for ModifiedTorus {
    fn eval(&self, v: f64, u: f64) -> SurfacePoint {
        self.first_order(&self.frame(v, u))
    }
    fn eval2(&self, v: f64, u: f64) -> SurfaceJet {
        let f = self.frame(v, u);
        let first = self.first_order(&f);
        let (a, d, n) = (self.a, self.handedness, self.n);
        let (w, dw, ddw) = (f.w.factor, f.w.dtheta, f.w.dthetatheta);
        let (sv, cv, snu, cnu) = (f.sv, f.cv, f.snu, f.cnu);
        let (rho, drho, ddrho) = (w * f.ring, dw * f.ring, ddw * f.ring);
        SurfaceJet {
            p: first.p,
            ds: first.ds,
            dtheta: first.dtheta,
            dss: DVec3::new(-d * w * a * cv * cnu, -w * a * cv * snu, -w * a * sv),
            dstheta: DVec3::new(
                -d * a * sv * (dw * cnu - w * n * snu),
                -a * sv * (dw * snu + w * n * cnu),
                dw * a * cv,
            ),
            dthetatheta: DVec3::new(
                d * (ddrho * cnu - 2.0 * drho * n * snu - rho * n * n * cnu),
                ddrho * snu + 2.0 * drho * n * cnu - rho * n * n * snu,
                ddw * a * sv + 2.0 * self.h * (dw * dw + w * ddw),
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
    /// The tube scales by w(u) (0 at the apex u = 0, 1 at u = 2π).
    fn growth(&self, u: f64) -> Growth {
        self.w(u)
    }
}
