//! Printability checks (issue 4): known answers for thickness, overhang and
//! watertightness, and the `check` command's exit codes on bad input.

use glam::DVec3;
use shellprint::check::{self, CheckOptions, Orient, Profile};
use shellprint::mesh::Mesh;
use shellprint::printer as profile;
use std::path::Path;
use std::process::Command;

mod shapes;
use shapes::{cuboid, icosphere, scaled};

/// Hollow sphere: outer radius `r_out`, wall `t`, inner wall facing the cavity.
fn spherical_shell(r_out: f64, t: f64, levels: u32) -> Mesh {
    let mut m = scaled(icosphere(levels), r_out, DVec3::new(0.0, 0.0, r_out));
    let mut inner = scaled(icosphere(levels), r_out - t, DVec3::new(0.0, 0.0, r_out));
    inner.flip();
    m.append(&inner);
    m
}

/// Closed cone with `n` sides: apex at the origin, axis +Z, top disc at `h`
/// of radius `r` (tip down). `flip_up` turns it over (tip up, base on z = 0).
fn cone(r: f64, h: f64, n: u32, tip_up: bool) -> Mesh {
    let mut m = Mesh::default();
    m.positions.push(DVec3::ZERO); // apex
    m.positions.push(DVec3::new(0.0, 0.0, h)); // centre of the disc
    for i in 0..n {
        let a = std::f64::consts::TAU * i as f64 / n as f64;
        m.positions.push(DVec3::new(r * a.cos(), r * a.sin(), h));
    }
    for i in 0..n {
        let (a, b) = (2 + i, 2 + (i + 1) % n);
        m.triangles.push([0, b, a]); // lateral, facing out and down
        m.triangles.push([1, a, b]); // disc, facing up
    }
    if tip_up {
        for p in &mut m.positions {
            p.z = h - p.z;
        }
        m.flip();
    }
    m
}

fn load(name: &str) -> Profile {
    profile::load(name).unwrap()
}

fn run_check(mesh: &Mesh, profile: &Profile, orient: Orient) -> check::Report {
    let opts = CheckOptions {
        input: "test".into(),
        orient,
    };
    check::check_mesh(mesh, None, profile, &opts).unwrap()
}

fn with_min_wall(name: &str, min_wall_mm: f64) -> Profile {
    let mut p = load(name);
    p.min_wall_mm = min_wall_mm;
    p
}

#[test]
fn spherical_shell_measures_its_thickness_within_one_percent() {
    let t = 3.0;
    let mesh = spherical_shell(20.0, t, 5);
    let r = run_check(&mesh, &load("hp-mjf-color"), Orient::AsIs);
    assert!(r.watertight.ok, "{:?}", r.watertight);
    assert_eq!(r.watertight.shells, 2);
    assert_eq!(r.watertight.inward_shells, 0);
    let th = &r.thickness;
    assert_eq!(th.measured_vertices, mesh.positions.len());
    for v in [th.min_mm.unwrap(), th.p1_mm.unwrap(), th.p50_mm.unwrap()] {
        assert!((v - t).abs() < 0.01 * t, "measured {v}, expected {t}");
    }
    // Every vertex, not just the summary.
    for (v, &x) in r.detail.thickness.iter().enumerate() {
        assert!((x - t).abs() < 0.01 * t, "vertex {v}: {x}");
    }
    assert!(r.pass, "{}", r.summary());
}

#[test]
fn thin_spherical_shell_fails_with_one_region_covering_it() {
    let mesh = spherical_shell(20.0, 2.0, 4);
    let r = run_check(&mesh, &load("sandstone-cjp"), Orient::AsIs);
    assert!(!r.pass);
    let th = &r.thickness;
    assert_eq!(th.below_min_vertices, mesh.positions.len());
    // Outer and inner wall are two regions (not connected by edges).
    assert_eq!(th.region_count, 2);
    let area: f64 = th.regions.iter().map(|g| g.area_mm2).sum();
    let expect = mesh.area();
    assert!((area - expect).abs() < 1e-6 * expect, "{area} vs {expect}");
    assert!(
        r.failures
            .iter()
            .any(|f| f.contains("thinner than 3.00 mm")),
        "{:?}",
        r.failures
    );
}

/// A wall of two layers with an air gap between them (four nested spheres:
/// 20 outward, then the gap's two sides inward and outward, 17 inward):
/// across a 10 µm gap, far below any process's resolution, the outer
/// surface's wall is both layers (3 mm); across a 0.2 mm gap it is the
/// outer layer alone (1.5 mm).
#[test]
fn a_micro_gap_inside_a_wall_does_not_end_it_a_real_gap_does() {
    let wall_across = |gap: f64| {
        let outer = scaled(icosphere(4), 20.0, DVec3::ZERO);
        let n_outer = outer.positions.len();
        let mut mesh = outer;
        let mut gap_top = scaled(icosphere(4), 18.5, DVec3::ZERO);
        gap_top.flip();
        mesh.append(&gap_top);
        mesh.append(&scaled(icosphere(4), 18.5 - gap, DVec3::ZERO));
        let mut cavity = scaled(icosphere(4), 17.0, DVec3::ZERO);
        cavity.flip();
        mesh.append(&cavity);
        let r = run_check(&mesh, &with_min_wall("hp-mjf-color", 2.5), Orient::AsIs);
        let outer_walls = &r.detail.thickness[..n_outer];
        outer_walls.iter().copied().fold(f64::INFINITY, f64::min)
    };
    let micro = wall_across(0.01);
    assert!((micro - 3.0).abs() < 0.03, "across 10 µm: {micro}");
    let real = wall_across(0.2);
    assert!((real - 1.5).abs() < 0.03, "across 0.2 mm: {real}");
}

#[test]
fn local_thin_spot_is_one_region_at_the_right_place() {
    // Push the inner sphere off-centre: thinnest at the top.
    let mut mesh = scaled(icosphere(4), 20.0, DVec3::ZERO);
    let mut inner = scaled(icosphere(4), 17.0, DVec3::new(0.0, 0.0, 2.0));
    inner.flip();
    mesh.append(&inner);
    let r = run_check(&mesh, &with_min_wall("fdm-pla-0.4", 1.5), Orient::AsIs);
    let th = &r.thickness;
    assert!((th.min_mm.unwrap() - 1.0).abs() < 0.02, "{:?}", th.min_mm);
    assert_eq!(th.region_count, 2, "{:?}", th.regions); // a cap on each wall
    for g in &th.regions {
        assert!(g.centroid_mm[2] > 15.0, "{g:?}");
        assert!(g.min_mm < 1.05);
    }
}

#[test]
fn exact_normals_are_used_when_given() {
    let mesh = spherical_shell(20.0, 3.0, 3);
    let c = DVec3::new(0.0, 0.0, 20.0);
    let n_outer = mesh.positions.len() / 2;
    let normals: Vec<DVec3> = mesh
        .positions
        .iter()
        .enumerate()
        .map(|(i, &p)| {
            let radial = (p - c).normalize();
            if i < n_outer { radial } else { -radial }
        })
        .collect();
    let opts = CheckOptions::new("exact");
    let r = check::check_mesh(&mesh, Some(&normals), &load("hp-mjf-color"), &opts).unwrap();
    assert_eq!(r.thickness.normals, "analytic");
    assert!((r.thickness.p50_mm.unwrap() - 3.0).abs() < 0.03);
    // A wrong-length slice is an error, not a silent fallback.
    assert!(check::check_mesh(&mesh, Some(&normals[1..]), &load("hp-mjf-color"), &opts).is_err());
    // An exact normal more than 30° off the mesh's own is a crease's (one
    // of two surfaces'): that vertex is measured along the mesh's normal.
    // Along the tilted one its ray would cross the 3 mm wall obliquely,
    // about 4.2 mm (45°).
    let mut tilted = normals.clone();
    let n0 = tilted[0];
    let side = n0.any_orthonormal_vector();
    tilted[0] = (n0 + side).normalize();
    let r = check::check_mesh(&mesh, Some(&tilted), &load("hp-mjf-color"), &opts).unwrap();
    let t0 = r.detail.thickness[0];
    assert!((t0 - 3.0).abs() < 0.05, "vertex 0 read {t0}");
}

/// A 3 mm wall's flat end meeting its outer face at a right angle, the end
/// chamfered 0.3 mm down over its inner half (a prism over the convex
/// pentagon below, 10 mm tall). At the edge vertex v = (3, 0, 5) the exact
/// normal given is the outer face's, tilted 2° towards the end: its ray
/// runs just under the end face and leaves through the chamfer at x ≈ 1.18
/// (1.82 mm), although the end is a 3 mm wall. The end's own face lies 88°
/// off that normal: v is on a sharp edge, and is measured along its
/// area-weighted normal (15° towards the end: the outer face's triangles
/// are 55 mm² against the end's 15), whose ray passes under the chamfer to
/// the far face, 3 / cos 15° = 3.11 mm.
#[test]
fn an_exact_normal_along_a_sharp_edges_face_is_not_used() {
    let pentagon = [
        DVec3::new(0.0, -5.5, 0.0),
        DVec3::new(3.0, -5.5, 0.0),
        DVec3::new(3.0, 0.0, 0.0),
        DVec3::new(1.5, 0.0, 0.0),
        DVec3::new(0.0, -0.3, 0.0),
    ];
    let up = DVec3::new(0.0, 0.0, 10.0);
    // Bottom ring 0..5, top ring 5..10, v = 10.
    let mut positions: Vec<DVec3> = pentagon.to_vec();
    positions.extend(pentagon.iter().map(|&p| p + up));
    positions.push(DVec3::new(3.0, 0.0, 5.0));
    let (b, t, v) = (|i: u32| i, |i: u32| i + 5, 10u32);
    let mut triangles = vec![];
    for i in 1..4 {
        triangles.push([b(0), b(i + 1), b(i)]);
        triangles.push([t(0), t(i), t(i + 1)]);
    }
    for (i, j) in [(0, 1), (3, 4), (4, 0)] {
        triangles.push([b(i), b(j), t(j)]);
        triangles.push([b(i), t(j), t(i)]);
    }
    // The outer face (edge 1–2) and the end (edge 2–3), fanned from v on
    // the vertical edge at corner 2.
    triangles.extend([[v, t(2), t(1)], [v, t(1), b(1)], [v, b(1), b(2)]]);
    triangles.extend([[v, b(2), b(3)], [v, b(3), t(3)], [v, t(3), t(2)]]);
    let mesh = Mesh::new(positions, triangles);
    let tilt = 2f64.to_radians();
    let mut normals = vec![DVec3::ZERO; mesh.positions.len()];
    normals[v as usize] = DVec3::new(tilt.cos(), tilt.sin(), 0.0);
    let opts = CheckOptions::new("edge");
    let r = check::check_mesh(&mesh, Some(&normals), &load("sandstone-cjp"), &opts).unwrap();
    assert!(r.watertight.ok, "{:?}", r.watertight.findings);
    assert!((r.mesh.volume_mm3 - (3.0 * 5.5 - 0.5 * 1.5 * 0.3) * 10.0).abs() < 1e-9);
    let read = r.detail.thickness[v as usize];
    let along_mesh_normal = 3.0 / (15.0f64 / 55.0).atan().cos();
    assert!(
        (read - along_mesh_normal).abs() < 1e-6,
        "v read {read}, not {along_mesh_normal}"
    );
}

fn polygonal_cone_lateral_area(r: f64, h: f64, n: u32) -> f64 {
    let half = std::f64::consts::PI / n as f64;
    let chord = 2.0 * r * half.sin();
    let slant = (h * h + (r * half.cos()).powi(2)).sqrt();
    n as f64 * 0.5 * chord * slant
}

#[test]
fn cone_overhang_area_matches_the_formula() {
    let h = 10.0;
    let beta = 60f64.to_radians(); // surface 60° from the vertical, limit 45°
    let r = h * beta.tan();
    let n = 720;
    let mesh = cone(r, h, n, false);
    let rep = run_check(&mesh, &load("fdm-pla-0.4"), Orient::AsIs);
    assert!(rep.watertight.ok, "{:?}", rep.watertight.findings);
    let formula = std::f64::consts::PI * r * (r * r + h * h).sqrt();
    let got = rep.overhang.chosen.overhang_area_mm2;
    assert!(
        (got - formula).abs() < 1e-3 * formula,
        "{got} vs π r s = {formula}"
    );
    assert!((got - polygonal_cone_lateral_area(r, h, n)).abs() < 1e-9 * formula);
    // Overhangs warn; they do not fail the part.
    assert!(rep.pass, "{}", rep.summary());

    // Steeper than the limit: no overhang. Upright on its base: none either
    // (the base rests on the bed).
    let steep = cone(h * 30f64.to_radians().tan(), h, n, false);
    assert_eq!(
        run_check(&steep, &load("fdm-pla-0.4"), Orient::AsIs)
            .overhang
            .chosen
            .overhang_area_mm2,
        0.0
    );
    let upright = cone(r, h, n, true);
    assert_eq!(
        run_check(&upright, &load("fdm-pla-0.4"), Orient::AsIs)
            .overhang
            .chosen
            .overhang_area_mm2,
        0.0
    );
    // Powder beds have no overhang limit.
    let powder = run_check(&mesh, &load("sandstone-cjp"), Orient::AsIs);
    assert_eq!(powder.overhang.max_deg, None);
    assert_eq!(powder.overhang.chosen.overhang_area_mm2, 0.0);
}

#[test]
fn auto_orientation_turns_the_cone_onto_its_base_and_reports_both() {
    let h = 10.0;
    let r = h * 60f64.to_radians().tan();
    let mesh = cone(r, h, 360, false);
    let rep = run_check(&mesh, &load("fdm-pla-0.4"), Orient::Auto);
    let o = &rep.overhang;
    assert_eq!(o.orientation, "auto");
    assert!(o.searched > 200);
    assert!(o.chosen.overhang_area_mm2 < 1e-9, "{:?}", o.chosen);
    assert!(
        (DVec3::from_array(o.chosen.up) + DVec3::Z).length() < 1e-9,
        "{:?}",
        o.chosen.up
    );
    assert!((o.chosen.height_mm - h).abs() < 1e-9);
    let formula = std::f64::consts::PI * r * (r * r + h * h).sqrt();
    assert!((o.as_is.overhang_area_mm2 - formula).abs() < 1e-3 * formula);
    assert!(rep.summary().contains("as modelled"));
}

#[test]
fn auto_orientation_ties_go_to_the_lower_part() {
    // A 10 × 20 × 60 box has no overhang in any axis orientation: lowest is
    // lying on its largest face (height 10, along x).
    let m = cuboid(DVec3::ZERO, DVec3::new(10.0, 20.0, 60.0));
    assert!(m.signed_volume() > 0.0);
    let rep = run_check(&m, &load("fdm-pla-0.4"), Orient::Auto);
    assert!(rep.watertight.ok);
    assert_eq!(rep.overhang.chosen.overhang_area_mm2, 0.0);
    assert!(
        (rep.overhang.chosen.height_mm - 10.0).abs() < 1e-9,
        "{:?}",
        rep.overhang.chosen
    );
    assert!((rep.overhang.as_is.height_mm - 60.0).abs() < 1e-9);
}

#[test]
fn build_volume_says_by_how_much_it_does_not_fit() {
    let mesh = scaled(icosphere(2), 150.0, DVec3::new(0.0, 0.0, 150.0)); // 300 mm across
    let rep = run_check(&mesh, &load("sandstone-cjp"), Orient::AsIs);
    let b = &rep.build_volume;
    assert!(!b.fits);
    // The icosphere's extent along each axis is its full 300 mm diameter
    // (vertices on the axes for level ≥ 1? not all): compare with the bounds.
    let (lo, hi) = mesh.bounds().unwrap();
    let size = hi - lo;
    assert!(
        (b.excess_mm[0] - (size.x - 254.0).max(0.0)).abs() < 1e-9,
        "{b:?}"
    );
    assert_eq!(b.excess_mm[1], 0.0);
    assert!((b.excess_mm[2] - (size.z - 203.0)).abs() < 1e-9);
    assert!(!rep.pass);
    assert!(rep.failures.iter().any(|f| f.contains("does not fit")));
    // Turned 90° about z when that is what fits.
    let long = scaled(icosphere(1), 1.0, DVec3::ZERO);
    let long = Mesh {
        positions: long
            .positions
            .iter()
            .map(|p| DVec3::new(p.x * 180.0, p.y * 100.0, p.z * 50.0))
            .collect(),
        triangles: long.triangles,
        ..Default::default()
    };
    let b = run_check(&long, &load("sandstone-cjp"), Orient::AsIs).build_volume;
    assert!(b.fits && b.rotated_90, "{b:?}");
}

// ---- watertightness: each defect alone, then all together ----

fn base() -> Mesh {
    scaled(icosphere(2), 10.0, DVec3::new(0.0, 0.0, 10.0))
}

fn tetra_through_surface(m: &mut Mesh) {
    // A small closed tetrahedron straddling the sphere's surface at the top.
    let c = DVec3::new(0.0, 0.0, 20.0);
    let t = Mesh {
        positions: vec![
            c + DVec3::new(0.0, 0.0, 2.0),
            c + DVec3::new(2.0, 0.0, -2.0),
            c + DVec3::new(-1.0, 1.7, -2.0),
            c + DVec3::new(-1.0, -1.7, -2.0),
        ],
        triangles: vec![[0, 1, 2], [0, 2, 3], [0, 3, 1], [1, 3, 2]],
        ..Default::default()
    };
    assert!(t.signed_volume() > 0.0);
    m.append(&t);
}

fn kinds(r: &check::Report) -> [usize; 6] {
    let w = &r.watertight;
    [
        w.open_edges,
        w.misoriented_edges,
        w.self_intersections,
        w.duplicate_faces,
        w.nonmanifold_edges,
        w.inward_shells,
    ]
}

fn found(r: &check::Report, kind: check::watertight::FindingKind, triangle: u32) -> bool {
    r.watertight
        .findings
        .iter()
        .any(|f| f.kind == kind && f.triangles.contains(&triangle))
}

#[test]
fn clean_sphere_has_no_findings() {
    let r = run_check(&base(), &load("fdm-pla-0.4"), Orient::AsIs);
    assert_eq!(kinds(&r), [0; 6]);
    assert!(r.watertight.ok && r.watertight.findings.is_empty());
    assert_eq!(r.watertight.euler_characteristic, 2);
}

#[test]
fn a_hole_alone_is_found_where_it_is() {
    use check::watertight::FindingKind::*;
    let mut m = base();
    let removed = m.triangles.remove(17);
    let r = run_check(&m, &load("fdm-pla-0.4"), Orient::AsIs);
    assert_eq!(kinds(&r), [3, 0, 0, 0, 0, 0]);
    assert!(!r.pass);
    // Each open edge is an edge of the removed triangle.
    for f in r.watertight.findings.iter().filter(|f| f.kind == OpenEdge) {
        assert!(f.vertices.iter().all(|v| removed.contains(v)), "{f:?}");
    }
}

#[test]
fn a_flipped_triangle_alone_is_found() {
    use check::watertight::FindingKind::*;
    let mut m = base();
    m.triangles[40].swap(0, 1);
    let r = run_check(&m, &load("fdm-pla-0.4"), Orient::AsIs);
    assert_eq!(kinds(&r), [0, 3, 0, 0, 0, 0]);
    assert!(found(&r, MisorientedEdge, 40));
    assert!(!r.pass);
}

#[test]
fn intersecting_triangles_alone_are_found() {
    use check::watertight::FindingKind::*;
    let mut m = base();
    let first_tetra = m.triangles.len() as u32;
    tetra_through_surface(&mut m);
    let r = run_check(&m, &load("fdm-pla-0.4"), Orient::AsIs);
    let k = kinds(&r);
    assert!(k[2] > 0, "{k:?}");
    assert_eq!([k[0], k[1], k[3], k[4]], [0, 0, 0, 0]);
    assert_eq!(r.watertight.shells, 2);
    assert!((first_tetra..first_tetra + 4).any(|t| found(&r, SelfIntersection, t)));
    // A "should not" of 3MF: a warning, the mesh stays watertight.
    assert!(r.watertight.ok);
    assert!(
        r.warnings.iter().any(|w| w.contains("intersect")),
        "{:?}",
        r.warnings
    );
}

#[test]
fn a_duplicated_face_alone_is_found() {
    use check::watertight::FindingKind::*;
    let mut m = base();
    m.triangles.push(m.triangles[5]);
    let r = run_check(&m, &load("fdm-pla-0.4"), Orient::AsIs);
    let k = kinds(&r);
    assert_eq!(k[3], 1);
    assert_eq!([k[0], k[1], k[2]], [0, 0, 0], "{k:?}");
    assert!(found(&r, DuplicateFace, 5));
    assert!(!r.pass);
}

#[test]
fn inward_normals_are_found() {
    let mut m = base();
    m.flip();
    let r = run_check(&m, &load("fdm-pla-0.4"), Orient::AsIs);
    assert_eq!(kinds(&r), [0, 0, 0, 0, 0, 1]);
    // The hollow sphere's cavity faces inward by design: no finding.
    let shell = spherical_shell(20.0, 3.0, 2);
    assert_eq!(
        run_check(&shell, &load("fdm-pla-0.4"), Orient::AsIs)
            .watertight
            .inward_shells,
        0
    );
    // But a cavity facing outward is one.
    let mut bad = scaled(icosphere(2), 20.0, DVec3::ZERO);
    bad.append(&scaled(icosphere(2), 17.0, DVec3::ZERO));
    assert_eq!(
        run_check(&bad, &load("fdm-pla-0.4"), Orient::AsIs)
            .watertight
            .inward_shells,
        1
    );
}

#[test]
fn degenerate_triangles_warn() {
    let mut m = base();
    let [a, b, _] = m.triangles[0];
    let mid = (m.positions[a as usize] + m.positions[b as usize]) * 0.5;
    m.positions.push(mid);
    let v = m.positions.len() as u32 - 1;
    m.triangles.push([a, b, v]);
    m.triangles.push([b, a, v]);
    let r = run_check(&m, &load("fdm-pla-0.4"), Orient::AsIs);
    assert_eq!(r.watertight.degenerate_triangles, 2);
    assert!(r.warnings.iter().any(|w| w.contains("degenerate")));
}

#[test]
fn all_defects_together_are_each_flagged() {
    use check::watertight::FindingKind::*;
    let mut m = base();
    m.triangles.remove(17); // hole
    m.triangles[40].swap(0, 1); // flipped (index 40 after the removal)
    m.triangles.push(m.triangles[60]); // duplicated face
    let first_tetra = m.triangles.len() as u32;
    tetra_through_surface(&mut m);
    let r = run_check(&m, &load("fdm-pla-0.4"), Orient::AsIs);
    let k = kinds(&r);
    assert!(k[0] >= 3 && k[1] >= 3 && k[2] > 0 && k[3] == 1, "{k:?}");
    assert!(found(&r, MisorientedEdge, 40));
    assert!(found(&r, DuplicateFace, 60));
    assert!((first_tetra..first_tetra + 4).any(|t| found(&r, SelfIntersection, t)));
    assert!(r.watertight.findings.iter().any(|f| f.kind == OpenEdge));
    assert!(!r.pass);
    assert!(r.failures.len() >= 3, "{:?}", r.failures);
    assert!(
        r.warnings.iter().any(|w| w.contains("intersect")),
        "{:?}",
        r.warnings
    );
}

// ---- the command ----

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_shellprint"))
}

fn write_binary_stl(path: &Path, m: &Mesh) {
    shellprint::mesh::io::stl::write_stl(m, path).unwrap();
}

fn write_3mf(path: &Path, m: &Mesh) {
    use std::io::Write;
    let f = std::fs::File::create(path).unwrap();
    let mut z = zip::ZipWriter::new(f);
    let opt = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    z.start_file("[Content_Types].xml", opt).unwrap();
    z.write_all(br#"<?xml version="1.0" encoding="UTF-8"?><Types xmlns="http://schemas.openxmlformats.org/package/2006/content-types"><Default Extension="rels" ContentType="application/vnd.openxmlformats-package.relationships+xml"/><Default Extension="model" ContentType="application/vnd.ms-package.3dmanufacturing-3dmodel+xml"/></Types>"#).unwrap();
    z.start_file("_rels/.rels", opt).unwrap();
    z.write_all(br#"<?xml version="1.0" encoding="UTF-8"?><Relationships xmlns="http://schemas.openxmlformats.org/package/2006/relationships"><Relationship Target="/3D/model.model" Id="rel0" Type="http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel"/></Relationships>"#).unwrap();
    z.start_file("3D/model.model", opt).unwrap();
    let mut x = String::from(
        r#"<?xml version="1.0" encoding="UTF-8"?><model unit="centimeter" xmlns="http://schemas.microsoft.com/3dmanufacturing/core/2015/02"><resources><object id="1" type="model"><mesh><vertices>"#,
    );
    for p in &m.positions {
        // Written in centimetres: the reader must scale back to mm.
        x.push_str(&format!(
            r#"<vertex x="{}" y="{}" z="{}"/>"#,
            p.x / 10.0,
            p.y / 10.0,
            p.z / 10.0
        ));
    }
    x.push_str("</vertices><triangles>");
    for t in &m.triangles {
        x.push_str(&format!(
            r#"<triangle v1="{}" v2="{}" v3="{}"/>"#,
            t[0], t[1], t[2]
        ));
    }
    x.push_str(r#"</triangles></mesh></object></resources><build><item objectid="1" transform="1 0 0 0 1 0 0 0 1 0 0 0.5"/></build></model>"#);
    z.write_all(x.as_bytes()).unwrap();
    z.finish().unwrap();
}

#[test]
fn command_passes_fails_and_writes_json_and_html() {
    let dir = tempfile::tempdir().unwrap();
    let stl = dir.path().join("shell.stl");
    write_binary_stl(&stl, &spherical_shell(20.0, 2.0, 3));
    let html = dir.path().join("r.html");
    let out = bin()
        .args([
            "check",
            stl.to_str().unwrap(),
            "--profile",
            "hp-mjf-color",
            "--json",
            "--report",
        ])
        .arg(&html)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["schema"], "shellprint-check/1");
    assert_eq!(v["pass"], true);
    assert_eq!(v["watertight"]["shells"], 2);
    let min = v["thickness"]["min_mm"].as_f64().unwrap();
    assert!((min - 2.0).abs() < 0.05, "{min}");
    let page = std::fs::read_to_string(&html).unwrap();
    assert!(
        page.contains("data:image/png;base64,iVBORw0KGgo"),
        "no PNG in the page"
    );

    let out = bin()
        .args(["check", stl.to_str().unwrap(), "--profile", "sandstone-cjp"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("FAIL: walls thinner than 3.00 mm"), "{text}");
    assert!(text.contains("1. "), "regions listed: {text}");
}

#[test]
fn three_mf_and_ascii_stl_read_like_binary_stl() {
    let dir = tempfile::tempdir().unwrap();
    let m = spherical_shell(20.0, 2.0, 2);
    let p3 = dir.path().join("shell.3mf");
    write_3mf(&p3, &m);
    let from_3mf = shellprint::mesh::io::read::load_mesh(&p3).unwrap();
    assert_eq!(from_3mf.triangles, m.triangles);
    let lifted = m.positions[7] + DVec3::new(0.0, 0.0, 5.0); // 0.5 cm translation
    assert!((from_3mf.positions[7] - lifted).length() < 1e-9);

    let ascii = dir.path().join("a.stl");
    let mut s = String::from("solid test\n");
    for t in 0..m.triangles.len() {
        let [a, b, c] = m.triangle(t);
        s.push_str("facet normal 0 0 0\nouter loop\n");
        for p in [a, b, c] {
            s.push_str(&format!(
                "vertex {} {} {}\n",
                p.x as f32, p.y as f32, p.z as f32
            ));
        }
        s.push_str("endloop\nendfacet\n");
    }
    s.push_str("endsolid test\n");
    std::fs::write(&ascii, &s).unwrap();
    let a = shellprint::mesh::io::read::load_mesh(&ascii).unwrap();
    assert_eq!(a.triangles.len(), m.triangles.len());
    assert_eq!(a.positions.len(), m.positions.len()); // welded
    assert!(a.topology().is_closed_oriented());

    // Truncated ASCII: cut in the middle of a facet.
    let cut = dir.path().join("cut.stl");
    std::fs::write(&cut, &s[..s.len() / 2]).unwrap();
    let e = shellprint::mesh::io::read::load_mesh(&cut).unwrap_err();
    assert!(e.is_user_input());
    assert!(e.to_string().contains("cut.stl"), "{e}");
}

#[test]
fn bad_input_exits_2_with_a_clear_message() {
    let dir = tempfile::tempdir().unwrap();
    let good = dir.path().join("good.stl");
    write_binary_stl(&good, &base());
    let bytes = std::fs::read(&good).unwrap();

    let truncated = dir.path().join("truncated.stl");
    std::fs::write(&truncated, &bytes[..bytes.len() - 30]).unwrap();
    let tiny = dir.path().join("tiny.stl");
    std::fs::write(&tiny, &bytes[..40]).unwrap();
    let garbage3mf = dir.path().join("garbage.3mf");
    std::fs::write(&garbage3mf, b"PK\x03\x04 this is not a zip").unwrap();
    let cut3mf = dir.path().join("cut.3mf");
    write_3mf(&cut3mf, &base());
    let b3 = std::fs::read(&cut3mf).unwrap();
    std::fs::write(&cut3mf, &b3[..b3.len() / 2]).unwrap();
    let missing = dir.path().join("missing.stl");
    // A format shellprint writes but does not read (a PLY's header read as
    // an STL's announced 1.7 billion triangles).
    let ply = dir.path().join("shell.ply");
    std::fs::write(&ply, b"ply\nformat binary_little_endian 1.0\nend_header\n").unwrap();
    let bad_profile = dir.path().join("bad.toml");
    std::fs::write(
        &bad_profile,
        "name = \"x\"\nprocess = \"fdm\"\nmin_wall_mm = 1\nnozzle = 3\n",
    )
    .unwrap();

    let bad_layer = dir.path().join("bad_layer.toml");
    std::fs::write(
        &bad_layer,
        "name = \"x\"\nprocess = \"resin\"\nmin_wall_mm = 1\nlayer_mm = -0.05\n[build_volume]\nx_mm = 100\ny_mm = 100\nz_mm = 100\n",
    )
    .unwrap();

    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec![
                good.display().to_string(),
                "--profile".into(),
                bad_layer.display().to_string(),
            ],
            "layer_mm: must be a positive number, got -0.05",
        ),
        (
            vec![truncated.display().to_string()],
            "truncated binary STL",
        ),
        (vec![tiny.display().to_string()], "truncated STL"),
        (vec![garbage3mf.display().to_string()], "garbage.3mf"),
        (vec![cut3mf.display().to_string()], "cut.3mf"),
        (vec![missing.display().to_string()], "missing.stl"),
        (
            vec![ply.display().to_string()],
            "shell.ply: a .ply file is not read here",
        ),
        (
            vec![
                good.display().to_string(),
                "--profile".into(),
                "granite".into(),
            ],
            "unknown profile `granite`",
        ),
        (
            vec![
                good.display().to_string(),
                "--profile".into(),
                bad_profile.display().to_string(),
            ],
            "nozzle",
        ),
        (
            vec![
                good.display().to_string(),
                "--orient".into(),
                "sideways".into(),
            ],
            "--orient",
        ),
    ];
    for (args, needle) in cases {
        let out = bin().arg("check").args(&args).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: `{err}` lacks `{needle}`");
        assert!(!err.contains("panicked"), "{err}");
        assert_eq!(err.trim().lines().count(), 1, "one line: {err}");
    }
    // And the good file passes.
    let out = bin().args(["check"]).arg(&good).output().unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
}

// ---- generated shells (the lead's geometry) and generate's enforcement ----

fn stdout_of(out: &std::process::Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// `shellprint check --profile P --json FILE`: its exit code and report.
fn check_file_json(profile: &str, file: &std::path::Path) -> (Option<i32>, serde_json::Value) {
    let out = bin()
        .args(["check", "--profile", profile, "--json"])
        .arg(file)
        .output()
        .unwrap();
    let report =
        serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("{e}: {}", stdout_of(&out)));
    (out.status.code(), report)
}

/// `shellprint generate ARGS -o FILE`.
fn generate_to(args: &[&str], file: &std::path::Path) -> std::process::Output {
    bin()
        .arg("generate")
        .args(args)
        .arg("-o")
        .arg(file)
        .output()
        .unwrap()
}

#[test]
fn thin_preset_fails_sandstone_with_regions_and_passes_after_fix() {
    let dir = tempfile::tempdir().unwrap();
    let stl = dir.path().join("patella.stl");
    let base = [
        "generate",
        "--preset",
        "patella",
        "--size-mm",
        "50",
        "--thickness-mm",
        "2.0",
        "--tolerance",
        "0.02",
        "--profile",
        "sandstone-cjp",
        "-o",
    ];
    let out = bin().args(base).arg(&stl).output().unwrap();
    let text = stdout_of(&out);
    assert_eq!(
        out.status.code(),
        Some(1),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(text.contains("FAIL: walls thinner than 3.00 mm"), "{text}");
    assert!(text.contains("             1. "), "regions listed: {text}");
    assert!(text.contains("not written"), "{text}");
    assert!(!stl.exists());

    let out = bin().args(base).arg(&stl).arg("--fix").output().unwrap();
    let text = stdout_of(&out);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{text}{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        text.contains("--fix: wall thickened from 2 mm to 3.000 mm (+1.000 mm)"),
        "{text}"
    );
    assert!(stl.exists());
    // The written file passes on its own, measured by rays on the mesh.
    let (code, v) = check_file_json("sandstone-cjp", &stl);
    assert_eq!(code, Some(0), "{v}");
    assert!(v["thickness"]["min_mm"].as_f64().unwrap() > 2.99);

    // The unfixed shell passes an FDM profile (0.8 mm) as it is.
    let out = bin()
        .args([
            "check",
            "--preset",
            "patella",
            "--size-mm",
            "50",
            "--thickness-mm",
            "2.0",
            "--tolerance",
            "0.02",
            "--profile",
            "fdm-pla-0.4",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", stdout_of(&out));
    assert!(stdout_of(&out).contains("PASS"));
}

/// Conus on fdm-pla-0.4 reads thin at its siphonal tip, where the lip
/// meets the body whorl's underside at a grazing angle (0.07 mm), and on
/// its cut spire's first ridge, whatever the wall. By default generate
/// blunts those tips with balls and says so; the written file passes its
/// own check as one clean solid, larger than the unmended one by more than
/// nothing and at most the 2 % the balls may add; `check --preset` judges
/// the same mended shell; `--no-fix` leaves the tips and refuses.
#[test]
fn thin_tips_are_blunted_with_balls_by_default_and_said() {
    let dir = tempfile::tempdir().unwrap();
    let base = ["--preset", "conus", "--profile", "fdm-pla-0.4"];
    let stl = dir.path().join("conus.stl");
    let out = generate_to(&base, &stl);
    let text = stdout_of(&out);
    assert_eq!(out.status.code(), Some(0), "{text}");
    assert!(text.contains("thin tips mended: "), "{text}");
    assert!(text.contains(" → 0.00 mm² thin)"), "{text}");
    let (code, v) = check_file_json("fdm-pla-0.4", &stl);
    assert_eq!(code, Some(0), "{v}");
    assert_eq!(v["watertight"]["shells"], 1, "{v}");
    assert_eq!(v["watertight"]["self_intersections"], 0, "{v}");
    // Moved to rest on the bed again after the balls were added.
    let lowest = v["mesh"]["bounds_min_mm"][2].as_f64().unwrap();
    assert!(lowest.abs() < 1e-6, "{lowest}");

    let refused = dir.path().join("refused.stl");
    let out = generate_to(&[&base[..], &["--no-fix"]].concat(), &refused);
    let text = stdout_of(&out);
    assert_eq!(out.status.code(), Some(1), "{text}");
    assert!(!text.contains("thin tips mended"), "{text}");
    assert!(!refused.exists());
    let forced = dir.path().join("forced.stl");
    let out = generate_to(&[&base[..], &["--no-fix", "--force"]].concat(), &forced);
    assert_eq!(out.status.code(), Some(0), "{}", stdout_of(&out));
    let (code, u) = check_file_json("fdm-pla-0.4", &forced);
    assert_eq!(code, Some(1), "{u}");
    let (mended, plain) = (
        v["mesh"]["volume_mm3"].as_f64().unwrap(),
        u["mesh"]["volume_mm3"].as_f64().unwrap(),
    );
    assert!(
        mended > plain && mended <= 1.02 * plain,
        "{plain} → {mended}"
    );

    let out = bin()
        .args(["check", "--preset", "conus", "--profile", "fdm-pla-0.4"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{}{err}", stdout_of(&out));
    assert!(err.contains("thin tips mended: "), "{err}");
}

#[test]
fn with_a_profile_thin_walls_are_thickened_by_default() {
    // Nautilus for sandstone, made at 3 mm plus twice the chord tolerance,
    // measures a little under 3 mm where its lip's bead meets the previous
    // whorl by the umbilicus: by default the wall is thickened and the
    // shell rebuilt until it passes; --no-fix keeps the wall as made and
    // refuses the shell.
    let dir = tempfile::tempdir().unwrap();
    let stl = dir.path().join("nautilus.stl");
    let base = ["--preset", "nautilus", "--profile", "sandstone-cjp"];
    let out = generate_to(&base, &stl);
    let text = stdout_of(&out);
    assert_eq!(out.status.code(), Some(0), "{text}");
    assert!(
        text.contains("--fix: wall thickened from 3.04 mm to "),
        "{text}"
    );
    // The written file passes on its own, measured by rays on the mesh.
    let (code, v) = check_file_json("sandstone-cjp", &stl);
    assert_eq!(code, Some(0), "{v}");
    assert!(v["thickness"]["min_mm"].as_f64().unwrap() >= 3.0, "{v}");

    let kept = dir.path().join("kept.stl");
    let out = generate_to(&[&base[..], &["--no-fix"]].concat(), &kept);
    let text = stdout_of(&out);
    assert_eq!(out.status.code(), Some(1), "{text}");
    assert!(text.contains("(80 mm, wall 3.040 mm)"), "{text}");
    assert!(text.contains("not written"), "{text}");
    assert!(!kept.exists());
}

#[test]
fn the_default_chord_tolerance_follows_the_profiles_layer() {
    // With a profile and no tolerance given, the mesh is drawn at a fifth of
    // the profile's layer: the summary names it, the triangle count falls as
    // the layer grows, and a tolerance the user gives (command line or spec)
    // wins.
    let dir = tempfile::tempdir().unwrap();
    let run = |profile: &str, extra: &[&str]| {
        let stl = dir
            .path()
            .join(format!("patella-{profile}-{}.stl", extra.len()));
        let out = generate_to(
            &[
                &["--preset", "patella", "--profile", profile, "--overwrite"],
                extra,
            ]
            .concat(),
            &stl,
        );
        let text = stdout_of(&out);
        assert_eq!(out.status.code(), Some(0), "{text}");
        let m = shellprint::mesh::io::read::load_mesh(&stl).unwrap();
        (text, m.triangles.len())
    };
    // fdm-pla-0.4 prints 0.2 mm layers, hp-mjf-color 0.08, resin-msla 0.05.
    let (fdm, fdm_tris) = run("fdm-pla-0.4", &[]);
    let (mjf, mjf_tris) = run("hp-mjf-color", &[]);
    let (resin, resin_tris) = run("resin-msla", &[]);
    assert!(
        fdm.contains("chord tolerance 0.04 mm: 1/5 of fdm-pla-0.4's 0.2 mm layer"),
        "{fdm}"
    );
    assert!(mjf.contains("chord tolerance 0.016 mm"), "{mjf}");
    assert!(resin.contains("chord tolerance 0.01 mm"), "{resin}");
    // Triangles go about as 1/tolerance: 4x the tolerance, well under half.
    assert!(
        2 * fdm_tris < resin_tris,
        "fdm {fdm_tris}, resin {resin_tris}"
    );
    assert!(
        mjf_tris < resin_tris && fdm_tris < mjf_tris,
        "{fdm_tris} {mjf_tris} {resin_tris}"
    );
    // Given on the command line, the tolerance is kept, and no note claims
    // the profile chose it.
    let (given, given_tris) = run("fdm-pla-0.4", &["--tolerance", "0.01"]);
    assert!(!given.contains("mm layer (--tolerance"), "{given}");
    assert!(given.contains("chord tolerance 0.01 mm"), "{given}");
    assert!(given_tris > 2 * fdm_tris, "{given_tris} vs {fdm_tris}");
    // Given in the spec, too.
    let spec = dir.path().join("patella.toml");
    let text = shellprint::shell::presets::shell_preset_text("patella").unwrap();
    std::fs::write(&spec, format!("{text}\n[mesh]\nchord_tol_mm = 0.01\n")).unwrap();
    let stl = dir.path().join("spec.stl");
    let out = bin()
        .arg("generate")
        .arg(&spec)
        .args(["--profile", "fdm-pla-0.4", "-o"])
        .arg(&stl)
        .output()
        .unwrap();
    let text = stdout_of(&out);
    assert_eq!(out.status.code(), Some(0), "{text}");
    assert!(!text.contains("mm layer (--tolerance"), "{text}");
    assert!(text.contains("chord tolerance 0.01 mm"), "{text}");
}

#[test]
fn force_writes_a_failing_shell_and_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let stl = dir.path().join("p.stl");
    let html = dir.path().join("p.html");
    let out = bin()
        .args([
            "generate",
            "--preset",
            "patella",
            "--tolerance",
            "0.02",
            // A wall given on the command line is kept (thinner than the
            // profile's 3 mm), so the shell fails.
            "--thickness-mm",
            "1.6",
            "--profile",
            "sandstone-cjp",
            "--force",
            "--report",
        ])
        .arg(&html)
        .arg("-o")
        .arg(&stl)
        .output()
        .unwrap();
    let text = stdout_of(&out);
    assert_eq!(out.status.code(), Some(0), "{text}");
    assert!(
        text.contains("--force: writing the file although it fails the sandstone-cjp check"),
        "{text}"
    );
    assert!(stl.exists() && html.exists());
    // Unknown profile for generate: bad input, nothing written.
    let other = dir.path().join("q.stl");
    let out = bin()
        .args([
            "generate",
            "--preset",
            "patella",
            "--tolerance",
            "0.02",
            "--profile",
            "granite",
            "-o",
        ])
        .arg(&other)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(!other.exists());
}

#[test]
fn generated_solid_is_checked_with_its_analytic_normals() {
    let mut spec = shellprint::shell::presets::shell_preset("patella").unwrap();
    spec.mesh.chord_tol_mm = Some(0.02);
    let solid = shellprint::mesh::build::build_solid(
        &spec,
        &shellprint::mesh::tessellate::TessellationOptions::from_spec(&spec),
    )
    .unwrap();
    let r =
        check::check_solid(&solid, &load("hp-mjf-color"), &CheckOptions::new("patella")).unwrap();
    assert_eq!(r.thickness.normals, "analytic");
    assert!(r.watertight.ok, "{:?}", r.watertight.findings.first());
    // The wall is built at the spec's thickness along the exact normal: the
    // thinnest places measure it, but for the uncut apex (no profile cut
    // it here), a tip a few hundredths of a millimetre across under its
    // dome: the one region thinner than the profile's minimum, there.
    let t = spec.wall.thickness_mm;
    assert!(
        (r.thickness.p5_mm.unwrap() - t).abs() < 0.01 * t,
        "{:?}",
        r.thickness
    );
    let params = solid.mesh.attributes.params.as_ref().unwrap();
    let tip = (0..params.len())
        .find(|&v| params[v].sheet == shellprint::mesh::Sheet::ApexCap)
        .map(|v| solid.mesh.positions[v])
        .unwrap();
    for region in &r.thickness.regions {
        let at = DVec3::from_array(region.centroid_mm);
        assert!(
            at.distance(tip) < 0.05,
            "{region:?} is not at the tip {tip}"
        );
    }
}

#[test]
fn spec_file_and_a_users_own_profile_file() {
    let spec = Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/shells/diodora.toml");
    let out = bin()
        .args([
            "check",
            "--tolerance",
            "0.02",
            "--profile",
            "hp-mjf-color",
            "--json",
            "--spec",
        ])
        .arg(&spec)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}{}",
        stdout_of(&out),
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(
        v["input"].as_str().unwrap().contains("diodora.toml"),
        "{}",
        v["input"]
    );
    assert_eq!(v["thickness"]["normals"], "analytic");
    assert_eq!(v["profile"]["name"], "hp-mjf-color");

    // The same shell against the user's own profile with a 5 mm minimum.
    let dir = tempfile::tempdir().unwrap();
    let mine = dir.path().join("my-printer.toml");
    std::fs::write(
        &mine,
        "name = \"my-printer\"\nprocess = \"material-jetting\"\nmin_wall_mm = 5.0\n\
         [build_volume]\nx_mm = 100.0\ny_mm = 100.0\nz_mm = 100.0\n",
    )
    .unwrap();
    let check_spec = |extra: &[&str]| {
        bin()
            .args(["check", "--tolerance", "0.02"])
            .args(extra)
            .arg("--spec")
            .arg(&spec)
            .arg("--profile")
            .arg(&mine)
            .output()
            .unwrap()
    };
    // A wall given on the command line is judged as it is: 1.6 mm fails.
    let out = check_spec(&["--thickness-mm", "1.6"]);
    let text = stdout_of(&out);
    assert_eq!(out.status.code(), Some(1), "{text}");
    assert!(text.contains("checked for my-printer"), "{text}");
    assert!(text.contains("thinner than 5.00 mm"), "{text}");
    // Otherwise the shell is made for the profile, as `generate --profile`
    // makes it: the spec's 1.6 mm wall is raised to the 5 mm minimum.
    let out = check_spec(&[]);
    let text = stdout_of(&out);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("wall 1.6 mm raised to 5.04 mm"), "{err}");
    assert!(text.contains("wall 5.040 mm"), "{text}");
}

#[test]
fn check_of_a_preset_agrees_with_generate_for_the_profile() {
    // `generate --preset raup --profile hp-mjf-color` writes a passing shell
    // (tests below); checking the preset for that profile judges the same
    // shell, so it passes too, and with --keep-apex it fails at the tip
    // (0.82 mm across, under hp-mjf-color's 1 mm).
    let run = |extra: &[&str]| {
        bin()
            .args(["check", "--preset", "raup", "--profile", "hp-mjf-color"])
            .args(extra)
            .output()
            .unwrap()
    };
    let out = run(&[]);
    let text = stdout_of(&out);
    assert_eq!(out.status.code(), Some(0), "{text}");
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("apex cut at turn"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = run(&["--keep-apex"]);
    let text = stdout_of(&out);
    assert_eq!(out.status.code(), Some(1), "{text}");
    assert!(text.contains("walls thinner than 1.00 mm"), "{text}");
}

#[test]
fn narrow_gap_between_parts_is_reported_where_it_is() {
    // Two spheres of radius 10 with 0.5 mm of air between them at x = 10.25.
    let mut m = scaled(icosphere(4), 10.0, DVec3::new(0.0, 0.0, 10.0));
    m.append(&scaled(icosphere(4), 10.0, DVec3::new(20.5, 0.0, 10.0)));
    let r = run_check(&m, &load("fdm-pla-0.4"), Orient::AsIs);
    let t = &r.thickness;
    let g = t.gap_min_mm.expect("a gap");
    assert!((g - 0.5).abs() < 0.01, "{g}");
    let at = t.gap_min_at_mm.unwrap();
    assert!(
        (at[0] - 10.0).abs() < 0.01 || (at[0] - 10.5).abs() < 0.01,
        "{at:?}"
    );
    assert!(t.narrow_gap_vertices >= 2);
    assert!(
        r.warnings
            .iter()
            .any(|w| w.contains("gap narrower than 0.80 mm")),
        "{:?}",
        r.warnings
    );
    // A warning only; 1 mm apart is no narrow gap for a 0.8 mm minimum.
    assert!(r.pass, "{}", r.summary());
    let mut far = scaled(icosphere(4), 10.0, DVec3::new(0.0, 0.0, 10.0));
    far.append(&scaled(icosphere(4), 10.0, DVec3::new(21.0, 0.0, 10.0)));
    assert_eq!(
        run_check(&far, &load("fdm-pla-0.4"), Orient::AsIs)
            .thickness
            .gap_min_mm,
        None
    );
}

#[test]
fn fdm_profile_machine_table_reads_in_the_senders_lint() {
    // The serial sender reads `[machine]` of the same file by path.
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("profiles/printers/fdm-pla-0.4.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let limits =
        shellprint::gcode::lint::MachineLimits::from_profile_toml(&text, "fdm-pla-0.4.toml")
            .unwrap();
    let m = load("fdm-pla-0.4").machine.unwrap();
    assert_eq!(
        (
            limits.max_hotend_c,
            limits.max_bed_c,
            limits.bed_x_mm,
            limits.bed_y_mm,
            limits.bed_z_mm,
            limits.baud
        ),
        (
            m.max_hotend_c,
            m.max_bed_c,
            m.bed_x_mm,
            m.bed_y_mm,
            m.bed_z_mm,
            m.baud
        )
    );
    for name in profile::names() {
        let p = load(name);
        assert_eq!(
            p.process == profile::Process::Fdm,
            p.machine.is_some(),
            "{name}"
        );
    }
}

/// `send --profile NAME` takes the built-in profile's `[machine]` table.
#[test]
fn send_takes_a_builtin_profile_by_name() {
    let example = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/square.gcode");
    let run = |profile: &str| {
        std::process::Command::new("timeout")
            .args([
                "60",
                env!("CARGO_BIN_EXE_shellprint"),
                "send",
                example,
                "--port",
                "mock",
            ])
            .args([
                "--profile",
                profile,
                "--mock-time-scale",
                "1000",
                "--timeout-scale",
                "1000",
            ])
            .output()
            .unwrap()
    };
    let ok = run("fdm-pla-0.4");
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    assert!(
        String::from_utf8_lossy(&ok.stdout).contains("sent completely")
            || String::from_utf8_lossy(&ok.stderr).contains("sent completely")
    );
    let resin = run("resin-msla");
    assert_eq!(resin.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&resin.stderr).contains("no [machine] table"));
}

#[test]
fn generate_with_a_profile_makes_raup_printable_and_the_written_file_passes() {
    // Raup's spire ends in a tip finer than hp-mjf-color prints (0.82 mm
    // across); with a profile, generate cuts it and the file passes the
    // check read back from disk (normals from the mesh, not the analytic
    // ones).
    let dir = tempfile::tempdir().unwrap();
    let stl = dir.path().join("raup.stl");
    let raup = ["--preset", "raup", "--profile", "hp-mjf-color"];
    let out = generate_to(&raup, &stl);
    let text = stdout_of(&out);
    assert_eq!(out.status.code(), Some(0), "{text}");
    assert!(text.contains("apex cut at turn"), "{text}");
    let (code, v) = check_file_json("hp-mjf-color", &stl);
    assert_eq!(code, Some(0), "{v}");
    assert!(v["thickness"]["min_mm"].as_f64().unwrap() >= 1.0, "{v}");

    // --keep-apex keeps the tip, and the check refuses it.
    let kept = dir.path().join("kept.stl");
    let out = generate_to(&[&raup[..], &["--keep-apex"]].concat(), &kept);
    assert_eq!(out.status.code(), Some(1), "{}", stdout_of(&out));
    assert!(!kept.exists());
}

#[test]
fn crossing_triangles_fail_a_generated_shell_and_warn_for_a_file() {
    // The precious wentletrap's whorls overlap and are not fused (its
    // closed aperture reaches across the axis, so a piece sweeps through
    // itself): the shell shellprint made crosses itself, which fails it;
    // the same triangles read back from a file are a foreign mesh, whose
    // overlapping parts print as a union. A coarse mesh keeps it quick.
    let dir = tempfile::tempdir().unwrap();
    let stl = dir.path().join("precious-wentletrap.stl");
    let out = generate_to(
        &[
            "--preset",
            "precious-wentletrap",
            "--profile",
            "hp-mjf-color",
            "--force",
            "--tolerance",
            "0.2",
        ],
        &stl,
    );
    let text = stdout_of(&out);
    assert_eq!(out.status.code(), Some(0), "{text}");
    let fail = text
        .lines()
        .find(|l| l.starts_with("FAIL: ") && l.contains("triangle pairs intersect"))
        .unwrap_or_else(|| panic!("no crossing failure in {text}"));
    let pairs: u64 = fail["FAIL: ".len()..]
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(pairs > 0, "{fail}");
    let (_, v) = check_file_json("hp-mjf-color", &stl);
    // The file holds single-precision coordinates: pairs that only graze
    // may come out crossing or not once rounded, so the counts agree to 2%.
    let in_file = v["watertight"]["self_intersections"].as_u64().unwrap();
    assert!(
        in_file.abs_diff(pairs) * 50 <= pairs,
        "{in_file} pairs in the file, {pairs} in the generated mesh"
    );
    let as_failure = |key: &str| {
        v[key]
            .as_array()
            .unwrap()
            .iter()
            .any(|l| l.as_str().unwrap().contains("triangle pairs intersect"))
    };
    assert!(as_failure("warnings"), "{v}");
    assert!(!as_failure("failures"), "{v}");
}

/// The shells that print (the README's table of presets × profiles):
/// `generate --profile` writes each, and the project's check of the
/// written STL — area-weighted normals, not the analytic shortcut —
/// passes with one closed shell, no crossing pairs, at most 1 M triangles
/// and 64 MB. Nautilus, argonauta, turritella and oliva are fused whorls
/// (nautilus and argonauta for sandstone-cjp after the default fix
/// thickened their wall); conus, terebra, achatina, ancilla, oxystele,
/// lyria, epitonium, and oliva and turritella on sandstone-cjp pass once
/// their thin tips are blunted with balls; the relief presets have their
/// own test (`tests/relief.rs`).
#[test]
fn the_presets_that_print_pass_the_check_of_their_written_file() {
    use rayon::prelude::*;
    const ALL: [&str; 5] = [
        "fdm-pla-0.4",
        "fdm-pla-0.4-mmu",
        "resin-msla",
        "hp-mjf-color",
        "sandstone-cjp",
    ];
    let cells: Vec<(&str, &str)> = [
        ("raup", &ALL[..]),
        ("dentalium", &ALL[..]),
        ("diodora", &ALL[..]),
        ("helcion", &ALL[..]),
        ("patella", &ALL[..]),
        ("nautilus", &ALL[..]),
        ("argonauta", &ALL[..]),
        // Fused, with its columella filled and a fold of the lip beaded
        // (on sandstone-cjp its tips blunted with balls too).
        ("turritella", &ALL[..]),
        // Fused, its chord corners rounded (the spire's first turn); its
        // siphonal tip blunted with balls on sandstone-cjp.
        (
            "oliva",
            &["fdm-pla-0.4", "hp-mjf-color", "sandstone-cjp"][..],
        ),
        // Fused, their siphonal tips and cut spires blunted with balls.
        ("conus", &ALL[..4]),
        // Terebra and oxystele on resin-msla, ancilla on resin-msla and
        // hp-mjf-color and achatina on hp-mjf-color once the boolean's
        // slivers are collapsed and the solid judged as its file holds it.
        ("terebra", &ALL[..4]),
        // Achatina on resin-msla, oxystele, lyria and epitonium on the fdm
        // profiles, lyria on resin-msla and hp-mjf-color, ancilla and
        // turritella on sandstone-cjp once a round may try larger and
        // smaller balls, for six rounds.
        ("ancilla", &ALL[..]),
        // Achatina on sandstone-cjp once a vertex on a sharp edge is
        // measured along its mesh normal (its exact one grazed the lip's
        // flat end).
        ("achatina", &ALL[..]),
        ("oxystele", &ALL[..]),
        ("lyria", &ALL[..4]),
        // Epitonium on resin-msla once a cut's caps are pulled in half a
        // chord tolerance (the boolean left 5 pairs at a quarter).
        ("epitonium", &ALL[..3]),
        // Once a tilted aperture's inner wall is offset wholly in its
        // plane: tonna fused; natalina solid (it gets no cavity).
        ("tonna", &ALL[..3]),
        (
            "natalina",
            &[
                "fdm-pla-0.4",
                "fdm-pla-0.4-mmu",
                "resin-msla",
                "sandstone-cjp",
                // Once a round may try a ball between the first two shapes.
                "hp-mjf-color",
            ][..],
        ),
        // Its torus held off the axis and its closed aperture offset in
        // the plane: fused (on resin-msla once a cut's caps are pulled in
        // half a chord tolerance).
        ("periwinkle", &ALL[..]),
        // Its ridges standing outward only: fused (on sandstone-cjp at the
        // thinner of the walls the fix tried, whose tips balls mend: at
        // twice the minimum its whorls cross).
        ("torus-wentletrap", &ALL[..]),
    ]
    .into_iter()
    .flat_map(|(preset, profiles)| profiles.iter().map(move |p| (preset, *p)))
    .collect();
    let dir = tempfile::tempdir().unwrap();
    let failures: Vec<String> = cells
        .par_iter()
        .filter_map(|&(preset, profile)| {
            let stl = dir.path().join(format!("{preset}-{profile}.stl"));
            let out = generate_to(&["--preset", preset, "--profile", profile], &stl);
            if out.status.code() != Some(0) || !stl.exists() {
                return Some(format!(
                    "{preset} for {profile}: generate {:?}\n{}",
                    out.status.code(),
                    stdout_of(&out)
                ));
            }
            let bytes = std::fs::metadata(&stl).unwrap().len();
            let (code, v) = check_file_json(profile, &stl);
            let w = &v["watertight"];
            let triangles = v["mesh"]["triangles"].as_u64().unwrap();
            let ok = code == Some(0)
                && w["ok"] == true
                && w["shells"] == 1
                && w["self_intersections"] == 0
                && triangles <= 1_000_000
                && bytes <= 64 * 1024 * 1024;
            (!ok).then(|| {
                format!(
                    "{preset} for {profile}: check of the file {code:?}, {triangles} triangles, {bytes} bytes, watertight {w}, thickness {}",
                    v["thickness"]
                )
            })
        })
        .collect();
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
