//! The G-code writer: owns the machine state (position, E, feedrate, fan,
//! retraction) and turns ordered extrusions into typed commands, one method
//! per operation, as libslic3r's GCodeWriter does. It also feeds every move
//! to the time estimate. Text is made only when the commands are written.

use super::estimate::Block;
use super::poly::{self, Point};
use super::toolpath::{Extrusion, Role};
use super::travel::EdgeGrid;
use crate::gcode::command::{Command, Heater, Move, Positioning};
use crate::printer::ExtrusionMode;

/// The machine and line settings the writer needs.
#[derive(Debug, Clone)]
pub struct WriterSettings {
    pub mode: ExtrusionMode,
    pub filament_diameter_mm: f64,
    pub travel_speed_mm_s: f64,
    pub perimeter_speed_mm_s: f64,
    pub print_speed_mm_s: f64,
    pub first_layer_speed_mm_s: f64,
    pub retract_length_mm: f64,
    pub retract_speed_mm_s: f64,
    pub retract_before_travel_mm: f64,
    pub z_hop_mm: f64,
    pub fan_fraction: f64,
    pub fan_off_layers: u32,
    pub hotend_temp_c: f64,
    pub first_layer_hotend_temp_c: f64,
    pub bed_temp_c: f64,
    pub first_layer_bed_temp_c: f64,
    pub accel_mm_s2: f64,
    pub travel_accel_mm_s2: f64,
    pub bed_mm: [f64; 3],
}

/// Extruded area of a bead of width `w` and height `h`: a rectangle with
/// semicircular sides, h·(w − h(1 − π/4)), mm².
pub fn bead_area_mm2(w: f64, h: f64) -> f64 {
    h * (w - h * (1.0 - std::f64::consts::FRAC_PI_4))
}

/// Centre-to-centre distance of touching beads, mm.
pub fn line_spacing_mm(w: f64, h: f64) -> f64 {
    w - h * (1.0 - std::f64::consts::FRAC_PI_4)
}

pub struct Writer<'a> {
    s: &'a WriterSettings,
    pub commands: Vec<Command>,
    pub blocks: Vec<Block>,
    pos: [f64; 3],
    /// E as the firmware counts it (absolute mode) — reset by G92 E0.
    e_axis: f64,
    /// Filament pushed in total (net of retractions), mm.
    pub filament_mm: f64,
    feed_mm_min: Option<f64>,
    retracted: bool,
    hopped: bool,
    role: Option<Role>,
    pub retractions: usize,
    /// Extruded filament by role, mm.
    pub filament_by_role: [f64; 6],
}

impl<'a> Writer<'a> {
    pub fn new(s: &'a WriterSettings) -> Writer<'a> {
        Writer {
            s,
            commands: Vec::new(),
            blocks: Vec::new(),
            pos: [0.0; 3],
            e_axis: 0.0,
            filament_mm: 0.0,
            feed_mm_min: None,
            retracted: false,
            hopped: false,
            role: None,
            retractions: 0,
            filament_by_role: [0.0; 6],
        }
    }

    pub fn push(&mut self, c: Command) {
        self.commands.push(c);
    }

    pub fn comment(&mut self, text: impl Into<String>) {
        self.commands.push(Command::Comment(text.into()));
    }

    /// The extrusion mode command and an E reset; the state after G28.
    pub fn begin(&mut self) {
        let m = match self.s.mode {
            ExtrusionMode::Absolute => Positioning::Absolute,
            ExtrusionMode::Relative => Positioning::Relative,
        };
        self.push(Command::Positioning(Positioning::Absolute));
        self.push(Command::ExtrusionMode(m));
        self.push(Command::SetPosition {
            x: None,
            y: None,
            z: None,
            e: Some(0.0),
        });
        self.e_axis = 0.0;
        self.feed_mm_min = None;
    }

    /// Declares the position the start G-code left the nozzle at (after G28: 0, 0, 0).
    pub fn set_position(&mut self, p: [f64; 3]) {
        self.pos = p;
    }

    fn feed(&mut self, speed_mm_s: f64) -> Option<f64> {
        let f = (speed_mm_s * 60.0).round();
        if self.feed_mm_min == Some(f) {
            None
        } else {
            self.feed_mm_min = Some(f);
            Some(f)
        }
    }

    fn e_word(&mut self, de: f64) -> f64 {
        self.filament_mm += de;
        match self.s.mode {
            ExtrusionMode::Relative => de,
            ExtrusionMode::Absolute => {
                self.e_axis += de;
                self.e_axis
            }
        }
    }

    fn block(&mut self, to: [f64; 3], speed: f64, accel: f64, de: f64) {
        let d = [
            to[0] - self.pos[0],
            to[1] - self.pos[1],
            to[2] - self.pos[2],
        ];
        let len = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
        if len > 0.0 {
            self.blocks.push(Block {
                length_mm: len,
                dir: [d[0] / len, d[1] / len, d[2] / len],
                speed_mm_s: speed,
                accel_mm_s2: accel,
            });
        } else if de != 0.0 {
            self.blocks.push(Block {
                length_mm: de.abs(),
                dir: [0.0; 3],
                speed_mm_s: speed,
                accel_mm_s2: accel,
            });
        }
        self.pos = to;
    }

    pub fn retract(&mut self) {
        if self.retracted || self.s.retract_length_mm <= 0.0 {
            return;
        }
        self.filament_only(-self.s.retract_length_mm);
        self.retracted = true;
        self.retractions += 1;
    }

    /// Moves the filament alone by `length_mm` (negative: back) at the
    /// retraction speed, and times it.
    fn filament_only(&mut self, length_mm: f64) {
        let e = self.e_word(length_mm);
        let f = self.feed(self.s.retract_speed_mm_s);
        self.push(Command::Move(Move {
            e: Some(e),
            f,
            ..Move::G1
        }));
        self.block(
            self.pos,
            self.s.retract_speed_mm_s,
            self.s.accel_mm_s2,
            length_mm,
        );
    }

    fn unretract(&mut self) {
        if !self.retracted {
            return;
        }
        self.filament_only(self.s.retract_length_mm);
        self.retracted = false;
    }

    /// A plain move at travel speed (no retraction decision).
    pub fn move_to(&mut self, to: [f64; 3]) {
        let f = self.feed(self.s.travel_speed_mm_s);
        let m = Move {
            x: (to[0] != self.pos[0]).then_some(to[0]),
            y: (to[1] != self.pos[1]).then_some(to[1]),
            z: (to[2] != self.pos[2]).then_some(to[2]),
            f,
            ..Move::G0
        };
        if m.x.is_none() && m.y.is_none() && m.z.is_none() {
            return;
        }
        self.push(Command::Move(m));
        self.block(to, self.s.travel_speed_mm_s, self.s.travel_accel_mm_s2, 0.0);
    }

    /// Travels to `to` in the current layer: retracts (and lifts) when the
    /// travel is long and leaves the layer's material.
    pub fn travel(&mut self, to: [f64; 2], grid: &EdgeGrid) {
        let from = [self.pos[0], self.pos[1]];
        let len = (to[0] - from[0]).hypot(to[1] - from[1]);
        if len == 0.0 {
            return;
        }
        let retract = len > self.s.retract_before_travel_mm && grid.crosses(from, to);
        let z = self.pos[2];
        if retract {
            self.retract();
            if self.s.z_hop_mm > 0.0 {
                let hz = (z + self.s.z_hop_mm).min(self.s.bed_mm[2]);
                self.move_to([from[0], from[1], hz]);
                self.hopped = true;
            }
        }
        let tz = self.pos[2];
        self.move_to([to[0], to[1], tz]);
        if self.hopped {
            self.move_to([to[0], to[1], z]);
            self.hopped = false;
        }
    }

    /// Moves to layer height `z` (retracted) and writes the layer comment.
    pub fn layer_change(&mut self, index: usize, z: f64) {
        self.comment(format!("LAYER:{index}"));
        self.retract();
        let p = self.pos;
        self.move_to([p[0], p[1], z]);
        if index == 1 {
            if self.s.hotend_temp_c != self.s.first_layer_hotend_temp_c {
                self.push(Command::SetTemperature {
                    heater: Heater::Hotend,
                    target_c: self.s.hotend_temp_c,
                    wait: false,
                });
            }
            if self.s.bed_temp_c != self.s.first_layer_bed_temp_c {
                self.push(Command::SetTemperature {
                    heater: Heater::Bed,
                    target_c: self.s.bed_temp_c,
                    wait: false,
                });
            }
        }
        if index as u32 == self.s.fan_off_layers && self.s.fan_fraction > 0.0 {
            self.push(Command::fan_fraction(0, self.s.fan_fraction));
        }
    }

    /// Lifts by `lift_mm` (within the machine's height) and moves to `park`.
    pub fn lift_and_park(&mut self, lift_mm: f64, park: [f64; 2]) {
        let z = (self.pos[2] + lift_mm).min(self.s.bed_mm[2]);
        let p = self.pos;
        self.move_to([p[0], p[1], z]);
        self.move_to([park[0], park[1], z]);
    }

    /// Prints one extrusion at layer height `h`.
    pub fn extrude(&mut self, x: &Extrusion, h: f64, first_layer: bool, grid: &EdgeGrid) {
        if x.points.len() < 2 {
            return;
        }
        let start = poly::xy_mm(x.start());
        self.travel(start, grid);
        if self.role != Some(x.role) {
            self.comment(format!("TYPE:{}", x.role.label()));
            self.role = Some(x.role);
        }
        self.unretract();
        let speed = if first_layer {
            self.s.first_layer_speed_mm_s
        } else {
            match x.role {
                Role::OuterWall | Role::InnerWall | Role::Skirt => self.s.perimeter_speed_mm_s,
                _ => self.s.print_speed_mm_s,
            }
        };
        let filament_area = std::f64::consts::PI * 0.25 * self.s.filament_diameter_mm.powi(2);
        let e_per_mm = bead_area_mm2(x.width_mm, h) / filament_area;
        let tail: Vec<Point> = if x.closed {
            x.points[1..]
                .iter()
                .copied()
                .chain(std::iter::once(x.points[0]))
                .collect()
        } else {
            x.points[1..].to_vec()
        };
        let z = self.pos[2];
        let role_index = Role::ALL.iter().position(|r| *r == x.role).unwrap_or(0);
        for p in tail {
            let [px, py] = poly::xy_mm(p);
            let len = (px - self.pos[0]).hypot(py - self.pos[1]);
            if len == 0.0 {
                continue;
            }
            let de = len * e_per_mm;
            self.filament_by_role[role_index] += de;
            let e = self.e_word(de);
            let f = self.feed(speed);
            self.push(Command::Move(Move {
                x: Some(px),
                y: Some(py),
                e: Some(e),
                f,
                ..Move::G1
            }));
            self.block([px, py, z], speed, self.s.accel_mm_s2, de);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bead_area_matches_the_reference_figure() {
        // printing.md: w 0.45, h 0.2, d 1.75 → 0.0338 mm of filament per mm.
        let per_mm = bead_area_mm2(0.45, 0.2) / (std::f64::consts::PI * 1.75 * 1.75 / 4.0);
        assert!((per_mm - 0.0338).abs() < 5e-5, "{per_mm}");
    }
}
