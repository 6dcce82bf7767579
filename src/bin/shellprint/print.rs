//! `shellprint print`: generate → check → slice → send, in one command.
//! The G-code goes to `--gcode FILE` (kept) or a temporary file (removed
//! afterwards); sending is `shellprint send` itself, with its progress,
//! pause, cancel and resume.

use crate::generate::ShellArgs;
use crate::outln;
use crate::send::SendArgs;
use crate::slice::{
    SliceSettingsArgs, check_first, input_mesh, output_path, print_timings, run_slice,
    write_preview,
};
use anyhow::Result;
use clap::Args;
use shellprint::slice::{self, SliceOptions};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Args, Debug)]
#[command(group(clap::ArgGroup::new("input").required(true).args(["spec", "preset"])))]
pub struct PrintArgs {
    #[command(flatten)]
    pub shell: ShellArgs,
    #[command(flatten)]
    pub settings: SliceSettingsArgs,
    /// Serial port (e.g. /dev/ttyUSB0), or `mock` for the built-in mock printer.
    #[arg(long)]
    pub port: String,
    /// Keep the G-code in this file (default: a temporary file, removed after sending).
    #[arg(long, value_name = "OUT.gcode")]
    pub gcode: Option<PathBuf>,
    /// Replace the --gcode or --preview file if it exists.
    #[arg(long)]
    pub overwrite: bool,
    /// Baud rate (default: the profile's `machine.baud`).
    #[arg(long)]
    pub baud: Option<u32>,
    /// Divide every watchdog timeout by this (for a mock running faster than real time).
    #[arg(long, default_value_t = 1.0)]
    pub timeout_scale: f64,
    /// Mock printer: simulated seconds per real second.
    #[arg(long, default_value_t = 1.0)]
    pub mock_time_scale: f64,
    /// Mock printer: answer with ADVANCED_OK.
    #[arg(long)]
    pub mock_advanced_ok: bool,
    /// Progress as plain lines even on a terminal.
    #[arg(long)]
    pub plain: bool,
}

pub fn run(args: PrintArgs) -> Result<ExitCode> {
    let profile = shellprint::printer::load(&args.settings.profile)?;
    let overrides = args.settings.overrides()?;
    SliceOptions::new(&profile, &overrides, "")?;
    if let Some(g) = &args.gcode {
        output_path(g, &["gcode", "gco", "g"], "--gcode", args.overwrite)?;
    }
    if let Some(p) = &args.settings.preview {
        output_path(p, &["png"], "--preview", args.overwrite)?;
    }
    let (mut input, label) = input_mesh(&args.shell, &profile)?;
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
    let opts = SliceOptions::new(&profile, &overrides, label)?.with_up(up);
    let job = run_slice(&input, &opts)?;
    drop(input);
    if args.settings.timings {
        print_timings(&[], &job, &[]);
    }
    crate::out!("{}", job.report.summary(&job.stats));
    if let Some(p) = &args.settings.preview {
        write_preview(&job, p)?;
    }
    // The file the sender reads: the user's, or a temporary one.
    let tmp = tempfile::Builder::new()
        .prefix("shellprint-")
        .suffix(".gcode")
        .tempdir()
        .map_err(|e| shellprint::Error::write(std::env::temp_dir(), e))?;
    let file = match &args.gcode {
        Some(g) => g.clone(),
        None => tmp.path().join("job.gcode"),
    };
    slice::write_gcode(&job, &file)?;
    outln!(
        "G-code: {} ({} commands); sending to {}",
        file.display(),
        job.commands.len(),
        args.port
    );
    drop(job);
    let send = SendArgs {
        file,
        port: args.port,
        baud: args.baud,
        profile: Some(PathBuf::from(&args.settings.profile)),
        max_hotend_c: None,
        max_bed_c: None,
        bed_x_mm: None,
        bed_y_mm: None,
        bed_z_mm: None,
        resume_from_line: None,
        resume_layer: None,
        no_advanced_ok: false,
        rx_buffer: 128,
        timeout_scale: args.timeout_scale,
        check_only: false,
        plain: args.plain,
        mock_time_scale: args.mock_time_scale,
        mock_advanced_ok: args.mock_advanced_ok,
        mock_emulate_baud: false,
        mock_dtr_reset: false,
    };
    let code = crate::send::run(send);
    drop(tmp);
    code
}
