//! Printability checks against a printer profile: watertightness, wall
//! thickness, overhangs in the build orientation, build volume; the report
//! (terminal summary, JSON, HTML with a picture).
//!
//! ```text
//! Mesh (+ exact normals) ─► Bvh ─► watertight, thickness, overhang, volume ─► Report
//! ```

pub mod html;
pub mod options;
pub mod orient;
pub mod overhang;
pub mod picture;
pub mod report;
pub mod thickness;
pub mod volume;
pub mod watertight;

use crate::error::{Error, Result};
use crate::mesh::Mesh;
pub use crate::printer::Profile;
use glam::DVec3;
pub use report::{Origin, Report};

pub use options::*;

/// Checks a generated solid, with its exact analytic normals for the
/// thickness rays.
pub fn check_solid(
    solid: &crate::mesh::build::Solid,
    profile: &Profile,
    opts: &CheckOptions,
) -> Result<Report> {
    check_any(
        &solid.mesh,
        Some(solid.normals()),
        profile,
        opts,
        Origin::Generated,
    )
}

/// Runs every check. `exact_normals` (outward unit normals per vertex, zero
/// where undefined), when given, are used for the thickness rays.
pub fn check_mesh(
    mesh: &Mesh,
    exact_normals: Option<&[DVec3]>,
    profile: &Profile,
    opts: &CheckOptions,
) -> Result<Report> {
    check_any(mesh, exact_normals, profile, opts, Origin::Foreign)
}

fn check_any(
    mesh: &Mesh,
    exact_normals: Option<&[DVec3]>,
    profile: &Profile,
    opts: &CheckOptions,
    origin: Origin,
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
    let bvh = crate::mesh::bvh::Bvh::build(mesh);
    timings.bvh_s = clock.elapsed().as_secs_f64();

    let clock = std::time::Instant::now();
    let (mut watertight, mut flags) = watertight::analyse(mesh, &bvh);
    // A shell generated here is judged as its file will hold it
    // (`mesh::written`): clean in double precision, it can weld or cross
    // once rounded. A reader's mesh already is what its file held.
    if origin == Origin::Generated && watertight.ok && watertight.self_intersections == 0 {
        let written = crate::mesh::written::as_written(mesh);
        let (as_written, written_flags) =
            watertight::analyse(&written, &crate::mesh::bvh::Bvh::build(&written));
        if !as_written.ok || as_written.self_intersections > 0 {
            (watertight, flags) = (as_written, written_flags);
        }
    }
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
        origin,
    }))
}
