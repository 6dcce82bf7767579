//! What a printer's line means, whatever the firmware family.

/// Temperatures as last reported, °C.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Temps {
    pub hotend_c: f64,
    pub hotend_target_c: f64,
    pub bed_c: f64,
    pub bed_target_c: f64,
}

/// One line from the printer, classified.
#[derive(Debug, Clone, PartialEq)]
pub enum Reply {
    /// `ok`, `ok N12 P15 B3` (ADVANCED_OK), `ok 12` (Repetier), `ok T:…`
    /// (M105), `ok FIRMWARE_NAME:…` (Klipper's M115).
    Ok {
        n: Option<usize>,
        temps: Option<Temps>,
        rest: String,
    },
    /// `Resend: 12`, `Resend:12` (Repetier, OctoPrint's simulator): no `ok`
    /// is implied; `rs 12`, `rs N12` (RepRapFirmware, Smoothieware): `rs` is
    /// never followed by one. `k` is `None` when the number is unreadable.
    Resend {
        k: Option<usize>,
        rs: bool,
    },
    /// An `Error:` line; `last_line` from `Last Line: L`.
    Error {
        text: String,
        last_line: Option<i64>,
    },
    /// `!! …` (Klipper, Smoothieware halted): the firmware refuses to go on.
    Halted(String),
    /// `skip 12` (Repetier: a line it already has).
    Skip(usize),
    /// The board booted (`start`).
    Start,
    Busy(String),
    /// `wait` (Repetier, OctoPrint's simulator): idle, nothing queued.
    Wait,
    /// A blank line.
    Idle,
    /// A temperature report without `ok` (auto-report, heat-up).
    Temps(Temps),
    FirmwareName(String),
    Capability {
        name: String,
        on: bool,
    },
    Other(String),
}

/// Parses `T:20.0 /0.0 B:20.0 /0.0 …`, also Klipper's `T0:`; `None` if neither heater is there.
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
        let value = |p: &str| tok.strip_prefix(p).and_then(|v| v.parse::<f64>().ok());
        if let Some(v) = value("T:").or_else(|| value("T0:")) {
            t.hotend_c = v;
            t.hotend_target_c = target;
            any = true;
        } else if let Some(v) = value("B:") {
            t.bed_c = v;
            t.bed_target_c = target;
            any = true;
        }
    }
    any.then_some(t)
}

fn number(s: &str) -> Option<usize> {
    let s = s.trim();
    let s = s.strip_prefix('N').unwrap_or(s);
    s.parse().ok()
}

/// Classifies one received line (its line ending already removed).
pub fn classify(raw: &str) -> Reply {
    let l = raw.trim();
    if l.is_empty() {
        return Reply::Idle;
    }
    if l == "wait" {
        return Reply::Wait;
    }
    if l == "start" {
        return Reply::Start;
    }
    if let Some(rest) = l.strip_prefix("ok") {
        if !(rest.is_empty() || rest.starts_with(' ')) {
            return Reply::Other(l.to_string());
        }
        let rest = rest.trim();
        let first = rest.split_whitespace().next().unwrap_or("");
        // `ok N12 …` (ADVANCED_OK) or `ok 12` (Repetier).
        let n = first
            .strip_prefix('N')
            .unwrap_or(first)
            .parse::<usize>()
            .ok()
            .filter(|_| !first.is_empty());
        let temps = (rest.contains("T:") || rest.contains("T0:") || rest.contains("B:"))
            .then(|| parse_temps(rest))
            .flatten();
        return Reply::Ok {
            n,
            temps,
            rest: rest.to_string(),
        };
    }
    if let Some(rest) = l.strip_prefix("Resend:") {
        return Reply::Resend {
            k: number(rest),
            rs: false,
        };
    }
    if let Some(rest) = l.strip_prefix("rs ") {
        return Reply::Resend {
            k: number(rest),
            rs: true,
        };
    }
    if let Some(e) = l.strip_prefix("Error:") {
        let e = e.trim();
        let last_line = e
            .find("Last Line:")
            .and_then(|i| e[i + "Last Line:".len()..].trim().parse().ok());
        return Reply::Error {
            text: e.to_string(),
            last_line,
        };
    }
    if let Some(h) = l.strip_prefix("!!") {
        return Reply::Halted(h.trim().to_string());
    }
    if let Some(n) = l.strip_prefix("skip ").and_then(number) {
        return Reply::Skip(n);
    }
    if let Some(b) = l
        .strip_prefix("echo:busy:")
        .or_else(|| l.strip_prefix("busy:"))
    {
        return Reply::Busy(b.trim().to_string());
    }
    if let Some(f) = l.strip_prefix("FIRMWARE_NAME:") {
        return Reply::FirmwareName(f.trim().to_string());
    }
    if let Some(c) = l.strip_prefix("Cap:")
        && let Some((name, v)) = c.rsplit_once(':')
    {
        return Reply::Capability {
            name: name.to_string(),
            on: v.trim() == "1",
        };
    }
    if (l.starts_with("T:") || l.starts_with("B:") || l.contains(" T:"))
        && let Some(t) = parse_temps(l)
    {
        return Reply::Temps(t);
    }
    Reply::Other(l.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_dialects_lines() {
        let ok = |n, rest: &str| Reply::Ok {
            n,
            temps: None,
            rest: rest.into(),
        };
        assert_eq!(classify("ok"), ok(None, ""));
        assert_eq!(classify("ok\r"), ok(None, ""));
        assert_eq!(classify("ok N12 P15 B3"), ok(Some(12), "N12 P15 B3"));
        assert_eq!(classify("ok 12"), ok(Some(12), "12"));
        assert_eq!(classify("ok P15 B3"), ok(None, "P15 B3"));
        assert!(matches!(classify("okay"), Reply::Other(_)));
        let Reply::Ok { temps: Some(t), .. } = classify("ok B:20.0 /60.0 T0:25.3 /200.0") else {
            panic!("Klipper's M105")
        };
        assert_eq!(
            (t.hotend_c, t.hotend_target_c, t.bed_target_c),
            (25.3, 200.0, 60.0)
        );
        for (l, k, rs) in [
            ("Resend: 12", 12, false),
            ("Resend:12", 12, false),
            ("rs 12", 12, true),
            ("rs  12", 12, true),
            ("rs N12", 12, true),
        ] {
            assert_eq!(classify(l), Reply::Resend { k: Some(k), rs }, "{l}");
        }
        assert_eq!(classify("Resend: x1"), Reply::Resend { k: None, rs: false });
        assert_eq!(
            classify("Error:checksum mismatch, Last Line: 41"),
            Reply::Error {
                text: "checksum mismatch, Last Line: 41".into(),
                last_line: Some(41)
            }
        );
        assert_eq!(
            classify("Error: expected line 5 got 7"),
            Reply::Error {
                text: "expected line 5 got 7".into(),
                last_line: None
            }
        );
        assert_eq!(classify("skip 7"), Reply::Skip(7));
        assert_eq!(
            classify("!! Must home axis first"),
            Reply::Halted("Must home axis first".into())
        );
        assert_eq!(
            classify("echo:busy: processing"),
            Reply::Busy("processing".into())
        );
        assert_eq!(
            classify("busy:processing"),
            Reply::Busy("processing".into())
        );
        assert_eq!(classify("wait"), Reply::Wait);
        assert_eq!(classify(""), Reply::Idle);
        assert!(matches!(classify("T:20.1 E:0 W:?"), Reply::Temps(_)));
        assert!(matches!(
            classify(" T:20.00 /0.00 B:20.00 /0.00 @:0 B@:0"),
            Reply::Temps(_)
        ));
        assert_eq!(
            classify("Cap:AUTOREPORT_TEMP:1"),
            Reply::Capability {
                name: "AUTOREPORT_TEMP".into(),
                on: true
            }
        );
    }
}
