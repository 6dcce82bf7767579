//! The report's picture: two views of the part in its build orientation
//! (front-right from above, back-left from below), thin walls, overhangs
//! and self-intersections in colour.

use super::report::Detail;
use super::thickness::is_thin;
use super::volume::to_build_frame;
use crate::mesh::Mesh;
use crate::render::{self, Colours, Image, View};
use glam::DVec3;

/// Width and height of one view, in pixels.
pub const VIEW_PX: usize = 480;

pub const COLOUR_PART: [u8; 3] = [214, 196, 160];
pub const COLOUR_THIN: [u8; 3] = [214, 40, 40];
pub const COLOUR_OVERHANG: [u8; 3] = [40, 110, 220];
pub const COLOUR_INTERSECTING: [u8; 3] = [200, 40, 200];
const BACKGROUND: [u8; 3] = [250, 250, 250];

/// Renders the two views side by side.
pub fn picture(mesh: &Mesh, detail: &Detail, min_wall_mm: f64) -> Image {
    let q = to_build_frame(if detail.up == DVec3::ZERO {
        DVec3::Z
    } else {
        detail.up
    });
    let pos: Vec<DVec3> = mesh.positions.iter().map(|&p| q * p).collect();
    let colour: Vec<[u8; 3]> = (0..mesh.triangles.len())
        .map(|t| {
            let thin = mesh.triangles[t].iter().any(|&v| {
                detail
                    .thickness
                    .get(v as usize)
                    .is_some_and(|&x| x.is_finite() && is_thin(x, min_wall_mm))
            });
            if detail.intersecting.get(t).copied().unwrap_or(false) {
                COLOUR_INTERSECTING
            } else if thin {
                COLOUR_THIN
            } else if detail.overhang.get(t).copied().unwrap_or(false) {
                COLOUR_OVERHANG
            } else {
                COLOUR_PART
            }
        })
        .collect();
    let mut img = Image::new(2 * VIEW_PX, VIEW_PX, BACKGROUND);
    let eyes = [DVec3::new(1.0, -1.3, 0.9), DVec3::new(-1.0, 1.3, -0.6)];
    for (k, eye) in eyes.into_iter().enumerate() {
        let view = View {
            eye,
            up: DVec3::Z,
            x0: k * VIEW_PX,
            y0: 0,
            size_px: VIEW_PX,
        };
        render::draw(
            &mut img,
            &pos,
            &mesh.triangles,
            Colours::PerTriangle(&colour),
            &view,
        );
    }
    img
}
