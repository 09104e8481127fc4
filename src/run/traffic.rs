//! Running a `[traffic]` scenario: the loop of [`super::execute`] and
//! [`super::midspan_history`] over [`crate::solver::active::step_active`],
//! so only the vehicles near the deck are stepped. The sinks see the whole
//! traffic's snapshot; the quasi-static deflection and the extremes are
//! summed over the active vehicles only (the others are off the deck and
//! contribute exact zeros).
//!
//! Also the traffic's own figures: per vehicle, the largest probe deflection
//! and wheel force while it is on the span.

use super::*;
use crate::solver::active::{step_active, ActiveStep, ActiveTraffic, BuildStepper, Resumable};
use crate::solver::problem::Problem;
use std::ops::ControlFlow;

/// The method's stepper for the active vehicles' `problem`, handing out step
/// `first` on its first advance (the builder of
/// [`crate::solver::active::step_active`] for `scenario.method`).
///
/// # Errors
/// The stepper's construction error.
pub fn active_stepper<'p>(
    scenario: &Scenario,
    problem: &'p Problem,
    first: u64,
) -> Result<Box<dyn Resumable + 'p>, SolverError> {
    Ok(match scenario.method {
        Method::Coupled => Box::new(CoupledStepper::new_at(problem, scenario.dt, first)?),
        Method::CoupledImplicit => {
            // The implicit stepper hands out the state it holds first: hold
            // step first − 1 (overwritten by the carried state) and skip it.
            let at = first.saturating_sub(1);
            let mut s = ImplicitStepper::new_at(problem, scenario.dt, scenario.rho_inf, at)?;
            if first > 0 {
                s.step();
            }
            Box::new(s)
        }
        // As the implicit stepper: hold step first − 1, hand it out unseen,
        // and step to `first` from the carried state.
        Method::UncoupledModal | Method::UncoupledFull => {
            let (at, dt, it) = (first.saturating_sub(1), scenario.dt, scenario.iteration);
            let mut s: Box<dyn Resumable + 'p> = if scenario.method == Method::UncoupledModal {
                Box::new(UncoupledStepper::modal_at(problem, dt, it, at)?)
            } else {
                Box::new(UncoupledStepper::full_at(problem, dt, it, at)?)
            };
            if first > 0 {
                s.advance()?;
            }
            s
        }
    })
}

/// Per vehicle of a traffic: the largest response while it is on the span.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct VehicleMaxima {
    /// max |w| at the probe [m] while any of its contacts is on the deck.
    pub max_displacement: Vec<f64>,
    /// max contact force [N] of its wheels while on the deck.
    pub max_wheel_force: Vec<f64>,
}

impl VehicleMaxima {
    /// Zeros for `n` vehicles.
    pub fn new(n: usize) -> Self {
        Self {
            max_displacement: vec![0.0; n],
            max_wheel_force: vec![0.0; n],
        }
    }

    /// One step: the active vehicles on the deck take the probe's |w| and
    /// their wheels' forces (`first_contact` as [`first_contacts`]).
    fn update(&mut self, w: f64, view: &ActiveStep<'_>, first_contact: &[usize]) {
        let snap = view.full;
        for &i in view.vehicles {
            let mut on = false;
            for c in first_contact[i]..first_contact[i + 1] {
                if snap.on_bridge[c] {
                    on = true;
                    self.max_wheel_force[i] = self.max_wheel_force[i].max(snap.contact_force[c]);
                }
            }
            if on {
                self.max_displacement[i] = self.max_displacement[i].max(w.abs());
            }
        }
    }
}

/// Σ static load × influence over the active vehicles' contacts, in
/// contact order (the inactive ones are off the deck: exact zeros).
fn static_deflection(
    probe: &crate::solver::probe::MidspanProbe,
    view: &ActiveStep<'_>,
    first_contact: &[usize],
) -> f64 {
    let snap = view.full;
    let mut s = 0.0;
    for &i in view.vehicles {
        for c in first_contact[i]..first_contact[i + 1] {
            s += probe.static_loads[c] * (probe.influence)(snap.contact_x[c], snap.contact_y[c]);
        }
    }
    s
}

/// First contact index of each vehicle in the whole traffic, then the total.
fn first_contacts(problem: &Problem) -> Vec<usize> {
    let mut out = Vec::with_capacity(problem.traffic.len() + 1);
    let mut c = 0;
    out.push(0);
    for run in &problem.traffic {
        c += run.vehicle.contacts.len();
        out.push(c);
    }
    out
}

/// [`super::midspan_history`] of a traffic scenario, with the per-vehicle maxima.
pub fn midspan_history_traffic(
    scenario: &Scenario,
    traffic: &ActiveTraffic,
) -> Result<(MidspanHistory, VehicleMaxima), SolverError> {
    let problem = &scenario.model.problem;
    let probe = &scenario.model.probe;
    let n = scenario.steps as usize + 1;
    let mut h = MidspanHistory {
        time: Vec::with_capacity(n),
        displacement: Vec::with_capacity(n),
        static_displacement: Vec::with_capacity(n),
        peaks: PeakTracker::default(),
        iterations: Vec::with_capacity(if scenario.method.is_iterative() { n } else { 0 }),
    };
    let mut maxima = VehicleMaxima::new(problem.traffic.len());
    let first = first_contacts(problem);
    let mut diverged = None;
    let builder: &BuildStepper<'_> = &|p, k| active_stepper(scenario, p, k);
    let done = step_active(
        problem,
        traffic,
        scenario.dt,
        scenario.steps,
        builder,
        &mut |view| {
            if let Some(stats) = view.iterations {
                h.iterations.push(stats.iterations);
            }
            let snap = view.full;
            if view.step % CHECK_EVERY == 0 && !view.active.is_sane() {
                diverged = Some(SolverError::Diverged {
                    step: view.step,
                    time: snap.time,
                });
                return ControlFlow::Break(());
            }
            let (w, _, _) = probe.dynamic(snap);
            let ws = static_deflection(probe, view, &first);
            h.peaks.update(snap.time, w, ws);
            h.time.push(snap.time);
            h.displacement.push(w);
            h.static_displacement.push(ws);
            maxima.update(w, view, &first);
            ControlFlow::Continue(())
        },
    )
    .map_err(|f| f.error)?;
    match diverged {
        Some(e) if !done => Err(e),
        _ => Ok((h, maxima)),
    }
}

/// [`super::drive`] for a traffic scenario: the same sinks, checks and
/// scene frames, over the active vehicles.
pub(super) fn drive_traffic(
    scenario: &Scenario,
    traffic: &ActiveTraffic,
    opts: &RunOptions,
    sinks: &mut Sinks,
    mut scene: Option<&mut Scene>,
    tracked: &mut Tracked,
    bar: Option<&indicatif::ProgressBar>,
) -> Result<(u64, End), RunError> {
    let problem = &scenario.model.problem;
    let probe = &scenario.model.probe;
    let first = first_contacts(problem);
    let mut feed = StepFeed::new(scenario, opts, scene.is_some());
    let mut stop: Option<Result<(u64, End), RunError>> = None;
    let builder: &BuildStepper<'_> = &|p, k| active_stepper(scenario, p, k);
    let result = step_active(
        problem,
        traffic,
        scenario.dt,
        scenario.steps,
        builder,
        &mut |view| {
            let k = view.step;
            let snap = view.full;
            let (w, w_dot, w_ddot) = probe.dynamic(snap);
            let w_static = static_deflection(probe, view, &first);
            tracked.peaks.update(snap.time, w, w_static);
            tracked.extremes.update(w_ddot, &view.active.contact_force);
            tracked.events.update(snap);
            tracked.maxima.update(w, view, &first);
            let values = ProbeValues {
                w,
                w_dot,
                w_ddot,
                w_static,
            };
            let fed = feed.step(
                k,
                snap,
                view.active.is_sane(),
                values,
                view.iterations,
                sinks,
                scene.as_deref_mut(),
                bar,
            );
            match fed {
                Ok(None) => ControlFlow::Continue(()),
                Ok(Some(end)) => {
                    stop = Some(Ok((k, end)));
                    ControlFlow::Break(())
                }
                Err(e) => {
                    stop = Some(Err(e));
                    ControlFlow::Break(())
                }
            }
        },
    );
    match (result, stop) {
        (Err(f), _) => Ok((f.step, End::Failed(f.error))),
        (Ok(_), Some(stop)) => stop,
        (Ok(_), None) => Ok((scenario.steps, End::Completed)),
    }
}

/// The `/traffic/vehicles` message: the generated list with each vehicle's maxima.
pub(super) fn vehicle_list(
    scenario: &Scenario,
    traffic: &ActiveTraffic,
    maxima: &VehicleMaxima,
) -> crate::record::proto::TrafficVehicles {
    use crate::record::proto::{TrafficVehicle, TrafficVehicles};
    let runs = &scenario.model.problem.traffic;
    let vehicles = traffic
        .generated
        .iter()
        .enumerate()
        .map(|(i, g)| TrafficVehicle {
            id: g.id as u32,
            template: g.template as u32,
            kind: traffic.templates[g.template].0.clone(),
            lane: g.lane as u32,
            lane_y: runs[i].lane,
            direction: if g.direction < 0.0 { -1 } else { 1 },
            speed: g.speed,
            gross_weight: g.gross_weight.unwrap_or(traffic.templates[g.template].1),
            entry_time: traffic.join_time[i],
            exit_time: traffic.leave_time[i],
            max_displacement: maxima.max_displacement.get(i).copied().unwrap_or(0.0),
            max_wheel_force: maxima.max_wheel_force.get(i).copied().unwrap_or(0.0),
        })
        .collect();
    TrafficVehicles {
        seed: traffic.seed,
        settling: traffic.settling,
        max_active: traffic.max_active(scenario.dt) as u32,
        vehicles,
    }
}
