//! Time stepping of the vehicle–bridge system. No I/O: steppers fill a
//! [`problem::Snapshot`]; recorders elsewhere turn it into channels.

pub mod active;
pub mod contact;
mod contact_shape;
pub mod coupled;
mod dense;
pub mod implicit;
mod lanes;
pub mod probe;
pub mod problem;
mod simd;
pub mod stability;
pub mod uncoupled;

use thiserror::Error;

/// Failures of the numerical solution.
#[derive(Debug, Error, PartialEq)]
pub enum SolverError {
    /// A non-positive or non-finite time step.
    #[error("time step dt = {dt} s must be a finite number > 0")]
    TimeStep {
        /// The rejected step [s].
        dt: f64,
    },
    /// The time step exceeds the central-difference stability limit.
    #[error(
        "dt = {dt:.6e} s exceeds the stable limit {limit:.6e} s of the coupled system \
         (shortest period T_min = {period:.6e} s, dt_max = T_min/π); \
         set solver.dt <= {limit:.6e} or solver.dt = \"auto\""
    )]
    Unstable {
        /// The requested step [s].
        dt: f64,
        /// The stable limit [s].
        limit: f64,
        /// Shortest period of the coupled system [s].
        period: f64,
    },
    /// A constant block that must be invertible is not.
    #[error("singular {what}")]
    Singular {
        /// Which block.
        what: &'static str,
    },
    /// An uncoupled method's contact forces did not agree within
    /// `solver.tol` after `solver.max_iterations` iterations.
    #[error(
        "the contact-force iteration did not converge at step {step} (t = {time:.6} s): \
         ‖ΔF‖/‖F‖ = {residual:.3e} > solver.tol = {tol:.3e} after {iterations} iteration(s); \
         raise solver.max_iterations or solver.tol, or reduce solver.dt"
    )]
    NotConverged {
        /// Step index of the time that could not be reached (t = step · dt).
        step: u64,
        /// Simulated time of that step \[s\].
        time: f64,
        /// Iterations taken \[1\].
        iterations: u32,
        /// Relative disagreement ‖ΔF‖/‖F‖ after the last iteration [-].
        residual: f64,
        /// The tolerance it had to meet [-].
        tol: f64,
    },
    /// The active-set loop of an implicit or uncoupled step under unilateral
    /// contact found no consistent set of touching wheels.
    #[error(
        "the unilateral contacts did not settle at step {step} (t = {time:.6} s): vehicle \
         {vehicle} wheel {wheel} still changed between touching and separated after \
         {solves} solve(s); reduce solver.dt, or use solver.method = \"coupled\""
    )]
    ContactCycle {
        /// Step index of the time that could not be reached (t = step · dt).
        step: u64,
        /// Simulated time of that step \[s\].
        time: f64,
        /// Vehicle index in the traffic.
        vehicle: usize,
        /// Contact index within the vehicle.
        wheel: usize,
        /// Solves taken \[1\].
        solves: u32,
    },
    /// The method needs data the problem does not carry.
    #[error("method `{method}` cannot run this problem: {reason}")]
    Unsupported {
        /// The method's config name.
        method: &'static str,
        /// What is missing.
        reason: &'static str,
    },
    /// The state became non-finite or absurdly large.
    #[error("the solution diverged at step {step} (t = {time:.6} s): non-finite or > 1e9 state")]
    Diverged {
        /// Step index.
        step: u64,
        /// Simulated time [s].
        time: f64,
    },
}

/// Anything that advances the vehicle–bridge state by one time step.
pub trait Stepper {
    /// Advances one step; afterwards [`Stepper::snapshot`] holds a complete state.
    fn advance(&mut self) -> Result<(), SolverError>;
    /// The latest complete state.
    fn snapshot(&self) -> &problem::Snapshot;
    /// How the latest step's contact-force iteration went; `None` for a
    /// method that does not iterate (the coupled one).
    fn iteration_stats(&self) -> Option<uncoupled::IterationStats> {
        None
    }
}

impl Stepper for coupled::CoupledStepper<'_> {
    fn advance(&mut self) -> Result<(), SolverError> {
        self.step();
        Ok(())
    }
    fn snapshot(&self) -> &problem::Snapshot {
        coupled::CoupledStepper::snapshot(self)
    }
}

impl Stepper for implicit::ImplicitStepper<'_> {
    fn advance(&mut self) -> Result<(), SolverError> {
        self.try_step()
    }
    fn snapshot(&self) -> &problem::Snapshot {
        implicit::ImplicitStepper::snapshot(self)
    }
}
