//! `vbi sweep`: the run list, validation, the worker pool with shared bridge
//! models (rows equal to scenarios built from scratch), failed runs, the
//! Parquet/CSV tables (read back by pyarrow/pandas), resume after SIGKILL,
//! shards and merge, Slurm scripts, reports and plots.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use vbi::sweep::results::{f64_column, read_table, u64_column};

fn vbi() -> Command {
    Command::new(env!("CARGO_BIN_EXE_vbi"))
}

fn config(name: &str) -> String {
    common::config_path(name).display().to_string()
}

fn run(cmd: &mut Command) -> Output {
    cmd.output().expect("run vbi")
}

fn text(o: &Output) -> String {
    format!(
        "status {:?}\nstdout:\n{}\nstderr:\n{}",
        o.status.code(),
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}

/// A sweep of the moving force over the 30 m beam: 3 speeds × 2 damping
/// ratios (two distinct bridges).
fn moving_force_sweep(dir: &Path, extra: &str) -> PathBuf {
    common::write_config(
        dir,
        "mf.toml",
        &format!(
            "base = \"{}\"\nseed = 5\n{extra}\n[grid]\n\"vehicles.0.speed\" = [10.0, 20.0, 30.0]\n\
             \"bridge.damping.ratio\" = {{ start = 0.0, stop = 0.02, step = 0.02 }}\n",
            config("moving-force.toml")
        ),
    )
}

/// A quarter car on a rough road: 2 speeds × 6 realisations.
fn rough_sweep(dir: &Path, name: &str, seed: u64) -> PathBuf {
    common::write_config(
        dir,
        name,
        &format!(
            "base = \"{}\"\nseed = {seed}\nsamples = 6\n[grid]\n\"vehicles.0.speed\" = [20.0, 30.0]\n\
             [random]\n\"vehicles.0.body_mass\" = {{ dist = \"normal\", mean = 3600.0, std = 200.0 }}\n",
            config("sweeps/quarter-car-30m.toml")
        ),
    )
}

/// Every column of two tables equal, floats bit for bit, except the wall time.
fn assert_tables_equal(a: &Path, b: &Path) {
    let (ta, ma) = read_table(a).expect("read a");
    let (tb, mb) = read_table(b).expect("read b");
    assert_eq!(ma.sweep_hash, mb.sweep_hash);
    assert_eq!(ta.schema(), tb.schema());
    assert_eq!(ta.num_rows(), tb.num_rows());
    for (i, f) in ta.schema().fields().iter().enumerate() {
        if f.name() == "wall_time_s" {
            continue;
        }
        let (ca, cb) = (ta.column(i), tb.column(i));
        if let (Some(x), Some(y)) = (
            ca.as_any().downcast_ref::<arrow_array::Float64Array>(),
            cb.as_any().downcast_ref::<arrow_array::Float64Array>(),
        ) {
            for r in 0..x.len() {
                assert_eq!(
                    x.value(r).to_bits(),
                    y.value(r).to_bits(),
                    "{} row {r}: {} vs {}",
                    f.name(),
                    x.value(r),
                    y.value(r)
                );
            }
        } else {
            assert_eq!(ca.to_data(), cb.to_data(), "column {}", f.name());
        }
    }
}

#[test]
fn rows_equal_scenarios_built_from_scratch_and_bridges_are_built_once_each() {
    let dir = common::scratch("sweep_rows");
    let sweep = moving_force_sweep(&dir, "");
    let out = dir.join("out");
    let o = run(vbi()
        .args(["sweep", "-q", "--jobs", "2", "--output"])
        .arg(&out)
        .arg(&sweep));
    assert!(o.status.success(), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("6 runs (0 resumed), 0 failed, 2 bridge model(s) built"),
        "{err}"
    );
    let (t, meta) = read_table(&out.join("results.parquet")).expect("table");
    assert_eq!(meta.grid_keys, ["vehicles.0.speed", "bridge.damping.ratio"]);
    assert_eq!(meta.total_runs, 6);
    let runs = u64_column(&t, "run").expect("run");
    assert_eq!(runs.values().to_vec(), (0..6).collect::<Vec<u64>>());
    let speed = f64_column(&t, "vehicles.0.speed").expect("speed column");
    let ratio = f64_column(&t, "bridge.damping.ratio").expect("ratio column");
    let impact = f64_column(&t, "impact_factor").unwrap();
    let w = f64_column(&t, "max_dynamic_displacement").unwrap();
    let dt = f64_column(&t, "dt").unwrap();
    let steps = u64_column(&t, "steps").unwrap();
    // The canonical order: the last axis varies fastest.
    let expect = [
        (10.0, 0.0),
        (10.0, 0.02),
        (20.0, 0.0),
        (20.0, 0.02),
        (30.0, 0.0),
        (30.0, 0.02),
    ];
    for (r, (v, xi)) in expect.iter().enumerate() {
        assert_eq!((speed.value(r), ratio.value(r)), (*v, *xi));
        // The same run built from scratch (its own modes) and stepped by the
        // library: identical figures, bit for bit.
        let loaded = vbi::config::load(
            &common::config_path("moving-force.toml"),
            &[
                format!("vehicles.0.speed={v:?}"),
                format!("bridge.damping.ratio={xi:?}"),
            ],
        )
        .unwrap();
        let scenario = vbi::config::build_scenario(&loaded).unwrap();
        let h = vbi::run::midspan_history(&scenario).unwrap();
        assert_eq!(
            impact.value(r).to_bits(),
            h.peaks.impact_factor().to_bits(),
            "row {r}"
        );
        assert_eq!(
            w.value(r).to_bits(),
            h.peaks.max_dynamic.to_bits(),
            "row {r}"
        );
        assert_eq!(dt.value(r), scenario.dt);
        assert_eq!(steps.value(r), scenario.steps);
    }
    // A moving force: its contact force is its weight at every step.
    let fmin = f64_column(&t, "min_contact_force.0").unwrap();
    let fmax = f64_column(&t, "max_contact_force.0").unwrap();
    for r in 0..6 {
        assert_eq!((fmin.value(r), fmax.value(r)), (1.0e5, 1.0e5));
    }
    // The CSV has the same rows.
    let csv = std::fs::read_to_string(out.join("results.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 7);
    assert!(lines[0]
        .starts_with("run,vehicles.0.speed,bridge.damping.ratio,seed,status,reason,impact_factor"));
    let cells: Vec<&str> = lines[3].split(',').collect();
    assert_eq!(cells[0], "2");
    assert_eq!(cells[1], "20.0");
    assert_eq!(
        cells[6].parse::<f64>().unwrap().to_bits(),
        impact.value(2).to_bits()
    );
}

#[test]
fn the_run_list_and_seeds_do_not_depend_on_jobs_or_shards() {
    let dir = common::scratch("sweep_seeds");
    let sweep = vbi::sweep::plan::Sweep::load(&rough_sweep(&dir, "r.toml", 3)).unwrap();
    assert_eq!(sweep.len(), 12);
    let a: Vec<_> = (0..12).map(|i| sweep.run(i)).collect();
    let b: Vec<_> = (0..12).rev().map(|i| sweep.run(i)).collect();
    for (x, y) in a.iter().zip(b.iter().rev()) {
        assert_eq!(x, y);
    }
    // A seed, draws and a roughness seed per realisation, shared by the
    // grid points (common random numbers).
    let seeds: std::collections::BTreeSet<u64> = a.iter().map(|r| r.seed).collect();
    assert_eq!(seeds.len(), 6, "distinct realisation seeds");
    let rough: std::collections::BTreeSet<u64> =
        a.iter().filter_map(|r| r.roughness_seed).collect();
    assert_eq!(rough.len(), 6, "a roughness seed per realisation");
    for k in 0..6 {
        assert_eq!(a[k].seed, a[k + 6].seed);
        assert_eq!(a[k].values[1], a[k + 6].values[1]);
        assert_eq!(a[k].roughness_seed, a[k + 6].roughness_seed);
    }
    // Runs 0..6 are speed 20, 6..12 speed 30.
    assert_eq!(a[5].values[0].1.as_float(), Some(20.0));
    assert_eq!(a[6].values[0].1.as_float(), Some(30.0));
    // A different sweep seed draws other values.
    let other = vbi::sweep::plan::Sweep::load(&rough_sweep(&dir, "r2.toml", 4)).unwrap();
    assert_ne!(other.run(0).values[1], a[0].values[1]);

    // --jobs 1 and --jobs 2 give the same table.
    let path = dir.join("r.toml");
    for jobs in ["1", "2"] {
        let o = run(vbi()
            .args(["sweep", "--jobs", jobs, "-o"])
            .arg(dir.join(format!("j{jobs}")))
            .arg(&path));
        assert!(o.status.success(), "{}", text(&o));
        // Not a terminal: a progress line per 10 %.
        let err = String::from_utf8_lossy(&o.stderr);
        let lines: Vec<&str> = err.lines().filter(|l| l.starts_with("sweep: ")).collect();
        assert_eq!(lines.len(), 10, "{err}");
        assert!(
            lines[4].starts_with("sweep:  50% (6/12 runs, 0 failed, ETA"),
            "{err}"
        );
    }
    assert_tables_equal(
        &dir.join("j1/results.parquet"),
        &dir.join("j2/results.parquet"),
    );
    let (t, _) = read_table(&dir.join("j1/results.parquet")).unwrap();
    let mass = f64_column(&t, "vehicles.0.body_mass").unwrap();
    for (r, spec) in a.iter().enumerate() {
        assert_eq!(mass.value(r), spec.values[1].1.as_float().unwrap());
    }
}

#[test]
fn an_invalid_sweep_is_refused_before_any_run() {
    let dir = common::scratch("sweep_invalid");
    // Unknown key in the sweep file.
    let bad = common::write_config(
        &dir,
        "bad.toml",
        &format!(
            "base = \"{}\"\nseed = 1\nsample = 3\n",
            config("moving-force.toml")
        ),
    );
    let o = run(vbi().arg("sweep").arg(&bad));
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("bad.toml") && err.contains("sample"), "{err}");
    // A dt that is unstable for the fast runs only: named by run id and key.
    let unstable = common::write_config(
        &dir,
        "unstable.toml",
        &format!(
            "base = \"{}\"\nseed = 1\n[grid]\n\"solver.dt\" = [1.0e-4, 0.5]\n",
            config("moving-force.toml")
        ),
    );
    let out = dir.join("u");
    let o = run(vbi().arg("sweep").arg("-o").arg(&out).arg(&unstable));
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("1 of 2 runs are invalid") && err.contains("run 1 (solver.dt = 0.5)"),
        "{err}"
    );
    assert!(
        err.contains("solver.dt") && err.contains("moving-force.toml"),
        "{err}"
    );
    assert!(!out.join("results.parquet").exists(), "nothing ran");
    // A key that does not resolve.
    let nokey = common::write_config(
        &dir,
        "nokey.toml",
        &format!(
            "base = \"{}\"\nseed = 1\n[grid]\n\"vehicles.3.speed\" = [10.0]\n",
            config("moving-force.toml")
        ),
    );
    let o = run(vbi().arg("sweep").arg("-o").arg(dir.join("k")).arg(&nokey));
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("vehicles.3.speed") && err.contains("out of range"),
        "{err}"
    );
    // A bad distribution.
    let dist = common::write_config(
        &dir,
        "dist.toml",
        &format!(
            "base = \"{}\"\nseed = 1\n[random]\n\"vehicles.0.load\" = {{ dist = \"gauss\", mean = 1.0 }}\n",
            config("moving-force.toml")
        ),
    );
    let o = run(vbi().arg("sweep").arg(&dist));
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("random.vehicles.0.load") && err.contains("normal"),
        "{err}"
    );
}

#[test]
fn a_failed_run_is_recorded_and_the_sweep_goes_on() {
    let dir = common::scratch("sweep_failed");
    // The uncoupled iteration allowed a single pass cannot meet a 1e-12
    // agreement: the first run fails at its first step, the second completes.
    let sweep = common::write_config(
        &dir,
        "f.toml",
        &format!(
            "base = \"{}\"\nseed = 1\n[grid]\n\"solver.max_iterations\" = [1, 100]\n\
             \"solver.method\" = [\"uncoupled-modal\"]\n\"solver.tol\" = [1.0e-12]\n",
            config("sweeps/quarter-car-30m.toml")
        ),
    );
    let out = dir.join("out");
    let o = run(vbi().args(["sweep", "-q", "-o"]).arg(&out).arg(&sweep));
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("1 of 2 runs failed"), "{err}");
    let (t, _) = read_table(&out.join("results.parquet")).unwrap();
    let status = t
        .column_by_name("status")
        .unwrap()
        .as_any()
        .downcast_ref::<arrow_array::StringArray>()
        .unwrap();
    let reason = t
        .column_by_name("reason")
        .unwrap()
        .as_any()
        .downcast_ref::<arrow_array::StringArray>()
        .unwrap();
    assert_eq!(status.value(0), "failed");
    assert!(!reason.value(0).is_empty());
    assert_eq!(status.value(1), "completed", "{}", reason.value(1));
    assert!(f64_column(&t, "impact_factor").unwrap().value(1) > 0.5);
}

#[test]
fn a_killed_sweep_resumes_to_the_same_table() {
    let dir = common::scratch("sweep_resume");
    let sweep = common::write_config(
        &dir,
        "k.toml",
        &format!(
            "base = \"{}\"\nseed = 9\nsamples = 100\n[grid]\n\"vehicles.0.speed\" = {{ start = 10.0, stop = 40.0, step = 5.0 }}\n",
            config("sweeps/quarter-car-30m.toml")
        ),
    );
    let whole = dir.join("whole");
    let o = run(vbi()
        .args(["sweep", "-q", "--jobs", "2", "-o"])
        .arg(&whole)
        .arg(&sweep));
    assert!(o.status.success(), "{}", text(&o));
    let killed = dir.join("killed");
    let mut child = vbi()
        .args(["sweep", "-q", "--jobs", "2", "-o"])
        .arg(&killed)
        .arg(&sweep)
        .spawn()
        .unwrap();
    let journal = killed.join("runs.jsonl");
    let t0 = std::time::Instant::now();
    loop {
        let lines = std::fs::read_to_string(&journal).map_or(0, |s| s.lines().count());
        if lines >= 6 || t0.elapsed().as_secs() > 120 {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    child.kill().unwrap(); // SIGKILL
    child.wait().unwrap();
    let done = vbi::sweep::results::journal_rows(&killed).len();
    // 700 runs of about a millisecond: the journal syncs its rows in groups
    // of 50 ms, so the kill lands after the first group and before the last.
    assert!((5..700).contains(&done), "killed part-way: {done} rows");
    assert!(!killed.join("results.parquet").exists());
    // Without --resume the directory is refused.
    let o = run(vbi().args(["sweep", "-q", "-o"]).arg(&killed).arg(&sweep));
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--resume"));
    let o = run(vbi()
        .args(["sweep", "-q", "--jobs", "2", "--resume", "-o"])
        .arg(&killed)
        .arg(&sweep));
    assert!(o.status.success(), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains(&format!("700 runs ({done} resumed)")), "{err}");
    assert_tables_equal(
        &whole.join("results.parquet"),
        &killed.join("results.parquet"),
    );
}

#[test]
fn shards_merge_into_the_whole_table_and_bad_shard_sets_are_refused() {
    let dir = common::scratch("sweep_shards");
    let sweep = rough_sweep(&dir, "s.toml", 11);
    let whole = dir.join("whole");
    let o = run(vbi()
        .args(["sweep", "-q", "--jobs", "2", "-o"])
        .arg(&whole)
        .arg(&sweep));
    assert!(o.status.success(), "{}", text(&o));
    for k in 1..=3 {
        let o = run(vbi()
            .args([
                "sweep",
                "-q",
                "--jobs",
                "1",
                "--shard",
                &format!("{k}/3"),
                "-o",
            ])
            .arg(dir.join(format!("shard-{k}")))
            .arg(&sweep));
        assert!(o.status.success(), "{}", text(&o));
        let (t, _) = read_table(&dir.join(format!("shard-{k}/results.parquet"))).unwrap();
        let ids: Vec<u64> = u64_column(&t, "run").unwrap().values().to_vec();
        assert_eq!(ids, (0..12).filter(|i| i % 3 == k - 1).collect::<Vec<_>>());
    }
    let shard = |k: u64| dir.join(format!("shard-{k}"));
    let merged = dir.join("merged");
    let o = run(vbi()
        .args(["sweep", "merge"])
        .arg(&merged)
        .args([shard(3), shard(1), shard(2)]));
    assert!(o.status.success(), "{}", text(&o));
    assert_tables_equal(
        &whole.join("results.parquet"),
        &merged.join("results.parquet"),
    );
    // Missing, duplicated, foreign.
    let o = run(vbi()
        .args(["sweep", "merge"])
        .arg(dir.join("m1"))
        .args([shard(1), shard(2)]));
    assert_eq!(o.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("shard 3/3 is missing"),
        "{}",
        text(&o)
    );
    let o = run(vbi().args(["sweep", "merge"]).arg(dir.join("m2")).args([
        shard(1),
        shard(2),
        shard(2),
    ]));
    assert_eq!(o.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("given twice"),
        "{}",
        text(&o)
    );
    let foreign_sweep = rough_sweep(&dir, "other.toml", 12);
    let foreign = dir.join("foreign-3");
    let o = run(vbi()
        .args(["sweep", "-q", "--shard", "3/3", "-o"])
        .arg(&foreign)
        .arg(&foreign_sweep));
    assert!(o.status.success(), "{}", text(&o));
    let o =
        run(vbi()
            .args(["sweep", "merge"])
            .arg(dir.join("m3"))
            .args([shard(1), shard(2), foreign]));
    assert_eq!(o.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("merge shards of one sweep only"),
        "{}",
        text(&o)
    );
}

#[test]
fn slurm_scripts_run_shards_from_the_array_task_and_submit_chains_the_merge() {
    let dir = common::scratch("sweep_slurm");
    let sweep = moving_force_sweep(&dir, "");
    let jobs = dir.join("jobs");
    // A stand-in sbatch that logs its arguments and answers a job id.
    let bin = dir.join("bin");
    std::fs::create_dir_all(&bin).unwrap();
    let log = dir.join("sbatch.log");
    let fake = bin.join("sbatch");
    std::fs::write(
        &fake,
        format!(
            "#!/bin/sh\necho \"$@\" >> '{}'\nn=$(wc -l < '{}')\necho \"$((100 + n));cluster\"\n",
            log.display(),
            log.display()
        ),
    )
    .unwrap();
    std::process::Command::new("chmod")
        .arg("+x")
        .arg(&fake)
        .status()
        .unwrap();
    let path = format!(
        "{}:{}",
        bin.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let o = run(vbi()
        .env("PATH", path)
        .arg("sweep")
        .arg(&sweep)
        .arg("--slurm")
        .arg(&jobs)
        .args([
            "--array",
            "3",
            "--cpus-per-task",
            "2",
            "--partition",
            "short",
            "--time",
            "00:10:00",
            "--submit",
        ]));
    assert!(o.status.success(), "{}", text(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        out.contains("array job 101") && out.contains("merge job 102"),
        "{out}"
    );
    let calls = std::fs::read_to_string(&log).unwrap();
    let calls: Vec<&str> = calls.lines().collect();
    assert_eq!(calls.len(), 2);
    assert!(calls[0].ends_with("array.sbatch"), "{}", calls[0]);
    assert!(calls[1].contains("--dependency=afterok:101") && calls[1].ends_with("merge.sbatch"));
    let array = std::fs::read_to_string(jobs.join("array.sbatch")).unwrap();
    for want in [
        "#SBATCH --array=1-3",
        "#SBATCH --cpus-per-task=2",
        "#SBATCH --partition=short",
        "#SBATCH --time=00:10:00",
        "--shard \"$K/$N\"",
        "SLURM_ARRAY_TASK_ID",
        "SLURM_ARRAY_TASK_COUNT",
        "--jobs \"${SLURM_CPUS_PER_TASK:-2}\"",
    ] {
        assert!(array.contains(want), "{want} missing from\n{array}");
    }
    // The array script run by hand as Slurm would run task 2 of 3.
    let o = run(Command::new("sh")
        .arg(jobs.join("array.sbatch"))
        .env("SLURM_ARRAY_TASK_ID", "2")
        .env("SLURM_ARRAY_TASK_COUNT", "3")
        .env("SLURM_CPUS_PER_TASK", "1"));
    assert!(o.status.success(), "{}", text(&o));
    let (t, meta) = read_table(&jobs.join("shard-2/results.parquet")).unwrap();
    assert_eq!(meta.shard, "2/3");
    assert_eq!(u64_column(&t, "run").unwrap().values().to_vec(), vec![1, 4]);
    let merge = std::fs::read_to_string(jobs.join("merge.sbatch")).unwrap();
    assert!(
        merge.contains("sweep merge") && merge.contains("shard-3"),
        "{merge}"
    );
}

#[test]
fn report_prints_statistics_per_grid_point_and_plots() {
    let dir = common::scratch("sweep_report");
    let sweep = rough_sweep(&dir, "rep.toml", 21);
    let out = dir.join("out");
    let o = run(vbi().args(["sweep", "-q", "-o"]).arg(&out).arg(&sweep));
    assert!(o.status.success(), "{}", text(&o));
    let table = out.join("results.parquet");
    let svg = dir.join("plot.svg");
    let o = run(vbi()
        .args(["sweep", "report"])
        .arg(&table)
        .arg("--plot")
        .arg(&svg));
    assert!(o.status.success(), "{}", text(&o));
    let report = String::from_utf8_lossy(&o.stdout).to_string();
    let lines: Vec<&str> = report.lines().collect();
    assert_eq!(lines.len(), 3, "{report}");
    assert!(lines[0].contains("vehicles.0.speed") && lines[0].contains("IF p95"));
    // The printed mean and max of speed 30 from the table by hand.
    let (t, _) = read_table(&table).unwrap();
    let impact = f64_column(&t, "impact_factor").unwrap();
    let vals: Vec<f64> = (6..12).map(|r| impact.value(r)).collect();
    let mean = vals.iter().sum::<f64>() / 6.0;
    let max = vals.iter().copied().fold(f64::MIN, f64::max);
    let cells: Vec<&str> = lines[2].split_whitespace().collect();
    assert_eq!(cells[0], "30.0");
    assert_eq!(cells[1], "6");
    assert_eq!(cells[3], format!("{mean:.4}"));
    assert_eq!(cells[7], format!("{max:.4}"));
    let s = std::fs::read_to_string(&svg).unwrap();
    for want in [
        "vehicles.0.speed [m/s]",
        "impact factor",
        "histogram",
        "p5–p95",
    ] {
        assert!(s.contains(want), "{want} missing from the SVG");
    }
    // --by a random key is refused, a grid key groups by it.
    let o = run(vbi()
        .args(["sweep", "report"])
        .arg(&table)
        .args(["--by", "nope"]));
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("vehicles.0.body_mass"));
    let o = run(vbi()
        .args(["sweep", "report"])
        .arg(&table)
        .args(["--by", "vehicles.0.speed"]));
    assert!(o.status.success());
}

#[test]
fn pandas_and_pyarrow_read_the_table_with_its_types() {
    let dir = common::scratch("sweep_python");
    let sweep = common::write_config(
        &dir,
        "py.toml",
        &format!(
            "base = \"{}\"\nseed = 1\nrecord = \"summary\"\n[grid]\n\"vehicles.0.speed\" = [15.0, 25.0]\n\
             \"roughness.class\" = [\"A\", \"B\"]\n\"bridge.modes\" = [6]\n",
            config("sweeps/quarter-car-30m.toml")
        ),
    );
    let out = dir.join("out");
    let o = run(vbi().args(["sweep", "-q", "-o"]).arg(&out).arg(&sweep));
    assert!(o.status.success(), "{}", text(&o));
    // record = "summary": one recording per run with its summary.
    let info = vbi::record::inspect(&out.join("runs/000003.mcap")).expect("recording");
    assert!(format!("{info:?}").contains("/run/summary"));
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/check_sweep_table.py");
    let output = match common::python()
        .arg(&script)
        .arg(out.join("results.parquet"))
        .output()
    {
        Ok(o) => o,
        Err(e) => panic!(
            "cannot run python3 ({e}); install Python 3, then \
             `python3 -m venv .venv && .venv/bin/pip install -r tests/python/requirements.txt`"
        ),
    };
    assert_ne!(
        output.status.code(),
        Some(3),
        "pyarrow/pandas are missing: run `python3 -m venv .venv && .venv/bin/pip install -r tests/python/requirements.txt`\n{}",
        String::from_utf8_lossy(&output.stderr)
    );
    assert!(output.status.success(), "{}", text(&output));
    assert!(String::from_utf8_lossy(&output.stdout).contains("4 rows ok"));
}

#[test]
fn summary_recordings_carry_the_runs_lift_off_figures() {
    // Example 1 case 2 goes tensile (its contact forces swing about a 27 N
    // static load): a sweep's summary-only recording must say so exactly as
    // `vbi run` does, not leave the lift-off fields at zero.
    let dir = common::scratch("sweep_liftoff");
    let sweep = common::write_config(
        &dir,
        "liftoff.toml",
        &format!(
            "base = \"{}\"\nseed = 1\nrecord = \"summary\"\n[grid]\n\"solver.dt\" = [2e-5]\n",
            config("example1-case2.toml")
        ),
    );
    let out = dir.join("out");
    let o = run(vbi().args(["sweep", "-q", "-o"]).arg(&out).arg(&sweep));
    assert!(o.status.success(), "{}", text(&o));
    let swept = vbi::record::inspect(&out.join("runs/000000.mcap"))
        .expect("recording")
        .run_summary
        .expect("summary");
    let single = dir.join("single.mcap");
    let o = run(vbi()
        .args([
            "run",
            "-q",
            "--scene-rate",
            "0",
            "--set",
            "solver.dt=2e-5",
            "-o",
        ])
        .arg(&single)
        .arg(config("example1-case2.toml")));
    assert!(o.status.success(), "{}", text(&o));
    let alone = vbi::record::inspect(&single)
        .expect("recording")
        .run_summary
        .expect("summary");
    assert!(alone.tensile_contacts > 0, "{alone:?}");
    assert_eq!(swept.tensile_contacts, alone.tensile_contacts);
    assert_eq!(swept.tensile_episodes, alone.tensile_episodes);
    assert_eq!(swept.first_tensile_time, alone.first_tensile_time);
    assert_eq!(swept.most_tensile_force, alone.most_tensile_force);
    assert_eq!(swept.impact_factor, alone.impact_factor);
}

/// Runs that share a road realisation (same roughness seed and class, any
/// speed) share its sampled grid: 2 speeds × 2 classes × 3 realisations
/// synthesise 6 grids for 12 runs, and every row is bit for bit that of
/// the run built from scratch (its own road, its own stability limit).
#[test]
fn runs_of_one_road_realisation_share_its_grid_and_match_runs_built_from_scratch() {
    let dir = common::scratch("sweep_road_grids");
    let base = common::config_path("sweeps/quarter-car-30m.toml");
    let path = common::write_config(
        &dir,
        "roads.toml",
        &format!(
            "base = \"{}\"\nseed = 4\nsamples = 3\n[grid]\n\"vehicles.0.speed\" = [15.0, 25.0]\n\
             \"roughness.class\" = [\"A\", \"C\"]\n",
            base.display()
        ),
    );
    let sweep = vbi::sweep::plan::Sweep::load(&path).expect("sweep");
    let opts = vbi::sweep::SweepOptions {
        out_dir: dir.join("out"),
        jobs: 2,
        resume: false,
        shard: vbi::sweep::shard::Shard::ALL,
        progress: false,
    };
    let outcome = vbi::sweep::run(&sweep, &opts).expect("sweep");
    assert_eq!(outcome.failed, 0);
    assert_eq!(outcome.rows.len(), 12);
    assert_eq!(outcome.road_grids, 6, "one grid per class and realisation");
    for row in &outcome.rows {
        let spec = sweep.run(row.run);
        let loaded = vbi::config::load(&base, &spec.overrides(sweep.record)).unwrap();
        let scenario = vbi::config::build_scenario(&loaded).unwrap();
        let h = vbi::run::midspan_history(&scenario).unwrap();
        let r = row.run;
        assert_eq!(row.dt.to_bits(), scenario.dt.to_bits(), "run {r}: dt");
        assert_eq!(row.steps, scenario.steps, "run {r}: steps");
        assert_eq!(
            row.impact_factor.to_bits(),
            h.peaks.impact_factor().to_bits(),
            "run {r}: impact factor"
        );
        assert_eq!(
            row.max_dynamic.to_bits(),
            h.peaks.max_dynamic.to_bits(),
            "run {r}: max |w|"
        );
    }
}
