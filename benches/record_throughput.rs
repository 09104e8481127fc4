//! Recording throughput of `vbi run`, whole process: every channel of every
//! step written to MCAP, timed from spawning the release binary to its exit.
//!
//!     cargo bench --bench record_throughput [-- REPS [CONFIG [--set K=V]…]]
//!
//! Default: Example 1 (`configs/example1-case1.toml`) at
//! `--set solver.dt=2e-6` (89 753 steps), 9 repetitions of each chunk codec
//! (`--compression zstd`, `lz4`, `none`; the codecs take turns, so a
//! disturbance of the shared machine hits all three alike). Prints, per
//! codec, the file size and the best and median wall time and steps/s (the
//! best run is the one least disturbed), and checks that every repetition
//! wrote the same bytes (the recording is deterministic whatever the thread
//! timing). The output file is removed between runs, outside the timing.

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
    let codecs = vbi::config::schema::ChunkCompression::ALL;
    let mut walls = vec![Vec::with_capacity(reps); codecs.len()];
    let mut first: Vec<Option<Vec<u8>>> = vec![None; codecs.len()];
    let mut identical = vec![true; codecs.len()];
    for i in 0..reps {
        for (c, codec) in codecs.iter().enumerate() {
            let out = dir.join(format!("run{i}-{}.mcap", codec.name()));
            let started = Instant::now();
            let status = Command::new(&vbi_bin)
                .arg("run")
                .args(&args)
                .args(["--compression", codec.name(), "-q", "-o"])
                .arg(&out)
                .stdout(std::process::Stdio::null())
                .stderr(std::process::Stdio::null())
                .status()?;
            walls[c].push(started.elapsed().as_secs_f64());
            anyhow::ensure!(status.success(), "vbi run failed: {status}");
            let bytes = std::fs::read(&out)?;
            match &first[c] {
                None => first[c] = Some(bytes),
                Some(f) => identical[c] &= *f == bytes,
            }
            std::fs::remove_file(&out)?;
        }
    }
    let _ = std::fs::remove_dir(&dir);
    println!(
        "{} {}: {} steps, {} runs per codec",
        vbi_bin.display(),
        args.join(" "),
        steps,
        reps
    );
    println!("codec  file [MB]  best [s]  steps/s   median [s]  steps/s   byte-identical");
    for (c, codec) in codecs.iter().enumerate() {
        let w = &mut walls[c];
        w.sort_by(f64::total_cmp);
        let (best, median) = (w[0], w[w.len() / 2]);
        println!(
            "{:<6} {:>9.1}  {:>8.3}  {:>7.0}   {:>10.3}  {:>7.0}   {}",
            codec.name(),
            first[c].as_ref().map_or(0, |f| f.len()) as f64 / 1e6,
            best,
            steps as f64 / best,
            median,
            steps as f64 / median,
            identical[c]
        );
    }
    Ok(())
}
