//! Sweep throughput and bridge reuse (README "Parameter studies"):
//!
//! 1. 1,000 runs of a quarter-car speed × roughness study (`record = "none"`)
//!    with `--jobs 1` and `--jobs 2`: runs/s, the speed-up, and the share of
//!    everything but stepping (config resolution, model reuse lookups,
//!    roughness and time-step set-up, result writing) against the stepping.
//! 2. 200 runs on the three-span plate deck: bridge models built (once), and
//!    the sweep's wall time against 200 separate `vbi run` processes.
//!
//! `cargo bench --bench sweep_throughput [-- --separate N]`
//! (N separate processes actually timed, default 200).

mod common;

use std::path::{Path, PathBuf};
use std::time::Instant;
use vbi::sweep::execute::{prepare, step, BridgeCache};
use vbi::sweep::plan::Sweep;
use vbi::sweep::shard::Shard;
use vbi::sweep::SweepOptions;

fn manifest() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).expect("write sweep");
    p
}

fn run_sweep(path: &Path, out: &Path, jobs: usize) -> (vbi::sweep::SweepOutcome, f64) {
    let _ = std::fs::remove_dir_all(out);
    let sweep = Sweep::load(path).expect("sweep");
    let opts = SweepOptions {
        out_dir: out.to_path_buf(),
        jobs,
        resume: false,
        shard: Shard::ALL,
        progress: false,
    };
    let t = Instant::now();
    let outcome = vbi::sweep::run(&sweep, &opts).expect("sweep runs");
    (outcome, t.elapsed().as_secs_f64())
}

fn main() {
    let separate: usize = common::args()
        .into_iter()
        .skip_while(|a| a != "--separate")
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(200);
    let dir = std::env::temp_dir().join("vbi-sweep-throughput");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("dir");
    let base = manifest().join("configs/sweeps/quarter-car-30m.toml");
    // 25 speeds × 4 road classes × 10 realisations = 1,000 runs.
    let qc = write(
        &dir,
        "qc.toml",
        &format!(
            "base = \"{}\"\nseed = 1\nsamples = 10\nrecord = \"none\"\n[grid]\n\
             \"vehicles.0.speed\" = {{ start = 10.0, stop = 40.0, step = 1.25 }}\n\
             \"roughness.class\" = [\"A\", \"B\", \"C\", \"D\"]\n",
            base.display()
        ),
    );
    let sweep = Sweep::load(&qc).expect("sweep");
    assert_eq!(sweep.len(), 1000);

    // Stepping alone: every run prepared first, then stepped, one thread.
    let cache = BridgeCache::default();
    let (mut prep, mut stepping) = (0.0, 0.0);
    for id in 0..sweep.len() {
        let t = Instant::now();
        let (_, scenario) = prepare(&sweep, &sweep.run(id), &cache).expect("prepare");
        prep += t.elapsed().as_secs_f64();
        let t = Instant::now();
        step(&scenario).expect("step");
        stepping += t.elapsed().as_secs_f64();
    }
    println!(
        "quarter car, 1000 runs, one thread: stepping {stepping:.3} s ({:.3} ms/run); \
         preparing (config resolution, vehicles, road profile, stability limit on the shared \
         bridge) {prep:.3} s ({:.3} ms/run)",
        stepping, prep
    );
    let (o1, t1) = run_sweep(&qc, &dir.join("j1"), 1);
    let (o2, t2) = run_sweep(&qc, &dir.join("j2"), 2);
    assert_eq!(o1.failed, 0);
    for (jobs, o, t) in [(1, &o1, t1), (2, &o2, t2)] {
        println!(
            "--jobs {jobs}: {t:.3} s = {:.1} runs/s (validation {:.3} s, runs {:.3} s), {} bridge builds",
            1000.0 / t,
            o.validate_seconds,
            o.run_seconds,
            o.bridge_builds
        );
    }
    println!("speed-up --jobs 2 / --jobs 1: {:.2}x", t1 / t2);
    println!(
        "everything but stepping, --jobs 1: {:.3} s = {:.1} % of the stepping; of it, \
         preparing {:.1} %, the rest (lookups, journal, tables, threads) {:.3} s = {:.1} %",
        t1 - stepping,
        100.0 * (t1 - stepping) / stepping,
        100.0 * prep / stepping,
        t1 - stepping - prep,
        100.0 * (t1 - stepping - prep) / stepping
    );

    // Bridge reuse on the three-span plate deck.
    let deck = manifest().join("configs/three-span-two-lane.toml");
    let ts = write(
        &dir,
        "ts.toml",
        &format!(
            "base = \"{}\"\nseed = 3\nsamples = 10\n[grid]\n\
             \"vehicles.0.speed\" = {{ start = 10.0, stop = 29.0, step = 1.0 }}\n",
            deck.display()
        ),
    );
    let (o, t_sweep) = run_sweep(&ts, &dir.join("ts"), 1);
    println!(
        "three-span deck, 200 runs, --jobs 1: {t_sweep:.2} s, {} bridge model(s) built, {} failed",
        o.bridge_builds, o.failed
    );
    let (o, t2) = run_sweep(&ts, &dir.join("ts2"), 2);
    println!(
        "three-span deck, 200 runs, --jobs 2: {t2:.2} s, {} bridge model(s) built",
        o.bridge_builds
    );
    let vbi = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join(std::env::var("CARGO_TARGET_DIR").unwrap_or_else(|_| "target".into()))
        .join("release/vbi");
    if !vbi.is_file() {
        println!(
            "(no {}: build it with `cargo build --release` to time separate runs)",
            vbi.display()
        );
        return;
    }
    let sweep = Sweep::load(&ts).expect("sweep");
    let t = Instant::now();
    let n = separate.min(200);
    if n == 0 {
        return;
    }
    for id in 0..n as u64 {
        let spec = sweep.run(id);
        let mut cmd = std::process::Command::new(&vbi);
        cmd.arg("run")
            .arg(&deck)
            .arg("-q")
            .arg("--scene-rate")
            .arg("0");
        cmd.arg("-o").arg(dir.join("separate.mcap"));
        for s in spec.overrides(sweep.record) {
            cmd.arg("--set").arg(s);
        }
        let out = cmd.output().expect("vbi run");
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let per = t.elapsed().as_secs_f64() / n as f64;
    println!(
        "{n} separate `vbi run` processes (one after another): {:.3} s each, {:.2} s for 200 \
         → the --jobs 1 sweep is {:.1}x faster",
        per,
        per * 200.0,
        per * 200.0 / t_sweep
    );
}
