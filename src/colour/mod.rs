//! Colour on the mesh: the shell's pattern looked up from every vertex's
//! sheet and (s, θ) (see [`lookup`] for what each sheet shows), written into
//! the mesh's attribute channels so every writer reads one structure:
//! - `uvs`: per corner, into the pattern texture ([`texture`]);
//! - `colours`: per vertex, the texture sampled at the vertex's coordinates
//!   (so vertex colours and texture agree, to rounding);
//! - `materials`: per triangle, a filament when painting for multi-material
//!   FDM ([`filaments`], written as `mesh::io::paint_code` strings).

pub mod filaments;
pub mod lookup;
pub mod texture;

use crate::error::{Error, Result};
use crate::mesh::Mesh;
use crate::pattern::SurfacePattern;
use rayon::prelude::*;
pub use texture::PatternTexture;

/// What to compute besides vertex colours and texture coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ColourOptions {
    /// Longest side of the texture, pixels.
    pub max_texture_px: usize,
    /// Quantise to this many filaments (2..=16) for multi-material paint.
    pub filaments: Option<usize>,
}

impl ColourOptions {
    pub const DEFAULT: ColourOptions = ColourOptions {
        max_texture_px: texture::DEFAULT_MAX_TEXTURE_PX,
        filaments: None,
    };

    pub fn with_filaments(mut self, n: Option<usize>) -> Self {
        self.filaments = n;
        self
    }

    pub fn with_max_texture_px(mut self, px: usize) -> Self {
        self.max_texture_px = px;
        self
    }
}

impl Default for ColourOptions {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// What colouring produced besides the mesh's channels.
#[derive(Debug, Clone)]
pub struct Colouring {
    pub texture: PatternTexture,
    /// The filament colours, filament 1 first, when painting.
    pub filament_colours: Option<Vec<[u8; 3]>>,
}

/// Fills `mesh.attributes` `uvs`, `colours` (and `materials` when painting)
/// from `pattern`. The mesh must carry its vertices' parameters.
pub fn colour_mesh(
    mesh: &mut Mesh,
    pattern: &SurfacePattern,
    opts: &ColourOptions,
) -> Result<Colouring> {
    let params = mesh.attributes.params.as_ref().ok_or_else(|| {
        Error::spec(
            "pattern",
            "this mesh carries no surface parameters (it was read from a file), so the pattern cannot be laid on it",
        )
    })?;
    if params.len() != mesh.positions.len() {
        return Err(Error::Geometry(format!(
            "the mesh has {} vertices but {} surface parameters",
            mesh.positions.len(),
            params.len()
        )));
    }
    if let Some(n) = opts.filaments {
        filaments::validate_count(n)?;
    }
    let texture = PatternTexture::new(pattern, opts.max_texture_px)?;
    // Rounded to what the files store, so a reader sampling the written
    // coordinates finds the written colour.
    let uv: Vec<[f64; 2]> = lookup::vertex_uvs(pattern, &texture, params)
        .into_iter()
        .map(|[u, v]| [u as f32 as f64, v as f32 as f64])
        .collect();
    let colours: Vec<[u8; 3]> = uv.par_iter().map(|&c| texture.sample(c)).collect();
    let corners = lookup::corner_uvs(&mesh.triangles, &uv, params, texture.wrap_u);
    let filament_colours = match opts.filaments {
        None => None,
        Some(n) => {
            let palette = filaments::choose_palette(&texture, n)?;
            mesh.attributes.materials = Some(filaments::assign_triangles(
                &mesh.triangles,
                &colours,
                &palette,
            ));
            Some(palette)
        }
    };
    mesh.attributes.colours = Some(colours);
    mesh.attributes.uvs = Some(corners);
    Ok(Colouring {
        texture,
        filament_colours,
    })
}
