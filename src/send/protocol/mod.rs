//! The sender's protocol state machine, independent of any transport: feed it
//! received lines and clock ticks, take the bytes it wants to send.
//!
//! It has to be right for every firmware family, not only the one it was
//! written with (`firmware_mocks::Dialect` reproduces each). The rules, each
//! with the firmware that needs it (module tests cover every one):
//!
//! 1. **Framing.** Every line is `N<n> <cmd>*<cs>`; the stream starts with a
//!    checksummed `M110 N0`, then `M115` (capabilities), then `M155` when the
//!    printer auto-reports temperatures, then the job, then a numbered `M400`:
//!    its `ok` comes once everything before it ran. All families accept this
//!    framing; RepRapFirmware and Klipper just do not check the numbers.
//! 2. **Who an `ok` answers.** Transmissions are remembered in order. A plain
//!    `ok` answers the oldest (every family answers in order). `ok N<n> P B`
//!    (Marlin's ADVANCED_OK) and `ok <n>` (Repetier's ACK_WITH_LINENUMBER)
//!    answer line `n` and every line before it — whether early (Marlin 1.1's
//!    `ok` after a resend request names the queue's head, a line still
//!    running) or stale (a line long done): both are harmless because they
//!    only say the printer has those lines. An `ok` carrying temperatures
//!    (`ok T:`, Klipper's `ok B: … T0:`) answers the oldest M105 and, since
//!    commands are answered in order, everything sent before it. An `ok` with
//!    nothing left to answer is counted and dropped (duplicated `ok`s).
//! 3. **Resend requests** (`Resend: k`, `Resend:k`, `rs k`, `rs Nk`) mean "I
//!    have every line below k; send from k". The printer is the authority: the
//!    sender rewinds to `k` even below what it thought confirmed (OctoPrint's
//!    simulator drops a line with only an `Error:` and asks for it when the
//!    next one arrives). A request for the *next* line to send (`k = last sent + 1`;
//!    OctoPrint's simulator after its random "checksum mismatch", Marlin
//!    after a line it already had) means "carry on": nothing is resent.
//!    `Error: … Last Line: L` counts as a request for `L+1` (Marlin, Prusa,
//!    the simulator's "No Line Number with checksum" that has no `Resend:`);
//!    the request that follows it, and a repeated one, belong to the same
//!    error block (Marlin's duplicate `Resend:`, Smoothieware's `rs` for each
//!    line already on the wire). With ADVANCED_OK, a request for a line just
//!    sent again comes from a line ahead of it on the wire only within a
//!    round trip; later (Marlin busy heating reads its buffer late, and
//!    empties it at the error, retransmission included) it is new. With plain `ok`s, one line is in flight and
//!    the block answers it. A request for a line never sent, or an unreadable
//!    one (a garbled reply), is taken as a rejection of the oldest line in
//!    flight. Firmware that does not check line numbers (RepRapFirmware,
//!    Klipper, learnt from `M115`) may echo a garbled number (`rs` names the
//!    line as received): there a request always means the oldest line in
//!    flight, so no line is ever sent twice to a firmware that would run it twice.
//! 4. **The `ok` closing an error block** follows `Resend:` in Marlin 2.1,
//!    1.1, Prusa, Repetier and the simulator, not in some Marlin 2.0 builds,
//!    never after `rs`. With plain `ok`s the retransmission waits for it at
//!    most a few round trips ([`Timeouts::block_ok_max_s`]) so the two are
//!    not confused; two misses in a row teach that this firmware sends none
//!    (a block with an unreadable line in it is no miss: that was its `ok`,
//!    garbled, most likely).
//! 5. **Repetier's `skip n`** (a line it already has) is followed by an `ok`
//!    that answers the skipped transmission.
//! 6. **Missing `ok`s cost a short wait, not the watchdog.** When nothing has
//!    come for a few round trips ([`Timeouts::quick_poke_min_s`]..=
//!    [`Timeouts::quick_poke_max_s`]) while a line awaits its `ok`, an
//!    unnumbered `M105` goes out (one at a time): its `ok T:` comes after
//!    everything sent before it, so it settles a lost `ok`. Strict line
//!    numbers make that safe: a line the printer lacks is asked for when the
//!    next one arrives, and the final `M400` is the next one for the last.
//!    The connecting `M110 N0` (safe to repeat) likewise: refused, it goes
//!    again once its error block is over; unanswered by a printer that has
//!    spoken, again after [`Timeouts::quick_poke_max_s`] of quiet (the first
//!    few times; then at the connect retry).
//! 7. **Bounded retries.** The same line asked for more than
//!    [`MAX_REQUESTS_FOR_ONE_LINE`] times in a row, or implausible requests
//!    more than [`MAX_IMPLAUSIBLE_IN_A_ROW`] times, stop the job (a printer
//!    whose numbering disagrees for good, e.g. after a job's own `M110`).
//!    A cancel that is not confirmed in [`Timeouts::cancel_s`] gives up.
//! 8. **Watchdog.** A link silent for [`Timeouts::link_s`] gets a poke; one
//!    silent through several pokes *and* past the allowance of the command it
//!    is working on (RepRapFirmware says nothing during M109) is dead. A
//!    printer that talks but acknowledges nothing (busy, temperatures) is
//!    given the longest allowance of the recent commands (Repetier
//!    acknowledges on receipt, so its M109 shows as later lines waiting).
//! 9. **Done** means: every line up to the final `M400` confirmed, then an
//!    unnumbered `M105` sent after all of them answered with no resend
//!    request in between. Any line the printer did not confirm is a failed job.
//! 10. **Reset.** `start` mid-print means the board lost its state: the job
//!     stops with the line to resume from (the first unconfirmed job line,
//!     backed off by the moves a planner may still have held).

mod options;
mod reply;
#[cfg(test)]
mod tests;

pub use options::{ProtocolOptions, Timeouts};
pub use reply::{Reply, Temps, classify, parse_temps};

use crate::gcode::frame::frame;
use crate::gcode::parse;
use std::collections::VecDeque;

/// Bytes kept free in the printer's receive buffer.
pub const RX_MARGIN_BYTES: usize = 8;
/// A resume point backs off this many moves: Marlin's planner
/// (BLOCK_BUFFER_SIZE 16) may hold acknowledged moves that never ran.
pub const PLANNER_BACKOFF_MOVES: usize = 16;
/// How long lines sent before a rewind may still be on their way to the
/// printer's receive buffer (wire time), s.
pub const STALE_GRACE_S: f64 = 0.05;
/// Events kept for the operator between two `take_events`.
pub const MAX_QUEUED_EVENTS: usize = 1000;
/// Implausible resend requests in a row before giving up.
pub const MAX_IMPLAUSIBLE_IN_A_ROW: u32 = 20;
/// Requests for one and the same line in a row before giving up.
pub const MAX_REQUESTS_FOR_ONE_LINE: u32 = 12;
/// How far below the confirmed lines a request may go back: lines confirmed
/// by a poke or a plain `ok` whose line the printer dropped silently. A
/// request further back means the printer's count went wrong (a job's own
/// `M110`): going back would run confirmed lines twice.
pub const MAX_REWIND_BELOW_CONFIRMED: usize = 8;
/// A missing `ok` is probed after this many typical round trips of silence.
pub const QUICK_POKE_ROUND_TRIPS: f64 = 2.0;
/// With only pokes out, their answer counts as lost after this many quick-poke waits.
pub const LOST_POKE_ROUND_TRIPS: f64 = 4.0;
/// The `ok` closing an error block (or a duplicate request) is waited for
/// this many typical round trips: both follow the request at once.
pub const BLOCK_OK_ROUND_TRIPS: f64 = 1.5;
/// ... but at least this long, s (a few byte times at 115 200 baud).
pub const BLOCK_WAIT_MIN_S: f64 = 0.002;
/// An error block held open by repeated requests lasts at most this many block waits.
pub const MAX_BLOCK_HOLD_WAITS: f64 = 4.0;
/// Round trips remembered for the round-trip estimate (their median).
pub const ROUND_TRIP_SAMPLES: usize = 64;
/// Numbered lines whose allowance still counts after their `ok` (queue + planner).
pub const RECENT_LINES: usize = 32;

/// Where a stream line came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Origin {
    Handshake,
    /// Index into the job's lines.
    Job(usize),
    /// Resume preamble, cancel sequence, the final M400.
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

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum TxKind {
    Numbered(usize),
    /// Unnumbered M105: a probe whose answer settles everything before it.
    Poke {
        barrier: bool,
    },
    /// Unnumbered command from the operator (M108).
    Raw,
}

#[derive(Debug, Clone)]
struct Tx {
    kind: TxKind,
    is_m105: bool,
    bytes: usize,
    sent_s: f64,
    /// Sent before a rewind past it: rejected or flushed by the printer. Its
    /// bytes count against the receive buffer for `STALE_GRACE_S` more.
    stale_since_s: Option<f64>,
}

impl Tx {
    fn n(&self) -> Option<usize> {
        match self.kind {
            TxKind::Numbered(n) => Some(n),
            _ => None,
        }
    }
    fn live_n(&self) -> Option<usize> {
        self.n().filter(|_| self.stale_since_s.is_none())
    }
    fn is_poke(&self) -> bool {
        matches!(self.kind, TxKind::Poke { .. })
    }
}

/// An error block: `Error: … Last Line`, `Resend:`, `ok`, for one rejection.
#[derive(Debug, Clone)]
struct Block {
    k: usize,
    /// Real resend lines seen (the `Error:` alone is none).
    requests: u32,
    /// An `ok` closing the block is expected (and is not anyone else's).
    expect_ok: bool,
    /// The retransmission waits for it (plain `ok`s: they could be confused).
    hold: bool,
    /// The block is over by then, `ok` or not.
    until_s: f64,
    /// When it opened: repeats extend it, up to [`MAX_BLOCK_HOLD_WAITS`] waits.
    opened_s: f64,
    /// An unreadable line came while it was open: perhaps its `ok`, garbled
    /// on the wire, so a missing `ok` teaches nothing.
    garbled: bool,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    Connecting,
    Identifying,
    Streaming,
    Cancelling,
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
    /// The printer reported a fatal error (kill, halt, thermal runaway…) or
    /// kept refusing a line.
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
    /// Retransmissions.
    pub lines_resent: u64,
    pub bytes_sent: u64,
    pub resend_requests: u64,
    pub resends_collapsed: u64,
    pub resends_implausible: u64,
    /// Watchdog expiries (each sent a poke).
    pub timeouts: u64,
    /// Quick probes for a missing `ok`.
    pub pokes: u64,
    /// `ok`s with nothing left to answer.
    pub surplus_oks: u64,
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

/// What the sender learnt about the firmware.
#[derive(Debug, Clone, Copy)]
struct Traits {
    /// ADVANCED_OK seen at connect: several lines may be in flight.
    advanced_ok: bool,
    /// Numbered `ok`s seen (ADVANCED_OK or Repetier's `ok n`).
    numbered_oks: bool,
    /// False for firmware that runs whatever number a line has.
    strict_numbers: bool,
    ok_after_resend: Option<bool>,
    block_ok_misses: u32,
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

/// Firmware that runs a line whatever its number.
const LOOSE_NUMBERING: &[&str] = &["RepRapFirmware", "Klipper"];

/// The sender's state machine.
#[derive(Debug)]
pub struct Protocol {
    opts: ProtocolOptions,
    stream: Vec<StreamLine>,
    pending_job: Vec<StreamLine>,
    job_len: usize,
    next_n: usize,
    highest_sent: Option<usize>,
    /// The printer has every line below this.
    confirmed_below: usize,
    inflight: VecDeque<Tx>,
    phase: Phase,
    traits: Traits,
    capabilities: Vec<(String, bool)>,
    firmware: String,
    identified: bool,
    block: Option<Block>,
    /// The next line is the `ok` of a skipped line (Repetier's `skip n` + `ok`).
    skip_ok_next: bool,
    /// When the printer last said `wait` (idle with nothing queued).
    wait_s: f64,
    last_error: Option<String>,
    request_line: Option<usize>,
    requests_in_a_row: u32,
    implausible_in_a_row: u32,
    /// Set by a resend request; the final barrier must come after it.
    last_request_s: f64,
    /// The last rewind: to which line, when.
    last_rewind: Option<(usize, f64)>,
    barrier_sent_s: Option<f64>,
    round_trips: VecDeque<f64>,
    recent_allowances: VecDeque<f64>,
    last_rx_s: f64,
    last_ack_s: f64,
    last_poke_s: f64,
    /// The last poke of the link watchdog (quick probes do not restart it).
    last_link_poke_s: f64,
    silence_pokes: u32,
    ok_pokes: u32,
    pending_poke: Option<bool>,
    /// The transmission (line, when) a quick poke was sent for: one each.
    quick_poked: Option<(usize, f64)>,
    /// Pokes given up as lost since the last line was confirmed.
    poke_replacements: u32,
    raw: VecDeque<Vec<u8>>,
    connect_sent_s: Option<f64>,
    connect_attempts: u32,
    /// Connect retries made early, after a lost `ok` (see `quick_connect_retry_s`).
    quick_connect_retries: u32,
    heard_printer: bool,
    paused: bool,
    cancel_started_s: Option<f64>,
    temps: Temps,
    events: Vec<Event>,
    outcome: Option<Outcome>,
    stats: Stats,
}

impl Protocol {
    /// A session that will send `job` (command texts with their origin),
    /// followed by a numbered `M400`.
    pub fn new(job: Vec<(String, Origin)>, opts: ProtocolOptions) -> Protocol {
        let t = opts.timeouts.clone();
        let job_len = job
            .iter()
            .filter(|(_, o)| matches!(o, Origin::Job(_)))
            .count();
        let mut pending_job: Vec<StreamLine> = job
            .into_iter()
            .map(|(text, origin)| stream_line(text, origin, &t))
            .collect();
        pending_job.push(stream_line("M400".into(), Origin::Extra, &t));
        Protocol {
            stream: vec![stream_line("M110 N0".into(), Origin::Handshake, &t)],
            traits: Traits {
                advanced_ok: false,
                numbered_oks: false,
                strict_numbers: true,
                ok_after_resend: opts.ok_after_resend,
                block_ok_misses: 0,
            },
            opts,
            pending_job,
            job_len,
            next_n: 0,
            highest_sent: None,
            confirmed_below: 0,
            inflight: VecDeque::new(),
            phase: Phase::Connecting,
            capabilities: Vec::new(),
            firmware: String::new(),
            identified: false,
            block: None,
            skip_ok_next: false,
            wait_s: f64::NEG_INFINITY,
            last_error: None,
            request_line: None,
            requests_in_a_row: 0,
            implausible_in_a_row: 0,
            last_request_s: f64::NEG_INFINITY,
            last_rewind: None,
            barrier_sent_s: None,
            round_trips: VecDeque::new(),
            recent_allowances: VecDeque::new(),
            last_rx_s: 0.0,
            last_ack_s: 0.0,
            last_poke_s: f64::NEG_INFINITY,
            last_link_poke_s: f64::NEG_INFINITY,
            silence_pokes: 0,
            ok_pokes: 0,
            pending_poke: None,
            quick_poked: None,
            poke_replacements: 0,
            raw: VecDeque::new(),
            connect_sent_s: None,
            connect_attempts: 0,
            quick_connect_retries: 0,
            heard_printer: false,
            paused: false,
            cancel_started_s: None,
            temps: Temps::default(),
            events: Vec::new(),
            outcome: None,
            stats: Stats::default(),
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
        self.traits.advanced_ok
    }
    /// Whether `ok` follows a resend request, as learnt so far.
    pub fn ok_after_resend(&self) -> Option<bool> {
        self.traits.ok_after_resend
    }
    /// Whether the firmware checks line numbers (false for RepRapFirmware, Klipper).
    pub fn strict_numbers(&self) -> bool {
        self.traits.strict_numbers
    }
    pub fn firmware(&self) -> &str {
        &self.firmware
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

    /// Job lines confirmed received by the printer.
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

    /// The typical round trip lately (line out, its `ok` back), s: the
    /// median, not the shortest, because a plain `ok` is sometimes taken for
    /// the line sent a moment before it arrived (a near-zero sample that would
    /// shrink every short wait below one line's time on the wire).
    pub fn round_trip_s(&self) -> Option<f64> {
        let mut v: Vec<f64> = self.round_trips.iter().copied().collect();
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        Some(v[v.len() / 2])
    }

    fn quick_poke_s(&self) -> f64 {
        let t = &self.opts.timeouts;
        let rtt = self.round_trip_s().unwrap_or(t.quick_poke_max_s);
        (QUICK_POKE_ROUND_TRIPS * rtt).clamp(t.quick_poke_min_s, t.quick_poke_max_s)
    }

    fn block_ok_wait_s(&self) -> f64 {
        let t = &self.opts.timeouts;
        let rtt = self.round_trip_s().unwrap_or(t.block_ok_max_s);
        (BLOCK_OK_ROUND_TRIPS * rtt).clamp(BLOCK_WAIT_MIN_S, t.block_ok_max_s)
    }

    /// How long after a retransmission a request for the same line can
    /// still come from a line ahead of it on the wire, s: a typical round
    /// trip (line out, answer back). Later, the retransmission was in the
    /// printer's receive buffer when that request was made.
    fn stale_request_reach_s(&self) -> f64 {
        let t = &self.opts.timeouts;
        self.round_trip_s()
            .unwrap_or(t.block_ok_max_s)
            .clamp(BLOCK_WAIT_MIN_S, t.block_ok_max_s)
    }

    fn windowed(&self) -> bool {
        self.traits.advanced_ok
            && self.opts.use_advanced_ok
            && matches!(self.phase, Phase::Streaming | Phase::Cancelling)
    }

    fn oldest_live(&self) -> Option<usize> {
        self.inflight.iter().find_map(Tx::live_n)
    }

    fn live_numbered(&self) -> impl Iterator<Item = &Tx> {
        self.inflight.iter().filter(|t| t.live_n().is_some())
    }

    fn poke_in_flight(&self) -> bool {
        self.inflight.iter().any(Tx::is_poke) || self.pending_poke.is_some()
    }

    fn confirm_below(&mut self, k: usize, now: f64) {
        let k = k.min(self.stream.len());
        if k > self.confirmed_below {
            self.confirmed_below = k;
            self.last_ack_s = now;
            self.ok_pokes = 0;
            self.poke_replacements = 0;
            self.implausible_in_a_row = 0;
            if self.request_line.is_some_and(|r| r < k) {
                self.request_line = None;
                self.requests_in_a_row = 0;
            }
        }
    }

    /// Queues an event for the operator; the oldest go when nobody collects them.
    fn event(&mut self, e: Event) {
        if self.events.len() >= MAX_QUEUED_EVENTS {
            self.events.remove(0);
        }
        self.events.push(e);
    }

    /// Removes transmission `i`, confirming its line; notes the round trip.
    fn answer(&mut self, i: usize, now: f64) -> Tx {
        let Some(t) = self.inflight.remove(i) else {
            unreachable!("answer() is called with a valid index");
        };
        if t.n().is_some() {
            // Answers come in order: a poke sent before this line was
            // answered too, and its answer was lost.
            let before = self.inflight.iter().take(i).filter(|x| x.is_poke()).count();
            if before > 0 {
                let mut j = 0;
                self.inflight.retain(|x| {
                    j += 1;
                    !(j <= i && x.is_poke())
                });
            }
        }
        self.last_ack_s = now;
        if let Some(n) = t.live_n() {
            self.confirm_below(n + 1, now);
            if self.round_trips.len() >= ROUND_TRIP_SAMPLES {
                self.round_trips.pop_front();
            }
            self.round_trips.push_back(now - t.sent_s);
        }
        if let TxKind::Poke { barrier } = t.kind {
            self.ok_pokes = 0;
            if barrier && self.barrier_sent_s.is_some_and(|s| s > self.last_request_s) {
                self.barrier_sent_s = Some(f64::INFINITY);
            }
        }
        t
    }

    /// Answers every transmission up to and including `i`.
    fn answer_through(&mut self, i: usize, now: f64) {
        for _ in 0..=i {
            self.answer(0, now);
        }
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
        let reply = classify(raw);
        let skip_ok = std::mem::take(&mut self.skip_ok_next);
        if skip_ok
            && matches!(
                &reply,
                Reply::Ok {
                    n: None,
                    temps: None,
                    ..
                }
            )
        {
            return;
        }
        match reply {
            Reply::Start => self.on_start(now),
            Reply::Ok { n, temps, rest } => self.on_ok(n, temps, &rest, now),
            Reply::Resend { k, rs } => self.on_request(k, Some(rs), now),
            Reply::Error { text, last_line } => self.on_error(text, last_line, now),
            Reply::Halted(h) => self.outcome = Some(Outcome::Fatal(format!("!! {h}"))),
            Reply::Skip(n) => self.on_skip(n, now),
            Reply::Busy(b) => self.event(Event::Busy(b)),
            Reply::Temps(t) => {
                self.temps = t;
                self.event(Event::Temps(t));
            }
            Reply::FirmwareName(f) => self.identify(&f),
            Reply::Capability { name, on } => {
                self.identified = true;
                self.capabilities.push((name, on));
            }
            Reply::Wait => self.wait_s = now,
            Reply::Idle => {}
            Reply::Other(l) => {
                if let Some(b) = &mut self.block {
                    b.garbled = true;
                }
                self.event(Event::Message(l));
            }
        }
        self.after_ack(now);
    }

    fn identify(&mut self, name: &str) {
        self.identified = true;
        self.firmware = name
            .split(" SOURCE_CODE_URL")
            .next()
            .unwrap_or(name)
            .trim()
            .to_string();
        if LOOSE_NUMBERING.iter().any(|f| name.contains(f)) {
            self.traits.strict_numbers = false;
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
                self.block = None;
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
        let upto = self.confirmed_below.min(self.stream.len());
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

    fn on_ok(&mut self, n: Option<usize>, temps: Option<Temps>, rest: &str, now: f64) {
        if let Some(f) = rest.strip_prefix("FIRMWARE_NAME:") {
            // Klipper answers M115 on its `ok` line.
            self.identify(f);
        }
        if let Some(t) = temps {
            self.temps = t;
            self.event(Event::Temps(t));
            // The answer of an M105, never anyone else's: with none in
            // flight it answers a poke already given up on.
            match self.inflight.iter().position(|t| t.is_m105) {
                Some(i) => {
                    self.answer_through(i, now);
                    if self.phase == Phase::Identifying && self.confirmed_below < 2 {
                        // M115 got no identifiable answer; carry on without capabilities.
                        self.confirm_below(2, now);
                    }
                }
                None => self.stats.surplus_oks += 1,
            }
            return;
        }
        if self.phase == Phase::Connecting && n == Some(0) && rest.contains('B') {
            self.traits.advanced_ok = true;
        }
        if let Some(n) = n.filter(|n| self.highest_sent.is_some_and(|h| *n <= h)) {
            // ADVANCED_OK / Repetier: line n and everything sent before it are in.
            if self.phase != Phase::Connecting {
                self.traits.numbered_oks = true;
            }
            while let Some(i) = self
                .inflight
                .iter()
                .position(|t| t.n().is_some_and(|m| m <= n))
            {
                self.answer(i, now);
            }
            self.confirm_below(n + 1, now);
            return;
        }
        if self.windowed() && rest.is_empty() {
            // ADVANCED_OK answers with N or P/B; a bare `ok` closes an error block.
            return;
        }
        self.on_plain_ok(now);
    }

    fn on_plain_ok(&mut self, now: f64) {
        if let Some(b) = &self.block
            && b.expect_ok
        {
            // The `ok` that closes an error block.
            self.block = None;
            if self.opts.ok_after_resend.is_none() {
                self.traits.ok_after_resend = Some(true);
            }
            self.traits.block_ok_misses = 0;
            return;
        }
        if self.phase == Phase::Identifying && !self.identified {
            // A late `ok` for a repeated M110: M115's own comes after FIRMWARE_NAME.
            return;
        }
        if self.traits.numbered_oks {
            // Numbered lines get numbered `ok`s; a plain one answers an
            // unnumbered command (Repetier answers M105 `ok`, then `T:`).
            // Repetier acknowledges on receipt, refused lines included: the
            // poke's `ok` says nothing about the lines before it, so those
            // still unanswered are sent again (a repeat is `skip`ped).
            match self.inflight.iter().position(|t| t.n().is_none()) {
                Some(i) => {
                    let t = self.answer(i, now);
                    let before: Option<usize> =
                        self.inflight.iter().take(i).filter_map(Tx::live_n).min();
                    if let (true, Some(n)) = (t.is_poke(), before) {
                        self.rewind(n, now);
                    }
                }
                None => self.stats.surplus_oks += 1,
            }
            return;
        }
        // Pokes are answered `ok T:`: the oldest other transmission.
        match self.inflight.iter().position(|t| !t.is_poke()) {
            Some(i) => {
                self.answer(i, now);
            }
            None => self.stats.surplus_oks += 1,
        }
    }

    /// Repetier's `skip n`: a repeat of a line it has (then it is confirmed),
    /// or a line after one it lacks, while it waits for a resend (then the
    /// sender goes back to the oldest line without its own `ok`). Its `ok` follows.
    fn on_skip(&mut self, n: usize, now: f64) {
        self.skip_ok_next = true;
        let had = n <= self.confirmed_below;
        if let Some(i) = self.inflight.iter().position(|t| t.n() == Some(n)) {
            if had {
                self.answer(i, now);
            } else {
                self.inflight.remove(i);
            }
        }
        if had {
            self.confirm_below(n + 1, now);
        } else {
            let k = self.confirmed_below;
            self.rewind(k, now);
        }
    }

    /// Sends again from line `k`: transmissions of it and later are stale.
    fn rewind(&mut self, k: usize, now: f64) {
        for t in self.inflight.iter_mut() {
            if t.n().is_some_and(|n| n >= k) && t.stale_since_s.is_none() {
                t.stale_since_s = Some(now);
            }
        }
        if !self.windowed() {
            self.inflight.retain(|t| t.stale_since_s.is_none());
        }
        self.next_n = self.next_n.min(k);
        self.last_rewind = Some((k, now));
        self.last_request_s = now;
    }

    fn on_error(&mut self, text: String, last_line: Option<i64>, now: f64) {
        if FATAL_PATTERNS.iter().any(|p| text.contains(p)) {
            self.outcome = Some(Outcome::Fatal(text));
            return;
        }
        self.last_error = Some(text.clone());
        match last_line {
            Some(l) => {
                self.stats.line_errors += 1;
                let k = usize::try_from(l + 1).ok();
                self.on_request(k, None, now);
            }
            None => {
                self.stats.printer_errors += 1;
                self.event(Event::PrinterError(text));
            }
        }
    }

    /// A resend request for `k` (`None`: unreadable). `rs`: `Some(true)` for
    /// `rs`, `Some(false)` for `Resend:`, `None` for an `Error: … Last Line`.
    fn on_request(&mut self, k_said: Option<usize>, rs: Option<bool>, now: f64) {
        if rs.is_some() {
            self.stats.resend_requests += 1;
        }
        if self.phase == Phase::Connecting {
            self.connect_refused(rs, now);
            return;
        }
        let next_unsent = self.highest_sent.map_or(0, |h| h + 1);
        let floor = self
            .confirmed_below
            .saturating_sub(MAX_REWIND_BELOW_CONFIRMED);
        let plausible = k_said.filter(|k| *k <= next_unsent && *k >= floor);
        let k = match (self.traits.strict_numbers, plausible) {
            (true, Some(k)) => Some(k),
            (strict, _) => {
                if strict {
                    self.stats.resends_implausible += 1;
                    self.implausible_in_a_row += 1;
                    if self.implausible_in_a_row >= MAX_IMPLAUSIBLE_IN_A_ROW {
                        self.outcome = Some(Outcome::Fatal(format!(
                            "{} implausible resend requests in a row (the last for line {:?}; \
                             last line sent {:?})",
                            self.implausible_in_a_row, k_said, self.highest_sent
                        )));
                        return;
                    }
                }
                // The line in flight was refused.
                self.oldest_live()
            }
        };
        let Some(k) = k else {
            if self.block.is_some() {
                // Nothing left in flight to refuse: a repeat of the open block's request.
                self.stats.resends_collapsed += 1;
            }
            return;
        };
        // With ADVANCED_OK a bare `ok` answers nothing anyway (rule 2).
        let expect_ok = match rs {
            Some(true) => false,
            _ => !self.windowed() && self.traits.ok_after_resend.unwrap_or(true),
        };
        let wait_s = self.block_ok_wait_s();
        let windowed = self.windowed();
        if let Some(b) = &mut self.block
            && b.k == k
        {
            // Part of the same error block: the `Resend:` after its
            // `Error:`, or the same request again (with several lines in
            // flight, one for each line that was already on its way).
            // The retransmission waits until they stop: Marlin empties
            // its receive buffer at each error, and would cut the
            // retransmission short if it arrived among them.
            b.until_s = (now + wait_s).min(b.opened_s + MAX_BLOCK_HOLD_WAITS * wait_s);
            if rs.is_some() {
                b.requests += 1;
                if b.requests == 1 {
                    b.expect_ok = expect_ok;
                    // One line in flight and no `ok` to come: nothing
                    // else is on its way, the retransmission may go.
                    b.hold = b.hold && (expect_ok || windowed);
                } else {
                    self.stats.resends_collapsed += 1;
                }
            }
            return;
        }
        let in_reach_s = self.stale_request_reach_s();
        if let Some((r, at)) = self.last_rewind
            && self.windowed()
            && r == k
            && self
                .live_numbered()
                .any(|t| t.n() == Some(k) && t.sent_s >= at && now < t.sent_s + in_reach_s)
        {
            // A stale request, from a line sent before the retransmission
            // of k and read before the retransmission reached the printer.
            // One that comes later (a printer busy heating reads its buffer
            // late) was answered with the retransmission already in the
            // receive buffer, which Marlin empties at every line error: it
            // is a new request (below).
            self.stats.resends_collapsed += 1;
            self.quick_poked = None;
            self.poke_replacements = 0;
            return;
        }
        if self.request_line == Some(k) {
            self.requests_in_a_row += 1;
        } else {
            self.request_line = Some(k);
            self.requests_in_a_row = 1;
        }
        if self.requests_in_a_row > MAX_REQUESTS_FOR_ONE_LINE {
            self.outcome = Some(Outcome::Fatal(format!(
                "the printer asked for line {k} {} times in a row; last error: {}",
                self.requests_in_a_row,
                self.last_error.as_deref().unwrap_or("none")
            )));
            return;
        }
        self.implausible_in_a_row = if plausible.is_some() {
            0
        } else {
            self.implausible_in_a_row
        };
        if !self.windowed() {
            // One line in flight: this block answers it (rejected, or had).
            if let Some(i) = self.inflight.iter().position(|t| t.live_n().is_some()) {
                self.inflight.remove(i);
            }
        }
        for t in self.inflight.iter_mut() {
            if t.n().is_some_and(|n| n >= k) && t.stale_since_s.is_none() {
                t.stale_since_s = Some(now);
            }
        }
        // The printer is the authority on what it has.
        if k < self.confirmed_below {
            self.confirmed_below = k;
        }
        self.confirm_below(k, now);
        self.next_n = k;
        self.last_ack_s = now;
        self.last_request_s = now;
        self.last_rewind = Some((k, now));
        // The retransmission waits a moment: for the block's `ok`, or for a
        // duplicate request already on the wire (after an `rs` there is no
        // `ok`, and a duplicate taken for a new refusal would run the line
        // twice where numbers are not checked), or, with several lines in
        // flight, for the requests the lines after the refused one cause.
        self.block = Some(Block {
            k,
            requests: u32::from(rs.is_some()),
            expect_ok,
            hold: true,
            until_s: now + wait_s,
            opened_s: now,
            garbled: false,
        });
    }

    /// The connecting `M110` was refused (corrupted on the wire): it goes
    /// again once the error block is over (its `ok`, a duplicate request),
    /// not after the connect retry. The block's `ok` must not be taken for
    /// the `M110`'s: the printer's line count is only known once it is accepted.
    fn connect_refused(&mut self, rs: Option<bool>, now: f64) {
        self.inflight.retain(|t| t.live_n().is_none());
        self.next_n = 0;
        let expect_ok = rs != Some(true) && self.traits.ok_after_resend.unwrap_or(true);
        match &mut self.block {
            Some(b) => {
                if rs.is_some() {
                    b.requests += 1;
                    if b.requests == 1 {
                        b.expect_ok = expect_ok;
                    } else {
                        self.stats.resends_collapsed += 1;
                    }
                }
            }
            None => {
                self.block = Some(Block {
                    k: 0,
                    requests: u32::from(rs.is_some()),
                    expect_ok,
                    hold: true,
                    until_s: now + self.block_ok_wait_s(),
                    opened_s: now,
                    garbled: false,
                });
            }
        }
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
                advanced_ok: self.traits.advanced_ok,
                firmware: self.firmware.clone(),
            });
            self.last_ack_s = now;
        }
    }

    // ----- operator --------------------------------------------------------

    pub fn set_paused(&mut self, paused: bool) {
        self.paused = paused;
    }

    /// Stops feeding the job and sends `cancel` (heaters off, fan off, lift, park).
    pub fn cancel(&mut self, cancel: Vec<String>, now: f64) {
        if self.outcome.is_some() || self.phase == Phase::Cancelling {
            return;
        }
        if self.phase != Phase::Streaming {
            self.outcome = Some(Outcome::Cancelled);
            return;
        }
        let heating = self.live_numbered().any(|t| {
            t.n()
                .is_some_and(|n| self.stream[n].allowance_s >= self.opts.timeouts.heat_s)
        });
        self.stream.truncate(self.next_n.max(self.confirmed_below));
        let t = self.opts.timeouts.clone();
        self.stream.extend(
            cancel
                .into_iter()
                .map(|c| stream_line(c, Origin::Extra, &t)),
        );
        self.phase = Phase::Cancelling;
        self.paused = false;
        self.cancel_started_s = Some(now);
        self.barrier_sent_s = None;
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
        let live = self.live_numbered().count();
        if !self.windowed() {
            return live == 0;
        }
        if live >= self.opts.max_in_flight {
            return false;
        }
        // Lines reach the queue only as the firmware reads its receive buffer, and
        // a burst can arrive faster than that: count every unanswered byte as
        // sitting in the receive buffer.
        let waiting: usize = self
            .inflight
            .iter()
            .filter(|t| t.stale_since_s.is_none_or(|s| now < s + STALE_GRACE_S))
            .map(|t| t.bytes)
            .sum();
        live == 0 || waiting + bytes + RX_MARGIN_BYTES <= self.opts.rx_buffer_bytes
    }

    fn push_tx(&mut self, kind: TxKind, is_m105: bool, bytes: usize, now: f64) {
        self.inflight.push_back(Tx {
            kind,
            is_m105,
            bytes,
            sent_s: now,
            stale_since_s: None,
        });
        self.stats.bytes_sent += bytes as u64;
    }

    fn poke_bytes(&mut self, barrier: bool, now: f64) -> Vec<u8> {
        let b = b"M105\n".to_vec();
        self.push_tx(TxKind::Poke { barrier }, true, b.len(), now);
        self.last_poke_s = now;
        if barrier {
            self.barrier_sent_s = Some(now);
        }
        b
    }

    /// The next bytes to write, if any may go now.
    pub fn poll_transmit(&mut self, now: f64) -> Option<Vec<u8>> {
        if let Some(r) = self.raw.pop_front() {
            if r.as_slice() == b"M108\n" {
                self.push_tx(TxKind::Raw, false, r.len(), now);
            } else {
                self.stats.bytes_sent += r.len() as u64;
            }
            return Some(r);
        }
        if self.outcome.is_some() {
            return None;
        }
        if let Some(barrier) = self.pending_poke.take() {
            return Some(self.poke_bytes(barrier, now));
        }
        if let Some(b) = &self.block {
            if now < b.until_s {
                if b.hold {
                    return None;
                }
            } else if b.hold && !b.expect_ok {
                // The wait for duplicates is over; a request from now on is new.
                self.block = None;
            } else {
                if b.expect_ok && b.requests > 0 && !b.garbled {
                    // No `ok` after the resend request (and no garbled
                    // line that could have been it: two such blocks in a
                    // row on a noisy link would teach a wrong rule for good).
                    self.traits.block_ok_misses += 1;
                    if self.opts.ok_after_resend.is_none() && self.traits.block_ok_misses >= 2 {
                        self.traits.ok_after_resend = Some(false);
                    }
                }
                self.block = None;
            }
        }
        if self.next_n >= self.stream.len() {
            return self.finish(now);
        }
        let line = &self.stream[self.next_n];
        if self.paused && matches!(line.origin, Origin::Job(_)) {
            return None;
        }
        if self.phase == Phase::Connecting {
            if self.live_numbered().next().is_some() {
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
        let (is_m105, allowance) = (line.is_m105, line.allowance_s);
        if self.live_numbered().next().is_none() {
            self.last_ack_s = self.last_ack_s.max(now);
        }
        self.push_tx(TxKind::Numbered(n), is_m105, framed.len(), now);
        if self.recent_allowances.len() >= RECENT_LINES {
            self.recent_allowances.pop_front();
        }
        self.recent_allowances.push_back(allowance);
        if self.highest_sent.is_some_and(|h| n <= h) {
            self.stats.lines_resent += 1;
        } else {
            self.stats.lines_sent += 1;
            self.highest_sent = Some(n);
        }
        self.next_n += 1;
        Some(framed)
    }

    /// Everything is sent: wait for the confirmations, then the barrier.
    fn finish(&mut self, now: f64) -> Option<Vec<u8>> {
        let quiet = self.live_numbered().next().is_none();
        if !(quiet && self.confirmed_below >= self.stream.len()) {
            return None;
        }
        match self.barrier_sent_s {
            Some(s) if s.is_infinite() => {
                self.outcome = Some(match self.phase {
                    Phase::Cancelling => Outcome::Cancelled,
                    _ => Outcome::Done,
                });
                None
            }
            Some(s) if s > self.last_request_s && self.poke_in_flight() => None,
            _ => {
                if self.poke_in_flight() {
                    return None;
                }
                Some(self.poke_bytes(true, now))
            }
        }
    }

    // ----- timers ----------------------------------------------------------

    /// When `on_tick` (or `poll_transmit`) next has something to do, s.
    pub fn next_deadline(&self) -> Option<f64> {
        if self.outcome.is_some() {
            return None;
        }
        let t = &self.opts.timeouts;
        if self.phase == Phase::Connecting {
            let retry = self.connect_sent_s.map_or(t.boot_wait_s, |s| {
                (s + t.connect_retry_s).min(self.quick_connect_retry_s(s).unwrap_or(f64::INFINITY))
            });
            return Some(self.block.as_ref().map_or(retry, |b| retry.min(b.until_s)));
        }
        let mut d = f64::INFINITY;
        if let Some(b) = &self.block {
            d = d.min(b.until_s);
        }
        if self.pending_poke.is_some() {
            d = d.min(0.0);
        }
        if let Some(c) = self.cancel_started_s {
            d = d.min(c + t.cancel_s);
        }
        if let Some(front) = self
            .inflight
            .iter()
            .find(|t| t.live_n().is_some() || t.is_poke())
        {
            let silent_from = self.last_rx_s.max(front.sent_s);
            if self.may_quick_poke(front) {
                d = d.min(silent_from + self.quick_poke_s());
            }
            if let Some(due) = self.lost_poke_due_s() {
                d = d.min(due);
            }
            d = d.min(self.last_rx_s.max(self.last_link_poke_s).max(front.sent_s) + t.link_s);
            d = d.min(self.ok_deadline_s(front));
        }
        d.is_finite().then_some(d)
    }

    /// When the connecting `M110` sent at `sent_s` counts as lost before the
    /// connect retry: a printer that has spoken and then stays quiet for
    /// [`Timeouts::quick_poke_max_s`] lost its `ok` (repeating `M110 N0` is
    /// harmless). Only the first [`Timeouts::max_pokes`] retries are quick.
    fn quick_connect_retry_s(&self, sent_s: f64) -> Option<f64> {
        let t = &self.opts.timeouts;
        (self.heard_printer && self.quick_connect_retries < t.max_pokes)
            .then(|| sent_s.max(self.last_rx_s) + t.quick_poke_max_s)
    }

    /// When an unanswered poke counts as lost (if one is out).
    fn lost_poke_due_s(&self) -> Option<f64> {
        let poke = self.inflight.iter().rev().find(|t| t.is_poke())?;
        let wait = LOST_POKE_ROUND_TRIPS
            * self.quick_poke_s()
            * 2f64.powi(self.poke_replacements.min(30) as i32);
        (wait < self.opts.timeouts.link_s).then(|| self.last_rx_s.max(poke.sent_s) + wait)
    }

    fn may_quick_poke(&self, front: &Tx) -> bool {
        !self.poke_in_flight()
            && front
                .live_n()
                .is_some_and(|n| self.quick_poked != Some((n, front.sent_s)))
    }

    /// The longest allowance among the recent lines: what the printer may be working on.
    fn recent_allowance_s(&self) -> f64 {
        self.recent_allowances
            .iter()
            .copied()
            .fold(self.opts.timeouts.ok_s, f64::max)
    }

    fn ok_deadline_s(&self, front: &Tx) -> f64 {
        let waiting_since = self.last_ack_s.max(front.sent_s);
        (waiting_since + self.recent_allowance_s()).max(self.last_poke_s + self.opts.timeouts.ok_s)
    }

    /// Runs the timers.
    pub fn on_tick(&mut self, now: f64) {
        if self.outcome.is_some() {
            return;
        }
        let t = self.opts.timeouts.clone();
        if let Some(c) = self.cancel_started_s
            && now >= c + t.cancel_s
        {
            self.outcome = Some(Outcome::Dead(format!(
                "the cancel sequence was not confirmed within {:.0} s",
                t.cancel_s
            )));
            return;
        }
        if self.phase == Phase::Connecting {
            if let Some(s) = self.connect_sent_s {
                let quick = self.quick_connect_retry_s(s).is_some_and(|q| now >= q);
                if now >= s + t.connect_retry_s || quick {
                    if self.connect_attempts >= t.connect_attempts {
                        self.outcome = Some(Outcome::NoPrinter);
                        return;
                    }
                    // Boards that reset on open drop what arrives while booting.
                    self.inflight.clear();
                    self.next_n = 0;
                    self.connect_sent_s = None;
                    if quick {
                        self.quick_connect_retries += 1;
                        self.stats.pokes += 1;
                    } else {
                        self.stats.timeouts += 1;
                    }
                }
            }
            return;
        }
        let Some(front) = self
            .inflight
            .iter()
            .find(|t| t.live_n().is_some() || t.is_poke())
            .cloned()
        else {
            return;
        };
        if self.wait_s > front.sent_s {
            // Idle with something unanswered: that answer was lost. Probe now.
            self.wait_s = f64::NEG_INFINITY;
            let barrier = self
                .inflight
                .iter()
                .any(|t| matches!(t.kind, TxKind::Poke { barrier: true }));
            self.stats.pokes += 1;
            self.quick_poked = front.live_n().map(|n| (n, front.sent_s));
            self.pending_poke = Some(barrier);
            return;
        }
        if let Some(due) = self.lost_poke_due_s()
            && now >= due
        {
            // A poke out and nothing since: its answer was probably lost.
            // Again, waiting twice as long each time (a busy printer is
            // not flooded with M105s).
            // The old pokes stay on the list: answers come in order, and
            // a late one must not be taken for the new poke's.
            let barrier = self
                .inflight
                .iter()
                .any(|t| matches!(t.kind, TxKind::Poke { barrier: true }));
            self.stats.pokes += 1;
            self.poke_replacements += 1;
            self.pending_poke = Some(barrier);
            return;
        }
        let silent_from = self.last_rx_s.max(self.last_link_poke_s).max(front.sent_s);
        if now >= silent_from + t.link_s {
            self.silence_pokes += 1;
            self.last_link_poke_s = now;
            let limit = (t.link_s * f64::from(t.max_pokes + 1)).max(self.recent_allowance_s());
            if self.silence_pokes > t.max_pokes && now - self.last_rx_s >= limit {
                self.outcome = Some(Outcome::Dead(format!(
                    "no answer for {:.0} s after {} pokes (M105)",
                    now - self.last_rx_s,
                    t.max_pokes
                )));
                return;
            }
            self.stats.timeouts += 1;
            self.pending_poke = Some(false);
            return;
        }
        // A missing `ok`: probe soon, one poke at a time, one per line.
        if self.may_quick_poke(&front)
            && now >= self.last_rx_s.max(front.sent_s) + self.quick_poke_s()
        {
            self.stats.pokes += 1;
            self.quick_poked = front.live_n().map(|n| (n, front.sent_s));
            self.pending_poke = Some(false);
            return;
        }
        // The printer talks but acknowledges nothing.
        if now >= self.ok_deadline_s(&front) && self.last_rx_s >= self.last_poke_s {
            self.ok_pokes += 1;
            if self.ok_pokes > t.max_pokes {
                self.outcome = Some(Outcome::Dead(format!(
                    "printer answers but has not acknowledged line {} for {:.0} s",
                    front.n().unwrap_or(0),
                    now - self.last_ack_s
                )));
                return;
            }
            self.stats.timeouts += 1;
            self.pending_poke = Some(false);
        }
    }
}
