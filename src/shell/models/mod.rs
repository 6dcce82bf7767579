//! The shell models: Cortie/Picado, Raup, Williams' torus, and the
//! generating curves (ellipse, circle, user splines) they sweep.

pub mod aperture;
pub mod cortie;
pub mod curve;
pub mod raup;
pub mod torus;
