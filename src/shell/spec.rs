//! The shell spec: what a user writes in TOML (or a preset holds), checked
//! field by field, and turned into analytic surfaces in millimetres.

use crate::error::{Error, Result};
use crate::pattern::SurfacePattern;
use crate::shell::models::aperture::SplineAperture;
use crate::shell::models::clearance::{FoldLine, hold_off_axis};
use crate::shell::models::cortie::{Cortie, CortieAngles};
use crate::shell::models::curve::{Circle, Ellipse, GeneratingCurve, Transformed};
use crate::shell::models::nodules::{EndFade, Nodules, TorusRidges};
use crate::shell::models::raup::Raup;
use crate::shell::models::suture::{MeridianFrame, bury_suture_end};
use crate::shell::models::torus::ModifiedTorus;
use crate::shell::relief::combine::{Sum, ThetaFade};
use crate::shell::relief::fold::{FoldLimit, FoldSamples};
use crate::shell::relief::pattern::pattern_grid;
use crate::shell::relief::spec::{ApertureAxis, ReliefSpec};
use crate::shell::relief::{Displaced, Grown, HeightSource, unit_normal};
use crate::shell::surface::{Scaled, Surface, outward_sign};
use crate::tolerances::DEFAULT_CHORD_TOL_MM;
use glam::DVec3;
use serde::Deserialize;
use std::f64::consts::TAU;
use std::path::Path;
use std::sync::Arc;

/// Largest shell we agree to build, in mm (no printer is bigger).
pub const MAX_SIZE_MM: f64 = 2000.0;
/// Default cap on the triangle count; `mesh.max_triangles` raises it.
pub const DEFAULT_MAX_TRIANGLES: u64 = 1_000_000;

#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ShellSpec {
    pub name: Option<String>,
    pub description: Option<String>,
    /// Longest side of the finished shell's bounding box, in mm.
    #[serde(default = "default_size_mm")]
    pub size_mm: f64,
    #[serde(default)]
    pub handedness: Handedness,
    pub model: ModelSpec,
    /// A user-given aperture curve replacing the model's own.
    pub aperture: Option<ApertureSpec>,
    #[serde(default)]
    pub wall: WallSpec,
    #[serde(default)]
    pub mesh: MeshSpec,
    /// The colour pattern the shell lays down as it grows (a `[pattern]`
    /// table, or `preset = "NAME"` with overrides).
    pub pattern: Option<crate::pattern::PatternSpec>,
    /// What raises the outer wall: ribs, varices, spines, a pattern (a
    /// `[relief]` table).
    pub relief: Option<ReliefSpec>,
}

fn default_size_mm() -> f64 {
    80.0
}

#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq, Default)]
#[serde(rename_all = "lowercase")]
pub enum Handedness {
    #[default]
    Dextral,
    Sinistral,
}

impl Handedness {
    /// Cortie's D: +1 dextral, −1 sinistral.
    pub fn sign(self) -> f64 {
        match self {
            Handedness::Dextral => 1.0,
            Handedness::Sinistral => -1.0,
        }
    }
}

#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum ModelSpec {
    Cortie(CortieSpec),
    Raup(RaupSpec),
    Torus(TorusSpec),
}

/// Cortie/Picado parameters, angles in degrees as in Cortie's Table 1.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CortieSpec {
    pub alpha_deg: f64,
    pub beta_deg: f64,
    pub phi_deg: f64,
    #[serde(default)]
    pub mu_deg: f64,
    #[serde(default)]
    pub omega_deg: f64,
    /// Range of s around the aperture, degrees.
    pub s_deg: [f64; 2],
    /// Range of θ, in turns (θ / 2π).
    pub theta_turns: [f64; 2],
    /// Cortie's A: distance of the generating curve from the axis.
    #[serde(rename = "A")]
    pub distance: f64,
    /// Semi-axes of the generating ellipse.
    pub a: f64,
    pub b: f64,
    pub nodules: Option<NoduleSpec>,
}

/// Cortie's nodules L, P, W1, W2, N: relief along the outward normal of
/// the shell, growing with it.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct NoduleSpec {
    /// L, in model units (like a, b) at θ = 0; it grows with the aperture.
    pub height: f64,
    /// P, degrees along the aperture: the ellipse's polar angle s, or, on a
    /// custom aperture, the share of the curve from its first point (the
    /// whole curve spans 360°).
    pub position_deg: f64,
    /// W1, degrees along the aperture (as P).
    pub width_s_deg: f64,
    /// W2, degrees along growth.
    pub width_theta_deg: f64,
    /// N, nodules per turn.
    pub per_turn: f64,
}

#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RaupSpec {
    pub r0: f64,
    pub z0: f64,
    /// Whorl expansion per turn (k > 1).
    pub k: f64,
    pub theta_turns: [f64; 2],
    /// Aperture radius as a multiple of the tangent-whorl radius
    /// (1: whorls touch; below 1: a gap; above 1: they overlap).
    #[serde(default = "one")]
    pub aperture_scale: f64,
}

fn one() -> f64 {
    1.0
}

#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TorusSpec {
    pub a: f64,
    pub c: f64,
    /// Coils per unit of u/2π.
    pub n: f64,
    pub h: f64,
    #[serde(default = "one")]
    pub power: f64,
    #[serde(default)]
    pub ridge_amplitude: f64,
    #[serde(default)]
    pub ridge_frequency: f64,
    /// Range of u, in units of 2π.
    pub theta_turns: [f64; 2],
}

#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ApertureSpec {
    /// 2-D points (x away from the axis, y along it).
    pub points: Option<Vec<[f64; 2]>>,
    /// An SVG path `d` string (first subpath; `Z` closes it).
    pub svg: Option<String>,
    /// For `points`: whether the curve is closed (default true).
    pub closed: Option<bool>,
}

#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct WallSpec {
    /// Wall thickness along the inward normal, in mm.
    #[serde(default = "default_thickness_mm")]
    pub thickness_mm: f64,
    /// Lay the inner wall only over the last N turns (the rest is solid);
    /// absent: as far towards the apex as the wall fits.
    pub inner_turns: Option<f64>,
    /// Start the shell where its outer loop is at least this wide (mm):
    /// the spire's finer tip is cut off and capped. `generate --profile`
    /// sets it from the profile's minimum wall; absent: the full spire.
    pub apex_min_width_mm: Option<f64>,
}

fn default_thickness_mm() -> f64 {
    1.6
}

impl Default for WallSpec {
    fn default() -> Self {
        WallSpec {
            thickness_mm: default_thickness_mm(),
            inner_turns: None,
            apex_min_width_mm: None,
        }
    }
}

#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MeshSpec {
    /// Largest distance between a chord and the surface, in mm, as the spec
    /// or the command line gave it; `None` leaves it to a printer profile
    /// (`prepare::fit_to_profile`) or the default ([`MeshSpec::chord_tol`]).
    #[serde(default)]
    pub chord_tol_mm: Option<f64>,
    #[serde(default = "default_max_triangles")]
    pub max_triangles: u64,
    /// When the mesh at `chord_tol_mm` would exceed `max_triangles`, raise
    /// the tolerance (up to 0.25 mm) until it fits, and say so; `false`
    /// refuses instead.
    #[serde(default = "default_coarsen")]
    pub coarsen: bool,
}

impl MeshSpec {
    /// The chord tolerance to mesh at: the one given, else the default.
    pub fn chord_tol(&self) -> f64 {
        self.chord_tol_mm.unwrap_or(DEFAULT_CHORD_TOL_MM)
    }
}

fn default_coarsen() -> bool {
    true
}

fn default_max_triangles() -> u64 {
    DEFAULT_MAX_TRIANGLES
}

impl Default for MeshSpec {
    fn default() -> Self {
        MeshSpec {
            chord_tol_mm: None,
            max_triangles: default_max_triangles(),
            coarsen: default_coarsen(),
        }
    }
}

/// Values given on the command line that replace the spec's own.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct SpecOverrides {
    pub size_mm: Option<f64>,
    pub thickness_mm: Option<f64>,
    pub inner_turns: Option<f64>,
    pub chord_tol_mm: Option<f64>,
    pub max_triangles: Option<u64>,
    pub coarsen: Option<bool>,
}

/// The analytic surfaces of a spec, in millimetres.
pub struct ShellSurfaces {
    /// The outer wall: `base` displaced along its outward normal by the
    /// relief (nodules, ridges); `base` itself when there is none.
    pub outer: Box<dyn Surface>,
    /// The same shell without relief: the inner wall is offset from it.
    pub base: Box<dyn Surface>,
    /// The shell's own `[pattern]` when its relief grew it (so colour can
    /// lie on exactly the field that raised the wall).
    pub pattern: Option<Arc<SurfacePattern>>,
    /// What was changed on the way, e.g. relief lowered so it does not fold.
    pub notes: Vec<String>,
}

/// An open aperture's end nearer the coiling axis than this share of the
/// aperture's size is one the clearance held or trimmed (to 2 %, see
/// `clearance`); relief fades out towards it where its bumps stand higher
/// there than [`END_BUMP_OF_SIZE`] of the size (argonauta's nodules end at
/// 0.1 %, epitonium's at 3 %).
const NEAR_AXIS_OF_SIZE: f64 = 0.05;
const END_BUMP_OF_SIZE: f64 = 0.005;
/// The relief's fade towards such an end, as a share of the s-range.
const END_FADE_OF_RANGE: f64 = 0.125;
/// Samples around the aperture for its size.
const SIZE_SAMPLES: usize = 64;

/// The fade of relief whose bumps stand `peak(s)` high (model units, as at
/// θ = 0) towards the ends of `base`'s open aperture that lie next to the
/// coiling axis (the model's z-axis), or None. Judged on the section at
/// θ = 0, where the relief is given: a Cortie shell grows by scaling about
/// its apex, so every section has the same shares.
fn end_fade_near_axis(base: &dyn Surface, peak: impl Fn(f64) -> f64) -> Option<EndFade> {
    if base.s_closed() {
        return None;
    }
    let (s0, s1) = base.s_range();
    let pts: Vec<DVec3> = (0..SIZE_SAMPLES)
        .map(|k| base.point(s0 + (s1 - s0) * k as f64 / (SIZE_SAMPLES - 1) as f64, 0.0))
        .collect();
    let centre = pts.iter().copied().sum::<DVec3>() / SIZE_SAMPLES as f64;
    let size = 2.0 * pts.iter().map(|p| p.distance(centre)).fold(0.0, f64::max);
    let fades = |p: DVec3, s: f64| {
        p.truncate().length() < NEAR_AXIS_OF_SIZE * size && peak(s) > END_BUMP_OF_SIZE * size
    };
    let ends = [fades(pts[0], s0), fades(pts[SIZE_SAMPLES - 1], s1)];
    (ends[0] || ends[1]).then_some(EndFade {
        s_range: (s0, s1),
        width: END_FADE_OF_RANGE * (s1 - s0),
        ends,
    })
}

/// Rounds of the size ↔ relief fixed point: relief is in mm, the scale is
/// chosen so the relieved shell is `size_mm` long.
const RELIEF_SIZE_ROUNDS: usize = 2;

impl ShellSpec {
    /// Parses TOML; `file` names the source in error messages.
    pub fn from_toml_str(text: &str, file: &str) -> Result<Self> {
        let spec: ShellSpec = toml::from_str(text).map_err(|e| Error::Parse {
            file: file.to_string(),
            message: e.to_string().trim_end().replace('\n', " "),
        })?;
        spec.validate()?;
        Ok(spec)
    }

    /// The spec with `overrides` applied, validated again.
    pub fn with_overrides(mut self, overrides: &SpecOverrides) -> Result<Self> {
        let SpecOverrides {
            size_mm,
            thickness_mm,
            inner_turns,
            chord_tol_mm,
            max_triangles,
            coarsen,
        } = *overrides;
        if let Some(v) = size_mm {
            self.size_mm = v;
        }
        if let Some(v) = thickness_mm {
            self.wall.thickness_mm = v;
        }
        if let Some(v) = inner_turns {
            self.wall.inner_turns = Some(v);
        }
        if chord_tol_mm.is_some() {
            self.mesh.chord_tol_mm = chord_tol_mm;
        }
        if let Some(v) = max_triangles {
            self.mesh.max_triangles = v;
        }
        if let Some(v) = coarsen {
            self.mesh.coarsen = v;
        }
        self.validate()?;
        Ok(self)
    }

    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Self::from_toml_str(&text, &path.display().to_string())
    }

    /// Checks every field against its accepted range.
    pub fn validate(&self) -> Result<()> {
        in_range("size_mm", self.size_mm, 1.0, MAX_SIZE_MM)?;
        in_range(
            "wall.thickness_mm",
            self.wall.thickness_mm,
            0.01,
            self.size_mm / 4.0,
        )?;
        if let Some(w) = self.wall.apex_min_width_mm {
            in_range("wall.apex_min_width_mm", w, 0.0, self.size_mm / 4.0)?;
        }
        if let Some(n) = self.wall.inner_turns {
            in_range("wall.inner_turns", n, 0.05, 1000.0)?;
        }
        if let Some(t) = self.mesh.chord_tol_mm {
            in_range("mesh.chord_tol_mm", t, 1e-5, 1.0)?;
        }
        if self.mesh.max_triangles < 1000 {
            return Err(Error::spec("mesh.max_triangles", "must be at least 1000"));
        }
        match &self.model {
            ModelSpec::Cortie(c) => c.validate(self.aperture.is_some())?,
            ModelSpec::Raup(r) => r.validate()?,
            ModelSpec::Torus(t) => {
                t.validate()?;
                if self.aperture.is_some() {
                    return Err(Error::spec(
                        "aperture",
                        "the torus model has a circular tube; use the cortie or raup model for a custom aperture",
                    ));
                }
            }
        }
        if let Some(ap) = &self.aperture {
            ap.curve()?;
        }
        if let Some(p) = &self.pattern {
            p.validate()?;
        }
        if let Some(r) = &self.relief {
            r.validate(self.size_mm, self.pattern.is_some())?;
        }
        Ok(())
    }

    /// The θ range of the shell (radians), without building its surfaces.
    pub fn theta_range(&self) -> Result<(f64, f64)> {
        Ok(self.model_surface()?.0.theta_range())
    }

    /// The analytic surfaces, scaled so the longest side of the outer wall
    /// is `size_mm`.
    pub fn surfaces(&self) -> Result<ShellSurfaces> {
        let (model, model_notes) = self.model_surface()?;
        let model: Arc<dyn Surface> = Arc::from(model);
        let outward = outward_sign(model.as_ref());
        // The model's points and normals once: each round of the fixed point
        // below only evaluates the height.
        let samples = ExtentSamples::new(model.as_ref(), outward);
        let size_of = |relief: Option<Box<dyn HeightSource>>| -> Result<f64> {
            // Displacing along unit normals commutes with scaling: the outer
            // wall in model units has the extent the scale is chosen from.
            let height = self.outer_height(model.clone(), 1.0, relief);
            let extent = samples.extent(height.as_deref());
            if !(extent.is_finite() && extent > 0.0) {
                return Err(Error::spec(
                    "model",
                    "the surface has no extent (every point coincides or is not finite)",
                ));
            }
            Ok(self.size_mm / extent)
        };
        let mut scale = size_of(None)?;
        let (pattern, grid) = self.relief_pattern(model.as_ref())?;
        let axis = self.aperture_axis(model.as_ref());
        let mut limit = FoldLimit {
            scale: 1.0,
            at: (0.0, 0.0),
        };
        if let Some(relief) = &self.relief {
            let mut fold: Option<FoldSamples> = None;
            for _ in 0..RELIEF_SIZE_ROUNDS {
                let built = relief.build(model.clone(), 1.0 / scale, axis, grid.clone())?;
                // The samples are the same each round unless the scale moved
                // a spine site: the base's part is then reused.
                let samples = match fold.take() {
                    Some(f) if f.at(&built.fold_samples) => f,
                    _ => FoldSamples::new(model.as_ref(), outward, &built.fold_samples),
                };
                limit = samples.limit(&built.scaled(1.0, ThetaFade::NONE));
                fold = Some(samples);
                let lowered: Box<dyn HeightSource> =
                    Box::new(built.scaled(limit.scale, ThetaFade::NONE));
                scale = size_of(Some(lowered))?;
            }
        }
        let base: Arc<dyn Surface> = Arc::new(Scaled {
            inner: model,
            factor: scale,
        });
        let mut notes: Vec<String> = model_notes;
        let relief = match &self.relief {
            None => None,
            Some(r) => {
                let built = r.build(base.clone(), 1.0, axis, grid)?;
                let (t0, t1) = base.theta_range();
                let cut = self
                    .wall
                    .apex_min_width_mm
                    .and_then(|w| {
                        crate::shell::body::apex::first_theta_with_width(base.as_ref(), w)
                    })
                    .filter(|&c| c > t0);
                let fade_over =
                    |deg: f64| (deg > 0.0).then(|| deg.to_radians().min(0.5 * (t1 - t0)));
                let fade = ThetaFade {
                    start: cut.zip(fade_over(r.apex_fade_deg)),
                    end: fade_over(r.lip_fade_deg).map(|len| (t1, len)),
                };
                if built.blunted > 0 {
                    notes.push(format!(
                        "{} of {} spines blunted so their tips are at least {:.2} mm round",
                        built.blunted,
                        built.spine_count,
                        r.min_tip_radius_mm.unwrap_or(0.0)
                    ));
                }
                if limit.scale < 1.0 {
                    notes.push(format!(
                        "relief lowered to {:.0} % of its height: more would fold the outer wall where it curves tighter than the relief is high (near s = {:.2}, turn {:.2})",
                        100.0 * limit.scale,
                        limit.at.0,
                        limit.at.1 / TAU
                    ));
                }
                Some(Box::new(built.scaled(limit.scale, fade)) as Box<dyn HeightSource>)
            }
        };
        Ok(ShellSurfaces {
            outer: self.outer_surface(base.clone(), scale, outward, relief),
            base: Box::new(base),
            pattern,
            notes,
        })
    }

    /// How the surface's s maps onto positions along the aperture: s is the
    /// polar angle of the built-in curves; a custom curve's parameter range
    /// spans 360°.
    fn aperture_axis(&self, base: &dyn Surface) -> ApertureAxis {
        let (s0, s1) = base.s_range();
        ApertureAxis {
            sigma_per_s: if self.aperture.is_some() {
                TAU / (s1 - s0)
            } else {
                1.0
            },
            closed: base.s_closed(),
        }
    }

    /// The pattern a `[relief.pattern]` raises, grown on the model surface,
    /// and its shaped grid; the pattern is returned when it is the shell's
    /// own, for the colour writers.
    #[allow(clippy::type_complexity)]
    fn relief_pattern(
        &self,
        model: &dyn Surface,
    ) -> Result<(
        Option<Arc<SurfacePattern>>,
        Option<Arc<crate::shell::relief::grid::GridField>>,
    )> {
        let Some(relief) = &self.relief else {
            return Ok((None, None));
        };
        let (Some(p), Some(shaping)) = (&relief.pattern, relief.shaping()) else {
            return Ok((None, None));
        };
        let own = p.preset.is_none();
        let spec = match &p.preset {
            Some(name) => crate::pattern::preset(name)?,
            None => self
                .pattern
                .clone()
                .ok_or_else(|| Error::spec("relief.pattern", "the shell has no [pattern]"))?,
        };
        let sp = Arc::new(SurfacePattern::new(&spec, model)?);
        let grid = Arc::new(pattern_grid(&sp, model, shaping)?);
        Ok((own.then_some(sp), Some(grid)))
    }

    /// `base` displaced by the model's own relief (nodules, ridges; in model
    /// units, `scale_mm` millimetres each) plus `relief` (already in the
    /// units of `base`).
    fn outer_surface(
        &self,
        base: Arc<dyn Surface>,
        scale_mm: f64,
        outward: f64,
        relief: Option<Box<dyn HeightSource>>,
    ) -> Box<dyn Surface> {
        match self.outer_height(base.clone(), scale_mm, relief) {
            None => Box::new(base),
            Some(height) => Box::new(Displaced::new(base, height, outward)),
        }
    }

    /// The height the outer wall stands above `base`: the model's own
    /// relief (nodules, ridges) and `relief`, or None where there is none.
    fn outer_height(
        &self,
        base: Arc<dyn Surface>,
        scale_mm: f64,
        relief: Option<Box<dyn HeightSource>>,
    ) -> Option<Box<dyn HeightSource>> {
        let model_relief = self.relief_shape(base.as_ref()).map(|shape| {
            Box::new(Grown {
                shape,
                scale_mm,
                growth: base,
            }) as Box<dyn HeightSource>
        });
        match (model_relief, relief) {
            (None, None) => None,
            (Some(h), None) | (None, Some(h)) => Some(h),
            (Some(a), Some(b)) => Some(Box::new(Sum(vec![a, b]))),
        }
    }

    /// The relief in model units, as it would be at θ = 0 (it grows with
    /// the shell), or None.
    fn relief_shape(&self, base: &dyn Surface) -> Option<Box<dyn HeightSource>> {
        match &self.model {
            ModelSpec::Cortie(c) => {
                let n = c.nodules.as_ref().filter(|n| n.height != 0.0)?;
                let (s0, s1) = base.s_range();
                // On the ellipse s is the polar angle; a custom curve's
                // parameter range spans 360° of the nodules' position.
                let s_scale = if self.aperture.is_some() {
                    TAU / (s1 - s0)
                } else {
                    1.0
                };
                let mut nodules = Nodules {
                    height: n.height,
                    position: n.position_deg.to_radians(),
                    width_s: n.width_s_deg.to_radians(),
                    width_theta: n.width_theta_deg.to_radians(),
                    count: n.per_turn,
                    s_scale,
                    s_period: base.s_closed().then_some(TAU),
                    end_fade: None,
                };
                nodules.end_fade = end_fade_near_axis(base, |s| nodules.peak(s));
                Some(Box::new(nodules))
            }
            ModelSpec::Torus(t) if t.ridge_amplitude > 0.0 => Some(Box::new(TorusRidges {
                amplitude: t.ridge_amplitude,
                frequency: t.ridge_frequency,
                // Ridges that would reach the axis fade out before it.
                fade_at_axis: t.held_c() < t.a + 2.0 * t.ridge_amplitude,
            })),
            _ => None,
        }
    }

    /// The model surface without relief, in model units, and what building
    /// it changed (a curve carried into the previous whorl, held off the
    /// axis).
    fn model_surface(&self) -> Result<(Box<dyn Surface>, Vec<String>)> {
        let hand = self.handedness.sign();
        let custom = self.aperture.as_ref().map(|a| a.curve()).transpose()?;
        // Only Cortie's own ellipse is carried on past its s-range (a
        // custom spline ends at its last knot).
        let custom_free = custom.is_none();
        let mut notes = Vec::new();
        let surface: Box<dyn Surface> = match &self.model {
            ModelSpec::Cortie(c) => {
                let curve: Box<dyn GeneratingCurve> = match custom {
                    Some(spline) => Box::new(Transformed {
                        curve: spline,
                        sx: c.a,
                        sy: c.b,
                        angle: c.phi_deg.to_radians(),
                    }),
                    None => Box::new(Ellipse::new(
                        c.a,
                        c.b,
                        c.phi_deg.to_radians(),
                        (c.s_deg[0].to_radians(), c.s_deg[1].to_radians()),
                    )),
                };
                // A coiled shell's open curve is held off the line its
                // plane folds about as it grows (the coiling axis, in a plane
                // through it) where it would reach it (see `clearance`): such
                // a section sweeps through itself. A limpet of part of a turn
                // (diodora, patella) spans its axis by design, and a closed
                // curve crossing it (precious-wentletrap) would have a whole
                // arc flattened under its ribs: both stay as modelled.
                let coiled = c.theta_turns[1] - c.theta_turns[0] > 1.0;
                // A coiled Cortie ellipse in planes through the axis has its
                // suture end carried into the previous whorl where its chord
                // corner would stand out of the suture (see `suture`).
                let meridian = c.mu_deg == 0.0 && c.omega_deg == 0.0;
                let curve = if coiled && meridian && custom_free && !curve.closed() {
                    let beta = c.beta_deg.to_radians();
                    let alpha = c.alpha_deg.to_radians();
                    let (buried, what) = bury_suture_end(
                        curve,
                        MeridianFrame {
                            u0: c.distance * beta.sin(),
                            w0: -c.distance * beta.cos(),
                            previous_scale: (-TAU * alpha.cos() / alpha.sin()).exp(),
                        },
                    );
                    notes.extend(what);
                    buried
                } else {
                    curve
                };
                let curve = if coiled && !curve.closed() {
                    let fold = FoldLine::cortie(
                        c.distance,
                        c.alpha_deg.to_radians(),
                        c.beta_deg.to_radians(),
                        c.mu_deg.to_radians(),
                        c.omega_deg.to_radians(),
                    );
                    let radial = FoldLine::radial(
                        c.distance * c.beta_deg.to_radians().sin(),
                        c.omega_deg.to_radians().cos(),
                    );
                    let (held, what) =
                        hold_off_axis(curve, &[fold, radial], c.mu_deg.to_radians().cos());
                    notes.extend(what);
                    held
                } else {
                    curve
                };
                Box::new(Cortie::new(
                    CortieAngles {
                        alpha: c.alpha_deg.to_radians(),
                        beta: c.beta_deg.to_radians(),
                        mu: c.mu_deg.to_radians(),
                        omega: c.omega_deg.to_radians(),
                    },
                    c.distance,
                    hand,
                    turns(c.theta_turns),
                    curve,
                ))
            }
            ModelSpec::Raup(r) => {
                let curve: Box<dyn GeneratingCurve> = match custom {
                    Some(spline) => Box::new(spline),
                    None => Box::new(Circle),
                };
                Box::new(Raup {
                    r0: r.r0,
                    z0: r.z0,
                    k: r.k,
                    aperture_radius0: Raup::<Circle>::tangent_radius(r.r0, r.z0, r.k)
                        * r.aperture_scale,
                    handedness: hand,
                    theta_range: turns(r.theta_turns),
                    curve,
                })
            }
            ModelSpec::Torus(t) => {
                notes.extend(t.held_c_note());
                Box::new(ModifiedTorus {
                    a: t.a,
                    c: t.held_c(),
                    n: t.n,
                    h: t.h,
                    power: t.power,
                    handedness: hand,
                    theta_range: turns(t.theta_turns),
                })
            }
        };
        Ok((surface, notes))
    }
}

fn turns(t: [f64; 2]) -> (f64, f64) {
    (t[0] * TAU, t[1] * TAU)
}

/// A grid over a surface, kept as points and outward unit normals, whose
/// extent can be taken with a height added along the normals: the same
/// points as [`Displaced::point`] gives, without evaluating the surface
/// again for each height. Rows (one θ each) are evaluated in parallel, a
/// row's points in order, so a height's per-row memos hold.
struct ExtentSamples {
    rows: Vec<ExtentRow>,
}

/// One row of [`ExtentSamples`]: θ and its (s, point, unit normal).
type ExtentRow = (f64, Vec<(f64, DVec3, DVec3)>);

/// Samples around the aperture and rows along θ for the extent.
const EXTENT_S_SAMPLES: usize = 96;
const EXTENT_ROWS: usize = 2048;

impl ExtentSamples {
    fn new(surface: &dyn Surface, outward: f64) -> ExtentSamples {
        use rayon::prelude::*;
        let (s0, s1) = surface.s_range();
        let (t0, t1) = surface.theta_range();
        let (ns, nt) = (EXTENT_S_SAMPLES, EXTENT_ROWS);
        let rows = (0..=nt)
            .into_par_iter()
            .map(|i| {
                let t = t0 + (t1 - t0) * i as f64 / nt as f64;
                let row = (0..=ns)
                    .map(|j| {
                        let s = s0 + (s1 - s0) * j as f64 / ns as f64;
                        let e = surface.eval(s, t);
                        (s, e.p, unit_normal(e.ds.cross(e.dtheta), outward))
                    })
                    .collect();
                (t, row)
            })
            .collect();
        ExtentSamples { rows }
    }

    /// Longest side of the bounding box of the samples raised by `height`.
    fn extent(&self, height: Option<&dyn HeightSource>) -> f64 {
        use rayon::prelude::*;
        let empty = || (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
        let (lo, hi) = self
            .rows
            .par_iter()
            .map(|(t, row)| {
                let (mut lo, mut hi) = empty();
                for &(s, p, n) in row {
                    let p = match height {
                        Some(h) => p + h.value(s, *t) * n,
                        None => p,
                    };
                    lo = lo.min(p);
                    hi = hi.max(p);
                }
                (lo, hi)
            })
            .reduce(empty, |a, b| (a.0.min(b.0), a.1.max(b.1)));
        (hi - lo).max_element()
    }
}

impl CortieSpec {
    fn validate(&self, custom_aperture: bool) -> Result<()> {
        in_range("model.alpha_deg", self.alpha_deg, 0.5, 90.0)?;
        in_range("model.beta_deg", self.beta_deg, -180.0, 180.0)?;
        in_range("model.phi_deg", self.phi_deg, -360.0, 360.0)?;
        in_range("model.mu_deg", self.mu_deg, -90.0, 90.0)?;
        in_range("model.omega_deg", self.omega_deg, -360.0, 360.0)?;
        in_range("model.A", self.distance, 0.0, 1e6)?;
        in_range("model.a", self.a, 1e-6, 1e6)?;
        in_range("model.b", self.b, 1e-6, 1e6)?;
        if !custom_aperture {
            ordered_range("model.s_deg", self.s_deg, -720.0, 720.0, 360.0)?;
        }
        ordered_range("model.theta_turns", self.theta_turns, -50.0, 50.0, 100.0)?;
        // Growth e^(θ cot α) must stay representable.
        let cot = 1.0 / self.alpha_deg.to_radians().tan();
        let growth = (self.theta_turns[1] - self.theta_turns[0]) * TAU * cot;
        if growth > 200.0 {
            return Err(Error::spec(
                "model.theta_turns",
                format!(
                    "the shell grows by e^{growth:.0} over this range at alpha_deg = {}; shorten the range or raise alpha_deg",
                    self.alpha_deg
                ),
            ));
        }
        if let Some(n) = &self.nodules {
            in_range("model.nodules.height", n.height, -1e6, 1e6)?;
            in_range("model.nodules.position_deg", n.position_deg, -720.0, 720.0)?;
            in_range("model.nodules.width_s_deg", n.width_s_deg, 0.1, 3600.0)?;
            in_range(
                "model.nodules.width_theta_deg",
                n.width_theta_deg,
                0.1,
                3600.0,
            )?;
            in_range("model.nodules.per_turn", n.per_turn, 0.1, 1000.0)?;
            if n.height < 0.0 && -n.height >= self.a.min(self.b) {
                return Err(Error::spec(
                    "model.nodules.height",
                    "a negative height must stay smaller than the ellipse's semi-axes a and b",
                ));
            }
        }
        Ok(())
    }
}

impl RaupSpec {
    fn validate(&self) -> Result<()> {
        in_range("model.r0", self.r0, -1e6, 1e6)?;
        in_range("model.z0", self.z0, -1e6, 1e6)?;
        if self.r0.hypot(self.z0) <= 0.0 {
            return Err(Error::spec("model.r0", "r0 and z0 cannot both be 0"));
        }
        in_range("model.k", self.k, 1.0001, 1e6)?;
        in_range("model.aperture_scale", self.aperture_scale, 0.01, 10.0)?;
        ordered_range("model.theta_turns", self.theta_turns, -50.0, 50.0, 100.0)?;
        let growth = (self.theta_turns[1] - self.theta_turns[0]) * self.k.ln();
        if growth > 200.0 {
            return Err(Error::spec(
                "model.theta_turns",
                format!("the shell grows by e^{growth:.0} over this range; shorten it or lower k"),
            ));
        }
        Ok(())
    }
}

/// How far off the coiling axis a torus's tube is held, as a share of its
/// radius a (see [`TorusSpec::held_c`]).
pub const TORUS_AXIS_CLEARANCE: f64 = 0.05;

impl TorusSpec {
    /// The tube's distance from the axis the shell is built with: at least
    /// (1 + [`TORUS_AXIS_CLEARANCE`])·a. With c ≤ a every section of
    /// Williams' torus reaches the coiling axis (the periwinkle's c = a
    /// touches it at v = π), where the sections of successive θ meet: the
    /// wall sweeps through itself within a turn and no piece of it is a
    /// valid solid to fuse (periwinkle and torus-wentletrap crossed
    /// themselves in 13 512 and 12 712 pairs on fdm-pla-0.4). Held 5 %
    /// off, the periwinkle fuses and prints.
    pub fn held_c(&self) -> f64 {
        self.c.max((1.0 + TORUS_AXIS_CLEARANCE) * self.a)
    }

    /// What holding the tube off the axis changed, if it did.
    fn held_c_note(&self) -> Option<String> {
        let c = self.held_c();
        (c != self.c).then(|| {
            format!(
                "tube held {:.0} % of its radius off the coiling axis (c = {} → {c:.3} with a = {}): where c ≤ a every section reaches the axis and sweeps through itself",
                100.0 * TORUS_AXIS_CLEARANCE,
                self.c,
                self.a,
            )
        })
    }

    fn validate(&self) -> Result<()> {
        in_range("model.a", self.a, 1e-6, 1e6)?;
        in_range("model.c", self.c, 0.0, 1e6)?;
        in_range("model.n", self.n, 0.01, 1000.0)?;
        in_range("model.h", self.h, -1e6, 1e6)?;
        in_range("model.power", self.power, 0.1, 10.0)?;
        in_range(
            "model.ridge_amplitude",
            self.ridge_amplitude,
            0.0,
            self.a * 0.9,
        )?;
        in_range("model.ridge_frequency", self.ridge_frequency, 0.0, 1000.0)?;
        ordered_range("model.theta_turns", self.theta_turns, 0.0, 100.0, 100.0)?;
        Ok(())
    }
}

impl ApertureSpec {
    /// The smoothed curve.
    pub fn curve(&self) -> Result<SplineAperture> {
        match (&self.points, &self.svg) {
            (Some(points), None) => {
                SplineAperture::from_points(points, self.closed.unwrap_or(true), "aperture.points")
            }
            (None, Some(d)) => {
                if self.closed.is_some() {
                    return Err(Error::spec(
                        "aperture.closed",
                        "not used with `svg`: the path's `Z` closes it",
                    ));
                }
                SplineAperture::from_svg_path(d, "aperture.svg")
            }
            _ => Err(Error::spec(
                "aperture",
                "give exactly one of `points` or `svg`",
            )),
        }
    }
}

/// `lo ≤ v ≤ hi` and finite, or an error naming the field and the range.
fn in_range(field: &str, v: f64, lo: f64, hi: f64) -> Result<()> {
    if !v.is_finite() {
        return Err(Error::spec(
            field,
            format!("must be a finite number, got {v}"),
        ));
    }
    if v < lo || v > hi {
        return Err(Error::spec(
            field,
            format!("{v} is out of range; accepted: {lo} to {hi}"),
        ));
    }
    Ok(())
}

/// A `[start, end]` pair within [lo, hi], start < end, width ≤ max_width.
fn ordered_range(field: &str, r: [f64; 2], lo: f64, hi: f64, max_width: f64) -> Result<()> {
    in_range(&format!("{field}[0]"), r[0], lo, hi)?;
    in_range(&format!("{field}[1]"), r[1], lo, hi)?;
    if r[1] <= r[0] {
        return Err(Error::spec(
            field,
            format!(
                "[{}, {}] has no width; the end must be greater than the start",
                r[0], r[1]
            ),
        ));
    }
    if r[1] - r[0] > max_width {
        return Err(Error::spec(field, format!("is wider than {max_width}")));
    }
    Ok(())
}
