//! An independent volume of a shell solid: the divergence theorem over the
//! analytic surfaces (outer wall, inner wall, caps, lip), integrated by
//! Gauss–Legendre quadrature. It shares no code with the mesh builder: only
//! the public `Surface` trait and the solid's definition (offset t along the
//! exact normal, open apertures closed by their chord, mitred corners).

use glam::DVec3;
use shellprint::shell::surface::Surface;

const GL_X: [f64; 4] = [
    -0.861_136_311_594_052_6,
    -0.339_981_043_584_856_3,
    0.339_981_043_584_856_3,
    0.861_136_311_594_052_6,
];
const GL_W: [f64; 4] = [
    0.347_854_845_137_453_9,
    0.652_145_154_862_546_1,
    0.652_145_154_862_546_1,
    0.347_854_845_137_453_9,
];

/// Four-point Gauss–Legendre rule on panel `k` of `panels` over [a, b].
fn panel(a: f64, b: f64, panels: usize, k: usize, f: &dyn Fn(f64) -> f64) -> f64 {
    let h = (b - a) / panels as f64;
    let mid = a + h * (k as f64 + 0.5);
    (0..4)
        .map(|q| GL_W[q] * f(mid + 0.5 * h * GL_X[q]))
        .sum::<f64>()
        * 0.5
        * h
}

/// ∫ f over [a, b] with `panels` Gauss–Legendre panels, in parallel.
pub fn integrate(a: f64, b: f64, panels: usize, f: &(dyn Fn(f64) -> f64 + Sync)) -> f64 {
    use rayon::prelude::*;
    (0..panels)
        .into_par_iter()
        .map(|k| panel(a, b, panels, k, f))
        .sum()
}

/// The closed cross-section loops of the solid as functions of a loop
/// parameter w: the arc over w ∈ [0, 1), a joint at the s-end corner over
/// [1, 1.5), the closing chord over [1.5, 2.5), a joint at the s-start corner
/// over [2.5, 3). Closed apertures use only w ∈ [0, 1). (The inner arc's
/// trimmed ends leave the aperture plane along the 3-D normal, the chord's
/// offset stays in it: the joints bridge that step, as the mesh does.) The inner loop is the exact
/// inward offset: arc and chord offsets trimmed where they cross.
pub struct Loops<'a> {
    pub outer: &'a dyn Surface,
    pub base: &'a dyn Surface,
    pub sigma: f64,
    pub t: f64,
    pub closed: bool,
    /// The inner arc is offset within the aperture's plane (README: an
    /// aperture of more than one whorl), t from the tangent plane (at most
    /// 2t).
    pub in_plane: bool,
}

impl Loops<'_> {
    pub fn outer_point(&self, w: f64, theta: f64) -> DVec3 {
        let (s0, s1) = self.outer.s_range();
        if w < 1.0 || self.closed {
            return self.outer.point(s0 + w * (s1 - s0), theta);
        }
        let (a, b) = (self.outer.point(s1, theta), self.outer.point(s0, theta));
        match w {
            w if w < 1.5 => a,
            w if w < 2.5 => a + (w - 1.5) * (b - a),
            _ => b,
        }
    }

    fn unit_normal(&self, s: f64, theta: f64) -> DVec3 {
        let e = self.base.eval(s, theta);
        self.sigma * e.ds.cross(e.dtheta).normalize()
    }

    pub fn arc_offset(&self, s: f64, theta: f64) -> DVec3 {
        let n = self.unit_normal(s, theta);
        let p = self.base.point(s, theta);
        if !self.in_plane {
            return p - self.t * n;
        }
        // The in-plane part of the normal, and how far along it the wall
        // is t from the tangent plane.
        let (_, u, w) = self.plane(theta);
        let d = n.dot(u) * u + n.dot(w) * w;
        if d.length() == 0.0 {
            return p - self.t * n;
        }
        let d = d.normalize();
        p - self.t / d.dot(n).max(0.5) * d
    }

    /// The mean plane of the base loop at θ: origin and two axes.
    fn plane(&self, theta: f64) -> (DVec3, DVec3, DVec3) {
        let (s0, s1) = self.base.s_range();
        let n = 256;
        let pts: Vec<DVec3> = (0..n)
            .map(|k| self.base.point(s0 + (s1 - s0) * k as f64 / n as f64, theta))
            .collect();
        let c = pts.iter().copied().sum::<DVec3>() / n as f64;
        let normal = (0..n)
            .map(|i| (pts[i] - c).cross(pts[(i + 1) % n] - c))
            .sum::<DVec3>()
            .normalize();
        let u = normal.any_orthonormal_vector();
        (c, u, normal.cross(u))
    }

    /// The inner point joined to the outer point at w on the lip: the same
    /// aperture (or chord) parameter, held at the trim point past it.
    pub fn lip_partner(&self, theta: f64) -> impl Fn(f64) -> DVec3 + '_ {
        let (s0, s1) = self.base.s_range();
        let ((xa, la), (xb, lb)) = self.trim(theta);
        let inner = self.inner_loop(theta);
        move |w: f64| {
            if self.closed {
                return inner(w);
            }
            if w < 1.0 {
                let s = (s0 + w * (s1 - s0)).clamp(xb, xa);
                inner((s - xb) / (xa - xb) * (1.0 - 1e-12))
            } else if (1.5..2.5).contains(&w) {
                let l = (w - 1.5).clamp(la, lb);
                inner(1.5 + (l - la) / (lb - la))
            } else {
                inner(w)
            }
        }
    }

    /// The chord's offset at θ: a + λ(b − a) − t n, n in the aperture's
    /// plane, away from the lumen.
    pub fn chord_offset_at(&self, theta: f64) -> impl Fn(f64) -> DVec3 + use<> {
        let (s0, s1) = self.base.s_range();
        let (a, b) = (self.base.point(s1, theta), self.base.point(s0, theta));
        let (_, u, v) = self.plane(theta);
        let mut n_chord = u.cross(v).cross(b - a).normalize();
        let mid_arc = self.base.point(0.5 * (s0 + s1), theta);
        if n_chord.dot(mid_arc - 0.5 * (a + b)) > 0.0 {
            n_chord = -n_chord;
        }
        let t = self.t;
        move |l: f64| a + l * (b - a) - t * n_chord
    }

    /// The trimmed inner loop at θ, as a function of w. The chord's wall is
    /// offset in the aperture's plane, away from the lumen; where the arc's
    /// offset crosses the chord's offset (seen in that plane) both are cut.
    pub fn inner_loop(&self, theta: f64) -> impl Fn(f64) -> DVec3 + '_ {
        let ((xa, la), (xb, lb)) = self.trim(theta);
        let chord_offset = self.chord_offset_at(theta);
        let (end_a, end_b) = (self.arc_offset(xa, theta), self.arc_offset(xb, theta));
        let (s0, s1) = self.base.s_range();
        // At a reflex corner (untrimmed) the joint passes through the point
        // at distance t on the bisector of the two normals.
        let joint_mid = |s_c: f64, end: DVec3, other: DVec3, trimmed: bool| {
            if trimmed {
                return 0.5 * (end + other);
            }
            let p = self.base.point(s_c, theta);
            let n_arc = self.unit_normal(s_c, theta);
            let n_chord = (p - other) / self.t;
            p - self.t * (n_arc + n_chord).normalize()
        };
        let mid_a = joint_mid(s1, end_a, chord_offset(la), xa != s1);
        let mid_b = joint_mid(s0, end_b, chord_offset(lb), xb != s0);
        let seg = |a: DVec3, m: DVec3, b: DVec3, u: f64| {
            if u < 0.5 {
                a + 2.0 * u * (m - a)
            } else {
                m + (2.0 * u - 1.0) * (b - m)
            }
        };
        move |w: f64| {
            if w < 1.0 || self.closed {
                return self.arc_offset(xb + w * (xa - xb), theta);
            }
            match w {
                w if w < 1.5 => seg(end_a, mid_a, chord_offset(la), 2.0 * (w - 1.0)),
                w if w < 2.5 => chord_offset(la + (w - 1.5) * (lb - la)),
                w => seg(chord_offset(lb), mid_b, end_b, 2.0 * (w - 2.5)),
            }
        }
    }

    /// Trim points: (s, λ) of the crossing at the s-end corner and at the
    /// s-start corner.
    pub fn trim(&self, theta: f64) -> ((f64, f64), (f64, f64)) {
        let (s0, s1) = self.base.s_range();
        let (c, u, v) = self.plane(theta);
        let chord_offset = self.chord_offset_at(theta);
        if self.closed {
            return ((s1, 0.0), (s0, 1.0));
        }
        {
            let proj = |q: DVec3| glam::DVec2::new((q - c).dot(u), (q - c).dot(v));
            let cross2 = |p: glam::DVec2, q: glam::DVec2| p.x * q.y - p.y * q.x;
            let dir = proj(chord_offset(1.0)) - proj(chord_offset(0.0));
            let lumen = proj(self.arc_offset(0.5 * (s0 + s1), theta));
            let side_of = |start: glam::DVec2| {
                if cross2(dir, lumen - start) > 0.0 {
                    -1.0
                } else {
                    1.0
                }
            };
            let area_sign = {
                let n = 512;
                let pts: Vec<_> = (0..=n)
                    .map(|k| proj(self.base.point(s0 + (s1 - s0) * k as f64 / n as f64, theta)))
                    .collect();
                let mut a = 0.0;
                for k in 0..=n {
                    a += cross2(pts[k], pts[(k + 1) % (n + 1)]);
                }
                a.signum()
            };
            let chord_dir = proj(self.base.point(s0, theta)) - proj(self.base.point(s1, theta));
            let crossing = |s_corner: f64, lambda: f64| {
                let e = self.base.eval(s_corner, theta);
                let tangent = proj(e.p + e.ds) - proj(e.p);
                let (t_in, t_out) = if lambda > 0.5 {
                    (chord_dir, tangent)
                } else {
                    (tangent, chord_dir)
                };
                if cross2(t_in, t_out) * area_sign < 0.0 {
                    return (s_corner, lambda); // reflex: no trim
                }
                let start = proj(chord_offset(lambda));
                let side = side_of(start);
                let past = |s: f64| side * cross2(dir, proj(self.arc_offset(s, theta)) - start);
                let s_inside = 0.5 * (s0 + s1);
                let steps = 400;
                let at = |k: usize| s_corner + (s_inside - s_corner) * k as f64 / steps as f64;
                let k = (1..=steps)
                    .find(|&k| past(at(k)) <= 0.0)
                    .unwrap_or_else(|| panic!("no crossing at θ = {theta}"));
                let (mut lo, mut hi) = (at(k), at(k - 1));
                for _ in 0..60 {
                    let mid = 0.5 * (lo + hi);
                    if past(mid) > 0.0 { hi = mid } else { lo = mid }
                }
                let s = 0.5 * (lo + hi);
                let x = proj(self.arc_offset(s, theta));
                let c0 = proj(chord_offset(0.0));
                (s, (x - c0).dot(dir) / dir.length_squared())
            };
            (crossing(s1, 0.0), crossing(s0, 1.0))
        }
    }
}

/// Pieces of the loop parameter with their panel counts.
fn loop_pieces(l: &Loops, arc_panels: usize) -> Vec<(f64, f64, usize)> {
    if l.closed {
        vec![(0.0, 1.0, arc_panels)]
    } else {
        vec![
            (0.0, 1.0, arc_panels),
            (1.0, 1.5, 2),
            (1.5, 2.5, 32),
            (2.5, 3.0, 2),
        ]
    }
}

/// (1/3)∫∫ X·(X_w × X_θ) dw dθ of a swept loop, by central differences;
/// `at(θ)` gives the loop at θ as a function of w.
pub fn tube_flux<F: Fn(f64) -> DVec3>(
    l: &Loops,
    at: &(dyn Fn(f64) -> F + Sync),
    theta: (f64, f64),
    panels: (usize, usize),
) -> f64 {
    let hw = 1e-6;
    let ht = 1e-6 * (1.0 + theta.1.abs());
    let mut total = 0.0;
    for (w0, w1, n) in loop_pieces(l, panels.0) {
        total += integrate(theta.0, theta.1, panels.1, &|t| {
            let (x, xm, xp) = (at(t), at(t - ht), at(t + ht));
            integrate_seq(w0, w1, n, &|w| {
                let (wa, wb) = ((w - hw).max(w0), (w + hw).min(w1));
                let xw = (x(wb) - x(wa)) / (wb - wa);
                let xt = (xp(w) - xm(w)) / (2.0 * ht);
                x(w).dot(xw.cross(xt)) / 3.0
            })
        });
    }
    total
}

/// Sequential ∫ f over [a, b] (for use inside a parallel integral).
fn integrate_seq(a: f64, b: f64, panels: usize, f: &dyn Fn(f64) -> f64) -> f64 {
    (0..panels).map(|k| panel(a, b, panels, k, f)).sum()
}

/// Flux through the fan from the loop's length-weighted centroid:
/// (1/6)∮ c·((L − c) × L_w) dw.
fn fan_flux(l: &Loops, x: &(dyn Fn(f64) -> DVec3 + Sync), arc_panels: usize) -> f64 {
    let hw = 1e-6;
    let speed = |w: f64, w0: f64, w1: f64| {
        let (wa, wb) = ((w - hw).max(w0), (w + hw).min(w1));
        (x(wb) - x(wa)).length() / (wb - wa)
    };
    let (mut moment, mut length) = (DVec3::ZERO, 0.0);
    for (w0, w1, n) in loop_pieces(l, arc_panels) {
        for axis in 0..3 {
            moment[axis] += integrate(w0, w1, 4 * n, &|w| x(w)[axis] * speed(w, w0, w1));
        }
        length += integrate(w0, w1, 4 * n, &|w| speed(w, w0, w1));
    }
    let c = if length > 0.0 {
        moment / length
    } else {
        x(0.0)
    };
    loop_pieces(l, arc_panels)
        .into_iter()
        .map(|(w0, w1, n)| {
            integrate(w0, w1, n, &|w| {
                let (wa, wb) = ((w - hw).max(w0), (w + hw).min(w1));
                let lw = (x(wb) - x(wa)) / (wb - wa);
                c.dot((x(w) - c).cross(lw)) / 6.0
            })
        })
        .sum()
}

/// Flux through the ruled lip between the outer and inner loops at θ:
/// (1/3)∫∫ X·(X_w × X_λ), X = O + λ(I − O).
fn lip_flux(l: &Loops, theta: f64, arc_panels: usize) -> f64 {
    let hw = 1e-6;
    let inner = l.lip_partner(theta);
    loop_pieces(l, arc_panels)
        .into_iter()
        .map(|(w0, w1, n)| {
            integrate(w0, w1, n, &|w| {
                let (wa, wb) = ((w - hw).max(w0), (w + hw).min(w1));
                let (o, i) = (l.outer_point(w, theta), inner(w));
                let ow = (l.outer_point(wb, theta) - l.outer_point(wa, theta)) / (wb - wa);
                let iw = (inner(wb) - inner(wa)) / (wb - wa);
                integrate(0.0, 1.0, 1, &|lam| {
                    let x = o + lam * (i - o);
                    let xw = ow + lam * (iw - ow);
                    x.dot(xw.cross(i - o)) / 3.0
                })
            })
        })
        .sum()
}

/// Volume of the solid: outer wall over [θ0, θ1], inner wall from
/// `inner_start` (None: no cavity), caps and lip.
pub fn solid_volume(
    l: &Loops,
    theta: (f64, f64),
    inner_start: Option<f64>,
    panels: (usize, usize, usize),
) -> f64 {
    let (w_panels, outer_panels, inner_panels) = panels;
    let outer = |t: f64| move |w: f64| l.outer_point(w, t);
    let inner = |t: f64| l.inner_loop(t);
    let mut v = tube_flux(l, &outer, theta, (w_panels, outer_panels));
    v -= fan_flux(l, &outer(theta.0), w_panels);
    match inner_start {
        Some(ti) => {
            v -= tube_flux(l, &inner, (ti, theta.1), (w_panels, inner_panels));
            v += fan_flux(l, &inner(ti), w_panels);
            v += lip_flux(l, theta.1, w_panels);
        }
        None => v += fan_flux(l, &outer(theta.1), w_panels),
    }
    l.sigma * v
}

/// The orientation sign: outward normals point away from the lip loop's
/// centroid.
pub fn orientation(surface: &dyn Surface) -> f64 {
    let (s0, s1) = surface.s_range();
    let t1 = surface.theta_range().1;
    let n = 512;
    let pts: Vec<_> = (0..n)
        .map(|k| surface.eval(s0 + (s1 - s0) * k as f64 / (n - 1) as f64, t1))
        .collect();
    let c = pts.iter().map(|e| e.p).sum::<DVec3>() / n as f64;
    let score: f64 = pts.iter().map(|e| (e.p - c).dot(e.normal())).sum();
    if score < 0.0 { -1.0 } else { 1.0 }
}
