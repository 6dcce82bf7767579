//! The per-triangle paint strings PrusaSlicer (`slic3rpe:mmu_segmentation`)
//! and Bambu Studio / OrcaSlicer (`paint_color`) read: their triangle
//! selector's subdivision tree as hex nibbles, last nibble first. An unsplit
//! triangle is one leaf: the low two bits 0 (no split), the state above
//! them; states from 3 on escape with `0b1100` and continue in following
//! nibbles (15 per `F`). The state is the 1-based extruder (filament).

/// The paint string of an unsplit triangle printed with `extruder`
/// (1-based): "4", "8", "0C", "1C", … "DC" (16), "EC", "0FC", ….
pub fn encode(extruder: u32) -> String {
    assert!(extruder > 0, "extruder numbers start at 1");
    let mut nibbles: Vec<u8> = Vec::with_capacity(4);
    if extruder < 3 {
        nibbles.push((extruder as u8) << 2);
    } else {
        nibbles.push(0b1100);
        let mut rest = extruder - 3;
        while rest >= 15 {
            nibbles.push(0xF);
            rest -= 15;
        }
        nibbles.push(rest as u8);
    }
    nibbles
        .iter()
        .rev()
        .map(|&n| {
            char::from_digit(n as u32, 16)
                .expect("nibble")
                .to_ascii_uppercase()
        })
        .collect()
}

/// The extruder of an unsplit triangle's paint string; `None` for a string
/// that is not one (split triangles, bad hex, empty).
pub fn decode(code: &str) -> Option<u32> {
    let nibbles: Vec<u32> = code
        .chars()
        .rev()
        .map(|c| c.to_digit(16))
        .collect::<Option<_>>()?;
    let (&first, rest) = nibbles.split_first()?;
    if first & 0b11 != 0 {
        return None; // split
    }
    let state = first >> 2;
    if state < 3 {
        return (rest.is_empty() && state > 0).then_some(state);
    }
    let mut extruder = 3;
    for (i, &n) in rest.iter().enumerate() {
        if n == 0xF {
            extruder += 15;
        } else {
            return (i + 1 == rest.len()).then_some(extruder + n);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_for_every_filament_count_slicers_take() {
        for e in 1..=64 {
            assert_eq!(decode(&encode(e)), Some(e), "{}", encode(e));
        }
        assert_eq!(decode(""), None);
        assert_eq!(decode("5"), None); // a split triangle
        assert_eq!(decode("C"), None); // escape without its state
    }
}
