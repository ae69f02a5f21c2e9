//! `mre-sim`: the command line of the toolkit (see `mre-sim --help`).

use clap::Parser;

fn main() -> std::process::ExitCode {
    let cli = mre_sim::cli::Cli::parse();
    match mre_sim::cli::dispatch(cli) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
