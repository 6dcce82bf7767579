//! The sender against every dialect of the mock, in simulated time
//! ([`crate::send::sim`]): properties over seeds and dialects.
//!
//! The cases come from a fixed seed (`crate::proptest_seed`; set
//! `SHELLPRINT_PROPTEST_SEED` to explore others). To read a failing case,
//! run that one test with `SHELLPRINT_SIM_TRACE=1` (every line each way)
//! and `FIRMWARE_MOCK_TRACE=1` (every line the mock reads), `--nocapture`.

use crate::gcode::lint::{Job, MachineLimits, lint};
use crate::send::protocol::{Outcome, ProtocolOptions};
use crate::send::sim::{JobRun, run_job};
use firmware_mocks::{Dialect, Executed, FaultPlan, MockConfig};
use proptest::prelude::*;

/// The serial link of the simulations, baud.
pub const BAUD: u32 = 115_200;
/// Longest a fault may hold the job up in these runs (no injected silence,
/// moves far shorter than this), simulated s: well under the 10 s watchdog.
pub const MAX_STALL_S: f64 = 0.5;

/// Distinct short moves (a tenth of a millimetre at 1000 mm/s): the link, not
/// the planner, sets the pace.
pub fn moves(n: usize) -> String {
    (0..n)
        .map(|i| {
            format!(
                "G1 X{:.1} Y{} F60000\n",
                10.0 + (i % 1000) as f64 * 0.1,
                10 + (i / 1000) % 100
            )
        })
        .collect()
}

pub fn linted(text: &str) -> Job {
    let r = lint(text, &MachineLimits::default());
    assert!(r.problems.is_empty(), "{:?}", r.problems);
    r.job
}

/// Faults for `d`: 2% corrupted bytes each way, 1% dropped `ok`s, 20% of
/// requests duplicated. Corruption is not applied where no host can catch
/// it (Klipper checks nothing; RepRapFirmware, Smoothieware and OctoPrint's
/// simulator run a line whose `*` was hit, and RepRapFirmware's lost `rs`
/// leaves no trace):
/// see `FaultPlan::corrupt_framing`
/// and `FaultPlan::corrupt_requests`.
pub fn noise(d: Dialect) -> FaultPlan {
    FaultPlan {
        corrupt_in_rate: if d == Dialect::Klipper { 0.0 } else { 0.02 },
        corrupt_framing: !matches!(d, Dialect::RepRap | Dialect::HostSim | Dialect::Smoothie),
        corrupt_requests: d != Dialect::RepRap,
        corrupt_out_rate: 0.02,
        drop_ok_rate: 0.01,
        duplicate_resend_rate: 0.2,
        discard_rate: if d == Dialect::HostSim { 0.01 } else { 0.0 },
        ..FaultPlan::default()
    }
}

pub fn config(d: Dialect, faults: FaultPlan, seed: u64, advanced_ok: bool) -> MockConfig {
    MockConfig {
        dialect: d,
        advanced_ok,
        faults,
        seed,
        ..MockConfig::default()
    }
}

/// The numbered commands the firmware took from the job, in order, with the
/// simulator's own discards (counted lines it threw away) kept in place.
pub fn taken(rec: &[Executed]) -> Vec<&str> {
    rec.iter()
        .filter(|e| {
            e.n.is_some() && e.command.starts_with("G1 X") && e.command.ends_with(" F60000")
        })
        .map(|e| e.command.as_str())
        .collect()
}

/// Every job line exactly once and in order, in one session.
pub fn assert_exactly_once(run: &JobRun, job: &Job, what: &str) {
    assert_eq!(run.sessions.len(), 1, "{what}: {:?}", run.outcome());
    let got = taken(run.record_of(0));
    let want: Vec<String> = job.lines.iter().map(|l| l.text()).collect();
    if let Some(i) = got.iter().zip(&want).position(|(a, b)| a != b) {
        let lo = i.saturating_sub(3);
        panic!(
            "{what}: order differs at job line {i}: got {:?}, want {:?}",
            &got[lo..(i + 4).min(got.len())],
            &want[lo..(i + 4).min(want.len())]
        );
    }
    assert_eq!(
        got.len(),
        want.len(),
        "{what}: {} of {} lines",
        got.len(),
        want.len()
    );
}

fn dialect() -> impl Strategy<Value = Dialect> {
    proptest::sample::select(Dialect::ALL.to_vec())
}

proptest! {
    #![proptest_config(crate::proptest_seed::config(24))]

    /// Every line once and in order through noise, no stall beyond a short
    /// bounded wait, never the watchdog.
    #[test]
    fn noisy_link_every_dialect(d in dialect(), seed in any::<u64>(), adv in any::<bool>()) {
        let job = linted(&moves(1500));
        let run = run_job(&job, config(d, noise(d), seed, adv), &ProtocolOptions::default(), Some(BAUD));
        let what = format!("{} seed {seed} advanced_ok {adv}", d.name());
        prop_assert_eq!(run.outcome(), Some(&Outcome::Done), "{}", what);
        assert_exactly_once(&run, &job, &what);
        let s = &run.sessions[0];
        prop_assert_eq!(s.stats.timeouts, 0, "{}: {:?}", what, s.stats);
        prop_assert!(s.max_gap_s < MAX_STALL_S, "{}: stalled {} s", what, s.max_gap_s);
        prop_assert!(run.firmware.stats().injected() > 20, "{}: {:?}", what, run.firmware.stats());
    }

    /// A heat-up with noise: the long waits keep the link alive, the lines run once.
    #[test]
    fn heat_up_with_noise_every_dialect(d in dialect(), seed in any::<u64>()) {
        let mut text = "M140 S60\nM104 S205\nG28\nM190 S60\nM109 S205\nG92 E0\n".to_string();
        for i in 0..200 {
            text.push_str(&format!("G1 X{} Y{} E0.05 F3000\n", 20 + i % 50, 20 + i % 30));
        }
        let job = linted(&text);
        let faults = FaultPlan { corrupt_out_rate: 0.0, ..noise(d) };
        let run = run_job(&job, config(d, faults, seed, true), &ProtocolOptions::default(), Some(BAUD));
        let what = format!("{} seed {seed}", d.name());
        prop_assert_eq!(run.outcome(), Some(&Outcome::Done), "{}", what);
        let want: Vec<String> = job.lines.iter().map(|l| l.text()).collect();
        // In order, exactly once (the simulator's own discards in their place).
        let got: Vec<&str> = run.record_of(0).iter()
            .filter(|e| e.n.is_some() && !["M110 N0", "M115", "M155 S2", "M400"].contains(&e.command.as_str()))
            .map(|e| e.command.as_str())
            .collect();
        let want: Vec<&str> = want.iter().map(String::as_str).collect();
        let bad = got.iter().zip(&want).position(|(a, b)| a != b);
        prop_assert!(bad.is_none() && got.len() == want.len(), "{}: first difference at {:?} of {}/{}", what, bad, got.len(), want.len());
        // RepRapFirmware says nothing while it heats: the link watchdog pokes,
        // harmlessly; every other family keeps talking.
        if d != Dialect::RepRap {
            prop_assert_eq!(run.sessions[0].stats.timeouts, 0, "{}: {:?}", what, run.sessions[0].stats);
        }
    }
}

/// A board reset mid-job, on every dialect that says so (`start`): the job
/// resumes from the printed index; every line after it runs exactly once.
#[test]
fn reset_then_resume_every_dialect_with_a_banner() {
    for d in Dialect::ALL {
        if d.banner_less() {
            continue;
        }
        let job = linted(&moves(3000));
        let faults = FaultPlan {
            at_line: vec![(1500, firmware_mocks::Fault::Reset)],
            ..noise(d)
        };
        let run = run_job(
            &job,
            config(d, faults, 3, false),
            &ProtocolOptions::default(),
            Some(BAUD),
        );
        assert_eq!(run.outcome(), Some(&Outcome::Done), "{}", d.name());
        assert_eq!(run.sessions.len(), 2, "{}", d.name());
        let Some(Outcome::Reset { resume_index }) = run.sessions[0].outcome else {
            panic!("{}: {:?}", d.name(), run.sessions[0].outcome);
        };
        let first: Vec<&str> = taken(run.record_of(0));
        let second: Vec<&str> = taken(run.record_of(1));
        let want: Vec<String> = job.lines.iter().map(|l| l.text()).collect();
        // Nothing before the resume point was skipped in the first session…
        assert!(
            first.len() >= resume_index,
            "{}: {} < {resume_index}",
            d.name(),
            first.len()
        );
        for (a, b) in first.iter().zip(&want) {
            assert_eq!(a, b, "{}", d.name());
        }
        // …and the second ran the rest exactly once, in order (after the
        // preamble's own moves, which are not G1 X..Y..F60000 lines).
        let rest = second;
        let want_rest: Vec<&str> = want[resume_index..].iter().map(String::as_str).collect();
        let bad = rest.iter().zip(&want_rest).position(|(a, b)| a != b);
        assert!(
            bad.is_none() && rest.len() == want_rest.len(),
            "{}: resume at {resume_index}, first difference at {bad:?}, {} of {} lines; starts {:?}",
            d.name(),
            rest.len(),
            want_rest.len(),
            &rest[..3.min(rest.len())]
        );
    }
}
