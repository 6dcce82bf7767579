//! Named numeric tolerances, in one place.

/// Default chord tolerance of the tessellation, in mm: the largest distance
/// between an edge and the analytic surface it replaces. A tenth of the
/// finest layer any supported process prints (0.1 mm), so the facets are
/// below what a printer resolves.
pub const DEFAULT_CHORD_TOL_MM: f64 = 0.01;

/// Coarsest tolerance the mesher chooses on its own to keep a mesh within
/// `mesh.max_triangles`: about the smallest detail full-colour sandstone
/// and FDM resolve. Past it the mesh is refused, naming the knobs.
pub const MAX_COARSENED_CHORD_TOL_MM: f64 = 0.25;

/// An inner wall is only laid where the smallest radius of curvature of the
/// outer wall is at least this multiple of the wall thickness; closer than
/// that the offset surface would fold over itself.
pub const OFFSET_CURVATURE_MARGIN: f64 = 1.25;
