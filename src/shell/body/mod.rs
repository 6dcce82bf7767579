//! The printed solid, analytically: [`ShellBody`].
//!
//! Every decision about the solid is made here, once: the outer surface
//! (with relief) and the base surface the inner wall follows, which way is
//! out, the wall thickness, where the cavity starts, how open apertures
//! are closed (the chord, its offset, the corner trims), the caps, the lip,
//! and the placement on the bed. The mesher, the checks, the slicer and the
//! colour writers read this one definition.
//!
//! ```text
//!                  θ0 (apex)                     θ_c (cavity)                  θ1 (lip)
//! outer wall  ─────┬──────────────────────────────┬────────────────────────────┐
//!  apex cap ──────►│      solid                   │ inner cap   cavity         │◄── lip
//! inner wall       │                              └────────────────────────────┘
//! ```
//!
//! Sheets of the boundary, and their parameters:
//! - **outer**: the outer surface p(s, θ), s over the aperture, θ0 ≤ θ ≤ θ1;
//! - **outer chord** (open apertures): a(θ) + λ(b(θ) − a(θ)), from the
//!   aperture's s-end a = p(s1, θ) to its s-start b = p(s0, θ);
//! - **inner**: the base surface offset inward in each aperture plane,
//!   q = b(s, θ) − (t / (d̂·n̂))·d̂ with d̂ the in-plane part of its normal n̂
//!   (t from the base's tangent plane; [`Walls::inner_offset_in`] says
//!   why not along n̂), for θ_c ≤ θ ≤ θ1, trimmed at each corner where it
//!   meets the chord's offset ([`Section::inner_arc`]);
//! - **inner chord**: the base chord offset by t in the aperture's plane,
//!   held between the two trim points ([`Section::inner_chord`]);
//! - **apex cap**: a low cone from the outer loop at θ0 to a point off its
//!   centroid ([`ShellBody::cap_centre`]; none when the apex has zero
//!   radius); **inner cap**: the fan from the inner loop at θ_c to its
//!   centroid;
//! - **lip**: the band joining the outer loop at θ1 to the inner loop at
//!   θ1, point by point at equal parameters (a trimmed point joins its
//!   corner), folded along a ridge in front of the walls' middle so that
//!   neither wall meets it at an acute edge (the mesh places the ridge from
//!   its last two rows: `mesh::lip`).
//!
//! Points of the body are in model millimetres; add [`ShellBody::placement`]
//! for the printed position (lowest point on z = 0, centred in x and y).

pub(crate) mod apex;
mod fit;
mod section;

pub use section::{
    Chord, InnerSection, NoInnerLoop, Section, Trim, Walls, length_weighted_centroid,
    polygon_normal,
};

use crate::error::{Error, Result};
use crate::mesh::Sheet;
use crate::shell::overlap::{self, WhorlOverlap};
use crate::shell::spec::ShellSpec;
use crate::shell::surface::{FromTheta, Surface};
use glam::DVec3;
use rayon::prelude::*;
use std::f64::consts::TAU;
use std::sync::Arc;

/// Samples around the aperture when finding the lowest point and the
/// extent to centre (the lowest point is then polished by Newton steps; a
/// coarser bounding box only centres the shell less exactly, by about
/// R·Δ²/8: 0.01 mm on an 80 mm shell).
const PLACEMENT_S_SAMPLES: usize = 128;
/// Rows per turn when finding the lowest point (at most 4096 rows).
const PLACEMENT_ROWS_PER_TURN: f64 = 128.0;
const PLACEMENT_MAX_ROWS: usize = 4096;
/// Newton steps polishing the lowest point.
const PLACEMENT_NEWTON_STEPS: usize = 30;
/// Samples of the lip loop for the outward sign.
const ORIENTATION_SAMPLES: usize = 512;
/// Height of the cone capping a cut spire, in loop widths.
pub const APEX_CONE_HEIGHT: f64 = 0.5;
/// Two points closer than this (relative to the shell's scale) coincide.
const POINT_APEX_REL: f64 = 1e-12;

/// Where the inner wall (the shell's cavity) runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cavity {
    /// θ at which the inner wall starts (closed there by a cap).
    pub theta_start: f64,
    /// Turns of the shell the cavity spans.
    pub turns: f64,
}

/// The printed solid, analytically. Cheap to clone (the surfaces are
/// shared).
#[derive(Clone)]
pub struct ShellBody {
    outer: Arc<dyn Surface>,
    base: Arc<dyn Surface>,
    sigma: f64,
    thickness_mm: f64,
    theta_range: (f64, f64),
    closed: bool,
    cavity: Option<Cavity>,
    apex_point: bool,
    placement: DVec3,
    overlap: WhorlOverlap,
    /// What building the surfaces changed (relief lowered or blunted).
    notes: Vec<String>,
}

impl std::fmt::Debug for ShellBody {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ShellBody")
            .field("sigma", &self.sigma)
            .field("thickness_mm", &self.thickness_mm)
            .field("theta_range", &self.theta_range)
            .field("closed", &self.closed)
            .field("cavity", &self.cavity)
            .field("apex_point", &self.apex_point)
            .field("placement", &self.placement)
            .finish_non_exhaustive()
    }
}

impl ShellBody {
    /// The body of a spec at its own wall settings.
    pub fn from_spec(spec: &ShellSpec) -> Result<ShellBody> {
        let surfaces = spec.surfaces()?;
        let (outer, base): (Arc<dyn Surface>, Arc<dyn Surface>) =
            (Arc::from(surfaces.outer), Arc::from(surfaces.base));
        let apex = spec
            .wall
            .apex_min_width_mm
            .and_then(|w| apex::first_theta_with_width(outer.as_ref(), w));
        let (outer, base) = match apex {
            None => (outer, base),
            Some(theta_start) => (
                Arc::new(FromTheta {
                    inner: outer,
                    theta_start,
                }) as Arc<dyn Surface>,
                Arc::new(FromTheta {
                    inner: base,
                    theta_start,
                }) as Arc<dyn Surface>,
            ),
        };
        let mut body = ShellBody::new(outer, base, spec.wall.thickness_mm, spec.wall.inner_turns)?;
        body.notes = surfaces.notes;
        Ok(body)
    }

    /// What building the surfaces changed, one line each (relief lowered
    /// so it does not fold, spines blunted to print).
    pub fn notes(&self) -> &[String] {
        &self.notes
    }

    /// Adds what meshing the body did (fusion) to its notes.
    pub(crate) fn push_notes(&mut self, notes: impl IntoIterator<Item = String>) {
        self.notes.extend(notes);
    }

    /// The width of the outer loop at the apex (its narrowest extent,
    /// twice the smallest distance from its centroid), in mm.
    pub fn apex_width_mm(&self) -> f64 {
        apex::loop_width(self.outer.as_ref(), self.theta_range.0)
    }

    /// The body of `outer` (with relief) whose inner wall is offset from
    /// `base` (the same shell without relief; pass `outer` again when there
    /// is none), both in mm over the same parameter domain.
    pub fn new(
        outer: Arc<dyn Surface>,
        base: Arc<dyn Surface>,
        thickness_mm: f64,
        inner_turns: Option<f64>,
    ) -> Result<ShellBody> {
        if !(thickness_mm.is_finite() && thickness_mm > 0.0) {
            return Err(Error::spec(
                "wall.thickness_mm",
                "must be a positive number",
            ));
        }
        let theta_range = outer.theta_range();
        let closed = outer.s_closed();
        let sigma = outward_sign(base.as_ref());
        let mut body = ShellBody {
            outer,
            base,
            sigma,
            thickness_mm,
            theta_range,
            closed,
            cavity: None,
            apex_point: false,
            placement: DVec3::ZERO,
            overlap: WhorlOverlap::default(),
            notes: Vec::new(),
        };
        body.apex_point = body.loop_is_point(theta_range.0);
        body.cavity =
            fit::cavity_start(&body.walls(), theta_range, inner_turns).map(|theta_start| Cavity {
                theta_start,
                turns: (theta_range.1 - theta_start) / TAU,
            });
        body.placement = body.find_placement()?;
        body.overlap = overlap::whorl_overlap(body.outer.as_ref(), theta_range);
        Ok(body)
    }

    /// The outer surface (with relief), in model mm.
    pub fn outer(&self) -> &dyn Surface {
        self.outer.as_ref()
    }

    /// The surface the inner wall is offset from (no relief).
    pub fn base(&self) -> &dyn Surface {
        self.base.as_ref()
    }

    /// ±1: the sign that makes ∂p/∂s × ∂p/∂θ point out of the shell.
    pub fn sigma(&self) -> f64 {
        self.sigma
    }

    pub fn thickness_mm(&self) -> f64 {
        self.thickness_mm
    }

    /// The θ range of the solid, apex to lip.
    pub fn theta_range(&self) -> (f64, f64) {
        self.theta_range
    }

    /// True when the aperture curve is closed (no chord).
    pub fn closed(&self) -> bool {
        self.closed
    }

    /// `None` when the wall does not fit anywhere: the shell is solid.
    pub fn cavity(&self) -> Option<Cavity> {
        self.cavity
    }

    /// True when the apex has zero radius and closes in a point.
    pub fn apex_point(&self) -> bool {
        self.apex_point
    }

    /// Added to body points to place the shell on the bed: its lowest point
    /// at z = 0 and its bounding box centred on the z axis.
    pub fn placement(&self) -> DVec3 {
        self.placement
    }

    /// Moves the placement by `by` (the mesh was moved with it).
    pub(crate) fn shift_placement(&mut self, by: DVec3) {
        self.placement += by;
    }

    /// Where whorls reach into the previous whorl.
    pub fn overlap(&self) -> &WhorlOverlap {
        &self.overlap
    }

    /// Whether θ lies in the cavity.
    pub fn in_cavity(&self, theta: f64) -> bool {
        self.cavity.is_some_and(|c| theta >= c.theta_start)
    }

    /// The exact point of a sheet at its parameters, in model mm, for the
    /// sheets that are one smooth surface over (s, θ): the outer wall, the
    /// inner wall where it is not trimmed (inside the cavity), and the outer
    /// chord of an open aperture (λ, θ). `None` for the others (trims,
    /// inner chord, caps, lip, vertices made after meshing).
    pub fn sheet_point(&self, sheet: Sheet, s: f64, theta: f64) -> Option<DVec3> {
        match sheet {
            Sheet::Outer => Some(self.outer.point(s, theta)),
            Sheet::Inner if self.in_cavity(theta) => Some(self.walls().inner_offset(s, theta).0),
            Sheet::OuterChord if !self.closed => Some(self.walls().outer_chord_point(theta, s)),
            _ => None,
        }
    }

    /// The exact section at θ (with its inner loop when θ is in the cavity).
    pub fn section(&self, theta: f64) -> Section<'_> {
        Section::new(self.walls(), theta, self.in_cavity(theta))
    }

    /// The surfaces and wall a section is cut from.
    pub fn walls(&self) -> Walls<'_> {
        Walls {
            outer: self.outer.as_ref(),
            base: self.base.as_ref(),
            sigma: self.sigma,
            thickness_mm: self.thickness_mm,
            closed: self.closed,
            // Only apertures of more than one whorl offset in the plane
            // (open ones' chord corners and columella side folded along the
            // normal; a closed tube near the axis did too: the periwinkle's
            // first inner rows crossed the cap where its cavity starts). A
            // shell of one whorl or less (limpets, tusks) keeps the true
            // offset: its walls tilt far out of the plane.
            in_plane: self.theta_range.1 - self.theta_range.0 > self.outer.whorl_period(),
        }
    }

    /// The centre of the cap at θ: the length-weighted centroid of the
    /// outer loop (`inner` false) or of the inner loop.
    ///
    /// The apex cap's centre (where the spire was cut, or where the model's
    /// first loop is not a point) stands off the cap towards the apex by
    /// [`APEX_CONE_HEIGHT`] × the loop's width: a flat cap on a coiled
    /// tube meets the wall at an acute edge on the inside of the coil, a
    /// sliver a printer cannot build (and the check measures as a thin
    /// wall: turritella's uncut apex, 0.14 mm² at 0.01 mm); the low cone
    /// makes every edge of the cap obtuse.
    pub fn cap_centre(&self, theta: f64, inner: bool) -> DVec3 {
        let centre = self.walls().cap_centre(theta, inner);
        let t0 = self.theta_range.0;
        if inner || theta != t0 {
            return centre;
        }
        let step = 1e-3 * (self.theta_range.1 - t0);
        let towards_apex = (centre - self.loop_centroid(t0 + step)).normalize_or_zero();
        centre + APEX_CONE_HEIGHT * self.apex_width_mm() * towards_apex
    }

    /// The length-weighted centroid of the outer loop at θ.
    pub fn loop_centroid(&self, theta: f64) -> DVec3 {
        self.walls().loop_centroid(theta)
    }

    fn loop_is_point(&self, theta: f64) -> bool {
        let (s0, s1) = self.outer.s_range();
        let pts: Vec<DVec3> = (0..=64)
            .map(|k| self.outer.point(s0 + (s1 - s0) * k as f64 / 64.0, theta))
            .collect();
        let first = pts[0];
        let scale = 1.0 + first.length();
        pts.iter()
            .all(|p| p.distance(first) <= POINT_APEX_REL * scale)
    }

    /// The translation that puts the lowest point at z = 0 and centres the
    /// bounding box in x and y. The chord and the caps lie within the
    /// outer surface's hull, so the outer surface's bounds are the solid's.
    fn find_placement(&self) -> Result<DVec3> {
        let surface = self.outer.as_ref();
        let (s0, s1) = surface.s_range();
        let (t0, t1) = self.theta_range;
        let rows = (((t1 - t0) / TAU * PLACEMENT_ROWS_PER_TURN).ceil() as usize)
            .clamp(64, PLACEMENT_MAX_ROWS);
        let ns = PLACEMENT_S_SAMPLES;
        let per_row: Vec<(DVec3, DVec3, (f64, f64, f64))> = (0..=rows)
            .into_par_iter()
            .map(|i| {
                let t = t0 + (t1 - t0) * i as f64 / rows as f64;
                let mut lo = DVec3::splat(f64::INFINITY);
                let mut hi = DVec3::splat(f64::NEG_INFINITY);
                let mut lowest = (f64::INFINITY, s0, t);
                for j in 0..=ns {
                    let s = s0 + (s1 - s0) * j as f64 / ns as f64;
                    let p = surface.point(s, t);
                    lo = lo.min(p);
                    hi = hi.max(p);
                    if p.z < lowest.0 {
                        lowest = (p.z, s, t);
                    }
                }
                (lo, hi, lowest)
            })
            .collect();
        let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        let mut lowest = (f64::INFINITY, s0, t0);
        for (l, h, w) in per_row {
            lo = lo.min(l);
            hi = hi.max(h);
            if w.0 < lowest.0 {
                lowest = w;
            }
        }
        if !(lo.is_finite() && hi.is_finite()) {
            return Err(Error::Geometry(
                "the surface is not finite over its range".into(),
            ));
        }
        let z_min = polish_minimum_z(surface, lowest.1, lowest.2, (s0, s1), (t0, t1)).min(lo.z);
        Ok(DVec3::new(
            -(lo.x + hi.x) / 2.0,
            -(lo.y + hi.y) / 2.0,
            -z_min,
        ))
    }
}

/// Refines the lowest z near (s, θ) by damped Newton steps on ∇z = 0 (the
/// Hessian by differences of the exact gradient), kept inside the domain;
/// returns the lowest z seen.
fn polish_minimum_z(
    surface: &dyn Surface,
    mut s: f64,
    mut t: f64,
    sr: (f64, f64),
    tr: (f64, f64),
) -> f64 {
    let z = |s: f64, t: f64| surface.point(s, t).z;
    let grad = |s: f64, t: f64| {
        let e = surface.eval(s, t);
        (e.ds.z, e.dtheta.z)
    };
    let mut best = z(s, t);
    let hs = 1e-6 * (sr.1 - sr.0).max(1e-9);
    let ht = 1e-6 * (tr.1 - tr.0).max(1e-9);
    for _ in 0..PLACEMENT_NEWTON_STEPS {
        let (gs, gt) = grad(s, t);
        let (gs_s, gt_s) = grad((s + hs).min(sr.1), t);
        let (gs_t, gt_t) = grad(s, (t + ht).min(tr.1));
        let (a, b, c) = (
            (gs_s - gs) / hs,
            0.5 * ((gt_s - gt) / hs + (gs_t - gs) / ht),
            (gt_t - gt) / ht,
        );
        let det = a * c - b * b;
        // Newton where the Hessian is positive definite; else a gradient step.
        let (ds, dt) = if a > 0.0 && det > 0.0 {
            (-(c * gs - b * gt) / det, -(a * gt - b * gs) / det)
        } else {
            (-gs * hs * 1e3, -gt * ht * 1e3)
        };
        let mut step = 1.0;
        let mut moved = false;
        for _ in 0..20 {
            let (ns, nt) = (
                (s + step * ds).clamp(sr.0, sr.1),
                (t + step * dt).clamp(tr.0, tr.1),
            );
            let zn = z(ns, nt);
            if zn < best {
                best = zn;
                s = ns;
                t = nt;
                moved = true;
                break;
            }
            step *= 0.5;
        }
        if !moved {
            break;
        }
    }
    best
}

/// ±1: the sign that makes ∂p/∂s × ∂p/∂θ point out of the shell, judged on
/// the lip, where the loop is largest: outward normals point away from the
/// loop's centroid.
pub fn outward_sign(surface: &dyn Surface) -> f64 {
    let (s0, s1) = surface.s_range();
    let t1 = surface.theta_range().1;
    let n = ORIENTATION_SAMPLES;
    let pts: Vec<_> = (0..n)
        .map(|k| surface.eval(s0 + (s1 - s0) * k as f64 / (n - 1) as f64, t1))
        .collect();
    let c = pts.iter().map(|e| e.p).sum::<DVec3>() / n as f64;
    let score: f64 = pts.iter().map(|e| (e.p - c).dot(e.normal())).sum();
    if score < 0.0 { -1.0 } else { 1.0 }
}
