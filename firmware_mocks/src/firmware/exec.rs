//! What commands do, and the `ok` and temperature texts of each dialect.

use super::*;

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

impl Firmware {
    /// Heater power as Marlin reports it (`@:`).
    fn power(h: &Heater) -> u8 {
        if h.target_c > h.temp_c + 0.01 { 127 } else { 0 }
    }

    /// The temperature report: the answer to M105 (`ok …`) or an auto-report.
    pub(super) fn temp_report(&self, as_ok: bool) -> String {
        let [h, b] = self.heaters;
        let (hp, bp) = (Self::power(&h), Self::power(&b));
        let body = match self.cfg.dialect {
            Dialect::Prusa => format!(
                "T:{:.1} /{:.1} B:{:.1} /{:.1} T0:{:.1} /{:.1} @:{hp} B@:{bp} P:0.0 A:25.0",
                h.temp_c, h.target_c, b.temp_c, b.target_c, h.temp_c, h.target_c
            ),
            Dialect::RepRap => format!(
                "T:{:.1} /{:.1} B:{:.1} /{:.1}",
                h.temp_c, h.target_c, b.temp_c, b.target_c
            ),
            Dialect::Repetier => format!(
                "T:{:.2} /{:.0} B:{:.2} /{:.0} B@:{bp} @:{hp}",
                h.temp_c, h.target_c, b.temp_c, b.target_c
            ),
            Dialect::Smoothie => format!(
                "T:{:.1} /{:.1} @{hp} B:{:.1} /{:.1} @{bp}",
                h.temp_c, h.target_c, b.temp_c, b.target_c
            ),
            Dialect::Klipper => format!(
                "B:{:.1} /{:.1} T0:{:.1} /{:.1}",
                b.temp_c, b.target_c, h.temp_c, h.target_c
            ),
            _ => format!(
                "T:{:.2} /{:.2} B:{:.2} /{:.2} @:{hp} B@:{bp}",
                h.temp_c, h.target_c, b.temp_c, b.target_c
            ),
        };
        match (as_ok, self.cfg.dialect) {
            // Repetier acknowledged M105 on receipt; the report comes alone.
            (true, Dialect::Repetier) | (false, Dialect::Repetier | Dialect::Prusa) => body,
            (true, _) => format!("{STR_OK} {body}"),
            (false, _) => format!(" {body}"),
        }
    }

    /// What M109/M190 print each second while waiting (`None`: silent).
    pub(super) fn heat_report(&self) -> Option<String> {
        let [h, b] = self.heaters;
        let bed = matches!(self.current, Some(Running::Heat { heater: 1, .. }));
        match self.cfg.dialect {
            Dialect::RepRap => None,
            Dialect::Prusa if bed => Some(format!("T:{:.1} E:0 B:{:.1}", h.temp_c, b.temp_c)),
            Dialect::Prusa => Some(format!("T:{:.1} E:0 W:?", h.temp_c)),
            Dialect::Marlin2 | Dialect::Marlin2NoOk | Dialect::Marlin1 | Dialect::HostSim => {
                Some(format!("{} W:?", self.temp_report(false)))
            }
            _ => Some(self.temp_report(false).trim().to_string()),
        }
    }

    pub(super) fn ok_text(&self, n: Option<i64>) -> String {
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

    /// Sends an `ok` unless the fault plan drops it.
    pub(super) fn send_ok_text(&mut self, t: String) {
        if self.drop_next_ok {
            self.drop_next_ok = false;
            self.stats.injected_dropped_oks += 1;
            return;
        }
        self.emit(&t);
    }

    /// The command at the queue's head has finished: `ok` and dequeue.
    pub(super) fn finish_command(&mut self) {
        let n = self.queue.front().and_then(|q| q.n);
        if self.cfg.dialect != Dialect::Repetier {
            let t = self.ok_text(n);
            self.send_ok_text(t);
        }
        self.queue.pop_front();
    }

    pub(super) fn start_command(&mut self, q: Queued) {
        let rec = self.record.len();
        self.record.push(Executed {
            n: q.n,
            command: q.command.clone(),
            at_s: self.now_s,
            completed: true,
            discarded: false,
        });
        self.last_queue_head_n = q.n;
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
            let msg = match self.cfg.dialect {
                Dialect::Klipper => format!("// Unknown command:\"{cmd}\""),
                _ => format!("echo:Unknown command: \"{cmd}\""),
            };
            self.emit(&msg);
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
                // Answered with the temperatures on the `ok` line (Repetier: already acknowledged).
                let l = self.temp_report(true);
                if self.drop_next_ok && self.cfg.dialect != Dialect::Repetier {
                    self.drop_next_ok = false;
                    self.stats.injected_dropped_oks += 1;
                } else {
                    self.emit(&l);
                }
                self.queue.pop_front();
            }
            "M155" if self.cfg.dialect.has_autoreport() => {
                self.autoreport_s = word(cmd, 'S').unwrap_or(0.0).max(0.0);
                self.next_autoreport_s = if self.autoreport_s > 0.0 {
                    self.now_s + self.autoreport_s
                } else {
                    f64::INFINITY
                };
                self.finish_command();
            }
            "M115" => {
                for l in self.cfg.dialect.m115() {
                    if l == "Cap:EMERGENCY_PARSER:1" && !self.cfg.emergency_parser {
                        self.emit("Cap:EMERGENCY_PARSER:0");
                    } else {
                        self.emit(&l);
                    }
                }
                if self.cfg.dialect == Dialect::Klipper {
                    self.send_ok_text(format!(
                        "{STR_OK} FIRMWARE_NAME:Klipper FIRMWARE_VERSION:v0.12.0"
                    ));
                    self.queue.pop_front();
                } else {
                    self.finish_command();
                }
            }
            "M112" => self.kill(),
            _ => self.finish_command(),
        }
    }
}
