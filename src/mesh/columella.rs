//! The columella filled: a solid core about the coiling axis, united with
//! the pieces of a fused shell.
//!
//! Tubes that do not reach the axis leave, once united, a helical channel
//! between successive whorls on the axis side (the V-shaped voids of an
//! axial section of terebra, the slit of oliva), whose tips come within
//! hundredths of a millimetre of the suture grooves. A real shell's
//! columella is solid there. The core fills those channels: from the axis
//! outward, along rays in horizontal planes, it reaches over every void
//! into the middle of the last stretch of solid before the ray meets the
//! cavity or leaves the shell, so its own surface lies inside the wall and
//! the union keeps the shell's surfaces untouched wherever there was no
//! void.
//!
//! It is built only when the axis itself is enclosed (solid above and
//! below it on the axis) over at least half the shell's height, and then
//! at every height where the rays all round meet solid before the cavity
//! (a ray that reaches the cavity through the aperture fills nothing
//! there, and that height is left out): an open umbilicus (nautilus, argonauta, whose axis
//! meets the shell only across the first whorls) is part of the shape and
//! stays open.

use crate::mesh::bvh::Bvh;
use crate::mesh::{Mesh, Sheet, VertexParam};
use glam::DVec3;
use rayon::prelude::*;
use std::f64::consts::TAU;

/// Rays around the axis per height.
const RAYS_AROUND: usize = 96;
/// At most this many heights (long shells get coarser steps).
const MAX_LEVELS: usize = 1200;
/// Heights per wall thickness.
const LEVELS_PER_WALL: f64 = 2.0;
/// Fewest heights a core spans (shorter runs are left out).
const MIN_RUN_LEVELS: usize = 3;
/// How far the core's top ring reaches above the last height sampled, in
/// steps: most of the way to the first height not filled. Ending at the
/// last height sampled, turritella's core left a slit 6 µm high under its
/// first whorl, whose roof read 0.44 mm (resin-msla; 0.70 mm on
/// hp-mjf-color). Not to the middle, where it could meet the shell's top
/// face exactly; and not at the bottom: there the last whorl's cavity lies
/// near, and turritella's core lowered 0.4 of a step came out of its wall
/// (0.00 mm).
const TOP_REACH_STEPS: f64 = 0.4;
/// The core never shrinks to the axis itself (its side would fold there).
const MIN_RADIUS_MM: f64 = 0.05;
/// The least share of the shell's height the enclosed axis must span for
/// a core to be built.
const MIN_AXIS_SHARE: f64 = 0.5;
/// Vertical rays about the axis that judge whether it is enclosed.
const AXIS_RAYS: usize = 8;
/// How far off the axis its rays start.
const AXIS_OFFSET_MM: f64 = 1e-3;

/// What filling the columella found.
pub(crate) enum Columella {
    /// Closed cores about the z axis, one per run of heights where the axis
    /// is enclosed.
    Filled(Vec<Core>),
    /// The axis runs inside the shell for less than half its height: an
    /// umbilicus, left open.
    Umbilicus,
    /// The axis is enclosed, but no ray from it found solid all around at
    /// three or more heights running.
    NothingToFill,
}

/// The columella's cores for `mesh`, the outward solid (its pieces may
/// overlap: inside is a positive winding number), over its `bvh`.
pub(crate) fn cores(mesh: &Mesh, bvh: &Bvh, thickness_mm: f64) -> Columella {
    let Some(params) = mesh.attributes.params.as_deref() else {
        return Columella::NothingToFill;
    };
    let (lo, hi) = bounds_z(mesh);
    if hi <= lo {
        return Columella::NothingToFill;
    }
    // A planispiral shell's axis is enclosed only across its first whorls
    // (nautilus, argonauta): rays in its coiling plane would run through
    // the gaps between whorls that open into the umbilicus. The core is for
    // shells whose axis runs inside them for most of their height. Once
    // built, it reaches every height where the rays all round meet solid
    // (beyond the enclosed axis too: the open pit about the axis of a cut
    // spire, oliva's last millimetre of spire, where channels between the
    // first whorls had roofs 0.4–0.8 mm thick).
    let enclosed = axis_span(mesh, bvh, lo, thickness_mm)
        .is_some_and(|(a, b)| b - a >= MIN_AXIS_SHARE * (hi - lo));
    if !enclosed {
        return Columella::Umbilicus;
    }
    let levels =
        (((hi - lo) / thickness_mm * LEVELS_PER_WALL).ceil() as usize).clamp(4, MAX_LEVELS);
    let dz = (hi - lo) / levels as f64;
    // Heights strictly inside the shell, half a step from either end.
    let z_of = |i: usize| lo + dz * (i as f64 + 0.5);
    let cavity = |t: u32| {
        mesh.triangles[t as usize]
            .iter()
            .any(|&v| params[v as usize].sheet.bounds_cavity())
    };
    let reach: Vec<Option<Vec<(f64, VertexParam)>>> = (0..levels)
        .into_par_iter()
        .map(|i| {
            let z = z_of(i);
            (0..RAYS_AROUND)
                .map(|j| {
                    let phi = TAU * j as f64 / RAYS_AROUND as f64;
                    let dir = DVec3::new(phi.cos(), phi.sin(), 0.0);
                    fill_reach(mesh, bvh, axis_point(z), dir, &cavity)
                        .map(|(r, t)| (r, params[mesh.triangles[t as usize][0] as usize]))
                })
                .collect()
        })
        .collect();
    let mut out = Vec::new();
    let mut i = 0;
    while i < levels {
        if reach[i].is_none() {
            i += 1;
            continue;
        }
        let start = i;
        while i < levels && reach[i].is_some() {
            i += 1;
        }
        if i - start >= MIN_RUN_LEVELS {
            let rings: Vec<&Vec<(f64, VertexParam)>> = reach[start..i]
                .iter()
                .map(|r| r.as_ref().expect("in run"))
                .collect();
            out.push(build_core(&rings, z_of(start), dz));
        }
    }
    if out.is_empty() {
        Columella::NothingToFill
    } else {
        Columella::Filled(out)
    }
}

/// One core, and the heights it spans (model z).
pub(crate) struct Core {
    pub mesh: Mesh,
    pub z_range: (f64, f64),
}

/// The point of the axis at height z, a micrometre off it: rays along or
/// from the exact axis run through the vertices and edges that lie on it
/// (the apex, caps' centres), where a hit may be counted twice or not at
/// all.
fn axis_point(z: f64) -> DVec3 {
    DVec3::new(AXIS_OFFSET_MM, 0.618 * AXIS_OFFSET_MM, z)
}

/// The lowest and highest z of the vertices the triangles use (a mesh cut
/// for fusion also holds its cuts' shifted copies).
fn bounds_z(mesh: &Mesh) -> (f64, f64) {
    mesh.triangles
        .iter()
        .flatten()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            let z = mesh.positions[v as usize].z;
            (a.min(z), b.max(z))
        })
}

/// Hits along a ray, nearest first, each with +1 where the ray leaves a
/// solid and −1 where it enters one.
fn signed_hits(mesh: &Mesh, bvh: &Bvh, origin: DVec3, dir: DVec3) -> Vec<(f64, i32, u32)> {
    let mut hits = Vec::new();
    bvh.for_each_hit(origin, dir, |h| {
        let [a, b, c] = mesh.triangles[h.triangle as usize].map(|v| mesh.positions[v as usize]);
        let d = (b - a).cross(c - a).dot(dir);
        if d != 0.0 {
            hits.push((h.t, if d > 0.0 { 1 } else { -1 }, h.triangle));
        }
    });
    hits.sort_by(|a, b| a.0.total_cmp(&b.0));
    hits
}

/// Where the axis is enclosed: the heights between the lowest point where
/// solid lies within `radius` of the axis and the highest (vertical rays on
/// the axis and on a circle of that radius about it, from below `lo`). A hole along the
/// axis narrower than that (tubes that come close to the axis but do not
/// cross it) counts as enclosed; a wider, open umbilicus does not.
fn axis_span(mesh: &Mesh, bvh: &Bvh, lo: f64, radius: f64) -> Option<(f64, f64)> {
    let z0 = lo - 1.0;
    let mut span: Option<(f64, f64)> = None;
    let around = (0..AXIS_RAYS).map(|k| {
        let phi = TAU * k as f64 / AXIS_RAYS as f64;
        DVec3::new(radius * phi.cos(), radius * phi.sin(), 0.0)
    });
    for offset in std::iter::once(DVec3::ZERO).chain(around) {
        let origin = axis_point(z0) + offset;
        let mut w = 0;
        for (t, sign, _) in signed_hits(mesh, bvh, origin, DVec3::Z) {
            let before = w;
            w -= sign;
            if (before > 0) != (w > 0) {
                let z = z0 + t;
                span = Some(span.map_or((z, z), |(a, b)| (a.min(z), b.max(z))));
            }
        }
    }
    span.filter(|(a, b)| b > a)
}

/// How far the core reaches along one ray from the axis: the middle of the
/// last stretch of solid before the ray first meets the cavity or leaves
/// the shell for good, and the triangle it meets there. `None` when the
/// ray meets no solid.
fn fill_reach(
    mesh: &Mesh,
    bvh: &Bvh,
    origin: DVec3,
    dir: DVec3,
    cavity: &impl Fn(u32) -> bool,
) -> Option<(f64, u32)> {
    let hits = signed_hits(mesh, bvh, origin, dir);
    // Winding number beyond each hit (outside at the far end).
    let total: i32 = hits.iter().map(|h| h.1).sum();
    let mut w = total; // winding at the origin
    let mut solid_from = if w > 0 { Some(0.0) } else { None };
    let mut last_solid: Option<(f64, f64, u32)> = None;
    for &(t, sign, tri) in &hits {
        let before = w;
        w -= sign;
        if before <= 0 && w > 0 {
            // Into the solid from the cavity: the ray came through the
            // aperture (or started in the cavity); what lies beyond is the
            // far side of the body whorl, not the columella.
            if cavity(tri) {
                break;
            }
            solid_from = Some(t);
        } else if before > 0 && w <= 0 {
            let a = solid_from.take().unwrap_or(0.0);
            last_solid = Some((a, t, tri));
            if cavity(tri) {
                break;
            }
        }
    }
    last_solid.map(|(a, b, tri)| (0.5 * (a + b), tri))
}

/// The closed core through rings of reach (ring k at height z0 + k·dz):
/// each radius the smallest of its neighbours', so the side stays within
/// the solid between rays, and a fan at each end; the top ring lies
/// [`TOP_REACH_STEPS`] of a step above the last height sampled.
fn build_core(rings: &[&Vec<(f64, VertexParam)>], z0: f64, dz: f64) -> Core {
    let (nz, na) = (rings.len(), RAYS_AROUND);
    let z_of = |k: usize| {
        let end = if k + 1 == nz { TOP_REACH_STEPS } else { 0.0 };
        z0 + dz * (k as f64 + end)
    };
    let radius = |k: usize, j: usize| {
        let mut r = f64::INFINITY;
        for dk in [-1i64, 0, 1] {
            let kk = k as i64 + dk;
            if kk < 0 || kk >= nz as i64 {
                continue;
            }
            for dj in [na - 1, 0, 1] {
                r = r.min(rings[kk as usize][(j + dj) % na].0);
            }
        }
        r.max(MIN_RADIUS_MM)
    };
    let mut positions = Vec::with_capacity(nz * na + 2);
    let mut params = Vec::with_capacity(nz * na + 2);
    for (k, ring) in rings.iter().enumerate() {
        let z = z_of(k);
        for (j, &(_, param)) in ring.iter().enumerate() {
            let phi = TAU * j as f64 / na as f64;
            let r = radius(k, j);
            positions.push(DVec3::new(r * phi.cos(), r * phi.sin(), z));
            params.push(VertexParam {
                sheet: Sheet::Derived,
                ..param
            });
        }
    }
    let bottom = positions.len() as u32;
    positions.push(DVec3::new(0.0, 0.0, z0));
    params.push(VertexParam {
        sheet: Sheet::Derived,
        ..rings[0][0].1
    });
    let top = positions.len() as u32;
    let z1 = z_of(nz - 1);
    positions.push(DVec3::new(0.0, 0.0, z1));
    params.push(VertexParam {
        sheet: Sheet::Derived,
        ..rings[nz - 1][0].1
    });
    let v = |k: usize, j: usize| (k * na + j % na) as u32;
    let mut triangles = Vec::with_capacity(2 * nz * na);
    for k in 0..nz - 1 {
        for j in 0..na {
            // Counter-clockwise seen from outside: φ grows, then z.
            triangles.push([v(k, j), v(k, j + 1), v(k + 1, j + 1)]);
            triangles.push([v(k, j), v(k + 1, j + 1), v(k + 1, j)]);
        }
    }
    for j in 0..na {
        triangles.push([bottom, v(0, j + 1), v(0, j)]);
        triangles.push([top, v(nz - 1, j), v(nz - 1, j + 1)]);
    }
    let mut mesh = Mesh::new(positions, triangles);
    mesh.attributes.normals = Some(vec![DVec3::ZERO; mesh.positions.len()]);
    mesh.attributes.params = Some(params);
    Core {
        mesh,
        z_range: (z0, z1),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sealed hollow cylinder (outer radius 5, hole radius 2, z 0..10,
    /// solid plugs 0..2 and 8..10): the core spans the enclosed stretch,
    /// fills the hole and reaches into the middle of the wall (3.5 mm from
    /// the axis, 2.5 in the plugs), never beyond the tube.
    #[test]
    fn core_of_a_hollow_tube_is_closed_outward_and_fills_the_hole() {
        let mesh = plugged_tube(5.0, 2.0, 10.0, 2.0);
        let Columella::Filled(cores) = cores(&mesh, &Bvh::build(&mesh), 1.0) else {
            panic!("no core in a sealed hollow");
        };
        assert_eq!(cores.len(), 1);
        let core = &cores[0].mesh;
        let topo = core.topology();
        assert_eq!(topo.boundary_edges, 0);
        assert_eq!(topo.nonmanifold_edges, 0);
        assert!(core.signed_volume() > 0.0);
        let radius = |p: &DVec3| p.truncate().length();
        let rmax = core.positions.iter().map(radius).fold(0.0, f64::max);
        assert!(rmax < 5.0 && rmax > 2.0, "{rmax}");
        // Away from the plugs (and the neighbours' minimum across them),
        // the side stands in the middle of the wall: over the hole. The
        // 64-gon's edges lie up to 1 − cos(π/64) = 0.12% inside the circle.
        for p in core.positions.iter().filter(|p| p.z > 3.0 && p.z < 7.0) {
            let r = radius(p);
            if r > 0.0 {
                assert!((3.49..=3.5 + 1e-9).contains(&r), "radius {r} at z {}", p.z);
            }
        }
        let (z0, z1) = cores[0].z_range;
        assert!(z0 > 0.0 && z1 < 10.0 && z1 - z0 > 8.0, "{z0} {z1}");
    }

    /// A ring about the axis (a square section from radius 3 to 5): the
    /// axis never meets it, so nothing is filled.
    #[test]
    fn a_ring_keeps_its_hole() {
        let ring = revolve(&[(3.0, 0.0), (5.0, 0.0), (5.0, 2.0), (3.0, 2.0)], 64);
        assert!(matches!(
            cores(&ring, &Bvh::build(&ring), 1.0),
            Columella::Umbilicus
        ));
    }

    /// A closed solid: the region between radii `hole` and `r` for
    /// `plug` < z < h − `plug`, solid out to `r` at both ends (a sealed
    /// hollow), as a triangulated polygon of revolution.
    fn plugged_tube(r: f64, hole: f64, h: f64, plug: f64) -> Mesh {
        // Profile in (ρ, z), counter-clockwise: the outline of the section
        // right of the axis.
        let profile = [
            (0.0, 0.0),
            (r, 0.0),
            (r, h),
            (0.0, h),
            (0.0, h - plug),
            (hole, h - plug),
            (hole, plug),
            (0.0, plug),
        ];
        revolve(&profile, 64)
    }

    /// The solid swept by a polygon (ρ ≥ 0, vertices on the axis allowed)
    /// about the z axis.
    fn revolve(profile: &[(f64, f64)], n: usize) -> Mesh {
        let mut positions = Vec::new();
        let mut index = Vec::new();
        for &(rho, z) in profile {
            if rho == 0.0 {
                index.push(vec![positions.len() as u32; n]);
                positions.push(DVec3::new(0.0, 0.0, z));
            } else {
                let base = positions.len() as u32;
                index.push((0..n as u32).map(|j| base + j).collect());
                for j in 0..n {
                    let phi = TAU * j as f64 / n as f64;
                    positions.push(DVec3::new(rho * phi.cos(), rho * phi.sin(), z));
                }
            }
        }
        let mut triangles = Vec::new();
        let m = profile.len();
        for a in 0..m {
            let b = (a + 1) % m;
            for j in 0..n {
                let k = (j + 1) % n;
                let (p, q, r2, s) = (index[a][j], index[a][k], index[b][k], index[b][j]);
                for t in [[p, s, r2], [p, r2, q]] {
                    if t[0] != t[1] && t[1] != t[2] && t[0] != t[2] {
                        triangles.push(t);
                    }
                }
            }
        }
        let mut mesh = Mesh::new(positions, triangles);
        if mesh.signed_volume() < 0.0 {
            mesh.flip();
        }
        let params = vec![
            VertexParam {
                sheet: Sheet::Outer,
                s: 0.0,
                theta: 0.0
            };
            mesh.positions.len()
        ];
        mesh.attributes.params = Some(params);
        mesh
    }
}
