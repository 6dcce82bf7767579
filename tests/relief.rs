//! Relief: the `[relief]` table moves the outer wall along the base's
//! normal by what it asks, and the relief presets print.
//!
//! Normals here are the base surface's, taken by central differences of
//! its points (not the library's relief code); heights are measured on the
//! written mesh or on the outer surface against that normal.

use glam::DVec3;
use shellprint::mesh::Sheet;
use shellprint::mesh::build::build_solid;
use shellprint::mesh::tessellate::TessellationOptions;
use shellprint::shell::Surface;
use shellprint::shell::presets::shell_preset;
use shellprint::shell::spec::ShellSpec;
use std::f64::consts::TAU;
use std::process::Command;

/// A Raup tube away from its axis (no whorl so small that an outward
/// height would fold its inner side), with `relief` appended.
fn raup_with(relief: &str) -> ShellSpec {
    let text = format!(
        r#"
size_mm = 60
[model]
kind = "raup"
r0 = 1.0
z0 = -1.2
k = 2.0
theta_turns = [0.0, 1.5]
aperture_scale = 0.9
{relief}
"#
    );
    ShellSpec::from_toml_str(&text, "test").unwrap()
}

/// The unit normal of `surface` at (s, θ) by central differences,
/// oriented like `towards`.
fn fd_normal(surface: &dyn Surface, s: f64, t: f64, towards: DVec3) -> DVec3 {
    let e = 1e-6;
    let ds = surface.point(s + e, t) - surface.point(s - e, t);
    let dt = surface.point(s, t + e) - surface.point(s, t - e);
    let n = ds.cross(dt).normalize();
    if n.dot(towards) < 0.0 { -n } else { n }
}

#[test]
fn a_constant_height_moves_every_outer_vertex_by_it_along_the_base_normal() {
    let h = 0.5;
    // No fade at the lip: the same height right up to it.
    let spec = raup_with(&format!(
        "[relief]\ngrow = false\nlip_fade_deg = 0\noffset_mm = {h}"
    ));
    let surfaces = spec.surfaces().unwrap();
    assert!(surfaces.notes.is_empty(), "{:?}", surfaces.notes);
    let solid = build_solid(&spec, &TessellationOptions::from_spec(&spec)).unwrap();
    let placement = solid.placement();
    let params = solid.mesh.attributes.params.as_ref().unwrap();
    let mut checked = 0;
    for (v, p) in solid.mesh.positions.iter().zip(params) {
        if p.sheet != Sheet::Outer {
            continue;
        }
        let on_base = surfaces.base.point(p.s, p.theta) + placement;
        let d = *v - on_base;
        let n = fd_normal(surfaces.base.as_ref(), p.s, p.theta, d);
        assert!(
            (d.length() - h).abs() < solid.chord_tol_mm,
            "moved {} at (s, θ) = ({}, {})",
            d.length(),
            p.s,
            p.theta
        );
        assert!(
            d.normalize().dot(n) > 1.0 - 1e-6,
            "not along the normal at ({}, {})",
            p.s,
            p.theta
        );
        checked += 1;
    }
    assert!(checked > 1000, "{checked} outer vertices");
    // Outward: the relieved shell holds more than the bare one.
    let bare = raup_with("");
    let bare_solid = build_solid(&bare, &TessellationOptions::from_spec(&bare)).unwrap();
    let (a, b) = (solid.mesh.signed_volume(), bare_solid.mesh.signed_volume());
    assert!(a > b, "volume {a} with the offset, {b} without");
}

/// Heights of the outer surface over the base along the base's normal,
/// around one turn at s, `n` samples.
fn heights_around_a_turn(spec: &ShellSpec, s: f64, t_start: f64, n: usize) -> Vec<f64> {
    let surfaces = spec.surfaces().unwrap();
    (0..n)
        .map(|i| {
            let t = t_start + TAU * i as f64 / n as f64;
            let d = surfaces.outer.point(s, t) - surfaces.base.point(s, t);
            let nrm = fd_normal(surfaces.base.as_ref(), s, t, d);
            d.dot(nrm)
        })
        .collect()
}

fn count_maxima(h: &[f64], above: f64) -> usize {
    let n = h.len();
    (0..n)
        .filter(|&i| {
            let (a, b, c) = (h[(i + n - 1) % n], h[i], h[(i + 1) % n]);
            b > above && b > a && b >= c
        })
        .count()
}

#[test]
fn ribs_repeat_the_asked_number_of_times_a_turn_at_their_height() {
    for (per_turn, varix) in [(7, None), (12, Some(4))] {
        let varix_lines = varix.map_or(String::new(), |k: u32| {
            format!("varix_every = {k}\nvarix_height_mm = 2.0\n")
        });
        let spec = raup_with(&format!(
            "[relief]\ngrow = false\n[relief.ribs]\nper_turn = {per_turn}\nheight_mm = 0.8\nwidth_deg = 6\n{varix_lines}"
        ));
        // One turn inside the shell, clear of the lip's fade.
        let h = heights_around_a_turn(&spec, 0.3, 0.2, 7200);
        assert_eq!(count_maxima(&h, 0.1), per_turn, "{per_turn} ribs a turn");
        let top = h.iter().copied().fold(f64::MIN, f64::max);
        let want = if varix.is_some() { 2.0 } else { 0.8 };
        assert!((top - want).abs() < 1e-3, "highest {top}, asked {want}");
        if let Some(k) = varix {
            // The varices are the maxima above the ribs' height.
            assert_eq!(count_maxima(&h, 1.0), per_turn / k as usize);
        }
    }
}

#[test]
fn a_spines_height_above_the_base_is_what_was_asked_within_the_chord_tolerance() {
    let height = 3.0;
    let spec = raup_with(&format!(
        "[relief]\ngrow = false\n[relief.spines]\nat = \"lattice\"\nper_turn = 4\nphase_deg = 45\npositions_deg = [20]\nheight_mm = {height}\nbase_width_mm = 6\nsharpness = 2.5"
    ));
    let surfaces = spec.surfaces().unwrap();
    let solid = build_solid(&spec, &TessellationOptions::from_spec(&spec)).unwrap();
    let placement = solid.placement();
    let tol = solid.chord_tol_mm;
    // Spines at θ = 45° + j·90°; the first three turns' worth inside 1.5 turns.
    for j in 0..5 {
        let (s, t) = (20f64.to_radians(), (45.0 + 90.0 * j as f64).to_radians());
        let centre = surfaces.base.point(s, t) + placement;
        let out = surfaces.outer.point(s, t) + placement;
        let n = fd_normal(surfaces.base.as_ref(), s, t, out - centre);
        let top = solid
            .mesh
            .positions
            .iter()
            .filter(|v| (**v - centre).length() < 6.0)
            .map(|v| (*v - centre).dot(n))
            .fold(f64::MIN, f64::max);
        assert!(
            top <= height + 1e-6 && top >= height - 2.5 * tol,
            "spine {j}: tip {top} mm above the base, asked {height} (tolerance {tol})"
        );
    }
}

#[test]
fn relief_surfaces_have_derivatives_that_agree_with_central_differences() {
    for name in [
        "hexaplex-radix",
        "epitonium-ribs",
        "murex-spines",
        "striped-relief",
    ] {
        let spec = shell_preset(name).unwrap();
        let outer = spec.surfaces().unwrap().outer;
        let (s0, s1) = outer.s_range();
        let (t0, t1) = outer.theta_range();
        let e = 1e-6;
        let mut worst: f64 = 0.0;
        for i in 0..40 {
            for j in 0..40 {
                let s = s0 + (s1 - s0) * (i as f64 + 0.37) / 40.0;
                let t = t0 + (t1 - t0) * (j as f64 + 0.61) / 40.0;
                let p = outer.eval(s, t);
                let ds = (outer.point(s + e, t) - outer.point(s - e, t)) / (2.0 * e);
                let dt = (outer.point(s, t + e) - outer.point(s, t - e)) / (2.0 * e);
                let scale = 1.0 + ds.length().max(dt.length());
                worst = worst.max((p.ds - ds).length() / scale);
                worst = worst.max((p.dtheta - dt).length() / scale);
            }
        }
        assert!(
            worst < 1e-5,
            "{name}: derivative off by {worst:e} (relative)"
        );
    }
}

#[test]
fn relief_that_would_fold_the_wall_is_lowered_and_said() {
    // A 6 mm offset on the full spire: the tube's inner side, close to the
    // axis, curves tighter than that.
    let spec = ShellSpec::from_toml_str(
        r#"
size_mm = 60
[model]
kind = "raup"
r0 = 1.0
z0 = -1.2
k = 2.0
theta_turns = [-2.0, 1.5]
[relief]
grow = false
offset_mm = 6.0
"#,
        "test",
    )
    .unwrap();
    let surfaces = spec.surfaces().unwrap();
    assert!(
        surfaces.notes.iter().any(|n| n.contains("relief lowered")),
        "{:?}",
        surfaces.notes
    );
    // Nowhere does the outer wall turn inside out against the base.
    let (s0, s1) = surfaces.base.s_range();
    let (t0, t1) = surfaces.base.theta_range();
    for i in 0..64 {
        for j in 0..400 {
            let s = s0 + (s1 - s0) * i as f64 / 64.0;
            let t = t0 + (t1 - t0) * (j as f64 + 0.5) / 400.0;
            let b = surfaces.base.eval(s, t);
            let o = surfaces.outer.eval(s, t);
            let (nb, no) = (b.ds.cross(b.dtheta), o.ds.cross(o.dtheta));
            assert!(nb.dot(no) > 0.0, "folded at (s, θ) = ({s}, {t})");
        }
    }
}

#[test]
fn a_shell_raised_by_its_own_pattern_is_high_where_its_pigment_is() {
    let spec = shell_preset("striped-relief").unwrap();
    let surfaces = spec.surfaces().unwrap();
    let pattern = surfaces.pattern.as_ref().expect("its own pattern, shared");
    let (s0, s1) = surfaces.base.s_range();
    let (t0, t1) = surfaces.base.theta_range();
    let (mut hs, mut vs) = (Vec::new(), Vec::new());
    // The last whorl, clear of the lip's fade, where the stripes are wide.
    for i in 0..200 {
        for j in 0..50 {
            let s = s0 + (s1 - s0) * (i as f64 + 0.5) / 200.0;
            let t = t1 - 0.2 - (t1 - t0) * 0.15 * j as f64 / 50.0;
            let d = surfaces.outer.point(s, t) - surfaces.base.point(s, t);
            hs.push(d.length());
            vs.push(pattern.value_at(s, t));
        }
    }
    let r = pearson(&hs, &vs);
    assert!(r > 0.8, "height and pigment correlate by {r}");
}

fn pearson(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let cov: f64 = a.iter().zip(b).map(|(x, y)| (x - ma) * (y - mb)).sum();
    let va: f64 = a.iter().map(|x| (x - ma).powi(2)).sum();
    let vb: f64 = b.iter().map(|y| (y - mb).powi(2)).sum();
    cov / (va * vb).sqrt()
}

#[test]
fn bad_relief_fields_are_named() {
    let cases = [
        (
            "[relief.spines]\nat = \"varices\"\npositions_deg = [0]\nheight_mm = 2\nbase_width_mm = 2",
            "relief.spines.at",
        ),
        (
            "[relief.ribs]\nper_turn = 10\nheight_mm = 1\nwidth_deg = 90",
            "relief.ribs.width_deg",
        ),
        (
            "[relief.ribs]\nper_turn = 10\nheight_mm = -1\nwidth_deg = 5",
            "relief.ribs.height_mm",
        ),
        ("[relief.pattern]\nheight_mm = 1", "relief.pattern"),
        (
            "[relief.spines]\nat = \"lattice\"\nper_turn = 1000\npositions_deg = [0, 10, 20, 30]\nheight_mm = 2\nbase_width_mm = 2",
            "relief.spines.max_count",
        ),
    ];
    for (relief, field) in cases {
        let text = format!(
            "size_mm = 60\n[model]\nkind = \"raup\"\nr0 = 1.0\nz0 = -1.2\nk = 2.0\ntheta_turns = [0.0, 1.5]\n{relief}\n"
        );
        let err = ShellSpec::from_toml_str(&text, "test")
            .and_then(|s| s.surfaces().map(|_| ()))
            .expect_err(relief);
        assert!(
            err.to_string().contains(field),
            "{relief}: {err} does not name {field}"
        );
    }
}

/// Every relief preset, generated for every built-in profile, passes the
/// check of what it writes: closed, one shell, no intersecting pairs, walls
/// above the profile's minimum.
#[test]
fn every_relief_preset_passes_generate_profile_for_every_builtin_profile() {
    let dir = tempfile::tempdir().unwrap();
    let mut failures = Vec::new();
    for preset in [
        "hexaplex-radix",
        "epitonium-ribs",
        "murex-spines",
        "striped-relief",
    ] {
        for profile in [
            "fdm-pla-0.4",
            "fdm-pla-0.4-mmu",
            "hp-mjf-color",
            "resin-msla",
            "sandstone-cjp",
        ] {
            let out = dir.path().join(format!("{preset}-{profile}.stl"));
            let run = Command::new(env!("CARGO_BIN_EXE_shellprint"))
                .args(["generate", "--preset", preset, "--profile", profile, "-o"])
                .arg(&out)
                .output()
                .unwrap();
            let stdout = String::from_utf8_lossy(&run.stdout).to_string();
            let ok = run.status.success()
                && stdout.contains("PASS")
                && stdout.contains("no self-intersection")
                && out.exists();
            if !ok {
                failures.push(format!(
                    "{preset} for {profile}: {}\n{stdout}{}",
                    run.status,
                    String::from_utf8_lossy(&run.stderr)
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
