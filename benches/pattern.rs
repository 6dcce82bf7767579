//! Cell-updates per second of the activator–substrate model (one core).
//! `cargo bench --bench pattern` prints the figures; nothing is asserted.

use shellprint::pattern::rd::{AsKinetics, TwoSpecies};
use shellprint::pattern::spec::Boundary;
use std::time::Instant;

fn main() {
    let k = AsKinetics {
        kappa: 0.2,
        rho0: 0.001,
        mu: 0.05,
        sigma: 0.02,
        nu: 0.002,
    };
    for &(cells, steps) in &[(1000usize, 100_000usize), (200, 500_000), (10_000, 10_000)] {
        let mut sys = TwoSpecies::new(
            k,
            cells,
            (0.4, 1.0),
            0.05,
            (0.01, 0.4),
            1.0,
            1.0,
            Boundary::ZeroFlux,
        );
        // Break the symmetry so the run is a real pattern, not a fixed point.
        for (i, u) in sys.u.iter_mut().enumerate() {
            *u *= 1.0 + 0.01 * ((i * 7919 % 101) as f64 / 101.0 - 0.5);
        }
        let mut best = f64::INFINITY;
        for _ in 0..3 {
            let mut s = sys.clone();
            let t = Instant::now();
            s.steps(steps);
            let dt = t.elapsed().as_secs_f64();
            std::hint::black_box(&s.u);
            best = best.min(dt);
        }
        let updates = (cells * steps) as f64;
        println!(
            "activator-substrate {cells} cells × {steps} steps: best of 3 {best:.3} s, {:.3e} cell-updates/s",
            updates / best
        );
    }
}
