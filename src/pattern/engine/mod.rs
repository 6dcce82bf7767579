//! The engine interface every pattern model implements, and the helpers
//! they share: explicit-Euler sub-stepping, random-stream ids, growth by
//! cell insertion. The driver (`super::sim`) runs engines; engines never
//! import the driver.

use super::rng::Rng;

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
    let k = ((worst / crate::pattern::spec::DIFFUSION_STABILITY_LIMIT).ceil() as usize).max(1);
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
