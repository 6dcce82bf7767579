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

/// What a slicer needs for an FDM machine.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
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
    /// Steepest unsupported overhang, measured from the vertical; `None` for
    /// processes whose powder bed supports the part.
    #[serde(default)]
    pub overhang_max_deg: Option<f64>,
    pub build_volume: BuildVolume,
    #[serde(default)]
    pub machine: Option<Machine>,
    #[serde(default)]
    pub fdm: Option<Fdm>,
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

impl Profile {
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
            ] {
                if !(0.0..=1.0).contains(&v) {
                    return Err(bad(field, format!("must lie in 0..=1, got {v}")));
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
