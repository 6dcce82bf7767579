//! Named numeric tolerances, in one place.

/// Default chord tolerance of the tessellation, in mm: the largest distance
/// between a chord and the analytic curve it replaces. Small enough that the
/// aperture of a 60 mm shell gets well over 500 points (pattern resolution).
pub const DEFAULT_CHORD_TOL_MM: f64 = 0.0004;

/// An inner wall is only laid where the smallest radius of curvature of the
/// outer wall is at least this multiple of the wall thickness; closer than
/// that the offset surface would fold over itself.
pub const OFFSET_CURVATURE_MARGIN: f64 = 1.25;
