//! A Gaussian bump repeated with a period, smooth across the repeats.

/// Gaussians reach this many widths before they are cut (e^−36 there).
pub const GAUSSIAN_REACH_WIDTHS: f64 = 3.0;

/// A sum of Gaussians e^−(2(x − kT)/w)² over the images k that reach x
/// (just one when `period` is None), with its first two derivatives in x.
pub fn gaussian_train(x: f64, width: f64, period: Option<f64>) -> (f64, f64, f64) {
    let (offset, reach, step) = match period {
        Some(t) => {
            let reach = (GAUSSIAN_REACH_WIDTHS * width / t).ceil() as i64 + 1;
            (t * (x / t).round(), reach, t)
        }
        None => (0.0, 0, 0.0),
    };
    let k2 = 2.0 / width;
    let (mut g, mut dg, mut ddg) = (0.0, 0.0, 0.0);
    for k in -reach..=reach {
        let arg = k2 * (x - offset + k as f64 * step);
        // Past the reach the image adds under e^−36: not worth an exp.
        if arg.abs() > 2.0 * GAUSSIAN_REACH_WIDTHS {
            continue;
        }
        let e = (-arg * arg).exp();
        g += e;
        dg += e * (-2.0 * arg) * k2;
        ddg += e * (4.0 * arg * arg - 2.0) * k2 * k2;
    }
    (g, dg, ddg)
}
