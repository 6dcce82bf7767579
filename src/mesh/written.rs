//! The mesh as its file holds it. STL and 3MF store single-precision
//! points, and a reader welds the corners that then coincide, so a union
//! clean in double precision can come back from its own file with welded
//! edges and crossing pairs: achatina on resin-msla, fused with no
//! crossing pair, read back with 2 non-manifold edges and 12 crossing
//! pairs where the filled columella meets the cut apex (points closer
//! than a single-precision step, 7.6 nm at 80 mm). Generated shells are
//! judged, and their unions chosen, as the file will hold them.

use crate::mesh::Mesh;
use crate::mesh::bvh::Bvh;
use crate::mesh::intersect;
use crate::mesh::io::read::weld;
use rayon::prelude::*;

/// `mesh`'s triangles with their corners rounded to single precision and
/// welded where they coincide, as a reader of its file builds them (the
/// triangles keep their order, so per-triangle flags carry over).
pub fn as_written(mesh: &Mesh) -> Mesh {
    let corners: Vec<[f32; 3]> = mesh
        .triangles
        .par_iter()
        .flat_map_iter(|t| t.map(|v| mesh.positions[v as usize].as_vec3().to_array()))
        .collect();
    weld(&corners)
}

/// The edges of `written` (a mesh as [`as_written`] reads it back) that
/// are open, non-manifold or misoriented: where welding broke the solid.
pub(crate) fn broken_edges(written: &Mesh) -> usize {
    let topology = written.topology();
    topology.boundary_edges + topology.nonmanifold_edges + topology.misoriented_edges
}

/// The pairs of triangles of `mesh` (over its `bvh`) that cross,
/// degenerate ones aside (two corners one vertex, or no area).
pub(crate) fn crossings(mesh: &Mesh, bvh: &Bvh) -> Vec<(u32, u32)> {
    let degenerate: Vec<bool> = mesh
        .triangles
        .par_iter()
        .map(|&[a, b, c]| {
            let [pa, pb, pc] = [a, b, c].map(|v| mesh.positions[v as usize]);
            a == b || b == c || a == c || (pb - pa).cross(pc - pa).length_squared() == 0.0
        })
        .collect();
    intersect::crossing_pairs(mesh, bvh, &degenerate)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    fn tetrahedron(offset: DVec3) -> (Vec<DVec3>, Vec<[u32; 3]>) {
        let p = [
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
            DVec3::new(0.0, 0.0, 1.0),
        ]
        .map(|q| q + offset);
        (p.to_vec(), vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [0, 3, 2]])
    }

    #[test]
    fn a_clean_solid_stays_clean_as_written() {
        let (p, t) = tetrahedron(DVec3::new(40.0, 40.0, 40.0));
        let written = as_written(&Mesh::new(p, t));
        assert_eq!(
            broken_edges(&written) + crossings(&written, &Bvh::build(&written)).len(),
            0
        );
    }

    #[test]
    fn points_a_single_precision_step_apart_weld_into_a_flaw() {
        // Two tetrahedra meeting along an edge, its copies 1e-12 mm apart
        // (distinct in double precision at x = 80, one point in single):
        // read back, four triangles share that edge.
        let (mut p, mut t) = tetrahedron(DVec3::new(80.0, 0.0, 0.0));
        let (q, u) = tetrahedron(DVec3::new(80.0, 0.0, 0.0));
        let nudge = DVec3::new(1e-12, 0.0, 0.0);
        let base = p.len() as u32;
        // Mirrored through y = 0, which holds the shared edge (corners 0, 1).
        p.extend(q.iter().map(|&r| DVec3::new(r.x, -r.y, r.z) + nudge));
        t.extend(u.iter().map(|f| [f[0] + base, f[2] + base, f[1] + base]));
        let mesh = Mesh::new(p, t);
        assert_eq!(mesh.topology().nonmanifold_edges, 0, "apart as computed");
        assert!(broken_edges(&as_written(&mesh)) > 0);
    }
}
