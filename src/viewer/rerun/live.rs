//! The live stream of `vbi run --rerun …`: every recorded step's live
//! quantities of [`crate::record::quantities::QUANTITIES`] (midspan
//! deflection, modal coordinates, vehicle dofs and contact quantities) go
//! into one [`SeriesColumns`] (one `send_columns` per series per batch), and
//! the 3-D scene is logged at the scene rate. Entity paths are those of
//! [`crate::viewer::paths`], so a replay of the run's MCAP plots on the same
//! paths; named deck probes go to `bridge/probes/<quantity>/<name>`. Fields
//! that never change over a run (the probe's x, a vehicle's
//! speed, static wheel loads) are left to the MCAP.
//!
//! The bridge's series share one set of columns; each vehicle has its own,
//! sent only over the steps it is recorded (a traffic vehicle's join to its
//! leave, as in the MCAP), so a long traffic run streams the vehicles near
//! the deck, not the whole list. A vehicle's buffers exist only inside its
//! window: a thousand-vehicle traffic never holds a thousand batches.

use super::blueprint::run_blueprint;
use super::columns::{SeriesColumns, DEFAULT_BATCH};
use super::scene::log_scene;
use super::style::series_style;
use super::{
    open, recording_id, send_properties, summary_text, write_error, RerunError, SIM_TIME, STEP,
};
use crate::config::Scenario;
use crate::record::proto::foxglove::SceneUpdate;
use crate::record::proto::RunSummary;
use crate::record::quantities::{self, vehicle_steps, Series};
use crate::record::{SceneFrame, Sink, SinkError, StepRecord, Topic};
use crate::viewer::paths::entity_path;
use crate::viewer::RerunTarget;
use ::rerun::{RecordingStream, SeriesLines, TextDocument, ViewCoordinates};
use std::ops::Range;

/// A run's Rerun stream: the [`Sink`] behind `vbi run --rerun`.
pub struct RerunSink {
    rec: RecordingStream,
    target: String,
    /// The bridge's series, then one group per vehicle.
    groups: Vec<SeriesGroup>,
}

/// Series sent over one window of steps, sharing one time column.
struct SeriesGroup {
    /// Steps `[first, end)` at which the group is sent.
    steps: Range<u64>,
    /// The live series, in push order.
    series: Vec<Series>,
    /// Their entity paths and styles, logged when the window opens.
    styled: Vec<(String, SeriesLines)>,
    /// The columns while the window is open.
    columns: Option<SeriesColumns>,
}

impl SeriesGroup {
    /// Appends step `step` if it lies in the window: opens the columns on the
    /// window's first step, sends and drops them on the first step after it.
    fn push_step(
        &mut self,
        rec: &RecordingStream,
        target: &str,
        step: &StepRecord,
    ) -> Result<(), RerunError> {
        if !self.steps.contains(&step.step) {
            if step.step >= self.steps.end {
                self.close(rec)?;
            }
            return Ok(());
        }
        let columns = match &mut self.columns {
            Some(c) => c,
            None => {
                let styled = std::mem::take(&mut self.styled);
                let window =
                    usize::try_from(self.steps.end - self.steps.start).unwrap_or(usize::MAX);
                let batch = DEFAULT_BATCH.min(window);
                self.columns
                    .insert(SeriesColumns::new(rec, target, styled, batch)?)
            }
        };
        columns.row(step.values.snap.time, step.step as i64);
        for s in &self.series {
            columns.push(s.value(&step.values));
        }
        columns.flush_if_full(rec)
    }

    /// Sends what is buffered and frees the buffers.
    fn close(&mut self, rec: &RecordingStream) -> Result<(), RerunError> {
        match self.columns.take() {
            Some(mut c) => c.flush(rec),
            None => Ok(()),
        }
    }
}

/// The live series of `scenario` (every live quantity of the table), in push order.
fn live(scenario: &Scenario) -> Vec<Series> {
    quantities::series(scenario, |q| q.live)
}

/// The (entity path, field) of every live series, in push order.
pub fn live_series(scenario: &Scenario) -> Vec<(String, String)> {
    live(scenario)
        .iter()
        .map(|s| path_and_field(scenario, s))
        .collect()
}

/// The entity path and field path of one series.
fn path_and_field(scenario: &Scenario, s: &Series) -> (String, String) {
    let field = s.field_path(scenario);
    (entity_path("", &s.topic().name(), &field), field)
}

/// The recording's name as the viewer lists it, e.g.
/// `example1-case1 · coupled · v = 12.5 m/s`.
pub fn run_title(name: &str, method: &str, speeds: &[f64]) -> String {
    let mut title = format!("{name} · {method}");
    if let Some(v) = speeds.first() {
        if speeds.iter().all(|s| s == v) {
            title.push_str(&format!(" · v = {} m/s", v.abs()));
        } else {
            title.push_str(&format!(" · {} vehicles", speeds.len()));
        }
    }
    title
}

impl RerunSink {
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
        let traffic = &scenario.model.problem.traffic;
        let vehicles = traffic.len();
        let speeds: Vec<f64> = traffic.iter().map(|r| r.velocity).collect();
        let method = scenario.method.name();
        let duration = scenario.steps as f64 * scenario.dt;
        let rec = open(
            target,
            &recording_id(identity),
            &run_title(&scenario.model.name, method, &speeds),
            run_blueprint(vehicles, duration),
        )?;
        let target = target.to_string();
        rec.log_static("scene", &ViewCoordinates::RIGHT_HAND_Z_UP())
            .map_err(|e| write_error(&target, e))?;
        send_properties(
            &rec,
            &target,
            "vbi",
            &[
                ("config", scenario.model.name.clone()),
                ("method", method.to_owned()),
                (
                    "speed_m_per_s",
                    speeds
                        .iter()
                        .map(|v| format!("{v}"))
                        .collect::<Vec<_>>()
                        .join(", "),
                ),
                ("dt_s", format!("{:.6e}", scenario.dt)),
                ("steps", scenario.steps.to_string()),
                ("version", env!("CARGO_PKG_VERSION").to_owned()),
            ],
        )?;
        let mut first_wheel = Vec::with_capacity(vehicles);
        let mut wheels = 0;
        for r in traffic {
            first_wheel.push(wheels);
            wheels += r.vehicle.contacts.len();
        }
        let style = |s: &Series| {
            let (path, field) = path_and_field(scenario, s);
            let lines = series_style(&path, &field, None, "", &first_wheel, wheels);
            (path, lines)
        };
        let all = live(scenario);
        let owners = std::iter::once(None).chain((0..vehicles).map(Some));
        let groups = owners
            .map(|owner| {
                let series: Vec<Series> = all
                    .iter()
                    .filter(|s| s.vehicle() == owner)
                    .copied()
                    .collect();
                SeriesGroup {
                    steps: owner.map_or(0..u64::MAX, |i| vehicle_steps(scenario, i)),
                    styled: series.iter().map(style).collect(),
                    series,
                    columns: None,
                }
            })
            .filter(|g| !g.series.is_empty())
            .collect();
        Ok(Self {
            rec,
            target,
            groups,
        })
    }

    /// Appends one recorded step; sends a batch when one is full.
    ///
    /// # Errors
    /// [`RerunError::Write`].
    pub fn push_step(&mut self, step: &StepRecord) -> Result<(), RerunError> {
        for group in &mut self.groups {
            group.push_step(&self.rec, &self.target, step)?;
        }
        Ok(())
    }

    /// Logs the scene as last updated, at time `t` [s], step `step`.
    ///
    /// # Errors
    /// [`RerunError::Write`].
    pub fn push_scene(
        &mut self,
        update: &SceneUpdate,
        t: f64,
        step: u64,
    ) -> Result<(), RerunError> {
        self.rec.set_duration_secs(SIM_TIME, t);
        self.rec.set_time_sequence(STEP, step as i64);
        log_scene(&self.rec, &self.target, "", update)
    }

    /// Sends what is buffered, logs the summary as a text document, and
    /// waits until the sink has everything.
    ///
    /// # Errors
    /// [`RerunError::Write`].
    pub fn close(mut self, summary: &RunSummary) -> Result<(), RerunError> {
        for group in &mut self.groups {
            group.close(&self.rec)?;
        }
        let text = summary_text(summary);
        self.rec
            .log_static(
                entity_path("", &Topic::RunSummary.name(), ""),
                &TextDocument::new(text),
            )
            .map_err(|e| write_error(&self.target, e))?;
        send_properties(
            &self.rec,
            &self.target,
            "vbi",
            &[("impact_factor", format!("{:.4}", summary.impact_factor))],
        )?;
        self.rec
            .flush_blocking()
            .map_err(|e| write_error(&self.target, e))
    }
}

impl From<RerunError> for SinkError {
    fn from(e: RerunError) -> Self {
        SinkError::Stream(Box::new(e))
    }
}

impl Sink for RerunSink {
    fn step(&mut self, step: &StepRecord) -> Result<(), SinkError> {
        Ok(self.push_step(step)?)
    }

    fn scene(&mut self, frame: &SceneFrame) -> Result<(), SinkError> {
        Ok(self.push_scene(frame.update, frame.time, frame.step)?)
    }

    fn finish(self: Box<Self>, summary: &RunSummary, _time: f64) -> Result<(), SinkError> {
        Ok((*self).close(summary)?)
    }
}
