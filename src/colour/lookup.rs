//! Each vertex's place in the pattern, from its sheet and (s, θ) alone — no
//! grid is assumed, so meshes changed after meshing (fused whorls, whose new
//! vertices carry interpolated parameters) colour the same way.
//!
//! Which part of the pattern each sheet shows:
//! - outer wall, apex and lip caps, derived vertices: the pattern at (s, θ);
//! - the middle of an inner round join: the pattern at its corner's (s, θ);
//! - inner wall and cavity cap: the pattern at the same (s, θ), i.e. at the
//!   nearest point of the outer wall (the wall is offset along the normal),
//!   as in a shell whose pigment shows through at the lip;
//! - the chords closing an open aperture, (λ, θ): the aperture's row of
//!   pattern run back from its s-end (λ = 0) to its s-start (λ = 1), so the
//!   chord meets the outer wall's colour at both ends without a seam.

use super::texture::PatternTexture;
use crate::mesh::{Sheet, VertexParam};
use crate::pattern::SurfacePattern;

/// Pattern coordinates (u ∈ [0, 1], fractional row) of a vertex.
pub fn pattern_coords(pattern: &SurfacePattern, p: VertexParam) -> (f64, f64) {
    let s = match p.sheet {
        Sheet::OuterChord | Sheet::InnerChord => {
            let (s0, s1) = pattern.s_range();
            s1 + p.s.clamp(0.0, 1.0) * (s0 - s1)
        }
        Sheet::Outer
        | Sheet::Inner
        | Sheet::InnerJoint
        | Sheet::ApexCap
        | Sheet::ApexDome
        | Sheet::InnerCap
        | Sheet::LipCap
        | Sheet::LipDome
        | Sheet::LipBead
        | Sheet::Cut
        | Sheet::Derived => p.s,
    };
    pattern.coords(s, p.theta)
}

/// Texture coordinates of every vertex (3MF convention, u in [0, 1]).
pub fn vertex_uvs(
    pattern: &SurfacePattern,
    texture: &PatternTexture,
    params: &[VertexParam],
) -> Vec<[f64; 2]> {
    use rayon::prelude::*;
    params
        .par_iter()
        .map(|&p| {
            let (u, row) = pattern_coords(pattern, p);
            texture.uv(u, row)
        })
        .collect()
}

/// Per-corner texture coordinates: each triangle's corners take their
/// vertices' coordinates, and where u wraps (closed aperture) a corner's u
/// is moved by whole turns to within half a turn of the first corner's, so
/// the triangle across the seam spans a sliver of texture, not all of it.
/// The centre of a cap is a point where every s meets, so its u is no
/// single value: in each of its triangles it takes the mean u of the other
/// two corners (its v stays), and the fan shows the rim's pattern.
pub fn corner_uvs(
    triangles: &[[u32; 3]],
    uv: &[[f64; 2]],
    params: &[VertexParam],
    wrap_u: bool,
) -> Vec<[f32; 2]> {
    use rayon::prelude::*;
    let is_centre = |v: u32| {
        matches!(
            params[v as usize].sheet,
            Sheet::ApexCap | Sheet::InnerCap | Sheet::LipCap | Sheet::Cut
        )
    };
    triangles
        .par_iter()
        .flat_map_iter(|t| {
            let mut c = t.map(|v| uv[v as usize]);
            let rim: Vec<usize> = (0..3).filter(|&k| !is_centre(t[k])).collect();
            if wrap_u && let Some(&first) = rim.first() {
                let u0 = c[first][0];
                for corner in &mut c {
                    corner[0] += (u0 - corner[0]).round();
                }
            }
            if rim.len() < 3 && !rim.is_empty() {
                let mean = rim.iter().map(|&k| c[k][0]).sum::<f64>() / rim.len() as f64;
                for k in (0..3).filter(|k| !rim.contains(k)) {
                    c[k][0] = mean;
                }
            }
            c.map(|[u, v]| [u as f32, v as f32])
        })
        .collect()
}
