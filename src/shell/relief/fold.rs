//! How much relief a surface takes before it folds.
//!
//! Displacing p by h·n̂ gives tangents p_s + h n̂_s + h_s n̂ and
//! p_θ + h n̂_θ + h_θ n̂. The components along n̂ only tilt the new normal; the
//! displaced surface turns inside out exactly where the tangential part
//! (p_s + λh n̂_s) × (p_θ + λh n̂_θ) · n̂ changes sign — where the height
//! passes the radius of curvature on the side the normal converges
//! towards (grooves, the umbilicus, the columella). That is a quadratic in
//! the relief's scale λ, solved at every sample.

use crate::shell::relief::{HeightSource, unit_normal_derivatives};
use crate::shell::surface::Surface;
use rayon::prelude::*;

/// Share of the base's local area the displaced surface must keep: relief
/// that would squeeze it further is lowered (0 would be the fold itself).
pub const MIN_AREA_RATIO: f64 = 0.25;

/// Where the relief had to be lowered, and to what share of its height.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FoldLimit {
    /// Scale (0, 1] of the relief that keeps [`MIN_AREA_RATIO`] everywhere
    /// sampled; 1 when the relief fits as asked.
    pub scale: f64,
    /// The sample that set the limit.
    pub at: (f64, f64),
}

/// The smallest λ > 0 with a + bλ + cλ² = r·a (a > 0), or ∞.
fn first_crossing(a: f64, b: f64, c: f64, r: f64) -> f64 {
    // c λ² + b λ + (1 − r) a = 0
    let k = (1.0 - r) * a;
    if c.abs() < 1e-300 {
        return if b < 0.0 { -k / b } else { f64::INFINITY };
    }
    let disc = b * b - 4.0 * c * k;
    if disc < 0.0 {
        return f64::INFINITY;
    }
    let sq = disc.sqrt();
    let roots = [(-b - sq) / (2.0 * c), (-b + sq) / (2.0 * c)];
    roots
        .into_iter()
        .filter(|l| *l > 0.0)
        .fold(f64::INFINITY, f64::min)
}

/// The base's part of the fold test at a set of samples: the coefficients
/// of the quadratic that depend on the surface alone, so each round of the
/// size ↔ relief fixed point (the same samples, another height) only
/// evaluates the height.
pub struct FoldSamples {
    samples: Vec<(f64, f64)>,
    /// Per sample: |a| (the base's area element along n̂) and the
    /// coefficients of h and h² in the displaced one, oriented so the
    /// undisplaced area is positive; None where the base is degenerate.
    coefficients: Vec<Option<(f64, f64, f64)>>,
}

impl FoldSamples {
    pub fn new(base: &dyn Surface, outward: f64, samples: &[(f64, f64)]) -> FoldSamples {
        let coefficients = samples
            .par_iter()
            .map(|&(s, t)| {
                let jet = base.eval2(s, t);
                let [n, n_s, n_t] = unit_normal_derivatives(&jet, outward);
                let a = jet.ds.cross(jet.dtheta).dot(n);
                if a.is_nan() || a.abs() <= 1e-300 {
                    return None;
                }
                let sign = a.signum();
                let b = (n_s.cross(jet.dtheta) + jet.ds.cross(n_t)).dot(n) * sign;
                let c = n_s.cross(n_t).dot(n) * sign;
                Some((a.abs(), b, c))
            })
            .collect();
        FoldSamples {
            samples: samples.to_vec(),
            coefficients,
        }
    }

    /// Whether these are the coefficients at exactly `samples`.
    pub fn at(&self, samples: &[(f64, f64)]) -> bool {
        self.samples == samples
    }

    /// The fold limit of `height` at the samples.
    pub fn limit(&self, height: &dyn HeightSource) -> FoldLimit {
        let worst = self
            .samples
            .par_iter()
            .zip(&self.coefficients)
            .map(|(&(s, t), coefficients)| {
                // Only the height's value enters the quadratic.
                let h = height.value(s, t);
                match coefficients {
                    Some((a, b, c)) if h != 0.0 => {
                        (first_crossing(*a, h * b, h * h * c, MIN_AREA_RATIO), (s, t))
                    }
                    _ => (f64::INFINITY, (s, t)),
                }
            })
            .reduce(
                || (f64::INFINITY, (0.0, 0.0)),
                |x, y| if y.0 < x.0 { y } else { x },
            );
        FoldLimit {
            scale: worst.0.min(1.0),
            at: worst.1,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_first_crossing_solves_the_quadratic() {
        // 1 − λ² = 0.25 at λ = √0.75.
        assert!((first_crossing(1.0, 0.0, -1.0, 0.25) - 0.75f64.sqrt()).abs() < 1e-15);
        // Growing area never crosses.
        assert_eq!(first_crossing(1.0, 2.0, 1.0, 0.25), f64::INFINITY);
        // Linear: 1 − 2λ = 0.25 at λ = 0.375.
        assert_eq!(first_crossing(1.0, -2.0, 0.0, 0.25), 0.375);
    }
}
