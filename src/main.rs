//! `vbi`: parse the command line, dispatch to one subcommand, map the outcome
//! to an exit code (0 ok, 1 recordings differ, 2 bad input or failure).

mod cli;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    quiet_broken_pipe();
    let cli = cli::Cli::parse();
    match cli::dispatch(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {}", message(&e));
            ExitCode::from(2)
        }
    }
}

/// The error and its causes on one line, each cause once: a cause whose text
/// its parent already quotes (an OS error inside "cannot read FILE: …") is
/// not repeated.
fn message(e: &anyhow::Error) -> String {
    let mut out = String::new();
    for cause in e.chain() {
        let text = cause.to_string();
        if out.contains(&text) {
            continue;
        }
        if !out.is_empty() {
            out.push_str(": ");
        }
        out.push_str(&text);
    }
    out
}

/// Restores the default action of SIGPIPE, which the Rust runtime ignores:
/// a reader that closes the pipe early (`vbi diff A B | head`) then ends
/// vbi quietly, as it ends `grep` or `cat`, instead of making the next
/// `println!` panic. Output files are not pipes, so recordings are not
/// affected.
fn quiet_broken_pipe() {
    #[cfg(unix)]
    // SAFETY: setting a signal's disposition to SIG_DFL installs no handler
    // and is async-signal-safe; nothing in vbi relies on SIGPIPE being ignored.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}
