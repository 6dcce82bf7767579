//! Test support for the colour outputs: a closed mesh of a real shell
//! surface whose vertices carry (sheet, s, θ) — built here on a plain grid,
//! independent of the mesher — and a 3MF reader of its own (zip +
//! quick-xml), independent of the writer.
#![allow(dead_code)]

pub mod read3mf;

use glam::DVec3;
use shellprint::mesh::{Mesh, Sheet, VertexParam};
use shellprint::shell::surface::Surface;

/// A closed, consistently oriented tube over `rows` × `around` samples of
/// `surface` (θ over its range), closed by a straight chord of `chord`
/// points when the aperture is open, and by a fan at each end.
pub fn grid_solid(surface: &dyn Surface, rows: usize, around: usize, chord: usize) -> Mesh {
    let (s0, s1) = surface.s_range();
    let (t0, t1) = surface.theta_range();
    let closed = surface.s_closed();
    let mut loop_params: Vec<(Sheet, f64)> = Vec::new();
    for i in 0..around {
        let f = if closed {
            i as f64 / around as f64
        } else {
            i as f64 / (around - 1) as f64
        };
        loop_params.push((Sheet::Outer, s0 + f * (s1 - s0)));
    }
    if !closed {
        // λ from the aperture's s-end (0) to its s-start (1).
        for j in 1..=chord {
            loop_params.push((Sheet::OuterChord, j as f64 / (chord + 1) as f64));
        }
    }
    let m = loop_params.len();
    let mut positions = Vec::new();
    let mut params = Vec::new();
    for r in 0..rows {
        let theta = t0 + (t1 - t0) * r as f64 / (rows - 1) as f64;
        let (a, b) = (surface.point(s1, theta), surface.point(s0, theta));
        for &(sheet, x) in &loop_params {
            let p = match sheet {
                Sheet::OuterChord => a + (b - a) * x,
                _ => surface.point(x, theta),
            };
            positions.push(p);
            params.push(VertexParam { sheet, s: x, theta });
        }
    }
    let mut triangles = Vec::new();
    let at = |r: usize, i: usize| (r * m + i % m) as u32;
    for r in 0..rows - 1 {
        for i in 0..m {
            triangles.push([at(r, i), at(r, i + 1), at(r + 1, i + 1)]);
            triangles.push([at(r, i), at(r + 1, i + 1), at(r + 1, i)]);
        }
    }
    for (r, sheet) in [(0, Sheet::ApexCap), (rows - 1, Sheet::InnerCap)] {
        let centre = (0..m).map(|i| positions[r * m + i]).sum::<DVec3>() / m as f64;
        let c = positions.len() as u32;
        positions.push(centre);
        params.push(VertexParam {
            sheet,
            s: 0.5 * (s0 + s1),
            theta: params[r * m].theta,
        });
        for i in 0..m {
            if r == 0 {
                triangles.push([c, at(r, i + 1), at(r, i)]);
            } else {
                triangles.push([c, at(r, i), at(r, i + 1)]);
            }
        }
    }
    let mut mesh = Mesh::new(positions, triangles);
    mesh.attributes.params = Some(params);
    if mesh.signed_volume() < 0.0 {
        mesh.flip();
    }
    mesh
}

/// Colour distance: the largest channel difference.
pub fn channel_diff(a: [u8; 3], b: [u8; 3]) -> u8 {
    (0..3).map(|c| a[c].abs_diff(b[c])).max().unwrap_or(0)
}
