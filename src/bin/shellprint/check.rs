//! `shellprint check`: printability of an STL/3MF file against a profile.

use anyhow::{Context, Result, bail};
use clap::Args;
use glam::DVec3;
use shellprint::check::{self, CheckOptions, Orient};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Args, Debug)]
pub struct CheckArgs {
    /// STL (binary or ASCII) or 3MF file to check.
    pub file: PathBuf,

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
}

pub fn parse_orient(s: &str) -> Result<Orient> {
    match s {
        "as-is" | "asis" => Ok(Orient::AsIs),
        "auto" => Ok(Orient::Auto),
        _ => {
            let v: Vec<f64> = s
                .split(',')
                .map(|x| x.trim().parse::<f64>())
                .collect::<std::result::Result<_, _>>()
                .map_err(|_| bad_input(format!("--orient: `{s}` is not as-is, auto or x,y,z")))?;
            let up = match v[..] {
                [x, y, z] => DVec3::new(x, y, z),
                _ => bail!(bad_input(format!(
                    "--orient: `{s}` is not as-is, auto or x,y,z"
                ))),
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
    let profile = check::profile::load(&args.profile)?;
    let orient = parse_orient(&args.orient)?;
    let mesh = check::input::load_mesh(&args.file)?;
    let opts = CheckOptions {
        input: args.file.display().to_string(),
        orient,
    };
    let report = check::check_mesh(&mesh, None, &profile, &opts)?;
    emit(&report, &mesh, args.json, args.report.as_deref())
}

/// Prints the summary (or JSON), writes the HTML report if asked, and maps
/// the verdict to the exit code.
pub fn emit(
    report: &check::Report,
    mesh: &shellprint::mesh::Mesh,
    json: bool,
    html: Option<&std::path::Path>,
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
        ExitCode::from(1)
    })
}
