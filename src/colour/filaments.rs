//! The pattern quantised to N filaments for multi-material FDM: N colours
//! chosen from the texture by k-means (deterministic: seeded with the most
//! common colour, then farthest-first), and each triangle given the filament
//! nearest to the mean of its vertex colours.

use super::texture::PatternTexture;
use crate::error::{Error, Result};
use rayon::prelude::*;
use std::collections::HashMap;

/// Filament counts accepted: PrusaSlicer and Bambu Studio paint up to 16.
pub const MAX_FILAMENTS: usize = 16;
/// Lloyd iterations at most (the histogram converges in a handful).
const KMEANS_ROUNDS: usize = 64;

/// Perceptual-ish squared distance between sRGB colours ("redmean"
/// weighting), on unrounded channel values.
pub fn colour_distance2(a: [f64; 3], b: [f64; 3]) -> f64 {
    let r = (a[0] + b[0]) / 2.0;
    let d = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    (2.0 + r / 256.0) * d[0] * d[0] + 4.0 * d[1] * d[1] + (2.0 + (255.0 - r) / 256.0) * d[2] * d[2]
}

fn f(c: [u8; 3]) -> [f64; 3] {
    c.map(f64::from)
}

/// Index of the colour in `palette` nearest to `c`.
pub fn nearest(palette: &[[u8; 3]], c: [f64; 3]) -> usize {
    let mut best = (f64::INFINITY, 0);
    for (i, &p) in palette.iter().enumerate() {
        let d = colour_distance2(f(p), c);
        if d < best.0 {
            best = (d, i);
        }
    }
    best.1
}

/// Checks a filament count given by the user.
pub fn validate_count(n: usize) -> Result<()> {
    if (2..=MAX_FILAMENTS).contains(&n) {
        Ok(())
    } else {
        Err(Error::spec(
            "--filaments",
            format!("must be between 2 and {MAX_FILAMENTS}, got {n}"),
        ))
    }
}

/// `n` filament colours for the texture's colours, the most used first
/// (filament 1 is the shell's ground).
pub fn choose_palette(texture: &PatternTexture, n: usize) -> Result<Vec<[u8; 3]>> {
    validate_count(n)?;
    let mut counts: HashMap<[u8; 3], u64> = HashMap::new();
    for px in texture.image.rgb.chunks_exact(3) {
        *counts.entry([px[0], px[1], px[2]]).or_insert(0) += 1;
    }
    let mut hist: Vec<([u8; 3], u64)> = counts.into_iter().collect();
    // Most common first, ties by colour: the same input gives the same palette.
    hist.sort_unstable_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
    if hist.len() <= n {
        return Ok(hist.into_iter().map(|(c, _)| c).collect());
    }
    // Farthest-first seeds, weighted by how common each colour is.
    let mut centres: Vec<[f64; 3]> = vec![hist[0].0.map(f64::from)];
    while centres.len() < n {
        let (mut best, mut pick) = (-1.0, 0);
        for (i, &(c, w)) in hist.iter().enumerate() {
            let d = centres
                .iter()
                .map(|&m| colour_distance2(m, f(c)))
                .fold(f64::INFINITY, f64::min);
            let score = d * (w as f64).sqrt();
            if score > best {
                (best, pick) = (score, i);
            }
        }
        centres.push(hist[pick].0.map(f64::from));
    }
    let mut assign = vec![usize::MAX; hist.len()];
    for _ in 0..KMEANS_ROUNDS {
        let mut changed = false;
        for (a, &(c, _)) in assign.iter_mut().zip(&hist) {
            let mut best = (f64::INFINITY, 0);
            for (k, &m) in centres.iter().enumerate() {
                let d = colour_distance2(m, f(c));
                if d < best.0 {
                    best = (d, k);
                }
            }
            if *a != best.1 {
                *a = best.1;
                changed = true;
            }
        }
        if !changed {
            break;
        }
        let mut sum = vec![([0.0f64; 3], 0u64); n];
        for (&k, &(c, w)) in assign.iter().zip(&hist) {
            for (acc, &ch) in sum[k].0.iter_mut().zip(&c) {
                *acc += ch as f64 * w as f64;
            }
            sum[k].1 += w;
        }
        for (m, (s, w)) in centres.iter_mut().zip(sum) {
            if w > 0 {
                *m = s.map(|x| x / w as f64);
            }
        }
    }
    // Order by how many texels each filament covers.
    let mut cover = vec![0u64; n];
    for (&k, &(_, w)) in assign.iter().zip(&hist) {
        cover[k] += w;
    }
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| cover[b].cmp(&cover[a]).then(a.cmp(&b)));
    Ok(order
        .into_iter()
        .map(|k| centres[k].map(|x| x.round().clamp(0.0, 255.0) as u8))
        .collect())
}

/// Each triangle's filament (0-based): the palette colour nearest to the
/// mean of its vertices' colours.
pub fn assign_triangles(
    triangles: &[[u32; 3]],
    colours: &[[u8; 3]],
    palette: &[[u8; 3]],
) -> Vec<u32> {
    triangles
        .par_iter()
        .map(|t| {
            let mut mean = [0.0; 3];
            for &v in t {
                for (m, &c) in mean.iter_mut().zip(&colours[v as usize]) {
                    *m += c as f64 / 3.0;
                }
            }
            nearest(palette, mean) as u32
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::Image;

    fn texture_of(colours: &[([u8; 3], usize)]) -> PatternTexture {
        let mut rgb = Vec::new();
        for &(c, n) in colours {
            for _ in 0..n {
                rgb.extend_from_slice(&c);
            }
        }
        let width = rgb.len() / 3;
        PatternTexture {
            image: Image {
                width,
                height: 1,
                rgb,
            },
            rows: 1,
            wrap_u: false,
        }
    }

    #[test]
    fn few_colours_are_kept_most_common_first() {
        let t = texture_of(&[([10, 10, 10], 3), ([250, 240, 230], 7)]);
        assert_eq!(
            choose_palette(&t, 4).unwrap(),
            vec![[250, 240, 230], [10, 10, 10]]
        );
    }

    #[test]
    fn clusters_are_found_and_counts_refused() {
        // Two tight clusters of shades: two filaments land one in each.
        let t = texture_of(&[
            ([240, 230, 210], 50),
            ([236, 226, 206], 40),
            ([60, 30, 10], 20),
            ([70, 34, 14], 10),
        ]);
        let p = choose_palette(&t, 2).unwrap();
        assert!(p[0][0] > 200 && p[1][0] < 100, "{p:?}");
        assert!(choose_palette(&t, 1).is_err());
        assert!(choose_palette(&t, 17).is_err());
    }
}
