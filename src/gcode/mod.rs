//! G-code as typed lines: parsing, canonical text, Marlin framing, the
//! machine state a stream builds up, the pre-flight lint and resume preambles.

pub mod frame;
pub mod line;
pub mod lint;
pub mod resume;
pub mod state;

pub use frame::{checksum, frame};
pub use line::{GcodeLine, parse};
pub use lint::{Job, JobLine, LintReport, MachineLimits, lint};
