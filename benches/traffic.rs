//! Random traffic: cost follows the vehicles on the bridge.
//!
//! A 1-hour, 2-lane traffic of about 1,000 vehicles (configs/traffic-two-lane.toml
//! with 500 vehicles/h per lane) on the 30 m beam, stepped by `coupled` with
//! only the vehicles near the deck in the supersystem, against the same
//! vehicles all kept active for the whole run (timed over the first steps
//! and extrapolated: every step of that run costs the same).
//!
//!     cargo bench --bench traffic
//!
//! Figures: `step/traffic/active`, `step/traffic/all-active` [µs/step] and
//! the wall time of the whole hour; `step/traffic/uncoupled-modal/active`,
//! the same hour stepped by `uncoupled-modal` with the active set; and
//! `events/<method>`: what the joins and leaves cost (each builds the
//! method's stepper for the new set), as a share of the hour, for every
//! method.

use std::time::Instant;

/// The hour of traffic, with `extra` overrides.
fn hour(extra: &[&str]) -> vbi::config::Scenario {
    let path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/traffic-two-lane.toml");
    let overrides: Vec<String> = [
        "traffic.duration=3600.0",
        "traffic.lanes.0.flow=500.0",
        "traffic.lanes.1.flow=500.0",
    ]
    .iter()
    .chain(extra)
    .map(|s| s.to_string())
    .collect();
    let loaded = match vbi::config::load(&path, &overrides) {
        Ok(l) => l,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    match vbi::config::build_scenario(&loaded) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    }
}

fn main() {
    let t0 = Instant::now();
    let scenario = hour(&[]);
    let build = t0.elapsed();
    let Some(traffic) = scenario.model.traffic.as_ref() else {
        eprintln!("not a traffic config");
        std::process::exit(2);
    };
    let n = traffic.generated.len();
    let contacts = scenario.model.problem.contact_count();
    println!(
        "traffic: {n} vehicles ({contacts} contacts), {} steps of dt = {:.3e} s ({:.0} s simulated), \
         at most {} vehicles at once; config built in {:.2} s",
        scenario.steps,
        scenario.dt,
        scenario.steps as f64 * scenario.dt,
        traffic.max_active(scenario.dt),
        build.as_secs_f64()
    );

    let t0 = Instant::now();
    let history = match vbi::run::midspan_history(&scenario) {
        Ok(h) => h,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    };
    let active = t0.elapsed().as_secs_f64();
    let per_step_active = active / (scenario.steps + 1) as f64;
    println!(
        "step/traffic/active: {:.3} µs/step, whole hour {active:.2} s (max |w| = {:.4e} m)",
        per_step_active * 1e6,
        history.peaks.max_dynamic
    );

    // Every vehicle active from t = 0: timed over the first steps.
    let t0 = Instant::now();
    let mut all = match vbi::run::stepper_for(&scenario) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(1);
        }
    };
    let setup = t0.elapsed().as_secs_f64();
    let t0 = Instant::now();
    let mut steps = 0u64;
    let mut checksum = 0.0;
    while steps < 20_000 && (steps < 20 || t0.elapsed().as_secs_f64() < 20.0) {
        if all.advance().is_err() {
            break;
        }
        checksum += scenario.model.probe.dynamic(all.snapshot()).0;
        steps += 1;
    }
    let per_step_all = t0.elapsed().as_secs_f64() / steps as f64;
    let hour_all = per_step_all * (scenario.steps + 1) as f64 + setup;
    println!(
        "step/traffic/all-active: {:.1} µs/step over {steps} steps (setup {setup:.2} s), \
         whole hour ≈ {hour_all:.0} s extrapolated (checksum {checksum:.3e})",
        per_step_all * 1e6
    );
    println!(
        "speed-up of the active set: {:.0}×",
        per_step_all / per_step_active
    );

    // Joins and leaves: each builds a stepper for the new set (the steps
    // between allocate nothing); timed here apart from the steps.
    for method in [
        "coupled",
        "coupled-implicit",
        "uncoupled-modal",
        "uncoupled-full",
    ] {
        let set = format!("solver.method=\"{method}\"");
        let dt = format!("solver.dt={:e}", scenario.dt);
        let sc = hour(&[&set, &dt]);
        event_cost(method, &sc);
    }

    // The same hour by the uncoupled iteration, at the same Δt.
    let dt = format!("solver.dt={:e}", scenario.dt);
    let uncoupled = hour(&["solver.method=\"uncoupled-modal\"", &dt]);
    let t0 = Instant::now();
    match vbi::run::midspan_history(&uncoupled) {
        Ok(h) => {
            let wall = t0.elapsed().as_secs_f64();
            println!(
                "step/traffic/uncoupled-modal/active: {:.3} µs/step, whole hour {wall:.2} s, \
                 {:.2} iterations/step (max |w| = {:.4e} m)",
                wall / (uncoupled.steps + 1) as f64 * 1e6,
                h.mean_iterations().unwrap_or(0.0),
                h.peaks.max_dynamic
            );
        }
        Err(e) => {
            eprintln!("uncoupled-modal: {e}");
            std::process::exit(1);
        }
    }
}

/// Steps the hour of `scenario` with the active set, timing the stepper
/// builds at joins and leaves apart from the whole.
fn event_cost(method: &str, scenario: &vbi::config::Scenario) {
    use std::cell::Cell;
    let traffic = scenario.model.traffic.as_ref().expect("traffic");
    let (builds, build_time) = (Cell::new(0u64), Cell::new(0.0f64));
    let builder: &vbi::solver::active::BuildStepper<'_> = &|p, k| {
        let t0 = Instant::now();
        let s = vbi::run::active_stepper(scenario, p, k);
        build_time.set(build_time.get() + t0.elapsed().as_secs_f64());
        builds.set(builds.get() + 1);
        s
    };
    let t0 = Instant::now();
    let mut checksum = 0.0;
    let result = vbi::solver::active::step_active(
        &scenario.model.problem,
        traffic,
        scenario.dt,
        scenario.steps,
        builder,
        &mut |view| {
            checksum += view.full.q.first().copied().unwrap_or(0.0);
            std::ops::ControlFlow::Continue(())
        },
    );
    let wall = t0.elapsed().as_secs_f64();
    if let Err(e) = result {
        eprintln!("{method}: step {}: {}", e.step, e.error);
        std::process::exit(1);
    }
    let (n, t) = (builds.get(), build_time.get());
    println!(
        "events/{method}: {n} stepper builds (joins and leaves), {:.1} µs each, {:.3} s of the \
         {wall:.2} s hour = {:.2} % (checksum {checksum:.3e})",
        t / n.max(1) as f64 * 1e6,
        t,
        100.0 * t / wall
    );
}
