//! `shellprint presets`: lists what can be named with --preset / --profile.

use crate::outln;
use anyhow::Result;
use std::process::ExitCode;

pub fn run() -> Result<ExitCode> {
    outln!("Shell presets (shellprint generate --preset NAME):");
    for name in shellprint::shell::presets::shell_preset_names() {
        let description = shellprint::shell::presets::shell_preset(name)
            .ok()
            .and_then(|s| s.description)
            .unwrap_or_default();
        outln!("  {name:<22} {description}");
    }
    outln!(
        "\nPattern presets (shellprint pattern --preset NAME; [pattern] preset = \"NAME\" in a shell):"
    );
    for name in shellprint::pattern::preset_names() {
        let description = shellprint::pattern::preset_description(name).unwrap_or_default();
        outln!("  {name:<22} {description}");
    }
    outln!("\nPrinter profiles (shellprint check --profile NAME, or a path to your own TOML):");
    for name in shellprint::printer::names() {
        let description = shellprint::printer::load(name)
            .map(|p| format!("{} (minimum wall {} mm)", p.description, p.min_wall_mm))
            .unwrap_or_default();
        outln!("  {name:<22} {description}");
    }
    Ok(ExitCode::SUCCESS)
}
