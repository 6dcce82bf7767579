//! The lip's bead: where the walls end, the band from the outer loop to the
//! inner one rises to a ridge so that no edge of the lip is acute.
//!
//! The lip lies in the aperture's plane, but the walls cross that plane
//! obliquely wherever the surface's growth direction tilts out of it (near
//! the coiling axis, where the whorl expands fast relative to its turning:
//! 20°–30° at turritella's columellar lip, more at nautilus's umbilicus).
//! A flat band then meets one of the two walls at an acute edge, and within
//! t·tan(τ) of that edge the solid is thinner than the wall: measured by
//! the check as a thin strip along the lip (turritella 2.1 mm² at 0.04 mm,
//! nautilus and argonauta 0.5–0.6 mm² each side), and printed as a
//! feathered edge. A real lip is rounded.
//!
//! So the band is folded along a ridge in front of the walls' middle: high
//! enough that each wall meets it at a right angle or more, never so high
//! that the ridge itself turns acute (at most half the band's width: a
//! right angle at the ridge). Tilts beyond 45° keep part of their edge.

use glam::DVec3;

/// How much further forward than the least right-angle height the ridge
/// stands, as a share of the band's half-width (about 6° at the rim): the
/// wall's triangles next to the rim lean on either column's previous row,
/// not exactly the direction the ridge was placed from.
const RIDGE_MARGIN: f64 = 0.1;
/// Bands up to this many walls wide get the whole ridge; from there it
/// fades to none at [`FLAT_WIDTH_WALLS`].
const FULL_WIDTH_WALLS: f64 = 1.5;
const FLAT_WIDTH_WALLS: f64 = 3.0;

/// The ridge point between the outer loop's point `o` and the inner loop's
/// `i` at the lip. `o_back` and `i_back` point from each along its wall,
/// away from the lip (towards the previous row); `rim` runs along the lip.
/// The ridge stands from the band's middle in the direction ahead of both
/// walls, as far as makes the angle at both rims at least a right angle,
/// capped at half the band's width. Where the band has no width, or the
/// walls give no direction, the middle is the ridge (a flat band).
///
/// Only a band about as wide as the wall (`wall_mm`) is a wall's end: where
/// the inner loop folds onto a corner, the band from the outer loop to that
/// corner is a face of solid section several walls wide, and a ridge across
/// it would stand far out. The ridge fades to the flat band between 1.5 and
/// 3 walls' width.
pub(crate) fn ridge_point(
    o: DVec3,
    o_back: DVec3,
    i: DVec3,
    i_back: DVec3,
    rim: DVec3,
    wall_mm: f64,
) -> DVec3 {
    let mid = 0.5 * (o + i);
    let across = i - o;
    let half_width = 0.5 * across.length();
    let fade = {
        let x = ((across.length() / wall_mm - FULL_WIDTH_WALLS)
            / (FLAT_WIDTH_WALLS - FULL_WIDTH_WALLS))
            .clamp(0.0, 1.0);
        1.0 - x * x * (3.0 - 2.0 * x)
    };
    if fade <= 0.0 {
        return mid;
    }
    let Some(e) = across.try_normalize() else {
        return mid;
    };
    let rim = rim.normalize_or_zero();
    // Each wall's direction away from the lip, square to the rim.
    let back = |b: DVec3| (b - b.dot(rim) * rim).normalize_or_zero();
    let (bo, bi) = (back(o_back), back(i_back));
    // Ahead of both walls, square to the band.
    let ahead = -(bo + bi);
    let square = ahead - ahead.dot(e) * e;
    // Walls running along the band give no direction ahead of both.
    if square.length() < 0.5 * ahead.length() {
        return mid;
    }
    let g = square.normalize();
    // The rim at `x` with its wall going back along `b` is at least a right
    // angle when (ridge − x)·b ≤ 0: with ridge = mid + h·g, h ≥ (mid − x)·b /
    // (−g·b).
    let least = |x: DVec3, b: DVec3| {
        let run = -g.dot(b);
        if run <= 1e-9 {
            // The wall runs forward or along the band: no height helps.
            return half_width;
        }
        ((mid - x).dot(b) / run).max(0.0)
    };
    // Continuous in the columns' geometry (a step between neighbours would
    // fold the band where many columns share one corner of the inner loop):
    // every ridge stands at least the margin forward.
    let needed = least(o, bo).max(least(i, bi));
    let h = (needed + RIDGE_MARGIN * half_width).min(half_width);
    mid + fade * h * g
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The interior angle of the solid at `at` between the directions to
    /// `a` and `b` (degrees).
    fn angle(at: DVec3, a: DVec3, b: DVec3) -> f64 {
        (a - at).angle_between(b - at).to_degrees()
    }

    /// A wall of thickness 2 between the planes y = 0 (outer) and y = 2
    /// (inner), running back along −x, cut by a plane tilted `tilt_deg`
    /// from square: the outer rim at x = 0, the inner one at x = 2·tan(τ).
    /// Returns the two rims' angles and the ridge's, in degrees.
    fn tilted_wall(tilt_deg: f64) -> (f64, f64, f64) {
        let t = 2.0;
        let o = DVec3::ZERO;
        let i = DVec3::new(t * tilt_deg.to_radians().tan(), t, 0.0);
        let back = DVec3::new(-1.0, 0.0, 0.0);
        let rim = DVec3::Z;
        let r = ridge_point(o, back, i, back, rim, t);
        (angle(o, o + back, r), angle(i, i + back, r), angle(r, o, i))
    }

    /// Square to its walls, the band rises only by the margin: both rims
    /// a little over a right angle, the ridge nearly flat.
    #[test]
    fn a_square_end_rises_by_the_margin() {
        let (ao, ai, ar) = tilted_wall(0.0);
        let rise = RIDGE_MARGIN.atan().to_degrees();
        assert!((ao - 90.0 - rise).abs() < 1e-9, "{ao}");
        assert!((ai - 90.0 - rise).abs() < 1e-9, "{ai}");
        assert!((ar - 180.0 + 2.0 * rise).abs() < 1e-9, "{ar}");
    }

    /// Tilted 25° (the flat end's inner rim would be 65°): every edge is a
    /// right angle or more.
    #[test]
    fn a_tilted_end_has_no_acute_edge() {
        for tilt in [10.0, 25.0, 40.0, -25.0] {
            let (ao, ai, ar) = tilted_wall(tilt);
            for a in [ao, ai, ar] {
                assert!(a >= 90.0 - 1e-9, "tilt {tilt}: {ao} {ai} {ar}");
            }
            // Flat, the acute rim would be 90° − |τ|.
            assert!(ao.min(ai) > 90.0 - tilt.abs(), "{tilt}");
        }
    }

    /// A band three walls wide (the inner loop folded onto a corner) stays
    /// flat: its ridge is the middle.
    #[test]
    fn a_wide_band_stays_flat() {
        let o = DVec3::ZERO;
        let i = DVec3::new(0.5, 6.0, 0.0);
        let back = DVec3::new(-1.0, 0.0, 0.0);
        let r = ridge_point(o, back, i, back, DVec3::Z, 2.0);
        assert!(r.distance(0.5 * (o + i)) < 1e-12, "{r}");
    }

    /// Beyond about 48° the band is more than 1.5 walls wide and the ridge
    /// is lowered (at 60°, two walls wide, to about three quarters): the
    /// acute rim keeps part of its edge, but less than flat, and the ridge
    /// stays obtuse.
    #[test]
    fn a_steep_tilt_keeps_an_obtuse_ridge() {
        let (ao, ai, ar) = tilted_wall(60.0);
        assert!(ar > 90.0 && ar < 180.0, "{ar}");
        assert!(ao.min(ai) > 30.0 + 10.0 && ao.min(ai) < 90.0, "{ao} {ai}");
    }
}
