//! `shellprint pattern`: simulate a pigmentation pattern and write it as a
//! PNG (aperture along x, growth along y), optionally the raw field as TSV.

use clap::Args;
use shellprint::pattern::{self, ColourMap, PatternSpec, SurfacePattern, output};
use shellprint::shell::spec::ShellSpec;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Args)]
pub struct PatternArgs {
    /// A spec file with a `[pattern]` table (or the table's contents alone).
    #[arg(conflicts_with = "preset", required_unless_present_any = ["preset", "shell"])]
    spec: Option<PathBuf>,
    /// A pattern preset (see `shellprint presets`).
    #[arg(long)]
    preset: Option<String>,
    /// Output PNG.
    #[arg(short, long)]
    output: PathBuf,
    /// Also write the pigment (activator) field: one row per time step,
    /// tab-separated.
    #[arg(long)]
    raw: Option<PathBuf>,
    /// Override the spec's random seed.
    #[arg(long)]
    seed: Option<u64>,
    /// Lay the pattern on a shell (a shell preset or spec file): rows follow
    /// its growth by arc length, cells its aperture perimeter, so the PNG
    /// shows the aperture widening and stripes being inserted.
    #[arg(long)]
    shell: Option<String>,
}

pub fn run(args: PatternArgs) -> anyhow::Result<ExitCode> {
    let shell_spec = match &args.shell {
        Some(shell) if Path::new(shell).is_file() => Some(ShellSpec::load(Path::new(shell))?),
        Some(shell) => Some(shellprint::shell::presets::shell_preset(shell)?),
        None => None,
    };
    let mut spec = match (&args.preset, &args.spec) {
        (Some(name), _) => pattern::preset(name)?,
        (None, Some(path)) => {
            let text = std::fs::read_to_string(path)
                .map_err(|e| shellprint::Error::io(path.clone(), e))?;
            let mut spec = PatternSpec::from_toml_str(&text, &path.display().to_string())?;
            // An image named in a spec file is found beside that file.
            if let pattern::Model::Image(m) = &mut spec.model
                && let Some(dir) = path.parent().filter(|_| Path::new(&m.path).is_relative())
            {
                m.path = dir.join(&m.path).display().to_string();
            }
            spec
        }
        // `--shell` alone: the shell's own `[pattern]`.
        (None, None) => match shell_spec.as_ref().and_then(|s| s.pattern.clone()) {
            Some(p) => p,
            None => anyhow::bail!(shellprint::Error::spec(
                "--shell",
                "this shell names no [pattern]; give --preset NAME or a pattern spec"
            )),
        },
    };
    if let Some(seed) = args.seed {
        spec.seed = seed;
    }
    let (field, map) = match &shell_spec {
        None => {
            let field = pattern::simulate(&spec)?;
            let map = ColourMap::new(&spec.colour, &field)?;
            (field, map)
        }
        Some(shell_spec) => {
            let surfaces = shell_spec.surfaces()?;
            let sp = SurfacePattern::new(&spec, surfaces.base.as_ref())?;
            (sp.field().clone(), sp.colour_map().clone())
        }
    };
    output::write_png(&args.output, &field, &map, spec.pixel_size)?;
    if let Some(raw) = &args.raw {
        output::write_tsv(raw, &field)?;
    }
    eprintln!(
        "pattern: {} cells × {} rows ({} model) → {}",
        field.max_cells(),
        field.rows(),
        spec.model.kind(),
        args.output.display()
    );
    Ok(ExitCode::SUCCESS)
}
