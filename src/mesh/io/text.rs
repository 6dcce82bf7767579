//! Number formatting for the text mesh formats (3MF XML, OBJ, VRML):
//! millions of numbers per file, so plain digit loops into a byte buffer
//! rather than `fmt` machinery. Every output is locale-free ASCII.

/// Decimals written for coordinates in millimetres: 10 nm, as fine as f32
/// at the sizes printed (the STL writer's precision).
pub const COORD_DECIMALS: u32 = 5;
/// Decimals written for texture coordinates: a millionth of the texture,
/// finer than a texel of any texture written.
pub const UV_DECIMALS: u32 = 6;
/// Decimals written for colour channels in [0, 1] (VRML): 1/255 ≈ 0.004.
pub const UNIT_COLOUR_DECIMALS: u32 = 4;

/// Appends the decimal digits of `n`.
pub fn push_u32(out: &mut Vec<u8>, n: u32) {
    out.extend_from_slice(itoa::Buffer::new().format(n).as_bytes());
}

fn push_u64(out: &mut Vec<u8>, n: u64) {
    out.extend_from_slice(itoa::Buffer::new().format(n).as_bytes());
}

/// Appends `v` rounded to `decimals` places, trailing zeros (and a bare
/// point) dropped, no exponent, no "-0". Non-finite values are written as 0
/// (callers check finiteness before writing a file).
pub fn push_fixed(out: &mut Vec<u8>, v: f64, decimals: u32) {
    let scale = 10u64.pow(decimals);
    let scaled = (v * scale as f64).round();
    if !scaled.is_finite() || scaled.abs() >= 9.0e18 {
        out.push(b'0');
        return;
    }
    let neg = scaled < 0.0;
    let a = scaled.abs() as u64;
    if a == 0 {
        out.push(b'0');
        return;
    }
    if neg {
        out.push(b'-');
    }
    push_u64(out, a / scale);
    let mut frac = a % scale;
    if frac == 0 {
        return;
    }
    let mut digits = decimals;
    while frac.is_multiple_of(10) {
        frac /= 10;
        digits -= 1;
    }
    out.push(b'.');
    let mut buf = [b'0'; 20];
    for i in (0..digits as usize).rev() {
        buf[i] = b'0' + (frac % 10) as u8;
        frac /= 10;
    }
    out.extend_from_slice(&buf[..digits as usize]);
}

/// Appends `#RRGGBB` (upper-case hex).
pub fn push_hex_colour(out: &mut Vec<u8>, c: [u8; 3]) {
    const HEX: &[u8; 16] = b"0123456789ABCDEF";
    out.push(b'#');
    for b in c {
        out.push(HEX[(b >> 4) as usize]);
        out.push(HEX[(b & 15) as usize]);
    }
}

/// `#RRGGBB` as a string.
pub fn hex_colour(c: [u8; 3]) -> String {
    let mut out = Vec::with_capacity(7);
    push_hex_colour(&mut out, c);
    String::from_utf8(out).expect("ASCII")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fixed(v: f64, d: u32) -> String {
        let mut out = Vec::new();
        push_fixed(&mut out, v, d);
        String::from_utf8(out).unwrap()
    }

    #[test]
    fn fixed_point_matches_rust_formatting_trimmed() {
        for &v in &[
            0.0, -0.0, 1.5, -12.345678, 100.0, 0.000004, -0.000006, 79.99999, 1e-9,
        ] {
            let want = format!("{v:.5}");
            let want = want.trim_end_matches('0').trim_end_matches('.');
            let want = if want == "-0" || want.is_empty() {
                "0"
            } else {
                want
            };
            assert_eq!(fixed(v, 5), want, "{v}");
        }
        assert_eq!(fixed(f64::NAN, 5), "0");
    }

    #[test]
    fn integers_and_colours() {
        let mut out = Vec::new();
        push_u32(&mut out, 0);
        out.push(b' ');
        push_u32(&mut out, u32::MAX);
        out.push(b' ');
        push_hex_colour(&mut out, [0, 171, 255]);
        assert_eq!(String::from_utf8(out).unwrap(), "0 4294967295 #00ABFF");
    }
}
