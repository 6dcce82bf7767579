//! `shellprint send` against the mock Marlin printer, through real
//! pseudo-terminals. Each test has a hard time limit so a bug fails instead
//! of hanging; simulated time runs faster than wall time (time scale) and the
//! sender's watchdog is scaled by the same factor.

#![cfg(unix)]

use firmware_mocks::{
    Executed, Fault, FaultPlan, HeaterModel, LinkConfig, MockConfig, MockPrinter,
};
use shellprint::gcode::lint::{MachineLimits, lint};
use shellprint::gcode::resume;
use shellprint::send::{
    self, Control, Origin, Outcome, Protocol, ProtocolOptions, Stats, Timeouts,
};
use std::process::{Command, Stdio};
use std::sync::atomic::Ordering;
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// Runs `f` on a thread and fails the test if it takes longer than `secs`.
fn bounded<T: Send + 'static>(secs: u64, f: impl FnOnce() -> T + Send + 'static) -> T {
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let _ = tx.send(f());
    });
    match rx.recv_timeout(Duration::from_secs(secs)) {
        Ok(v) => v,
        Err(mpsc::RecvTimeoutError::Timeout) => panic!("test exceeded its {secs} s limit"),
        Err(mpsc::RecvTimeoutError::Disconnected) => panic!("test failed (see the panic above)"),
    }
}

fn start_mock(cfg: MockConfig, time_scale: f64) -> MockPrinter {
    MockPrinter::start(
        cfg,
        LinkConfig {
            baud: None,
            time_scale,
            ..LinkConfig::default()
        },
    )
    .expect("pseudo-terminal")
}

/// Sends `lines` (as job lines) to `mock` in-process; returns the outcome and stats.
fn send_lines(
    mock: &MockPrinter,
    lines: Vec<String>,
    opts: ProtocolOptions,
    control: Control,
) -> (Outcome, Stats) {
    let path = mock.path().display().to_string();
    let port = send::open_port(&path, 115_200).expect("open pty");
    let stream = lines
        .into_iter()
        .enumerate()
        .map(|(i, l)| (l, Origin::Job(i)))
        .collect();
    let mut p = Protocol::new(stream, opts);
    let outcome = send::run_session(
        port,
        &path,
        &mut p,
        &control,
        send::cancel_sequence(&MachineLimits::default()),
        &mut |_, _| {},
    )
    .expect("session");
    (outcome, *p.stats())
}

fn scaled_opts(scale: f64, ok_s: f64) -> ProtocolOptions {
    let mut t = Timeouts::default().scaled(scale);
    t.ok_s = ok_s;
    // Dead only after 8 silent pokes (80 simulated s): room for scheduling hiccups
    // of the loaded test machine on top of the injected 20 s silence.
    t.max_pokes = 8;
    ProtocolOptions {
        timeouts: t,
        ..ProtocolOptions::default()
    }
}

fn numbered_commands(record: &[Executed]) -> Vec<String> {
    record
        .iter()
        .filter(|e| e.n.is_some())
        .map(|e| e.command.clone())
        .collect()
}

/// Distinct short moves (1.4 mm at 1000 mm/s): 100 000 take 140 simulated s.
fn job_lines(n: usize) -> Vec<String> {
    (0..n)
        .map(|i| format!("G1 X{} Y{i} F60000", 10 + i % 2))
        .collect()
}

/// The commands after the connect handshake (M110 may repeat while connecting).
fn after_handshake(cmds: &[String]) -> &[String] {
    let i = cmds.iter().position(|c| c == "M115").expect("M115 sent");
    assert!(cmds[..i].iter().all(|c| c == "M110 N0"), "{:?}", &cmds[..i]);
    assert_eq!(cmds[i + 1], "M155 S2");
    &cmds[i + 2..]
}

/// A finished job's commands: after the handshake, without the numbered
/// `M400` the sender closes every job with (its `ok` says everything ran).
fn finished_job(cmds: &[String]) -> &[String] {
    let c = after_handshake(cmds);
    assert_eq!(
        c.last().map(String::as_str),
        Some("M400"),
        "closing M400: {c:?}"
    );
    &c[..c.len() - 1]
}

fn noisy_faults(silence_at: i64) -> FaultPlan {
    FaultPlan {
        corrupt_in_rate: 0.02,
        drop_ok_rate: 0.01,
        duplicate_resend_rate: 0.3,
        at_line: vec![
            (silence_at, Fault::Silence { s: 20.0 }),
            (silence_at + 1000, Fault::DuplicateResend),
        ],
        ..FaultPlan::default()
    }
}

fn assert_job_ran_once_in_order(mock: &MockPrinter, lines: &[String]) {
    let record = mock.record();
    let job: Vec<String> = numbered_commands(&record)
        .into_iter()
        .filter(|c| c.starts_with("G1 "))
        .collect();
    assert_eq!(job.len(), lines.len(), "job lines executed");
    let first_bad = job.iter().zip(lines).position(|(a, b)| a != b);
    assert_eq!(first_bad, None, "executed order differs from the job");
}

#[test]
fn hundred_thousand_lines_through_noise_run_exactly_once() {
    bounded(120, || {
        // 200 simulated s per wall s; watchdog scaled alike, lost-ok allowance 3 ms.
        let scale = 200.0;
        let mock = start_mock(
            MockConfig {
                faults: noisy_faults(50_000),
                seed: 11,
                ..MockConfig::default()
            },
            scale,
        );
        let lines = job_lines(100_000);
        let (outcome, stats) = send_lines(
            &mock,
            lines.clone(),
            scaled_opts(scale, 0.003),
            Control::default(),
        );
        assert_eq!(outcome, Outcome::Done);
        assert_job_ran_once_in_order(&mock, &lines);
        let ms = mock.stats();
        assert!(ms.checksum_errors > 1500, "{ms:?}");
        assert!(ms.injected_dropped_oks > 700, "{ms:?}");
        assert!(ms.injected_duplicate_resends > 300, "{ms:?}");
        assert_eq!(ms.injected_silences, 1);
        // The 20 s silence outlasts the watchdog. How many duplicated
        // resends were collapsed depends on how the wall clock interleaves
        // them with lost-`ok` waits on a loaded machine, so it is not
        // counted here (the protocol's unit tests and the simulated-time
        // properties pin the collapse exactly).
        assert!(stats.timeouts > 0, "{stats:?}");
    });
}

#[test]
fn advanced_ok_through_noise_runs_exactly_once_without_overflow() {
    bounded(60, || {
        let scale = 200.0;
        let mock = start_mock(
            MockConfig {
                advanced_ok: true,
                faults: noisy_faults(10_000),
                seed: 5,
                ..MockConfig::default()
            },
            scale,
        );
        let lines = job_lines(20_000);
        let (outcome, _) = send_lines(
            &mock,
            lines.clone(),
            scaled_opts(scale, 0.003),
            Control::default(),
        );
        assert_eq!(outcome, Outcome::Done);
        assert_job_ran_once_in_order(&mock, &lines);
        assert_eq!(mock.stats().rx_overflow_bytes, 0);
    });
}

#[test]
fn minutes_of_m109_do_not_trip_the_watchdog() {
    bounded(60, || {
        let scale = 50.0;
        let mock = start_mock(
            MockConfig {
                heater: HeaterModel {
                    hotend_heat_c_per_s: 1.0,
                    bed_heat_c_per_s: 0.5,
                    ..HeaterModel::default()
                },
                ..MockConfig::default()
            },
            scale,
        );
        let lines: Vec<String> = [
            "M140 S90",
            "M104 S230",
            "M190 S90",
            "M109 S230",
            "G28",
            "G1 X10 F3000",
        ]
        .map(String::from)
        .to_vec();
        let opts = ProtocolOptions {
            timeouts: Timeouts::default().scaled(scale),
            ..ProtocolOptions::default()
        };
        let (outcome, stats) = send_lines(&mock, lines.clone(), opts, Control::default());
        assert_eq!(outcome, Outcome::Done);
        assert_eq!(stats.timeouts, 0, "{stats:?}");
        let rec = mock.record();
        let m190 = rec.iter().position(|e| e.command == "M190 S90").unwrap();
        let g28 = rec.iter().position(|e| e.command == "G28").unwrap();
        // Both heat at once: the hotend's 20 → 229 °C at 1 °C/s (209 s) outlasts the bed's
        // 20 → 89 °C at 0.5 °C/s (138 s): three and a half simulated minutes of waiting.
        let heat_s = rec[g28].at_s - rec[m190].at_s;
        assert!(heat_s > 200.0, "heat-up took {heat_s} simulated s");
        assert_eq!(finished_job(&numbered_commands(&rec)), &lines[..]);
    });
}

#[test]
fn first_interrupt_cancels_safely_second_sends_m112() {
    bounded(30, || {
        // Cancel during a heat-up: M108 ends the wait, then the cancel sequence runs.
        let mock = std::sync::Arc::new(start_mock(MockConfig::default(), 1.0));
        let control = Control::default();
        let (c, m) = (control.clone(), mock.clone());
        std::thread::spawn(move || {
            // Ctrl-C once the heat-up is running.
            while !m.record().iter().any(|e| e.command == "M109 S250") {
                std::thread::sleep(Duration::from_millis(10));
            }
            c.interrupts.store(1, Ordering::SeqCst);
        });
        let lines = vec!["M109 S250".to_string(), "G1 X50 F3000".to_string()];
        let (outcome, _) = send_lines(&mock, lines, ProtocolOptions::default(), control);
        assert_eq!(outcome, Outcome::Cancelled);
        let cmds = numbered_commands(&mock.record());
        assert_eq!(
            after_handshake(&cmds),
            [
                "M109 S250",
                "M104 S0",
                "M140 S0",
                "M107",
                "G91",
                "G1 Z10 F600",
                "G90",
                "G1 X0 Y220 F3000",
                "M84"
            ]
        );
        assert!(mock.firmware().hotend_c() < 100.0);

        let mock = start_mock(MockConfig::default(), 1.0);
        let control = Control::default();
        control.interrupts.store(2, Ordering::SeqCst);
        let (outcome, _) = send_lines(
            &mock,
            vec!["M109 S250".into()],
            ProtocolOptions::default(),
            control,
        );
        assert_eq!(outcome, Outcome::EmergencyStop);
        let t0 = Instant::now();
        while !mock.firmware().is_halted() && t0.elapsed() < Duration::from_secs(5) {
            std::thread::sleep(Duration::from_millis(10));
        }
        assert!(mock.firmware().is_halted());
    });
}

// ----- through the binary ------------------------------------------------

fn shellprint(args: &[&str], limit_s: u64) -> (i32, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_shellprint"))
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run shellprint");
    let t0 = Instant::now();
    loop {
        if let Some(status) = child.try_wait().expect("wait") {
            let out = child.wait_with_output().expect("output");
            let text = String::from_utf8_lossy(&out.stderr).into_owned()
                + &String::from_utf8_lossy(&out.stdout);
            return (status.code().unwrap_or(-1), text);
        }
        if t0.elapsed() > Duration::from_secs(limit_s) {
            let _ = child.kill();
            panic!("shellprint {args:?} exceeded {limit_s} s");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn print_job() -> String {
    let mut g = vec![
        "G90",
        "M83",
        "M140 S60",
        "M104 S205",
        "G28",
        "M190 S60",
        "M109 S205",
        "G92 E0",
        "M106 S255",
    ]
    .into_iter()
    .map(String::from)
    .collect::<Vec<_>>();
    for layer in 0..6 {
        g.push(format!(";LAYER:{layer}"));
        g.push(format!("G1 Z{:.1} F600", 0.2 * (layer + 1) as f64));
        for i in 0..50 {
            g.push(format!(
                "G1 X{} Y{} E0.05 F3000 ; wall",
                20 + i,
                20 + (i * 3) % 40
            ));
        }
    }
    g.extend(["M104 S0", "M140 S0", "M107", "M84"].map(String::from));
    g.join("\n") + "\n"
}

#[test]
fn mid_print_reset_then_the_printed_resume_command_finishes_the_job() {
    bounded(90, || {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("shell.gcode");
        let text = print_job();
        std::fs::write(&file, &text).unwrap();
        let file_s = file.display().to_string();
        let scale = 100.0;
        // Job lines start at N3 (N0 M110, N1 M115, N2 M155): reset on job line 180.
        let mock = start_mock(
            MockConfig {
                faults: FaultPlan {
                    at_line: vec![(183, Fault::Reset)],
                    ..FaultPlan::default()
                },
                ..MockConfig::default()
            },
            scale,
        );
        let port = mock.path().display().to_string();
        let scale_s = scale.to_string();
        let (code, out) = shellprint(
            &[
                "send",
                &file_s,
                "--port",
                &port,
                "--timeout-scale",
                &scale_s,
            ],
            40,
        );
        assert_eq!(code, 1, "{out}");
        assert!(out.contains("the printer reset mid-print"), "{out}");
        let resume_line = out
            .lines()
            .find_map(|l| {
                l.strip_prefix(&format!(
                    "resume with: shellprint send {file_s} --port {port} --resume-from-line "
                ))
            })
            .unwrap_or_else(|| panic!("no resume command in:\n{out}"));
        let resume_line: usize = resume_line.trim().parse().unwrap();
        let run1 = mock.record();
        assert_eq!(mock.stats().resets, 1);

        let (code, out) = shellprint(
            &[
                "send",
                &file_s,
                "--port",
                &port,
                "--timeout-scale",
                &scale_s,
                "--resume-from-line",
                &resume_line.to_string(),
            ],
            40,
        );
        assert_eq!(code, 0, "{out}");
        let all = mock.record();
        let run2 = &all[run1.len()..];

        // No gap: every job line before the resume point completed in run 1.
        let job = lint(&text, &MachineLimits::default()).job;
        let from = job.index_of_file_line(resume_line).unwrap();
        let completed_job: Vec<&Executed> = run1
            .iter()
            .filter(|e| e.n.is_some_and(|n| n >= 3) && e.completed)
            .collect();
        assert!(
            from <= completed_job.len(),
            "resume at {from}, run 1 completed {}",
            completed_job.len()
        );
        assert!(from > 100, "resume point {from} is needlessly early");
        for (e, l) in completed_job.iter().zip(&job.lines) {
            assert_eq!(e.command, l.text());
        }

        // Run 2: handshake, preamble that re-heats, homes X/Y and restores Z/E/fan, then the rest once.
        let all_cmds = numbered_commands(run2);
        let cmds = finished_job(&all_cmds);
        let pre: Vec<String> = resume::preamble(&job, from)
            .iter()
            .map(|c| c.to_string())
            .collect();
        assert_eq!(cmds[..pre.len()], pre[..]);
        for must in ["M190 S60", "M109 S205", "G28 X Y", "M83", "M106 S255"] {
            assert!(
                pre.iter().any(|c| c == must),
                "preamble lacks {must}: {pre:?}"
            );
        }
        let z = resume::state_before(&job, from).logical_mm[2];
        assert!(z > 0.1, "resume height {z}");
        assert!(
            pre.contains(&format!("G92 Z{}", (z * 1e3).round() / 1e3)),
            "{pre:?}"
        );
        let rest: Vec<String> = job.lines[from..].iter().map(|l| l.text()).collect();
        assert_eq!(cmds[pre.len()..], rest[..]);
    });
}

#[test]
fn lint_refuses_long_lines_and_hot_temperatures_before_sending() {
    bounded(30, || {
        let dir = tempfile::tempdir().unwrap();
        let mock = start_mock(MockConfig::default(), 1.0);
        let port = mock.path().display().to_string();
        let long = format!("M117 {}", "a".repeat(115));
        assert_eq!(long.len(), 120);
        for (name, body, expect) in [
            ("long.gcode", format!("G28\n{long}\nG1 X1\n"), "line 2: 12"),
            (
                "hot.gcode",
                "G28\nM104 S200\nM109 S400\n".to_string(),
                "line 3: hotend temperature 400 °C",
            ),
        ] {
            let f = dir.path().join(name);
            std::fs::write(&f, body).unwrap();
            let (code, out) = shellprint(&["send", &f.display().to_string(), "--port", &port], 20);
            assert_eq!(code, 2, "{out}");
            assert!(out.contains("refused before sending"), "{out}");
            assert!(out.contains(expect), "{out}");
        }
        // Not one byte reached the printer.
        assert_eq!(mock.stats().bytes_received, 0);
        // A profile's [machine] table moves the limit.
        let prof = dir.path().join("p.toml");
        std::fs::write(
            &prof,
            "[printer]\nname = \"x\"\n[machine]\nmax_hotend_c = 450\n",
        )
        .unwrap();
        let f = dir.path().join("hot.gcode");
        let (code, out) = shellprint(
            &[
                "send",
                &f.display().to_string(),
                "--port",
                &port,
                "--profile",
                &prof.display().to_string(),
                "--check-only",
            ],
            20,
        );
        assert_eq!(code, 0, "{out}");
    });
}

#[test]
fn ctrl_c_to_the_binary_cancels_safely() {
    bounded(30, || {
        let dir = tempfile::tempdir().unwrap();
        let f = dir.path().join("heat.gcode");
        std::fs::write(&f, "M109 S250\nG28\nG1 X50 F3000\n").unwrap();
        let mock = start_mock(MockConfig::default(), 1.0);
        let port = mock.path().display().to_string();
        let mut child = Command::new(env!("CARGO_BIN_EXE_shellprint"))
            .args(["send", &f.display().to_string(), "--port", &port])
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let t0 = Instant::now();
        while !mock.record().iter().any(|e| e.command == "M109 S250") {
            assert!(t0.elapsed() < Duration::from_secs(10), "M109 never arrived");
            std::thread::sleep(Duration::from_millis(20));
        }
        let kill = Command::new("kill")
            .args(["-INT", &child.id().to_string()])
            .status()
            .unwrap();
        assert!(kill.success());
        let t1 = Instant::now();
        let status = loop {
            if let Some(s) = child.try_wait().unwrap() {
                break s;
            }
            if t1.elapsed() > Duration::from_secs(15) {
                let _ = child.kill();
                panic!("no exit after Ctrl-C");
            }
            std::thread::sleep(Duration::from_millis(20));
        };
        let out = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(status.code(), Some(1), "{err}");
        assert!(err.contains("cancelled: heaters and fan off"), "{err}");
        let cmds = numbered_commands(&mock.record());
        assert_eq!(
            after_handshake(&cmds),
            [
                "M109 S250",
                "M104 S0",
                "M140 S0",
                "M107",
                "G91",
                "G1 Z10 F600",
                "G90",
                "G1 X0 Y220 F3000",
                "M84"
            ]
        );
    });
}

#[test]
fn thermal_runaway_stops_the_job_as_fatal() {
    bounded(30, || {
        let mock = start_mock(
            MockConfig {
                faults: FaultPlan {
                    at_line: vec![(13, Fault::ThermalRunaway)],
                    ..FaultPlan::default()
                },
                ..MockConfig::default()
            },
            100.0,
        );
        let lines = job_lines(50);
        let (outcome, _) = send_lines(&mock, lines, scaled_opts(100.0, 0.1), Control::default());
        assert_eq!(
            outcome,
            Outcome::Fatal("Thermal Runaway, system stopped! Heater_ID: 0".into())
        );
        // Line 13 (job line 10) never ran, nor anything after it.
        let ran = numbered_commands(&mock.record());
        assert_eq!(after_handshake(&ran), &job_lines(10)[..]);
    });
}

#[test]
fn firmware_without_ok_after_resend_is_learnt() {
    bounded(60, || {
        let scale = 200.0;
        let mock = start_mock(
            MockConfig {
                dialect: firmware_mocks::Dialect::Marlin2NoOk,
                faults: FaultPlan {
                    corrupt_in_rate: 0.02,
                    drop_ok_rate: 0.01,
                    ..FaultPlan::default()
                },
                seed: 3,
                ..MockConfig::default()
            },
            scale,
        );
        let lines = job_lines(10_000);
        let (outcome, stats) = send_lines(
            &mock,
            lines.clone(),
            scaled_opts(scale, 0.003),
            Control::default(),
        );
        assert_eq!(outcome, Outcome::Done);
        assert_job_ran_once_in_order(&mock, &lines);
        assert!(stats.resend_requests > 100, "{stats:?}");
    });
}

#[test]
fn ports_are_opened_exclusively() {
    bounded(10, || {
        let mock = start_mock(MockConfig::default(), 1.0);
        let path = mock.path().display().to_string();
        let first = send::open_port(&path, 115_200).expect("first open");
        let second = send::open_port(&path, 115_200);
        assert!(second.is_err(), "a second sender could open the port");
        drop(first);
        assert!(
            send::open_port(&path, 115_200).is_ok(),
            "free again after close"
        );
    });
}

#[test]
fn board_that_resets_on_open_is_waited_for() {
    bounded(30, || {
        // Like an Arduino: opening the port resets it; 1.5 s in the bootloader
        // (bytes lost), then `start`.
        let mock = MockPrinter::start(
            MockConfig::default(),
            LinkConfig {
                reset_on_open_boot_s: Some(1.5),
                ..LinkConfig::default()
            },
        )
        .expect("pseudo-terminal");
        let lines = job_lines(20);
        let (outcome, stats) = send_lines(
            &mock,
            lines.clone(),
            ProtocolOptions::default(),
            Control::default(),
        );
        assert_eq!(outcome, Outcome::Done);
        assert_job_ran_once_in_order(&mock, &lines);
        let ms = mock.stats();
        assert_eq!(ms.resets, 1, "{ms:?}");
        // The sender waited for the banner: nothing was lost in the bootloader.
        assert_eq!(ms.bytes_lost_booting, 0, "{ms:?}");
        assert_eq!(stats.timeouts, 0, "{stats:?}");
        let cmds = numbered_commands(&mock.record());
        assert_eq!(cmds[0], "M110 N0");
        assert_eq!(cmds[1], "M115");
    });
}

// ----- issue 13: the lint and the command line ----------------------------

fn write_tmp(dir: &tempfile::TempDir, name: &str, body: &str) -> String {
    let f = dir.path().join(name);
    std::fs::write(&f, body).unwrap();
    f.display().to_string()
}

/// `G0 Y1e9` used to go out as `G0 Y1 E9` with exit 0.
#[test]
fn numbers_marlin_cannot_read_exit_2_naming_line_and_word() {
    let dir = tempfile::tempdir().unwrap();
    let f = write_tmp(&dir, "e.gcode", "G90\nG0 Y1e9\nG1 X1e400\n");
    let (code, out) = shellprint(&["send", &f, "--port", "mock", "--check-only"], 20);
    assert_eq!(code, 2, "{out}");
    assert!(out.contains("line 2: `Y1e9` has an exponent"), "{out}");
    assert!(out.contains("line 3: `X1e400` has an exponent"), "{out}");
    assert!(!out.contains("fixed"), "{out}");
}

/// A file's own `M110 N0` made `send --port mock` resend forever (6.1 million
/// resends in 609 s); with `M110 N-5` every later line was lost and the job
/// reported as sent. Now the M110 is removed and the job runs, heaters included.
#[test]
fn a_files_own_m110_neither_stalls_nor_loses_lines() {
    bounded(60, || {
        for m110 in ["M110 N0", "M110 N-5"] {
            let text = format!("G90\n{m110}\nM104 S200\nM109 S200\nG1 X50 F600\nM400\n");
            let job = lint(&text, &MachineLimits::default()).job;
            let mock = start_mock(MockConfig::default(), 100.0);
            let lines: Vec<String> = job.lines.iter().map(|l| l.text()).collect();
            let (outcome, _) =
                send_lines(&mock, lines, scaled_opts(100.0, 0.1), Control::default());
            assert_eq!(outcome, Outcome::Done, "{m110}");
            let cmds = numbered_commands(&mock.record());
            assert_eq!(
                finished_job(&cmds),
                ["G90", "M104 S200", "M109 S200", "G1 X50 F600", "M400"],
                "{m110}"
            );
        }
        let dir = tempfile::tempdir().unwrap();
        let f = write_tmp(
            &dir,
            "m110.gcode",
            "G90\nM110 N0\nM104 S200\nM109 S200\nG1 X50 F600\nM400\n",
        );
        let (code, out) = shellprint(
            &[
                "send",
                &f,
                "--port",
                "mock",
                "--mock-time-scale",
                "200",
                "--timeout-scale",
                "200",
            ],
            40,
        );
        assert_eq!(code, 0, "{out}");
        assert!(out.contains("1 M110 line(s) removed"), "{out}");
    });
}

/// `--mock-time-scale inf` grew to 3.9 GB; 0, negative and NaN were accepted.
#[test]
fn bad_time_scales_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let f = write_tmp(&dir, "ok.gcode", "G28\n");
    for opt in ["--timeout-scale", "--mock-time-scale"] {
        for v in ["0", "-1", "NaN", "inf", "1e300", "x"] {
            let (code, out) = shellprint(&["send", &f, "--port", "mock", opt, v], 20);
            assert_eq!(code, 2, "{opt} {v}: {out}");
            assert!(out.contains(opt), "{opt} {v}: {out}");
        }
    }
}

/// The OS error text was repeated twice in messages.
#[test]
fn os_errors_are_said_once() {
    let (code, out) = shellprint(&["send", "/nonexistent/x.gcode", "--port", "mock"], 20);
    assert_eq!(code, 2, "{out}");
    assert_eq!(out.matches("No such file or directory").count(), 1, "{out}");
}

/// Five `send` options had no help text.
#[test]
fn every_send_option_has_help() {
    let (code, out) = shellprint(&["send", "--help"], 20);
    assert_eq!(code, 0, "{out}");
    let lines: Vec<&str> = out.lines().collect();
    let is_opt = |l: &str| l.trim_start().starts_with('-');
    let mut checked = 0;
    for (i, l) in lines.iter().enumerate() {
        if !is_opt(l) {
            continue;
        }
        let spec_end = l.find("  ").map(|k| k + 2);
        let inline = l
            .trim_start()
            .split_once("  ")
            .is_some_and(|(_, h)| !h.trim().is_empty());
        let next = lines
            .get(i + 1)
            .is_some_and(|n| !n.trim().is_empty() && !is_opt(n));
        assert!(
            inline || next,
            "no help for `{}` (at {spec_end:?})",
            l.trim()
        );
        checked += 1;
    }
    assert!(checked >= 20, "{checked} options in:\n{out}");
}
