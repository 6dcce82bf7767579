//! G-code as typed commands: parsing, fixed-precision text, Marlin framing,
//! the machine state a stream builds up, the pre-flight lint and resume preambles.

pub mod command;
pub mod frame;
pub mod lint;
pub mod resume;
pub mod state;

pub use command::{Command, Heater, Move, Positioning, parse};
pub use frame::{checksum, frame};
pub use lint::{Job, JobLine, LintReport, MachineLimits, lint};
