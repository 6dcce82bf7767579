//! Firmware dialects: how each family answers on the serial line, as read in
//! its source (paths below are in each project's repository).
//!
//! | dialect | line check | bad line | after the request | `ok` |
//! |---|---|---|---|---|
//! | `marlin2` | strict | `Error:checksum mismatch, Last Line: L` / `Resend: L+1` | `ok` | when done; `ok N P B` with ADVANCED_OK |
//! | `marlin2-no-ok` | strict | same | nothing | same |
//! | `marlin1` | strict | same | `ok`, with ADVANCED_OK `ok N<n> P B` naming the queue's head (early or stale) | same |
//! | `prusa` | strict | same texts | `ok` | when done, plain only |
//! | `reprap` | checksum only | `rs <n as received>` | nothing | when done |
//! | `repetier` | strict, repeats skipped | `Error:Wrong checksum` / blank / `Resend:L+1` | `ok` | `ok <n>` on receipt |
//! | `smoothie` | strict | `rs N<L+1>` (no error text) | nothing | when done, CRLF |
//! | `klipper` | none | — | — | when done |
//! | `host-sim` | strict | `Error: Checksum mismatch` / `Resend:L+1` | `ok` | when done |
//!
//! - **Marlin 2.1** (`Marlin/src/gcode/queue.cpp`): `gcode_line_error` prints the
//!   error with `last_N`, empties the receive buffer and calls
//!   `flush_and_request_resend`: `Resend: <last_N+1>` then `ok`. `ok_to_send`
//!   prints `ok` or, with ADVANCED_OK, `ok N<n> P<planner free> B<queue free>`.
//!   `echo:busy: processing` every 2 s inside a long command.
//! - **Marlin 2.0.x without `ok`**: builds whose `flush_and_request_resend`
//!   prints only the `Resend:` line.
//! - **Marlin 1.1.9** (`Marlin/Marlin_main.cpp`): `FlushSerialRequestResend`
//!   calls `ok_to_send()`, which with ADVANCED_OK reads the line number from
//!   the command at the queue's read index: the `ok` after a resend request
//!   names a line that is still queued (early) or one long done (stale).
//! - **Prusa-Firmware 3.x** (`Firmware/cmdqueue.cpp`, `Marlin_main.cpp`):
//!   Marlin's texts, `Resend: N` + `ok`; `M110` counts only right after the
//!   line number; no ADVANCED_OK; M109 reports `T:20.1 E:0 W:?`, M190
//!   `T:20.1 E:0 B:60.0`; M105 answers `ok T:… /… B:… /… T0:… /… @:0 B@:0 P:0.0 A:25.0`.
//! - **RepRapFirmware 2.x** in Marlin emulation (`src/GCodes/GCodeBuffer.cpp`,
//!   `GCodes.cpp` `HandleReply`): a numbered line whose checksum fails is
//!   replaced by `M998 P<its number>`, answered `rs <number>` and nothing else;
//!   line numbers are not checked for sequence and a line without checksum is
//!   run as it is; silent while M109 waits; M105 `ok T:20.0 /0.0 B:20.0 /0.0`.
//! - **Repetier-Firmware 1.0** (`src/ArduinoAVR/Repetier/gcode.cpp`):
//!   `ok <n>` as soon as a line is queued (`ACK_WITH_LINENUMBER`);
//!   `requestResend` empties the buffer and prints a blank line, `Resend:<n>`
//!   and `ok`; a line already seen (within 40) gets `skip <n>` + `ok`, and for
//!   14 lines after a resend request wrong numbers are skipped the same way;
//!   `wait` every second when idle; temperatures as `T:20.00 /0 B:20.00 /0 B@:0 @:0`.
//! - **Smoothieware** (`src/modules/communication/GcodeDispatch.cpp`): a bad
//!   checksum or line number gets `rs N<currentline+1>` and nothing else; the
//!   receive buffer is not emptied, so lines already on the wire each get one;
//!   `ok` and every reply end in CRLF; `M110` takes the line's own number.
//! - **Klipper** (`klippy/gcode.py`, the `/tmp/printer` pseudo-terminal):
//!   line numbers and checksums are ignored (stripped), `ok` after each
//!   command, errors as `!! …`, M105 `ok B:20.0 /0.0 T0:20.0 /0.0`, M115
//!   `ok FIRMWARE_NAME:Klipper …`; moves are acknowledged at once (deep queue).
//! - **OctoPrint's virtual printer** (`octoprint/plugins/virtual_printer/virtual.py`):
//!   strict line numbers (`Error: expected line E got A`), `Resend:N` + `ok`,
//!   `wait` every second when idle, and its `resend_ratio` noise
//!   ([`crate::FaultPlan::discard_rate`]): a line that passed the number
//!   check is discarded after its number was counted, answered
//!   `Error: Checksum mismatch` / `Resend:<n+1>` / `ok` — a request for the
//!   line after it, which the host has not sent yet. The line is lost by the
//!   simulator's design; the mock records it as discarded.

/// A firmware family the mock answers as.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Dialect {
    #[default]
    Marlin2,
    Marlin2NoOk,
    Marlin1,
    Prusa,
    RepRap,
    Repetier,
    Smoothie,
    Klipper,
    HostSim,
}

impl Dialect {
    pub const ALL: [Dialect; 9] = [
        Dialect::Marlin2,
        Dialect::Marlin2NoOk,
        Dialect::Marlin1,
        Dialect::Prusa,
        Dialect::RepRap,
        Dialect::Repetier,
        Dialect::Smoothie,
        Dialect::Klipper,
        Dialect::HostSim,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Dialect::Marlin2 => "marlin2",
            Dialect::Marlin2NoOk => "marlin2-no-ok",
            Dialect::Marlin1 => "marlin1",
            Dialect::Prusa => "prusa",
            Dialect::RepRap => "reprap",
            Dialect::Repetier => "repetier",
            Dialect::Smoothie => "smoothie",
            Dialect::Klipper => "klipper",
            Dialect::HostSim => "host-sim",
        }
    }

    pub fn from_name(s: &str) -> Option<Dialect> {
        Dialect::ALL.into_iter().find(|d| d.name() == s)
    }

    /// Every name, comma-separated, for help texts and errors.
    pub fn names() -> String {
        Dialect::ALL.map(Dialect::name).join(", ")
    }

    pub(crate) fn is_marlin(self) -> bool {
        matches!(
            self,
            Dialect::Marlin2 | Dialect::Marlin2NoOk | Dialect::Marlin1
        )
    }

    /// Whether ADVANCED_OK exists in this firmware (the simulator's default
    /// `okFormatString` is a plain `ok`).
    pub(crate) fn has_advanced_ok(self) -> bool {
        self.is_marlin()
    }

    pub(crate) fn eol(self) -> &'static str {
        if self == Dialect::Smoothie {
            "\r\n"
        } else {
            "\n"
        }
    }

    /// What the board prints when it boots. RepRapFirmware and Smoothieware
    /// boards are USB devices that vanish on a reset; Klipper's host process
    /// keeps its pseudo-terminal: none of them prints a banner.
    pub(crate) fn banner(self) -> &'static [&'static str] {
        match self {
            Dialect::Marlin2 | Dialect::Marlin2NoOk => &[
                "start",
                "echo:Marlin 2.1.2.4 (firmware_mocks)",
                "echo: Last Updated: 2024-07-01 | Author: (firmware_mocks)",
                "echo: Free Memory: 2456  PlannerBufferBytes: 1232",
            ],
            Dialect::Marlin1 => &[
                "start",
                "echo:Marlin 1.1.9",
                "echo: Free Memory: 1712  PlannerBufferBytes: 1232",
            ],
            Dialect::Prusa => &[
                "start",
                "echo: 3.13.2-7080",
                "echo: Free Memory: 1421  PlannerBufferBytes: 1392",
            ],
            Dialect::Repetier => &["start", "Info:External Reset"],
            Dialect::HostSim => &["start"],
            Dialect::RepRap | Dialect::Smoothie | Dialect::Klipper => &[],
        }
    }

    /// Whether the board prints nothing when it boots (its reset shows as a
    /// vanished USB device, or not at all).
    pub fn banner_less(self) -> bool {
        self.banner().is_empty()
    }

    /// Whether `ok` follows a resend request.
    pub(crate) fn ok_after_resend(self) -> bool {
        !matches!(
            self,
            Dialect::Marlin2NoOk | Dialect::RepRap | Dialect::Smoothie
        )
    }

    /// Sends busy keepalives (`echo:busy: processing`, Repetier's `busy:processing`).
    pub(crate) fn busy_text(self) -> Option<&'static str> {
        match self {
            Dialect::Marlin2 | Dialect::Marlin2NoOk | Dialect::Marlin1 | Dialect::Prusa => {
                Some("echo:busy: processing")
            }
            Dialect::Repetier => Some("busy:processing"),
            _ => None,
        }
    }

    /// Prints `wait` every second while idle.
    pub(crate) fn sends_wait(self) -> bool {
        matches!(self, Dialect::Repetier | Dialect::HostSim)
    }

    /// Answers M155 (temperature auto-report).
    pub(crate) fn has_autoreport(self) -> bool {
        matches!(
            self,
            Dialect::Marlin2
                | Dialect::Marlin2NoOk
                | Dialect::Marlin1
                | Dialect::Prusa
                | Dialect::Repetier
                | Dialect::HostSim
        )
    }

    /// The M115 answer, without the `ok`.
    pub(crate) fn m115(self) -> Vec<String> {
        let caps = |temp: bool| {
            [
                ("SERIAL_XON_XOFF", false),
                ("EEPROM", false),
                ("AUTOREPORT_TEMP", temp),
                ("PROGRESS", false),
                ("PRINT_JOB", true),
                ("EMERGENCY_PARSER", true),
                ("THERMAL_PROTECTION", true),
            ]
            .map(|(c, on)| format!("Cap:{c}:{}", u8::from(on)))
            .to_vec()
        };
        let mut v = match self {
            Dialect::Marlin2 | Dialect::Marlin2NoOk => vec![
                "FIRMWARE_NAME:Marlin 2.1.2.4 (firmware_mocks) SOURCE_CODE_URL:github.com/MarlinFirmware/Marlin \
                 PROTOCOL_VERSION:1.0 MACHINE_TYPE:Mock EXTRUDER_COUNT:1 UUID:cede2a2f-41a2-4748-9b12-c55c62f367ff"
                    .to_string(),
            ],
            Dialect::Marlin1 => vec![
                "FIRMWARE_NAME:Marlin 1.1.9 (Github) SOURCE_CODE_URL:https://github.com/MarlinFirmware/Marlin \
                 PROTOCOL_VERSION:1.0 MACHINE_TYPE:Mock EXTRUDER_COUNT:1 UUID:cede2a2f-41a2-4748-9b12-c55c62f367ff"
                    .to_string(),
            ],
            Dialect::Prusa => vec![
                "FIRMWARE_NAME:Prusa-Firmware 3.13.2 based on Marlin FIRMWARE_URL:https://github.com/prusa3d/Prusa-Firmware \
                 PROTOCOL_VERSION:1.0 MACHINE_TYPE:Prusa i3 MK3S EXTRUDER_COUNT:1 UUID:00000000-0000-0000-0000-000000000000"
                    .to_string(),
            ],
            Dialect::RepRap => {
                return vec![
                    "FIRMWARE_NAME: RepRapFirmware for Duet 2 WiFi/Ethernet FIRMWARE_VERSION: 2.05.1 \
                     ELECTRONICS: Duet WiFi 1.02 or later FIRMWARE_DATE: 2020-02-09b1"
                        .to_string(),
                ];
            }
            Dialect::Repetier => vec![
                "FIRMWARE_NAME:Repetier_1.0.3 FIRMWARE_URL:https://github.com/repetier/Repetier-Firmware/ \
                 PROTOCOL_VERSION:1.0 MACHINE_TYPE:Mendel EXTRUDER_COUNT:1 REPETIER_PROTOCOL:3"
                    .to_string(),
            ],
            Dialect::Smoothie => {
                return vec![
                    "FIRMWARE_NAME:Smoothieware, FIRMWARE_URL:http%3A//smoothieware.org, \
                     X-SOURCE_CODE_URL:https://github.com/Smoothieware/Smoothieware, FIRMWARE_VERSION:edge-94de12c, \
                     PROTOCOL_VERSION:1.0, X-FIRMWARE_BUILD_DATE:Oct 28 2019 13:44:33, X-SYSTEM_CLOCK:100MHz, X-AXES:5"
                        .to_string(),
                ];
            }
            // Klipper puts it on its `ok` line (handled by the caller).
            Dialect::Klipper => return Vec::new(),
            Dialect::HostSim => vec!["FIRMWARE_NAME:Virtual Marlin 1.0 PROTOCOL_VERSION:1.0".to_string()],
        };
        v.extend(caps(self.has_autoreport()));
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for d in Dialect::ALL {
            assert_eq!(Dialect::from_name(d.name()), Some(d));
        }
        assert_eq!(Dialect::from_name("grbl"), None);
        assert!(Dialect::names().starts_with("marlin2, marlin2-no-ok, "));
    }
}
