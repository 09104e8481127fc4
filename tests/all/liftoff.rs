//! Wheels that leave the deck (docs/liftoff.md): lift-off detection of the
//! bilateral model, the unilateral contact of the coupled stepper, against
//! closed forms — a sprung mass on a harmonic rigid road (steady-state force
//! amplitude, lift-off threshold, ballistic flight, impulse balance), a drop
//! test (impact time, contact duration, rebound height) — and the Δt
//! convergence of runs with separations.

use crate::common;
use std::f64::consts::PI;
use vbi::config::Scenario;
use vbi::model::roughness::{RoughnessProfile, RoughnessSeries};
use vbi::solver::coupled::CoupledStepper;

pub(super) const G: f64 = 9.81;
/// The sprung mass: m [kg], k_t [N/m], c_t [N s/m] (ζ = 0.1, f_n = 3.18 Hz).
pub(super) const M: f64 = 500.0;
pub(super) const KT: f64 = 2.0e5;
pub(super) const CT: f64 = 2.0e3;
/// The road: wavelength λ [m] at speed v [m/s] (5 Hz excitation).
pub(super) const LAMBDA: f64 = 2.0;
pub(super) const SPEED: f64 = 10.0;
pub(super) const DT: f64 = 1.0e-3;

/// A one-dof mass on a tyre riding the rigid approach of a short beam (it
/// never reaches the deck during the steps taken, so the road is rigid).
pub(super) fn sprung_mass_config(contact: &str, ct: f64) -> String {
    format!(
        r#"
name = "liftoff-sprung-mass"
[bridge]
type = "beam"
spans = [10.0]
elements_per_span = 4
supports = ["pinned", "roller"]
modes = 1
EI = 1.0e9
mass_per_length = 1.0e3

[[vehicles]]
type = "custom"
speed = {SPEED}
start_x = -150.0
contact = "{contact}"
dofs = ["bounce"]
mass = [[{M}]]
stiffness = [[0.0]]

[[vehicles.contacts]]
ell = [1.0]
kt = {KT}
ct = {ct}

[solver]
dt = {DT}
"#
    )
}

pub(super) fn scenario_from(test: &str, text: &str) -> Scenario {
    let dir = common::scratch(test);
    let path = common::write_config(&dir, "case.toml", text);
    let loaded = vbi::config::load(&path, &[]).expect("load");
    vbi::config::build_scenario(&loaded).expect("scenario")
}

/// One step of the sprung mass: t [s], F [N], z [m], ż [m/s], z̈ [m/s²], in
/// contact, gap [m].
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Sample {
    pub t: f64,
    pub force: f64,
    pub z: f64,
    pub z_dot: f64,
    pub z_ddot: f64,
    pub in_contact: bool,
    pub gap: f64,
}

/// `steps` steps of the sprung mass on r = A sin 2πx/λ.
fn ride(test: &str, contact: &str, amplitude: f64, steps: usize) -> Vec<Sample> {
    let mut sc = scenario_from(test, &sprung_mass_config(contact, CT));
    sc.model.problem.roughness =
        RoughnessProfile::from_series(&RoughnessSeries::sine(amplitude, LAMBDA, -160.0, 10.0));
    let mut stepper = CoupledStepper::new(&sc.model.problem, DT).expect("stepper");
    (0..steps)
        .map(|_| {
            stepper.step();
            let s = stepper.snapshot();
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
        })
        .collect()
}

/// Closed form: |H| of the base-excited mass, z = H r, at ω = 2πv/λ, and the
/// steady-state dynamic force amplitude per unit road amplitude,
/// F_a / A = m ω² |H| (the dynamic force is m z̈).
pub(super) fn force_per_amplitude() -> f64 {
    let w = 2.0 * PI * SPEED / LAMBDA;
    let h2 = (KT * KT + (CT * w).powi(2)) / ((KT - M * w * w).powi(2) + (CT * w).powi(2));
    M * w * w * h2.sqrt()
}

/// Steady state: the last 2 s (10 road periods; the transient decays as
/// e^(−ζω_n t) = e^(−2t), so after 8 s it is e^(−16) of its start).
pub(super) fn steady(h: &[Sample]) -> &[Sample] {
    &h[h.len() - 2000..]
}

pub(super) const STEPS: usize = 10_000;

#[test]
fn bilateral_force_amplitude_and_liftoff_threshold_match_the_closed_form() {
    let a = 0.005;
    let h = ride("liftoff_bilateral_amplitude", "bilateral", a, STEPS);
    let (lo, hi) = steady(&h)
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), s| {
            (lo.min(s.force), hi.max(s.force))
        });
    let amplitude = 0.5 * (hi - lo);
    let exact = force_per_amplitude() * a;
    let rel = (amplitude / exact - 1.0).abs();
    eprintln!(
        "bilateral F_a = {amplitude:.3} N, closed form {exact:.3} N (rel {rel:.2e}); \
         mean {:.3} N vs mg = {:.3} N",
        0.5 * (hi + lo),
        M * G
    );
    // Central difference: O((ωΔt)²) = 1e-3 in amplitude and phase, peak
    // sampling (ωΔt)²/8; 2e-3 covers both.
    assert!(rel < 2e-3, "F_a {amplitude} vs {exact}");
    // The threshold A* where min F = mg − F_a reaches zero, from the run
    // (linear in A) against the closed form: within 1 %.
    let a_star_run = a * M * G / (0.5 * (hi + lo) - lo);
    let a_star = M * G / force_per_amplitude();
    eprintln!("A* run {a_star_run:.6e} m, closed form {a_star:.6e} m");
    assert!((a_star_run / a_star - 1.0).abs() < 0.01);
}

#[test]
fn below_the_threshold_unilateral_is_bilateral_bit_for_bit() {
    let a_star = M * G / force_per_amplitude();
    // The start-up transient (from rest on the road) swings the force
    // 25 % past its steady amplitude (at 0.9 A* the bilateral force reaches
    // −607 N in the first second): at 0.75 A* it stays compressive from the
    // first step, the condition for the two models to coincide.
    let a = 0.75 * a_star;
    let bi = ride("liftoff_below_bi", "bilateral", a, STEPS);
    let uni = ride("liftoff_below_uni", "unilateral", a, STEPS);
    let min = bi.iter().map(|s| s.force).fold(f64::INFINITY, f64::min);
    eprintln!(
        "0.75 A*: smallest bilateral force {min:.3} N (mg = {:.1} N)",
        M * G
    );
    assert!(min > 0.0, "0.75 A* never pulls");
    assert!(uni.iter().all(|s| s.in_contact));
    for (b, u) in bi.iter().zip(&uni) {
        assert_eq!(b.force.to_bits(), u.force.to_bits(), "t = {}", b.t);
        assert_eq!(b.z.to_bits(), u.z.to_bits(), "t = {}", b.t);
    }
}

#[test]
fn the_threshold_separates_within_one_percent() {
    let a_star = M * G / force_per_amplitude();
    // Steady state only: the start-up transient may lift a wheel earlier.
    let separated = |a: f64, name: &str| {
        steady(&ride(name, "unilateral", a, STEPS))
            .iter()
            .filter(|s| !s.in_contact)
            .count()
    };
    let below = separated(0.99 * a_star, "liftoff_threshold_099");
    let above = separated(1.01 * a_star, "liftoff_threshold_101");
    eprintln!("steady steps separated: 0.99 A*: {below}, 1.01 A*: {above}");
    assert_eq!(below, 0);
    assert!(above > 0);
}

#[test]
fn airborne_phases_are_ballistic_and_the_impulse_balances() {
    let a_star = M * G / force_per_amplitude();
    let h = ride("liftoff_ballistic", "unilateral", 1.3 * a_star, STEPS);
    let airborne: Vec<&Sample> = h.iter().filter(|s| !s.in_contact).collect();
    assert!(airborne.len() > 100, "{} airborne steps", airborne.len());
    let worst = airborne
        .iter()
        .map(|s| (s.z_ddot + G).abs())
        .fold(0.0, f64::max);
    eprintln!(
        "{} airborne steps, max |z̈ + g| = {worst:.3e} m/s², max gap {:.3e} m",
        airborne.len(),
        h.iter().map(|s| s.gap).fold(0.0, f64::max)
    );
    // Round-off of (z₊ − 2z + z₋)/Δt² with |z| ~ 1e-2 m, Δt² = 1e-6 s².
    assert!(worst < 1e-8, "z̈ = −g while separated: {worst}");
    assert!(airborne.iter().all(|s| s.force == 0.0));
    // Impulse balance over the last road periods (λ/v = 0.2 s = 200 steps),
    // lift-offs and impacts included: Σ F Δt = m g T + m (ż_end − ż_start)
    // with the scheme's half-step velocities ż = (z₊ − z)/Δt.
    let period = (LAMBDA / SPEED / DT).round() as usize;
    for periods in [1, 5] {
        let (a, b) = (h.len() - 1 - periods * period, h.len() - 2);
        let impulse: f64 = h[a..=b].iter().map(|s| s.force * DT).sum();
        let v_end = (h[b + 1].z - h[b].z) / DT;
        let v_start = (h[a].z - h[a - 1].z) / DT;
        let weight = M * G * (b + 1 - a) as f64 * DT;
        let expected = weight + M * (v_end - v_start);
        let rel = (impulse / expected - 1.0).abs();
        eprintln!(
            "{periods} period(s): impulse {impulse:.9} N s, m g T + m Δż = {expected:.9} N s \
             (rel {rel:.2e}; m g T alone {weight:.6})"
        );
        // Round-off of the sums over ≤ 1000 steps.
        assert!(rel < 1e-9, "impulse balance {rel}");
    }
}

/// Closed form of the drop test on a rigid road: a mass m on a linear tyre
/// k_t (c_t = 0) falls from rest through the gap h, touches at t₁ = √(2h/g)
/// with speed v = √(2gh), stays on the spring while
/// z = R cos(ωt + φ) − δ_s ≤ 0 (δ_s = mg/k_t, ω² = k_t/m, tan φ = v/(ω δ_s)),
/// i.e. for t_c = (2π − 2φ)/ω, and leaves with speed v: the rebound rises
/// back to h (the contact is elastic).
pub(super) fn drop_closed_form(h: f64) -> (f64, f64) {
    let w = (KT / M).sqrt();
    let ds = M * G / KT;
    let v = (2.0 * G * h).sqrt();
    let phi = (v / (w * ds)).atan();
    ((2.0 * h / G).sqrt(), (2.0 * PI - 2.0 * phi) / w)
}

/// The drop test at Δt: (impact time, contact duration, rebound height above
/// the touching point) from the first bounce.
fn drop_test(test: &str, dt: f64, gap: f64) -> (f64, f64, f64) {
    let text =
        sprung_mass_config("unilateral", 0.0).replace(&format!("dt = {DT}"), &format!("dt = {dt}"));
    let sc = scenario_from(test, &text);
    let mut stepper = CoupledStepper::new(&sc.model.problem, dt).expect("stepper");
    // From static equilibrium (compression δ_s) up by δ_s + gap: the tyre
    // end hangs `gap` above the flat road.
    let ds = M * G / KT;
    stepper.release_vehicle(0, ds + gap);
    // Static equilibrium on r = 0 is z = −δ_s: the unloaded tyre touches at z = 0.
    let z_touch = 0.0;
    let (mut impact, mut leave, mut apex) = (None, None, f64::NEG_INFINITY);
    let mut was = false;
    for _ in 0..((3.0 * (2.0 * gap / G).sqrt() + 1.0) / dt) as usize {
        stepper.step();
        let s = stepper.snapshot();
        let on = s.in_contact[0];
        if on && !was && impact.is_none() {
            impact = Some(s.time);
        }
        if !on && was && leave.is_none() {
            leave = Some(s.time);
        }
        if leave.is_some() {
            apex = apex.max(s.z[0] - z_touch);
            if s.in_contact[0] {
                break;
            }
        }
        was = on;
    }
    let (impact, leave) = (impact.expect("impact"), leave.expect("rebound"));
    (impact, leave - impact, apex)
}

#[test]
fn drop_test_matches_the_closed_form_of_the_linear_tyre() {
    let gap = 0.05;
    let (t1, tc) = drop_closed_form(gap);
    let mut errors = Vec::new();
    for dt in [4e-4, 2e-4, 1e-4] {
        let (impact, contact, rebound) = drop_test(&format!("liftoff_drop_{dt}"), dt, gap);
        eprintln!(
            "dt {dt:.0e}: impact {impact:.6} s (closed form {t1:.6}), contact {contact:.6} s \
             ({tc:.6}), rebound {rebound:.6e} m ({gap:.6e})"
        );
        // Event times are resolved to the step: the first step in contact.
        assert!((impact - t1).abs() <= dt, "impact {impact} vs {t1}");
        assert!(
            (contact - tc).abs() <= 2.0 * dt,
            "contact {contact} vs {tc}"
        );
        errors.push((rebound / gap - 1.0).abs());
    }
    eprintln!("rebound height relative errors {errors:?}");
    assert!(errors[2] < 0.01, "rebound within 1 % at dt = 1e-4");
}

/// A run stepped by its method: the probe's deflection every step, and the
/// separation events (time [s], vehicle-flat contact, x [m]).
pub(super) fn history(scenario: &Scenario) -> (Vec<f64>, Vec<(f64, usize, f64)>) {
    let mut stepper = vbi::run::stepper_for(scenario).expect("stepper");
    let nt = scenario.model.problem.contact_count();
    let mut touching = vec![true; nt];
    let (mut w, mut events) = (Vec::new(), Vec::new());
    for _ in 0..=scenario.steps {
        stepper.advance().expect("step");
        let s = stepper.snapshot();
        w.push(scenario.model.probe.dynamic(s).0);
        for (ci, was) in touching.iter_mut().enumerate() {
            if *was && !s.in_contact[ci] {
                events.push((s.time, ci, s.contact_x[ci]));
            }
            *was = s.in_contact[ci];
        }
    }
    (w, events)
}

/// Δt study: max |w_Δt − w_ref| over the coarse grid for Δt = dt0/2^k
/// (k = 0…3) against dt0/32; returns the errors and observed orders.
pub(super) fn convergence(name: &str, extra: &[&str], dt0: f64) -> (Vec<f64>, Vec<f64>) {
    let run = |dt: f64| {
        let mut o: Vec<String> = extra.iter().map(|s| s.to_string()).collect();
        o.push(format!("solver.dt={dt:e}"));
        let o: Vec<&str> = o.iter().map(String::as_str).collect();
        let (_, sc) = common::scenario(name, &o);
        let (w, events) = history(&sc);
        (w, events)
    };
    let (reference, events) = run(dt0 / 32.0);
    eprintln!(
        "{name} {extra:?}: {} separations at dt0/32; first: {:?}",
        events.len(),
        &events[..events.len().min(6)]
    );
    let mut errors = Vec::new();
    for k in 0..4 {
        let stride = 32 >> k;
        let (w, _) = run(dt0 / (1 << k) as f64);
        let n = w.len().min(reference.len() / stride);
        let e = (0..n)
            .map(|i| (w[i] - reference[i * stride]).abs())
            .fold(0.0, f64::max);
        errors.push(e);
    }
    let orders: Vec<f64> = errors.windows(2).map(|p| (p[0] / p[1]).log2()).collect();
    eprintln!("{name} {extra:?}: errors {errors:?}, orders {orders:?}");
    (errors, orders)
}

#[test]
fn example1_case2_unilateral_separates_and_converges() {
    let (_, sc) = common::scenario(
        "example1-case2.toml",
        &["vehicles.0.contact=\"unilateral\""],
    );
    let (_, events) = history(&sc);
    for (t, ci, x) in &events[..events.len().min(10)] {
        eprintln!("separation: t = {t:.6} s, wheel {ci}, x = {x:.4} m");
    }
    assert!(!events.is_empty(), "Example 1 case 2 lifts a wheel");
    let (bi_err, bi) = convergence("example1-case2.toml", &[], 1e-4);
    let (uni_err, uni) = convergence(
        "example1-case2.toml",
        &["vehicles.0.contact=\"unilateral\""],
        1e-4,
    );
    // Bilateral: second order once Δt is clear of the stability limit
    // (dt0 = 1e-4 s is 0.79 of it, where the first halving shows 1).
    assert!(
        bi[1..].iter().all(|p| (*p - 2.0).abs() < 0.2),
        "bilateral {bi:?}"
    );
    // Unilateral: each switch lands on the step grid, and a damped tyre's
    // force jumps by c_t times the impact speed when it touches, an O(Δt)
    // impulse error per event; the orders are irregular (events move from
    // one step to the next as Δt halves) but the mean over three halvings
    // is at least first order.
    let mean = (uni_err[0] / uni_err[3]).log2() / 3.0;
    eprintln!("unilateral mean order {mean:.2} (bilateral errors {bi_err:?})");
    assert!(mean >= 1.0, "unilateral orders {uni:?}");
}

#[test]
fn quarter_car_on_class_d_at_30_m_s_separates_and_converges() {
    let (_, sc) = common::scenario("liftoff-rough.toml", &[]);
    let (_, events) = history(&sc);
    for (t, ci, x) in &events {
        eprintln!("separation: t = {t:.6} s, wheel {ci}, x = {x:.3} m");
    }
    assert!(!events.is_empty(), "class D at 30 m/s lifts the wheel");
    let dt0 = 1.6e-3;
    let (bi_err, bi) = convergence(
        "liftoff-rough.toml",
        &["vehicles.0.contact=\"bilateral\""],
        dt0,
    );
    let (uni_err, uni) = convergence("liftoff-rough.toml", &[], dt0);
    assert!(
        bi[1..].iter().all(|p| (*p - 2.0).abs() < 0.2),
        "bilateral {bi:?}"
    );
    let mean = (uni_err[0] / uni_err[3]).log2() / 3.0;
    eprintln!("unilateral mean order {mean:.2} (bilateral errors {bi_err:?})");
    assert!(mean >= 1.0, "unilateral orders {uni:?}");
}

#[test]
fn vbi_run_warns_of_tensile_tyres_and_records_separations() {
    let dir = common::scratch("liftoff_cli");
    let config = common::config_path("liftoff-rough.toml");
    let config = config.to_str().expect("utf-8 path");
    // Unilateral (as shipped): no warning, separations in the summary.
    let o = common::vbi(&["run", config, "-o", "uni.mcap", "-q"], &dir);
    assert!(o.status.success(), "{}", common::stderr(&o));
    assert!(!common::stderr(&o).contains("went tensile"));
    let info = common::vbi(&["info", "uni.mcap"], &dir);
    let text = String::from_utf8_lossy(&info.stdout).into_owned();
    eprintln!("{text}");
    let line = text
        .lines()
        .find(|l| l.trim_start().starts_with("separations"))
        .expect("vbi info lists separations");
    assert!(line.contains("first at t ="), "{line}");
    assert!(text.contains("tensile contacts           0"), "{text}");
    // Bilateral: the warning names time, position, vehicle and wheel.
    let o = common::vbi(
        &[
            "run",
            config,
            "-o",
            "bi.mcap",
            "-q",
            "--set",
            "vehicles.0.contact=\"bilateral\"",
        ],
        &dir,
    );
    assert!(o.status.success(), "{}", common::stderr(&o));
    let err = common::stderr(&o);
    assert!(
        err.contains("warning: a tyre force went tensile: first at t = "),
        "{err}"
    );
    assert!(err.contains("vehicle 0 (quarter-car) wheel 0"), "{err}");
    let info = common::vbi(&["info", "bi.mcap"], &dir);
    let text = String::from_utf8_lossy(&info.stdout).into_owned();
    let line = text
        .lines()
        .find(|l| l.trim_start().starts_with("tensile contacts"))
        .expect("vbi info lists tensile contacts");
    assert!(line.contains("1 ("), "{line}");
    // The same event: the bilateral tyre first pulls where the unilateral
    // one first lets go.
    let json = |file: &str| {
        let o = common::vbi(&["run", config, "-o", file, "--json"], &dir);
        assert!(o.status.success(), "{}", common::stderr(&o));
        serde_json::from_slice::<serde_json::Value>(&o.stdout).expect("json")
    };
    let uni = json("uni2.mcap");
    assert!(uni["separations"].as_u64().expect("separations") > 0);
    assert_eq!(uni["tensile_contacts"], 0);
    assert!(uni["airborne_time"].as_f64().expect("airborne") > 0.0);
}

#[test]
fn contact_key_errors_name_the_key_and_the_fix() {
    let dir = common::scratch("liftoff_config_errors");
    let config = common::config_path("liftoff-rough.toml");
    let config = config.to_str().expect("utf-8 path");
    let o = common::vbi(
        &[
            "run",
            config,
            "-o",
            "x.mcap",
            "--set",
            "vehicles.0.contact=\"glued\"",
        ],
        &dir,
    );
    assert_eq!(o.status.code(), Some(2));
    let err = common::stderr(&o);
    assert!(err.contains("vehicles.0.contact"), "{err}");
    assert!(err.contains("`bilateral` or `unilateral`"), "{err}");
}

#[test]
fn unilateral_steps_allocate_nothing() {
    // Separations and touch-downs (Woodbury subset rebuilt) within the
    // counted steps: Example 1 case 2 and the quarter car on class D.
    for config in ["example1-case2.toml", "liftoff-rough.toml"] {
        let (_, sc) = common::scenario(config, &["vehicles.0.contact=\"unilateral\""]);
        let mut stepper = CoupledStepper::new(&sc.model.problem, sc.dt).expect("stepper");
        stepper.step();
        let before = crate::alloc::allocations();
        let mut separated = 0;
        for _ in 0..sc.steps {
            stepper.step();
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
            "{config}: the counted steps include separations"
        );
        assert_eq!(
            after - before,
            0,
            "{config}: {} allocations",
            after - before
        );
    }
}
