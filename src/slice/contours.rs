//! Layer contours from a triangle mesh: each triangle is cut by the layer
//! planes it spans (triangles bucketed by layer through a binary search on
//! the sorted plane heights), the cut segments are chained into loops by
//! the mesh edges they share, and each loop keeps the orientation of the
//! surface (material on its left: outer loops counter-clockwise).
//!
//! A vertex exactly on a plane counts as above it, so every triangle the
//! plane touches gives zero or one segment and a loop never branches.

use super::poly::{Contour, MAX_COORD_MM, Point, pt};
use crate::error::{Error, Result};
use crate::mesh::Mesh;
use rayon::prelude::*;
use std::collections::HashMap;

/// What the mesh slicer met on the way.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct MeshSliceStats {
    /// Cut segments over all layers.
    pub segments: usize,
    /// Loops that did not close along shared edges (a mesh with holes)
    /// and were closed by a straight join.
    pub open_chains_closed: usize,
    /// Open chains too short to be a loop, dropped.
    pub chains_dropped: usize,
}

/// An edge by its two vertex ids, smaller first.
fn edge_key(a: u32, b: u32) -> u64 {
    let (lo, hi) = if a < b { (a, b) } else { (b, a) };
    (u64::from(lo) << 32) | u64::from(hi)
}

/// A contour point: where the mesh edge from vertex `a` to `b` (smaller id
/// first) meets the layer plane, at `t` along it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Crossing {
    pub point: Point,
    pub a: u32,
    pub b: u32,
    pub t: f64,
    /// The edge's length, mm.
    pub edge_mm: f64,
}

/// A closed contour with each point's crossing.
pub type CrossingLoop = Vec<Crossing>;

/// Where edge (a, b) meets the plane z = h; computed from the edge's
/// smaller vertex id first, so both triangles of an edge get the same point.
fn cut(mesh: &Mesh, a: u32, b: u32, h: f64) -> Crossing {
    let (a, b) = if a < b { (a, b) } else { (b, a) };
    let (pa, pb) = (mesh.positions[a as usize], mesh.positions[b as usize]);
    let t = (h - pa.z) / (pb.z - pa.z);
    let p = pa + (pb - pa) * t;
    Crossing {
        point: pt(p.x, p.y),
        a,
        b,
        t,
        edge_mm: pa.distance(pb),
    }
}

/// One cut segment: from the edge where the triangle's boundary goes from
/// above the plane to below, to the edge where it comes back up. Seen from
/// above, the solid is then on the segment's left.
struct Segment {
    from_edge: u64,
    to_edge: u64,
    from: Crossing,
    to: Crossing,
}

fn triangle_segment(mesh: &Mesh, tri: [u32; 3], h: f64) -> Option<Segment> {
    let above = tri.map(|v| mesh.positions[v as usize].z >= h);
    if above[0] == above[1] && above[1] == above[2] {
        return None;
    }
    let mut down = None;
    let mut up = None;
    for k in 0..3 {
        let (a, b) = (tri[k], tri[(k + 1) % 3]);
        match (above[k], above[(k + 1) % 3]) {
            (true, false) => down = Some((a, b)),
            (false, true) => up = Some((a, b)),
            _ => {}
        }
    }
    let (d, u) = (down?, up?);
    Some(Segment {
        from_edge: edge_key(d.0, d.1),
        to_edge: edge_key(u.0, u.1),
        from: cut(mesh, d.0, d.1, h),
        to: cut(mesh, u.0, u.1, h),
    })
}

/// Chains segments into loops through their shared edges.
fn chain(segments: Vec<Segment>, stats: &mut MeshSliceStats) -> Vec<CrossingLoop> {
    let mut by_start: HashMap<u64, usize> = HashMap::with_capacity(segments.len());
    for (i, s) in segments.iter().enumerate() {
        by_start.insert(s.from_edge, i);
    }
    let mut has_pred = vec![false; segments.len()];
    for s in &segments {
        if let Some(&j) = by_start.get(&s.to_edge) {
            has_pred[j] = true;
        }
    }
    let mut used = vec![false; segments.len()];
    let mut loops = Vec::new();
    // Open chains first (from segments nobody leads into), then the closed
    // loops that remain.
    let starts: Vec<usize> = (0..segments.len())
        .filter(|&i| !has_pred[i])
        .chain(0..segments.len())
        .collect();
    for start in starts {
        if used[start] {
            continue;
        }
        let mut c = Vec::new();
        let mut i = start;
        let closed = loop {
            used[i] = true;
            c.push(segments[i].from);
            match by_start.get(&segments[i].to_edge) {
                Some(&j) if j == start => break true,
                Some(&j) if !used[j] => i = j,
                _ => {
                    c.push(segments[i].to);
                    break false;
                }
            }
        };
        if c.len() < 3 {
            stats.chains_dropped += 1;
            continue;
        }
        if !closed {
            stats.open_chains_closed += 1;
        }
        loops.push(c);
    }
    loops
}

/// The contours of `mesh` at each plane height `zs` (ascending).
pub fn slice_mesh(mesh: &Mesh, zs: &[f64]) -> Result<(Vec<Vec<Contour>>, MeshSliceStats)> {
    let (layers, stats) = slice_mesh_crossings(mesh, zs)?;
    let points = layers
        .into_par_iter()
        .map(|loops| {
            loops
                .into_iter()
                .map(|l| l.into_iter().map(|c| c.point).collect())
                .collect()
        })
        .collect();
    Ok((points, stats))
}

/// The contours of `mesh` at each plane height `zs` (ascending), each point
/// with the mesh edge it lies on.
pub fn slice_mesh_crossings(
    mesh: &Mesh,
    zs: &[f64],
) -> Result<(Vec<Vec<CrossingLoop>>, MeshSliceStats)> {
    if mesh.triangles.is_empty() {
        return Err(Error::spec("mesh", "the mesh is empty (no triangles)"));
    }
    let n = mesh.positions.len();
    if let Some(t) = mesh
        .triangles
        .iter()
        .position(|t| t.iter().any(|&v| v as usize >= n))
    {
        return Err(Error::spec(
            "mesh",
            format!("triangle {t} refers to a vertex that does not exist"),
        ));
    }
    if let Some(v) = mesh
        .positions
        .iter()
        .position(|p| !p.is_finite() || p.abs().max_element() > MAX_COORD_MM)
    {
        return Err(Error::spec(
            "mesh",
            format!("vertex {v} is not a finite point within ±{MAX_COORD_MM} mm"),
        ));
    }
    // Bucket triangles by the planes they span.
    let mut buckets: Vec<Vec<u32>> = vec![Vec::new(); zs.len()];
    for (t, tri) in mesh.triangles.iter().enumerate() {
        let z = tri.map(|v| mesh.positions[v as usize].z);
        let (lo, hi) = (z[0].min(z[1]).min(z[2]), z[0].max(z[1]).max(z[2]));
        // Planes h with lo < h <= hi cut it: a vertex on h counts as above,
        // so a triangle is cut when its highest vertex is at or above h and
        // its lowest below (as `triangle_segment` decides).
        let first = zs.partition_point(|&h| h <= lo);
        let last = zs.partition_point(|&h| h <= hi);
        for b in &mut buckets[first..last] {
            b.push(t as u32);
        }
    }
    let per_layer: Vec<(Vec<CrossingLoop>, MeshSliceStats)> = buckets
        .into_par_iter()
        .zip(zs.par_iter())
        .map(|(tris, &h)| {
            let segs: Vec<Segment> = tris
                .iter()
                .filter_map(|&t| triangle_segment(mesh, mesh.triangles[t as usize], h))
                .collect();
            let mut st = MeshSliceStats {
                segments: segs.len(),
                ..MeshSliceStats::default()
            };
            let loops = chain(segs, &mut st);
            (loops, st)
        })
        .collect();
    let mut stats = MeshSliceStats::default();
    let mut out = Vec::with_capacity(per_layer.len());
    for (loops, st) in per_layer {
        stats.segments += st.segments;
        stats.open_chains_closed += st.open_chains_closed;
        stats.chains_dropped += st.chains_dropped;
        out.push(loops);
    }
    Ok((out, stats))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::slice::poly::{area_mm2, union_contours};
    use glam::DVec3;

    /// An axis-aligned box, outward triangles.
    pub fn cube(lo: DVec3, hi: DVec3) -> Mesh {
        let p = |i: usize| {
            DVec3::new(
                if i & 1 == 0 { lo.x } else { hi.x },
                if i & 2 == 0 { lo.y } else { hi.y },
                if i & 4 == 0 { lo.z } else { hi.z },
            )
        };
        let positions = (0..8).map(p).collect();
        let quads = [
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ];
        let mut triangles = Vec::new();
        for q in quads {
            triangles.push([q[0], q[1], q[2]]);
            triangles.push([q[0], q[2], q[3]]);
        }
        Mesh::new(positions, triangles)
    }

    #[test]
    fn a_box_cuts_into_one_counter_clockwise_square() {
        let m = cube(DVec3::ZERO, DVec3::new(10.0, 20.0, 5.0));
        assert!(m.signed_volume() > 0.0);
        let (layers, st) = slice_mesh(&m, &[0.0, 2.5, 5.0]).unwrap();
        assert_eq!(st.open_chains_closed, 0);
        assert_eq!(layers[1].len(), 1);
        let a = crate::slice::poly::contour_area_mm2(&layers[1][0]);
        assert!((a - 200.0).abs() < 1e-6, "{a}");
        // A vertex on a plane counts as above it: the plane through the
        // bottom face cuts nothing (all above), the one through the top face
        // cuts the walls just under it (the top edge, the full square).
        // Layers are cut mid-height, never there.
        assert!(layers[0].is_empty());
        assert_eq!(layers[2].len(), 1);
        let top = crate::slice::poly::contour_area_mm2(&layers[2][0]);
        assert!((top - 200.0).abs() < 1e-6, "{top}");
        assert!((area_mm2(&union_contours(&layers[1])) - 200.0).abs() < 1e-6);
    }

    #[test]
    fn overlapping_boxes_unite() {
        let mut a = cube(DVec3::ZERO, DVec3::new(10.0, 10.0, 10.0));
        let b = cube(DVec3::new(5.0, 0.0, 0.0), DVec3::new(15.0, 10.0, 10.0));
        let off = a.positions.len() as u32;
        a.positions.extend(b.positions);
        a.triangles
            .extend(b.triangles.iter().map(|t| t.map(|v| v + off)));
        let (layers, _) = slice_mesh(&a, &[5.0]).unwrap();
        assert_eq!(layers[0].len(), 2);
        assert!((area_mm2(&union_contours(&layers[0])) - 150.0).abs() < 1e-6);
    }
}
