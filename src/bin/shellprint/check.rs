//! `shellprint check`: printability of an STL/3MF file or a generated shell
//! against a printer profile.

use crate::{out, outln};
use anyhow::{Result, bail};
use clap::Args;
use glam::DVec3;
use shellprint::check::{self, CheckOptions, Orient, Report};
use shellprint::shell::spec::{ShellSpec, SpecOverrides};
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

    /// With --preset/--spec: keep the whole spire (by default the shell is
    /// made for the profile as `generate --profile` makes it: the spire cut
    /// where it is wide enough, the wall raised to the minimum).
    #[arg(long, conflicts_with = "file")]
    pub keep_apex: bool,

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

pub fn run(args: &CheckArgs) -> Result<ExitCode> {
    let profile = shellprint::printer::load(&args.profile)?;
    let orient = parse_orient(&args.orient)?;
    let clock = std::time::Instant::now();
    if let Some(file) = &args.file {
        let mesh = shellprint::mesh::io::read::load_mesh(file)?;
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
    let spec = shellprint::shell::presets::load_spec(args.spec.as_deref(), args.preset.as_deref())?;
    // Not given, the profile chooses it (`fit_to_profile`), as for generate.
    let chord_tol_mm = args
        .tolerance
        .or(spec.mesh.chord_tol_mm.map(|t| t.max(CHECK_CHORD_TOL_MM)));
    let spec = spec.with_overrides(&SpecOverrides {
        size_mm: args.size_mm,
        thickness_mm: args.thickness_mm,
        chord_tol_mm,
        ..SpecOverrides::default()
    })?;
    // The shell `generate --profile` would write, so the two agree.
    let fit = shellprint::prepare::ProfileFit {
        wall_given: args.thickness_mm.is_some(),
        keep_apex: args.keep_apex,
    };
    let (spec, notes) = shellprint::prepare::fit_to_profile(spec, &profile, fit)?;
    let solid = shellprint::prepare::build(&spec)?;
    // On stderr: stdout may be the JSON report.
    for note in shellprint::prepare::build_notes(&notes, &spec, &solid) {
        eprintln!("{note}");
    }
    let load_s = clock.elapsed().as_secs_f64();
    let opts = CheckOptions {
        input: label(&spec, args.preset.as_deref(), args.spec.as_deref()),
        orient,
    };
    let mut report = check::check_solid(&solid, &profile, &opts)?;
    let mut solid = solid;
    // Thin tips mended as generate mends them (unless the wall was given,
    // or the sharp spire asked for).
    if args.thickness_mm.is_none()
        && !args.keep_apex
        && let Some(m) = shellprint::prepare::mend_thin_tips(&solid, &report, &profile, &opts)?
    {
        eprintln!("{}", m.note);
        (solid, report) = (m.solid, m.report);
    }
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
    shellprint::prepare::label(spec, &what)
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
        outln!("{}", report.to_json());
    } else {
        out!("{}", report.summary());
    }
    if let Some(path) = html {
        check::html::write_html(report, mesh, path)?;
        if !json {
            outln!("report: {}", path.display());
        }
    }
    Ok(if report.pass {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(crate::exit::FAILURE)
    })
}
