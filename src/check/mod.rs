//! Printability checks against a printer profile: watertightness, wall
//! thickness, overhangs in the build orientation, build volume; the report
//! (terminal summary, JSON, HTML with a picture).
//!
//! ```text
//! Mesh (+ exact normals) ─► Bvh ─► watertight, thickness, overhang, volume ─► Report
//! ```

pub mod bvh;
pub mod html;
pub mod input;
pub mod intersect;
pub mod orient;
pub mod overhang;
pub mod profile;
pub mod render;
pub mod report;
pub mod thickness;
pub mod volume;
pub mod watertight;

use crate::error::{Error, Result};
use crate::mesh::Mesh;
use glam::DVec3;
pub use profile::Profile;
pub use report::Report;

// Tolerances of the checks, in one place.

/// A triangle is degenerate when twice its area is at most this fraction of
/// its longest edge squared (zero-area needles and repeated vertices).
pub const DEGENERATE_REL_AREA: f64 = 1e-12;
/// Findings kept per kind in the report (all are counted).
pub const MAX_FINDINGS_PER_KIND: usize = 100;
/// Thin regions listed in the report (all are counted).
pub const MAX_REGIONS: usize = 20;
/// Rays ignore hits closer than this fraction of the part's diagonal.
pub const RAY_T_MIN_REL: f64 = 1e-9;
/// How far (fraction of the part's diagonal) the outward ray looks for the
/// surface of another part a vertex may be buried in (overlapping whorls).
pub const BURIED_PROBE_REL: f64 = 0.1;
/// A wall counts as thin below the profile's minimum less this, so chordal
/// error of a tessellation built exactly at the minimum does not fail it.
pub const THIN_TOLERANCE_MM: f64 = 0.01;
/// Triangles whose centroid is this close to the lowest point rest on the
/// bed and are not overhangs.
pub const BED_CONTACT_MM: f64 = 0.05;
/// Direction of the rays that count winding numbers (irrational-ish, so it
/// seldom passes through edges).
pub const WINDING_RAY_DIR: [f64; 3] = [
    0.301_511_344_577_763_6,
    0.421_637_021_355_784,
    0.855_073_879_346_243,
];
/// Fibonacci-sphere directions tried by `--orient auto` (plus the 6 axes).
pub const ORIENT_SAMPLES: usize = 200;
/// Local refinement steps after the sphere.
pub const ORIENT_REFINE_STEPS: usize = 8;
/// The search scores about this many triangles per direction (a stride);
/// the chosen orientation is then scored on all.
pub const ORIENT_SEARCH_TRIANGLES: usize = 200_000;
/// Overhang areas within this fraction of the surface area tie.
pub const ORIENT_TIE_REL: f64 = 1e-3;

/// How to choose the build orientation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Orient {
    /// As modelled: +Z up.
    AsIs,
    /// Search for the least overhang area (ties: the lower part).
    Auto,
    /// This direction (model coordinates) up.
    Up(DVec3),
}

#[derive(Debug, Clone)]
pub struct CheckOptions {
    /// What was checked (file name or preset), for the report.
    pub input: String,
    pub orient: Orient,
}

impl CheckOptions {
    pub fn new(input: impl Into<String>) -> Self {
        CheckOptions {
            input: input.into(),
            orient: Orient::AsIs,
        }
    }
}

/// Checks a generated solid, with its exact analytic normals for the
/// thickness rays.
pub fn check_solid(
    solid: &crate::solid::Solid,
    profile: &Profile,
    opts: &CheckOptions,
) -> Result<Report> {
    check_mesh(&solid.mesh, Some(&solid.normals), profile, opts)
}

/// Runs every check. `exact_normals` (outward unit normals per vertex, zero
/// where undefined), when given, are used for the thickness rays.
pub fn check_mesh(
    mesh: &Mesh,
    exact_normals: Option<&[DVec3]>,
    profile: &Profile,
    opts: &CheckOptions,
) -> Result<Report> {
    if mesh.triangles.is_empty() {
        return Err(Error::Geometry(format!(
            "{}: the mesh has no triangles",
            opts.input
        )));
    }
    if let Some(t) = mesh
        .triangles
        .iter()
        .position(|t| t.iter().any(|&v| v as usize >= mesh.positions.len()))
    {
        return Err(Error::Geometry(format!(
            "{}: triangle {t} refers to a vertex that does not exist",
            opts.input
        )));
    }
    if let Some(n) = exact_normals
        && n.len() != mesh.positions.len()
    {
        return Err(Error::Geometry(format!(
            "{} normals given for {} vertices",
            n.len(),
            mesh.positions.len()
        )));
    }
    let mut timings = report::Timings::default();
    let clock = std::time::Instant::now();
    let bvh = bvh::Bvh::build(mesh);
    timings.bvh_s = clock.elapsed().as_secs_f64();

    let clock = std::time::Instant::now();
    let (watertight, flags) = watertight::analyse(mesh, &bvh);
    timings.watertight_s = clock.elapsed().as_secs_f64();

    let clock = std::time::Instant::now();
    let vf = thickness::VertexFaces::build(mesh);
    let (thickness, per_vertex) = thickness::measure(
        mesh,
        &bvh,
        &vf,
        exact_normals,
        profile.min_wall_mm,
        watertight.self_intersections > 0,
    );
    timings.thickness_s = clock.elapsed().as_secs_f64();

    let clock = std::time::Instant::now();
    let geom = overhang::TriangleGeometry::new(mesh);
    let max_rad = profile.overhang_max_rad();
    let as_is = overhang::score(mesh, &geom, DVec3::Z, max_rad, 1);
    let (chosen, searched) = match opts.orient {
        Orient::AsIs => (as_is, 0),
        Orient::Up(up) => (overhang::score(mesh, &geom, up, max_rad, 1), 0),
        Orient::Auto => {
            let s = orient::search(mesh, &geom, max_rad);
            (s.best, s.searched)
        }
    };
    let overhang_flags = overhang::flags(mesh, &geom, chosen.up, max_rad);
    let total_area = geom.total_area();
    timings.overhang_s = clock.elapsed().as_secs_f64();

    let fit = volume::fit(mesh, chosen.up, &profile.build_volume);
    let detail = report::Detail {
        thickness: per_vertex,
        overhang: overhang_flags,
        intersecting: flags.intersecting,
        up: chosen.up,
    };
    Ok(Report::assemble(report::Parts {
        mesh,
        profile,
        opts,
        watertight,
        thickness,
        as_is,
        chosen,
        searched,
        total_area,
        fit,
        detail,
        timings,
    }))
}
