//! Spines: pointed bumps H·(1 − x²)^p on a round footprint of radius R,
//! where x is the distance from the spine's centre over R, measured on the
//! surface with the metric at the centre (|∂p/∂s|, |∂p/∂θ|). The power p
//! (≥ 2) is the sharpness: the bump is C¹ at its rim for any p > 1, C² for
//! p > 2, and narrower towards the tip as p grows.
//!
//! Its tip is nearly a paraboloid of radius R²/(2pH): a printer that needs
//! walls of w mm needs that radius to be at least w/2, or the tip prints as
//! nothing. [`blunted`] lowers p, then H, until it is.

use crate::shell::relief::{HeightJet, HeightSource};
use crate::shell::surface::Surface;
use std::cell::RefCell;
use std::sync::atomic::{AtomicU64, Ordering};

/// One spine: its centre in (s, θ) and its footprint's reciprocal radii in
/// parameter units (|∂p/∂s|/R and |∂p/∂θ|/R at the centre).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spine {
    pub s: f64,
    pub theta: f64,
    pub height: f64,
    /// Sharpness p of this spine's profile.
    pub power: f64,
    ks: f64,
    kt: f64,
}

impl Spine {
    /// A spine centred at (s, θ) on `surface`, `radius` across its base in
    /// the surface's units; None where the surface is degenerate.
    pub fn on(
        surface: &dyn Surface,
        (s, theta): (f64, f64),
        height: f64,
        radius: f64,
        power: f64,
    ) -> Option<Spine> {
        let p = surface.eval(s, theta);
        let (es, et) = (p.ds.length(), p.dtheta.length());
        let ok = |v: f64| v.is_finite() && v > 1e-12;
        (ok(es) && ok(et) && radius > 0.0).then(|| Spine {
            s,
            theta,
            height,
            power,
            ks: es / radius,
            kt: et / radius,
        })
    }

    /// A parameter offset from the centre in footprint radii (u, v):
    /// inside the footprint when u² + v² < 1.
    pub fn footprint_coords(&self, ds: f64, dtheta: f64) -> (f64, f64) {
        (self.ks * ds, self.kt * dtheta)
    }

    /// Roughly `other`'s footprint radius over this one's (exact where the
    /// two sit where the surface's metric is the same).
    pub fn radius_ratio(&self, other: &Spine) -> f64 {
        self.kt / other.kt
    }

    /// Half the footprint's extent along θ, in radians.
    fn theta_reach(&self) -> f64 {
        1.0 / self.kt
    }
}

/// The sharpness and height (p, H) of a spine of footprint radius R whose
/// tip radius R²/(2pH) must be at least `tip_radius`: p lowered first (not
/// below 2, where the profile stops being C¹ at its rim), then H.
pub fn blunted(radius: f64, height: f64, power: f64, tip_radius: f64) -> (f64, f64) {
    if tip_radius <= 0.0 || height <= 0.0 {
        return (power, height);
    }
    let p_max = radius * radius / (2.0 * height * tip_radius);
    if p_max >= power {
        (power, height)
    } else if p_max >= 2.0 {
        (p_max, height)
    } else {
        (2.0, radius * radius / (4.0 * tip_radius))
    }
}

/// A set of spines, sorted by θ so a point only visits those that reach it.
#[derive(Debug, Clone)]
pub struct Spines {
    /// Names this set for the per-thread row memo (a clone has the same
    /// spines, so it may share the id).
    id: u64,
    spines: Vec<Spine>,
    /// The largest θ half-extent of any footprint.
    reach: f64,
    /// Some(period) when s wraps (closed aperture).
    s_period: Option<f64>,
}

impl Spines {
    pub fn new(mut spines: Vec<Spine>, s_period: Option<f64>) -> Spines {
        spines.sort_by(|a, b| a.theta.total_cmp(&b.theta));
        let reach = spines.iter().map(Spine::theta_reach).fold(0.0, f64::max);
        static NEXT_ID: AtomicU64 = AtomicU64::new(1);
        Spines {
            id: NEXT_ID.fetch_add(1, Ordering::Relaxed),
            spines,
            reach,
            s_period,
        }
    }

    fn ds(&self, s: f64, centre: f64) -> f64 {
        let d = s - centre;
        match self.s_period {
            Some(t) => d - t * (d / t).round(),
            None => d,
        }
    }
}

/// The spines of one set whose footprints reach a θ, each with its
/// footprint coordinate v: (set id, θ bits, [(index, v)]).
type RowSpines = (u64, u64, Vec<(u32, f64)>);

thread_local! {
    /// The last θ this thread asked of a spine set, and the spines that
    /// reach it. The mesher evaluates a whole row at one θ, and the reach
    /// (the widest footprint's) spans many spines that cannot touch it.
    static ROW: RefCell<RowSpines> = const { RefCell::new((0, 0, Vec::new())) };
}

impl Spines {
    /// Calls `f` with each spine whose footprint holds (s, θ), its
    /// footprint coordinates (u, v) and q = 1 − u² − v² > 0.
    fn for_covering(&self, s: f64, theta: f64, mut f: impl FnMut(&Spine, f64, f64, f64)) {
        ROW.with(|row| {
            let mut row = row.borrow_mut();
            if row.0 != self.id || row.1 != theta.to_bits() {
                let (_, _, list) = &mut *row;
                list.clear();
                let first = self
                    .spines
                    .partition_point(|sp| sp.theta < theta - self.reach);
                for (k, sp) in self.spines.iter().enumerate().skip(first) {
                    if sp.theta > theta + self.reach {
                        break;
                    }
                    // Outside the footprint along θ, q ≤ 0 whatever u is.
                    let v = sp.kt * (theta - sp.theta);
                    if v * v < 1.0 {
                        list.push((k as u32, v));
                    }
                }
                row.0 = self.id;
                row.1 = theta.to_bits();
            }
            for &(k, v) in &row.2 {
                let sp = &self.spines[k as usize];
                let u = sp.ks * self.ds(s, sp.s);
                let q = 1.0 - u * u - v * v;
                if q > 0.0 {
                    f(sp, u, v, q);
                }
            }
        });
    }
}

impl HeightSource for Spines {
    fn height(&self, s: f64, theta: f64) -> HeightJet {
        let mut jet = HeightJet::default();
        self.for_covering(s, theta, |sp, u, v, q| {
            // h = H q^p; q_s = −2 ks u, q_θ = −2 kt v, q_ss = −2 ks², q_sθ = 0.
            let (qs, qt) = (-2.0 * sp.ks * u, -2.0 * sp.kt * v);
            let (qss, qtt) = (-2.0 * sp.ks * sp.ks, -2.0 * sp.kt * sp.kt);
            let p = sp.power;
            let f = sp.height * q.powf(p);
            let f1 = p * f / q;
            let f2 = p * (p - 1.0) * f / (q * q);
            jet.h += f;
            jet.ds += f1 * qs;
            jet.dtheta += f1 * qt;
            jet.dss += f2 * qs * qs + f1 * qss;
            jet.dstheta += f2 * qs * qt;
            jet.dthetatheta += f2 * qt * qt + f1 * qtt;
        });
        jet
    }
    fn value(&self, s: f64, theta: f64) -> f64 {
        let mut h = 0.0;
        self.for_covering(s, theta, |sp, _, _, q| h += sp.height * q.powf(sp.power));
        h
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spine(s: f64, theta: f64) -> Spine {
        Spine {
            s,
            theta,
            height: 2.0,
            power: 3.0,
            ks: 4.0,
            kt: 3.0,
        }
    }

    #[test]
    fn the_tip_is_the_asked_height_and_the_rim_is_flat() {
        let sp = Spines::new(vec![spine(0.5, 1.0)], None);
        assert_eq!(sp.height(0.5, 1.0).h, 2.0);
        let rim = sp.height(0.5 + 0.25 - 1e-9, 1.0);
        assert!(rim.h < 1e-20 && rim.ds.abs() < 1e-12);
        assert_eq!(sp.height(0.5, 1.0 + 0.34).h, 0.0);
    }

    #[test]
    fn derivatives_agree_with_central_differences() {
        let sp = Spines::new(
            vec![
                spine(0.5, 1.0),
                Spine {
                    power: 2.5,
                    ..spine(0.6, 1.1)
                },
            ],
            Some(1.0),
        );
        crate::shell::relief::assert_jet_matches_differences(&sp, 0.55, 1.05, 1e-6, 1e-5);
    }

    #[test]
    fn a_spine_across_the_seam_of_a_closed_aperture_is_whole() {
        let sp = Spines::new(vec![spine(0.02, 1.0)], Some(1.0));
        let below = sp.height(0.98, 1.0).h;
        let above = sp.height(0.06, 1.0).h;
        assert!(below > 0.0 && (below - above).abs() < 1e-12);
    }
}
