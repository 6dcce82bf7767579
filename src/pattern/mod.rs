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
pub mod field;
pub mod growth;
pub mod image;
pub(crate) mod neural;
pub mod noise;
pub(crate) mod oliva;
pub mod output;
mod presets;
pub mod rd;
pub mod rng;
pub(crate) mod sim;
pub mod spec;
pub mod three;

pub use colour::ColourMap;
pub use field::Field;
pub use growth::{GrowthMap, SurfacePattern};
pub use presets::{preset, preset_description, preset_names, preset_text};
pub use spec::{Boundary, Model, PatternSpec};

use crate::error::Result;

/// Simulates `spec` on a fixed aperture of `spec.cells` cells: `spec.rows`
/// rows, row 0 the start, row r after r·`steps_per_row` steps.
pub fn simulate(spec: &PatternSpec) -> Result<Field> {
    sim::run(spec, None, None)
}

/// Simulates `spec` in step with a growing aperture: with
/// `growth = "insert-cells"` each row has the map's cell count (cells are
/// inserted at random places as the aperture widens); with
/// `growth = "scale-diffusion"` the grid stays at `spec.cells` and every
/// diffusion constant is divided by the squared aperture scale (sub-stepping
/// where that would break the explicit-Euler limit).
pub fn simulate_grown(spec: &PatternSpec, growth: &GrowthMap) -> Result<Field> {
    match spec.growth {
        spec::GrowthMode::InsertCells => sim::run(spec, Some(growth.cells_per_row()), None),
        spec::GrowthMode::ScaleDiffusion => sim::run(spec, None, Some(&growth.diffusion_factors())),
    }
}
