//! The fuzzers' seeds and every input a fuzzing run found to crash (kept
//! under `fuzz/regressions/<target>/` once fixed), replayed through the same
//! entry points the fuzz targets call: none may panic.

use std::path::Path;

fn replay(target: &str, run: impl Fn(&[u8])) -> usize {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz");
    let mut count = 0;
    for dir in ["seeds", "regressions"] {
        let Ok(entries) = std::fs::read_dir(root.join(dir).join(target)) else {
            continue;
        };
        for entry in entries {
            let path = entry.unwrap().path();
            let data = std::fs::read(&path).unwrap();
            let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| run(&data)));
            assert!(outcome.is_ok(), "{target}: {} panics", path.display());
            count += 1;
        }
    }
    count
}

#[test]
fn fuzz_seeds_and_regressions_replay_without_a_panic() {
    use shellprint::fuzzing as f;
    let counts = [
        replay("gcode_line", |d| {
            if let Ok(t) = std::str::from_utf8(d) {
                f::gcode_line(t)
            }
        }),
        replay("gcode_job", |d| f::gcode_job(&String::from_utf8_lossy(d))),
        replay("printer_reply", |d| {
            f::printer_reply(&String::from_utf8_lossy(d))
        }),
        replay("shell_spec", |d| {
            if let Ok(t) = std::str::from_utf8(d) {
                f::shell_spec(t)
            }
        }),
        replay("mesh_file", f::mesh_file),
    ];
    assert!(
        counts.iter().all(|&n| n > 0),
        "each target has inputs: {counts:?}"
    );
}
