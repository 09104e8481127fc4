//! Cost follows the vehicles on the bridge: a traffic run keeps in the
//! supersystem only the vehicles near the deck. A vehicle joins a settling
//! distance before the deck (in static equilibrium on the road under its
//! wheels, as every vehicle starts) and leaves on the first step its
//! trailing contact is past the deck's far end. Between two such events the
//! set is constant: one stepper (any [`Resumable`] method) is built for the
//! active vehicles and the state — the bridge's modal coordinates and the
//! staying vehicles' dofs, every time level the method holds — is carried
//! over bit for bit. A vehicle off the deck has ψ = 0, so it neither loads
//! the bridge nor feels it: removing it changes nothing the bridge sees.
//!
//! Cost per step is the method's for the active vehicles (O(nt·r + m²·r + Σ
//! ndv²) for `coupled` with nt, m, ndv of the active set) plus copying their
//! state into the whole traffic's snapshot. A stepper is built once per
//! change of the active set (two per vehicle): those events allocate;
//! the steps between them do not.
//!
//! Not for: generating the traffic ([`crate::model::traffic`]) or reading
//! it from a config.

use crate::model::traffic::{GeneratedVehicle, SharedDeck};
use crate::model::Deck;
use crate::solver::problem::{Problem, Snapshot};
use crate::solver::uncoupled::IterationStats;
use crate::solver::{SolverError, Stepper};
use std::ops::{ControlFlow, Range};
use std::sync::Arc;

/// A stepper whose state can be carried over to another built on a problem
/// with other vehicles: its time levels, each laid out as the r modal
/// coordinates then each vehicle's dofs in problem order.
pub trait Resumable: Stepper {
    /// Number of state vectors held.
    fn level_count(&self) -> usize;
    /// State vector `i` (length r + Σ ndv).
    fn level_mut(&mut self, i: usize) -> &mut [f64];
}

impl Resumable for crate::solver::coupled::CoupledStepper<'_> {
    fn level_count(&self) -> usize {
        2
    }
    fn level_mut(&mut self, i: usize) -> &mut [f64] {
        let (prev, curr) = self.levels_mut();
        if i == 0 {
            prev
        } else {
            curr
        }
    }
}

impl Resumable for crate::solver::implicit::ImplicitStepper<'_> {
    fn level_count(&self) -> usize {
        4
    }
    fn level_mut(&mut self, i: usize) -> &mut [f64] {
        let [d, v, a, n] = self.levels_mut();
        match i {
            0 => d,
            1 => v,
            2 => a,
            _ => n,
        }
    }
}

/// The traffic of a run: the generated list and when each vehicle is in the
/// supersystem.
#[derive(Clone)]
pub struct ActiveTraffic {
    /// The deck, shared with the problems of the active vehicles.
    pub deck: Arc<dyn Deck + Send + Sync>,
    /// The generated vehicles, in problem order.
    pub generated: Vec<GeneratedVehicle>,
    /// Per vehicle: time [s] it joins (its leading contact at the settling
    /// distance before the deck).
    pub join_time: Vec<f64>,
    /// Per vehicle: time [s] its trailing contact leaves the deck.
    pub leave_time: Vec<f64>,
    /// Settling distance [m].
    pub settling: f64,
    /// Seed of the generator.
    pub seed: u64,
    /// Per template: vehicle type and its own gross weight [N].
    pub templates: Vec<(String, f64)>,
}

impl std::fmt::Debug for ActiveTraffic {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ActiveTraffic")
            .field("vehicles", &self.generated.len())
            .field("settling", &self.settling)
            .field("seed", &self.seed)
            .finish()
    }
}

/// Time [s] the last contact of `run` leaves the deck `(x0, x1)` (as
/// [`Problem::crossing_end_time`] finds it).
pub fn exit_time(run: &crate::solver::problem::VehicleRun, deck: (f64, f64)) -> f64 {
    let mut t_end: f64 = 0.0;
    for i in 0..run.vehicle.contacts.len() {
        let x = run.contact_x(i, 0.0);
        let exit = if run.velocity > 0.0 { deck.1 } else { deck.0 };
        t_end = t_end.max((exit - x) / run.velocity);
    }
    t_end
}

impl ActiveTraffic {
    /// Step at which vehicle `i` joins: the first with t ≥ its join time.
    pub fn join_step(&self, i: usize, dt: f64) -> u64 {
        (self.join_time[i] / dt).ceil().max(0.0) as u64
    }

    /// Step at which vehicle `i` leaves: the first with t > its exit time.
    pub fn leave_step(&self, i: usize, dt: f64) -> u64 {
        (self.leave_time[i] / dt).floor().max(0.0) as u64 + 1
    }

    /// A small problem whose central-difference stability limit stands for
    /// the traffic's: per (template, lane) its heaviest vehicle, all joining
    /// at t = 0 (so they meet on the deck), and the longest time [s] one of
    /// them stays in the supersystem. Heavier instances of a template couple
    /// more stiffly to the bridge (same frequencies of their own), so the
    /// heaviest sets the limit; more vehicles of one kind at once move it
    /// little next to the `AUTO_FRACTION` margin.
    pub fn stability_problem(&self, full: &Problem) -> (Problem, f64) {
        let mut pick: Vec<(usize, usize, usize)> = Vec::new(); // (template, lane, vehicle)
        for (i, g) in self.generated.iter().enumerate() {
            let weight = |k: usize| {
                self.generated[k]
                    .gross_weight
                    .unwrap_or(self.templates[g.template].1)
            };
            match pick
                .iter_mut()
                .find(|(t, l, _)| *t == g.template && *l == g.lane)
            {
                Some(p) => {
                    if weight(i) > weight(p.2) {
                        p.2 = i;
                    }
                }
                None => pick.push((g.template, g.lane, i)),
            }
        }
        let mut stay: f64 = 0.0;
        let traffic = pick
            .iter()
            .map(|&(_, _, i)| {
                let run = &full.traffic[i];
                stay = stay.max(self.leave_time[i] - self.join_time[i]);
                crate::solver::problem::VehicleRun {
                    start: run.start + run.velocity * self.join_time[i],
                    ..run.clone()
                }
            })
            .collect();
        let problem = Problem {
            modal: full.modal.clone(),
            two_xi_omega: full.two_xi_omega.clone(),
            deck: Box::new(SharedDeck(self.deck.clone())),
            roughness: full.roughness.clone(),
            traffic,
            fe: None,
        };
        (problem, stay)
    }

    /// The generated list as CSV for the recording's metadata: id, template,
    /// lane, direction, speed [m/s], gross weight [N], entry and exit times [s].
    pub fn metadata_table(&self) -> String {
        let mut out =
            String::from("id,template,lane,direction,speed,gross_weight,entry_time,exit_time\n");
        for (i, g) in self.generated.iter().enumerate() {
            let w = g.gross_weight.unwrap_or(self.templates[g.template].1);
            out.push_str(&format!(
                "{},{},{},{},{},{},{},{}\n",
                g.id,
                g.template,
                g.lane,
                g.direction,
                g.speed,
                w,
                self.join_time[i],
                self.leave_time[i]
            ));
        }
        out
    }

    /// Most vehicles in the supersystem at once with step `dt`.
    pub fn max_active(&self, dt: f64) -> usize {
        let mut events: Vec<(u64, i32)> = (0..self.join_time.len())
            .flat_map(|i| [(self.join_step(i, dt), 1), (self.leave_step(i, dt), -1)])
            .collect();
        // Leaving before joining at the same step.
        events.sort();
        let (mut now, mut most) = (0i32, 0i32);
        for (_, d) in events {
            now += d;
            most = most.max(now);
        }
        most as usize
    }
}

/// One step of a traffic run as the caller sees it.
pub struct ActiveStep<'s> {
    /// Step index k (t = k Δt).
    pub step: u64,
    /// The whole traffic's state: the active vehicles' entries current, a
    /// vehicle not yet joined at rest (dofs 0, its start position), one that
    /// left with its last values and `on_bridge` false.
    pub full: &'s Snapshot,
    /// The active vehicles' state alone (the stepper's own snapshot).
    pub active: &'s Snapshot,
    /// Indices (problem order) of the active vehicles.
    pub vehicles: &'s [usize],
    /// The method's iteration statistics of this step.
    pub iterations: Option<IterationStats>,
}

/// A failure of a traffic run's solver at a step.
#[derive(Debug)]
pub struct ActiveFailure {
    /// Step at which it failed.
    pub step: u64,
    /// The error.
    pub error: SolverError,
}

/// Builds the stepper of a problem holding the active vehicles, whose first
/// [`Stepper::advance`] hands out step `first`. The caller's closure picks
/// the method.
pub type BuildStepper<'f> =
    dyn for<'p> Fn(&'p Problem, u64) -> Result<Box<dyn Resumable + 'p>, SolverError> + 'f;

/// Where vehicle i's dofs and contacts sit in a snapshot of `traffic`.
fn layout(problem: &Problem) -> (Vec<Range<usize>>, Vec<Range<usize>>) {
    let (mut dof, mut wheel) = (0, 0);
    let (mut dofs, mut wheels) = (Vec::new(), Vec::new());
    for run in &problem.traffic {
        let (nd, nt) = (run.vehicle.dof_count(), run.vehicle.contacts.len());
        dofs.push(dof..dof + nd);
        wheels.push(wheel..wheel + nt);
        dof += nd;
        wheel += nt;
    }
    (dofs, wheels)
}

/// Steps `full` (the whole traffic) from step 0 to `steps` with only the
/// vehicles of `traffic` in the supersystem while near the deck, calling
/// `on_step` after every step until it breaks. `Ok(true)` when every step
/// was done, `Ok(false)` when `on_step` stopped the run.
///
/// # Errors
/// [`ActiveFailure`] with the step at which a stepper could not be built.
pub fn step_active(
    full: &Problem,
    traffic: &ActiveTraffic,
    dt: f64,
    steps: u64,
    build: &BuildStepper<'_>,
    on_step: &mut dyn FnMut(&ActiveStep<'_>) -> ControlFlow<()>,
) -> Result<bool, ActiveFailure> {
    let n = full.traffic.len();
    let joins: Vec<u64> = (0..n).map(|i| traffic.join_step(i, dt)).collect();
    let leaves: Vec<u64> = (0..n).map(|i| traffic.leave_step(i, dt)).collect();
    let most = traffic.max_active(dt);
    let (dofs, wheels) = layout(full);
    let r = full.mode_count();
    let mut epoch = Problem {
        modal: full.modal.clone(),
        two_xi_omega: full.two_xi_omega.clone(),
        deck: Box::new(SharedDeck(traffic.deck.clone())),
        roughness: full.roughness.clone(),
        traffic: Vec::with_capacity(most),
        fe: full.fe.clone(),
    };
    let mut snap = Snapshot::for_problem(full);
    for (i, run) in full.traffic.iter().enumerate() {
        for (c, ci) in wheels[i].clone().enumerate() {
            snap.contact_x[ci] = run.contact_x(c, 0.0);
            snap.contact_y[ci] = run.contact_y(c);
        }
    }
    let mut active: Vec<usize> = Vec::with_capacity(most);
    let mut previous: Vec<usize> = Vec::with_capacity(most);
    let mut carried: Vec<Vec<f64>> = Vec::new();
    let mut next_join = 0;
    let mut k0 = 0u64;
    while k0 <= steps {
        // The set at k0: the staying vehicles, then those joining now.
        std::mem::swap(&mut previous, &mut active);
        active.clear();
        for &i in &previous {
            if leaves[i] > k0 {
                active.push(i);
            } else {
                for ci in wheels[i].clone() {
                    snap.on_bridge[ci] = false;
                }
            }
        }
        while next_join < n && joins[next_join] <= k0 {
            if leaves[next_join] > k0 {
                active.push(next_join);
            }
            next_join += 1;
        }
        let mut k1 = steps + 1;
        if next_join < n {
            k1 = k1.min(joins[next_join]);
        }
        for &i in &active {
            k1 = k1.min(leaves[i]);
        }
        epoch.traffic.clear();
        epoch
            .traffic
            .extend(active.iter().map(|&i| full.traffic[i].clone()));
        let mut stepper = build(&epoch, k0).map_err(|error| ActiveFailure { step: k0, error })?;
        if k0 > 0 {
            carry_in(stepper.as_mut(), &carried, &previous, &active, full, r);
        }
        for k in k0..k1 {
            if let Err(error) = stepper.advance() {
                return Err(ActiveFailure { step: k, error });
            }
            let local = stepper.snapshot();
            fill_full(&mut snap, local, &active, &dofs, &wheels);
            let view = ActiveStep {
                step: k,
                full: &snap,
                active: local,
                vehicles: &active,
                iterations: stepper.iteration_stats(),
            };
            if on_step(&view).is_break() {
                return Ok(false);
            }
        }
        carried.resize_with(stepper.level_count(), Vec::new);
        for (l, out) in carried.iter_mut().enumerate() {
            out.clear();
            out.extend_from_slice(stepper.level_mut(l));
        }
        k0 = k1;
    }
    Ok(true)
}

/// Copies the carried levels into a new stepper: the bridge part whole, and
/// each vehicle that stays from its old place to its new one.
fn carry_in(
    stepper: &mut dyn Resumable,
    carried: &[Vec<f64>],
    previous: &[usize],
    active: &[usize],
    full: &Problem,
    r: usize,
) {
    let offsets = |set: &[usize]| -> Vec<usize> {
        let mut o = r;
        set.iter()
            .map(|&i| {
                let at = o;
                o += full.traffic[i].vehicle.dof_count();
                at
            })
            .collect()
    };
    let (old, new) = (offsets(previous), offsets(active));
    for (l, from) in carried.iter().enumerate().take(stepper.level_count()) {
        let to = stepper.level_mut(l);
        to[..r].copy_from_slice(&from[..r]);
        for (j, &i) in active.iter().enumerate() {
            if let Ok(p) = previous.binary_search(&i) {
                let nd = full.traffic[i].vehicle.dof_count();
                to[new[j]..new[j] + nd].copy_from_slice(&from[old[p]..old[p] + nd]);
            }
        }
    }
}

/// The active vehicles' state into the whole traffic's snapshot.
fn fill_full(
    snap: &mut Snapshot,
    local: &Snapshot,
    active: &[usize],
    dofs: &[Range<usize>],
    wheels: &[Range<usize>],
) {
    snap.time = local.time;
    snap.step = local.step;
    snap.q.copy_from_slice(&local.q);
    snap.q_dot.copy_from_slice(&local.q_dot);
    snap.q_ddot.copy_from_slice(&local.q_ddot);
    let (mut dof, mut wheel) = (0, 0);
    for &i in active {
        let d = dofs[i].clone();
        let nd = d.len();
        snap.z[d.clone()].copy_from_slice(&local.z[dof..dof + nd]);
        snap.z_dot[d.clone()].copy_from_slice(&local.z_dot[dof..dof + nd]);
        snap.z_ddot[d].copy_from_slice(&local.z_ddot[dof..dof + nd]);
        dof += nd;
        let w = wheels[i].clone();
        let nw = w.len();
        let src = wheel..wheel + nw;
        snap.contact_x[w.clone()].copy_from_slice(&local.contact_x[src.clone()]);
        snap.contact_y[w.clone()].copy_from_slice(&local.contact_y[src.clone()]);
        snap.contact_force[w.clone()].copy_from_slice(&local.contact_force[src.clone()]);
        snap.deck_displacement[w.clone()].copy_from_slice(&local.deck_displacement[src.clone()]);
        snap.roughness[w.clone()].copy_from_slice(&local.roughness[src.clone()]);
        snap.in_contact[w.clone()].copy_from_slice(&local.in_contact[src.clone()]);
        snap.gap[w.clone()].copy_from_slice(&local.gap[src.clone()]);
        snap.on_bridge[w].copy_from_slice(&local.on_bridge[src]);
        wheel += nw;
    }
}
