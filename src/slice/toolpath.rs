//! What the toolpath stages hand to the G-code writer: extrusions with a
//! role and a width, grouped by layer, in print order.

use super::poly::{Path, Point};

/// What an extrusion is, for speeds, `;TYPE:` comments and the preview.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Role {
    Skirt,
    /// The outermost perimeter (the visible surface).
    OuterWall,
    InnerWall,
    /// Solid infill of top and bottom layers.
    Skin,
    /// Sparse infill.
    Infill,
    Support,
}

impl Role {
    /// The `;TYPE:` label (Cura's names, which most G-code viewers know).
    pub fn label(self) -> &'static str {
        match self {
            Role::Skirt => "SKIRT",
            Role::OuterWall => "WALL-OUTER",
            Role::InnerWall => "WALL-INNER",
            Role::Skin => "SKIN",
            Role::Infill => "FILL",
            Role::Support => "SUPPORT",
        }
    }

    pub const ALL: [Role; 6] = [
        Role::Skirt,
        Role::OuterWall,
        Role::InnerWall,
        Role::Skin,
        Role::Infill,
        Role::Support,
    ];
}

/// One continuous extrusion. A closed one returns to its first point.
#[derive(Debug, Clone, PartialEq)]
pub struct Extrusion {
    pub role: Role,
    pub points: Path,
    pub closed: bool,
    pub width_mm: f64,
}

impl Extrusion {
    /// The point the nozzle arrives at first.
    pub fn start(&self) -> Point {
        self.points[0]
    }

    /// The point the nozzle leaves from.
    pub fn end(&self) -> Point {
        if self.closed {
            self.points[0]
        } else {
            self.points[self.points.len() - 1]
        }
    }

    /// Printed length, mm.
    pub fn length_mm(&self) -> f64 {
        let open = super::poly::path_length_mm(&self.points);
        if self.closed && self.points.len() > 1 {
            open + super::poly::dist_mm(self.points[self.points.len() - 1], self.points[0])
        } else {
            open
        }
    }
}

/// A layer's extrusions in the order they are printed.
#[derive(Debug, Clone, PartialEq)]
pub struct LayerPaths {
    pub index: usize,
    pub print_z_mm: f64,
    pub height_mm: f64,
    pub extrusions: Vec<Extrusion>,
}
