//! `shellprint slice`: a shell (preset or spec) or an STL/3MF file →
//! printability check → layers → Marlin G-code.

use crate::generate::ShellArgs;
use crate::outln;
use anyhow::{Result, bail};
use clap::Args;
use shellprint::check::{self, CheckOptions, Orient};
use shellprint::mesh::Mesh;
use shellprint::printer::{InfillPattern, Profile, SupportPolicy};
use shellprint::slice::{self, Overrides, SliceOptions, Sliced};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

#[derive(Args, Debug, Clone)]
pub struct SliceSettingsArgs {
    /// Printer profile: a built-in FDM profile (fdm-pla-0.4) or a path to a .toml.
    #[arg(long, default_value = "fdm-pla-0.4")]
    pub profile: String,
    /// Build orientation: `as-is` (+Z up), `auto` (the check's choice: least
    /// overhang, then lowest), or an up direction `x,y,z`.
    #[arg(long, default_value = "as-is")]
    pub orient: String,
    /// Slice even when the printability check fails.
    #[arg(long)]
    pub force: bool,
    /// Layer height, mm (overrides the profile; at most the nozzle diameter).
    #[arg(long, value_name = "MM")]
    pub layer_height_mm: Option<f64>,
    /// Perimeters (overrides the profile).
    #[arg(long, value_name = "N")]
    pub perimeters: Option<u32>,
    /// Sparse infill density 0..=1 (overrides the profile).
    #[arg(long, value_name = "FRACTION")]
    pub infill: Option<f64>,
    /// Sparse infill pattern: rectilinear or gyroid.
    #[arg(long, value_name = "PATTERN")]
    pub infill_pattern: Option<String>,
    /// Overhangs: auto (build supports), refuse (stop with the overhang report), off.
    #[arg(long, value_name = "POLICY")]
    pub supports: Option<String>,
    /// Also draw a few layers' toolpaths to this PNG.
    #[arg(long, value_name = "FILE.png")]
    pub preview: Option<PathBuf>,
    /// Print the time of each stage on stderr.
    #[arg(long)]
    pub timings: bool,
}

#[derive(Args, Debug)]
#[command(group(clap::ArgGroup::new("input").required(true).args(["spec", "preset"])))]
pub struct SliceArgs {
    /// The positional argument is a shell spec (.toml) or a mesh to slice
    /// (.stl or .3mf); or use --preset.
    #[command(flatten)]
    pub shell: ShellArgs,
    #[command(flatten)]
    pub settings: SliceSettingsArgs,
    /// Output G-code file.
    #[arg(short, long, value_name = "OUT.gcode")]
    pub output: PathBuf,
    /// Replace the output (and preview) file if it exists.
    #[arg(long)]
    pub overwrite: bool,
}

fn bad(field: &str, message: impl Into<String>) -> shellprint::Error {
    shellprint::Error::spec(field, message)
}

impl SliceSettingsArgs {
    pub fn overrides(&self) -> Result<Overrides> {
        let pattern = match self.infill_pattern.as_deref() {
            None => None,
            Some("rectilinear") => Some(InfillPattern::Rectilinear),
            Some("gyroid") => Some(InfillPattern::Gyroid),
            Some(p) => bail!(bad(
                "--infill-pattern",
                format!("`{p}` is not rectilinear or gyroid")
            )),
        };
        let supports = match self.supports.as_deref() {
            None => None,
            Some("auto") => Some(SupportPolicy::Auto),
            Some("refuse") => Some(SupportPolicy::Refuse),
            Some("off") => Some(SupportPolicy::Off),
            Some(p) => bail!(bad(
                "--supports",
                format!("`{p}` is not auto, refuse or off")
            )),
        };
        Ok(Overrides {
            layer_height_mm: self.layer_height_mm,
            perimeters: self.perimeters,
            infill_fraction: self.infill,
            infill_pattern: pattern,
            supports,
        })
    }
}

/// A file the command will write: refused if it exists (without
/// `--overwrite`) or has the wrong extension.
pub fn output_path(path: &Path, exts: &[&str], flag: &str, overwrite: bool) -> Result<()> {
    let ok = path
        .extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| exts.iter().any(|x| e.eq_ignore_ascii_case(x)));
    if !ok {
        bail!(bad(
            flag,
            format!("{}: expected a .{} file", path.display(), exts[0])
        ));
    }
    if path.exists() && !overwrite {
        bail!(bad(
            flag,
            format!("{} exists; pass --overwrite to replace it", path.display())
        ));
    }
    Ok(())
}

/// Whether the positional input is a mesh file rather than a spec.
pub fn mesh_file(shell: &ShellArgs) -> Option<&Path> {
    let p = shell.spec.as_deref()?;
    let ext = p.extension()?.to_str()?.to_ascii_lowercase();
    matches!(ext.as_str(), "stl" | "3mf").then_some(p)
}

/// The mesh to slice, a label for it, and the solid when it was generated
/// (the mesh `generate` would write for the same arguments).
pub fn input_mesh(shell: &ShellArgs, profile: &Profile) -> Result<(Input, String)> {
    if let Some(f) = mesh_file(shell) {
        let mesh = shellprint::mesh::io::read::load_mesh(f)?;
        return Ok((Input::Mesh(mesh), f.display().to_string()));
    }
    // The body's default tessellation (the spec's chord tolerance, coarsened
    // as needed to stay within the triangle budget), made for the profile,
    // as `generate --profile` writes it.
    let (spec, notes) = shell.spec_for(profile)?;
    let what = match (&shell.preset, &shell.spec) {
        (Some(p), _) => format!("preset {p}"),
        (None, Some(p)) => p.display().to_string(),
        _ => "shell".into(),
    };
    let label = shellprint::prepare::label(&spec, &what);
    let solid = shellprint::prepare::build(&spec)?;
    for note in shellprint::prepare::build_notes(&notes, &spec, &solid) {
        outln!("{note}");
    }
    Ok((Input::Shell(Box::new(solid)), label))
}

/// What is sliced: a mesh file, or a shell generated here (its mesh and
/// the analytic body the contours are put on), each held once.
pub enum Input {
    Mesh(Mesh),
    Shell(Box<shellprint::mesh::build::Solid>),
}

/// The check before slicing; `Ok(None)` when it fails and `--force` is not
/// given (the report has been printed), else the up direction to print with.
/// With `mend`, a generated shell's thin tips are mended first, as
/// `generate` mends them (`prepare::mend_thin_tips`).
pub fn check_first(
    input: &mut Input,
    label: &str,
    profile: &Profile,
    s: &SliceSettingsArgs,
    mend: bool,
) -> Result<Option<glam::DVec3>> {
    let orient: Orient = crate::check::parse_orient(&s.orient)?;
    let opts = CheckOptions {
        input: label.to_string(),
        orient,
    };
    let report = match input {
        Input::Shell(solid) => {
            let report = check::check_solid(solid, profile, &opts)?;
            let mended = if mend {
                shellprint::prepare::mend_thin_tips(solid, &report, profile, &opts)?
            } else {
                None
            };
            match mended {
                Some(m) => {
                    outln!("{}", m.note);
                    **solid = m.solid;
                    m.report
                }
                None => report,
            }
        }
        Input::Mesh(mesh) => check::check_mesh(mesh, None, profile, &opts)?,
    };
    if !report.pass {
        crate::out!("{}", report.summary());
        if !s.force {
            outln!(
                "not sliced: the part fails the {} check; --force slices it anyway",
                profile.name
            );
            return Ok(None);
        }
        outln!(
            "--force: slicing although the part fails the {} check",
            profile.name
        );
    }
    Ok(Some(report.detail.up))
}

/// Slices with progress on a terminal (nothing extra when piped): a
/// generated solid from its exact surface, any other mesh as it is.
pub fn run_slice(input: &Input, opts: &SliceOptions) -> Result<Sliced> {
    let bar = if std::io::stderr().is_terminal() {
        let b = indicatif::ProgressBar::new(0);
        if let Ok(style) =
            indicatif::ProgressStyle::with_template("{msg:10} {bar:30} {pos}/{len} layers")
        {
            b.set_style(style);
        }
        b
    } else {
        indicatif::ProgressBar::hidden()
    };
    let progress = |stage: &str, done: usize, total: usize| {
        bar.set_length(total as u64);
        bar.set_position(done as u64);
        bar.set_message(stage.to_string());
    };
    let job = match input {
        Input::Shell(solid) => slice::slice_solid(solid, opts, &progress),
        Input::Mesh(mesh) => slice::slice_mesh(mesh, opts, &progress),
    };
    bar.finish_and_clear();
    Ok(job?)
}

/// Writes the preview PNG of a job.
pub fn write_preview(job: &Sliced, path: &Path) -> Result<()> {
    let chosen = slice::preview::chosen_layers(job.layers.len());
    let (mut lo, mut hi) = ([f64::MAX; 2], [f64::MIN; 2]);
    for l in &job.layers {
        for p in l.extrusions.iter().flat_map(|x| x.points.iter()) {
            let q = slice::poly::xy_mm(*p);
            lo = [lo[0].min(q[0]), lo[1].min(q[1])];
            hi = [hi[0].max(q[0]), hi[1].max(q[1])];
        }
    }
    let img = slice::preview::draw(&job.layers, &chosen, (lo, hi));
    shellprint::atomic::write_atomic(path, |w| shellprint::render::png::encode(w, &img))?;
    outln!(
        "preview: {} (layers {}; red outer wall, orange inner walls, purple skin, green infill, blue support, grey skirt and travel)",
        path.display(),
        chosen
            .iter()
            .map(|c| c.to_string())
            .collect::<Vec<_>>()
            .join(", ")
    );
    Ok(())
}

/// The stages' times on stderr: `before` (shell, check) and `after`
/// (writing) around the slicer's own.
pub fn print_timings(before: &[(&str, f64)], job: &Sliced, after: &[(&str, f64)]) {
    let t: Vec<String> = before
        .iter()
        .chain(&job.report.stage_s)
        .chain(after)
        .map(|(n, s)| format!("{n} {s:.3} s"))
        .collect();
    eprintln!("timings: {}", t.join(", "));
}

pub fn run(args: &SliceArgs) -> Result<ExitCode> {
    let profile = shellprint::printer::load(&args.settings.profile)?;
    let overrides = args.settings.overrides()?;
    // Refuse what cannot slice before any work: a non-FDM profile, bad settings.
    SliceOptions::new(&profile, &overrides, "")?;
    output_path(
        &args.output,
        &["gcode", "gco", "g"],
        "--output",
        args.overwrite,
    )?;
    if let Some(p) = &args.settings.preview {
        output_path(p, &["png"], "--preview", args.overwrite)?;
    }
    if args.shell.spec.as_deref() == Some(args.output.as_path()) {
        bail!(bad("--output", "would overwrite the input"));
    }
    let clock = std::time::Instant::now();
    let (mut input, label) = input_mesh(&args.shell, &profile)?;
    let shell_s = clock.elapsed().as_secs_f64();
    let Some(up) = check_first(
        &mut input,
        &label,
        &profile,
        &args.settings,
        args.shell.blunts_tips(),
    )?
    else {
        return Ok(ExitCode::from(crate::exit::FAILURE));
    };
    let check_s = clock.elapsed().as_secs_f64() - shell_s;
    let opts = SliceOptions::new(&profile, &overrides, label)?.with_up(up);
    let job = run_slice(&input, &opts)?;
    drop(input);
    let write_clock = std::time::Instant::now();
    slice::write_gcode(&job, &args.output)?;
    if args.settings.timings {
        let before = [("shell", shell_s), ("check", check_s)];
        print_timings(
            &before,
            &job,
            &[("write", write_clock.elapsed().as_secs_f64())],
        );
    }
    crate::out!("{}", job.report.summary(&job.stats));
    outln!(
        "G-code: {} ({} commands)",
        args.output.display(),
        job.commands.len()
    );
    if let Some(p) = &args.settings.preview {
        write_preview(&job, p)?;
    }
    Ok(ExitCode::SUCCESS)
}
