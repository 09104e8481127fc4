//! Sweep throughput and bridge reuse (README "Parameter studies"):
//!
//! 1. 1,000 runs of a quarter-car speed × roughness study (`record = "none"`)
//!    with `--jobs 1` and `--jobs 2`: runs/s, the speed-up, and the share of
//!    everything but stepping (config resolution, model reuse lookups,
//!    roughness and time-step set-up, result writing) against the stepping,
//!    in wall time and in CPU time (the process's, from `/proc/self/stat`,
//!    which a shared machine's waiting for a core does not inflate).
//! 2. 200 runs on the three-span plate deck: bridge models built (once), and
//!    the sweep's wall time against 200 separate `vbi run` processes.
//!
//! 3. The same 1,000 runs through the `vbi sweep` binary, in rounds that
//!    interleave `--jobs 1`, `--jobs 2` and a control: two `--jobs 1`
//!    sweeps in two processes at once. The control is the machine's own
//!    two-core scaling (nothing is shared between the processes): if each
//!    of the two is slower than a lone one, `--jobs 2` cannot reach 2× either.
//!
//! `cargo bench --bench sweep_throughput [-- --separate N] [--rounds R]`
//! (N separate processes actually timed, default 200; R rounds of item 3,
//! default 5).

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

/// CPU seconds of this thread (`/proc/thread-self/schedstat`, ns).
fn thread_cpu() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse::<f64>().ok())
        .map_or(f64::NAN, |ns| ns * 1e-9)
}

/// The sum of two clock-tick fields of `/proc/self/stat` [s] (ticks of
/// 10 ms), counted after the command's closing parenthesis: 11 and 12 are
/// utime and stime (the 14th and 15th of the whole line), 13 and 14 cutime
/// and cstime.
fn stat_seconds(first: usize) -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let rest = stat.rsplit_once(')').map_or("", |(_, r)| r);
    let f: Vec<&str> = rest.split_whitespace().collect();
    let tick = |i: usize| f.get(i).and_then(|x| x.parse::<f64>().ok());
    match (tick(first), tick(first + 1)) {
        (Some(u), Some(s)) => (u + s) / 100.0,
        _ => f64::NAN,
    }
}

/// CPU seconds of the whole process, its finished threads included (user +
/// system).
fn process_cpu() -> f64 {
    stat_seconds(11)
}

/// CPU seconds of this process's finished and waited-for children (cutime +
/// cstime).
fn children_cpu() -> f64 {
    stat_seconds(13)
}

/// The sweep's outcome, wall seconds and process CPU seconds.
fn run_sweep(path: &Path, out: &Path, jobs: usize) -> (vbi::sweep::SweepOutcome, f64, f64) {
    let _ = std::fs::remove_dir_all(out);
    let sweep = Sweep::load(path).expect("sweep");
    let opts = SweepOptions {
        out_dir: out.to_path_buf(),
        jobs,
        resume: false,
        shard: Shard::ALL,
        progress: false,
    };
    let (t, cpu) = (Instant::now(), process_cpu());
    let outcome = vbi::sweep::run(&sweep, &opts).expect("sweep runs");
    (outcome, t.elapsed().as_secs_f64(), process_cpu() - cpu)
}

/// The number after `flag` on the bench's command line, or `default`.
fn count_flag(flag: &str, default: usize) -> usize {
    common::args()
        .into_iter()
        .skip_while(|a| a != flag)
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

fn main() {
    let separate = count_flag("--separate", 200);
    let rounds = count_flag("--rounds", 5);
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
    let (mut prep_cpu, mut stepping_cpu) = (0.0, 0.0);
    for id in 0..sweep.len() {
        let (t, c) = (Instant::now(), thread_cpu());
        let (_, scenario) = prepare(&sweep, &sweep.run(id), &cache).expect("prepare");
        prep += t.elapsed().as_secs_f64();
        prep_cpu += thread_cpu() - c;
        let (t, c) = (Instant::now(), thread_cpu());
        step(&scenario).expect("step");
        stepping += t.elapsed().as_secs_f64();
        stepping_cpu += thread_cpu() - c;
    }
    // The same preparing again on the warm cache: every road grid and
    // stability limit is found, so this is the sweep's own bookkeeping
    // (config resolution, vehicles, road series, cache lookups) alone.
    let (t, c) = (Instant::now(), thread_cpu());
    for id in 0..sweep.len() {
        prepare(&sweep, &sweep.run(id), &cache).expect("prepare");
    }
    let (warm, warm_cpu) = (t.elapsed().as_secs_f64(), thread_cpu() - c);
    println!(
        "quarter car, 1000 runs, one thread: stepping {stepping:.3} s ({:.3} ms/run; CPU \
         {stepping_cpu:.3} s); preparing (config resolution, vehicles, road profile, stability \
         limit on the shared bridge) {prep:.3} s ({:.3} ms/run; CPU {prep_cpu:.3} s); {} road \
         grids synthesised",
        stepping,
        prep,
        cache.roads_synthesised()
    );
    let (o1, t1, c1) = run_sweep(&qc, &dir.join("j1"), 1);
    let (o2, t2, c2) = run_sweep(&qc, &dir.join("j2"), 2);
    assert_eq!(o1.failed, 0);
    for (jobs, o, t, c) in [(1, &o1, t1, c1), (2, &o2, t2, c2)] {
        println!(
            "--jobs {jobs}: {t:.3} s = {:.1} runs/s (validation {:.3} s, runs {:.3} s; CPU \
             {c:.2} s), {} bridge build(s), {} road grids",
            1000.0 / t,
            o.validate_seconds,
            o.run_seconds,
            o.bridge_builds,
            o.road_grids
        );
    }
    println!("speed-up --jobs 2 / --jobs 1: {:.2}x", t1 / t2);
    println!(
        "everything but stepping, --jobs 1: wall {:.3} s = {:.1} % of the stepping; CPU \
         {:.3} s = {:.1} % of the stepping's CPU; of it, preparing {:.1} % (CPU {:.1} %)",
        t1 - stepping,
        100.0 * (t1 - stepping) / stepping,
        c1 - stepping_cpu,
        100.0 * (c1 - stepping_cpu) / stepping_cpu,
        100.0 * prep / stepping,
        100.0 * prep_cpu / stepping_cpu
    );
    // Split: the runs' physics set-up a lone `vbi run` does too (road grids,
    // stability limits: cold minus warm preparing) and the sweep's own
    // machinery (the rest).
    let physics = prep - warm;
    let machinery = t1 - stepping - physics;
    println!(
        "of it, the runs' road grids and stability limits (preparing cold {prep:.3} s minus \
         warm {warm:.3} s, CPU {:.3} s): {physics:.3} s = {:.1} % of the stepping; the sweep's \
         own machinery (config resolution, vehicles, cache lookups, journal, tables, \
         start-up): {machinery:.3} s = {:.1} % (CPU {:.1} %)",
        prep_cpu - warm_cpu,
        100.0 * physics / stepping,
        100.0 * machinery / stepping,
        100.0 * (c1 - stepping_cpu - (prep_cpu - warm_cpu)) / stepping_cpu
    );

    cli_scaling(&qc, &dir, rounds);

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
    let (o, t_sweep, cpu_sweep) = run_sweep(&ts, &dir.join("ts"), 1);
    println!(
        "three-span deck, 200 runs, --jobs 1: {t_sweep:.2} s (validation {:.2} s, runs {:.2} s), \
         {} bridge model(s) built, {} road grids, {} failed",
        o.validate_seconds, o.run_seconds, o.bridge_builds, o.road_grids, o.failed
    );
    let (o, t2, _) = run_sweep(&ts, &dir.join("ts2"), 2);
    println!(
        "three-span deck, 200 runs, --jobs 2: {t2:.2} s, {} bridge model(s) built",
        o.bridge_builds
    );
    // Cargo builds the binary for the bench, wherever its target directory is.
    let vbi = PathBuf::from(env!("CARGO_BIN_EXE_vbi"));
    if !vbi.is_file() {
        println!(
            "(no {}: build it with `cargo build --release` to time separate runs)",
            vbi.display()
        );
        return;
    }
    let sweep = Sweep::load(&ts).expect("sweep");
    let (t, c) = (Instant::now(), children_cpu());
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
    let per_cpu = (children_cpu() - c) / n as f64;
    println!(
        "{n} separate `vbi run` processes (one after another): {:.3} s each, {:.2} s for 200 \
         → the --jobs 1 sweep is {:.1}x faster (--jobs 2: {:.1}x); CPU {:.3} s each, {:.1} s for \
         200 against the --jobs 1 sweep's {:.1} s: {:.1}x",
        per,
        per * 200.0,
        per * 200.0 / t_sweep,
        per * 200.0 / t2,
        per_cpu,
        per_cpu * 200.0,
        cpu_sweep,
        per_cpu * 200.0 / cpu_sweep
    );
}

/// A `vbi sweep` process started on `sweep` into `out` with `--jobs jobs`.
fn spawn_sweep(sweep: &Path, out: &Path, jobs: usize) -> std::process::Child {
    let _ = std::fs::remove_dir_all(out);
    std::process::Command::new(env!("CARGO_BIN_EXE_vbi"))
        .arg("sweep")
        .arg(sweep)
        .arg("-o")
        .arg(out)
        .arg("--jobs")
        .arg(jobs.to_string())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("vbi sweep starts")
}

/// Waits for a sweep process: (wall seconds since `started`, the "runs N s"
/// phase it reports).
fn wait_sweep(child: std::process::Child, started: Instant) -> (f64, f64) {
    let out = child.wait_with_output().expect("vbi sweep ends");
    let wall = started.elapsed().as_secs_f64();
    let text = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{text}");
    let runs = text
        .rsplit_once("runs ")
        .and_then(|(_, r)| r.split_whitespace().next()?.parse().ok())
        .unwrap_or(f64::NAN);
    (wall, runs)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Item 3: `--jobs 2` against `--jobs 1` through the binary, with the
/// machine's own two-process scaling as the control, `rounds` times.
fn cli_scaling(sweep: &Path, dir: &Path, rounds: usize) {
    let (mut speedups, mut run_speedups, mut control) = (Vec::new(), Vec::new(), Vec::new());
    for round in 0..rounds {
        let t = Instant::now();
        let (w1, r1) = wait_sweep(spawn_sweep(sweep, &dir.join("cli1"), 1), t);
        let t = Instant::now();
        let (w2, r2) = wait_sweep(spawn_sweep(sweep, &dir.join("cli2"), 2), t);
        let t = Instant::now();
        let (a, b) = (
            spawn_sweep(sweep, &dir.join("clia"), 1),
            spawn_sweep(sweep, &dir.join("clib"), 1),
        );
        let ((wa, _), (wb, _)) = (wait_sweep(a, t), wait_sweep(b, t));
        // Each of the pair against a lone process: 1.0 = no interference.
        let slowdown = 0.5 * (wa + wb) / w1;
        println!(
            "CLI round {round}: --jobs 1 {w1:.3} s (runs {r1:.2} s), --jobs 2 {w2:.3} s (runs \
             {r2:.2} s): {:.2}x (runs {:.2}x); two --jobs 1 processes at once {wa:.3} s and \
             {wb:.3} s: each {slowdown:.2}x a lone one",
            w1 / w2,
            r1 / r2
        );
        speedups.push(w1 / w2);
        run_speedups.push(r1 / r2);
        control.push(slowdown);
    }
    if rounds > 0 {
        let c = median(control);
        println!(
            "CLI median of {rounds} rounds: --jobs 2 / --jobs 1 {:.2}x whole process, {:.2}x the \
             runs phase; two lone processes at once each {c:.2}x slower, so the machine itself \
             gives two workers at most {:.2}x",
            median(speedups),
            median(run_speedups),
            2.0 / c
        );
    }
}
