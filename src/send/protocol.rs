//! The sender's protocol state machine, independent of any transport: feed it
//! received lines and clock ticks, take the bytes it wants to send.
//!
//! Rules, in short (see the module tests for each):
//! - Every numbered line is framed `N<n> <cmd>*<cs>`; the stream starts with a
//!   checksummed `M110 N0`, then `M115` (capabilities), then `M155` when the
//!   printer can auto-report temperatures, then the job.
//! - Each transmission is remembered in order until answered. A plain `ok`
//!   answers the oldest numbered one; `ok N<n> P<p> B<b>` (ADVANCED_OK) answers
//!   line `n` and everything before it; `ok T:` answers the oldest M105.
//! - `Resend: k` means "I have every line below k". It answers the oldest
//!   numbered transmission; it rewinds to `k` (go-back-N from the stream) unless
//!   a transmission of `k` is already on its way. A repeat within the same
//!   error block is a duplicate and is collapsed. A request for a line never
//!   sent, one that disagrees with the `Last Line:` of its error, or one older
//!   than the resend window is implausible and ignored (fatal when it persists).
//! - Watchdog: every received line resets the link timer; the awaited `ok` has
//!   a per-command allowance. Either expiring sends an unnumbered `M105` poke;
//!   its `ok T:` answer comes after everything sent before it, so it settles
//!   lost `ok`s. Only a link that stays silent through several pokes is dead.
//! - The printer's line-number check guarantees each line runs at most once;
//!   the sender guarantees at least once: the job is only done when its last
//!   line is confirmed, re-sending it if its `ok` was lost.

use crate::gcode::command::{Command, parse};
use crate::gcode::frame::frame;
use std::collections::VecDeque;

/// Timer settings, s. `scaled` divides them all, for a mock printer running
/// faster than real time.
#[derive(Debug, Clone, PartialEq)]
pub struct Timeouts {
    /// Silence on the link before a poke.
    pub link_s: f64,
    /// Allowance for an ordinary command's `ok`.
    pub ok_s: f64,
    /// G28.
    pub home_s: f64,
    /// G29 (probing).
    pub probe_s: f64,
    /// M109, M190, M191, M303 (heating).
    pub heat_s: f64,
    /// M400, G4 and other waits for the planner.
    pub drain_s: f64,
    /// Unanswered pokes before the printer is declared dead.
    pub max_pokes: u32,
    /// How often the connecting `M110` is repeated.
    pub connect_retry_s: f64,
    pub connect_attempts: u32,
    /// After opening the port, how long to wait for the `start` banner before
    /// the first M110 (a board reset by DTR is in its bootloader meanwhile, and
    /// bytes sent then are lost or, worse, read by the bootloader).
    pub boot_wait_s: f64,
}

impl Default for Timeouts {
    fn default() -> Self {
        Timeouts {
            link_s: 10.0,
            ok_s: 10.0,
            home_s: 180.0,
            probe_s: 600.0,
            heat_s: 1800.0,
            drain_s: 600.0,
            max_pokes: 5,
            connect_retry_s: 2.0,
            connect_attempts: 10,
            boot_wait_s: 2.0,
        }
    }
}

impl Timeouts {
    pub fn scaled(&self, factor: f64) -> Timeouts {
        let f = if factor > 0.0 { factor } else { 1.0 };
        Timeouts {
            link_s: self.link_s / f,
            ok_s: self.ok_s / f,
            home_s: self.home_s / f,
            probe_s: self.probe_s / f,
            heat_s: self.heat_s / f,
            drain_s: self.drain_s / f,
            max_pokes: self.max_pokes,
            // The board's boot after a DTR reset runs in real time.
            connect_retry_s: self.connect_retry_s,
            connect_attempts: self.connect_attempts,
            boot_wait_s: self.boot_wait_s,
        }
    }

    /// How long the `ok` for `cmd` may take.
    pub fn allowance_s(&self, cmd: Option<&Command>) -> f64 {
        let Some(c) = cmd else { return self.ok_s };
        let Some(code) = c.code() else {
            return self.ok_s;
        };
        let t = if code.is('G', 28) {
            self.home_s
        } else if code.letter == 'G' && code.number == 29 {
            self.probe_s
        } else if [109, 190, 191, 303].iter().any(|n| code.is('M', *n)) {
            self.heat_s
        } else if code.is('M', 400) || code.is('M', 600) {
            self.drain_s
        } else if code.is('G', 4) {
            self.drain_s + c.get('S').unwrap_or(0.0) + c.get('P').unwrap_or(0.0) / 1000.0
        } else {
            self.ok_s
        };
        t.max(self.ok_s)
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct ProtocolOptions {
    pub timeouts: Timeouts,
    /// The printer's serial receive buffer (128 on AVR boards).
    pub rx_buffer_bytes: usize,
    /// Keep several lines in flight when the printer reports ADVANCED_OK.
    pub use_advanced_ok: bool,
    /// Upper bound on numbered lines in flight with ADVANCED_OK.
    pub max_in_flight: usize,
    /// Whether the firmware sends `ok` after `Resend:` (Marlin 2 does, some
    /// firmwares do not); `None` learns it from the first resend requests.
    pub ok_after_resend: Option<bool>,
    /// Resend requests older than this many lines are refused.
    pub window_lines: usize,
    /// Auto-report interval asked with M155 when the printer can, s.
    pub temp_report_s: Option<u32>,
}

impl Default for ProtocolOptions {
    fn default() -> Self {
        ProtocolOptions {
            timeouts: Timeouts::default(),
            rx_buffer_bytes: 128,
            use_advanced_ok: true,
            max_in_flight: 32,
            ok_after_resend: None,
            window_lines: 1024,
            temp_report_s: Some(2),
        }
    }
}

/// Bytes kept free in the printer's receive buffer.
pub const RX_MARGIN_BYTES: usize = 8;
/// A resume point backs off this many moves: Marlin's planner
/// (BLOCK_BUFFER_SIZE 16) may hold acknowledged moves that never ran.
pub const PLANNER_BACKOFF_MOVES: usize = 16;
/// How long lines sent before a rewind may still be on their way to the
/// printer's receive buffer (wire time, not scaled), s.
pub const STALE_GRACE_S: f64 = 0.05;
/// How long a retransmission waits for the `ok` closing the error block when
/// the firmware has not yet shown whether it sends one (link latency, not
/// scaled), s. Two misses in a row teach that it does not.
pub const BLOCK_OK_WAIT_S: f64 = 0.02;
/// Events kept for the operator between two `take_events`.
pub const MAX_QUEUED_EVENTS: usize = 1000;
/// Implausible resend requests in a row before giving up.
pub const MAX_IMPLAUSIBLE_IN_A_ROW: u32 = 20;

/// Where a stream line came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Origin {
    Handshake,
    /// Index into the job's lines.
    Job(usize),
    /// Resume preamble or cancel sequence.
    Extra,
}

#[derive(Debug, Clone)]
struct StreamLine {
    text: String,
    origin: Origin,
    allowance_s: f64,
    is_m105: bool,
    is_move: bool,
}

#[derive(Debug, Clone)]
struct Tx {
    n: Option<usize>,
    /// Sent before a rewind past it (when): rejected or flushed by the printer.
    /// Kept to attribute its error reply, but no longer in flight; its bytes
    /// count against the receive buffer for `STALE_GRACE_S` more, in case they
    /// are still on the wire.
    stale: bool,
    stale_since_s: f64,
    poke: bool,
    is_m105: bool,
    bytes: usize,
    sent_s: f64,
    allowance_s: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    Connecting,
    Identifying,
    Streaming,
    Cancelling,
}

/// Temperatures as last reported, °C.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Temps {
    pub hotend_c: f64,
    pub hotend_target_c: f64,
    pub bed_c: f64,
    pub bed_target_c: f64,
}

/// Something the operator may want to see.
#[derive(Debug, Clone, PartialEq)]
pub enum Event {
    Temps(Temps),
    Busy(String),
    /// `echo:` and unrecognised lines.
    Message(String),
    /// A non-fatal `Error:` line.
    PrinterError(String),
    Connected {
        advanced_ok: bool,
        firmware: String,
    },
}

/// How a session ended.
#[derive(Debug, Clone, PartialEq)]
pub enum Outcome {
    Done,
    Cancelled,
    /// M112 was sent.
    EmergencyStop,
    /// The board reset mid-job; resume from this job line index.
    Reset {
        resume_index: usize,
    },
    /// The printer reported a fatal error (kill, halt, thermal runaway…).
    Fatal(String),
    /// The link went silent, or the printer stopped acknowledging.
    Dead(String),
    /// No answer to M110 on connect.
    NoPrinter,
}

#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Stats {
    /// First transmissions of numbered lines.
    pub lines_sent: u64,
    /// Retransmissions (go-back-N and end verification).
    pub lines_resent: u64,
    pub bytes_sent: u64,
    pub resend_requests: u64,
    pub resends_collapsed: u64,
    pub resends_implausible: u64,
    /// Watchdog expiries (each sent a poke).
    pub timeouts: u64,
    pub line_errors: u64,
    pub printer_errors: u64,
    pub lines_received: u64,
}

impl Stats {
    pub fn resend_ratio(&self) -> f64 {
        if self.lines_sent == 0 {
            0.0
        } else {
            self.lines_resent as f64 / self.lines_sent as f64
        }
    }
}

/// The sender's state machine.
#[derive(Debug)]
pub struct Protocol {
    opts: ProtocolOptions,
    stream: Vec<StreamLine>,
    pending_job: Vec<StreamLine>,
    next_n: usize,
    highest_sent: Option<usize>,
    confirmed_below: usize,
    inflight: VecDeque<Tx>,
    phase: Phase,
    advanced_ok: bool,
    capabilities: Vec<(String, bool)>,
    firmware: String,
    identified: bool,
    awaiting_block_ok: bool,
    /// With plain `ok`s, the retransmission waits this long for the `ok` that
    /// closes the error block, so the two are never confused.
    hold_resend_until_s: f64,
    ok_after_resend: Option<bool>,
    block_ok_misses: u32,
    last_was_resend: Option<usize>,
    error_last_line: Option<i64>,
    implausible_in_a_row: u32,
    last_rx_s: f64,
    last_ack_s: f64,
    last_poke_s: f64,
    silence_pokes: u32,
    ok_pokes: u32,
    pending_poke: bool,
    raw: VecDeque<Vec<u8>>,
    connect_sent_s: Option<f64>,
    connect_attempts: u32,
    heard_printer: bool,
    paused: bool,
    temps: Temps,
    events: Vec<Event>,
    outcome: Option<Outcome>,
    stats: Stats,
    job_len: usize,
}

fn stream_line(text: String, origin: Origin, t: &Timeouts) -> StreamLine {
    let parsed = parse(&text).ok().flatten();
    StreamLine {
        allowance_s: t.allowance_s(parsed.as_ref()),
        is_m105: parsed.as_ref().is_some_and(|c| c.is('M', 105)),
        is_move: parsed.as_ref().is_some_and(|c| c.is_move()),
        text,
        origin,
    }
}

/// Parses `T:20.0 /0.0 B:20.0 /0.0 …` out of a report line.
pub fn parse_temps(l: &str) -> Option<Temps> {
    let mut t = Temps::default();
    let mut any = false;
    let toks: Vec<&str> = l.split_whitespace().collect();
    for (i, tok) in toks.iter().enumerate() {
        let target = toks
            .get(i + 1)
            .and_then(|n| n.strip_prefix('/'))
            .and_then(|v| v.parse().ok())
            .unwrap_or(0.0);
        if let Some(v) = tok.strip_prefix("T:").and_then(|v| v.parse().ok()) {
            t.hotend_c = v;
            t.hotend_target_c = target;
            any = true;
        } else if let Some(v) = tok.strip_prefix("B:").and_then(|v| v.parse().ok()) {
            t.bed_c = v;
            t.bed_target_c = target;
            any = true;
        }
    }
    any.then_some(t)
}

/// `Resend: 12`, `Resend:12`, `rs 12`, `rs N12`.
pub fn parse_resend(l: &str) -> Option<Option<usize>> {
    let rest = l
        .strip_prefix("Resend:")
        .or_else(|| l.strip_prefix("rs "))?
        .trim();
    let rest = rest.strip_prefix('N').unwrap_or(rest);
    Some(rest.parse().ok())
}

fn word_u32(s: &str, letter: char) -> Option<u32> {
    s.split_whitespace()
        .find_map(|w| w.strip_prefix(letter).and_then(|v| v.parse().ok()))
}

const FATAL_PATTERNS: &[&str] = &[
    "kill() called",
    "Printer halted",
    "Printer stopped",
    "Thermal Runaway",
    "thermal runaway",
    "MAXTEMP",
    "MINTEMP",
    "Heating failed",
];

impl Protocol {
    /// A session that will send `job` (canonical command texts with their origin).
    pub fn new(job: Vec<(String, Origin)>, opts: ProtocolOptions) -> Protocol {
        let t = opts.timeouts.clone();
        let ok_after_resend = opts.ok_after_resend;
        let job_len = job
            .iter()
            .filter(|(_, o)| matches!(o, Origin::Job(_)))
            .count();
        let pending_job = job
            .into_iter()
            .map(|(text, origin)| stream_line(text, origin, &t))
            .collect();
        Protocol {
            stream: vec![stream_line("M110 N0".into(), Origin::Handshake, &t)],
            opts,
            pending_job,
            next_n: 0,
            highest_sent: None,
            confirmed_below: 0,
            inflight: VecDeque::new(),
            phase: Phase::Connecting,
            advanced_ok: false,
            capabilities: Vec::new(),
            firmware: String::new(),
            identified: false,
            awaiting_block_ok: false,
            hold_resend_until_s: f64::NEG_INFINITY,
            ok_after_resend,
            block_ok_misses: 0,
            last_was_resend: None,
            error_last_line: None,
            implausible_in_a_row: 0,
            last_rx_s: 0.0,
            last_ack_s: 0.0,
            last_poke_s: f64::NEG_INFINITY,
            silence_pokes: 0,
            ok_pokes: 0,
            pending_poke: false,
            raw: VecDeque::new(),
            connect_sent_s: None,
            connect_attempts: 0,
            heard_printer: false,
            paused: false,
            temps: Temps::default(),
            events: Vec::new(),
            outcome: None,
            stats: Stats::default(),
            job_len,
        }
    }

    pub fn outcome(&self) -> Option<&Outcome> {
        self.outcome.as_ref()
    }
    pub fn stats(&self) -> &Stats {
        &self.stats
    }
    pub fn phase(&self) -> Phase {
        self.phase
    }
    pub fn temps(&self) -> Temps {
        self.temps
    }
    pub fn advanced_ok(&self) -> bool {
        self.advanced_ok
    }
    pub fn capability(&self, name: &str) -> Option<bool> {
        self.capabilities
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| *v)
    }
    pub fn is_paused(&self) -> bool {
        self.paused
    }
    pub fn take_events(&mut self) -> Vec<Event> {
        std::mem::take(&mut self.events)
    }
    pub fn job_len(&self) -> usize {
        self.job_len
    }

    /// Job lines confirmed executed-or-queued by the printer.
    pub fn job_lines_confirmed(&self) -> usize {
        self.stream[..self.confirmed_below.min(self.stream.len())]
            .iter()
            .rev()
            .find_map(|l| match l.origin {
                Origin::Job(i) => Some(i + 1),
                _ => None,
            })
            .unwrap_or(0)
    }

    /// Index of the last job line sent, for the layer display.
    pub fn last_job_index_sent(&self) -> Option<usize> {
        let hi = self.highest_sent?;
        self.stream[..=hi]
            .iter()
            .rev()
            .find_map(|l| match l.origin {
                Origin::Job(i) => Some(i),
                _ => None,
            })
    }

    /// Numbered transmissions the printer may still act on.
    fn numbered_inflight(&self) -> impl Iterator<Item = &Tx> {
        self.inflight.iter().filter(|t| t.n.is_some() && !t.stale)
    }

    fn confirm_below(&mut self, k: usize, now: f64) {
        if k > self.confirmed_below {
            self.confirmed_below = k;
            self.last_ack_s = now;
            self.ok_pokes = 0;
            self.implausible_in_a_row = 0;
        }
    }

    /// Queues an event for the operator; the oldest go when nobody collects them.
    fn event(&mut self, e: Event) {
        if self.events.len() >= MAX_QUEUED_EVENTS {
            self.events.remove(0);
        }
        self.events.push(e);
    }

    fn pop_where(&mut self, now: f64, f: impl Fn(&Tx) -> bool) -> Option<Tx> {
        let i = self.inflight.iter().position(f)?;
        self.last_ack_s = now;
        self.inflight.remove(i)
    }

    // ----- receiving -------------------------------------------------------

    /// Handles one received line (without its newline).
    pub fn on_line(&mut self, raw: &str, now: f64) {
        self.last_rx_s = now;
        self.heard_printer = true;
        self.silence_pokes = 0;
        self.stats.lines_received += 1;
        if self.outcome.is_some() {
            return;
        }
        let l = raw.trim();
        if l.is_empty() {
            return;
        }
        let was_resend = self.last_was_resend.take();
        if l == "start" {
            self.on_start(now);
        } else if let Some(rest) = l.strip_prefix("ok") {
            self.on_ok(rest, now);
        } else if let Some(k) = parse_resend(l) {
            match k {
                Some(k) => self.on_resend(k, was_resend, now),
                None => self.implausible(now, format!("unreadable resend request `{l}`")),
            }
        } else if let Some(e) = l.strip_prefix("Error:") {
            self.on_error(e.trim());
        } else if let Some(b) = l.strip_prefix("echo:busy:") {
            self.event(Event::Busy(b.trim().to_string()));
        } else if let Some(t) = (l.starts_with("T:") || l.contains(" T:") || l.starts_with("B:"))
            .then(|| parse_temps(l))
            .flatten()
        {
            self.temps = t;
            self.event(Event::Temps(t));
        } else if let Some(f) = l.strip_prefix("FIRMWARE_NAME:") {
            self.identified = true;
            self.firmware = f.split(" SOURCE_CODE_URL").next().unwrap_or(f).to_string();
        } else if let Some(c) = l.strip_prefix("Cap:") {
            self.identified = true;
            if let Some((name, v)) = c.rsplit_once(':') {
                self.capabilities.push((name.to_string(), v.trim() == "1"));
            }
        } else if l == "wait" {
        } else {
            self.event(Event::Message(l.to_string()));
        }
    }

    fn on_start(&mut self, now: f64) {
        match self.phase {
            // A banner while connecting is the boot that opening the port
            // caused (or one left in a buffer): the M110 retry timer covers
            // an M110 lost during the boot.
            Phase::Connecting => {}
            Phase::Identifying => {
                // The board (re)booted while connecting: start over.
                self.stream.truncate(1);
                self.next_n = 0;
                self.highest_sent = None;
                self.confirmed_below = 0;
                self.inflight.clear();
                self.phase = Phase::Connecting;
                self.connect_sent_s = None;
                self.awaiting_block_ok = false;
                self.last_ack_s = now;
            }
            Phase::Streaming | Phase::Cancelling => {
                self.outcome = Some(Outcome::Reset {
                    resume_index: self.resume_index(),
                });
            }
        }
    }

    /// Job line index to resume from after a reset: the first unconfirmed job
    /// line, backed off by the moves the planner may have held.
    pub fn resume_index(&self) -> usize {
        // Lines queued but not yet answered may not have run.
        let unanswered = self.numbered_inflight().filter_map(|t| t.n).min();
        let upto = unanswered
            .map_or(self.confirmed_below, |u| u.min(self.confirmed_below))
            .min(self.stream.len());
        let mut first = self.stream[upto..]
            .iter()
            .find_map(|l| match l.origin {
                Origin::Job(i) => Some(i),
                _ => None,
            })
            .unwrap_or(self.job_len);
        let mut moves = 0;
        for l in self.stream[..upto].iter().rev() {
            if let Origin::Job(i) = l.origin {
                if moves >= PLANNER_BACKOFF_MOVES {
                    break;
                }
                first = i;
                if l.is_move {
                    moves += 1;
                }
            }
        }
        first
    }

    fn on_ok(&mut self, rest: &str, now: f64) {
        self.error_last_line = None;
        if rest.contains("T:") {
            if let Some(t) = parse_temps(rest) {
                self.temps = t;
                self.event(Event::Temps(t));
            }
            // Answer to the oldest M105: everything sent before it is done.
            if let Some(i) = self.inflight.iter().position(|t| t.is_m105) {
                let done: Vec<Tx> = self.inflight.drain(..=i).collect();
                self.last_ack_s = now;
                self.ok_pokes = 0;
                if let Some(n) = done.last().and_then(|t| t.n) {
                    self.confirm_below(n + 1, now);
                }
                if self.phase == Phase::Identifying && done.iter().any(|t| t.n == Some(1)) {
                    // M115 got no identifiable answer; carry on without capabilities.
                    self.confirm_below(2, now);
                }
                self.after_ack(now);
                return;
            }
        }
        let n = word_u32(rest, 'N').map(|v| v as usize);
        if self.phase == Phase::Connecting && n == Some(0) && word_u32(rest, 'B').is_some() {
            self.advanced_ok = true;
        }
        match n {
            Some(n) => {
                // ADVANCED_OK: line n and everything sent before it are in.
                let hit = self
                    .inflight
                    .iter()
                    .position(|t| t.n == Some(n) && !t.stale)
                    .or_else(|| self.inflight.iter().position(|t| t.n == Some(n)));
                if let Some(i) = hit {
                    let mut j = 0;
                    self.inflight.retain(|t| {
                        let keep = j > i || t.n.is_none();
                        j += 1;
                        keep
                    });
                    self.last_ack_s = now;
                }
                if n < self.stream.len() {
                    self.confirm_below(n + 1, now);
                }
                self.awaiting_block_ok = false;
            }
            None => {
                if self.awaiting_block_ok {
                    // The `ok` that closes an error block.
                    self.awaiting_block_ok = false;
                    self.hold_resend_until_s = f64::NEG_INFINITY;
                    if self.opts.ok_after_resend.is_none() {
                        self.ok_after_resend = Some(true);
                    }
                    self.block_ok_misses = 0;
                } else if self.phase == Phase::Identifying && !self.identified {
                    // A late `ok` for a repeated M110: M115's own comes after FIRMWARE_NAME.
                } else if self.advanced_ok {
                    // With ADVANCED_OK numbered lines are answered `ok N..`; `ok P.. B..`
                    // answers an unnumbered command (M108), a bare `ok` closes an error.
                    if rest.contains('P') {
                        self.pop_where(now, |t| t.n.is_none() && !t.poke && !t.is_m105);
                    }
                } else if let Some(t) = self.pop_where(now, |t| !t.is_m105)
                    && let Some(n) = t.n
                {
                    self.confirm_below(n + 1, now);
                }
            }
        }
        self.after_ack(now);
    }

    /// Phase changes once the handshake lines are confirmed.
    fn after_ack(&mut self, now: f64) {
        if self.phase == Phase::Connecting && self.confirmed_below >= 1 {
            self.phase = Phase::Identifying;
            let t = self.opts.timeouts.clone();
            self.stream
                .push(stream_line("M115".into(), Origin::Handshake, &t));
        } else if self.phase == Phase::Identifying && self.confirmed_below >= 2 {
            self.phase = Phase::Streaming;
            let t = self.opts.timeouts.clone();
            if let (Some(s), Some(true)) =
                (self.opts.temp_report_s, self.capability("AUTOREPORT_TEMP"))
            {
                self.stream
                    .push(stream_line(format!("M155 S{s}"), Origin::Handshake, &t));
            }
            let job = std::mem::take(&mut self.pending_job);
            self.stream.extend(job);
            self.event(Event::Connected {
                advanced_ok: self.advanced_ok,
                firmware: self.firmware.clone(),
            });
            self.last_ack_s = now;
        }
    }

    fn implausible(&mut self, _now: f64, why: String) {
        self.stats.resends_implausible += 1;
        self.implausible_in_a_row += 1;
        if self.implausible_in_a_row >= MAX_IMPLAUSIBLE_IN_A_ROW {
            self.outcome = Some(Outcome::Fatal(format!(
                "{} implausible resend requests in a row, the last: {why}",
                self.implausible_in_a_row
            )));
        }
    }

    fn on_resend(&mut self, k: usize, was_resend: Option<usize>, now: f64) {
        self.stats.resend_requests += 1;
        self.last_was_resend = Some(k);
        if was_resend == Some(k) {
            // The same request twice in one error block.
            self.stats.resends_collapsed += 1;
            return;
        }
        if self.ok_after_resend != Some(false) {
            self.awaiting_block_ok = true;
            if !self.advanced_ok {
                self.hold_resend_until_s = now + BLOCK_OK_WAIT_S;
            }
        }
        let last_line = self.error_last_line.take();
        let highest = self.highest_sent.map_or(0, |h| h + 1);
        let why = if k > highest {
            Some(format!("line {k} was never sent"))
        } else if last_line.is_some_and(|l| l + 1 != k as i64) {
            Some(format!(
                "Resend: {k} disagrees with Last Line: {}",
                last_line.unwrap_or(0)
            ))
        } else if k + self.opts.window_lines < highest {
            Some(format!(
                "line {k} is older than the {}-line window",
                self.opts.window_lines
            ))
        } else if k < self.confirmed_below && last_line.is_none() {
            Some(format!("line {k} was already acknowledged"))
        } else {
            None
        };
        if let Some(why) = why {
            self.implausible(now, why);
            return;
        }
        self.implausible_in_a_row = 0;
        // The printer is the authority on what it has (an `ok N` may have been garbled).
        self.confirmed_below = self.confirmed_below.min(k);
        self.confirm_below(k, now);
        // Lines below k were taken into the queue and get their own `ok` when they
        // run (an error is reported on reading, before queued lines finish). The
        // request answers the oldest transmission of a line the printer lacks.
        if let Some(i) = self
            .inflight
            .iter()
            .position(|t| t.n.is_some_and(|n| n >= k))
        {
            self.inflight.remove(i);
        }
        if self.numbered_inflight().any(|t| t.n == Some(k)) {
            // Already on its way: a stale request from a line sent before it.
            self.stats.resends_collapsed += 1;
            return;
        }
        // Everything still out from before the rewind was rejected or flushed.
        for t in self.inflight.iter_mut() {
            if t.n.is_some_and(|n| n >= k) && !t.stale {
                t.stale = true;
                t.stale_since_s = now;
            }
        }
        self.next_n = k;
        self.last_ack_s = now;
    }

    fn on_error(&mut self, e: &str) {
        if let Some(i) = e.find("Last Line:") {
            self.stats.line_errors += 1;
            self.error_last_line = e[i + "Last Line:".len()..].trim().parse().ok();
            return;
        }
        if FATAL_PATTERNS.iter().any(|p| e.contains(p)) {
            self.outcome = Some(Outcome::Fatal(e.to_string()));
            return;
        }
        self.stats.printer_errors += 1;
        self.event(Event::PrinterError(e.to_string()));
    }

    // ----- operator --------------------------------------------------------

    pub fn set_paused(&mut self, paused: bool) {
        self.paused = paused;
    }

    /// Stops feeding the job and sends `cancel` (heaters off, fan off, lift, park).
    pub fn cancel(&mut self, cancel: Vec<String>) {
        if self.outcome.is_some() || self.phase == Phase::Cancelling {
            return;
        }
        if self.phase != Phase::Streaming {
            self.outcome = Some(Outcome::Cancelled);
            return;
        }
        let heating = self
            .numbered_inflight()
            .any(|t| t.allowance_s >= self.opts.timeouts.heat_s);
        self.stream.truncate(self.next_n.max(self.confirmed_below));
        let t = self.opts.timeouts.clone();
        self.stream.extend(
            cancel
                .into_iter()
                .map(|c| stream_line(c, Origin::Extra, &t)),
        );
        self.phase = Phase::Cancelling;
        self.paused = false;
        if heating {
            // M108 breaks a heat-up wait (emergency parser); it is answered by `ok`.
            self.raw.push_back(b"M108\n".to_vec());
        }
    }

    /// Sends M112 at once, ahead of everything.
    pub fn emergency_stop(&mut self) {
        self.raw.push_front(b"M112\n".to_vec());
        self.outcome = Some(Outcome::EmergencyStop);
    }

    // ----- sending ---------------------------------------------------------

    fn credit_allows(&self, bytes: usize, now: f64) -> bool {
        let numbered: Vec<&Tx> = self.numbered_inflight().collect();
        let multi = self.advanced_ok
            && self.opts.use_advanced_ok
            && matches!(self.phase, Phase::Streaming | Phase::Cancelling);
        if !multi {
            return numbered.is_empty();
        }
        if numbered.len() >= self.opts.max_in_flight {
            return false;
        }
        // Lines reach the queue only as the firmware reads its receive buffer, and
        // a burst can arrive faster than that: count every unanswered byte as
        // sitting in the receive buffer.
        let waiting: usize = self
            .inflight
            .iter()
            .filter(|t| !t.stale || now < t.stale_since_s + STALE_GRACE_S)
            .map(|t| t.bytes)
            .sum();
        numbered.is_empty() || waiting + bytes + RX_MARGIN_BYTES <= self.opts.rx_buffer_bytes
    }

    /// The next bytes to write, if any may go now.
    pub fn poll_transmit(&mut self, now: f64) -> Option<Vec<u8>> {
        if let Some(r) = self.raw.pop_front() {
            if r.as_slice() == b"M108\n" {
                self.inflight.push_back(Tx {
                    n: None,
                    stale: false,
                    stale_since_s: 0.0,
                    poke: false,
                    is_m105: false,
                    bytes: r.len(),
                    sent_s: now,
                    allowance_s: self.opts.timeouts.ok_s,
                });
            }
            self.stats.bytes_sent += r.len() as u64;
            return Some(r);
        }
        if self.outcome.is_some() {
            return None;
        }
        if self.pending_poke {
            self.pending_poke = false;
            let b = b"M105\n".to_vec();
            self.inflight.push_back(Tx {
                n: None,
                stale: false,
                stale_since_s: 0.0,
                poke: true,
                is_m105: true,
                bytes: b.len(),
                sent_s: now,
                allowance_s: self.opts.timeouts.ok_s,
            });
            self.stats.bytes_sent += b.len() as u64;
            return Some(b);
        }
        if self.next_n >= self.stream.len() {
            let quiet = self.numbered_inflight().next().is_none();
            if quiet && self.confirmed_below >= self.stream.len() {
                if self.phase == Phase::Streaming && self.pending_job.is_empty() {
                    self.outcome = Some(Outcome::Done);
                } else if self.phase == Phase::Cancelling {
                    self.outcome = Some(Outcome::Cancelled);
                }
                return None;
            }
            if quiet {
                // The last line's `ok` was settled by a poke, not confirmed. A new
                // numbered M400 settles it: the printer asks for whatever it lacks,
                // and the M400's own `ok` confirms everything before it.
                let t = self.opts.timeouts.clone();
                self.stream
                    .push(stream_line("M400".into(), Origin::Extra, &t));
            } else {
                return None;
            }
        }
        if self.awaiting_block_ok && !self.advanced_ok {
            if now < self.hold_resend_until_s {
                return None;
            }
            if self.hold_resend_until_s.is_finite() {
                // No `ok` after the resend request.
                self.hold_resend_until_s = f64::NEG_INFINITY;
                self.awaiting_block_ok = false;
                self.block_ok_misses += 1;
                if self.opts.ok_after_resend.is_none() && self.block_ok_misses >= 2 {
                    self.ok_after_resend = Some(false);
                }
            }
        }
        let line = &self.stream[self.next_n];
        if self.paused && matches!(line.origin, Origin::Job(_)) {
            return None;
        }
        if self.phase == Phase::Connecting {
            if self.numbered_inflight().next().is_some() {
                return None;
            }
            if !self.heard_printer && now < self.opts.timeouts.boot_wait_s {
                return None;
            }
            self.connect_sent_s = Some(now);
            self.connect_attempts += 1;
        }
        let mut framed = frame(self.next_n as i64, &line.text).into_bytes();
        framed.push(b'\n');
        if !self.credit_allows(framed.len(), now) {
            return None;
        }
        let n = self.next_n;
        if self.numbered_inflight().next().is_none() {
            self.last_ack_s = now;
        }
        self.inflight.push_back(Tx {
            n: Some(n),
            stale: false,
            stale_since_s: 0.0,
            poke: false,
            is_m105: line.is_m105,
            bytes: framed.len(),
            sent_s: now,
            allowance_s: line.allowance_s,
        });
        if self.highest_sent.is_some_and(|h| n <= h) {
            self.stats.lines_resent += 1;
        } else {
            self.stats.lines_sent += 1;
            self.highest_sent = Some(n);
        }
        self.stats.bytes_sent += framed.len() as u64;
        self.next_n += 1;
        Some(framed)
    }

    // ----- timers ----------------------------------------------------------

    /// When `on_tick` next has something to do, s.
    pub fn next_deadline(&self) -> Option<f64> {
        if self.outcome.is_some() {
            return None;
        }
        let t = &self.opts.timeouts;
        if self.phase == Phase::Connecting {
            return Some(
                self.connect_sent_s
                    .map_or(t.boot_wait_s, |s| s + t.connect_retry_s),
            );
        }
        if self.awaiting_block_ok && self.hold_resend_until_s.is_finite() {
            return Some(self.hold_resend_until_s);
        }
        let front = self.numbered_inflight().next()?;
        let silence = self.last_rx_s.max(self.last_poke_s).max(front.sent_s) + t.link_s;
        if self.last_rx_s < self.last_poke_s {
            return Some(silence);
        }
        let ok = (self.last_ack_s.max(front.sent_s) + front.allowance_s)
            .max(self.last_poke_s + front.allowance_s);
        Some(silence.min(ok))
    }

    fn poke(&mut self, now: f64) {
        self.stats.timeouts += 1;
        self.pending_poke = true;
        self.last_poke_s = now;
    }

    /// Runs the watchdog.
    pub fn on_tick(&mut self, now: f64) {
        if self.outcome.is_some() {
            return;
        }
        let t = self.opts.timeouts.clone();
        if self.phase == Phase::Connecting {
            if let Some(s) = self.connect_sent_s
                && now >= s + t.connect_retry_s
            {
                if self.connect_attempts >= t.connect_attempts {
                    self.outcome = Some(Outcome::NoPrinter);
                    return;
                }
                // Boards that reset on open drop what arrives while booting.
                self.inflight.clear();
                self.next_n = 0;
                self.connect_sent_s = None;
                self.stats.timeouts += 1;
            }
            return;
        }
        let Some(front) = self.numbered_inflight().next().cloned() else {
            return;
        };
        let silent_since = self.last_rx_s.max(self.last_poke_s).max(front.sent_s);
        if now >= silent_since + t.link_s {
            self.silence_pokes += 1;
            if self.silence_pokes > t.max_pokes {
                self.outcome = Some(Outcome::Dead(format!(
                    "no answer for {:.0} s after {} pokes (M105)",
                    now - self.last_rx_s,
                    t.max_pokes
                )));
                return;
            }
            self.poke(now);
            return;
        }
        // The ok timer pokes again only if the printer said something since the
        // last poke: a silent printer is the link timer's business.
        let waiting_since = self.last_ack_s.max(front.sent_s);
        if now >= waiting_since + front.allowance_s
            && now >= self.last_poke_s + front.allowance_s
            && self.last_rx_s >= self.last_poke_s
        {
            self.ok_pokes += 1;
            if self.ok_pokes > t.max_pokes {
                self.outcome = Some(Outcome::Dead(format!(
                    "printer answers but has not acknowledged line {} for {:.0} s",
                    front.n.unwrap_or(0),
                    now - waiting_since
                )));
                return;
            }
            self.poke(now);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use firmware_mocks::{Fault, FaultPlan, Marlin, MockConfig};

    fn job(lines: &[&str]) -> Vec<(String, Origin)> {
        lines
            .iter()
            .enumerate()
            .map(|(i, l)| (l.to_string(), Origin::Job(i)))
            .collect()
    }

    fn tx(p: &mut Protocol, now: f64) -> String {
        let mut s = String::new();
        while let Some(b) = p.poll_transmit(now) {
            s.push_str(std::str::from_utf8(&b).unwrap());
        }
        s
    }

    fn connected(lines: &[&str], opts: ProtocolOptions) -> Protocol {
        let mut p = Protocol::new(job(lines), opts);
        // Nothing before the board has booted (or the boot wait is over).
        assert_eq!(tx(&mut p, 0.0), "");
        p.on_line("start", 0.0);
        assert_eq!(tx(&mut p, 0.0), "N0 M110 N0*125\n");
        p.on_line("ok", 0.0);
        assert_eq!(tx(&mut p, 0.0), format!("{}\n", frame(1, "M115")));
        p.on_line("FIRMWARE_NAME:Marlin 2.1.2.4 SOURCE_CODE_URL:x", 0.0);
        p.on_line("Cap:AUTOREPORT_TEMP:0", 0.0);
        p.on_line("ok", 0.0);
        assert_eq!(p.phase(), Phase::Streaming);
        p
    }

    #[test]
    fn handshake_then_one_line_in_flight() {
        let mut p = connected(&["G28", "G1 X1"], ProtocolOptions::default());
        assert_eq!(tx(&mut p, 0.0), "N2 G28*17\n");
        assert_eq!(tx(&mut p, 0.0), "");
        p.on_line("echo:busy: processing", 1.0);
        p.on_line("ok", 2.0);
        assert_eq!(tx(&mut p, 2.0), format!("{}\n", frame(3, "G1 X1")));
        p.on_line("ok", 2.0);
        assert_eq!(tx(&mut p, 2.0), "");
        assert_eq!(p.outcome(), Some(&Outcome::Done));
    }

    #[test]
    fn autoreport_asked_when_capable() {
        let mut p = Protocol::new(job(&["G28"]), ProtocolOptions::default());
        // No banner: the first M110 goes after the boot wait.
        assert_eq!(tx(&mut p, 1.9), "");
        assert_eq!(p.next_deadline(), Some(2.0));
        assert_eq!(tx(&mut p, 2.0), "N0 M110 N0*125\n");
        p.on_line("ok", 0.0);
        tx(&mut p, 0.0);
        p.on_line("Cap:AUTOREPORT_TEMP:1", 0.0);
        p.on_line("ok", 0.0);
        assert_eq!(tx(&mut p, 0.0), format!("{}\n", frame(2, "M155 S2")));
        assert_eq!(p.capability("AUTOREPORT_TEMP"), Some(true));
    }

    #[test]
    fn resend_goes_back_and_duplicates_collapse() {
        let mut p = connected(&["G1 X1", "G1 X2"], ProtocolOptions::default());
        let first = tx(&mut p, 0.0);
        p.on_line("Error:checksum mismatch, Last Line: 1", 0.1);
        p.on_line("Resend: 2", 0.1);
        p.on_line("Resend: 2", 0.1);
        p.on_line("ok", 0.1);
        assert_eq!(tx(&mut p, 0.1), first);
        assert_eq!(p.stats().resends_collapsed, 1);
        p.on_line("ok", 0.2);
        assert_eq!(tx(&mut p, 0.2), format!("{}\n", frame(3, "G1 X2")));
        assert_eq!(p.stats().lines_resent, 1);
    }

    #[test]
    fn retransmission_waits_for_the_block_ok_or_learns_there_is_none() {
        let mut p = connected(&["G1 X1", "G1 X2", "G1 X3"], ProtocolOptions::default());
        let first = tx(&mut p, 0.0);
        for round in 0..3 {
            let t = 1.0 + round as f64;
            p.on_line("Error:checksum mismatch, Last Line: 1", t);
            p.on_line("Resend: 2", t);
            if round < 2 {
                // Not yet known: hold the retransmission for the closing `ok`.
                assert_eq!(tx(&mut p, t), "");
                assert_eq!(p.next_deadline(), Some(t + BLOCK_OK_WAIT_S));
            }
            // None comes (this firmware sends none): sent after the wait.
            assert_eq!(tx(&mut p, t + BLOCK_OK_WAIT_S), first);
        }
        assert_eq!(p.ok_after_resend, Some(false));
        // Its own `ok` is then not swallowed.
        p.on_line("ok", 5.0);
        assert_eq!(tx(&mut p, 5.0), format!("{}\n", frame(3, "G1 X2")));
    }

    #[test]
    fn implausible_resends_are_ignored() {
        let mut p = connected(&["G1 X1", "G1 X2"], ProtocolOptions::default());
        tx(&mut p, 0.0);
        // Never sent.
        p.on_line("Resend: 9", 0.1);
        // Disagrees with its error line.
        p.on_line("Error:checksum mismatch, Last Line: 0", 0.1);
        p.on_line("Resend: 2", 0.1);
        assert_eq!(p.stats().resends_implausible, 2);
        assert_eq!(tx(&mut p, 0.1), "");
    }

    #[test]
    fn lost_ok_is_settled_by_a_poke() {
        let mut p = connected(&["G1 X1", "G1 X2"], ProtocolOptions::default());
        tx(&mut p, 0.0);
        p.on_tick(5.0);
        assert_eq!(tx(&mut p, 5.0), "");
        // Link silent for 10 s: poke.
        assert_eq!(p.next_deadline(), Some(10.0));
        p.on_tick(10.0);
        assert_eq!(tx(&mut p, 10.0), "M105\n");
        assert_eq!(p.stats().timeouts, 1);
        p.on_line("ok T:20.00 /0.00 B:20.00 /0.00 @:0 B@:0", 10.1);
        assert_eq!(p.temps().hotend_c, 20.0);
        assert_eq!(tx(&mut p, 10.1), format!("{}\n", frame(3, "G1 X2")));
        p.on_line("ok", 10.2);
        assert_eq!(tx(&mut p, 10.2), "");
        assert_eq!(p.outcome(), Some(&Outcome::Done));
    }

    #[test]
    fn last_line_is_confirmed_before_done() {
        for lost in [false, true] {
            let mut p = connected(&["G1 X1"], ProtocolOptions::default());
            let line = tx(&mut p, 0.0);
            p.on_tick(10.0);
            assert_eq!(tx(&mut p, 10.0), "M105\n");
            p.on_line("ok T:20.00 /0.00 B:20.00 /0.00 @:0 B@:0", 10.1);
            // Not confirmed: a numbered M400 settles it.
            let m400 = format!("{}\n", frame(3, "M400"));
            assert_eq!(tx(&mut p, 10.1), m400);
            if lost {
                // The printer never had line 2.
                p.on_line(
                    "Error:Line Number is not Last Line Number+1, Last Line: 1",
                    10.2,
                );
                p.on_line("Resend: 2", 10.2);
                p.on_line("ok", 10.2);
                assert_eq!(tx(&mut p, 10.2), line);
                p.on_line("ok", 10.3);
                assert_eq!(tx(&mut p, 10.3), m400);
            }
            p.on_line("ok", 10.4);
            assert_eq!(tx(&mut p, 10.4), "");
            assert_eq!(p.outcome(), Some(&Outcome::Done));
        }
    }

    #[test]
    fn long_commands_have_long_allowances() {
        let mut p = connected(&["M109 S205"], ProtocolOptions::default());
        tx(&mut p, 0.0);
        for i in 1..600 {
            p.on_line(" T:25.00 /205.00 B:20.00 /0.00 @:127 B@:0 W:?", i as f64);
            p.on_tick(i as f64 + 0.5);
        }
        assert_eq!(p.stats().timeouts, 0);
        assert_eq!(tx(&mut p, 600.0), "");
    }

    #[test]
    fn silence_pokes_then_dead() {
        let mut p = connected(&["G1 X1"], ProtocolOptions::default());
        tx(&mut p, 0.0);
        let mut t = 0.0;
        while p.outcome().is_none() && t < 1000.0 {
            t += 1.0;
            p.on_tick(t);
            tx(&mut p, t);
        }
        assert!(
            matches!(p.outcome(), Some(Outcome::Dead(_))),
            "{:?}",
            p.outcome()
        );
        assert_eq!(p.stats().timeouts, 5);
        assert_eq!(t, 60.0);
    }

    #[test]
    fn reset_and_fatal_errors_stop() {
        let lines: Vec<String> = (0..40).map(|i| format!("G1 X{i}")).collect();
        let refs: Vec<&str> = lines.iter().map(|s| s.as_str()).collect();
        let mut p = connected(&refs, ProtocolOptions::default());
        for _ in 0..30 {
            tx(&mut p, 0.0);
            p.on_line("ok", 0.0);
        }
        p.on_line("start", 1.0);
        // 30 job lines confirmed; back off 16 moves.
        assert_eq!(p.outcome(), Some(&Outcome::Reset { resume_index: 14 }));
        let mut p = connected(&refs, ProtocolOptions::default());
        tx(&mut p, 0.0);
        p.on_line("Error:Thermal Runaway, system stopped! Heater_ID: 0", 1.0);
        assert!(matches!(p.outcome(), Some(Outcome::Fatal(m)) if m.contains("Thermal Runaway")));
    }

    #[test]
    fn advanced_ok_fills_the_receive_buffer() {
        let lines: Vec<String> = (0..40).map(|i| format!("G1 X{i} Y{i}")).collect();
        let refs: Vec<&str> = lines.iter().map(|s| s.as_str()).collect();
        let mut p = Protocol::new(job(&refs), ProtocolOptions::default());
        p.on_line("start", 0.0);
        tx(&mut p, 0.0);
        p.on_line("ok N0 P15 B3", 0.0);
        assert!(p.advanced_ok());
        tx(&mut p, 0.0);
        p.on_line("ok N1 P15 B3", 0.0);
        let burst = tx(&mut p, 0.0);
        let n = burst.lines().count();
        // As many lines as fit in 128 - 8 bytes of the receive buffer.
        let next = frame(2 + n as i64, &lines[n]).len() + 1;
        assert!(
            burst.len() <= 120 && burst.len() + next > 120,
            "{n} lines, {} bytes",
            burst.len()
        );
        assert_eq!(burst.lines().next().unwrap(), frame(2, "G1 X0 Y0"));
        // Three answered at once: their room is used again.
        p.on_line("ok N4 P12 B0", 0.1);
        let more = tx(&mut p, 0.1);
        let m = more.lines().count();
        let in_flight: usize =
            burst.lines().skip(3).map(|l| l.len() + 1).sum::<usize>() + more.len();
        let next = frame(2 + (n + m) as i64, &lines[n + m]).len() + 1;
        assert!(
            m >= 1 && in_flight <= 120 && in_flight + next > 120,
            "{m} lines, {in_flight} bytes"
        );
    }

    /// Runs the protocol against the mock firmware in simulated time, no I/O.
    fn simulate(job_lines: usize, cfg: MockConfig, opts: ProtocolOptions) -> (Protocol, Marlin) {
        let lines: Vec<(String, Origin)> = (0..job_lines)
            .map(|i| {
                (
                    format!("G1 X{} Y{} F6000", i % 200, (i * 7) % 200),
                    Origin::Job(i),
                )
            })
            .collect();
        simulate_job(lines, cfg, opts)
    }

    fn simulate_job(
        lines: Vec<(String, Origin)>,
        cfg: MockConfig,
        opts: ProtocolOptions,
    ) -> (Protocol, Marlin) {
        let mut p = Protocol::new(lines, opts);
        let mut m = Marlin::new(cfg);
        let mut t = 0.0;
        let dt = 0.001;
        let mut buf = Vec::new();
        while p.outcome().is_none() && t < 100_000.0 {
            while let Some(b) = p.poll_transmit(t) {
                for c in b {
                    m.receive_byte(c);
                }
            }
            m.advance(t);
            buf.extend(m.take_output());
            while let Some(i) = buf.iter().position(|&b| b == b'\n') {
                let l: Vec<u8> = buf.drain(..=i).collect();
                p.on_line(&String::from_utf8_lossy(&l[..i]), t);
            }
            p.on_tick(t);
            t += dt;
        }
        (p, m)
    }

    fn assert_exactly_once(m: &Marlin, job_lines: usize) {
        let got: Vec<String> = m
            .record()
            .iter()
            .filter(|e| e.command.starts_with("G1"))
            .map(|e| e.command.clone())
            .collect();
        let want: Vec<String> = (0..job_lines)
            .map(|i| format!("G1 X{} Y{} F6000", i % 200, (i * 7) % 200))
            .collect();
        assert_eq!(got.len(), want.len());
        assert!(got == want, "executed lines differ from the job");
    }

    fn noisy(advanced_ok: bool, ok_after_resend: bool) -> MockConfig {
        MockConfig {
            advanced_ok,
            ok_after_resend,
            faults: FaultPlan {
                corrupt_in_rate: 0.02,
                corrupt_out_rate: 0.005,
                drop_ok_rate: 0.01,
                duplicate_resend_rate: 0.2,
                at_line: vec![
                    (500, Fault::Silence { s: 20.0 }),
                    (700, Fault::DuplicateResend),
                ],
                ..FaultPlan::default()
            },
            seed: 7,
            ..MockConfig::default()
        }
    }

    #[test]
    fn simulated_noisy_link_one_in_flight() {
        let (p, m) = simulate(3000, noisy(false, true), ProtocolOptions::default());
        assert_eq!(p.outcome(), Some(&Outcome::Done));
        assert_exactly_once(&m, 3000);
        assert!(m.stats().checksum_errors > 20);
        assert!(p.stats().resends_collapsed > 0);
    }

    #[test]
    fn simulated_noisy_link_advanced_ok() {
        let (p, m) = simulate(3000, noisy(true, true), ProtocolOptions::default());
        // Lost `ok`s are covered by later `ok N`, and rewinds do not stall on
        // flushed lines: only the injected silence needs pokes (simulated time).
        assert!(p.stats().timeouts <= 3, "{:?}", p.stats());
        assert_eq!(p.outcome(), Some(&Outcome::Done));
        assert_exactly_once(&m, 3000);
        assert_eq!(m.stats().rx_overflow_bytes, 0);
    }

    #[test]
    fn simulated_firmware_without_ok_after_resend() {
        for adv in [false, true] {
            // Learnt, not told.
            let (p, m) = simulate(1500, noisy(adv, false), ProtocolOptions::default());
            assert_eq!(p.outcome(), Some(&Outcome::Done), "advanced_ok {adv}");
            if !adv {
                assert_eq!(p.ok_after_resend, Some(false));
            }
            assert_exactly_once(&m, 1500);
        }
    }

    /// Regression: an error reported while the queue holds a heat-up used to
    /// drop the queued lines from the in-flight list, and the watchdog then
    /// declared the heating printer dead.
    #[test]
    fn simulated_heat_up_with_noise_and_advanced_ok() {
        let mut text = vec![
            "M140 S60",
            "M104 S205",
            "G28",
            "M190 S60",
            "M109 S205",
            "G92 E0",
        ]
        .into_iter()
        .map(String::from)
        .collect::<Vec<_>>();
        text.extend((0..200).map(|i| format!("G1 X{} Y{} E0.05 F3000", 20 + i % 50, 20 + i % 30)));
        for seed in 1..=12 {
            let job: Vec<(String, Origin)> = text
                .iter()
                .enumerate()
                .map(|(i, l)| (l.clone(), Origin::Job(i)))
                .collect();
            let cfg = MockConfig {
                advanced_ok: true,
                faults: FaultPlan {
                    corrupt_in_rate: 0.05,
                    ..FaultPlan::default()
                },
                seed,
                ..MockConfig::default()
            };
            let (p, m) = simulate_job(job, cfg, ProtocolOptions::default());
            assert_eq!(p.outcome(), Some(&Outcome::Done), "seed {seed}");
            let ran: Vec<&str> = m
                .record()
                .iter()
                .filter(|e| e.n.is_some_and(|n| n >= 3))
                .map(|e| e.command.as_str())
                .collect();
            assert_eq!(ran, text, "seed {seed}");
        }
    }
}
