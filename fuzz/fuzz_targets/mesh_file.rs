//! Bytes as an STL file and as a 3MF file, read.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    shellprint::fuzzing::mesh_file(data);
});
