//! The run's summary figures (`/run/summary`): the probe's peaks and the
//! extremes tracked on every step, for completed, interrupted and failed
//! runs alike.

use crate::config::Scenario;
use crate::record::proto::{RunSummary, Status};
use crate::solver::probe::PeakTracker;

/// Extremes tracked on every step besides the probe's peaks.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Extremes {
    /// max |ẅ| at the probe [m/s²].
    pub max_acceleration: f64,
    /// Smallest contact force [N].
    pub min_contact_force: f64,
}

impl Default for Extremes {
    fn default() -> Self {
        Self {
            max_acceleration: 0.0,
            min_contact_force: f64::INFINITY,
        }
    }
}

impl Extremes {
    /// Takes one step's probe acceleration [m/s²] and contact forces [N].
    pub fn update(&mut self, acceleration: f64, forces: &[f64]) {
        self.max_acceleration = self.max_acceleration.max(acceleration.abs());
        for f in forces {
            self.min_contact_force = self.min_contact_force.min(*f);
        }
    }
}

/// The run's summary figures after `steps` steps.
pub(crate) fn summary(
    scenario: &Scenario,
    peaks: &PeakTracker,
    extremes: &Extremes,
    steps: u64,
    status: Status,
    failure_reason: String,
) -> RunSummary {
    let mut vehicle_hz: Vec<f64> = scenario
        .model
        .vehicle_frequencies_hz
        .iter()
        .flatten()
        .copied()
        .collect();
    vehicle_hz.sort_by(f64::total_cmp);
    RunSummary {
        impact_factor: peaks.impact_factor(),
        max_dynamic_displacement: peaks.max_dynamic,
        max_static_displacement: peaks.max_static,
        time_of_max_dynamic: peaks.time_of_max_dynamic,
        steps,
        dt: scenario.dt,
        method: scenario.method.name().to_string(),
        frequencies_hz: scenario.model.bridge_frequencies_hz.clone(),
        vehicle_frequencies_hz: vehicle_hz,
        status: status as i32,
        failure_reason,
        simulated_time: steps as f64 * scenario.dt,
        max_acceleration: extremes.max_acceleration,
        min_contact_force: if extremes.min_contact_force.is_finite() {
            extremes.min_contact_force
        } else {
            0.0
        },
        decimation: scenario.record_every.min(u64::from(u32::MAX)) as u32,
        stable_dt: scenario.stability.dt_max,
    }
}
