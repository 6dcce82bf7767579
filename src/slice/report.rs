//! What a slice produced: the ordered toolpaths, the typed commands and
//! the figures a user and the G-code header need.

use super::contours::MeshSliceStats;
use super::exact::ExactStats;
use super::perimeters::Shortfall;
use super::place::Placement;
use super::toolpath::{LayerPaths, Role};
use crate::gcode::command::Command;

/// Shortfalls listed in the report (all are counted).
pub const MAX_LISTED_SHORTFALLS: usize = 10;

/// An island that held fewer perimeters than asked, and where.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LayerShortfall {
    pub layer: usize,
    pub z_mm: f64,
    pub shortfall: Shortfall,
}

#[derive(Debug, Clone, PartialEq, Default)]
pub struct SliceReport {
    pub layers: usize,
    pub height_mm: f64,
    pub layer_height_mm: f64,
    pub first_layer_height_mm: f64,
    pub perimeters: u32,
    pub mesh: MeshSliceStats,
    /// Contour points put on the exact surface (a generated shell).
    pub exact: ExactStats,
    /// Islands with fewer perimeters than asked: count and the first few.
    pub shortfall_count: usize,
    pub shortfalls: Vec<LayerShortfall>,
    /// Material narrower than one line (left unprinted), mm² over all layers.
    pub uncovered_mm2: f64,
    /// Overhang past the profile's limit: area over all layers, mm², and the
    /// layers (first, last) where it is.
    pub overhang_mm2: f64,
    pub overhang_layers: Option<(usize, usize)>,
    pub support_layers: usize,
    pub supports_built: bool,
    /// Skirt loops dropped because they would leave the bed.
    pub skirt_loops_dropped: usize,
    pub purge_line: bool,
    pub stage_s: Vec<(&'static str, f64)>,
}

/// Totals of the G-code.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct GcodeStats {
    pub filament_mm: f64,
    pub filament_volume_mm3: f64,
    pub filament_weight_g: f64,
    pub time_s: f64,
    /// Length of every move over its feedrate: no machine is faster.
    pub time_lower_bound_s: f64,
    pub retractions: usize,
    pub moves: usize,
    /// Filament by role, mm.
    pub by_role: Vec<(Role, f64)>,
}

/// The sliced job.
#[derive(Debug, Clone)]
pub struct Sliced {
    pub layers: Vec<LayerPaths>,
    /// The whole job as typed commands, header excluded.
    pub commands: Vec<Command>,
    pub stats: GcodeStats,
    pub report: SliceReport,
    pub placement: Placement,
    /// The header comments (without `;`).
    pub header: Vec<String>,
}

impl SliceReport {
    /// A few lines for the terminal.
    pub fn summary(&self, stats: &GcodeStats) -> String {
        let mut s = format!(
            "{} layers of {} mm (first {} mm), {:.1} mm tall; filament {:.2} m ({:.1} cm³, {:.1} g); about {}\n",
            self.layers,
            self.layer_height_mm,
            self.first_layer_height_mm,
            self.height_mm,
            stats.filament_mm / 1000.0,
            stats.filament_volume_mm3 / 1000.0,
            stats.filament_weight_g,
            hms(stats.time_s)
        );
        if self.overhang_mm2 > 0.0 {
            let (a, b) = self.overhang_layers.unwrap_or((0, 0));
            s.push_str(&format!(
                "overhang past the limit: {:.0} mm² on layers {a}–{b}; {}\n",
                self.overhang_mm2,
                if self.supports_built {
                    format!("supports on {} layers", self.support_layers)
                } else {
                    "no supports (supports = off)".into()
                }
            ));
        }
        if self.shortfall_count > 0 {
            s.push_str(&format!(
                "{} island(s) hold fewer than {} perimeters (walls too thin), e.g.:\n",
                self.shortfall_count, self.perimeters
            ));
            for f in &self.shortfalls {
                s.push_str(&format!(
                    "  layer {} (z {:.2} mm): {} loop(s) at x {:.1} y {:.1} mm, {:.2} mm²\n",
                    f.layer,
                    f.z_mm,
                    f.shortfall.loops,
                    f.shortfall.at_mm[0],
                    f.shortfall.at_mm[1],
                    f.shortfall.area_mm2
                ));
            }
        }
        if self.uncovered_mm2 > 0.5 {
            s.push_str(&format!(
                "{:.1} mm² (summed over layers) narrower than one line is left unprinted\n",
                self.uncovered_mm2
            ));
        }
        let e = &self.exact;
        if e.exact_points > 0 {
            let all = e.exact_points + e.mesh_points;
            s.push_str(&format!(
                "contours on the exact surface: {} of {} cut points moved onto it, {} added (within {} µm of the true section)\n",
                e.exact_points,
                all,
                e.added_points,
                super::exact::CONTOUR_TOLERANCE_MM * 1e3
            ));
        }
        if self.mesh.open_chains_closed > 0 {
            s.push_str(&format!(
                "the mesh is not closed: {} cut loop(s) closed by a straight join\n",
                self.mesh.open_chains_closed
            ));
        }
        if self.skirt_loops_dropped > 0 {
            s.push_str(&format!(
                "{} skirt loop(s) left out: they would leave the bed\n",
                self.skirt_loops_dropped
            ));
        }
        s
    }
}

/// Seconds as h:mm:ss.
pub fn hms(s: f64) -> String {
    let s = s.max(0.0).round() as u64;
    format!("{}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60)
}
