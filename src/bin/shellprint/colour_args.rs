//! The colour options `generate` and `preview` share, turned into the
//! library's: which pattern, how a 3MF carries colour, paint for
//! multi-material FDM, and the output-file policy for colour outputs.

use anyhow::{Result, bail};
use clap::{Args, ValueEnum};
use shellprint::colour::{ColourOptions, Colouring, colour_mesh, texture::DEFAULT_MAX_TEXTURE_PX};
use shellprint::mesh::Mesh;
use shellprint::pattern::{self, PatternSpec, SurfacePattern};
use shellprint::printer::{PaintSlicer, Profile};
use shellprint::shell::spec::ShellSpec;
use std::path::{Path, PathBuf};

#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColourKind {
    /// A colour per vertex (m:colorgroup).
    Vertex,
    /// The pattern as a texture (m:texture2d), independent of the triangle count.
    Texture,
    /// Geometry only.
    None,
}

#[derive(ValueEnum, Debug, Clone, Copy, PartialEq, Eq)]
pub enum PaintFor {
    /// PrusaSlicer (slic3rpe:mmu_segmentation; the file stays valid 3MF).
    Prusa,
    /// Bambu Studio and OrcaSlicer (paint_color; outside the 3MF schema,
    /// which strict 3MF readers such as lib3mf refuse).
    Bambu,
    /// Both attributes.
    Both,
}

impl From<PaintSlicer> for PaintFor {
    fn from(s: PaintSlicer) -> Self {
        match s {
            PaintSlicer::Prusa => PaintFor::Prusa,
            PaintSlicer::Bambu => PaintFor::Bambu,
            PaintSlicer::Both => PaintFor::Both,
        }
    }
}

impl PaintFor {
    pub fn prusa(self) -> bool {
        matches!(self, PaintFor::Prusa | PaintFor::Both)
    }
    pub fn bambu(self) -> bool {
        matches!(self, PaintFor::Bambu | PaintFor::Both)
    }
    pub fn label(self) -> &'static str {
        match self {
            PaintFor::Prusa => "PrusaSlicer",
            PaintFor::Bambu => "Bambu Studio / OrcaSlicer",
            PaintFor::Both => "PrusaSlicer, Bambu Studio and OrcaSlicer",
        }
    }
}

#[derive(Args, Debug, Clone)]
pub struct ColourArgs {
    /// Colour with this pattern: a pattern preset or a pattern spec file
    /// (default: the pattern the shell names, if any).
    #[arg(long, value_name = "NAME|FILE")]
    pub pattern: Option<String>,
    /// Paint the pattern onto N filaments (2–16) for multi-material FDM
    /// (default: the --profile's [multi_material] filaments).
    #[arg(long, value_name = "N")]
    pub filaments: Option<usize>,
}

/// A pattern spec file, an image it names found beside it.
pub fn load_pattern_file(path: &Path) -> Result<PatternSpec> {
    let text =
        std::fs::read_to_string(path).map_err(|e| shellprint::Error::io(path.to_path_buf(), e))?;
    let mut spec = PatternSpec::from_toml_str(&text, &path.display().to_string())?;
    if let pattern::Model::Image(m) = &mut spec.model
        && let Some(dir) = path.parent().filter(|_| Path::new(&m.path).is_relative())
    {
        m.path = dir.join(&m.path).display().to_string();
    }
    Ok(spec)
}

impl ColourArgs {
    /// The pattern to colour with: `--pattern`, else the shell's own.
    pub fn pattern_spec(&self, shell: &ShellSpec) -> Result<Option<PatternSpec>> {
        Ok(match &self.pattern {
            Some(p) if Path::new(p).is_file() => Some(load_pattern_file(Path::new(p))?),
            Some(p) => Some(pattern::preset(p)?),
            None => shell.pattern.clone(),
        })
    }

    /// Filaments to paint onto: `--filaments`, else the profile's.
    pub fn filament_count(&self, profile: Option<&Profile>) -> Option<usize> {
        self.filaments.or_else(|| {
            profile
                .and_then(|p| p.multi_material)
                .map(|m| m.filaments as usize)
        })
    }
}

/// Lays the pattern on the mesh (fills its colour, UV and, when painting,
/// filament channels). `None` when there is no pattern to lay.
pub fn colour(
    mesh: &mut Mesh,
    shell: &ShellSpec,
    pattern: Option<&PatternSpec>,
    filaments: Option<usize>,
    max_texture_px: usize,
) -> Result<Option<(Colouring, String)>> {
    let Some(pspec) = pattern else {
        if filaments.is_some() {
            bail!(shellprint::Error::spec(
                "--filaments",
                "painting needs a pattern: this shell names none; give --pattern NAME|FILE"
            ));
        }
        return Ok(None);
    };
    let surfaces = shell.surfaces()?;
    // A shell raised by its own pattern is coloured by the very same field.
    let sp = match surfaces.pattern {
        Some(own) if shell.pattern.as_ref() == Some(pspec) => own.as_ref().clone(),
        _ => SurfacePattern::new(pspec, surfaces.base.as_ref())?,
    };
    let opts = ColourOptions::DEFAULT
        .with_filaments(filaments)
        .with_max_texture_px(max_texture_px);
    let colouring = colour_mesh(mesh, &sp, &opts)?;
    let field = sp.field();
    let label = format!(
        "{} model, {} cells × {} rows",
        pspec.model.kind(),
        field.max_cells(),
        field.rows()
    );
    Ok(Some((colouring, label)))
}

/// Default longest side of a texture.
pub const TEXTURE_PX: usize = DEFAULT_MAX_TEXTURE_PX;

/// Refuses to touch existing files without `--overwrite`, and outputs that
/// are the input itself.
pub fn check_outputs(outputs: &[PathBuf], input: Option<&Path>, overwrite: bool) -> Result<()> {
    for out in outputs {
        if input.is_some_and(|i| same_file(i, out)) {
            bail!(shellprint::Error::spec(
                "--output",
                format!("{} is the input itself", out.display())
            ));
        }
        if out.exists() && !overwrite {
            bail!(shellprint::Error::spec(
                "--output",
                format!("{} exists; pass --overwrite to replace it", out.display())
            ));
        }
    }
    Ok(())
}

fn same_file(a: &Path, b: &Path) -> bool {
    a == b
        || matches!(
            (std::fs::canonicalize(a), std::fs::canonicalize(b)),
            (Ok(x), Ok(y)) if x == y
        )
}
