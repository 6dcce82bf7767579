//! The sender against the mock firmware in simulated time: no I/O, no wall
//! clock, deterministic for a seed. A link of a given baud rate carries bytes
//! each way (8N1: baud / 10 bytes per second), as a serial line does.
//!
//! Used by the protocol's tests, the integration tests and the benchmarks:
//! [`run_job`] sends a linted job through every reset the firmware has,
//! resuming each time as the operator would with the printed command.

use super::protocol::{Origin, Outcome, Protocol, ProtocolOptions, Stats};
use crate::gcode::lint::Job;
use firmware_mocks::{Executed, Firmware, MockConfig};
use std::collections::VecDeque;

/// Simulated time step, s (a quarter of a byte time at 115 200 baud is 22 µs;
/// this step moves about 3 bytes, fine enough for round trips of milliseconds).
pub const STEP_S: f64 = 0.000_25;
/// A run gives up after this much simulated time, s.
pub const MAX_RUN_S: f64 = 100_000.0;
/// Resumes after a reset before [`run_job`] gives up.
pub const MAX_RESUMES: usize = 4;

/// A serial link and the firmware at its far end.
pub struct Sim {
    pub firmware: Firmware,
    bytes_per_s: Option<f64>,
    now_s: f64,
    to_printer: VecDeque<u8>,
    to_host: VecDeque<u8>,
    credit_out: f64,
    credit_in: f64,
    line: Vec<u8>,
    /// Print every line each way to stderr (for debugging a failing seed).
    pub trace: bool,
}

impl Sim {
    /// `baud: None` moves bytes at once.
    pub fn new(cfg: MockConfig, baud: Option<u32>) -> Sim {
        Sim {
            firmware: Firmware::new(cfg),
            bytes_per_s: baud.map(|b| f64::from(b) / 10.0),
            now_s: 0.0,
            to_printer: VecDeque::new(),
            to_host: VecDeque::new(),
            credit_out: 0.0,
            credit_in: 0.0,
            line: Vec::new(),
            trace: std::env::var_os("SHELLPRINT_SIM_TRACE").is_some(),
        }
    }

    pub fn now_s(&self) -> f64 {
        self.now_s
    }

    fn metered(q: &VecDeque<u8>, credit: &mut f64, bps: Option<f64>) -> usize {
        match bps {
            None => q.len(),
            Some(r) => {
                if q.is_empty() {
                    *credit = 0.0;
                    return 0;
                }
                *credit += r * STEP_S;
                let n = (*credit as usize).min(q.len());
                *credit -= n as f64;
                n
            }
        }
    }

    /// Opens the port anew: what was on the wire is gone.
    pub fn reconnect(&mut self) {
        self.to_printer.clear();
        self.to_host.clear();
        self.line.clear();
    }

    /// Runs `p` until it has an outcome (or `max_s` of simulated time pass);
    /// returns the longest time without a new job line confirmed, s.
    pub fn run(&mut self, p: &mut Protocol, max_s: f64) -> f64 {
        let start = self.now_s;
        let (mut confirmed, mut since, mut max_gap) = (0, 0.0, 0.0f64);
        // The protocol's clock starts at 0 when its port is opened.
        while p.outcome().is_none() && self.now_s - start < max_s {
            let t = self.now_s - start;
            let mut sent = false;
            while let Some(b) = p.poll_transmit(t) {
                if self.trace {
                    eprintln!("{t:10.4} > {}", String::from_utf8_lossy(&b).trim_end());
                }
                self.to_printer.extend(b);
                sent = true;
            }
            let n = Self::metered(&self.to_printer, &mut self.credit_out, self.bytes_per_s);
            for b in self.to_printer.drain(..n) {
                self.firmware.receive_byte(b);
            }
            self.firmware.advance(self.now_s);
            self.to_host.extend(self.firmware.take_output());
            let n = Self::metered(&self.to_host, &mut self.credit_in, self.bytes_per_s);
            let received = n > 0;
            for b in self.to_host.drain(..n).collect::<Vec<u8>>() {
                if b == b'\n' {
                    let l = String::from_utf8_lossy(&self.line).into_owned();
                    self.line.clear();
                    if self.trace {
                        eprintln!("{t:10.4} < {}", l.trim_end());
                    }
                    p.on_line(l.trim_end_matches('\r'), t);
                } else if self.line.len() < 1024 {
                    self.line.push(b);
                }
            }
            p.on_tick(t);
            let c = p.job_lines_confirmed();
            if c != confirmed {
                if confirmed > 0 {
                    max_gap = max_gap.max(t - since);
                }
                confirmed = c;
                since = t;
            }
            // Nothing on the wire and nothing to send: skip to the next event.
            let idle = !sent && !received && self.to_printer.is_empty() && self.to_host.is_empty();
            let mut next = self.now_s + STEP_S;
            if idle {
                let fw = self.firmware.next_event_s();
                let proto = p.next_deadline().map_or(f64::INFINITY, |d| d + start);
                let soonest = fw.min(proto).min(start + max_s);
                if soonest.is_finite() && soonest > next {
                    next = soonest;
                }
            }
            self.now_s = next;
        }
        max_gap
    }
}

/// One session of [`run_job`].
#[derive(Debug, Clone)]
pub struct Session {
    /// Job line index it started from.
    pub from: usize,
    pub outcome: Option<Outcome>,
    pub stats: Stats,
    pub start_s: f64,
    pub end_s: f64,
    /// Index into the firmware's record where this session's commands start.
    pub record_from: usize,
    /// The typical (median) round trip the sender measured, s.
    pub round_trip_s: Option<f64>,
    /// The longest simulated time without a new job line confirmed, s.
    pub max_gap_s: f64,
}

/// A job sent through every reset.
pub struct JobRun {
    pub sessions: Vec<Session>,
    pub firmware: Firmware,
}

impl JobRun {
    pub fn outcome(&self) -> Option<&Outcome> {
        self.sessions.last().and_then(|s| s.outcome.as_ref())
    }

    /// Simulated time from the first byte to the last session's end, s.
    pub fn elapsed_s(&self) -> f64 {
        self.sessions.last().map_or(0.0, |s| s.end_s)
            - self.sessions.first().map_or(0.0, |s| s.start_s)
    }

    /// The commands session `i` made the firmware take, as they reached it.
    pub fn record_of(&self, i: usize) -> &[Executed] {
        let rec = self.firmware.record();
        let from = self.sessions[i].record_from.min(rec.len());
        let to = self
            .sessions
            .get(i + 1)
            .map_or(rec.len(), |s| s.record_from.min(rec.len()));
        &rec[from..to]
    }
}

/// Sends `job` to a firmware configured by `cfg` over a link of `baud`;
/// after a reset, resumes from the index the sender names (with the resume
/// preamble), as the printed `--resume-from-line` command does.
pub fn run_job(job: &Job, cfg: MockConfig, opts: &ProtocolOptions, baud: Option<u32>) -> JobRun {
    let mut sim = Sim::new(cfg, baud);
    let mut sessions = Vec::new();
    let mut from = 0;
    for _ in 0..=MAX_RESUMES {
        let stream: Vec<(String, Origin)> = super::job_stream(job, from);
        let mut p = Protocol::new(stream, opts.clone());
        let start_s = sim.now_s();
        let record_from = sim.firmware.record().len();
        sim.reconnect();
        let max_gap_s = sim.run(&mut p, MAX_RUN_S);
        let outcome = p.outcome().cloned();
        sessions.push(Session {
            from,
            outcome: outcome.clone(),
            stats: *p.stats(),
            start_s,
            end_s: sim.now_s(),
            record_from,
            round_trip_s: p.round_trip_s(),
            max_gap_s,
        });
        match outcome {
            Some(Outcome::Reset { resume_index }) => from = resume_index,
            _ => break,
        }
    }
    JobRun {
        sessions,
        firmware: sim.firmware,
    }
}
