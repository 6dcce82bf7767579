//! Relief as a decorator: p' = p + h·n̂ over any surface, and the model
//! relief (nodules, torus ridges) as height sources.

use crate::derivatives::CUSTOM_APERTURES;
use crate::models::assert_derivatives;
use glam::DVec3;
use shellprint::shell::models::curve::{Circle, GeneratingCurve, Transformed};
use shellprint::shell::models::raup::Raup;
use shellprint::shell::presets::{shell_preset, shell_preset_names};
use shellprint::shell::relief::{ConstantHeight, Displaced};
use shellprint::shell::spec::{ModelSpec, ShellSpec};
use shellprint::shell::surface::{Surface, outward_sign};
use std::f64::consts::TAU;

/// Presets whose outer wall carries relief.
const RELIEF_PRESETS: [&str; 6] = [
    "argonauta",
    "epitonium",
    "lyria",
    "ostrich-foot",
    "precious-wentletrap",
    "torus-wentletrap",
];

fn has_relief(spec: &ShellSpec) -> bool {
    match &spec.model {
        ModelSpec::Cortie(c) => c.nodules.is_some(),
        ModelSpec::Torus(t) => t.ridge_amplitude > 0.0,
        ModelSpec::Raup(_) => false,
    }
}

#[test]
fn the_relief_presets_are_the_ones_with_nodules_or_ridges() {
    let with: Vec<&str> = shell_preset_names()
        .into_iter()
        .filter(|n| has_relief(&shell_preset(n).unwrap()))
        .collect();
    assert_eq!(with, RELIEF_PRESETS);
}

#[test]
fn a_constant_height_moves_every_point_by_h_along_the_outward_normal() {
    for name in shell_preset_names() {
        let base = shell_preset(name).unwrap().surfaces().unwrap().base;
        let sign = outward_sign(base.as_ref());
        for h in [0.7, -0.3] {
            let displaced = Displaced::new(&base, ConstantHeight(h), sign);
            let (s0, s1) = base.s_range();
            let (t0, t1) = base.theta_range();
            for i in 0..=10 {
                for j in 1..=10 {
                    let (s, t) = (
                        s0 + (s1 - s0) * i as f64 / 10.0,
                        t0 + (t1 - t0) * j as f64 / 10.0,
                    );
                    let e = base.eval(s, t);
                    let big_n = e.ds.cross(e.dtheta);
                    if big_n.length() <= 1e-9 * e.ds.length() * e.dtheta.length() {
                        continue; // no normal: a horn torus's axis, an apex point
                    }
                    let n = sign * big_n.normalize();
                    let moved = displaced.point(s, t) - e.p;
                    let scale = 1.0 + e.p.length();
                    assert!(
                        (moved - h * n).length() < 1e-12 * scale,
                        "{name} at ({s}, {t})"
                    );
                }
            }
            // A horn torus (both published tori: c = a) folds into its axis
            // along v = π, where its normal flips: a constant height tears
            // it open there (the torus ridges fade out before it).
            if !matches!(shell_preset(name).unwrap().model, ModelSpec::Torus(_)) {
                assert_derivatives(name, &displaced);
            }
        }
    }
    // A torus clear of its axis displaces smoothly everywhere.
    let text =
        "[model]\nkind = \"torus\"\na = 1.0\nc = 1.5\nn = 4.6\nh = 2.0\ntheta_turns = [0.0, 3.0]\n";
    let base = ShellSpec::from_toml_str(text, "torus")
        .unwrap()
        .surfaces()
        .unwrap()
        .base;
    let displaced = Displaced::new(&base, ConstantHeight(0.5), outward_sign(base.as_ref()));
    assert_derivatives("torus, c = 1.5", &displaced);
}

#[test]
fn a_positive_height_moves_raups_tube_away_from_its_centre_line() {
    let (r0, z0, k) = (1.0, -1.2, 2.0);
    for handedness in [1.0, -1.0] {
        let raup = Raup {
            r0,
            z0,
            k,
            aperture_radius0: Raup::<Circle>::tangent_radius(r0, z0, k),
            handedness,
            theta_range: (-TAU, TAU),
            curve: Circle,
        };
        let rho0 = raup.aperture_radius0;
        let displaced = Displaced::new(&raup, ConstantHeight(0.05), outward_sign(&raup));
        for j in 0..=8 {
            let t = -TAU + TAU * j as f64 / 4.0;
            let g = k.powf(t / TAU);
            let centre = DVec3::new(handedness * r0 * g * t.cos(), r0 * g * t.sin(), z0 * g);
            for i in 0..32 {
                let s = TAU * i as f64 / 32.0;
                let d = displaced.point(s, t).distance(centre);
                // The aperture circle of radius ρ, moved out by 0.05 (the
                // normal lies in no aperture plane, so the distance to the
                // centre grows by a little less than 0.05).
                assert!(d > rho0 * g + 0.04 && d < rho0 * g + 0.05 + 1e-9, "{d}");
            }
        }
    }
}

#[test]
fn displaced_surfaces_have_exact_first_derivatives_for_every_relief_preset() {
    for name in RELIEF_PRESETS {
        let surfaces = shell_preset(name).unwrap().surfaces().unwrap();
        assert_derivatives(name, surfaces.outer.as_ref());
        // The relief is there: outer and base differ.
        let (s0, s1) = surfaces.base.s_range();
        let (t0, t1) = surfaces.base.theta_range();
        let max_gap = (0..400)
            .map(|k| {
                let (s, t) = (
                    s0 + (s1 - s0) * (k % 20) as f64 / 19.0,
                    t0 + (t1 - t0) * k as f64 / 400.0,
                );
                surfaces
                    .outer
                    .point(s, t)
                    .distance(surfaces.base.point(s, t))
            })
            .fold(0.0, f64::max);
        assert!(max_gap > 0.05, "{name}: relief of {max_gap} mm");
    }
}

/// Cortie with μ = Ω = 0: the aperture's plane map is then an isometry.
/// A Cortie model whose apertures keep clear of the coiling axis (A sin β ≈
/// 6.9 against a curve 4 × 3 wide): an open curve nearer it would be held
/// off the axis (`shell::models::clearance`) and the nodules' known height
/// below would be against a changed perimeter.
const PLAIN_CORTIE: &str = "kind = \"cortie\"\nalpha_deg = 85\nbeta_deg = 10\nphi_deg = 20\ns_deg = [0, 360]\ntheta_turns = [0, 4]\nA = 40\na = 4\nb = 3";

fn nodule_spec(model: &str, aperture: &str) -> ShellSpec {
    let nodules = "[model.nodules]\nheight = 0.3\nposition_deg = 90\nwidth_s_deg = 40\nwidth_theta_deg = 15\nper_turn = 6\n";
    let text = format!("[model]\n{model}\n{nodules}[aperture]\n{aperture}\n");
    ShellSpec::from_toml_str(&text, "test").unwrap()
}

#[test]
fn nodules_work_on_custom_apertures() {
    for aperture in CUSTOM_APERTURES {
        let spec = nodule_spec(PLAIN_CORTIE, aperture);
        let surfaces = spec.surfaces().unwrap();
        assert_derivatives(aperture, surfaces.outer.as_ref());
        crate::assert_closed_sphere(aperture, &crate::build(&spec));

        // At a nodule's centre (a quarter of the curve from its start,
        // θ a whole number of nodules) the height is L at θ = 0 grown
        // with the aperture: relative to the aperture's perimeter it is
        // L / (the model aperture's perimeter), whatever θ.
        let ModelSpec::Cortie(c) = &spec.model else {
            unreachable!()
        };
        let curve = Transformed {
            curve: spec.aperture.as_ref().unwrap().curve().unwrap(),
            sx: c.a,
            sy: c.b,
            angle: c.phi_deg.to_radians(),
        };
        let (s0, s1) = curve.s_range();
        let n = 4000;
        let model_perimeter: f64 = (0..n)
            .map(|k| {
                let at = |k: usize| {
                    let p = curve.eval(s0 + (s1 - s0) * k as f64 / n as f64, 0.0);
                    (p.x, p.y)
                };
                let (a, b) = (at(k), at(k + 1));
                (a.0 - b.0).hypot(a.1 - b.1)
            })
            .sum();
        let s = s0 + 0.25 * (s1 - s0);
        let mut peak: f64 = 0.0;
        for m in 1..=20 {
            let theta = TAU * m as f64 / 6.0;
            let h = surfaces
                .outer
                .point(s, theta)
                .distance(surfaces.base.point(s, theta));
            let perimeter =
                shellprint::shell::surface::aperture_perimeter(surfaces.base.as_ref(), theta, n);
            // Neighbouring nodules (60° away, width 15°) add e^−64: nothing.
            let want = 0.3 / model_perimeter;
            peak = peak.max(h);
            assert!(
                (h / perimeter - want).abs() < 1e-6 * want,
                "{aperture}: {} vs {want}",
                h / perimeter
            );
        }
        // Half-way between nodules (2·30°/15° = 4 widths from each) the
        // height is e^−16 of theirs.
        let between = TAU * 3.5 / 6.0;
        let gap = surfaces
            .outer
            .point(s, between)
            .distance(surfaces.base.point(s, between));
        assert!(gap < 1e-6 * peak, "{gap} vs {peak}");
    }
}

/// Local maxima of a sampled function.
fn peaks(h: &[f64]) -> usize {
    (1..h.len() - 1)
        .filter(|&i| h[i] > h[i - 1] && h[i] >= h[i + 1])
        .count()
}

#[test]
fn nodules_on_the_displaced_surface_repeat_n_times_per_turn() {
    // (Argonauta's 30 nodules per turn, 20° wide, overlap into a ripple
    // smaller than the shell's growth between them: no separate maxima.)
    for (name, per_turn, s) in [
        ("lyria", 8.0, 0.0),
        ("epitonium", 8.3, -60.0),
        ("ostrich-foot", 26.0, -15.0),
        ("precious-wentletrap", 60.0, 40.0),
    ] {
        let surfaces = shell_preset(name).unwrap().surfaces().unwrap();
        let s = f64::to_radians(s);
        let (_, t1) = surfaces.base.theta_range();
        let turns = 2.0;
        let samples = 20_000;
        let h: Vec<f64> = (0..=samples)
            .map(|i| {
                let t = t1 - TAU * turns * i as f64 / samples as f64;
                surfaces
                    .outer
                    .point(s, t)
                    .distance(surfaces.base.point(s, t))
            })
            .collect();
        let found = peaks(&h) as f64;
        assert!(
            (found - turns * per_turn).abs() <= 1.0,
            "{name}: {found} peaks in {turns} turns"
        );
    }
}

#[test]
fn torus_ridges_repeat_at_their_frequency_and_grow_with_the_tube() {
    let spec = shell_preset("torus-wentletrap").unwrap();
    let ModelSpec::Torus(t) = &spec.model else {
        unreachable!()
    };
    let surfaces = spec.surfaces().unwrap();
    let (t0, t1) = surfaces.base.theta_range();
    let samples = 40_000;
    // Signed height along the outward normal, at the outer equator v = 0.
    let sign = outward_sign(surfaces.base.as_ref());
    let height = |u: f64| {
        let e = surfaces.base.eval(0.0, u);
        (surfaces.outer.point(0.0, u) - e.p).dot(sign * e.normal())
    };
    let h: Vec<f64> = (0..=samples)
        .map(|i| height(t0 + (t1 - t0) * i as f64 / samples as f64))
        .collect();
    let expected = t.ridge_frequency * (t1 - t0) / TAU;
    assert!(
        (peaks(&h) as f64 - expected).abs() <= 1.0,
        "{} ridges",
        peaks(&h)
    );
    // h = scale · w(u) · A · sin(f·u): the ratio to sin(f·u) grows as w.
    let ratio = |u: f64| height(u) / (t.ridge_frequency * u).sin();
    let (ua, ub) = (0.4 * TAU + 0.1, 0.8 * TAU + 0.1);
    let want = (ub / ua).powf(t.power);
    assert!((ratio(ub) / ratio(ua) - want).abs() < 1e-9 * want);
}
