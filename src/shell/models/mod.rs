//! The shell models: Cortie/Picado, Raup, Williams' torus, the generating
//! curves (ellipse, circle, user splines) they sweep, and the relief they
//! publish (nodules, ridges) as height sources.

pub mod aperture;
pub mod clearance;
pub mod cortie;
pub mod curve;
pub mod nodules;
pub mod raup;
pub mod suture;
pub mod torus;
