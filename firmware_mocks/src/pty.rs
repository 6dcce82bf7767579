//! Runs the mock firmware on a pseudo-terminal, in a thread.
//!
//! The sender opens the slave side (its path, e.g. `/dev/pts/7`) like a serial
//! port. Bytes cross the emulated link at `baud / 10` bytes per second in each
//! direction (8N1), queued on the host side like a USB-serial bridge does;
//! the firmware's own receive ring overflows as on the board. Simulated time
//! runs `time_scale` times faster than wall time; the baud rate is wall time.

use crate::firmware::{Executed, Firmware, MockConfig, MockStats};
use std::collections::VecDeque;
use std::ffi::CStr;
use std::io;
use std::os::fd::{AsRawFd, FromRawFd, OwnedFd};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

/// Longest the runner sleeps between looks at the link.
const MAX_NAP: Duration = Duration::from_millis(2);

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkConfig {
    /// Emulated baud rate; `None` moves bytes as fast as the pty does.
    pub baud: Option<u32>,
    /// Simulated seconds per wall-clock second.
    pub time_scale: f64,
    /// Reset the board whenever the port is opened, as DTR does to Arduino-style
    /// boards, spending this many simulated seconds in the bootloader (bytes sent
    /// meanwhile are lost) before the `start` banner.
    pub reset_on_open_boot_s: Option<f64>,
}

impl Default for LinkConfig {
    fn default() -> Self {
        LinkConfig {
            baud: None,
            time_scale: 1.0,
            reset_on_open_boot_s: None,
        }
    }
}

/// A running mock printer.
pub struct MockPrinter {
    path: PathBuf,
    fw: Arc<Mutex<Firmware>>,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

fn cvt(r: libc::c_int) -> io::Result<libc::c_int> {
    if r < 0 {
        Err(io::Error::last_os_error())
    } else {
        Ok(r)
    }
}

fn set_raw(fd: libc::c_int) -> io::Result<()> {
    // SAFETY: termios is plain data filled by tcgetattr on a valid fd.
    unsafe {
        let mut t: libc::termios = std::mem::zeroed();
        cvt(libc::tcgetattr(fd, &mut t))?;
        libc::cfmakeraw(&mut t);
        cvt(libc::tcsetattr(fd, libc::TCSANOW, &t))?;
    }
    Ok(())
}

/// Opens a pseudo-terminal pair: (master, slave kept open, slave path).
fn open_pty() -> io::Result<(OwnedFd, OwnedFd, PathBuf)> {
    // SAFETY: plain libc calls on fds we own; ptsname_r writes into our buffer.
    unsafe {
        let m = cvt(libc::posix_openpt(libc::O_RDWR | libc::O_NOCTTY))?;
        let master = OwnedFd::from_raw_fd(m);
        cvt(libc::grantpt(m))?;
        cvt(libc::unlockpt(m))?;
        let mut buf = [0 as libc::c_char; 128];
        let r = libc::ptsname_r(m, buf.as_mut_ptr(), buf.len());
        if r != 0 {
            return Err(io::Error::from_raw_os_error(r));
        }
        let path = CStr::from_ptr(buf.as_ptr()).to_owned();
        let s = cvt(libc::open(path.as_ptr(), libc::O_RDWR | libc::O_NOCTTY))?;
        let slave = OwnedFd::from_raw_fd(s);
        set_raw(s)?;
        let fl = cvt(libc::fcntl(m, libc::F_GETFL))?;
        cvt(libc::fcntl(m, libc::F_SETFL, fl | libc::O_NONBLOCK))?;
        Ok((
            master,
            slave,
            PathBuf::from(path.to_string_lossy().into_owned()),
        ))
    }
}

impl MockPrinter {
    /// Starts the firmware on a new pseudo-terminal.
    pub fn start(cfg: MockConfig, link: LinkConfig) -> io::Result<MockPrinter> {
        if !(link.time_scale.is_finite() && link.time_scale > 0.0) {
            return Err(io::Error::new(
                io::ErrorKind::InvalidInput,
                format!(
                    "time scale must be a positive number, got {}",
                    link.time_scale
                ),
            ));
        }
        let (master, slave, path) = open_pty()?;
        // Without a slave fd of our own the master sees when the port is opened.
        let slave = if link.reset_on_open_boot_s.is_some() {
            drop(slave);
            None
        } else {
            Some(slave)
        };
        let fw = Arc::new(Mutex::new(Firmware::new(cfg)));
        let stop = Arc::new(AtomicBool::new(false));
        let (fw2, stop2) = (fw.clone(), stop.clone());
        let thread = std::thread::Builder::new()
            .name("mock-printer".into())
            .spawn(move || {
                let _slave = slave;
                run(master, fw2, stop2, link);
            })?;
        Ok(MockPrinter {
            path,
            fw,
            stop,
            thread: Some(thread),
        })
    }

    /// The slave side's path, to open as a serial port.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Locks the firmware (the runner waits meanwhile).
    pub fn firmware(&self) -> MutexGuard<'_, Firmware> {
        self.fw.lock().unwrap_or_else(|e| e.into_inner())
    }

    pub fn record(&self) -> Vec<Executed> {
        self.firmware().record().to_vec()
    }

    pub fn stats(&self) -> MockStats {
        self.firmware().stats().clone()
    }

    /// Resets the board now, as a DTR toggle or a brown-out would.
    pub fn reset(&self) {
        self.firmware().reset();
    }
}

impl Drop for MockPrinter {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

/// How many bytes of `wire` may move after `dt_s` at `bps` bytes per second.
/// The byte clock only runs while bytes wait: when they arrive on an idle
/// wire (`was_empty`), the credit starts from zero.
fn metered(
    wire: &VecDeque<u8>,
    credit: &mut f64,
    bps: Option<f64>,
    dt_s: f64,
    was_empty: bool,
) -> usize {
    match bps {
        None => wire.len(),
        Some(r) => {
            if was_empty {
                *credit = 0.0;
            } else {
                *credit += dt_s * r;
            }
            let n = (*credit as usize).min(wire.len());
            *credit -= n as f64;
            if wire.len() == n {
                *credit = credit.min(1.0);
            }
            n
        }
    }
}

fn run(master: OwnedFd, fw: Arc<Mutex<Firmware>>, stop: Arc<AtomicBool>, link: LinkConfig) {
    let fd = master.as_raw_fd();
    let start = Instant::now();
    let bps = link.baud.map(|b| b as f64 / 10.0);
    let scale = if link.time_scale > 0.0 {
        link.time_scale
    } else {
        1.0
    };
    let (mut wire_in, mut wire_out) = (VecDeque::<u8>::new(), VecDeque::<u8>::new());
    let (mut in_credit, mut out_credit) = (0.0f64, 0.0f64);
    let mut last = start;
    let mut buf = vec![0u8; 4096];
    let mut next_event_s = f64::INFINITY;
    let watch_open = link.reset_on_open_boot_s.is_some();
    let mut host_open = !watch_open;
    while !stop.load(Ordering::SeqCst) {
        // Sleep until input, a due byte or the firmware's next event.
        let elapsed = last.duration_since(start).as_secs_f64();
        let mut nap = MAX_NAP;
        if !wire_in.is_empty() || !wire_out.is_empty() {
            nap = Duration::from_micros(100);
        } else if next_event_s.is_finite() {
            let d = (next_event_s / scale - elapsed).max(0.0);
            nap = nap.min(Duration::from_secs_f64(d));
        }
        let mut pfd = libc::pollfd {
            fd,
            events: libc::POLLIN,
            revents: 0,
        };
        let ts = libc::timespec {
            tv_sec: 0,
            tv_nsec: nap.as_nanos() as libc::c_long,
        };
        // SAFETY: one valid pollfd, a valid timespec, no signal mask.
        unsafe { libc::ppoll(&mut pfd, 1, &ts, std::ptr::null()) };
        if watch_open {
            let hup = pfd.revents & libc::POLLHUP != 0;
            if hup {
                if host_open {
                    host_open = false;
                    wire_in.clear();
                    wire_out.clear();
                }
                // Nobody has the port open: the board idles, unheard.
                std::thread::sleep(Duration::from_millis(1));
                let now = Instant::now();
                last = now;
                let mut m = fw.lock().unwrap_or_else(|e| e.into_inner());
                m.advance(now.duration_since(start).as_secs_f64() * scale);
                m.take_output();
                continue;
            }
            if !host_open {
                host_open = true;
                let boot_s = link.reset_on_open_boot_s.unwrap_or(0.0);
                fw.lock()
                    .unwrap_or_else(|e| e.into_inner())
                    .reset_with_boot(boot_s);
            }
        }
        let in_was_empty = wire_in.is_empty();
        loop {
            // SAFETY: reading into our own buffer from our own fd.
            let r = unsafe { libc::read(fd, buf.as_mut_ptr().cast(), buf.len()) };
            if r <= 0 {
                break;
            }
            wire_in.extend(&buf[..r as usize]);
        }
        let now = Instant::now();
        let dt = now.duration_since(last).as_secs_f64();
        let out_was_empty;
        last = now;
        let n_in = metered(&wire_in, &mut in_credit, bps, dt, in_was_empty);
        {
            let mut m = fw.lock().unwrap_or_else(|e| e.into_inner());
            for b in wire_in.drain(..n_in) {
                m.receive_byte(b);
            }
            m.advance(now.duration_since(start).as_secs_f64() * scale);
            out_was_empty = wire_out.is_empty();
            wire_out.extend(m.take_output());
            next_event_s = m.next_event_s();
        }
        let n_out = metered(&wire_out, &mut out_credit, bps, dt, out_was_empty);
        if n_out > 0 {
            let chunk: Vec<u8> = wire_out.iter().take(n_out).copied().collect();
            // SAFETY: writing our own buffer to our own fd.
            let w = unsafe { libc::write(fd, chunk.as_ptr().cast(), chunk.len()) };
            let written = if w > 0 { w as usize } else { 0 };
            wire_out.drain(..written);
            if written < n_out {
                // The pty is full: give the credit back.
                out_credit += (n_out - written) as f64;
            }
        }
    }
}
