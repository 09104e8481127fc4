//! Snapshot → protobuf channels. Channels are registered once; messages are
//! kept and refilled in place so recording a step reuses their buffers. The
//! 3-D scene (`/scene`, `/tf`) is written at its own rate of simulated time.

use crate::config::{LoadedConfig, Scenario};
use crate::record::proto::{
    DeckProbes, MidspanDeflection, ModalState, ProbeSample, RunSummary, SolverIterations, Status,
    VehicleState, WheelContact, WheelContacts,
};
use crate::record::{ChannelId, McapSink, RecordError, Topic};
use crate::scene::{Scene, SceneError};
use crate::solver::probe::PeakTracker;
use crate::solver::problem::Snapshot;
use crate::solver::uncoupled::IterationStats;
use std::collections::BTreeMap;

/// Extremes tracked on every step besides the probe's peaks.
#[derive(Clone, Copy, Debug)]
pub(super) struct Extremes {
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
    pub fn update(&mut self, acceleration: f64, forces: &[f64]) {
        self.max_acceleration = self.max_acceleration.max(acceleration.abs());
        for f in forces {
            self.min_contact_force = self.min_contact_force.min(*f);
        }
    }
}

struct VehicleChannels {
    state_ch: ChannelId,
    contacts_ch: ChannelId,
    state: VehicleState,
    contacts: WheelContacts,
    /// Range of this vehicle's dofs in Snapshot::z and contacts in Snapshot::contact_*.
    dofs: std::ops::Range<usize>,
    wheels: std::ops::Range<usize>,
}

/// `/bridge/probes`: the message, its entries kept in name order, and for
/// each entry (in that order) the index of its probe in `Model::probes`.
struct ProbeChannel {
    ch: ChannelId,
    message: DeckProbes,
    order: Vec<usize>,
}

/// The scene channels and when their next frame is due.
struct SceneChannels {
    scene: Scene,
    scene_ch: ChannelId,
    tf_ch: ChannelId,
    /// Frames per second of simulated time [Hz].
    rate: f64,
    /// Steps per frame, 1 / (rate Δt) [-].
    steps_per_frame: f64,
    /// Frames written so far.
    frames: u64,
}

pub(super) struct Recorder {
    midspan_ch: ChannelId,
    modal_ch: ChannelId,
    summary_ch: ChannelId,
    midspan: MidspanDeflection,
    modal: ModalState,
    vehicles: Vec<VehicleChannels>,
    /// `/bridge/probes`, registered when the config declares probes.
    probes: Option<ProbeChannel>,
    /// `/solver/iterations`, registered for the iterative methods only.
    iterations_ch: Option<ChannelId>,
    iterations: SolverIterations,
    scene: Option<SceneChannels>,
}

/// Why the recorder could not be set up.
#[derive(Debug)]
pub(super) enum SetupError {
    Record(RecordError),
    Scene(SceneError),
}

impl From<RecordError> for SetupError {
    fn from(e: RecordError) -> Self {
        SetupError::Record(e)
    }
}

fn ns(t: f64) -> u64 {
    (t * 1e9).round().max(0.0) as u64
}

impl Recorder {
    /// Registers every channel; `/scene` and `/tf` only when `scene_rate`
    /// [Hz of simulated time, validated > 0 or 0] is above 0.
    pub fn new(
        sink: &mut McapSink,
        scenario: &Scenario,
        scene_rate: f64,
    ) -> Result<Self, SetupError> {
        let problem = &scenario.model.problem;
        let midspan_ch = sink.add_topic(Topic::Midspan)?;
        let modal_ch = sink.add_topic(Topic::Modal)?;
        let r = problem.mode_count();
        let mut vehicles = Vec::new();
        let (mut dof, mut wheel) = (0, 0);
        let loads = problem.static_wheel_loads();
        for (i, run) in problem.traffic.iter().enumerate() {
            let ndv = run.vehicle.dof_count();
            let nt = run.vehicle.contacts.len();
            let wheels = (wheel..wheel + nt)
                .map(|c| WheelContact {
                    static_force: loads[c],
                    ..Default::default()
                })
                .collect();
            vehicles.push(VehicleChannels {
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
                dofs: dof..dof + ndv,
                wheels: wheel..wheel + nt,
            });
            dof += ndv;
            wheel += nt;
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
        let scene = if scene_rate > 0.0 {
            let scene = Scene::new(problem, &scenario.model.probe).map_err(SetupError::Scene)?;
            Some(SceneChannels {
                scene,
                scene_ch: sink.add_topic(Topic::Scene)?,
                tf_ch: sink.add_topic(Topic::Tf)?,
                rate: scene_rate,
                steps_per_frame: 1.0 / (scene_rate * scenario.dt),
                frames: 0,
            })
        } else {
            None
        };
        Ok(Self {
            midspan_ch,
            modal_ch,
            summary_ch,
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
            scene,
        })
    }

    /// Step index of the next scene frame (`u64::MAX` without a scene):
    /// frame j is drawn at the first step with t ≥ j / rate.
    pub fn next_scene_step(&self) -> u64 {
        match &self.scene {
            Some(s) => {
                // The small offset keeps j · steps_per_frame = 1000.0000001
                // (an exact 1000 in decimal) on step 1000.
                let at = (s.frames as f64 * s.steps_per_frame - 1e-6).ceil();
                if at.is_finite() && at >= 0.0 {
                    at as u64
                } else {
                    u64::MAX
                }
            }
            None => u64::MAX,
        }
    }

    /// The scene as last drawn (`None` without a scene).
    pub fn scene(&self) -> Option<&Scene> {
        self.scene.as_ref().map(|s| &s.scene)
    }

    /// Draws the scene of `snap` and writes it on `/scene`, and each
    /// vehicle's frame on `/tf`, all stamped with the snapshot's time.
    /// Returns the step of the next frame, always after `step` (the index of `snap`).
    pub fn write_scene(
        &mut self,
        sink: &mut McapSink,
        snap: &Snapshot,
        step: u64,
    ) -> Result<u64, RecordError> {
        let Some(s) = &mut self.scene else {
            return Ok(u64::MAX);
        };
        let t = ns(snap.time);
        s.scene.update(snap);
        sink.write(s.scene_ch, t, s.scene.scene_update())?;
        for tf in s.scene.transforms() {
            sink.write(s.tf_ch, t, tf)?;
        }
        s.frames += 1;
        Ok(self.next_scene_step().max(step + 1))
    }
    /// Metadata record `vbi.run` and the resolved config as an attachment.
    pub fn write_header(
        &mut self,
        sink: &mut McapSink,
        scenario: &Scenario,
        loaded: &LoadedConfig,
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
        if let Some(s) = &self.scene {
            meta.insert("scene_rate".to_string(), format!("{}", s.rate));
            meta.insert(
                "deformation_scale".to_string(),
                format!("{}", s.scene.deformation_scale()),
            );
        }
        meta.insert("config".to_string(), loaded.resolved_toml.clone());
        sink.write_metadata("vbi.run", &meta)?;
        sink.attach(
            "config.toml",
            "application/toml",
            loaded.resolved_toml.as_bytes(),
        )
    }

    /// Writes every per-step channel for one snapshot.
    pub fn write_step(
        &mut self,
        sink: &mut McapSink,
        scenario: &Scenario,
        snap: &Snapshot,
        (w, w_dot, w_ddot, w_static): (f64, f64, f64, f64),
    ) -> Result<(), RecordError> {
        let t = ns(snap.time);
        self.midspan.displacement = w;
        self.midspan.velocity = w_dot;
        self.midspan.acceleration = w_ddot;
        self.midspan.static_displacement = w_static;
        sink.write(self.midspan_ch, t, &self.midspan)?;
        self.modal.q.copy_from_slice(&snap.q);
        self.modal.q_dot.copy_from_slice(&snap.q_dot);
        self.modal.q_ddot.copy_from_slice(&snap.q_ddot);
        sink.write(self.modal_ch, t, &self.modal)?;
        if let Some(pc) = &mut self.probes {
            // In place, in key order: no lookup, no allocation.
            for (sample, &k) in pc.message.probes.values_mut().zip(&pc.order) {
                let (w, v, a) = scenario.model.probes[k].dynamic(snap);
                sample.displacement = w;
                sample.velocity = v;
                sample.acceleration = a;
            }
            sink.write(pc.ch, t, &pc.message)?;
        }
        for (vc, run) in self
            .vehicles
            .iter_mut()
            .zip(&scenario.model.problem.traffic)
        {
            vc.state.z.copy_from_slice(&snap.z[vc.dofs.clone()]);
            vc.state.z_dot.copy_from_slice(&snap.z_dot[vc.dofs.clone()]);
            vc.state
                .z_ddot
                .copy_from_slice(&snap.z_ddot[vc.dofs.clone()]);
            vc.state.position = run.start + run.velocity * snap.time;
            sink.write(vc.state_ch, t, &vc.state)?;
            for (wheel, c) in vc.contacts.wheels.iter_mut().zip(vc.wheels.clone()) {
                wheel.x = snap.contact_x[c];
                wheel.y = snap.contact_y[c];
                wheel.force = snap.contact_force[c];
                wheel.deck_displacement = snap.deck_displacement[c];
                wheel.roughness = snap.roughness[c];
                wheel.on_bridge = snap.on_bridge[c];
            }
            sink.write(vc.contacts_ch, t, &vc.contacts)?;
        }
        Ok(())
    }

    /// Writes `/solver/iterations` for one recorded step (iterative methods only).
    pub fn write_iterations(
        &mut self,
        sink: &mut McapSink,
        time: f64,
        stats: IterationStats,
    ) -> Result<(), RecordError> {
        let Some(ch) = self.iterations_ch else {
            return Ok(());
        };
        self.iterations.iterations = stats.iterations;
        self.iterations.residual = stats.residual;
        sink.write(ch, ns(time), &self.iterations)
    }

    pub fn write_summary(
        &mut self,
        sink: &mut McapSink,
        summary: &RunSummary,
        time: f64,
    ) -> Result<(), RecordError> {
        sink.write(self.summary_ch, ns(time), summary)
    }
}

/// The run's summary figures.
pub(super) fn summary(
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
    }
}
