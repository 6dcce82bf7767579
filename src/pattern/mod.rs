//! Pigmentation patterns laid down at the growing edge of a shell.
//!
//! A 1-D row of cells along the aperture is updated in time; time is growth,
//! so the pattern is a field P(s, t): `s` along the aperture, `t` along the
//! coiling angle. Models (see `../shared/reference/patterns.md`):
//! Meinhardt's activator–substrate and activator–inhibitor with saturation,
//! his Oliva porphyria program with a global hormone and his three-component
//! program, the Boettiger–Ermentrout–Oster excitation–inhibition model,
//! Wolfram's elementary and k-colour totalistic automata, fractal Brownian
//! motion (alone or laid onto any model) and a PNG image.
//!
//! Everything is deterministic for a seed: a SplitMix64 generator, only IEEE
//! basic operations in the simulations (own `exp`/`sin`), sums in order.

pub mod automata;
pub mod colour;
pub mod detmath;
pub(crate) mod engine;
pub mod field;
pub mod growth;
pub mod image;
pub(crate) mod neural;
pub mod noise;
pub(crate) mod oliva;
pub mod output;
mod palette;
mod presets;
pub mod rd;
pub mod rng;
pub(crate) mod sim;
pub mod spec;
pub mod surface;
pub mod three;

pub use colour::ColourMap;
pub use field::Field;
pub use growth::GrowthMap;
pub use presets::{preset_description, preset_names, preset_text};
pub use sim::{simulate, simulate_grown};
pub use spec::{Boundary, Model, PatternSpec};
pub use surface::SurfacePattern;

use crate::error::Result;

/// The named pattern preset, parsed and validated.
pub fn preset(name: &str) -> Result<PatternSpec> {
    PatternSpec::preset(name)
}
