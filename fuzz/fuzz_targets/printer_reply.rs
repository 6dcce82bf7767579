//! A line from the printer, classified.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    shellprint::fuzzing::printer_reply(&String::from_utf8_lossy(data));
});
