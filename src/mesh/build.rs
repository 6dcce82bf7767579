//! The mesher: a [`ShellBody`] drawn as triangles. Rows along growth come
//! from the tessellation plan (plus a row exactly where the cavity starts);
//! every row's points are the body's exact section at that θ, sampled at the
//! plan's parameters. Each vertex keeps its sheet and parameters and its
//! exact outward normal. Closed, consistently oriented and of genus 0 by
//! construction.

use crate::error::{Error, Result};
use crate::mesh::bvh::Bvh;
use crate::mesh::corners;
use crate::mesh::fan;
use crate::mesh::lip::{self, APEX_DOME_RINGS};
use crate::mesh::lip_dome::{self, LIP_DOME_RINGS};
use crate::mesh::strips::Assembly;
use crate::mesh::tessellate::{Grid, TessellationOptions, check_triangle_budget, plan_grid};
use crate::mesh::whorls::{self, Fusion, fuse_whorls, may_reach_into_itself};
use crate::mesh::{Mesh, RowVertex, Sheet, VertexParam};
use crate::shell::body::{Cavity, Section, ShellBody};
use crate::shell::overlap::WhorlOverlap;
use crate::shell::spec::ShellSpec;
use crate::tolerances::MAX_COARSENED_CHORD_TOL_MM;
use glam::DVec3;
use rayon::prelude::*;
use std::collections::HashMap;

/// A mesh of a shell body, with the body it was drawn from.
#[derive(Debug, Clone)]
pub struct Solid {
    /// Positions in mm, placed by the body (lowest point at z = 0, centred
    /// in x and y); `attributes.params` and `attributes.normals` filled.
    pub mesh: Mesh,
    pub body: ShellBody,
    /// Rows along growth and points around each loop of the outer wall.
    pub rows: usize,
    pub loop_len: usize,
    /// The chord tolerance the mesh was drawn at (coarser than asked when
    /// the triangle budget needed it).
    pub chord_tol_mm: f64,
    /// The whorls reached into each other and were fused (the body's notes
    /// say how, or why not when they could not be).
    pub fused: bool,
    /// The triangle budget the mesh was drawn within: what is united with
    /// it later (beads on thin tips) keeps within it too.
    pub max_triangles: u64,
}

impl Solid {
    /// Exact outward unit normal per vertex.
    pub fn normals(&self) -> &[DVec3] {
        self.mesh.attributes.normals.as_deref().unwrap_or(&[])
    }
    pub fn thickness_mm(&self) -> f64 {
        self.body.thickness_mm()
    }
    pub fn cavity(&self) -> Option<Cavity> {
        self.body.cavity()
    }
    pub fn apex_point(&self) -> bool {
        self.body.apex_point()
    }
    pub fn overlap(&self) -> &WhorlOverlap {
        self.body.overlap()
    }
    pub fn placement(&self) -> DVec3 {
        self.body.placement()
    }

    /// Moves the mesh (and the body's placement with it) so that its
    /// lowest point is at z = 0 again, after something was united with it
    /// that reaches lower (beads on a tip).
    pub fn rest_on_bed(&mut self) {
        let Some((lo, _)) = self.mesh.bounds() else {
            return;
        };
        if lo.z == 0.0 {
            return;
        }
        let by = DVec3::new(0.0, 0.0, -lo.z);
        for p in &mut self.mesh.positions {
            *p += by;
        }
        self.body.shift_placement(by);
    }
}

/// Builds the body of a spec and meshes it.
pub fn build_solid(spec: &ShellSpec, opts: &TessellationOptions) -> Result<Solid> {
    mesh_body(&ShellBody::from_spec(spec)?, opts)
}

/// One row: its outer loop (`loop_len` vertices: aperture samples, then
/// chord points), and inside the cavity its inner loop with the columns
/// that fold onto a corner (sorted by column).
#[derive(Debug, Clone)]
pub struct Row {
    pub outer: Vec<RowVertex>,
    pub inner: Option<InnerLoop>,
}

/// An inner loop, and the columns that fold onto a corner: (column, corner column).
pub type InnerLoop = (Vec<RowVertex>, Vec<(u32, u32)>);

/// The body's sections along the final rows: what the mesher assembles
/// into one solid, and what fusion cuts into pieces.
#[derive(Debug, Clone)]
pub struct BodyRows {
    /// The grid: s samples, chord points and the final θ of every row.
    pub grid: Grid,
    pub rows: Vec<Row>,
    /// First row with an inner loop (the cavity's start), if any.
    pub cavity_row: Option<usize>,
    /// The tolerance the rows were planned at.
    pub chord_tol_mm: f64,
}

/// Most times the tolerance is raised to fit the triangle budget (each try
/// plans the grid again; the triangle count goes about as 1/tolerance, so
/// two tries usually suffice).
const MAX_COARSENINGS: usize = 6;

/// Meshes `body` at the given tolerance; when that would exceed the
/// triangle budget and `opts.coarsen` is set, at the finest coarser
/// tolerance (up to [`MAX_COARSENED_CHORD_TOL_MM`]) that fits.
pub fn mesh_body(body: &ShellBody, opts: &TessellationOptions) -> Result<Solid> {
    let mut solid = assemble(body, body_rows(body, opts)?)?;
    solid.max_triangles = opts.max_triangles;
    Ok(solid)
}

/// The rows of `body` at the given tolerance, coarsened as [`mesh_body`] says.
pub fn body_rows(body: &ShellBody, opts: &TessellationOptions) -> Result<BodyRows> {
    let mut tries = *opts;
    // The previous try: (tolerance, estimate).
    let mut last: Option<(f64, f64)> = None;
    for _ in 0..=MAX_COARSENINGS {
        match rows_at_tolerance(body, &tries) {
            Err(Error::TriangleBudget {
                chord_tol_mm,
                estimate,
                max_triangles,
            }) if opts.coarsen && chord_tol_mm < MAX_COARSENED_CHORD_TOL_MM => {
                // Triangles go as tolerance^-k: k = 1 when points around the
                // loop and rows both go as 1/√tolerance, less when relief
                // fixes the rows; after two tries k is measured. Aim 15% under.
                let estimate = estimate as f64;
                let k = match last {
                    Some((t, e)) if e > estimate => {
                        ((e / estimate).ln() / (chord_tol_mm / t).ln()).clamp(0.6, 1.0)
                    }
                    _ => 1.0,
                };
                let factor = (estimate / (0.85 * max_triangles as f64))
                    .powf(1.0 / k)
                    .max(1.1);
                last = Some((chord_tol_mm, estimate));
                tries.chord_tol_mm = (chord_tol_mm * factor).min(MAX_COARSENED_CHORD_TOL_MM);
            }
            other => return other,
        }
    }
    rows_at_tolerance(
        body,
        &TessellationOptions {
            coarsen: false,
            ..tries
        },
    )
}

fn rows_at_tolerance(body: &ShellBody, opts: &TessellationOptions) -> Result<BodyRows> {
    let mut grid = plan_grid(body.outer(), opts)?;
    if let Some(c) = body.cavity() {
        insert_row(&mut grid.theta, c.theta_start);
    }
    // The plan's own estimate with the inner wall, before the (costly)
    // refinement: a tolerance that cannot fit is found out early.
    let planned_inner = body.cavity().map_or(0, |c| {
        grid.theta.len() - grid.theta.partition_point(|&t| t < c.theta_start)
    });
    check_triangle_budget(
        2 * (grid.loop_len() * (grid.theta.len() + planned_inner)) as u64,
        opts,
    )?;
    let mut theta = std::mem::take(&mut grid.theta);
    let outer_rows = refine_rows(body, &grid, &mut theta, opts)?;
    grid.theta = theta;
    let start_row = body
        .cavity()
        .map(|c| grid.theta.partition_point(|&t| t < c.theta_start));
    let m = grid.loop_len();
    let nt = grid.theta.len() - 1;
    let inner_rows = start_row.map_or(0, |i0| nt - i0);
    check_triangle_budget(2 * (m * (nt + inner_rows)) as u64, opts)?;

    let rows: Vec<Row> = grid
        .theta
        .par_iter()
        .zip(outer_rows)
        .enumerate()
        .map(|(i, (&theta, outer))| {
            let inner = start_row
                .filter(|&i0| i >= i0)
                .map(|_| inner_loop(&body.section(theta), &grid))
                .transpose()?;
            Ok(Row { outer, inner })
        })
        .collect::<Result<_>>()?;
    Ok(BodyRows {
        grid,
        rows,
        cavity_row: start_row,
        chord_tol_mm: opts.chord_tol_mm,
    })
}

/// The s a lip column stands for: a chord column's λ as the aperture's s
/// (s-end at λ = 0), an arc column's own.
fn column_s(body: &ShellBody, rim: VertexParam) -> f64 {
    let (s0, s1) = body.outer().s_range();
    match rim.sheet {
        Sheet::OuterChord => s1 + rim.s * (s0 - s1),
        _ => rim.s,
    }
}

/// The rows as one closed solid: strips between rows, caps at the apex and
/// where the cavity starts (or at the lip), placed on the bed.
fn assemble(body: &ShellBody, rows: BodyRows) -> Result<Solid> {
    let BodyRows {
        grid,
        rows,
        cavity_row: start_row,
        chord_tol_mm,
    } = rows;
    let m = grid.loop_len();
    let nt = grid.theta.len() - 1;
    let inner_rows = start_row.map_or(0, |i0| nt - i0);
    // The vertices go straight into the mesh's channels (positions,
    // normals, parameters): no array of whole vertices is held beside them.
    let capacity = (nt + 1 + inner_rows + 1) * m + 2;
    let mut vertices = Channels::with_capacity(capacity);
    // Rows are consumed as they are copied: the peak memory holds the
    // vertices once, not twice.
    let mut inner_loops = Vec::new();
    for r in rows {
        vertices.extend(&r.outer);
        inner_loops.extend(r.inner);
    }
    let inner_base = vertices.len() as u32;
    let mut inner_collapse = Vec::with_capacity(inner_loops.len());
    for (pts, collapse) in inner_loops {
        vertices.extend(&pts);
        inner_collapse.push(collapse);
    }
    let apex_point = body.apex_point();
    let (t0, t1) = body.theta_range();
    let s_mid = {
        let (s0, s1) = body.outer().s_range();
        0.5 * (s0 + s1)
    };
    let mut centre = |theta: f64, inner: bool, sheet: Sheet| -> u32 {
        vertices.push(&RowVertex {
            p: body.cap_centre(theta, inner),
            n: DVec3::ZERO,
            param: VertexParam {
                sheet,
                s: s_mid,
                theta,
            },
        });
        (vertices.len() - 1) as u32
    };
    let apex_centre = (!apex_point).then(|| centre(t0, false, Sheet::ApexCap));
    let end_centre = match start_row {
        Some(i0) => centre(grid.theta[i0], true, Sheet::InnerCap),
        None => centre(t1, false, Sheet::LipCap),
    };
    let apex_dome = apex_centre.map(|c| {
        let base = vertices.len() as u32;
        let tip = vertices.positions[c as usize];
        let foot = body.loop_centroid(t0);
        for r in 0..APEX_DOME_RINGS {
            // A quarter round from the first loop (leaving it towards the
            // tip, as the wall does) to the tip.
            let a = std::f64::consts::FRAC_PI_2 * (r + 1) as f64 / (APEX_DOME_RINGS + 1) as f64;
            for j in 0..m {
                let rim = vertices.positions[j];
                let param = vertices.params[j];
                vertices.push(&RowVertex {
                    p: foot + (rim - foot) * a.cos() + (tip - foot) * a.sin(),
                    n: DVec3::ZERO,
                    param: VertexParam {
                        sheet: Sheet::ApexDome,
                        ..param
                    },
                });
            }
        }
        base
    });

    // A solid shell's lip is capped by rings that meet its wall square
    // (`lip_dome`).
    let lip_dome = (start_row.is_none() && nt > 0).then(|| {
        let base = vertices.len() as u32;
        let loops = &vertices.positions[(nt - 1) * m..(nt + 1) * m];
        let rings = lip_dome::lip_dome_rings(
            &loops[m..],
            &loops[..m],
            vertices.positions[end_centre as usize],
            body.section(t1).plane_normal,
            body.thickness_mm(),
        );
        for (k, p) in rings.into_iter().enumerate() {
            vertices.push(&RowVertex {
                p,
                n: DVec3::ZERO,
                param: VertexParam {
                    sheet: Sheet::LipDome,
                    s: column_s(body, vertices.params[nt * m + k % m]),
                    theta: t1,
                },
            });
        }
        base
    });

    let mut assembly = Assembly {
        m: m as u32,
        nt: nt as u32,
        apex_point,
        inner_start: start_row.map(|i| i as u32),
        inner_base,
        inner_collapse: &inner_collapse,
        apex_centre,
        apex_dome,
        end_centre,
        lip_dome,
        lip_bead: None,
        flat_folds: Vec::new(),
    };
    // The cavity's cap is a fan: from a point its loop is star-shaped from.
    if let Some(i0) = start_row
        && let Some(rim) = assembly.row_loops(i0 as u32).get(1)
    {
        let rim: Vec<DVec3> = rim
            .iter()
            .map(|&v| vertices.positions[v as usize])
            .collect();
        let at = &mut vertices.positions[end_centre as usize];
        *at = fan::star_centre(&rim, *at);
    }
    // The lip's band is a round bead, so no edge of it is acute (`lip`).
    if let Some(bead) = assembly.lip_bead_points(&vertices.positions, body.thickness_mm()) {
        assembly.lip_bead = Some(vertices.len() as u32);
        for (j, points) in bead.into_iter().enumerate() {
            let s = column_s(body, vertices.params[nt * m + j]);
            for p in points {
                vertices.push(&RowVertex {
                    p,
                    n: DVec3::ZERO,
                    param: VertexParam {
                        sheet: Sheet::LipBead,
                        s,
                        theta: t1,
                    },
                });
            }
        }
    }
    let Channels {
        positions,
        mut normals,
        params,
    } = vertices;
    assembly.flatten_crossing_folds(&positions);
    let triangles = assembly.triangles(&positions);
    let mut mesh = Mesh::new(positions, triangles);
    if body.sigma() < 0.0 {
        mesh.flip();
    }
    // The caps' centres, the apex's dome and the lip's bead (those of
    // folded columns are unused) get the area-weighted normal of their
    // triangles.
    let bead = assembly
        .lip_bead
        .map_or(0..0, |b| b..b + (m * lip::BEAD_POINTS) as u32);
    let dome = apex_dome.map_or(0..0, |d| d..d + (m * APEX_DOME_RINGS) as u32);
    let cap = lip_dome.map_or(0..0, |d| d..d + (m * LIP_DOME_RINGS) as u32);
    let made: Vec<u32> = [apex_centre, Some(end_centre)]
        .into_iter()
        .flatten()
        .chain(bead)
        .chain(dome)
        .chain(cap)
        .collect();
    area_weighted_normals(&mesh, &mut normals, &made);
    mesh.attributes.normals = Some(normals);
    mesh.attributes.params = Some(params);
    // A shell of more than a whorl may reach into itself: where it does,
    // it is cut into pieces and united (see `whorls`).
    let fusion_rows = whorls::Rows {
        theta: &grid.theta,
        cavity_row: start_row,
        assembly: &assembly,
        chord_tol_mm,
    };
    let Fusion { note, fused } = if may_reach_into_itself(body, &fusion_rows) {
        // One BVH of the whole solid: the crossing test and the columella's rays.
        let bvh = Bvh::build(&mesh);
        fuse_whorls(&mut mesh, &bvh, body, &fusion_rows)?
    } else {
        Fusion {
            note: None,
            fused: false,
        }
    };
    compact(&mut mesh);
    let volume = mesh.signed_volume();
    if volume.is_nan() || volume <= 0.0 {
        return Err(Error::Geometry(format!(
            "model: the solid came out with volume {volume:.3} mm³; the aperture is too thin for a {} mm wall at this size",
            body.thickness_mm()
        )));
    }
    if !fused {
        let placement = body.placement();
        mesh.positions.par_iter_mut().for_each(|p| *p += placement);
    }
    let mut body = body.clone();
    body.push_notes(note);
    Ok(Solid {
        mesh,
        body,
        rows: nt + 1,
        loop_len: m,
        chord_tol_mm,
        fused,
        max_triangles: crate::shell::spec::DEFAULT_MAX_TRIANGLES,
    })
}

/// Most rounds of row refinement (each halves the strips that fail).
const MAX_ROW_REFINEMENTS: usize = 8;

/// Evaluates the outer loop of every row, then checks every strip between
/// two rows: where a quad's diagonal or its edge along θ strays from the
/// surface by more than the chord tolerance at its parameter midpoint, a
/// row is added in the middle of the strip (relief the plan's sampling did
/// not see). Returns the rows' outer loops, in the grid's (final) order.
fn refine_rows(
    body: &ShellBody,
    grid: &Grid,
    thetas: &mut Vec<f64>,
    opts: &TessellationOptions,
) -> Result<Vec<Vec<RowVertex>>> {
    let eval = |theta: f64| outer_loop(&body.section(theta), grid);
    let mut rows: Vec<Vec<RowVertex>> = thetas.par_iter().map(|&t| eval(t)).collect();
    let mut unchecked: Vec<bool> = vec![true; rows.len() - 1];
    for _ in 0..MAX_ROW_REFINEMENTS {
        let bad: Vec<bool> = (0..rows.len() - 1)
            .into_par_iter()
            .map(|i| {
                unchecked[i] && strip_strays(body, grid, &rows[i], &rows[i + 1], opts.chord_tol_mm)
            })
            .collect();
        if !bad.contains(&true) {
            break;
        }
        let (theta, rows_now) = (std::mem::take(thetas), std::mem::take(&mut rows));
        let mids: Vec<f64> = (0..bad.len())
            .filter(|&i| bad[i])
            .map(|i| 0.5 * (theta[i] + theta[i + 1]))
            .collect();
        let mut mid_rows: Vec<Vec<RowVertex>> = mids.par_iter().map(|&t| eval(t)).collect();
        let mut next_unchecked = Vec::with_capacity(bad.len() + mids.len());
        let mut mid_iter = mids.into_iter().zip(mid_rows.drain(..));
        for (i, row) in rows_now.into_iter().enumerate() {
            thetas.push(theta[i]);
            rows.push(row);
            if i < bad.len() {
                if bad[i] {
                    let (t, r) = mid_iter.next().expect("one middle row per bad strip");
                    thetas.push(t);
                    rows.push(r);
                    next_unchecked.extend([true, true]);
                } else {
                    next_unchecked.push(false);
                }
            }
        }
        unchecked = next_unchecked;
        let m = grid.loop_len() as u64;
        check_triangle_budget(2 * m * thetas.len() as u64, opts)?;
    }
    Ok(rows)
}

/// Whether some quad of the strip between rows `a` and `b` (outer wall,
/// aperture columns) strays from the surface by more than `tol` mm: its
/// diagonal (the shorter one, as the assembly splits it) or its edge along
/// θ, at the parameter midpoint.
fn strip_strays(body: &ShellBody, grid: &Grid, a: &[RowVertex], b: &[RowVertex], tol: f64) -> bool {
    let surface = body.outer();
    let ns = grid.s.len();
    let (s0, s1) = surface.s_range();
    let closed = body.closed();
    let period = s1 - s0;
    let (ta, tb) = (a[0].param.theta, b[0].param.theta);
    let tm = 0.5 * (ta + tb);
    let quads = if closed { ns } else { ns - 1 };
    // Points moved off the arc (a rounded corner) are not on the surface
    // sampled here: edges that end at one are left out, but a quad's
    // diagonal between two points on the arc is checked even when the
    // quad's other corner was moved (a point the union makes on it takes
    // the arc's parameters: terebra's read 0.22 mm off before).
    let on_arc = |row: &[RowVertex], j: usize| row[j].param.sheet != Sheet::Derived;
    (0..ns).any(|j| {
        let pa = a[j].p;
        let pd = b[j].p;
        let s = grid.s[j];
        if on_arc(a, j) && on_arc(b, j) && (0.5 * (pa + pd)).distance(surface.point(s, tm)) > tol {
            return true;
        }
        if j >= quads {
            return false;
        }
        let k = (j + 1) % ns;
        let (pb, pc) = (a[k].p, b[k].p);
        let sk = if k == 0 {
            grid.s[0] + period
        } else {
            grid.s[k]
        };
        let (mid, ends_on_arc) = if pa.distance_squared(pc) <= pb.distance_squared(pd) {
            (0.5 * (pa + pc), on_arc(a, j) && on_arc(b, k))
        } else {
            (0.5 * (pb + pd), on_arc(a, k) && on_arc(b, j))
        };
        ends_on_arc && mid.distance(surface.point(0.5 * (s + sk), tm)) > tol
    })
}

/// Puts `theta` into the sorted rows (replacing a row that is already
/// there to rounding) and returns its index.
fn insert_row(rows: &mut Vec<f64>, theta: f64) -> usize {
    let scale = (rows[rows.len() - 1] - rows[0]).abs().max(1.0);
    let k = rows.partition_point(|&t| t < theta);
    for j in [k.saturating_sub(1), k] {
        if j < rows.len() && (rows[j] - theta).abs() <= 1e-12 * scale {
            rows[j] = theta;
            return j;
        }
    }
    rows.insert(k, theta);
    k
}

/// The outer loop at the grid's parameters: arc samples, then the chord.
fn outer_loop(sec: &Section<'_>, grid: &Grid) -> Vec<RowVertex> {
    let ns = grid.s.len();
    let mut out = Vec::with_capacity(grid.loop_len());
    for (j, &s) in grid.s.iter().enumerate() {
        let (p, mut n) = sec.outer_arc(s);
        if sec.chord.is_some() && (j == 0 || j == ns - 1) {
            n = sec.corner_normal(s);
        }
        out.push(RowVertex {
            p,
            n,
            param: VertexParam {
                sheet: Sheet::Outer,
                s,
                theta: sec.theta,
            },
        });
    }
    for k in 1..=grid.chord_points {
        let lambda = chord_lambda(k, grid.chord_points);
        if let Some((p, n)) = sec.outer_chord(lambda) {
            out.push(RowVertex {
                p,
                n,
                param: VertexParam {
                    sheet: Sheet::OuterChord,
                    s: lambda,
                    theta: sec.theta,
                },
            });
        }
    }
    corners::round_chord_corners(&mut out, ns, sec);
    out
}

/// λ of the k-th of `n` points inside the chord (1-based).
fn chord_lambda(k: usize, n: usize) -> f64 {
    k as f64 / (n + 1) as f64
}

/// The inner loop at the grid's parameters, and the columns that fold onto
/// a corner: (column, corner column).
fn inner_loop(sec: &Section<'_>, grid: &Grid) -> Result<InnerLoop> {
    let ns = grid.s.len();
    let no_loop = || {
        Error::Geometry(format!(
            "the inner wall has no loop at θ = {:.4} inside the cavity",
            sec.theta
        ))
    };
    let corner_col = |side: usize| if side == 0 { 0 } else { ns as u32 - 1 };
    let trims = sec.inner.and_then(|i| i.trims);
    let mut out = Vec::with_capacity(grid.loop_len());
    let mut collapse = Vec::new();
    for (j, &s) in grid.s.iter().enumerate() {
        let (p, n) = sec.inner_arc(s).ok_or_else(no_loop)?;
        let is_corner = trims.is_some() && (j == 0 || j == ns - 1);
        let param = match (is_corner, trims) {
            (true, Some(t)) => {
                let trim = t[if j == 0 { 0 } else { 1 }];
                VertexParam {
                    sheet: if trim.reflex {
                        Sheet::InnerJoint
                    } else {
                        Sheet::InnerChord
                    },
                    s: if trim.reflex { s } else { trim.lambda },
                    theta: sec.theta,
                }
            }
            _ => VertexParam {
                sheet: Sheet::Inner,
                s,
                theta: sec.theta,
            },
        };
        if !is_corner && let Some(side) = sec.arc_trimmed_to(s) {
            collapse.push((j as u32, corner_col(side)));
        }
        out.push(RowVertex { p, n, param });
    }
    for k in 1..=grid.chord_points {
        let lambda = chord_lambda(k, grid.chord_points);
        let (p, n) = sec.inner_chord(lambda).ok_or_else(no_loop)?;
        if let Some(side) = sec.chord_trimmed_to(lambda) {
            collapse.push(((ns + k - 1) as u32, corner_col(side)));
        }
        out.push(RowVertex {
            p,
            n,
            param: VertexParam {
                sheet: Sheet::InnerChord,
                s: lambda,
                theta: sec.theta,
            },
        });
    }
    collapse.sort_unstable();
    Ok((out, collapse))
}

/// The mesh's per-vertex channels, filled as the rows are read.
struct Channels {
    positions: Vec<DVec3>,
    normals: Vec<DVec3>,
    params: Vec<VertexParam>,
}

impl Channels {
    fn with_capacity(n: usize) -> Channels {
        Channels {
            positions: Vec::with_capacity(n),
            normals: Vec::with_capacity(n),
            params: Vec::with_capacity(n),
        }
    }
    fn len(&self) -> usize {
        self.positions.len()
    }
    fn push(&mut self, v: &RowVertex) {
        self.positions.push(v.p);
        self.normals.push(v.n);
        self.params.push(v.param);
    }
    fn extend(&mut self, vs: &[RowVertex]) {
        for v in vs {
            self.push(v);
        }
    }
}

/// Sets the normal of each vertex in `vertices` to the area-weighted normal
/// of its triangles (one pass over the mesh).
fn area_weighted_normals(mesh: &Mesh, normals: &mut [DVec3], vertices: &[u32]) {
    let slot: HashMap<u32, usize> = vertices.iter().enumerate().map(|(k, &v)| (v, k)).collect();
    let mut acc = vec![DVec3::ZERO; vertices.len()];
    for &[a, b, c] in &mesh.triangles {
        let [pa, pb, pc] = [a, b, c].map(|k| mesh.positions[k as usize]);
        for v in [a, b, c] {
            if let Some(&k) = slot.get(&v) {
                acc[k] += (pb - pa).cross(pc - pa);
            }
        }
    }
    for (&v, n) in vertices.iter().zip(acc) {
        normals[v as usize] = n.normalize_or_zero();
    }
}

/// Drops vertices no triangle uses (collapsed apex and corner points),
/// with their attributes.
fn compact(mesh: &mut Mesh) {
    let triangles = std::mem::take(&mut mesh.triangles);
    let (uvs, materials) = (mesh.attributes.uvs.take(), mesh.attributes.materials.take());
    *mesh = mesh.sub_mesh(triangles);
    mesh.attributes.uvs = uvs;
    mesh.attributes.materials = materials;
}
