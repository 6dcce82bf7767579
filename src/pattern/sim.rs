//! Running any model: the row loop, growth by cell insertion, and noise
//! laid on afterwards (the engine interface is in [`super::engine`]).

use super::engine::{Engine, MAX_DIFFUSION_FACTOR, stream};
use super::field::Field;
use super::growth::GrowthMap;
use super::rng::Rng;
use super::spec::{Model, PatternSpec};
use super::{automata, image, neural, noise, oliva, rd, three};
use crate::error::{Error, Result};

/// Index of species `name` in the model's list (validated before).
fn species_index(model: &Model, name: Option<&str>) -> usize {
    name.and_then(|n| model.species().iter().position(|s| *s == n))
        .unwrap_or(0)
}

pub(crate) fn build(spec: &PatternSpec, cells: usize) -> Result<Box<dyn Engine>> {
    let seed = spec.seed;
    Ok(match &spec.model {
        Model::ActivatorSubstrate(m) => Box::new(rd::as_engine(m, spec, cells, seed)?),
        Model::ActivatorInhibitor(m) => Box::new(rd::ai_engine(m, spec, cells, seed)?),
        Model::OlivaPorphyria(m) => Box::new(oliva::Oliva::new(m, spec, cells, seed)),
        Model::ThreeComponent(m) => Box::new(three::Three::new(m, spec, cells, seed)?),
        Model::ExcitationInhibition(m) => Box::new(neural::Neural::new(m, spec, cells, seed)),
        Model::Elementary(m) => Box::new(automata::Elementary::new(m, spec, cells, seed)),
        Model::MultiState(m) => Box::new(automata::MultiState::new(m, spec, cells, seed)),
        Model::Fbm(m) => Box::new(noise::FbmEngine::new(m.clone(), cells, seed)),
        Model::Image(m) => Box::new(image::ImageEngine::load(m, spec.rows, cells)?),
    })
}

/// Runs `spec`; with `cells_per_row`, the aperture has that many cells at
/// each displayed row (growth coupling), else `spec.cells` throughout.
pub(crate) fn run(
    spec: &PatternSpec,
    cells_per_row: Option<&[usize]>,
    diffusion_per_row: Option<&[f64]>,
) -> Result<Field> {
    spec.validate()?;
    if let Some(d) = diffusion_per_row {
        if d.len() != spec.rows || d.iter().any(|f| !(f.is_finite() && *f > 0.0)) {
            return Err(Error::Geometry(
                "growth map gives no finite positive diffusion factor for every row".into(),
            ));
        }
        if let Some(r) = d.iter().position(|&f| f > MAX_DIFFUSION_FACTOR) {
            return Err(Error::spec(
                "pattern.growth",
                format!(
                    "the aperture at row {r} is {:.0}× narrower than at the end; scaling \
                     diffusion by up to {MAX_DIFFUSION_FACTOR} only; use growth = \"insert-cells\"",
                    d[r].sqrt()
                ),
            ));
        }
    }
    if let Some(c) = cells_per_row {
        if c.len() != spec.rows {
            return Err(Error::Geometry(format!(
                "growth map has {} rows, the pattern {}",
                c.len(),
                spec.rows
            )));
        }
        if let Some(&bad) = c
            .iter()
            .find(|&&n| !(3..=super::spec::MAX_CELLS).contains(&n))
        {
            return Err(Error::Geometry(format!(
                "growth map asks for {bad} cells in a row (accepted 3..={})",
                super::spec::MAX_CELLS
            )));
        }
    }
    let first = cells_per_row.map_or(spec.cells, |c| c[0]);
    let mut engine = build(spec, first)?;
    let primary = species_index(&spec.model, spec.colour.species.as_deref());
    let second = spec
        .colour
        .second
        .as_ref()
        .map(|s| species_index(&spec.model, Some(&s.species)));
    let mut field = Field::new(second.is_some(), matches!(spec.model, Model::Image(_)));
    let mut growth_rng = Rng::stream(spec.seed, stream::GROWTH);
    for r in 0..spec.rows {
        if let Some(c) = cells_per_row
            && c[r] != engine.len()
        {
            engine.resize(c[r], &mut growth_rng);
        }
        if let Some(d) = diffusion_per_row {
            engine.set_diffusion_factor(d[r]);
        }
        // Row 0 is the start; row r is the state after r·steps_per_row steps.
        if r > 0 {
            engine.advance(spec.steps_per_row);
        }
        engine.emit(primary, field.values_mut());
        if let (Some(s), Some(out)) = (second, field.second_mut()) {
            engine.emit(s, out);
        }
        if let Some(out) = field.rgb_mut() {
            engine.emit_rgb(out);
        }
        field.end_row();
    }
    if let Some(bad) = field.values().iter().position(|v| !v.is_finite()) {
        let cells = field.cells(0).max(1);
        return Err(Error::spec(
            "pattern.model",
            format!(
                "the {} model diverged (non-finite value near row {}); lower dt or check the rates",
                spec.model.kind(),
                bad / cells
            ),
        ));
    }
    if let Some(n) = &spec.noise {
        noise::apply(n, spec.seed, &mut field);
    }
    Ok(field)
}

/// Simulates `spec` on a fixed aperture of `spec.cells` cells: `spec.rows`
/// rows, row 0 the start, row r after r·`steps_per_row` steps.
pub fn simulate(spec: &PatternSpec) -> Result<Field> {
    run(spec, None, None)
}

/// Simulates `spec` in step with a growing aperture: with
/// `growth = "insert-cells"` each row has the map's cell count (cells are
/// inserted at random places as the aperture widens); with
/// `growth = "scale-diffusion"` the grid stays at `spec.cells` and every
/// diffusion constant is divided by the squared aperture scale (sub-stepping
/// where that would break the explicit-Euler limit).
pub fn simulate_grown(spec: &PatternSpec, growth: &GrowthMap) -> Result<Field> {
    match spec.growth {
        super::spec::GrowthMode::InsertCells => run(spec, Some(growth.cells_per_row()), None),
        super::spec::GrowthMode::ScaleDiffusion => {
            run(spec, None, Some(&growth.diffusion_factors()))
        }
    }
}
