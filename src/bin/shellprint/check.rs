//! `shellprint check`: printability of an STL/3MF file or a generated shell
//! against a printer profile; and the enforcement `generate` runs with
//! `--profile` (refuse, `--fix`, `--force`).

use anyhow::{Context, Result, bail};
use clap::Args;
use glam::DVec3;
use shellprint::check::{self, CheckOptions, Orient, Profile, Report};
use shellprint::solid::{Solid, build_solid};
use shellprint::spec::ShellSpec;
use shellprint::tessellate::TessellationOptions;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Coarsest default chord tolerance for checking a generated shell, in mm:
/// far below any process's minimum wall, and a few times fewer triangles
/// than the default for writing.
const CHECK_CHORD_TOL_MM: f64 = 0.002;

#[derive(Args, Debug)]
#[command(group(clap::ArgGroup::new("input").required(true).args(["file", "preset", "spec"])))]
pub struct CheckArgs {
    /// STL (binary or ASCII) or 3MF file to check.
    pub file: Option<PathBuf>,

    /// Check a generated shell preset (see `shellprint presets`).
    #[arg(long)]
    pub preset: Option<String>,

    /// Check the shell of a spec (TOML).
    #[arg(long, value_name = "SPEC.toml")]
    pub spec: Option<PathBuf>,

    /// With --preset/--spec: longest side of the shell, in mm.
    #[arg(long, value_name = "MM", conflicts_with = "file")]
    pub size_mm: Option<f64>,

    /// With --preset/--spec: wall thickness, in mm.
    #[arg(long, value_name = "MM", conflicts_with = "file")]
    pub thickness_mm: Option<f64>,

    /// With --preset/--spec: chord tolerance of the tessellation, in mm
    /// (default: the spec's, but no finer than 0.002 mm: walls and overhangs
    /// need no finer mesh, and the check runs several times faster).
    #[arg(long, value_name = "MM", conflicts_with = "file")]
    pub tolerance: Option<f64>,

    /// Printer profile: a built-in name (sandstone-cjp, hp-mjf-color,
    /// fdm-pla-0.4, resin-msla) or a path to a profile .toml.
    #[arg(long, default_value = "fdm-pla-0.4")]
    pub profile: String,

    /// Build orientation: `as-is` (+Z up), `auto` (least overhang, then
    /// lowest), or an up direction `x,y,z` in model coordinates.
    #[arg(long, default_value = "as-is")]
    pub orient: String,

    /// Print the report as JSON (schema shellprint-check/1) on stdout
    /// instead of the summary.
    #[arg(long)]
    pub json: bool,

    /// Also write an HTML report with a picture to this file.
    #[arg(long, value_name = "FILE.html")]
    pub report: Option<PathBuf>,

    /// Print the time of each stage on stderr.
    #[arg(long)]
    pub timings: bool,
}

fn print_timings(t: &check::report::Timings, load_s: f64) {
    eprintln!(
        "timings: load/build {load_s:.3} s, bvh {:.3} s, watertight + self-intersection {:.3} s, thickness {:.3} s, overhang {:.3} s",
        t.bvh_s, t.watertight_s, t.thickness_s, t.overhang_s
    );
}

pub fn parse_orient(s: &str) -> Result<Orient> {
    let bad = || bad_input(format!("--orient: `{s}` is not as-is, auto or x,y,z"));
    match s {
        "as-is" | "asis" => Ok(Orient::AsIs),
        "auto" => Ok(Orient::Auto),
        _ => {
            let v: Vec<f64> = s
                .split(',')
                .map(|x| x.trim().parse::<f64>())
                .collect::<std::result::Result<_, _>>()
                .map_err(|_| bad())?;
            let up = match v[..] {
                [x, y, z] => DVec3::new(x, y, z),
                _ => bail!(bad()),
            };
            if !up.is_finite() || up.length() == 0.0 {
                bail!(bad_input(format!("--orient: `{s}` is not a direction")));
            }
            Ok(Orient::Up(up.normalize()))
        }
    }
}

fn bad_input(message: String) -> shellprint::Error {
    shellprint::Error::spec("check", message)
}

fn build(spec: &ShellSpec) -> Result<Solid> {
    Ok(build_solid(spec, &TessellationOptions::from_spec(spec))?)
}

pub fn run(args: &CheckArgs) -> Result<ExitCode> {
    let profile = check::profile::load(&args.profile)?;
    let orient = parse_orient(&args.orient)?;
    let clock = std::time::Instant::now();
    if let Some(file) = &args.file {
        let mesh = check::input::load_mesh(file)?;
        let load_s = clock.elapsed().as_secs_f64();
        let opts = CheckOptions {
            input: file.display().to_string(),
            orient,
        };
        let report = check::check_mesh(&mesh, None, &profile, &opts)?;
        if args.timings {
            print_timings(&report.timings, load_s);
        }
        return emit(&report, &mesh, args.json, args.report.as_deref());
    }
    let mut spec = crate::generate::load_spec(args.spec.as_deref(), args.preset.as_deref())?;
    if let Some(v) = args.size_mm {
        spec.size_mm = v;
    }
    if let Some(v) = args.thickness_mm {
        spec.wall.thickness_mm = v;
    }
    match args.tolerance {
        Some(v) => spec.mesh.chord_tol_mm = v,
        None => spec.mesh.chord_tol_mm = spec.mesh.chord_tol_mm.max(CHECK_CHORD_TOL_MM),
    }
    spec.validate()?;
    let solid = build(&spec)?;
    let load_s = clock.elapsed().as_secs_f64();
    let opts = CheckOptions {
        input: label(&spec, args.preset.as_deref(), args.spec.as_deref()),
        orient,
    };
    let report = check::check_solid(&solid, &profile, &opts)?;
    if args.timings {
        print_timings(&report.timings, load_s);
    }
    emit(&report, &solid.mesh, args.json, args.report.as_deref())
}

fn label(spec: &ShellSpec, preset: Option<&str>, path: Option<&Path>) -> String {
    let what = match (preset, path) {
        (Some(p), _) => format!("preset {p}"),
        (None, Some(p)) => p.display().to_string(),
        _ => spec.name.clone().unwrap_or_else(|| "shell".into()),
    };
    format!(
        "{what} ({} mm, wall {:.3} mm)",
        spec.size_mm, spec.wall.thickness_mm
    )
}

/// Prints the summary (or JSON), writes the HTML report if asked, and maps
/// the verdict to the exit code.
pub fn emit(
    report: &Report,
    mesh: &shellprint::mesh::Mesh,
    json: bool,
    html: Option<&Path>,
) -> Result<ExitCode> {
    if json {
        println!("{}", report.to_json());
    } else {
        print!("{}", report.summary());
    }
    if let Some(path) = html {
        check::html::write_html(report, mesh, path)
            .with_context(|| format!("writing the report {}", path.display()))?;
        if !json {
            println!("report: {}", path.display());
        }
    }
    Ok(if report.pass {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(crate::exit::PRINTABILITY)
    })
}

/// `generate --profile`: check before writing.
#[derive(Args, Debug, Clone)]
pub struct EnforceArgs {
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

/// Most rebuilds `--fix` tries before giving up.
const FIX_ROUNDS: usize = 4;
/// `--fix` thickens the wall to at most this many times the profile's
/// minimum: thinner spots that remain are the shape's own (a sharp apex).
const FIX_MAX_WALLS: f64 = 2.0;

/// Runs the check for `generate`. Returns the spec and solid to write, or
/// `None` when the file must not be written (exit 1; the report is printed).
pub fn enforce(
    args: &EnforceArgs,
    spec: ShellSpec,
    solid: Solid,
) -> Result<Option<(ShellSpec, Solid)>> {
    let Some(name) = &args.profile else {
        return Ok(Some((spec, solid)));
    };
    let profile = check::profile::load(name)?;
    let opts = |spec: &ShellSpec| CheckOptions {
        input: label(spec, None, None),
        orient: Orient::AsIs,
    };
    let mut spec = spec;
    let mut solid = solid;
    let mut report = check::check_solid(&solid, &profile, &opts(&spec))?;
    if !report.pass && args.fix && !report.thickness.ok() {
        let original = spec.wall.thickness_mm;
        let cap = original.max(FIX_MAX_WALLS * profile.min_wall_mm);
        for _ in 0..FIX_ROUNDS {
            if report.thickness.ok() || spec.wall.thickness_mm >= cap {
                break;
            }
            // Up to the next micrometre, so float noise does not add one.
            let next = thicker_wall(&spec, &profile, &report).min(cap);
            spec.wall.thickness_mm = ((next * 1000.0 - 1e-6).ceil()) / 1000.0;
            spec.validate()?;
            solid = build(&spec)?;
            report = check::check_solid(&solid, &profile, &opts(&spec))?;
        }
        println!(
            "--fix: wall thickened from {original} mm to {:.3} mm (+{:.3} mm) for {} (min wall {} mm)",
            spec.wall.thickness_mm,
            spec.wall.thickness_mm - original,
            profile.name,
            profile.min_wall_mm
        );
    }
    print!("{}", report.summary());
    if let Some(path) = &args.report {
        check::html::write_html(&report, &solid.mesh, path)
            .with_context(|| format!("writing the report {}", path.display()))?;
        println!("report: {}", path.display());
    }
    if report.pass {
        return Ok(Some((spec, solid)));
    }
    if args.force {
        println!(
            "--force: writing the file although it fails the {} check",
            profile.name
        );
        return Ok(Some((spec, solid)));
    }
    let hint = match (report.thickness.ok(), args.fix) {
        (true, _) => "",
        (false, false) => " (--fix thickens thin walls)",
        (false, true) => {
            " (what is still thin is thinner than the wall: the shape itself, e.g. a sharp apex)"
        }
    };
    println!(
        "not written: the shell fails the {} check{hint}; --force writes it anyway",
        profile.name
    );
    Ok(None)
}

/// The next wall thickness to try: at least the profile's minimum, and
/// more by the deficit where the measured wall is thinner than the nominal
/// one (tapered ends, lips).
fn thicker_wall(spec: &ShellSpec, profile: &Profile, report: &Report) -> f64 {
    let nominal = spec.wall.thickness_mm;
    let target = profile.min_wall_mm;
    let deficit = report
        .thickness
        .min_mm
        .map_or(0.0, |m| (target - m).max(0.0));
    if nominal < target {
        target.max(nominal + deficit)
    } else {
        nominal + deficit.max(0.1 * profile.min_wall_mm)
    }
}
