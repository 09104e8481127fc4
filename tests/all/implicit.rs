//! `coupled-implicit`: the coupled supersystem by Newmark's average
//! acceleration and generalized-α with the Woodbury contact update. Second
//! order in Δt (ρ∞ = 1 and 0.8), agreement with the explicit `coupled` method,
//! the moving-force closed form at 10× the explicit limit, discrete energy of
//! time-invariant systems, numerical damping of generalized-α, the
//! accuracy-based `dt = "auto"`, allocation-free steps and the CLI.
//! Figures are printed (`--nocapture`).

use crate::alloc::allocations;
use crate::common;

use std::f64::consts::PI;
use std::process::Command;
use vbi::config::schema::Method;
use vbi::config::Scenario;
use vbi::model::vehicle::ContactLaw;
use vbi::run::compare::relative_l2;
use vbi::run::MidspanHistory;
use vbi::solver::implicit::time_step::{accuracy_step, STEPS_PER_PERIOD};
use vbi::solver::implicit::{AlphaParameters, ImplicitStepper};
use vbi::solver::problem::Problem;

// --- helpers ---

/// `config` with `method` (and ρ∞) built at its own dt, then moved to step
/// `dt` over the same simulated time.
fn scenario_at(config: &str, method: Method, rho_inf: f64, dt: f64, extra: &[&str]) -> Scenario {
    let mut overrides = vec![
        format!("solver.method=\"{}\"", method.name()),
        format!("solver.rho_inf={rho_inf}"),
    ];
    overrides.extend(extra.iter().map(|s| s.to_string()));
    let refs: Vec<&str> = overrides.iter().map(String::as_str).collect();
    let (_, mut s) = common::scenario(config, &refs);
    let t_end = s.steps as f64 * s.dt;
    s.dt = dt;
    s.steps = (t_end / dt).round() as u64;
    s
}

fn history(s: &Scenario) -> MidspanHistory {
    vbi::run::midspan_history(s).unwrap_or_else(|e| panic!("{}: {e}", s.model.name))
}

fn dt_max(config: &str) -> f64 {
    common::scenario(config, &[]).1.stability.dt_max
}

// --- convergence and agreement ---

#[test]
fn second_order_in_dt_for_both_variants() {
    // p = log2(‖w_h − w_h/2‖ / ‖w_h/2 − w_h/4‖) over the whole run (no
    // reference needed; the grids nest, so relative_l2 compares equal times).
    // Base steps: the asymptotic range starts once the highest modes that
    // ring through the run have a small accumulated phase error: Example 1
    // case 1's undamped ~1.5 kHz spring modes need limit/32, Example 2's 20
    // plate modes over its 4 s crossing limit/16 (at limit/2 … /8 its
    // measured p is 1.2–1.7, the pre-asymptotic mix of their phases).
    let cases: [(&str, f64); 4] = [
        ("example1-case1.toml", 32.0),
        ("example1-case2.toml", 8.0),
        ("quarter-car-rough.toml", 4.0),
        ("example2.toml", 16.0),
    ];
    println!(
        "config                   rho_inf  dt [s]     t_end [s]  d(h,h/2)   d(h/2,h/4)  order"
    );
    let mut orders = Vec::new();
    for (config, divisor) in cases {
        let h = dt_max(config) / divisor;
        for rho in [1.0, 0.8] {
            let runs: Vec<MidspanHistory> = [h, h / 2.0, h / 4.0]
                .iter()
                .map(|&dt| history(&scenario_at(config, Method::CoupledImplicit, rho, dt, &[])))
                .collect();
            let t_end = runs[0].time.last().copied().unwrap_or(0.0);
            let d1 = relative_l2(&runs[1], &runs[0]);
            let d2 = relative_l2(&runs[2], &runs[1]);
            let p = (d1 / d2).log2();
            println!(
                "{config:<24} {rho:>7} {h:>10.3e} {t_end:>9.3}  {d1:>9.3e}  {d2:>9.3e}  {p:>6.3}"
            );
            orders.push((config, rho, p));
        }
    }
    for (config, rho, p) in orders {
        // Second order: the error ratio of a halving is 4 (p = 2); 0.1
        // covers the next term of the error expansion at these steps.
        assert!((p - 2.0).abs() < 0.1, "{config} rho_inf {rho}: order {p}");
    }
}

#[test]
fn agrees_with_the_explicit_coupled_method_at_small_dt() {
    // Same modes, damping and contact model, two second-order integrators:
    // their midspan histories must agree to ≤ 1e-5 (relative L2) once both
    // resolve every mode, and the contact forces and vehicle states too.
    println!("config                   dt [s]      midspan L2  force max rel  force L2");
    let mut results = Vec::new();
    for (config, divisor) in [
        ("example1-case2.toml", 16.0),
        ("quarter-car-rough.toml", 32.0),
        ("example2.toml", 8.0),
    ] {
        let dt = dt_max(config) / divisor;
        let a = scenario_at(config, Method::Coupled, 1.0, dt, &[]);
        let b = scenario_at(config, Method::CoupledImplicit, 1.0, dt, &[]);
        let e = relative_l2(&history(&a), &history(&b));
        // The snapshots' contact forces over the run (same channels).
        let mut sa = vbi::run::stepper_for(&a).expect("coupled");
        let mut sb = vbi::run::stepper_for(&b).expect("implicit");
        let (mut num, mut den): (f64, f64) = (0.0, 0.0);
        let (mut num2, mut den2): (f64, f64) = (0.0, 0.0);
        for _ in 0..=a.steps {
            sa.advance().expect("step");
            sb.advance().expect("step");
            let (x, y) = (sa.snapshot(), sb.snapshot());
            assert_eq!(x.step, y.step);
            assert!((x.time - y.time).abs() < 1e-12);
            assert_eq!(x.on_bridge, y.on_bridge);
            for (f, g) in x.contact_force.iter().zip(&y.contact_force) {
                num = num.max((f - g).abs());
                den = den.max(f.abs());
                num2 += (f - g).powi(2);
                den2 += f * f;
            }
        }
        let force = num / den;
        let force_l2 = (num2 / den2).sqrt();
        println!("{config:<24} {dt:>10.3e}  {e:>10.3e}  {force:>10.3e}  {force_l2:>10.3e}");
        results.push((config, e, force, force_l2));
    }
    for (config, e, _force, force_l2) in results {
        assert!(e <= 1e-5, "{config}: midspan L2 {e}");
        // Contact forces (same snapshot fields): ≤ 1e-5 where the tyre modes
        // are soft. Example 1's lightly damped ~1.5 kHz spring modes ring
        // through the crossing and the two integrators' opposite period
        // errors (central difference −(ωΔt)²/24, trapezoidal +(ωΔt)²/12)
        // dephase that ringing by ~1 rad at limit/16: its force histories
        // differ by the ringing amplitude (12 % L2), the deflection does not.
        if !config.starts_with("example1") {
            assert!(force_l2 <= 1e-5, "{config}: contact force L2 {force_l2}");
        }
    }
}

// --- moving force at 10× the explicit limit ---

use common::fryba::{midspan as closed_form_midspan, EI, L, M, P};

#[test]
fn moving_force_matches_fryba_at_ten_times_the_explicit_limit() {
    // α = v/(2 f₁ L) (Frýba's speed parameter), 0.1 … 1.0.
    let omega1 = (PI / L).powi(2) * (EI / M).sqrt();
    let f1 = omega1 / (2.0 * PI);
    let static_mid = P * L.powi(3) / (48.0 * EI);
    println!("alpha  ×limit speed   steps  DAF implicit  DAF series  rel.diff   max err/max|w|");
    let mut results = Vec::new();
    for (alpha, times_limit) in [
        (0.1, 10.0),
        (0.2, 10.0),
        (0.3, 10.0),
        (0.5, 10.0),
        (0.75, 10.0),
        (1.0, 10.0),
        (1.0, 5.0),
    ] {
        let speed = alpha * 2.0 * f1 * L;
        assert!(speed > 0.0);
        let (_, mut sc) = common::scenario(
            "moving-force.toml",
            &[
                &format!("vehicles.0.speed={speed}"),
                "solver.tail=0",
                "solver.method=\"coupled-implicit\"",
            ],
        );
        sc.dt = times_limit * sc.stability.dt_max;
        sc.steps = (sc.model.crossing_time / sc.dt).floor() as u64;
        let h = history(&sc);
        let (mut max_err, mut max_ref): (f64, f64) = (0.0, 0.0);
        for (t, w) in h.time.iter().zip(&h.displacement) {
            let exact = -closed_form_midspan(speed, *t, 400);
            max_err = max_err.max((w - exact).abs());
            max_ref = max_ref.max(exact.abs());
        }
        let daf = h.peaks.max_dynamic / static_mid;
        let daf_ref = max_ref / static_mid;
        let rel = (daf - daf_ref).abs() / daf_ref;
        println!(
            "{alpha:>5} {times_limit:>6} {speed:>6.1} {:>7}  {daf:>12.5}  {daf_ref:>10.5}  {rel:>9.2e}  {:>9.2e}",
            sc.steps,
            max_err / max_ref
        );
        results.push((alpha, times_limit, rel, max_err / max_ref));
    }
    for (alpha, times_limit, rel, hist) in results {
        if alpha < 1.0 || times_limit <= 5.0 {
            // 0.5 %: the bar of the moving-force study for the DAF, here at
            // 10× the step central difference can take (5× at α = 1, where
            // 10× leaves 15 steps per crossing and misses it: 1.1 %).
            assert!(
                rel < 5e-3,
                "alpha {alpha} at {times_limit}× limit: DAF off by {rel}"
            );
            // The history carries the fundamental's period error
            // (ω₁Δt)²/12 = 0.33 % per period at 10× the limit, accumulated
            // over the crossing: ≤ 1.2 % of the peak, measured 0.7–1.0 %.
            assert!(hist < 1.2e-2, "alpha {alpha}: history off by {hist}");
        }
    }
}

// --- energy and numerical damping of time-invariant systems ---

/// A vehicle standing still on the bridge, every
/// damper removed: a time-invariant, conservative system.
fn standing_undamped(config: &str) -> Problem {
    let (_, sc) = common::scenario(config, &[]);
    let mut p = sc.model.problem;
    p.two_xi_omega.iter_mut().for_each(|c| *c = 0.0);
    let (x0, x1) = p.deck.x_range();
    for run in &mut p.traffic {
        run.velocity = 0.0;
        // 0.3 of the deck: off the two-span beam's middle support.
        run.start = x0 + 0.3 * (x1 - x0);
        run.vehicle.damping.fill(0.0);
        for c in &mut run.vehicle.contacts {
            if let ContactLaw::Tyre { ct, .. } = &mut c.law {
                *ct = 0.0;
            }
        }
    }
    p
}

/// ½ẏᵀẏ + ½Σω²y² + ½ŻᵀM_vŻ + ½ZᵀK_vZ − F_gᵀZ + Σ f²/2k_t (no tyre damping).
fn energy(p: &Problem, s: &vbi::solver::problem::Snapshot) -> f64 {
    let mut e = 0.0;
    for (j, w) in p.modal.omega().iter().enumerate() {
        e += 0.5 * (s.q_dot[j].powi(2) + (w * s.q[j]).powi(2));
    }
    let mut off = 0;
    let mut ci = 0;
    for run in &p.traffic {
        let v = &run.vehicle;
        let k = v.dof_count();
        let z = nalgebra::DVector::from_column_slice(&s.z[off..off + k]);
        let zd = nalgebra::DVector::from_column_slice(&s.z_dot[off..off + k]);
        e += 0.5 * zd.dot(&(&v.mass * &zd)) + 0.5 * z.dot(&(&v.stiffness * &z)) - v.gravity.dot(&z);
        for c in &v.contacts {
            if let ContactLaw::Tyre { kt, .. } = c.law {
                e += 0.5 * s.contact_force[ci].powi(2) / kt;
            }
            ci += 1;
        }
        off += k;
    }
    e
}

#[test]
fn trapezoidal_keeps_the_discrete_energy_over_1e5_steps() {
    // Released from the bar's equilibrium on a rigid road onto the undeformed
    // bridge, the system vibrates; Newmark's average acceleration conserves
    // E exactly for a linear time-invariant undamped system, so only
    // round-off may change it. Δt = the explicit limit (~10 steps per period
    // of the spring modes).
    for config in ["example1-case1.toml", "quarter-car-rough.toml"] {
        let p = standing_undamped(config);
        let dt = dt_max(config);
        let mut st = ImplicitStepper::new(&p, dt, 1.0).expect("stepper");
        st.step();
        let e0 = energy(&p, st.snapshot());
        let mut drift: f64 = 0.0;
        let mut kinetic: f64 = 0.0;
        for k in 1..=100_000 {
            st.step();
            let snap = st.snapshot();
            let e = energy(&p, snap);
            kinetic = kinetic.max(kinetic_energy(&p, snap));
            drift = drift.max((e - e0).abs());
            if k % 10_000 == 0 {
                println!("  {k:>6} steps: max |E − E0| = {drift:.3e} J, max KE {kinetic:.3e} J");
            }
        }
        // Relative to the energy exchanged (the largest kinetic energy): E0
        // itself is a small difference of gravity work and spring energy.
        let rel = drift / kinetic;
        println!("{config}: E0 = {e0:.6e} J, max |E − E0| / max KE over 1e5 steps = {rel:.2e}");
        // Round-off: ~√(1e5) steps × κ ε with κ ~ 1e3 is ~1e-11; a scheme error
        // would be O(Δt²) ≫ that.
        assert!(rel < 1e-11, "{config}: energy drift {rel}");
    }
}

/// ½ẏᵀẏ + ½ŻᵀM_vŻ.
fn kinetic_energy(p: &Problem, s: &vbi::solver::problem::Snapshot) -> f64 {
    let mut e = 0.5 * s.q_dot.iter().map(|v| v * v).sum::<f64>();
    let mut off = 0;
    for run in &p.traffic {
        let v = &run.vehicle;
        let k = v.dof_count();
        let zd = nalgebra::DVector::from_column_slice(&s.z_dot[off..off + k]);
        e += 0.5 * zd.dot(&(&v.mass * &zd));
        off += k;
    }
    e
}

/// Spectral radius of generalized-α's amplification matrix for the SDOF
/// ÿ + ω²y = 0 at Ω = ωΔt (state (d, Δt v, Δt² a)).
fn spectral_radius(params: AlphaParameters, big_omega: f64) -> f64 {
    let AlphaParameters {
        alpha_m,
        alpha_f,
        beta,
        gamma,
    } = params;
    let w2 = big_omega * big_omega;
    let mut amp = nalgebra::Matrix3::zeros();
    for col in 0..3 {
        let mut x = [0.0; 3];
        x[col] = 1.0;
        let (d0, v0, a0) = (x[0], x[1], x[2]);
        let d_star = d0 + v0 + (0.5 - beta) * a0;
        let v_star = v0 + (1.0 - gamma) * a0;
        let a1 = -(alpha_m * a0 + w2 * ((1.0 - alpha_f) * d_star + alpha_f * d0))
            / (1.0 - alpha_m + (1.0 - alpha_f) * beta * w2);
        amp[(0, col)] = d_star + beta * a1;
        amp[(1, col)] = v_star + gamma * a1;
        amp[(2, col)] = a1;
    }
    amp.complex_eigenvalues()
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max)
}

/// Per mode j: the amplitude of the oscillation about the static modal
/// deflection y_s (a point force P standing at `x`),
/// A_j = √((y_j − y_s)² + (ẏ_j/ω_j)²), which the exact solution keeps constant.
fn modal_amplitudes(p: &Problem, s: &vbi::solver::problem::Snapshot, y_s: &[f64]) -> Vec<f64> {
    p.modal
        .omega()
        .iter()
        .enumerate()
        .map(|(j, w)| ((s.q[j] - y_s[j]).powi(2) + (s.q_dot[j] / w).powi(2)).sqrt())
        .collect()
}

#[test]
fn generalized_alpha_damps_the_highest_modes_and_spares_the_first() {
    // A constant force standing at a quarter span of the undamped beam
    // (moving-force.toml, force contact only): every mode is an SDOF
    // ÿ + ω²y = −ψP released from y = 0, with constant amplitude A = |y_s|.
    let (_, sc) = common::scenario("moving-force.toml", &[]);
    let mut p = sc.model.problem;
    p.traffic[0].velocity = 0.0;
    p.traffic[0].start = 0.25 * L;
    let dt = 10.0 * sc.stability.dt_max;
    let omega = p.modal.omega().to_vec();
    let r = omega.len();
    let t1 = 2.0 * PI / omega[0];
    let periods = 10.0;
    let steps = (periods * t1 / dt).round() as usize;
    for rho in [1.0, 0.8] {
        let mut st = ImplicitStepper::new(&p, dt, rho).expect("stepper");
        st.step();
        // Static modal deflection from the initial (consistent) acceleration:
        // ÿ₀ = −ψP = ω² y_s.
        let y_s: Vec<f64> = (0..r)
            .map(|j| st.snapshot().q_ddot[j] / omega[j].powi(2))
            .collect();
        let a0 = modal_amplitudes(&p, st.snapshot(), &y_s);
        let mut a_r_after_50 = 0.0;
        let params = AlphaParameters::for_rho_inf(rho).expect("params");
        for k in 1..=steps {
            st.step();
            if k == 50 {
                a_r_after_50 = modal_amplitudes(&p, st.snapshot(), &y_s)[r - 1] / a0[r - 1];
            }
        }
        let a = modal_amplitudes(&p, st.snapshot(), &y_s);
        let first_per_period = 1.0 - (a[0] / a0[0]).powf(1.0 / periods);
        let steps_per_period = t1 / dt;
        let theory_first = 1.0 - spectral_radius(params, omega[0] * dt).powf(steps_per_period);
        let rho_r = spectral_radius(params, omega[r - 1] * dt);
        let per_step_r = a_r_after_50.powf(1.0 / 50.0);
        println!(
            "rho_inf {rho}: dt = {dt:.3e} s (ω₁Δt = {:.3}, ω_rΔt = {:.1}); mode 1 loses {:.3e} \
             per period (amplification matrix: {theory_first:.3e}); mode {r} keeps \
             {a_r_after_50:.3e} after 50 steps, {per_step_r:.4} per step (spectral radius {rho_r:.4})",
            omega[0] * dt,
            omega[r - 1] * dt,
            first_per_period
        );
        if rho == 1.0 {
            assert!(first_per_period.abs() < 1e-10);
            assert!((a_r_after_50 - 1.0).abs() < 1e-10);
        } else {
            assert!(params.gamma > 0.5);
            // The highest kept mode (ω_rΔt = 20) decays at the amplification
            // matrix's spectral radius per step (1 % on the per-step factor:
            // the amplitude measure mixes in the small spurious root) and
            // keeps < 1 % of its amplitude after 50 steps.
            assert!(
                (per_step_r - rho_r).abs() < 0.01 * rho_r,
                "mode {r}: {per_step_r} vs {rho_r}"
            );
            assert!(a_r_after_50 < 1e-2, "mode {r} kept {a_r_after_50}");
            // The stated figure: at 31 steps per period the fundamental loses
            // less than 1e-4 of its amplitude per period, as the theory says
            // (within 20 %: ten periods of a slowly decaying amplitude).
            assert!(
                first_per_period > 0.0 && first_per_period < 1e-4,
                "mode 1 lost {first_per_period} per period"
            );
            assert!((first_per_period - theory_first).abs() < 0.2 * theory_first);
        }
    }
}

// --- time step ---

#[test]
fn auto_dt_resolves_modes_and_crossing_and_user_dt_is_never_refused() {
    for config in ["example1-case2.toml", "example2.toml", "two-span-200.toml"] {
        let (_, sc) = common::scenario(config, &["solver.method=\"coupled-implicit\""]);
        let a = accuracy_step(&sc.model.problem);
        println!(
            "{config}: auto dt {:.4e} s ({}), bridge T_r {:.3e} s, vehicle T {:.3e} s, \
             crossing {:.3e} s; explicit limit {:.4e} s",
            sc.dt,
            a.limited_by(),
            a.bridge_period,
            a.vehicle_period,
            a.crossing_time,
            sc.stability.dt_max
        );
        assert_eq!(sc.dt, a.dt);
        assert!(sc.dt <= a.bridge_period / STEPS_PER_PERIOD);
        assert!(sc.dt <= a.vehicle_period / STEPS_PER_PERIOD);
        assert!(sc.dt <= a.crossing_time / 100.0);
        assert!(sc.warnings.is_empty());
        // 50 × the explicit limit: accepted, with a warning naming the mode.
        let big = 50.0 * sc.stability.dt_max;
        let (_, s2) = common::scenario(
            config,
            &[
                "solver.method=\"coupled-implicit\"",
                &format!("solver.dt={big}"),
            ],
        );
        assert_eq!(s2.dt, big);
        assert_eq!(s2.warnings.len(), 1, "{:?}", s2.warnings);
        assert!(s2.warnings[0].contains("highest kept mode"));
        // The explicit method still refuses it.
        let overrides = vec![format!("solver.dt={big}")];
        let loaded = vbi::config::load(&common::config_path(config), &overrides).expect("load");
        let Err(err) = vbi::config::build_scenario(&loaded) else {
            panic!("{config}: dt = {big} accepted by the explicit method");
        };
        assert!(err.to_string().contains("stable limit"), "{err}");
    }
}

#[test]
fn rho_inf_outside_the_unit_interval_is_a_config_error() {
    for bad in ["1.5", "-0.1", "nan"] {
        let overrides = vec![
            "solver.method=\"coupled-implicit\"".to_string(),
            format!("solver.rho_inf={bad}"),
        ];
        let loaded = vbi::config::load(&common::config_path("example1-case1.toml"), &overrides)
            .expect("load");
        let Err(err) = vbi::config::build_scenario(&loaded) else {
            panic!("rho_inf = {bad} accepted");
        };
        let text = err.to_string();
        assert!(
            text.contains("solver.rho_inf") && text.contains("[0, 1]"),
            "{text}"
        );
    }
}

// --- allocation-free steps ---

#[test]
fn implicit_step_allocates_nothing() {
    for (config, rho) in [
        ("two-trucks.toml", 1.0),
        ("two-trucks.toml", 0.8),
        ("example1-case2.toml", 1.0),
        ("moving-force.toml", 0.8),
        ("example2.toml", 1.0),
        ("three-span-two-lane.toml", 0.5),
    ] {
        let (_, sc) = common::scenario(config, &["solver.method=\"coupled-implicit\""]);
        let mut st = ImplicitStepper::new(&sc.model.problem, sc.dt, rho).expect("stepper");
        st.step();
        st.step();
        let before = allocations();
        let steps = sc.steps.min(2000);
        let mut checksum = 0.0;
        for _ in 0..steps {
            st.step();
            let snap = st.snapshot();
            checksum += sc.model.probe.dynamic(snap).0 + sc.model.probe.static_deflection(snap);
        }
        let n = allocations() - before;
        assert!(checksum.is_finite());
        assert_eq!(n, 0, "{config}: {n} allocations in {steps} steps");
        println!("{config} rho_inf {rho}: {steps} steps, 0 allocations");
    }
}

// --- CLI ---

#[test]
fn cli_method_coupled_implicit_runs_past_the_explicit_limit() {
    let dir = common::scratch("implicit_cli");
    let config = common::config_path("example1-case2.toml");
    let limit = dt_max("example1-case2.toml");
    let dt = format!("solver.dt={}", 20.0 * limit);
    let out = dir.join("implicit.mcap");
    let run = |method: &str, extra: &str| {
        Command::new(env!("CARGO_BIN_EXE_vbi"))
            .arg("run")
            .arg(&config)
            .args(["--method", method, "--set", &dt, "--set", extra, "-q", "-o"])
            .arg(&out)
            .output()
            .expect("run vbi")
    };
    let ok = run("coupled-implicit", "solver.rho_inf=0.8");
    let stderr = String::from_utf8_lossy(&ok.stderr);
    assert!(ok.status.success(), "{stderr}");
    assert!(
        stderr.contains("warning:") && stderr.contains("highest kept mode"),
        "{stderr}"
    );
    assert!(out.exists());
    // The same step is refused by the explicit method (exit 2).
    let refused = run("coupled", "solver.rho_inf=1");
    assert_eq!(refused.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&refused.stderr).contains("stable limit"));
    // A bad ρ∞ names the key.
    let bad = run("coupled-implicit", "solver.rho_inf=2");
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("solver.rho_inf"));
}

#[test]
fn vbi_compare_lists_coupled_implicit_by_default() {
    let config = common::config_path("moving-force.toml");
    let out = Command::new(env!("CARGO_BIN_EXE_vbi"))
        .arg("compare")
        .arg(&config)
        .output()
        .expect("run vbi");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let lines: Vec<&str> = stdout.lines().collect();
    // Header, column titles, the four methods; the implicit row last, at its
    // own accuracy-based `auto` Δt, with no iterations.
    assert_eq!(lines.len(), 6, "{stdout}");
    let row = lines[5];
    assert!(row.starts_with("coupled-implicit"), "{row}");
    let cols: Vec<&str> = row.split_whitespace().collect();
    // method, dt, steps, "10 modes + 0", wall, rel.time, iter/step, L2, IF, ΔIF
    assert_eq!(cols[9], "-", "{row}");
    let l2: f64 = cols[10].parse().expect("L2 column");
    // Moving force at coupled's auto Δt: both second order, ≤ 1e-3 apart.
    assert!(l2 < 1e-3, "{row}");
}
