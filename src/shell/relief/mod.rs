//! Relief as a decorator over any surface: the base surface moved along its
//! outward unit normal by a height field, p' = p + h·n̂.
//!
//! ```text
//! Surface (base, exact 2nd derivatives) + HeightSource h(s, θ) ─► Displaced
//! ```
//!
//! The displaced surface has exact first derivatives (they need the
//! normal's derivatives, hence the base's exact second derivatives). Its
//! second derivatives would need the base's third: they come from central
//! differences of the exact first derivatives ([`jet_by_differences`]).
//!
//! The sources: Cortie's nodules and Williams' ridges (`models::nodules`),
//! and the `[relief]` table of a spec ([`spec`]): ribs and varices
//! ([`ribs`]), spines ([`spines`]), a pattern grown on the shell made
//! smooth ([`grid`], [`pattern`]), their sums and products ([`combine`]),
//! lowered where they would fold the surface ([`fold`]).

use crate::shell::surface::{Growth, Surface, SurfaceJet, SurfacePoint, jet_by_differences};
use glam::DVec3;

pub mod combine;
pub mod fold;
pub mod gaussian;
pub mod grid;
pub mod pattern;
pub mod ribs;
pub mod spec;
pub mod spines;

/// A height and its partial derivatives up to second order in s and θ.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HeightJet {
    pub h: f64,
    pub ds: f64,
    pub dtheta: f64,
    pub dss: f64,
    pub dstheta: f64,
    pub dthetatheta: f64,
}

impl HeightJet {
    /// A constant height.
    pub fn constant(h: f64) -> HeightJet {
        HeightJet {
            h,
            ..Default::default()
        }
    }

    pub fn scaled(self, k: f64) -> HeightJet {
        HeightJet {
            h: self.h * k,
            ds: self.ds * k,
            dtheta: self.dtheta * k,
            dss: self.dss * k,
            dstheta: self.dstheta * k,
            dthetatheta: self.dthetatheta * k,
        }
    }

    /// This height multiplied by a function of θ alone, g(θ) (product rule).
    pub fn times_growth(self, g: Growth) -> HeightJet {
        let (f, f1, f2) = (g.factor, g.dtheta, g.dthetatheta);
        HeightJet {
            h: f * self.h,
            ds: f * self.ds,
            dtheta: f1 * self.h + f * self.dtheta,
            dss: f * self.dss,
            dstheta: f1 * self.ds + f * self.dstheta,
            dthetatheta: f2 * self.h + 2.0 * f1 * self.dtheta + f * self.dthetatheta,
        }
    }
}

/// A height field over a surface's parameters, (s, θ) in radians. Used by
/// [`Displaced`] the height is in mm; model-unit sources are wrapped in
/// [`Grown`].
pub trait HeightSource: Send + Sync {
    fn height(&self, s: f64, theta: f64) -> HeightJet;

    /// The height alone (sources override it where that is cheaper than
    /// the whole jet).
    fn value(&self, s: f64, theta: f64) -> f64 {
        self.height(s, theta).h
    }
}

impl HeightSource for Box<dyn HeightSource> {
    fn height(&self, s: f64, theta: f64) -> HeightJet {
        (**self).height(s, theta)
    }
    fn value(&self, s: f64, theta: f64) -> f64 {
        (**self).value(s, theta)
    }
}

/// The same height everywhere (in mm).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConstantHeight(pub f64);

impl HeightSource for ConstantHeight {
    fn height(&self, _s: f64, _theta: f64) -> HeightJet {
        HeightJet::constant(self.0)
    }
}

/// A model-unit height source that grows with the shell: h_mm(s, θ) =
/// scale_mm · g(θ) · shape(s, θ), where g is the growth factor of `growth`
/// (the aperture's linear scale at θ relative to θ = 0) and `scale_mm` the
/// millimetres per model unit.
pub struct Grown<H, G> {
    pub shape: H,
    pub scale_mm: f64,
    /// The surface whose growth the relief follows.
    pub growth: G,
}

impl<H: HeightSource, G: Surface> HeightSource for Grown<H, G> {
    fn height(&self, s: f64, theta: f64) -> HeightJet {
        self.shape
            .height(s, theta)
            .times_growth(self.growth.growth(theta))
            .scaled(self.scale_mm)
    }
    fn value(&self, s: f64, theta: f64) -> f64 {
        self.growth.growth(theta).factor * self.shape.value(s, theta) * self.scale_mm
    }
}

/// The base surface displaced along its outward unit normal by `height`.
pub struct Displaced<S, H = Box<dyn HeightSource>> {
    base: S,
    height: H,
    /// ±1: `outward · (∂s × ∂θ)` points out of the shell.
    outward: f64,
}

impl<S: Surface, H: HeightSource> Displaced<S, H> {
    /// `outward` is the sign (±1) that turns the base's ∂s × ∂θ outward
    /// (see [`crate::shell::surface::outward_sign`]).
    pub fn new(base: S, height: H, outward: f64) -> Self {
        Displaced {
            base,
            height,
            outward: if outward < 0.0 { -1.0 } else { 1.0 },
        }
    }

    pub fn base(&self) -> &S {
        &self.base
    }

    pub fn height_source(&self) -> &H {
        &self.height
    }
}

/// The outward unit normal n̂ (`outward` = ±1 turns ∂s × ∂θ outward) and
/// its derivatives ∂n̂/∂s, ∂n̂/∂θ at a jet; zero where the surface is
/// degenerate (a point).
pub fn unit_normal_derivatives(jet: &SurfaceJet, outward: f64) -> [DVec3; 3] {
    let (big_n, n_s, n_t) = jet.normal_raw_derivatives();
    let len = big_n.length();
    if !len.is_finite() || len <= f64::MIN_POSITIVE {
        return [DVec3::ZERO; 3];
    }
    let n = big_n / len;
    // d(N/|N|) = (dN − n (n·dN)) / |N|.
    let unit_derivative = |d: DVec3| (d - n * n.dot(d)) / len;
    let k = if outward < 0.0 { -1.0 } else { 1.0 };
    [k * n, k * unit_derivative(n_s), k * unit_derivative(n_t)]
}

/// The outward unit normal from the raw normal ∂s × ∂θ, exactly as
/// [`unit_normal_derivatives`] forms it (zero where it is degenerate).
pub(crate) fn unit_normal(big_n: DVec3, outward: f64) -> DVec3 {
    let len = big_n.length();
    if !len.is_finite() || len <= f64::MIN_POSITIVE {
        return DVec3::ZERO;
    }
    let k = if outward < 0.0 { -1.0 } else { 1.0 };
    k * (big_n / len)
}

impl<S: Surface, H: HeightSource> Surface for Displaced<S, H> {
    /// Exact: the first-order part of [`Surface::plan_jet`].
    fn eval(&self, s: f64, theta: f64) -> SurfacePoint {
        self.plan_jet(s, theta).first()
    }
    /// Second derivatives by differences of the exact first (they would
    /// need the base's third derivatives).
    fn eval2(&self, s: f64, theta: f64) -> SurfaceJet {
        jet_by_differences(self, s, theta)
    }
    /// The point alone: the base's first derivatives (for its normal) and
    /// the height's value, not the derivatives the normal of the displaced
    /// surface needs.
    fn point(&self, s: f64, theta: f64) -> DVec3 {
        let e = self.base.eval(s, theta);
        e.p + self.height.value(s, theta) * unit_normal(e.ds.cross(e.dtheta), self.outward)
    }
    /// p'' = b'' + h''n + 2h'n' + h n'': all but h n'' (the base's third
    /// derivatives), from one jet of the base and of the height.
    fn plan_jet(&self, s: f64, theta: f64) -> SurfaceJet {
        let jet = self.base.eval2(s, theta);
        let h = self.height.height(s, theta);
        let [n, n_s, n_t] = unit_normal_derivatives(&jet, self.outward);
        SurfaceJet {
            p: jet.p + h.h * n,
            ds: jet.ds + h.ds * n + h.h * n_s,
            dtheta: jet.dtheta + h.dtheta * n + h.h * n_t,
            dss: jet.dss + h.dss * n + 2.0 * h.ds * n_s,
            dstheta: jet.dstheta + h.dstheta * n + h.ds * n_t + h.dtheta * n_s,
            dthetatheta: jet.dthetatheta + h.dthetatheta * n + 2.0 * h.dtheta * n_t,
        }
    }
    fn s_range(&self) -> (f64, f64) {
        self.base.s_range()
    }
    fn theta_range(&self) -> (f64, f64) {
        self.base.theta_range()
    }
    fn s_closed(&self) -> bool {
        self.base.s_closed()
    }
    fn whorl_period(&self) -> f64 {
        self.base.whorl_period()
    }
    fn growth(&self, theta: f64) -> Growth {
        self.base.growth(theta)
    }
}

/// Test support: asserts that a height source's exact derivatives at
/// (s, θ) agree with central differences (step `e`) of its own lower ones,
/// to `rel` relative.
#[cfg(test)]
pub(crate) fn assert_jet_matches_differences(
    src: &dyn HeightSource,
    s: f64,
    t: f64,
    e: f64,
    rel: f64,
) {
    let h = src.height(s, t);
    let d = |f: &dyn Fn(HeightJet) -> f64, ds: f64, dt: f64| {
        (f(src.height(s + ds, t + dt)) - f(src.height(s - ds, t - dt))) / (2.0 * e)
    };
    let pairs = [
        ("ds", h.ds, d(&|j| j.h, e, 0.0)),
        ("dtheta", h.dtheta, d(&|j| j.h, 0.0, e)),
        ("dss", h.dss, d(&|j| j.ds, e, 0.0)),
        ("dstheta", h.dstheta, d(&|j| j.ds, 0.0, e)),
        ("dthetatheta", h.dthetatheta, d(&|j| j.dtheta, 0.0, e)),
    ];
    for (name, exact, fd) in pairs {
        assert!(
            (exact - fd).abs() < rel * (1.0 + fd.abs()),
            "{name} at ({s}, {t}): {exact} vs {fd} by differences"
        );
    }
}
