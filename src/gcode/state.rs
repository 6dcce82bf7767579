//! The modal machine state a G-code stream builds up (positioning modes,
//! position, temperatures, fan, feedrate), tracked line by line. Used by the
//! lint (moves outside the bed), the time estimate and resume.

use super::command::Command;

const AXES: [char; 4] = ['X', 'Y', 'Z', 'E'];

/// Marlin's feedrate before any `F` word, mm/min.
pub const DEFAULT_FEEDRATE_MM_MIN: f64 = 1500.0;

#[derive(Debug, Clone, PartialEq)]
pub struct MachineState {
    pub absolute_xyz: bool,
    pub absolute_e: bool,
    /// Logical position (what G-code coordinates mean), X Y Z E, mm.
    pub logical_mm: [f64; 4],
    /// Logical minus physical, set by G92.
    pub offset_mm: [f64; 4],
    pub feedrate_mm_min: f64,
    pub hotend_target_c: f64,
    pub bed_target_c: f64,
    /// Fan PWM 0..=255.
    pub fan: u8,
    pub homed: bool,
}

impl Default for MachineState {
    fn default() -> Self {
        MachineState {
            absolute_xyz: true,
            absolute_e: true,
            logical_mm: [0.0; 4],
            offset_mm: [0.0; 4],
            feedrate_mm_min: DEFAULT_FEEDRATE_MM_MIN,
            hotend_target_c: 0.0,
            bed_target_c: 0.0,
            fan: 0,
            homed: false,
        }
    }
}

/// What a line did to the state, for callers that care.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Effect {
    /// Physical X Y Z after a move, when the line moved.
    pub moved_to_mm: Option<[f64; 3]>,
    /// Estimated duration of the line, s.
    pub duration_s: f64,
}

impl MachineState {
    pub fn physical_mm(&self, axis: usize) -> f64 {
        self.logical_mm[axis] - self.offset_mm[axis]
    }

    /// Applies one command and returns what it did.
    pub fn apply(&mut self, l: &Command) -> Effect {
        let mut eff = Effect::default();
        let Some(c) = l.code() else { return eff };
        if l.is_move() {
            if let Some(f) = l.get('F')
                && f > 0.0
            {
                self.feedrate_mm_min = f;
            }
            let before = self.logical_mm;
            for (i, a) in AXES.iter().enumerate() {
                if let Some(v) = l.get(*a) {
                    let abs = if i == 3 {
                        self.absolute_e
                    } else {
                        self.absolute_xyz
                    };
                    self.logical_mm[i] = if abs { v } else { self.logical_mm[i] + v };
                }
            }
            let d: [f64; 4] = std::array::from_fn(|i| self.logical_mm[i] - before[i]);
            let xyz = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            let dist = if xyz > 0.0 { xyz } else { d[3].abs() };
            eff.duration_s = dist / (self.feedrate_mm_min / 60.0);
            if AXES[..3].iter().any(|a| l.has(*a)) {
                eff.moved_to_mm = Some([
                    self.physical_mm(0),
                    self.physical_mm(1),
                    self.physical_mm(2),
                ]);
            }
        } else if c.is('G', 4) {
            eff.duration_s = l.get('S').unwrap_or(0.0) + l.get('P').unwrap_or(0.0) / 1000.0;
        } else if c.is('G', 28) {
            let all = !AXES[..3].iter().any(|a| l.has(*a));
            for (i, a) in AXES[..3].iter().enumerate() {
                if all || l.has(*a) {
                    self.logical_mm[i] = 0.0;
                    self.offset_mm[i] = 0.0;
                }
            }
            self.homed = true;
        } else if c.is('G', 90) {
            self.absolute_xyz = true;
            self.absolute_e = true;
        } else if c.is('G', 91) {
            self.absolute_xyz = false;
            self.absolute_e = false;
        } else if c.is('M', 82) {
            self.absolute_e = true;
        } else if c.is('M', 83) {
            self.absolute_e = false;
        } else if c.is('G', 92) {
            let none = !AXES.iter().any(|a| l.has(*a));
            for (i, a) in AXES.iter().enumerate() {
                let v = if none { Some(0.0) } else { l.get(*a) };
                if let Some(v) = v {
                    let phys = self.physical_mm(i);
                    self.logical_mm[i] = v;
                    self.offset_mm[i] = v - phys;
                }
            }
        } else if c.is('M', 104) || c.is('M', 109) {
            if let Some(t) = l.get('S').or(l.get('R')) {
                self.hotend_target_c = t;
            }
        } else if c.is('M', 140) || c.is('M', 190) {
            if let Some(t) = l.get('S').or(l.get('R')) {
                self.bed_target_c = t;
            }
        } else if c.is('M', 106) {
            self.fan = l.get('S').unwrap_or(255.0).clamp(0.0, 255.0) as u8;
        } else if c.is('M', 107) {
            self.fan = 0;
        }
        eff
    }
}

#[cfg(test)]
mod tests {
    use super::super::command::parse;
    use super::*;

    fn run(lines: &[&str]) -> MachineState {
        let mut s = MachineState::default();
        for l in lines {
            s.apply(&parse(l).unwrap().unwrap());
        }
        s
    }

    #[test]
    fn modes_and_offsets() {
        let s = run(&[
            "G28",
            "G1 X10 Y20 Z0.2 F3000",
            "G91",
            "G1 X5 Z1",
            "G90",
            "M83",
            "G1 E2",
            "G1 E3",
        ]);
        assert_eq!(s.logical_mm, [15.0, 20.0, 1.2, 5.0]);
        assert!(!s.absolute_e && s.absolute_xyz);
        let s = run(&["G1 X10", "G92 X0", "G1 X5"]);
        assert_eq!(s.logical_mm[0], 5.0);
        assert_eq!(s.physical_mm(0), 15.0);
        let s = run(&["M104 S205", "M190 S60", "M106 S128", "G1 F600"]);
        assert_eq!(
            (s.hotend_target_c, s.bed_target_c, s.fan),
            (205.0, 60.0, 128)
        );
        assert_eq!(s.feedrate_mm_min, 600.0);
    }

    #[test]
    fn move_duration_from_feedrate() {
        let mut s = MachineState::default();
        let e = s.apply(&parse("G1 X30 Y40 F600").unwrap().unwrap());
        // 50 mm at 10 mm/s.
        assert!((e.duration_s - 5.0).abs() < 1e-12);
        assert_eq!(e.moved_to_mm, Some([30.0, 40.0, 0.0]));
    }
}
