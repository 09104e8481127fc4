//! Config → model for `[bridge] type = "plate"` (and the `car-7dof` vehicle
//! keys): the plate deck, its modes, the probe at the deck centre with its
//! full-stiffness static influence surface, and the traffic on it. Kept apart
//! from [`super::build`] (the beam), whose vehicle, damping and roughness
//! helpers it shares.

use super::build::{check_positive, modal_damping, roughness, vehicle_run, Model};
use super::load::{ConfigError, LoadedConfig};
use super::schema::{Car7DofParams, PlateBridgeConfig};
use crate::model::plate::{PlateEdges, PlateModel, PlateSection};
use crate::model::roughness::RoughnessProfile;
use crate::model::vehicle::{Car7Dof, Corner};
use crate::model::ShapeSample;
use crate::solver::probe::MidspanProbe;
use crate::solver::problem::Problem;
use crate::solver::uncoupled::FullModel;

/// Builds the model of a config whose `bridge.type` is `plate`.
pub(super) fn build_plate_model(cfg: &LoadedConfig) -> Result<Model, ConfigError> {
    let b: PlateBridgeConfig = cfg.parse_table("bridge", cfg.config.bridge.clone())?;
    for (key, v) in [
        ("bridge.length", b.length),
        ("bridge.width", b.width),
        ("bridge.thickness", b.thickness),
        ("bridge.E", b.e),
        ("bridge.rho", b.rho),
    ] {
        check_positive(cfg, key, v)?;
    }
    let s = b.supports;
    let plate = PlateModel::new(
        b.length,
        b.width,
        b.elements_x,
        b.elements_y,
        PlateSection {
            e: b.e,
            nu: b.nu,
            thickness: b.thickness,
            density: b.rho,
        },
        PlateEdges {
            start: s.start,
            end: s.end,
            left: s.left,
            right: s.right,
        },
    )
    .map_err(|e| cfg.key_error("bridge", e.to_string()))?;
    let n_free = plate.free_dof_count();
    if b.modes == 0 || b.modes > n_free {
        return Err(cfg.key_error(
            "bridge.modes",
            format!(
                "{} modes requested; the plate has {n_free} free dofs: choose 1..={n_free}",
                b.modes
            ),
        ));
    }
    let modal = plate
        .modes(b.modes)
        .map_err(|e| cfg.key_error("bridge.modes", e.to_string()))?;
    let (two_xi_omega, fe_damping) = modal_damping(cfg, b.damping.as_ref(), &modal)?;

    let (length, half) = (b.length, 0.5 * b.width);
    let probe_x = b.probe_x.unwrap_or(0.5 * length);
    let probe_y = b.probe_y.unwrap_or(0.0);
    let influence = plate.static_influence(probe_x, probe_y).map_err(|e| {
        let key = if b.probe_y.is_some() {
            "bridge.probe_y"
        } else {
            "bridge.probe_x"
        };
        cfg.key_error(key, e.to_string())
    })?;

    if cfg.config.vehicles.is_empty() {
        return Err(cfg.key_error("vehicles", "add at least one [[vehicles]] table"));
    }
    let t1 = 2.0 * std::f64::consts::PI / modal.omega()[0];
    let mut traffic = Vec::with_capacity(cfg.config.vehicles.len());
    for (i, table) in cfg.config.vehicles.iter().enumerate() {
        let run = vehicle_run(cfg, i, table.clone(), (0.0, length), t1)?;
        // A wheel beside the deck would ride on rigid ground: refuse it.
        for c in 0..run.vehicle.contacts.len() {
            let y = run.contact_y(c);
            if !(-half..=half).contains(&y) {
                return Err(cfg.key_error(
                    &format!("vehicles.{i}.lane"),
                    format!(
                        "wheel {c} runs at y = {y} m, beside the deck (y ∈ [−{half}, {half}] m): \
                         move the lane towards the centre line"
                    ),
                ));
            }
        }
        traffic.push(run);
    }

    let (k_triplets, m_triplets) = plate.stiffness_and_mass_triplets();
    let mut problem = Problem {
        modal,
        two_xi_omega,
        deck: Box::new(plate.clone()),
        roughness: RoughnessProfile::flat(),
        traffic,
        // The FE matrices, kept for `uncoupled-full` (issue 4).
        fe: Some(
            FullModel::from_triplets(n_free, &k_triplets, &m_triplets, fe_damping)
                .map_err(|e| cfg.key_error("bridge", e.to_string()))?,
        ),
    };
    let crossing_time = problem.crossing_end_time();
    problem.roughness = roughness(cfg, &problem, crossing_time, (0.0, length))?;

    let r = problem.mode_count();
    let mut shape = ShapeSample::EMPTY;
    let (mut psi, mut dpsi) = (vec![0.0; r], vec![0.0; r]);
    plate.shape_at_into(probe_x, probe_y, &mut shape);
    problem
        .modal
        .contact_vector_into(&shape, &mut psi, &mut dpsi);
    let probe = MidspanProbe {
        x: probe_x,
        y: probe_y,
        psi,
        influence: Box::new(move |x, y| influence.deflection_at(&plate, x, y)),
        static_loads: problem.static_wheel_loads(),
    };
    Ok(Model::new(cfg, problem, probe, crossing_time))
}

/// The `car-7dof` keys as [`Car7Dof`]: wheels 1 front-left (+front,
/// +track/2), 2 rear-left (−rear, +track/2), 3 front-right, 4 rear-right.
/// The geometry is checked here, the rest by
/// [`crate::model::vehicle::Vehicle::car_7dof`].
pub(super) fn car_7dof_params(
    cfg: &LoadedConfig,
    prefix: &str,
    p: &Car7DofParams,
) -> Result<Car7Dof, ConfigError> {
    for (key, v) in [("front", p.front), ("rear", p.rear), ("track", p.track)] {
        check_positive(cfg, &format!("{prefix}.{key}"), v)?;
    }
    let half = 0.5 * p.track;
    let place = [
        (p.front, half),
        (-p.rear, half),
        (p.front, -half),
        (-p.rear, -half),
    ];
    let corners = std::array::from_fn(|k| Corner {
        offset: place[k].0,
        lateral: place[k].1,
        mass: p.wheel_mass[k],
        ks: p.ks[k],
        cs: p.cs[k],
        kt: p.kt[k],
        ct: p.ct[k],
    });
    Ok(Car7Dof {
        body_mass: p.body_mass,
        pitch_inertia: p.pitch_inertia,
        roll_inertia: p.roll_inertia,
        corners,
    })
}
