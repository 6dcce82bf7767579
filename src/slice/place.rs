//! The part on the bed: turned so the chosen up direction is +Z, standing
//! on z = 0, centred on the bed, and refused when it does not fit the
//! build volume.

use crate::error::{Error, Result};
use crate::mesh::Mesh;
use glam::{DQuat, DVec3};

/// Where the part went.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Placement {
    pub rotation: DQuat,
    pub translation: DVec3,
    /// The part's size on the bed, mm.
    pub size_mm: DVec3,
}

impl Placement {
    pub fn apply(&self, p: DVec3) -> DVec3 {
        self.rotation * p + self.translation
    }
}

/// Places `mesh` (model coordinates) with `up` pointing to +Z, centred on a
/// `bed_mm` bed; the result must fit `build_mm`.
pub fn place(
    mesh: &Mesh,
    up: DVec3,
    bed_mm: [f64; 3],
    build_mm: [f64; 3],
) -> Result<(Mesh, Placement)> {
    if mesh.triangles.is_empty() || mesh.positions.is_empty() {
        return Err(Error::spec("mesh", "the mesh is empty (no triangles)"));
    }
    let rotation = DQuat::from_rotation_arc(up.normalize_or(DVec3::Z), DVec3::Z);
    let turned: Vec<DVec3> = mesh.positions.iter().map(|p| rotation * *p).collect();
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    for t in &mesh.triangles {
        for &v in t {
            let p = turned.get(v as usize).ok_or_else(|| {
                Error::spec(
                    "mesh",
                    format!("a triangle refers to vertex {v}, which does not exist"),
                )
            })?;
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
    }
    if !(lo.is_finite() && hi.is_finite()) {
        return Err(Error::spec("mesh", "a vertex is not a finite point"));
    }
    let size = hi - lo;
    let fits = |s: DVec3| s.x <= build_mm[0] && s.y <= build_mm[1] && s.z <= build_mm[2];
    if !fits(size) {
        return Err(Error::Geometry(format!(
            "the part is {:.1} × {:.1} × {:.1} mm on the bed; the build volume is {} × {} × {} mm",
            size.x, size.y, size.z, build_mm[0], build_mm[1], build_mm[2]
        )));
    }
    let centre = DVec3::new(0.5 * bed_mm[0], 0.5 * bed_mm[1], 0.0);
    let translation = centre - DVec3::new(0.5 * (lo.x + hi.x), 0.5 * (lo.y + hi.y), lo.z);
    let positions = turned.into_iter().map(|p| p + translation).collect();
    let placed = Mesh::new(positions, mesh.triangles.clone());
    Ok((
        placed,
        Placement {
            rotation,
            translation,
            size_mm: size,
        },
    ))
}
