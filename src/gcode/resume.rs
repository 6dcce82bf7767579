//! Resuming a job after the board reset: the commands that bring a freshly
//! booted printer back to the state the job had before a given line.

use super::command::{Command, Heater, Move, Positioning};
use super::lint::Job;
use super::state::MachineState;

/// How far the nozzle is lifted before homing X/Y, mm.
pub const RESUME_LIFT_MM: f64 = 2.0;
/// Z moves of the preamble, mm/min.
pub const RESUME_Z_FEED_MM_MIN: f64 = 600.0;
/// X/Y travel of the preamble, mm/min.
pub const RESUME_TRAVEL_FEED_MM_MIN: f64 = 3000.0;

/// The state the job has built up before line `index`.
pub fn state_before(job: &Job, index: usize) -> MachineState {
    let mut s = MachineState::default();
    for l in &job.lines[..index.min(job.lines.len())] {
        s.apply(&l.cmd);
    }
    s
}

fn mode(absolute: bool) -> Positioning {
    if absolute {
        Positioning::Absolute
    } else {
        Positioning::Relative
    }
}

/// Commands that re-heat, re-home X/Y, restore Z, E, fan, modes and feedrate
/// so the job can continue at line `index`. The nozzle is assumed to have kept
/// its height over the reset (steppers hold or the lead screw does).
pub fn preamble(job: &Job, index: usize) -> Vec<Command> {
    let s = state_before(job, index);
    let mut out = Vec::new();
    let heat = |heater, target_c, wait| Command::SetTemperature {
        heater,
        target_c,
        wait,
    };
    let (hot, bed) = (s.hotend_target_c, s.bed_target_c);
    for wait in [false, true] {
        if bed > 0.0 {
            out.push(heat(Heater::Bed, bed, wait));
        }
        if hot > 0.0 {
            out.push(heat(Heater::Hotend, hot, wait));
        }
    }
    let [x, y, z, e] = s.logical_mm;
    let mv = |x, y, z, f| {
        Command::Move(Move {
            x,
            y,
            z,
            f: Some(f),
            ..Move::G1
        })
    };
    out.extend([
        Command::SetPosition {
            x: None,
            y: None,
            z: Some(z),
            e: None,
        },
        Command::Positioning(Positioning::Relative),
        mv(None, None, Some(RESUME_LIFT_MM), RESUME_Z_FEED_MM_MIN),
        Command::Positioning(Positioning::Absolute),
        Command::Home {
            x: true,
            y: true,
            z: false,
        },
        mv(Some(x), Some(y), None, RESUME_TRAVEL_FEED_MM_MIN),
        mv(None, None, Some(z), RESUME_Z_FEED_MM_MIN),
        Command::Positioning(mode(s.absolute_xyz)),
        Command::ExtrusionMode(mode(s.absolute_e)),
        Command::SetPosition {
            x: None,
            y: None,
            z: None,
            e: Some(e),
        },
        if s.fan > 0 {
            Command::Fan {
                index: 0,
                pwm: s.fan,
            }
        } else {
            Command::FanOff { index: 0 }
        },
        Command::Move(Move {
            f: Some(s.feedrate_mm_min),
            ..Move::G1
        }),
    ]);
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
        let p: Vec<String> = preamble(&r.job, 7).iter().map(|c| c.to_string()).collect();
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
