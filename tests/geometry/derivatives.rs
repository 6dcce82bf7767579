//! Second derivatives, growth factors and the outward sign of every model,
//! tested against central differences and independent geometric facts.

use glam::DVec3;
use proptest::prelude::*;
use shellprint::shell::models::aperture::SplineAperture;
use shellprint::shell::models::cortie::{Cortie, CortieAngles};
use shellprint::shell::models::curve::{Circle, CurveJet, Ellipse, GeneratingCurve, Transformed};
use shellprint::shell::models::raup::Raup;
use shellprint::shell::models::torus::ModifiedTorus;
use shellprint::shell::presets::{shell_preset, shell_preset_names};
use shellprint::shell::spec::{Handedness, ShellSpec};
use shellprint::shell::surface::{Surface, aperture_perimeter, outward_sign};
use std::f64::consts::TAU;

/// Step of the central differences, radians.
const H: f64 = 1e-6;
/// Truncation share: a central difference of the exact first derivative
/// errs by H²/6·|p''''|, under 1e-10 of |p''| for every feature here (the
/// narrowest, 0.4° ribs, gives (H/0.007)²/6 ≈ 4e-9); 1e-6 leaves margin.
const TRUNCATION_REL: f64 = 1e-6;
/// Rounding share: the first derivatives are computed to about 1e-14 of
/// their size (a few dozen operations), and the difference divides that
/// error by 2H: 1e-14·|p'|/2e-6 = 5e-9·|p'|; 1e-7 leaves margin.
const ROUNDING_REL: f64 = 1e-7;

fn close(name: &str, what: &str, (s, t): (f64, f64), got: DVec3, want: DVec3, tol: f64) {
    assert!(
        (got - want).length() <= tol,
        "{name} {what} at (s, θ) = ({s}, {t}): analytic {got:?}, differences {want:?}, tolerance {tol:e}"
    );
}

/// Where the 12 × 12 grid samples fall inside each cell. Off the cell
/// corners: a spline's third derivative jumps at its knots (which often
/// sit on simple fractions of the range), and a central difference across
/// a knot is only first-order accurate there.
const GRID_OFFSET: f64 = 0.382;

/// Analytic second derivatives agree with central differences of the exact
/// first derivatives on a 12 × 12 grid inside the domain; `eval2`'s first
/// part is `eval` bit for bit.
pub fn assert_second_derivatives(name: &str, surface: &dyn Surface) {
    let (s0, s1) = surface.s_range();
    let (t0, t1) = surface.theta_range();
    for i in 0..12 {
        for j in 0..12 {
            let s = s0 + (s1 - s0) * (i as f64 + GRID_OFFSET) / 12.0;
            let t = t0 + (t1 - t0) * (j as f64 + GRID_OFFSET) / 12.0;
            let jet = surface.eval2(s, t);
            assert_eq!(jet.first(), surface.eval(s, t), "{name}: eval ≠ eval2");
            let (sm, sp) = (surface.eval(s - H, t), surface.eval(s + H, t));
            let (tm, tp) = (surface.eval(s, t - H), surface.eval(s, t + H));
            let first = jet.ds.length().max(jet.dtheta.length());
            let second = jet
                .dss
                .length()
                .max(jet.dstheta.length())
                .max(jet.dthetatheta.length());
            let tol = TRUNCATION_REL * second + ROUNDING_REL * first;
            let at = (s, t);
            close(name, "∂ss", at, jet.dss, (sp.ds - sm.ds) / (2.0 * H), tol);
            close(
                name,
                "∂sθ (of ∂s)",
                at,
                jet.dstheta,
                (tp.ds - tm.ds) / (2.0 * H),
                tol,
            );
            let dst = (sp.dtheta - sm.dtheta) / (2.0 * H);
            close(name, "∂sθ (of ∂θ)", at, jet.dstheta, dst, tol);
            let dtt = (tp.dtheta - tm.dtheta) / (2.0 * H);
            close(name, "∂θθ", at, jet.dthetatheta, dtt, tol);
        }
    }
}

#[test]
fn second_derivatives_agree_with_differences_for_every_preset() {
    for name in shell_preset_names() {
        let surfaces = shell_preset(name).unwrap().surfaces().unwrap();
        assert_second_derivatives(name, surfaces.base.as_ref());
        // With relief the second derivatives are themselves differences
        // (at another step): this checks they are wired to the right parts.
        assert_second_derivatives(name, surfaces.outer.as_ref());
    }
}

/// Custom apertures: points and SVG, closed and open.
pub const CUSTOM_APERTURES: [&str; 4] = [
    r#"points = [[1.0, 0.0], [0.3, 0.9], [-0.8, 0.4], [-0.6, -0.7], [0.4, -0.8]]"#,
    "points = [[1.0, 0.0], [0.3, 0.9], [-0.8, 0.4], [-0.6, -0.7], [0.4, -0.8]]\nclosed = false",
    r#"svg = "M 10 0 C 10 8 4 12 0 12 C -6 12 -9 5 -9 0 Q -9 -10 0 -10 Z""#,
    r#"svg = "M 10 0 C 10 8 4 12 0 12 C -6 12 -9 5 -9 0 Q -9 -10 0 -10""#,
];

/// The two models that take a custom aperture.
pub const CUSTOM_MODELS: [&str; 2] = [
    "kind = \"raup\"\nr0 = 1.0\nz0 = -1.0\nk = 2.0\ntheta_turns = [-2.0, 2.0]",
    "kind = \"cortie\"\nalpha_deg = 85\nbeta_deg = 10\nphi_deg = 20\nmu_deg = 4\nomega_deg = 7\ns_deg = [0, 360]\ntheta_turns = [0, 4]\nA = 10\na = 4\nb = 3",
];

#[test]
fn custom_apertures_have_exact_second_derivatives() {
    for aperture in CUSTOM_APERTURES {
        for model in CUSTOM_MODELS {
            let text = format!("[model]\n{model}\n[aperture]\n{aperture}\n");
            let spec = ShellSpec::from_toml_str(&text, "test").unwrap();
            let surfaces = spec.surfaces().unwrap();
            assert_second_derivatives(&text, surfaces.base.as_ref());
        }
    }
}

/// A curve's second derivatives against differences of its first.
fn assert_curve_second_derivatives(name: &str, curve: &dyn GeneratingCurve) {
    let (s0, s1) = curve.s_range();
    for i in 0..200 {
        let s = s0 + (s1 - s0) * (i as f64 + GRID_OFFSET) / 200.0;
        let c = curve.eval2(s, 0.3);
        assert_eq!(c.first(), curve.eval(s, 0.3), "{name}");
        let (m, p) = (curve.eval(s - H, 0.3), curve.eval(s + H, 0.3));
        let (dxx, dyy) = (
            (p.dx_ds - m.dx_ds) / (2.0 * H),
            (p.dy_ds - m.dy_ds) / (2.0 * H),
        );
        let scale = c.dx_dss.hypot(c.dy_dss) + c.dx_ds.hypot(c.dy_ds);
        assert!(
            (c.dx_dss - dxx).hypot(c.dy_dss - dyy) < 1e-6 * scale,
            "{name} at s = {s}: ({}, {}) vs ({dxx}, {dyy})",
            c.dx_dss,
            c.dy_dss
        );
        // No curve here changes with growth.
        assert_eq!(
            [c.dx_dtheta, c.dy_dtheta, c.dx_dstheta, c.dy_dstheta],
            [0.0; 4]
        );
        assert_eq!([c.dx_dthetatheta, c.dy_dthetatheta], [0.0; 2]);
    }
}

#[test]
fn generating_curves_have_exact_second_derivatives() {
    let ellipse = Ellipse::new(2.1, 1.6, 1.4, (-4.7, 0.35));
    assert_curve_second_derivatives("ellipse", &ellipse);
    assert_curve_second_derivatives("circle", &Circle);
    let pts = [
        [1.0, 0.0],
        [0.3, 0.9],
        [-0.8, 0.4],
        [-0.6, -0.7],
        [0.4, -0.8],
    ];
    for closed in [true, false] {
        let spline = SplineAperture::from_points(&pts, closed, "p").unwrap();
        assert_curve_second_derivatives("spline", &spline);
        let t = Transformed {
            curve: spline,
            sx: 4.0,
            sy: 3.0,
            angle: 0.35,
        };
        assert_curve_second_derivatives("transformed spline", &t);
    }
}

#[test]
fn a_splines_second_derivative_is_continuous_and_linear_between_knots() {
    let pts = [
        [1.0, 0.0],
        [0.3, 0.9],
        [-0.8, 0.4],
        [-0.6, -0.7],
        [0.4, -0.8],
    ];
    let spline = SplineAperture::from_points(&pts, true, "p").unwrap();
    // Five spans over [0, 2π): knots every 2π/5.
    let span = TAU / 5.0;
    for k in 1..5 {
        let knot = span * k as f64;
        let (a, b) = (
            spline.eval2(knot - 1e-9, 0.0),
            spline.eval2(knot + 1e-9, 0.0),
        );
        assert!((a.dx_dss - b.dx_dss).abs() < 1e-6, "knot {k}");
        assert!((a.dy_dss - b.dy_dss).abs() < 1e-6, "knot {k}");
        // Linear inside a span: the midpoint value is the mean of the ends.
        let (lo, hi) = (knot - span + 1e-12, knot - 1e-12);
        let (l, m, h) = (
            spline.eval2(lo, 0.0),
            spline.eval2(0.5 * (lo + hi), 0.0),
            spline.eval2(hi, 0.0),
        );
        assert!((m.dx_dss - 0.5 * (l.dx_dss + h.dx_dss)).abs() < 1e-9);
        assert!((m.dy_dss - 0.5 * (l.dy_dss + h.dy_dss)).abs() < 1e-9);
    }
}

#[test]
fn the_torus_apex_has_the_one_sided_derivatives_of_w() {
    for power in [1.0, 2.0, 3.0] {
        let torus = ModifiedTorus {
            a: 1.0,
            c: 1.0,
            n: 6.6,
            h: 4.0,
            power,
            handedness: 1.0,
            theta_range: (0.0, TAU),
        };
        // Just above the apex the analytic derivatives still hold.
        for u in [1e-3, 0.05, 0.5] {
            let w = torus.w(u);
            let (m, p) = (torus.w(u - 1e-7), torus.w(u + 1e-7));
            let dw = (p.factor - m.factor) / 2e-7;
            let ddw = (p.dtheta - m.dtheta) / 2e-7;
            assert!(
                (w.dtheta - dw).abs() < 1e-6 * (1.0 + dw.abs()),
                "p = {power}"
            );
            assert!(
                (w.dthetatheta - ddw).abs() < 1e-5 * (1.0 + ddw.abs()),
                "p = {power}"
            );
        }
        // At u = 0: the limits from above; below, the clamp holds w at 0.
        let at0 = torus.w(0.0);
        let above = torus.w(1e-9);
        assert_eq!(at0.factor, 0.0);
        assert!((at0.dtheta - above.dtheta).abs() < 1e-6, "p = {power}");
        assert!(
            (at0.dthetatheta - above.dthetatheta).abs() < 1e-6,
            "p = {power}"
        );
        let below = torus.w(-0.1);
        assert_eq!([below.factor, below.dtheta, below.dthetatheta], [0.0; 3]);
    }
}

/// The aperture at θ is the aperture at θ_ref scaled (and moved): its
/// perimeter ratio is the growth factor ratio.
#[test]
fn growth_factor_is_the_apertures_linear_scale() {
    for name in shell_preset_names() {
        let surfaces = shell_preset(name).unwrap().surfaces().unwrap();
        for surface in [surfaces.base.as_ref(), surfaces.outer.as_ref()] {
            let (t0, t1) = surface.theta_range();
            // The torus's apex has zero size: measure from the middle.
            let t_ref = 0.5 * (t0 + t1);
            let (p_ref, g_ref) = (
                aperture_perimeter(surfaces.base.as_ref(), t_ref, 2000),
                surface.growth_factor(t_ref),
            );
            for k in 1..=8 {
                let t = t0 + (t1 - t0) * k as f64 / 8.0;
                let ratio = aperture_perimeter(surfaces.base.as_ref(), t, 2000) / p_ref;
                let g = surface.growth_factor(t) / g_ref;
                assert!(
                    (ratio - g).abs() <= 1e-9 * g,
                    "{name} θ = {t}: {ratio} vs {g}"
                );
                // Its derivatives agree with differences of the factor.
                let (gm, gp) = (surface.growth(t - H), surface.growth(t + H));
                let e = surface.growth(t);
                let d = (gp.factor - gm.factor) / (2.0 * H);
                let dd = (gp.dtheta - gm.dtheta) / (2.0 * H);
                assert!((e.dtheta - d).abs() < 1e-6 * (d.abs() + e.factor), "{name}");
                assert!(
                    (e.dthetatheta - dd).abs() < 1e-6 * (dd.abs() + e.factor),
                    "{name}"
                );
            }
        }
    }
}

#[test]
fn outward_sign_agrees_with_the_volume_oracles_orientation() {
    for name in shell_preset_names() {
        let surfaces = shell_preset(name).unwrap().surfaces().unwrap();
        let sigma = crate::volume::orientation(surfaces.base.as_ref());
        assert_eq!(outward_sign(surfaces.base.as_ref()), sigma, "{name}");
        assert_eq!(outward_sign(surfaces.outer.as_ref()), sigma, "{name}");
    }
    for aperture in CUSTOM_APERTURES {
        for model in CUSTOM_MODELS {
            let text = format!("[model]\n{model}\n[aperture]\n{aperture}\n");
            let base = ShellSpec::from_toml_str(&text, "test")
                .unwrap()
                .surfaces()
                .unwrap()
                .base;
            let sigma = crate::volume::orientation(base.as_ref());
            assert_eq!(outward_sign(base.as_ref()), sigma, "{text}");
        }
    }
}

#[test]
fn outward_sign_points_away_from_raups_aperture_centre() {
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
        let sign = outward_sign(&raup);
        // Every point of every row: the centre is r(θ)·e_r + z(θ)·Z.
        for j in 0..=8 {
            let t = -TAU + TAU * j as f64 / 4.0;
            let g = k.powf(t / TAU);
            let centre = DVec3::new(handedness * r0 * g * t.cos(), r0 * g * t.sin(), z0 * g);
            for i in 0..64 {
                let e = raup.eval(TAU * i as f64 / 64.0, t);
                let out = (e.p - centre).normalize();
                assert!(sign * e.normal().dot(out) > 0.9, "D = {handedness}");
            }
        }
    }
}

#[test]
fn a_mirrored_shell_has_the_opposite_outward_sign() {
    for name in ["natalina", "epitonium", "raup", "periwinkle"] {
        let dex = shell_preset(name).unwrap();
        let mut sin = dex.clone();
        sin.handedness = Handedness::Sinistral;
        let (d, s) = (dex.surfaces().unwrap(), sin.surfaces().unwrap());
        assert_eq!(
            outward_sign(d.base.as_ref()),
            -outward_sign(s.base.as_ref()),
            "{name}"
        );
    }
}

fn random_cortie(v: &[f64; 12], nodules: Option<&[f64; 5]>) -> String {
    let mut text = format!(
        "size_mm = 40\n[model]\nkind = \"cortie\"\nalpha_deg = {}\nbeta_deg = {}\nphi_deg = {}\nmu_deg = {}\nomega_deg = {}\ns_deg = [{}, {}]\ntheta_turns = [{}, {}]\nA = {}\na = {}\nb = {}\n",
        v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8], v[9], v[10], v[11]
    );
    if let Some(n) = nodules {
        text += &format!(
            "[model.nodules]\nheight = {}\nposition_deg = {}\nwidth_s_deg = {}\nwidth_theta_deg = {}\nper_turn = {}\n",
            n[0], n[1], n[2], n[3], n[4]
        );
    }
    text
}

proptest! {
    #![proptest_config(crate::proptest_seed::config(48))]

    /// Random Cortie parameters over the documented ranges, with random
    /// nodules: the base's second derivatives agree with differences, and
    /// so do the displaced surface's first derivatives.
    #[test]
    fn random_cortie_surfaces_have_exact_derivatives(
        alpha in 60.0f64..89.5,
        beta in -60.0f64..95.0,
        phi in -90.0f64..90.0,
        mu in -15.0f64..15.0,
        omega in -45.0f64..45.0,
        s0 in -300.0f64..0.0,
        width in 20.0f64..360.0,
        t0 in -2.0f64..1.0,
        turns in 0.2f64..6.0,
        distance in 0.0f64..30.0,
        a in 0.3f64..5.0,
        b in 0.3f64..5.0,
        with_nodules in any::<bool>(),
        height in 0.01f64..0.25,
        position in -180.0f64..180.0,
        width_s in 5.0f64..200.0,
        width_theta in 3.0f64..40.0,
        per_turn in 1.0f64..20.0,
    ) {
        let v = [alpha, beta, phi, mu, omega, s0, s0 + width, t0, t0 + turns, distance, a, b];
        let n = [height * a.min(b), position, width_s, width_theta, per_turn];
        let text = random_cortie(&v, with_nodules.then_some(&n));
        let spec = ShellSpec::from_toml_str(&text, "random").unwrap();
        let surfaces = spec.surfaces().unwrap();
        assert_second_derivatives(&text, surfaces.base.as_ref());
        crate::models::assert_derivatives(&text, surfaces.outer.as_ref());
    }
}

/// A test curve that changes as the shell grows (none of the library's
/// does), so the models' θ-terms of the curve are exercised too:
/// x = (2 + 0.3 sin 1.7θ) cos s + 0.2 sin 2s cos θ, y = (1 + 0.2 cos 0.9θ) sin s.
struct Breathing;

impl GeneratingCurve for Breathing {
    fn eval2(&self, s: f64, t: f64) -> CurveJet {
        let (ss, cs) = s.sin_cos();
        let (s2, c2) = (2.0 * s).sin_cos();
        let (st, ct) = t.sin_cos();
        let (a, da, dda) = (
            2.0 + 0.3 * (1.7 * t).sin(),
            0.3 * 1.7 * (1.7 * t).cos(),
            -0.3 * 1.7 * 1.7 * (1.7 * t).sin(),
        );
        let (b, db, ddb) = (
            1.0 + 0.2 * (0.9 * t).cos(),
            -0.2 * 0.9 * (0.9 * t).sin(),
            -0.2 * 0.81 * (0.9 * t).cos(),
        );
        CurveJet {
            x: a * cs + 0.2 * s2 * ct,
            y: b * ss,
            dx_ds: -a * ss + 0.4 * c2 * ct,
            dy_ds: b * cs,
            dx_dtheta: da * cs - 0.2 * s2 * st,
            dy_dtheta: db * ss,
            dx_dss: -a * cs - 0.8 * s2 * ct,
            dy_dss: -b * ss,
            dx_dstheta: -da * ss - 0.4 * c2 * st,
            dy_dstheta: db * cs,
            dx_dthetatheta: dda * cs - 0.2 * s2 * ct,
            dy_dthetatheta: ddb * ss,
        }
    }
    fn s_range(&self) -> (f64, f64) {
        (0.0, TAU)
    }
    fn closed(&self) -> bool {
        true
    }
}

#[test]
fn models_carry_a_curves_growth_terms_exactly() {
    assert_curve_second_derivatives_in_theta(&Breathing);
    let cortie = Cortie::new(
        CortieAngles {
            alpha: 1.45,
            beta: 0.2,
            mu: 0.15,
            omega: 0.3,
        },
        3.0,
        -1.0,
        (-2.0, 9.0),
        Breathing,
    );
    crate::models::assert_derivatives("cortie, breathing curve", &cortie);
    assert_second_derivatives("cortie, breathing curve", &cortie);
    let raup = Raup {
        r0: 1.0,
        z0: -1.2,
        k: 2.0,
        aperture_radius0: 0.3,
        handedness: 1.0,
        theta_range: (-6.0, 6.0),
        curve: Breathing,
    };
    crate::models::assert_derivatives("raup, breathing curve", &raup);
    assert_second_derivatives("raup, breathing curve", &raup);
}

/// The test curve's own θ-derivatives against differences (so the model
/// test above starts from a right curve).
fn assert_curve_second_derivatives_in_theta(curve: &dyn GeneratingCurve) {
    for i in 0..50 {
        let (s, t) = (0.13 * i as f64, 0.4 * i as f64 - 7.0);
        let c = curve.eval2(s, t);
        let (m, p) = (curve.eval(s, t - H), curve.eval(s, t + H));
        let d = |a: f64, b: f64| (b - a) / (2.0 * H);
        let (ms, ps) = (curve.eval(s - H, t), curve.eval(s + H, t));
        for (got, want) in [
            (
                c.dx_dtheta,
                (curve.eval(s, t + H).x - curve.eval(s, t - H).x) / (2.0 * H),
            ),
            (c.dx_dstheta, d(m.dx_ds, p.dx_ds)),
            (c.dy_dstheta, d(m.dy_ds, p.dy_ds)),
            (c.dx_dstheta, d(ms.dx_dtheta, ps.dx_dtheta)),
            (c.dx_dthetatheta, d(m.dx_dtheta, p.dx_dtheta)),
            (c.dy_dthetatheta, d(m.dy_dtheta, p.dy_dtheta)),
        ] {
            assert!((got - want).abs() < 1e-7, "{got} vs {want}");
        }
    }
}
