//! shellprint: the mathematics of seashells turned into printable objects.
//!
//! The pipeline, one owned type per stage:
//! `ShellSpec` (TOML) → [`geometry::Surface`] (analytic, exact derivatives)
//! → `Solid` (outer wall, inner wall, caps, lip) → [`mesh::Mesh`] → writers.

pub mod atomic;
pub mod check;
pub mod colour;
pub mod error;
pub mod fuzzing;
pub mod gcode;
pub mod mesh;
pub mod pattern;
pub mod prepare;
pub mod preview;
pub mod printer;
#[cfg(test)]
pub(crate) mod proptest_seed;
pub mod render;
pub mod send;
pub mod shell;
pub mod slice;
pub mod tolerances;

pub use error::{Error, ErrorClass, Result};
