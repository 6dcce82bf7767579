//! Shell presets: the TOML files under `profiles/shells/`, embedded at build
//! time. A preset is an ordinary spec; `shellprint presets` lists them.

use crate::error::{Error, Result};
use crate::shell::spec::ShellSpec;
use std::path::Path;

include!(concat!(env!("OUT_DIR"), "/shell_presets.rs"));

/// Names of the shell presets, sorted.
pub fn shell_preset_names() -> Vec<&'static str> {
    SHELL_PRESETS.iter().map(|(n, _)| *n).collect()
}

/// The TOML text of a preset.
pub fn shell_preset_text(name: &str) -> Result<&'static str> {
    SHELL_PRESETS
        .iter()
        .find(|(n, _)| n.eq_ignore_ascii_case(name))
        .map(|(_, t)| *t)
        .ok_or_else(|| Error::UnknownPreset {
            name: name.to_string(),
        })
}

/// The parsed, validated spec of a preset.
pub fn shell_preset(name: &str) -> Result<ShellSpec> {
    let text = shell_preset_text(name)?;
    ShellSpec::from_toml_str(text, &format!("preset {name}"))
}

/// The spec named by a file or a preset (exactly one of them).
pub fn load_spec(file: Option<&Path>, preset: Option<&str>) -> Result<ShellSpec> {
    match (file, preset) {
        (Some(path), None) => ShellSpec::load(path),
        (None, Some(name)) => shell_preset(name),
        _ => Err(Error::spec(
            "arguments",
            "give a spec file or --preset NAME",
        )),
    }
}
