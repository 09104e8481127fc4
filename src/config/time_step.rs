//! `[solver]`: the time step (chosen as a fraction of the central-difference
//! stability limit, or checked against it), the steps, the recording
//! decimation and the uncoupled methods' iteration settings.

use super::build::{check_non_negative, Model, Scenario};
use super::load::{ConfigError, LoadedConfig};
use super::model::build_model;
use super::schema::*;
use crate::solver::implicit::time_step::{accuracy_step, undersampling_warning};
use crate::solver::stability::{stability_limit, StabilityLimit, AUTO_FRACTION};
use crate::solver::uncoupled::IterationSettings;
use crate::solver::SolverError;

/// Builds the model and chooses or checks the time step.
pub fn build_scenario(cfg: &LoadedConfig) -> Result<Scenario, ConfigError> {
    scenario_from_model(cfg, build_model(cfg)?)
}

/// Chooses or checks the time step of `cfg` for an already built `model`
/// (the second half of [`build_scenario`]; see [`super::reuse`]).
pub fn scenario_from_model(cfg: &LoadedConfig, model: Model) -> Result<Scenario, ConfigError> {
    scenario_with_stability(cfg, model, None)
}

/// [`scenario_from_model`] with the stability limit already known (it does
/// not depend on the roughness: parameter studies reuse it between road
/// realisations); `None` computes it.
pub fn scenario_with_stability(
    cfg: &LoadedConfig,
    model: Model,
    known: Option<StabilityLimit>,
) -> Result<Scenario, ConfigError> {
    let s = &cfg.config.solver;
    let (tail, iteration) = solver_settings(cfg)?;
    let t_end = model.crossing_time + tail;
    let samples = 257;
    let stability = known.unwrap_or_else(|| match &model.traffic {
        // A traffic's limit from one vehicle per kind and lane (the whole
        // list would be a dense matrix of every vehicle's dofs).
        Some(traffic) => {
            let (proxy, stay) = traffic.stability_problem(&model.problem);
            stability_limit(&proxy, stay + tail, samples)
        }
        None => stability_limit(&model.problem, t_end, samples),
    });
    let accuracy = (s.method == Method::CoupledImplicit).then(|| accuracy_step(&model.problem));
    let mut warnings = Vec::new();
    let dt = match s.dt {
        TimeStep::Auto => match &accuracy {
            Some(a) => a.dt,
            None => AUTO_FRACTION * stability.dt_max,
        },
        TimeStep::Fixed(dt) => {
            if !(dt.is_finite() && dt > 0.0) {
                return Err(cfg.key_error(
                    "solver.dt",
                    format!("{dt} s: must be a number of seconds > 0 or \"auto\""),
                ));
            }
            // Newmark's average acceleration (the uncoupled methods) and the
            // implicit coupled step are unconditionally stable: only central
            // difference has a limit.
            if let Some(w) = accuracy.as_ref().and_then(|a| undersampling_warning(a, dt)) {
                warnings.push(w);
            }
            if dt > stability.dt_max && s.method == Method::Coupled {
                let e = SolverError::Unstable {
                    dt,
                    limit: stability.dt_max,
                    period: stability.period_min,
                };
                return Err(cfg.key_error("solver.dt", e.to_string()));
            }
            dt
        }
    };
    let steps = (t_end / dt).ceil() as u64;
    const MAX_STEPS: u64 = 2_000_000_000;
    if steps > MAX_STEPS {
        return Err(cfg.key_error(
            "solver.dt",
            format!("{steps} steps would be needed; choose a larger dt or a shorter run"),
        ));
    }
    Ok(Scenario {
        model,
        method: s.method,
        dt,
        stability,
        steps,
        record_every: s.record_every,
        compression: s.compression,
        tail,
        iteration,
        rho_inf: s.rho_inf,
        warnings,
    })
}

/// The `[solver]` keys that do not depend on the model, checked: the tail
/// [s] and the uncoupled methods' iteration settings.
pub(super) fn solver_settings(cfg: &LoadedConfig) -> Result<(f64, IterationSettings), ConfigError> {
    let s = &cfg.config.solver;
    let tail = check_non_negative(cfg, "solver.tail", s.tail)?;
    if s.record_every == 0 {
        return Err(cfg.key_error(
            "solver.record_every",
            "must be at least 1 (1 records every step)",
        ));
    }
    // --- uncoupled methods ---
    if !(s.tol.is_finite() && s.tol > 0.0 && s.tol <= IterationSettings::MAX_TOL) {
        return Err(cfg.key_error(
            "solver.tol",
            format!(
                "{} is not a usable tolerance: the contact forces must agree to a relative \
                 ‖ΔF‖/‖F‖ in (0, {}], e.g. tol = 1e-6",
                s.tol,
                IterationSettings::MAX_TOL
            ),
        ));
    }
    if s.max_iterations == 0 {
        return Err(cfg.key_error(
            "solver.max_iterations",
            "must be at least 1 (iterations per step of the uncoupled methods)",
        ));
    }
    let iteration = IterationSettings {
        tol: s.tol,
        max_iterations: s.max_iterations,
    };
    // --- end uncoupled methods ---
    if !(0.0..=1.0).contains(&s.rho_inf) {
        return Err(cfg.key_error(
            "solver.rho_inf",
            format!(
                "{} is not a spectral radius: generalized-α needs rho_inf in [0, 1] \
                 (1 = trapezoidal, no numerical damping; 0.8 damps the highest modes)",
                s.rho_inf
            ),
        ));
    }
    Ok((tail, iteration))
}
