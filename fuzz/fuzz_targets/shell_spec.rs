//! A shell spec (TOML): parsed and validated.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        shellprint::fuzzing::shell_spec(text);
    }
});
