//! What a check is asked to do, and the tolerances and limits of the
//! checks, in one place.

use glam::DVec3;

/// A triangle is degenerate when twice its area is at most this fraction of
/// its longest edge squared (zero-area needles and repeated vertices).
pub const DEGENERATE_REL_AREA: f64 = 1e-12;
/// Findings kept per kind in the report (all are counted).
pub const MAX_FINDINGS_PER_KIND: usize = 100;
/// Thin regions listed in the report (all are counted).
pub const MAX_REGIONS: usize = 20;
/// Rays ignore hits closer than this fraction of the part's diagonal.
pub const RAY_T_MIN_REL: f64 = 1e-9;
/// How far (fraction of the part's diagonal) the outward ray looks for the
/// surface of another part a vertex may be buried in (overlapping whorls).
pub const BURIED_PROBE_REL: f64 = 0.1;
/// A wall counts as thin below the profile's minimum less this, so chordal
/// error of a tessellation built exactly at the minimum does not fail it.
pub const THIN_TOLERANCE_MM: f64 = 0.01;
/// A wall does not end where its ray leaves the material and enters it
/// again within this share of the minimum wall: an air gap that thin is
/// far below any process's resolution (the powder, resin or melt closes
/// it), and meshes out of a boolean carry such notches and folded flaps a
/// few micrometres across where surfaces cross (measured: oliva's union,
/// 3–6 µm, each read as a 0.00 mm wall at one vertex).
pub const MICRO_GAP_OF_WALL: f64 = 0.02;
/// Triangles whose centroid is this close to the lowest point rest on the
/// bed and are not overhangs.
pub const BED_CONTACT_MM: f64 = 0.05;
/// Direction of the rays that count winding numbers (irrational-ish, so it
/// seldom passes through edges).
pub const WINDING_RAY_DIR: [f64; 3] = [
    0.301_511_344_577_763_6,
    0.421_637_021_355_784,
    0.855_073_879_346_243,
];
/// Fibonacci-sphere directions tried by `--orient auto` (plus the 6 axes).
pub const ORIENT_SAMPLES: usize = 200;
/// Local refinement steps after the sphere.
pub const ORIENT_REFINE_STEPS: usize = 8;
/// The search scores about this many triangles per direction (a stride);
/// the chosen orientation is then scored on all.
pub const ORIENT_SEARCH_TRIANGLES: usize = 200_000;
/// Overhang areas within this fraction of the surface area tie.
pub const ORIENT_TIE_REL: f64 = 1e-3;

/// How to choose the build orientation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Orient {
    /// As modelled: +Z up.
    AsIs,
    /// Search for the least overhang area (ties: the lower part).
    Auto,
    /// This direction (model coordinates) up.
    Up(DVec3),
}

#[derive(Debug, Clone)]
pub struct CheckOptions {
    /// What was checked (file name or preset), for the report.
    pub input: String,
    pub orient: Orient,
}

impl CheckOptions {
    pub fn new(input: impl Into<String>) -> Self {
        CheckOptions {
            input: input.into(),
            orient: Orient::AsIs,
        }
    }
}
