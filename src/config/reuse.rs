//! Bridge reuse for parameter studies: the expensive, bridge-only part of a
//! [`Model`] (FE model, modes, damping, probe ψ and its full-stiffness static
//! influence) kept as a [`BridgeTemplate`], and scenarios built from a config
//! on a template without recomputing any of it. Everything that depends on
//! the vehicles (traffic, lane checks, roughness, static loads, crossing
//! time, point probes) is built per config exactly as [`super::build_model`]
//! builds it, so a scenario on a template equals the one built from scratch
//! for any config whose `[bridge]` table is the template's. The road grids
//! come from a shared [`RoadGrids`] (the same bits as synthesising them).

use super::build::{Model, Scenario};
use super::load::{ConfigError, LoadedConfig};
use super::roughness::roughness_in;
use super::schema::Method;
use super::time_step::scenario_with_stability;
use super::vehicles::vehicle_run;
use crate::model::deck::{Deck, LineSegment, ShapeSample};
use crate::model::modal::ModalBasis;
use crate::model::road_grids::RoadGrids;
use crate::model::roughness::RoughnessProfile;
use crate::solver::probe::MidspanProbe;
use crate::solver::problem::Problem;
use crate::solver::stability::StabilityLimit;
use crate::solver::uncoupled::FullModel;
use std::sync::Arc;

/// Deflection at the probe per unit load at (x, y), shared between runs.
type SharedInfluence = Arc<dyn Fn(f64, f64) -> f64 + Send + Sync>;

/// The bridge part of a model, built once and shared by every run on it.
pub struct BridgeTemplate {
    modal: ModalBasis,
    two_xi_omega: Vec<f64>,
    deck: Arc<dyn Deck + Send + Sync>,
    fe: Option<FullModel>,
    probe_x: f64,
    probe_y: f64,
    psi: Vec<f64>,
    influence: SharedInfluence,
}

impl BridgeTemplate {
    /// Keeps the bridge part of a model built by [`super::build_model`]
    /// (its vehicles and roughness are dropped).
    pub fn from_model(model: Model) -> Self {
        let Model { problem, probe, .. } = model;
        Self {
            modal: problem.modal,
            two_xi_omega: problem.two_xi_omega,
            deck: Arc::from(problem.deck),
            fe: problem.fe,
            probe_x: probe.x,
            probe_y: probe.y,
            psi: probe.psi,
            influence: Arc::from(probe.influence),
        }
    }

    /// Number of kept modes r.
    pub fn mode_count(&self) -> usize {
        self.modal.mode_count()
    }
}

/// A deck shared between runs: forwards to the template's deck.
struct SharedDeck(Arc<dyn Deck + Send + Sync>);

impl Deck for SharedDeck {
    fn shape_at_into(&self, x: f64, y: f64, out: &mut ShapeSample) -> bool {
        self.0.shape_at_into(x, y, out)
    }
    fn x_range(&self) -> (f64, f64) {
        self.0.x_range()
    }
    fn y_range(&self) -> Option<(f64, f64)> {
        self.0.y_range()
    }
    fn line_segment_into(&self, x: f64, y: f64, out: &mut LineSegment) -> Option<bool> {
        self.0.line_segment_into(x, y, out)
    }
}

/// The model of `cfg` on a prebuilt bridge: `cfg.config.bridge` must be the
/// table `bridge` was built from (the caller's cache key); its road grids
/// from `roads`.
pub fn build_model_on(
    cfg: &LoadedConfig,
    bridge: &BridgeTemplate,
    roads: &RoadGrids,
) -> Result<Model, ConfigError> {
    if cfg.config.traffic.is_some() {
        return build_traffic_on(cfg, bridge);
    }
    if cfg.config.vehicles.is_empty() {
        return Err(cfg.key_error("vehicles", "add at least one [[vehicles]] table"));
    }
    let range = bridge.deck.x_range();
    let lateral = bridge.deck.y_range();
    let t1 = 2.0 * std::f64::consts::PI / bridge.modal.omega()[0];
    let mut traffic = Vec::with_capacity(cfg.config.vehicles.len());
    for (i, table) in cfg.config.vehicles.iter().enumerate() {
        let run = vehicle_run(cfg, i, table.clone(), range, t1)?;
        // A wheel beside a deck with a width would ride on rigid ground.
        if let Some((y_lo, y_hi)) = lateral {
            for c in 0..run.vehicle.contacts.len() {
                let y = run.contact_y(c);
                if !(y_lo..=y_hi).contains(&y) {
                    return Err(cfg.key_error(
                        &format!("vehicles.{i}.lane"),
                        format!(
                            "wheel {c} runs at y = {y} m, beside the deck (y ∈ [{y_lo}, {y_hi}] m): \
                             move the lane towards the centre line"
                        ),
                    ));
                }
            }
        }
        traffic.push(run);
    }
    let mut problem = Problem {
        modal: bridge.modal.clone(),
        two_xi_omega: bridge.two_xi_omega.clone(),
        deck: Box::new(SharedDeck(bridge.deck.clone())),
        roughness: RoughnessProfile::flat(),
        traffic,
        // The FE matrices only serve `uncoupled-full`: not copied for the others.
        fe: match cfg.config.solver.method {
            Method::UncoupledFull => bridge.fe.clone(),
            _ => None,
        },
    };
    let crossing_time = problem.crossing_end_time();
    problem.roughness = roughness_in(cfg, &problem, crossing_time, range, Some(roads))?;
    let influence = bridge.influence.clone();
    let probe = MidspanProbe {
        x: bridge.probe_x,
        y: bridge.probe_y,
        psi: bridge.psi.clone(),
        influence: Box::new(move |x, y| influence(x, y)),
        static_loads: problem.static_wheel_loads(),
    };
    let mut model = Model::new(cfg, problem, probe, crossing_time);
    model.probes = super::probes::point_probes(cfg, &model.problem)?;
    Ok(model)
}

/// [`super::build_scenario`] on a prebuilt bridge, with the stability limit
/// when already known for this config (see [`scenario_with_stability`]).
pub fn build_scenario_on(
    cfg: &LoadedConfig,
    bridge: &BridgeTemplate,
    roads: &RoadGrids,
    stability: Option<StabilityLimit>,
) -> Result<Scenario, ConfigError> {
    scenario_with_stability(cfg, build_model_on(cfg, bridge, roads)?, stability)
}

/// [`build_model_on`] for a `[traffic]` config: the traffic's tail of
/// [`super::assemble`] on the template's bridge.
fn build_traffic_on(cfg: &LoadedConfig, bridge: &BridgeTemplate) -> Result<Model, ConfigError> {
    let range = bridge.deck.x_range();
    let Some(random) = super::traffic::traffic(cfg, range, bridge.deck.y_range())? else {
        return Err(cfg.key_error("traffic", "missing [traffic] section"));
    };
    let influence = bridge.influence.clone();
    let fe = match cfg.config.solver.method {
        Method::UncoupledFull => bridge.fe.clone(),
        _ => None,
    };
    let mut model = super::traffic::assemble_traffic(
        cfg,
        random,
        (
            bridge.modal.clone(),
            bridge.two_xi_omega.clone(),
            Box::new(SharedDeck(bridge.deck.clone())),
            fe,
            range,
        ),
        (bridge.probe_x, bridge.probe_y),
        Box::new(move |x, y| influence(x, y)),
    )?;
    model.probes = super::probes::point_probes(cfg, &model.problem)?;
    Ok(model)
}
