//! Build volume fit, in the build orientation (also tried turned 90° about
//! the vertical), and by how much the part does not fit.

use crate::mesh::Mesh;
use crate::printer::BuildVolume;
use glam::{DQuat, DVec3};
use rayon::prelude::*;
use serde::Serialize;

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Fit {
    pub fits: bool,
    /// Part size along the printer's x, y, z in the build orientation.
    pub size_mm: [f64; 3],
    pub volume_mm: [f64; 3],
    /// How much longer than the build volume the part is, per axis (0 where it fits).
    pub excess_mm: [f64; 3],
    /// The part was turned 90° about the vertical to fit (or fit better).
    pub rotated_90: bool,
}

/// Rotation that takes `up` to +Z.
pub fn to_build_frame(up: DVec3) -> DQuat {
    DQuat::from_rotation_arc(up.normalize(), DVec3::Z)
}

/// Bounding-box size of the mesh once rotated by `q`.
pub fn size_in(mesh: &Mesh, q: DQuat) -> DVec3 {
    let (lo, hi) = mesh
        .positions
        .par_iter()
        .map(|&p| {
            let r = q * p;
            (r, r)
        })
        .reduce(
            || (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
            |a, b| (a.0.min(b.0), a.1.max(b.1)),
        );
    if mesh.positions.is_empty() {
        DVec3::ZERO
    } else {
        hi - lo
    }
}

pub fn fit(mesh: &Mesh, up: DVec3, bv: &BuildVolume) -> Fit {
    let size = size_in(mesh, to_build_frame(up));
    let vol = DVec3::from_array(bv.as_array());
    let excess = |s: DVec3| (s - vol).max(DVec3::ZERO);
    let turned = DVec3::new(size.y, size.x, size.z);
    let (e0, e1) = (excess(size), excess(turned));
    let use_turned = e0 != DVec3::ZERO && e1.element_sum() < e0.element_sum();
    let (s, e) = if use_turned { (turned, e1) } else { (size, e0) };
    Fit {
        fits: e == DVec3::ZERO,
        size_mm: s.to_array(),
        volume_mm: vol.to_array(),
        excess_mm: e.to_array(),
        rotated_90: use_turned,
    }
}
