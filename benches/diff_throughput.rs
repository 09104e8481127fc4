//! Throughput and memory of `vbi::replay::diff` on two large recordings.
//!
//!     cargo bench --bench diff_throughput
//!
//! Records the moving-force case twice at about 1,000,000 messages each
//! (four channels every step; dt = 8 µs and 7.99 µs, so the grids differ and
//! the finer run is really interpolated), then diffs them in a child process
//! that reports its wall time and peak resident memory (VmHWM from
//! /proc/self/status), so the recording phase does not count. Targets: under
//! 10 s and under 500 MB. The recordings go to the system temp directory and
//! are removed afterwards.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;
use vbi::replay::{diff, DiffOptions};

/// Peak resident set size of this process [kB] (Linux), if known.
fn peak_rss_kb() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

fn child(a: &Path, b: &Path) -> anyhow::Result<()> {
    let started = Instant::now();
    let report = diff(a, b, &DiffOptions::default())?;
    let elapsed = started.elapsed().as_secs_f64();
    let messages: [u64; 2] = report.topics.iter().fold([0, 0], |acc, t| {
        [acc[0] + t.messages[0], acc[1] + t.messages[1]]
    });
    let compared: u64 = report.topics.iter().map(|t| t.compared).sum();
    let w = report.field("/bridge/midspan", "displacement");
    println!(
        "diff: {} + {} messages, {} aligned samples over {} fields in {elapsed:.2} s ({:.2} M messages/s); peak RSS {} MB",
        messages[0],
        messages[1],
        compared,
        report.fields.len(),
        (messages[0] + messages[1]) as f64 / elapsed / 1e6,
        peak_rss_kb().map_or_else(|| "?".to_owned(), |kb| format!("{:.1}", kb as f64 / 1024.0))
    );
    if let Some(w) = w {
        println!(
            "midspan displacement: max |a-b| = {:.3e} m at {:.4} s, rel L2 {:.3e}",
            w.figures.max_abs_diff,
            w.figures.max_at.unwrap_or(f64::NAN),
            w.figures.rel_l2
        );
    }
    Ok(())
}

fn main() -> anyhow::Result<()> {
    let args = common::args();
    if let [flag, a, b] = args.as_slice() {
        if flag == "--child" {
            return child(Path::new(a), Path::new(b));
        }
    }
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let dir = std::env::temp_dir().join(format!("vbi-diff-throughput-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    let mut paths = Vec::new();
    for (name, dt) in [("a", "8e-6"), ("b", "7.99e-6")] {
        let overrides = vec![
            format!("solver.dt={dt}"),
            "solver.record_every=1".to_owned(),
        ];
        let loaded = vbi::config::load(&root.join("configs/moving-force.toml"), &overrides)?;
        let scenario = vbi::config::build_scenario(&loaded)?;
        let output = dir.join(format!("{name}.mcap"));
        let started = Instant::now();
        let opts = vbi::run::RunOptions::new(&output).scene_rate(0.0);
        vbi::run::execute(&scenario, &loaded, &opts)?;
        println!(
            "recorded {}: dt = {dt} s, {} steps, {:.1} MB in {:.2} s",
            output.display(),
            scenario.steps,
            std::fs::metadata(&output)?.len() as f64 / 1e6,
            started.elapsed().as_secs_f64()
        );
        paths.push(output);
    }
    let status = Command::new(std::env::current_exe()?)
        .arg("--child")
        .args(&paths)
        .status()?;
    std::fs::remove_dir_all(&dir)?;
    anyhow::ensure!(status.success(), "the diff child failed: {status}");
    Ok(())
}
