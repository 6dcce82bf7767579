//! Each rule of the module docs, with exact protocol strings.

use super::*;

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

fn line(n: i64, c: &str) -> String {
    format!("{}\n", frame(n, c))
}

/// Connected to a Marlin-like printer; the job starts at N2.
fn connected(lines: &[&str], opts: ProtocolOptions) -> Protocol {
    connected_as("Marlin 2.1.2.4 SOURCE_CODE_URL:x", lines, opts)
}

fn connected_as(firmware: &str, lines: &[&str], opts: ProtocolOptions) -> Protocol {
    let mut p = Protocol::new(job(lines), opts);
    // Nothing before the board has booted (or the boot wait is over).
    assert_eq!(tx(&mut p, 0.0), "");
    p.on_line("start", 0.0);
    assert_eq!(tx(&mut p, 0.0), "N0 M110 N0*125\n");
    p.on_line("ok", 0.0);
    assert_eq!(tx(&mut p, 0.0), line(1, "M115"));
    p.on_line(&format!("FIRMWARE_NAME:{firmware}"), 0.0);
    p.on_line("Cap:AUTOREPORT_TEMP:0", 0.0);
    p.on_line("ok", 0.0);
    assert_eq!(p.phase(), Phase::Streaming);
    p
}

/// The end of a job: the final M400 (line `n`), then the barrier M105.
fn finish(p: &mut Protocol, n: i64, now: f64) {
    assert_eq!(tx(p, now), line(n, "M400"));
    p.on_line("ok", now);
    assert_eq!(tx(p, now), "M105\n");
    p.on_line("ok T:20.00 /0.00 B:20.00 /0.00 @:0 B@:0", now);
    assert_eq!(tx(p, now), "");
    assert_eq!(p.outcome(), Some(&Outcome::Done));
}

#[test]
fn rule1_handshake_one_line_in_flight_then_m400_and_a_barrier() {
    let mut p = connected(&["G28", "G1 X1"], ProtocolOptions::default());
    assert_eq!(tx(&mut p, 0.0), "N2 G28*17\n");
    assert_eq!(tx(&mut p, 0.0), "");
    p.on_line("echo:busy: processing", 1.0);
    p.on_line("ok", 2.0);
    assert_eq!(tx(&mut p, 2.0), line(3, "G1 X1"));
    p.on_line("ok", 2.0);
    assert_eq!(p.outcome(), None, "not done before the final M400");
    finish(&mut p, 4, 2.0);
}

#[test]
fn rule1_autoreport_asked_when_capable() {
    let mut p = Protocol::new(job(&["G28"]), ProtocolOptions::default());
    // No banner: the first M110 goes after the boot wait.
    assert_eq!(tx(&mut p, 1.9), "");
    assert_eq!(p.next_deadline(), Some(2.0));
    assert_eq!(tx(&mut p, 2.0), "N0 M110 N0*125\n");
    p.on_line("ok", 2.0);
    tx(&mut p, 2.0);
    p.on_line("FIRMWARE_NAME:Marlin 2.1", 2.0);
    p.on_line("Cap:AUTOREPORT_TEMP:1", 2.0);
    p.on_line("ok", 2.0);
    assert_eq!(tx(&mut p, 2.0), line(2, "M155 S2"));
    assert_eq!(p.capability("AUTOREPORT_TEMP"), Some(true));
}

#[test]
fn rule2_surplus_ok_is_dropped() {
    let mut p = connected(&["G1 X1"], ProtocolOptions::default());
    tx(&mut p, 0.0);
    p.on_line("ok", 0.1);
    assert_eq!(tx(&mut p, 0.1), line(3, "M400"));
    p.on_line("ok", 0.2);
    p.on_line("ok", 0.2);
    assert_eq!(p.stats().surplus_oks, 1);
}

#[test]
fn rule2_early_and_stale_numbered_oks_are_harmless() {
    // Marlin 1.1 with ADVANCED_OK: the ok after a resend request names the queue head.
    let mut p = Protocol::new(
        job(&["G1 X1", "G1 X2", "G1 X3"]),
        ProtocolOptions::default(),
    );
    p.on_line("start", 0.0);
    tx(&mut p, 0.0);
    p.on_line("ok N0 P15 B3", 0.0);
    assert!(p.advanced_ok());
    tx(&mut p, 0.0);
    p.on_line("ok N1 P15 B3", 0.0);
    let burst = tx(&mut p, 0.0);
    assert!(burst.starts_with(&line(2, "G1 X1")), "{burst}");
    p.on_line("ok N2 P14 B3", 0.0);
    p.on_line("Error:checksum mismatch, Last Line: 2", 0.0);
    p.on_line("Resend: 3", 0.0);
    // Stale: names line 2, answered already.
    p.on_line("ok N2 P14 B4", 0.0);
    let again = tx(&mut p, 0.1);
    assert!(again.starts_with(&line(3, "G1 X2")), "{again}");
    assert_eq!(p.stats().surplus_oks, 0);
}

#[test]
fn rule3_resend_goes_back_and_duplicates_collapse() {
    let mut p = connected(&["G1 X1", "G1 X2"], ProtocolOptions::default());
    let first = tx(&mut p, 0.0);
    p.on_line("Error:checksum mismatch, Last Line: 1", 0.1);
    p.on_line("Resend: 2", 0.1);
    p.on_line("Resend: 2", 0.1);
    p.on_line("ok", 0.1);
    assert_eq!(tx(&mut p, 0.1), first);
    assert_eq!(p.stats().resends_collapsed, 1);
    assert_eq!(p.stats().resend_requests, 2);
    p.on_line("ok", 0.2);
    assert_eq!(tx(&mut p, 0.2), line(3, "G1 X2"));
    assert_eq!(p.stats().lines_resent, 1);
}

#[test]
fn rule3_a_request_for_the_next_line_means_carry_on() {
    // OctoPrint's simulator: counted line 2, discarded it, asks for line 3.
    let mut p = connected(&["G1 X1", "G1 X2"], ProtocolOptions::default());
    assert_eq!(tx(&mut p, 0.0), line(2, "G1 X1"));
    p.on_line("Error: Checksum mismatch", 0.1);
    p.on_line("Resend:3", 0.1);
    p.on_line("ok", 0.1);
    assert_eq!(tx(&mut p, 0.1), line(3, "G1 X2"));
    assert_eq!(p.stats().lines_resent, 0);
    assert_eq!(p.stats().resends_implausible, 0);
    assert_eq!(p.stats().timeouts, 0);
}

#[test]
fn rule3_the_printer_is_the_authority_below_what_was_confirmed() {
    // The simulator's "No Line Number with checksum": an error, no request;
    // the line was dropped and is asked for when the next one arrives.
    let mut p = connected(&["G1 X1", "G1 X2", "G1 X3"], ProtocolOptions::default());
    assert_eq!(tx(&mut p, 0.0), line(2, "G1 X1"));
    p.on_line("ok", 0.1);
    assert_eq!(tx(&mut p, 0.1), line(3, "G1 X2"));
    p.on_line("ok", 0.2);
    assert_eq!(tx(&mut p, 0.2), line(4, "G1 X3"));
    p.on_line("Error: expected line 3 got 4", 0.3);
    p.on_line("Resend:3", 0.3);
    p.on_line("ok", 0.3);
    assert_eq!(tx(&mut p, 0.3), line(3, "G1 X2"));
    p.on_line("ok", 0.4);
    assert_eq!(tx(&mut p, 0.4), line(4, "G1 X3"));
}

#[test]
fn rule3_error_with_last_line_alone_is_a_request() {
    let mut p = connected(&["G1 X1"], ProtocolOptions::default());
    let first = tx(&mut p, 0.0);
    p.on_line("Error: No Line Number with checksum, Last Line: 1", 0.1);
    // No `ok` comes; the retransmission goes after the short wait.
    let wait = p.next_deadline().unwrap() - 0.1;
    assert!(
        wait > 0.0 && wait <= Timeouts::default().block_ok_max_s,
        "{wait}"
    );
    assert_eq!(tx(&mut p, 0.1), "");
    assert_eq!(tx(&mut p, 0.1 + wait), first);
    // A miss without a real `Resend:` teaches nothing.
    assert_eq!(p.ok_after_resend(), None);
}

#[test]
fn rule3_a_request_for_a_line_never_sent_refuses_the_one_in_flight() {
    let mut p = connected(&["G1 X1", "G1 X2"], ProtocolOptions::default());
    let first = tx(&mut p, 0.0);
    p.on_line("Resend: 9", 0.1);
    p.on_line("ok", 0.1);
    assert_eq!(tx(&mut p, 0.1), first);
    assert_eq!(p.stats().resends_implausible, 1);
}

#[test]
fn rule3_reprap_rs_names_the_line_as_received_and_never_repeats_a_confirmed_one() {
    let fw = "RepRapFirmware for Duet 2 WiFi/Ethernet FIRMWARE_VERSION: 2.05.1";
    let mut p = connected_as(fw, &["G1 X1", "G1 X2"], ProtocolOptions::default());
    assert!(!p.strict_numbers());
    assert_eq!(tx(&mut p, 0.0), line(2, "G1 X1"));
    p.on_line("ok", 0.1);
    let second = tx(&mut p, 0.1);
    assert_eq!(second, line(3, "G1 X2"));
    // The line number was garbled on the way: `rs` names line 2, which ran.
    p.on_line("rs 2", 0.2);
    // No `ok` follows `rs`: the line in flight goes again after a moment for
    // a duplicate `rs` (which would otherwise run it twice).
    assert_eq!(tx(&mut p, 0.2), "");
    p.on_line("rs 2", 0.2005);
    let when = p.next_deadline().unwrap();
    assert!(when - 0.2 <= Timeouts::default().block_ok_max_s, "{when}");
    assert_eq!(tx(&mut p, when), second);
    assert_eq!(p.stats().lines_resent, 1);
    assert_eq!(p.stats().resends_collapsed, 1);
}

#[test]
fn rule4_retransmission_waits_for_the_block_ok_or_learns_there_is_none() {
    let mut p = connected(&["G1 X1", "G1 X2", "G1 X3"], ProtocolOptions::default());
    let first = tx(&mut p, 0.0);
    for round in 0..3 {
        let t = 1.0 + round as f64;
        p.on_line("Error:checksum mismatch, Last Line: 1", t);
        p.on_line("Resend: 2", t);
        if round < 2 {
            // Not yet known: hold the retransmission for the closing `ok`.
            assert_eq!(tx(&mut p, t), "");
            let until = p.next_deadline().unwrap();
            assert!(until > t && until <= t + Timeouts::default().block_ok_max_s);
            assert_eq!(tx(&mut p, until), first);
        } else {
            // Learnt after two misses: sent at once.
            assert_eq!(tx(&mut p, t), first);
        }
    }
    assert_eq!(p.ok_after_resend(), Some(false));
    // Its own `ok` is then not swallowed.
    p.on_line("ok", 5.0);
    assert_eq!(tx(&mut p, 5.0), line(3, "G1 X2"));
}

#[test]
fn rule4_rs_is_never_followed_by_ok() {
    // Smoothieware: `rs N2`, nothing else; CRLF line ends.
    let mut p = connected(&["G1 X1", "G1 X2"], ProtocolOptions::default());
    let first = tx(&mut p, 0.0);
    p.on_line("rs N2\r", 0.1);
    let when = p.next_deadline().unwrap();
    assert!(
        when > 0.1 && when - 0.1 <= Timeouts::default().block_ok_max_s,
        "{when}"
    );
    assert_eq!(tx(&mut p, when), first);
    p.on_line("ok\r", 0.2);
    assert_eq!(tx(&mut p, 0.2), line(3, "G1 X2"));
    assert_eq!(p.ok_after_resend(), None);
}

#[test]
fn rule5_repetier_skip_and_its_ok() {
    let mut p = connected(&["G1 X1", "G1 X2"], ProtocolOptions::default());
    assert_eq!(tx(&mut p, 0.0), line(2, "G1 X1"));
    p.on_line("ok 2", 0.1);
    assert_eq!(tx(&mut p, 0.1), line(3, "G1 X2"));
    // A garbled request made the sender go back to a line the printer had.
    p.on_line("Resend:2", 0.2);
    p.on_line("ok", 0.2);
    assert_eq!(tx(&mut p, 0.2), line(2, "G1 X1"));
    p.on_line("skip 2", 0.3);
    p.on_line("ok", 0.3);
    assert_eq!(tx(&mut p, 0.3), line(3, "G1 X2"));
    assert_eq!(p.stats().surplus_oks, 0);
}

#[test]
fn rule6_a_lost_ok_costs_a_short_wait_not_the_watchdog() {
    let mut p = connected(&["G1 X1", "G1 X2"], ProtocolOptions::default());
    tx(&mut p, 0.0);
    p.on_line("ok", 0.004);
    tx(&mut p, 0.004);
    // The ok for line 3 is lost: a poke after a few round trips of silence.
    let when = p.next_deadline().unwrap();
    assert!(
        when < 0.004 + Timeouts::default().quick_poke_max_s,
        "{when}"
    );
    p.on_tick(when);
    assert_eq!(tx(&mut p, when), "M105\n");
    assert_eq!(p.stats().pokes, 1);
    assert_eq!(p.stats().timeouts, 0);
    p.on_line("ok T:20.00 /0.00 B:20.00 /0.00 @:0 B@:0", when + 0.004);
    assert_eq!(p.temps().hotend_c, 20.0);
    assert_eq!(tx(&mut p, when + 0.004), line(4, "M400"));
}

#[test]
fn rule7_a_printer_that_keeps_refusing_a_line_stops_the_job() {
    // A job's own `M110 N0` reset the printer's count: every later line is
    // refused with a request for line 1, which it had long ago.
    let mut p = connected(&["G1 X1", "G1 X2"], ProtocolOptions::default());
    let mut t = 0.0;
    let mut rounds = 0;
    while p.outcome().is_none() && rounds < 100 {
        tx(&mut p, t);
        p.on_line(
            "Error:Line Number is not Last Line Number+1, Last Line: 0",
            t,
        );
        p.on_line("Resend: 1", t);
        p.on_line("ok", t);
        t += 0.1;
        rounds += 1;
    }
    assert!(
        matches!(p.outcome(), Some(Outcome::Fatal(m)) if m.contains("asked for line 1")),
        "{:?} after {rounds}",
        p.outcome()
    );
    assert!(rounds <= MAX_REQUESTS_FOR_ONE_LINE as usize + 1, "{rounds}");
}

#[test]
fn rule7_an_unconfirmed_cancel_gives_up() {
    let mut p = connected(&["G1 X1"], ProtocolOptions::default());
    tx(&mut p, 0.0);
    p.cancel(vec!["M104 S0".into()], 1.0);
    let t = Timeouts::default().cancel_s;
    let mut now = 1.0;
    while p.outcome().is_none() && now < 1.0 + 2.0 * t {
        now += 1.0;
        // A printer that talks but never acknowledges.
        p.on_line("echo:busy: processing", now);
        p.on_tick(now);
        tx(&mut p, now);
    }
    // Bounded: by the cancel's own limit, or sooner by the watchdog.
    assert!(
        matches!(p.outcome(), Some(Outcome::Dead(_))),
        "{:?}",
        p.outcome()
    );
    assert!(now <= 1.0 + t + 1.0, "{now}");
}

#[test]
fn rule8_long_commands_have_long_allowances_even_when_silent() {
    // RepRapFirmware prints nothing while M109 waits.
    let fw = "RepRapFirmware for Duet 2 WiFi/Ethernet";
    let mut p = connected_as(fw, &["M109 S205"], ProtocolOptions::default());
    tx(&mut p, 0.0);
    let mut t = 0.0;
    while t < 600.0 {
        t += 0.5;
        p.on_tick(t);
        tx(&mut p, t);
    }
    assert_eq!(p.outcome(), None, "{:?}", p.stats());
    p.on_line("ok", t);
    assert_eq!(tx(&mut p, t), line(3, "M400"));
}

#[test]
fn rule8_silence_pokes_then_dead() {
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
    // Five link timeouts of 10 s after the quick poke (ticks of 1 s).
    assert!((60.0..=62.0).contains(&t), "{t}");
}

#[test]
fn rule9_a_job_is_not_done_before_every_line_is_confirmed() {
    let mut p = connected(&["M104 S200"], ProtocolOptions::default());
    assert_eq!(tx(&mut p, 0.0), line(2, "M104 S200"));
    // An `ok T:` that answers nothing sent (a stray report) does not confirm.
    p.on_line(" T:20.00 /200.00 B:20.00 /0.00 @:127 B@:0", 0.1);
    assert_eq!(p.outcome(), None);
    p.on_line("ok", 0.2);
    assert_eq!(tx(&mut p, 0.2), line(3, "M400"));
    // The M400 is refused; the barrier waits until it is confirmed.
    p.on_line("Error:checksum mismatch, Last Line: 2", 0.3);
    p.on_line("Resend: 3", 0.3);
    p.on_line("ok", 0.3);
    finish(&mut p, 3, 0.4);
}

#[test]
fn rule10_reset_gives_a_resume_index() {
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
    let mut p = connected(&refs, ProtocolOptions::default());
    tx(&mut p, 0.0);
    p.on_line("!! Must home axis first", 1.0);
    assert!(matches!(p.outcome(), Some(Outcome::Fatal(_))));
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
    let in_flight: usize = burst.lines().skip(3).map(|l| l.len() + 1).sum::<usize>() + more.len();
    let next = frame(2 + (n + m) as i64, &lines[n + m]).len() + 1;
    assert!(
        m >= 1 && in_flight <= 120 && in_flight + next > 120,
        "{m} lines, {in_flight} bytes"
    );
}

mod simulated;

#[test]
fn rule4_a_garbled_line_in_the_block_may_have_been_its_ok() {
    // Marlin 1.1 on a noisy link: the `ok` after `Resend:` arrives garbled,
    // twice in a row. That teaches nothing: the next block is still held.
    let mut p = connected(&["G1 X1", "G1 X2", "G1 X3"], ProtocolOptions::default());
    let first = tx(&mut p, 0.0);
    for (round, garbled) in ["o;", "oG", "ok"].iter().enumerate() {
        let t = 1.0 + round as f64;
        p.on_line("Error:checksum mismatch, Last Line: 1", t);
        p.on_line("Resend: 2", t);
        assert_eq!(tx(&mut p, t), "", "round {round}");
        p.on_line(garbled, t);
        // The real `ok` closes the block at once; a garbled one at the wait's end.
        let until = if round < 2 {
            p.next_deadline().unwrap()
        } else {
            t
        };
        assert_eq!(tx(&mut p, until), first, "round {round}");
        let learnt = (round == 2).then_some(true);
        assert_eq!(p.ok_after_resend(), learnt, "round {round}");
    }
}

/// With ADVANCED_OK: line 2 refused and sent again at `t`.
fn windowed_after_a_rewind(t: f64) -> (Protocol, String) {
    let mut p = Protocol::new(
        job(&["G1 X1", "G1 X2", "G1 X3"]),
        ProtocolOptions::default(),
    );
    p.on_line("start", 0.0);
    tx(&mut p, 0.0);
    p.on_line("ok N0 P15 B3", 0.0);
    tx(&mut p, 0.0);
    p.on_line("ok N1 P15 B3", 0.001);
    let burst = tx(&mut p, 0.001);
    assert!(burst.starts_with(&line(2, "G1 X1")), "{burst}");
    p.on_line("Error:checksum mismatch, Last Line: 1", t - 0.01);
    p.on_line("Resend: 2", t - 0.01);
    p.on_line("ok", t - 0.01);
    let again = tx(&mut p, t);
    assert!(again.starts_with(&line(2, "G1 X1")), "{again}");
    (p, again)
}

#[test]
fn rule3_a_late_request_for_the_retransmitted_line_is_new() {
    // A line already on the wire when the request came is refused again as
    // the retransmission follows it: collapsed, nothing sent twice.
    let (mut p, _) = windowed_after_a_rewind(1.0);
    p.on_line(
        "Error:Line Number is not Last Line Number+1, Last Line: 1",
        1.001,
    );
    p.on_line("Resend: 2", 1.001);
    p.on_line("ok", 1.001);
    assert_eq!(tx(&mut p, 1.1), "");
    // Marlin busy heating reads that stale line 14 s later, with the
    // retransmission in its receive buffer, and empties the buffer: the
    // request is new, and the lines go again at once (not after the
    // heating allowance of the watchdog).
    let (mut p, again) = windowed_after_a_rewind(1.0);
    p.on_line("ok N1 P15 B3", 15.0);
    p.on_line(
        "Error:Line Number is not Last Line Number+1, Last Line: 1",
        15.0,
    );
    p.on_line("Resend: 2", 15.0);
    p.on_line("ok", 15.0);
    let until = p.next_deadline().unwrap();
    assert!(
        until - 15.0 <= Timeouts::default().block_ok_max_s,
        "{until}"
    );
    assert_eq!(tx(&mut p, until), again);
}
