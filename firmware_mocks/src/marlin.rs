//! The mock Marlin firmware as a pure state machine: bytes in, reply bytes
//! out, time advanced explicitly in simulated seconds. No I/O here; see
//! [`crate::pty`] for the pseudo-terminal runner.
//!
//! Modelled on Marlin 2.1 (`queue.cpp`, `gcode.cpp`, `temperature.cpp`): the
//! serial receive ring, line-number and checksum validation with the exact
//! error texts, flush and `Resend:` + `ok`, a command queue of `BUFSIZE`
//! commands, a planner of `BLOCK_BUFFER_SIZE` blocks timed from feedrates,
//! `ok` / `ok N P B` (ADVANCED_OK), heaters, M105/M155/M115, busy keepalive,
//! the emergency parser (M112, M108, M410), kill and reset.

use crate::rng::Rng;
use std::collections::{HashSet, VecDeque};

/// What the board prints when it boots.
pub const BANNER: &[&str] = &[
    "start",
    "echo:Marlin 2.1.2.4 (firmware_mocks)",
    "echo: Last Updated: 2024-07-01 | Author: (firmware_mocks)",
    "echo: Free Memory: 2456  PlannerBufferBytes: 1232",
];
pub const STR_OK: &str = "ok";
pub const STR_RESEND: &str = "Resend: ";
pub const STR_ERR_LINE_NO: &str = "Line Number is not Last Line Number+1, Last Line: ";
pub const STR_ERR_CHECKSUM_MISMATCH: &str = "checksum mismatch, Last Line: ";
pub const STR_ERR_NO_CHECKSUM: &str = "No Checksum with line number, Last Line: ";
pub const STR_ERR_KILLED: &str = "Error:Printer halted. kill() called!";
pub const STR_BUSY: &str = "echo:busy: processing";
pub const STR_THERMAL_RUNAWAY: &str = "Error:Thermal Runaway, system stopped! Heater_ID: 0";
/// Marlin's TEMP_WINDOW: M109/M190 finish this close to the target, °C.
pub const TEMP_WINDOW_C: f64 = 1.0;
/// Marlin's DEFAULT_KEEPALIVE_INTERVAL, s.
pub const KEEPALIVE_INTERVAL_S: f64 = 2.0;
/// M109/M190 print the temperatures this often while waiting, s.
pub const HEAT_REPORT_INTERVAL_S: f64 = 1.0;

/// A fault to inject.
#[derive(Debug, Clone, PartialEq)]
pub enum Fault {
    /// One byte of the received line is changed (so its checksum fails).
    CorruptIn,
    /// One byte of the reply to the line is changed.
    CorruptOut,
    /// The `ok` for the line is not sent.
    DropOk,
    /// The line is corrupted and its `Resend:` request is printed twice.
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
#[derive(Debug, Clone, Default, PartialEq)]
pub struct FaultPlan {
    pub corrupt_in_rate: f64,
    pub corrupt_out_rate: f64,
    pub drop_ok_rate: f64,
    pub duplicate_resend_rate: f64,
    pub silence_rate: f64,
    pub silence_s: f64,
    pub reset_rate: f64,
    pub at_line: Vec<(i64, Fault)>,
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
    pub advanced_ok: bool,
    /// BUFSIZE: commands the queue holds.
    pub queue_size: usize,
    /// BLOCK_BUFFER_SIZE: planner ring size (holds one less move).
    pub planner_blocks: usize,
    /// RX_BUFFER_SIZE: the serial receive ring (holds one less byte).
    pub rx_buffer_bytes: usize,
    /// MAX_CMD_SIZE: a line longer than this minus one loses its tail.
    pub max_cmd_bytes: usize,
    /// Whether `ok` follows `Resend:` (Marlin 2 does; some firmwares do not).
    pub ok_after_resend: bool,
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
            advanced_ok: false,
            queue_size: 4,
            planner_blocks: 16,
            rx_buffer_bytes: 128,
            max_cmd_bytes: 96,
            ok_after_resend: true,
            emergency_parser: true,
            home_s: 6.0,
            probe_s: 30.0,
            heater: HeaterModel::default(),
            faults: FaultPlan::default(),
            seed: 1,
        }
    }
}

/// One command the firmware processed, in order.
#[derive(Debug, Clone, PartialEq)]
pub struct Executed {
    /// Its line number, if it came with one.
    pub n: Option<i64>,
    /// The command text without line number and checksum.
    pub command: String,
    pub at_s: f64,
    /// False for a move still in the planner when the board reset or was killed.
    pub completed: bool,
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
    pub rx_overflow_bytes: u64,
    pub rx_flushed_bytes: u64,
    pub injected_corrupt_in: u64,
    pub injected_corrupt_out: u64,
    pub injected_dropped_oks: u64,
    pub injected_duplicate_resends: u64,
    pub injected_silences: u64,
    pub resets: u64,
    pub kills: u64,
    pub bytes_lost_booting: u64,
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
pub struct Marlin {
    cfg: MockConfig,
    rng: Rng,
    now_s: f64,
    rx: VecDeque<u8>,
    line: Vec<u8>,
    in_comment: bool,
    ep_line: Vec<u8>,
    last_n: i64,
    queue: VecDeque<Queued>,
    current: Option<Running>,
    current_record: Option<usize>,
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
}

fn temp_line(h: &[Heater; 2]) -> String {
    let power = |x: &Heater| if x.target_c > x.temp_c + 0.01 { 127 } else { 0 };
    format!(
        " T:{:.2} /{:.2} B:{:.2} /{:.2} @:{} B@:{}",
        h[0].temp_c,
        h[0].target_c,
        h[1].temp_c,
        h[1].target_c,
        power(&h[0]),
        power(&h[1])
    )
}

/// Parses a signed integer at the start of `s` the way `strtol` does (0 when none).
fn strtol(s: &[u8]) -> i64 {
    let mut i = 0;
    while i < s.len() && s[i] == b' ' {
        i += 1;
    }
    let neg = i < s.len() && s[i] == b'-';
    if neg || (i < s.len() && s[i] == b'+') {
        i += 1;
    }
    let mut v: i64 = 0;
    while i < s.len() && s[i].is_ascii_digit() {
        v = v.saturating_mul(10).saturating_add((s[i] - b'0') as i64);
        i += 1;
    }
    if neg { -v } else { v }
}

/// Parses word `letter` of a command (`X10.5` → 10.5).
fn word(cmd: &str, letter: char) -> Option<f64> {
    cmd.split_whitespace().skip(1).find_map(|w| {
        let mut ch = w.chars();
        (ch.next()? == letter).then(|| ch.as_str().parse().ok())?
    })
}

fn has_word(cmd: &str, letter: char) -> bool {
    cmd.split_whitespace()
        .skip(1)
        .any(|w| w.starts_with(letter))
}

impl Marlin {
    pub fn new(cfg: MockConfig) -> Self {
        let rng = Rng::new(cfg.seed);
        let ambient = cfg.heater.ambient_c;
        let mut m = Marlin {
            cfg,
            rng,
            now_s: 0.0,
            rx: VecDeque::new(),
            line: Vec::new(),
            in_comment: false,
            ep_line: Vec::new(),
            last_n: 0,
            queue: VecDeque::new(),
            current: None,
            current_record: None,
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
        };
        m.boot();
        m
    }

    pub fn config(&self) -> &MockConfig {
        &self.cfg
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
        if self.corrupt_next_reply || self.rng.chance(self.cfg.faults.corrupt_out_rate) {
            self.corrupt_next_reply = false;
            if !bytes.is_empty() {
                let i = self.rng.below(bytes.len());
                bytes[i] = b'!' + ((bytes[i] - b' ' + 1 + self.rng.below(90) as u8) % 94);
                self.stats.injected_corrupt_out += 1;
            }
        }
        bytes.push(b'\n');
        self.stats.bytes_sent += bytes.len() as u64;
        self.out.extend_from_slice(&bytes);
    }

    /// Reply bytes produced since the last call.
    pub fn take_output(&mut self) -> Vec<u8> {
        std::mem::take(&mut self.out)
    }

    fn boot(&mut self) {
        for l in BANNER {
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
        self.booting_until_s = self.now_s + boot_s.max(0.0);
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
        self.current_record = None;
        self.planner.clear();
        self.last_n = 0;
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

    /// Runs the firmware up to simulated time `t_s`.
    pub fn advance(&mut self, t_s: f64) {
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

    /// Earliest time something happens by itself.
    pub fn next_event_s(&self) -> f64 {
        let mut t = self.next_autoreport_s;
        if self.now_s < self.frozen_until_s {
            return self.frozen_until_s;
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
            let l = temp_line(&self.heaters);
            self.emit(&l);
            self.next_autoreport_s = self.now_s + self.autoreport_s;
        }
        if self.next_busy_s <= now {
            self.emit(STR_BUSY);
            self.next_busy_s = self.now_s + KEEPALIVE_INTERVAL_S;
        }
        if self.next_heat_report_s <= now {
            let l = format!("{} W:?", temp_line(&self.heaters));
            self.emit(&l);
            self.next_heat_report_s = self.now_s + HEAT_REPORT_INTERVAL_S;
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

    fn ok_text(&self, n: Option<i64>) -> String {
        if !self.cfg.advanced_ok {
            return STR_OK.to_string();
        }
        let p = self.cfg.planner_blocks as i64 - self.planner.len() as i64 - 1;
        let b = self.cfg.queue_size as i64 - self.queue.len() as i64;
        match n {
            Some(n) => format!("{STR_OK} N{n} P{p} B{b}"),
            None => format!("{STR_OK} P{p} B{b}"),
        }
    }

    fn send_ok(&mut self, n: Option<i64>) {
        if self.drop_next_ok {
            self.drop_next_ok = false;
            self.stats.injected_dropped_oks += 1;
            return;
        }
        let t = self.ok_text(n);
        self.emit(&t);
    }

    /// The command at the queue's head has finished: `ok` and dequeue.
    fn finish_command(&mut self) {
        let n = self.queue.front().and_then(|q| q.n);
        self.send_ok(n);
        self.queue.pop_front();
        self.current_record = None;
    }

    /// Reads the receive ring into the command queue, Marlin's get_serial_commands.
    fn read_serial(&mut self) {
        while self.queue.len() < self.cfg.queue_size {
            let Some(c) = self.rx.pop_front() else { return };
            if c == b'\n' || c == b'\r' {
                self.in_comment = false;
                if self.line.is_empty() {
                    continue;
                }
                let l = std::mem::take(&mut self.line);
                self.process_line(l);
                if self.halted || self.now_s < self.frozen_until_s {
                    return;
                }
                continue;
            }
            if c == b';' {
                self.in_comment = true;
            }
            if self.in_comment {
                continue;
            }
            if self.line.len() >= self.cfg.max_cmd_bytes - 1 {
                continue; // Too long: the tail is lost, the checksum will fail.
            }
            self.line.push(c);
        }
    }

    fn line_error(&mut self, err: &str) {
        self.emit(&format!("Error:{err}{}", self.last_n));
        // Marlin flushes the receive buffer after a line error.
        self.stats.rx_flushed_bytes += self.rx.len() as u64;
        self.rx.clear();
        self.line.clear();
        self.in_comment = false;
        self.request_resend();
    }

    fn request_resend(&mut self) {
        self.stats.resends_requested += 1;
        let r = format!("{STR_RESEND}{}", self.last_n + 1);
        self.emit(&r);
        if self.rng.chance(self.cfg.faults.duplicate_resend_rate) || self.dup_next_resend {
            self.dup_next_resend = false;
            self.stats.injected_duplicate_resends += 1;
            self.emit(&r);
        }
        if self.cfg.ok_after_resend {
            self.emit(STR_OK);
        }
    }

    /// Takes the first at-line fault for line `n` that `pred` accepts (each fires once).
    fn take_fault(&mut self, n: i64, pred: impl Fn(&Fault) -> bool) -> Option<Fault> {
        let i = self
            .cfg
            .faults
            .at_line
            .iter()
            .enumerate()
            .position(|(i, (l, f))| *l == n && pred(f) && !self.fired.contains(&i))?;
        self.fired.insert(i);
        Some(self.cfg.faults.at_line[i].1.clone())
    }

    fn corrupt_byte(&mut self, l: &mut [u8]) {
        let i = self.rng.below(l.len());
        let old = l[i];
        let mut new = b'!' + self.rng.below(94) as u8;
        if new == old || new == b';' {
            new = if old == b'#' { b'$' } else { b'#' };
        }
        l[i] = new;
        self.stats.injected_corrupt_in += 1;
    }

    fn process_line(&mut self, mut l: Vec<u8>) {
        self.stats.lines_received += 1;
        let numbered = l.first() == Some(&b'N');
        if numbered && l.len() > 1 {
            let peek_n = strtol(&l[1..]);
            let at = self.take_fault(peek_n, |f| {
                matches!(f, Fault::CorruptIn | Fault::DuplicateResend)
            });
            if at == Some(Fault::DuplicateResend) {
                self.dup_next_resend = true;
            }
            if at.is_some() || self.rng.chance(self.cfg.faults.corrupt_in_rate) {
                self.corrupt_byte(&mut l);
            }
        }
        let mut command: &[u8] = &l;
        let mut n = None;
        if numbered {
            let text = String::from_utf8_lossy(&l).into_owned();
            let is_m110 = text.contains("M110");
            let mut npos = 0usize;
            if let Some(p) = text.get(4..).and_then(|t| t.find('N')).filter(|_| is_m110) {
                npos = p + 4;
            }
            let gcode_n = strtol(&l[npos + 1..]);
            if gcode_n != self.last_n + 1 && !is_m110 {
                self.stats.line_number_errors += 1;
                return self.line_error(STR_ERR_LINE_NO);
            }
            match l.iter().rposition(|&b| b == b'*') {
                Some(apos) => {
                    let cs = l[..apos].iter().fold(0u8, |a, b| a ^ b);
                    if strtol(&l[apos + 1..]) != cs as i64 {
                        self.stats.checksum_errors += 1;
                        return self.line_error(STR_ERR_CHECKSUM_MISMATCH);
                    }
                    command = &l[..apos];
                }
                None => {
                    self.stats.no_checksum_errors += 1;
                    return self.line_error(STR_ERR_NO_CHECKSUM);
                }
            }
            self.last_n = gcode_n;
            n = Some(gcode_n);
            // Skip "N<n> ".
            let sp = command
                .iter()
                .position(|&b| b == b' ')
                .unwrap_or(command.len());
            command = &command[sp..];
        }
        let command = String::from_utf8_lossy(command).trim().to_string();
        if let Some(n) = n {
            let mut faults = Vec::new();
            while let Some(f) = self.take_fault(n, |f| {
                !matches!(f, Fault::CorruptIn | Fault::DuplicateResend)
            }) {
                faults.push(f);
            }
            let p = self.cfg.faults.clone();
            if self.rng.chance(p.drop_ok_rate) {
                faults.push(Fault::DropOk);
            }
            if self.rng.chance(p.silence_rate) {
                faults.push(Fault::Silence { s: p.silence_s });
            }
            if self.rng.chance(p.reset_rate) {
                faults.push(Fault::Reset);
            }
            for f in faults {
                match f {
                    Fault::Reset => {
                        self.reset();
                        return;
                    }
                    Fault::ThermalRunaway => {
                        self.emit(STR_THERMAL_RUNAWAY);
                        self.kill();
                        return;
                    }
                    Fault::Silence { s } => {
                        self.stats.injected_silences += 1;
                        self.frozen_until_s = self.now_s + s;
                    }
                    Fault::DropOk => self.drop_ok_for = Some(n),
                    Fault::CorruptOut => self.corrupt_reply_for = Some(n),
                    Fault::CorruptIn | Fault::DuplicateResend => {}
                }
            }
        }
        if command.is_empty() {
            return;
        }
        self.queue.push_back(Queued { n, command });
    }

    fn start_command(&mut self, q: Queued) {
        let rec = self.record.len();
        self.record.push(Executed {
            n: q.n,
            command: q.command.clone(),
            at_s: self.now_s,
            completed: true,
        });
        self.current_record = Some(rec);
        if q.n.is_some() && q.n == self.drop_ok_for {
            self.drop_ok_for = None;
            self.drop_next_ok = true;
        }
        if q.n.is_some() && q.n == self.corrupt_reply_for {
            self.corrupt_reply_for = None;
            self.corrupt_next_reply = true;
        }
        let cmd = q.command.as_str();
        let code = cmd
            .split_whitespace()
            .next()
            .unwrap_or("")
            .to_ascii_uppercase();
        let valid = code.len() >= 2
            && matches!(code.as_bytes()[0], b'G' | b'M' | b'T')
            && code[1..].bytes().all(|b| b.is_ascii_digit() || b == b'.');
        if !valid {
            self.emit(&format!("echo:Unknown command: \"{cmd}\""));
            self.finish_command();
            return;
        }
        let busy_from_now = self.now_s + KEEPALIVE_INTERVAL_S;
        match code.as_str() {
            "G0" | "G1" | "G2" | "G3" => {
                if let Some(f) = word(cmd, 'F').filter(|f| *f > 0.0) {
                    self.feed_mm_min = f;
                }
                let before = self.pos_mm;
                for (i, a) in ['X', 'Y', 'Z', 'E'].iter().enumerate() {
                    if let Some(v) = word(cmd, *a) {
                        let rel = if i == 3 {
                            self.relative_e
                        } else {
                            self.relative_xyz
                        };
                        self.pos_mm[i] = if rel { self.pos_mm[i] + v } else { v };
                    }
                }
                let d: Vec<f64> = (0..4).map(|i| self.pos_mm[i] - before[i]).collect();
                let xyz = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
                let dist = if xyz > 0.0 { xyz } else { d[3].abs() };
                let duration_s = dist / (self.feed_mm_min / 60.0);
                self.record[rec].completed = duration_s <= 0.0;
                self.current = Some(Running::Planner {
                    duration_s,
                    record: rec,
                });
                self.next_busy_s = busy_from_now;
            }
            "G4" => {
                let s = word(cmd, 'S').unwrap_or(0.0) + word(cmd, 'P').unwrap_or(0.0) / 1000.0;
                self.current = Some(Running::Drain {
                    then_s: s,
                    home: false,
                });
                self.next_busy_s = busy_from_now;
            }
            "G28" => {
                self.current = Some(Running::Drain {
                    then_s: self.cfg.home_s,
                    home: true,
                });
                self.next_busy_s = busy_from_now;
            }
            "G29" => {
                self.current = Some(Running::Drain {
                    then_s: self.cfg.probe_s,
                    home: false,
                });
                self.next_busy_s = busy_from_now;
            }
            "M400" => {
                self.current = Some(Running::Drain {
                    then_s: 0.0,
                    home: false,
                });
                self.next_busy_s = busy_from_now;
            }
            "G90" => {
                self.relative_xyz = false;
                self.relative_e = false;
                self.finish_command();
            }
            "G91" => {
                self.relative_xyz = true;
                self.relative_e = true;
                self.finish_command();
            }
            "M82" => {
                self.relative_e = false;
                self.finish_command();
            }
            "M83" => {
                self.relative_e = true;
                self.finish_command();
            }
            "G92" => {
                let none = !['X', 'Y', 'Z', 'E'].iter().any(|a| has_word(cmd, *a));
                for (i, a) in ['X', 'Y', 'Z', 'E'].iter().enumerate() {
                    if let Some(v) = word(cmd, *a).or(none.then_some(0.0)) {
                        self.pos_mm[i] = v;
                    }
                }
                self.finish_command();
            }
            "M104" | "M140" | "M109" | "M190" => {
                let heater = usize::from(code == "M140" || code == "M190");
                let s = word(cmd, 'S');
                let r = word(cmd, 'R');
                if let Some(t) = s.or(r) {
                    self.heaters[heater].target_c = t;
                }
                if code == "M109" || code == "M190" {
                    self.m108 = false;
                    self.current = Some(Running::Heat {
                        heater,
                        cooling_too: r.is_some() && s.is_none(),
                    });
                    self.next_heat_report_s = self.now_s + HEAT_REPORT_INTERVAL_S;
                } else {
                    self.finish_command();
                }
            }
            "M105" => {
                let l = format!("{STR_OK}{}", temp_line(&self.heaters));
                if self.drop_next_ok {
                    self.drop_next_ok = false;
                    self.stats.injected_dropped_oks += 1;
                } else {
                    self.emit(&l);
                }
                self.queue.pop_front();
            }
            "M155" => {
                self.autoreport_s = word(cmd, 'S').unwrap_or(0.0).max(0.0);
                self.next_autoreport_s = if self.autoreport_s > 0.0 {
                    self.now_s + self.autoreport_s
                } else {
                    f64::INFINITY
                };
                self.finish_command();
            }
            "M115" => {
                self.emit(
                    "FIRMWARE_NAME:Marlin 2.1.2.4 (firmware_mocks) SOURCE_CODE_URL:github.com/MarlinFirmware/Marlin \
                     PROTOCOL_VERSION:1.0 MACHINE_TYPE:Mock EXTRUDER_COUNT:1 UUID:cede2a2f-41a2-4748-9b12-c55c62f367ff",
                );
                for cap in [
                    "Cap:SERIAL_XON_XOFF:0",
                    "Cap:BINARY_FILE_TRANSFER:0",
                    "Cap:EEPROM:0",
                    "Cap:VOLUMETRIC:1",
                    "Cap:AUTOREPORT_POS:0",
                    "Cap:AUTOREPORT_TEMP:1",
                    "Cap:PROGRESS:0",
                    "Cap:PRINT_JOB:1",
                    "Cap:AUTOLEVEL:0",
                    "Cap:Z_PROBE:0",
                    "Cap:SOFTWARE_POWER:0",
                    "Cap:TOGGLE_LIGHTS:0",
                    "Cap:EMERGENCY_PARSER:1",
                    "Cap:HOST_ACTION_COMMANDS:0",
                    "Cap:PROMPT_SUPPORT:0",
                    "Cap:SDCARD:0",
                    "Cap:THERMAL_PROTECTION:1",
                ] {
                    if cap == "Cap:EMERGENCY_PARSER:1" && !self.cfg.emergency_parser {
                        self.emit("Cap:EMERGENCY_PARSER:0");
                    } else {
                        self.emit(cap);
                    }
                }
                self.finish_command();
            }
            "M112" => self.kill(),
            _ => self.finish_command(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(n: i64, c: &str) -> String {
        let body = format!("N{n} {c}");
        let cs = body.bytes().fold(0u8, |a, b| a ^ b);
        format!("{body}*{cs}\n")
    }

    fn feed(m: &mut Marlin, s: &str) {
        for b in s.bytes() {
            m.receive_byte(b);
        }
    }

    fn run(m: &mut Marlin, s: &str, t: f64) -> String {
        feed(m, s);
        m.advance(t);
        String::from_utf8(m.take_output()).unwrap()
    }

    fn fresh(cfg: MockConfig) -> Marlin {
        let mut m = Marlin::new(cfg);
        m.take_output();
        m
    }

    #[test]
    fn banner_and_plain_ok() {
        let mut m = Marlin::new(MockConfig::default());
        let out = String::from_utf8(m.take_output()).unwrap();
        assert!(out.starts_with("start\necho:Marlin"));
        assert_eq!(run(&mut m, "N0 M110 N0*125\n", 0.0), "ok\n");
        assert_eq!(
            run(&mut m, &frame(1, "G28"), 10.0),
            "echo:busy: processing\necho:busy: processing\necho:busy: processing\nok\n"
        );
        assert_eq!(m.record()[1].command, "G28");
        assert_eq!(m.record()[1].n, Some(1));
    }

    #[test]
    fn errors_and_resend_texts() {
        let mut m = fresh(MockConfig::default());
        assert_eq!(run(&mut m, "N0 M110 N0*125\n", 0.0), "ok\n");
        assert_eq!(
            run(&mut m, "N1 G28*19\n", 0.0),
            "Error:checksum mismatch, Last Line: 0\nResend: 1\nok\n"
        );
        assert_eq!(
            run(&mut m, &frame(2, "G28"), 0.0),
            "Error:Line Number is not Last Line Number+1, Last Line: 0\nResend: 1\nok\n"
        );
        assert_eq!(
            run(&mut m, "N1 G28\n", 0.0),
            "Error:No Checksum with line number, Last Line: 0\nResend: 1\nok\n"
        );
        assert_eq!(
            run(&mut m, &frame(1, "M105"), 0.0),
            "ok T:20.00 /0.00 B:20.00 /0.00 @:0 B@:0\n"
        );
    }

    #[test]
    fn advanced_ok_reports_slots() {
        let mut m = fresh(MockConfig {
            advanced_ok: true,
            ..MockConfig::default()
        });
        assert_eq!(run(&mut m, "N0 M110 N0*125\n", 0.0), "ok N0 P15 B3\n");
        assert_eq!(run(&mut m, &frame(1, "G1 X10 F600"), 0.0), "ok N1 P14 B3\n");
        assert_eq!(run(&mut m, "M400\n", 1.0), "ok P15 B3\n");
    }

    #[test]
    fn moves_are_timed_and_queue_is_bounded() {
        let mut m = fresh(MockConfig {
            planner_blocks: 2,
            ..MockConfig::default()
        });
        // Planner holds one move: the second waits for the first (10 mm at 10 mm/s).
        let out = run(
            &mut m,
            &format!("{}{}", frame(1, "G1 X10 F600"), frame(2, "G1 X20")),
            0.5,
        );
        assert_eq!(out, "ok\n");
        assert_eq!(run(&mut m, "", 1.0), "ok\n");
        assert!(m.record()[0].completed);
        assert!(!m.record()[1].completed);
        m.advance(2.0);
        assert!(m.record()[1].completed);
    }

    #[test]
    fn heater_m109_reports_and_finishes() {
        let mut m = fresh(MockConfig::default());
        // 20 → 199 °C at 2 °C/s: 89.5 s.
        let out = run(&mut m, &frame(1, "M109 S200"), 89.0);
        assert_eq!(out.lines().filter(|l| l.ends_with("W:?")).count(), 89);
        assert!(!out.contains("ok"));
        assert!(
            out.starts_with(" T:22.00 /200.00 B:20.00 /0.00 @:127 B@:0 W:?\n"),
            "{out}"
        );
        assert_eq!(run(&mut m, "", 90.0), "ok\n");
    }

    #[test]
    fn rx_overflow_drops_bytes() {
        let mut m = fresh(MockConfig::default());
        let long: String = (1..=20).map(|n| frame(n, "G1 X1 Y1 F1200")).collect();
        feed(&mut m, &long);
        assert_eq!(m.rx_len(), 127);
        assert!(m.stats().rx_overflow_bytes > 0);
    }

    #[test]
    fn m112_kills_at_once_and_reset_prints_start() {
        let mut m = fresh(MockConfig::default());
        feed(&mut m, &frame(1, "M109 S200"));
        m.advance(1.0);
        m.take_output();
        assert_eq!(
            run(&mut m, "M112\n", 1.5),
            "Error:Printer halted. kill() called!\n"
        );
        assert!(m.is_halted());
        assert_eq!(run(&mut m, &frame(2, "G28"), 2.0), "");
        m.reset();
        let out = String::from_utf8(m.take_output()).unwrap();
        assert!(out.starts_with("start\n"));
        // The line numbering restarted: N1 is accepted again.
        let out = run(&mut m, &frame(1, "G28"), 10.0);
        assert!(out.ends_with("echo:busy: processing\nok\n"), "{out}");
        assert_eq!(m.record().last().unwrap().n, Some(1));
    }

    #[test]
    fn m115_capabilities() {
        let mut m = fresh(MockConfig::default());
        let out = run(&mut m, "M115\n", 0.0);
        assert!(out.starts_with("FIRMWARE_NAME:Marlin"));
        assert!(out.contains("\nCap:AUTOREPORT_TEMP:1\n"));
        assert!(out.ends_with("ok\n"));
    }

    #[test]
    fn faults_at_lines() {
        let mut m = fresh(MockConfig {
            faults: FaultPlan {
                at_line: vec![
                    (1, Fault::DuplicateResend),
                    (2, Fault::DropOk),
                    (3, Fault::Silence { s: 5.0 }),
                    (5, Fault::Reset),
                ],
                ..FaultPlan::default()
            },
            ..MockConfig::default()
        });
        let out = run(&mut m, &frame(1, "M400"), 0.0);
        assert!(out.starts_with("Error:"), "{out}");
        assert!(
            out.ends_with(", Last Line: 0\nResend: 1\nResend: 1\nok\n"),
            "{out}"
        );
        // The fault fires once: the resent line is taken.
        assert_eq!(run(&mut m, &frame(1, "M400"), 0.0), "ok\n");
        assert_eq!(run(&mut m, &frame(2, "M400"), 0.0), "");
        assert_eq!(m.record().last().unwrap().n, Some(2));
        // Silent for 5 s from line 3: nothing read or answered until then.
        assert_eq!(
            run(
                &mut m,
                &format!("{}{}", frame(3, "M400"), frame(4, "M400")),
                4.9
            ),
            ""
        );
        assert_eq!(run(&mut m, "", 5.1), "ok\nok\n");
        let out = run(&mut m, &frame(5, "M400"), 6.0);
        assert!(out.starts_with("start\n"), "{out}");
        assert_eq!(m.stats().resets, 1);
        assert!(!m.record().iter().any(|e| e.n == Some(5)));
    }
}
