//! Fusing overlapping closed parts (`shellprint::mesh::fuse`, `shellprint
//! fuse`): known answers for the union's volume, and the project's own
//! watertight and self-intersection checks (not the boolean's) on the result.

use glam::DVec3;
use shellprint::check::{self, CheckOptions};
use shellprint::mesh::Mesh;
use shellprint::mesh::fuse::unite_parts;
use std::process::Command;

mod shapes;
use shapes::{cuboid, icosphere, scaled};

/// A sphere of radius `r` at `centre` (an icosphere), outward.
fn sphere(levels: u32, r: f64, centre: DVec3) -> Mesh {
    scaled(icosphere(levels), r, centre)
}

fn joined(parts: &[Mesh]) -> Mesh {
    let mut m = parts[0].clone();
    for p in &parts[1..] {
        m.append(p);
    }
    m
}

/// The project's own check of a fused mesh: one closed, outward shell with
/// no crossing triangles.
fn assert_one_clean_solid(m: &Mesh) {
    let r = check::check_mesh(
        m,
        None,
        &shellprint::printer::load("fdm-pla-0.4").unwrap(),
        &CheckOptions::new("fused"),
    )
    .unwrap();
    let w = &r.watertight;
    assert!(w.ok, "{}", r.summary());
    assert_eq!(w.shells, 1, "{}", r.summary());
    assert_eq!(w.self_intersections, 0, "{}", r.summary());
    assert_eq!(w.inward_shells, 0);
}

#[test]
fn two_overlapping_boxes_unite_to_the_exact_volume() {
    // 10 mm cubes overlapping in a 6 × 7 × 8 box: 2000 − 336 = 1664 mm³.
    let a = cuboid(DVec3::ZERO, DVec3::splat(10.0));
    let b = cuboid(DVec3::new(4.0, 3.0, 2.0), DVec3::new(14.0, 13.0, 12.0));
    let both = joined(&[a, b]);
    let f = unite_parts(&both).unwrap();
    assert_eq!(f.parts, 2);
    let v = f.mesh.signed_volume();
    assert!((v - 1664.0).abs() < 1e-6 * 1664.0, "{v}");
    assert_one_clean_solid(&f.mesh);
}

#[test]
fn two_overlapping_spheres_unite_to_the_closed_form_volume() {
    // Spheres of radius r, centres d apart: 2·(4/3)πr³ less the lens
    // π(4r + d)(2r − d)²/12 they share.
    let (r, d) = (10.0, 12.0);
    let a = sphere(5, r, DVec3::ZERO);
    let b = sphere(5, r, DVec3::new(d, 0.5, 0.25));
    let d = DVec3::new(d, 0.5, 0.25).length();
    let exact = 2.0 * 4.0 / 3.0 * std::f64::consts::PI * r.powi(3)
        - std::f64::consts::PI * (4.0 * r + d) * (2.0 * r - d).powi(2) / 12.0;
    let both = joined(&[a, b]);
    let before = both.signed_volume();
    let f = unite_parts(&both).unwrap();
    let v = f.mesh.signed_volume();
    assert!((v - exact).abs() < 0.005 * exact, "{v} vs {exact}");
    // The overlap really was removed: the two parts summed are far more.
    assert!(before > 1.1 * exact, "{before}");
    assert_one_clean_solid(&f.mesh);
}

#[test]
fn a_disjoint_part_stays_and_a_part_inside_another_disappears() {
    let big = cuboid(DVec3::ZERO, DVec3::splat(10.0));
    let inside = cuboid(DVec3::splat(2.0), DVec3::splat(4.0));
    let apart = cuboid(DVec3::splat(20.0), DVec3::splat(21.0));
    let f = unite_parts(&joined(&[big, inside, apart])).unwrap();
    let v = f.mesh.signed_volume();
    assert!((v - 1001.0).abs() < 1e-6 * 1001.0, "{v}");
    let r = check::check_mesh(
        &f.mesh,
        None,
        &shellprint::printer::load("fdm-pla-0.4").unwrap(),
        &CheckOptions::new("fused"),
    )
    .unwrap();
    assert_eq!(r.watertight.shells, 2, "{}", r.summary());
    assert_eq!(r.watertight.self_intersections, 0);
}

#[test]
fn open_parts_and_voids_are_refused_by_name() {
    let mut open = cuboid(DVec3::ZERO, DVec3::ONE);
    open.triangles.pop();
    let e = unite_parts(&open).unwrap_err().to_string();
    assert!(e.contains("3 open"), "{e}");
    let mut void = cuboid(DVec3::splat(2.0), DVec3::splat(4.0));
    void.flip();
    let e = unite_parts(&joined(&[cuboid(DVec3::ZERO, DVec3::splat(10.0)), void]))
        .unwrap_err()
        .to_string();
    assert!(e.contains("inward shell"), "{e}");
}

#[test]
fn the_command_writes_one_solid_and_refuses_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("two.stl");
    let a = cuboid(DVec3::ZERO, DVec3::splat(10.0));
    let b = cuboid(DVec3::new(4.0, 3.0, 2.0), DVec3::new(14.0, 13.0, 12.0));
    shellprint::mesh::io::stl::write_stl(&joined(&[a, b]), &input).unwrap();
    let out = dir.path().join("one.stl");
    let fuse = |from: &std::path::Path, to: &std::path::Path| {
        Command::new(env!("CARGO_BIN_EXE_shellprint"))
            .arg("fuse")
            .arg(from)
            .arg("-o")
            .arg(to)
            .output()
            .unwrap()
    };
    let run = fuse(&input, &out);
    let text = String::from_utf8_lossy(&run.stdout);
    assert_eq!(
        run.status.code(),
        Some(0),
        "{text}{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(text.contains("2 parts"), "{text}");
    let fused = shellprint::mesh::io::read::load_mesh(&out).unwrap();
    assert!((fused.signed_volume() - 1664.0).abs() < 1e-3);
    // An existing output is kept unless --overwrite.
    let again = fuse(&input, &out);
    assert_eq!(again.status.code(), Some(2));
    // An open mesh: exit 2, the file named, nothing written.
    let mut open = cuboid(DVec3::ZERO, DVec3::ONE);
    open.triangles.pop();
    let bad = dir.path().join("open.stl");
    shellprint::mesh::io::stl::write_stl(&open, &bad).unwrap();
    let none = dir.path().join("none.stl");
    let run = fuse(&bad, &none);
    let err = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(2), "{err}");
    assert!(err.contains("open.stl") && err.contains("open"), "{err}");
    assert!(!none.exists());
}

/// Terebra's whorls reach into each other (every crossing pair of the
/// unfused mesh is a suture: README), and its pieces are valid: `generate`
/// fuses them into one clean solid, and every vertex — the ones the union
/// made along the sutures too — keeps the (s, θ) of the surface it lies on.
#[test]
fn terebra_fuses_into_one_solid_whose_new_vertices_keep_their_surface_parameters() {
    use shellprint::mesh::Sheet;
    let profile = shellprint::printer::load("fdm-pla-0.4").unwrap();
    let spec = shellprint::shell::presets::shell_preset("terebra").unwrap();
    let (spec, _) =
        shellprint::prepare::fit_to_profile(spec, &profile, Default::default()).unwrap();
    let solid = shellprint::prepare::build(&spec).unwrap();
    assert!(
        solid
            .body
            .notes()
            .iter()
            .any(|n| n.starts_with("whorls fused")),
        "{:?}",
        solid.body.notes()
    );
    // Written and read back as a user's file: the project's own check, with
    // area-weighted normals.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("terebra.stl");
    shellprint::mesh::io::stl::write_stl(&solid.mesh, &path).unwrap();
    let read = shellprint::mesh::io::read::load_mesh(&path).unwrap();
    assert_one_clean_solid(&read);
    // The columella is solid: before the core, an axial section had a
    // V-shaped void about the axis between every two whorls.
    let axis = solid.placement();
    let (lo, hi) = read
        .positions
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
            (a.min(p.z), b.max(p.z))
        });
    let hollow: Vec<f64> = (0..=40)
        .map(|k| lo + (hi - lo) * (0.2 + 0.6 * k as f64 / 40.0))
        .filter(|&z| !inside_by_parity(&read, DVec3::new(axis.x, axis.y, z)))
        .collect();
    assert!(
        hollow.is_empty(),
        "the axis is not inside the solid at heights {hollow:?}"
    );

    let params = solid.mesh.attributes.params.as_ref().unwrap();
    // A vertex of the rows lies on its surface point exactly; one the
    // union made lies on an edge or face of the mesh, so off the surface by
    // about the chord tolerance, and its interpolated (s, θ) off the
    // surface point nearest it by about as much again (the parameters are
    // linear across the face, the surface is not) — if its (s, θ) were not
    // those of where it lies (between the edge's ends), it would be
    // millimetres off. Measured worst: 0.029 mm at a chord tolerance of
    // 0.01 mm, inside a face of the suture's groove once the aperture's
    // suture end was carried into the previous whorl (0.02 before).
    // A new vertex the boolean left with a neighbour's parameters is
    // marked derived, and the summary counts them: a handful at most.
    let fused_note = solid
        .body
        .notes()
        .iter()
        .find(|n| n.starts_with("whorls fused"))
        .unwrap();
    let misplaced: usize = fused_note
        .split("; ")
        .find_map(|part| {
            part.strip_suffix(
                " of the boolean's new vertices carried a neighbour's (s, θ), marked derived",
            )
        })
        .map_or(0, |k| k.parse().unwrap());
    assert!(misplaced <= 10, "{fused_note}");
    let tol = 3.0 * solid.chord_tol_mm;
    let (mut made, mut checked, mut worst) = (0, 0, 0.0f64);
    for (p, q) in params.iter().zip(&solid.mesh.positions) {
        let Some(exact) = solid.body.sheet_point(p.sheet, p.s, p.theta) else {
            continue;
        };
        checked += 1;
        let off = (exact + solid.placement()).distance(*q);
        worst = worst.max(off);
        made += usize::from(off > 1e-9);
        assert!(
            off <= tol,
            "{:?} vertex (s {}, θ {}) at {q:?} lies {off} mm from its surface point (tolerance {tol})",
            p.sheet,
            p.s,
            p.theta
        );
    }
    let derived = params.iter().filter(|p| p.sheet == Sheet::Derived).count();
    assert!(
        made > 1000,
        "only {made} vertices made by the union on a sheet ({derived} derived)"
    );
    eprintln!(
        "{checked} vertices on a sheet, {made} made by the union (worst {worst:.4} mm, tolerance {tol}), {derived} derived"
    );
    assert!(checked > params.len() / 2);
}

/// The project's own check of a preset's shell as `generate --profile
/// fdm-pla-0.4` makes it, written and read back: one clean solid.
fn assert_preset_fuses_clean(name: &str) {
    let profile = shellprint::printer::load("fdm-pla-0.4").unwrap();
    let spec = shellprint::shell::presets::shell_preset(name).unwrap();
    let (spec, _) =
        shellprint::prepare::fit_to_profile(spec, &profile, Default::default()).unwrap();
    let solid = shellprint::prepare::build(&spec).unwrap();
    assert!(solid.fused, "{name}: {:?}", solid.body.notes());
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join(format!("{name}.stl"));
    shellprint::mesh::io::stl::write_stl(&solid.mesh, &path).unwrap();
    let read = shellprint::mesh::io::read::load_mesh(&path).unwrap();
    assert_one_clean_solid(&read);
}

/// Achatina's columellar corner lies 0.9% of the aperture's height from
/// the coiling axis: before its curve was held off the axis (and its inner
/// wall offset wholly in the section's plane), every piece crossed itself
/// there and nothing was fused.
#[test]
fn achatina_held_off_the_axis_fuses_into_one_clean_solid() {
    assert_preset_fuses_clean("achatina");
}

/// Conus's aperture reaches 0.5% of its height past the axis: unfused it
/// crossed itself in 11 092 triangle pairs (the example). Trimmed
/// where it comes within 2% of the axis, it fuses.
#[test]
fn conus_trimmed_at_the_axis_fuses_into_one_clean_solid() {
    assert_preset_fuses_clean("conus");
}

/// Epitonium's columellar end lies 2% of its height from the axis, its
/// nodules stand 5% of it high there, and its inner loop has a spike
/// where the cavity starts. Before the nodules faded out towards that end,
/// the cuts' caps were pulled in within their plane, the caps were fanned
/// from inside their loops and its columellar rounding came in gradually,
/// its first piece crossed itself in 312 triangle pairs and nothing was
/// fused (33 587 crossing pairs on fdm-pla-0.4).
#[test]
fn epitonium_with_nodules_fuses_into_one_clean_solid() {
    assert_preset_fuses_clean("epitonium");
}

/// Oxystele's cut caps near the axis: pulled in along the 3-D normal,
/// which tilts far out of the section there, the caps stood past the next
/// row (5 238 crossing pairs on fdm-pla-0.4, unfused).
#[test]
fn oxystele_fuses_into_one_clean_solid() {
    assert_preset_fuses_clean("oxystele");
}

/// Whether `p` is inside a closed mesh: the parity of the crossings of a
/// ray in a direction no face of a shell of revolution lines up with.
fn inside_by_parity(mesh: &Mesh, p: DVec3) -> bool {
    let dir = DVec3::new(1.0, 0.3137, 0.1771).normalize();
    let mut crossings = 0;
    for t in &mesh.triangles {
        let [a, b, c] = t.map(|v| mesh.positions[v as usize]);
        // Möller–Trumbore.
        let (e1, e2) = (b - a, c - a);
        let h = dir.cross(e2);
        let det = e1.dot(h);
        if det.abs() < 1e-14 {
            continue;
        }
        let s = p - a;
        let u = s.dot(h) / det;
        let q = s.cross(e1);
        let v = dir.dot(q) / det;
        if u < 0.0 || v < 0.0 || u + v > 1.0 {
            continue;
        }
        if e2.dot(q) / det > 0.0 {
            crossings += 1;
        }
    }
    crossings % 2 == 1
}

/// A prism over a lens (two circular arcs meeting at corners of
/// `corner_deg`, `width` apart), `length` long along z, `rings` rings of
/// `2·arc` points: two knife edges along z, whose walls within a wall's
/// width of the edge are thinner than the wall (the wedge at a lip that
/// the growth direction crosses at a grazing angle).
fn lens_prism(corner_deg: f64, width: f64, length: f64, arc: usize, rings: usize) -> Mesh {
    let beta = (0.5 * corner_deg).to_radians();
    let radius = 0.5 * width / beta.sin();
    let drop = radius * beta.cos();
    // Counter-clockwise seen from +z: the upper arc right to left, then
    // the lower one left to right.
    let mut outline = Vec::new();
    for k in 0..arc {
        let phi = beta - 2.0 * beta * k as f64 / arc as f64;
        outline.push((radius * phi.sin(), radius * phi.cos() - drop));
    }
    for k in 0..arc {
        let phi = -beta + 2.0 * beta * k as f64 / arc as f64;
        outline.push((radius * phi.sin(), drop - radius * phi.cos()));
    }
    let n = outline.len() as u32;
    let mut positions = Vec::new();
    for r in 0..=rings {
        let z = length * r as f64 / rings as f64;
        positions.extend(outline.iter().map(|&(x, y)| DVec3::new(x, y, z)));
    }
    let (bottom, top) = (positions.len() as u32, positions.len() as u32 + 1);
    positions.push(DVec3::ZERO);
    positions.push(DVec3::new(0.0, 0.0, length));
    let at = |r: usize, i: u32| r as u32 * n + i % n;
    let mut triangles = Vec::new();
    for r in 0..rings {
        for i in 0..n {
            let (a, b, c, d) = (at(r, i), at(r, i + 1), at(r + 1, i + 1), at(r + 1, i));
            triangles.push([a, b, c]);
            triangles.push([a, c, d]);
        }
    }
    for i in 0..n {
        triangles.push([bottom, at(0, i + 1), at(0, i)]);
        triangles.push([top, at(rings, i), at(rings, i + 1)]);
    }
    Mesh::new(positions, triangles)
}

/// The vertices whose walls the check of a written file (area-weighted
/// normals) reads under `min_wall`.
fn thin_vertices(mesh: &Mesh, min_wall: f64) -> Vec<bool> {
    use shellprint::check::thickness;
    let bvh = shellprint::mesh::bvh::Bvh::build(mesh);
    let vf = thickness::VertexFaces::build(mesh);
    let (_, per) = thickness::measure(mesh, &bvh, &vf, None, min_wall, false);
    per.iter()
        .map(|&t| t.is_finite() && thickness::is_thin(t, min_wall))
        .collect()
}

/// A knife edge of 40° mended with beads: before, the check reads its
/// walls thin along both edges; after at most three rounds, no vertex is
/// thin, the solid is one closed shell with no crossing pairs, and it
/// grew by more than nothing and less than the balls' own volume (a
/// union contains its operands and adds at most what they enclose).
#[test]
fn beads_mend_a_knife_edge_into_one_clean_solid() {
    use shellprint::check::thickness::vertex_normals;
    use shellprint::mesh::beads::{BEAD_SHAPES, place_beads, unite_beads};
    use shellprint::mesh::fuse::MERGE_REL;
    let min_wall = 0.8;
    let lens = lens_prism(40.0, 10.0, 10.0, 40, 50);
    assert_one_clean_solid(&lens);
    let before = thin_vertices(&lens, min_wall);
    assert!(before.iter().filter(|&&t| t).count() > 50);
    let (v0, mut mesh, mut balls_volume) = (lens.signed_volume(), lens.clone(), 0.0);
    for _ in 0..3 {
        let thin = thin_vertices(&mesh, min_wall);
        if !thin.contains(&true) {
            break;
        }
        let beads = place_beads(
            &mesh,
            &thin,
            &vertex_normals(&mesh),
            min_wall,
            BEAD_SHAPES[0],
        )
        .unwrap();
        balls_volume += beads
            .iter()
            .map(|b| 4.0 / 3.0 * std::f64::consts::PI * b.radius_mm.powi(3))
            .sum::<f64>();
        mesh = unite_beads(&mesh, &beads, 0.01, MERGE_REL).unwrap();
    }
    let after = thin_vertices(&mesh, min_wall);
    assert_eq!(after.iter().filter(|&&t| t).count(), 0);
    assert_one_clean_solid(&mesh);
    let v = mesh.signed_volume();
    assert!(
        v > v0 && v - v0 < balls_volume,
        "{v0} → {v} (balls {balls_volume})"
    );
    // The lens's middle is untouched: the union keeps the prism's faces
    // away from the edges.
    let untouched = lens
        .positions
        .iter()
        .filter(|p| p.x.abs() < 1.0 && p.z > 2.0 && p.z < 8.0)
        .all(|p| mesh.positions.iter().any(|q| q.distance(*p) < 1e-9));
    assert!(untouched);
}
