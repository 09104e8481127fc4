//! The coupled modal/physical supersystem stepped by central difference
//! (FORMULATION "The supersystem" and "Time stepping", paper Figure 6).
//!
//! `M̃ δ̈ + C̃(t) δ̇ + K̃(t) δ = F(t)` with δ = (y, Z₁ … Zₙ). M̃ = diag(I, M_v…) is
//! inverted once. We take the exact central-difference velocity
//! δ̇ₜ = (δₜ₊Δₜ − δₜ₋Δₜ)/2Δt, so the step is implicit in the damping only:
//! (M̃/Δt² + C̃/2Δt) δₜ₊Δₜ = rhs, whose matrix is block-diagonal plus the rank-m
//! tyre-damping term Σ c_t g gᵀ/2Δt. Sherman–Morrison–Woodbury solves it with one
//! m×m system per step (m = damped tyres), so no global matrix is ever formed or
//! factorised, and the scheme stays second order with damping.

// Index loops mirror the equations and walk several arrays in step.
#![allow(clippy::needless_range_loop)]

use crate::model::ShapeSample;
use crate::solver::dense::{cholesky_in_place, cholesky_solve, dot, mat_vec_add, row_major};
use crate::solver::problem::{ContactRef, Problem, Snapshot};
use crate::solver::SolverError;

/// One vehicle's constant blocks, row-major ndv×ndv.
struct VehicleBlock {
    /// Offset of its dofs in δ (after the r modal coordinates).
    offset: usize,
    ndv: usize,
    mass: Vec<f64>,
    damping: Vec<f64>,
    stiffness: Vec<f64>,
    mass_inv: Vec<f64>,
    /// (M_v/Δt² + C_v/2Δt)⁻¹.
    lhs_inv: Vec<f64>,
    gravity: Vec<f64>,
    velocity: f64,
}

/// Central-difference stepper of the coupled supersystem. Built once (all
/// buffers allocated in [`CoupledStepper::new`]); [`CoupledStepper::step`]
/// allocates nothing.
pub struct CoupledStepper<'a> {
    problem: &'a Problem,
    dt: f64,
    r: usize,
    n: usize,
    contacts: Vec<ContactRef>,
    omega2: Vec<f64>,
    two_xi_omega: Vec<f64>,
    /// 1 / (1/Δt² + 2ξω/2Δt) per mode.
    lhs_inv_modal: Vec<f64>,
    vehicles: Vec<VehicleBlock>,
    /// Tyre contacts with c_t > 0: the rank of the damping update.
    damped: Vec<usize>,
    d_prev: Vec<f64>,
    d_curr: Vec<f64>,
    d_next: Vec<f64>,
    rhs: Vec<f64>,
    /// Per contact: ψ and ∂ψ/∂x, row-major nt×r.
    psi: Vec<f64>,
    dpsi: Vec<f64>,
    /// Per contact: r, ṙ = v r'(x).
    road: Vec<f64>,
    road_rate: Vec<f64>,
    shape: ShapeSample,
    /// Woodbury buffers: W (m×n), S (m×m), λ (m).
    w: Vec<f64>,
    s: Vec<f64>,
    lambda: Vec<f64>,
    step: u64,
    snapshot: Snapshot,
}

impl<'a> CoupledStepper<'a> {
    /// Prepares the stepper at t = 0: bridge at rest and undeformed, every
    /// vehicle in static equilibrium on the road under its wheels.
    pub fn new(problem: &'a Problem, dt: f64) -> Result<Self, SolverError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(SolverError::TimeStep { dt });
        }
        let r = problem.mode_count();
        let nv = problem.vehicle_dof_count();
        let n = r + nv;
        let nt = problem.contact_count();
        let contacts = problem.flat_contacts();
        let omega2: Vec<f64> = problem.modal.omega().iter().map(|w| w * w).collect();
        let two_xi_omega = problem.two_xi_omega.clone();
        let lhs_inv_modal = two_xi_omega
            .iter()
            .map(|c| 1.0 / (1.0 / (dt * dt) + c / (2.0 * dt)))
            .collect();
        let mut vehicles = Vec::with_capacity(problem.traffic.len());
        for (run, offset) in problem.traffic.iter().zip(problem.vehicle_offsets()) {
            let v = &run.vehicle;
            let lhs = &v.mass / (dt * dt) + &v.damping / (2.0 * dt);
            let lhs_inv = lhs.try_inverse().ok_or(SolverError::Singular {
                what: "vehicle block M_v/Δt² + C_v/2Δt",
            })?;
            let mass_inv = v.mass.clone().try_inverse().ok_or(SolverError::Singular {
                what: "vehicle mass matrix",
            })?;
            vehicles.push(VehicleBlock {
                offset: r + offset,
                ndv: v.dof_count(),
                mass: row_major(&v.mass),
                damping: row_major(&v.damping),
                stiffness: row_major(&v.stiffness),
                mass_inv: row_major(&mass_inv),
                lhs_inv: row_major(&lhs_inv),
                gravity: v.gravity.iter().copied().collect(),
                velocity: run.velocity,
            });
        }
        let damped: Vec<usize> = contacts
            .iter()
            .enumerate()
            .filter(|(_, c)| c.is_tyre && c.ct > 0.0)
            .map(|(i, _)| i)
            .collect();
        let m = damped.len();
        let mut stepper = Self {
            problem,
            dt,
            r,
            n,
            contacts,
            omega2,
            two_xi_omega,
            lhs_inv_modal,
            vehicles,
            damped,
            d_prev: vec![0.0; n],
            d_curr: vec![0.0; n],
            d_next: vec![0.0; n],
            rhs: vec![0.0; n],
            psi: vec![0.0; nt * r],
            dpsi: vec![0.0; nt * r],
            road: vec![0.0; nt],
            road_rate: vec![0.0; nt],
            shape: ShapeSample::EMPTY,
            w: vec![0.0; m * n],
            s: vec![0.0; m * m],
            lambda: vec![0.0; m],
            step: 0,
            snapshot: Snapshot::for_problem(problem),
        };
        stepper.initialise();
        Ok(stepper)
    }

    /// δ₀ from static equilibrium, δ̇₀ = 0, δ̈₀ from the equation of motion and
    /// the starting value δ₋Δₜ = δ₀ − Δt δ̇₀ + Δt²/2 δ̈₀ (Figure 6, step 4.2).
    fn initialise(&mut self) {
        self.update_contacts(0.0);
        let r = self.r;
        let mut road = Vec::new();
        for (vi, run) in self.problem.traffic.iter().enumerate() {
            road.clear();
            road.extend(
                self.contacts
                    .iter()
                    .enumerate()
                    .filter(|(_, c)| c.vehicle == vi)
                    .map(|(i, _)| self.road[i]),
            );
            let z = run.vehicle.static_equilibrium(&road);
            let off = self.vehicles[vi].offset;
            self.d_curr[off..off + z.len()].copy_from_slice(z.as_slice());
        }
        // Residual F − K̃ δ₀ (δ̇₀ = 0), then δ̈₀ = M̃⁻¹ · residual.
        let mut res = vec![0.0; self.n];
        for j in 0..r {
            res[j] = -self.omega2[j] * self.d_curr[j];
        }
        for vb in &self.vehicles {
            let (o, k) = (vb.offset, vb.ndv);
            res[o..o + k].copy_from_slice(&vb.gravity);
            mat_vec_add(
                &vb.stiffness,
                &self.d_curr[o..o + k],
                &mut res[o..o + k],
                -1.0,
            );
        }
        for (ci, c) in self.contacts.iter().enumerate() {
            let psi = &self.psi[ci * r..(ci + 1) * r];
            let f = if c.is_tyre {
                let s = self.g_dot(ci, &self.d_curr);
                let conv = self.vehicles[c.vehicle].velocity
                    * dot(&self.dpsi[ci * r..(ci + 1) * r], &self.d_curr[..r]);
                c.kt * (s + self.road[ci]) + c.ct * (conv + self.road_rate[ci])
            } else {
                c.load
            };
            for j in 0..r {
                res[j] -= f * psi[j];
            }
            if c.is_tyre {
                let o = r + c.dof_offset;
                for (k, l) in c.ell.iter().enumerate() {
                    res[o + k] += f * l;
                }
            }
        }
        let mut acc = vec![0.0; self.n];
        acc[..r].copy_from_slice(&res[..r]);
        for vb in &self.vehicles {
            let (o, k) = (vb.offset, vb.ndv);
            mat_vec_add(&vb.mass_inv, &res[o..o + k], &mut acc[o..o + k], 1.0);
        }
        let h2 = 0.5 * self.dt * self.dt;
        for i in 0..self.n {
            self.d_prev[i] = self.d_curr[i] + h2 * acc[i];
        }
    }

    /// gᵢᵀ v with gᵢ = (ψᵢ, −ℓᵢ) (FORMULATION: the supersystem).
    fn g_dot(&self, ci: usize, v: &[f64]) -> f64 {
        let c = &self.contacts[ci];
        let r = self.r;
        let mut s = dot(&self.psi[ci * r..(ci + 1) * r], &v[..r]);
        if c.is_tyre {
            let o = r + c.dof_offset;
            s -= dot(&c.ell, &v[o..o + c.ndv]);
        }
        s
    }

    /// Contact positions, ψ, ∂ψ/∂x and roughness at time t.
    fn update_contacts(&mut self, t: f64) {
        let r = self.r;
        for (ci, c) in self.contacts.iter().enumerate() {
            let run = &self.problem.traffic[c.vehicle];
            let x = run.contact_x(c.local, t);
            let y = run.contact_y(c.local);
            let on = self.problem.deck.shape_at_into(x, y, &mut self.shape);
            let (psi, dpsi) = (
                &mut self.psi[ci * r..(ci + 1) * r],
                &mut self.dpsi[ci * r..(ci + 1) * r],
            );
            self.problem
                .modal
                .contact_vector_into(&self.shape, psi, dpsi);
            let (rough, slope) = self.problem.roughness.eval_at(x, y - run.lane);
            self.road[ci] = rough;
            self.road_rate[ci] = run.velocity * slope;
            self.snapshot.contact_x[ci] = x;
            self.snapshot.contact_y[ci] = y;
            self.snapshot.on_bridge[ci] = on;
            self.snapshot.roughness[ci] = rough;
        }
    }

    /// Time step Δt [s].
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// Advances δ from tₙ to tₙ₊₁ and fills [`Self::snapshot`] with the complete
    /// state at tₙ (whose central-difference velocity needs δₙ₊₁). Allocates nothing.
    pub fn step(&mut self) {
        let (r, dt) = (self.r, self.dt);
        let t = self.step as f64 * dt;
        self.update_contacts(t);
        let inv_dt2 = 1.0 / (dt * dt);
        let inv_2dt = 0.5 / dt;

        // rhs = F − K̃δ + M̃(2δ − δ₋)/Δt² + C̃ δ₋/2Δt, block-diagonal parts first.
        for j in 0..r {
            let (y, yp) = (self.d_curr[j], self.d_prev[j]);
            self.rhs[j] =
                (2.0 * y - yp) * inv_dt2 - self.omega2[j] * y + self.two_xi_omega[j] * yp * inv_2dt;
        }
        for vb in &self.vehicles {
            let (o, k) = (vb.offset, vb.ndv);
            let rhs = &mut self.rhs[o..o + k];
            rhs.copy_from_slice(&vb.gravity);
            for (i, ri) in rhs.iter_mut().enumerate() {
                let (mut m_term, mut k_term, mut c_term) = (0.0, 0.0, 0.0);
                for j in 0..k {
                    let (z, zp) = (self.d_curr[o + j], self.d_prev[o + j]);
                    m_term += vb.mass[i * k + j] * (2.0 * z - zp);
                    k_term += vb.stiffness[i * k + j] * z;
                    c_term += vb.damping[i * k + j] * zp;
                }
                *ri += m_term * inv_dt2 - k_term + c_term * inv_2dt;
            }
        }
        // Contact terms: each adds g · coef (tyre) or −ψ P (force).
        for ci in 0..self.contacts.len() {
            let c = &self.contacts[ci];
            let coef = if c.is_tyre {
                let s = self.g_dot(ci, &self.d_curr);
                let s_prev = self.g_dot(ci, &self.d_prev);
                let conv = self.vehicles[c.vehicle].velocity
                    * dot(&self.dpsi[ci * r..(ci + 1) * r], &self.d_curr[..r]);
                -c.kt * (s + self.road[ci]) - c.ct * (self.road_rate[ci] + conv)
                    + c.ct * s_prev * inv_2dt
            } else {
                -c.load
            };
            let psi = &self.psi[ci * r..(ci + 1) * r];
            for j in 0..r {
                self.rhs[j] += coef * psi[j];
            }
            if c.is_tyre {
                let o = r + c.dof_offset;
                for (k, l) in c.ell.iter().enumerate() {
                    self.rhs[o + k] -= coef * l;
                }
            }
        }

        // u = B⁻¹ rhs with B the block-diagonal part.
        for j in 0..r {
            self.d_next[j] = self.lhs_inv_modal[j] * self.rhs[j];
        }
        for vb in &self.vehicles {
            let (o, k) = (vb.offset, vb.ndv);
            let out = &mut self.d_next[o..o + k];
            out.fill(0.0);
            mat_vec_add(&vb.lhs_inv, &self.rhs[o..o + k], out, 1.0);
        }
        if !self.damped.is_empty() {
            self.woodbury_correction(inv_2dt);
        }

        self.fill_snapshot(t);
        std::mem::swap(&mut self.d_prev, &mut self.d_curr);
        std::mem::swap(&mut self.d_curr, &mut self.d_next);
        self.step += 1;
    }

    /// δ₊ = u − W (D⁻¹ + Gᵀ W)⁻¹ Gᵀ u with W = B⁻¹ G, D = diag(c_t/2Δt):
    /// the exact solve of the rank-m tyre-damping update.
    fn woodbury_correction(&mut self, inv_2dt: f64) {
        let (r, n) = (self.r, self.n);
        let m = self.damped.len();
        for (a, &ci) in self.damped.iter().enumerate() {
            let c = &self.contacts[ci];
            let w = &mut self.w[a * n..(a + 1) * n];
            w.fill(0.0);
            let psi = &self.psi[ci * r..(ci + 1) * r];
            for j in 0..r {
                w[j] = self.lhs_inv_modal[j] * psi[j];
            }
            let vb = &self.vehicles[c.vehicle];
            let (o, k) = (vb.offset, vb.ndv);
            mat_vec_add(&vb.lhs_inv, &c.ell, &mut w[o..o + k], -1.0);
        }
        for a in 0..m {
            let ca = self.damped[a];
            for b in 0..m {
                let gw = self.g_dot(ca, &self.w[b * n..(b + 1) * n]);
                self.s[a * m + b] = gw;
            }
            self.s[a * m + a] += 1.0 / (self.contacts[ca].ct * inv_2dt);
            self.lambda[a] = self.g_dot(ca, &self.d_next);
        }
        // S is symmetric positive definite (D⁻¹ > 0, B⁻¹ SPD); the in-place
        // Cholesky cannot fail for physical input, and a failure would only
        // surface as a non-finite state, caught by the divergence check.
        if cholesky_in_place(&mut self.s, m) {
            cholesky_solve(&self.s, &mut self.lambda, m);
        } else {
            self.lambda.fill(f64::NAN);
        }
        for b in 0..m {
            let lb = self.lambda[b];
            let w = &self.w[b * n..(b + 1) * n];
            for (d, wi) in self.d_next.iter_mut().zip(w) {
                *d -= lb * wi;
            }
        }
    }

    /// Complete state at tₙ from δₙ₋₁, δₙ, δₙ₊₁.
    fn fill_snapshot(&mut self, t: f64) {
        let (r, dt) = (self.r, self.dt);
        let snap = &mut self.snapshot;
        snap.time = t;
        snap.step = self.step;
        let vel = |i: usize| (self.d_next[i] - self.d_prev[i]) / (2.0 * dt);
        let acc = |i: usize| (self.d_next[i] - 2.0 * self.d_curr[i] + self.d_prev[i]) / (dt * dt);
        for j in 0..r {
            snap.q[j] = self.d_curr[j];
            snap.q_dot[j] = vel(j);
            snap.q_ddot[j] = acc(j);
        }
        for k in 0..self.n - r {
            snap.z[k] = self.d_curr[r + k];
            snap.z_dot[k] = vel(r + k);
            snap.z_ddot[k] = acc(r + k);
        }
        for (ci, c) in self.contacts.iter().enumerate() {
            let psi = &self.psi[ci * r..(ci + 1) * r];
            let w = dot(psi, &self.d_curr[..r]);
            snap.deck_displacement[ci] = w;
            snap.contact_force[ci] = if c.is_tyre {
                let conv = self.vehicles[c.vehicle].velocity
                    * dot(&self.dpsi[ci * r..(ci + 1) * r], &self.d_curr[..r]);
                let o = r + c.dof_offset;
                let u = dot(&c.ell, &self.d_curr[o..o + c.ndv]);
                let w_dot = dot(psi, &snap.q_dot) + conv;
                let u_dot = dot(&c.ell, &snap.z_dot[c.dof_offset..c.dof_offset + c.ndv]);
                c.kt * (w + self.road[ci] - u) + c.ct * (w_dot + self.road_rate[ci] - u_dot)
            } else {
                c.load
            };
        }
    }

    /// The complete state at the time of the last [`Self::step`].
    pub fn snapshot(&self) -> &Snapshot {
        &self.snapshot
    }
}
