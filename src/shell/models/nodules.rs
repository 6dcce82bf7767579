//! The relief the published models carry, as height sources in model units
//! (wrap them in `relief::Grown` to grow with the shell and be in mm):
//! Cortie's nodules and the ridges of Williams' wentletrap.

use crate::shell::relief::gaussian::gaussian_train;
use crate::shell::relief::{HeightJet, HeightSource};
use std::f64::consts::TAU;

/// Cortie's nodules: bumps L·exp(−(2(σ − P)/W1)²)·exp(−(2 f(θ)/W2)²)
/// repeating `count` times per turn, where σ is the position along the
/// aperture.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Nodules {
    /// Height L, in model units.
    pub height: f64,
    /// Position P along the aperture (radians of σ).
    pub position: f64,
    /// Width W1 along the aperture (radians of σ).
    pub width_s: f64,
    /// Width W2 along growth (radians).
    pub width_theta: f64,
    /// N, nodules per turn.
    pub count: f64,
    /// dσ/ds: σ = s for Cortie's ellipse (s is its polar angle); a custom
    /// aperture's whole parameter range spans 2π of σ.
    pub s_scale: f64,
    /// Some(2π) when the aperture is closed: the bump then wraps around it
    /// (summed over its images one turn of σ apart), so the surface has no
    /// seam where s wraps.
    pub s_period: Option<f64>,
}

impl HeightSource for Nodules {
    /// The published form uses f(θ) = (2π/N)(Nθ/2π − round(Nθ/2π)), which
    /// jumps where `round` steps and leaves a crack in the surface whenever
    /// the Gaussian has not died out. Summing the Gaussian over every
    /// neighbouring nodule it reaches (to 3 widths) keeps the same bumps
    /// and the same period, and makes the surface smooth.
    fn height(&self, s: f64, theta: f64) -> HeightJet {
        let sigma = s * self.s_scale;
        let (g, dg, ddg) = gaussian_train(sigma - self.position, self.width_s, self.s_period);
        let (dg, ddg) = (dg * self.s_scale, ddg * self.s_scale * self.s_scale);
        let (t, dt, ddt) = gaussian_train(theta, self.width_theta, Some(TAU / self.count));
        HeightJet {
            h: g * t,
            ds: dg * t,
            dtheta: g * dt,
            dss: ddg * t,
            dstheta: dg * dt,
            dthetatheta: g * ddt,
        }
        .scaled(self.height)
    }
}

/// Power m of the ridges' fade 1 − sin^2m(v/2) towards the axis side of
/// the tube: above 0.9 over the outer half of the tube, 0 at v = π.
const RIDGE_FADE_POWER: i32 = 4;

/// The wentletrap's ridges: the tube radius a + A·sin(f·u) of Williams'
/// variant, as a height A·sin(f·θ) in model units along the normal.
///
/// Where the tube touches its axis (a horn torus, c = a, as both published
/// tori are) the surface folds into the axis along v = π and its normal
/// flips there: any height that is not 0 at v = π would tear the wall
/// open. With `fade_at_axis` the ridges fade out towards v = π by
/// 1 − sin^2m(v/2), which vanishes there to second order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TorusRidges {
    pub amplitude: f64,
    /// f, ridges per radian of u.
    pub frequency: f64,
    pub fade_at_axis: bool,
}

impl TorusRidges {
    /// The fade across the tube and its first two derivatives in v.
    fn fade(&self, v: f64) -> (f64, f64, f64) {
        if !self.fade_at_axis {
            return (1.0, 0.0, 0.0);
        }
        let m = RIDGE_FADE_POWER;
        let (sv, cv) = v.sin_cos();
        // q = sin²(v/2) = (1 − cos v)/2, q' = sin v / 2, q'' = cos v / 2.
        let (q, dq, ddq) = (0.5 * (1.0 - cv), 0.5 * sv, 0.5 * cv);
        let mf = m as f64;
        (
            1.0 - q.powi(m),
            -mf * q.powi(m - 1) * dq,
            -mf * ((mf - 1.0) * q.powi(m - 2) * dq * dq + q.powi(m - 1) * ddq),
        )
    }
}

impl HeightSource for TorusRidges {
    fn height(&self, v: f64, theta: f64) -> HeightJet {
        let (a, f) = (self.amplitude, self.frequency);
        let (sn, cs) = (f * theta).sin_cos();
        let (r, dr, ddr) = (a * sn, a * f * cs, -a * f * f * sn);
        let (g, dg, ddg) = self.fade(v);
        HeightJet {
            h: r * g,
            ds: r * dg,
            dtheta: dr * g,
            dss: r * ddg,
            dstheta: dr * dg,
            dthetatheta: ddr * g,
        }
    }
}
