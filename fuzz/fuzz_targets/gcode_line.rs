//! One G-code line: parsed, and what parses prints back to a line that
//! parses to the same command.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        shellprint::fuzzing::gcode_line(text);
    }
});
