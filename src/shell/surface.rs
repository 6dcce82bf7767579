//! Analytic shell surfaces. Every model gives the point with its exact first
//! and second partial derivatives, so normals, wall offsets and relief never
//! come from a mesh.
//!
//! Parameters: `s` runs around the aperture (the generating curve), `theta`
//! is the coiling angle (growth). Both in radians.

use glam::DVec3;
use std::sync::Arc;

/// Samples around the lip that [`outward_sign`] judges the orientation on.
pub const OUTWARD_SIGN_SAMPLES: usize = 1024;
/// Parameter step (radians) of [`jet_by_differences`]. Central differences
/// of exact first derivatives err by about step²·|p''''|/6 and by rounding
/// about 1e-14·|p'|/step. At 2e-6 rounding stays near 1e-8 of |p'|, and a
/// Gaussian rib 0.4° wide (the narrowest relief of the presets, whose
/// fourth derivative is some 10/(w/2)² times its second) errs by about
/// 5e-7 of |p''|.
pub const JET_DIFFERENCE_STEP: f64 = 2e-6;

/// A point of a surface with its exact first partial derivatives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfacePoint {
    pub p: DVec3,
    /// ∂p/∂s (along the aperture).
    pub ds: DVec3,
    /// ∂p/∂θ (along growth).
    pub dtheta: DVec3,
}

impl SurfacePoint {
    /// Unnormalised normal ∂p/∂s × ∂p/∂θ.
    pub fn normal_raw(&self) -> DVec3 {
        self.ds.cross(self.dtheta)
    }

    /// Unit normal, or zero where the surface is degenerate.
    pub fn normal(&self) -> DVec3 {
        self.normal_raw().normalize_or_zero()
    }

    pub fn scaled(self, k: f64) -> Self {
        SurfacePoint {
            p: self.p * k,
            ds: self.ds * k,
            dtheta: self.dtheta * k,
        }
    }
}

/// A point of a surface with its first and second partial derivatives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceJet {
    pub p: DVec3,
    /// ∂p/∂s.
    pub ds: DVec3,
    /// ∂p/∂θ.
    pub dtheta: DVec3,
    /// ∂²p/∂s².
    pub dss: DVec3,
    /// ∂²p/∂s∂θ.
    pub dstheta: DVec3,
    /// ∂²p/∂θ².
    pub dthetatheta: DVec3,
}

impl SurfaceJet {
    /// The point and its first derivatives.
    pub fn first(&self) -> SurfacePoint {
        SurfacePoint {
            p: self.p,
            ds: self.ds,
            dtheta: self.dtheta,
        }
    }

    pub fn scaled(self, k: f64) -> Self {
        SurfaceJet {
            p: self.p * k,
            ds: self.ds * k,
            dtheta: self.dtheta * k,
            dss: self.dss * k,
            dstheta: self.dstheta * k,
            dthetatheta: self.dthetatheta * k,
        }
    }

    /// Derivatives of the unnormalised normal N = ∂s × ∂θ: (N, ∂N/∂s, ∂N/∂θ).
    pub fn normal_raw_derivatives(&self) -> (DVec3, DVec3, DVec3) {
        (
            self.ds.cross(self.dtheta),
            self.dss.cross(self.dtheta) + self.ds.cross(self.dstheta),
            self.dstheta.cross(self.dtheta) + self.ds.cross(self.dthetatheta),
        )
    }
}

/// How large the aperture is at θ relative to θ = 0 (its linear scale), and
/// the first two θ-derivatives of that factor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Growth {
    pub factor: f64,
    pub dtheta: f64,
    pub dthetatheta: f64,
}

impl Growth {
    /// A surface that does not grow.
    pub const NONE: Growth = Growth {
        factor: 1.0,
        dtheta: 0.0,
        dthetatheta: 0.0,
    };

    /// e^(rate·θ) and its derivatives.
    pub fn exponential(rate: f64, theta: f64) -> Growth {
        let g = (rate * theta).exp();
        Growth {
            factor: g,
            dtheta: rate * g,
            dthetatheta: rate * rate * g,
        }
    }
}

/// A parametric shell surface over `s_range() × theta_range()`.
pub trait Surface: Send + Sync {
    /// The point and its first derivatives: the fast path.
    fn eval(&self, s: f64, theta: f64) -> SurfacePoint;

    /// The point with first and second derivatives; its first-order part is
    /// exactly (bit for bit) what [`Surface::eval`] returns.
    fn eval2(&self, s: f64, theta: f64) -> SurfaceJet;

    fn point(&self, s: f64, theta: f64) -> DVec3 {
        self.eval(s, theta).p
    }

    /// Second derivatives good enough to plan a tessellation (the planner
    /// budgets rows and samples with them; it places no point by them):
    /// [`Surface::eval2`] unless a surface has a cheaper approximation (a
    /// relieved surface leaves out the terms that need its base's third
    /// derivatives, instead of differencing five evaluations).
    fn plan_jet(&self, s: f64, theta: f64) -> SurfaceJet {
        self.eval2(s, theta)
    }

    fn s_range(&self) -> (f64, f64);

    fn theta_range(&self) -> (f64, f64);

    /// True when the generating curve is closed (s is periodic over its range).
    fn s_closed(&self) -> bool;

    /// Growth in θ from one whorl to the next (2π for coiled shells).
    fn whorl_period(&self) -> f64 {
        std::f64::consts::TAU
    }

    /// The aperture's linear scale at θ relative to θ = 0, with derivatives:
    /// relief that grows with the shell is multiplied by it. A surface that
    /// does not say is taken not to grow.
    fn growth(&self, _theta: f64) -> Growth {
        Growth::NONE
    }

    /// The aperture's linear scale at θ relative to θ = 0.
    fn growth_factor(&self, theta: f64) -> f64 {
        self.growth(theta).factor
    }
}

/// A surface scaled uniformly (model units → millimetres).
pub struct Scaled<S> {
    pub inner: S,
    pub factor: f64,
}

impl<S: Surface> Surface for Scaled<S> {
    fn eval(&self, s: f64, theta: f64) -> SurfacePoint {
        self.inner.eval(s, theta).scaled(self.factor)
    }
    fn eval2(&self, s: f64, theta: f64) -> SurfaceJet {
        self.inner.eval2(s, theta).scaled(self.factor)
    }
    fn point(&self, s: f64, theta: f64) -> DVec3 {
        self.inner.point(s, theta) * self.factor
    }
    fn plan_jet(&self, s: f64, theta: f64) -> SurfaceJet {
        self.inner.plan_jet(s, theta).scaled(self.factor)
    }
    fn s_range(&self) -> (f64, f64) {
        self.inner.s_range()
    }
    fn theta_range(&self) -> (f64, f64) {
        self.inner.theta_range()
    }
    fn s_closed(&self) -> bool {
        self.inner.s_closed()
    }
    fn whorl_period(&self) -> f64 {
        self.inner.whorl_period()
    }
    fn growth(&self, theta: f64) -> Growth {
        self.inner.growth(theta)
    }
}

/// A surface whose θ range starts later: the spire cut at `theta_start`.
pub struct FromTheta<S> {
    pub inner: S,
    pub theta_start: f64,
}

impl<S: Surface> Surface for FromTheta<S> {
    fn eval(&self, s: f64, theta: f64) -> SurfacePoint {
        self.inner.eval(s, theta)
    }
    fn eval2(&self, s: f64, theta: f64) -> SurfaceJet {
        self.inner.eval2(s, theta)
    }
    fn point(&self, s: f64, theta: f64) -> DVec3 {
        self.inner.point(s, theta)
    }
    fn plan_jet(&self, s: f64, theta: f64) -> SurfaceJet {
        self.inner.plan_jet(s, theta)
    }
    fn s_range(&self) -> (f64, f64) {
        self.inner.s_range()
    }
    fn theta_range(&self) -> (f64, f64) {
        (self.theta_start, self.inner.theta_range().1)
    }
    fn s_closed(&self) -> bool {
        self.inner.s_closed()
    }
    fn whorl_period(&self) -> f64 {
        self.inner.whorl_period()
    }
    fn growth(&self, theta: f64) -> Growth {
        self.inner.growth(theta)
    }
}

/// Forwards every method to the pointee (for `&`, `Box` and `Arc`).
macro_rules! forward_surface {
    ($($ptr:ty),*) => {$(
        impl<S: Surface + ?Sized> Surface for $ptr {
            fn eval(&self, s: f64, theta: f64) -> SurfacePoint {
                (**self).eval(s, theta)
            }
            fn eval2(&self, s: f64, theta: f64) -> SurfaceJet {
                (**self).eval2(s, theta)
            }
            fn point(&self, s: f64, theta: f64) -> DVec3 {
                (**self).point(s, theta)
            }
            fn plan_jet(&self, s: f64, theta: f64) -> SurfaceJet {
                (**self).plan_jet(s, theta)
            }
            fn s_range(&self) -> (f64, f64) {
                (**self).s_range()
            }
            fn theta_range(&self) -> (f64, f64) {
                (**self).theta_range()
            }
            fn s_closed(&self) -> bool {
                (**self).s_closed()
            }
            fn whorl_period(&self) -> f64 {
                (**self).whorl_period()
            }
            fn growth(&self, theta: f64) -> Growth {
                (**self).growth(theta)
            }
        }
    )*};
}
forward_surface!(&S, Box<S>, Arc<S>);

/// Second derivatives by central differences of the exact first
/// derivatives (one-sided, second order, within `JET_DIFFERENCE_STEP` of a
/// range end, where models need not extend smoothly). For surfaces whose
/// exact second derivatives would need third derivatives of another surface
/// (relief along a normal). The first-order part is `eval` exactly.
pub fn jet_by_differences<S: Surface + ?Sized>(surface: &S, s: f64, theta: f64) -> SurfaceJet {
    let e = surface.eval(s, theta);
    let (dss, dtheta_ds) = difference(s, surface.s_range(), e, |x| surface.eval(x, theta));
    let (ds_dtheta, dthetatheta) =
        difference(theta, surface.theta_range(), e, |x| surface.eval(s, x));
    SurfaceJet {
        p: e.p,
        ds: e.ds,
        dtheta: e.dtheta,
        dss,
        dstheta: 0.5 * (dtheta_ds + ds_dtheta),
        dthetatheta,
    }
}

/// d/dx of (∂s, ∂θ) at x, where `fx` = f(x), by differences over `f`.
fn difference(
    x: f64,
    (lo, hi): (f64, f64),
    fx: SurfacePoint,
    f: impl Fn(f64) -> SurfacePoint,
) -> (DVec3, DVec3) {
    let h = JET_DIFFERENCE_STEP;
    if x - h >= lo && x + h <= hi {
        let (a, b) = (f(x - h), f(x + h));
        return ((b.ds - a.ds) / (2.0 * h), (b.dtheta - a.dtheta) / (2.0 * h));
    }
    // Forward from the low end, backward from the high end.
    let dir = if x - h < lo { 1.0 } else { -1.0 };
    let (a, b) = (f(x + dir * h), f(x + 2.0 * dir * h));
    let d = |q0: DVec3, q1: DVec3, q2: DVec3| dir * (-3.0 * q0 + 4.0 * q1 - q2) / (2.0 * h);
    (d(fx.ds, a.ds, b.ds), d(fx.dtheta, a.dtheta, b.dtheta))
}

/// ±1 such that `sign · (∂p/∂s × ∂p/∂θ)` points out of the shell, judged
/// on the lip (the last row, the largest loop) from an analytic sampling.
///
/// The loop (closed by its chord when the aperture is open) has a vector
/// area A; going along the loop with tangent t, the outward direction in
/// its plane is t × A whatever the loop's shape (convex or not). The sign
/// is that of the normals' agreement with it, weighted by arc length.
/// Returns +1 when the lip is degenerate (a point).
pub fn outward_sign(surface: &dyn Surface) -> f64 {
    let (s0, s1) = surface.s_range();
    let theta = surface.theta_range().1;
    let n = OUTWARD_SIGN_SAMPLES;
    // A closed curve's last sample precedes the wrap; an open one's is its end.
    let count = if surface.s_closed() { n } else { n + 1 };
    let pts: Vec<SurfacePoint> = (0..count)
        .map(|k| surface.eval(s0 + (s1 - s0) * k as f64 / n as f64, theta))
        .collect();
    let centre = pts.iter().map(|e| e.p).sum::<DVec3>() / count as f64;
    let area: DVec3 = (0..count)
        .map(|k| (pts[k].p - centre).cross(pts[(k + 1) % count].p - centre))
        .sum::<DVec3>()
        * 0.5;
    let area_dir = area.normalize_or_zero();
    let score: f64 = pts
        .iter()
        .map(|e| e.normal().dot(e.ds.cross(area_dir)))
        .sum();
    if score < 0.0 { -1.0 } else { 1.0 }
}

/// Length of the aperture curve at `theta`, by `n` chords.
pub fn aperture_perimeter(surface: &dyn Surface, theta: f64, n: usize) -> f64 {
    let (s0, s1) = surface.s_range();
    let n = n.max(8);
    let mut len = 0.0;
    let mut prev = surface.point(s0, theta);
    for i in 1..=n {
        let s = s0 + (s1 - s0) * i as f64 / n as f64;
        let q = surface.point(s, theta);
        len += prev.distance(q);
        prev = q;
    }
    len
}
