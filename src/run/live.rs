//! The run's optional Rerun stream behind one small interface, so the
//! stepping loop reads the same with or without the `rerun` feature (without
//! it every call is a no-op, and asking for a stream is refused up front).

use super::RunError;
use crate::config::{LoadedConfig, Scenario};
use crate::record::proto::RunSummary;
use crate::scene::Scene;
use crate::solver::problem::Snapshot;
use crate::viewer::RerunTarget;

/// The live Rerun stream of a run, if one was asked for.
#[derive(Default)]
pub(super) struct Live {
    #[cfg(feature = "rerun")]
    stream: Option<crate::viewer::rerun::RunStream>,
}

impl Live {
    /// Opens the stream at `target` (`None`: no stream).
    pub fn open(
        target: Option<&RerunTarget>,
        scenario: &Scenario,
        loaded: &LoadedConfig,
    ) -> Result<Self, RunError> {
        let Some(target) = target else {
            return Ok(Self::default());
        };
        #[cfg(feature = "rerun")]
        {
            let identity = format!("{}\n{}", scenario.method.name(), loaded.resolved_toml);
            let stream = crate::viewer::rerun::RunStream::open(target, scenario, &identity)?;
            Ok(Self {
                stream: Some(stream),
            })
        }
        #[cfg(not(feature = "rerun"))]
        {
            let _ = (scenario, loaded);
            Err(RunError::RerunUnavailable {
                target: target.to_string(),
            })
        }
    }

    /// One recorded step.
    #[allow(unused_variables)]
    pub fn step(
        &mut self,
        scenario: &Scenario,
        snap: &Snapshot,
        step: u64,
        probe: (f64, f64, f64, f64),
    ) -> Result<(), RunError> {
        #[cfg(feature = "rerun")]
        if let Some(s) = &mut self.stream {
            s.step(scenario, snap, step, probe)?;
        }
        Ok(())
    }

    /// One scene frame.
    #[allow(unused_variables)]
    pub fn scene(&mut self, scene: Option<&Scene>, t: f64, step: u64) -> Result<(), RunError> {
        #[cfg(feature = "rerun")]
        if let (Some(s), Some(scene)) = (&mut self.stream, scene) {
            s.scene(scene, t, step)?;
        }
        Ok(())
    }

    /// Flushes and closes the stream with the run's summary.
    #[allow(unused_variables)]
    pub fn finish(self, summary: &RunSummary) -> Result<(), RunError> {
        #[cfg(feature = "rerun")]
        if let Some(s) = self.stream {
            s.finish(summary)?;
        }
        Ok(())
    }
}
