//! Entry points for the fuzzers under `fuzz/` and for their regression
//! test (`tests/fuzz_regressions.rs`): each feeds arbitrary input to one
//! parser and panics only where a property that must hold does not. A
//! parser's `Err` is a good answer; a panic, a hang or a huge allocation is
//! a bug.

use crate::gcode::{MachineLimits, lint, parse};
use crate::pattern::PatternSpec;
use crate::send::protocol::{classify, parse_temps};
use crate::shell::spec::ShellSpec;

/// One G-code line. What parses prints back to a line that parses again.
pub fn gcode_line(text: &str) {
    if let Ok(Some(cmd)) = parse(text) {
        let printed = cmd.to_string();
        assert!(
            parse(&printed).is_ok(),
            "{text:?} parsed, but its printed form {printed:?} does not"
        );
    }
}

/// A whole G-code file through the lint, with the default machine.
pub fn gcode_job(text: &str) {
    let _ = lint(text, &MachineLimits::default());
}

/// One line from a printer.
pub fn printer_reply(text: &str) {
    let _ = classify(text);
    let _ = parse_temps(text);
}

/// The TOML parsers: a shell spec, a pattern spec, a printer profile (and
/// its `[machine]` table), all from the same text.
pub fn shell_spec(text: &str) {
    let _ = ShellSpec::from_toml_str(text, "fuzz");
    let _ = PatternSpec::from_toml_str(text, "fuzz");
    let _ = MachineLimits::from_profile_toml(text, "fuzz");
    let _ = crate::printer::parse(text, "fuzz");
}

/// Bytes as an STL file and as a 3MF file.
pub fn mesh_file(data: &[u8]) {
    let dir = std::env::temp_dir();
    for ext in ["stl", "3mf"] {
        let path = dir.join(format!("shellprint-fuzz-{}.{ext}", std::process::id()));
        if std::fs::write(&path, data).is_ok() {
            let _ = crate::mesh::io::load_mesh(&path);
            let _ = std::fs::remove_file(&path);
        }
    }
}
