//! A whole G-code file through the lint (the job the sender would stream).
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    shellprint::fuzzing::gcode_job(&String::from_utf8_lossy(data));
});
