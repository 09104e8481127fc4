//! The seed paper's Table 5 analog: wall time of the coupled
//! method, the modal uncoupled iteration and the full-FE uncoupled iteration
//! on three bridges of growing size: Example 1's beam (`example1-case2.toml`,
//! 40 dofs, 10 modes), Example 2's plate (`example2.toml`, 200 dofs, 20 modes,
//! the seven-dof car at 20 m/s) and a 200-element two-span beam
//! (`two-span-200.toml`, 399 dofs, 10 modes), measured side by side in one
//! run, twice:
//!
//! (a) every method at the same Δt (the config's `auto`: 0.8 × the
//!     central-difference limit);
//! (b) every method at the largest Δt whose midspan deflection stays within
//!     1 % (relative L2) of a converged reference: the full FE model
//!     (`uncoupled-full`) at Δt = limit/32, the most complete model, converged
//!     in Δt (its own Δt-halving difference is printed). Central difference
//!     cannot exceed its stability limit; Newmark can, so the search doubles Δt
//!     from the limit until the error exceeds 1 %, then bisects 8 times
//!     (the error need not be monotone in Δt: the result is the largest Δt
//!     found this way).
//!
//!
//! Both comparisons include `coupled-implicit` (the coupled supersystem by
//! the trapezoidal rule, Woodbury contact update; Newmark-like, so its Δt
//! search doubles from the limit too), and a fourth, larger deck: the
//! composite two-girder bridge (`two-girder.toml`, shell slab + frame
//! girders). In (b) the wall time is also split into setup (stepper build,
//! factorisations) and stepping. `cargo bench --bench table5 -- two`
//! runs only the configs whose name starts with `two`.
//!
//! Run: `cargo bench --bench table5` (a few minutes on one core).
//! Wall times are the fastest of repeated runs (about 0.5 s of runs each).

mod common;

use std::path::PathBuf;
use std::time::{Duration, Instant};
use vbi::config::schema::Method;
use vbi::config::Scenario;
use vbi::run::compare::{relative_l2, run_method, Comparison, MethodRun};
use vbi::run::MidspanHistory;

/// Each method is run until about this much wall time is spent (at least 3
/// runs), and the fastest run is kept [s].
const TIMING_BUDGET: f64 = 0.5;
/// Accuracy bar of comparison (b): relative L2 of the midspan deflection.
const BAR: f64 = 0.01;

fn scenario(config: &str, method: Method) -> Result<Scenario, Box<dyn std::error::Error>> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("configs")
        .join(config);
    let set = vec![format!("solver.method=\"{}\"", method.name())];
    let loaded = vbi::config::load(&path, &set)?;
    Ok(vbi::config::build_scenario(&loaded)?)
}

/// The scenario at another Δt over the same simulated time.
fn at_dt(mut s: Scenario, t_end: f64, dt: f64) -> Scenario {
    s.dt = dt;
    s.steps = (t_end / dt).ceil() as u64;
    s
}

fn error_at(
    config: &str,
    method: Method,
    t_end: f64,
    dt: f64,
    reference: &MidspanHistory,
) -> Result<f64, Box<dyn std::error::Error>> {
    let s = at_dt(scenario(config, method)?, t_end, dt);
    Ok(match vbi::run::midspan_history(&s) {
        Ok(h) => relative_l2(reference, &h),
        // A step that does not converge counts as failing the bar.
        Err(_) => f64::INFINITY,
    })
}

/// Largest Δt meeting the bar (see the module docs).
fn largest_dt(
    config: &str,
    method: Method,
    t_end: f64,
    limit: f64,
    reference: &MidspanHistory,
) -> Result<(f64, f64), Box<dyn std::error::Error>> {
    // Central difference: 0.999 × the limit at most (at the limit it is
    // marginally stable).
    let start = 0.999 * limit;
    let mut e = error_at(config, method, t_end, start, reference)?;
    let (mut lo, mut hi);
    if e <= BAR {
        if method == Method::Coupled {
            // Central difference cannot go past its limit.
            return Ok((start, e));
        }
        lo = (start, e);
        hi = None;
        // Doubling; stop once a run would have fewer than 20 steps.
        while t_end / (2.0 * lo.0) >= 20.0 {
            let dt = 2.0 * lo.0;
            e = error_at(config, method, t_end, dt, reference)?;
            if e <= BAR {
                lo = (dt, e);
            } else {
                hi = Some(dt);
                break;
            }
        }
    } else {
        hi = Some(start);
        let mut dt = start;
        loop {
            dt /= 2.0;
            e = error_at(config, method, t_end, dt, reference)?;
            if e <= BAR {
                lo = (dt, e);
                break;
            }
            hi = Some(dt);
        }
    }
    if let Some(mut hi) = hi {
        for _ in 0..8 {
            let mid = 0.5 * (lo.0 + hi);
            let e = error_at(config, method, t_end, mid, reference)?;
            if e <= BAR {
                lo = (mid, e);
            } else {
                hi = mid;
            }
        }
    }
    Ok(lo)
}

/// The run with a stable wall time: repeated, fastest kept.
fn timed(s: &Scenario) -> Result<MethodRun, Box<dyn std::error::Error>> {
    let once = run_method(s, 1)?.wall_time.as_secs_f64().max(1e-7);
    let repeats = ((TIMING_BUDGET / once).ceil() as usize).clamp(3, 5000);
    Ok(run_method(s, repeats)?)
}

fn ratio_line(c: &Comparison) -> String {
    let wall = |m: Method| {
        c.rows
            .iter()
            .find(|r| r.run.method == m)
            .map_or(f64::NAN, |r| r.run.wall_time.as_secs_f64())
    };
    let coupled = wall(Method::Coupled);
    format!(
        "coupled/uncoupled-full time ratio {:.3}, coupled/uncoupled-modal {:.3}, uncoupled-modal/uncoupled-full {:.3}",
        coupled / wall(Method::UncoupledFull),
        coupled / wall(Method::UncoupledModal),
        wall(Method::UncoupledModal) / wall(Method::UncoupledFull),
    )
}

/// Setup (stepper build) and stepping (every step, probe read) wall times,
/// each the fastest of repeats.
fn split_times(s: &Scenario) -> Result<(Duration, Duration), Box<dyn std::error::Error>> {
    let mut best = (Duration::MAX, Duration::MAX);
    let mut spent = 0.0;
    let mut runs = 0;
    while runs < 3 || (spent < TIMING_BUDGET && runs < 5000) {
        let t0 = Instant::now();
        let mut stepper = vbi::run::stepper_for(s)?;
        let t1 = Instant::now();
        let mut sum = 0.0;
        for _ in 0..=s.steps {
            stepper.advance()?;
            sum += s.model.probe.dynamic(stepper.snapshot()).0;
        }
        let t2 = Instant::now();
        std::hint::black_box(sum);
        best.0 = best.0.min(t1 - t0);
        best.1 = best.1.min(t2 - t1);
        spent += (t2 - t0).as_secs_f64();
        runs += 1;
    }
    Ok(best)
}

fn implicit_ratio_line(c: &Comparison) -> String {
    let wall = |m: Method| {
        c.rows
            .iter()
            .find(|r| r.run.method == m)
            .map_or(f64::NAN, |r| r.run.wall_time.as_secs_f64())
    };
    let implicit = wall(Method::CoupledImplicit);
    format!(
        "coupled-implicit/uncoupled-full time ratio {:.3}, coupled-implicit/uncoupled-modal {:.3}, coupled-implicit/coupled {:.3}",
        implicit / wall(Method::UncoupledFull),
        implicit / wall(Method::UncoupledModal),
        implicit / wall(Method::Coupled),
    )
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let only: Option<String> = common::args().into_iter().next();
    for config in [
        "example1-case2.toml",
        "example2.toml",
        "two-span-200.toml",
        "two-girder.toml",
    ] {
        if only.as_deref().is_some_and(|o| !config.starts_with(o)) {
            continue;
        }
        let base = scenario(config, Method::Coupled)?;
        let limit = base.stability.dt_max;
        let t_end = base.steps as f64 * base.dt;
        println!(
            "=== {config}: {} s simulated, central-difference limit {:.4e} s, {} modes, {} FE dofs",
            t_end,
            limit,
            base.model.problem.mode_count(),
            base.model
                .problem
                .fe
                .as_ref()
                .map_or(0, vbi::solver::uncoupled::FullModel::dof_count)
        );

        // (a) Same Δt.
        let mut runs = Vec::new();
        for m in Method::ALL {
            runs.push(timed(&at_dt(scenario(config, m)?, t_end, base.dt))?);
        }
        let same = Comparison::new(runs);
        println!("(a) all methods at the same dt (coupled's auto = 0.8 × limit):");
        print!("{}", same.table());
        println!("    {}", ratio_line(&same));

        // (b) Largest Δt within 1 % of the converged reference.
        let reference_dt = limit / 32.0;
        let reference = vbi::run::midspan_history(&at_dt(
            scenario(config, Method::UncoupledFull)?,
            t_end,
            reference_dt,
        ))?;
        let finer = vbi::run::midspan_history(&at_dt(
            scenario(config, Method::UncoupledFull)?,
            t_end,
            reference_dt / 2.0,
        ))?;
        println!(
            "(b) reference: uncoupled-full at dt = {reference_dt:.3e} s (L2 to dt/2: {:.2e}); bar {BAR}",
            relative_l2(&finer, &reference)
        );
        let mut runs: Vec<MethodRun> = Vec::new();
        for m in Method::ALL {
            let (dt, e) = largest_dt(config, m, t_end, limit, &reference)?;
            let run = timed(&at_dt(scenario(config, m)?, t_end, dt))?;
            println!(
                "    {:<16} largest dt {dt:.4e} s = {:.2} × limit, L2 vs reference {e:.3e}",
                m.name(),
                dt / limit
            );
            runs.push(run);
        }
        let fair = Comparison::new(runs);
        print!("{}", fair.table());
        println!("    {}", ratio_line(&fair));
        println!("    {}", implicit_ratio_line(&fair));
        for row in &fair.rows {
            let r = &row.run;
            let s = at_dt(scenario(config, r.method)?, t_end, r.dt);
            let (setup, stepping) = split_times(&s)?;
            println!(
                "    {:<16} setup {:>9.3} ms  stepping {:>9.3} ms  ({} steps, {:.3} µs/step)",
                r.method.name(),
                1e3 * setup.as_secs_f64(),
                1e3 * stepping.as_secs_f64(),
                r.steps,
                1e6 * stepping.as_secs_f64() / (r.steps + 1) as f64
            );
        }
        println!();
    }
    Ok(())
}
