//! Cortie's general shell model as written by Picado (eq. 13 of the seed
//! 000_010e8915e0ba794d.txt), with any generating curve.

use super::curve::GeneratingCurve;
use crate::shell::surface::{Surface, SurfacePoint};
use glam::DVec3;

/// Angles of the coiling, in radians.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CortieAngles {
    /// α, the spiral angle: growth per radian is e^(cot α).
    pub alpha: f64,
    /// β, the angle of the coiling axis.
    pub beta: f64,
    /// μ, Ω: rotations of the generating curve (φ lives in the curve).
    pub mu: f64,
    pub omega: f64,
}

/// x = D·[A sinβ cosθ + X cos(θ+Ω) − Y sinμ sinθ]·e^(θ cot α)
/// y =   [−A sinβ sinθ − X sin(θ+Ω) − Y sinμ cosθ]·e^(θ cot α)
/// z =   [−A cosβ + Y cosμ]·e^(θ cot α)
/// where (X, Y) = (R cos(s+φ), R sin(s+φ)) is the generating curve.
pub struct Cortie<C> {
    pub angles: CortieAngles,
    /// A, the distance of the generating curve from the axis.
    pub distance: f64,
    /// +1 dextral, −1 sinistral (mirrors x).
    pub handedness: f64,
    pub theta_range: (f64, f64),
    pub curve: C,
}

impl<C: GeneratingCurve> Surface for Cortie<C> {
    fn eval(&self, s: f64, theta: f64) -> SurfacePoint {
        let CortieAngles {
            alpha,
            beta,
            mu,
            omega,
        } = self.angles;
        let c = self.curve.eval(s, theta);
        let cot = alpha.cos() / alpha.sin();
        let e = (theta * cot).exp();
        let (st, ct) = theta.sin_cos();
        let (sto, cto) = (theta + omega).sin_cos();
        let (sb, cb) = beta.sin_cos();
        let (sm, cm) = mu.sin_cos();
        let a = self.distance;

        let x0 = a * sb * ct + c.x * cto - sm * c.y * st;
        let y0 = -a * sb * st - c.x * sto - sm * c.y * ct;
        let z0 = -a * cb + c.y * cm;

        let x0_s = c.dx_ds * cto - sm * c.dy_ds * st;
        let y0_s = -c.dx_ds * sto - sm * c.dy_ds * ct;
        let z0_s = c.dy_ds * cm;

        let x0_t =
            -a * sb * st + c.dx_dtheta * cto - c.x * sto - sm * (c.dy_dtheta * st + c.y * ct);
        let y0_t =
            -a * sb * ct - c.dx_dtheta * sto - c.x * cto - sm * (c.dy_dtheta * ct - c.y * st);
        let z0_t = c.dy_dtheta * cm;

        let d = self.handedness;
        SurfacePoint {
            p: DVec3::new(d * x0, y0, z0) * e,
            ds: DVec3::new(d * x0_s, y0_s, z0_s) * e,
            dtheta: DVec3::new(d * (x0_t + cot * x0), y0_t + cot * y0, z0_t + cot * z0) * e,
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
