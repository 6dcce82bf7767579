//! The lip's bead: where the walls end, the band from the outer loop to the
//! inner one is rounded, a half-round bead tangent to both walls, so that
//! no edge of the lip is acute and the wall reads its full thickness there.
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
//! A band folded once along a ridge (square at both rims) mended the acute
//! edges but not the reading: at a square rim the band's large triangles
//! outweigh the wall's small last row in the vertex's normal, and its ray
//! runs along the wall's surface, out of the solid within a fraction of
//! the wall (turritella's columellar lip: 0.38 mm at a 1.6 mm wall); the
//! ridge's own facets read 0.6–0.7 of the wall. On a round bead every
//! normal points through the bead's centre into the wall, and at the rims
//! the bead runs on from the wall without an edge: a ray from anywhere on
//! it crosses at least the wall's thickness.

use glam::DVec3;

/// Where the bead's points stand on its half round, in degrees from the
/// outer rim's side (0°) to the inner one's (180°). Close to the ends the
/// first and last, so that the chord from a rim over a straight run (an
/// oblique cut, below) keeps within 0.12% of the wall of the run's line; the
/// longer chords next to them lie on the bead's front, so those points'
/// normals lean back into the wall.
const BEAD_ANGLES_DEG: [f64; 5] = [4.0, 45.0, 90.0, 135.0, 176.0];
/// Points across the bead between the two rims (the rims themselves are
/// the walls' last loops).
pub const BEAD_POINTS: usize = BEAD_ANGLES_DEG.len();
/// Rings of the apex cap's dome between the first loop and the cap's
/// centre: the lip's bead at the solid's other end (`mesh::build`).
pub const APEX_DOME_RINGS: usize = 2;
/// Bands up to this many walls wide (square to the walls) get the whole
/// bead; from there it fades to a flat band at [`FLAT_WIDTH_WALLS`].
const FULL_WIDTH_WALLS: f64 = 1.5;
const FLAT_WIDTH_WALLS: f64 = 3.0;
/// Walls crossing the lip's plane more obliquely than this (tan 60°) run
/// along the band rather than into it: no bead.
const MAX_TILT_TAN: f64 = 1.732;

/// How a bead meets walls that cross the lip's plane obliquely.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum LipCut {
    /// Cut square to the walls: the rim further back runs on straight.
    Square,
    /// A half round sheared from rim to rim: for columns that share their
    /// inner rim with a neighbour (a fold), whose beads must meet there
    /// from the same side (cut square, one column's run and the other's
    /// round met at the shared corner folded over each other: nautilus's
    /// chord ends on sandstone, 3 crossing pairs).
    Sheared,
    /// Half way between the two: a column next to a fold, so that the
    /// bead's points do not step from one cut to the other between two
    /// columns (measured at nautilus's chord ends: a 55° edge along the
    /// bead there).
    Between,
}

/// The bead between the outer loop's point `o` and the inner loop's `i`
/// at the lip, from `o` to `i` (both excluded). `o_back` and `i_back` point
/// from each along its wall, away from the lip (towards the previous row);
/// `rim` runs along the lip.
///
/// The walls are cut square and rounded: where they cross the lip's plane
/// obliquely, the rim further back runs on straight ahead of its wall to
/// where the other rim is, and from there a half round of the wall's
/// thickness (square to the walls) joins the two, leaving and meeting the
/// walls straight ahead. A ray square to a wall from either rim then
/// crosses the full wall (on a half round across an oblique cut it left
/// through the round: nautilus's outer lip, cut 10° obliquely, read 0.95
/// of the wall).
///
/// Only a band about as wide as the wall (`wall_mm`) is a wall's end: where
/// the inner loop folds onto a corner, the band from the outer loop to that
/// corner is a face of solid section several walls wide, and a bead across
/// it would stand far out. The bead flattens between 1.5 and 3 walls'
/// width. Where the band has no width, or the walls give no direction
/// ahead, the bead is the flat band.
pub(crate) fn bead_points(
    o: DVec3,
    o_back: DVec3,
    i: DVec3,
    i_back: DVec3,
    rim: DVec3,
    wall_mm: f64,
    cut: LipCut,
) -> [DVec3; BEAD_POINTS] {
    let across = i - o;
    let flat: [DVec3; BEAD_POINTS] =
        std::array::from_fn(|k| o + across * (BEAD_ANGLES_DEG[k] / 180.0));
    let rim = rim.normalize_or_zero();
    // Each wall's direction ahead, out of the lip, square to the rim.
    let ahead = |b: DVec3| -(b - b.dot(rim) * rim).normalize_or_zero();
    let mean = ahead(o_back) + ahead(i_back);
    if mean.length() < 0.5 {
        return flat;
    }
    // The band in the walls' frame: `lead` how far the inner rim stands
    // ahead of the outer one, `width` the wall square to the walls.
    let f = mean.normalize();
    let lead = across.dot(f);
    let square = across - lead * f;
    let width = square.length();
    if width <= 1e-9 || lead.abs() > MAX_TILT_TAN * width {
        return flat;
    }
    let fade = {
        let x = ((width / wall_mm - FULL_WIDTH_WALLS) / (FLAT_WIDTH_WALLS - FULL_WIDTH_WALLS))
            .clamp(0.0, 1.0);
        1.0 - x * x * (3.0 - 2.0 * x)
    };
    if fade <= 0.0 {
        return flat;
    }
    let y = square / width;
    let r = 0.5 * width;
    std::array::from_fn(|k| {
        let a = BEAD_ANGLES_DEG[k].to_radians();
        // How far ahead of the outer rim the round's foot is at `a`: where
        // the rim further ahead is (the other one's straight run to there
        // needs no point of its own), or sheared from rim to rim.
        let square = lead.max(0.0);
        let sheared = 0.5 * lead * (1.0 - a.cos());
        let foot = match cut {
            LipCut::Square => square,
            LipCut::Sheared => sheared,
            LipCut::Between => 0.5 * (square + sheared),
        };
        let bead = o + (foot + r * a.sin()) * f + (r * (1.0 - a.cos())) * y;
        flat[k] + fade * (bead - flat[k])
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The interior angle of the solid at `at` between the directions to
    /// `a` and `b` (degrees).
    fn angle(at: DVec3, a: DVec3, b: DVec3) -> f64 {
        (a - at).angle_between(b - at).to_degrees()
    }

    const T: f64 = 2.0;

    /// A wall of thickness 2 between the planes y = 0 (outer) and y = 2
    /// (inner), running back along −x, cut by a plane tilted `tilt_deg`
    /// from square: the outer rim at x = 0, the inner one at x = 2·tan(τ).
    /// Returns the lip's section from a point back on the outer wall to
    /// one back on the inner wall: wall, rim, bead, rim, wall.
    fn tilted_wall(tilt_deg: f64) -> Vec<DVec3> {
        let o = DVec3::ZERO;
        let i = DVec3::new(T * tilt_deg.to_radians().tan(), T, 0.0);
        let back = DVec3::new(-1.0, 0.0, 0.0);
        let bead = bead_points(o, back, i, back, DVec3::Z, T, LipCut::Square);
        let mut path = vec![o + 5.0 * back, o];
        path.extend(bead);
        path.extend([i, i + 5.0 * back]);
        path
    }

    /// The section's angle at each of its points from the outer rim to
    /// the inner one.
    fn angles(path: &[DVec3]) -> Vec<f64> {
        path.windows(3).map(|w| angle(w[1], w[0], w[2])).collect()
    }

    /// Where the section crosses the line x = `x` (its y values).
    fn crossings(path: &[DVec3], x: f64) -> Vec<f64> {
        path.windows(2)
            .filter_map(|w| {
                let (a, b) = (w[0], w[1]);
                let lo = a.x.min(b.x);
                let hi = a.x.max(b.x);
                (lo <= x && x <= hi && hi > lo).then(|| a.y + (b.y - a.y) * (x - a.x) / (b.x - a.x))
            })
            .collect()
    }

    /// The wall the check's ray reads from bead point `k` of the section:
    /// along the inward normal between its neighbours, to the far wall's
    /// plane (y = 0 or y = T; the bead's own far side is beyond it).
    fn ray_reading(path: &[DVec3], k: usize) -> f64 {
        let (a, p, b) = (path[k - 1], path[k], path[k + 1]);
        let tangent = (b - a).normalize();
        // The section runs outer → inner round the bead, the solid on its
        // left-hand side seen from +z: inward is the tangent turned left.
        let inward = DVec3::new(-tangent.y, tangent.x, 0.0);
        assert!(inward.x <= 1e-12, "{inward}");
        if inward.y > 0.0 {
            (T - p.y) / inward.y
        } else if inward.y < 0.0 {
            -p.y / inward.y
        } else {
            f64::INFINITY
        }
    }

    /// Square to its walls the bead is a half round of the wall's radius:
    /// its middle stands half the wall in front, no angle along it is
    /// sharper than 135°, the walls run on into it (rims near 180°), and
    /// the check's ray reads at least the wall from every point of it.
    #[test]
    fn a_square_end_is_a_half_round() {
        let path = tilted_wall(0.0);
        let middle = path[2 + BEAD_POINTS / 2];
        assert!(
            middle.distance(DVec3::new(1.0, 1.0, 0.0)) < 1e-12,
            "{middle}"
        );
        for p in &path[2..2 + BEAD_POINTS] {
            let from_centre = p.distance(DVec3::new(0.0, 1.0, 0.0));
            assert!((from_centre - 1.0).abs() < 1e-12, "{p}");
        }
        let all = angles(&path);
        assert!(all[0] > 175.0 && *all.last().unwrap() > 175.0, "{all:?}");
        for a in &all {
            assert!(*a >= 135.0 - 1e-9 && *a <= 180.0, "{all:?}");
        }
        for k in 2..2 + BEAD_POINTS {
            let d = ray_reading(&path, k);
            assert!(d >= T - 1e-9, "bead point {k} reads {d}");
        }
    }

    /// Cut obliquely (up to 55°, either way): no angle along the section is
    /// sharper than 110°, and square to the walls from either rim the
    /// section is the full wall across (a flat band across a cut tilted τ
    /// has a rim of 90° − τ, and a half round across it reads less).
    #[test]
    fn an_oblique_end_is_cut_square_and_rounded() {
        for tilt in [10.0, 25.0, 40.0, 55.0, -10.0, -25.0, -55.0] {
            let path = tilted_wall(tilt);
            let all = angles(&path);
            for a in &all {
                assert!(*a >= 110.0, "tilt {tilt}: {all:?}");
            }
            let (o, i) = (path[1], path[2 + BEAD_POINTS]);
            // From the outer rim up to the inner side, from the inner rim
            // down to the outer side.
            let up = crossings(&path, o.x).into_iter().fold(0.0, f64::max);
            let down = crossings(&path, i.x).into_iter().fold(T, f64::min);
            assert!(up >= T * (1.0 - 0.0013), "tilt {tilt}: {up}");
            assert!(T - down >= T * (1.0 - 0.0013), "tilt {tilt}: {down}");
            for k in 2..2 + BEAD_POINTS {
                let d = ray_reading(&path, k);
                assert!(
                    d >= T * (1.0 - 0.0013),
                    "tilt {tilt}: bead point {k} reads {d}"
                );
            }
        }
    }

    /// Walls crossing the lip's plane at more than 60° run along the band:
    /// it stays flat.
    #[test]
    fn a_band_along_the_walls_stays_flat() {
        let path = tilted_wall(62.0);
        let (o, i) = (path[1], path[2 + BEAD_POINTS]);
        for (k, p) in path[2..2 + BEAD_POINTS].iter().enumerate() {
            let on = o + (i - o) * (BEAD_ANGLES_DEG[k] / 180.0);
            assert!(p.distance(on) < 1e-12, "{p}");
        }
    }

    /// A band three walls wide (the inner loop folded onto a corner) stays
    /// flat: its bead is the straight band.
    #[test]
    fn a_wide_band_stays_flat() {
        let o = DVec3::ZERO;
        let i = DVec3::new(0.5, 6.0, 0.0);
        let back = DVec3::new(-1.0, 0.0, 0.0);
        let bead = bead_points(o, back, i, back, DVec3::Z, 2.0, LipCut::Square);
        for (k, p) in bead.iter().enumerate() {
            let on = o + (i - o) * (BEAD_ANGLES_DEG[k] / 180.0);
            assert!(p.distance(on) < 1e-12, "{p}");
        }
    }
}
