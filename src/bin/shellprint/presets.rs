//! `shellprint presets`: lists what can be named with --preset / --profile.

use anyhow::Result;
use std::process::ExitCode;

pub fn run() -> Result<ExitCode> {
    println!("Shell presets (shellprint generate --preset NAME):");
    for name in shellprint::presets::shell_preset_names() {
        let description = shellprint::presets::shell_preset(name)
            .ok()
            .and_then(|s| s.description)
            .unwrap_or_default();
        println!("  {name:<22} {description}");
    }
    Ok(ExitCode::SUCCESS)
}
