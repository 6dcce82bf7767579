//! `shellprint send` and `shellprint ports`.

use anyhow::{Context, bail};
use clap::Args;
use shellprint::gcode::lint::{MachineLimits, lint};
use shellprint::send::{self, Control, Event, Outcome, Protocol, ProtocolOptions, Timeouts};
use std::io::{BufRead, IsTerminal};
use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::Ordering;

/// Simulated time the mock spends in its bootloader after a DTR reset, s.
const MOCK_BOOT_S: f64 = 1.5;
/// Largest accepted `--timeout-scale` / `--mock-time-scale`: a million times
/// real time already runs a day-long print in a tenth of a second.
const MAX_TIME_SCALE: f64 = 1e6;

/// A time scale: a finite number in (0, MAX_TIME_SCALE].
fn time_scale(s: &str) -> Result<f64, String> {
    let v: f64 = s.parse().map_err(|_| format!("`{s}` is not a number"))?;
    if !(v.is_finite() && v > 0.0 && v <= MAX_TIME_SCALE) {
        return Err(format!(
            "must be a positive number of at most {MAX_TIME_SCALE:e}, got `{s}`"
        ));
    }
    Ok(v)
}

#[derive(Args, Debug)]
pub struct SendArgs {
    /// G-code file to print.
    pub file: PathBuf,
    /// Serial port (e.g. /dev/ttyUSB0), or `mock` for the built-in mock printer.
    #[arg(long)]
    pub port: String,
    /// Baud rate (default: the profile's `machine.baud`, else 115200).
    #[arg(long)]
    pub baud: Option<u32>,
    /// Printer profile: a name from `shellprint presets` or a TOML file; its
    /// `[machine]` table gives the lint's limits and the baud rate.
    #[arg(long)]
    pub profile: Option<PathBuf>,
    /// Highest hotend temperature the lint lets through, °C (default: the profile's, else 260).
    #[arg(long)]
    pub max_hotend_c: Option<f64>,
    /// Highest bed temperature the lint lets through, °C (default: the profile's, else 110).
    #[arg(long)]
    pub max_bed_c: Option<f64>,
    /// Bed size along X for the lint's bounds check, mm (default: the profile's, else 220).
    #[arg(long)]
    pub bed_x_mm: Option<f64>,
    /// Bed size along Y, mm (default: the profile's, else 220).
    #[arg(long)]
    pub bed_y_mm: Option<f64>,
    /// Build height along Z, mm (default: the profile's, else 250).
    #[arg(long)]
    pub bed_z_mm: Option<f64>,
    /// Resume after a reset from this file line (re-heats, homes X/Y, restores Z, E, fan).
    #[arg(long, conflicts_with = "resume_layer")]
    pub resume_from_line: Option<usize>,
    /// Resume after a reset from the start of this layer.
    #[arg(long)]
    pub resume_layer: Option<u32>,
    /// Keep one line in flight even if the printer reports ADVANCED_OK.
    #[arg(long)]
    pub no_advanced_ok: bool,
    /// The printer's serial receive buffer, bytes (128 on AVR boards).
    #[arg(long, default_value_t = 128, value_parser = clap::value_parser!(u32).range(64..=65536))]
    pub rx_buffer: u32,
    /// Divide every watchdog timeout by this (for a mock running faster than real time).
    #[arg(long, default_value_t = 1.0, value_parser = time_scale, allow_hyphen_values = true)]
    pub timeout_scale: f64,
    /// Lint only; send nothing.
    #[arg(long)]
    pub check_only: bool,
    /// Progress as plain lines even on a terminal.
    #[arg(long)]
    pub plain: bool,
    /// Mock printer: simulated seconds per real second.
    #[arg(long, default_value_t = 1.0, value_parser = time_scale, allow_hyphen_values = true)]
    pub mock_time_scale: f64,
    /// Mock printer: answer with ADVANCED_OK (`ok N P B`).
    #[arg(long)]
    pub mock_advanced_ok: bool,
    /// Mock printer: emulate the link at the baud rate (bytes per second = baud / 10).
    #[arg(long)]
    pub mock_emulate_baud: bool,
    /// Mock printer: reset when the port is opened, like a DTR-reset Arduino board.
    #[arg(long)]
    pub mock_dtr_reset: bool,
}

fn limits(args: &SendArgs) -> anyhow::Result<MachineLimits> {
    let mut l = match &args.profile {
        Some(p) if p.is_file() => {
            let text = std::fs::read_to_string(p).map_err(|e| shellprint::Error::io(p, e))?;
            MachineLimits::from_profile_toml(&text, &p.display().to_string())?
        }
        Some(name) => {
            // A built-in profile, by name: the same `[machine]` table.
            let name = name.display().to_string();
            let text = shellprint::printer::builtin_text(&name)?;
            MachineLimits::from_profile_toml(text, &format!("profile {name}"))?
        }
        None => MachineLimits::default(),
    };
    if let Some(v) = args.max_hotend_c {
        l.max_hotend_c = v;
    }
    if let Some(v) = args.max_bed_c {
        l.max_bed_c = v;
    }
    if let Some(v) = args.bed_x_mm {
        l.bed_x_mm = v;
    }
    if let Some(v) = args.bed_y_mm {
        l.bed_y_mm = v;
    }
    if let Some(v) = args.bed_z_mm {
        l.bed_z_mm = v;
    }
    if let Some(b) = args.baud {
        l.baud = b;
    }
    l.validate()?;
    Ok(l)
}

fn hms(s: f64) -> String {
    let s = s.max(0.0) as u64;
    format!("{}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60)
}

/// Ctrl-C / SIGTERM count interrupts; SIGUSR1 pauses, SIGUSR2 resumes;
/// on a terminal, `p`, `r` and `c` + Enter do the same.
fn install_controls(control: &Control) -> anyhow::Result<()> {
    use signal_hook::consts::{SIGINT, SIGTERM, SIGUSR1, SIGUSR2};
    for sig in [SIGINT, SIGTERM] {
        let c = control.interrupts.clone();
        // SAFETY: the handler only touches an atomic.
        unsafe {
            signal_hook::low_level::register(sig, move || {
                c.fetch_add(1, Ordering::SeqCst);
            })
        }
        .context("installing the Ctrl-C handler")?;
    }
    signal_hook::flag::register(SIGUSR1, control.paused.clone()).context("installing SIGUSR1")?;
    let p = control.paused.clone();
    // SAFETY: the handler only touches an atomic.
    unsafe { signal_hook::low_level::register(SIGUSR2, move || p.store(false, Ordering::SeqCst)) }
        .context("installing SIGUSR2")?;
    if std::io::stdin().is_terminal() {
        let c = control.clone();
        std::thread::spawn(move || {
            for line in std::io::stdin().lock().lines().map_while(Result::ok) {
                match line.trim() {
                    "p" => c.paused.store(true, Ordering::SeqCst),
                    "r" => c.paused.store(false, Ordering::SeqCst),
                    "c" => {
                        c.interrupts.fetch_add(1, Ordering::SeqCst);
                    }
                    _ => eprintln!("keys: p + Enter pause, r + Enter resume, c + Enter cancel"),
                }
            }
        });
    }
    Ok(())
}

pub fn run(args: SendArgs) -> anyhow::Result<ExitCode> {
    let limits = limits(&args)?;
    let file = args.file.display().to_string();
    let text = std::fs::read(&args.file).map_err(|e| shellprint::Error::io(&args.file, e))?;
    let text = String::from_utf8_lossy(&text);
    let report = lint(&text, &limits).into_result(&file)?;
    for f in &report.fixes {
        eprintln!("lint: fixed: {f}");
    }
    let job = report.job;
    let from = match (args.resume_from_line, args.resume_layer) {
        (Some(l), _) => job.index_of_file_line(l).ok_or_else(|| {
            shellprint::Error::spec(
                "--resume-from-line",
                format!("{file} has no command at or after line {l}"),
            )
        })?,
        (_, Some(layer)) => job.index_of_layer(layer).ok_or_else(|| {
            shellprint::Error::spec("--resume-layer", format!("{file} has no layer {layer}"))
        })?,
        _ => 0,
    };
    eprintln!(
        "lint: {} commands, {} layers, about {} of moves; limits hotend {} °C, bed {} °C, bed {}×{}×{} mm",
        job.lines.len(),
        job.layers,
        hms(job.estimated_s()),
        limits.max_hotend_c,
        limits.max_bed_c,
        limits.bed_x_mm,
        limits.bed_y_mm,
        limits.bed_z_mm
    );
    if args.check_only {
        return Ok(ExitCode::SUCCESS);
    }

    // The port: a real one, or the mock on a pseudo-terminal.
    let _mock;
    let port_path = if args.port == "mock" {
        let (m, p) = start_mock(&args, &limits)?;
        eprintln!("mock printer on {p}");
        _mock = Some(m);
        p
    } else {
        _mock = None;
        args.port.clone()
    };
    let port = send::open_port(&port_path, limits.baud)?;

    let stream = send::job_stream(&job, from);
    let opts = ProtocolOptions {
        timeouts: Timeouts::default().scaled(args.timeout_scale),
        rx_buffer_bytes: args.rx_buffer as usize,
        use_advanced_ok: !args.no_advanced_ok,
        ..ProtocolOptions::default()
    };
    let mut protocol = Protocol::new(stream, opts);
    let control = Control::default();
    install_controls(&control)?;
    if from > 0 {
        eprintln!(
            "resuming at file line {} (layer {}) after a preamble that re-heats, homes X/Y and restores Z/E/fan",
            job.lines[from].file_line, job.lines[from].layer
        );
    }

    // Progress: indicatif on a terminal, plain lines otherwise.
    let fancy = std::io::stderr().is_terminal() && !args.plain;
    let total = job.lines.len();
    let bar = if fancy {
        let b = indicatif::ProgressBar::new(total as u64);
        if let Ok(style) = indicatif::ProgressStyle::with_template("{bar:30} {percent:>3}% {msg}") {
            b.set_style(style);
        }
        b
    } else {
        indicatif::ProgressBar::hidden()
    };
    let mut suffix = vec![0.0; total + 1];
    for i in (0..total).rev() {
        suffix[i] = suffix[i + 1] + job.lines[i].duration_s;
    }
    let mut last_plain_pct = -1i64;
    let mut last_plain_s = 0.0;
    let mut observe = |p: &mut Protocol, now: f64| {
        for e in p.take_events() {
            let msg = match e {
                Event::Message(m) => Some(format!("printer: {m}")),
                Event::PrinterError(m) => Some(format!("printer error: {m}")),
                Event::Connected {
                    advanced_ok,
                    firmware,
                } => Some(format!(
                    "connected: {firmware}{}",
                    if advanced_ok {
                        " (ADVANCED_OK: several lines in flight)"
                    } else {
                        ""
                    }
                )),
                Event::Temps(_) | Event::Busy(_) => None,
            };
            if let Some(m) = msg {
                bar.suspend(|| eprintln!("{m}"));
            }
        }
        let done = p.job_lines_confirmed().min(total);
        let layer = p
            .last_job_index_sent()
            .map_or(0, |i| job.lines[i].layer_ordinal);
        let t = p.temps();
        let paused = if p.is_paused() { " PAUSED" } else { "" };
        let msg = format!(
            "layer {layer}/{} T:{:.0}/{:.0} B:{:.0}/{:.0} elapsed {} left ~{}{paused}",
            job.layers,
            t.hotend_c,
            t.hotend_target_c,
            t.bed_c,
            t.bed_target_c,
            hms(now),
            hms(suffix[done])
        );
        if fancy {
            bar.set_position(done as u64);
            bar.set_message(msg);
        } else {
            let pct = (100 * done / total.max(1)) as i64;
            if pct / 10 != last_plain_pct / 10 || now - last_plain_s >= 30.0 {
                eprintln!("progress: {pct}% ({done}/{total} lines) {msg}");
                last_plain_pct = pct;
                last_plain_s = now;
            }
        }
    };
    let t0 = std::time::Instant::now();
    let outcome = send::run_session(
        port,
        &port_path,
        &mut protocol,
        &control,
        send::cancel_sequence(&limits),
        &mut observe,
    )?;
    bar.finish_and_clear();
    let stats = *protocol.stats();
    let elapsed = t0.elapsed().as_secs_f64();
    eprintln!("{}", send::report(&stats, elapsed));
    match outcome {
        Outcome::Done => {
            eprintln!("done: {file} sent completely");
            Ok(ExitCode::SUCCESS)
        }
        Outcome::Cancelled => {
            eprintln!("cancelled: heaters and fan off, nozzle lifted and parked");
            Ok(ExitCode::from(1))
        }
        Outcome::EmergencyStop => {
            eprintln!("emergency stop: M112 sent; the printer must be reset");
            Ok(ExitCode::from(1))
        }
        Outcome::Reset { resume_index } => {
            let line = job.lines.get(resume_index).map_or(0, |l| l.file_line);
            let layer = job.lines.get(resume_index).map_or(0, |l| l.layer);
            eprintln!(
                "error: the printer reset mid-print (it printed `start`) and lost its state; stopped."
            );
            eprintln!(
                "resume with: shellprint send {} --port {} --resume-from-line {line}",
                args.file.display(),
                args.port
            );
            eprintln!("  (or from the start of layer {layer}: --resume-layer {layer})");
            Ok(ExitCode::from(1))
        }
        Outcome::Fatal(m) => {
            eprintln!("error: the printer stopped with a fatal error: {m}");
            Ok(ExitCode::from(1))
        }
        Outcome::Dead(m) => {
            eprintln!("error: the printer stopped answering: {m}");
            Ok(ExitCode::from(1))
        }
        Outcome::NoPrinter => bail!(
            "{port_path}: no answer to M110; is it a Marlin printer at {} baud?",
            limits.baud
        ),
    }
}

/// The mock printer on a pseudo-terminal, and the terminal's path.
#[cfg(unix)]
fn start_mock(
    args: &SendArgs,
    limits: &MachineLimits,
) -> anyhow::Result<(firmware_mocks::MockPrinter, String)> {
    let cfg = firmware_mocks::MockConfig {
        advanced_ok: args.mock_advanced_ok,
        ..Default::default()
    };
    let link = firmware_mocks::LinkConfig {
        baud: args.mock_emulate_baud.then_some(limits.baud),
        time_scale: args.mock_time_scale,
        reset_on_open_boot_s: args.mock_dtr_reset.then_some(MOCK_BOOT_S),
    };
    let m = firmware_mocks::MockPrinter::start(cfg, link).context("starting the mock printer")?;
    let p = m.path().display().to_string();
    Ok((m, p))
}

/// Pseudo-terminals exist only on Unix: elsewhere `--port mock` is refused.
#[cfg(not(unix))]
fn start_mock(_args: &SendArgs, _limits: &MachineLimits) -> anyhow::Result<((), String)> {
    anyhow::bail!(shellprint::Error::spec(
        "--port",
        "the mock printer runs on a pseudo-terminal, which this system does not have"
    ))
}

pub fn ports() -> anyhow::Result<ExitCode> {
    let ports = send::list_ports()?;
    if ports.is_empty() {
        eprintln!("no serial ports found (a printer shows up as /dev/ttyUSB* or /dev/ttyACM*)");
    }
    for (path, desc) in ports {
        println!("{path}\t{desc}");
    }
    Ok(ExitCode::SUCCESS)
}
