//! [`McapRecorder`]: the MCAP [`Sink`] of a run. Channels are registered
//! once; messages are kept and refilled in place from the table of
//! [`QUANTITIES`], so recording a step reuses their buffers.

use super::proto::{
    DeckProbes, MidspanDeflection, ModalState, ProbeSample, RunSummary, SolverIterations,
    VehicleState, WheelContact, WheelContacts,
};
use super::quantities::{vehicle_steps, Source, StepValues, QUANTITIES};
use super::sink::{SceneFrame, Sink, SinkError, StepRecord};
use super::topics::{time_ns, RUN_METADATA};
use super::{ChannelId, McapSink, RecordError, Topic};
use crate::config::{LoadedConfig, Scenario};
use std::collections::BTreeMap;
use std::path::Path;

struct VehicleChannels {
    /// Steps [first, end) at which it is written: a traffic vehicle's join
    /// and leave steps, every step otherwise.
    steps: std::ops::Range<u64>,
    state_ch: ChannelId,
    contacts_ch: ChannelId,
    state: VehicleState,
    contacts: WheelContacts,
}

/// `/bridge/probes`: the message, its entries kept in name order, and for
/// each entry (in that order) the index of its point in `Model::probes`.
struct ProbeChannel {
    ch: ChannelId,
    message: DeckProbes,
    order: Vec<usize>,
}

/// What the recording says of the 3-D scene (`/scene`, `/tf`), when drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SceneInfo {
    /// Frames per second of simulated time [Hz].
    pub rate: f64,
    /// Drawn vertical motion over true motion [-].
    pub deformation_scale: f64,
}

/// A run recorded into MCAP.
pub struct McapRecorder {
    sink: McapSink,
    midspan_ch: ChannelId,
    modal_ch: ChannelId,
    summary_ch: ChannelId,
    /// `/traffic/vehicles`, registered for a `[traffic]` run.
    traffic_ch: Option<ChannelId>,
    midspan: MidspanDeflection,
    modal: ModalState,
    vehicles: Vec<VehicleChannels>,
    /// `/bridge/probes`, registered when the config declares probes.
    probes: Option<ProbeChannel>,
    /// `/solver/iterations`, registered for the iterative methods only.
    iterations_ch: Option<ChannelId>,
    iterations: SolverIterations,
    /// `/scene` and `/tf`, registered when the scene is drawn.
    scene: Option<(ChannelId, ChannelId)>,
}

impl McapRecorder {
    /// Starts the recording of `scenario` at `path`: registers every channel
    /// (`/scene` and `/tf` only with `scene`), then writes the metadata
    /// record `vbi.run` and the resolved config as an attachment. Dropped
    /// before [`Sink::finish`], it deletes its partial file.
    ///
    /// # Errors
    /// [`RecordError`] if the file cannot be created or written.
    pub fn create(
        path: &Path,
        scenario: &Scenario,
        loaded: &LoadedConfig,
        scene: Option<SceneInfo>,
    ) -> Result<Self, RecordError> {
        let mut sink = McapSink::create_compressed(path, scenario.compression)?;
        let problem = &scenario.model.problem;
        let midspan_ch = sink.add_topic(Topic::Midspan)?;
        let modal_ch = sink.add_topic(Topic::Modal)?;
        let r = problem.mode_count();
        let mut vehicles = Vec::new();
        let loads = problem.static_wheel_loads();
        let mut wheel = 0;
        for (i, run) in problem.traffic.iter().enumerate() {
            let ndv = run.vehicle.dof_count();
            let nt = run.vehicle.contacts.len();
            let wheels = (wheel..wheel + nt)
                .map(|c| WheelContact {
                    static_force: loads[c],
                    ..Default::default()
                })
                .collect();
            wheel += nt;
            let steps = vehicle_steps(scenario, i);
            vehicles.push(VehicleChannels {
                steps,
                state_ch: sink.add_topic(Topic::VehicleState(i))?,
                contacts_ch: sink.add_topic(Topic::VehicleContacts(i))?,
                state: VehicleState {
                    dof_names: run.vehicle.dof_names.clone(),
                    z: vec![0.0; ndv],
                    z_dot: vec![0.0; ndv],
                    z_ddot: vec![0.0; ndv],
                    position: 0.0,
                    speed: run.velocity,
                },
                contacts: WheelContacts { wheels },
            });
        }
        let probes = if scenario.model.probes.is_empty() {
            None
        } else {
            let list = &scenario.model.probes;
            let mut order: Vec<usize> = (0..list.len()).collect();
            // The map iterates in key order: the same order, found once here.
            order.sort_by(|&a, &b| list[a].name.cmp(&list[b].name));
            let probes = list
                .iter()
                .map(|p| {
                    let sample = ProbeSample {
                        x: p.x,
                        y: p.y,
                        ..Default::default()
                    };
                    (p.name.clone(), sample)
                })
                .collect();
            Some(ProbeChannel {
                ch: sink.add_topic(Topic::Probes)?,
                message: DeckProbes { probes },
                order,
            })
        };
        let iterations_ch = if scenario.method.is_iterative() {
            Some(sink.add_topic(Topic::SolverIterations)?)
        } else {
            None
        };
        let summary_ch = sink.add_topic(Topic::RunSummary)?;
        let traffic_ch = match scenario.model.traffic {
            Some(_) => Some(sink.add_topic(Topic::TrafficVehicles)?),
            None => None,
        };
        let scene_chs = match scene {
            Some(_) => Some((sink.add_topic(Topic::Scene)?, sink.add_topic(Topic::Tf)?)),
            None => None,
        };
        write_header(&mut sink, scenario, loaded, scene)?;
        Ok(Self {
            sink,
            midspan_ch,
            modal_ch,
            summary_ch,
            traffic_ch,
            midspan: MidspanDeflection {
                x: scenario.model.probe.x,
                ..Default::default()
            },
            modal: ModalState {
                q: vec![0.0; r],
                q_dot: vec![0.0; r],
                q_ddot: vec![0.0; r],
            },
            vehicles,
            probes,
            iterations_ch,
            iterations: SolverIterations::default(),
            scene: scene_chs,
        })
    }

    /// Fills every per-step message of step `k` from `v`, quantity by
    /// quantity (the vehicles' only while they are written).
    fn fill(&mut self, k: u64, v: &StepValues) {
        for q in QUANTITIES {
            match q.source {
                Source::Midspan { read, field } => *field(&mut self.midspan) = read(&v.probe),
                Source::Modal { read, field } => {
                    field(&mut self.modal).copy_from_slice(read(v.snap));
                }
                Source::Point { read, field } => {
                    if let Some(pc) = &mut self.probes {
                        // In place, in key order: no lookup, no allocation.
                        for (sample, &k) in pc.message.probes.values_mut().zip(&pc.order) {
                            *field(sample) = read(&v.points[k]);
                        }
                    }
                }
                Source::Dofs { read, field } => {
                    for (vc, dofs) in self.vehicles.iter_mut().zip(&v.layout.dofs) {
                        if !vc.steps.contains(&k) {
                            continue;
                        }
                        field(&mut vc.state).copy_from_slice(&read(v.snap)[dofs.clone()]);
                    }
                }
                Source::Vehicle { read, field } => {
                    for (vc, run) in self.vehicles.iter_mut().zip(v.traffic) {
                        if !vc.steps.contains(&k) {
                            continue;
                        }
                        *field(&mut vc.state) = read(run, v.snap.time);
                    }
                }
                Source::Wheel { read, field } => {
                    for (vc, wheels) in self.vehicles.iter_mut().zip(&v.layout.wheels) {
                        if !vc.steps.contains(&k) {
                            continue;
                        }
                        let values = &read(v.snap)[wheels.clone()];
                        for (wheel, value) in vc.contacts.wheels.iter_mut().zip(values) {
                            *field(wheel) = *value;
                        }
                    }
                }
                Source::WheelFlag { read, field } => {
                    for (vc, wheels) in self.vehicles.iter_mut().zip(&v.layout.wheels) {
                        if !vc.steps.contains(&k) {
                            continue;
                        }
                        let values = &read(v.snap)[wheels.clone()];
                        for (wheel, value) in vc.contacts.wheels.iter_mut().zip(values) {
                            *field(wheel) = *value;
                        }
                    }
                }
            }
        }
    }
}

/// Metadata record `vbi.run` and the resolved config as an attachment.
pub(crate) fn write_header(
    sink: &mut McapSink,
    scenario: &Scenario,
    loaded: &LoadedConfig,
    scene: Option<SceneInfo>,
) -> Result<(), RecordError> {
    let mut meta = BTreeMap::new();
    meta.insert("name".to_string(), scenario.model.name.clone());
    meta.insert("program".to_string(), "vbi".to_string());
    meta.insert("version".to_string(), env!("CARGO_PKG_VERSION").to_string());
    meta.insert("method".to_string(), scenario.method.name().to_string());
    meta.insert("dt".to_string(), format!("{:e}", scenario.dt));
    meta.insert(
        "dt_stable_limit".to_string(),
        format!("{:e}", scenario.stability.dt_max),
    );
    meta.insert("steps".to_string(), scenario.steps.to_string());
    meta.insert(
        "modes".to_string(),
        scenario.model.problem.mode_count().to_string(),
    );
    meta.insert(
        "vehicles".to_string(),
        scenario.model.vehicle_kinds.join(","),
    );
    if let Some(s) = scene {
        meta.insert("scene_rate".to_string(), format!("{}", s.rate));
        meta.insert(
            "deformation_scale".to_string(),
            format!("{}", s.deformation_scale),
        );
    }
    if let Some(traffic) = &scenario.model.traffic {
        meta.insert("traffic".to_string(), traffic.metadata_table());
    }
    meta.insert("config".to_string(), loaded.resolved_toml.clone());
    sink.write_metadata(RUN_METADATA, &meta)?;
    sink.attach(
        "config.toml",
        "application/toml",
        loaded.resolved_toml.as_bytes(),
    )
}

impl Sink for McapRecorder {
    fn step(&mut self, step: &StepRecord) -> Result<(), SinkError> {
        let v = &step.values;
        self.fill(step.step, v);
        let t = time_ns(v.snap.time);
        let sink = &mut self.sink;
        sink.write(self.midspan_ch, t, &self.midspan)?;
        sink.write(self.modal_ch, t, &self.modal)?;
        if let Some(pc) = &self.probes {
            sink.write(pc.ch, t, &pc.message)?;
        }
        for vc in self
            .vehicles
            .iter()
            .filter(|vc| vc.steps.contains(&step.step))
        {
            sink.write(vc.state_ch, t, &vc.state)?;
            sink.write(vc.contacts_ch, t, &vc.contacts)?;
        }
        if let (Some(ch), Some(stats)) = (self.iterations_ch, step.iterations) {
            self.iterations.iterations = stats.iterations;
            self.iterations.residual = stats.residual;
            sink.write(ch, t, &self.iterations)?;
        }
        Ok(())
    }

    fn scene(&mut self, frame: &SceneFrame) -> Result<(), SinkError> {
        let Some((scene_ch, tf_ch)) = self.scene else {
            return Ok(());
        };
        let t = time_ns(frame.time);
        self.sink.write(scene_ch, t, frame.update)?;
        self.sink.write(tf_ch, t, frame.transforms)?;
        Ok(())
    }

    fn traffic(
        &mut self,
        vehicles: &super::proto::TrafficVehicles,
        time: f64,
    ) -> Result<(), SinkError> {
        if let Some(ch) = self.traffic_ch {
            self.sink.write(ch, time_ns(time), vehicles)?;
        }
        Ok(())
    }

    fn finish(self: Box<Self>, summary: &RunSummary, time: f64) -> Result<(), SinkError> {
        let mut this = *self;
        this.sink.write(this.summary_ch, time_ns(time), summary)?;
        this.sink.finish()?;
        Ok(())
    }
}
