//! Pattern presets: TOML files under `profiles/patterns/`, embedded so the
//! binary works from any folder.

use crate::error::{Error, Result};

macro_rules! presets {
    ($($name:literal),* $(,)?) => {
        const PRESETS: &[(&str, &str)] = &[
            $(($name, include_str!(concat!("../../profiles/patterns/", $name, ".toml")))),*
        ];
    };
}

presets!(
    "oliva-porphyria",
    "as-growth-lines",
    "ai-stripes",
    "ye-hexaplex",
    "three-component-p",
    "three-component-g",
    "three-component-o",
    "three-component-h",
    "bankivia-fasciata",
    "conus-striatus",
    "hastula-salleana",
    "lioconcha-castrense",
    "amoria-dampieria",
    "phalium-areola",
    "rule-30",
    "rule-90",
    "rule-110",
    "multi-state",
    "fbm-marble",
);

/// Names of all pattern presets, in a fixed order.
pub fn preset_names() -> Vec<&'static str> {
    PRESETS.iter().map(|(n, _)| *n).collect()
}

/// The raw TOML text of a preset (what `profiles/patterns/NAME.toml` holds).
pub fn preset_text(name: &str) -> Result<&'static str> {
    PRESETS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, t)| *t)
        .ok_or_else(|| Error::UnknownPreset { name: name.into() })
}

/// The preset's `[pattern]` table.
pub(crate) fn preset_table(name: &str) -> Result<toml::Table> {
    let text = preset_text(name)?;
    let file = format!("profiles/patterns/{name}.toml");
    let mut t: toml::Table = text.parse().map_err(|e: toml::de::Error| Error::Parse {
        file: file.clone(),
        message: e.to_string().replace('\n', " "),
    })?;
    match t.remove("pattern") {
        Some(toml::Value::Table(p)) => {
            if p.contains_key("preset") {
                return Err(Error::Parse {
                    file,
                    message: "a preset may not name another preset".into(),
                });
            }
            Ok(p)
        }
        _ => Err(Error::Parse {
            file,
            message: "missing [pattern] table".into(),
        }),
    }
}

/// The preset's one-line description, for listings.
pub fn preset_description(name: &str) -> Option<String> {
    let t = preset_table(name).ok()?;
    t.get("description")?.as_str().map(str::to_string)
}
