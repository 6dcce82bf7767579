//! Analytic shell surfaces. Every model gives the point and its exact first
//! partial derivatives, so normals and wall offsets never come from a mesh.
//!
//! Parameters: `s` runs around the aperture (the generating curve), `theta`
//! is the coiling angle (growth). Both in radians.

use glam::DVec3;

/// A point of a surface with its exact partial derivatives.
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

/// A parametric shell surface over `s_range() × theta_range()`.
pub trait Surface: Send + Sync {
    fn eval(&self, s: f64, theta: f64) -> SurfacePoint;

    fn point(&self, s: f64, theta: f64) -> DVec3 {
        self.eval(s, theta).p
    }

    fn s_range(&self) -> (f64, f64);

    fn theta_range(&self) -> (f64, f64);

    /// True when the generating curve is closed (s is periodic over its range).
    fn s_closed(&self) -> bool;

    /// Growth in θ from one whorl to the next (2π for coiled shells).
    fn whorl_period(&self) -> f64 {
        std::f64::consts::TAU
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
}

impl Surface for Box<dyn Surface> {
    fn eval(&self, s: f64, theta: f64) -> SurfacePoint {
        (**self).eval(s, theta)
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
