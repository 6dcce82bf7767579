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
    /// Where the bumps fade out towards an end of an open aperture.
    pub end_fade: Option<EndFade>,
}

/// The nodules fade out towards an open aperture's end that lies next to
/// the coiling axis. The clearance holds that end 2 % of the aperture's
/// height off the axis; a bump raised along the normal there reaches past
/// it (epitonium: 5 % of the height at its columellar end, nine bumps a
/// turn), and the apex's first half turn swept through itself in 312
/// triangle pairs. That end lies inside the solid columella, so the fade
/// changes nothing that shows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EndFade {
    pub s_range: (f64, f64),
    /// The fade's width along s.
    pub width: f64,
    /// Fade towards s-start, towards s-end.
    pub ends: [bool; 2],
}

impl EndFade {
    /// The fade factor at s and its first two derivatives in s: a quintic
    /// smoothstep from 0 at a faded end (flat to second order, so the
    /// surface's normal and curvature stay continuous) to 1 a width away.
    pub fn factor(&self, s: f64) -> (f64, f64, f64) {
        let step = |x: f64| {
            let x = x.clamp(0.0, 1.0);
            (
                x * x * x * (10.0 - 15.0 * x + 6.0 * x * x),
                30.0 * x * x * (1.0 - x) * (1.0 - x),
                60.0 * x * (1.0 - x) * (1.0 - 2.0 * x),
            )
        };
        let w = self.width;
        let (s0, s1) = self.s_range;
        let (a, da, dda) = if self.ends[0] {
            let (f, f1, f2) = step((s - s0) / w);
            (f, f1 / w, f2 / (w * w))
        } else {
            (1.0, 0.0, 0.0)
        };
        let (b, db, ddb) = if self.ends[1] {
            let (f, f1, f2) = step((s1 - s) / w);
            (f, -f1 / w, f2 / (w * w))
        } else {
            (1.0, 0.0, 0.0)
        };
        (a * b, da * b + a * db, dda * b + 2.0 * da * db + a * ddb)
    }
}

impl Nodules {
    /// The bumps' greatest height at s over θ (model units, unfaded).
    pub fn peak(&self, s: f64) -> f64 {
        let (g, _, _) = gaussian_train(
            s * self.s_scale - self.position,
            self.width_s,
            self.s_period,
        );
        let (t, _, _) = gaussian_train(0.0, self.width_theta, Some(TAU / self.count));
        (self.height * g * t).abs()
    }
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
        let (g, dg, ddg) = match &self.end_fade {
            Some(fade) => {
                let (f, df, ddf) = fade.factor(s);
                (g * f, dg * f + g * df, ddg * f + 2.0 * dg * df + g * ddf)
            }
            None => (g, dg, ddg),
        };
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

/// The wentletrap's ridges: Williams' variant makes the tube radius
/// a + A·sin(f·u); here they stand outward only, as a height
/// A·(1 + sin(f·θ)) in model units along the normal (the same ridge from
/// trough to crest, the published tube in the troughs). Signed, the
/// troughs sank into the wall, which is offset from the tube without
/// them, and the outer wall crossed the inner (at one crossing the two
/// points of the same (s, θ) stood 0.47 mm apart for a 1.6 mm wall): the
/// piece of the fourth turn crossed itself and nothing was fused.
///
/// Where the tube comes near its axis (both published tori are horn tori,
/// c = a; the shell holds them only 5 % of a off it, see
/// `TorusSpec::held_c`) a ridge at v = π would reach across the axis, where
/// the sections of successive θ meet. With `fade_at_axis` (the ridge's
/// crest, 2A, would reach the axis) the ridges fade out towards v = π by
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
        let (r, dr, ddr) = (a * (1.0 + sn), a * f * cs, -a * f * f * sn);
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

#[cfg(test)]
mod tests {
    use super::*;

    fn nodules(fade: Option<EndFade>) -> Nodules {
        Nodules {
            height: 1.3,
            position: -1.0,
            width_s: 3.5,
            width_theta: 0.35,
            count: 8.3,
            s_scale: 1.0,
            s_period: None,
            end_fade: fade,
        }
    }

    const FADE: EndFade = EndFade {
        s_range: (-3.9, 0.35),
        width: 0.5,
        ends: [true, false],
    };

    #[test]
    fn faded_nodules_vanish_at_their_end_and_are_whole_a_width_from_it() {
        let (faded, whole) = (nodules(Some(FADE)), nodules(None));
        for k in 0..50 {
            let theta = 0.13 * k as f64;
            let at_end = faded.height(FADE.s_range.0, theta);
            assert_eq!((at_end.h, at_end.ds, at_end.dss), (0.0, 0.0, 0.0));
            for s in [-3.3, -2.0, 0.0, 0.35] {
                assert_eq!(faded.height(s, theta), whole.height(s, theta), "s {s}");
            }
            let (inside, full) = (faded.height(-3.65, theta).h, whole.height(-3.65, theta).h);
            assert!(
                inside.abs() < full.abs() && inside * full >= 0.0,
                "θ {theta}"
            );
        }
    }

    /// The jet's derivatives are those of its height: central differences.
    #[test]
    fn faded_nodules_have_their_own_derivatives() {
        let n = nodules(Some(FADE));
        let h = 1e-5;
        for k in 0..40 {
            let s = -3.9 + 0.6 * k as f64 / 39.0;
            let theta = 0.4 + 0.05 * k as f64;
            let j = n.height(s, theta);
            let f = |s: f64, t: f64| n.height(s, t).h;
            let ds = (f(s + h, theta) - f(s - h, theta)) / (2.0 * h);
            let dss = (n.height(s + h, theta).ds - n.height(s - h, theta).ds) / (2.0 * h);
            let dst = (n.height(s, theta + h).ds - n.height(s, theta - h).ds) / (2.0 * h);
            let scale = 1.0 + j.h.abs();
            assert!(
                (ds - j.ds).abs() < 1e-6 * scale,
                "ds at s {s}: {ds} vs {}",
                j.ds
            );
            assert!(
                (dss - j.dss).abs() < 1e-4 * scale,
                "dss at s {s}: {dss} vs {}",
                j.dss
            );
            assert!((dst - j.dstheta).abs() < 1e-4 * scale, "dsθ at s {s}");
        }
    }
}
