//! Sums, products and scalings of height sources, and growth with the shell
//! for heights given at the lip.

use crate::shell::relief::{HeightJet, HeightSource};
use crate::shell::surface::Surface;
use std::sync::Arc;

impl std::ops::Add for HeightJet {
    type Output = HeightJet;
    fn add(self, o: HeightJet) -> HeightJet {
        HeightJet {
            h: self.h + o.h,
            ds: self.ds + o.ds,
            dtheta: self.dtheta + o.dtheta,
            dss: self.dss + o.dss,
            dstheta: self.dstheta + o.dstheta,
            dthetatheta: self.dthetatheta + o.dthetatheta,
        }
    }
}

impl HeightJet {
    /// The product of two heights (Leibniz rule).
    pub fn times(self, o: HeightJet) -> HeightJet {
        HeightJet {
            h: self.h * o.h,
            ds: self.ds * o.h + self.h * o.ds,
            dtheta: self.dtheta * o.h + self.h * o.dtheta,
            dss: self.dss * o.h + 2.0 * self.ds * o.ds + self.h * o.dss,
            dstheta: self.dstheta * o.h
                + self.ds * o.dtheta
                + self.dtheta * o.ds
                + self.h * o.dstheta,
            dthetatheta: self.dthetatheta * o.h
                + 2.0 * self.dtheta * o.dtheta
                + self.h * o.dthetatheta,
        }
    }
}

/// The sum of several height sources.
pub struct Sum(pub Vec<Box<dyn HeightSource>>);

impl HeightSource for Sum {
    fn height(&self, s: f64, theta: f64) -> HeightJet {
        self.0
            .iter()
            .fold(HeightJet::default(), |acc, h| acc + h.height(s, theta))
    }
    fn value(&self, s: f64, theta: f64) -> f64 {
        self.0.iter().fold(0.0, |acc, h| acc + h.value(s, theta))
    }
}

/// The product of two height sources.
pub struct Product<A, B>(pub A, pub B);

impl<A: HeightSource, B: HeightSource> HeightSource for Product<A, B> {
    fn height(&self, s: f64, theta: f64) -> HeightJet {
        self.0.height(s, theta).times(self.1.height(s, theta))
    }
    fn value(&self, s: f64, theta: f64) -> f64 {
        self.0.value(s, theta) * self.1.value(s, theta)
    }
}

/// A height source times a constant.
pub struct ScaledHeight<H>(pub H, pub f64);

impl<H: HeightSource> HeightSource for ScaledHeight<H> {
    fn height(&self, s: f64, theta: f64) -> HeightJet {
        self.0.height(s, theta).scaled(self.1)
    }
    fn value(&self, s: f64, theta: f64) -> f64 {
        self.0.value(s, theta) * self.1
    }
}

impl<H: HeightSource + ?Sized> HeightSource for Arc<H> {
    fn height(&self, s: f64, theta: f64) -> HeightJet {
        (**self).height(s, theta)
    }
    fn value(&self, s: f64, theta: f64) -> f64 {
        (**self).value(s, theta)
    }
}

/// C² smoothstep 6x⁵ − 15x⁴ + 10x³ on [0, 1] (0 below, 1 above) and its
/// first two derivatives.
fn smoothstep(x: f64) -> (f64, f64, f64) {
    if x <= 0.0 {
        return (0.0, 0.0, 0.0);
    }
    if x >= 1.0 {
        return (1.0, 0.0, 0.0);
    }
    let (x2, x3) = (x * x, x * x * x);
    (
        x3 * (10.0 - 15.0 * x + 6.0 * x2),
        30.0 * x2 * (1.0 - x) * (1.0 - x),
        60.0 * x * (1.0 - x) * (1.0 - 2.0 * x),
    )
}

/// A factor that rises from 0 to 1 over `[start, start + rise]` and falls
/// back to 0 over `[end − fall, end]` in θ (C²): relief fades out where a
/// cap cuts the shell across, so no rib or cord meets the cap slantwise
/// and leaves a wedge thinner than the wall.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThetaFade {
    pub start: Option<(f64, f64)>,
    pub end: Option<(f64, f64)>,
}

impl HeightSource for ThetaFade {
    fn height(&self, _s: f64, theta: f64) -> HeightJet {
        let (mut f, mut d, mut dd) = (1.0, 0.0, 0.0);
        let mut times = |(g, dg, ddg): (f64, f64, f64)| {
            (f, d, dd) = (f * g, d * g + f * dg, dd * g + 2.0 * d * dg + f * ddg);
        };
        if let Some((a, len)) = self.start {
            let (g, dg, ddg) = smoothstep((theta - a) / len);
            times((g, dg / len, ddg / (len * len)));
        }
        if let Some((b, len)) = self.end {
            let (g, dg, ddg) = smoothstep((b - theta) / len);
            times((g, -dg / len, ddg / (len * len)));
        }
        HeightJet {
            h: f,
            dtheta: d,
            dthetatheta: dd,
            ..HeightJet::default()
        }
    }
}

/// The growth of the shell since the lip, g(θ)/g(θ_lip) with g the
/// surface's growth factor: relief given at the lip keeps its proportions
/// on every whorl.
#[derive(Clone)]
pub struct LipGrowth {
    pub surface: Arc<dyn Surface>,
    /// 1 / g(θ_lip).
    pub inv_lip_growth: f64,
}

impl LipGrowth {
    pub fn new(surface: Arc<dyn Surface>) -> LipGrowth {
        let lip = surface.growth(surface.theta_range().1).factor;
        LipGrowth {
            surface,
            inv_lip_growth: 1.0 / lip,
        }
    }
}

impl ThetaFade {
    /// No fade: the factor 1 everywhere.
    pub const NONE: ThetaFade = ThetaFade {
        start: None,
        end: None,
    };
}

/// A height times a factor of θ alone — the growth since the lip, a scale
/// (the fold limit's) and the fades where caps cut the shell — applied as
/// one jet: the mesher asks for every point, and three wrappers each
/// multiplying a whole jet cost more than the height beneath them.
pub struct ThetaScaled {
    pub inner: Arc<dyn HeightSource>,
    pub growth: Option<LipGrowth>,
    pub scale: f64,
    pub fade: ThetaFade,
}

impl ThetaScaled {
    /// The factor f(θ) and its first two derivatives.
    fn factor(&self, theta: f64) -> (f64, f64, f64) {
        let fade = self.fade.height(0.0, theta);
        let (g, dg, ddg) = match &self.growth {
            Some(l) => {
                let g = l.surface.growth(theta);
                let k = l.inv_lip_growth;
                (g.factor * k, g.dtheta * k, g.dthetatheta * k)
            }
            None => (1.0, 0.0, 0.0),
        };
        let k = self.scale;
        (
            k * fade.h * g,
            k * (fade.dtheta * g + fade.h * dg),
            k * (fade.dthetatheta * g + 2.0 * fade.dtheta * dg + fade.h * ddg),
        )
    }
}

impl HeightSource for ThetaScaled {
    fn height(&self, s: f64, theta: f64) -> HeightJet {
        let (f, df, ddf) = self.factor(theta);
        if (f, df, ddf) == (0.0, 0.0, 0.0) {
            return HeightJet::default();
        }
        let h = self.inner.height(s, theta);
        HeightJet {
            h: h.h * f,
            ds: h.ds * f,
            dtheta: h.dtheta * f + h.h * df,
            dss: h.dss * f,
            dstheta: h.dstheta * f + h.ds * df,
            dthetatheta: h.dthetatheta * f + 2.0 * h.dtheta * df + h.h * ddf,
        }
    }
    fn value(&self, s: f64, theta: f64) -> f64 {
        let f = self.factor(theta).0;
        if f == 0.0 {
            return 0.0;
        }
        self.inner.value(s, theta) * f
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Poly;
    impl HeightSource for Poly {
        // h = s²θ + 3θ
        fn height(&self, s: f64, t: f64) -> HeightJet {
            HeightJet {
                h: s * s * t + 3.0 * t,
                ds: 2.0 * s * t,
                dtheta: s * s + 3.0,
                dss: 2.0 * t,
                dstheta: 2.0 * s,
                dthetatheta: 0.0,
            }
        }
    }

    #[test]
    fn the_fade_is_zero_at_the_ends_one_between_and_smooth() {
        let fade = ThetaFade {
            start: Some((1.0, 0.5)),
            end: Some((4.0, 0.25)),
        };
        assert_eq!(fade.height(0.0, 1.0).h, 0.0);
        assert_eq!(fade.height(0.0, 4.0).h, 0.0);
        assert_eq!(fade.height(0.0, 2.5).h, 1.0);
        for t in [1.2, 1.4, 3.8, 3.9] {
            crate::shell::relief::assert_jet_matches_differences(&fade, 0.0, t, 1e-6, 1e-4);
        }
    }

    #[test]
    fn the_product_of_a_source_with_itself_is_its_square() {
        // h² = (s²θ + 3θ)²; ∂²/∂s∂θ of it at (s, θ) = (1, 2): 2(2sθ)(s² + 3)
        // + 2h·2s = 2·4·4 + 2·8·2 = 64.
        let sq = Product(Poly, Poly).height(1.0, 2.0);
        assert_eq!(sq.h, 64.0);
        assert_eq!(sq.dstheta, 64.0);
        // ∂²/∂s²: 2(2sθ)² + 2h·2θ = 2·16 + 2·8·4 = 96.
        assert_eq!(sq.dss, 96.0);
    }
}
