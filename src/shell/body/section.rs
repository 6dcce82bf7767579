//! The exact cross-section of the solid at one θ: the outer loop (the
//! aperture, closed by its chord when open) and the inner loop (the base
//! loop offset inward in the aperture's plane, with the arc's and the
//! chord's offsets trimmed where they cross, found by root-finding).

use crate::shell::surface::Surface;
use glam::DVec3;

/// The inner wall offset within the aperture's plane reaches no farther
/// than the wall over this cosine: twice the wall
/// ([`Walls::inner_offset_in`]).
const NORMAL_OFFSET_COS: f64 = 0.5;

/// Samples of a loop for its (length-weighted) centroid.
const CENTROID_SAMPLES: usize = 1024;

/// What a section is cut from: the two surfaces of a body, its outward
/// sign, wall and whether the aperture is closed ([`super::ShellBody::walls`]).
#[derive(Clone, Copy)]
pub struct Walls<'a> {
    pub outer: &'a dyn Surface,
    pub base: &'a dyn Surface,
    pub sigma: f64,
    pub thickness_mm: f64,
    pub closed: bool,
    /// Offset the inner wall within each aperture plane
    /// ([`Walls::inner_offset_in`]) rather than along the normal.
    pub in_plane: bool,
}

impl std::fmt::Debug for Walls<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Walls")
            .field("sigma", &self.sigma)
            .field("thickness_mm", &self.thickness_mm)
            .field("closed", &self.closed)
            .finish_non_exhaustive()
    }
}

impl<'a> Walls<'a> {
    pub fn outer(&self) -> &'a dyn Surface {
        self.outer
    }
    pub fn base(&self) -> &'a dyn Surface {
        self.base
    }
    pub fn sigma(&self) -> f64 {
        self.sigma
    }
    pub fn thickness_mm(&self) -> f64 {
        self.thickness_mm
    }
    pub fn closed(&self) -> bool {
        self.closed
    }

    /// The inward offset of the base at (s, θ), untrimmed, with the normal
    /// that faces the cavity (the base's): see [`Walls::inner_offset_in`].
    pub fn inner_offset(&self, s: f64, theta: f64) -> (DVec3, DVec3) {
        let plane_normal = if self.in_plane {
            loop_plane_normal(self.base, theta)
        } else {
            DVec3::ZERO
        };
        self.inner_offset_in(s, theta, plane_normal)
    }

    /// The inward offset of the base at (s, θ). Unless `in_plane` (an
    /// aperture of more than one whorl), along the base's normal by the
    /// wall thickness. Otherwise as a section of the aperture's plane (unit
    /// normal `plane_normal`) sees it: along the in-plane part of the
    /// base's normal, as far as puts it the wall thickness from the base's
    /// tangent plane, and at most twice the wall. Offsetting along the 3-D
    /// normal steps out of the plane wherever the normal tilts along
    /// growth, and where the sweep barely leaves the plane the inner wall
    /// of one row then reaches past the next rows' and folds through
    /// itself: near the coiling axis in a plane through it (4.4% of
    /// turritella's cavity, the chord corners of nautilus and argonauta),
    /// and near the line a tilted plane folds about (natalina, conch,
    /// tonna, boat-ear-moon: their inner arc crossed the inner chord, which
    /// lies in the plane, in 1 730–8 028 triangle pairs on fdm-pla-0.4).
    ///
    /// A first version blended back to the 3-D normal where it tilts far
    /// out of the plane; near the axis that left the plane by up to 0.5 rad
    /// of θ and crossed the inner chord (achatina, oxystele, tonna, lyria:
    /// every piece with a cavity crossed itself).
    pub fn inner_offset_in(&self, s: f64, theta: f64, plane_normal: DVec3) -> (DVec3, DVec3) {
        let e = self.base.eval(s, theta);
        let n = self.sigma * e.normal();
        let d = (n - n.dot(plane_normal) * plane_normal).normalize_or_zero();
        if !self.in_plane || d == DVec3::ZERO {
            return (e.p - self.thickness_mm * n, -n);
        }
        let reach = self.thickness_mm / d.dot(n).max(NORMAL_OFFSET_COS);
        (e.p - reach * d, -n)
    }

    /// The outer chord's point at λ (open apertures): from the aperture's
    /// s-end (λ = 0) to its s-start (λ = 1).
    pub fn outer_chord_point(&self, theta: f64, lambda: f64) -> DVec3 {
        let (a, b) = chord_ends(self.outer, theta);
        a + lambda * (b - a)
    }

    /// The centre of the cap at θ: the length-weighted centroid of the
    /// outer loop (`inner` false) or of the inner loop.
    pub fn cap_centre(&self, theta: f64, inner: bool) -> DVec3 {
        let sec = Section::new(*self, theta, inner);
        let (s0, s1) = self.outer.s_range();
        let n = CENTROID_SAMPLES;
        let denom = if self.closed { n } else { n - 1 } as f64;
        // The polyline closes from the last sample back to the first: along
        // the chord (or its offset, between the trims) for open apertures.
        let pts: Vec<DVec3> = (0..n)
            .map(|k| {
                let s = s0 + (s1 - s0) * k as f64 / denom;
                if inner {
                    sec.inner_arc(s).map_or(DVec3::ZERO, |x| x.0)
                } else {
                    sec.outer_arc(s).0
                }
            })
            .collect();
        length_weighted_centroid(&pts)
    }

    /// The length-weighted centroid of the outer loop at θ.
    pub fn loop_centroid(&self, theta: f64) -> DVec3 {
        self.cap_centre(theta, false)
    }
}

/// Centroid of a closed polyline, weighted by length.
pub fn length_weighted_centroid(pts: &[DVec3]) -> DVec3 {
    let n = pts.len();
    let (mut sum, mut len) = (DVec3::ZERO, 0.0);
    for i in 0..n {
        let (a, b) = (pts[i], pts[(i + 1) % n]);
        let l = a.distance(b);
        sum += 0.5 * (a + b) * l;
        len += l;
    }
    if len > 0.0 { sum / len } else { pts[0] }
}

/// Samples of the base loop for its plane (Newell's normal; exact for the
/// planar apertures of every model, and a stable mean plane otherwise).
const PLANE_SAMPLES: usize = 32;
/// Steps from a corner to mid-arc when bracketing the trim crossing.
const TRIM_BRACKET_STEPS: usize = 64;
/// Bisection steps refining a bracketed crossing (2⁻⁶⁰ of the bracket).
const TRIM_BISECTIONS: usize = 60;

/// The straight chord closing an open aperture, from the s-end point `a`
/// (λ = 0) to the s-start point `b` (λ = 1), with its outward normal in
/// the aperture's plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Chord {
    pub a: DVec3,
    pub b: DVec3,
    /// Outward unit normal, in the aperture plane, away from the arc.
    pub normal: DVec3,
}

impl Chord {
    pub fn point(&self, lambda: f64) -> DVec3 {
        self.a + lambda * (self.b - self.a)
    }

    /// λ of the point of the chord's line nearest to `x`.
    pub fn lambda_of(&self, x: DVec3) -> f64 {
        let d = self.b - self.a;
        (x - self.a).dot(d) / d.length_squared()
    }
}

/// Where the inner arc ends at one corner of an open aperture.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trim {
    /// The arc parameter where the arc's offset meets the chord's offset
    /// (the corner's own s at a reflex corner).
    pub s: f64,
    /// The inner loop's corner point: on the chord's offset line, in the
    /// aperture plane (at a reflex corner: the middle of the round join).
    pub point: DVec3,
    /// Where the inner chord ends, in λ along the base chord.
    pub lambda: f64,
    /// The loop turns outward at this corner: the offsets part instead of
    /// crossing, and nothing is trimmed.
    pub reflex: bool,
}

/// The inner loop at θ.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InnerSection {
    /// The base loop's chord (open apertures).
    pub chord: Option<Chord>,
    /// [at the s-start corner, at the s-end corner] (open apertures).
    pub trims: Option<[Trim; 2]>,
}

/// Why an inner loop cannot be formed at some θ.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NoInnerLoop {
    /// The arc's offset never meets the chord's before mid-arc: the wall
    /// is thicker than this part of the aperture.
    Untrimmed,
    /// The trims at the two corners pass each other along the chord.
    ChordConsumed,
}

/// The section of the solid at one θ. Points are in model millimetres
/// (before the body's placement).
#[derive(Debug, Clone, Copy)]
pub struct Section<'a> {
    pub(super) body: Walls<'a>,
    pub theta: f64,
    /// The outer loop's chord (open apertures).
    pub chord: Option<Chord>,
    /// Unit normal of the aperture plane, oriented so the loop (arc, then
    /// chord) runs counter-clockwise about it.
    pub plane_normal: DVec3,
    /// The inner loop, when this θ lies in the cavity.
    pub inner: Option<InnerSection>,
}

impl<'a> Section<'a> {
    /// The section at θ; `with_inner` asks for the inner loop too (it is
    /// `None` in the result when it cannot be formed).
    pub(super) fn new(body: Walls<'a>, theta: f64, with_inner: bool) -> Section<'a> {
        let plane_normal = loop_plane_normal(body.base(), theta);
        let chord = (!body.closed()).then(|| chord_of(body.outer(), theta, plane_normal));
        let inner = if with_inner {
            inner_section(&body, theta, plane_normal).ok()
        } else {
            None
        };
        Section {
            body,
            theta,
            chord,
            plane_normal,
            inner,
        }
    }

    /// The outer loop's point at arc parameter s, with its outward normal.
    pub fn outer_arc(&self, s: f64) -> (DVec3, DVec3) {
        let e = self.body.outer().eval(s, self.theta);
        (e.p, self.body.sigma() * e.normal())
    }

    /// The outer arc's tangent ∂p/∂s at s (not normalised).
    pub fn outer_tangent(&self, s: f64) -> DVec3 {
        self.body.outer().eval(s, self.theta).ds
    }

    /// The wall thickness the section is cut with.
    pub fn thickness_mm(&self) -> f64 {
        self.body.thickness_mm()
    }

    /// The outer chord's point at λ, with the chord's outward normal.
    pub fn outer_chord(&self, lambda: f64) -> Option<(DVec3, DVec3)> {
        self.chord.map(|c| (c.point(lambda), c.normal))
    }

    /// The normal reported at a corner: the mean of the arc's and the
    /// chord's (the surface has a crease there).
    pub fn corner_normal(&self, s: f64) -> DVec3 {
        let (_, n_arc) = self.outer_arc(s);
        match self.chord {
            Some(c) => (n_arc + c.normal).normalize_or_zero(),
            None => n_arc,
        }
    }

    /// The exact inward offset of the base at s, with the normal that faces
    /// the cavity.
    fn arc_offset(&self, s: f64) -> (DVec3, DVec3) {
        self.body.inner_offset_in(s, self.theta, self.plane_normal)
    }

    /// The inner loop's point at arc parameter s and the normal facing the
    /// cavity: the offset of the base, or the corner point where s lies
    /// past a trim.
    pub fn inner_arc(&self, s: f64) -> Option<(DVec3, DVec3)> {
        let inner = self.inner.as_ref()?;
        if let (Some([lo, hi]), Some(c)) = (inner.trims, inner.chord) {
            let corner = |t: &Trim, s_corner: f64| {
                let n_arc = self.arc_offset(s_corner).1;
                (t.point, (n_arc - c.normal).normalize_or_zero())
            };
            let (s0, s1) = self.body.outer().s_range();
            if s <= lo.s {
                return Some(corner(&lo, s0));
            }
            if s >= hi.s {
                return Some(corner(&hi, s1));
            }
        }
        Some(self.arc_offset(s))
    }

    /// The inner chord's point at λ (the outer chord's parameter), held at
    /// the trims, with the normal facing the cavity.
    pub fn inner_chord(&self, lambda: f64) -> Option<(DVec3, DVec3)> {
        let inner = self.inner.as_ref()?;
        let (c, [lo, hi]) = (inner.chord?, inner.trims?);
        let l = lambda.clamp(hi.lambda, lo.lambda);
        let t = self.body.thickness_mm();
        Some((c.point(l) - t * c.normal, -c.normal))
    }

    /// Whether arc parameter s lies past a trim (its inner point is the
    /// corner's), and which corner: 0 at the s-start, 1 at the s-end.
    pub fn arc_trimmed_to(&self, s: f64) -> Option<usize> {
        let [lo, hi] = self.inner.as_ref()?.trims?;
        if s <= lo.s && !lo.reflex {
            Some(0)
        } else if s >= hi.s && !hi.reflex {
            Some(1)
        } else {
            None
        }
    }

    /// Whether chord parameter λ lies past a trim, and which corner.
    pub fn chord_trimmed_to(&self, lambda: f64) -> Option<usize> {
        let [lo, hi] = self.inner.as_ref()?.trims?;
        if lambda >= lo.lambda {
            Some(0)
        } else if lambda <= hi.lambda {
            Some(1)
        } else {
            None
        }
    }
}

/// Newell's normal of the base loop at θ (arc samples, closed by the
/// chord or the wrap).
pub(super) fn loop_plane_normal(base: &dyn Surface, theta: f64) -> DVec3 {
    let (s0, s1) = base.s_range();
    let closed = base.s_closed();
    let n = PLANE_SAMPLES;
    let denom = if closed { n } else { n - 1 } as f64;
    let pts: Vec<DVec3> = (0..n)
        .map(|k| base.point(s0 + (s1 - s0) * k as f64 / denom, theta))
        .collect();
    polygon_normal(&pts)
}

/// The unit normal of a closed polygon's best plane (Newell's, summed
/// about the points' mean), oriented so the polygon runs counter-clockwise
/// about it; zero for a degenerate polygon.
pub fn polygon_normal(pts: &[DVec3]) -> DVec3 {
    let n = pts.len();
    if n == 0 {
        return DVec3::ZERO;
    }
    let c = pts.iter().copied().sum::<DVec3>() / n as f64;
    (0..n)
        .map(|i| (pts[i] - c).cross(pts[(i + 1) % n] - c))
        .sum::<DVec3>()
        .normalize_or_zero()
}

/// The chord's ends at θ: the aperture's s-end point, then its s-start.
fn chord_ends(surface: &dyn Surface, theta: f64) -> (DVec3, DVec3) {
    let (s0, s1) = surface.s_range();
    (surface.point(s1, theta), surface.point(s0, theta))
}

/// The chord of `surface`'s open aperture at θ.
fn chord_of(surface: &dyn Surface, theta: f64, plane_normal: DVec3) -> Chord {
    let (s0, s1) = surface.s_range();
    let (a, b) = chord_ends(surface, theta);
    let mut normal = plane_normal.cross(b - a).normalize_or_zero();
    let mid_arc = surface.point(0.5 * (s0 + s1), theta);
    if normal.dot(mid_arc - 0.5 * (a + b)) > 0.0 {
        normal = -normal;
    }
    Chord { a, b, normal }
}

/// The inner loop at θ: for a closed aperture the plain offset; for an
/// open one, the base chord and the trims at both corners.
pub(super) fn inner_section(
    body: &Walls<'_>,
    theta: f64,
    plane_normal: DVec3,
) -> Result<InnerSection, NoInnerLoop> {
    if body.closed() {
        return Ok(InnerSection {
            chord: None,
            trims: None,
        });
    }
    let base = body.base();
    let chord = chord_of(base, theta, plane_normal);
    let t = body.thickness_mm();
    let sigma = body.sigma();
    let (s0, s1) = base.s_range();
    let offset = |s: f64| body.inner_offset_in(s, theta, plane_normal).0;
    // > 0: the arc's offset lies inside the chord's wall (between the chord
    // and its offset line); the trim is where this reaches 0. Measured
    // along the chord's in-plane normal.
    let past = |s: f64| (offset(s) - chord.a).dot(chord.normal) + t;
    // The loop (arc s0 → s1, then the chord back) runs counter-clockwise
    // about Newell's normal: a convex corner turns left.
    let turn = |t_in: DVec3, t_out: DVec3| t_in.cross(t_out).dot(plane_normal);
    let chord_dir = chord.b - chord.a;
    let s_mid = 0.5 * (s0 + s1);
    let trim_at = |corner: usize| -> Result<Trim, NoInnerLoop> {
        let (s_c, tangent) = if corner == 0 {
            (s0, base.eval(s0, theta).ds)
        } else {
            (s1, base.eval(s1, theta).ds)
        };
        let (t_in, t_out) = if corner == 0 {
            (chord_dir, tangent)
        } else {
            (tangent, chord_dir)
        };
        if turn(t_in, t_out) < 0.0 {
            let e = base.eval(s_c, theta);
            let n_arc = sigma * e.normal();
            let n_arc = n_arc - n_arc.dot(plane_normal) * plane_normal;
            let point = e.p - t * (n_arc.normalize_or_zero() + chord.normal).normalize_or_zero();
            return Ok(Trim {
                s: s_c,
                point,
                lambda: if corner == 0 { 1.0 } else { 0.0 },
                reflex: true,
            });
        }
        let at = |k: usize| s_c + (s_mid - s_c) * k as f64 / TRIM_BRACKET_STEPS as f64;
        let k = (1..=TRIM_BRACKET_STEPS)
            .find(|&k| past(at(k)) <= 0.0)
            .ok_or(NoInnerLoop::Untrimmed)?;
        // Bracket [inside the chord's wall, past it].
        let (mut inside, mut outside) = (at(k - 1), at(k));
        for _ in 0..TRIM_BISECTIONS {
            let mid = 0.5 * (inside + outside);
            if past(mid) > 0.0 {
                inside = mid;
            } else {
                outside = mid;
            }
        }
        let s = 0.5 * (inside + outside);
        // Onto the chord's offset line, in the plane.
        let q = offset(s);
        let off_plane = (q - chord.a).dot(plane_normal);
        let mut point = q - off_plane * plane_normal;
        // Exactly on the line: remove what rounding left along the normal.
        point -= ((point - chord.a).dot(chord.normal) + t) * chord.normal;
        Ok(Trim {
            s,
            point,
            lambda: chord.lambda_of(point),
            reflex: false,
        })
    };
    let trims = [trim_at(0)?, trim_at(1)?];
    if trims[1].lambda >= trims[0].lambda || trims[0].s >= trims[1].s {
        return Err(NoInnerLoop::ChordConsumed);
    }
    Ok(InnerSection {
        chord: Some(chord),
        trims: Some(trims),
    })
}
