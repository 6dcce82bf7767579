//! Slicing a solid into Marlin G-code, in libslic3r's stages:
//!
//! ```text
//! Mesh ─► place on the bed ─► layers (print z, slice z) ─► contours per plane
//!      ─► 2-D union (positive fill rule) = the layer's material
//!      ─► perimeters ─► solid / sparse regions ─► overhangs, supports
//!      ─► infill lines, skirt ─► print order, seams ─► typed G-code commands
//!      ─► time estimate ─► header + fixed-precision text (written atomically)
//! ```
//!
//! Every 2-D operation (union, difference, offset, clipping) is `i_overlay`'s
//! on an integer grid ([`poly`]). Each stage is a function of what the one
//! before returns; nothing reaches back.

pub mod contours;
pub mod estimate;
pub mod exact;
pub mod hatch;
pub mod infill;
pub mod layers;
pub mod nearest;
pub mod options;
pub mod output;
pub mod perimeters;
pub mod pipeline;
pub mod place;
pub mod poly;
pub mod preview;
pub mod regions;
pub mod report;
pub mod supports;
pub mod toolpath;
pub mod travel;
pub mod writer;

pub use options::{Overrides, SliceOptions};
pub use output::{TIME_MODEL, write_gcode, write_gcode_to};
pub use pipeline::{slice_mesh, slice_solid};
pub use report::{GcodeStats, SliceReport, Sliced};
