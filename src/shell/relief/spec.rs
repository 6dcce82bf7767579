//! The `[relief]` table of a shell spec: what raises the outer wall, checked
//! field by field, and built into one height source over the surface.
//!
//! h = (offset + ribs + spines) · (pattern value, with `multiply`)
//!     + pattern height · pattern value
//!
//! Heights and widths are in mm at the lip and, with `grow` (the default),
//! shrink with the shell towards the apex as real relief does.

use crate::error::{Error, Result};
use crate::shell::relief::combine::{LipGrowth, Product, Sum, ThetaFade, ThetaScaled};
use crate::shell::relief::grid::GridField;
use crate::shell::relief::pattern::{Shaping, Species, grid_peaks};
use crate::shell::relief::ribs::{Ribs, SWindow, power_for_half_width};
use crate::shell::relief::spines::{Spine, Spines, blunted};
use crate::shell::relief::{ConstantHeight, HeightSource};
use crate::shell::surface::Surface;
use serde::Deserialize;
use std::f64::consts::TAU;
use std::sync::Arc;

/// Most spines a shell may carry (each costs every point near it a term).
pub const MAX_SPINES: usize = 20_000;
/// Most positions across the aperture a row of spines may name.
pub const MAX_SPINE_POSITIONS: usize = 64;
/// Samples across the aperture and per turn at which the fold is checked
/// (plus every spine's centre and every rib's crest).
const FOLD_SAMPLES_S: usize = 128;
const FOLD_SAMPLES_PER_TURN: usize = 96;

#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ReliefSpec {
    /// Heights and widths are at the lip and scale with the shell (true), or
    /// the same on every whorl (false).
    #[serde(default = "yes")]
    pub grow: bool,
    /// A constant outward height, mm.
    #[serde(default)]
    pub offset_mm: f64,
    pub ribs: Option<RibsSpec>,
    pub spines: Option<SpinesSpec>,
    pub pattern: Option<PatternReliefSpec>,
    /// Spines are blunted (sharpness, then height, lowered) so their tips
    /// are at least this round, mm: a process that prints walls of w mm
    /// needs w/2. `generate --profile` sets it; absent: as asked.
    pub min_tip_radius_mm: Option<f64>,
    /// The relief fades out over this much growth before the lip, degrees
    /// (0: it runs into the lip), so no rib or cord meets the lip slantwise
    /// and leaves a wedge thinner than the wall …
    #[serde(default = "d_lip_fade")]
    pub lip_fade_deg: f64,
    /// … and fades in over this much after the spire's cut, when it is cut.
    #[serde(default = "d_apex_fade")]
    pub apex_fade_deg: f64,
}

fn d_lip_fade() -> f64 {
    18.0
}
fn d_apex_fade() -> f64 {
    180.0
}

fn yes() -> bool {
    true
}

/// Axial ribs, every k-th of them optionally a varix.
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RibsSpec {
    pub per_turn: f64,
    pub height_mm: f64,
    /// Full width of a rib at half its height, degrees of θ.
    pub width_deg: f64,
    /// θ of the first crest, degrees.
    #[serde(default)]
    pub phase_deg: f64,
    /// Every k-th rib (from the first) is a varix.
    pub varix_every: Option<u32>,
    pub varix_height_mm: Option<f64>,
    /// Confine the ribs across the aperture to a Gaussian band centred at
    /// this position (degrees along the aperture, as nodules' P) …
    pub position_deg: Option<f64>,
    /// … this wide (W1).
    pub width_s_deg: Option<f64>,
}

/// Where spines stand.
#[derive(Debug, Clone, Copy, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum SpineSites {
    /// On every varix of `[relief.ribs]`, at `positions_deg`.
    Varices,
    /// `per_turn` times a turn, at `positions_deg`.
    Lattice,
    /// At the peaks of `[relief.pattern]` above `threshold`.
    Pattern,
}

#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SpinesSpec {
    pub at: SpineSites,
    pub height_mm: f64,
    /// Diameter of a spine's round footprint, mm.
    pub base_width_mm: f64,
    /// Power p of the profile (1 − x²)^p, at least 2: higher is more pointed.
    #[serde(default = "d_sharpness")]
    pub sharpness: f64,
    /// Positions across the aperture, degrees (as nodules' P).
    #[serde(default)]
    pub positions_deg: Vec<f64>,
    /// Lattice: spines per turn, and the θ of the first (degrees).
    pub per_turn: Option<f64>,
    #[serde(default)]
    pub phase_deg: f64,
    /// Pattern: the normalised value a peak must reach.
    #[serde(default = "d_threshold")]
    pub threshold: f64,
    /// Only over the last this many turns (absent: the whole shell).
    pub last_turns: Option<f64>,
    #[serde(default = "d_max_spines")]
    pub max_count: usize,
}

fn d_sharpness() -> f64 {
    3.0
}
fn d_threshold() -> f64 {
    0.8
}
fn d_max_spines() -> usize {
    2000
}

/// A pattern grown on this shell as relief (and, with `multiply`, as the
/// strength of the other relief).
#[derive(Debug, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PatternReliefSpec {
    /// Height at value 1, mm (0: the pattern only places or scales).
    #[serde(default)]
    pub height_mm: f64,
    /// A pattern preset; absent: the shell's own `[pattern]`, so height
    /// and colour come from the same field.
    pub preset: Option<String>,
    #[serde(default)]
    pub species: Species,
    #[serde(default)]
    pub invert: bool,
    /// Normalised values mapped onto [0, 1] (below: 0, above: 1).
    #[serde(default = "d_clamp")]
    pub clamp: [f64; 2],
    /// Multiply the offset, ribs and spines by the pattern's value.
    #[serde(default)]
    pub multiply: bool,
}

fn d_clamp() -> [f64; 2] {
    [0.0, 1.0]
}

/// How a surface's s maps onto the aperture positions the spec names.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ApertureAxis {
    /// dσ/ds (σ in radians along the aperture).
    pub sigma_per_s: f64,
    /// The aperture is closed: s wraps.
    pub closed: bool,
}

/// A relief built over one surface: its height (in that surface's units)
/// and where its fold is checked.
pub struct BuiltRelief {
    /// The height as given at the lip (before growth, scale and fades).
    pub height: Arc<dyn HeightSource>,
    /// Some when the relief grows with the shell (`grow`).
    pub growth: Option<LipGrowth>,
    pub fold_samples: Vec<(f64, f64)>,
    pub spine_count: usize,
    /// Spines whose sharpness or height was lowered to print.
    pub blunted: usize,
}

impl BuiltRelief {
    /// The height grown with the shell, times `scale`, faded by `fade`.
    pub fn scaled(&self, scale: f64, fade: ThetaFade) -> ThetaScaled {
        ThetaScaled {
            inner: self.height.clone(),
            growth: self.growth.clone(),
            scale,
            fade,
        }
    }
}

fn check(field: &str, v: f64, lo: f64, hi: f64) -> Result<()> {
    if !v.is_finite() || v < lo || v > hi {
        return Err(Error::spec(
            field,
            format!("{v} is out of range; accepted: {lo} to {hi}"),
        ));
    }
    Ok(())
}

impl ReliefSpec {
    /// Checks every field; `shell_pattern` tells whether the shell has a
    /// `[pattern]` a pattern relief without a preset would use.
    pub fn validate(&self, size_mm: f64, shell_pattern: bool) -> Result<()> {
        let tall = size_mm / 4.0;
        check("relief.offset_mm", self.offset_mm, 0.0, tall)?;
        check("relief.lip_fade_deg", self.lip_fade_deg, 0.0, 3600.0)?;
        check("relief.apex_fade_deg", self.apex_fade_deg, 0.0, 3600.0)?;
        if let Some(r) = self.min_tip_radius_mm {
            check("relief.min_tip_radius_mm", r, 0.0, tall)?;
        }
        if let Some(r) = &self.ribs {
            check("relief.ribs.per_turn", r.per_turn, 0.5, 1000.0)?;
            check("relief.ribs.height_mm", r.height_mm, 0.0, tall)?;
            // The rib's half-width in phase must stay below π.
            let max_width = 359.0 / r.per_turn;
            check("relief.ribs.width_deg", r.width_deg, 1e-3, max_width)?;
            check("relief.ribs.phase_deg", r.phase_deg, -3600.0, 3600.0)?;
            if let Some(k) = r.varix_every
                && !(1..=1000).contains(&k)
            {
                return Err(Error::spec(
                    "relief.ribs.varix_every",
                    "must be in 1..=1000",
                ));
            }
            match (r.varix_every, r.varix_height_mm) {
                (Some(_), Some(h)) => check("relief.ribs.varix_height_mm", h, 0.0, tall)?,
                (Some(_), None) => {
                    return Err(Error::spec(
                        "relief.ribs.varix_height_mm",
                        "varix_every needs varix_height_mm",
                    ));
                }
                (None, Some(_)) => {
                    return Err(Error::spec(
                        "relief.ribs.varix_every",
                        "varix_height_mm needs varix_every",
                    ));
                }
                (None, None) => {}
            }
            match (r.position_deg, r.width_s_deg) {
                (Some(p), Some(w)) => {
                    check("relief.ribs.position_deg", p, -720.0, 720.0)?;
                    check("relief.ribs.width_s_deg", w, 0.1, 3600.0)?;
                }
                (None, None) => {}
                _ => {
                    return Err(Error::spec(
                        "relief.ribs.position_deg",
                        "give position_deg and width_s_deg together",
                    ));
                }
            }
        }
        if let Some(sp) = &self.spines {
            self.validate_spines(sp, tall)?;
        }
        if let Some(p) = &self.pattern {
            check("relief.pattern.height_mm", p.height_mm, 0.0, tall)?;
            check("relief.pattern.clamp[0]", p.clamp[0], 0.0, 1.0)?;
            check("relief.pattern.clamp[1]", p.clamp[1], 0.0, 1.0)?;
            if p.clamp[1] <= p.clamp[0] {
                return Err(Error::spec(
                    "relief.pattern.clamp",
                    "the upper end must be greater than the lower",
                ));
            }
            match &p.preset {
                Some(name) => {
                    crate::pattern::preset(name)
                        .map_err(|e| Error::spec("relief.pattern.preset", e.to_string()))?;
                }
                None if !shell_pattern => {
                    return Err(Error::spec(
                        "relief.pattern",
                        "the shell has no [pattern] to raise; add one or give relief.pattern.preset",
                    ));
                }
                None => {}
            }
        }
        Ok(())
    }

    fn validate_spines(&self, sp: &SpinesSpec, tall: f64) -> Result<()> {
        check("relief.spines.height_mm", sp.height_mm, 0.0, tall)?;
        check("relief.spines.base_width_mm", sp.base_width_mm, 0.01, tall)?;
        check("relief.spines.sharpness", sp.sharpness, 2.0, 50.0)?;
        check("relief.spines.threshold", sp.threshold, 0.0, 1.0)?;
        if sp.max_count == 0 || sp.max_count > MAX_SPINES {
            return Err(Error::spec(
                "relief.spines.max_count",
                format!("must be in 1..={MAX_SPINES}"),
            ));
        }
        if let Some(n) = sp.last_turns {
            check("relief.spines.last_turns", n, 0.01, 100.0)?;
        }
        if sp.positions_deg.len() > MAX_SPINE_POSITIONS {
            return Err(Error::spec(
                "relief.spines.positions_deg",
                format!("at most {MAX_SPINE_POSITIONS} positions"),
            ));
        }
        for (i, p) in sp.positions_deg.iter().enumerate() {
            check(
                &format!("relief.spines.positions_deg[{i}]"),
                *p,
                -720.0,
                720.0,
            )?;
        }
        let needs_positions = sp.at != SpineSites::Pattern;
        if needs_positions && sp.positions_deg.is_empty() {
            return Err(Error::spec(
                "relief.spines.positions_deg",
                "give at least one position across the aperture",
            ));
        }
        match sp.at {
            SpineSites::Varices => {
                if self.ribs.as_ref().and_then(|r| r.varix_every).is_none() {
                    return Err(Error::spec(
                        "relief.spines.at",
                        "spines on varices need [relief.ribs] with varix_every",
                    ));
                }
            }
            SpineSites::Lattice => match sp.per_turn {
                Some(n) => check("relief.spines.per_turn", n, 0.1, 1000.0)?,
                None => {
                    return Err(Error::spec(
                        "relief.spines.per_turn",
                        "a lattice of spines needs per_turn",
                    ));
                }
            },
            SpineSites::Pattern => {
                if self.pattern.is_none() {
                    return Err(Error::spec(
                        "relief.spines.at",
                        "spines at pattern peaks need a [relief.pattern] table",
                    ));
                }
            }
        }
        Ok(())
    }

    /// The pattern relief's shaping, if any.
    pub fn shaping(&self) -> Option<Shaping> {
        self.pattern.as_ref().map(|p| Shaping {
            species: p.species,
            clamp: p.clamp,
            invert: p.invert,
        })
    }

    fn ribs(&self, axis: ApertureAxis, units_per_mm: f64) -> Option<Ribs> {
        let r = self.ribs.as_ref()?;
        // Half the full width at half height, in phase N·θ.
        let half = 0.5 * r.width_deg.to_radians() * r.per_turn;
        Some(Ribs {
            per_turn: r.per_turn,
            height: r.height_mm * units_per_mm,
            power: power_for_half_width(half),
            phase: r.phase_deg.to_radians(),
            varix_every: r.varix_every,
            varix_height: r.varix_height_mm.unwrap_or(0.0) * units_per_mm,
            window: r.position_deg.zip(r.width_s_deg).map(|(p, w)| SWindow {
                position: p.to_radians(),
                width: w.to_radians(),
                s_scale: axis.sigma_per_s,
                period: axis.closed.then_some(TAU),
            }),
        })
    }

    /// The (s, θ) centres of the spines, counted before they are listed.
    fn spine_sites(
        &self,
        sp: &SpinesSpec,
        surface: &dyn Surface,
        axis: ApertureAxis,
        ribs: Option<&Ribs>,
        pattern: Option<&GridField>,
    ) -> Result<Vec<(f64, f64)>> {
        let (t0, t1) = surface.theta_range();
        let from = sp.last_turns.map_or(t0, |n| (t1 - n * TAU).max(t0));
        let positions: Vec<f64> = sp
            .positions_deg
            .iter()
            .map(|d| d.to_radians() / axis.sigma_per_s)
            .collect();
        let too_many = |n: f64| -> Result<()> {
            if n > sp.max_count as f64 {
                return Err(Error::spec(
                    "relief.spines.max_count",
                    format!(
                        "{n:.0} spines asked; at most {} (raise max_count up to {MAX_SPINES})",
                        sp.max_count
                    ),
                ));
            }
            Ok(())
        };
        let thetas = match sp.at {
            SpineSites::Varices => {
                let ribs = ribs.expect("validated: varices need ribs");
                let k = f64::from(ribs.varix_every.unwrap_or(1));
                too_many((t1 - from) / (TAU * k / ribs.per_turn) * positions.len() as f64)?;
                ribs.varix_thetas(from, t1)
            }
            SpineSites::Lattice => {
                let n = sp.per_turn.expect("validated: a lattice has per_turn");
                let step = TAU / n;
                too_many((t1 - from) / step * positions.len() as f64)?;
                let phase = sp.phase_deg.to_radians();
                let first = ((from - phase) / step).ceil() as i64;
                let last = ((t1 - phase) / step).floor() as i64;
                (first..=last).map(|j| phase + j as f64 * step).collect()
            }
            SpineSites::Pattern => {
                let grid = pattern.expect("validated: pattern spines have a pattern");
                let peaks = grid_peaks(grid, sp.threshold);
                return Ok(peaks
                    .into_iter()
                    .filter(|p| p.1 >= from)
                    .map(|p| (p.0, p.1))
                    .collect());
            }
        };
        Ok(thetas
            .iter()
            .flat_map(|&t| positions.iter().map(move |&s| (s, t)))
            .collect())
    }

    /// The relief over `surface`, in its units (`units_per_mm` of them per
    /// mm); `pattern` is the shaped pattern grid when the spec has one.
    pub fn build(
        &self,
        surface: Arc<dyn Surface>,
        units_per_mm: f64,
        axis: ApertureAxis,
        pattern: Option<Arc<GridField>>,
    ) -> Result<BuiltRelief> {
        let (s0, s1) = surface.s_range();
        let (t0, t1) = surface.theta_range();
        let lip = surface.growth(t1).factor;
        let mut fold_samples = fold_grid(surface.as_ref());
        let mut terms: Vec<Box<dyn HeightSource>> = Vec::new();
        if self.offset_mm > 0.0 {
            terms.push(Box::new(ConstantHeight(self.offset_mm * units_per_mm)));
        }
        let ribs = self.ribs(axis, units_per_mm);
        if let Some(r) = ribs {
            let step = TAU / r.per_turn;
            let first = ((t0 - r.phase) / step).ceil() as i64;
            let last = ((t1 - r.phase) / step).floor() as i64;
            // Bounded by validation: ≤ 1000 ribs a turn over ≤ 100 turns.
            for j in first..=last {
                let t = r.phase + j as f64 * step;
                fold_samples.extend(s_samples(s0, s1).map(|s| (s, t)));
            }
            terms.push(Box::new(r));
        }
        let (mut spine_count, mut blunted_count) = (0, 0);
        if let Some(sp) = &self.spines {
            let sites = self.spine_sites(
                sp,
                surface.as_ref(),
                axis,
                ribs.as_ref(),
                pattern.as_deref(),
            )?;
            let radius_mm = 0.5 * sp.base_width_mm;
            let s_period = axis.closed.then_some(s1 - s0);
            let mut spines: Vec<Spine> = Vec::new();
            for (s, t) in sites {
                if spines.len() >= sp.max_count {
                    break;
                }
                let shrink = if self.grow {
                    surface.growth(t).factor / lip
                } else {
                    1.0
                };
                let radius = radius_mm * units_per_mm * shrink;
                let height = sp.height_mm * units_per_mm * shrink;
                let tip = self.min_tip_radius_mm.unwrap_or(0.0) * units_per_mm;
                let (power, blunt) = blunted(radius, height, sp.sharpness, tip);
                if (power, blunt) != (sp.sharpness, height) {
                    blunted_count += 1;
                }
                // The height grows again with the rest of the relief.
                let Some(spine) =
                    Spine::on(surface.as_ref(), (s, t), blunt / shrink, radius, power)
                else {
                    continue;
                };
                // Pattern peaks closer than a footprint to a taller spine
                // would merge into one lump: keep the taller.
                if sp.at == SpineSites::Pattern
                    && spines
                        .iter()
                        .any(|o| footprints_overlap(o, &spine, s_period))
                {
                    continue;
                }
                spines.push(spine);
            }
            spine_count = spines.len();
            fold_samples.extend(spines.iter().map(|sp| (sp.s, sp.theta)));
            terms.push(Box::new(Spines::new(spines, s_period)));
        }
        let rest: Box<dyn HeightSource> = Box::new(Sum(terms));
        let mut height: Box<dyn HeightSource> = rest;
        if let (Some(p), Some(grid)) = (&self.pattern, pattern) {
            if p.multiply {
                height = Box::new(Product(height, grid.clone()));
            }
            if p.height_mm > 0.0 {
                let raised =
                    crate::shell::relief::combine::ScaledHeight(grid, p.height_mm * units_per_mm);
                height = Box::new(Sum(vec![height, Box::new(raised)]));
            }
        }
        Ok(BuiltRelief {
            height: Arc::from(height),
            growth: self.grow.then(|| LipGrowth::new(surface)),
            fold_samples,
            spine_count,
            blunted: blunted_count,
        })
    }
}

/// Two spines' footprints overlap (their centres are closer than the sum
/// of their radii, measured with the first's metric).
fn footprints_overlap(a: &Spine, b: &Spine, s_period: Option<f64>) -> bool {
    let mut ds = b.s - a.s;
    if let Some(t) = s_period {
        ds -= t * (ds / t).round();
    }
    let (u, v) = a.footprint_coords(ds, b.theta - a.theta);
    let reach = 1.0 + a.radius_ratio(b);
    u * u + v * v < reach * reach
}

fn s_samples(s0: f64, s1: f64) -> impl Iterator<Item = f64> {
    (0..=FOLD_SAMPLES_S).map(move |i| s0 + (s1 - s0) * i as f64 / FOLD_SAMPLES_S as f64)
}

/// A regular grid over the surface, the baseline of the fold check.
fn fold_grid(surface: &dyn Surface) -> Vec<(f64, f64)> {
    let (s0, s1) = surface.s_range();
    let (t0, t1) = surface.theta_range();
    let turns = ((t1 - t0) / TAU).clamp(0.01, 100.0);
    let nt = ((turns * FOLD_SAMPLES_PER_TURN as f64).ceil() as usize).max(8);
    (0..=nt)
        .flat_map(|j| {
            let t = t0 + (t1 - t0) * j as f64 / nt as f64;
            s_samples(s0, s1).map(move |s| (s, t))
        })
        .collect()
}
