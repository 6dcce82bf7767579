//! Crossings a boolean leaves, mended by collapsing their short edges.
//!
//! The boolean's crossings are local: ancilla on resin-msla came out of
//! every union tried with 2 crossing pairs, a needle between two vertices
//! 0.15 µm apart that carried the same (s, θ) (both pieces' copies of one
//! row) folded over its neighbours. The boolean collapses only edges
//! shorter than its merge length (10⁻⁶ of the solid's size, 0.08 µm
//! there); collapsing that one edge removes the needle. The same holds for
//! edges whose ends a single-precision file welds into one point
//! ([`written`]). So the edges of crossing (or, as written, welded)
//! triangles shorter than a bound are collapsed, shortest first, each only
//! where the surface stays a closed 2-manifold (the link condition) and no
//! triangle around it turns over, and the mesh tested again, for a few
//! rounds.

use crate::mesh::bvh::Bvh;
use crate::mesh::written;
use crate::mesh::{Mesh, Sheet};
use glam::DVec3;
use std::collections::HashSet;

/// Edges of crossing triangles shorter than this many chord tolerances are
/// collapsed ([`repair`]): moving a vertex that far keeps the surface
/// within the tolerance (measured: ancilla's needle on resin-msla, 0.15 µm
/// long, is 0.015 of its 0.01 mm).
pub const SLIVER_OF_TOLERANCE: f64 = 0.25;
/// Rounds of collapses, each followed by a new crossing test.
const ROUNDS: usize = 4;

/// What mending did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Mend {
    /// Edges collapsed in all.
    pub collapsed: usize,
    /// Crossing pairs (of the mesh and of it as written) and edges its
    /// file breaks, left.
    pub flaws_left: usize,
}

/// Collapses edges shorter than `max_len_mm` of the triangles of `mesh`
/// (closed and oriented) that cross, or that its file welds or crosses,
/// for at most [`ROUNDS`] rounds while any are left. Meshes with
/// per-corner or per-triangle channels are left as they are (a collapse
/// would have to carry them).
pub fn collapse_flawed_edges(mesh: &mut Mesh, max_len_mm: f64) -> Mend {
    let mut collapsed = 0;
    let (mut bad, mut left) = crossing_triangles(mesh);
    if mesh.attributes.uvs.is_some() || mesh.attributes.materials.is_some() {
        return Mend {
            collapsed,
            flaws_left: left,
        };
    }
    for _ in 0..ROUNDS {
        if left == 0 {
            break;
        }
        let done = collapse_round(mesh, &bad, max_len_mm);
        if done == 0 {
            break;
        }
        collapsed += done;
        (bad, left) = crossing_triangles(mesh);
    }
    Mend {
        collapsed,
        flaws_left: left,
    }
}

/// The triangles (by index) that cross another in `mesh` or in its
/// written form, or that its written form degenerates by welding; and
/// how many flaws there are: those crossing pairs and the edges welding
/// breaks.
fn crossing_triangles(mesh: &Mesh) -> (Vec<u32>, usize) {
    let own = written::crossings(mesh, &Bvh::build(mesh));
    let as_written = written::as_written(mesh);
    let theirs = written::crossings(&as_written, &Bvh::build(&as_written));
    let welded: Vec<u32> = as_written
        .triangles
        .iter()
        .enumerate()
        .filter(|(_, [a, b, c])| a == b || b == c || a == c)
        .map(|(t, _)| t as u32)
        .collect();
    let count = own.len() + theirs.len() + written::broken_edges(&as_written);
    let mut bad: Vec<u32> = own
        .iter()
        .chain(&theirs)
        .flat_map(|&(a, b)| [a, b])
        .chain(welded)
        .collect();
    bad.sort_unstable();
    bad.dedup();
    (bad, count)
}

/// One round: collapses what it may of the short edges of triangles
/// `bad`, shortest first; returns how many.
fn collapse_round(mesh: &mut Mesh, bad: &[u32], max_len_mm: f64) -> usize {
    let p = &mesh.positions;
    let mut edges: Vec<(f64, u32, u32)> = bad
        .iter()
        .flat_map(|&t| {
            let [a, b, c] = mesh.triangles[t as usize];
            [(a, b), (b, c), (c, a)]
        })
        .filter(|&(a, b)| a != b)
        .map(|(a, b)| (a.min(b), a.max(b)))
        .map(|(a, b)| (p[a as usize].distance(p[b as usize]), a, b))
        .filter(|e| e.0 < max_len_mm)
        .collect();
    edges.sort_by(|x, y| x.0.total_cmp(&y.0).then((x.1, x.2).cmp(&(y.1, y.2))));
    edges.dedup_by(|x, y| (x.1, x.2) == (y.1, y.2));
    if edges.is_empty() {
        return 0;
    }
    let mut around: Vec<Vec<u32>> = vec![Vec::new(); mesh.positions.len()];
    for (t, tri) in mesh.triangles.iter().enumerate() {
        for &v in tri {
            around[v as usize].push(t as u32);
        }
    }
    let mut alive = vec![true; mesh.triangles.len()];
    let mut done = 0;
    for &(_, a, b) in &edges {
        if collapse(mesh, &mut around, &mut alive, a, b) {
            done += 1;
        }
    }
    let kept: Vec<[u32; 3]> = mesh
        .triangles
        .iter()
        .zip(&alive)
        .filter(|(_, a)| **a)
        .map(|(t, _)| *t)
        .collect();
    *mesh = mesh.sub_mesh(kept);
    done
}

/// Collapses edge (a, b) into one of its ends if it still is an edge,
/// shared by exactly two triangles, whose ends have no common neighbour
/// but those triangles' third corners, and if no triangle that moves
/// turns over or flattens. Every vertex left is one that was, so it still
/// lies where its (s, θ) puts it.
fn collapse(mesh: &mut Mesh, around: &mut [Vec<u32>], alive: &mut [bool], a: u32, b: u32) -> bool {
    let live = |around: &[Vec<u32>], alive: &[bool], v: u32| -> Vec<u32> {
        around[v as usize]
            .iter()
            .copied()
            .filter(|&t| alive[t as usize])
            .collect()
    };
    let (ta, tb) = (live(around, alive, a), live(around, alive, b));
    let shared: Vec<u32> = ta.iter().copied().filter(|t| tb.contains(t)).collect();
    if shared.len() != 2 {
        return false;
    }
    let opposite: HashSet<u32> = shared
        .iter()
        .flat_map(|&t| mesh.triangles[t as usize])
        .filter(|&v| v != a && v != b)
        .collect();
    let neighbours = |ts: &[u32], me: u32| -> HashSet<u32> {
        ts.iter()
            .flat_map(|&t| mesh.triangles[t as usize])
            .filter(|&v| v != me)
            .collect()
    };
    let (na, nb) = (neighbours(&ta, a), neighbours(&tb, b));
    let common: HashSet<u32> = na.intersection(&nb).copied().collect();
    if common != opposite || opposite.len() != 2 {
        return false;
    }
    let derived = |v: u32| {
        mesh.attributes
            .params
            .as_deref()
            .is_some_and(|p| p[v as usize].sheet == Sheet::Derived)
    };
    // The end on a sheet first (a derived vertex gives way), then the
    // other, if moving the first turns a triangle over.
    let order = if derived(a) && !derived(b) {
        [(b, a, &ta), (a, b, &tb)]
    } else {
        [(a, b, &tb), (b, a, &ta)]
    };
    let normal = |q: [DVec3; 3]| (q[1] - q[0]).cross(q[2] - q[0]);
    let keeps_facing = |keep: u32, gone: u32, moving: &[u32]| {
        let to = mesh.positions[keep as usize];
        moving.iter().filter(|t| !shared.contains(t)).all(|&t| {
            let tri = mesh.triangles[t as usize];
            let before = normal(tri.map(|v| mesh.positions[v as usize]));
            let after = normal(tri.map(|v| {
                if v == gone {
                    to
                } else {
                    mesh.positions[v as usize]
                }
            }));
            after.dot(before) > 0.0 && after.length_squared() > 0.0
        })
    };
    let Some(&(keep, gone, moving)) = order
        .iter()
        .find(|(keep, gone, moving)| keeps_facing(*keep, *gone, moving))
    else {
        return false;
    };
    for &t in &shared {
        alive[t as usize] = false;
    }
    let moved: Vec<u32> = moving
        .iter()
        .copied()
        .filter(|t| !shared.contains(t))
        .collect();
    for &t in &moved {
        for v in mesh.triangles[t as usize].iter_mut() {
            if *v == gone {
                *v = keep;
            }
        }
    }
    around[keep as usize].extend(moved);
    around[gone as usize].clear();
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{PI, TAU};

    /// A lat-long sphere of radius `r`: `n` rings, `2n` segments.
    fn sphere(r: f64, n: usize) -> Mesh {
        let m = 2 * n;
        let mut p = vec![DVec3::new(0.0, 0.0, r)];
        for i in 1..n {
            let phi = PI * i as f64 / n as f64;
            for j in 0..m {
                let th = TAU * j as f64 / m as f64;
                p.push(r * DVec3::new(phi.sin() * th.cos(), phi.sin() * th.sin(), phi.cos()));
            }
        }
        p.push(DVec3::new(0.0, 0.0, -r));
        let ring = |i: usize, j: usize| (1 + (i - 1) * m + j % m) as u32;
        let south = (p.len() - 1) as u32;
        let mut t = Vec::new();
        for j in 0..m {
            t.push([0, ring(1, j), ring(1, j + 1)]);
            t.push([south, ring(n - 1, j + 1), ring(n - 1, j)]);
        }
        for i in 1..n - 1 {
            for j in 0..m {
                t.push([ring(i, j), ring(i + 1, j), ring(i + 1, j + 1)]);
                t.push([ring(i, j), ring(i + 1, j + 1), ring(i, j + 1)]);
            }
        }
        Mesh::new(p, t)
    }

    #[test]
    fn a_vertex_pushed_past_its_neighbour_is_collapsed_into_it() {
        let mut mesh = sphere(10.0, 12);
        assert!(mesh.signed_volume() > 0.0, "outward");
        // An equator vertex moved 0.1 µm past its neighbour along the
        // equator: its fan folds over the neighbour's.
        let (v, u) = (1 + 5 * 24 + 3, 1 + 5 * 24 + 4);
        let (pv, pu) = (mesh.positions[v], mesh.positions[u]);
        mesh.positions[v] = pu + 1e-4 * (pu - pv).normalize();
        assert!(crossing_triangles(&mesh).1 > 0, "the fold crosses");
        let vertices = mesh.positions.len();
        let mend = collapse_flawed_edges(&mut mesh, 1e-3);
        assert_eq!(mend.flaws_left, 0, "{mend:?}");
        assert_eq!(mend.collapsed, 1);
        let topology = mesh.topology();
        assert_eq!(
            (
                topology.boundary_edges,
                topology.nonmanifold_edges,
                topology.misoriented_edges
            ),
            (0, 0, 0)
        );
        assert_eq!(mesh.positions.len(), vertices - 1);
        assert_eq!(mesh.triangles.len(), 2 * vertices - 4 - 2, "χ = 2 kept");
        let sphere_volume = sphere(10.0, 12).signed_volume();
        let lost = (sphere_volume - mesh.signed_volume()) / sphere_volume;
        assert!(lost > 0.0 && lost < 2e-3, "{lost}");
    }

    #[test]
    fn an_edge_longer_than_the_bound_is_left() {
        let mut mesh = sphere(10.0, 12);
        let (v, u) = (1 + 5 * 24 + 3, 1 + 5 * 24 + 4);
        let (pv, pu) = (mesh.positions[v], mesh.positions[u]);
        mesh.positions[v] = pu + 0.3 * (pu - pv).normalize();
        let before = crossing_triangles(&mesh).1;
        assert!(before > 0);
        let mend = collapse_flawed_edges(&mut mesh, 0.1);
        assert_eq!(mend.collapsed, 0);
        assert_eq!(mend.flaws_left, before);
    }
}
