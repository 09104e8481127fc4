//! The live stream of `vbi run --rerun …`: every recorded step's midspan
//! deflection, modal coordinates, vehicle dofs and contact quantities go
//! into one [`SeriesColumns`] (one `send_columns` per series per batch), and
//! the 3-D scene is logged at the scene rate. Entity paths are those of
//! [`crate::viewer::paths`], so a replay of the run's MCAP plots on the same
//! paths; named deck probes go to `bridge/probes/<quantity>/<name>`. Fields
//! that never change over a run (the probe's x, a vehicle's
//! speed, static wheel loads) are left to the MCAP.

use super::blueprint::run_blueprint;
use super::columns::{SeriesColumns, DEFAULT_BATCH};
use super::scene::log_scene;
use super::{open, recording_id, write_error, RerunError, SIM_TIME, STEP};
use crate::config::Scenario;
use crate::record::proto::RunSummary;
use crate::record::Topic;
use crate::scene::Scene;
use crate::solver::problem::Snapshot;
use crate::viewer::paths::entity_path;
use crate::viewer::RerunTarget;
use ::rerun::{RecordingStream, TextDocument, ViewCoordinates};

/// A run's Rerun stream.
pub struct RunStream {
    rec: RecordingStream,
    target: String,
    columns: SeriesColumns,
}

/// The (entity path, field) of every live series, in push order.
pub fn live_series(scenario: &Scenario) -> Vec<(String, String)> {
    let problem = &scenario.model.problem;
    let mut out = Vec::new();
    let mut add = |topic: &Topic, field: String| {
        out.push((entity_path("", &topic.name(), &field), field));
    };
    for f in [
        "displacement",
        "velocity",
        "acceleration",
        "static_displacement",
    ] {
        add(&Topic::Midspan, f.to_owned());
    }
    for probe in &scenario.model.probes {
        for f in ["displacement", "velocity", "acceleration"] {
            add(&Topic::Probes, format!("probes[{}].{f}", probe.name));
        }
    }
    for name in ["q", "q_dot", "q_ddot"] {
        for j in 0..problem.mode_count() {
            add(&Topic::Modal, format!("{name}[{j}]"));
        }
    }
    for (i, run) in problem.traffic.iter().enumerate() {
        for name in ["z", "z_dot", "z_ddot"] {
            for k in 0..run.vehicle.dof_count() {
                add(&Topic::VehicleState(i), format!("{name}[{k}]"));
            }
        }
        add(&Topic::VehicleState(i), "position".to_owned());
        for name in ["force", "deck_displacement", "roughness", "x"] {
            for c in 0..run.vehicle.contacts.len() {
                add(&Topic::VehicleContacts(i), format!("wheels[{c}].{name}"));
            }
        }
    }
    out
}

impl RunStream {
    /// Opens the stream of `scenario` at `target`; `identity` (the resolved
    /// config and method) fixes the recording id.
    ///
    /// # Errors
    /// [`RerunError`] if the target refuses the stream.
    pub fn open(
        target: &RerunTarget,
        scenario: &Scenario,
        identity: &str,
    ) -> Result<Self, RerunError> {
        let vehicles = scenario.model.problem.traffic.len();
        let rec = open(
            target,
            &recording_id(identity),
            &scenario.model.name,
            run_blueprint(vehicles),
        )?;
        let target = target.to_string();
        rec.log_static("scene", &ViewCoordinates::RIGHT_HAND_Z_UP())
            .map_err(|e| write_error(&target, e))?;
        let columns = SeriesColumns::new(&rec, &target, live_series(scenario), DEFAULT_BATCH)?;
        Ok(Self {
            rec,
            target,
            columns,
        })
    }

    /// Appends one recorded step (`snap` at step `step`, probe values
    /// `(w, ẇ, ẅ, w_static)`); sends a batch when one is full.
    ///
    /// # Errors
    /// [`RerunError::Write`].
    pub fn step(
        &mut self,
        scenario: &Scenario,
        snap: &Snapshot,
        step: u64,
        (w, w_dot, w_ddot, w_static): (f64, f64, f64, f64),
    ) -> Result<(), RerunError> {
        let c = &mut self.columns;
        c.row(snap.time, step as i64);
        for v in [w, w_dot, w_ddot, w_static] {
            c.push(v);
        }
        for probe in &scenario.model.probes {
            let (d, v, a) = probe.dynamic(snap);
            for value in [d, v, a] {
                c.push(value);
            }
        }
        for series in [&snap.q, &snap.q_dot, &snap.q_ddot] {
            for v in series.iter() {
                c.push(*v);
            }
        }
        let (mut dof, mut wheel) = (0, 0);
        for run in &scenario.model.problem.traffic {
            let (nd, nt) = (run.vehicle.dof_count(), run.vehicle.contacts.len());
            for series in [&snap.z, &snap.z_dot, &snap.z_ddot] {
                for v in &series[dof..dof + nd] {
                    c.push(*v);
                }
            }
            c.push(run.start + run.velocity * snap.time);
            for series in [
                &snap.contact_force,
                &snap.deck_displacement,
                &snap.roughness,
                &snap.contact_x,
            ] {
                for v in &series[wheel..wheel + nt] {
                    c.push(*v);
                }
            }
            dof += nd;
            wheel += nt;
        }
        c.flush_if_full(&self.rec)
    }

    /// Logs the scene as last updated, at time `t` [s], step `step`.
    ///
    /// # Errors
    /// [`RerunError::Write`].
    pub fn scene(&mut self, scene: &Scene, t: f64, step: u64) -> Result<(), RerunError> {
        self.rec.set_duration_secs(SIM_TIME, t);
        self.rec.set_time_sequence(STEP, step as i64);
        log_scene(&self.rec, &self.target, "", scene.scene_update())
    }

    /// Sends what is buffered, logs the summary as a text document, and
    /// waits until the sink has everything.
    ///
    /// # Errors
    /// [`RerunError::Write`].
    pub fn finish(mut self, summary: &RunSummary) -> Result<(), RerunError> {
        self.columns.flush(&self.rec)?;
        let text = format!(
            "impact factor {:.4}\nmax |w| dynamic {:.6e} m, static {:.6e} m\nsteps {} of dt {:.4e} s, method {}\n{}",
            summary.impact_factor,
            summary.max_dynamic_displacement,
            summary.max_static_displacement,
            summary.steps,
            summary.dt,
            summary.method,
            summary.failure_reason
        );
        self.rec
            .log_static(
                entity_path("", &Topic::RunSummary.name(), ""),
                &TextDocument::new(text),
            )
            .map_err(|e| write_error(&self.target, e))?;
        self.rec
            .flush_blocking()
            .map_err(|e| write_error(&self.target, e))
    }
}
