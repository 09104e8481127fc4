//! Step throughput of the coupled solver, with recording off and on.
//!
//!     cargo bench --bench throughput [-- [--off] [--secs S] [--method M] [CASE…]]
//!
//! Prints steps per second for Example 1 (10 modes, 2 contacts), for a
//! 20-mode beam under a four-axle truck (4 damped contacts), for Example 2
//! (the 20-mode BFS plate under one seven-dof car, 4 damped tyres), and for
//! the three-span plate with a 3-D truck and the car in two lanes (10
//! contacts). "off" is the bare stepper plus the midspan probe (dynamic and
//! static deflection, what `vbi run` computes on every step), for `coupled`
//! and for `coupled-implicit` (ρ∞ = 1, at the same Δt); "on" is
//! `vbi::run::execute` writing every channel of every step to MCAP with
//! `coupled`, from creating the file to closing it.
//!
//! The machine is shared, so each figure comes in two forms: `best`, the
//! fastest single crossing (wall clock; a crossing is a few ms, short
//! enough to run unpreempted now and then), and `cpu`, all steps over the
//! thread's own on-CPU time (`/proc/thread-self/schedstat`, immune to
//! waiting for a core). `CASE` arguments keep the cases whose file name
//! contains one of them; `--off` skips the recording runs; `--method
//! coupled` or `--method coupled-implicit` times only that stepper (for
//! instruction counts under `valgrind --tool=callgrind`).

mod common;

use std::path::PathBuf;
use std::time::Instant;
use vbi::config::Scenario;
use vbi::solver::coupled::CoupledStepper;
use vbi::solver::implicit::ImplicitStepper;

fn config(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("configs")
        .join(name)
}

/// On-CPU time of the calling thread [s] (Linux schedstat), or NaN.
fn thread_cpu() -> f64 {
    std::fs::read_to_string("/proc/thread-self/schedstat")
        .ok()
        .and_then(|s| s.split_whitespace().next()?.parse::<f64>().ok())
        .map_or(f64::NAN, |ns| ns * 1e-9)
}

/// Steps per second: the best single repetition and the on-CPU average.
#[derive(Default)]
struct Rate {
    steps: u64,
    cpu: f64,
    best: f64,
}

impl Rate {
    fn add(&mut self, steps: u64, wall: f64, cpu: f64) {
        self.steps += steps;
        self.cpu += cpu;
        self.best = self.best.max(steps as f64 / wall);
    }
    fn cpu_rate(&self) -> f64 {
        self.steps as f64 / self.cpu
    }
}

/// Repeats the bare crossing (stepper built, every step stepped and the
/// probe read) for `secs` of stepping with `implicit` or `coupled`.
fn bare(scenario: &Scenario, implicit: bool, secs: f64) -> anyhow::Result<Rate> {
    let problem = &scenario.model.problem;
    let probe = &scenario.model.probe;
    let mut rate = Rate::default();
    let mut sink = 0.0;
    let started = Instant::now();
    // At least one crossing, however slow (under valgrind).
    while rate.steps == 0 || started.elapsed().as_secs_f64() < secs {
        let (wall, cpu) = (Instant::now(), thread_cpu());
        if implicit {
            let mut stepper = ImplicitStepper::new(problem, scenario.dt, 1.0)?;
            for _ in 0..=scenario.steps {
                stepper.step();
                let snap = stepper.snapshot();
                sink += probe.dynamic(snap).0 + probe.static_deflection(snap);
            }
        } else {
            let mut stepper = CoupledStepper::new(problem, scenario.dt)?;
            for _ in 0..=scenario.steps {
                stepper.step();
                let snap = stepper.snapshot();
                sink += probe.dynamic(snap).0 + probe.static_deflection(snap);
            }
        }
        rate.add(
            scenario.steps + 1,
            wall.elapsed().as_secs_f64(),
            thread_cpu() - cpu,
        );
    }
    assert!(sink.is_finite());
    Ok(rate)
}

fn main() -> anyhow::Result<()> {
    let mut args = common::args();
    let off_only = args.iter().any(|a| a == "--off");
    let mut secs = 3.0;
    if let Some(i) = args.iter().position(|a| a == "--secs") {
        secs = args.get(i + 1).and_then(|s| s.parse().ok()).unwrap_or(secs);
        args.drain(i..(i + 2).min(args.len()));
    }
    let mut only = None;
    if let Some(i) = args.iter().position(|a| a == "--method") {
        only = args.get(i + 1).cloned();
        args.drain(i..(i + 2).min(args.len()));
    }
    args.retain(|a| a != "--off");
    println!(
        "{:<28} {:>5} {:>4} {:>12} {:>12} {:>12} {:>12} {:>12} {:>12}",
        "case", "modes", "nt", "off best", "off cpu", "impl best", "impl cpu", "on best", "on cpu"
    );
    for (name, overrides) in [
        (
            "example1-case2.toml",
            vec!["vehicles.0.alpha=0.31".to_string()],
        ),
        ("bench-20modes-4axles.toml", vec![]),
        ("example2.toml", vec!["vehicles.0.speed=20".to_string()]),
        ("three-span-two-lane.toml", vec![]),
    ] {
        if !args.is_empty() && !args.iter().any(|a| name.contains(a.as_str())) {
            continue;
        }
        let loaded = vbi::config::load(&config(name), &overrides)?;
        let mut scenario = vbi::config::build_scenario(&loaded)?;
        scenario.record_every = 1;
        let problem = &scenario.model.problem;

        // Off: the bare stepper and probe, each method.
        let off = match only.as_deref() {
            Some("coupled-implicit") => Rate::default(),
            _ => bare(&scenario, false, secs)?,
        };
        let implicit = match only.as_deref() {
            Some("coupled") => Rate::default(),
            // A method that refuses the problem (unilateral tyres) prints NaN.
            _ => bare(&scenario, true, secs).unwrap_or_else(|e| {
                eprintln!("{name}: coupled-implicit: {e}");
                Rate::default()
            }),
        };

        // On: full recording, every channel of every step.
        let mut on = Rate::default();
        let mut size = 0;
        if !off_only {
            let out =
                std::env::temp_dir().join(format!("vbi-throughput-{}.mcap", std::process::id()));
            let started = Instant::now();
            while started.elapsed().as_secs_f64() < secs {
                let opts = vbi::run::RunOptions::new(&out);
                let (wall, cpu) = (Instant::now(), thread_cpu());
                let outcome = vbi::run::execute(&scenario, &loaded, &opts)?;
                on.add(
                    outcome.summary.steps + 1,
                    wall.elapsed().as_secs_f64(),
                    thread_cpu() - cpu,
                );
            }
            size = std::fs::metadata(&out).map(|m| m.len()).unwrap_or(0);
            let _ = std::fs::remove_file(&out);
        }
        println!(
            "{:<28} {:>5} {:>4} {:>12.0} {:>12.0} {:>12.0} {:>12.0} {:>12.0} {:>12.0}   ({} steps/crossing, {} + {} steps timed, {:.1} kB recorded)",
            name,
            problem.mode_count(),
            problem.contact_count(),
            off.best,
            off.cpu_rate(),
            implicit.best,
            implicit.cpu_rate(),
            on.best,
            on.cpu_rate(),
            scenario.steps + 1,
            off.steps,
            implicit.steps,
            size as f64 / 1e3
        );
    }
    println!(
        "(steps/s; off = coupled, impl = coupled-implicit (rho_inf = 1, same dt), both bare \
         stepper + probe; on = coupled recording every channel; best = fastest single \
         crossing, wall; cpu = main thread's on-CPU time)"
    );
    Ok(())
}
