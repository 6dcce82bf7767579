//! `shellprint generate`: a spec or preset → a watertight solid → STL.

use anyhow::{Context, Result, bail};
use clap::Args;
use shellprint::solid::{Solid, build_solid};
use shellprint::spec::ShellSpec;
use shellprint::tessellate::TessellationOptions;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

#[derive(Args, Debug)]
pub struct GenerateArgs {
    /// A shell spec (TOML); or use --preset.
    #[arg(value_name = "SPEC.toml", conflicts_with = "preset")]
    pub spec: Option<PathBuf>,
    /// A preset name (see `shellprint presets`).
    #[arg(long)]
    pub preset: Option<String>,
    /// Output file (.stl).
    #[arg(short, long, value_name = "OUT.stl")]
    pub output: PathBuf,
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
    /// Refuse meshes with more triangles than this (overrides the spec).
    #[arg(long, value_name = "N")]
    pub max_triangles: Option<u64>,
    /// Replace the output file if it exists.
    #[arg(long)]
    pub overwrite: bool,
    #[command(flatten)]
    pub enforce: crate::check::EnforceArgs,
}

/// Loads the spec named by `--preset` or a path, with no overrides.
pub fn load_spec(spec: Option<&Path>, preset: Option<&str>) -> Result<ShellSpec> {
    Ok(match (spec, preset) {
        (Some(path), None) => ShellSpec::load(path)?,
        (None, Some(name)) => shellprint::presets::shell_preset(name)?,
        _ => bail!(shellprint::Error::spec(
            "arguments",
            "give a spec file or --preset NAME"
        )),
    })
}

impl GenerateArgs {
    /// The spec with the command-line overrides applied and re-validated.
    pub fn spec(&self) -> Result<ShellSpec> {
        let mut spec = load_spec(self.spec.as_deref(), self.preset.as_deref())?;
        if let Some(v) = self.size_mm {
            spec.size_mm = v;
        }
        if let Some(v) = self.thickness_mm {
            spec.wall.thickness_mm = v;
        }
        if let Some(v) = self.inner_turns {
            spec.wall.inner_turns = Some(v);
        }
        if let Some(v) = self.tolerance {
            spec.mesh.chord_tol_mm = v;
        }
        if let Some(v) = self.max_triangles {
            spec.mesh.max_triangles = v;
        }
        spec.validate()?;
        Ok(spec)
    }
}

pub fn run(args: &GenerateArgs) -> Result<ExitCode> {
    let out = &args.output;
    match out.extension().and_then(|e| e.to_str()) {
        Some(e) if e.eq_ignore_ascii_case("stl") => {}
        _ => bail!(shellprint::Error::spec(
            "--output",
            format!("{}: only .stl is written by generate", out.display())
        )),
    }
    if args.spec.as_deref() == Some(out.as_path()) {
        bail!(shellprint::Error::spec(
            "--output",
            "would overwrite the spec itself"
        ));
    }
    if out.exists() && !args.overwrite {
        bail!(shellprint::Error::spec(
            "--output",
            format!("{} exists; pass --overwrite to replace it", out.display())
        ));
    }
    let spec = args.spec()?;
    let started = Instant::now();
    let solid = build_solid(&spec, &TessellationOptions::from_spec(&spec))?;
    let Some((spec, solid)) = crate::check::enforce(&args.enforce, spec, solid)? else {
        return Ok(ExitCode::from(crate::exit::PRINTABILITY));
    };
    shellprint::stl::write_stl(&solid.mesh, out)
        .with_context(|| format!("writing {}", out.display()))?;
    print_summary(&spec, &solid, out, started.elapsed().as_secs_f64());
    Ok(ExitCode::SUCCESS)
}

pub fn print_summary(spec: &ShellSpec, solid: &Solid, out: &Path, seconds: f64) {
    let name = spec.name.as_deref().unwrap_or("shell");
    let (lo, hi) = solid.mesh.bounds().unwrap_or_default();
    let size = hi - lo;
    println!(
        "{name}: {} triangles, {} vertices, {:.1} × {:.1} × {:.1} mm, volume {:.1} cm³ → {} ({seconds:.2} s)",
        solid.mesh.triangles.len(),
        solid.mesh.positions.len(),
        size.x,
        size.y,
        size.z,
        solid.mesh.signed_volume() / 1000.0,
        out.display()
    );
    println!(
        "  {} rows along growth × {} points around the aperture",
        solid.rows, solid.loop_len
    );
    match &solid.cavity {
        Some(c) => println!(
            "  wall {:.2} mm; cavity over the last {:.2} turns (solid towards the apex)",
            solid.thickness_mm, c.turns
        ),
        None => println!(
            "  wall {:.2} mm does not fit inside the aperture anywhere: the shell is solid",
            solid.thickness_mm
        ),
    }
    if solid.apex_point {
        println!("  the apex has zero radius: closed in a point");
    }
    if solid.overlap.any() {
        let from = solid
            .overlap
            .first_theta
            .map(|t| format!(" from turn {:.1}", t / std::f64::consts::TAU))
            .unwrap_or_default();
        println!(
            "  whorls overlap in {} of {} sampled rows{from} (up to {:.0}% of a loop): one closed surface, self-intersecting there",
            solid.overlap.overlapping_rows,
            solid.overlap.sampled_rows,
            100.0 * solid.overlap.max_fraction
        );
    }
}
