//! `vbi replay A.mcap [B.mcap …] [--name NAME]… (--rerun TARGET | --mcap OUT.mcap)
//! [--align time|position]`.
//!
//! A thin layer over [`vbi::replay::relog`] (MCAP output) and
//! `vbi::viewer::rerun::replay` (Rerun output, feature `rerun`).

use super::AlignArg;
use clap::Args;
use std::path::PathBuf;
use std::process::ExitCode;
use vbi::replay::relog::{replay_to_mcap_until, run_inputs};
use vbi::replay::DiffOptions;
use vbi::viewer::RerunTarget;

#[derive(Debug, Args)]
#[command(group = clap::ArgGroup::new("output").required(true).args(["rerun", "mcap"]))]
pub struct ReplayArgs {
    /// Recordings to replay (with two, their differences are added under /diff).
    #[arg(required = true, value_name = "RECORDING.mcap")]
    inputs: Vec<PathBuf>,
    /// Name of each run under /runs/ (default: the file stems); one per recording, in order.
    #[arg(long = "name", value_name = "NAME")]
    names: Vec<String>,
    /// Replay into Rerun: save:PATH.rrd, spawn, or connect[=URL] (needs `--features rerun`).
    #[arg(long, value_name = "TARGET")]
    rerun: Option<RerunTarget>,
    /// Replay into one MCAP file (opens in Foxglove).
    #[arg(long, value_name = "OUT.mcap")]
    mcap: Option<PathBuf>,
    /// How the differences of two runs are aligned (as `vbi diff --align`).
    #[arg(long, value_enum, default_value_t = AlignArg::Time)]
    align: AlignArg,
}

pub fn run(args: ReplayArgs) -> anyhow::Result<ExitCode> {
    let ReplayArgs {
        inputs,
        names,
        rerun,
        mcap,
        align,
    } = args;
    if let (Some(target), false) = (&rerun, vbi::viewer::RERUN_ENABLED) {
        // Refused before anything is read or written.
        anyhow::bail!(
            "--rerun {target}: this vbi was built without Rerun support; \
             rebuild with `cargo build --release --features rerun` (or use --mcap OUT.mcap)"
        );
    }
    let inputs = run_inputs(&inputs, &names)?;
    let options = DiffOptions {
        align: align.into(),
        ..DiffOptions::default()
    };
    if let Some(out) = &mcap {
        // SIGINT, SIGTERM and SIGHUP close a valid, INTERRUPTED output.
        let interrupt = super::run::interrupt_on_signals();
        let summary = replay_to_mcap_until(&inputs, &options, out, &interrupt)?;
        for (name, n) in &summary.messages {
            eprintln!("/runs/{name}: {n} messages");
        }
        for (topic, n) in &summary.diff_topics {
            eprintln!("{topic}: {n} aligned samples");
        }
        if let Some(time) = summary.interrupted {
            anyhow::bail!(
                "replay interrupted at t = {time:.6} s; the part replayed is in {} \
                 (its /run/summary says INTERRUPTED)",
                out.display()
            );
        }
        eprintln!("replay written to {}", out.display());
    }
    if let Some(target) = &rerun {
        replay_rerun(&inputs, &options, target)?;
    }
    Ok(ExitCode::SUCCESS)
}

#[cfg(feature = "rerun")]
fn replay_rerun(
    inputs: &[vbi::replay::relog::RunInput],
    options: &DiffOptions,
    target: &RerunTarget,
) -> anyhow::Result<()> {
    let s = vbi::viewer::rerun::replay::replay_to_rerun(inputs, options, target)?;
    for (name, n) in &s.series {
        eprintln!(
            "runs/{name}: {n} series, {} scene frames",
            s.scene_frames.get(name).copied().unwrap_or(0)
        );
    }
    if s.diff_series > 0 {
        eprintln!("diff: {} series", s.diff_series);
    }
    eprintln!("replayed to Rerun ({target})");
    Ok(())
}

#[cfg(not(feature = "rerun"))]
fn replay_rerun(
    _inputs: &[vbi::replay::relog::RunInput],
    _options: &DiffOptions,
    target: &RerunTarget,
) -> anyhow::Result<()> {
    // Refused in `run` before any input is read.
    anyhow::bail!("--rerun {target}: this vbi was built without Rerun support")
}
