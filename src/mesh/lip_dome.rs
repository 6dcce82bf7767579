//! The cap over the lip of a shell with no cavity there (a solid shell):
//! rings from the last loop to the cap's centre.
//!
//! A flat fan from the loop to its centre meets the wall at whatever angle
//! the wall crosses the aperture's plane. Near the coiling axis the wall
//! runs back from the lip obliquely (the growth direction tilts out of the
//! plane, lip.rs), and the fan met it at an acute edge: a feathered wedge
//! the check read at 0.06 mm (terebra's siphonal tip on fdm-pla-0.4,
//! 3.4 mm²). And at every rim point the fan's long triangles outweighed the
//! wall's short last row in the vertex's normal, so its ray ran along the
//! wall and out of it at once.
//!
//! Here each column of the cap leaves its rim square to the wall where the
//! flat fan would meet it at an acute edge: it rises out of the plane by
//! the wall's lean and comes back into it at the centre. The cap stays a
//! height field over the flat fan (each column keeps the fan's line in the
//! plane), so its rings cannot cross each other, and it stands at most half
//! a wall in front of the plane, so it cannot reach far into what lies in
//! front of the lip (a first version, its columns bent out of the fan's
//! lines towards the wall's square and rising by up to 60°, made conus's
//! last piece on sandstone-cjp cross itself: 47 pairs, fusion refused). Its
//! rings lie
//! close to the rim first, so the rim's triangles on the cap are about as
//! wide as the wall's last row.

use glam::DVec3;

/// Where the rings stand on each column, as shares of the way from the
/// rim (0) to the centre (1): dense at the rim, where the cap turns.
const RING_AT: [f64; 5] = [0.04, 0.12, 0.25, 0.45, 0.7];
/// Rings of the lip's cap between the last loop and its centre.
pub const LIP_DOME_RINGS: usize = RING_AT.len();
/// The steepest a column leaves its rim (tan 45°): walls leaning further
/// meet it at an edge of less than 90° (measured over terebra, achatina,
/// ancilla, oliva and conus on four profiles: tan 60° and a whole wall's
/// height left oliva on sandstone-cjp 52 mm² thin, against 16 mm² at
/// tan 45° and half a wall, 13 mm² with the rise spread along the rim).
const MAX_RISE_TAN: f64 = 1.0;
/// The most the cap stands in front of the plane, in walls.
const MAX_HEIGHT_OF_WALL: f64 = 0.5;
/// A column's lift over the plane at share u of the way to the centre, per
/// unit of its slope at the rim: u (1 − u)², rising at slope 1, back in the
/// plane (and level) at the centre, highest (4/27) a third of the way in.
fn lift(u: f64) -> f64 {
    u * (1.0 - u) * (1.0 - u)
}
const MAX_LIFT: f64 = 4.0 / 27.0;
/// Columns on each side over which a column's rise is spread.
const SPREAD_COLUMNS: usize = 4;

/// The rings (ring by ring, `last.len()` points each) of the cap over the
/// loop `last`, whose wall arrives from the loop `previous` (the row
/// before, column by column), closing at `centre` in the loop's plane (of
/// unit normal `plane_normal`, either way), for a wall `wall_mm` thick.
pub(crate) fn lip_dome_rings(
    last: &[DVec3],
    previous: &[DVec3],
    centre: DVec3,
    plane_normal: DVec3,
    wall_mm: f64,
) -> Vec<DVec3> {
    let max_height = MAX_HEIGHT_OF_WALL * wall_mm;
    let m = last.len();
    // The plane's normal facing on (out of the solid), the way the wall runs.
    let onward: DVec3 = last.iter().zip(previous).map(|(l, p)| *l - *p).sum();
    let plane = if plane_normal.dot(onward) < 0.0 {
        -plane_normal
    } else {
        plane_normal
    };
    // Each column's lift at a third of the way in, per 4/27: the height it
    // needs to leave its rim square to the wall.
    let lengths: Vec<f64> = last.iter().map(|p| p.distance(centre)).collect();
    let needed: Vec<f64> = (0..m)
        .map(|j| {
            let to_centre = centre - last[j];
            let wall = (last[j] - previous[j]).normalize_or_zero();
            // Square to the wall, as near the centre's way as that allows:
            // it rises out of the plane where the flat fan's edge would be
            // acute.
            let square = (to_centre - to_centre.dot(wall) * wall).normalize_or_zero();
            let rise = square.dot(plane);
            let run = (square - rise * plane).length();
            if rise > 0.0 && run > 0.0 {
                (rise / run).min(MAX_RISE_TAN) * lengths[j]
            } else {
                0.0
            }
            .min(max_height / MAX_LIFT)
        })
        .collect();
    // Spread along the rim (the most within a few columns, then their
    // mean), so that the cap does not step from a rising column to a flat
    // one beside it: a ridge across the cap from the siphonal tip, seen in
    // terebra's preview. A rising column keeps its own height.
    let w = SPREAD_COLUMNS.min(m.saturating_sub(1) / 2) as isize;
    let around = |values: &[f64], j: usize| -> Vec<f64> {
        (-w..=w)
            .map(|d| values[(j as isize + d).rem_euclid(m as isize) as usize])
            .collect()
    };
    let widest: Vec<f64> = (0..m)
        .map(|j| around(&needed, j).into_iter().fold(0.0, f64::max))
        .collect();
    let height: Vec<f64> = (0..m)
        .map(|j| around(&widest, j).iter().sum::<f64>() / (2 * w + 1) as f64)
        .collect();
    let mut rings = vec![DVec3::ZERO; LIP_DOME_RINGS * m];
    for j in 0..m {
        let p = last[j];
        let to_centre = centre - p;
        let lifted = height[j].min(MAX_RISE_TAN * lengths[j]);
        for (r, &u) in RING_AT.iter().enumerate() {
            rings[r * m + j] = p + to_centre * u + plane * (lifted * lift(u));
        }
    }
    rings
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square_loop(z: f64) -> Vec<DVec3> {
        (0..16)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / 16.0;
                DVec3::new(a.cos(), a.sin(), z) * DVec3::new(5.0, 5.0, 1.0)
            })
            .collect()
    }

    #[test]
    fn a_wall_square_to_the_plane_gets_a_flat_cap() {
        let (last, previous) = (square_loop(2.0), square_loop(1.0));
        let centre = DVec3::new(0.0, 0.0, 2.0);
        let rings = lip_dome_rings(&last, &previous, centre, DVec3::Z, 20.0);
        for (k, q) in rings.iter().enumerate() {
            assert!((q.z - 2.0).abs() < 1e-12, "{k}: {q}");
            let j = k % last.len();
            // On the way from the rim to the centre, in order.
            let along = (*q - last[j]).cross(centre - last[j]).length();
            assert!(along < 1e-9, "{k}: off the column by {along}");
        }
        let r: Vec<f64> = (0..LIP_DOME_RINGS)
            .map(|i| rings[i * 16].distance(centre))
            .collect();
        assert!(r.windows(2).all(|w| w[1] < w[0]) && r[0] < 5.0, "{r:?}");
    }

    /// The loop at z = 2 and the row before it, whose wall leans out by
    /// `lean_deg` as it grows up to the lip (in, when negative).
    fn leaning(lean_deg: f64) -> (Vec<DVec3>, Vec<DVec3>) {
        let last = square_loop(2.0);
        let t = lean_deg.to_radians().tan();
        let previous = last
            .iter()
            .map(|p| (p.truncate() * (1.0 - t / 5.0)).extend(p.z - 1.0))
            .collect();
        (last, previous)
    }

    #[test]
    fn a_wall_leaning_out_meets_its_cap_square_one_leaning_in_a_flat_cap() {
        // Leaning out by 30°, a flat cap would meet the wall at 60°.
        let (last, previous) = leaning(30.0);
        let rings = lip_dome_rings(&last, &previous, DVec3::new(0.0, 0.0, 2.0), DVec3::Z, 20.0);
        for j in 0..16 {
            let wall = (last[j] - previous[j]).normalize();
            let leave = (rings[j] - last[j]).normalize();
            // The first ring is close to the rim, so its chord nearly
            // follows the column's tangent there.
            assert!(leave.dot(wall).abs() < 0.05, "{j}: {}", leave.dot(wall));
            assert!(rings[j].z > 2.0, "{j}: {}", rings[j]);
        }
        // Over the flat fan's lines, and no higher than asked.
        let low = lip_dome_rings(&last, &previous, DVec3::new(0.0, 0.0, 2.0), -DVec3::Z, 0.2);
        for (k, q) in low.iter().enumerate() {
            let j = k % 16;
            let flat = DVec3::new(q.x, q.y, 2.0);
            assert!(
                (flat - last[j])
                    .cross(-last[j] + DVec3::new(0.0, 0.0, 2.0))
                    .length()
                    < 1e-9
            );
            assert!(q.z > 2.0 && q.z <= 2.1 + 1e-12, "{k}: {q}");
        }
        // Leaning in, a flat cap meets it at 120° already.
        let (last, previous) = leaning(-30.0);
        let rings = lip_dome_rings(&last, &previous, DVec3::new(0.0, 0.0, 2.0), DVec3::Z, 20.0);
        assert!(rings.iter().all(|q| (q.z - 2.0).abs() < 1e-12));
    }

    #[test]
    fn one_rising_column_keeps_its_height_and_its_neighbours_ramp_down_to_it() {
        // Only column 0's wall leans out (by 30°); the others run square.
        let last = square_loop(2.0);
        let mut previous = square_loop(1.0);
        let t = 30f64.to_radians().tan();
        previous[0] = DVec3::new(5.0 - t, 0.0, 1.0);
        let centre = DVec3::new(0.0, 0.0, 2.0);
        let rings = lip_dome_rings(&last, &previous, centre, DVec3::Z, 20.0);
        // A third of the way in (between rings 2 and 3 of 5, so ring 2 at
        // u = 0.25): lift per column.
        let h: Vec<f64> = (0..16).map(|j| rings[2 * 16 + j].z - 2.0).collect();
        let own = t * 5.0 * 0.25 * 0.75 * 0.75;
        assert!((h[0] - own).abs() < 1e-9, "{} against {own}", h[0]);
        for d in 1..=8 {
            let (a, b) = (h[d], h[(16 - d) % 16]);
            assert!((a - b).abs() < 1e-9, "not symmetric at {d}: {a} {b}");
            assert!(a <= h[d - 1] + 1e-12, "rises again at {d}: {h:?}");
        }
        // Spread over 4 columns each side twice: half way round the loop
        // the lift is a quarter of the rising column's.
        assert!(h[1] > 0.0 && h[8] < 0.25 * h[0] + 1e-9, "{h:?}");
    }
}
