//! The [`Sink`] trait: what a run's loop feeds — one call per recorded
//! step, one per scene frame, one `finish` with the summary — and
//! [`Sinks`], the fan-out the loop calls once per event. Sinks are opened
//! (their channels registered) by their own constructors before the loop:
//! the MCAP recorder ([`super::recorder::McapRecorder`]) and the Rerun
//! stream (`crate::viewer::rerun::RerunSink`, feature `rerun`).
//!
//! Not for: what a step records ([`super::quantities`]) or how MCAP bytes
//! are written ([`super::McapSink`]).

use super::proto::foxglove::{FrameTransforms, SceneUpdate};
use super::proto::RunSummary;
use super::quantities::StepValues;
use super::RecordError;
use crate::solver::uncoupled::IterationStats;
use thiserror::Error;

/// One recorded step.
#[derive(Clone, Copy)]
pub struct StepRecord<'a> {
    /// Step index (t = step · Δt).
    pub step: u64,
    /// The state and the probes' values.
    pub values: StepValues<'a>,
    /// The contact-force iterations of the step (iterative methods only).
    pub iterations: Option<IterationStats>,
}

/// One frame of the 3-D scene, as drawn for Foxglove (`/scene`, `/tf`).
#[derive(Clone, Copy, Debug)]
pub struct SceneFrame<'a> {
    /// Step index of the frame.
    pub step: u64,
    /// Simulated time of the frame [s].
    pub time: f64,
    /// Deck, vehicles and contact forces.
    pub update: &'a SceneUpdate,
    /// Each vehicle's frame in the bridge frame.
    pub transforms: &'a FrameTransforms,
}

/// Why a sink could not take an event.
#[derive(Debug, Error)]
pub enum SinkError {
    /// The MCAP recording could not be written.
    #[error(transparent)]
    Record(#[from] RecordError),
    /// A stream besides the recording (a Rerun viewer or `.rrd` file) failed.
    #[error(transparent)]
    Stream(Box<dyn std::error::Error + Send + Sync>),
}

/// A destination of a run's data.
pub trait Sink {
    /// Takes one recorded step. Allocates nothing once the sink is open.
    ///
    /// # Errors
    /// [`SinkError`] if the data cannot be written.
    fn step(&mut self, step: &StepRecord) -> Result<(), SinkError>;

    /// Takes one scene frame.
    ///
    /// # Errors
    /// [`SinkError`] if the data cannot be written.
    fn scene(&mut self, frame: &SceneFrame) -> Result<(), SinkError>;

    /// Writes the run's summary, stamped at simulated time `time` [s], and
    /// closes the sink (a completed, interrupted or failed run alike).
    ///
    /// # Errors
    /// [`SinkError`] if the data cannot be written or the sink closed.
    fn finish(self: Box<Self>, summary: &RunSummary, time: f64) -> Result<(), SinkError>;

    /// Takes a `[traffic]` run's vehicle list with their maxima, stamped at
    /// simulated time `time` [s] (once, before [`Sink::finish`]); a sink
    /// without a traffic channel ignores it.
    ///
    /// # Errors
    /// [`SinkError`] if the data cannot be written.
    fn traffic(
        &mut self,
        _vehicles: &super::proto::TrafficVehicles,
        _time: f64,
    ) -> Result<(), SinkError> {
        Ok(())
    }
}

/// Every sink of a run, called in the order they were added.
#[derive(Default)]
pub struct Sinks {
    sinks: Vec<Box<dyn Sink>>,
}

impl Sinks {
    /// Adds a sink.
    pub fn push(&mut self, sink: Box<dyn Sink>) {
        self.sinks.push(sink);
    }

    /// Number of sinks.
    pub fn len(&self) -> usize {
        self.sinks.len()
    }

    /// Whether there are no sinks.
    pub fn is_empty(&self) -> bool {
        self.sinks.is_empty()
    }

    /// One recorded step to every sink.
    ///
    /// # Errors
    /// The first sink's error (the later sinks are not called).
    pub fn step(&mut self, step: &StepRecord) -> Result<(), SinkError> {
        for s in &mut self.sinks {
            s.step(step)?;
        }
        Ok(())
    }

    /// One scene frame to every sink.
    ///
    /// # Errors
    /// The first sink's error (the later sinks are not called).
    pub fn scene(&mut self, frame: &SceneFrame) -> Result<(), SinkError> {
        for s in &mut self.sinks {
            s.scene(frame)?;
        }
        Ok(())
    }

    /// Hands a traffic run's vehicle list to every sink (see [`Sink::traffic`]).
    ///
    /// # Errors
    /// The first sink's [`SinkError`].
    pub fn traffic(
        &mut self,
        vehicles: &super::proto::TrafficVehicles,
        time: f64,
    ) -> Result<(), SinkError> {
        for s in &mut self.sinks {
            s.traffic(vehicles, time)?;
        }
        Ok(())
    }

    /// Finishes every sink, even after one fails (so the MCAP recording is
    /// closed whatever a viewer does).
    ///
    /// # Errors
    /// The first failure.
    pub fn finish(self, summary: &RunSummary, time: f64) -> Result<(), SinkError> {
        let mut first = None;
        for s in self.sinks {
            if let Err(e) = s.finish(summary, time) {
                first.get_or_insert(e);
            }
        }
        first.map_or(Ok(()), Err)
    }
}
