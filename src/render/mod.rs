//! One software rasteriser for every picture the tool draws (the check
//! report's views, the preview): orthographic views with a depth buffer and
//! Lambert shading (a headlight; for the preview a key light and smooth
//! normals too), colours per triangle or per vertex, no GPU, no window.

pub mod image;
pub mod png;
pub mod scene;

use glam::DVec3;
pub use image::{Colours, Image};
pub use scene::{Camera, Fit, Scene, Shading, Viewport, draw_scene};

/// An orthographic view: the direction from the part towards the viewer,
/// and where the view goes in the image.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    /// From the part towards the eye (need not be unit length).
    pub eye: DVec3,
    /// Which way is up on screen (projected; +Z for most views).
    pub up: DVec3,
    /// The square viewport: left, top, side in pixels.
    pub x0: usize,
    pub y0: usize,
    pub size_px: usize,
}

/// Draws the triangles into `img` within `view`, fitted to the viewport,
/// lit by a headlight (the check report's pictures).
pub fn draw(
    img: &mut Image,
    positions: &[DVec3],
    triangles: &[[u32; 3]],
    colours: Colours<'_>,
    view: &View,
) {
    let scene = Scene {
        positions,
        triangles,
        colours,
        normals: None,
    };
    let camera = Camera {
        eye: view.eye,
        up: view.up,
    };
    let viewport = Viewport {
        x0: view.x0,
        y0: view.y0,
        width: view.size_px,
        height: view.size_px,
    };
    draw_scene(
        img,
        &scene,
        &camera,
        viewport,
        Fit::Bounds,
        &Shading::HEADLIGHT,
    );
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_square_facing_the_eye_fills_the_middle_in_its_colour() {
        let positions = [
            DVec3::new(-1.0, -1.0, 0.0),
            DVec3::new(1.0, -1.0, 0.0),
            DVec3::new(1.0, 1.0, 0.0),
            DVec3::new(-1.0, 1.0, 0.0),
        ];
        let tris = [[0, 1, 2], [0, 2, 3]];
        let red = [[200, 0, 0]; 2];
        let mut img = Image::new(100, 100, [255, 255, 255]);
        let view = View {
            eye: DVec3::Z,
            up: DVec3::Y,
            x0: 0,
            y0: 0,
            size_px: 100,
        };
        draw(
            &mut img,
            &positions,
            &tris,
            Colours::PerTriangle(&red),
            &view,
        );
        // Facing the eye: full light, the colour itself.
        assert_eq!(img.pixel(50, 50), [200, 0, 0]);
        // The margin stays background.
        assert_eq!(img.pixel(1, 1), [255, 255, 255]);
    }

    #[test]
    fn vertex_colours_are_interpolated() {
        let positions = [
            DVec3::new(0.0, 0.0, 0.0),
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(0.0, 1.0, 0.0),
        ];
        let cols = [[0, 0, 0], [250, 0, 0], [0, 0, 0]];
        let mut img = Image::new(200, 200, [255, 255, 255]);
        let view = View {
            eye: DVec3::Z,
            up: DVec3::Y,
            x0: 0,
            y0: 0,
            size_px: 200,
        };
        draw(
            &mut img,
            &positions,
            &[[0, 1, 2]],
            Colours::PerVertex(&cols),
            &view,
        );
        // Left edge (x = 0) is black, towards the red corner it brightens.
        let left = img.pixel(12, 150)[0];
        let right = img.pixel(150, 185)[0];
        assert!(left < 30 && right > 180, "{left} {right}");
    }
}
