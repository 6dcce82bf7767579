//! The `shellprint` command: a thin layer that turns arguments into the
//! library's option structs, prints errors once, and maps them to exit codes
//! (0 success, 1 printability failure, 2 bad input).

use clap::{Parser, Subcommand};
use std::process::ExitCode;

mod check;
mod generate;
mod pattern;
mod presets;
mod send;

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
    /// Simulate a pigmentation pattern and write it as a PNG.
    Pattern(pattern::PatternArgs),
}

/// Exit codes, as documented in the README.
pub mod exit {
    pub const PRINTABILITY: u8 = 1;
    pub const BAD_INPUT: u8 = 2;
}

fn main() -> ExitCode {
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
        Command::Pattern(args) => pattern::run(args),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(exit_code_for(&e))
        }
    }
}

/// Bad input (a library `Error` that is the user's, or an I/O error) → 2.
fn exit_code_for(e: &anyhow::Error) -> u8 {
    match e.downcast_ref::<shellprint::Error>() {
        Some(err) if !err.is_user_input() => exit::PRINTABILITY,
        _ => exit::BAD_INPUT,
    }
}
