//! A mock Marlin printer for testing G-code senders without a printer.
//!
//! [`marlin::Marlin`] is the firmware as a pure state machine (bytes in,
//! exact Marlin reply texts out, simulated time); [`pty::MockPrinter`] runs
//! it on a pseudo-terminal in a thread, with the link's baud rate emulated
//! as bytes per second and simulated time scaled against wall time.
//! This crate parses bytes itself and does not depend on `shellprint`.

pub mod marlin;
pub mod pty;
mod rng;

pub use marlin::{Executed, Fault, FaultPlan, HeaterModel, Marlin, MockConfig, MockStats};
pub use pty::{LinkConfig, MockPrinter};
