//! `mre-sim`: the command line of the toolkit (see `mre-sim --help`).

use clap::Parser;

/// Exit status of a process ended by SIGPIPE in a shell (128 + 13), used, quietly, when the
/// reader of stdout went away (`mre-sim run | head -1`).
const EXIT_BROKEN_PIPE: u8 = 141;

fn main() -> std::process::ExitCode {
    let cli = mre_sim::cli::Cli::parse();
    match mre_sim::cli::dispatch(cli) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) if mre_sim::cli::is_broken_pipe(&e) => {
            std::process::ExitCode::from(EXIT_BROKEN_PIPE)
        }
        Err(e) => {
            // A full or closed stderr must not turn the error into a panic (exit 101).
            use std::io::Write as _;
            let _ = writeln!(std::io::stderr(), "error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
