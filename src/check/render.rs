//! Preview picture for the report: two orthographic views of the part in
//! its build orientation (z-buffer, flat Lambert shading), thin walls,
//! overhangs and self-intersections in colour, encoded as PNG.

use super::report::Detail;
use super::thickness::is_thin;
use super::volume::to_build_frame;
use crate::mesh::Mesh;
use glam::DVec3;

/// Width and height of one view, in pixels.
pub const VIEW_PX: usize = 480;

pub const COLOUR_PART: [u8; 3] = [214, 196, 160];
pub const COLOUR_THIN: [u8; 3] = [214, 40, 40];
pub const COLOUR_OVERHANG: [u8; 3] = [40, 110, 220];
pub const COLOUR_INTERSECTING: [u8; 3] = [200, 40, 200];
const BACKGROUND: [u8; 3] = [250, 250, 250];

/// RGB image, row-major.
pub struct Image {
    pub width: usize,
    pub height: usize,
    pub rgb: Vec<u8>,
}

/// Renders the two views side by side (front-right from above, back-left
/// from below).
pub fn render(mesh: &Mesh, detail: &Detail, min_wall_mm: f64) -> Image {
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
    let mut img = Image {
        width: 2 * VIEW_PX,
        height: VIEW_PX,
        rgb: BACKGROUND.repeat(2 * VIEW_PX * VIEW_PX),
    };
    let views = [DVec3::new(1.0, -1.3, 0.9), DVec3::new(-1.0, 1.3, -0.6)];
    for (k, eye) in views.iter().enumerate() {
        draw_view(mesh, &pos, &colour, eye.normalize(), k * VIEW_PX, &mut img);
    }
    img
}

fn draw_view(
    mesh: &Mesh,
    pos: &[DVec3],
    colour: &[[u8; 3]],
    eye: DVec3,
    x0: usize,
    img: &mut Image,
) {
    let forward = -eye;
    let right = forward.cross(DVec3::Z).normalize();
    let upv = right.cross(forward);
    let proj: Vec<DVec3> = pos
        .iter()
        .map(|p| DVec3::new(p.dot(right), p.dot(upv), p.dot(eye)))
        .collect();
    let (lo, hi) = proj.iter().fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(l, h), p| (l.min(*p), h.max(*p)),
    );
    let span = (hi.x - lo.x).max(hi.y - lo.y).max(1e-12);
    let margin = 0.05 * VIEW_PX as f64;
    let scale = (VIEW_PX as f64 - 2.0 * margin) / span;
    let cx = 0.5 * (lo.x + hi.x);
    let cy = 0.5 * (lo.y + hi.y);
    let to_px = |p: DVec3| {
        DVec3::new(
            VIEW_PX as f64 * 0.5 + (p.x - cx) * scale,
            VIEW_PX as f64 * 0.5 - (p.y - cy) * scale,
            p.z,
        )
    };
    let mut depth = vec![f64::NEG_INFINITY; VIEW_PX * VIEW_PX];
    for (t, tri) in mesh.triangles.iter().enumerate() {
        let [a, b, c] = tri.map(|v| to_px(proj[v as usize]));
        let n = (pos[tri[1] as usize] - pos[tri[0] as usize])
            .cross(pos[tri[2] as usize] - pos[tri[0] as usize])
            .normalize_or_zero();
        let shade = 0.3 + 0.7 * n.dot(eye).abs();
        let rgb = colour[t].map(|x| (x as f64 * shade).round().clamp(0.0, 255.0) as u8);
        let area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
        if area == 0.0 || !area.is_finite() {
            continue;
        }
        let xmin = a.x.min(b.x).min(c.x).floor().max(0.0) as usize;
        let xmax = (a.x.max(b.x).max(c.x).ceil() as usize).min(VIEW_PX - 1);
        let ymin = a.y.min(b.y).min(c.y).floor().max(0.0) as usize;
        let ymax = (a.y.max(b.y).max(c.y).ceil() as usize).min(VIEW_PX - 1);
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
                let d = &mut depth[py * VIEW_PX + px];
                if z > *d {
                    *d = z;
                    let o = 3 * (py * img.width + x0 + px);
                    img.rgb[o..o + 3].copy_from_slice(&rgb);
                }
            }
        }
    }
}

/// Encodes the image as PNG.
pub fn to_png(img: &Image) -> Vec<u8> {
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, img.width as u32, img.height as u32);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        // Writing into a Vec cannot fail for a well-formed image.
        if let Ok(mut w) = enc.write_header() {
            let _ = w.write_image_data(&img.rgb);
        }
    }
    out
}
