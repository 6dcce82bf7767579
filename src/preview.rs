//! Pictures of a mesh before anyone prints it: one view or a turntable
//! sheet of several, drawn by the one rasteriser (`render`) with smooth
//! normals, a key light and 2× supersampling.

use crate::error::{Error, Result};
use crate::mesh::{Mesh, Sheet};
use crate::render::{self, Camera, Colours, Fit, Image, Scene, Shading, Viewport};
use glam::DVec3;
use rayon::prelude::*;

/// Sides accepted for a preview image, pixels.
pub const MIN_SIDE_PX: usize = 16;
pub const MAX_SIDE_PX: usize = 8192;
/// Views a turntable sheet may hold.
pub const MAX_TURNTABLE: usize = 64;
/// Drawn this many times larger each way, then averaged down.
pub const SUPERSAMPLE: usize = 2;
/// Elevation of the eye in the named side views and the aperture view, deg.
pub const DEFAULT_ELEVATION_DEG: f64 = 20.0;
/// Colour of a mesh without colours (a pale shell).
pub const PLAIN_COLOUR: [u8; 3] = [226, 214, 190];
pub const BACKGROUND: [u8; 3] = [246, 246, 244];

/// Where the eye is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ViewDir {
    /// Facing the aperture (the lip's side), slightly from above.
    Aperture,
    /// Azimuth around +Z from the front (−Y side), and elevation, degrees.
    AzEl {
        azimuth_deg: f64,
        elevation_deg: f64,
    },
    Top,
    Bottom,
}

impl ViewDir {
    /// `aperture`, `front`, `back`, `left`, `right`, `top`, `bottom`, `iso`
    /// or `AZ,EL` in degrees.
    pub fn parse(s: &str) -> Result<ViewDir> {
        let side = |azimuth_deg: f64| ViewDir::AzEl {
            azimuth_deg,
            elevation_deg: DEFAULT_ELEVATION_DEG,
        };
        Ok(match s {
            "aperture" => ViewDir::Aperture,
            "front" => side(0.0),
            "right" => side(90.0),
            "back" => side(180.0),
            "left" => side(270.0),
            "top" => ViewDir::Top,
            "bottom" => ViewDir::Bottom,
            "iso" => ViewDir::AzEl {
                azimuth_deg: 35.0,
                elevation_deg: 30.0,
            },
            _ => {
                let bad = || {
                    Error::spec(
                        "--view",
                        format!(
                            "`{s}` is not aperture, front, back, left, right, top, bottom, iso or AZ,EL in degrees"
                        ),
                    )
                };
                let (a, e) = s.split_once(',').ok_or_else(bad)?;
                let azimuth_deg: f64 = a.trim().parse().map_err(|_| bad())?;
                let elevation_deg: f64 = e.trim().parse().map_err(|_| bad())?;
                if !(azimuth_deg.is_finite() && (-90.0..=90.0).contains(&elevation_deg)) {
                    return Err(bad());
                }
                ViewDir::AzEl {
                    azimuth_deg,
                    elevation_deg,
                }
            }
        })
    }
}

/// What to draw and how large.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PreviewOptions {
    pub width_px: usize,
    pub height_px: usize,
    pub view: ViewDir,
    /// `Some(n)`: n views around the vertical axis, from `view`, in a grid.
    pub turntable: Option<usize>,
}

impl PreviewOptions {
    pub const DEFAULT: PreviewOptions = PreviewOptions {
        width_px: 800,
        height_px: 800,
        view: ViewDir::Aperture,
        turntable: None,
    };

    pub fn validate(&self) -> Result<()> {
        for (what, v) in [("width", self.width_px), ("height", self.height_px)] {
            if !(MIN_SIDE_PX..=MAX_SIDE_PX).contains(&v) {
                return Err(Error::spec(
                    "--size",
                    format!("{what} must lie in {MIN_SIDE_PX}..={MAX_SIDE_PX} pixels, got {v}"),
                ));
            }
        }
        if let Some(n) = self.turntable
            && !(1..=MAX_TURNTABLE).contains(&n)
        {
            return Err(Error::spec(
                "--turntable",
                format!("must lie in 1..={MAX_TURNTABLE} views, got {n}"),
            ));
        }
        Ok(())
    }
}

/// `WxH` in pixels.
pub fn parse_size(s: &str) -> Result<(usize, usize)> {
    let bad = || Error::spec("--size", format!("`{s}` is not WIDTHxHEIGHT in pixels"));
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    Ok((
        w.trim().parse().map_err(|_| bad())?,
        h.trim().parse().map_err(|_| bad())?,
    ))
}

/// Area-weighted vertex normals (for meshes without exact ones).
pub fn vertex_normals(mesh: &Mesh) -> Vec<DVec3> {
    let mut n = vec![DVec3::ZERO; mesh.positions.len()];
    for t in &mesh.triangles {
        let [a, b, c] = t.map(|v| mesh.positions[v as usize]);
        let face = (b - a).cross(c - a);
        for &v in t {
            n[v as usize] += face;
        }
    }
    n.par_iter_mut().for_each(|x| *x = x.normalize_or_zero());
    n
}

/// The horizontal direction from the shell's axis to its lip (the aperture
/// side): the mean of the outer wall's last row, from the vertices'
/// parameters. `None` without parameters.
fn aperture_azimuth(mesh: &Mesh) -> Option<f64> {
    let params = mesh.attributes.params.as_ref()?;
    let last = params
        .iter()
        .filter(|p| p.sheet == Sheet::Outer)
        .map(|p| p.theta)
        .fold(f64::NEG_INFINITY, f64::max);
    if !last.is_finite() {
        return None;
    }
    let (lo, hi) = mesh.bounds()?;
    let centre = 0.5 * (lo + hi);
    let span = (hi - lo).length();
    // The lip: the last tenth of a turn.
    let lip: Vec<DVec3> = params
        .iter()
        .zip(&mesh.positions)
        .filter(|(p, _)| p.sheet == Sheet::Outer && p.theta >= last - 0.1 * std::f64::consts::PI)
        .map(|(_, &x)| x)
        .collect();
    let mean = lip.iter().sum::<DVec3>() / lip.len().max(1) as f64;
    let d = mean - centre;
    if d.x.hypot(d.y) < 1e-3 * span {
        return None;
    }
    // Azimuth measured from −Y towards +X (the eye's convention below).
    Some(d.x.atan2(-d.y).to_degrees())
}

fn eye_of(view: ViewDir, aperture_deg: Option<f64>, turn_deg: f64) -> (DVec3, DVec3) {
    let (az, el) = match view {
        ViewDir::Aperture => (aperture_deg.unwrap_or(0.0), DEFAULT_ELEVATION_DEG),
        ViewDir::AzEl {
            azimuth_deg,
            elevation_deg,
        } => (azimuth_deg, elevation_deg),
        ViewDir::Top => return (DVec3::Z, DVec3::Y),
        ViewDir::Bottom => return (-DVec3::Z, DVec3::Y),
    };
    let (az, el) = ((az + turn_deg).to_radians(), el.to_radians());
    (
        DVec3::new(az.sin() * el.cos(), -az.cos() * el.cos(), el.sin()),
        DVec3::Z,
    )
}

/// Draws the mesh: its vertex colours (or `triangle_colours`, e.g. the
/// filament each triangle is painted with; or a plain shell colour).
pub fn picture(
    mesh: &Mesh,
    triangle_colours: Option<&[[u8; 3]]>,
    opts: &PreviewOptions,
) -> Result<Image> {
    opts.validate()?;
    let k = SUPERSAMPLE;
    let mut img = Image::new(k * opts.width_px, k * opts.height_px, BACKGROUND);
    let Some((lo, hi)) = mesh.bounds() else {
        return Ok(img.downsample(k));
    };
    let plain;
    let colours = match (triangle_colours, &mesh.attributes.colours) {
        (Some(c), _) => Colours::PerTriangle(c),
        (None, Some(c)) => Colours::PerVertex(c),
        (None, None) => {
            plain = vec![PLAIN_COLOUR; mesh.positions.len()];
            Colours::PerVertex(&plain)
        }
    };
    let computed;
    let normals = match &mesh.attributes.normals {
        Some(n) => n.as_slice(),
        None => {
            computed = vertex_normals(mesh);
            &computed
        }
    };
    let scene = Scene {
        positions: &mesh.positions,
        triangles: &mesh.triangles,
        colours,
        normals: Some(normals),
    };
    let centre = 0.5 * (lo + hi);
    let radius = mesh
        .positions
        .par_iter()
        .map(|p| (p.x - centre.x).hypot(p.y - centre.y))
        .reduce(|| 0.0, f64::max);
    let fit = Fit::Cylinder {
        centre,
        radius,
        half_height: 0.5 * (hi.z - lo.z),
    };
    let aperture = aperture_azimuth(mesh);
    let n = opts.turntable.unwrap_or(1);
    // The grid that draws the part largest: the part's projected aspect
    // (width 2r; height the cylinder's at the first view's elevation).
    let (eye0, _) = eye_of(opts.view, aperture, 0.0);
    let el = eye0.z.clamp(-1.0, 1.0).asin();
    let part_w = 2.0 * radius;
    let part_h = (hi.z - lo.z) * el.cos() + 2.0 * radius * el.sin().abs();
    let scale = |c: usize| {
        let r = n.div_ceil(c);
        let (w, h) = ((opts.width_px / c) as f64, (opts.height_px / r) as f64);
        (w / part_w.max(1e-12)).min(h / part_h.max(1e-12))
    };
    let cols = (1..=n)
        .max_by(|&a, &b| scale(a).total_cmp(&scale(b)).then(b.cmp(&a)))
        .unwrap_or(1);
    let rows = n.div_ceil(cols);
    let (tw, th) = (img.width / cols, img.height / rows);
    for i in 0..n {
        let (eye, up) = eye_of(opts.view, aperture, 360.0 * i as f64 / n as f64);
        let viewport = Viewport {
            x0: (i % cols) * tw,
            y0: (i / cols) * th,
            width: tw,
            height: th,
        };
        render::draw_scene(
            &mut img,
            &scene,
            &Camera { eye, up },
            viewport,
            fit,
            &Shading::STUDIO,
        );
    }
    Ok(img.downsample(k))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn views_and_sizes_parse_or_are_refused_by_name() {
        assert_eq!(ViewDir::parse("aperture").unwrap(), ViewDir::Aperture);
        assert_eq!(
            ViewDir::parse("30,-10").unwrap(),
            ViewDir::AzEl {
                azimuth_deg: 30.0,
                elevation_deg: -10.0
            }
        );
        assert!(ViewDir::parse("30,100").is_err());
        let e = ViewDir::parse("sideways").unwrap_err().to_string();
        assert!(e.starts_with("--view:"), "{e}");
        assert_eq!(parse_size("640x480").unwrap(), (640, 480));
        assert!(parse_size("640").is_err());
        let mut o = PreviewOptions::DEFAULT;
        o.width_px = 100_000;
        assert!(o.validate().is_err());
        o.width_px = 100;
        o.turntable = Some(0);
        assert!(o.validate().is_err());
    }

    #[test]
    fn the_front_eye_looks_from_minus_y() {
        let (eye, _) = eye_of(
            ViewDir::AzEl {
                azimuth_deg: 0.0,
                elevation_deg: 0.0,
            },
            None,
            0.0,
        );
        assert!((eye - DVec3::new(0.0, -1.0, 0.0)).length() < 1e-12);
        let (eye, _) = eye_of(ViewDir::Aperture, Some(90.0), 0.0);
        assert!(eye.x > 0.9);
    }
}
