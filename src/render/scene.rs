//! The rasteriser: orthographic projection, a depth buffer, per-pixel
//! shading from interpolated vertex normals (or the face normal), two-sided
//! so the inside of a shell seen through its aperture is lit too.

use super::image::{Colours, Image};
use glam::DVec3;

/// A rectangle of the image to draw into, pixels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Viewport {
    pub x0: usize,
    pub y0: usize,
    pub width: usize,
    pub height: usize,
}

/// How the part is scaled into the viewport.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Fit {
    /// The projected bounds fill the viewport (less the margin).
    Bounds,
    /// This upright cylinder (axis +Z through `centre`) fills it: views
    /// that differ only in azimuth get the same scale (a turntable).
    Cylinder {
        centre: DVec3,
        radius: f64,
        half_height: f64,
    },
}

/// Extent of an upright cylinder along the unit screen axis `a`.
fn cylinder_extent(a: DVec3, radius: f64, half_height: f64) -> f64 {
    2.0 * half_height * a.z.abs() + 2.0 * radius * a.x.hypot(a.y)
}

/// Lights, in the camera's frame (x right, y up, z towards the eye).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shading {
    /// Light every visible face gets.
    pub ambient: f64,
    /// Diffuse light from the eye (a headlight), by |n · eye|.
    pub headlight: f64,
    /// A key light from `key_dir`, diffuse.
    pub key: f64,
    pub key_dir: DVec3,
    /// White highlight of the key light (Blinn–Phong), and its exponent.
    pub specular: f64,
    pub shininess: f64,
}

impl Shading {
    /// Headlight only, faces flat: the check report's pictures.
    pub const HEADLIGHT: Shading = Shading {
        ambient: 0.3,
        headlight: 0.7,
        key: 0.0,
        key_dir: DVec3::Z,
        specular: 0.0,
        shininess: 1.0,
    };

    /// A key light from the upper left, a softer headlight and a small
    /// highlight: the preview.
    pub const STUDIO: Shading = Shading {
        ambient: 0.22,
        headlight: 0.38,
        key: 0.55,
        key_dir: DVec3::new(-0.45, 0.65, 0.62),
        specular: 0.18,
        shininess: 24.0,
    };
}

/// What to draw: a triangle mesh with colours, optionally smooth normals.
#[derive(Debug, Clone, Copy)]
pub struct Scene<'a> {
    pub positions: &'a [DVec3],
    pub triangles: &'a [[u32; 3]],
    pub colours: Colours<'a>,
    /// Per-vertex unit normals for smooth shading; face normals without.
    pub normals: Option<&'a [DVec3]>,
}

/// A camera: where the eye is (direction from the part) and which way is up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    pub eye: DVec3,
    pub up: DVec3,
}

/// Share of the viewport left empty around the part.
pub const MARGIN: f64 = 0.05;

/// Draws `scene` into `img` within `viewport`.
pub fn draw_scene(
    img: &mut Image,
    scene: &Scene<'_>,
    camera: &Camera,
    viewport: Viewport,
    fit: Fit,
    shading: &Shading,
) {
    let eye = camera.eye.normalize_or_zero();
    let (vw, vh) = (viewport.width, viewport.height);
    if eye == DVec3::ZERO || scene.positions.is_empty() || vw == 0 || vh == 0 {
        return;
    }
    let forward = -eye;
    let right = forward
        .cross(camera.up)
        .try_normalize()
        .unwrap_or_else(|| forward.any_orthonormal_vector());
    let upv = right.cross(forward);
    let to_cam = |p: DVec3| DVec3::new(p.dot(right), p.dot(upv), p.dot(eye));
    let proj: Vec<DVec3> = scene.positions.iter().map(|&p| to_cam(p)).collect();
    let (cx, cy, span) = match fit {
        Fit::Bounds => {
            let (lo, hi) = proj.iter().fold(
                (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
                |(l, h), p| (l.min(*p), h.max(*p)),
            );
            let span_x = (hi.x - lo.x) / vw as f64;
            let span_y = (hi.y - lo.y) / vh as f64;
            (0.5 * (lo.x + hi.x), 0.5 * (lo.y + hi.y), span_x.max(span_y))
        }
        Fit::Cylinder {
            centre,
            radius,
            half_height,
        } => {
            let c = to_cam(centre);
            let w = cylinder_extent(right, radius, half_height) / vw as f64;
            let h = cylinder_extent(upv, radius, half_height) / vh as f64;
            (c.x, c.y, w.max(h))
        }
    };
    // Model units per pixel, the margin included.
    let unit = span.max(1e-12) / (1.0 - 2.0 * MARGIN);
    let to_px = |p: DVec3| {
        DVec3::new(
            vw as f64 * 0.5 + (p.x - cx) / unit,
            vh as f64 * 0.5 - (p.y - cy) / unit,
            p.z,
        )
    };
    let light = shading.key_dir.normalize_or_zero();
    let half = (light + DVec3::Z).normalize_or_zero();
    let shade = |n_cam: DVec3| -> (f64, f64) {
        // Two-sided: light the side that faces the eye.
        let n = if n_cam.z < 0.0 { -n_cam } else { n_cam };
        let diffuse =
            shading.ambient + shading.headlight * n.z.abs() + shading.key * n.dot(light).max(0.0);
        let spec = if shading.specular > 0.0 {
            shading.specular * n.dot(half).max(0.0).powf(shading.shininess)
        } else {
            0.0
        };
        (diffuse, spec)
    };
    let mut depth = vec![f64::NEG_INFINITY; vw * vh];
    for (t, tri) in scene.triangles.iter().enumerate() {
        let [a, b, c] = tri.map(|v| to_px(proj[v as usize]));
        let area = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
        if area == 0.0 || !area.is_finite() {
            continue;
        }
        let [pa, pb, pc] = tri.map(|v| scene.positions[v as usize]);
        let face = to_cam((pb - pa).cross(pc - pa).normalize_or_zero());
        let normals = scene.normals.map(|n| {
            tri.map(|v| {
                let m = to_cam(n[v as usize]);
                if m == DVec3::ZERO { face } else { m }
            })
        });
        let albedo = |k: usize| -> [f64; 3] {
            match scene.colours {
                Colours::PerTriangle(c) => c[t],
                Colours::PerVertex(c) => c[tri[k] as usize],
            }
            .map(f64::from)
        };
        let cols = [albedo(0), albedo(1), albedo(2)];
        let flat = shade(face);
        let xmin = a.x.min(b.x).min(c.x).floor().max(0.0) as usize;
        let xmax = (a.x.max(b.x).max(c.x).ceil().max(0.0) as usize).min(vw - 1);
        let ymin = a.y.min(b.y).min(c.y).floor().max(0.0) as usize;
        let ymax = (a.y.max(b.y).max(c.y).ceil().max(0.0) as usize).min(vh - 1);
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
                let d = &mut depth[py * vw + px];
                if z <= *d {
                    continue;
                }
                *d = z;
                let (gx, gy) = (viewport.x0 + px, viewport.y0 + py);
                if gx >= img.width || gy >= img.height {
                    continue;
                }
                let (diffuse, spec) = match &normals {
                    Some(n) => shade((w0 * n[0] + w1 * n[1] + w2 * n[2]).normalize_or_zero()),
                    None => flat,
                };
                let o = 3 * (gy * img.width + gx);
                for (ch, out) in img.rgb[o..o + 3].iter_mut().enumerate() {
                    let v = w0 * cols[0][ch] + w1 * cols[1][ch] + w2 * cols[2][ch];
                    *out = (v * diffuse + 255.0 * spec).round().clamp(0.0, 255.0) as u8;
                }
            }
        }
    }
}
