//! Sending throughput against the mock printer over a pseudo-terminal.
//!
//! `cargo bench --bench send` prints, for one line in flight and for
//! ADVANCED_OK: lines per second with the mock answering instantly, and the
//! share of an emulated 115 200 baud link's capacity used.

use firmware_mocks::{LinkConfig, MockConfig, MockPrinter};
use shellprint::gcode::lint::MachineLimits;
use shellprint::send::{self, Control, Origin, Outcome, Protocol, ProtocolOptions};
use std::time::Instant;

/// Simulated seconds per wall second: moves finish at once.
const INSTANT: f64 = 1e9;

fn job(n: usize) -> Vec<(String, Origin)> {
    (0..n)
        .map(|i| {
            (
                format!(
                    "G1 X{}.{} Y{}.5 E0.0123 F3000",
                    20 + i % 100,
                    i % 10,
                    30 + i % 77
                ),
                Origin::Job(i),
            )
        })
        .collect()
}

/// Returns (lines per second, bytes the host sent, seconds).
fn run(lines: usize, advanced_ok: bool, baud: Option<u32>) -> (f64, u64, f64) {
    let mock = MockPrinter::start(
        MockConfig {
            advanced_ok,
            ..MockConfig::default()
        },
        LinkConfig {
            baud,
            time_scale: INSTANT,
            ..LinkConfig::default()
        },
    )
    .expect("pty");
    let path = mock.path().display().to_string();
    let port = send::open_port(&path, baud.unwrap_or(115_200)).expect("open");
    let opts = ProtocolOptions {
        temp_report_s: None,
        ..ProtocolOptions::default()
    };
    let mut p = Protocol::new(job(lines), opts);
    let t0 = Instant::now();
    let mut t_first = None;
    let mut bytes_at_first = 0;
    let outcome = send::run_session(
        port,
        &path,
        &mut p,
        &Control::default(),
        send::cancel_sequence(&MachineLimits::default()),
        &mut |p, _| {
            if t_first.is_none() && p.job_lines_confirmed() > 0 {
                t_first = Some(Instant::now());
                bytes_at_first = p.stats().bytes_sent;
            }
        },
    )
    .expect("session");
    assert_eq!(outcome, Outcome::Done);
    let dt = t0.elapsed().as_secs_f64();
    // Measure from the first confirmed job line so the handshake is not counted.
    let (t_start, b_start) = (t_first.unwrap_or(t0), bytes_at_first);
    let steady_s = t_start.elapsed().as_secs_f64();
    let bytes = p.stats().bytes_sent - b_start;
    let _ = dt;
    (lines as f64 / steady_s.max(1e-9), bytes, steady_s)
}

fn main() {
    let n_fast = 50_000;
    let n_baud = 3_000;
    println!(
        "machine: {} cores",
        std::thread::available_parallelism().map_or(0, |n| n.get())
    );
    for adv in [false, true] {
        let mode = if adv {
            "ADVANCED_OK (several in flight)"
        } else {
            "one line in flight"
        };
        let (lps, _, s) = run(n_fast, adv, None);
        println!("{mode:32} instant mock: {n_fast} lines in {s:.2} s = {lps:.0} lines/s");
        let (lps, bytes, s) = run(n_baud, adv, Some(115_200));
        let capacity = 115_200.0 / 10.0 * s;
        println!(
            "{mode:32} 115200 baud: {n_baud} lines in {s:.2} s = {lps:.0} lines/s, link use {:.1}% ({bytes} B of {capacity:.0} B)",
            100.0 * bytes as f64 / capacity
        );
    }
}
