//! The uncoupled iterative methods the seed paper compares its coupled method
//! with (docs/formulation.md, "The uncoupled iterative method", paper Table 5).
//!
//! Bridge and vehicles are separate subsystems, each advanced by Newmark's
//! average-acceleration rule (γ = 1/2, β = 1/4, unconditionally stable and
//! second order). At every step the contact forces F_i are iterated until the
//! force the bridge was loaded with and the force the vehicles then exert
//! agree, ‖G(F) − F‖ ≤ tol ‖G(F)‖:
//!
//! 1. guess F (the previous step's converged forces);
//! 2. advance the bridge under −Σ N_i F_i and read w_i, ẇ_i = N_iᵀU̇ + v_i ∂N_iᵀ/∂x U (eq. 12);
//! 3. advance each vehicle with its tyres on that base motion plus roughness;
//! 4. recompute G_i = k_t (w_i + r_i − u_i) + c_t (ẇ_i + ṙ_i − u̇_i) (eq. 8, 10);
//! 5. repeat from 2 with an updated F until the forces agree.
//!
//! The force update of step 5 is not the plain substitution F ← G(F), whose
//! convergence factor grows with Δt and with the vehicle-to-deck mass ratio.
//! Measured on Example 1 case 2 (tol 1e-6): plain substitution needs 8.3 iterations
//! per step at Δt = 1.2e-4 s and 37 at 1e-3 s, and with a ten times heavier
//! bar it diverges at Δt = 1e-3 s (step 3) — exactly where unconditionally
//! stable Newmark should pay off. We keep the first update plain and
//! accelerate the next ones with the interface quasi-Newton least-squares
//! update (IQN-ILS, Degroote et al. 2009; Anderson mixing; the private
//! `accel` module): the subsystems stay separate (only the nt force values are
//! exchanged), and because the interface map is affine a step ends after at
//! most nt + 2 evaluations (3.9–4.0 per step in the three cases above).
//!
//! Under unilateral contact (docs/liftoff.md) the force iteration runs inside
//! an active-set loop on the state at tₙ₊₁: iterate the forces with the
//! touching tyres (a separated one carries exactly zero and leaves its
//! vehicle's matrices, so the wheel flies free); release those whose
//! converged force is tensile and restore those whose gap closed
//! ([`crate::solver::contact::ContactState::settle`]); iterate again until
//! the set is consistent, at most nt + 2 times.
//!
//! Two bridge subsystems share the loop ([`UncoupledStepper`]):
//! [`modal::ModalBridge`] in the r-mode space (same [`crate::model::modal::ModalBasis`]
//! and 2ξω as the coupled method) and [`full::FullBridge`] on the full FE model,
//! whose effective stiffness is factorised once (faer sparse Cholesky).
//! Not here: the coupled method ([`crate::solver::coupled`]), recording.

mod accel;
pub mod full;
pub mod modal;
mod newmark;

pub use crate::model::bridge::fe_matrices::{FullDamping, FullModel};
pub use full::FullBridge;
pub use modal::ModalBridge;

use crate::model::deck::ShapeSample;
use crate::solver::contact::{active_set_solve_limit, ContactState};
use crate::solver::problem::{ContactRef, Problem, Snapshot};
use crate::solver::{SolverError, Stepper};
use accel::InterfaceQuasiNewton;
use newmark::{NewmarkConstants, VehicleSubsystems};

/// How the contact forces are iterated each step (`[solver] tol`, `max_iterations`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IterationSettings {
    /// Relative agreement ‖G(F) − F‖ ≤ tol ‖G(F)‖ that ends a step \[-\], in (0, 0.1].
    pub tol: f64,
    /// Most iterations (bridge solve + vehicle solves) per step \[1\], ≥ 1.
    pub max_iterations: u32,
}

impl IterationSettings {
    /// Defaults: tol = 1e-6 (forces agree far below the time-discretisation
    /// error), at most 50 iterations (the accelerated iteration needs at most
    /// nt + 2 for this linear problem; 50 leaves room for rounding).
    pub const DEFAULT: Self = Self {
        tol: 1e-6,
        max_iterations: 50,
    };
    /// Largest accepted tol \[-\]: beyond 10 % disagreement the forces are not
    /// iterated at all in any useful sense.
    pub const MAX_TOL: f64 = 0.1;
}

impl Default for IterationSettings {
    fn default() -> Self {
        Self::DEFAULT
    }
}

/// How one step's contact-force iteration went.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct IterationStats {
    /// Iterations taken (0 for the initial state, which needs none) \[1\].
    pub iterations: u32,
    /// Final relative disagreement ‖G(F) − F‖ / ‖G(F)‖ \[-\].
    pub residual: f64,
}

/// The bridge half of an uncoupled step: Newmark in time, loaded by the
/// contact forces. Implemented by [`ModalBridge`] and [`FullBridge`].
/// `trial` is called once per iteration and must not allocate.
pub trait BridgeSubsystem {
    /// Number of unknowns: modes r or FE dofs N.
    fn unknowns(&self) -> usize;
    /// The contact geometry (deck interpolation at each contact) of the time
    /// being solved for; off-deck contacts have `len = 0`.
    fn set_contacts(&mut self, shapes: &[ShapeSample]);
    /// State at t = 0: at rest and undeformed, accelerated by the loads
    /// −Σ N_i F_i of `forces` [N, compression positive] at the geometry set
    /// last. Called once, by the stepper's constructor (may allocate).
    fn initialise(&mut self, forces: &[f64]);
    /// History terms of the step tₙ → tₙ₊₁ (once per step).
    fn prepare(&mut self);
    /// Trial state at tₙ₊₁ under `forces`; writes the deck displacement w_i \[m\]
    /// and its rate ẇ_i [m/s] (eq. 12, with each contact's speed `velocity` [m/s]).
    fn trial(&mut self, forces: &[f64], velocity: &[f64], w: &mut [f64], w_dot: &mut [f64]);
    /// Accepts the last trial as the state at tₙ₊₁.
    fn accept(&mut self);
    /// Modal coordinates y, ẏ, ÿ of the current state (for the full model the
    /// M-orthogonal projection Φᵀ M U, and likewise for rates).
    fn modal_state_into(&self, q: &mut [f64], q_dot: &mut [f64], q_ddot: &mut [f64]);
    /// The bridge's own state vector `level` (0: displacement, 1: velocity,
    /// 2: acceleration; `unknowns` long), for a traffic run carrying it
    /// over to a stepper with other vehicles.
    fn state_mut(&mut self, level: usize) -> &mut [f64];
}

/// An uncoupled iterative stepper: the loop of the module docs around a bridge
/// subsystem `B`. Built once (all buffers allocated in the constructor);
/// [`Stepper::advance`] allocates nothing.
pub struct UncoupledStepper<'a, B> {
    problem: &'a Problem,
    dt: f64,
    settings: IterationSettings,
    contacts: Vec<ContactRef>,
    /// Per contact: speed v [m/s] of its vehicle.
    velocity: Vec<f64>,
    bridge: B,
    vehicles: VehicleSubsystems,
    accel: InterfaceQuasiNewton,
    shapes: Vec<ShapeSample>,
    /// Per contact: roughness r \[m\] and its rate ṙ = v r'(x) [m/s].
    road: Vec<f64>,
    road_rate: Vec<f64>,
    /// Converged contact forces of the current state [N].
    force: Vec<f64>,
    /// Iterate F_k, its image G(F_k) and residual G − F [N].
    force_trial: Vec<f64>,
    force_image: Vec<f64>,
    residual: Vec<f64>,
    /// Per contact: deck displacement and rate of the trial [m, m/s].
    w: Vec<f64>,
    w_dot: Vec<f64>,
    /// Per contact: base motion w + r, ẇ + ṙ seen by the tyre [m, m/s].
    base: Vec<f64>,
    base_rate: Vec<f64>,
    /// Which contacts touch the deck (docs/liftoff.md).
    contact: ContactState,
    /// Per contact: compression δ = w + r − u of the state held and of the
    /// step's trial [m] (unilateral runs).
    compression_held: Vec<f64>,
    compression: Vec<f64>,
    step: u64,
    started: bool,
    stats: IterationStats,
    snapshot: Snapshot,
}

/// The uncoupled method in the r-mode space (`method = "uncoupled-modal"`).
pub type UncoupledModalStepper<'a> = UncoupledStepper<'a, ModalBridge<'a>>;
/// The uncoupled method on the full FE model (`method = "uncoupled-full"`).
pub type UncoupledFullStepper<'a> = UncoupledStepper<'a, FullBridge<'a>>;

impl<'a> UncoupledStepper<'a, ModalBridge<'a>> {
    /// The modal uncoupled stepper at t = 0 (bridge at rest, vehicles in
    /// static equilibrium on the road, as for the coupled method).
    pub fn modal(
        problem: &'a Problem,
        dt: f64,
        settings: IterationSettings,
    ) -> Result<Self, SolverError> {
        Self::modal_at(problem, dt, settings, 0)
    }

    /// [`Self::modal`] starting at step `first` (t = first · Δt): bridge at
    /// rest, vehicles in static equilibrium on the road under their wheels
    /// then; the first [`Stepper::advance`] hands out that state.
    pub fn modal_at(
        problem: &'a Problem,
        dt: f64,
        settings: IterationSettings,
        first: u64,
    ) -> Result<Self, SolverError> {
        let nc = NewmarkConstants::new(dt)?;
        let bridge = ModalBridge::new(problem, nc);
        Self::with_bridge(problem, nc, settings, bridge, first)
    }
}

impl<'a> UncoupledStepper<'a, FullBridge<'a>> {
    /// The full-model uncoupled stepper at t = 0; factorises the effective
    /// stiffness once. Fails when the problem carries no FE matrices.
    pub fn full(
        problem: &'a Problem,
        dt: f64,
        settings: IterationSettings,
    ) -> Result<Self, SolverError> {
        Self::full_at(problem, dt, settings, 0)
    }

    /// [`Self::full`] starting at step `first`, as [`UncoupledStepper::modal_at`].
    pub fn full_at(
        problem: &'a Problem,
        dt: f64,
        settings: IterationSettings,
        first: u64,
    ) -> Result<Self, SolverError> {
        let nc = NewmarkConstants::new(dt)?;
        let bridge = FullBridge::new(problem, nc)?;
        Self::with_bridge(problem, nc, settings, bridge, first)
    }
}

fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

impl<'a, B: BridgeSubsystem> UncoupledStepper<'a, B> {
    fn with_bridge(
        problem: &'a Problem,
        nc: NewmarkConstants,
        settings: IterationSettings,
        bridge: B,
        first: u64,
    ) -> Result<Self, SolverError> {
        let contacts = problem.flat_contacts();
        let nt = contacts.len();
        let velocity = contacts
            .iter()
            .map(|c| problem.traffic[c.vehicle].velocity)
            .collect();
        let vehicles = VehicleSubsystems::new(problem, &contacts, nc)?;
        let contact = ContactState::new(problem, &contacts, nc.dt);
        let mut stepper = Self {
            problem,
            dt: nc.dt,
            settings,
            contacts,
            velocity,
            bridge,
            vehicles,
            accel: InterfaceQuasiNewton::new(nt),
            shapes: vec![ShapeSample::EMPTY; nt],
            road: vec![0.0; nt],
            road_rate: vec![0.0; nt],
            force: vec![0.0; nt],
            force_trial: vec![0.0; nt],
            force_image: vec![0.0; nt],
            residual: vec![0.0; nt],
            w: vec![0.0; nt],
            w_dot: vec![0.0; nt],
            base: vec![0.0; nt],
            base_rate: vec![0.0; nt],
            contact,
            compression_held: vec![0.0; nt],
            compression: vec![0.0; nt],
            step: first,
            started: false,
            stats: IterationStats::default(),
            snapshot: Snapshot::for_problem(problem),
        };
        stepper.initialise();
        Ok(stepper)
    }

    /// Time step Δt \[s\].
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Number of bridge unknowns (modes or FE dofs).
    pub fn bridge_unknowns(&self) -> usize {
        self.bridge.unknowns()
    }

    /// State vector `level` (0: displacement, 1: velocity, 2: acceleration)
    /// as (the bridge's own unknowns, every vehicle's dofs in problem
    /// order); three levels. With [`Self::forces_mut`], what a traffic run
    /// carries over to a stepper with other vehicles.
    pub(crate) fn levels_mut(&mut self, level: usize) -> (&mut [f64], &mut [f64]) {
        (self.bridge.state_mut(level), self.vehicles.state_mut(level))
    }

    /// The converged contact forces of the current state [N], the next
    /// step's first guess.
    pub(crate) fn forces_mut(&mut self) -> &mut [f64] {
        &mut self.force
    }

    /// The unilateral contact state, carried with the levels.
    pub(crate) fn contact_state_mut(&mut self) -> &mut ContactState {
        &mut self.contact
    }

    /// Per contact: the compression δ of the state held, which the next
    /// step's contact decisions start from (carried with the levels: a new
    /// stepper computes it from its own initial state).
    pub(crate) fn held_compression_mut(&mut self) -> &mut [f64] {
        &mut self.compression_held
    }

    /// Contact positions, deck interpolation and roughness at time t \[s\].
    fn update_contacts(&mut self, t: f64) {
        for (ci, c) in self.contacts.iter().enumerate() {
            let run = &self.problem.traffic[c.vehicle];
            let x = run.contact_x(c.local, t);
            let y = run.contact_y(c.local);
            let on = self.problem.deck.shape_at_into(x, y, &mut self.shapes[ci]);
            let (rough, rate) = self.problem.road_under(run, (x, y), self.dt);
            self.road[ci] = rough;
            self.road_rate[ci] = rate;
            self.snapshot.contact_x[ci] = x;
            self.snapshot.contact_y[ci] = y;
            self.snapshot.on_bridge[ci] = on;
            self.snapshot.roughness[ci] = rough;
        }
        self.bridge.set_contacts(&self.shapes);
    }

    fn set_base(&mut self) {
        for i in 0..self.contacts.len() {
            self.base[i] = self.w[i] + self.road[i];
            self.base_rate[i] = self.w_dot[i] + self.road_rate[i];
        }
    }

    /// The state at t = 0: bridge at rest and undeformed, vehicles in static
    /// equilibrium on the road under their wheels, accelerations from the
    /// equations of motion (no iteration: the deck's motion is known).
    fn initialise(&mut self) {
        self.update_contacts(self.step as f64 * self.dt);
        self.w.fill(0.0);
        self.w_dot.fill(0.0);
        self.set_base();
        self.vehicles
            .initialise(self.problem, &self.contacts, &self.road);
        self.vehicles
            .forces_into(&self.contacts, &self.base, &self.base_rate, &mut self.force);
        self.vehicles
            .initial_acceleration(&self.contacts, &self.force);
        self.bridge.initialise(&self.force);
        self.stats = IterationStats::default();
        self.vehicles
            .compression_into(&self.contacts, &self.base, &mut self.compression_held);
    }

    /// Lifts vehicle `vehicle` by `height` [m] (every translational dof)
    /// and releases it at rest above the road: its unilateral tyres separate
    /// at once (free ends unloaded), the accelerations are those without
    /// them (−g for a rigid body). The drop test of docs/liftoff.md. Call
    /// before the first [`Stepper::advance`] (may allocate).
    pub fn release_vehicle(&mut self, vehicle: usize, height: f64) {
        self.vehicles.lift(vehicle, height);
        for ci in 0..self.contacts.len() {
            if self.contacts[ci].vehicle == vehicle {
                self.contact.separate(ci);
            }
        }
        self.vehicles
            .set_touching(&self.contacts, self.contact.active());
        self.vehicles
            .forces_into(&self.contacts, &self.base, &self.base_rate, &mut self.force);
        self.vehicles
            .initial_acceleration(&self.contacts, &self.force);
        self.bridge.initialise(&self.force);
        self.vehicles
            .compression_into(&self.contacts, &self.base, &mut self.compression_held);
    }

    /// One step tₙ → tₙ₊₁ with the force iteration (inside the active-set
    /// loop under unilateral contact); on success the trial states are
    /// accepted.
    fn newmark_step(&mut self) -> Result<(), SolverError> {
        let step = self.step + 1;
        let t = step as f64 * self.dt;
        self.update_contacts(t);
        self.bridge.prepare();
        self.vehicles.prepare();
        self.force_trial.copy_from_slice(&self.force);
        let unilateral = self.contact.any_unilateral();
        if unilateral {
            self.contact.begin_step();
        }
        let limit = active_set_solve_limit(self.contacts.len());
        let (mut solves, mut iterations) = (0, 0);
        loop {
            solves += 1;
            if unilateral {
                self.vehicles
                    .set_touching(&self.contacts, self.contact.active());
                for ci in 0..self.contacts.len() {
                    if !self.contact.is_active(ci) {
                        self.force_trial[ci] = 0.0;
                    }
                }
            }
            let residual = self.iterate_forces(step, t, &mut iterations)?;
            self.stats = IterationStats {
                iterations,
                residual,
            };
            if !unilateral {
                break;
            }
            self.vehicles
                .compression_into(&self.contacts, &self.base, &mut self.compression);
            let Some(ci) =
                self.contact
                    .settle(&self.force_image, &self.compression, &self.compression_held)
            else {
                break;
            };
            if solves >= limit {
                let c = &self.contacts[ci];
                return Err(SolverError::ContactCycle {
                    step,
                    time: t,
                    vehicle: c.vehicle,
                    wheel: c.local,
                    solves,
                });
            }
            // The next set's iteration starts from these forces.
            self.force_trial.copy_from_slice(&self.force_image);
        }
        self.bridge.accept();
        self.vehicles.accept();
        self.force.copy_from_slice(&self.force_image);
        if unilateral {
            self.compression_held.copy_from_slice(&self.compression);
        }
        self.step = step;
        Ok(())
    }

    /// The contact-force iteration of one step from the guess in
    /// `force_trial` until ‖G(F) − F‖ ≤ tol ‖G(F)‖; counts its iterations
    /// into `iterations` and returns the final relative disagreement.
    fn iterate_forces(
        &mut self,
        step: u64,
        t: f64,
        iterations: &mut u32,
    ) -> Result<f64, SolverError> {
        self.accel.reset();
        let max = self.settings.max_iterations.max(1);
        let mut k = 0;
        loop {
            k += 1;
            *iterations += 1;
            self.bridge.trial(
                &self.force_trial,
                &self.velocity,
                &mut self.w,
                &mut self.w_dot,
            );
            self.set_base();
            self.vehicles
                .trial(&self.contacts, &self.base, &self.base_rate);
            self.vehicles.forces_into(
                &self.contacts,
                &self.base,
                &self.base_rate,
                &mut self.force_image,
            );
            for i in 0..self.residual.len() {
                self.residual[i] = self.force_image[i] - self.force_trial[i];
            }
            let (r, g) = (norm(&self.residual), norm(&self.force_image));
            // Relative disagreement; zero forces agree only with a zero residual.
            let rel = if g > 0.0 {
                r / g
            } else if r == 0.0 {
                0.0
            } else {
                f64::INFINITY
            };
            if rel <= self.settings.tol {
                return Ok(rel);
            }
            if k >= max || !rel.is_finite() {
                return Err(SolverError::NotConverged {
                    step,
                    time: t,
                    iterations: k,
                    residual: rel,
                    tol: self.settings.tol,
                });
            }
            self.accel
                .update(&mut self.force_trial, &self.force_image, &self.residual);
        }
    }

    fn fill_snapshot(&mut self) {
        let snap = &mut self.snapshot;
        snap.time = self.step as f64 * self.dt;
        snap.step = self.step;
        self.bridge
            .modal_state_into(&mut snap.q, &mut snap.q_dot, &mut snap.q_ddot);
        self.vehicles
            .state_into(&mut snap.z, &mut snap.z_dot, &mut snap.z_ddot);
        snap.contact_force.copy_from_slice(&self.force);
        snap.deck_displacement.copy_from_slice(&self.w);
        if self.contact.any_unilateral() {
            self.contact.fill_snapshot(snap, &self.compression_held);
        } else {
            crate::solver::contact::bilateral_gaps_into(&self.contacts, snap);
        }
    }
}

impl<B: BridgeSubsystem> Stepper for UncoupledStepper<'_, B> {
    /// The first call yields the state at t = 0 (computed by the
    /// constructor); each later call one Newmark step (the same time grid as
    /// the coupled stepper).
    fn advance(&mut self) -> Result<(), SolverError> {
        if self.started {
            self.newmark_step()?;
        }
        self.started = true;
        self.fill_snapshot();
        Ok(())
    }
    fn snapshot(&self) -> &Snapshot {
        &self.snapshot
    }
    fn iteration_stats(&self) -> Option<IterationStats> {
        Some(self.stats)
    }
}
