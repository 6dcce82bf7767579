//! Raup's model: the aperture centre on a logarithmic helico-spiral,
//! r(θ) = r0·k^(θ/2π), z(θ) = z0·k^(θ/2π), the aperture in the plane of the
//! radial direction and the axis, growing by the same factor.

use super::curve::{CurvePoint, GeneratingCurve};
use crate::shell::surface::{Growth, Surface, SurfaceJet, SurfacePoint};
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

/// The θ-dependent quantities of one evaluation.
struct Frame {
    lambda: f64,
    /// ρ(θ), the aperture's radius.
    rho: f64,
    /// r(θ) + ρ·X and z(θ) + ρ·Y: distance from the axis and height.
    radial: f64,
    axial: f64,
    e_r: DVec3,
    e_t: DVec3,
}

/// The θ-dependent factors of the last evaluation on this thread, keyed by
/// (k, θ): the mesher and the planner evaluate a row's points at one θ,
/// so the logarithm, exponential and sine/cosine are taken once per row.
type ThetaFactors = (u64, u64, [f64; 4]);

thread_local! {
    static LAST_FACTORS: std::cell::Cell<Option<ThetaFactors>> =
        const { std::cell::Cell::new(None) };
}

/// (λ = ln k / 2π, g = e^(λθ), sin θ, cos θ).
fn theta_factors(k: f64, theta: f64) -> [f64; 4] {
    LAST_FACTORS.with(|last| {
        if let Some((kb, tb, v)) = last.get()
            && kb == k.to_bits()
            && tb == theta.to_bits()
        {
            return v;
        }
        let lambda = k.ln() / TAU;
        let (st, ct) = theta.sin_cos();
        let v = [lambda, (lambda * theta).exp(), st, ct];
        last.set(Some((k.to_bits(), theta.to_bits(), v)));
        v
    })
}

impl<C: GeneratingCurve> Raup<C> {
    fn frame(&self, c: &CurvePoint, theta: f64) -> Frame {
        let [lambda, g, st, ct] = theta_factors(self.k, theta);
        let (r, z, rho) = (self.r0 * g, self.z0 * g, self.aperture_radius0 * g);
        let d = self.handedness;
        Frame {
            lambda,
            rho,
            radial: r + rho * c.x,
            axial: z + rho * c.y,
            e_r: DVec3::new(d * ct, st, 0.0),
            e_t: DVec3::new(-d * st, ct, 0.0),
        }
    }
}

fn first_order(c: &CurvePoint, f: &Frame) -> SurfacePoint {
    let Frame {
        lambda,
        rho,
        radial,
        axial,
        e_r,
        e_t,
    } = *f;
    SurfacePoint {
        p: e_r * radial + DVec3::Z * axial,
        ds: e_r * (rho * c.dx_ds) + DVec3::Z * (rho * c.dy_ds),
        dtheta: e_r * (lambda * radial + rho * c.dx_dtheta)
            + e_t * radial
            + DVec3::Z * (lambda * axial + rho * c.dy_dtheta),
    }
}

impl<C: GeneratingCurve> Surface for Raup<C> {
    fn eval(&self, s: f64, theta: f64) -> SurfacePoint {
        let c = self.curve.eval(s, theta);
        first_order(&c, &self.frame(&c, theta))
    }
    fn eval2(&self, s: f64, theta: f64) -> SurfaceJet {
        let c = self.curve.eval2(s, theta);
        let c1 = c.first();
        let f = self.frame(&c1, theta);
        let first = first_order(&c1, &f);
        let Frame {
            lambda,
            rho,
            radial,
            axial,
            e_r,
            e_t,
        } = f;
        // ∂e_r/∂θ = e_t, ∂e_t/∂θ = −e_r, ∂ρ/∂θ = λρ.
        let radial_t = lambda * radial + rho * c.dx_dtheta;
        let axial_t = lambda * axial + rho * c.dy_dtheta;
        let radial_tt = lambda * radial_t + lambda * rho * c.dx_dtheta + rho * c.dx_dthetatheta;
        let axial_tt = lambda * axial_t + lambda * rho * c.dy_dtheta + rho * c.dy_dthetatheta;
        SurfaceJet {
            p: first.p,
            ds: first.ds,
            dtheta: first.dtheta,
            dss: e_r * (rho * c.dx_dss) + DVec3::Z * (rho * c.dy_dss),
            dstheta: e_t * (rho * c.dx_ds)
                + e_r * (lambda * rho * c.dx_ds + rho * c.dx_dstheta)
                + DVec3::Z * (lambda * rho * c.dy_ds + rho * c.dy_dstheta),
            dthetatheta: e_r * (radial_tt - radial) + e_t * (2.0 * radial_t) + DVec3::Z * axial_tt,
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
    /// The aperture scales by k^(θ/2π).
    fn growth(&self, theta: f64) -> Growth {
        // Growth::exponential(λ, θ), from the row's cached factors.
        let [lambda, g, _, _] = theta_factors(self.k, theta);
        Growth {
            factor: g,
            dtheta: lambda * g,
            dthetatheta: lambda * lambda * g,
        }
    }
}
