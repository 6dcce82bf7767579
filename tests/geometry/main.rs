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
/// open apertures of more than one whorl).
/// Whether the spec's sections lie in planes through the coiling axis
/// (Cortie's model with μ = Ω = 0; by the formula: the curve's (X, Y) then
/// enter only the radial and axial coordinates).
pub fn meridian(spec: &ShellSpec) -> bool {
    matches!(&spec.model, ModelSpec::Cortie(c) if c.mu_deg == 0.0 && c.omega_deg == 0.0)
}

pub fn in_plane(solid: &Solid) -> bool {
    let (t0, t1) = solid.body.theta_range();
    !solid.body.closed() && t1 - t0 > solid.body.outer().whorl_period()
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
            meridian: meridian(spec),
        };
        let theta = surfaces.outer.theta_range();
        let panels = (arc_panels(spec), outer_theta_panels(spec, theta), 192);
        let expected =
            volume::solid_volume(&loops, theta, solid.cavity().map(|c| c.theta_start), panels);
        let got = solid.mesh.signed_volume();
        // Every edge keeps within the chord tolerance of the surface, so the
        // mesh lies in a band of that width around it: the volumes differ by
        // at most tolerance × area (plus the integral's own 0.1%).
        let area = solid.mesh.area();
        let bound = solid.chord_tol_mm * area + 0.001 * expected;
        let line = format!(
            "{name}: mesh volume {got:.1} mm³, integral {expected:.1} mm³ (off {:.1} mm³, {:.3}%; bound {bound:.1} mm³ at {:.3} mm)",
            (got - expected).abs(),
            100.0 * (got - expected).abs() / expected,
            solid.chord_tol_mm
        );
        eprintln!("{line}");
        if (got - expected).abs() > bound {
            failures.push(line);
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}
