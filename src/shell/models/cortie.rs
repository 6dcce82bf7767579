//! Cortie's general shell model as written by Picado (eq. 13 of the seed
//! 000_010e8915e0ba794d.txt), with any generating curve.

use super::curve::{CurvePoint, GeneratingCurve};
use crate::shell::surface::{Growth, Surface, SurfaceJet, SurfacePoint};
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
    /// Functions of the angles, computed once: the mesher evaluates
    /// millions of points, and these made four of the five sin/cos pairs
    /// of each.
    angles: AngleTrig,
    /// A, the distance of the generating curve from the axis.
    distance: f64,
    /// +1 dextral, −1 sinistral (mirrors x).
    handedness: f64,
    theta_range: (f64, f64),
    curve: C,
}

/// cot α, sin/cos β, sin/cos μ, sin/cos Ω.
#[derive(Debug, Clone, Copy)]
struct AngleTrig {
    cot: f64,
    sb: f64,
    cb: f64,
    sm: f64,
    cm: f64,
    so: f64,
    co: f64,
}

impl AngleTrig {
    fn of(angles: &CortieAngles) -> AngleTrig {
        let (sb, cb) = angles.beta.sin_cos();
        let (sm, cm) = angles.mu.sin_cos();
        let (so, co) = angles.omega.sin_cos();
        AngleTrig {
            cot: angles.alpha.cos() / angles.alpha.sin(),
            sb,
            cb,
            sm,
            cm,
            so,
            co,
        }
    }
}

/// The constants of one evaluation: the angles' and θ's.
struct Frame {
    k: AngleTrig,
    e: f64,
    st: f64,
    ct: f64,
    sto: f64,
    cto: f64,
}

impl<C> Cortie<C> {
    pub fn new(
        angles: CortieAngles,
        distance: f64,
        handedness: f64,
        theta_range: (f64, f64),
        curve: C,
    ) -> Self {
        Cortie {
            angles: AngleTrig::of(&angles),
            distance,
            handedness,
            theta_range,
            curve,
        }
    }

    fn frame(&self, theta: f64) -> Frame {
        let k = self.angles;
        let (st, ct) = theta.sin_cos();
        // θ + Ω by the addition formulas.
        let (sto, cto) = (st * k.co + ct * k.so, ct * k.co - st * k.so);
        Frame {
            k,
            e: (theta * k.cot).exp(),
            st,
            ct,
            sto,
            cto,
        }
    }

    /// The bracket P0 of x, y, z (before the growth factor, handedness
    /// applied) at the curve point (x, y).
    fn bracket(&self, x: f64, y: f64, f: &Frame) -> DVec3 {
        let Frame {
            k: AngleTrig { sb, cb, sm, cm, .. },
            st,
            ct,
            sto,
            cto,
            ..
        } = *f;
        let a = self.distance;
        let x0 = a * sb * ct + x * cto - sm * y * st;
        let y0 = -a * sb * st - x * sto - sm * y * ct;
        let z0 = -a * cb + y * cm;
        DVec3::new(self.handedness * x0, y0, z0)
    }

    /// The bracket P0 and its first derivatives ∂P0/∂s, ∂P0/∂θ.
    fn local(&self, c: &CurvePoint, f: &Frame) -> [DVec3; 3] {
        let Frame {
            k: AngleTrig { sb, sm, cm, .. },
            st,
            ct,
            sto,
            cto,
            ..
        } = *f;
        let a = self.distance;
        let d = self.handedness;
        let x0_s = c.dx_ds * cto - sm * c.dy_ds * st;
        let y0_s = -c.dx_ds * sto - sm * c.dy_ds * ct;
        let z0_s = c.dy_ds * cm;

        let x0_t =
            -a * sb * st + c.dx_dtheta * cto - c.x * sto - sm * (c.dy_dtheta * st + c.y * ct);
        let y0_t =
            -a * sb * ct - c.dx_dtheta * sto - c.x * cto - sm * (c.dy_dtheta * ct - c.y * st);
        let z0_t = c.dy_dtheta * cm;
        [
            self.bracket(c.x, c.y, f),
            DVec3::new(d * x0_s, y0_s, z0_s),
            DVec3::new(d * x0_t, y0_t, z0_t),
        ]
    }
}

/// p = P0·e, so ∂s = P0_s·e and ∂θ = (P0_θ + cot α·P0)·e.
fn first_order(local: &[DVec3; 3], f: &Frame) -> SurfacePoint {
    let [p0, p0_s, p0_t] = *local;
    SurfacePoint {
        p: p0 * f.e,
        ds: p0_s * f.e,
        dtheta: (p0_t + f.k.cot * p0) * f.e,
    }
}

impl<C: GeneratingCurve> Surface for Cortie<C> {
    fn eval(&self, s: f64, theta: f64) -> SurfacePoint {
        let f = self.frame(theta);
        let c = self.curve.eval(s, theta);
        first_order(&self.local(&c, &f), &f)
    }
    /// The position alone (the mesher's stray checks want only that).
    fn point(&self, s: f64, theta: f64) -> DVec3 {
        let f = self.frame(theta);
        let c = self.curve.eval(s, theta);
        self.bracket(c.x, c.y, &f) * f.e
    }
    fn eval2(&self, s: f64, theta: f64) -> SurfaceJet {
        let f = self.frame(theta);
        let c = self.curve.eval2(s, theta);
        let local = self.local(&c.first(), &f);
        let first = first_order(&local, &f);
        let Frame {
            k: AngleTrig {
                cot, sb, sm, cm, ..
            },
            e,
            st,
            ct,
            sto,
            cto,
        } = f;
        let a = self.distance;
        let d = self.handedness;

        let x0_ss = c.dx_dss * cto - sm * c.dy_dss * st;
        let y0_ss = -c.dx_dss * sto - sm * c.dy_dss * ct;
        let z0_ss = c.dy_dss * cm;

        let x0_st = c.dx_dstheta * cto - c.dx_ds * sto - sm * (c.dy_dstheta * st + c.dy_ds * ct);
        let y0_st = -c.dx_dstheta * sto - c.dx_ds * cto - sm * (c.dy_dstheta * ct - c.dy_ds * st);
        let z0_st = c.dy_dstheta * cm;

        let x0_tt = -a * sb * ct + c.dx_dthetatheta * cto
            - 2.0 * c.dx_dtheta * sto
            - c.x * cto
            - sm * (c.dy_dthetatheta * st + 2.0 * c.dy_dtheta * ct - c.y * st);
        let y0_tt = a * sb * st - c.dx_dthetatheta * sto - 2.0 * c.dx_dtheta * cto + c.x * sto
            - sm * (c.dy_dthetatheta * ct - 2.0 * c.dy_dtheta * st - c.y * ct);
        let z0_tt = c.dy_dthetatheta * cm;

        let [p0, p0_s, p0_t] = local;
        let p0_ss = DVec3::new(d * x0_ss, y0_ss, z0_ss);
        let p0_st = DVec3::new(d * x0_st, y0_st, z0_st);
        let p0_tt = DVec3::new(d * x0_tt, y0_tt, z0_tt);
        SurfaceJet {
            p: first.p,
            ds: first.ds,
            dtheta: first.dtheta,
            dss: p0_ss * e,
            dstheta: (p0_st + cot * p0_s) * e,
            dthetatheta: (p0_tt + 2.0 * cot * p0_t + cot * cot * p0) * e,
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
    /// The aperture scales by e^(θ cot α).
    fn growth(&self, theta: f64) -> Growth {
        Growth::exponential(self.angles.cot, theta)
    }
}
