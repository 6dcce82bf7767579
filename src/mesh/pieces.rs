//! A shell cut into pieces for fusion: each piece a closed solid that does
//! not reach into itself, so the boolean may unite them.
//!
//! Two pieces must not share their cut exactly: coincident faces are the
//! boolean's worst case (measured: `boolmesh` keeps part of a shared cap
//! as a double wall inside the union). So neighbours overlap by one strip
//! of rows, and each closes its end a hair (`shift`) inside the wall:
//!
//! ```text
//!   piece k      row c ─────────── row c+1 (pulled in by shift, capped)
//!   piece k+1    row c (pulled in, capped) ─────────── row c+1
//! ```
//!
//! The two walls cross once inside that strip, transversally; the union
//! keeps piece k's wall up to the crossing and piece k+1's after it, at
//! most `shift` / 2 inside the surface, and both caps lie inside the other
//! piece.

use crate::mesh::Mesh;
use crate::mesh::bvh::Bvh;
use crate::mesh::fan::star_centre;
use crate::mesh::strips::{Assembly, RowRange};
use crate::mesh::written;
use crate::shell::body::polygon_normal;
use glam::DVec3;
use rayon::prelude::*;
use std::collections::HashMap;

/// Where the shell is cut, and the caps' centres.
pub(crate) struct CutPlan {
    /// Rows the cuts start at (each piece after the first starts at one;
    /// the piece before ends one row later).
    pub rows: Vec<u32>,
    /// Per cut, the centre vertex of the cap at row c and at row c + 1
    /// where that section has no cavity (a fan closes it).
    pub centres: Vec<(Option<u32>, Option<u32>)>,
    /// How far each cut's cap is pulled inside the wall, in mm.
    pub shift_mm: f64,
}

/// How the shell came apart for fusion.
pub(crate) enum Cut {
    /// Closed pieces, none crossing itself: operands for the union.
    Pieces(Vec<Mesh>),
    /// A piece crosses itself (0-based; its first and last row): a union
    /// of it would be wrong, so there is none.
    PieceCrosses {
        piece: usize,
        pieces: usize,
        rows: (u32, u32),
        pairs: usize,
        /// Some crossing triangle lies on the inner wall (else only the
        /// outer wall, its chord and caps cross).
        inner: bool,
    },
}

/// Cuts the solid (`whole`: the assembly's vertices with their channels;
/// its triangles stay as they are) into pieces and tests each for
/// crossing itself.
pub(crate) fn cut_for_fusion(
    whole: &mut Mesh,
    assembly: &Assembly,
    plan: &CutPlan,
    flip: bool,
) -> Cut {
    let pieces = cut_pieces(whole, assembly, plan, flip);
    let n = pieces.len();
    let crossings: Vec<Vec<(u32, u32)>> = pieces
        .par_iter()
        .map(|p| written::crossings(p, &Bvh::build(p)))
        .collect();
    match crossings.iter().position(|c| !c.is_empty()) {
        None => Cut::Pieces(pieces),
        Some(k) => {
            let first = if k == 0 { 0 } else { plan.rows[k - 1] };
            let last = if k + 1 == n {
                assembly.nt
            } else {
                plan.rows[k] + 1
            };
            Cut::PieceCrosses {
                piece: k,
                pieces: n,
                rows: (first, last),
                pairs: crossings[k].len(),
                inner: touches_inner_wall(&pieces[k], &crossings[k]),
            }
        }
    }
}

/// How many pairs of triangles of `mesh` (over its `bvh`) cross.
pub(crate) fn crossing_pairs(mesh: &Mesh, bvh: &Bvh) -> usize {
    written::crossings(mesh, bvh).len()
}

/// Whether any triangle of `pairs` has a corner on the inner wall.
fn touches_inner_wall(mesh: &Mesh, pairs: &[(u32, u32)]) -> bool {
    let Some(params) = mesh.attributes.params.as_deref() else {
        return false;
    };
    pairs.iter().flat_map(|&(a, b)| [a, b]).any(|t| {
        mesh.triangles[t as usize]
            .iter()
            .any(|&v| params[v as usize].sheet.bounds_cavity())
    })
}

/// Cuts `whole` (its vertices and channels) into pieces.
fn cut_pieces(whole: &mut Mesh, assembly: &Assembly, plan: &CutPlan, flip: bool) -> Vec<Mesh> {
    // Shifted copies of each cut's two rows: (row c → piece k+1's start,
    // row c + 1 → piece k's end).
    let shifted: Vec<(HashMap<u32, u32>, HashMap<u32, u32>)> = plan
        .rows
        .iter()
        .map(|&c| {
            (
                shifted_row(whole, assembly, c, plan.shift_mm),
                shifted_row(whole, assembly, c + 1, plan.shift_mm),
            )
        })
        .collect();
    // Each cut's fans over the shifted loops.
    for (k, &c) in plan.rows.iter().enumerate() {
        let (start, end) = &shifted[k];
        for (centre, row, map) in [
            (plan.centres[k].0, c, start),
            (plan.centres[k].1, c + 1, end),
        ] {
            let Some(centre) = centre else { continue };
            let rim: Vec<DVec3> = assembly.row_loops(row)[0]
                .iter()
                .map(|v| whole.positions[*map.get(v).unwrap_or(v) as usize])
                .collect();
            let at = &mut whole.positions[centre as usize];
            *at = star_centre(&rim, *at);
        }
    }
    let n = plan.rows.len() + 1;
    (0..n)
        .map(|k| {
            let first = if k == 0 { 0 } else { plan.rows[k - 1] };
            let last = if k + 1 == n {
                assembly.nt
            } else {
                plan.rows[k] + 1
            };
            let range = RowRange {
                first,
                last,
                first_centre: (k > 0).then(|| plan.centres[k - 1].0).flatten(),
                last_centre: (k + 1 < n).then(|| plan.centres[k].1).flatten(),
            };
            let mut triangles = assembly.piece(&whole.positions, range);
            let start = (k > 0).then(|| &shifted[k - 1].0);
            let end = (k + 1 < n).then(|| &shifted[k].1);
            for t in &mut triangles {
                for v in t.iter_mut() {
                    if let Some(&w) = start
                        .and_then(|m| m.get(v))
                        .or_else(|| end.and_then(|m| m.get(v)))
                    {
                        *v = w;
                    }
                }
            }
            let mut piece = whole.sub_mesh(triangles);
            if flip {
                piece.flip();
            }
            piece
        })
        .collect()
}

/// Appends a copy of row `i`'s loops moved `shift` mm into the wall within
/// each loop's plane (each vertex against the in-plane part of its outward
/// normal, or of its loop neighbours' where that gives no direction);
/// returns original → copy. The cap closing the cut lies in that plane.
/// Moved along the 3-D normal, which tilts along growth (most near the
/// coiling axis, where the next row stands only ρ·Δθ off the plane:
/// 0.003 mm near epitonium's tip), the cap's rim stepped past the next
/// row and the piece's own wall crossed its cap (5 triangle pairs).
fn shifted_row(whole: &mut Mesh, assembly: &Assembly, i: u32, shift: f64) -> HashMap<u32, u32> {
    let mut map = HashMap::new();
    for lp in assembly.row_loops(i) {
        let normals = whole.attributes.normals.as_deref().unwrap_or(&[]);
        let points: Vec<DVec3> = lp.iter().map(|&v| whole.positions[v as usize]).collect();
        let plane = polygon_normal(&points);
        let inward = |v: u32| {
            let n = normals.get(v as usize).copied().unwrap_or(DVec3::ZERO);
            let d = n - n.dot(plane) * plane;
            if d.length() < MIN_IN_PLANE {
                DVec3::ZERO
            } else {
                d.normalize()
            }
        };
        let moved: Vec<(u32, DVec3)> = (0..lp.len())
            .map(|j| {
                let v = lp[j];
                let mut n = inward(v);
                if n == DVec3::ZERO {
                    let (a, b) = (lp[(j + lp.len() - 1) % lp.len()], lp[(j + 1) % lp.len()]);
                    n = (inward(a) + inward(b)).normalize_or_zero();
                }
                (v, whole.positions[v as usize] - shift * n)
            })
            .collect();
        for (v, p) in moved {
            if map.contains_key(&v) {
                continue;
            }
            map.insert(v, whole.positions.len() as u32);
            whole.push_copy(v, p);
        }
    }
    map
}

/// Below this length the in-plane part of a normal gives no direction.
const MIN_IN_PLANE: f64 = 0.05;
