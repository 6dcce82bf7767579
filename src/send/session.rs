//! Driving the protocol over a serial port (or a pseudo-terminal).

use super::protocol::{Outcome, Protocol};
use crate::gcode::Command;
use std::io::Read;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, mpsc};
use std::time::{Duration, Instant};

/// How long the reader blocks before looking at its stop flag.
const READ_TIMEOUT: Duration = Duration::from_millis(50);
/// Longest wait between looks at the operator's controls.
const CONTROL_POLL_S: f64 = 0.05;
/// How often the observer is called.
const OBSERVE_EVERY_S: f64 = 0.1;

#[derive(Debug, thiserror::Error)]
pub enum SendError {
    #[error("serial port {port}")]
    Port {
        port: String,
        #[source]
        source: serialport::Error,
    },
    #[error("serial port {port}")]
    Io {
        port: String,
        #[source]
        source: std::io::Error,
    },
}

/// Operator controls, set from signal handlers or a keyboard thread.
#[derive(Debug, Clone, Default)]
pub struct Control {
    /// Ctrl-C count: 1 = cancel safely, 2 = emergency stop.
    pub interrupts: Arc<AtomicUsize>,
    pub paused: Arc<AtomicBool>,
}

/// Opens a serial port exclusively, 8N1, no flow control.
pub fn open_port(path: &str, baud: u32) -> Result<Box<dyn serialport::SerialPort>, SendError> {
    serialport::new(path, baud)
        .timeout(READ_TIMEOUT)
        .exclusive(true)
        .open()
        .map_err(|source| SendError::Port {
            port: path.to_string(),
            source,
        })
}

/// The serial ports the system knows, as `(path, description)`.
pub fn list_ports() -> Result<Vec<(String, String)>, SendError> {
    let ports = serialport::available_ports().map_err(|source| SendError::Port {
        port: "(enumeration)".into(),
        source,
    })?;
    Ok(ports
        .into_iter()
        .map(|p| {
            let d = match p.port_type {
                serialport::SerialPortType::UsbPort(u) => format!(
                    "USB {:04x}:{:04x} {} {}",
                    u.vid,
                    u.pid,
                    u.manufacturer.unwrap_or_default(),
                    u.product.unwrap_or_default()
                ),
                serialport::SerialPortType::PciPort => "PCI".into(),
                serialport::SerialPortType::BluetoothPort => "Bluetooth".into(),
                serialport::SerialPortType::Unknown => "unknown".into(),
            };
            (p.port_name, d.trim().to_string())
        })
        .collect())
}

enum Incoming {
    Line(String),
    Failed(std::io::Error),
}

fn reader(
    mut port: Box<dyn serialport::SerialPort>,
    tx: mpsc::Sender<Incoming>,
    stop: Arc<AtomicBool>,
) {
    let mut buf = [0u8; 4096];
    let mut line = Vec::new();
    while !stop.load(Ordering::SeqCst) {
        match port.read(&mut buf) {
            Ok(0) => continue,
            Ok(n) => {
                for &b in &buf[..n] {
                    if b == b'\n' {
                        let s = String::from_utf8_lossy(&line)
                            .trim_end_matches('\r')
                            .to_string();
                        line.clear();
                        if tx.send(Incoming::Line(s)).is_err() {
                            return;
                        }
                    } else if line.len() < 1024 {
                        line.push(b);
                    }
                }
            }
            Err(e)
                if e.kind() == std::io::ErrorKind::TimedOut
                    || e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => {
                let _ = tx.send(Incoming::Failed(e));
                return;
            }
        }
    }
}

/// Runs `protocol` over `port` until it has an outcome. `cancel` is sent on
/// the first interrupt; the second sends M112. `observe` is called about ten
/// times a second with the protocol and the elapsed time (for progress).
pub fn run_session(
    port: Box<dyn serialport::SerialPort>,
    port_name: &str,
    protocol: &mut Protocol,
    control: &Control,
    cancel: Vec<Command>,
    observe: &mut dyn FnMut(&mut Protocol, f64),
) -> Result<Outcome, SendError> {
    let io_err = |source| SendError::Io {
        port: port_name.to_string(),
        source,
    };
    let read_half = port.try_clone().map_err(|source| SendError::Port {
        port: port_name.to_string(),
        source,
    })?;
    let mut port = port;
    let (tx, rx) = mpsc::channel();
    let stop = Arc::new(AtomicBool::new(false));
    let stop2 = stop.clone();
    let reader = std::thread::spawn(move || reader(read_half, tx, stop2));
    let start = Instant::now();
    let clock = || start.elapsed().as_secs_f64();
    let mut handled_interrupts = 0;
    let mut last_observe = f64::NEG_INFINITY;
    let mut batch = Vec::with_capacity(4096);
    let result = loop {
        let now = clock();
        let interrupts = control.interrupts.load(Ordering::SeqCst);
        if interrupts > handled_interrupts {
            handled_interrupts = interrupts;
            if interrupts == 1 {
                protocol.cancel(cancel.iter().map(|c| c.to_string()).collect());
            } else {
                protocol.emergency_stop();
            }
        }
        let paused = control.paused.load(Ordering::SeqCst);
        if paused != protocol.is_paused() {
            protocol.set_paused(paused);
        }
        batch.clear();
        while let Some(b) = protocol.poll_transmit(now) {
            batch.extend_from_slice(&b);
            if batch.len() >= 4096 {
                break;
            }
        }
        if !batch.is_empty()
            && let Err(e) = write_patiently(&mut *port, &batch, control)
        {
            break Err(io_err(e));
        }
        if now - last_observe >= OBSERVE_EVERY_S {
            observe(protocol, now);
            last_observe = now;
        }
        if let Some(o) = protocol.outcome() {
            break Ok(o.clone());
        }
        let wait = protocol
            .next_deadline()
            .map_or(CONTROL_POLL_S, |d| (d - now).clamp(0.0, CONTROL_POLL_S));
        match rx.recv_timeout(Duration::from_secs_f64(wait)) {
            Ok(Incoming::Line(l)) => {
                protocol.on_line(&l, clock());
                while let Ok(m) = rx.try_recv() {
                    match m {
                        Incoming::Line(l) => protocol.on_line(&l, clock()),
                        Incoming::Failed(e) => return finish(stop, reader, Err(io_err(e))),
                    }
                }
            }
            Ok(Incoming::Failed(e)) => break Err(io_err(e)),
            Err(mpsc::RecvTimeoutError::Timeout) => {}
            Err(mpsc::RecvTimeoutError::Disconnected) => {
                break Err(io_err(std::io::Error::other("reader stopped")));
            }
        }
        protocol.on_tick(clock());
    };
    observe(protocol, clock());
    finish(stop, reader, result)
}

/// Writes everything, waiting out a full output buffer (the port's timeout
/// makes a blocked write return); gives up only on a real error, or when the
/// operator insists (second Ctrl-C) and the bytes are not the M112 itself.
fn write_patiently(
    port: &mut dyn serialport::SerialPort,
    mut bytes: &[u8],
    control: &Control,
) -> std::io::Result<()> {
    let start_interrupts = control.interrupts.load(Ordering::SeqCst);
    while !bytes.is_empty() {
        match port.write(bytes) {
            Ok(0) => return Err(std::io::Error::other("port accepts no more bytes")),
            Ok(n) => bytes = &bytes[n..],
            Err(e)
                if matches!(
                    e.kind(),
                    std::io::ErrorKind::TimedOut
                        | std::io::ErrorKind::Interrupted
                        | std::io::ErrorKind::WouldBlock
                ) =>
            {
                if control.interrupts.load(Ordering::SeqCst) > start_interrupts.max(1) {
                    return Err(std::io::Error::other("write abandoned by the operator"));
                }
            }
            Err(e) => return Err(e),
        }
    }
    port.flush()
}

fn finish(
    stop: Arc<AtomicBool>,
    reader: std::thread::JoinHandle<()>,
    r: Result<Outcome, SendError>,
) -> Result<Outcome, SendError> {
    stop.store(true, Ordering::SeqCst);
    let _ = reader.join();
    r
}
