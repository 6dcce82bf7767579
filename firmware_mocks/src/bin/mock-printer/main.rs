//! `mock-printer`: a mock Marlin printer on a pseudo-terminal. Prints the
//! path to open (e.g. `/dev/pts/7`) and runs until killed. Unix only: the
//! firmware itself is portable, the pseudo-terminal link is not.

#[cfg(unix)]
mod cli;

#[cfg(unix)]
fn main() -> std::process::ExitCode {
    cli::main()
}

#[cfg(not(unix))]
fn main() -> std::process::ExitCode {
    eprintln!("mock-printer: needs pseudo-terminals, which this system does not have");
    std::process::ExitCode::from(2)
}
