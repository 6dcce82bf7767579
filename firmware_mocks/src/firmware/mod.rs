//! The mock firmware as a pure state machine: bytes in, reply bytes out, time
//! advanced explicitly in simulated seconds. No I/O here; see [`crate::pty`]
//! for the pseudo-terminal runner.
//!
//! Modelled on Marlin 2.1 (`queue.cpp`, `gcode.cpp`, `temperature.cpp`): the
//! serial receive ring, a command queue of `BUFSIZE` commands, a planner of
//! `BLOCK_BUFFER_SIZE` blocks timed from feedrates, heaters, M105/M155/M115,
//! busy keepalive, the emergency parser (M112, M108, M410), kill and reset.
//! How lines are checked and answered follows the configured [`Dialect`]
//! (`intake.rs`); what commands do is in `exec.rs`.

mod exec;
mod intake;
#[cfg(test)]
mod tests;

use crate::dialect::Dialect;
use crate::rng::Rng;
use std::collections::{HashSet, VecDeque};

pub const STR_OK: &str = "ok";
pub const STR_ERR_LINE_NO: &str = "Line Number is not Last Line Number+1, Last Line: ";
pub const STR_ERR_CHECKSUM_MISMATCH: &str = "checksum mismatch, Last Line: ";
pub const STR_ERR_NO_CHECKSUM: &str = "No Checksum with line number, Last Line: ";
pub const STR_ERR_KILLED: &str = "Error:Printer halted. kill() called!";
pub const STR_THERMAL_RUNAWAY: &str = "Error:Thermal Runaway, system stopped! Heater_ID: 0";
/// Marlin's TEMP_WINDOW: M109/M190 finish this close to the target, °C.
pub const TEMP_WINDOW_C: f64 = 1.0;
/// Marlin's DEFAULT_KEEPALIVE_INTERVAL, s.
pub const KEEPALIVE_INTERVAL_S: f64 = 2.0;
/// M109/M190 print the temperatures this often while waiting, s.
pub const HEAT_REPORT_INTERVAL_S: f64 = 1.0;
/// Repetier and OctoPrint's virtual printer print `wait` this often when idle, s.
pub const WAIT_INTERVAL_S: f64 = 1.0;
/// Repetier skips this many wrongly numbered lines after a resend request
/// (`waitingForResend = 14`), and takes a line this close below the last as a repeat.
pub const REPETIER_SKIP_AFTER_RESEND: i32 = 14;
pub const REPETIER_REPEAT_WINDOW: i64 = 40;
/// Planner blocks of Klipper's deep host-side move queue.
pub const KLIPPER_PLANNER_BLOCKS: usize = 64;

/// A fault to inject.
#[derive(Debug, Clone, PartialEq)]
pub enum Fault {
    /// One byte of the received line is changed (so its checksum fails).
    CorruptIn,
    /// One byte of the reply to the line is changed.
    CorruptOut,
    /// The `ok` for the line is not sent.
    DropOk,
    /// The line is corrupted and its resend request is printed twice.
    DuplicateResend,
    /// The firmware stops reading and answering for this many simulated seconds.
    Silence { s: f64 },
    /// The board resets when the line arrives (the line is lost).
    Reset,
    /// Thermal runaway on the hotend: error, then kill.
    ThermalRunaway,
}

/// Faults by rate (per numbered line received, or per reply line for
/// `corrupt_out_rate`) and at given line numbers (each fires once).
#[derive(Debug, Clone, PartialEq)]
pub struct FaultPlan {
    pub corrupt_in_rate: f64,
    /// Whether corruption may hit the `N` or the `*` of a line. RepRapFirmware,
    /// Smoothieware and OctoPrint's simulator run a line without checksum as
    /// it is, and Klipper checks nothing: no host can catch that, so their
    /// property tests turn this off.
    pub corrupt_framing: bool,
    pub corrupt_out_rate: f64,
    /// Whether reply corruption may hit a resend request. RepRapFirmware's
    /// only sign of a refused line is its `rs`: lost on the wire, no host can
    /// tell the line from one whose `ok` was lost, so its property tests spare it.
    pub corrupt_requests: bool,
    pub drop_ok_rate: f64,
    pub duplicate_resend_rate: f64,
    pub silence_rate: f64,
    pub silence_s: f64,
    pub reset_rate: f64,
    /// Host simulator only: OctoPrint's `resend_ratio` noise (a counted line discarded).
    pub discard_rate: f64,
    pub at_line: Vec<(i64, Fault)>,
}

impl Default for FaultPlan {
    fn default() -> Self {
        FaultPlan {
            corrupt_in_rate: 0.0,
            corrupt_framing: true,
            corrupt_out_rate: 0.0,
            corrupt_requests: true,
            drop_ok_rate: 0.0,
            duplicate_resend_rate: 0.0,
            silence_rate: 0.0,
            silence_s: 0.0,
            reset_rate: 0.0,
            discard_rate: 0.0,
            at_line: Vec::new(),
        }
    }
}

/// Heater model: linear heating and cooling ramps.
#[derive(Debug, Clone, PartialEq)]
pub struct HeaterModel {
    pub ambient_c: f64,
    pub hotend_heat_c_per_s: f64,
    pub bed_heat_c_per_s: f64,
    pub cool_c_per_s: f64,
}

impl Default for HeaterModel {
    fn default() -> Self {
        HeaterModel {
            ambient_c: 20.0,
            hotend_heat_c_per_s: 2.0,
            bed_heat_c_per_s: 0.5,
            cool_c_per_s: 0.5,
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct MockConfig {
    pub dialect: Dialect,
    /// ADVANCED_OK (`ok N P B`); only where the dialect has it (Marlin, host simulator).
    pub advanced_ok: bool,
    /// BUFSIZE: commands the queue holds.
    pub queue_size: usize,
    /// BLOCK_BUFFER_SIZE: planner ring size (holds one less move).
    pub planner_blocks: usize,
    /// RX_BUFFER_SIZE: the serial receive ring (holds one less byte).
    pub rx_buffer_bytes: usize,
    /// MAX_CMD_SIZE: a line longer than this minus one loses its tail.
    pub max_cmd_bytes: usize,
    pub emergency_parser: bool,
    /// Duration of G28 and G29, simulated s.
    pub home_s: f64,
    pub probe_s: f64,
    pub heater: HeaterModel,
    pub faults: FaultPlan,
    pub seed: u64,
}

impl Default for MockConfig {
    fn default() -> Self {
        MockConfig {
            dialect: Dialect::Marlin2,
            advanced_ok: false,
            queue_size: 4,
            planner_blocks: 16,
            rx_buffer_bytes: 128,
            max_cmd_bytes: 96,
            emergency_parser: true,
            home_s: 6.0,
            probe_s: 30.0,
            heater: HeaterModel::default(),
            faults: FaultPlan::default(),
            seed: 1,
        }
    }
}

/// One command the firmware took, in order.
#[derive(Debug, Clone, PartialEq)]
pub struct Executed {
    /// Its line number, if it came with one.
    pub n: Option<i64>,
    /// The command text without line number and checksum.
    pub command: String,
    pub at_s: f64,
    /// False for a move still in the planner when the board reset or was killed.
    pub completed: bool,
    /// Counted but thrown away by the firmware itself (the host simulator's noise).
    pub discarded: bool,
}

#[derive(Debug, Clone, Default, PartialEq)]
pub struct MockStats {
    pub bytes_received: u64,
    pub bytes_sent: u64,
    pub lines_received: u64,
    pub checksum_errors: u64,
    pub line_number_errors: u64,
    pub no_checksum_errors: u64,
    pub resends_requested: u64,
    pub lines_skipped: u64,
    pub rx_overflow_bytes: u64,
    pub rx_flushed_bytes: u64,
    pub injected_corrupt_in: u64,
    pub injected_corrupt_out: u64,
    pub injected_dropped_oks: u64,
    pub injected_duplicate_resends: u64,
    pub injected_silences: u64,
    pub injected_discards: u64,
    pub resets: u64,
    pub kills: u64,
    pub bytes_lost_booting: u64,
}

impl MockStats {
    /// Faults injected, of every kind.
    pub fn injected(&self) -> u64 {
        self.injected_corrupt_in
            + self.injected_corrupt_out
            + self.injected_dropped_oks
            + self.injected_duplicate_resends
            + self.injected_silences
            + self.injected_discards
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Heater {
    temp_c: f64,
    target_c: f64,
}

#[derive(Debug, Clone, PartialEq)]
enum Running {
    /// A move waiting for a free planner block.
    Planner { duration_s: f64, record: usize },
    /// Waiting for the planner to empty, then busy for `then_s`.
    Drain { then_s: f64, home: bool },
    /// Busy until the given time.
    Until { t_s: f64 },
    /// M109/M190: waiting for heater `heater` (0 hotend, 1 bed).
    Heat { heater: usize, cooling_too: bool },
}

#[derive(Debug, Clone)]
struct Queued {
    n: Option<i64>,
    command: String,
}

/// The mock firmware.
#[derive(Debug)]
pub struct Firmware {
    cfg: MockConfig,
    rng: Rng,
    now_s: f64,
    rx: VecDeque<u8>,
    line: Vec<u8>,
    in_comment: bool,
    ep_line: Vec<u8>,
    last_n: i64,
    /// Repetier's `waitingForResend`.
    skip_budget: i32,
    /// Number of the line being checked, for error texts that name it.
    rejected_n: i64,
    queue: VecDeque<Queued>,
    /// Line number of the last command taken from the queue (Marlin 1.1's stale ring slot).
    last_queue_head_n: Option<i64>,
    current: Option<Running>,
    planner: VecDeque<(f64, usize)>,
    pos_mm: [f64; 4],
    relative_xyz: bool,
    relative_e: bool,
    feed_mm_min: f64,
    heaters: [Heater; 2],
    autoreport_s: f64,
    next_autoreport_s: f64,
    next_busy_s: f64,
    next_heat_report_s: f64,
    next_wait_s: f64,
    m108: bool,
    halted: bool,
    frozen_until_s: f64,
    out: Vec<u8>,
    record: Vec<Executed>,
    stats: MockStats,
    fired: HashSet<usize>,
    drop_next_ok: bool,
    corrupt_next_reply: bool,
    dup_next_resend: bool,
    booting_until_s: f64,
    banner_pending: bool,
    drop_ok_for: Option<i64>,
    corrupt_reply_for: Option<i64>,
    /// Print every line taken from the receive buffer (`FIRMWARE_MOCK_TRACE`).
    trace: bool,
}

impl Firmware {
    pub fn new(mut cfg: MockConfig) -> Self {
        if !cfg.dialect.has_advanced_ok() {
            cfg.advanced_ok = false;
        }
        if cfg.dialect == Dialect::Klipper {
            cfg.planner_blocks = cfg.planner_blocks.max(KLIPPER_PLANNER_BLOCKS);
        }
        let rng = Rng::new(cfg.seed);
        let ambient = cfg.heater.ambient_c;
        let mut m = Firmware {
            cfg,
            rng,
            now_s: 0.0,
            rx: VecDeque::new(),
            line: Vec::new(),
            in_comment: false,
            ep_line: Vec::new(),
            last_n: 0,
            skip_budget: -1,
            rejected_n: 0,
            queue: VecDeque::new(),
            last_queue_head_n: None,
            current: None,
            planner: VecDeque::new(),
            pos_mm: [0.0; 4],
            relative_xyz: false,
            relative_e: false,
            feed_mm_min: 1500.0,
            heaters: [Heater {
                temp_c: ambient,
                target_c: 0.0,
            }; 2],
            autoreport_s: 0.0,
            next_autoreport_s: f64::INFINITY,
            next_busy_s: f64::INFINITY,
            next_heat_report_s: f64::INFINITY,
            next_wait_s: f64::INFINITY,
            m108: false,
            halted: false,
            frozen_until_s: 0.0,
            out: Vec::new(),
            record: Vec::new(),
            stats: MockStats::default(),
            fired: HashSet::new(),
            drop_next_ok: false,
            corrupt_next_reply: false,
            dup_next_resend: false,
            booting_until_s: f64::NEG_INFINITY,
            banner_pending: false,
            drop_ok_for: None,
            corrupt_reply_for: None,
            trace: std::env::var_os("FIRMWARE_MOCK_TRACE").is_some(),
        };
        m.boot();
        m
    }

    pub fn config(&self) -> &MockConfig {
        &self.cfg
    }
    pub fn dialect(&self) -> Dialect {
        self.cfg.dialect
    }
    pub fn now_s(&self) -> f64 {
        self.now_s
    }
    pub fn record(&self) -> &[Executed] {
        &self.record
    }
    pub fn stats(&self) -> &MockStats {
        &self.stats
    }
    pub fn is_halted(&self) -> bool {
        self.halted
    }
    pub fn hotend_c(&self) -> f64 {
        self.heaters[0].temp_c
    }
    /// Bytes waiting in the receive ring.
    pub fn rx_len(&self) -> usize {
        self.rx.len()
    }
    /// Whether the firmware has room in its receive ring.
    pub fn rx_free(&self) -> usize {
        (self.cfg.rx_buffer_bytes - 1).saturating_sub(self.rx.len())
    }

    fn emit(&mut self, line: &str) {
        let mut bytes = line.as_bytes().to_vec();
        let spared = !self.cfg.faults.corrupt_requests
            && (line.starts_with("rs ") || line.starts_with("Resend"));
        if !spared && (self.corrupt_next_reply || self.rng.chance(self.cfg.faults.corrupt_out_rate))
        {
            self.corrupt_next_reply = false;
            if !bytes.is_empty() {
                let i = self.rng.below(bytes.len());
                bytes[i] =
                    b'!' + ((bytes[i].wrapping_sub(b' ') + 1 + self.rng.below(90) as u8) % 94);
                self.stats.injected_corrupt_out += 1;
            }
        }
        bytes.extend_from_slice(self.cfg.dialect.eol().as_bytes());
        self.stats.bytes_sent += bytes.len() as u64;
        self.out.extend_from_slice(&bytes);
    }

    /// Reply bytes produced since the last call.
    pub fn take_output(&mut self) -> Vec<u8> {
        std::mem::take(&mut self.out)
    }

    fn boot(&mut self) {
        for l in self.cfg.dialect.banner() {
            self.emit(l);
        }
    }

    /// The board resets: all state but the heaters' temperatures is lost.
    pub fn reset(&mut self) {
        self.reset_with_boot(0.0);
    }

    /// A reset followed by `boot_s` simulated seconds in the bootloader, as after
    /// a DTR toggle: bytes arriving meanwhile are lost, then the banner comes.
    pub fn reset_with_boot(&mut self, boot_s: f64) {
        self.clear_state();
        let boot_s = if boot_s.is_finite() {
            boot_s.max(0.0)
        } else {
            0.0
        };
        self.booting_until_s = self.now_s + boot_s;
        self.frozen_until_s = self.booting_until_s;
        if boot_s > 0.0 {
            self.banner_pending = true;
        } else {
            self.boot();
        }
    }

    /// Whether the board is in its bootloader.
    pub fn is_booting(&self) -> bool {
        self.now_s < self.booting_until_s
    }

    fn clear_state(&mut self) {
        self.stats.resets += 1;
        // Bytes not yet out of the UART are lost with the reset.
        self.out.clear();
        self.rx.clear();
        self.line.clear();
        self.ep_line.clear();
        self.in_comment = false;
        self.queue.clear();
        self.current = None;
        self.planner.clear();
        self.last_n = 0;
        self.skip_budget = -1;
        self.pos_mm = [0.0; 4];
        self.relative_xyz = false;
        self.relative_e = false;
        for h in &mut self.heaters {
            h.target_c = 0.0;
        }
        self.autoreport_s = 0.0;
        self.next_autoreport_s = f64::INFINITY;
        self.next_busy_s = f64::INFINITY;
        self.next_heat_report_s = f64::INFINITY;
        self.next_wait_s = f64::INFINITY;
        self.halted = false;
        self.m108 = false;
        self.frozen_until_s = self.now_s;
        self.drop_next_ok = false;
        self.corrupt_next_reply = false;
    }

    fn kill(&mut self) {
        self.stats.kills += 1;
        self.emit(STR_ERR_KILLED);
        self.halted = true;
        for h in &mut self.heaters {
            h.target_c = 0.0;
        }
        self.queue.clear();
        self.current = None;
        self.planner.clear();
        self.rx.clear();
    }

    /// One byte arrives on the serial line (the receive interrupt).
    pub fn receive_byte(&mut self, b: u8) {
        self.stats.bytes_received += 1;
        if self.halted {
            return;
        }
        if self.is_booting() {
            self.stats.bytes_lost_booting += 1;
            return;
        }
        if self.cfg.emergency_parser {
            if b == b'\n' || b == b'\r' {
                let l = std::mem::take(&mut self.ep_line);
                self.emergency(&l);
            } else if self.ep_line.len() < 256 {
                self.ep_line.push(b);
            }
            if self.halted {
                return;
            }
        }
        if self.rx.len() + 1 >= self.cfg.rx_buffer_bytes {
            self.stats.rx_overflow_bytes += 1;
            return;
        }
        self.rx.push_back(b);
    }

    fn emergency(&mut self, l: &[u8]) {
        let s = String::from_utf8_lossy(l);
        let mut s = s.trim();
        if s.starts_with('N') {
            s = s.split_once(' ').map_or("", |x| x.1);
        }
        let s = s.split('*').next().unwrap_or("").trim();
        match s {
            "M112" => self.kill(),
            "M108" => self.m108 = true,
            "M410" => self.planner.clear(),
            _ => {}
        }
    }

    fn heater_advance(&mut self, dt: f64) {
        if dt <= 0.0 {
            return;
        }
        let m = self.cfg.heater.clone();
        for (i, h) in self.heaters.iter_mut().enumerate() {
            let rate = if i == 0 {
                m.hotend_heat_c_per_s
            } else {
                m.bed_heat_c_per_s
            };
            if h.target_c > h.temp_c {
                h.temp_c = (h.temp_c + rate * dt).min(h.target_c);
            } else {
                let floor = h.target_c.max(m.ambient_c);
                if h.temp_c > floor {
                    h.temp_c = (h.temp_c - m.cool_c_per_s * dt).max(floor);
                }
            }
        }
    }

    fn heat_done_at(&self, heater: usize, cooling_too: bool) -> f64 {
        let h = self.heaters[heater];
        let rate = if heater == 0 {
            self.cfg.heater.hotend_heat_c_per_s
        } else {
            self.cfg.heater.bed_heat_c_per_s
        };
        if h.temp_c >= h.target_c - TEMP_WINDOW_C {
            if cooling_too && h.temp_c > h.target_c + TEMP_WINDOW_C {
                let floor = h.target_c.max(self.cfg.heater.ambient_c);
                if floor > h.target_c + TEMP_WINDOW_C {
                    return f64::INFINITY;
                }
                return self.now_s
                    + (h.temp_c - h.target_c - TEMP_WINDOW_C) / self.cfg.heater.cool_c_per_s;
            }
            return self.now_s;
        }
        self.now_s + (h.target_c - TEMP_WINDOW_C - h.temp_c) / rate
    }

    fn set_now(&mut self, t: f64) {
        if t > self.now_s {
            self.heater_advance(t - self.now_s);
            self.now_s = t;
        }
        while let Some(&(end, rec)) = self.planner.front() {
            if end > self.now_s {
                break;
            }
            self.planner.pop_front();
            if let Some(r) = self.record.get_mut(rec) {
                r.completed = true;
            }
        }
    }

    /// Runs the firmware up to simulated time `t_s` (a time that is not
    /// finite is ignored: the firmware never runs to infinity).
    pub fn advance(&mut self, t_s: f64) {
        if !t_s.is_finite() {
            return;
        }
        let mut guard = 0u64;
        loop {
            guard += 1;
            if guard > 10_000_000 {
                break;
            }
            if self.halted {
                self.rx.clear();
                self.set_now(t_s);
                return;
            }
            if self.now_s < self.frozen_until_s {
                if t_s <= self.frozen_until_s {
                    self.set_now(t_s);
                    return;
                }
                let f = self.frozen_until_s;
                self.set_now(f);
            }
            if self.banner_pending && !self.is_booting() {
                self.banner_pending = false;
                self.boot();
            }
            self.set_now(self.now_s);
            if self.step() {
                continue;
            }
            // Nothing to do now: jump to the next timed event.
            let next = self.next_event_s();
            if next > t_s {
                self.set_now(t_s);
                return;
            }
            self.set_now(next);
            self.periodic();
        }
    }

    fn idle(&self) -> bool {
        self.current.is_none() && self.queue.is_empty() && self.rx.is_empty()
    }

    /// Earliest time something happens by itself.
    pub fn next_event_s(&self) -> f64 {
        let mut t = self.next_autoreport_s;
        if self.now_s < self.frozen_until_s {
            return self.frozen_until_s;
        }
        if self.idle() {
            t = t.min(self.next_wait_s);
        }
        match &self.current {
            Some(Running::Planner { .. }) | Some(Running::Drain { .. }) => {
                if let Some(&(end, _)) = self.planner.front() {
                    t = t.min(end);
                }
                t = t.min(self.next_busy_s);
            }
            Some(Running::Until { t_s }) => t = t.min(*t_s).min(self.next_busy_s),
            Some(Running::Heat {
                heater,
                cooling_too,
            }) => {
                t = t
                    .min(self.heat_done_at(*heater, *cooling_too))
                    .min(self.next_heat_report_s);
            }
            None => {
                if let Some(&(end, _)) = self.planner.front() {
                    t = t.min(end);
                }
            }
        }
        t
    }

    fn periodic(&mut self) {
        let now = self.now_s + 1e-12;
        if self.next_autoreport_s <= now {
            let l = self.temp_report(false);
            self.emit(&l);
            self.next_autoreport_s = self.now_s + self.autoreport_s;
        }
        if self.next_busy_s <= now {
            if let Some(b) = self.cfg.dialect.busy_text() {
                self.emit(b);
            }
            self.next_busy_s = self.now_s + KEEPALIVE_INTERVAL_S;
        }
        if self.next_heat_report_s <= now {
            if let Some(l) = self.heat_report() {
                self.emit(&l);
            }
            self.next_heat_report_s = self.now_s + HEAT_REPORT_INTERVAL_S;
        }
        if self.idle() && self.next_wait_s <= now {
            self.emit("wait");
            self.next_wait_s = self.now_s + WAIT_INTERVAL_S;
        }
    }

    /// Makes progress at the current time; false when nothing can happen now.
    fn step(&mut self) -> bool {
        if let Some(run) = self.current.clone() {
            let done = match run {
                Running::Planner { duration_s, record } => {
                    if self.planner.len() + 1 < self.cfg.planner_blocks {
                        self.push_block(duration_s, record);
                        true
                    } else {
                        false
                    }
                }
                Running::Drain { then_s, home } => {
                    if self.planner.is_empty() {
                        if home {
                            self.pos_mm[..3].fill(0.0);
                        }
                        self.current = Some(Running::Until {
                            t_s: self.now_s + then_s,
                        });
                        return true;
                    }
                    false
                }
                Running::Until { t_s } => self.now_s >= t_s,
                Running::Heat {
                    heater,
                    cooling_too,
                } => {
                    let done = self.m108 || self.heat_done_at(heater, cooling_too) <= self.now_s;
                    self.m108 = false;
                    done
                }
            };
            if done {
                self.current = None;
                self.next_busy_s = f64::INFINITY;
                self.next_heat_report_s = f64::INFINITY;
                self.finish_command();
                return true;
            }
            return false;
        }
        self.read_serial();
        if let Some(q) = self.queue.front().cloned() {
            self.start_command(q);
            return true;
        }
        if self.cfg.dialect.sends_wait() && self.next_wait_s.is_infinite() {
            self.next_wait_s = self.now_s + WAIT_INTERVAL_S;
        }
        false
    }

    fn push_block(&mut self, duration_s: f64, record: usize) {
        let start = self
            .planner
            .back()
            .map_or(self.now_s, |b| b.0.max(self.now_s));
        let end = start + duration_s;
        if end <= self.now_s {
            if let Some(r) = self.record.get_mut(record) {
                r.completed = true;
            }
        } else {
            self.planner.push_back((end, record));
        }
    }
}
