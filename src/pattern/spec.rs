//! `[pattern]` specs: which model, its parameters, the grid, boundary,
//! colouring, noise and seed; validation with the field and its accepted range.

use crate::error::{Error, Result};
use serde::Deserialize;

/// Largest accepted grid: keeps a typo from asking for terabytes.
pub const MAX_CELLS: usize = 100_000;
pub const MAX_ROWS: usize = 1_000_000;
/// At most this many cell values in the whole field (rows × cells).
pub const MAX_FIELD_VALUES: usize = 400_000_000;
/// Most cell-updates (cells × rows × steps_per_row; cells² for the
/// excitation–inhibition model) one spec may ask for: a few minutes.
pub const MAX_WORK: f64 = 2e11;
/// Explicit Euler for u_t = D u_xx is stable only for dt·D/dx² ≤ ½.
pub const DIFFUSION_STABILITY_LIMIT: f64 = 0.5;
/// Accepted number of colour shades (the seed found 20–50 look best).
pub const SHADES_RANGE: (usize, usize) = (2, 256);
/// Largest cell count of the excitation–inhibition model (its kernels are n²).
pub const MAX_NEURAL_CELLS: usize = 4096;

/// The contents of a `[pattern]` table. `preset = "NAME"` may stand in for
/// the whole table; any other keys given beside it override the preset's
/// (tables are merged key by key).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(remote = "Self", deny_unknown_fields)]
pub struct PatternSpec {
    /// Free text shown by `shellprint presets`.
    #[serde(default)]
    pub description: Option<String>,
    pub model: Model,
    /// Cells along the aperture (at its final, largest size when the pattern
    /// is coupled to a growing shell).
    #[serde(default = "d_cells")]
    pub cells: usize,
    /// Displayed rows (growth direction).
    #[serde(default = "d_rows")]
    pub rows: usize,
    /// Time steps between displayed rows.
    #[serde(default = "d_one")]
    pub steps_per_row: usize,
    #[serde(default = "d_onef")]
    pub dt: f64,
    /// Cell width (diffusion constants are per dx²).
    #[serde(default = "d_onef")]
    pub dx: f64,
    #[serde(default)]
    pub boundary: Boundary,
    /// How the pattern follows a widening aperture (on a shell only).
    #[serde(default)]
    pub growth: GrowthMode,
    #[serde(default)]
    pub seed: u64,
    #[serde(default)]
    pub colour: ColourSpec,
    /// Fractal Brownian motion laid onto the model's values.
    #[serde(default)]
    pub noise: Option<NoiseSpec>,
    /// PNG pixels per cell and per row (both ways), for tiny grids.
    #[serde(default = "d_one")]
    pub pixel_size: usize,
}

fn d_cells() -> usize {
    600
}
fn d_rows() -> usize {
    400
}
fn d_one() -> usize {
    1
}
fn d_onef() -> f64 {
    1.0
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Boundary {
    /// Impermeable ends (mirror ghost cells), Meinhardt's default.
    #[default]
    ZeroFlux,
    /// The ends join (a closed aperture).
    Periodic,
}

/// How a pattern on a shell follows the widening aperture.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum GrowthMode {
    /// Cells follow the aperture perimeter; new cells are inserted.
    #[default]
    InsertCells,
    /// A fixed grid; diffusion scales by 1/scale² (kernel widths by 1/scale).
    ScaleDiffusion,
}

/// The model and its parameters, chosen by `kind`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum Model {
    ActivatorSubstrate(ActivatorSubstrate),
    ActivatorInhibitor(ActivatorInhibitor),
    OlivaPorphyria(OlivaPorphyria),
    ThreeComponent(ThreeComponent),
    ExcitationInhibition(ExcitationInhibition),
    Elementary(Elementary),
    MultiState(MultiState),
    Fbm(Fbm),
    Image(ImageModel),
}

/// Activator–substrate with saturation (De Comité's eqs. 4–5):
/// a' = ρᵢ s (a²/(1+κa²) + ρ₀) − μ a + Da a_xx,
/// s' = σ − ρᵢ s (a²/(1+κa²) + ρ₀) − ν s + Ds s_xx.
/// With ν = 0 and a sine source this is exactly Ye's eqs. 14–15
/// (ρ→σ(x), κ→s_a, ρ₀→b_a, μ→r_a, σ→b_b).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActivatorSubstrate {
    pub rho: f64,
    #[serde(default)]
    pub kappa: f64,
    #[serde(default)]
    pub rho0: f64,
    pub mu: f64,
    pub sigma: f64,
    #[serde(default)]
    pub nu: f64,
    pub da: f64,
    pub ds: f64,
    #[serde(default)]
    pub source: Source,
    /// Relative random perturbation of the start (a around its steady state).
    #[serde(default)]
    pub init_noise: f64,
}

/// Activator–inhibitor with saturation (Meinhardt's book eq. 2.1, the
/// inhibitor form; Ye's printed eqs. 14–15 are the depletion form, see
/// [`ActivatorSubstrate`]):
/// a' = sᵢ (a²/((1+sa·a²) b) + ba) − ra a + Da a_xx,
/// b' = sᵢ a² − rb b + bb + Db b_xx.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ActivatorInhibitor {
    pub s: f64,
    #[serde(default)]
    pub sa: f64,
    #[serde(default)]
    pub ba: f64,
    pub ra: f64,
    pub rb: f64,
    #[serde(default)]
    pub bb: f64,
    pub da: f64,
    pub db: f64,
    #[serde(default)]
    pub source: Source,
    #[serde(default)]
    pub init_noise: f64,
}

/// How the production rate varies from cell to cell (symmetry breaking).
/// Rate at cell i: r·(1 + noise·(uᵢ − ½)) + r_decay·(tau + nu·Σₖ sin(2π fₖ xᵢ + φₖ))
/// with xᵢ = i/n, uᵢ, fₖ/frequency, φₖ/2π uniform random (Ye's σ).
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Source {
    /// Relative width of the uniform per-cell fluctuation (Meinhardt: 0.02–0.08).
    #[serde(default)]
    pub noise: f64,
    /// Number of random sines (Ye's η); 0 = none.
    #[serde(default)]
    pub sines: usize,
    #[serde(default)]
    pub tau: f64,
    #[serde(default)]
    pub nu: f64,
    /// Highest sine frequency, in cycles per aperture.
    #[serde(default = "d_freq")]
    pub frequency: f64,
}

fn d_freq() -> f64 {
    10.0
}

/// Meinhardt's Oliva porphyria program (patterns.md §2): travelling waves
/// that branch and end under a global hormone c.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OlivaPorphyria {
    pub da: f64,
    pub ra: f64,
    pub sa: f64,
    pub db: f64,
    pub rb: f64,
    pub sb: f64,
    pub rc: f64,
    /// Number of cells started at a = 1.
    #[serde(default = "d_oliva_seeds")]
    pub seeds: usize,
    /// Spacing of the seed cells: min + span·rnd.
    #[serde(default = "d_oliva_spacing")]
    pub seed_spacing: [f64; 2],
    /// Relative width of the per-cell source fluctuation (0.08 = 0.96…1.04).
    #[serde(default = "d_oliva_noise")]
    pub source_noise: f64,
    #[serde(default)]
    pub a0: f64,
    #[serde(default = "d_oliva_b0")]
    pub b0: f64,
    #[serde(default = "d_oliva_c0")]
    pub c0: f64,
}

fn d_oliva_seeds() -> usize {
    30
}
fn d_oliva_spacing() -> [f64; 2] {
    [10.0, 100.0]
}
fn d_oliva_noise() -> f64 {
    0.08
}
fn d_oliva_b0() -> f64 {
    0.1
}
fn d_oliva_c0() -> f64 {
    0.5
}

/// The three-component program (patterns.md §3):
/// a += sᵢ(a² + ba)/(b + c) − ra a + Da Δa; b += sᵢ a² − rb b + Db Δb;
/// c += rc (a − c) + Dc Δc; sᵢ = ra·(1 + noise·(u − ½)).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ThreeComponent {
    pub da: f64,
    pub ra: f64,
    pub ba: f64,
    pub db: f64,
    pub rb: f64,
    #[serde(default)]
    pub dc: f64,
    #[serde(default)]
    pub rc: f64,
    #[serde(default = "d_3c_noise")]
    pub source_noise: f64,
}

fn d_3c_noise() -> f64 {
    0.02
}

/// Boettiger–Ermentrout–Oster excitation–inhibition model (patterns.md §4).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExcitationInhibition {
    pub theta: f64,
    pub theta2: f64,
    pub ae: f64,
    pub ai: f64,
    pub sigma_e: f64,
    pub sigma_i: f64,
    pub b1: f64,
    pub b2: f64,
    pub v: f64,
    pub v2: f64,
    /// Start: Se = Si = init·uᵢ (uniform random).
    #[serde(default = "d_neural_init")]
    pub init: f64,
}

fn d_neural_init() -> f64 {
    0.5
}

/// Start row of an automaton.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CaInit {
    /// One live cell in the middle (state 1).
    #[default]
    Single,
    /// Each cell random.
    Random,
}

/// Wolfram's elementary automaton, rule 0–255.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Elementary {
    pub rule: u32,
    #[serde(default)]
    pub init: CaInit,
    /// Fraction of live cells for `init = "random"`.
    #[serde(default = "d_half")]
    pub density: f64,
    /// Box-smoothing half-width of the displayed value, in cells (0 = crisp).
    #[serde(default)]
    pub smooth: usize,
}

fn d_half() -> f64 {
    0.5
}

/// k-colour totalistic nearest-neighbour automaton: the new state is digit
/// number (left + centre + right) of `code` written in base k.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MultiState {
    pub colours: u32,
    pub code: u64,
    #[serde(default)]
    pub init: CaInit,
    #[serde(default)]
    pub smooth: usize,
}

/// Octaves of value noise on the (cell, row) lattice (also a model on its own).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fbm {
    #[serde(default = "d_octaves")]
    pub octaves: u32,
    /// Cells (and rows) per feature of the first octave.
    #[serde(default = "d_scale")]
    pub scale: f64,
    #[serde(default = "d_lacunarity")]
    pub lacunarity: f64,
    #[serde(default = "d_gain")]
    pub gain: f64,
}

fn d_octaves() -> u32 {
    5
}
fn d_scale() -> f64 {
    64.0
}
fn d_lacunarity() -> f64 {
    2.0
}
fn d_gain() -> f64 {
    0.5
}

/// How noise joins a model's values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum NoiseMode {
    /// v · (1 − amplitude + amplitude·n): darkens/lightens in patches.
    #[default]
    Multiply,
    /// v + amplitude·(n − ½)·(max − min of v).
    Add,
}

/// `[pattern.noise]`: fBm multiplied or added onto the model's values.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoiseSpec {
    #[serde(default)]
    pub mode: NoiseMode,
    #[serde(default = "d_half")]
    pub amplitude: f64,
    #[serde(default = "d_octaves")]
    pub octaves: u32,
    #[serde(default = "d_scale")]
    pub scale: f64,
    #[serde(default = "d_lacunarity")]
    pub lacunarity: f64,
    #[serde(default = "d_gain")]
    pub gain: f64,
}

impl NoiseSpec {
    pub fn fbm(&self) -> Fbm {
        Fbm {
            octaves: self.octaves,
            scale: self.scale,
            lacunarity: self.lacunarity,
            gain: self.gain,
        }
    }
}

/// A PNG stretched over the (s, t) domain: x along the aperture, y along growth.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImageModel {
    /// Path of the PNG (relative to the current folder).
    pub path: String,
}

/// `[pattern.colour]`: how values become sRGB.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ColourSpec {
    /// A named palette (see `colour::palette_names()`).
    #[serde(default)]
    pub palette: Option<String>,
    /// A user gradient, evenly spaced `#rrggbb` stops, low to high.
    #[serde(default)]
    pub gradient: Option<Vec<String>>,
    /// Number of distinct shades (quantisation levels).
    #[serde(default = "d_shades")]
    pub shades: usize,
    /// Values mapped to the two ends of the gradient; default the field's min..max.
    #[serde(default)]
    pub range: Option<[f64; 2]>,
    /// Which species colours the shell (default: the first, the activator).
    #[serde(default)]
    pub species: Option<String>,
    /// A second pigment laid over the first.
    #[serde(default)]
    pub second: Option<SecondPigment>,
}

fn d_shades() -> usize {
    32
}

impl Default for ColourSpec {
    fn default() -> Self {
        ColourSpec {
            palette: None,
            gradient: None,
            shades: d_shades(),
            range: None,
            species: None,
            second: None,
        }
    }
}

/// Second pigment: species `species` deposits `colour` with opacity growing
/// from 0 at `range[0]` to `opacity` at `range[1]`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SecondPigment {
    pub species: String,
    pub colour: String,
    #[serde(default)]
    pub range: Option<[f64; 2]>,
    #[serde(default = "d_onef")]
    pub opacity: f64,
}

impl Model {
    /// Names of the species the model tracks; the first is the pigment
    /// (activator) written by `--raw`.
    pub fn species(&self) -> &'static [&'static str] {
        match self {
            Model::ActivatorSubstrate(_) => &["a", "s"],
            Model::ActivatorInhibitor(_) | Model::OlivaPorphyria(_) => &["a", "b"],
            Model::ThreeComponent(_) => &["a", "b", "c"],
            Model::ExcitationInhibition(_) => &["p", "se", "si"],
            Model::Elementary(_) | Model::MultiState(_) => &["state"],
            Model::Fbm(_) => &["noise"],
            Model::Image(_) => &["luminance"],
        }
    }

    pub fn kind(&self) -> &'static str {
        match self {
            Model::ActivatorSubstrate(_) => "activator-substrate",
            Model::ActivatorInhibitor(_) => "activator-inhibitor",
            Model::OlivaPorphyria(_) => "oliva-porphyria",
            Model::ThreeComponent(_) => "three-component",
            Model::ExcitationInhibition(_) => "excitation-inhibition",
            Model::Elementary(_) => "elementary",
            Model::MultiState(_) => "multi-state",
            Model::Fbm(_) => "fbm",
            Model::Image(_) => "image",
        }
    }

    /// (field name, diffusion constant) pairs, for the stability check.
    pub fn diffusion(&self) -> Vec<(&'static str, f64)> {
        match self {
            Model::ActivatorSubstrate(m) => vec![("da", m.da), ("ds", m.ds)],
            Model::ActivatorInhibitor(m) => vec![("da", m.da), ("db", m.db)],
            Model::OlivaPorphyria(m) => vec![("da", m.da), ("db", m.db)],
            Model::ThreeComponent(m) => vec![("da", m.da), ("db", m.db), ("dc", m.dc)],
            _ => vec![],
        }
    }
}

fn err(field: &str, message: impl Into<String>) -> Error {
    Error::spec(format!("pattern.{field}"), message)
}

fn finite_nonneg(field: &str, v: f64) -> Result<()> {
    if !v.is_finite() || v < 0.0 {
        return Err(err(field, format!("must be a finite number ≥ 0, got {v}")));
    }
    Ok(())
}

fn finite(field: &str, v: f64) -> Result<()> {
    if !v.is_finite() {
        return Err(err(field, format!("must be a finite number, got {v}")));
    }
    Ok(())
}

fn in_range(field: &str, v: f64, lo: f64, hi: f64) -> Result<()> {
    if !(v.is_finite() && v >= lo && v <= hi) {
        return Err(err(field, format!("must be in [{lo}, {hi}], got {v}")));
    }
    Ok(())
}

impl PatternSpec {
    /// Checks every field against its accepted range; errors name the field
    /// (`pattern.model.da`, …) and the range.
    pub fn validate(&self) -> Result<()> {
        if self.cells < 3 || self.cells > MAX_CELLS {
            return Err(err(
                "cells",
                format!("must be in 3..={MAX_CELLS}, got {}", self.cells),
            ));
        }
        if self.rows < 1 || self.rows > MAX_ROWS {
            return Err(err(
                "rows",
                format!("must be in 1..={MAX_ROWS}, got {}", self.rows),
            ));
        }
        if self.steps_per_row < 1 || self.steps_per_row > 1_000_000 {
            return Err(err(
                "steps_per_row",
                format!("must be in 1..=1000000, got {}", self.steps_per_row),
            ));
        }
        if self.rows.saturating_mul(self.cells) > MAX_FIELD_VALUES {
            return Err(err(
                "rows",
                format!(
                    "rows × cells = {} exceeds {MAX_FIELD_VALUES}",
                    self.rows.saturating_mul(self.cells)
                ),
            ));
        }
        let per_step = match &self.model {
            Model::ExcitationInhibition(_) => self.cells.saturating_mul(self.cells),
            _ => self.cells,
        };
        let work = (per_step as f64) * (self.rows as f64) * (self.steps_per_row as f64);
        if work > MAX_WORK {
            return Err(err(
                "steps_per_row",
                format!(
                    "cells × rows × steps_per_row = {work:.3e} cell-updates exceeds {MAX_WORK:.0e} \
                     (minutes of computing); lower one of them"
                ),
            ));
        }
        if !(self.dt.is_finite() && self.dt > 0.0) {
            return Err(err(
                "dt",
                format!("must be a finite number > 0, got {}", self.dt),
            ));
        }
        if !(self.dx.is_finite() && self.dx > 0.0) {
            return Err(err(
                "dx",
                format!("must be a finite number > 0, got {}", self.dx),
            ));
        }
        if self.pixel_size < 1 || self.pixel_size > 64 {
            return Err(err(
                "pixel_size",
                format!("must be in 1..=64, got {}", self.pixel_size),
            ));
        }
        for (name, d) in self.model.diffusion() {
            let field = format!("model.{name}");
            finite_nonneg(&field, d)?;
            let r = self.dt * d / (self.dx * self.dx);
            if r > DIFFUSION_STABILITY_LIMIT {
                let dt_max = DIFFUSION_STABILITY_LIMIT * self.dx * self.dx / d;
                return Err(err(
                    &field,
                    format!(
                        "dt·{name}/dx² = {r} exceeds ½, where explicit Euler blows up; \
                         use dt ≤ {dt_max} (or a smaller {name}, a larger dx)"
                    ),
                ));
            }
        }
        self.validate_model()?;
        self.validate_colour()?;
        if let Some(n) = &self.noise {
            in_range("noise.amplitude", n.amplitude, 0.0, 10.0)?;
            validate_fbm("noise", &n.fbm())?;
        }
        Ok(())
    }

    fn validate_model(&self) -> Result<()> {
        match &self.model {
            Model::ActivatorSubstrate(m) => {
                for (f, v) in [
                    ("rho", m.rho),
                    ("kappa", m.kappa),
                    ("rho0", m.rho0),
                    ("mu", m.mu),
                    ("sigma", m.sigma),
                    ("nu", m.nu),
                ] {
                    finite_nonneg(&format!("model.{f}"), v)?;
                }
                if m.mu <= 0.0 {
                    return Err(err("model.mu", "must be > 0 (the activator must decay)"));
                }
                validate_source(&m.source)?;
                in_range("model.init_noise", m.init_noise, 0.0, 1.0)?;
            }
            Model::ActivatorInhibitor(m) => {
                for (f, v) in [
                    ("s", m.s),
                    ("sa", m.sa),
                    ("ba", m.ba),
                    ("ra", m.ra),
                    ("rb", m.rb),
                    ("bb", m.bb),
                ] {
                    finite_nonneg(&format!("model.{f}"), v)?;
                }
                if m.ra <= 0.0 || m.rb <= 0.0 {
                    return Err(err("model.ra", "ra and rb must be > 0"));
                }
                if m.ba <= 0.0 && m.bb <= 0.0 {
                    return Err(err(
                        "model.ba",
                        "ba or bb must be > 0, or the only steady state is a = b = 0",
                    ));
                }
                validate_source(&m.source)?;
                in_range("model.init_noise", m.init_noise, 0.0, 1.0)?;
            }
            Model::OlivaPorphyria(m) => {
                for (f, v) in [
                    ("ra", m.ra),
                    ("sa", m.sa),
                    ("rb", m.rb),
                    ("a0", m.a0),
                    ("b0", m.b0),
                ] {
                    finite_nonneg(&format!("model.{f}"), v)?;
                }
                in_range("model.rc", m.rc, 0.0, 1.0)?;
                if !(m.sb.is_finite() && m.sb > 0.0) {
                    return Err(err("model.sb", format!("must be > 0, got {}", m.sb)));
                }
                if !(m.c0.is_finite() && m.c0 > 0.0) {
                    return Err(err("model.c0", format!("must be > 0, got {}", m.c0)));
                }
                in_range("model.source_noise", m.source_noise, 0.0, 1.0)?;
                finite_nonneg("model.seed_spacing", m.seed_spacing[0])?;
                finite_nonneg("model.seed_spacing", m.seed_spacing[1])?;
                if m.seeds > self.cells {
                    return Err(err("model.seeds", "must be at most the number of cells"));
                }
            }
            Model::ThreeComponent(m) => {
                for (f, v) in [("ra", m.ra), ("ba", m.ba), ("rb", m.rb), ("rc", m.rc)] {
                    finite_nonneg(&format!("model.{f}"), v)?;
                }
                if m.ra <= 0.0 || m.rb <= 0.0 || m.ba <= 0.0 {
                    return Err(err("model.ra", "ra, rb and ba must be > 0"));
                }
                in_range("model.source_noise", m.source_noise, 0.0, 1.0)?;
            }
            Model::ExcitationInhibition(m) => {
                if self.cells > MAX_NEURAL_CELLS {
                    return Err(err(
                        "cells",
                        format!("excitation-inhibition takes at most {MAX_NEURAL_CELLS} cells"),
                    ));
                }
                for (f, v) in [
                    ("theta", m.theta),
                    ("theta2", m.theta2),
                    ("ae", m.ae),
                    ("ai", m.ai),
                    ("v", m.v),
                    ("v2", m.v2),
                ] {
                    finite(&format!("model.{f}"), v)?;
                }
                for (f, v) in [("sigma_e", m.sigma_e), ("sigma_i", m.sigma_i)] {
                    if !(v.is_finite() && v > 0.0) {
                        return Err(err(&format!("model.{f}"), format!("must be > 0, got {v}")));
                    }
                }
                in_range("model.b1", m.b1, 0.0, 1.0)?;
                in_range("model.b2", m.b2, 0.0, 1.0)?;
                in_range("model.init", m.init, 0.0, 1.0)?;
            }
            Model::Elementary(m) => {
                if m.rule > 255 {
                    return Err(err(
                        "model.rule",
                        format!("must be in 0..=255, got {}", m.rule),
                    ));
                }
                in_range("model.density", m.density, 0.0, 1.0)?;
                if m.smooth > self.cells / 2 {
                    return Err(err("model.smooth", "must be at most half the cells"));
                }
            }
            Model::MultiState(m) => {
                if !(2..=8).contains(&m.colours) {
                    return Err(err(
                        "model.colours",
                        format!("must be in 2..=8, got {}", m.colours),
                    ));
                }
                let digits = 3 * (m.colours - 1) + 1;
                let max = (m.colours as u128).pow(digits);
                if m.code as u128 >= max {
                    return Err(err(
                        "model.code",
                        format!("must be below {} for {} colours", max, m.colours),
                    ));
                }
                if m.smooth > self.cells / 2 {
                    return Err(err("model.smooth", "must be at most half the cells"));
                }
            }
            Model::Fbm(m) => validate_fbm("model", m)?,
            Model::Image(m) => {
                if m.path.is_empty() {
                    return Err(err("model.path", "must name a PNG file"));
                }
            }
        }
        Ok(())
    }

    fn validate_colour(&self) -> Result<()> {
        let c = &self.colour;
        if c.shades < SHADES_RANGE.0 || c.shades > SHADES_RANGE.1 {
            return Err(err(
                "colour.shades",
                format!(
                    "must be in {}..={}, got {}",
                    SHADES_RANGE.0, SHADES_RANGE.1, c.shades
                ),
            ));
        }
        if c.palette.is_some() && c.gradient.is_some() {
            return Err(err(
                "colour.gradient",
                "give either palette or gradient, not both",
            ));
        }
        if let Some(p) = &c.palette {
            if super::colour::named_palette(p).is_none() {
                return Err(err(
                    "colour.palette",
                    format!(
                        "unknown palette `{p}`; known: {}",
                        super::colour::palette_names().join(", ")
                    ),
                ));
            }
        }
        if let Some(g) = &c.gradient {
            if g.len() < 2 {
                return Err(err("colour.gradient", "needs at least two colours"));
            }
            for s in g {
                super::colour::parse_hex(s).map_err(|m| err("colour.gradient", m))?;
            }
        }
        if let Some([lo, hi]) = c.range {
            if !(lo.is_finite() && hi.is_finite() && hi > lo) {
                return Err(err(
                    "colour.range",
                    format!("must be two finite numbers, low < high, got [{lo}, {hi}]"),
                ));
            }
        }
        let species = self.model.species();
        if let Some(sp) = &c.species {
            if !species.contains(&sp.as_str()) {
                return Err(err(
                    "colour.species",
                    format!(
                        "`{sp}` is not a species of {}: {}",
                        self.model.kind(),
                        species.join(", ")
                    ),
                ));
            }
        }
        if let Some(s) = &c.second {
            if !species.contains(&s.species.as_str()) {
                return Err(err(
                    "colour.second.species",
                    format!(
                        "`{}` is not a species of {}: {}",
                        s.species,
                        self.model.kind(),
                        species.join(", ")
                    ),
                ));
            }
            super::colour::parse_hex(&s.colour).map_err(|m| err("colour.second.colour", m))?;
            in_range("colour.second.opacity", s.opacity, 0.0, 1.0)?;
            if let Some([lo, hi]) = s.range {
                if !(lo.is_finite() && hi.is_finite() && hi > lo) {
                    return Err(err(
                        "colour.second.range",
                        "must be two finite numbers, low < high",
                    ));
                }
            }
        }
        Ok(())
    }
}

fn validate_source(s: &Source) -> Result<()> {
    in_range("model.source.noise", s.noise, 0.0, 2.0)?;
    if s.sines > 1000 {
        return Err(err("model.source.sines", "must be at most 1000"));
    }
    finite("model.source.tau", s.tau)?;
    finite("model.source.nu", s.nu)?;
    in_range("model.source.frequency", s.frequency, 0.0, 1e4)?;
    Ok(())
}

fn validate_fbm(prefix: &str, f: &Fbm) -> Result<()> {
    if !(1..=16).contains(&f.octaves) {
        return Err(err(
            &format!("{prefix}.octaves"),
            format!("must be in 1..=16, got {}", f.octaves),
        ));
    }
    if !(f.scale.is_finite() && f.scale >= 1.0) {
        return Err(err(
            &format!("{prefix}.scale"),
            format!("must be ≥ 1, got {}", f.scale),
        ));
    }
    in_range(&format!("{prefix}.lacunarity"), f.lacunarity, 1.0, 8.0)?;
    in_range(&format!("{prefix}.gain"), f.gain, 0.0, 1.0)?;
    Ok(())
}

// ---- TOML: presets and overrides -------------------------------------------

impl<'de> Deserialize<'de> for PatternSpec {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        let table = toml::Table::deserialize(d)?;
        PatternSpec::from_table(table).map_err(serde::de::Error::custom)
    }
}

impl PatternSpec {
    /// From the contents of a `[pattern]` table, resolving `preset = "…"`.
    /// Does not validate; [`crate::pattern::simulate`] does.
    pub fn from_table(mut table: toml::Table) -> Result<Self> {
        if let Some(p) = table.remove("preset") {
            let Some(name) = p.as_str() else {
                return Err(err("preset", "must be a string naming a pattern preset"));
            };
            let mut base = super::presets::preset_table(name)?;
            merge(&mut base, table);
            table = base;
        }
        PatternSpec::deserialize(table).map_err(|e| Error::Parse {
            file: "[pattern]".into(),
            message: one_line(&e.to_string()),
        })
    }

    /// From TOML text: either a file with a `[pattern]` table or the table's
    /// contents alone.
    pub fn from_toml_str(text: &str, file: &str) -> Result<Self> {
        let mut table: toml::Table = text.parse().map_err(|e: toml::de::Error| Error::Parse {
            file: file.into(),
            message: one_line(&e.to_string()),
        })?;
        let inner = match table.remove("pattern") {
            Some(toml::Value::Table(t)) => t,
            Some(_) => {
                return Err(Error::Parse {
                    file: file.into(),
                    message: "`pattern` must be a table".into(),
                });
            }
            None => table,
        };
        PatternSpec::from_table(inner).map_err(|e| match e {
            Error::Parse { message, .. } => Error::Parse {
                file: file.into(),
                message,
            },
            other => other,
        })
    }
}

/// A multi-line TOML/serde message on one line.
fn one_line(message: &str) -> String {
    message
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty() && *l != "|")
        .collect::<Vec<_>>()
        .join(" ")
}

/// Deep merge: keys of `over` replace those of `base`; tables merge.
fn merge(base: &mut toml::Table, over: toml::Table) {
    for (k, v) in over {
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => {
                // A different model kind replaces the whole model table.
                let kind_changes =
                    k == "model" && o.get("kind").is_some() && o.get("kind") != b.get("kind");
                if kind_changes {
                    *b = o;
                } else {
                    merge(b, o);
                }
            }
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}
