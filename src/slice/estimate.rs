//! Print-time estimate: Marlin's planner in miniature. Every move is a
//! trapezoid (accelerate, cruise, brake) at the profile's acceleration; the
//! speed at a junction between two moves is limited by Marlin 2's junction
//! deviation, v² = a·δ·sin(θ/2)/(1 − sin(θ/2)), then by what the moves'
//! lengths allow (a backward and a forward pass, as the firmware plans).
//! Heating, homing and dwell times are not counted.

/// One move as the planner sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Block {
    pub length_mm: f64,
    /// Unit direction in XYZ (zero for an extruder-only move).
    pub dir: [f64; 3],
    pub speed_mm_s: f64,
    pub accel_mm_s2: f64,
}

/// Junction speed² limit between moves with unit directions `a` then `b`.
fn junction_v2(a: [f64; 3], b: [f64; 3], accel: f64, deviation_mm: f64) -> f64 {
    let zero = |d: [f64; 3]| d == [0.0; 3];
    if zero(a) || zero(b) {
        return 0.0;
    }
    // θ is the angle between the reversed first direction and the second:
    // straight on is θ = π (no limit), a full reversal θ = 0 (stop).
    let cos_theta = -(a[0] * b[0] + a[1] * b[1] + a[2] * b[2]);
    if cos_theta > 0.999_999 {
        return 0.0;
    }
    if cos_theta < -0.999_999 {
        return f64::INFINITY;
    }
    let sin_half = (0.5 * (1.0 - cos_theta)).sqrt();
    accel * deviation_mm * sin_half / (1.0 - sin_half)
}

/// Time of one trapezoid from `v0` to `v1` with cruise limit `v`, s.
fn block_time(len: f64, v0: f64, v1: f64, v: f64, a: f64) -> f64 {
    if len <= 0.0 {
        return 0.0;
    }
    let accel_d = (v * v - v0 * v0) / (2.0 * a);
    let decel_d = (v * v - v1 * v1) / (2.0 * a);
    if accel_d + decel_d <= len {
        (v - v0) / a + (v - v1) / a + (len - accel_d - decel_d) / v
    } else {
        // Triangle: the peak speed where the ramps meet.
        let vp = ((2.0 * a * len + v0 * v0 + v1 * v1) / 2.0).sqrt();
        ((vp - v0) + (vp - v1)) / a
    }
}

/// Total time of `blocks` in order, starting and ending at rest, s.
pub fn total_time_s(blocks: &[Block], deviation_mm: f64) -> f64 {
    let n = blocks.len();
    if n == 0 {
        return 0.0;
    }
    // Entry speed² limits: junction and both moves' own speeds.
    let mut entry2 = vec![0.0; n + 1];
    for i in 1..n {
        let (a, b) = (&blocks[i - 1], &blocks[i]);
        let vmax2 = a.speed_mm_s.min(b.speed_mm_s).powi(2);
        let acc = a.accel_mm_s2.min(b.accel_mm_s2);
        entry2[i] = junction_v2(a.dir, b.dir, acc, deviation_mm).min(vmax2);
    }
    // Backward: a move must be able to brake to the next entry speed.
    for i in (0..n).rev() {
        let b = &blocks[i];
        let reachable = entry2[i + 1] + 2.0 * b.accel_mm_s2 * b.length_mm;
        entry2[i] = entry2[i].min(reachable);
    }
    // Forward: and to accelerate from its entry speed.
    for i in 0..n {
        let b = &blocks[i];
        let reachable = entry2[i] + 2.0 * b.accel_mm_s2 * b.length_mm;
        entry2[i + 1] = entry2[i + 1].min(reachable);
    }
    blocks
        .iter()
        .enumerate()
        .map(|(i, b)| {
            block_time(
                b.length_mm,
                entry2[i].sqrt(),
                entry2[i + 1].sqrt(),
                b.speed_mm_s,
                b.accel_mm_s2,
            )
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn block(len: f64, dir: [f64; 3], v: f64) -> Block {
        Block {
            length_mm: len,
            dir,
            speed_mm_s: v,
            accel_mm_s2: 1000.0,
        }
    }

    #[test]
    fn a_lone_move_is_the_textbook_trapezoid() {
        // d ≥ v²/a: t = d/v + v/a.
        let t = total_time_s(&[block(100.0, [1.0, 0.0, 0.0], 50.0)], 0.013);
        assert!((t - (2.0 + 0.05)).abs() < 1e-12, "{t}");
        // d < v²/a: t = 2√(d/a).
        let t = total_time_s(&[block(1.0, [1.0, 0.0, 0.0], 50.0)], 0.013);
        assert!((t - 2.0 * (1.0f64 / 1000.0).sqrt()).abs() < 1e-12, "{t}");
    }

    #[test]
    fn collinear_moves_blend_and_reversals_stop() {
        let x = [1.0, 0.0, 0.0];
        let straight = total_time_s(&[block(50.0, x, 50.0), block(50.0, x, 50.0)], 0.013);
        assert!((straight - (2.0 + 0.05)).abs() < 1e-9, "{straight}");
        let back = total_time_s(
            &[block(50.0, x, 50.0), block(50.0, [-1.0, 0.0, 0.0], 50.0)],
            0.013,
        );
        assert!((back - 2.0 * (1.0 + 0.05)).abs() < 1e-9, "{back}");
        // A right angle: between the two, and never below length/speed.
        let y = [0.0, 1.0, 0.0];
        let corner = total_time_s(&[block(50.0, x, 50.0), block(50.0, y, 50.0)], 0.013);
        assert!(corner > straight && corner < back, "{corner}");
    }
}
