//! Reading the serial line into the command queue, and how each dialect
//! checks a line and asks for it again (see [`crate::dialect`] for sources).

use super::*;

/// Parses a signed integer at the start of `s` the way `strtol` does (0 when none).
pub(super) fn strtol(s: &[u8]) -> i64 {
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

fn xor(b: &[u8]) -> u8 {
    b.iter().fold(0u8, |a, c| a ^ c)
}

/// A numbered line split the way Marlin splits it.
struct Framed<'a> {
    n: i64,
    /// The bytes before `*`, when there is one.
    body: Option<&'a [u8]>,
    checksum: Option<i64>,
}

fn framed(l: &[u8]) -> Framed<'_> {
    let n = strtol(&l[1..]);
    match l.iter().rposition(|&b| b == b'*') {
        Some(a) => Framed {
            n,
            body: Some(&l[..a]),
            checksum: Some(strtol(&l[a + 1..])),
        },
        None => Framed {
            n,
            body: None,
            checksum: None,
        },
    }
}

/// The command text of a numbered line: after `N<n> `, before `*`.
fn command_of(l: &[u8]) -> String {
    let end = l.iter().rposition(|&b| b == b'*').unwrap_or(l.len());
    let body = &l[..end];
    let sp = body.iter().position(|&b| b == b' ').unwrap_or(body.len());
    String::from_utf8_lossy(&body[sp..]).trim().to_string()
}

impl Firmware {
    /// Reads the receive ring into the command queue, Marlin's get_serial_commands.
    pub(super) fn read_serial(&mut self) {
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

    /// Marlin's line error: the error text, the receive buffer emptied, the request.
    fn line_error(&mut self, err: &str) {
        match self.cfg.dialect {
            Dialect::HostSim => {
                let e = match err {
                    STR_ERR_CHECKSUM_MISMATCH => "Error: Checksum mismatch".to_string(),
                    STR_ERR_NO_CHECKSUM => "Error: Missing checksum".to_string(),
                    _ => format!(
                        "Error: expected line {} got {}",
                        self.last_n + 1,
                        self.peek_n()
                    ),
                };
                self.emit(&e);
            }
            Dialect::Repetier => {
                let e = match err {
                    STR_ERR_CHECKSUM_MISMATCH => "Error:Wrong checksum".to_string(),
                    STR_ERR_NO_CHECKSUM => "Error:Missing checksum".to_string(),
                    _ => format!(
                        "Error:expected line {} got {}",
                        self.last_n + 1,
                        self.peek_n()
                    ),
                };
                self.emit(&e);
            }
            // Smoothieware sends only its `rs`.
            Dialect::Smoothie => {}
            _ => {
                let e = format!("Error:{err}{}", self.last_n);
                self.emit(&e);
            }
        }
        if self.cfg.dialect != Dialect::Smoothie {
            self.stats.rx_flushed_bytes += self.rx.len() as u64;
            self.rx.clear();
            self.line.clear();
            self.in_comment = false;
        }
        self.request_resend(self.last_n + 1);
    }

    /// The number of the line being rejected (for error texts that name it).
    fn peek_n(&self) -> i64 {
        self.rejected_n
    }

    pub(super) fn request_resend(&mut self, k: i64) {
        self.stats.resends_requested += 1;
        let r = match self.cfg.dialect {
            Dialect::RepRap => format!("rs {k}"),
            Dialect::Smoothie => format!("rs N{k}"),
            Dialect::Repetier | Dialect::HostSim => format!("Resend:{k}"),
            _ => format!("Resend: {k}"),
        };
        if self.cfg.dialect == Dialect::Repetier {
            self.skip_budget = REPETIER_SKIP_AFTER_RESEND;
            self.emit("");
        }
        self.emit(&r);
        if self.rng.chance(self.cfg.faults.duplicate_resend_rate) || self.dup_next_resend {
            self.dup_next_resend = false;
            self.stats.injected_duplicate_resends += 1;
            self.emit(&r);
        }
        if self.cfg.dialect.ok_after_resend() {
            let ok = if self.cfg.dialect == Dialect::Marlin1 && self.cfg.advanced_ok {
                // ok_to_send() reads N from the command at the queue's read index.
                let head = self
                    .queue
                    .front()
                    .and_then(|q| q.n)
                    .or(self.last_queue_head_n);
                self.ok_text(head)
            } else {
                STR_OK.to_string()
            };
            self.emit(&ok);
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
        let star = l.iter().rposition(|&b| b == b'*');
        let (lo, hi) = if self.cfg.faults.corrupt_framing {
            (0, l.len())
        } else {
            (1, star.unwrap_or(l.len()))
        };
        if hi <= lo {
            return;
        }
        let i = lo + self.rng.below(hi - lo);
        let old = l[i];
        let mut new = b'!' + self.rng.below(94) as u8;
        if new == old || new == b';' || (!self.cfg.faults.corrupt_framing && new == b'*') {
            new = if old == b'#' { b'$' } else { b'#' };
        }
        l[i] = new;
        self.stats.injected_corrupt_in += 1;
    }

    fn process_line(&mut self, mut l: Vec<u8>) {
        self.stats.lines_received += 1;
        if self.trace {
            eprintln!("{:10.4} fw: {}", self.now_s, String::from_utf8_lossy(&l));
        }
        if self.cfg.dialect.sends_wait() {
            self.next_wait_s = self.now_s + WAIT_INTERVAL_S;
        }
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
                if self.trace {
                    eprintln!(
                        "{:10.4} fw: corrupted to {}",
                        self.now_s,
                        String::from_utf8_lossy(&l)
                    );
                }
            }
        }
        // Corruption may have turned the `N` into something else.
        let numbered = l.first() == Some(&b'N') && l.len() > 1;
        let accepted = match self.cfg.dialect {
            Dialect::RepRap => self.check_reprap(&l, numbered),
            Dialect::Smoothie => self.check_smoothie(&l, numbered),
            Dialect::Klipper => Some(numbered.then(|| strtol(&l[1..]))),
            Dialect::Repetier => self.check_repetier(&l, numbered),
            _ => self.check_marlin(&l, numbered),
        };
        let Some(n) = accepted else { return };
        let command = if numbered {
            command_of(&l)
        } else {
            String::from_utf8_lossy(&l).trim().to_string()
        };
        self.accept(n, command);
    }

    /// Marlin 1.1/2.x, Prusa and the host simulator. `Some(n)` when taken.
    fn check_marlin(&mut self, l: &[u8], numbered: bool) -> Option<Option<i64>> {
        if !numbered {
            let stray_star = self.cfg.dialect == Dialect::Prusa && l.contains(&b'*');
            if stray_star {
                self.emit(&format!(
                    "Error:No Line Number with checksum, Last Line: {}",
                    self.last_n
                ));
                self.request_resend(self.last_n + 1);
                return None;
            }
            return Some(None);
        }
        let text = String::from_utf8_lossy(l).into_owned();
        let f = framed(l);
        self.rejected_n = f.n;
        let is_m110 = if self.cfg.dialect == Dialect::Prusa {
            // Prusa: `M110` right after the line number.
            let rest = text[1..].trim_start_matches(|c: char| c.is_ascii_digit() || c == '-');
            rest.trim_start().starts_with("M110")
        } else {
            text.contains("M110")
        };
        let mut gcode_n = f.n;
        if is_m110 && let Some(p) = text.get(4..).and_then(|t| t.find('N')) {
            gcode_n = strtol(&l[p + 5..]);
        }
        if self.cfg.dialect == Dialect::HostSim {
            // virtual.py checks the checksum before the number.
            if let (Some(body), Some(cs)) = (f.body, f.checksum)
                && cs != i64::from(xor(body))
            {
                self.stats.checksum_errors += 1;
                self.line_error(STR_ERR_CHECKSUM_MISMATCH);
                return None;
            }
        }
        if gcode_n != self.last_n + 1 && !is_m110 {
            if self.trace {
                eprintln!(
                    "fw: line number {gcode_n} after {} in {text:?}",
                    self.last_n
                );
            }
            self.stats.line_number_errors += 1;
            self.line_error(STR_ERR_LINE_NO);
            return None;
        }
        match (f.body, f.checksum) {
            (Some(body), Some(cs)) => {
                if cs != i64::from(xor(body)) {
                    self.stats.checksum_errors += 1;
                    self.line_error(STR_ERR_CHECKSUM_MISMATCH);
                    return None;
                }
            }
            _ => {
                if self.cfg.dialect != Dialect::HostSim {
                    self.stats.no_checksum_errors += 1;
                    self.line_error(STR_ERR_NO_CHECKSUM);
                    return None;
                }
            }
        }
        self.last_n = gcode_n;
        if self.cfg.dialect == Dialect::HostSim
            && !is_m110
            && self.rng.chance(self.cfg.faults.discard_rate)
        {
            // resend_ratio: the line was counted, then thrown away.
            self.stats.injected_discards += 1;
            self.record.push(Executed {
                n: Some(gcode_n),
                command: command_of(l),
                at_s: self.now_s,
                completed: false,
                discarded: true,
            });
            self.emit("Error: Checksum mismatch");
            self.request_resend(gcode_n + 1);
            return None;
        }
        Some(Some(gcode_n))
    }

    /// RepRapFirmware 2.x: a checksum, if any, must match; numbers are not checked.
    fn check_reprap(&mut self, l: &[u8], numbered: bool) -> Option<Option<i64>> {
        if !numbered {
            return Some(None);
        }
        let f = framed(l);
        if let (Some(body), Some(cs)) = (f.body, f.checksum)
            && cs != i64::from(xor(body))
        {
            self.stats.checksum_errors += 1;
            self.request_resend(f.n);
            return None;
        }
        self.last_n = f.n;
        Some(Some(f.n))
    }

    /// Smoothieware: `rs N<next>` for a bad checksum or number; M110 takes the line's N.
    fn check_smoothie(&mut self, l: &[u8], numbered: bool) -> Option<Option<i64>> {
        if !numbered {
            return Some(None);
        }
        let f = framed(l);
        if command_of(l).starts_with("M110") {
            self.last_n = f.n;
            self.emit(STR_OK);
            return None;
        }
        let bad_cs = matches!((f.body, f.checksum), (Some(b), Some(cs)) if cs != i64::from(xor(b)));
        if bad_cs || f.n != self.last_n + 1 {
            if bad_cs {
                self.stats.checksum_errors += 1;
            } else {
                self.stats.line_number_errors += 1;
            }
            self.line_error(STR_ERR_LINE_NO);
            return None;
        }
        self.last_n = f.n;
        Some(Some(f.n))
    }

    /// Repetier: repeats and, after a request, wrong numbers are skipped with `skip n` + `ok`.
    fn check_repetier(&mut self, l: &[u8], numbered: bool) -> Option<Option<i64>> {
        if !numbered {
            return Some(None);
        }
        let f = framed(l);
        self.rejected_n = f.n;
        match (f.body, f.checksum) {
            (Some(body), Some(cs)) if cs == i64::from(xor(body)) => {}
            (Some(_), Some(_)) => {
                self.stats.checksum_errors += 1;
                self.line_error(STR_ERR_CHECKSUM_MISMATCH);
                return None;
            }
            _ => {
                self.stats.no_checksum_errors += 1;
                self.line_error(STR_ERR_NO_CHECKSUM);
                return None;
            }
        }
        if command_of(l).starts_with("M110") {
            self.last_n = f.n;
            self.emit(STR_OK);
            self.skip_budget = -1;
            return None;
        }
        if f.n != self.last_n + 1 {
            let behind = self.last_n - f.n;
            if (0..REPETIER_REPEAT_WINDOW).contains(&behind) || self.skip_budget >= 0 {
                if !(0..REPETIER_REPEAT_WINDOW).contains(&behind) {
                    self.skip_budget -= 1;
                }
                self.stats.lines_skipped += 1;
                self.emit(&format!("skip {}", f.n));
                self.emit(STR_OK);
            } else {
                self.stats.line_number_errors += 1;
                self.line_error(STR_ERR_LINE_NO);
            }
            return None;
        }
        self.last_n = f.n;
        self.skip_budget = -1;
        Some(Some(f.n))
    }

    /// A line was taken: at-line and random faults, then the queue.
    fn accept(&mut self, n: Option<i64>, command: String) {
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
        if self.cfg.dialect == Dialect::Repetier {
            // ACK_WITH_LINENUMBER: acknowledged when queued.
            if n.is_some() && n == self.drop_ok_for {
                self.drop_ok_for = None;
                self.drop_next_ok = true;
            }
            if n.is_some() && n == self.corrupt_reply_for {
                self.corrupt_reply_for = None;
                self.corrupt_next_reply = true;
            }
            let ok = match n {
                Some(n) => format!("{STR_OK} {n}"),
                None => STR_OK.to_string(),
            };
            self.send_ok_text(ok);
        }
        self.queue.push_back(Queued { n, command });
    }
}
