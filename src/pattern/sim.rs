//! Running any model: the engine interface, the row loop, growth by cell
//! insertion, and noise laid on afterwards.

use super::field::Field;
use super::rng::Rng;
use super::spec::{Model, PatternSpec};
use super::{automata, image, neural, noise, oliva, rd, three};
use crate::error::{Error, Result};

/// One model's state along the aperture.
pub(crate) trait Engine {
    /// Number of cells now.
    fn len(&self) -> usize;
    /// `steps` time steps.
    fn advance(&mut self, steps: usize);
    /// Appends the current values of species number `species`.
    fn emit(&self, species: usize, out: &mut Vec<f64>);
    /// Appends original colours (image model only).
    fn emit_rgb(&self, _out: &mut Vec<[u8; 3]>) {}
    /// Changes the number of cells to `n`, inserting (or removing) cells at
    /// random places; an inserted cell takes the mean of its neighbours.
    fn resize(&mut self, n: usize, rng: &mut Rng);
    /// Multiplies every diffusion constant (or kernel width²) by `factor`
    /// (growth by scaling, D/scale²), from the values of the spec.
    /// Models without diffusion ignore it.
    fn set_diffusion_factor(&mut self, _factor: f64) {}
}

/// Largest diffusion factor (1/scale²) of `growth = "scale-diffusion"`:
/// beyond it the sub-steps would cost too much (aperture 100× narrower).
pub const MAX_DIFFUSION_FACTOR: f64 = 1e4;

/// Sub-stepping under a diffusion factor: `k` steps of dt/k per step, with
/// k the smallest count that keeps every dt·D·factor/(k·dx²) ≤ ½.
/// `d0` are the unscaled dt·D/dx². Returns (k, dt/k, scaled d/k).
pub(crate) fn substeps<const N: usize>(
    dt0: f64,
    d0: [f64; N],
    factor: f64,
) -> (usize, f64, [f64; N]) {
    let worst = d0.iter().fold(0.0f64, |m, &d| m.max(d * factor));
    let k = ((worst / super::spec::DIFFUSION_STABILITY_LIMIT).ceil() as usize).max(1);
    let kf = k as f64;
    (k, dt0 / kf, d0.map(|d| d * factor / kf))
}

/// Random-stream ids, so each use of randomness is independent.
pub(crate) mod stream {
    pub const INIT: u64 = 1;
    pub const SOURCE: u64 = 2;
    pub const GROWTH: u64 = 3;
    pub const NOISE: u64 = 4;
}

/// Inserts/removes cells in all `arrays` at the same random places. An
/// inserted cell of array k takes the mean of its neighbours times
/// (1 + jitter[k]·(u − ½)), so per-cell sources stay as irregular as at the
/// start (new cells bring their own fluctuation).
pub(crate) fn resize_arrays(arrays: &mut [&mut Vec<f64>], jitter: &[f64], n: usize, rng: &mut Rng) {
    debug_assert_eq!(arrays.len(), jitter.len());
    let Some(len) = arrays.first().map(|a| a.len()) else {
        return;
    };
    let mut len = len;
    while len < n {
        // Between cells p−1 and p (p in 1..len), or at an end.
        let p = rng.below(len + 1);
        let u = rng.uniform();
        for (a, &j) in arrays.iter_mut().zip(jitter) {
            let v = match (p.checked_sub(1).map(|q| a[q]), a.get(p).copied()) {
                (Some(l), Some(r)) => 0.5 * (l + r),
                (Some(l), None) => l,
                (None, Some(r)) => r,
                (None, None) => 0.0,
            };
            a.insert(
                p,
                if j == 0.0 {
                    v
                } else {
                    v * (1.0 + j * (u - 0.5))
                },
            );
        }
        len += 1;
    }
    while len > n && len > 1 {
        let p = rng.below(len);
        for a in arrays.iter_mut() {
            a.remove(p);
        }
        len -= 1;
    }
}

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
        if let Some(c) = cells_per_row {
            if c[r] != engine.len() {
                engine.resize(c[r], &mut growth_rng);
            }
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inserted_cells_take_the_mean_and_keep_the_order() {
        let mut a: Vec<f64> = (0..10).map(|i| (i * i) as f64).collect();
        let mut b: Vec<f64> = (0..10).map(|i| -(i as f64)).collect();
        let orig = a.clone();
        let mut rng = Rng::new(3);
        resize_arrays(&mut [&mut a, &mut b], &[0.0, 0.0], 25, &mut rng);
        assert_eq!((a.len(), b.len()), (25, 25));
        // The original values are a subsequence, in order.
        let mut it = a.iter();
        for v in &orig {
            assert!(it.any(|x| x == v), "lost {v}");
        }
        // Both arrays were split at the same places: b stays −√a-like monotone.
        assert!(b.windows(2).all(|w| w[1] <= w[0]));
        assert!(a.windows(2).all(|w| w[1] >= w[0]));
        resize_arrays(&mut [&mut a, &mut b], &[0.0, 0.0], 7, &mut rng);
        assert_eq!((a.len(), b.len()), (7, 7));
    }

    #[test]
    fn substeps_keep_explicit_euler_stable() {
        let (k, dt, [da, db]) = substeps(1.0, [0.01, 0.4], 1.0);
        assert_eq!((k, dt, da, db), (1, 1.0, 0.01, 0.4));
        let (k, dt, [da, db]) = substeps(1.0, [0.01, 0.4], 20.0);
        assert_eq!(k, 16);
        assert_eq!(dt, 1.0 / 16.0);
        assert!((db - 0.5).abs() < 1e-15 && (da - 0.0125).abs() < 1e-15);
    }
}
