//! `shellprint generate`: a spec or preset → a watertight solid → STL, or
//! with the shell's pattern: colour 3MF (vertex colour, texture,
//! multi-material paint), PLY, VRML, OBJ — chosen by the extension.

use crate::colour_args::{self, ColourArgs, ColourKind, PaintFor};
use crate::outln;
use anyhow::{Result, bail};
use clap::Args;
use shellprint::colour::Colouring;
use shellprint::mesh::build::Solid;
use shellprint::mesh::io::threemf::{Colour3mf, Paint3mf, ThreeMfOptions};
use shellprint::mesh::io::{MeshFormat, obj, ply, stl, threemf, vrml};
use shellprint::prepare::{self, Policy, Verdict};
use shellprint::shell::spec::{ShellSpec, SpecOverrides};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

/// Where the shell comes from, and what the command line changes in it.
#[derive(Args, Debug, Clone)]
pub struct ShellArgs {
    /// A shell spec (TOML); or use --preset.
    #[arg(value_name = "SPEC.toml", conflicts_with = "preset")]
    pub spec: Option<PathBuf>,
    /// A preset name (see `shellprint presets`).
    #[arg(long)]
    pub preset: Option<String>,
    /// Longest side of the shell, in mm (overrides the spec).
    #[arg(long, value_name = "MM")]
    pub size_mm: Option<f64>,
    /// Wall thickness, in mm (overrides the spec).
    #[arg(long, value_name = "MM")]
    pub thickness_mm: Option<f64>,
    /// Lay the inner wall over the last N turns only.
    #[arg(long, value_name = "N")]
    pub inner_turns: Option<f64>,
    /// Chord tolerance of the tessellation, in mm (overrides the spec).
    #[arg(long, value_name = "MM")]
    pub tolerance: Option<f64>,
    /// Most triangles in the mesh (overrides the spec; default 1 000 000, a
    /// service bureau's limit): a finer mesh is drawn at a coarser tolerance
    /// (up to 0.25 mm) so that it fits, and the summary says so.
    #[arg(long, value_name = "N")]
    pub max_triangles: Option<u64>,
    /// Keep the tolerance as given: refuse a mesh over --max-triangles
    /// rather than coarsen it.
    #[arg(long)]
    pub exact_tolerance: bool,
    /// With a profile: keep the full spire even where its tip is finer than
    /// the process prints (by default it is cut where it is 1.5 × the
    /// profile's minimum wall across, and capped); its thin tips are not
    /// blunted with balls either.
    #[arg(long)]
    pub keep_apex: bool,
}

impl ShellArgs {
    /// Whether a shell made from these arguments gets its thin tips blunted
    /// (`prepare::mend_thin_tips`) where a profile judges it: not when the
    /// wall was given (it is judged as given) nor with --keep-apex.
    pub fn blunts_tips(&self) -> bool {
        self.thickness_mm.is_none() && !self.keep_apex
    }

    pub fn overrides(&self) -> SpecOverrides {
        SpecOverrides {
            size_mm: self.size_mm,
            thickness_mm: self.thickness_mm,
            inner_turns: self.inner_turns,
            chord_tol_mm: self.tolerance,
            max_triangles: self.max_triangles,
            coarsen: self.exact_tolerance.then_some(false),
        }
    }

    /// The spec made for `profile` (see `prepare::fit_to_profile`), with a
    /// note per change.
    pub fn spec_for(
        &self,
        profile: &shellprint::printer::Profile,
    ) -> Result<(ShellSpec, Vec<String>)> {
        let fit = prepare::ProfileFit {
            wall_given: self.thickness_mm.is_some(),
            keep_apex: self.keep_apex,
        };
        Ok(prepare::fit_to_profile(self.spec()?, profile, fit)?)
    }

    /// The spec with the command-line overrides applied and re-validated.
    pub fn spec(&self) -> Result<ShellSpec> {
        let spec =
            shellprint::shell::presets::load_spec(self.spec.as_deref(), self.preset.as_deref())?;
        Ok(spec.with_overrides(&self.overrides())?)
    }
}

#[derive(Args, Debug)]
pub struct GenerateArgs {
    #[command(flatten)]
    pub shell: ShellArgs,
    /// Output file: .stl, .3mf (colour), .ply, .wrl (VRML 2.0) or .obj
    /// (with .mtl and .png beside it).
    #[arg(short, long, value_name = "OUT.stl|.3mf|.ply|.wrl|.obj")]
    pub output: PathBuf,
    /// Replace the output file(s) if they exist.
    #[arg(long)]
    pub overwrite: bool,
    #[command(flatten)]
    pub colour: ColourArgs,
    /// How a 3MF carries the pattern.
    #[arg(long = "colour", value_enum, default_value_t = ColourKind::Vertex)]
    pub colour_kind: ColourKind,
    /// With painting: the slicers whose paint attributes are written
    /// (default: the profile's, else prusa).
    #[arg(long, value_enum)]
    pub paint_for: Option<PaintFor>,
    /// Longest side of the pattern texture (3MF --colour texture, OBJ), px.
    #[arg(long, value_name = "PX", default_value_t = colour_args::TEXTURE_PX)]
    pub texture_px: usize,
    /// Check the solid against this printer profile before writing and
    /// refuse (exit 1, with the report) when it fails.
    #[arg(long)]
    pub profile: Option<String>,
    /// With --profile: where walls are too thin, thicken the wall
    /// (rebuilding the solid, up to twice the profile's minimum) and say by
    /// how much, then blunt thin tips with small balls (at most 2 % more
    /// volume) and say how many. The default unless --thickness-mm gave the
    /// wall.
    #[arg(long, requires = "profile", conflicts_with = "no_fix")]
    pub fix: bool,
    /// With --profile: judge the solid as made: never thicken its wall nor
    /// blunt its tips.
    #[arg(long, requires = "profile")]
    pub no_fix: bool,
    /// With --profile: write the file even when the check fails (after
    /// thickening, unless --no-fix), saying so.
    #[arg(long, requires = "profile")]
    pub force: bool,
    /// With --profile: also write the check report (HTML) to this file.
    #[arg(long, value_name = "FILE.html", requires = "profile")]
    pub report: Option<PathBuf>,
}

/// Every file `generate` writes for `out`.
fn outputs(format: MeshFormat, out: &Path) -> Vec<PathBuf> {
    let mut all = vec![out.to_path_buf()];
    if format == MeshFormat::Obj {
        let (mtl, png) = obj::companion_paths(out);
        all.extend([mtl, png]);
    }
    all
}

pub fn run(args: &GenerateArgs) -> Result<ExitCode> {
    let out = &args.output;
    let Some(format) = MeshFormat::from_path(out) else {
        let names: Vec<String> = MeshFormat::ALL
            .iter()
            .map(|(_, e)| format!(".{e}"))
            .collect();
        bail!(shellprint::Error::spec(
            "--output",
            format!(
                "{}: give a file ending in {}",
                out.display(),
                names.join(", ")
            )
        ));
    };
    if args.colour.filaments.is_some() && format != MeshFormat::ThreeMf {
        bail!(shellprint::Error::spec(
            "--filaments",
            "multi-material paint is written into 3MF only (-o NAME.3mf)"
        ));
    }
    colour_args::check_outputs(
        &outputs(format, out),
        args.shell.spec.as_deref(),
        args.overwrite,
    )?;
    let loaded = args
        .profile
        .as_deref()
        .map(shellprint::printer::load)
        .transpose()?;
    let (spec, fit_notes) = match &loaded {
        Some(p) => args.shell.spec_for(p)?,
        None => (args.shell.spec()?, Vec::new()),
    };
    let pattern = if format.has_colour() {
        args.colour.pattern_spec(&spec)?
    } else {
        None
    };
    let started = Instant::now();
    let solid = prepare::build(&spec)?;
    for note in prepare::build_notes(&fit_notes, &spec, &solid) {
        outln!("{note}");
    }
    let mut profile = None;
    let (spec, solid) = match loaded {
        None => (spec, solid),
        Some(p) => {
            // A wall the user gave on the command line is theirs to judge;
            // one from the preset or spec is thickened where it is thin.
            let policy = Policy {
                fix: args.fix || !(args.no_fix || args.shell.thickness_mm.is_some()),
                blunt_tips: !args.shell.keep_apex,
                force: args.force,
            };
            let checked = prepare::check_and_fix(spec, solid, &p, policy)?;
            for note in &checked.notes {
                outln!("{note}");
            }
            crate::out!("{}", checked.report.summary());
            if let Some(path) = &args.report {
                shellprint::check::html::write_html(&checked.report, &checked.solid.mesh, path)?;
                outln!("report: {}", path.display());
            }
            match &checked.verdict {
                Verdict::Pass => {}
                Verdict::Forced => outln!(
                    "--force: writing the file although it fails the {} check",
                    p.name
                ),
                Verdict::Refused { hint } => {
                    outln!(
                        "not written: the shell fails the {} check{hint}; --force writes it anyway",
                        p.name
                    );
                    return Ok(ExitCode::from(crate::exit::FAILURE));
                }
            }
            profile = Some(p);
            (checked.spec, checked.solid)
        }
    };
    let mut solid = solid;
    let filaments = match format {
        MeshFormat::ThreeMf => args.colour.filament_count(profile.as_ref()),
        _ => None,
    };
    let coloured = colour_args::colour(
        &mut solid.mesh,
        &spec,
        pattern.as_ref(),
        filaments,
        args.texture_px,
    )?;
    let paint_for = args
        .paint_for
        .or_else(|| {
            profile
                .as_ref()
                .and_then(|p| p.multi_material)
                .map(|m| m.slicer.into())
        })
        .unwrap_or(PaintFor::Prusa);
    write_output(
        format,
        &solid.mesh,
        &spec,
        coloured.as_ref().map(|c| &c.0),
        args,
        paint_for,
        out,
    )?;
    print_summary(&spec, &solid, out, started.elapsed().as_secs_f64())?;
    if format.has_colour() {
        match &coloured {
            None => outln!(
                "  no pattern (the shell names none; --pattern NAME|FILE lays one): geometry only"
            ),
            Some((c, label)) => {
                let how = match format {
                    MeshFormat::ThreeMf => match args.colour_kind {
                        ColourKind::Vertex => "a colour per vertex".to_string(),
                        ColourKind::Texture => format!(
                            "a {} × {} px texture",
                            c.texture.image.width, c.texture.image.height
                        ),
                        ColourKind::None => "no colour (--colour none)".to_string(),
                    },
                    MeshFormat::Obj => format!(
                        "a {} × {} px texture and vertex colours",
                        c.texture.image.width, c.texture.image.height
                    ),
                    _ => "a colour per vertex".to_string(),
                };
                outln!("  pattern: {label}, as {how}");
                if let Some(f) = &c.filament_colours {
                    let hex: Vec<String> = f
                        .iter()
                        .map(|&x| shellprint::mesh::io::text::hex_colour(x))
                        .collect();
                    outln!(
                        "  painted onto {} filaments for {}: {}",
                        f.len(),
                        paint_for.label(),
                        hex.join(" ")
                    );
                }
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn write_output(
    format: MeshFormat,
    mesh: &shellprint::mesh::Mesh,
    spec: &ShellSpec,
    colouring: Option<&Colouring>,
    args: &GenerateArgs,
    paint_for: PaintFor,
    out: &Path,
) -> Result<()> {
    let title = spec.name.as_deref().unwrap_or("shell");
    match format {
        MeshFormat::Stl => stl::write_stl(mesh, out)?,
        MeshFormat::Ply => ply::write_ply(mesh, out)?,
        MeshFormat::Vrml => vrml::write_vrml(mesh, title, out)?,
        MeshFormat::Obj => obj::write_obj(mesh, colouring.map(|c| &c.texture.image), out)?,
        MeshFormat::ThreeMf => {
            let mut opts = ThreeMfOptions::new(title);
            if let Some(c) = colouring {
                opts.colour = match args.colour_kind {
                    ColourKind::Vertex => Colour3mf::Vertex,
                    ColourKind::Texture => Colour3mf::Texture {
                        image: &c.texture.image,
                        wrap_u: c.texture.wrap_u,
                    },
                    ColourKind::None => Colour3mf::None,
                };
                opts.paint = c.filament_colours.as_deref().map(|f| Paint3mf {
                    filament_colours: f,
                    prusa: paint_for.prusa(),
                    bambu: paint_for.bambu(),
                });
            }
            threemf::write_3mf(mesh, &opts, out)?;
        }
    }
    Ok(())
}

pub fn print_summary(spec: &ShellSpec, solid: &Solid, out: &Path, seconds: f64) -> Result<()> {
    let name = spec.name.as_deref().unwrap_or("shell");
    let (lo, hi) = solid.mesh.bounds().unwrap_or_default();
    let size = hi - lo;
    outln!(
        "{name}: {} triangles, {} vertices, {:.1} × {:.1} × {:.1} mm, volume {:.1} cm³ → {} ({seconds:.2} s)",
        solid.mesh.triangles.len(),
        solid.mesh.positions.len(),
        size.x,
        size.y,
        size.z,
        solid.mesh.signed_volume() / 1000.0,
        out.display()
    );
    let megabytes = shellprint::mesh::io::stl::binary_stl_bytes(&solid.mesh) as f64 / 1e6;
    outln!(
        "  {} rows along growth × {} points around the aperture; binary STL {megabytes:.1} MB",
        solid.rows,
        solid.loop_len
    );
    if solid.chord_tol_mm > spec.mesh.chord_tol() {
        outln!(
            "  chord tolerance {:.3} mm (asked {} mm) to stay within {} triangles",
            solid.chord_tol_mm,
            spec.mesh.chord_tol(),
            spec.mesh.max_triangles
        );
    } else {
        outln!("  chord tolerance {} mm", solid.chord_tol_mm);
    }
    match solid.cavity() {
        Some(c) => outln!(
            "  wall {:.2} mm; cavity over the last {:.2} turns (solid towards the apex)",
            solid.thickness_mm(),
            c.turns
        ),
        None => outln!(
            "  wall {:.2} mm does not fit inside the aperture anywhere: the shell is solid",
            solid.thickness_mm()
        ),
    }
    if solid.apex_point() {
        outln!("  the apex has zero radius: closed in a point");
    }
    let overlap = solid.overlap();
    if overlap.any() {
        let from = overlap
            .first_theta
            .map(|t| format!(" from turn {:.1}", t / std::f64::consts::TAU))
            .unwrap_or_default();
        let what = if solid.fused {
            "fused into one solid"
        } else {
            "one closed surface, self-intersecting there"
        };
        outln!(
            "  whorls overlap in {} of {} sampled rows{from} (up to {:.0}% of a loop): {what}",
            overlap.overlapping_rows,
            overlap.sampled_rows,
            100.0 * overlap.max_fraction
        );
    }
    Ok(())
}
