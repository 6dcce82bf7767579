//! The shell as mathematics: the spec a user writes, the analytic surface
//! models it names, and the printed solid they define.
//!
//! ```text
//! ShellSpec (TOML) ─► Surface (models, exact derivatives) ─► ShellBody (the solid)
//! ```

pub mod body;
pub mod models;
pub mod overlap;
pub mod presets;
pub mod relief;
pub mod spec;
pub mod surface;

pub use surface::{Scaled, Surface, SurfacePoint};
