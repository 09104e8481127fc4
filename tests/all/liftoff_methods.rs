//! Unilateral contact in the implicit and uncoupled methods (docs/liftoff.md):
//! each passes the closed-form checks the coupled method passes (harmonic
//! rigid road: bit-for-bit below the threshold, ballistic flight and impulse
//! balance above it; drop test), the four methods agree on Example 1 case 2
//! with a lifting wheel, each one's Δt order around contact events is
//! measured, and `vbi run --method` records the lift-off figures.

use crate::common;
use crate::liftoff::{
    convergence, drop_closed_form, force_per_amplitude, history, scenario_from, sprung_mass_config,
    steady, Sample, CT, DT, G, KT, LAMBDA, M, SPEED, STEPS,
};
use vbi::model::roughness::{RoughnessProfile, RoughnessSeries};
use vbi::solver::implicit::ImplicitStepper;
use vbi::solver::uncoupled::{IterationSettings, UncoupledStepper};
use vbi::solver::Stepper;

/// The methods decided by an end-of-step active-set loop.
const METHODS: [&str; 3] = ["coupled-implicit", "uncoupled-modal", "uncoupled-full"];

/// The sprung-mass config of `liftoff` solved by `method`.
fn config_for(method: &str, contact: &str, ct: f64) -> String {
    sprung_mass_config(contact, ct).replace(
        "[solver]\n",
        &format!("[solver]\nmethod = \"{method}\"\nrho_inf = 1.0\n"),
    )
}

fn sample(s: &vbi::solver::problem::Snapshot) -> Sample {
    assert!(!s.on_bridge[0], "the test must stay on the rigid approach");
    Sample {
        t: s.time,
        force: s.contact_force[0],
        z: s.z[0],
        z_dot: s.z_dot[0],
        z_ddot: s.z_ddot[0],
        in_contact: s.in_contact[0],
        gap: s.gap[0],
    }
}

/// `steps` states of the sprung mass on r = A sin 2πx/λ, solved by `method`.
fn ride(method: &str, test: &str, contact: &str, amplitude: f64, steps: usize) -> Vec<Sample> {
    let mut sc = scenario_from(test, &config_for(method, contact, CT));
    sc.model.problem.roughness =
        RoughnessProfile::from_series(&RoughnessSeries::sine(amplitude, LAMBDA, -160.0, 10.0));
    let mut stepper = vbi::run::stepper_for(&sc).expect("stepper");
    (0..steps)
        .map(|_| {
            stepper.advance().expect("step");
            sample(stepper.snapshot())
        })
        .collect()
}

#[test]
fn each_method_below_the_threshold_is_bilateral_bit_for_bit() {
    // 0.75 A*: the force stays compressive from the first step (`liftoff`).
    let a = 0.75 * M * G / force_per_amplitude();
    for method in METHODS {
        let bi = ride(
            method,
            &format!("lm_below_bi_{method}"),
            "bilateral",
            a,
            STEPS,
        );
        let uni = ride(
            method,
            &format!("lm_below_uni_{method}"),
            "unilateral",
            a,
            STEPS,
        );
        let min = bi.iter().map(|s| s.force).fold(f64::INFINITY, f64::min);
        eprintln!("{method}: 0.75 A*, smallest bilateral force {min:.3} N");
        assert!(min > 0.0);
        assert!(uni.iter().all(|s| s.in_contact), "{method}");
        for (b, u) in bi.iter().zip(&uni) {
            assert_eq!(b.force.to_bits(), u.force.to_bits(), "{method} t = {}", b.t);
            assert_eq!(b.z.to_bits(), u.z.to_bits(), "{method} t = {}", b.t);
        }
    }
}

#[test]
fn each_method_separates_at_the_threshold_and_flies_ballistic_above_it() {
    let a_star = M * G / force_per_amplitude();
    for method in METHODS {
        let separated = |a: f64, name: &str| {
            steady(&ride(method, name, "unilateral", a, STEPS))
                .iter()
                .filter(|s| !s.in_contact)
                .count()
        };
        let below = separated(0.99 * a_star, &format!("lm_099_{method}"));
        let above = separated(1.01 * a_star, &format!("lm_101_{method}"));
        eprintln!("{method}: steady steps separated: 0.99 A*: {below}, 1.01 A*: {above}");
        assert_eq!(below, 0, "{method}");
        assert!(above > 0, "{method}");

        let h = ride(
            method,
            &format!("lm_ballistic_{method}"),
            "unilateral",
            1.3 * a_star,
            STEPS,
        );
        let airborne: Vec<&Sample> = h.iter().filter(|s| !s.in_contact).collect();
        assert!(
            airborne.len() > 100,
            "{method}: {} airborne",
            airborne.len()
        );
        let worst = airborne
            .iter()
            .map(|s| (s.z_ddot + G).abs())
            .fold(0.0, f64::max);
        eprintln!(
            "{method}: {} airborne steps, max |z̈ + g| = {worst:.3e} m/s², max gap {:.3e} m",
            airborne.len(),
            h.iter().map(|s| s.gap).fold(0.0, f64::max)
        );
        // Round-off of a solve whose separated vehicle block is M alone
        // (implicit) or of a0 (z₊ − z) − a2 ż − z̈ with a0 = 4e6 s⁻² (Newmark).
        assert!(worst < 1e-8, "{method}: z̈ = −g while separated: {worst}");
        assert!(airborne.iter().all(|s| s.force == 0.0), "{method}");
        // Impulse balance over the last road periods, lift-offs and impacts
        // included: the trapezoidal rule integrates m z̈ = F − m g exactly,
        // Σ ½(Fₖ + Fₖ₊₁) Δt = m g T + m (ż_end − ż_start).
        let period = (LAMBDA / SPEED / DT).round() as usize;
        for periods in [1, 5] {
            let (a, b) = (h.len() - 1 - periods * period, h.len() - 1);
            let impulse: f64 = h[a..b]
                .iter()
                .zip(&h[a + 1..=b])
                .map(|(p, q)| 0.5 * (p.force + q.force) * DT)
                .sum();
            let weight = M * G * (b - a) as f64 * DT;
            let expected = weight + M * (h[b].z_dot - h[a].z_dot);
            let rel = (impulse / expected - 1.0).abs();
            eprintln!(
                "{method}, {periods} period(s): impulse {impulse:.9} N s, m g T + m Δż = \
                 {expected:.9} N s (rel {rel:.2e})"
            );
            // Round-off of the sums over ≤ 1000 steps: the recorded force
            // of the uncoupled methods is the image G(F) the vehicle state
            // was solved with, so their balance is exact too, whatever the
            // iteration's tolerance.
            assert!(rel < 1e-11, "{method}: impulse balance {rel}");
        }
    }
}

/// The drop test of `liftoff` by `method` at Δt: (impact time, contact
/// duration, rebound height above the touching point) of the first bounce.
fn drop_test(method: &str, dt: f64, gap: f64) -> (f64, f64, f64) {
    let text =
        config_for(method, "unilateral", 0.0).replace(&format!("dt = {DT}"), &format!("dt = {dt}"));
    let sc = scenario_from(&format!("lm_drop_{method}_{dt}"), &text);
    let p = &sc.model.problem;
    let ds = M * G / KT;
    // From static equilibrium (compression δ_s) up by δ_s + gap.
    let mut stepper: Box<dyn Stepper + '_> = match method {
        "coupled-implicit" => {
            let mut s = ImplicitStepper::new(p, dt, 1.0).expect("stepper");
            s.release_vehicle(0, ds + gap);
            Box::new(s)
        }
        "uncoupled-modal" => {
            let mut s = UncoupledStepper::modal(p, dt, IterationSettings::DEFAULT).expect("s");
            s.release_vehicle(0, ds + gap);
            Box::new(s)
        }
        _ => {
            let mut s = UncoupledStepper::full(p, dt, IterationSettings::DEFAULT).expect("s");
            s.release_vehicle(0, ds + gap);
            Box::new(s)
        }
    };
    let (mut impact, mut leave, mut apex) = (None, None, f64::NEG_INFINITY);
    let mut was = false;
    for _ in 0..((3.0 * (2.0 * gap / G).sqrt() + 1.0) / dt) as usize {
        stepper.advance().expect("step");
        let s = sample(stepper.snapshot());
        if s.in_contact && !was && impact.is_none() {
            impact = Some(s.t);
        }
        if !s.in_contact && was && leave.is_none() {
            leave = Some(s.t);
        }
        if leave.is_some() {
            // The unloaded tyre touches the flat road at z = 0.
            apex = apex.max(s.z);
            if s.in_contact {
                break;
            }
        }
        was = s.in_contact;
    }
    let (impact, leave) = (impact.expect("impact"), leave.expect("rebound"));
    (impact, leave - impact, apex)
}

#[test]
fn each_method_matches_the_drop_test_closed_form() {
    let gap = 0.05;
    let (t1, tc) = drop_closed_form(gap);
    for method in METHODS {
        let mut errors = Vec::new();
        for dt in [4e-4, 2e-4, 1e-4] {
            let (impact, contact, rebound) = drop_test(method, dt, gap);
            eprintln!(
                "{method} dt {dt:.0e}: impact {impact:.6} s (closed form {t1:.6}), contact \
                 {contact:.6} s ({tc:.6}), rebound {rebound:.6e} m ({gap:.6e})"
            );
            // The first state in contact is the first grid time past t₁.
            assert!(
                impact >= t1 && impact - t1 <= dt,
                "{method}: impact {impact} vs {t1}"
            );
            assert!(
                (contact - tc).abs() <= 2.0 * dt,
                "{method}: contact {contact} vs {tc}"
            );
            errors.push((rebound / gap - 1.0).abs());
        }
        let orders: Vec<f64> = errors.windows(2).map(|p| (p[0] / p[1]).log2()).collect();
        eprintln!("{method}: rebound height relative errors {errors:?}, orders {orders:?}");
        assert!(
            errors[2] < 0.01,
            "{method}: rebound within 1 % at dt = 1e-4"
        );
    }
}

/// The midspan deflection history and separation count of Example 1 case 2
/// with a unilateral bar, by `method` at Δt, with `modes` bridge modes.
fn example1_case2(method: &str, dt: f64, modes: usize) -> (Vec<f64>, usize) {
    let (_, sc) = common::scenario(
        "example1-case2.toml",
        &[
            "vehicles.0.contact=\"unilateral\"",
            &format!("solver.method=\"{method}\""),
            &format!("solver.dt={dt:e}"),
            &format!("bridge.modes={modes}"),
        ],
    );
    let (w, events) = history(&sc);
    (w, events.len())
}

/// ‖a − b‖ / ‖b‖ over two histories on one grid.
fn rel_l2(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let diff: f64 = a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum();
    let norm: f64 = b.iter().map(|y| y * y).sum();
    (diff / norm).sqrt()
}

#[test]
fn the_four_methods_agree_on_example1_case2_unilateral() {
    // The config keeps 10 of the beam's 40 modes; `uncoupled-full` solves
    // the FE model itself, i.e. all 40, whose higher modes make the bar
    // chatter differently (25 separations instead of 39, the same with
    // `coupled-implicit` at 40 modes): its count is compared on that model.
    let dt = 1.25e-5;
    let (reference, separations) = example1_case2("coupled", dt, 10);
    let (all_modes, separations_all) = example1_case2("coupled-implicit", dt, 40);
    eprintln!(
        "coupled: {separations} separations at dt {dt:e} (10 modes); coupled-implicit with all \
         40 modes: {separations_all}"
    );
    assert!(separations > 0);
    for method in METHODS {
        let (w, n) = example1_case2(method, dt, 10);
        let rel = rel_l2(&w, &reference);
        let (expected, rel_same_model) = if method == "uncoupled-full" {
            (separations_all, rel_l2(&w, &all_modes))
        } else {
            (separations, rel)
        };
        eprintln!(
            "{method}: rel L2 of midspan w vs coupled {rel:.3e} (vs the same model \
             {rel_same_model:.3e}), {n} separations (expected {expected})"
        );
        assert!(rel < 1e-3, "{method}: rel L2 {rel}");
        assert!(rel_same_model < 1e-3, "{method}: rel L2 {rel_same_model}");
        assert!(
            n.abs_diff(expected) <= 2,
            "{method}: {n} vs {expected} separations"
        );
    }
}

#[test]
fn each_method_converges_with_dt_through_contact_events() {
    for method in METHODS {
        let set = format!("solver.method=\"{method}\"");
        let (errors, orders) = convergence(
            "example1-case2.toml",
            &["vehicles.0.contact=\"unilateral\"", &set],
            1e-4,
        );
        let mean = (errors[0] / errors[3]).log2() / 3.0;
        eprintln!("{method}: unilateral errors {errors:?}, orders {orders:?}, mean {mean:.2}");
        // As for the coupled method: events land on the step grid, so the
        // orders are irregular; the mean over three halvings is first order.
        assert!(mean >= 1.0, "{method}: orders {orders:?}");
    }
}

#[test]
fn vbi_run_records_liftoff_for_the_implicit_and_uncoupled_methods() {
    let dir = common::scratch("liftoff_methods_cli");
    let config = common::config_path("liftoff-rough.toml");
    let config = config.to_str().expect("utf-8 path");
    for method in ["coupled-implicit", "uncoupled-modal"] {
        let out = format!("{method}.mcap");
        let o = common::vbi(
            &[
                "run",
                config,
                "-o",
                out.as_str(),
                "--method",
                method,
                "--json",
            ],
            &dir,
        );
        assert!(o.status.success(), "{method}: {}", common::stderr(&o));
        let json: serde_json::Value = serde_json::from_slice(&o.stdout).expect("json");
        eprintln!(
            "{method}: dt {} s, separations {}, airborne {} s",
            json["dt"], json["separations"], json["airborne_time"]
        );
        assert!(
            json["separations"].as_u64().expect("separations") > 0,
            "{method}"
        );
        assert_eq!(json["tensile_contacts"], 0, "{method}");
        assert!(json["airborne_time"].as_f64().expect("airborne") > 0.0);
        let info = common::vbi(&["info", &out], &dir);
        let text = String::from_utf8_lossy(&info.stdout).into_owned();
        assert!(
            text.lines()
                .any(|l| l.trim_start().starts_with("separations") && l.contains("first at t =")),
            "{method}: {text}"
        );
    }
}

#[test]
fn implicit_and_uncoupled_unilateral_steps_allocate_nothing() {
    for method in METHODS {
        for config in ["example1-case2.toml", "liftoff-rough.toml"] {
            let set = format!("solver.method=\"{method}\"");
            let (_, sc) = common::scenario(config, &["vehicles.0.contact=\"unilateral\"", &set]);
            let mut stepper = vbi::run::stepper_for(&sc).expect("stepper");
            stepper.advance().expect("step");
            stepper.advance().expect("step");
            let before = crate::alloc::allocations();
            let mut separated = 0;
            for _ in 0..sc.steps {
                stepper.advance().expect("step");
                separated += stepper
                    .snapshot()
                    .in_contact
                    .iter()
                    .filter(|c| !**c)
                    .count();
            }
            let after = crate::alloc::allocations();
            assert!(
                separated > 0,
                "{method} {config}: the counted steps separate"
            );
            assert_eq!(after - before, 0, "{method} {config}: allocations");
        }
    }
}

/// The Δt study a user runs: `vbi run` at Δt₀, Δt₀/2, Δt₀/4 and a reference
/// at Δt₀/16, each compared with `vbi diff --json` on the midspan
/// deflection (the coarse run's samples against the reference interpolated
/// to them). Quarter car on ISO class D at 30 m/s, unilateral, every method.
#[test]
fn dt_convergence_through_vbi_diff_for_every_method() {
    let dir = common::scratch("liftoff_methods_diff");
    let config = common::config_path("liftoff-rough.toml");
    let config = config.to_str().expect("utf-8 path");
    let dt0 = 1.6e-3;
    for method in [
        "coupled",
        "coupled-implicit",
        "uncoupled-modal",
        "uncoupled-full",
    ] {
        let run = |divisor: u32| {
            let out = format!("{method}-{divisor}.mcap");
            let dt = format!("solver.dt={}", dt0 / f64::from(divisor));
            let o = common::vbi(
                &[
                    "run", config, "-o", &out, "--method", method, "--set", &dt, "--json",
                ],
                &dir,
            );
            assert!(
                o.status.success(),
                "{method} /{divisor}: {}",
                common::stderr(&o)
            );
            let json: serde_json::Value = serde_json::from_slice(&o.stdout).expect("json");
            assert!(json["separations"].as_u64().expect("separations") > 0);
            out
        };
        let reference = run(16);
        let errors: Vec<f64> = [1, 2, 4]
            .into_iter()
            .map(|divisor| {
                let coarse = run(divisor);
                let o = common::vbi(
                    &[
                        "diff",
                        &coarse,
                        &reference,
                        "--topic",
                        "/bridge/midspan",
                        "--field",
                        "displacement",
                        "--json",
                    ],
                    &dir,
                );
                assert!(
                    o.status.code().is_some_and(|c| c <= 1),
                    "{}",
                    common::stderr(&o)
                );
                let json: serde_json::Value = serde_json::from_slice(&o.stdout).expect("json");
                let field = json["fields"]
                    .as_array()
                    .expect("fields")
                    .iter()
                    .find(|f| f["field"] == "displacement")
                    .expect("displacement compared")
                    .clone();
                field["max_abs_diff"].as_f64().expect("max_abs_diff")
            })
            .collect();
        let orders: Vec<f64> = errors.windows(2).map(|p| (p[0] / p[1]).log2()).collect();
        let mean = (errors[0] / errors[2]).log2() / 2.0;
        eprintln!("{method}: vbi diff max |Δw| {errors:?} m, orders {orders:?}, mean {mean:.2}");
        assert!(
            errors.iter().all(|e| *e > 0.0 && e.is_finite()),
            "{errors:?}"
        );
        assert!(mean >= 1.0, "{method}: orders {orders:?}");
    }
}
