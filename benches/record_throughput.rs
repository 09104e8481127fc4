//! Recording throughput of `vbi run`, whole process: every channel of every
//! step written to MCAP, timed from spawning the release binary to its exit.
//!
//!     cargo bench --bench record_throughput [-- REPS [CONFIG [--set K=V]…]]
//!
//! Default: Example 1 (`configs/example1-case1.toml`) at
//! `--set solver.dt=2e-6` (89 753 steps), 9 repetitions. Prints the best and
//! the median wall time and steps/s (the machine is shared: the best run is
//! the one least disturbed), and checks that every repetition wrote the
//! same bytes (the recording is deterministic whatever the thread timing).

mod common;

use std::path::PathBuf;
use std::process::Command;
use std::time::Instant;

fn main() -> anyhow::Result<()> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let mut args = common::args();
    let reps = match args.first().and_then(|a| a.parse::<usize>().ok()) {
        Some(n) => {
            args.remove(0);
            n.max(1)
        }
        None => 9,
    };
    if args.is_empty() {
        args = vec![
            root.join("configs/example1-case1.toml")
                .display()
                .to_string(),
            "--set".into(),
            "solver.dt=2e-6".into(),
        ];
    }
    // The steps of the run, from the same config resolution as `vbi run`.
    let overrides: Vec<String> = args
        .windows(2)
        .filter(|w| w[0] == "--set")
        .map(|w| w[1].clone())
        .collect();
    let loaded = vbi::config::load(&PathBuf::from(&args[0]), &overrides)?;
    let scenario = vbi::config::build_scenario(&loaded)?;
    let steps = scenario.steps + 1;

    // Cargo builds the release `vbi` binary for a benchmark and names it here.
    let vbi_bin = PathBuf::from(env!("CARGO_BIN_EXE_vbi"));
    let dir = std::env::temp_dir().join(format!("vbi-record-throughput-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    let mut walls = Vec::with_capacity(reps);
    let mut first: Option<Vec<u8>> = None;
    let mut identical = true;
    for i in 0..reps {
        let out = dir.join(format!("run{i}.mcap"));
        let started = Instant::now();
        let status = Command::new(&vbi_bin)
            .arg("run")
            .args(&args)
            .arg("-q")
            .arg("-o")
            .arg(&out)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .status()?;
        walls.push(started.elapsed().as_secs_f64());
        anyhow::ensure!(status.success(), "vbi run failed: {status}");
        let bytes = std::fs::read(&out)?;
        match &first {
            None => first = Some(bytes),
            Some(f) => identical &= *f == bytes,
        }
        std::fs::remove_file(&out)?;
    }
    let _ = std::fs::remove_dir(&dir);
    walls.sort_by(f64::total_cmp);
    let (best, median) = (walls[0], walls[walls.len() / 2]);
    println!(
        "{} {}: {} steps, {} runs, {:.1} kB",
        vbi_bin.display(),
        args.join(" "),
        steps,
        reps,
        first.as_ref().map_or(0, |f| f.len()) as f64 / 1e3
    );
    println!(
        "best   {:.3} s  {:>9.0} steps/s\nmedian {:.3} s  {:>9.0} steps/s\nall runs byte-identical: {}",
        best,
        steps as f64 / best,
        median,
        steps as f64 / median,
        identical
    );
    Ok(())
}
