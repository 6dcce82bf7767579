//! The sender's settings and timers.

use crate::gcode::Command;

/// Timer settings, s. `scaled` divides the printer-side ones, for a mock
/// printer running faster than real time.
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
    /// The shortest silence after which a missing `ok` is probed with a poke
    /// (the wait is otherwise a small multiple of the measured round trip).
    pub quick_poke_min_s: f64,
    /// The longest such wait: a lost `ok` never costs more than this.
    pub quick_poke_max_s: f64,
    /// How long a retransmission waits at most for the `ok` that closes an
    /// error block before it goes anyway (a multiple of the round trip, at most this).
    pub block_ok_max_s: f64,
    /// How long the cancel sequence may take before the sender gives up on it.
    pub cancel_s: f64,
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
            quick_poke_min_s: 0.01,
            quick_poke_max_s: 0.25,
            block_ok_max_s: 0.05,
            cancel_s: 120.0,
        }
    }
}

impl Timeouts {
    /// Every printer-side wait divided by `factor` (a non-positive or
    /// non-finite factor is taken as 1). The boot after a DTR reset runs in
    /// real time, and the short waits are link latency, so they are kept.
    pub fn scaled(&self, factor: f64) -> Timeouts {
        let f = if factor.is_finite() && factor > 0.0 {
            factor
        } else {
            1.0
        };
        Timeouts {
            link_s: self.link_s / f,
            ok_s: self.ok_s / f,
            home_s: self.home_s / f,
            probe_s: self.probe_s / f,
            heat_s: self.heat_s / f,
            drain_s: self.drain_s / f,
            cancel_s: self.cancel_s / f,
            ..self.clone()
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
            self.drain_s + c.get('P').unwrap_or(0.0) / 1000.0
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
    /// Whether the firmware sends `ok` after `Resend:`; `None` learns it
    /// (`rs` is never followed by one; a `Resend:` is, until two misses in a row).
    pub ok_after_resend: Option<bool>,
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
            temp_report_s: Some(2),
        }
    }
}
