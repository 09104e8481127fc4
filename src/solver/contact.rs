//! Unilateral tyre contact: which wheels touch the deck this step
//! (docs/liftoff.md).
//!
//! A tyre is a spring k_t and damper c_t in parallel between the wheel point
//! u = ℓᵀZ and its lower end, which sits on the road while the wheel is in
//! contact. With δ = w + r − u the compression the road imposes, the contact
//! force is F = k_t δ + c_t δ̇ (eq. 8). Under the `unilateral` model the tyre
//! carries compression only:
//!
//! - an active contact stays active while its force, computed from the
//!   step's trial state, is ≥ 0; a tensile trial force separates it;
//! - a separated tyre's massless lower end relaxes freely,
//!   k_t e + c_t ė = 0, so its compression e decays as exp(−k_t t / c_t)
//!   (at once when c_t = 0), and its force is exactly zero;
//! - it touches again when the road reaches that end, δ ≥ e: the gap
//!   e − δ has closed.
//!
//! The explicit `coupled` step knows each compression δ before it solves, so
//! it decides gaps at the step's start and releases tensile contacts after a
//! trial ([`ContactState::close_gaps`], [`ContactState::release_tensile`]).
//! The implicit and uncoupled steps solve for the state at the step's end, so
//! they decide on that state: an active-set loop ([`ContactState::settle`])
//! that releases tensile contacts and restores those whose gap closed until
//! the set is consistent, and a contact released within a step is not
//! restored in it (which bounds the loop: each contact changes at most
//! twice per step).
//!
//! The steppers own the solve; this module owns the per-contact state and the
//! decisions, so each stepper needs only a few hooks. Nothing here allocates
//! after `ContactState::new`.
//!
//! Not for: the contact geometry (ψ, roughness under the wheel), which the
//! steppers evaluate.

// Index loops walk several per-contact arrays in step.
#![allow(clippy::needless_range_loop)]

use crate::model::vehicle::ContactModel;
use crate::solver::problem::{ContactRef, Problem, Snapshot};

/// The per-contact state of the unilateral contacts of a problem.
#[derive(Clone, Debug)]
pub struct ContactState {
    /// Per contact: whether it follows the unilateral law (a tyre of a
    /// vehicle with `contact = "unilateral"`).
    unilateral: Vec<bool>,
    /// Whether any contact does.
    any: bool,
    /// Per contact: in contact with the road during the current step.
    active: Vec<bool>,
    /// Per contact: compression e [m] of a separated tyre's free end.
    free_end: Vec<f64>,
    /// Per contact: the end's decay over one step, exp(−k_t Δt / c_t) [-].
    decay: Vec<f64>,
    /// Per contact: active at the start of the step being settled.
    active_at_start: Vec<bool>,
    /// Per contact: released during the step being settled.
    released: Vec<bool>,
}

/// Most solves an end-of-step active-set loop may take, nt + 2: the set is
/// consistent after one solve unless contacts change, and every change
/// within a step is one of at most two per contact.
pub fn active_set_solve_limit(contacts: usize) -> u32 {
    contacts as u32 + 2
}

impl ContactState {
    /// Every contact active, none separated.
    pub(crate) fn new(problem: &Problem, contacts: &[ContactRef], dt: f64) -> Self {
        let unilateral: Vec<bool> = contacts
            .iter()
            .map(|c| {
                c.is_tyre && problem.traffic[c.vehicle].vehicle.contact == ContactModel::Unilateral
            })
            .collect();
        let decay = contacts
            .iter()
            .map(|c| {
                if c.is_tyre && c.ct > 0.0 {
                    (-c.kt * dt / c.ct).exp()
                } else {
                    0.0
                }
            })
            .collect();
        Self {
            any: unilateral.iter().any(|&u| u),
            active: vec![true; unilateral.len()],
            free_end: vec![0.0; unilateral.len()],
            active_at_start: vec![true; unilateral.len()],
            released: vec![false; unilateral.len()],
            unilateral,
            decay,
        }
    }

    /// Whether any contact may separate (else every hook is a no-op and the
    /// stepper runs the bilateral model unchanged).
    pub fn any_unilateral(&self) -> bool {
        self.any
    }

    /// Whether contact `ci` is active this step.
    #[inline]
    pub fn is_active(&self, ci: usize) -> bool {
        self.active[ci]
    }

    /// The activity flags of every contact.
    pub fn active(&self) -> &[bool] {
        &self.active
    }

    /// Start of a step: a separated contact whose gap has closed, δ ≥ e,
    /// touches again (tentatively: its trial force still decides).
    /// `compression[ci]` is δ = w + r − u at the step's time [m].
    pub fn close_gaps(&mut self, compression: &[f64]) {
        for ci in 0..self.active.len() {
            if self.unilateral[ci] && !self.active[ci] && compression[ci] >= self.free_end[ci] {
                self.active[ci] = true;
            }
        }
    }

    /// Separates the active unilateral contacts whose trial force is
    /// tensile; their free end starts at the compression δ they had.
    /// Returns whether any separated (the step must then be solved again).
    pub fn release_tensile(&mut self, force: &[f64], compression: &[f64]) -> bool {
        let mut changed = false;
        for ci in 0..self.active.len() {
            if self.unilateral[ci] && self.active[ci] && force[ci] < 0.0 {
                self.active[ci] = false;
                self.free_end[ci] = compression[ci];
                changed = true;
            }
        }
        changed
    }

    /// End of a step of length Δt: a separated tyre's free end relaxes
    /// (exactly, e ← e·exp(−k_t Δt / c_t)); an active one has none.
    pub fn relax(&mut self) {
        for ci in 0..self.active.len() {
            self.free_end[ci] = if self.active[ci] {
                0.0
            } else {
                self.free_end[ci] * self.decay[ci]
            };
        }
    }

    /// Start of a step decided on its end state (implicit and uncoupled
    /// methods): the separated free ends relax to tₙ₊₁ and the step's
    /// active-set bookkeeping starts.
    pub fn begin_step(&mut self) {
        self.relax();
        self.active_at_start.copy_from_slice(&self.active);
        self.released.fill(false);
    }

    /// One decision of the end-of-step active-set loop on a trial state at
    /// tₙ₊₁ (`force`, `compression` = δₙ₊₁ per contact; `start` = δₙ):
    /// an active unilateral contact whose trial force is tensile separates
    /// (its free end, at δₙ when the step began in contact, relaxed over the
    /// step); a separated one whose gap has closed, δₙ₊₁ ≥ e, touches again
    /// unless it was released within this step. Returns the last contact
    /// that changed (the trial must then be solved again), `None` when the
    /// set is consistent with the trial.
    pub fn settle(&mut self, force: &[f64], compression: &[f64], start: &[f64]) -> Option<usize> {
        let mut changed = None;
        for ci in 0..self.active.len() {
            if !self.unilateral[ci] {
                continue;
            }
            if self.active[ci] && force[ci] < 0.0 {
                self.active[ci] = false;
                self.released[ci] = true;
                if self.active_at_start[ci] {
                    self.free_end[ci] = start[ci] * self.decay[ci];
                }
                changed = Some(ci);
            } else if !self.active[ci] && !self.released[ci] && compression[ci] >= self.free_end[ci]
            {
                self.active[ci] = true;
                changed = Some(ci);
            }
        }
        changed
    }

    /// Per contact: whether it touches the road, and a separated tyre's
    /// free-end compression e [m]: the state a stepper built for another set
    /// of vehicles takes over ([`crate::solver::active`]), so that a wheel in
    /// the air at a join or leave stays in the air.
    pub(crate) fn carried_mut(&mut self) -> (&mut [bool], &mut [f64]) {
        (&mut self.active, &mut self.free_end)
    }

    /// Separates unilateral contact `ci` at once with its free end at the
    /// unloaded length (a wheel released above the road).
    pub fn separate(&mut self, ci: usize) {
        if self.unilateral[ci] {
            self.active[ci] = false;
            self.free_end[ci] = 0.0;
        }
    }

    /// Records `in_contact` and the gap e − δ of every contact into `snap`
    /// (`compression[ci]` = δ at the snapshot's time), and zeroes the force of
    /// the separated ones.
    pub fn fill_snapshot(&self, snap: &mut Snapshot, compression: &[f64]) {
        for ci in 0..self.active.len() {
            snap.in_contact[ci] = self.active[ci];
            if !self.active[ci] {
                snap.contact_force[ci] = 0.0;
                snap.gap[ci] = (self.free_end[ci] - compression[ci]).max(0.0);
            } else {
                snap.gap[ci] = 0.0;
            }
        }
    }
}

/// The gap of a bilateral tyre: how far its spring would have to stretch
/// past its unloaded length, max(0, u − w − r) [m] (0 while it is
/// compressed). What a glued wheel hides: > 0 exactly when the spring pulls.
pub(crate) fn bilateral_gaps_into(contacts: &[ContactRef], snap: &mut Snapshot) {
    for (ci, c) in contacts.iter().enumerate() {
        snap.gap[ci] = if c.is_tyre {
            let u = c.spring_end(&snap.z);
            (u - snap.deck_displacement[ci] - snap.roughness[ci]).max(0.0)
        } else {
            0.0
        };
    }
}
