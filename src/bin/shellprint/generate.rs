//! `shellprint generate`: a spec or preset → a watertight solid → STL.

use crate::outln;
use anyhow::{Result, bail};
use clap::Args;
use shellprint::mesh::build::Solid;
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
}

impl ShellArgs {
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
    /// Output file (.stl).
    #[arg(short, long, value_name = "OUT.stl")]
    pub output: PathBuf,
    /// Replace the output file if it exists.
    #[arg(long)]
    pub overwrite: bool,
    /// Check the solid against this printer profile before writing and
    /// refuse (exit 1, with the report) when it fails.
    #[arg(long)]
    pub profile: Option<String>,
    /// With --profile: where walls are too thin, thicken the wall to the
    /// profile's minimum (rebuilding the solid) and say by how much.
    #[arg(long, requires = "profile")]
    pub fix: bool,
    /// With --profile: write the file even when the check fails.
    #[arg(long, requires = "profile", conflicts_with = "fix")]
    pub force: bool,
    /// With --profile: also write the check report (HTML) to this file.
    #[arg(long, value_name = "FILE.html", requires = "profile")]
    pub report: Option<PathBuf>,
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
    if args.shell.spec.as_deref() == Some(out.as_path()) {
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
    let spec = args.shell.spec()?;
    let started = Instant::now();
    let solid = prepare::build(&spec)?;
    let (spec, solid) = match &args.profile {
        None => (spec, solid),
        Some(name) => {
            let profile = shellprint::printer::load(name)?;
            let policy = Policy {
                fix: args.fix,
                force: args.force,
            };
            let checked = prepare::check_and_fix(spec, solid, &profile, policy)?;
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
                    profile.name
                ),
                Verdict::Refused { hint } => {
                    outln!(
                        "not written: the shell fails the {} check{hint}; --force writes it anyway",
                        profile.name
                    );
                    return Ok(ExitCode::from(crate::exit::FAILURE));
                }
            }
            (checked.spec, checked.solid)
        }
    };
    shellprint::mesh::io::stl::write_stl(&solid.mesh, out)?;
    print_summary(&spec, &solid, out, started.elapsed().as_secs_f64())?;
    Ok(ExitCode::SUCCESS)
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
    if solid.chord_tol_mm > spec.mesh.chord_tol_mm {
        outln!(
            "  chord tolerance {:.3} mm (asked {} mm) to stay within {} triangles",
            solid.chord_tol_mm,
            spec.mesh.chord_tol_mm,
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
        outln!(
            "  whorls overlap in {} of {} sampled rows{from} (up to {:.0}% of a loop): one closed surface, self-intersecting there",
            overlap.overlapping_rows,
            overlap.sampled_rows,
            100.0 * overlap.max_fraction
        );
    }
    Ok(())
}
