use super::*;

fn frame(n: i64, c: &str) -> String {
    let body = format!("N{n} {c}");
    let cs = body.bytes().fold(0u8, |a, b| a ^ b);
    format!("{body}*{cs}\n")
}

fn feed(m: &mut Firmware, s: &str) {
    for b in s.bytes() {
        m.receive_byte(b);
    }
}

fn run(m: &mut Firmware, s: &str, t: f64) -> String {
    feed(m, s);
    m.advance(t);
    String::from_utf8(m.take_output()).unwrap()
}

fn fresh(cfg: MockConfig) -> Firmware {
    let mut m = Firmware::new(cfg);
    m.take_output();
    m
}

#[test]
fn banner_and_plain_ok() {
    let mut m = Firmware::new(MockConfig::default());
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
            corrupt_framing: false,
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

fn dialect(d: Dialect) -> Firmware {
    fresh(MockConfig {
        dialect: d,
        ..MockConfig::default()
    })
}

#[test]
fn marlin1_ok_after_resend_names_the_queue_head() {
    let mut m = fresh(MockConfig {
        dialect: Dialect::Marlin1,
        advanced_ok: true,
        ..MockConfig::default()
    });
    assert_eq!(run(&mut m, "N0 M110 N0*125\n", 0.0), "ok N0 P15 B3\n");
    assert_eq!(run(&mut m, &frame(1, "G1 X10 F600"), 0.0), "ok N1 P14 B3\n");
    // Line 1 is long done; the `ok` after the request still names it (stale).
    assert_eq!(
        run(&mut m, "N2 G28*19\n", 0.1),
        "Error:checksum mismatch, Last Line: 1\nResend: 2\nok N1 P14 B4\n"
    );
}

#[test]
fn marlin2_without_ok_after_resend() {
    let mut m = dialect(Dialect::Marlin2NoOk);
    assert_eq!(
        run(&mut m, "N1 G28*19\n", 0.0),
        "Error:checksum mismatch, Last Line: 0\nResend: 1\n"
    );
}

#[test]
fn prusa_texts() {
    let mut m = dialect(Dialect::Prusa);
    assert_eq!(run(&mut m, "N0 M110 N0*125\n", 0.0), "ok\n");
    assert_eq!(
        run(&mut m, &frame(2, "G28"), 0.0),
        "Error:Line Number is not Last Line Number+1, Last Line: 0\nResend: 1\nok\n"
    );
    assert_eq!(
        run(&mut m, "G1 X1*12\n", 0.0),
        "Error:No Line Number with checksum, Last Line: 0\nResend: 1\nok\n"
    );
    assert_eq!(
        run(&mut m, &frame(1, "M105"), 0.0),
        "ok T:20.0 /0.0 B:20.0 /0.0 T0:20.0 /0.0 @:0 B@:0 P:0.0 A:25.0\n"
    );
    let out = run(&mut m, &frame(2, "M109 S30"), 1.0);
    assert_eq!(out, "T:22.0 E:0 W:?\n");
}

#[test]
fn reprap_rs_without_ok_and_no_sequence_check() {
    let mut m = dialect(Dialect::RepRap);
    assert_eq!(m.take_output(), b"");
    // The number as received, nothing else.
    assert_eq!(run(&mut m, "N7 G28*19\n", 0.0), "rs 7\n");
    // Out of sequence but a good checksum: run.
    assert_eq!(run(&mut m, &frame(5, "M400"), 0.0), "ok\n");
    assert_eq!(run(&mut m, "N2 M400\n", 0.0), "ok\n");
    assert_eq!(
        run(&mut m, &frame(3, "M105"), 0.0),
        "ok T:20.0 /0.0 B:20.0 /0.0\n"
    );
    // Silent while heating.
    assert_eq!(run(&mut m, &frame(4, "M109 S30"), 4.0), "");
    assert_eq!(run(&mut m, "", 6.0), "ok\n");
}

#[test]
fn repetier_acknowledges_on_receipt_and_skips_repeats() {
    let mut m = dialect(Dialect::Repetier);
    assert_eq!(run(&mut m, "N0 M110 N0*125\n", 0.0), "ok\n");
    // `ok 1` at once, though G28 takes 6 s.
    assert_eq!(run(&mut m, &frame(1, "G28"), 0.0), "ok 1\n");
    // Read once G28 is done: a repeat, skipped but acknowledged.
    let out = run(&mut m, &frame(1, "G28"), 10.0);
    assert!(out.contains("busy:processing\nskip 1\nok\nwait\n"), "{out}");
    assert_eq!(
        run(&mut m, "N2 G28*19\n", 0.0),
        "Error:Wrong checksum\n\nResend:2\nok\n"
    );
    // After the request, wrong numbers (lines still on the wire) are skipped.
    assert_eq!(run(&mut m, &frame(3, "M400"), 0.0), "skip 3\nok\n");
    assert_eq!(run(&mut m, &frame(2, "M400"), 0.0), "ok 2\n");
    assert_eq!(m.stats().lines_skipped, 2);
    assert_eq!(run(&mut m, "", 11.5), "wait\n");
}

#[test]
fn smoothie_rs_only_and_crlf() {
    let mut m = dialect(Dialect::Smoothie);
    assert_eq!(run(&mut m, "N0 M110 N0*125\n", 0.0), "ok\r\n");
    assert_eq!(run(&mut m, "N1 G28*19\n", 0.0), "rs N1\r\n");
    assert_eq!(run(&mut m, &frame(2, "M400"), 0.0), "rs N1\r\n");
    assert_eq!(run(&mut m, &frame(1, "M400"), 0.0), "ok\r\n");
    assert_eq!(
        run(&mut m, &frame(2, "M105"), 0.0),
        "ok T:20.0 /0.0 @0 B:20.0 /0.0 @0\r\n"
    );
}

#[test]
fn klipper_ignores_numbers_and_checksums() {
    let mut m = dialect(Dialect::Klipper);
    assert_eq!(run(&mut m, "N7 G1 X1*99\n", 0.0), "ok\n");
    assert_eq!(m.record().last().unwrap().command, "G1 X1");
    assert_eq!(
        run(&mut m, &frame(3, "M105"), 0.0),
        "ok B:20.0 /0.0 T0:20.0 /0.0\n"
    );
    assert_eq!(
        run(&mut m, &frame(4, "M115"), 0.0),
        "ok FIRMWARE_NAME:Klipper FIRMWARE_VERSION:v0.12.0\n"
    );
}

#[test]
fn host_sim_discards_a_counted_line_and_asks_for_the_next() {
    let mut m = fresh(MockConfig {
        dialect: Dialect::HostSim,
        faults: FaultPlan {
            discard_rate: 1.0,
            ..FaultPlan::default()
        },
        ..MockConfig::default()
    });
    assert_eq!(run(&mut m, "N0 M110 N0*125\n", 0.0), "ok\n");
    assert_eq!(
        run(&mut m, &frame(1, "G1 X5"), 0.0),
        "Error: Checksum mismatch\nResend:2\nok\n"
    );
    let last = m.record().last().unwrap().clone();
    assert!(last.discarded && last.n == Some(1), "{last:?}");
    let mut m = dialect(Dialect::HostSim);
    assert_eq!(
        run(&mut m, &frame(5, "M400"), 0.0),
        "Error: expected line 1 got 5\nResend:1\nok\n"
    );
    assert_eq!(run(&mut m, "", 1.5), "wait\n");
}
