//! The maths of the shell models, tested against independent facts.

use glam::DVec3;
use proptest::prelude::*;
use shellprint::shell::models::curve::Circle;
use shellprint::shell::models::nodules::Nodules;
use shellprint::shell::models::raup::Raup;
use shellprint::shell::presets::shell_preset;
use shellprint::shell::relief::HeightSource;
use shellprint::shell::spec::ShellSpec;
use shellprint::shell::surface::Surface;
use std::f64::consts::TAU;

/// Analytic ∂p/∂s and ∂p/∂θ agree with central differences.
pub fn assert_derivatives(name: &str, surface: &dyn Surface) {
    let (s0, s1) = surface.s_range();
    let (t0, t1) = surface.theta_range();
    let h = 1e-6;
    for i in 1..12 {
        for j in 1..12 {
            let s = s0 + (s1 - s0) * i as f64 / 12.0;
            let t = t0 + (t1 - t0) * j as f64 / 12.0;
            let e = surface.eval(s, t);
            // `point` may be its own, cheaper code: it must be eval's point.
            let p = surface.point(s, t);
            assert!(
                (p - e.p).length() <= 1e-12 * e.p.length().max(1.0),
                "{name} point at ({s}, {t}): {p:?} vs eval {:?}",
                e.p
            );
            let ds = (surface.point(s + h, t) - surface.point(s - h, t)) / (2.0 * h);
            let dt = (surface.point(s, t + h) - surface.point(s, t - h)) / (2.0 * h);
            let scale = e.ds.length().max(e.dtheta.length()).max(1e-9);
            assert!(
                (e.ds - ds).length() < 1e-5 * scale,
                "{name} ∂s at ({s}, {t}): {:?} vs {ds:?}",
                e.ds
            );
            assert!(
                (e.dtheta - dt).length() < 1e-5 * scale,
                "{name} ∂θ at ({s}, {t}): {:?} vs {dt:?}",
                e.dtheta
            );
        }
    }
}

#[test]
fn exact_derivatives_agree_with_finite_differences_for_every_preset() {
    for name in shellprint::shell::presets::shell_preset_names() {
        let spec = shell_preset(name).unwrap();
        let surfaces = spec.surfaces().unwrap();
        assert_derivatives(name, surfaces.outer.as_ref());
        assert_derivatives(name, surfaces.base.as_ref());
    }
}

#[test]
fn custom_apertures_have_exact_derivatives() {
    for aperture in [
        r#"points = [[1.0, 0.0], [0.3, 0.9], [-0.8, 0.4], [-0.6, -0.7], [0.4, -0.8]]"#,
        r#"svg = "M 10 0 C 10 8 4 12 0 12 C -6 12 -9 5 -9 0 Q -9 -10 0 -10 Z""#,
    ] {
        for model in [
            "kind = \"raup\"\nr0 = 1.0\nz0 = -1.0\nk = 2.0\ntheta_turns = [-2.0, 2.0]",
            "kind = \"cortie\"\nalpha_deg = 85\nbeta_deg = 10\nphi_deg = 20\ns_deg = [0, 360]\ntheta_turns = [0, 4]\nA = 10\na = 4\nb = 3",
        ] {
            let text = format!("[model]\n{model}\n[aperture]\n{aperture}\n");
            let spec = ShellSpec::from_toml_str(&text, "test").unwrap();
            let surfaces = spec.surfaces().unwrap();
            assert_derivatives("custom", surfaces.outer.as_ref());
            let solid = crate::build(&spec);
            crate::assert_closed_sphere("custom aperture", &solid);
        }
    }
}

#[test]
fn raup_tangent_whorls_touch_without_overlapping() {
    let (r0, z0, k) = (1.0, -1.2, 2.0);
    let radius = Raup::<Circle>::tangent_radius(r0, z0, k);
    let raup = Raup {
        r0,
        z0,
        k,
        aperture_radius0: radius,
        handedness: 1.0,
        theta_range: (-TAU, TAU),
        curve: Circle,
    };
    for theta in [-2.0, -0.5, 0.0, 0.7] {
        // Aperture centres and radii at θ and θ + 2π.
        let g = |t: f64| k.powf(t / TAU);
        let c = |t: f64| DVec3::new(r0 * g(t) * t.cos(), r0 * g(t) * t.sin(), z0 * g(t));
        let (ra, rb) = (radius * g(theta), radius * g(theta + TAU));
        assert!((c(theta).distance(c(theta + TAU)) - (ra + rb)).abs() < 1e-12);
        // The sampled circles come within a sampling error of each other.
        let n = 4096;
        let a: Vec<_> = (0..n)
            .map(|i| raup.point(TAU * i as f64 / n as f64, theta))
            .collect();
        let b: Vec<_> = (0..n)
            .map(|i| raup.point(TAU * i as f64 / n as f64, theta + TAU))
            .collect();
        let gap = a
            .iter()
            .map(|p| b.iter().map(|q| p.distance(*q)).fold(f64::MAX, f64::min))
            .fold(f64::MAX, f64::min);
        assert!(gap < 1e-3 * ra, "gap {gap} at θ = {theta}");
        // No point of the later whorl lies inside the earlier circle.
        let inside = b
            .iter()
            .filter(|q| q.distance(c(theta)) < ra * (1.0 - 1e-9))
            .count();
        assert_eq!(inside, 0);
    }
}

#[test]
fn sinistral_is_the_mirror_image_of_dextral() {
    let dex = shell_preset("natalina").unwrap();
    let mut sin = dex.clone();
    sin.handedness = shellprint::shell::spec::Handedness::Sinistral;
    let (d, s) = (dex.surfaces().unwrap(), sin.surfaces().unwrap());
    for i in 0..50 {
        let (u, t) = (-4.0 + 0.13 * i as f64, 0.6 * i as f64);
        let (p, q) = (d.outer.point(u, t), s.outer.point(u, t));
        assert_eq!(q, DVec3::new(-p.x, p.y, p.z));
    }
    let (a, b) = (crate::build(&dex), crate::build(&sin));
    crate::assert_closed_sphere("sinistral", &b);
    let (va, vb) = (a.mesh.signed_volume(), b.mesh.signed_volume());
    assert!((va - vb).abs() < 1e-9 * va, "{va} vs {vb}");
    // Mirrored bounds.
    let ((la, ha), (lb, hb)) = (a.mesh.bounds().unwrap(), b.mesh.bounds().unwrap());
    assert!(((ha.x - la.x) - (hb.x - lb.x)).abs() < 1e-9);
}

#[test]
fn nodules_repeat_n_times_per_turn() {
    for count in [3.0, 8.0, 8.3] {
        let n = Nodules {
            height: 1.0,
            position: 0.0,
            width_s: 1.0,
            width_theta: 0.2,
            count,
            s_scale: 1.0,
            s_period: None,
            end_fade: None,
        };
        let samples = 20_000;
        let h: Vec<f64> = (0..samples)
            .map(|i| {
                n.height(0.0, TAU * (0.5 / count + 3.0 * i as f64 / samples as f64))
                    .h
            })
            .collect();
        let peaks = (1..samples - 1)
            .filter(|&i| h[i] > h[i - 1] && h[i] >= h[i + 1])
            .count();
        // Whole numbers of nodules in three turns: exactly 3N peaks.
        if count.fract() == 0.0 {
            assert_eq!(peaks, 3 * count as usize, "N = {count}");
        } else {
            let expected = 3.0 * count;
            assert!(
                (peaks as f64 - expected).abs() < 1.0,
                "N = {count}: {peaks} peaks"
            );
        }
        // Period 2π/N exactly.
        for t in [0.1, 1.3, 4.0] {
            let (a, b) = (n.height(0.2, t).h, n.height(0.2, t + TAU / count).h);
            assert!((a - b).abs() < 1e-12, "N = {count}: {a} vs {b}");
        }
    }
}

fn cortie_text(v: &[f64; 11]) -> String {
    format!(
        "size_mm = 40\n[wall]\nthickness_mm = {}\n[mesh]\nchord_tol_mm = 0.02\nmax_triangles = 3000000\n[model]\nkind = \"cortie\"\nalpha_deg = {}\nbeta_deg = {}\nphi_deg = {}\nmu_deg = {}\nomega_deg = {}\ns_deg = [{}, {}]\ntheta_turns = [0.0, {}]\nA = {}\na = {}\nb = 1.0\n",
        v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8], v[9], v[10]
    )
}

proptest! {
    #![proptest_config(crate::proptest_seed::config(24))]

    /// Random Cortie parameters from (and a little beyond) the documented
    /// ranges: never a panic; every accepted spec builds a closed solid,
    /// every rejected one names its field.
    #[test]
    fn random_cortie_specs_give_closed_solids_or_clear_errors(
        thickness in 0.2f64..3.0,
        alpha in 60.0f64..89.5,
        beta in -60.0f64..95.0,
        phi in -90.0f64..90.0,
        mu in -15.0f64..15.0,
        omega in -45.0f64..45.0,
        s0 in -300.0f64..0.0,
        width in -20.0f64..360.0,
        turns in 0.2f64..6.0,
        distance in 0.0f64..30.0,
        a in 0.3f64..5.0,
    ) {
        let text = cortie_text(&[thickness, alpha, beta, phi, mu, omega, s0, s0 + width, turns, distance, a]);
        match ShellSpec::from_toml_str(&text, "random") {
            Ok(spec) => {
                let opts = shellprint::mesh::tessellate::TessellationOptions::from_spec(&spec);
                match shellprint::mesh::build::build_solid(&spec, &opts) {
                    Ok(solid) => {
                        let topo = solid.mesh.topology();
                        prop_assert!(topo.is_closed_oriented(), "{text}\n{topo:?}");
                        prop_assert_eq!(topo.euler_characteristic(), 2, "{}", text);
                        prop_assert!(solid.mesh.signed_volume() > 0.0, "{}", text);
                    }
                    Err(e) => prop_assert!(e.to_string().contains(':'), "{e}"),
                }
            }
            Err(e) => {
                let msg = e.to_string();
                prop_assert!(msg.starts_with("model.") || msg.starts_with("wall.") || msg.starts_with("random:"), "{msg}");
            }
        }
    }
}

#[test]
fn a_zero_radius_apex_closes_in_a_point_and_others_get_a_cap() {
    // Williams' torus starts with w(0) = 0: every apex point coincides.
    let torus = crate::build(&shell_preset("periwinkle").unwrap());
    assert!(torus.apex_point());
    crate::assert_closed_sphere("periwinkle", &torus);
    let cortie = crate::build(&shell_preset("natalina").unwrap());
    assert!(!cortie.apex_point());
}

/// Where a preset's aperture had its suture end carried into the previous
/// whorl (its note says so), that end lies inside the previous whorl's
/// section — checked on the body's own outer surface, in 3-D: the section
/// one turn earlier, in the same half-plane through the axis, as a polygon
/// in (distance from the axis, height) closed by its chord.
#[test]
fn a_carried_suture_end_lies_inside_the_previous_whorl() {
    use shellprint::shell::body::ShellBody;
    use shellprint::shell::presets::shell_preset_names;
    let mut carried = 0;
    for name in shell_preset_names() {
        let spec = shell_preset(name).unwrap();
        let body = ShellBody::from_spec(&spec).unwrap();
        if !body
            .notes()
            .iter()
            .any(|n| n.contains("suture end carried"))
        {
            continue;
        }
        carried += 1;
        let outer = body.outer();
        let (s0, s1) = outer.s_range();
        let (t0, t1) = outer.theta_range();
        let plane = |p: DVec3| (p.truncate().length(), p.z);
        for k in 0..8 {
            let theta = t1 - 0.999 * TAU * k as f64 / 8.0;
            if theta - TAU < t0 {
                continue;
            }
            let polygon: Vec<(f64, f64)> = (0..=400)
                .map(|i| plane(outer.point(s0 + (s1 - s0) * i as f64 / 400.0, theta - TAU)))
                .collect();
            // The suture end: the one farther from the axis.
            let (a, b) = (plane(outer.point(s0, theta)), plane(outer.point(s1, theta)));
            let end = if b.0 >= a.0 { b } else { a };
            let mut inside = false;
            for i in 0..polygon.len() {
                let (p, q) = (polygon[i], polygon[(i + 1) % polygon.len()]);
                if (p.1 > end.1) != (q.1 > end.1)
                    && end.0 < p.0 + (end.1 - p.1) * (q.0 - p.0) / (q.1 - p.1)
                {
                    inside = !inside;
                }
            }
            assert!(
                inside,
                "{name}: suture end {end:?} at θ {theta} is outside the previous whorl"
            );
        }
    }
    assert!(
        carried >= 4,
        "only {carried} presets carried their suture end"
    );
}

/// As θ grows, every point of an open, coiled aperture leaves its plane on
/// the same side: the base surface's analytic ∂p/∂θ has one sign against
/// the section's plane normal (taken from the loop's own points) all along
/// the curve and its chord. Where it changed sign the sweep turned back
/// through itself, and no piece of the shell was a solid: natalina's
/// aperture reached 9.6% of its height across the line where it does, in a
/// plane that keeps it 12% of its height from the axis. Closed curves and
/// limpets stay as modelled, so they are not asked.
#[test]
fn no_open_aperture_sweeps_back_through_its_own_plane() {
    use shellprint::shell::body::ShellBody;
    use shellprint::shell::presets::shell_preset_names;
    let mut asked = Vec::new();
    for name in shell_preset_names() {
        let body = ShellBody::from_spec(&shell_preset(name).unwrap()).unwrap();
        let base = body.base();
        let (t0, t1) = body.theta_range();
        if base.s_closed() || (t1 - t0) < base.whorl_period() {
            continue;
        }
        asked.push(name);
        let (s0, s1) = base.s_range();
        for j in 0..=8 {
            let theta = t0 + (t1 - t0) * j as f64 / 8.0;
            let section = body.section(theta);
            let n = section.plane_normal;
            let speed = |p: DVec3, dp: DVec3| (dp.dot(n), p.length());
            let mut speeds: Vec<(f64, f64)> = (0..=400)
                .map(|i| {
                    let e = base.eval(s0 + (s1 - s0) * i as f64 / 400.0, theta);
                    speed(e.p, e.dtheta)
                })
                .collect();
            // The chord's points move as the affine mean of its ends.
            let (a, b) = (base.eval(s1, theta), base.eval(s0, theta));
            for k in 1..20 {
                let l = k as f64 / 20.0;
                speeds.push(speed(
                    a.p + l * (b.p - a.p),
                    a.dtheta + l * (b.dtheta - a.dtheta),
                ));
            }
            let scale = speeds
                .iter()
                .map(|&(w, r)| w.abs().max(r))
                .fold(0.0, f64::max);
            let (lo, hi) = speeds
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &(w, _)| {
                    (lo.min(w), hi.max(w))
                });
            assert!(
                lo >= -1e-9 * scale || hi <= 1e-9 * scale,
                "{name} at θ = {theta:.3}: the normal speed runs from {lo:.4} to {hi:.4}"
            );
        }
    }
    // 16 presets when written, the four tilted ones held off their fold
    // line among them.
    assert!(
        ["natalina", "boat-ear-moon", "conch", "ostrich-foot"]
            .iter()
            .all(|n| asked.contains(n))
            && asked.len() >= 16,
        "{asked:?}"
    );
}

/// Williams' tori as published (c = a) touch the coiling axis in every
/// section; the shell is built with its tube held off it, by 5 % of the
/// tube's radius (`TorusSpec::held_c`), and says so. Measured on the
/// built surface: in each section the nearest point's distance from the
/// axis against the tube's radius (half the section's radial extent).
#[test]
fn a_torus_tube_is_held_off_the_coiling_axis() {
    for name in ["periwinkle", "torus-wentletrap"] {
        let surfaces = shell_preset(name).unwrap().surfaces().unwrap();
        assert!(
            surfaces
                .notes
                .iter()
                .any(|n| n.contains("off the coiling axis")),
            "{name}: {:?}",
            surfaces.notes
        );
        let base = surfaces.base.as_ref();
        let (t0, t1) = base.theta_range();
        let (s0, s1) = base.s_range();
        for k in 1..=40 {
            let theta = t0 + (t1 - t0) * k as f64 / 40.0;
            let radial: Vec<f64> = (0..720)
                .map(|j| {
                    let p = base.point(s0 + (s1 - s0) * j as f64 / 720.0, theta);
                    p.x.hypot(p.y)
                })
                .collect();
            let near = radial.iter().copied().fold(f64::INFINITY, f64::min);
            let far = radial.iter().copied().fold(0.0, f64::max);
            let tube_radius = 0.5 * (far - near);
            assert!(
                near >= 0.049 * tube_radius,
                "{name} at θ = {theta:.3}: {near:.5} from the axis, tube radius {tube_radius:.5}"
            );
        }
    }
    // A tube already clear of the axis is left as given.
    let text =
        "[model]\nkind = \"torus\"\na = 1.0\nc = 1.5\nn = 4.6\nh = 2.0\ntheta_turns = [0.0, 3.0]\n";
    let spec = ShellSpec::from_toml_str(text, "torus").unwrap();
    let surfaces = spec.surfaces().unwrap();
    assert!(
        surfaces.notes.iter().all(|n| !n.contains("coiling axis")),
        "{:?}",
        surfaces.notes
    );
}
