//! Executing a scenario: steps the solver, tracks the summary figures on
//! every step, and feeds its sinks — the MCAP recording, and a Rerun stream
//! when asked — through one fan-out: every recorded step, and the 3-D scene
//! (`/scene`, `/tf`) at the scene rate of simulated time. A run that
//! completes, fails or is interrupted closes its sinks by one path, with a
//! summary that says why and the extremes reached.

pub mod compare;
pub(crate) mod summary;
mod traffic;

pub use traffic::{active_stepper, midspan_history_traffic, VehicleMaxima};

use crate::config::schema::Method;
use crate::config::{LoadedConfig, Scenario};
use crate::record::proto::Status;
use crate::record::quantities::{PointValues, ProbeValues, StepValues, TrafficLayout};
use crate::record::{
    McapRecorder, RecordError, SceneFrame, SceneInfo, SinkError, Sinks, StepRecord,
};
use crate::scene::{Scene, SceneError};
use crate::solver::coupled::CoupledStepper;
use crate::solver::implicit::ImplicitStepper;
use crate::solver::probe::PeakTracker;
use crate::solver::problem::Snapshot;
use crate::solver::uncoupled::IterationStats;
use crate::solver::uncoupled::UncoupledStepper;
use crate::solver::{SolverError, Stepper};
use crate::viewer::RerunTarget;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};
use summary::{summary, ContactEvents, Extremes};
use thiserror::Error;

use crate::record::proto::RunSummary;

/// Why a run did not complete.
#[derive(Debug, Error)]
pub enum RunError {
    /// The recording could not be written.
    #[error(transparent)]
    Record(#[from] RecordError),
    /// The solver failed; the recording at `path` holds the steps up to the
    /// failure and a summary with the reason.
    #[error("{source}; the partial run is recorded in {}", path.display())]
    Solver {
        /// The failure.
        source: SolverError,
        /// The (valid) recording.
        path: PathBuf,
    },
    /// The scene rate is not a number of Hz ≥ 0 (nothing was written).
    #[error("scene rate {rate} Hz: must be a finite number >= 0 (0 disables the 3-D scene)")]
    SceneRate {
        /// The rejected rate \[Hz\].
        rate: f64,
    },
    /// The 3-D scene could not be built (nothing was written).
    #[error("3-D scene: {0}")]
    Scene(#[from] SceneError),
    /// A Rerun stream was asked of a build without the `rerun` feature
    /// (nothing was written).
    #[error(
        "--rerun {target}: this vbi was built without Rerun support; \
         rebuild with `cargo build --release --features rerun`"
    )]
    RerunUnavailable {
        /// The requested target.
        target: String,
    },
    /// A stream besides the recording (Rerun) failed; the MCAP recording is
    /// still complete.
    #[error(transparent)]
    Stream(Box<dyn std::error::Error + Send + Sync>),
    /// The run reached its end but no wheel load ever reached the probe (the
    /// vehicles crossed within one step, or the probe sits on a support), so
    /// the impact factor is undefined; the recording says FAILED.
    #[error(
        "no wheel load reached the probe on any step (max static deflection 0): the vehicles \
         crossed the bridge within one step of dt = {dt:e} s, or the probe sits on a support; \
         choose a smaller solver.dt (or a lower speed); the run is recorded in {} as FAILED",
        path.display()
    )]
    NoLoad {
        /// The time step [s].
        dt: f64,
        /// The (valid) recording.
        path: PathBuf,
    },
    /// Interrupted from outside (Ctrl-C, SIGTERM, SIGHUP); the recording is
    /// valid and says so.
    #[error("interrupted at t = {time:.6} s; the partial run is recorded in {}", path.display())]
    Interrupted {
        /// Simulated time reached [s].
        time: f64,
        /// The (valid) recording.
        path: PathBuf,
    },
}

impl From<SinkError> for RunError {
    fn from(e: SinkError) -> Self {
        match e {
            SinkError::Record(e) => Self::Record(e),
            SinkError::Stream(e) => Self::Stream(e),
        }
    }
}

/// How to run: [`RunOptions::new`] and the builder methods.
#[derive(Clone, Debug)]
pub struct RunOptions<'a> {
    /// Output recording.
    pub output: &'a Path,
    /// Show a progress bar (only drawn on a terminal).
    pub progress: bool,
    /// Set to stop the run early (e.g. by a Ctrl-C handler).
    pub interrupt: Option<Arc<AtomicBool>>,
    /// Frames per second of simulated time of the 3-D scene (`/scene`,
    /// `/tf`) \[Hz\]; 0 disables it. [`DEFAULT_SCENE_RATE`] is the CLI's default.
    pub scene_rate: f64,
    /// Also stream the run to Rerun (feature `rerun`): every recorded step's
    /// series, and the 3-D scene at the scene rate.
    pub rerun: Option<RerunTarget>,
}

impl<'a> RunOptions<'a> {
    /// Options recording to `output` with the default scene rate, no
    /// progress bar, no interrupt and no Rerun stream.
    pub fn new(output: &'a Path) -> Self {
        Self {
            output,
            progress: false,
            interrupt: None,
            scene_rate: DEFAULT_SCENE_RATE,
            rerun: None,
        }
    }

    /// With a progress bar (`true`) or without.
    pub fn progress(mut self, on: bool) -> Self {
        self.progress = on;
        self
    }

    /// Stopped early when `flag` is set.
    pub fn interrupt(mut self, flag: Arc<AtomicBool>) -> Self {
        self.interrupt = Some(flag);
        self
    }

    /// With the 3-D scene at `rate` \[Hz of simulated time\] (0: no scene).
    pub fn scene_rate(mut self, rate: f64) -> Self {
        self.scene_rate = rate;
        self
    }

    /// Also streamed to Rerun at `target` (`None`: no stream).
    pub fn rerun(mut self, target: Option<RerunTarget>) -> Self {
        self.rerun = target;
        self
    }
}

/// Default scene rate \[Hz of simulated time\]: smooth playback at real
/// speed, a few frames per crossing of a short model bridge.
pub const DEFAULT_SCENE_RATE: f64 = 30.0;

/// What a completed run reports.
#[derive(Clone, Debug)]
pub struct RunOutcome {
    /// The summary written to `/run/summary`.
    pub summary: RunSummary,
    /// Wall time of the stepping loop (never recorded: recordings are deterministic).
    pub wall_time: Duration,
}

/// How often (in steps) the loop checks the divergence flag and the interrupt.
const CHECK_EVERY: u64 = 256;

/// The stepper of `scenario.method`, built at t = 0: the one place that maps
/// a method to its solver (used by [`execute`] and [`midspan_history`]).
pub fn stepper_for(scenario: &Scenario) -> Result<Box<dyn Stepper + '_>, SolverError> {
    let problem = &scenario.model.problem;
    Ok(match scenario.method {
        Method::Coupled => Box::new(CoupledStepper::new(problem, scenario.dt)?),
        Method::UncoupledModal => Box::new(UncoupledStepper::modal(
            problem,
            scenario.dt,
            scenario.iteration,
        )?),
        Method::UncoupledFull => Box::new(UncoupledStepper::full(
            problem,
            scenario.dt,
            scenario.iteration,
        )?),
        Method::CoupledImplicit => Box::new(ImplicitStepper::new(
            problem,
            scenario.dt,
            scenario.rho_inf,
        )?),
    })
}

/// When the scene's frames are due: frame j at the first step with t ≥ j / rate.
struct SceneClock {
    /// Steps per frame, 1 / (rate Δt) [-].
    steps_per_frame: f64,
    /// Frames drawn so far.
    frames: u64,
}

impl SceneClock {
    /// Step index of the next frame (`u64::MAX` if it lies beyond any step).
    fn next_step(&self) -> u64 {
        // The small offset keeps j · steps_per_frame = 1000.0000001
        // (an exact 1000 in decimal) on step 1000.
        let at = (self.frames as f64 * self.steps_per_frame - 1e-6).ceil();
        if at.is_finite() && at >= 0.0 {
            at as u64
        } else {
            u64::MAX
        }
    }
}

/// The sinks of a run, opened in order: the MCAP recording, then the Rerun
/// stream. Nothing is written when the stream cannot be had.
fn open_sinks(
    scenario: &Scenario,
    loaded: &LoadedConfig,
    opts: &RunOptions,
    scene: Option<&Scene>,
) -> Result<Sinks, RunError> {
    if let (Some(target), false) = (&opts.rerun, crate::viewer::RERUN_ENABLED) {
        return Err(RunError::RerunUnavailable {
            target: target.to_string(),
        });
    }
    let info = scene.map(|s| SceneInfo {
        rate: opts.scene_rate,
        deformation_scale: s.deformation_scale(),
    });
    let mut sinks = Sinks::default();
    sinks.push(Box::new(McapRecorder::create(
        opts.output,
        scenario,
        loaded,
        info,
    )?));
    #[cfg(feature = "rerun")]
    if let Some(target) = &opts.rerun {
        // A failure here drops the recorder, which deletes its partial file.
        let identity = format!("{}\n{}", scenario.method.name(), loaded.resolved_toml);
        let stream = crate::viewer::rerun::RerunSink::open(target, scenario, &identity)
            .map_err(|e| RunError::Stream(Box::new(e)))?;
        sinks.push(Box::new(stream));
    }
    Ok(sinks)
}

/// How the loop ended.
enum End {
    Completed,
    Interrupted { time: f64 },
    Failed(SolverError),
}

/// Runs `scenario` and records it to `opts.output` (and streams it to
/// `opts.rerun`).
pub fn execute(
    scenario: &Scenario,
    loaded: &LoadedConfig,
    opts: &RunOptions,
) -> Result<RunOutcome, RunError> {
    if !(opts.scene_rate.is_finite() && opts.scene_rate >= 0.0) {
        return Err(RunError::SceneRate {
            rate: opts.scene_rate,
        });
    }
    let mut scene = if opts.scene_rate > 0.0 {
        Some(Scene::new(&scenario.model.problem, &scenario.model.probe)?)
    } else {
        None
    };
    let mut sinks = open_sinks(scenario, loaded, opts, scene.as_ref())?;
    let mut tracked = Tracked::default();
    tracked.events.prepare(&scenario.model.problem);
    let bar = opts.progress.then(|| progress_bar(scenario.steps + 1));
    let started = Instant::now();
    let (steps, end) = if let Some(traffic) = &scenario.model.traffic {
        tracked.maxima = VehicleMaxima::new(scenario.model.problem.traffic.len());
        traffic::drive_traffic(
            scenario,
            traffic,
            opts,
            &mut sinks,
            scene.as_mut(),
            &mut tracked,
            bar.as_ref(),
        )?
    } else {
        match stepper_for(scenario) {
            Err(e) => (0, End::Failed(e)),
            Ok(mut stepper) => drive(
                scenario,
                opts,
                stepper.as_mut(),
                &mut sinks,
                scene.as_mut(),
                &mut tracked,
                bar.as_ref(),
            )?,
        }
    };
    let wall_time = started.elapsed();
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
    finish(sinks, scenario, &tracked, steps, end, opts)
        .map(|summary| RunOutcome { summary, wall_time })
}

/// What a stepping loop hands on after each step, shared by plain and
/// traffic runs: the sanity and interrupt checks (every recorded step, scene
/// frame and `CHECK_EVERY` steps), the recorded step to the sinks at the
/// recording interval, the scene at its rate.
struct StepFeed<'a> {
    scenario: &'a Scenario,
    opts: &'a RunOptions<'a>,
    layout: TrafficLayout,
    points: Vec<PointValues>,
    every: u64,
    clock: SceneClock,
    /// One integer compare per step between scene frames.
    next_scene: u64,
}

impl<'a> StepFeed<'a> {
    fn new(scenario: &'a Scenario, opts: &'a RunOptions<'a>, with_scene: bool) -> Self {
        let clock = SceneClock {
            steps_per_frame: 1.0 / (opts.scene_rate * scenario.dt),
            frames: 0,
        };
        let next_scene = if with_scene {
            clock.next_step()
        } else {
            u64::MAX
        };
        Self {
            scenario,
            opts,
            layout: TrafficLayout::new(&scenario.model.problem.traffic),
            points: vec![(0.0, 0.0, 0.0); scenario.model.probes.len()],
            every: scenario.record_every.max(1),
            clock,
            next_scene,
        }
    }

    /// Hands on step `k` (state `snap`, `sane` if the stepped state is
    /// finite); `Some(end)` when the run must stop there.
    #[allow(clippy::too_many_arguments)]
    fn step(
        &mut self,
        k: u64,
        snap: &Snapshot,
        sane: bool,
        probe: ProbeValues,
        iterations: Option<IterationStats>,
        sinks: &mut Sinks,
        scene: Option<&mut Scene>,
        bar: Option<&indicatif::ProgressBar>,
    ) -> Result<Option<End>, RunError> {
        let scenario = self.scenario;
        let record = k.is_multiple_of(self.every) || k == scenario.steps;
        let frame = k >= self.next_scene;
        if record || frame || k.is_multiple_of(CHECK_EVERY) {
            if !sane {
                let e = SolverError::Diverged {
                    step: k,
                    time: snap.time,
                };
                return Ok(Some(End::Failed(e)));
            }
            if self
                .opts
                .interrupt
                .as_ref()
                .is_some_and(|f| f.load(Ordering::Relaxed))
            {
                return Ok(Some(End::Interrupted { time: snap.time }));
            }
            if let Some(bar) = bar {
                bar.set_position(k);
            }
        }
        if record {
            for (value, p) in self.points.iter_mut().zip(&scenario.model.probes) {
                *value = p.dynamic(snap);
            }
            sinks.step(&StepRecord {
                step: k,
                values: StepValues {
                    snap,
                    probe,
                    points: &self.points,
                    traffic: &scenario.model.problem.traffic,
                    layout: &self.layout,
                },
                iterations,
            })?;
        }
        if let (true, Some(scene)) = (frame, scene) {
            scene.update(snap);
            sinks.scene(&SceneFrame {
                step: k,
                time: snap.time,
                update: scene.scene_update(),
                transforms: scene.transforms(),
            })?;
            self.clock.frames += 1;
            self.next_scene = self.clock.next_step().max(k + 1);
        }
        Ok(None)
    }
}

/// The figures tracked on every step.
#[derive(Default)]
struct Tracked {
    peaks: PeakTracker,
    extremes: Extremes,
    events: ContactEvents,
    /// A traffic run's per-vehicle maxima (empty otherwise).
    maxima: VehicleMaxima,
}

/// The stepping loop: steps to the end (or a failure, or the interrupt),
/// feeding `sinks` every recorded step and every scene frame. Returns the
/// steps done and why it stopped.
fn drive(
    scenario: &Scenario,
    opts: &RunOptions,
    stepper: &mut dyn Stepper,
    sinks: &mut Sinks,
    mut scene: Option<&mut Scene>,
    tracked: &mut Tracked,
    bar: Option<&indicatif::ProgressBar>,
) -> Result<(u64, End), RunError> {
    let probe = &scenario.model.probe;
    let mut feed = StepFeed::new(scenario, opts, scene.is_some());
    for k in 0..=scenario.steps {
        if let Err(e) = stepper.advance() {
            return Ok((k, End::Failed(e)));
        }
        let snap = stepper.snapshot();
        let (w, w_dot, w_ddot) = probe.dynamic(snap);
        let w_static = probe.static_deflection(snap);
        tracked.peaks.update(snap.time, w, w_static);
        tracked.extremes.update(w_ddot, &snap.contact_force);
        tracked.events.update(snap);
        let values = ProbeValues {
            w,
            w_dot,
            w_ddot,
            w_static,
        };
        let fed = feed.step(
            k,
            snap,
            snap.is_sane(),
            values,
            stepper.iteration_stats(),
            sinks,
            scene.as_deref_mut(),
            bar,
        )?;
        if let Some(end) = fed {
            return Ok((k, end));
        }
    }
    Ok((scenario.steps, End::Completed))
}

/// The one end of every run: the summary (with the extremes reached) to
/// every sink, then the outcome.
fn finish(
    sinks: Sinks,
    scenario: &Scenario,
    tracked: &Tracked,
    steps: u64,
    end: End,
    opts: &RunOptions,
) -> Result<RunSummary, RunError> {
    // A completed run whose probe never saw a static load has no impact
    // factor (0/0): a failure, never a COMPLETED NaN.
    let no_load = matches!(end, End::Completed) && tracked.peaks.max_static <= 0.0;
    let (status, reason) = match &end {
        End::Completed if no_load => (
            Status::Failed,
            format!(
                "no wheel load reached the probe on any step: the vehicles crossed within one \
                 step of dt = {:e} s, or the probe sits on a support",
                scenario.dt
            ),
        ),
        End::Completed => (Status::Completed, String::new()),
        End::Interrupted { .. } => (
            Status::Interrupted,
            "interrupted by a signal (Ctrl-C, SIGTERM or SIGHUP)".to_owned(),
        ),
        End::Failed(e) => (Status::Failed, e.to_string()),
    };
    let summary = summary(
        scenario,
        &tracked.peaks,
        &tracked.extremes,
        &tracked.events,
        steps,
        status,
        reason,
    );
    let time = match end {
        End::Interrupted { time } => time,
        _ => steps as f64 * scenario.dt,
    };
    let mut sinks = sinks;
    if let Some(t) = &scenario.model.traffic {
        sinks.traffic(&traffic::vehicle_list(scenario, t, &tracked.maxima), time)?;
    }
    sinks.finish(&summary, time)?;
    let path = opts.output.to_path_buf();
    match end {
        End::Completed if no_load => Err(RunError::NoLoad {
            dt: scenario.dt,
            path,
        }),
        End::Completed => Ok(summary),
        End::Interrupted { time } => Err(RunError::Interrupted { time, path }),
        End::Failed(source) => Err(RunError::Solver { source, path }),
    }
}

/// What a run's summary says about wheels leaving the deck, as one warning
/// line (docs/liftoff.md): tensile tyre forces of the bilateral model, which
/// a real tyre cannot carry. `None` when no tyre force went tensile.
pub fn liftoff_warning(scenario: &Scenario, s: &RunSummary) -> Option<String> {
    if s.tensile_contacts == 0 {
        return None;
    }
    let (v, w) = (s.first_tensile_vehicle, s.first_tensile_wheel);
    let kind = scenario
        .model
        .problem
        .traffic
        .get(v as usize)
        .map_or("?", |run| run.vehicle.kind.as_str());
    Some(format!(
        "a tyre force went tensile: first at t = {:.6} s, x = {:.4} m, vehicle {v} ({kind}) \
         wheel {w}; {} contact(s), {} episode(s), most tensile {:.4e} N. A tyre cannot pull \
         the deck down: past that time the bilateral answer is not physical; set \
         vehicles.{v}.contact = \"unilateral\" to let wheels leave the deck",
        s.first_tensile_time,
        s.first_tensile_x,
        s.tensile_contacts,
        s.tensile_episodes,
        s.most_tensile_force
    ))
}

fn progress_bar(len: u64) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(len);
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "{spinner} [{elapsed_precise}] {wide_bar} {pos}/{len} steps ({eta})",
    ) {
        bar.set_style(style);
    }
    bar
}

/// The probe's deflection history of a run, every step, without recording:
/// what tests, benchmarks and parameter studies need.
#[derive(Clone, Debug, Default)]
pub struct MidspanHistory {
    /// Time of each step [s].
    pub time: Vec<f64>,
    /// Dynamic deflection at the probe [m, up positive].
    pub displacement: Vec<f64>,
    /// Quasi-static deflection at the probe [m].
    pub static_displacement: Vec<f64>,
    /// Peaks over the run.
    pub peaks: PeakTracker,
    /// Contact-force iterations of each step (0 for t = 0); empty for a
    /// method that does not iterate.
    pub iterations: Vec<u32>,
}

impl MidspanHistory {
    /// Mean iterations per step (t = 0 excluded); `None` for a method that
    /// does not iterate.
    pub fn mean_iterations(&self) -> Option<f64> {
        let steps = self.iterations.len().checked_sub(1).filter(|s| *s > 0)?;
        let total: u64 = self.iterations[1..].iter().map(|&k| u64::from(k)).sum();
        Some(total as f64 / steps as f64)
    }
}

/// Steps `scenario` with its method and collects the probe history.
pub fn midspan_history(scenario: &Scenario) -> Result<MidspanHistory, SolverError> {
    if let Some(traffic) = &scenario.model.traffic {
        return midspan_history_traffic(scenario, traffic).map(|(h, _)| h);
    }
    let mut stepper = stepper_for(scenario)?;
    let probe = &scenario.model.probe;
    let n = scenario.steps as usize + 1;
    let mut h = MidspanHistory {
        time: Vec::with_capacity(n),
        displacement: Vec::with_capacity(n),
        static_displacement: Vec::with_capacity(n),
        peaks: PeakTracker::default(),
        iterations: Vec::with_capacity(if scenario.method.is_iterative() { n } else { 0 }),
    };
    for k in 0..=scenario.steps {
        stepper.advance()?;
        if let Some(stats) = stepper.iteration_stats() {
            h.iterations.push(stats.iterations);
        }
        let snap = stepper.snapshot();
        if k % CHECK_EVERY == 0 && !snap.is_sane() {
            return Err(SolverError::Diverged {
                step: k,
                time: snap.time,
            });
        }
        let (w, _, _) = probe.dynamic(snap);
        let ws = probe.static_deflection(snap);
        h.peaks.update(snap.time, w, ws);
        h.time.push(snap.time);
        h.displacement.push(w);
        h.static_displacement.push(ws);
    }
    Ok(h)
}
