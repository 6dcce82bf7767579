//! Patterns: the exact linear-stability oracle of the two-species models,
//! mass conservation of diffusion, known automaton rows, determinism,
//! stability refusal, spec parsing, growth coupling.

use glam::DVec3;
use shellprint::Error;
use shellprint::pattern::rd::{AiKinetics, AsKinetics, Kinetics, TwoSpecies};
use shellprint::pattern::spec::Boundary;
use shellprint::pattern::{
    self, ColourMap, GrowthMap, PatternSpec, SurfacePattern, output, preset, preset_names,
};
use shellprint::shell::surface::{Surface, SurfacePoint};

// ---------------------------------------------------------------------------
// Linear-stability oracle (patterns.md §5)
// ---------------------------------------------------------------------------

/// Newton's method on the homogeneous kinetics (f, g) = 0, with the
/// Jacobian `jac` written out analytically by the test.
fn newton(
    f: impl Fn(f64, f64) -> (f64, f64),
    jac: impl Fn(f64, f64) -> [[f64; 2]; 2],
    mut u: f64,
    mut v: f64,
) -> (f64, f64) {
    for _ in 0..100 {
        let (fu, gv) = f(u, v);
        let j = jac(u, v);
        let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
        let du = (fu * j[1][1] - gv * j[0][1]) / det;
        let dv = (j[0][0] * gv - j[1][0] * fu) / det;
        u -= du;
        v -= dv;
    }
    let (r1, r2) = f(u, v);
    assert!(
        r1.abs() < 1e-14 && r2.abs() < 1e-14,
        "steady state not found"
    );
    (u, v)
}

/// Larger eigenvalue (real) and its eigenvector of
/// M = I + dt (J − q diag(Du, Dv)); None if complex.
fn euler_eigen(j: [[f64; 2]; 2], q: f64, du: f64, dv: f64, dt: f64) -> Option<(f64, [f64; 2])> {
    let m11 = 1.0 + dt * (j[0][0] - q * du);
    let m12 = dt * j[0][1];
    let m21 = dt * j[1][0];
    let m22 = 1.0 + dt * (j[1][1] - q * dv);
    let tr = m11 + m22;
    let det = m11 * m22 - m12 * m21;
    let disc = tr * tr / 4.0 - det;
    if disc <= 0.0 {
        return None;
    }
    let lam = tr / 2.0 + disc.sqrt();
    let _ = m21;
    Some((lam, [m12, lam - m11]))
}

/// Seeds the steady state with ε·eigenvector·mode, steps, and checks the
/// measured growth factor per step against λ. Returns the largest λ seen.
#[allow(clippy::too_many_arguments)]
fn check_oracle<K: Kinetics>(
    mut sys: TwoSpecies<K>,
    ss: (f64, f64),
    j: [[f64; 2]; 2],
    (diff_u, diff_v): (f64, f64),
    dt: f64,
    modes: &[usize],
) -> f64 {
    let n = sys.u.len();
    let mut max_lam = f64::NEG_INFINITY;
    let mut checked = 0;
    for &m in modes {
        let (shape, q): (Vec<f64>, f64) = match sys.boundary {
            Boundary::ZeroFlux => (
                (0..n)
                    .map(|i| (std::f64::consts::PI * m as f64 * (i as f64 + 0.5) / n as f64).cos())
                    .collect(),
                4.0 * (std::f64::consts::PI * m as f64 / (2.0 * n as f64))
                    .sin()
                    .powi(2),
            ),
            Boundary::Periodic => (
                (0..n)
                    .map(|i| (2.0 * std::f64::consts::PI * m as f64 * i as f64 / n as f64).cos())
                    .collect(),
                4.0 * (std::f64::consts::PI * m as f64 / n as f64).sin().powi(2),
            ),
        };
        let Some((lam, vec)) = euler_eigen(j, q, diff_u, diff_v, dt) else {
            continue;
        };
        let eps = 1e-7 / vec[0].abs().max(vec[1].abs());
        for ((u, v), &sh) in sys.u.iter_mut().zip(sys.v.iter_mut()).zip(&shape) {
            *u = ss.0 + eps * vec[0] * sh;
            *v = ss.1 + eps * vec[1] * sh;
        }
        let norm: f64 = shape.iter().map(|x| x * x).sum();
        let amp = |sys: &TwoSpecies<K>| {
            // Project u − u* onto the mode (the homogeneous part drops out).
            sys.u
                .iter()
                .zip(&shape)
                .map(|(u, s)| (u - ss.0) * s)
                .sum::<f64>()
                / norm
        };
        let mut prev = amp(&sys);
        for step in 0..20 {
            sys.step();
            let now = amp(&sys);
            let measured = now / prev;
            let rel = (measured - lam).abs() / lam.abs();
            // The issue asks for 1e-3; in the linear regime (ε = 1e-7) the
            // agreement is far closer, so hold it to 1e-6.
            assert!(
                rel < 1e-6,
                "mode {m} step {step}: measured growth {measured}, predicted {lam} (rel {rel:e})"
            );
            prev = now;
        }
        max_lam = max_lam.max(lam);
        checked += 1;
    }
    assert!(checked >= 3, "too few real modes checked ({checked})");
    max_lam
}

#[test]
fn activator_substrate_matches_linear_prediction() {
    let (rho, kappa, rho0, mu, sigma, nu) = (0.05, 0.2, 0.001, 0.05, 0.02, 0.002);
    let (da, ds, dt) = (0.01, 0.4, 1.0);
    let f = |a: f64, s: f64| {
        let p = rho * s * (a * a / (1.0 + kappa * a * a) + rho0);
        (p - mu * a, sigma - p - nu * s)
    };
    let jac = |a: f64, s: f64| {
        let big_f = a * a / (1.0 + kappa * a * a) + rho0;
        let df = 2.0 * a / (1.0 + kappa * a * a).powi(2);
        [
            [rho * s * df - mu, rho * big_f],
            [-rho * s * df, -rho * big_f - nu],
        ]
    };
    let ss = newton(f, jac, sigma / mu, 1.0);
    let j = jac(ss.0, ss.1);
    let k = AsKinetics {
        kappa,
        rho0,
        mu,
        sigma,
        nu,
    };
    for boundary in [Boundary::ZeroFlux, Boundary::Periodic] {
        let n = 200;
        let sys = TwoSpecies::new(k, n, ss, rho, (da, ds), dt, 1.0, boundary);
        let modes: Vec<usize> = (1..40).step_by(3).collect();
        let max_lam = check_oracle(sys, ss, j, (da, ds), dt, &modes);
        // The parameter set is Turing-unstable: some mode grows.
        assert!(max_lam > 1.0, "no growing mode, max λ = {max_lam}");
    }
}

#[test]
fn activator_inhibitor_matches_linear_prediction() {
    let (s, sa, ba, ra, rb, bb) = (0.01, 0.1, 0.05, 0.01, 0.015, 0.0);
    let (da, db, dt) = (0.01, 0.4, 1.0);
    let f = |a: f64, b: f64| {
        (
            s * (a * a / ((1.0 + sa * a * a) * b) + ba) - ra * a,
            s * a * a - rb * b + bb,
        )
    };
    let jac = |a: f64, b: f64| {
        let den = 1.0 + sa * a * a;
        [
            [
                s * 2.0 * a / (den * den * b) - ra,
                -s * a * a / (den * b * b),
            ],
            [2.0 * s * a, -rb],
        ]
    };
    let ss = newton(f, jac, 1.5, 1.5);
    let j = jac(ss.0, ss.1);
    let k = AiKinetics { sa, ba, ra, rb, bb };
    for boundary in [Boundary::ZeroFlux, Boundary::Periodic] {
        let n = 300;
        let sys = TwoSpecies::new(k, n, ss, s, (da, db), dt, 1.0, boundary);
        let modes: Vec<usize> = (1..60).step_by(4).collect();
        let max_lam = check_oracle(sys, ss, j, (da, db), dt, &modes);
        assert!(max_lam > 1.0, "no growing mode, max λ = {max_lam}");
    }
}

/// The oracle over many parameter sets: each rate drawn within ±30 % of a
/// Turing-unstable base set.
#[test]
fn oracle_holds_across_random_parameter_sets() {
    let mut rng = pattern::rng::Rng::new(2024);
    let mut jitter = |x: f64| x * (0.7 + 0.6 * rng.uniform());
    for _ in 0..12 {
        let (rho, kappa, rho0, mu, sigma, nu) = (
            jitter(0.05),
            jitter(0.2),
            jitter(0.001),
            jitter(0.05),
            jitter(0.02),
            jitter(0.002),
        );
        let (da, ds) = (jitter(0.01), jitter(0.3));
        let f = |a: f64, s: f64| {
            let p = rho * s * (a * a / (1.0 + kappa * a * a) + rho0);
            (p - mu * a, sigma - p - nu * s)
        };
        let jac = |a: f64, s: f64| {
            let big_f = a * a / (1.0 + kappa * a * a) + rho0;
            let df = 2.0 * a / (1.0 + kappa * a * a).powi(2);
            [
                [rho * s * df - mu, rho * big_f],
                [-rho * s * df, -rho * big_f - nu],
            ]
        };
        let ss = newton(f, jac, sigma / mu, 1.0);
        let k = AsKinetics {
            kappa,
            rho0,
            mu,
            sigma,
            nu,
        };
        let sys = TwoSpecies::new(k, 150, ss, rho, (da, ds), 1.0, 1.0, Boundary::ZeroFlux);
        check_oracle(
            sys,
            ss,
            jac(ss.0, ss.1),
            (da, ds),
            1.0,
            &[1, 5, 9, 13, 17, 21, 25],
        );

        let (s, sa, ba, ra, rb) = (
            jitter(0.01),
            jitter(0.1),
            jitter(0.05),
            jitter(0.01),
            jitter(0.015),
        );
        let (da, db) = (jitter(0.01), jitter(0.35));
        let f = |a: f64, b: f64| {
            (
                s * (a * a / ((1.0 + sa * a * a) * b) + ba) - ra * a,
                s * a * a - rb * b,
            )
        };
        let jac = |a: f64, b: f64| {
            let den = 1.0 + sa * a * a;
            [
                [
                    s * 2.0 * a / (den * den * b) - ra,
                    -s * a * a / (den * b * b),
                ],
                [2.0 * s * a, -rb],
            ]
        };
        let ss = newton(f, jac, 1.5, 1.5);
        let k = AiKinetics {
            sa,
            ba,
            ra,
            rb,
            bb: 0.0,
        };
        let sys = TwoSpecies::new(k, 150, ss, s, (da, db), 1.0, 1.0, Boundary::Periodic);
        check_oracle(
            sys,
            ss,
            jac(ss.0, ss.1),
            (da, db),
            1.0,
            &[1, 4, 7, 10, 13, 16, 19],
        );
    }
}

/// The same oracle for the three-component model (3×3): dominant eigenpair
/// of M = I + dt (J − q diag(Da, Db, Dc)) by power iteration, J written out
/// here; modes whose dominant eigenvalue is complex are skipped.
#[test]
fn three_component_matches_linear_prediction() {
    use shellprint::pattern::three::{Three, three_steady_state};
    for name in ["three-component-o", "three-component-h"] {
        let spec = preset(name).unwrap();
        let pattern::Model::ThreeComponent(mut p) = spec.model.clone() else {
            panic!("{name}");
        };
        p.source_noise = 0.0;
        // With s = ra and c = a: ba = (ra/rb)·a³.
        let a = (p.ba * p.rb / p.ra).cbrt();
        let (b, c) = (p.ra * a * a / p.rb, a);
        let lib = three_steady_state(&p).unwrap();
        assert!(
            (lib.0 - a).abs() < 1e-12 && (lib.1 - b).abs() < 1e-12 && (lib.2 - c).abs() < 1e-12
        );
        let s = p.ra;
        let j = [
            [
                2.0 * s * a / (b + c) - p.ra,
                -s * (a * a + p.ba) / ((b + c) * (b + c)),
                -s * (a * a + p.ba) / ((b + c) * (b + c)),
            ],
            [2.0 * s * a, -p.rb, 0.0],
            [p.rc, 0.0, -p.rc],
        ];
        let d = [p.da, p.db, p.dc];
        let n = 120;
        let mut checked = 0;
        for m in 1..30 {
            let (shape, q): (Vec<f64>, f64) = match spec.boundary {
                Boundary::ZeroFlux => (
                    (0..n)
                        .map(|i| {
                            (std::f64::consts::PI * m as f64 * (i as f64 + 0.5) / n as f64).cos()
                        })
                        .collect(),
                    4.0 * (std::f64::consts::PI * m as f64 / (2.0 * n as f64))
                        .sin()
                        .powi(2),
                ),
                Boundary::Periodic => (
                    (0..n)
                        .map(|i| {
                            (2.0 * std::f64::consts::PI * m as f64 * i as f64 / n as f64).cos()
                        })
                        .collect(),
                    4.0 * (std::f64::consts::PI * m as f64 / n as f64).sin().powi(2),
                ),
            };
            let mut mm = [[0.0; 3]; 3];
            for r in 0..3 {
                for k in 0..3 {
                    mm[r][k] = spec.dt * j[r][k]
                        + if r == k {
                            1.0 - spec.dt * q * d[r]
                        } else {
                            0.0
                        };
                }
            }
            // Real eigenvalues of M: roots of det(M − λI), found by a scan
            // and bisection; the eigenvector is the cross product of two rows
            // of M − λI.
            let det3 = |l: f64| {
                let x =
                    [0, 1, 2].map(|r| [0, 1, 2].map(|k| mm[r][k] - if r == k { l } else { 0.0 }));
                x[0][0] * (x[1][1] * x[2][2] - x[1][2] * x[2][1])
                    - x[0][1] * (x[1][0] * x[2][2] - x[1][2] * x[2][0])
                    + x[0][2] * (x[1][0] * x[2][1] - x[1][1] * x[2][0])
            };
            let mut roots = Vec::new();
            let (lo, hi, steps) = (0.0, 2.0, 200_000);
            for k in 0..steps {
                let (mut x0, mut x1) = (
                    lo + (hi - lo) * k as f64 / steps as f64,
                    lo + (hi - lo) * (k + 1) as f64 / steps as f64,
                );
                if det3(x0) == 0.0 || det3(x0).signum() != det3(x1).signum() {
                    for _ in 0..100 {
                        let mid = 0.5 * (x0 + x1);
                        if det3(mid).signum() == det3(x0).signum() {
                            x0 = mid
                        } else {
                            x1 = mid
                        }
                    }
                    roots.push(0.5 * (x0 + x1));
                }
            }
            let Some(&lam) = roots.iter().max_by(|x, y| x.total_cmp(y)) else {
                continue;
            };
            let r0 = [mm[0][0] - lam, mm[0][1], mm[0][2]];
            let r1 = [mm[1][0], mm[1][1] - lam, mm[1][2]];
            let v = [
                r0[1] * r1[2] - r0[2] * r1[1],
                r0[2] * r1[0] - r0[0] * r1[2],
                r0[0] * r1[1] - r0[1] * r1[0],
            ];
            let len = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            let mut v = v.map(|x| x / len);
            // Refine by inverse iteration (Cramer's rule on M − (λ + δ)I).
            let shift = lam + 1e-9;
            let x =
                [0, 1, 2].map(|r| [0, 1, 2].map(|k| mm[r][k] - if r == k { shift } else { 0.0 }));
            let det = |m: [[f64; 3]; 3]| {
                m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
                    - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
                    + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
            };
            let dx = det(x);
            for _ in 0..3 {
                let sol = [0, 1, 2].map(|col| {
                    let mut y = x;
                    for r in 0..3 {
                        y[r][col] = v[r];
                    }
                    det(y) / dx
                });
                let l = (sol[0] * sol[0] + sol[1] * sol[1] + sol[2] * sol[2]).sqrt();
                v = sol.map(|t| t / l);
            }
            let mut sys = Three::with_grid(&p, n, spec.dt, spec.dx, spec.boundary, 1).unwrap();
            let eps = 1e-6 / v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
            for (i, &sh) in shape.iter().enumerate() {
                sys.a[i] = a + eps * v[0] * sh;
                sys.b[i] = b + eps * v[1] * sh;
                sys.c[i] = c + eps * v[2] * sh;
                sys.s[i] = s;
            }
            let norm: f64 = shape.iter().map(|x| x * x).sum();
            // Projection of the whole state (a, b, c) onto v ⊗ mode (|v| = 1).
            let amp = |sys: &Three| {
                let mut sum = 0.0;
                for (i, sh) in shape.iter().enumerate() {
                    sum += ((sys.a[i] - a) * v[0] + (sys.b[i] - b) * v[1] + (sys.c[i] - c) * v[2])
                        * sh;
                }
                sum / norm
            };
            let mut prev = amp(&sys);
            let amp0 = prev;
            for step in 0..20 {
                sys.step();
                let now = amp(&sys);
                if now.abs() < 1e-3 * amp0.abs() {
                    break; // decayed into rounding noise
                }
                let measured = now / prev;
                let rel = (measured - lam).abs() / lam.abs();
                assert!(
                    rel < 1e-6,
                    "{name} mode {m} step {step}: {measured} vs {lam}"
                );
                // λ is close to 1 here; the rate λ − 1 itself must match too.
                let rate_rel = ((measured - 1.0) - (lam - 1.0)).abs() / (lam - 1.0).abs();
                assert!(
                    rate_rel < 1e-3,
                    "{name} mode {m}: rate {} vs {}",
                    measured - 1.0,
                    lam - 1.0
                );
                prev = now;
            }
            checked += 1;
        }
        assert!(checked >= 5, "{name}: only {checked} real modes");
    }
}

#[test]
fn library_steady_states_agree_with_independent_newton() {
    let spec = preset("ai-stripes").unwrap();
    let pattern::Model::ActivatorInhibitor(m) = &spec.model else {
        panic!("ai-stripes is not activator-inhibitor");
    };
    let (a, b) = pattern::rd::ai_steady_state(m).unwrap();
    let fa = m.s * (a * a / ((1.0 + m.sa * a * a) * b) + m.ba) - m.ra * a;
    let fb = m.s * a * a - m.rb * b + m.bb;
    assert!(fa.abs() < 1e-14 && fb.abs() < 1e-14, "{fa} {fb}");
}

// ---------------------------------------------------------------------------
// Diffusion conserves mass
// ---------------------------------------------------------------------------

#[test]
fn pure_diffusion_conserves_mass() {
    let none = AsKinetics {
        kappa: 0.0,
        rho0: 0.0,
        mu: 0.0,
        sigma: 0.0,
        nu: 0.0,
    };
    for boundary in [Boundary::ZeroFlux, Boundary::Periodic] {
        let n = 256;
        let mut sys = TwoSpecies::new(none, n, (0.0, 0.0), 0.0, (0.45, 0.1), 1.0, 1.0, boundary);
        let mut rng = pattern::rng::Rng::new(42);
        for i in 0..n {
            sys.u[i] = rng.uniform() * 3.0;
            sys.v[i] = if i < n / 4 { 1.0 } else { 0.0 };
        }
        let mass = |x: &[f64]| x.iter().sum::<f64>();
        let (mu0, mv0) = (mass(&sys.u), mass(&sys.v));
        sys.steps(20_000);
        let (mu1, mv1) = (mass(&sys.u), mass(&sys.v));
        assert!(
            ((mu1 - mu0) / mu0).abs() < 1e-12,
            "{boundary:?}: u {mu0} → {mu1}"
        );
        assert!(
            ((mv1 - mv0) / mv0).abs() < 1e-12,
            "{boundary:?}: v {mv0} → {mv1}"
        );
        // And it did diffuse: the step in v is smoothed out.
        assert!(sys.v[0] < 0.99 && sys.v[n - 1] > 1e-6);
    }
}

// ---------------------------------------------------------------------------
// Cellular automata
// ---------------------------------------------------------------------------

fn ca_spec(rule: u32, cells: usize, rows: usize) -> PatternSpec {
    PatternSpec::from_toml_str(
        &format!(
            "cells = {cells}\nrows = {rows}\n[model]\nkind = \"elementary\"\nrule = {rule}\ninit = \"single\"\n"
        ),
        "test",
    )
    .unwrap()
}

/// Row r of the simulation as a string of the live span, offsets from the centre.
fn ca_rows(rule: u32, rows: usize) -> (usize, Vec<Vec<u8>>) {
    let cells = 2 * rows + 41;
    let field = pattern::simulate(&ca_spec(rule, cells, rows)).unwrap();
    let out = (0..rows)
        .map(|r| field.row(r).iter().map(|&v| u8::from(v > 0.5)).collect())
        .collect();
    (cells / 2, out)
}

fn span(row: &[u8]) -> String {
    let first = row.iter().position(|&x| x == 1).unwrap();
    let last = row.iter().rposition(|&x| x == 1).unwrap();
    row[first..=last]
        .iter()
        .map(|&x| (b'0' + x) as char)
        .collect()
}

#[test]
fn rule_30_published_rows_and_boolean_form() {
    let (c, rows) = ca_rows(30, 120);
    // The first rows as printed by Wolfram (1983), from one live cell.
    let known = ["1", "111", "11001", "1101111", "110010001", "11011110111"];
    for (r, k) in known.iter().enumerate() {
        assert_eq!(span(&rows[r]), *k, "row {r}");
        // Rule 30 grows one cell each way per step.
        assert_eq!(rows[r].iter().position(|&x| x == 1), Some(c - r));
    }
    // new = left XOR (centre OR right), for every later row.
    for r in 1..rows.len() {
        let p = &rows[r - 1];
        for i in 1..p.len() - 1 {
            assert_eq!(rows[r][i], p[i - 1] ^ (p[i] | p[i + 1]), "row {r} cell {i}");
        }
    }
}

#[test]
fn rule_90_is_pascal_triangle_mod_2() {
    let (c, rows) = ca_rows(90, 128);
    for (t, row) in rows.iter().enumerate() {
        for (i, &x) in row.iter().enumerate() {
            let j = i as i64 - c as i64;
            let expected = if (t as i64 + j) % 2 == 0 && j.abs() <= t as i64 {
                let k = ((t as i64 + j) / 2) as usize;
                // C(t, k) is odd iff k's bits are a subset of t's (Lucas).
                u8::from(k & !t == 0)
            } else {
                0
            };
            assert_eq!(x, expected, "t={t} j={j}");
        }
    }
    // Row 2ⁿ − 1: every binomial coefficient is odd, so every other cell lives.
    assert_eq!(span(&rows[63]), format!("{}1", "10".repeat(63)));
    // Row 2ⁿ: only the two outermost cells.
    assert_eq!(span(&rows[64]), format!("1{}1", "0".repeat(127)));
}

#[test]
fn rule_110_published_rows_and_boolean_form() {
    let (c, rows) = ca_rows(110, 100);
    let known = [
        "1", "11", "111", "1101", "11111", "110001", "1110011", "11010111",
    ];
    for (r, k) in known.iter().enumerate() {
        assert_eq!(span(&rows[r]), *k, "row {r}");
        // Rule 110 grows to the left only; the right edge stays at the seed.
        assert_eq!(rows[r].iter().rposition(|&x| x == 1), Some(c));
    }
    for r in 1..rows.len() {
        let p = &rows[r - 1];
        for i in 1..p.len() - 1 {
            let (l, m, rr) = (p[i - 1], p[i], p[i + 1]);
            assert_eq!(rows[r][i], (m ^ rr) | (m & (1 - l)), "row {r} cell {i}");
        }
    }
}

#[test]
fn totalistic_three_colour_rule_by_digits() {
    use shellprint::pattern::automata::totalistic_step;
    // Code 1635 in base 3 is 2020120 (digits for sums 6..0): sum 0 → 0,
    // 1 → 2, 2 → 1, 3 → 0, 4 → 2, 5 → 0, 6 → 2.
    let code = 1635u64;
    let digits = [0u8, 2, 1, 0, 2, 0, 2];
    let mut check = 0u64;
    for (i, d) in digits.iter().enumerate() {
        check += *d as u64 * 3u64.pow(i as u32);
    }
    assert_eq!(check, code);
    let row = [0u8, 1, 2, 2, 0, 1, 0];
    let mut out = [0u8; 7];
    totalistic_step(3, code, &row, &mut out, Boundary::Periodic);
    for i in 0..7 {
        let s = row[(i + 6) % 7] + row[i] + row[(i + 1) % 7];
        assert_eq!(out[i], digits[s as usize]);
    }
}

// ---------------------------------------------------------------------------
// Determinism, outputs
// ---------------------------------------------------------------------------

fn png_and_tsv(spec: &PatternSpec) -> (Vec<u8>, Vec<u8>) {
    let field = pattern::simulate(spec).unwrap();
    let map = ColourMap::new(&spec.colour, &field).unwrap();
    let (w, h, rgb) = output::render_rgb(&field, &map, spec.pixel_size);
    let mut png = Vec::new();
    output::encode_png(&mut png, w, h, &rgb).unwrap();
    let mut tsv = Vec::new();
    output::write_tsv_to(&mut tsv, &field).unwrap();
    (png, tsv)
}

#[test]
fn same_spec_and_seed_give_identical_bytes() {
    for name in [
        "oliva-porphyria",
        "ye-hexaplex",
        "hastula-salleana",
        "rule-110",
        "multi-state",
    ] {
        let mut spec = preset(name).unwrap();
        spec.rows = spec.rows.min(150);
        let a = png_and_tsv(&spec);
        let b = png_and_tsv(&spec);
        assert!(a.0 == b.0, "{name}: PNG bytes differ");
        assert!(a.1 == b.1, "{name}: TSV bytes differ");
        spec.seed += 1;
        let c = png_and_tsv(&spec);
        assert!(a.1 != c.1, "{name}: the seed changes nothing");
    }
}

#[test]
fn tsv_has_one_row_per_step_and_fixed_format() {
    let mut spec = preset("ai-stripes").unwrap();
    spec.rows = 7;
    spec.cells = 11;
    let field = pattern::simulate(&spec).unwrap();
    let (_, tsv) = png_and_tsv(&spec);
    let text = String::from_utf8(tsv).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 7);
    for (r, line) in lines.iter().enumerate() {
        let vals: Vec<&str> = line.split('\t').collect();
        assert_eq!(vals.len(), 11);
        for (i, v) in vals.iter().enumerate() {
            let mant = v.split('e').next().unwrap();
            assert_eq!(mant.split('.').nth(1).unwrap().len(), 9, "{v}");
            let x: f64 = v.parse().unwrap();
            let y = field.row(r)[i];
            assert!((x - y).abs() <= 1e-9 * y.abs().max(1e-300), "{x} vs {y}");
        }
    }
}

#[test]
fn png_has_the_field_dimensions_and_colours() {
    let mut spec = preset("rule-90").unwrap();
    spec.pixel_size = 3;
    let (png_bytes, _) = png_and_tsv(&spec);
    let dec = png::Decoder::new(std::io::Cursor::new(png_bytes));
    let mut reader = dec.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!((info.width, info.height), (401 * 3, 200 * 3));
    // Top row: the single live cell (darkest palette colour) in the middle.
    let px = |x: usize, y: usize| &buf[y * info.line_size + 3 * x..y * info.line_size + 3 * x + 3];
    assert_eq!(px(200 * 3 + 1, 1), px(200 * 3, 0));
    assert_ne!(px(200 * 3, 0), px(0, 0));
}

// ---------------------------------------------------------------------------
// Spec: validation, presets, overrides
// ---------------------------------------------------------------------------

#[test]
fn unstable_time_step_is_refused_with_the_field_named() {
    let text = "preset = \"ai-stripes\"\ndt = 1.5\n";
    let spec = PatternSpec::from_toml_str(text, "t.toml").unwrap();
    let err = pattern::simulate(&spec).unwrap_err();
    match &err {
        Error::Spec { field, message } => {
            assert_eq!(field, "pattern.model.db");
            assert!(message.contains("exceeds ½"), "{message}");
            assert!(message.contains("dt ≤ 1.25"), "{message}");
        }
        other => panic!("expected a spec error, got {other:?}"),
    }
    assert!(err.is_user_input());
    // Exactly at the limit is accepted.
    let ok =
        PatternSpec::from_toml_str("preset = \"ai-stripes\"\ndt = 1.25\nrows = 3\n", "t").unwrap();
    pattern::simulate(&ok).unwrap();
}

#[test]
fn out_of_range_fields_are_named() {
    let cases = [
        (
            "preset = \"rule-30\"\n[model]\nrule = 256\n",
            "pattern.model.rule",
        ),
        ("preset = \"rule-30\"\ncells = 2\n", "pattern.cells"),
        (
            "preset = \"oliva-porphyria\"\n[colour]\nshades = 1\n",
            "pattern.colour.shades",
        ),
        (
            "preset = \"oliva-porphyria\"\n[colour]\npalette = \"nope\"\n",
            "pattern.colour.palette",
        ),
        (
            "preset = \"conus-striatus\"\n[model]\nb1 = 1.5\n",
            "pattern.model.b1",
        ),
        ("preset = \"oliva-porphyria\"\ndt = -1\n", "pattern.dt"),
        (
            "preset = \"rule-30\"\nrows = 100000\nsteps_per_row = 10000\n",
            "pattern.steps_per_row",
        ),
    ];
    for (text, want) in cases {
        let spec = PatternSpec::from_toml_str(text, "t").unwrap();
        match spec.validate() {
            Err(Error::Spec { field, .. }) => assert_eq!(field, want, "{text}"),
            other => panic!("{text}: expected error on {want}, got {other:?}"),
        }
    }
}

#[test]
fn unknown_fields_are_refused() {
    for text in [
        "preset = \"rule-30\"\ncolor = 3\n",
        "preset = \"rule-30\"\n[model]\nrulez = 3\n",
        "[model]\nkind = \"activator-substrate\"\nrho = 0.1\nmu = 0.1\nsigma = 0.1\nda = 0.1\nds = 0.1\nbogus = 1\n",
        "[model]\nkind = \"no-such-model\"\n",
    ] {
        match PatternSpec::from_toml_str(text, "t.toml") {
            Err(Error::Parse { file, message }) => {
                assert_eq!(file, "t.toml");
                assert!(!message.is_empty());
            }
            other => panic!("{text}: expected a parse error, got {other:?}"),
        }
    }
    assert!(matches!(
        PatternSpec::from_toml_str("preset = \"no-such\"\n", "t"),
        Err(Error::UnknownPreset { .. })
    ));
}

#[test]
fn all_presets_parse_validate_and_run() {
    let names = preset_names();
    assert!(names.len() >= 15);
    for name in names {
        let mut spec = preset(name).unwrap();
        spec.rows = spec.rows.min(20);
        let field = pattern::simulate(&spec).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(field.rows(), spec.rows);
        assert!(field.values().iter().all(|v| v.is_finite()), "{name}");
        let text = pattern::preset_text(name).unwrap();
        assert!(text.contains("[pattern]"), "{name}");
        assert!(
            !pattern::preset_description(name).unwrap().is_empty(),
            "{name}"
        );
    }
}

#[test]
fn a_shell_spec_pattern_table_may_name_a_preset_and_override() {
    #[derive(serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Shell {
        #[allow(dead_code)]
        name: String,
        pattern: PatternSpec,
    }
    let shell: Shell = toml::from_str(
        "name = \"olive\"\n[pattern]\npreset = \"oliva-porphyria\"\nrows = 50\n[pattern.model]\nda = 0.02\n[pattern.colour]\nshades = 20\n",
    )
    .unwrap();
    let base = preset("oliva-porphyria").unwrap();
    let p = shell.pattern;
    assert_eq!(p.rows, 50);
    assert_eq!(p.colour.shades, 20);
    assert_eq!(p.colour.palette, base.colour.palette);
    let (pattern::Model::OlivaPorphyria(m), pattern::Model::OlivaPorphyria(b)) =
        (&p.model, &base.model)
    else {
        panic!("model kind changed");
    };
    assert_eq!(m.da, 0.02);
    assert_eq!(m.rb, b.rb);
    // A bad override inside a shell spec is an error, not ignored.
    assert!(
        toml::from_str::<Shell>("name = \"x\"\n[pattern]\npreset = \"rule-30\"\nsteps = 3\n")
            .is_err()
    );
}

// ---------------------------------------------------------------------------
// Noise, image, two pigments
// ---------------------------------------------------------------------------

#[test]
fn fbm_is_deterministic_bounded_and_varied() {
    use shellprint::pattern::noise::fbm;
    let f = preset("fbm-marble").unwrap();
    let pattern::Model::Fbm(p) = &f.model else {
        panic!()
    };
    let mut lo: f64 = 1.0;
    let mut hi: f64 = 0.0;
    for y in 0..100 {
        for x in 0..100 {
            let v = fbm(p, 9, x as f64 * 3.7, y as f64 * 2.3);
            assert_eq!(v, fbm(p, 9, x as f64 * 3.7, y as f64 * 2.3));
            assert!((0.0..1.0).contains(&v));
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    assert!(hi - lo > 0.3, "fbm too flat: {lo}..{hi}");
}

#[test]
fn noise_multiplies_onto_a_model() {
    let mut spec = preset("ai-stripes").unwrap();
    spec.rows = 30;
    let plain = pattern::simulate(&spec).unwrap();
    spec.noise =
        Some(toml::from_str("mode = \"multiply\"\namplitude = 0.5\nscale = 16.0\n").unwrap());
    let noisy = pattern::simulate(&spec).unwrap();
    let mut changed = 0;
    for (a, b) in plain.values().iter().zip(noisy.values()) {
        // v·(1 − A + A·n) with n in [0, 1): between ½v and v.
        assert!(*b <= *a * (1.0 + 1e-12) && *b >= 0.5 * *a * (1.0 - 1e-12));
        changed += usize::from(a != b);
    }
    assert!(changed > plain.values().len() / 2);
}

#[test]
fn image_maps_onto_the_domain() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("half.png");
    // 4×2: left half black, right half white; bottom row red.
    let mut rgb = Vec::new();
    for y in 0..2 {
        for x in 0..4 {
            rgb.extend_from_slice(&match (y, x < 2) {
                (0, true) => [0, 0, 0],
                (0, false) => [255, 255, 255],
                _ => [255, 0, 0],
            });
        }
    }
    let mut bytes = Vec::new();
    output::encode_png(&mut bytes, 4, 2, &rgb).unwrap();
    std::fs::write(&path, bytes).unwrap();
    let text = format!(
        "cells = 8\nrows = 2\n[model]\nkind = \"image\"\npath = {:?}\n",
        path.display().to_string()
    );
    let spec = PatternSpec::from_toml_str(&text, "t").unwrap();
    let field = pattern::simulate(&spec).unwrap();
    let top = field.row(0);
    assert_eq!(top[0], 0.0);
    assert!((top[7] - 1.0).abs() < 1e-12);
    assert!(top[..3].iter().all(|&v| v == 0.0));
    // Without a palette the image's own colours are used.
    let map = ColourMap::new(&spec.colour, &field).unwrap();
    assert_eq!(
        map.colour(field.row(1)[0], None, field.rgb_row(1).map(|c| c[0])),
        [255, 0, 0]
    );
}

#[test]
fn second_pigment_colours_where_its_species_is_high() {
    let mut spec = preset("oliva-porphyria").unwrap();
    spec.rows = 120;
    spec.colour.second =
        Some(toml::from_str("species = \"b\"\ncolour = \"#2040c0\"\nopacity = 1.0\n").unwrap());
    let field = pattern::simulate(&spec).unwrap();
    let map = ColourMap::new(&spec.colour, &field).unwrap();
    let second = field.second_values().unwrap();
    let (lo, hi) = second
        .iter()
        .fold((f64::MAX, f64::MIN), |(l, h), &x| (l.min(x), h.max(x)));
    let k = second.iter().position(|&x| x == hi).unwrap();
    let c = map.colour(field.values()[k], Some(hi), None);
    assert_eq!(c, [0x20, 0x40, 0xc0]);
    let k0 = second.iter().position(|&x| x == lo).unwrap();
    assert_eq!(
        map.colour(field.values()[k0], Some(lo), None),
        map.colour(field.values()[k0], None, None)
    );
}

// ---------------------------------------------------------------------------
// Growth coupling
// ---------------------------------------------------------------------------

/// A log-spiral tube: centre e^{bθ}(R cos θ, R sin θ, −H), circular section
/// of radius r·e^{bθ} in the plane of the radial direction and the axis.
struct Tube {
    b: f64,
    big_r: f64,
    r: f64,
    h: f64,
    theta: (f64, f64),
}

impl Surface for Tube {
    fn eval(&self, s: f64, theta: f64) -> SurfacePoint {
        let g = (self.b * theta).exp();
        let (st, ct) = theta.sin_cos();
        let (ss, cs) = s.sin_cos();
        let w = self.big_r + self.r * cs;
        let q = DVec3::new(w * ct, w * st, self.r * ss - self.h);
        let dq = DVec3::new(-w * st, w * ct, 0.0);
        SurfacePoint {
            p: g * q,
            ds: g * DVec3::new(-self.r * ss * ct, -self.r * ss * st, self.r * cs),
            dtheta: g * (self.b * q + dq),
        }
    }
    fn eval2(&self, s: f64, theta: f64) -> shellprint::shell::surface::SurfaceJet {
        shellprint::shell::surface::jet_by_differences(self, s, theta)
    }
    fn s_range(&self) -> (f64, f64) {
        (0.0, std::f64::consts::TAU)
    }
    fn theta_range(&self) -> (f64, f64) {
        self.theta
    }
    fn s_closed(&self) -> bool {
        true
    }
}

fn tube() -> Tube {
    Tube {
        b: 0.12,
        big_r: 3.0,
        r: 1.5,
        h: 2.0,
        theta: (0.0, 4.0 * std::f64::consts::PI),
    }
}

#[test]
fn growth_rows_are_equal_arc_lengths_of_the_centre_curve() {
    let t = tube();
    let rows = 101;
    let map = GrowthMap::new(&t, rows, 300).unwrap();
    let speed0 = (t.big_r * t.big_r * (1.0 + t.b * t.b) + t.b * t.b * t.h * t.h).sqrt();
    let (t0, t1) = t.theta;
    let arc = |th: f64| speed0 * ((t.b * th).exp() - (t.b * t0).exp()) / t.b;
    let total = arc(t1);
    assert!(
        (map.total_arc_mm() - total).abs() / total < 1e-9,
        "{} vs {total}",
        map.total_arc_mm()
    );
    for r in 0..rows {
        // Analytic inverse: e^{bθ} = e^{bθ₀} + (r/(rows−1))·(e^{bθ₁} − e^{bθ₀}).
        let e =
            (t.b * t0).exp() + r as f64 / (rows - 1) as f64 * ((t.b * t1).exp() - (t.b * t0).exp());
        let theta = e.ln() / t.b;
        assert!((map.theta_at_row(r) - theta).abs() < 1e-6, "row {r}");
        assert!((map.row_at_theta(theta) - r as f64).abs() < 1e-6);
    }
}

#[test]
fn cell_count_follows_the_aperture_perimeter() {
    let t = tube();
    let rows = 80;
    let cells_end = 400;
    let map = GrowthMap::new(&t, rows, cells_end).unwrap();
    let th_end = map.theta_at_row(rows - 1);
    for r in 0..rows {
        let th = map.theta_at_row(r);
        // Perimeter 2π r e^{bθ}: the count scales with e^{b(θ − θ_end)}.
        let want = (cells_end as f64 * (t.b * (th - th_end)).exp()).round() as usize;
        assert_eq!(map.cells_at_row(r), want.max(3), "row {r}");
        let p = 2.0 * std::f64::consts::PI * t.r * (t.b * th).exp();
        assert!((map.perimeter_at_row_mm(r) - p).abs() / p < 1e-4);
    }
    assert_eq!(map.cells_at_row(rows - 1), cells_end);
    assert!(map.cells_at_row(0) < cells_end / 3);
}

/// Number of local maxima above the row's mean (stripes crossing the row).
fn peaks(row: &[f64]) -> usize {
    let mean = row.iter().sum::<f64>() / row.len() as f64;
    (1..row.len() - 1)
        .filter(|&i| row[i] > mean && row[i] >= row[i - 1] && row[i] > row[i + 1])
        .count()
}

#[test]
fn stripes_are_inserted_as_the_shell_widens() {
    let t = tube();
    let mut spec = preset("ai-stripes").unwrap();
    spec.cells = 360;
    spec.rows = 240;
    let sp = SurfacePattern::new(&spec, &t).unwrap();
    let field = sp.field();
    let map = sp.growth();
    for r in 0..field.rows() {
        assert_eq!(field.cells(r), map.cells_at_row(r));
    }
    // Compare a row where the aperture is about half as wide as at the end.
    let half = (0..field.rows())
        .find(|&r| field.cells(r) * 2 >= spec.cells)
        .unwrap();
    let (early, late) = (peaks(field.row(half)), peaks(field.row(field.rows() - 1)));
    assert!(early >= 5, "no stripes yet at row {half}: {early}");
    let ratio = late as f64 / early as f64;
    // Stretched without insertion the count would stay put (ratio 1); new
    // stripes appear once the spacing has grown well past the wavelength.
    assert!(ratio > 1.3 && ratio < 2.6, "stripes {early} → {late}");
}

#[test]
fn scale_diffusion_keeps_the_grid_and_also_inserts_stripes() {
    let t = tube();
    let mut spec = preset("ai-stripes").unwrap();
    spec.cells = 360;
    spec.rows = 240;
    spec.growth = pattern::spec::GrowthMode::ScaleDiffusion;
    let sp = SurfacePattern::new(&spec, &t).unwrap();
    let field = sp.field();
    assert!(field.is_rectangular() && field.cells(0) == 360);
    assert!(field.values().iter().all(|v| v.is_finite()));
    let map = sp.growth();
    let factors = map.diffusion_factors();
    // D/scale² with scale = perimeter ratio: e^{−2b(θ − θ_end)} on the tube.
    let th_end = map.theta_at_row(spec.rows - 1);
    for (r, f) in factors.iter().enumerate() {
        let want = (-2.0 * t.b * (map.theta_at_row(r) - th_end)).exp();
        assert!((f - want).abs() / want < 1e-6, "row {r}: {f} vs {want}");
    }
    // Early dt·db·factor exceeds ½ (0.4·20), handled by sub-steps, not refused.
    assert!(factors[0] * 0.4 > 0.5);
    let half = (0..spec.rows)
        .find(|&r| map.scale_at_row(r) >= 0.5)
        .unwrap();
    let (early, late) = (peaks(field.row(half)), peaks(field.row(spec.rows - 1)));
    assert!(early >= 5, "no stripes yet at row {half}: {early}");
    let ratio = late as f64 / early as f64;
    assert!(ratio > 1.3 && ratio < 2.8, "stripes {early} → {late}");
}

#[test]
fn surface_pattern_samples_the_field() {
    let t = tube();
    let mut spec = preset("oliva-porphyria").unwrap();
    spec.rows = 120;
    spec.cells = 200;
    let sp = SurfacePattern::new(&spec, &t).unwrap();
    let field = sp.field();
    let map = ColourMap::new(&spec.colour, field).unwrap();
    for r in [0, 37, 119] {
        let th = sp.growth().theta_at_row(r);
        let n = field.cells(r);
        for i in [0, n / 3, n - 1] {
            let s = (i as f64 + 0.5) / n as f64 * std::f64::consts::TAU;
            assert_eq!(sp.colour_at(s, th), map.colour(field.row(r)[i], None, None));
            let v = sp.value_at(s, th);
            assert!(
                (v - map.normalise(field.row(r)[i])).abs() < 1e-9,
                "r {r} i {i}"
            );
        }
    }
    for k in 0..50 {
        let v = sp.value_at(k as f64 * 0.37, k as f64 * 0.25);
        assert!((0.0..=1.0).contains(&v));
    }
}

// ---------------------------------------------------------------------------
// The `shellprint pattern` command
// ---------------------------------------------------------------------------

mod cli {
    use std::process::Command;

    fn shellprint() -> Command {
        Command::new(env!("CARGO_BIN_EXE_shellprint"))
    }

    #[test]
    fn preset_writes_png_and_tsv_and_reruns_identically() {
        let dir = tempfile::tempdir().unwrap();
        let run = |tag: &str, seed: &str| {
            let png = dir.path().join(format!("{tag}.png"));
            let tsv = dir.path().join(format!("{tag}.tsv"));
            let out = shellprint()
                .args(["pattern", "--preset", "three-component-p", "-o"])
                .arg(&png)
                .arg("--raw")
                .arg(&tsv)
                .args(["--seed", seed])
                .output()
                .unwrap();
            assert!(
                out.status.success(),
                "{}",
                String::from_utf8_lossy(&out.stderr)
            );
            (
                std::fs::read(png).unwrap(),
                std::fs::read_to_string(tsv).unwrap(),
            )
        };
        let (png1, tsv1) = run("a", "5");
        let (png2, tsv2) = run("b", "5");
        let (_, tsv3) = run("c", "6");
        assert_eq!(png1, png2);
        assert_eq!(tsv1, tsv2);
        assert_ne!(tsv1, tsv3);
        assert_eq!(&png1[..8], b"\x89PNG\r\n\x1a\n");
        assert_eq!(tsv1.lines().count(), 300);
        assert!(tsv1.lines().all(|l| l.split('\t').count() == 40));
    }

    #[test]
    fn on_a_shell_the_png_widens_with_the_aperture() {
        let dir = tempfile::tempdir().unwrap();
        let png = dir.path().join("grown.png");
        let out = shellprint()
            .args([
                "pattern",
                "--preset",
                "ai-stripes",
                "--shell",
                "oliva",
                "-o",
            ])
            .arg(&png)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let dec = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&png).unwrap()));
        let mut reader = dec.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!((info.width, info.height), (600, 400));
        // The first row is narrower than the last: background at its ends.
        let bg = shellprint::pattern::output::PNG_BACKGROUND;
        assert_eq!(&buf[0..3], &bg);
        let last = (info.height as usize - 1) * info.line_size;
        assert_ne!(&buf[last..last + 3], &bg);

        let bad = shellprint()
            .args([
                "pattern",
                "--preset",
                "ai-stripes",
                "--shell",
                "no-such-shell",
                "-o",
            ])
            .arg(&png)
            .output()
            .unwrap();
        assert_eq!(bad.status.code(), Some(2));
    }

    #[test]
    fn spec_file_and_bad_inputs() {
        let dir = tempfile::tempdir().unwrap();
        let spec = dir.path().join("p.toml");
        std::fs::write(&spec, "[pattern]\npreset = \"rule-30\"\nrows = 10\n").unwrap();
        let png = dir.path().join("p.png");
        let ok = shellprint()
            .arg("pattern")
            .arg(&spec)
            .arg("-o")
            .arg(&png)
            .output()
            .unwrap();
        assert!(
            ok.status.success(),
            "{}",
            String::from_utf8_lossy(&ok.stderr)
        );
        assert!(png.exists());

        std::fs::write(&spec, "[pattern]\npreset = \"ai-stripes\"\ndt = 2.0\n").unwrap();
        let bad = shellprint()
            .arg("pattern")
            .arg(&spec)
            .arg("-o")
            .arg(&png)
            .output()
            .unwrap();
        assert_eq!(bad.status.code(), Some(2));
        let err = String::from_utf8_lossy(&bad.stderr);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(
            err.contains("pattern.model.db") && err.contains("½"),
            "{err}"
        );

        std::fs::write(
            &spec,
            "[pattern]\n[pattern.model]\nkind = \"elementary\"\nrulez = 30\n",
        )
        .unwrap();
        let bad = shellprint()
            .arg("pattern")
            .arg(&spec)
            .arg("-o")
            .arg(&png)
            .output()
            .unwrap();
        assert_eq!(bad.status.code(), Some(2));
        let err = String::from_utf8_lossy(&bad.stderr);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains("p.toml") && err.contains("rulez"), "{err}");

        let unknown = shellprint()
            .args(["pattern", "--preset", "no-such", "-o"])
            .arg(&png)
            .output()
            .unwrap();
        assert_eq!(unknown.status.code(), Some(2));
        assert!(String::from_utf8_lossy(&unknown.stderr).contains("no-such"));
    }
}

// ---------------------------------------------------------------------------
// Same bytes on every machine
// ---------------------------------------------------------------------------

/// FNV-1a, 64-bit.
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// Specs written out here (not presets, which may be retuned) whose TSV
/// bytes were hashed once; a different hash on another machine means the
/// numerics are not platform-independent. Covers the models using exp/sin.
#[test]
fn golden_tsv_hashes_are_platform_independent() {
    let specs = [
        (
            "ye-style",
            "cells = 64\nrows = 40\nsteps_per_row = 5\nseed = 3\n[model]\nkind = \"activator-substrate\"\n\
             rho = 0.05\nkappa = 0.1\nrho0 = 0.001\nmu = 0.05\nsigma = 0.02\nda = 0.05\nds = 0.4\n\
             init_noise = 0.1\nsource = { sines = 4, nu = 0.08, frequency = 7.0, noise = 0.05 }\n\
             [noise]\nmode = \"add\"\namplitude = 0.3\nscale = 9.0\n",
        ),
        (
            "neural",
            "cells = 50\nrows = 30\nsteps_per_row = 2\nseed = 4\n[model]\nkind = \"excitation-inhibition\"\n\
             theta = 0.4\ntheta2 = 0.8\nae = 15\nai = 5\nsigma_e = 4\nsigma_i = 3\nb1 = 0.95\nb2 = 0.899\nv = 3\nv2 = 20\n",
        ),
        (
            "oliva",
            "cells = 100\nrows = 30\nsteps_per_row = 12\nseed = 5\n[model]\nkind = \"oliva-porphyria\"\n\
             da = 0.015\nra = 0.1\nsa = 0.25\ndb = 0.0\nrb = 0.014\nsb = 0.1\nrc = 0.1\nseeds = 4\n",
        ),
    ];
    let mut got = Vec::new();
    for (name, text) in specs {
        let spec = PatternSpec::from_toml_str(text, name).unwrap();
        let (_, tsv) = png_and_tsv(&spec);
        got.push((name, fnv1a(&tsv)));
    }
    let want = [
        ("ye-style", 13583883475216757067u64),
        ("neural", 2369578761914787674),
        ("oliva", 8725404036173604953),
    ];
    assert_eq!(got, want);
}

#[test]
fn a_diverging_model_is_a_spec_error_not_a_panic() {
    let text = "rows = 50\nsteps_per_row = 50\n[model]\nkind = \"activator-substrate\"\n\
                rho = 50\nmu = 0.01\nsigma = 5\nda = 0.1\nds = 0.1\ninit_noise = 0.5\n";
    let spec = PatternSpec::from_toml_str(text, "t").unwrap();
    match pattern::simulate(&spec) {
        Err(Error::Spec { field, message }) => {
            assert_eq!(field, "pattern.model");
            assert!(message.contains("diverged"), "{message}");
        }
        other => panic!("expected divergence to be reported, got {other:?}"),
    }
}

// ---------------------------------------------------------------------------
// On the real shell models
// ---------------------------------------------------------------------------

#[test]
fn patterns_follow_real_shell_presets() {
    for (shell, pat) in [
        ("oliva", "oliva-porphyria"),
        ("conus", "ai-stripes"),
        ("turritella", "rule-30"),
    ] {
        let surfaces = shellprint::shell::presets::shell_preset(shell)
            .unwrap()
            .surfaces()
            .unwrap();
        let mut spec = preset(pat).unwrap();
        spec.rows = 120;
        spec.cells = 240;
        let sp = SurfacePattern::new(&spec, surfaces.base.as_ref()).unwrap();
        let (field, map) = (sp.field(), sp.growth());
        assert_eq!(field.rows(), 120);
        assert_eq!(field.cells(119), 240, "{shell}");
        assert!(
            field.cells(0) < 240,
            "{shell}: the young aperture is as wide as the lip"
        );
        for r in 0..120 {
            assert_eq!(field.cells(r), map.cells_at_row(r));
            let want = (240.0 * map.perimeter_at_row_mm(r) / map.perimeter_at_row_mm(119)).round()
                as usize;
            assert_eq!(map.cells_at_row(r), want.max(3), "{shell} row {r}");
        }
        // θ increases with rows and spans the shell.
        let (t0, t1) = surfaces.base.theta_range();
        assert!(
            (map.theta_at_row(0) - t0).abs() < 1e-9 && (map.theta_at_row(119) - t1).abs() < 1e-9
        );
        assert!((1..120).all(|r| map.theta_at_row(r) > map.theta_at_row(r - 1)));
        assert!(field.values().iter().all(|v| v.is_finite()));
        let (s0, s1) = surfaces.base.s_range();
        let c = sp.colour_at(0.5 * (s0 + s1), 0.5 * (t0 + t1));
        let v = sp.value_at(0.5 * (s0 + s1), 0.5 * (t0 + t1));
        assert!((0.0..=1.0).contains(&v), "{shell}: {v} {c:?}");
    }
}

#[test]
fn a_dead_young_aperture_does_not_blow_up() {
    // Conus widens fast: at the apex the few cells' waves die out, the hormone
    // falls towards 0 and b's decay must stay bounded (no NaN).
    let surfaces = shellprint::shell::presets::shell_preset("conus")
        .unwrap()
        .surfaces()
        .unwrap();
    let mut spec = preset("oliva-porphyria").unwrap();
    spec.rows = 100;
    let sp = SurfacePattern::new(&spec, surfaces.base.as_ref()).unwrap();
    assert!(
        sp.field()
            .values()
            .iter()
            .all(|v| v.is_finite() && *v >= 0.0)
    );
    // With a basal production waves restart: the lip carries pigment.
    let text = "preset = \"oliva-porphyria\"\nrows = 100\n[model]\nba = 0.003\n";
    let spec = PatternSpec::from_toml_str(text, "t").unwrap();
    let sp = SurfacePattern::new(&spec, surfaces.base.as_ref()).unwrap();
    let lip = sp.field().row(99);
    assert!(lip.iter().any(|&a| a > 0.5), "no wave on the lip");
}
