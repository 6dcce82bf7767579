//! Printer profiles — process, build volume, machine limits, FDM settings:
//! one type the check, the G-code lint, the sender and the slicer share.
//! TOML files under `profiles/printers/`, embedded
//! in the binary so it works from any folder. `--profile` takes a built-in
//! name or a path to the user's own file.

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The built-in profiles, `(name, TOML text)`.
const BUILTIN: &[(&str, &str)] = &[
    (
        "sandstone-cjp",
        include_str!("../profiles/printers/sandstone-cjp.toml"),
    ),
    (
        "hp-mjf-color",
        include_str!("../profiles/printers/hp-mjf-color.toml"),
    ),
    (
        "fdm-pla-0.4",
        include_str!("../profiles/printers/fdm-pla-0.4.toml"),
    ),
    (
        "resin-msla",
        include_str!("../profiles/printers/resin-msla.toml"),
    ),
    (
        "fdm-pla-0.4-mmu",
        include_str!("../profiles/printers/fdm-pla-0.4-mmu.toml"),
    ),
];

/// Manufacturing process; decides which sections a profile must have.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Process {
    BinderJetting,
    PowderBedFusion,
    MaterialJetting,
    Resin,
    Fdm,
}

impl Process {
    pub fn label(self) -> &'static str {
        match self {
            Process::BinderJetting => "binder jetting",
            Process::PowderBedFusion => "powder bed fusion",
            Process::MaterialJetting => "material jetting",
            Process::Resin => "resin",
            Process::Fdm => "FDM",
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BuildVolume {
    pub x_mm: f64,
    pub y_mm: f64,
    pub z_mm: f64,
}

impl BuildVolume {
    pub fn as_array(&self) -> [f64; 3] {
        [self.x_mm, self.y_mm, self.z_mm]
    }
}

/// The printer limits the lint checks against: the `[machine]` table of a
/// printer profile (fields it leaves out keep the defaults; unknown ones are
/// refused), or built-in defaults.
#[derive(Debug, Clone, Copy, PartialEq, serde::Deserialize, serde::Serialize)]
#[serde(default, deny_unknown_fields)]
pub struct MachineLimits {
    pub max_hotend_c: f64,
    pub max_bed_c: f64,
    pub bed_x_mm: f64,
    pub bed_y_mm: f64,
    pub bed_z_mm: f64,
    pub baud: u32,
}

impl Default for MachineLimits {
    fn default() -> Self {
        // A generic 220 mm bed-slinger (Ender-3 class).
        MachineLimits {
            max_hotend_c: 260.0,
            max_bed_c: 110.0,
            bed_x_mm: 220.0,
            bed_y_mm: 220.0,
            bed_z_mm: 250.0,
            baud: 115_200,
        }
    }
}

#[derive(serde::Deserialize)]
struct ProfileFile {
    #[serde(default)]
    machine: Option<toml::Value>,
}

impl MachineLimits {
    /// Reads the `[machine]` table of a printer profile; other tables are ignored,
    /// missing fields keep their defaults.
    pub fn from_profile_toml(text: &str, file: &str) -> Result<MachineLimits> {
        let parse_err = |m: String| Error::Parse {
            file: file.to_string(),
            message: m,
        };
        let p: ProfileFile = toml::from_str(text).map_err(|e| parse_err(e.to_string()))?;
        let limits = match p.machine {
            Some(v) => v
                .try_into::<MachineLimits>()
                .map_err(|e| parse_err(format!("[machine]: {e}")))?,
            None => return Err(parse_err("no [machine] table".into())),
        };
        limits.validate()?;
        Ok(limits)
    }

    pub fn validate(&self) -> Result<()> {
        for (field, v) in [
            ("machine.max_hotend_c", self.max_hotend_c),
            ("machine.max_bed_c", self.max_bed_c),
            ("machine.bed_x_mm", self.bed_x_mm),
            ("machine.bed_y_mm", self.bed_y_mm),
            ("machine.bed_z_mm", self.bed_z_mm),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::spec(
                    field,
                    format!("must be a positive number, got {v}"),
                ));
            }
        }
        if self.baud == 0 {
            return Err(Error::spec("machine.baud", "must be positive"));
        }
        Ok(())
    }
}

/// The `[machine]` table, as profiles name it.
pub type Machine = MachineLimits;

/// What a slicer needs for an FDM machine. Fields after `fan_fraction` are
/// optional: a profile that leaves them out gets the defaults named on each.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fdm {
    pub nozzle_diameter_mm: f64,
    pub filament_diameter_mm: f64,
    pub layer_height_mm: f64,
    pub first_layer_height_mm: f64,
    pub extrusion_width_mm: f64,
    pub first_layer_extrusion_width_mm: f64,
    pub perimeters: u32,
    pub top_layers: u32,
    pub bottom_layers: u32,
    /// 0..=1.
    pub infill_fraction: f64,
    pub hotend_temp_c: f64,
    pub first_layer_hotend_temp_c: f64,
    pub bed_temp_c: f64,
    pub first_layer_bed_temp_c: f64,
    pub print_speed_mm_s: f64,
    pub perimeter_speed_mm_s: f64,
    pub first_layer_speed_mm_s: f64,
    pub travel_speed_mm_s: f64,
    pub retract_length_mm: f64,
    pub retract_speed_mm_s: f64,
    /// Part-cooling fan, 0..=1.
    pub fan_fraction: f64,
    /// M82 (`absolute`) or M83 (`relative`, default) extrusion.
    #[serde(default)]
    pub extrusion_mode: ExtrusionMode,
    /// Sparse infill pattern: `rectilinear` (default) or `gyroid`.
    #[serde(default)]
    pub infill_pattern: InfillPattern,
    /// What to do where the part overhangs past `overhang_max_deg`:
    /// `auto` (default) builds supports, `refuse` stops with the overhang
    /// report, `off` prints without.
    #[serde(default)]
    pub supports: SupportPolicy,
    /// Support lines this far apart, mm (default 2.0).
    #[serde(default = "defaults::support_spacing_mm")]
    pub support_spacing_mm: f64,
    /// Horizontal gap between support and part, mm (default 0.6).
    #[serde(default = "defaults::support_xy_gap_mm")]
    pub support_xy_gap_mm: f64,
    /// Layers left empty between support and the part above and below (default 1).
    #[serde(default = "defaults::support_z_gap_layers")]
    pub support_z_gap_layers: u32,
    /// Skirt loops around the first layer (default 1; 0 for none).
    #[serde(default = "defaults::skirt_loops")]
    pub skirt_loops: u32,
    /// Gap between the skirt and the part, mm (default 3.0).
    #[serde(default = "defaults::skirt_distance_mm")]
    pub skirt_distance_mm: f64,
    /// Brim width on the first layer, mm (default 0: none).
    #[serde(default)]
    pub brim_width_mm: f64,
    /// Where loops start: `aligned` (default: each loop starts nearest the
    /// previous layer's seam), `nearest` (nearest the nozzle) or `rear`.
    #[serde(default)]
    pub seam: SeamPosition,
    /// Travels longer than this retract, unless they stay over the layer's
    /// material, mm (default 1.5).
    #[serde(default = "defaults::retract_before_travel_mm")]
    pub retract_before_travel_mm: f64,
    /// Lift the nozzle this much on retracted travels, mm (default 0: no z-hop).
    #[serde(default)]
    pub z_hop_mm: f64,
    /// Layers printed with the fan off, from the first (default 1).
    #[serde(default = "defaults::fan_off_layers")]
    pub fan_off_layers: u32,
    /// Infill lines overlap the innermost perimeter by this share of a line (default 0.25).
    #[serde(default = "defaults::infill_overlap_fraction")]
    pub infill_overlap_fraction: f64,
    /// Print acceleration for the time estimate, mm/s² (default 1000).
    #[serde(default = "defaults::acceleration_mm_s2")]
    pub acceleration_mm_s2: f64,
    /// Travel acceleration for the time estimate, mm/s² (default 1250).
    #[serde(default = "defaults::travel_acceleration_mm_s2")]
    pub travel_acceleration_mm_s2: f64,
    /// Marlin's junction deviation, for the time estimate, mm (default 0.013).
    #[serde(default = "defaults::junction_deviation_mm")]
    pub junction_deviation_mm: f64,
    /// Filament density for the weight in the header, g/cm³ (default 1.24, PLA).
    #[serde(default = "defaults::filament_density_g_cm3")]
    pub filament_density_g_cm3: f64,
    /// Toolpaths deviate from the sliced contours by at most this, mm
    /// (default 0.0125, PrusaSlicer's G-code resolution).
    #[serde(default = "defaults::gcode_resolution_mm")]
    pub gcode_resolution_mm: f64,
    /// G-code before the print, one command a line; `{name}` is replaced by
    /// the [fdm] or [machine] number of that name (e.g.
    /// `{first_layer_bed_temp_c}`, `{bed_x_mm}`). Default: a generic Marlin start.
    #[serde(default = "defaults::start_gcode")]
    pub start_gcode: String,
    /// G-code after the print (after the slicer's retract, lift and park),
    /// with the same placeholders. Default: heaters, fan and motors off.
    #[serde(default = "defaults::end_gcode")]
    pub end_gcode: String,
}

/// M82 or M83.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ExtrusionMode {
    Absolute,
    #[default]
    Relative,
}

/// Sparse infill patterns.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum InfillPattern {
    #[default]
    Rectilinear,
    Gyroid,
}

/// What the slicer does with overhangs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SupportPolicy {
    #[default]
    Auto,
    Refuse,
    Off,
}

/// Where perimeter loops start.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SeamPosition {
    #[default]
    Aligned,
    Nearest,
    Rear,
}

/// Defaults of the optional `[fdm]` fields.
mod defaults {
    pub fn support_spacing_mm() -> f64 {
        2.0
    }
    pub fn support_xy_gap_mm() -> f64 {
        0.6
    }
    pub fn support_z_gap_layers() -> u32 {
        1
    }
    pub fn skirt_loops() -> u32 {
        1
    }
    pub fn skirt_distance_mm() -> f64 {
        3.0
    }
    pub fn retract_before_travel_mm() -> f64 {
        1.5
    }
    pub fn fan_off_layers() -> u32 {
        1
    }
    pub fn infill_overlap_fraction() -> f64 {
        0.25
    }
    pub fn acceleration_mm_s2() -> f64 {
        1000.0
    }
    pub fn travel_acceleration_mm_s2() -> f64 {
        1250.0
    }
    pub fn junction_deviation_mm() -> f64 {
        0.013
    }
    pub fn filament_density_g_cm3() -> f64 {
        1.24
    }
    pub fn gcode_resolution_mm() -> f64 {
        0.0125
    }
    pub fn start_gcode() -> String {
        "G90\nM140 S{first_layer_bed_temp_c}\nM104 S{first_layer_hotend_temp_c}\nG28\n\
         M190 S{first_layer_bed_temp_c}\nM109 S{first_layer_hotend_temp_c}\nG92 E0"
            .into()
    }
    pub fn end_gcode() -> String {
        "M104 S0\nM140 S0\nM107\nM84".into()
    }
}

/// Limits of the optional `[fdm]` fields, so that no profile can ask for
/// endless loops or unbounded work.
pub const MAX_PERIMETERS: u32 = 50;
pub const MAX_SOLID_LAYERS: u32 = 100;
pub const MAX_SKIRT_LOOPS: u32 = 20;
/// Longest start or end template, bytes.
pub const MAX_TEMPLATE_BYTES: usize = 16 * 1024;

impl Fdm {
    /// Ranges of the slicing fields; `Err((field, message))`.
    pub fn validate_slicing(&self) -> std::result::Result<(), (&'static str, String)> {
        let positive = |field: &'static str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err((field, format!("must be a positive number, got {v}")))
            }
        };
        let non_negative = |field: &'static str, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err((field, format!("must be zero or more, got {v}")))
            }
        };
        positive("fdm.support_spacing_mm", self.support_spacing_mm)?;
        positive("fdm.acceleration_mm_s2", self.acceleration_mm_s2)?;
        positive(
            "fdm.travel_acceleration_mm_s2",
            self.travel_acceleration_mm_s2,
        )?;
        positive("fdm.junction_deviation_mm", self.junction_deviation_mm)?;
        positive("fdm.filament_density_g_cm3", self.filament_density_g_cm3)?;
        positive("fdm.gcode_resolution_mm", self.gcode_resolution_mm)?;
        positive("fdm.retract_speed_mm_s", self.retract_speed_mm_s)?;
        for (field, v) in [
            ("fdm.support_xy_gap_mm", self.support_xy_gap_mm),
            ("fdm.skirt_distance_mm", self.skirt_distance_mm),
            ("fdm.brim_width_mm", self.brim_width_mm),
            (
                "fdm.retract_before_travel_mm",
                self.retract_before_travel_mm,
            ),
            ("fdm.z_hop_mm", self.z_hop_mm),
            ("fdm.retract_length_mm", self.retract_length_mm),
        ] {
            non_negative(field, v)?;
        }
        if self.first_layer_height_mm > self.nozzle_diameter_mm {
            return Err((
                "fdm.first_layer_height_mm",
                "must not exceed fdm.nozzle_diameter_mm".into(),
            ));
        }
        for (field, w) in [
            ("fdm.extrusion_width_mm", self.extrusion_width_mm),
            (
                "fdm.first_layer_extrusion_width_mm",
                self.first_layer_extrusion_width_mm,
            ),
        ] {
            // The bead is a stadium: it must be wider than it is high.
            if w < self.layer_height_mm.max(self.first_layer_height_mm) {
                return Err((field, "must be at least the layer height".into()));
            }
            if w > 3.0 * self.nozzle_diameter_mm {
                return Err((field, "must not exceed three nozzle diameters".into()));
            }
        }
        if self.gcode_resolution_mm > self.extrusion_width_mm {
            return Err((
                "fdm.gcode_resolution_mm",
                "must not exceed fdm.extrusion_width_mm".into(),
            ));
        }
        for (field, v, max) in [
            ("fdm.perimeters", self.perimeters, MAX_PERIMETERS),
            ("fdm.top_layers", self.top_layers, MAX_SOLID_LAYERS),
            ("fdm.bottom_layers", self.bottom_layers, MAX_SOLID_LAYERS),
            ("fdm.skirt_loops", self.skirt_loops, MAX_SKIRT_LOOPS),
            ("fdm.support_z_gap_layers", self.support_z_gap_layers, 10),
        ] {
            if v > max {
                return Err((field, format!("must be at most {max}, got {v}")));
            }
        }
        if self.perimeters == 0 {
            return Err(("fdm.perimeters", "must be at least 1".into()));
        }
        for (field, t) in [
            ("fdm.start_gcode", &self.start_gcode),
            ("fdm.end_gcode", &self.end_gcode),
        ] {
            if t.len() > MAX_TEMPLATE_BYTES {
                return Err((field, format!("longer than {MAX_TEMPLATE_BYTES} bytes")));
            }
        }
        Ok(())
    }
}

/// Which slicers' per-triangle paint a painted 3MF carries.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PaintSlicer {
    /// PrusaSlicer (`slic3rpe:mmu_segmentation`): valid 3MF.
    #[default]
    Prusa,
    /// Bambu Studio and OrcaSlicer (`paint_color`, outside the 3MF schema).
    Bambu,
    Both,
}

/// A multi-material FDM printer (several filaments, one nozzle or tool
/// changer): colour output is painted onto its filaments.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MultiMaterial {
    /// Filaments loaded (2..=16).
    pub filaments: u32,
    /// The slicer the painted 3MF is opened in.
    #[serde(default)]
    pub slicer: PaintSlicer,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Profile {
    pub name: String,
    #[serde(default)]
    pub description: String,
    pub process: Process,
    /// Thinnest wall the process prints reliably.
    pub min_wall_mm: f64,
    /// The layer the process prints, in mm (an FDM profile's is its
    /// `fdm.layer_height_mm`): the default chord tolerance of a shell made
    /// for it is a fraction of this ([`Profile::default_chord_tol_mm`]).
    #[serde(default)]
    pub layer_mm: Option<f64>,
    /// Steepest unsupported overhang, measured from the vertical; `None` for
    /// processes whose powder bed supports the part.
    #[serde(default)]
    pub overhang_max_deg: Option<f64>,
    pub build_volume: BuildVolume,
    #[serde(default)]
    pub machine: Option<Machine>,
    #[serde(default)]
    pub fdm: Option<Fdm>,
    #[serde(default)]
    pub multi_material: Option<MultiMaterial>,
}

/// Names of the built-in profiles, in a stable order.
pub fn names() -> Vec<&'static str> {
    BUILTIN.iter().map(|(n, _)| *n).collect()
}

/// The TOML text of a built-in profile.
pub fn builtin_text(name: &str) -> Result<&'static str> {
    BUILTIN
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, t)| *t)
        .ok_or_else(|| {
            Error::spec(
                "profile",
                format!(
                    "unknown profile `{name}`; built-in profiles: {} (or give a path to a .toml file)",
                    names().join(", ")
                ),
            )
        })
}

/// A built-in profile by name, or a profile file by path (anything that
/// ends in `.toml` or contains a path separator is taken as a path).
pub fn load(name_or_path: &str) -> Result<Profile> {
    if let Some((name, text)) = BUILTIN.iter().find(|(n, _)| *n == name_or_path) {
        return parse(text, &format!("profiles/printers/{name}.toml"));
    }
    let looks_like_path = name_or_path.ends_with(".toml")
        || name_or_path.contains('/')
        || name_or_path.contains(std::path::MAIN_SEPARATOR);
    if looks_like_path {
        let path = Path::new(name_or_path);
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        return parse(&text, name_or_path);
    }
    Err(Error::spec(
        "profile",
        format!(
            "unknown profile `{name_or_path}`; built-in profiles: {} (or give a path to a .toml file)",
            names().join(", ")
        ),
    ))
}

/// Parses and validates profile TOML; `file` names it in errors.
pub fn parse(text: &str, file: &str) -> Result<Profile> {
    let profile: Profile = toml::from_str(text).map_err(|e| Error::Parse {
        file: file.to_string(),
        message: e.to_string().trim_end().replace('\n', " "),
    })?;
    profile.validate(file)?;
    Ok(profile)
}

/// The default chord tolerance is the profile's layer over this: a printed
/// wall is a staircase of layers up to a layer away from the true surface
/// where it slopes, so facets a fifth of a layer deep are lost under it, and
/// finer ones only make the file bigger.
pub const LAYER_PER_CHORD_TOL: f64 = 5.0;
/// Bounds of the tolerance a profile's layer gives.
pub const PROFILE_CHORD_TOL_RANGE_MM: (f64, f64) = (0.002, 0.05);

impl Profile {
    /// The layer the process prints: `layer_mm`, or an FDM profile's layer
    /// height.
    pub fn layer_mm(&self) -> Option<f64> {
        self.layer_mm
            .or_else(|| self.fdm.as_ref().map(|f| f.layer_height_mm))
    }

    /// The chord tolerance a shell made for this profile gets unless the
    /// spec or the command line gives one: its layer over
    /// [`LAYER_PER_CHORD_TOL`], within [`PROFILE_CHORD_TOL_RANGE_MM`]; `None`
    /// without a layer.
    pub fn default_chord_tol_mm(&self) -> Option<f64> {
        let (lo, hi) = PROFILE_CHORD_TOL_RANGE_MM;
        self.layer_mm()
            .map(|layer| (layer / LAYER_PER_CHORD_TOL).clamp(lo, hi))
    }

    /// Overhang limit in radians from the vertical, if the process has one.
    pub fn overhang_max_rad(&self) -> Option<f64> {
        self.overhang_max_deg.map(f64::to_radians)
    }

    fn validate(&self, file: &str) -> Result<()> {
        let bad = |field: &str, message: String| Error::Parse {
            file: file.to_string(),
            message: format!("{field}: {message}"),
        };
        let positive = |field: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(bad(field, format!("must be a positive number, got {v}")))
            }
        };
        positive("min_wall_mm", self.min_wall_mm)?;
        if let Some(layer) = self.layer_mm {
            positive("layer_mm", layer)?;
        }
        if let Some(mm) = &self.multi_material
            && !(2..=16).contains(&mm.filaments)
        {
            return Err(bad(
                "multi_material.filaments",
                format!("must lie in 2..=16, got {}", mm.filaments),
            ));
        }
        positive("build_volume.x_mm", self.build_volume.x_mm)?;
        positive("build_volume.y_mm", self.build_volume.y_mm)?;
        positive("build_volume.z_mm", self.build_volume.z_mm)?;
        if let Some(a) = self.overhang_max_deg
            && !(a > 0.0 && a < 90.0)
        {
            return Err(bad(
                "overhang_max_deg",
                format!("must lie strictly between 0 and 90 degrees, got {a}"),
            ));
        }
        if self.process == Process::Fdm {
            let Some(m) = &self.machine else {
                return Err(bad(
                    "machine",
                    "an FDM profile needs a [machine] table (max_hotend_c, max_bed_c, bed_x_mm, bed_y_mm, bed_z_mm, baud)".into(),
                ));
            };
            m.validate().map_err(|e| Error::Parse {
                file: file.to_string(),
                message: e.to_string(),
            })?;
            let bv = &self.build_volume;
            if bv.x_mm > m.bed_x_mm || bv.y_mm > m.bed_y_mm || bv.z_mm > m.bed_z_mm {
                return Err(bad(
                    "build_volume",
                    "is larger than the machine's bed_x_mm/bed_y_mm/bed_z_mm".into(),
                ));
            }
            let Some(f) = &self.fdm else {
                return Err(bad(
                    "fdm",
                    "an FDM profile needs an [fdm] table (nozzle, layer height, temperatures, speeds)".into(),
                ));
            };
            for (field, v) in [
                ("fdm.nozzle_diameter_mm", f.nozzle_diameter_mm),
                ("fdm.filament_diameter_mm", f.filament_diameter_mm),
                ("fdm.layer_height_mm", f.layer_height_mm),
                ("fdm.first_layer_height_mm", f.first_layer_height_mm),
                ("fdm.extrusion_width_mm", f.extrusion_width_mm),
                (
                    "fdm.first_layer_extrusion_width_mm",
                    f.first_layer_extrusion_width_mm,
                ),
                ("fdm.hotend_temp_c", f.hotend_temp_c),
                ("fdm.first_layer_hotend_temp_c", f.first_layer_hotend_temp_c),
                ("fdm.print_speed_mm_s", f.print_speed_mm_s),
                ("fdm.perimeter_speed_mm_s", f.perimeter_speed_mm_s),
                ("fdm.first_layer_speed_mm_s", f.first_layer_speed_mm_s),
                ("fdm.travel_speed_mm_s", f.travel_speed_mm_s),
            ] {
                positive(field, v)?;
            }
            if f.layer_height_mm > f.nozzle_diameter_mm {
                return Err(bad(
                    "fdm.layer_height_mm",
                    "must not exceed fdm.nozzle_diameter_mm".into(),
                ));
            }
            for (field, v) in [
                ("fdm.hotend_temp_c", f.hotend_temp_c),
                ("fdm.first_layer_hotend_temp_c", f.first_layer_hotend_temp_c),
            ] {
                if v > m.max_hotend_c {
                    return Err(bad(
                        field,
                        format!("exceeds machine.max_hotend_c ({})", m.max_hotend_c),
                    ));
                }
            }
            for (field, v) in [
                ("fdm.bed_temp_c", f.bed_temp_c),
                ("fdm.first_layer_bed_temp_c", f.first_layer_bed_temp_c),
            ] {
                if !(0.0..=m.max_bed_c).contains(&v) {
                    return Err(bad(
                        field,
                        format!("must lie in 0..=machine.max_bed_c ({})", m.max_bed_c),
                    ));
                }
            }
            for (field, v) in [
                ("fdm.infill_fraction", f.infill_fraction),
                ("fdm.fan_fraction", f.fan_fraction),
                ("fdm.infill_overlap_fraction", f.infill_overlap_fraction),
            ] {
                if !(0.0..=1.0).contains(&v) {
                    return Err(bad(field, format!("must lie in 0..=1, got {v}")));
                }
            }
            f.validate_slicing().map_err(|(field, m)| bad(field, m))?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_builtin_profile_has_a_layer_and_a_bounded_tolerance_from_it() {
        for name in names() {
            let p = load(name).unwrap();
            let tol = p
                .default_chord_tol_mm()
                .unwrap_or_else(|| panic!("{name}: no layer"));
            assert!((0.002..=0.05).contains(&tol), "{name}: {tol}");
        }
        // A profile's own layer; an FDM profile's layer height otherwise.
        let text = |layer: &str| {
            format!(
                "name = \"x\"\nprocess = \"resin\"\nmin_wall_mm = 1\n{layer}[build_volume]\nx_mm = 1\ny_mm = 1\nz_mm = 1\n"
            )
        };
        let coarse = parse(&text("layer_mm = 1.0\n"), "x").unwrap();
        assert_eq!(coarse.default_chord_tol_mm(), Some(0.05));
        let fine = parse(&text("layer_mm = 0.001\n"), "x").unwrap();
        assert_eq!(fine.default_chord_tol_mm(), Some(0.002));
        let none = parse(&text(""), "x").unwrap();
        assert_eq!(none.default_chord_tol_mm(), None);
        assert_eq!(load("fdm-pla-0.4").unwrap().layer_mm(), Some(0.2));
    }

    #[test]
    fn every_builtin_profile_loads_with_its_own_name() {
        for name in names() {
            let p = load(name).unwrap();
            assert_eq!(p.name, name);
        }
        let s = load("sandstone-cjp").unwrap();
        assert_eq!(s.min_wall_mm, 3.0);
        assert_eq!(s.build_volume.as_array(), [254.0, 381.0, 203.0]);
        let f = load("fdm-pla-0.4").unwrap();
        assert_eq!(f.overhang_max_deg, Some(45.0));
        assert_eq!(f.machine.unwrap().baud, 115200);
    }

    #[test]
    fn unknown_field_is_named_with_the_file() {
        let text = include_str!("../profiles/printers/sandstone-cjp.toml")
            .replace("min_wall_mm = 3.0", "min_wall_mm = 3.0\nwall_colour = 1");
        let e = parse(&text, "my.toml").unwrap_err().to_string();
        assert!(e.starts_with("my.toml:"), "{e}");
        assert!(e.contains("wall_colour"), "{e}");
        let text = include_str!("../profiles/printers/fdm-pla-0.4.toml")
            .replace("baud = 115200", "baud = 115200\nport = \"/dev/ttyUSB0\"");
        let e = parse(&text, "fdm.toml").unwrap_err().to_string();
        assert!(e.contains("port"), "{e}");
    }

    #[test]
    fn fdm_without_machine_table_is_rejected() {
        let text = include_str!("../profiles/printers/fdm-pla-0.4.toml");
        let cut = text.find("[machine]").unwrap();
        let end = text.find("[fdm]").unwrap();
        let text = format!("{}{}", &text[..cut], &text[end..]);
        let e = parse(&text, "x.toml").unwrap_err().to_string();
        assert!(e.contains("[machine]"), "{e}");
    }

    #[test]
    fn unknown_name_lists_the_builtins() {
        let e = load("granite").unwrap_err();
        assert!(e.is_user_input());
        assert!(e.to_string().contains("sandstone-cjp"), "{e}");
    }
}
