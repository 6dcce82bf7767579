//! Deterministic elementary functions built from IEEE-754 basic operations
//! only (+ − × ÷), so results are bit-identical on every platform, unlike the
//! system libm's `exp`/`sin`, which may differ in the last bit.
//!
//! Accuracy is a few ulp, which is far more than a pattern needs.

use std::f64::consts::{LN_2, PI};

/// e^x. Range reduction x = k·ln2 + r with |r| ≤ ln2/2, a degree-14 Taylor
/// polynomial for e^r, then scaling by 2^k through the exponent bits.
pub fn exp(x: f64) -> f64 {
    if x.is_nan() {
        return x;
    }
    if x > 709.0 {
        return f64::INFINITY;
    }
    if x < -745.0 {
        return 0.0;
    }
    let k = (x / LN_2).round();
    // Two-part ln2 for an accurate reduction (Cody–Waite).
    const LN2_HI: f64 = f64::from_bits(0x3FE6_2E42_FEE0_0000);
    const LN2_LO: f64 = f64::from_bits(0x3DEA_39EF_3579_3C76);
    let r = (x - k * LN2_HI) - k * LN2_LO;
    let mut p = 0.0;
    let mut term_inv = 1.0;
    let mut acc = [0.0f64; 15];
    // Horner on the Taylor series 1 + r + r²/2! + … + r¹⁴/14!.
    for (i, a) in acc.iter_mut().enumerate() {
        *a = term_inv;
        term_inv /= (i + 1) as f64;
    }
    for a in acc.iter().rev() {
        p = p * r + a;
    }
    scale_pow2(p, k as i32)
}

fn scale_pow2(x: f64, k: i32) -> f64 {
    // Split to keep each factor a normal power of two.
    let mut x = x;
    let mut k = k;
    while k > 1000 {
        x *= f64::from_bits(((1023 + 1000) as u64) << 52);
        k -= 1000;
    }
    while k < -1000 {
        x *= f64::from_bits(((1023 - 1000) as u64) << 52);
        k += 1000;
    }
    x * f64::from_bits(((1023 + k) as u64) << 52)
}

/// sin x, by reduction to [−π/4, π/4] and Taylor polynomials.
pub fn sin(x: f64) -> f64 {
    sincos(x).0
}

/// cos x.
pub fn cos(x: f64) -> f64 {
    sincos(x).1
}

/// (sin x, cos x). Reduction by multiples of π/2 with a two-part π/2; fine
/// for the moderate arguments the pattern models use (|x| ≲ 10⁵).
pub fn sincos(x: f64) -> (f64, f64) {
    if !x.is_finite() {
        return (f64::NAN, f64::NAN);
    }
    // fdlibm's split of π/2: a 33-bit head (so k·head is exact) and the tail.
    const PIO2_HI: f64 = f64::from_bits(0x3FF9_21FB_5440_0000);
    const PIO2_LO: f64 = f64::from_bits(0x3DD0_B461_1A62_6331);
    let k = (x / (PI / 2.0)).round();
    let r = (x - k * PIO2_HI) - k * PIO2_LO;
    let r2 = r * r;
    // Taylor to r¹⁷ / r¹⁶: error below 1e-17 on |r| ≤ π/4.
    let mut s = 0.0;
    let mut c = 0.0;
    let mut fs = [0.0f64; 9];
    let mut fc = [0.0f64; 9];
    let mut f = 1.0; // 1/n!
    for n in 0..18usize {
        if n > 0 {
            f /= n as f64;
        }
        let sign = if (n / 2) % 2 == 0 { 1.0 } else { -1.0 };
        if n % 2 == 1 {
            fs[n / 2] = sign * f;
        } else {
            fc[n / 2] = sign * f;
        }
    }
    for i in (0..9).rev() {
        s = s * r2 + fs[i];
        c = c * r2 + fc[i];
    }
    let s = s * r;
    let q = (k as i64).rem_euclid(4);
    match q {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exp_matches_libm() {
        for i in -2000..2000 {
            let x = i as f64 * 0.173;
            let (a, b) = (exp(x), x.exp());
            assert!(((a - b) / b).abs() < 4e-16, "x={x}: {a} vs {b}");
        }
        assert_eq!(exp(0.0), 1.0);
    }

    #[test]
    fn sincos_matches_libm() {
        for i in -5000..5000 {
            let x = i as f64 * 0.0371;
            let (s, c) = sincos(x);
            assert!((s - x.sin()).abs() < 4e-16, "sin {x}");
            assert!((c - x.cos()).abs() < 4e-16, "cos {x}");
        }
    }
}
