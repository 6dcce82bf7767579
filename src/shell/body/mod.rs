//! The printed solid, analytically.

pub(crate) mod loops;
