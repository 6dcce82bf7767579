//! Beads on thin tips: small balls united with a solid where its walls
//! read thinner than a profile's minimum at a tip or an acute edge.
//!
//! Where the growth direction crosses the lip's plane at a grazing angle
//! (near the coiling axis, at the anterior end of conus, terebra, oliva and
//! turritella) the lip meets the outer wall at a wedge of 20–50°, and a
//! wedge is thinner than any wall within a wall's width of its edge: the
//! check read 0.07 mm at conus's anterior tip on fdm-pla-0.4. The lip's
//! bead and dome (`lip`, `lip_dome`) round what they can, but the lean
//! they may take is bounded (a steeper one crossed the next piece), and a
//! plane cut under the tip leaves the same wedge along the cut's rim.
//!
//! So where the check finds such a spot, a ball one minimum wall in radius
//! is set three quarters of a wall inside the surface at each thin vertex
//! (along its area-weighted normal, the one the check of the written file
//! uses) and united with the solid by the same boolean as the fusion. Set
//! that deep, a ball stands a quarter wall proud of a flat face and covers
//! a wedge to where it is a wall thick; its own surface reads its diameter.
//! New vertices carry the (s, θ) of the thin vertex their ball was set at,
//! [`Sheet::Derived`], so colour is looked up there; the slicer keeps them
//! where the mesh has them.

use crate::error::{Error, Result};
use crate::mesh::fuse;
use crate::mesh::{Mesh, Sheet, VertexParam};
use glam::DVec3;
use std::collections::HashMap;
use std::f64::consts::{PI, TAU};

/// A ball's size and where it is set, in minimum walls.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BeadShape {
    pub radius_walls: f64,
    /// How deep its centre is set under the thin vertex.
    pub depth_walls: f64,
}

/// The shapes a round of balls tries in turn, until one leaves less thin
/// area. The first blunts most tips. Where a round of it leaves a thin
/// rim where it meets a wedge further on, the next, larger and set
/// deeper, reaches over it (lyria on fdm-pla-0.4: five rounds took 46.5
/// mm² down to 0.02, and the sixth ball of the first shape left 0.09);
/// where that does not either, a small one set shallow fills the last
/// notch (oxystele on fdm-pla-0.4: 0.02 mm², 0.18 mm thin, after three
/// rounds of the first); where none of those does, one between the first
/// two covers a last spot whose ball of the first shape left a new notch
/// beside it and whose larger one a wider rim (natalina on hp-mjf-color:
/// 0.017 mm², 0.30 mm thin, after three rounds; 0 after one such ball).
pub const BEAD_SHAPES: [BeadShape; 4] = [
    BeadShape {
        radius_walls: 1.0,
        depth_walls: 0.75,
    },
    BeadShape {
        radius_walls: 1.5,
        depth_walls: 1.0,
    },
    BeadShape {
        radius_walls: 0.6,
        depth_walls: 0.4,
    },
    BeadShape {
        radius_walls: 1.25,
        depth_walls: 1.0,
    },
];
/// At most this many balls per solid: more thin spots than that are walls
/// too thin, not tips, and the wall is what must change.
pub const MAX_BEADS: usize = 400;
/// Balls may add at most this share to the solid's volume: past it they
/// reshape the shell rather than blunt its tips (strings of balls 6 mm
/// across along the lip and spire of terebra, conus and conch on
/// sandstone-cjp added 16 %, 12 % and 22 %; blunted tips add 0.1–0.2 % on
/// fdm-pla-0.4, 0.6–1.3 % on sandstone-cjp and resin-msla).
pub const MAX_ADDED_VOLUME_SHARE: f64 = 0.02;
/// A thin vertex whose ball would lie within this share of a radius of one
/// already placed gets none (the one placed covers it).
const MERGE_OF_RADIUS: f64 = 0.5;
/// Points around a ball's equator: enough that the facets lie within the
/// chord tolerance, within these bounds.
const MIN_SEGMENTS: usize = 12;
const MAX_SEGMENTS: usize = 32;
/// The parameters of a ball set on a mesh without any.
const DERIVED_AT_ORIGIN: VertexParam = VertexParam {
    sheet: Sheet::Derived,
    s: 0.0,
    theta: 0.0,
};

/// One ball: centre (in the mesh's coordinates), radius, and the
/// parameters its vertices carry.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bead {
    pub centre: DVec3,
    pub radius_mm: f64,
    pub param: VertexParam,
}

/// The balls for the vertices flagged `thin` of `mesh` (`normals` its
/// area-weighted ones; each ball carries its vertex's parameters, if the
/// mesh has them) of `shape` for a profile's minimum wall; `None` when
/// there would be more than [`MAX_BEADS`].
pub fn place_beads(
    mesh: &Mesh,
    thin: &[bool],
    normals: &[DVec3],
    min_wall_mm: f64,
    shape: BeadShape,
) -> Option<Vec<Bead>> {
    let radius = shape.radius_walls * min_wall_mm;
    let depth = shape.depth_walls * min_wall_mm;
    let merge = MERGE_OF_RADIUS * radius;
    let params = mesh.attributes.params.as_deref();
    let cell = |p: DVec3| (p / merge).floor().as_ivec3().to_array();
    let mut grid: HashMap<[i32; 3], Vec<usize>> = HashMap::new();
    let mut beads: Vec<Bead> = Vec::new();
    for (v, _) in thin.iter().enumerate().filter(|(_, t)| **t) {
        let n = normals.get(v).copied().unwrap_or(DVec3::ZERO);
        if n == DVec3::ZERO {
            continue;
        }
        let centre = mesh.positions[v] - depth * n;
        let c = cell(centre);
        let near = (-1..=1).any(|dx| {
            (-1..=1).any(|dy| {
                (-1..=1).any(|dz| {
                    grid.get(&[c[0] + dx, c[1] + dy, c[2] + dz])
                        .is_some_and(|ks| {
                            ks.iter().any(|&k| beads[k].centre.distance(centre) < merge)
                        })
                })
            })
        });
        if near {
            continue;
        }
        if beads.len() == MAX_BEADS {
            return None;
        }
        let param = params
            .and_then(|p| p.get(v))
            .map_or(DERIVED_AT_ORIGIN, |p| VertexParam {
                sheet: Sheet::Derived,
                ..*p
            });
        grid.entry(c).or_default().push(beads.len());
        beads.push(Bead {
            centre,
            radius_mm: radius,
            param,
        });
    }
    Some(beads)
}

/// `mesh` (closed, outward, with parameters and normals) united with
/// `beads`, each a ball faceted within `chord_tol_mm`: the beads first
/// (small), then the whole with the solid, so the solid goes through one
/// boolean, which collapses edges shorter than `merge_rel` of the solid's
/// size ([`fuse::MERGE_REL`] by default).
pub fn unite_beads(mesh: &Mesh, beads: &[Bead], chord_tol_mm: f64, merge_rel: f64) -> Result<Mesh> {
    if beads.is_empty() {
        return Ok(mesh.clone());
    }
    let balls: Vec<Mesh> = beads.iter().map(|b| ball(b, chord_tol_mm)).collect();
    let balls = fuse::unite_pieces(&balls, merge_rel)?;
    let solid = mesh.sub_mesh(mesh.triangles.clone());
    let mut united = fuse::unite_pieces(&[solid, balls], merge_rel)?;
    united = united.sub_mesh(united.triangles.clone());
    if united.triangles.is_empty() {
        return Err(Error::Geometry("beads: the union is empty".into()));
    }
    Ok(united)
}

/// Points around the equator of a ball of `radius` whose facets lie within
/// `chord_tol_mm` of it: an edge of angle α lies within r·(1 − cos(α/2)),
/// and a facet's farthest point, half its diagonal from its corners,
/// within r·(1 − cos(α/√2)).
fn segments(radius: f64, chord_tol_mm: f64) -> usize {
    let c = (1.0 - chord_tol_mm / radius).clamp(-1.0, 1.0).acos();
    let n = if c > 0.0 {
        (PI * std::f64::consts::SQRT_2 / c).ceil()
    } else {
        f64::INFINITY
    };
    (n as usize).clamp(MIN_SEGMENTS, MAX_SEGMENTS)
}

/// A latitude–longitude ball, outward, with its radial normals and the
/// bead's parameters on every vertex.
fn ball(b: &Bead, chord_tol_mm: f64) -> Mesh {
    let around = segments(b.radius_mm, chord_tol_mm);
    let rings = around / 2;
    let mut dirs = vec![DVec3::Z];
    for i in 1..rings {
        let polar = PI * i as f64 / rings as f64;
        for j in 0..around {
            let az = TAU * j as f64 / around as f64;
            dirs.push(DVec3::new(
                polar.sin() * az.cos(),
                polar.sin() * az.sin(),
                polar.cos(),
            ));
        }
    }
    dirs.push(-DVec3::Z);
    let south = (dirs.len() - 1) as u32;
    let at = |i: usize, j: usize| (1 + (i - 1) * around + j % around) as u32;
    let mut triangles = Vec::with_capacity(2 * around * rings);
    for j in 0..around {
        triangles.push([0, at(1, j), at(1, j + 1)]);
        triangles.push([south, at(rings - 1, j + 1), at(rings - 1, j)]);
    }
    for i in 1..rings - 1 {
        for j in 0..around {
            let (a, b, c, d) = (at(i, j), at(i, j + 1), at(i + 1, j), at(i + 1, j + 1));
            triangles.push([a, c, d]);
            triangles.push([a, d, b]);
        }
    }
    let positions = dirs.iter().map(|&d| b.centre + b.radius_mm * d).collect();
    let mut mesh = Mesh::new(positions, triangles);
    mesh.attributes.params = Some(vec![b.param; dirs.len()]);
    mesh.attributes.normals = Some(dirs);
    mesh
}

#[cfg(test)]
mod tests {
    use super::*;

    fn bead(centre: DVec3) -> Bead {
        Bead {
            centre,
            radius_mm: 1.0,
            param: DERIVED_AT_ORIGIN,
        }
    }

    /// A ball is a closed, outward sphere within the chord tolerance: every
    /// vertex on it, every facet's centre no deeper than the tolerance,
    /// and its volume between the inscribed and the true ball's.
    #[test]
    fn a_ball_is_a_closed_sphere_within_the_tolerance() {
        let tol = 0.01;
        let m = ball(&bead(DVec3::new(1.0, 2.0, 3.0)), tol);
        assert!(m.topology().is_closed_oriented());
        for p in &m.positions {
            assert!((p.distance(DVec3::new(1.0, 2.0, 3.0)) - 1.0).abs() < 1e-12);
        }
        for t in 0..m.triangles.len() {
            let [a, b, c] = m.triangle(t);
            let mid = (a + b + c) / 3.0;
            assert!(1.0 - mid.distance(DVec3::new(1.0, 2.0, 3.0)) < tol);
        }
        let v = m.signed_volume();
        let ball = 4.0 / 3.0 * PI;
        assert!(v < ball && v > ball * (1.0 - 3.0 * tol), "{v}");
    }

    /// Thin vertices closer together than half a radius share one ball;
    /// more balls than [`MAX_BEADS`] are refused.
    #[test]
    fn near_thin_vertices_share_a_ball_and_the_count_is_bounded() {
        let positions: Vec<DVec3> = (0..10)
            .map(|k| DVec3::new(0.1 * k as f64, 0.0, 0.0))
            .collect();
        let mesh = Mesh::new(positions, vec![]);
        let normals = vec![DVec3::Z; 10];
        let beads = place_beads(&mesh, &[true; 10], &normals, 1.0, BEAD_SHAPES[0]).unwrap();
        // 0.9 mm of vertices, a ball per half a radius (0.5 mm): two.
        assert_eq!(beads.len(), 2, "{beads:?}");
        assert!((beads[0].centre - DVec3::new(0.0, 0.0, -0.75)).length() < 1e-12);
        let far: Vec<DVec3> = (0..MAX_BEADS + 1)
            .map(|k| DVec3::new(k as f64, 0.0, 0.0))
            .collect();
        let mesh = Mesh::new(far, vec![]);
        let n = vec![DVec3::Z; MAX_BEADS + 1];
        assert!(place_beads(&mesh, &vec![true; MAX_BEADS + 1], &n, 1.0, BEAD_SHAPES[0]).is_none());
    }
}
