//! The `shellprint` command: a thin layer that turns arguments into the
//! library's option structs, prints errors once, and maps them to exit codes
//! (see [`exit`]).

use clap::{Parser, Subcommand};
use std::process::ExitCode;

mod check;
mod colour_args;
mod fuse;
mod generate;
mod out;
mod pattern;
mod presets;
mod preview;
mod print;
mod send;
mod slice;

#[derive(Parser)]
#[command(
    name = "shellprint",
    version,
    about = "Seashell mathematics to printed objects"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Generate a watertight solid shell from a preset or a TOML spec.
    Generate(generate::GenerateArgs),
    /// List the shell presets (and other named profiles).
    Presets,
    /// Stream a G-code file to a Marlin printer over serial (or `--port mock`).
    Send(Box<send::SendArgs>),
    /// List serial ports.
    Ports,
    /// Check printability against a printer profile (exit 0 pass, 1 fail, 2 bad input).
    Check(check::CheckArgs),
    /// Unite the overlapping closed parts of an STL/3MF file into one solid.
    Fuse(fuse::FuseArgs),
    /// Simulate a pigmentation pattern and write it as a PNG.
    Pattern(pattern::PatternArgs),
    /// Draw a shell (with its pattern) or a mesh file as a PNG.
    Preview(Box<preview::PreviewArgs>),
    /// Slice a shell (preset or spec) or an STL/3MF file into Marlin G-code.
    Slice(Box<slice::SliceArgs>),
    /// Generate, check, slice and send a shell to a printer (or `--port mock`).
    Print(Box<print::PrintArgs>),
}

/// Exit codes, as documented in the README.
pub mod exit {
    /// The shell fails the printability check, or the print job failed.
    pub const FAILURE: u8 = 1;
    /// Bad input: a field, a file, a line, an argument.
    pub const BAD_INPUT: u8 = 2;
    /// The disk or the device failed (disk full, file-size limit, serial
    /// port gone).
    pub const RUNTIME: u8 = 3;
}

// Large meshes are built and dropped many times over (each union of the
// fusion, each check): mimalloc reuses their pages where the system
// allocator returns them and faults them in again.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() -> ExitCode {
    out::ignore_file_size_signal();
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let _ = e.print();
            return if e.use_stderr() {
                ExitCode::from(exit::BAD_INPUT)
            } else {
                ExitCode::SUCCESS
            };
        }
    };
    let result: anyhow::Result<ExitCode> = match cli.command {
        Command::Generate(args) => generate::run(&args),
        Command::Presets => presets::run(),
        Command::Send(args) => send::run(*args),
        Command::Ports => send::ports(),
        Command::Check(args) => check::run(&args),
        Command::Fuse(args) => fuse::run(&args),
        Command::Pattern(args) => pattern::run(args),
        Command::Preview(args) => preview::run(&args),
        Command::Slice(args) => slice::run(&args),
        Command::Print(args) => print::run(*args),
    };
    match result {
        Ok(code) => code,
        // The reader went away (`shellprint presets | head -1`): a quiet end.
        Err(e) if out::is_broken_pipe(&e) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(exit_code_for(&e))
        }
    }
}

/// The exit code of an error, from the first library error in its chain.
fn exit_code_for(e: &anyhow::Error) -> u8 {
    use shellprint::ErrorClass;
    let class = e
        .chain()
        .find_map(|c| c.downcast_ref::<shellprint::Error>())
        .map(shellprint::Error::class);
    match class {
        Some(ErrorClass::Printability) => exit::FAILURE,
        Some(ErrorClass::Runtime) => exit::RUNTIME,
        Some(ErrorClass::BadInput) => exit::BAD_INPUT,
        // Errors of the binary itself are about its arguments or inputs.
        None => exit::BAD_INPUT,
    }
}
