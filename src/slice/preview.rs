//! `--preview layers.png`: chosen layers' toolpaths seen from above, one
//! panel each, drawn by the one rasteriser (`render::draw`) as thin quads —
//! walls, skin, infill, supports, skirt and travel in their own colours —
//! and encoded by the one PNG encoder.

use super::poly;
use super::toolpath::{LayerPaths, Role};
use crate::render::{self, Colours, Image, View};
use glam::DVec3;

/// Side of one panel, px.
pub const PANEL_PX: usize = 480;
/// Panels drawn (layers spread from bottom to top).
pub const PANELS: usize = 4;
/// Width travel lines are drawn with, mm.
const TRAVEL_DRAW_MM: f64 = 0.12;
const BACKGROUND: [u8; 3] = [250, 250, 248];

/// Colour of a role in the preview.
pub fn colour(role: Option<Role>) -> [u8; 3] {
    match role {
        Some(Role::OuterWall) => [200, 40, 40],
        Some(Role::InnerWall) => [230, 150, 40],
        Some(Role::Skin) => [150, 60, 200],
        Some(Role::Infill) => [40, 140, 60],
        Some(Role::Support) => [40, 90, 220],
        Some(Role::Skirt) => [90, 90, 90],
        None => [185, 185, 185],
    }
}

/// The layers a preview shows: first, a third, two thirds, last.
pub fn chosen_layers(count: usize) -> Vec<usize> {
    if count == 0 {
        return Vec::new();
    }
    let mut v: Vec<usize> = (0..PANELS)
        .map(|k| k * (count - 1) / (PANELS - 1))
        .collect();
    v.dedup();
    v
}

/// Quads for a polyline of width `w` at height `z` (drawing order).
fn quads(
    pts: &[[f64; 2]],
    w: f64,
    z: f64,
    colour: [u8; 3],
    pos: &mut Vec<DVec3>,
    tri: &mut Vec<[u32; 3]>,
    col: &mut Vec<[u8; 3]>,
) {
    for s in pts.windows(2) {
        let (a, b) = (s[0], s[1]);
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let len = dx.hypot(dy);
        if len == 0.0 {
            continue;
        }
        let (nx, ny) = (-dy / len * 0.5 * w, dx / len * 0.5 * w);
        let base = pos.len() as u32;
        pos.push(DVec3::new(a[0] + nx, a[1] + ny, z));
        pos.push(DVec3::new(a[0] - nx, a[1] - ny, z));
        pos.push(DVec3::new(b[0] - nx, b[1] - ny, z));
        pos.push(DVec3::new(b[0] + nx, b[1] + ny, z));
        tri.push([base, base + 1, base + 2]);
        tri.push([base, base + 2, base + 3]);
        col.push(colour);
        col.push(colour);
    }
}

/// Draws `layers[chosen]` side by side; `frame` (min, max xy in mm) fixes a
/// common scale for every panel.
pub fn draw(layers: &[LayerPaths], chosen: &[usize], frame: ([f64; 2], [f64; 2])) -> Image {
    let mut img = Image::new(PANEL_PX * chosen.len().max(1), PANEL_PX, BACKGROUND);
    for (k, &li) in chosen.iter().enumerate() {
        let Some(layer) = layers.get(li) else {
            continue;
        };
        let (mut pos, mut tri, mut col) = (Vec::new(), Vec::new(), Vec::new());
        // The frame's corners, unreferenced: same scale in every panel.
        pos.push(DVec3::new(frame.0[0], frame.0[1], 0.0));
        pos.push(DVec3::new(frame.1[0], frame.1[1], 0.0));
        let mut last: Option<[f64; 2]> = None;
        for x in &layer.extrusions {
            let mut pts: Vec<[f64; 2]> = x.points.iter().map(|p| poly::xy_mm(*p)).collect();
            if x.closed {
                pts.push(pts[0]);
            }
            if let Some(l) = last {
                quads(
                    &[l, pts[0]],
                    TRAVEL_DRAW_MM,
                    0.0,
                    colour(None),
                    &mut pos,
                    &mut tri,
                    &mut col,
                );
            }
            // Walls over infill over supports in depth.
            let z = match x.role {
                Role::OuterWall => 5.0,
                Role::InnerWall => 4.0,
                Role::Skin | Role::Infill => 3.0,
                Role::Skirt => 2.0,
                Role::Support => 1.0,
            };
            quads(
                &pts,
                x.width_mm,
                z,
                colour(Some(x.role)),
                &mut pos,
                &mut tri,
                &mut col,
            );
            last = pts.last().copied();
        }
        let view = View {
            eye: DVec3::Z,
            up: DVec3::Y,
            x0: k * PANEL_PX,
            y0: 0,
            size_px: PANEL_PX,
        };
        render::draw(&mut img, &pos, &tri, Colours::PerTriangle(&col), &view);
    }
    img
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::slice::toolpath::Extrusion;

    #[test]
    fn a_wall_is_drawn_in_its_colour_and_the_rest_stays_background() {
        let sq = vec![
            poly::pt(0.0, 0.0),
            poly::pt(10.0, 0.0),
            poly::pt(10.0, 10.0),
            poly::pt(0.0, 10.0),
        ];
        let layer = LayerPaths {
            index: 0,
            print_z_mm: 0.2,
            height_mm: 0.2,
            extrusions: vec![Extrusion {
                role: Role::OuterWall,
                points: sq,
                closed: true,
                width_mm: 0.45,
            }],
        };
        let img = draw(&[layer], &[0], ([0.0, 0.0], [10.0, 10.0]));
        assert_eq!(img.pixel(PANEL_PX / 2, PANEL_PX / 2), BACKGROUND);
        // The left wall (x = 0) sits at the margin, 5% in from the panel's edge.
        let x = (0.05 * PANEL_PX as f64) as usize;
        let red = (x.saturating_sub(2)..x + 3)
            .any(|px| img.pixel(px, PANEL_PX / 2) == colour(Some(Role::OuterWall)));
        assert!(red);
        assert_eq!(chosen_layers(100), vec![0, 33, 66, 99]);
        assert_eq!(chosen_layers(2), vec![0, 1]);
    }
}
