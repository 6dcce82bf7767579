//! A mock 3D-printer firmware for testing G-code senders without a printer.
//!
//! [`firmware::Firmware`] is the firmware as a pure state machine (bytes in,
//! exact reply texts out, simulated time), answering as one of several
//! firmware families ([`Dialect`]: Marlin 1.1 and 2.x, Prusa, RepRapFirmware,
//! Repetier, Smoothieware, Klipper, OctoPrint's virtual printer);
//! [`pty::MockPrinter`] runs it on a pseudo-terminal in a thread, with the
//! link's baud rate emulated as bytes per second and simulated time scaled
//! against wall time. This crate parses bytes itself and does not depend on
//! `shellprint`.

pub mod dialect;
pub mod firmware;
// The firmware is pure (bytes in, replies out); only the link needs
// pseudo-terminals, so only it is Unix-only.
#[cfg(unix)]
pub mod pty;
mod rng;

pub use dialect::Dialect;
pub use firmware::{Executed, Fault, FaultPlan, Firmware, HeaterModel, MockConfig, MockStats};
#[cfg(unix)]
pub use pty::{LinkConfig, MockPrinter};
