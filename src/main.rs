//! `vbi`: parse the command line, dispatch to one subcommand, map the outcome
//! to an exit code (0 ok, 1 recordings differ, 2 bad input or failure).

mod cli;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let cli = cli::Cli::parse();
    match cli::dispatch(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}
