//! shellprint: the mathematics of seashells turned into printable objects.
//!
//! The pipeline, one owned type per stage:
//! `ShellSpec` (TOML) → [`geometry::Surface`] (analytic, exact derivatives)
//! → `Solid` (outer wall, inner wall, caps, lip) → [`mesh::Mesh`] → writers.

pub mod atomic;
pub mod check;
pub mod error;
pub mod gcode;
pub mod mesh;
pub mod pattern;
pub mod prepare;
pub mod printer;
pub mod render;
pub mod send;
pub mod shell;
pub mod slice;
pub mod tolerances;

pub use error::{Error, ErrorClass, Result};
