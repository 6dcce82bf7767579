//! Geometry core: shell models, solids, presets, STL, the `generate` command.

mod body;
mod cli;
mod derivatives;
mod lip;
mod models;
/// The fixed proptest seed (see the file).
#[path = "../../src/proptest_seed.rs"]
mod proptest_seed;
mod relief;
mod volume;

use glam::DVec3;
use shellprint::mesh::Sheet;
use shellprint::mesh::build::{Solid, build_solid};
use shellprint::mesh::tessellate::TessellationOptions;
use shellprint::shell::presets::{shell_preset, shell_preset_names};
use shellprint::shell::spec::{ModelSpec, ShellSpec};

/// The solid `generate` would write: the spec's tolerance, coarsened where
/// needed to stay within the default budget of 1 M triangles.
pub fn build(spec: &ShellSpec) -> Solid {
    build_solid(spec, &TessellationOptions::from_spec(spec)).unwrap()
}

/// Every preset's spec and solid at the test tolerance, built once for all
/// the tests that read them.
pub fn presets() -> &'static [(&'static str, ShellSpec, Solid)] {
    static SOLIDS: std::sync::OnceLock<Vec<(&'static str, ShellSpec, Solid)>> =
        std::sync::OnceLock::new();
    SOLIDS.get_or_init(|| {
        shell_preset_names()
            .into_iter()
            .map(|name| {
                let spec = shell_preset(name).unwrap();
                let solid = build(&spec);
                (name, spec, solid)
            })
            .collect()
    })
}

/// Whether the body offsets its inner arc in the aperture's plane (README:
/// apertures of more than one whorl): the body's own choice, which the
/// tests' independent offsets follow.
pub fn in_plane(solid: &Solid) -> bool {
    solid.body.walls().in_plane
}

/// Closed, consistently oriented, one component, Euler characteristic 2.
pub fn assert_closed_sphere(name: &str, solid: &Solid) {
    let topo = solid.mesh.topology();
    assert!(topo.is_closed_oriented(), "{name}: {topo:?}");
    assert_eq!(topo.components, 1, "{name}: {topo:?}");
    assert_eq!(topo.euler_characteristic(), 2, "{name}: {topo:?}");
    assert_eq!(
        topo.vertices_used,
        solid.mesh.positions.len(),
        "{name}: unused vertices"
    );
    assert_eq!(solid.normals().len(), solid.mesh.positions.len(), "{name}");
    let v = solid.mesh.signed_volume();
    assert!(v > 0.0, "{name}: volume {v}");
}

/// What the mesh adds beyond the two sections the solid ends at (the lip's
/// bead, a solid lip's cap, the apex's dome): (volume, allowance). Where an
/// end's wall loops lie in a plane (within a micrometre), the volume between
/// the triangles whose corners all lie on that end (its loops, or the bead
/// or the cap made over them) and the plane, by the divergence theorem from a point
/// in the plane, where the plane adds nothing. Where it does not, no volume
/// but an allowance: the most a bead can add, a cross-section of
/// (π/8 + tan 60° / 2) walls² along the outer loop.
fn added_beyond_the_end_sections(solid: &Solid) -> (f64, f64) {
    let mesh = &solid.mesh;
    let params = mesh.attributes.params.as_ref().unwrap();
    let (t0, t1) = solid.body.theta_range();
    let wall = |v: usize| {
        matches!(
            params[v].sheet,
            Sheet::Outer | Sheet::Inner | Sheet::OuterChord | Sheet::InnerChord | Sheet::InnerJoint
        )
    };
    let at = |v: usize, theta: f64, made: &[Sheet]| {
        made.contains(&params[v].sheet) || (wall(v) && params[v].theta == theta)
    };
    let (mut volume, mut allowance) = (0.0, 0.0);
    for (theta, made) in [
        (t1, &[Sheet::LipBead, Sheet::LipDome, Sheet::LipCap][..]),
        (t0, &[Sheet::ApexDome, Sheet::ApexCap][..]),
    ] {
        let rim: Vec<DVec3> = (0..mesh.positions.len())
            .filter(|&v| wall(v) && params[v].theta == theta)
            .map(|v| mesh.positions[v])
            .collect();
        if rim.len() < 3 {
            continue;
        }
        let tris: Vec<[DVec3; 3]> = mesh
            .triangles
            .iter()
            .filter(|t| t.iter().all(|&v| at(v as usize, theta, made)))
            .filter(|t| t.iter().any(|&v| made.contains(&params[v as usize].sheet)))
            .map(|t| t.map(|v| mesh.positions[v as usize]))
            .collect();
        // The plane through the first point of the end's loops (both walls':
        // the inner one is the outer's offset along its normal, so off the
        // section's plane by the wall's tilt), the point furthest from it and
        // the one furthest from the line between them. Where the loops are
        // not in it, no closure is measured: a cone from a point in the plane
        // was tried and came out thousands of mm³ off on the limpets.
        let origin = rim[0];
        let far = |key: &dyn Fn(DVec3) -> f64| {
            rim.iter()
                .copied()
                .max_by(|a, b| key(*a).total_cmp(&key(*b)))
                .unwrap()
        };
        let p1 = far(&|p| p.distance(origin));
        let line = (p1 - origin).normalize();
        let p2 = far(&|p| (p - origin).cross(line).length());
        let normal = (p1 - origin).cross(p2 - origin).normalize();
        let planar = rim.iter().all(|p| (*p - origin).dot(normal).abs() < 1e-3);
        if planar {
            volume += tris
                .iter()
                .map(|[a, b, c]| (*a - origin).dot((*b - origin).cross(*c - origin)) / 6.0)
                .sum::<f64>();
        } else {
            let outer_loop: f64 = tris
                .iter()
                .flat_map(|t| [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])])
                .filter(|(a, b)| rim.contains(a) && rim.contains(b))
                .map(|(a, b)| a.distance(b))
                .sum();
            let t = solid.thickness_mm();
            allowance += (std::f64::consts::PI / 8.0 + 0.5 * 3f64.sqrt()) * t * t * outer_loop;
        }
    }
    (volume, allowance)
}

/// The volume the rounded chord corners take off the solid the integral
/// measures (the mesh rounds each convex corner of the outer loop; the
/// integral keeps the mitre): per row, the area between the corner's exact
/// point and the loop's moved ([`Sheet::Derived`]) points with their two
/// unmoved neighbours, swept along the corner's path to the next rows.
fn rounded_corners_volume(solid: &Solid, outer: &dyn shellprint::shell::surface::Surface) -> f64 {
    let mesh = &solid.mesh;
    let params = mesh.attributes.params.as_ref().unwrap();
    let place = solid.placement();
    let mut rows: std::collections::BTreeMap<u64, Vec<usize>> = Default::default();
    for (v, p) in params.iter().enumerate() {
        if matches!(p.sheet, Sheet::Outer | Sheet::OuterChord | Sheet::Derived) {
            rows.entry(p.theta.to_bits()).or_default().push(v);
        }
    }
    // (θ, corner s) → (the corner's exact point, the area rounded off).
    let mut corners: std::collections::BTreeMap<(u64, u64), (DVec3, f64)> = Default::default();
    for (theta_bits, mut ring) in rows {
        ring.sort_unstable();
        let n = ring.len();
        let derived = |k: usize| params[ring[k % n]].sheet == Sheet::Derived;
        let Some(start) = (0..n).find(|&k| !derived(k)) else {
            continue;
        };
        let mut k = start;
        while k < start + n {
            if !derived(k) {
                k += 1;
                continue;
            }
            let run_start = k;
            while derived(k) {
                k += 1;
            }
            let s = params[ring[run_start % n]].s;
            let theta = f64::from_bits(theta_bits);
            let c = outer.point(s, theta) + place;
            let poly: Vec<DVec3> = std::iter::once(c)
                .chain((run_start - 1..=k).map(|j| mesh.positions[ring[j % n]]))
                .collect();
            let twice: DVec3 = (0..poly.len())
                .map(|i| (poly[i] - c).cross(poly[(i + 1) % poly.len()] - c))
                .sum();
            corners.insert((theta_bits, s.to_bits()), (c, 0.5 * twice.length()));
        }
    }
    // Sweep each corner's area along its path: half the step to the row
    // before and half to the row after (rows ordered by θ within a corner).
    let mut by_corner: std::collections::BTreeMap<u64, Vec<(f64, DVec3, f64)>> = Default::default();
    for ((tb, sb), (c, a)) in corners {
        by_corner
            .entry(sb)
            .or_default()
            .push((f64::from_bits(tb), c, a));
    }
    by_corner
        .values_mut()
        .map(|path| {
            path.sort_by(|x, y| x.0.total_cmp(&y.0));
            (0..path.len())
                .map(|i| {
                    let back = if i > 0 {
                        path[i].1.distance(path[i - 1].1)
                    } else {
                        0.0
                    };
                    let on = path.get(i + 1).map_or(0.0, |q| q.1.distance(path[i].1));
                    path[i].2 * 0.5 * (back + on)
                })
                .sum::<f64>()
        })
        .sum()
}

/// Panels along θ for the outer wall: enough for the narrowest relief.
fn outer_theta_panels(spec: &ShellSpec, theta: (f64, f64)) -> usize {
    let relief = match &spec.model {
        ModelSpec::Cortie(c) => c.nodules.as_ref().map(|n| n.width_theta_deg.to_radians()),
        ModelSpec::Torus(t) if t.ridge_amplitude > 0.0 => {
            Some(std::f64::consts::TAU / t.ridge_frequency.max(1e-9) / 4.0)
        }
        _ => None,
    };
    match relief {
        Some(w) => (((theta.1 - theta.0) / (w / 3.0)).ceil() as usize).max(384),
        None => 384,
    }
}

fn arc_panels(spec: &ShellSpec) -> usize {
    match &spec.model {
        ModelSpec::Cortie(c) if c.nodules.as_ref().is_some_and(|n| n.width_s_deg < 30.0) => 256,
        _ => 96,
    }
}

#[test]
fn every_preset_is_a_closed_sphere_whose_volume_matches_the_integral() {
    let all = presets();
    assert!(all.len() >= 22, "presets: {}", all.len());
    let mut failures = Vec::new();
    for (name, spec, solid) in all {
        if solid.fused {
            // The union of whorls: closed and one piece, but it may ring
            // an open umbilicus (genus 1), and its volume is less than the
            // flux integral, which counts the overlap twice (tests/fuse.rs
            // checks a union's volume against a closed form).
            let topo = solid.mesh.topology();
            assert!(
                topo.is_closed_oriented() && topo.components == 1,
                "{name}: {topo:?}"
            );
            continue;
        }
        assert_closed_sphere(name, solid);

        let surfaces = spec.surfaces().unwrap();
        let sigma = volume::orientation(surfaces.base.as_ref());
        let loops = volume::Loops {
            outer: surfaces.outer.as_ref(),
            base: surfaces.base.as_ref(),
            sigma,
            t: solid.thickness_mm(),
            closed: surfaces.outer.s_closed(),
            in_plane: in_plane(solid),
        };
        let theta = surfaces.outer.theta_range();
        let panels = (arc_panels(spec), outer_theta_panels(spec, theta), 192);
        let expected =
            volume::solid_volume(&loops, theta, solid.cavity().map(|c| c.theta_start), panels);
        // The lip's bead and the apex's dome stand beyond the sections the
        // integral ends at.
        let (beyond, allowance) = added_beyond_the_end_sections(solid);
        let got = solid.mesh.signed_volume() - beyond;
        let rounded = rounded_corners_volume(solid, surfaces.outer.as_ref());
        // Every edge keeps within the chord tolerance of the surface, so the
        // mesh lies in a band of that width around it: the volumes differ by
        // at most tolerance × area (plus the integral's own 0.1%), once what
        // the rounded corners take off (the integral keeps the mitre) is
        // added back: up to 2% of conch, whose cavity starts at turn 7 of 8.
        let area = solid.mesh.area();
        let bound = solid.chord_tol_mm * area + 0.001 * expected;
        let off = got + rounded - expected;
        let line = format!(
            "{name}: mesh volume {got:.1} mm³ (less {beyond:.1} mm³ beyond the end sections; allowed {allowance:.1} more; {rounded:.1} mm³ taken off at the rounded corners), integral {expected:.1} mm³ (off {:.1} mm³ once the corners are added back, {:.3}%; bound {bound:.1} mm³ at {:.3} mm)",
            off.abs(),
            100.0 * off.abs() / expected,
            solid.chord_tol_mm
        );
        eprintln!("{line}");
        if off < -bound || off > bound + allowance {
            failures.push(line);
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}
