//! The printable solid: the outer wall, an inner wall at thickness t along
//! the exact inward normal, the small ends closed and both walls joined at
//! the lip. Closed, consistently oriented and of genus 0 by construction.
//!
//! Every cross-section is a closed loop: a closed aperture as it is, an open
//! one (Cortie's s-ranges short of a full turn) closed by the straight chord
//! between its ends, which lies against the previous whorl.

use crate::error::{Error, Result};
use crate::mesh::Mesh;
use crate::mesh::tessellate::{TessellationOptions, plan_grid};
use crate::shell::spec::ShellSpec;
use crate::shell::surface::Surface;
use glam::DVec3;
use rayon::prelude::*;
use std::f64::consts::TAU;

use crate::shell::body::loops::{self, LoopFrame, eval_loop};
use crate::shell::overlap;
pub use crate::shell::overlap::WhorlOverlap;

/// Where the inner wall (the shell's cavity) runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cavity {
    /// θ at which the inner wall starts (closed there by a cap).
    pub theta_start: f64,
    /// Turns of the shell the cavity spans.
    pub turns: f64,
}

/// A watertight shell solid and what was learned building it.
#[derive(Debug, Clone)]
pub struct Solid {
    /// Positions in mm, placed with the shell's lowest point at z = 0 and its
    /// bounding box centred on the z axis.
    pub mesh: Mesh,
    /// Exact outward unit normal per vertex (from the analytic surfaces).
    pub normals: Vec<DVec3>,
    /// Added to surface points to get mesh positions.
    pub placement: DVec3,
    pub thickness_mm: f64,
    /// `None` when the wall does not fit anywhere: the shell is solid.
    pub cavity: Option<Cavity>,
    /// Rows along growth and points around each loop of the outer wall.
    pub rows: usize,
    pub loop_len: usize,
    /// True when the apex has zero radius and was closed in a point.
    pub apex_point: bool,
    pub overlap: WhorlOverlap,
}

/// Builds the solid of a spec at its own wall settings.
pub fn build_solid(spec: &ShellSpec, opts: &TessellationOptions) -> Result<Solid> {
    let surfaces = spec.surfaces()?;
    build_from_surfaces(
        surfaces.outer.as_ref(),
        surfaces.base.as_ref(),
        spec.wall.thickness_mm,
        spec.wall.inner_turns,
        opts,
    )
}

/// Builds the solid of `outer` (with relief) whose inner wall is offset from
/// `base` (the same shell without relief; pass `outer` again when there is
/// none), both in mm over the same parameter domain.
pub fn build_from_surfaces(
    outer: &dyn Surface,
    base: &dyn Surface,
    thickness_mm: f64,
    inner_turns: Option<f64>,
    opts: &TessellationOptions,
) -> Result<Solid> {
    if !(thickness_mm.is_finite() && thickness_mm > 0.0) {
        return Err(Error::spec(
            "wall.thickness_mm",
            "must be a positive number",
        ));
    }
    let grid = plan_grid(outer, opts)?;
    let m = grid.loop_len();
    let nt = grid.theta.len() - 1;
    let sigma = loops::orientation(base, &grid);

    let mut positions = vec![DVec3::ZERO; (nt + 1) * m];
    let mut normals = vec![DVec3::ZERO; (nt + 1) * m];
    positions
        .par_chunks_mut(m)
        .zip(normals.par_chunks_mut(m))
        .zip(grid.theta.par_iter())
        .for_each(|((p, n), &theta)| {
            let f = eval_loop(outer, &grid, theta, sigma);
            p.copy_from_slice(&f.points);
            n.copy_from_slice(&f.outer_normals());
        });
    let apex_point = loops::is_point(&positions[..m]);

    // The inner wall starts where the offset no longer folds, and at most
    // `inner_turns` before the lip.
    let fits: Vec<bool> = grid
        .theta
        .par_iter()
        .map(|&theta| loops::offset_fits(base, &grid, theta, sigma, thickness_mm))
        .collect();
    let mut start = (0..=nt)
        .rev()
        .take_while(|&i| fits[i])
        .last()
        .unwrap_or(nt + 1);
    if let Some(turns) = inner_turns {
        let t_min = grid.theta[nt] - TAU * turns;
        start = start.max(grid.theta.partition_point(|&t| t < t_min));
    }
    let cavity_rows = if start < nt { Some(start) } else { None };
    let inner_rows = cavity_rows.map_or(0, |i0| nt - i0);
    crate::mesh::tessellate::check_triangle_budget(2 * (m * (nt + inner_rows)) as u64, opts)?;

    let mut inner_collapse: Vec<Vec<(u32, u32)>> = Vec::new();
    if let Some(i0) = cavity_rows {
        let rows = nt + 1 - i0;
        let mut ip = vec![DVec3::ZERO; rows * m];
        let mut inn = vec![DVec3::ZERO; rows * m];
        inner_collapse = ip
            .par_chunks_mut(m)
            .zip(inn.par_chunks_mut(m))
            .zip(grid.theta[i0..].par_iter())
            .map(|((p, n), &theta)| {
                let f: LoopFrame = eval_loop(base, &grid, theta, sigma);
                let inner = f.offset_inward(thickness_mm);
                p.copy_from_slice(&inner.points);
                n.copy_from_slice(&inner.normals);
                let mut collapsed = inner.collapsed;
                collapsed.sort_unstable();
                collapsed
            })
            .collect();
        positions.extend_from_slice(&ip);
        normals.extend_from_slice(&inn);
    }

    let assembly = Assembly {
        m: m as u32,
        nt: nt as u32,
        apex_point,
        inner_start: cavity_rows.map(|i| i as u32),
        inner_base: ((nt + 1) * m) as u32,
        inner_collapse: &inner_collapse,
    };
    let mut mesh = Mesh::new(positions, Vec::new());
    assembly.emit(&mut mesh, &mut normals);
    if sigma < 0.0 {
        mesh.flip();
    }
    compact(&mut mesh, &mut normals);
    let volume = mesh.signed_volume();
    if volume.is_nan() || volume <= 0.0 {
        return Err(Error::Geometry(format!(
            "model: the solid came out with volume {volume:.3} mm³; the aperture is too thin for a {thickness_mm} mm wall at this size"
        )));
    }

    let placement = placement_of(&mesh);
    mesh.positions.par_iter_mut().for_each(|p| *p += placement);

    let overlap = overlap::whorl_overlap(outer, &grid);
    let cavity = cavity_rows.map(|i| Cavity {
        theta_start: grid.theta[i],
        turns: (grid.theta[nt] - grid.theta[i]) / TAU,
    });
    Ok(Solid {
        mesh,
        normals,
        placement,
        thickness_mm,
        cavity,
        rows: nt + 1,
        loop_len: m,
        apex_point,
        overlap,
    })
}

/// Translation that puts the lowest point at z = 0 and centres x, y.
fn placement_of(mesh: &Mesh) -> DVec3 {
    match mesh.bounds() {
        Some((lo, hi)) => DVec3::new(-(lo.x + hi.x) / 2.0, -(lo.y + hi.y) / 2.0, -lo.z),
        None => DVec3::ZERO,
    }
}

/// Index bookkeeping for the triangle strips of the walls, caps and lip.
struct Assembly<'a> {
    m: u32,
    nt: u32,
    apex_point: bool,
    inner_start: Option<u32>,
    inner_base: u32,
    /// Per inner row: (column, corner column it collapses onto), sorted by
    /// column.
    inner_collapse: &'a [Vec<(u32, u32)>],
}

impl Assembly<'_> {
    fn outer(&self, i: u32, j: u32) -> u32 {
        if i == 0 && self.apex_point {
            return 0;
        }
        i * self.m + j % self.m
    }

    fn inner(&self, i: u32, j: u32) -> u32 {
        let i0 = self.inner_start.unwrap_or(0);
        let j = j % self.m;
        let collapsed = &self.inner_collapse[(i - i0) as usize];
        let j = collapsed
            .binary_search_by_key(&j, |&(c, _)| c)
            .map_or(j, |k| collapsed[k].1);
        self.inner_base + (i - i0) * self.m + j
    }

    fn emit(&self, mesh: &mut Mesh, normals: &mut Vec<DVec3>) {
        let (m, nt) = (self.m, self.nt);
        let pos = &mesh.positions;
        let shorter_ac = |a: u32, b: u32, c: u32, d: u32| {
            let p = |k: u32| pos[k as usize];
            p(a).distance_squared(p(c)) <= p(b).distance_squared(p(d))
        };
        let quad = |a: u32, b: u32, c: u32, d: u32, out: &mut Vec<[u32; 3]>| {
            if shorter_ac(a, b, c, d) {
                push(out, [a, b, c]);
                push(out, [a, c, d]);
            } else {
                push(out, [a, b, d]);
                push(out, [b, c, d]);
            }
        };
        let mut strips: Vec<Vec<[u32; 3]>> = (0..nt)
            .into_par_iter()
            .map(|i| {
                let mut out = Vec::with_capacity(2 * m as usize);
                for j in 0..m {
                    let (a, b) = (self.outer(i, j), self.outer(i, j + 1));
                    let (c, d) = (self.outer(i + 1, j + 1), self.outer(i + 1, j));
                    quad(a, b, c, d, &mut out);
                }
                if self.inner_start.is_some_and(|i0| i >= i0) {
                    for j in 0..m {
                        let (a, b) = (self.inner(i, j), self.inner(i, j + 1));
                        let (c, d) = (self.inner(i + 1, j + 1), self.inner(i + 1, j));
                        // Reversed: the inner wall faces the cavity.
                        quad(a, d, c, b, &mut out);
                    }
                }
                out
            })
            .collect();

        let mut ends = Vec::new();
        if !self.apex_point {
            let c = add_centroid(mesh, normals, (0..m).map(|j| self.outer(0, j)));
            for j in 0..m {
                push(&mut ends, [c, self.outer(0, j + 1), self.outer(0, j)]);
            }
        }
        match self.inner_start {
            Some(i0) => {
                let c = add_centroid(mesh, normals, (0..m).map(|j| self.inner(i0, j)));
                for j in 0..m {
                    push(&mut ends, [c, self.inner(i0, j), self.inner(i0, j + 1)]);
                }
                for j in 0..m {
                    let (o0, o1) = (self.outer(nt, j), self.outer(nt, j + 1));
                    let (n0, n1) = (self.inner(nt, j), self.inner(nt, j + 1));
                    push(&mut ends, [o0, o1, n1]);
                    push(&mut ends, [o0, n1, n0]);
                }
            }
            None => {
                let c = add_centroid(mesh, normals, (0..m).map(|j| self.outer(nt, j)));
                for j in 0..m {
                    push(&mut ends, [c, self.outer(nt, j), self.outer(nt, j + 1)]);
                }
            }
        }
        strips.push(ends);
        let total = strips.iter().map(Vec::len).sum();
        mesh.triangles.reserve(total);
        for s in strips {
            mesh.triangles.extend_from_slice(&s);
        }
        self.cap_normals(mesh, normals);
    }

    /// Cap centres get the area-weighted normal of their fan.
    fn cap_normals(&self, mesh: &Mesh, normals: &mut [DVec3]) {
        let first_centre = (self.inner_base as usize) + self.inner_collapse.len() * self.m as usize;
        let mut acc = vec![DVec3::ZERO; normals.len().saturating_sub(first_centre)];
        if acc.is_empty() {
            return;
        }
        for &[a, b, c] in &mesh.triangles {
            for v in [a, b, c] {
                if v as usize >= first_centre {
                    let [pa, pb, pc] = [a, b, c].map(|k| mesh.positions[k as usize]);
                    acc[v as usize - first_centre] += (pb - pa).cross(pc - pa);
                }
            }
        }
        for (k, n) in acc.into_iter().enumerate() {
            normals[first_centre + k] = n.normalize_or_zero();
        }
    }
}

/// Adds the centroid of the closed polyline `ring` (weighted by length, so
/// it does not depend on how densely the loop is sampled) as a new vertex
/// and returns its index. Caps fan out from it.
fn add_centroid(mesh: &mut Mesh, normals: &mut Vec<DVec3>, ring: impl Iterator<Item = u32>) -> u32 {
    let pts: Vec<DVec3> = ring.map(|k| mesh.positions[k as usize]).collect();
    let n = pts.len();
    let (mut sum, mut len) = (DVec3::ZERO, 0.0);
    for i in 0..n {
        let (a, b) = (pts[i], pts[(i + 1) % n]);
        let l = a.distance(b);
        sum += 0.5 * (a + b) * l;
        len += l;
    }
    let c = if len > 0.0 { sum / len } else { pts[0] };
    mesh.positions.push(c);
    normals.push(DVec3::ZERO);
    (mesh.positions.len() - 1) as u32
}

/// Pushes a triangle unless collapsed vertices made it degenerate.
fn push(out: &mut Vec<[u32; 3]>, t: [u32; 3]) {
    if t[0] != t[1] && t[1] != t[2] && t[0] != t[2] {
        out.push(t);
    }
}

/// Drops vertices no triangle uses (collapsed apex and corner points).
fn compact(mesh: &mut Mesh, normals: &mut Vec<DVec3>) {
    let mut map = vec![u32::MAX; mesh.positions.len()];
    for t in &mesh.triangles {
        for &v in t {
            map[v as usize] = 0;
        }
    }
    let mut next = 0u32;
    let mut positions = Vec::with_capacity(mesh.positions.len());
    let mut kept_normals = Vec::with_capacity(normals.len());
    for (k, slot) in map.iter_mut().enumerate() {
        if *slot == 0 {
            *slot = next;
            next += 1;
            positions.push(mesh.positions[k]);
            kept_normals.push(normals[k]);
        }
    }
    mesh.triangles
        .par_iter_mut()
        .for_each(|t| *t = t.map(|v| map[v as usize]));
    mesh.positions = positions;
    *normals = kept_normals;
}
