//! The job's frame and its text: the profile's start and end templates
//! (placeholders filled, every line parsed into a typed command, so a bad
//! template is refused before anything is written), the purge line, the
//! header comments, and the final fixed-precision text, written atomically.

use super::options::SliceOptions;
use super::poly;
use super::report::{GcodeStats, SliceReport, Sliced, hms};
use super::toolpath::{Extrusion, LayerPaths, Role};
use super::travel::EdgeGrid;
use super::writer::Writer;
use crate::error::{Error, Result};
use crate::gcode::command::{self, Command, fixed};
use std::collections::BTreeMap;
use std::io::Write;
use std::path::Path;

/// How the estimated time in the header is computed.
pub const TIME_MODEL: &str = "trapezoidal moves at the profile's accelerations, junction speeds from \
Marlin's junction deviation, forward and backward planning; heating and homing not counted";
/// Purge line: this far in from the front and left edges of the bed, mm.
const PURGE_MARGIN_MM: f64 = 4.0;
/// Purge line length (at most; less on a small bed), mm.
const PURGE_LENGTH_MM: f64 = 60.0;
/// The first layer must leave this much of the front edge free for the purge line, mm.
const PURGE_CLEARANCE_MM: f64 = 8.0;
/// Lift at the end of the print, mm.
const END_LIFT_MM: f64 = 10.0;

/// The `{name}` values a template may use: every number of `[fdm]`, and
/// the bed size.
fn placeholders(opts: &SliceOptions) -> BTreeMap<String, String> {
    let mut m = BTreeMap::new();
    if let Ok(toml::Value::Table(t)) = toml::Value::try_from(&opts.fdm) {
        for (k, v) in t {
            let s = match v {
                toml::Value::Float(f) => fixed(f, 3),
                toml::Value::Integer(i) => i.to_string(),
                _ => continue,
            };
            m.insert(k, s);
        }
    }
    for (k, v) in ["bed_x_mm", "bed_y_mm", "bed_z_mm"].iter().zip(opts.bed_mm) {
        m.insert((*k).to_string(), fixed(v, 3));
    }
    m
}

/// A template as typed commands; `field` names it in errors.
pub fn expand_template(text: &str, field: &str, opts: &SliceOptions) -> Result<Vec<Command>> {
    let vars = placeholders(opts);
    let mut out = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let mut line = String::with_capacity(raw.len());
        let mut rest = raw;
        while let Some(open) = rest.find('{') {
            line.push_str(&rest[..open]);
            let close = rest[open..]
                .find('}')
                .ok_or_else(|| Error::spec(field, format!("line {}: `{{` without `}}`", i + 1)))?
                + open;
            let name = &rest[open + 1..close];
            let v = vars.get(name).ok_or_else(|| {
                Error::spec(
                    field,
                    format!("line {}: unknown placeholder {{{name}}} (use a number field of [fdm] or bed_x_mm/bed_y_mm/bed_z_mm)", i + 1),
                )
            })?;
            line.push_str(v);
            rest = &rest[close + 1..];
        }
        line.push_str(rest);
        match command::parse(&line) {
            Ok(Some(c)) => out.push(c),
            Ok(None) => {}
            Err(e) => return Err(Error::spec(field, format!("line {}: {e}", i + 1))),
        }
    }
    Ok(out)
}

/// The start template, then the writer's own mode and E reset.
pub fn start(w: &mut Writer<'_>, opts: &SliceOptions) -> Result<()> {
    for c in expand_template(&opts.fdm.start_gcode, "fdm.start_gcode", opts)? {
        w.push(c);
    }
    w.begin();
    w.set_position([0.0, 0.0, 0.0]);
    Ok(())
}

/// A purge line along the front of the bed when the first layer leaves room.
pub fn purge(w: &mut Writer<'_>, opts: &SliceOptions, layers: &[LayerPaths]) -> bool {
    let Some(first) = layers.first() else {
        return false;
    };
    let min_y = first
        .extrusions
        .iter()
        .flat_map(|x| x.points.iter())
        .map(|p| poly::mm(p.y))
        .fold(f64::INFINITY, f64::min);
    let length = PURGE_LENGTH_MM.min(opts.bed_mm[0] - 2.0 * PURGE_MARGIN_MM);
    if min_y < PURGE_CLEARANCE_MM || length <= 0.0 {
        return false;
    }
    let y = PURGE_MARGIN_MM;
    w.move_to([PURGE_MARGIN_MM, y, first.print_z_mm]);
    let line = Extrusion {
        role: Role::Skirt,
        points: vec![
            poly::pt(PURGE_MARGIN_MM, y),
            poly::pt(PURGE_MARGIN_MM + length, y),
        ],
        closed: false,
        width_mm: opts.fdm.first_layer_extrusion_width_mm,
    };
    w.extrude(&line, first.height_mm, true, &EdgeGrid::new(&Vec::new()));
    true
}

/// Retract, lift, park at the back left, then the end template.
pub fn end(w: &mut Writer<'_>, opts: &SliceOptions) -> Result<()> {
    w.comment("TYPE:END");
    w.retract();
    let cmds = expand_template(&opts.fdm.end_gcode, "fdm.end_gcode", opts)?;
    w.lift_and_park(END_LIFT_MM, [0.0, opts.bed_mm[1]]);
    for c in cmds {
        w.push(c);
    }
    Ok(())
}

/// Header lines (without `;`).
pub fn header(opts: &SliceOptions, r: &SliceReport, s: &GcodeStats) -> Vec<String> {
    let f = &opts.fdm;
    let pattern = match f.infill_pattern {
        crate::printer::InfillPattern::Rectilinear => "rectilinear",
        crate::printer::InfillPattern::Gyroid => "gyroid",
    };
    let supports = if r.supports_built {
        format!("built on {} layers", r.support_layers)
    } else if opts.overhang_max_rad.is_none() {
        "none (the profile has no overhang limit)".into()
    } else {
        "off".into()
    };
    vec![
        format!(
            " generated by shellprint {} from {}",
            env!("CARGO_PKG_VERSION"),
            opts.label
        ),
        format!(" profile = {}", opts.profile_name),
        format!(" layer_height_mm = {}", fixed(f.layer_height_mm, 3)),
        format!(
            " first_layer_height_mm = {}",
            fixed(f.first_layer_height_mm, 3)
        ),
        format!(" layers = {}", r.layers),
        format!(" height_mm = {}", fixed(r.height_mm, 3)),
        format!(" perimeters = {}", f.perimeters),
        format!(
            " infill = {}% {pattern}",
            fixed(100.0 * f.infill_fraction, 1)
        ),
        format!(" supports = {supports}"),
        format!(
            " extrusion = {} (M8{})",
            match f.extrusion_mode {
                crate::printer::ExtrusionMode::Relative => "relative",
                crate::printer::ExtrusionMode::Absolute => "absolute",
            },
            match f.extrusion_mode {
                crate::printer::ExtrusionMode::Relative => 3,
                crate::printer::ExtrusionMode::Absolute => 2,
            }
        ),
        format!(
            " filament_diameter_mm = {}",
            fixed(f.filament_diameter_mm, 3)
        ),
        format!(" filament_used_mm = {}", fixed(s.filament_mm, 1)),
        format!(
            " filament_used_cm3 = {}",
            fixed(s.filament_volume_mm3 / 1000.0, 2)
        ),
        format!(
            " filament_used_g = {} (at {} g/cm3)",
            fixed(s.filament_weight_g, 2),
            fixed(f.filament_density_g_cm3, 2)
        ),
        format!(
            " estimated_printing_time_s = {} ({})",
            s.time_s.round(),
            hms(s.time_s)
        ),
        format!(
            " estimated_time_model = {TIME_MODEL}: print {} mm/s2, travel {} mm/s2, junction deviation {} mm",
            fixed(f.acceleration_mm_s2, 0),
            fixed(f.travel_acceleration_mm_s2, 0),
            fixed(f.junction_deviation_mm, 3)
        ),
        format!(
            " time_lower_bound_s = {} (every move at its full feedrate)",
            s.time_lower_bound_s.round()
        ),
    ]
}

/// The G-code text of a job into `w`.
pub fn write_gcode_to(job: &Sliced, w: &mut dyn Write) -> std::io::Result<()> {
    for h in &job.header {
        writeln!(w, "{}", Command::Comment(h.clone()))?;
    }
    // Commands are formatted in chunks on the pool and written in order.
    let commands = &job.commands;
    crate::mesh::io::chunks::write_records(w, commands.len(), |range, buf| {
        for c in &commands[range] {
            // Writing to a Vec cannot fail.
            let _ = writeln!(buf, "{c}");
        }
    })
}

/// Writes the job to `path` atomically (temp file + rename).
pub fn write_gcode(job: &Sliced, path: &Path) -> Result<()> {
    crate::atomic::write_atomic(path, |w| write_gcode_to(job, w))
}
