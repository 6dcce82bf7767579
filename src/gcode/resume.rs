//! Resuming a job after the board reset: the commands that bring a freshly
//! booted printer back to the state the job had before a given line.

use super::lint::Job;
use super::state::MachineState;

/// How far the nozzle is lifted before homing X/Y, mm.
pub const RESUME_LIFT_MM: f64 = 2.0;
/// Z moves of the preamble, mm/min.
pub const RESUME_Z_FEED_MM_MIN: f64 = 600.0;
/// X/Y travel of the preamble, mm/min.
pub const RESUME_TRAVEL_FEED_MM_MIN: f64 = 3000.0;

fn num(v: f64) -> String {
    let r = (v * 1e5).round() / 1e5;
    if r == 0.0 { "0".into() } else { format!("{r}") }
}

/// The state the job has built up before line `index`.
pub fn state_before(job: &Job, index: usize) -> MachineState {
    let mut s = MachineState::default();
    for l in &job.lines[..index.min(job.lines.len())] {
        s.apply(&l.cmd);
    }
    s
}

/// Commands that re-heat, re-home X/Y, restore Z, E, fan, modes and feedrate
/// so the job can continue at line `index`. The nozzle is assumed to have kept
/// its height over the reset (steppers hold or the lead screw does).
pub fn preamble(job: &Job, index: usize) -> Vec<String> {
    let s = state_before(job, index);
    let mut out = Vec::new();
    let (hot, bed) = (s.hotend_target_c, s.bed_target_c);
    if bed > 0.0 {
        out.push(format!("M140 S{}", num(bed)));
    }
    if hot > 0.0 {
        out.push(format!("M104 S{}", num(hot)));
    }
    if bed > 0.0 {
        out.push(format!("M190 S{}", num(bed)));
    }
    if hot > 0.0 {
        out.push(format!("M109 S{}", num(hot)));
    }
    let [x, y, z, e] = s.logical_mm;
    out.push(format!("G92 Z{}", num(z)));
    out.push("G91".into());
    out.push(format!(
        "G1 Z{} F{}",
        num(RESUME_LIFT_MM),
        num(RESUME_Z_FEED_MM_MIN)
    ));
    out.push("G90".into());
    out.push("G28 X Y".into());
    out.push(format!(
        "G1 X{} Y{} F{}",
        num(x),
        num(y),
        num(RESUME_TRAVEL_FEED_MM_MIN)
    ));
    out.push(format!("G1 Z{} F{}", num(z), num(RESUME_Z_FEED_MM_MIN)));
    out.push(if s.absolute_xyz { "G90" } else { "G91" }.into());
    out.push(if s.absolute_e { "M82" } else { "M83" }.into());
    out.push(format!("G92 E{}", num(e)));
    out.push(if s.fan > 0 {
        format!("M106 S{}", s.fan)
    } else {
        "M107".into()
    });
    out.push(format!("G1 F{}", num(s.feedrate_mm_min)));
    out
}

#[cfg(test)]
mod tests {
    use super::super::lint::{MachineLimits, lint};
    use super::*;

    #[test]
    fn preamble_restores_state() {
        let text = "M140 S60\nM104 S205\nG28\nM83\nG1 Z0.2 F600\nG1 X10 Y20 E1.5 F1800\nM106 S200\nG1 X11 E0.1\n";
        let r = lint(text, &MachineLimits::default());
        let p = preamble(&r.job, 7);
        assert_eq!(
            p,
            vec![
                "M140 S60",
                "M104 S205",
                "M190 S60",
                "M109 S205",
                "G92 Z0.2",
                "G91",
                "G1 Z2 F600",
                "G90",
                "G28 X Y",
                "G1 X10 Y20 F3000",
                "G1 Z0.2 F600",
                "G90",
                "M83",
                "G92 E1.5",
                "M106 S200",
                "G1 F1800",
            ]
        );
    }
}
