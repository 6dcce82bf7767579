//! `shellprint preview`: a picture of a shell (preset or spec, coloured with
//! its pattern) or of a mesh file, drawn in software.

use crate::colour_args::{self, ColourArgs};
use crate::generate::ShellArgs;
use crate::outln;
use anyhow::{Result, bail};
use clap::Args;
use shellprint::mesh::io::MeshFormat;
use shellprint::preview::{self, PreviewOptions, ViewDir};
use std::path::PathBuf;
use std::process::ExitCode;

/// Coarsest default chord tolerance of a previewed shell, mm: a pixel of
/// an 800 px picture of a 80 mm shell is 0.1 mm, so finer only costs time.
const PREVIEW_CHORD_TOL_MM: f64 = 0.01;

#[derive(Args, Debug)]
#[command(group(clap::ArgGroup::new("what").required(true).args(["spec", "preset"])))]
pub struct PreviewArgs {
    /// The shell (a spec .toml, or --preset) or a mesh file (.stl, .3mf).
    #[command(flatten)]
    pub shell: ShellArgs,
    #[command(flatten)]
    pub colour: ColourArgs,
    /// Output PNG.
    #[arg(short, long, value_name = "OUT.png")]
    pub output: PathBuf,
    /// Replace the output file if it exists.
    #[arg(long)]
    pub overwrite: bool,
    /// Picture size, WIDTHxHEIGHT pixels (the whole sheet with --turntable).
    #[arg(long, default_value = "800x800")]
    pub size: String,
    /// Where the eye is: aperture (facing the lip), front, back, left,
    /// right, top, bottom, iso, or AZ,EL in degrees.
    #[arg(long, default_value = "aperture")]
    pub view: String,
    /// N views around the vertical axis in one sheet.
    #[arg(long, value_name = "N")]
    pub turntable: Option<usize>,
}

pub fn run(args: &PreviewArgs) -> Result<ExitCode> {
    let out = &args.output;
    if !out
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("png"))
    {
        bail!(shellprint::Error::spec(
            "--output",
            format!("{}: the preview is a .png", out.display())
        ));
    }
    let (width_px, height_px) = preview::parse_size(&args.size)?;
    let opts = PreviewOptions {
        width_px,
        height_px,
        view: ViewDir::parse(&args.view)?,
        turntable: args.turntable,
    };
    opts.validate()?;
    colour_args::check_outputs(
        std::slice::from_ref(out),
        args.shell.spec.as_deref(),
        args.overwrite,
    )?;
    let mesh_file = args.shell.spec.as_deref().filter(|p| {
        matches!(
            MeshFormat::from_path(p),
            Some(MeshFormat::Stl | MeshFormat::ThreeMf)
        )
    });
    let (mesh, paint, what) = match mesh_file {
        Some(path) => {
            if args.colour.pattern.is_some() || args.colour.filaments.is_some() {
                bail!(shellprint::Error::spec(
                    "--pattern",
                    "a mesh read from a file carries no surface parameters to lay a pattern on; preview the shell's spec or preset instead"
                ));
            }
            let mesh = shellprint::mesh::io::load_mesh(path)?;
            (mesh, None, path.display().to_string())
        }
        None => {
            let mut spec = args.shell.spec()?;
            if args.shell.tolerance.is_none() {
                spec.mesh.chord_tol_mm = Some(spec.mesh.chord_tol().max(PREVIEW_CHORD_TOL_MM));
            }
            let solid = shellprint::prepare::build(&spec)?;
            let mut mesh = solid.mesh;
            let pattern = args.colour.pattern_spec(&spec)?;
            let filaments = args.colour.filament_count(None);
            let coloured = colour_args::colour(
                &mut mesh,
                &spec,
                pattern.as_ref(),
                filaments,
                colour_args::TEXTURE_PX,
            )?;
            // Painted: each triangle in its filament's colour.
            let paint = coloured.as_ref().and_then(|(c, _)| {
                let f = c.filament_colours.as_ref()?;
                let m = mesh.attributes.materials.as_ref()?;
                Some(m.iter().map(|&k| f[k as usize]).collect::<Vec<_>>())
            });
            let name = spec.name.clone().unwrap_or_else(|| "shell".into());
            let what = match &coloured {
                Some((_, label)) => format!("{name}, pattern {label}"),
                None => format!("{name} (no pattern)"),
            };
            (mesh, paint, what)
        }
    };
    let img = preview::picture(&mesh, paint.as_deref(), &opts)?;
    shellprint::atomic::write_atomic(out, |w| shellprint::render::png::encode(w, &img))?;
    outln!(
        "preview: {what}, {} triangles → {} ({} × {} px)",
        mesh.triangles.len(),
        out.display(),
        img.width,
        img.height
    );
    Ok(ExitCode::SUCCESS)
}
