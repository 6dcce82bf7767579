// `mock-printer`: a mock Marlin printer on a pseudo-terminal. Prints the
// path to open (e.g. `/dev/pts/7`) and runs until killed.

use firmware_mocks::{Dialect, Fault, LinkConfig, MockConfig, MockPrinter};
use std::process::ExitCode;

const USAGE: &str =
    "usage: mock-printer [--dialect NAME] [--advanced-ok] [--baud N] [--time-scale S]
  [--rx-buffer BYTES] [--queue N] [--seed N] [--reset-on-open SECONDS]
  [--corrupt-in RATE] [--corrupt-out RATE] [--drop-ok RATE] [--duplicate-resend RATE]
  [--silence RATE:SECONDS] [--reset-rate RATE] [--discard RATE]
  [--at LINE:FAULT]...   FAULT = corrupt-in | corrupt-out | drop-ok | duplicate-resend |
                                 silence=SECONDS | reset | thermal-runaway
  NAME = marlin2 (default) | marlin2-no-ok | marlin1 | prusa | reprap | repetier |
         smoothie | klipper | host-sim   (--no-ok-after-resend = --dialect marlin2-no-ok)
  RATE is a probability per line, 0..=1; --discard is the host simulator's resend_ratio noise";

/// Largest simulated seconds per wall second.
const MAX_TIME_SCALE: f64 = 1e9;

fn parse_fault(s: &str) -> Result<(i64, Fault), String> {
    let (line, f) = s
        .split_once(':')
        .ok_or(format!("--at {s}: expected LINE:FAULT"))?;
    let line: i64 = line
        .parse()
        .map_err(|_| format!("--at {s}: bad line number"))?;
    let fault = match f {
        "corrupt-in" => Fault::CorruptIn,
        "corrupt-out" => Fault::CorruptOut,
        "drop-ok" => Fault::DropOk,
        "duplicate-resend" => Fault::DuplicateResend,
        "reset" => Fault::Reset,
        "thermal-runaway" => Fault::ThermalRunaway,
        _ => match f.strip_prefix("silence=").map(str::parse::<f64>) {
            Some(Ok(s)) => Fault::Silence { s },
            _ => return Err(format!("--at {s}: unknown fault `{f}`")),
        },
    };
    Ok((line, fault))
}

fn parse(args: &[String]) -> Result<(MockConfig, LinkConfig), String> {
    let mut cfg = MockConfig::default();
    let mut link = LinkConfig::default();
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut val = || it.next().cloned().ok_or(format!("{a}: missing value"));
        let num = |v: String| match v.parse::<f64>() {
            Ok(x) if x.is_finite() && x >= 0.0 => Ok(x),
            _ => Err(format!("{a}: `{v}` is not a non-negative number")),
        };
        let rate = |v: String| match num(v.clone()) {
            Ok(x) if x <= 1.0 => Ok(x),
            _ => Err(format!("{a}: `{v}` is not a rate in 0..=1")),
        };
        match a.as_str() {
            "--advanced-ok" => cfg.advanced_ok = true,
            "--no-ok-after-resend" => cfg.dialect = Dialect::Marlin2NoOk,
            "--dialect" => {
                let v = val()?;
                cfg.dialect = Dialect::from_name(&v).ok_or(format!(
                    "--dialect: unknown `{v}`; one of {}",
                    Dialect::names()
                ))?;
            }
            "--baud" => link.baud = Some(num(val()?)?.clamp(300.0, 1e7) as u32),
            "--time-scale" => {
                let v = num(val()?)?;
                if !(v > 0.0 && v <= MAX_TIME_SCALE) {
                    return Err(format!("--time-scale: must be in (0, {MAX_TIME_SCALE:e}]"));
                }
                link.time_scale = v;
            }
            "--reset-on-open" => link.reset_on_open_boot_s = Some(num(val()?)?),
            "--rx-buffer" => cfg.rx_buffer_bytes = num(val()?)?.clamp(2.0, 1e6) as usize,
            "--queue" => cfg.queue_size = num(val()?)?.clamp(1.0, 1e4) as usize,
            "--seed" => cfg.seed = num(val()?)? as u64,
            "--corrupt-in" => cfg.faults.corrupt_in_rate = rate(val()?)?,
            "--corrupt-out" => cfg.faults.corrupt_out_rate = rate(val()?)?,
            "--drop-ok" => cfg.faults.drop_ok_rate = rate(val()?)?,
            "--duplicate-resend" => cfg.faults.duplicate_resend_rate = rate(val()?)?,
            "--discard" => cfg.faults.discard_rate = rate(val()?)?,
            "--reset-rate" => cfg.faults.reset_rate = rate(val()?)?,
            "--silence" => {
                let v = val()?;
                let (r, s) = v
                    .split_once(':')
                    .ok_or("--silence: expected RATE:SECONDS")?;
                cfg.faults.silence_rate = rate(r.into())?;
                cfg.faults.silence_s = num(s.into())?;
            }
            "--at" => cfg.faults.at_line.push(parse_fault(&val()?)?),
            "-h" | "--help" => return Err(USAGE.into()),
            _ => return Err(format!("unknown argument `{a}`\n{USAGE}")),
        }
    }
    Ok((cfg, link))
}

pub fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let (cfg, link) = match parse(&args) {
        Ok(x) => x,
        Err(e) => {
            eprintln!("{e}");
            return ExitCode::from(2);
        }
    };
    let printer = match MockPrinter::start(cfg, link) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: cannot open a pseudo-terminal: {e}");
            return ExitCode::from(1);
        }
    };
    println!("{}", printer.path().display());
    eprintln!(
        "mock-printer: listening on {} (Ctrl-C to stop)",
        printer.path().display()
    );
    loop {
        std::thread::sleep(std::time::Duration::from_secs(3600));
    }
}
