//! What a slice is asked to do: the profile's `[fdm]` settings (with the
//! command line's overrides applied and checked again), the bed, the
//! overhang limit, the build direction.

use crate::error::{Error, Result};
use crate::printer::{Fdm, InfillPattern, Process, Profile, SupportPolicy};
use glam::DVec3;

/// Settings a user may change for one slice without editing the profile.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Overrides {
    pub layer_height_mm: Option<f64>,
    pub perimeters: Option<u32>,
    pub infill_fraction: Option<f64>,
    pub infill_pattern: Option<InfillPattern>,
    pub supports: Option<SupportPolicy>,
}

/// Everything the slicer reads.
#[derive(Debug, Clone)]
pub struct SliceOptions {
    pub profile_name: String,
    pub fdm: Fdm,
    /// Printable area and height of the machine, mm.
    pub bed_mm: [f64; 3],
    /// The profile's build volume (where the part must fit), mm.
    pub build_volume_mm: [f64; 3],
    pub overhang_max_rad: Option<f64>,
    /// The model direction that points up on the bed.
    pub up: DVec3,
    /// What is sliced (a file or a preset), for the G-code header.
    pub label: String,
}

impl SliceOptions {
    /// Options from a profile; refuses profiles that cannot slice.
    pub fn new(
        profile: &Profile,
        overrides: &Overrides,
        label: impl Into<String>,
    ) -> Result<SliceOptions> {
        if profile.process != Process::Fdm {
            return Err(Error::spec(
                "profile",
                format!(
                    "{} is a {} profile; slicing to G-code needs an FDM profile with an [fdm] table (e.g. fdm-pla-0.4)",
                    profile.name,
                    profile.process.label()
                ),
            ));
        }
        let (Some(fdm), Some(machine)) = (&profile.fdm, &profile.machine) else {
            return Err(Error::spec(
                "profile",
                format!("{} has no [fdm] table: the slicer needs one", profile.name),
            ));
        };
        let mut fdm = fdm.clone();
        if let Some(h) = overrides.layer_height_mm {
            if !(h.is_finite() && h > 0.0) {
                return Err(Error::spec(
                    "--layer-height-mm",
                    format!("must be a positive number, got {h}"),
                ));
            }
            if h > fdm.nozzle_diameter_mm {
                return Err(Error::spec(
                    "--layer-height-mm",
                    format!(
                        "{h} mm is above the nozzle diameter ({} mm) of {}",
                        fdm.nozzle_diameter_mm, profile.name
                    ),
                ));
            }
            fdm.layer_height_mm = h;
            fdm.first_layer_height_mm =
                fdm.first_layer_height_mm.max(h.min(fdm.nozzle_diameter_mm));
        }
        if let Some(p) = overrides.perimeters {
            fdm.perimeters = p;
        }
        if let Some(f) = overrides.infill_fraction {
            if !(0.0..=1.0).contains(&f) {
                return Err(Error::spec(
                    "--infill",
                    format!("must lie in 0..=1, got {f}"),
                ));
            }
            fdm.infill_fraction = f;
        }
        if let Some(p) = overrides.infill_pattern {
            fdm.infill_pattern = p;
        }
        if let Some(s) = overrides.supports {
            fdm.supports = s;
        }
        fdm.validate_slicing()
            .map_err(|(field, m)| Error::spec(field, m))?;
        let bv = &profile.build_volume;
        Ok(SliceOptions {
            profile_name: profile.name.clone(),
            fdm,
            bed_mm: [machine.bed_x_mm, machine.bed_y_mm, machine.bed_z_mm],
            build_volume_mm: [bv.x_mm, bv.y_mm, bv.z_mm],
            overhang_max_rad: profile.overhang_max_rad(),
            up: DVec3::Z,
            label: label.into(),
        })
    }

    pub fn with_up(mut self, up: DVec3) -> SliceOptions {
        self.up = up.normalize_or(DVec3::Z);
        self
    }
}
