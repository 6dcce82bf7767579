//! One software rasteriser for every picture the tool draws (the check
//! report's views, the preview): orthographic views with a depth buffer and
//! Lambert shading, colours per triangle or per vertex, no GPU, no window.

pub mod png;

use glam::DVec3;

/// RGB image, row-major, 8 bits per channel.
#[derive(Debug, Clone, PartialEq)]
pub struct Image {
    pub width: usize,
    pub height: usize,
    pub rgb: Vec<u8>,
}

impl Image {
    /// An image filled with `background`.
    pub fn new(width: usize, height: usize, background: [u8; 3]) -> Image {
        Image {
            width,
            height,
            rgb: background.repeat(width * height),
        }
    }

    pub fn pixel(&self, x: usize, y: usize) -> [u8; 3] {
        let o = 3 * (y * self.width + x);
        [self.rgb[o], self.rgb[o + 1], self.rgb[o + 2]]
    }
}

/// How triangles are coloured.
#[derive(Debug, Clone, Copy)]
pub enum Colours<'a> {
    /// One colour per triangle (flat).
    PerTriangle(&'a [[u8; 3]]),
    /// One colour per vertex, interpolated across each triangle.
    PerVertex(&'a [[u8; 3]]),
}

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

/// Share of the viewport left empty around the part.
const MARGIN: f64 = 0.05;
/// Light that every visible face gets; the rest follows the normal's
/// cosine to the eye (a headlight), so no face is black.
const AMBIENT: f64 = 0.3;

/// Draws the triangles into `img` within `view`, fitted to the viewport.
pub fn draw(
    img: &mut Image,
    positions: &[DVec3],
    triangles: &[[u32; 3]],
    colours: Colours<'_>,
    view: &View,
) {
    let eye = view.eye.normalize_or_zero();
    if eye == DVec3::ZERO || positions.is_empty() {
        return;
    }
    let forward = -eye;
    let right = forward.cross(view.up).try_normalize().unwrap_or_else(|| {
        // Looking along `up`: any screen axis will do.
        forward.any_orthonormal_vector()
    });
    let upv = right.cross(forward);
    let proj: Vec<DVec3> = positions
        .iter()
        .map(|p| DVec3::new(p.dot(right), p.dot(upv), p.dot(eye)))
        .collect();
    let (lo, hi) = proj.iter().fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(l, h), p| (l.min(*p), h.max(*p)),
    );
    let size = view.size_px as f64;
    let span = (hi.x - lo.x).max(hi.y - lo.y).max(1e-12);
    let scale = size * (1.0 - 2.0 * MARGIN) / span;
    let (cx, cy) = (0.5 * (lo.x + hi.x), 0.5 * (lo.y + hi.y));
    let to_px = |p: DVec3| {
        DVec3::new(
            size * 0.5 + (p.x - cx) * scale,
            size * 0.5 - (p.y - cy) * scale,
            p.z,
        )
    };
    let n_px = view.size_px;
    let mut depth = vec![f64::NEG_INFINITY; n_px * n_px];
    for (t, tri) in triangles.iter().enumerate() {
        let [a, b, c] = tri.map(|v| to_px(proj[v as usize]));
        let [pa, pb, pc] = tri.map(|v| positions[v as usize]);
        let n = (pb - pa).cross(pc - pa).normalize_or_zero();
        let shade = AMBIENT + (1.0 - AMBIENT) * n.dot(eye).abs();
        let corner = |k: usize| -> [f64; 3] {
            let c = match colours {
                Colours::PerTriangle(c) => c[t],
                Colours::PerVertex(c) => c[tri[k] as usize],
            };
            c.map(|x| x as f64 * shade)
        };
        let cols = [corner(0), corner(1), corner(2)];
        let area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
        if area == 0.0 || !area.is_finite() {
            continue;
        }
        let xmin = a.x.min(b.x).min(c.x).floor().max(0.0) as usize;
        let xmax = (a.x.max(b.x).max(c.x).ceil().max(0.0) as usize).min(n_px - 1);
        let ymin = a.y.min(b.y).min(c.y).floor().max(0.0) as usize;
        let ymax = (a.y.max(b.y).max(c.y).ceil().max(0.0) as usize).min(n_px - 1);
        for py in ymin..=ymax {
            for px in xmin..=xmax {
                let (x, y) = (px as f64 + 0.5, py as f64 + 0.5);
                let w0 = ((b.x - x) * (c.y - y) - (b.y - y) * (c.x - x)) / area;
                let w1 = ((c.x - x) * (a.y - y) - (c.y - y) * (a.x - x)) / area;
                let w2 = 1.0 - w0 - w1;
                if w0 < 0.0 || w1 < 0.0 || w2 < 0.0 {
                    continue;
                }
                let z = w0 * a.z + w1 * b.z + w2 * c.z;
                let d = &mut depth[py * n_px + px];
                if z > *d {
                    *d = z;
                    let (gx, gy) = (view.x0 + px, view.y0 + py);
                    if gx >= img.width || gy >= img.height {
                        continue;
                    }
                    let o = 3 * (gy * img.width + gx);
                    for (ch, out) in img.rgb[o..o + 3].iter_mut().enumerate() {
                        let v = w0 * cols[0][ch] + w1 * cols[1][ch] + w2 * cols[2][ch];
                        *out = v.round().clamp(0.0, 255.0) as u8;
                    }
                }
            }
        }
    }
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
