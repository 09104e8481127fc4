//! Newmark's average-acceleration rule (γ = 1/2, β = 1/4) and the vehicle
//! subsystems of the uncoupled methods.
//!
//! For M ü + C u̇ + K u = f the step tₙ → tₙ₊₁ solves
//! (K + a0 M + a1 C) uₙ₊₁ = fₙ₊₁ + M (a0 uₙ + a2 u̇ₙ + üₙ) + C (a1 uₙ + u̇ₙ),
//! a0 = 4/Δt², a1 = 2/Δt, a2 = 4/Δt, then
//! u̇ₙ₊₁ = a1 (uₙ₊₁ − uₙ) − u̇ₙ and üₙ₊₁ = a0 (uₙ₊₁ − uₙ) − a2 u̇ₙ − üₙ.
//!
//! A vehicle on a prescribed base motion (w_i + r_i at each tyre) is
//! M_v Z̈ + (C_v + Σ c_t ℓℓᵀ) Ż + (K_v + Σ k_t ℓℓᵀ) Z = F_g + Σ ℓ_i (k_t b_i + c_t ḃ_i)
//! (eq. 4 with eq. 8 substituted), whose matrices are constant: each
//! vehicle's effective stiffness is inverted once. A separated unilateral
//! tyre (docs/liftoff.md) leaves those matrices: its vehicle's effective
//! stiffness is rebuilt without it, in place, when the set of its touching
//! tyres changes, and the inverse with every tyre is restored bit for bit
//! when they all touch again.

// Index loops mirror the equations and walk several arrays in step.
#![allow(clippy::needless_range_loop)]

use crate::solver::dense::{cholesky_in_place, cholesky_solve};
use crate::solver::problem::{ContactRef, Problem};
use crate::solver::SolverError;

/// The constants of the average-acceleration rule for one Δt.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct NewmarkConstants {
    /// Δt \[s\].
    pub dt: f64,
    /// a0 = 4/Δt² [1/s²].
    pub a0: f64,
    /// a1 = 2/Δt [1/s].
    pub a1: f64,
    /// a2 = 4/Δt [1/s].
    pub a2: f64,
}

impl NewmarkConstants {
    pub fn new(dt: f64) -> Result<Self, SolverError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(SolverError::TimeStep { dt });
        }
        Ok(Self {
            dt,
            a0: 4.0 / (dt * dt),
            a1: 2.0 / dt,
            a2: 4.0 / dt,
        })
    }

    /// (u̇ₙ₊₁, üₙ₊₁) from uₙ₊₁ and the state at tₙ.
    #[inline]
    pub fn rates(&self, u1: f64, u: f64, u_dot: f64, u_ddot: f64) -> (f64, f64) {
        let du = u1 - u;
        (
            self.a1 * du - u_dot,
            self.a0 * du - self.a2 * u_dot - u_ddot,
        )
    }
}

/// y = A x (overwrite) for a row-major n×n block A.
fn mat_vec(a: &[f64], x: &[f64], y: &mut [f64]) {
    let n = x.len();
    for (i, yi) in y.iter_mut().enumerate() {
        *yi = a[i * n..(i + 1) * n]
            .iter()
            .zip(x)
            .map(|(p, q)| p * q)
            .sum();
    }
}

use crate::solver::dense::row_major;

/// One vehicle's constant blocks, row-major ndv×ndv.
struct VehicleBlock {
    /// Offset of its dofs in the flat vehicle state.
    offset: usize,
    ndv: usize,
    mass: Vec<f64>,
    /// C_v + Σ c_t ℓℓᵀ and K_v + Σ k_t ℓℓᵀ (tyres included).
    damping: Vec<f64>,
    stiffness: Vec<f64>,
    mass_inv: Vec<f64>,
    /// K + a0 M + a1 C with the tyre-included K, C, and its inverse.
    keff: Vec<f64>,
    keff_inv_all: Vec<f64>,
    /// The inverse for the tyres touching now (= `keff_inv_all` while all do).
    keff_inv: Vec<f64>,
    gravity: Vec<f64>,
}

/// Every vehicle of a problem as Newmark subsystems on prescribed base motion.
/// States are flat, vehicles in order (the [`crate::solver::problem::Snapshot`] layout).
pub(crate) struct VehicleSubsystems {
    nc: NewmarkConstants,
    blocks: Vec<VehicleBlock>,
    /// Current state Z, Ż, Z̈ at tₙ.
    z: Vec<f64>,
    z_dot: Vec<f64>,
    z_ddot: Vec<f64>,
    /// Trial state at tₙ₊₁.
    z1: Vec<f64>,
    z1_dot: Vec<f64>,
    z1_ddot: Vec<f64>,
    /// History terms M (a0 Z + a2 Ż + Z̈) + C (a1 Z + Ż) + F_g of the step.
    history: Vec<f64>,
    /// Right-hand side scratch.
    rhs: Vec<f64>,
    /// Per contact: whether its tyre is in the vehicle matrices now.
    touching: Vec<bool>,
    /// Factor scratch (largest ndv²).
    work: Vec<f64>,
}

impl VehicleSubsystems {
    pub fn new(
        problem: &Problem,
        contacts: &[ContactRef],
        nc: NewmarkConstants,
    ) -> Result<Self, SolverError> {
        let mut blocks = Vec::with_capacity(problem.traffic.len());
        for (vi, (run, offset)) in problem
            .traffic
            .iter()
            .zip(problem.vehicle_offsets())
            .enumerate()
        {
            let v = &run.vehicle;
            let mut k = v.stiffness.clone();
            let mut c = v.damping.clone();
            for ct in contacts.iter().filter(|c| c.vehicle == vi && c.is_tyre) {
                let ell = nalgebra::DVector::from_column_slice(&ct.ell);
                k += ct.kt * &ell * ell.transpose();
                c += ct.ct * &ell * ell.transpose();
            }
            let keff = &k + &v.mass * nc.a0 + &c * nc.a1;
            let keff_inv = keff.clone().try_inverse().ok_or(SolverError::Singular {
                what: "vehicle effective stiffness K + 4M/Δt² + 2C/Δt",
            })?;
            let mass_inv = v.mass.clone().try_inverse().ok_or(SolverError::Singular {
                what: "vehicle mass matrix",
            })?;
            let keff_inv = row_major(&keff_inv);
            blocks.push(VehicleBlock {
                offset,
                ndv: v.dof_count(),
                mass: row_major(&v.mass),
                damping: row_major(&c),
                stiffness: row_major(&k),
                mass_inv: row_major(&mass_inv),
                keff: row_major(&keff),
                keff_inv_all: keff_inv.clone(),
                keff_inv,
                gravity: v.gravity.iter().copied().collect(),
            });
        }
        let nv = problem.vehicle_dof_count();
        let largest = blocks.iter().map(|b| b.ndv).max().unwrap_or(0);
        Ok(Self {
            nc,
            blocks,
            z: vec![0.0; nv],
            z_dot: vec![0.0; nv],
            z_ddot: vec![0.0; nv],
            z1: vec![0.0; nv],
            z1_dot: vec![0.0; nv],
            z1_ddot: vec![0.0; nv],
            history: vec![0.0; nv],
            rhs: vec![0.0; largest],
            touching: vec![true; contacts.len()],
            work: vec![0.0; largest * largest],
        })
    }

    /// Takes the tyres with `active[ci]` false out of their vehicle's
    /// matrices (and puts the others back): the effective stiffness of a
    /// vehicle whose set changed is K + a0 M + a1 C − Σ_separated
    /// (k_t + a1 c_t) ℓℓᵀ, factorised and inverted in place.
    pub fn set_touching(&mut self, contacts: &[ContactRef], active: &[bool]) {
        for (vi, b) in self.blocks.iter_mut().enumerate() {
            let mut changed = false;
            let mut all = true;
            for (ci, c) in contacts.iter().enumerate() {
                if c.vehicle == vi && c.is_tyre {
                    changed |= self.touching[ci] != active[ci];
                    all &= active[ci];
                }
            }
            if !changed {
                continue;
            }
            for (ci, c) in contacts.iter().enumerate() {
                if c.vehicle == vi {
                    self.touching[ci] = active[ci];
                }
            }
            if all {
                b.keff_inv.copy_from_slice(&b.keff_inv_all);
                continue;
            }
            let k = b.ndv;
            let work = &mut self.work[..k * k];
            work.copy_from_slice(&b.keff);
            for (ci, c) in contacts.iter().enumerate() {
                if c.vehicle == vi && c.is_tyre && !active[ci] {
                    let s = c.kt + self.nc.a1 * c.ct;
                    for i in 0..k {
                        for j in 0..k {
                            work[i * k + j] -= s * c.ell[i] * c.ell[j];
                        }
                    }
                }
            }
            // SPD: a0 M alone is (the mass matrix is positive definite).
            if cholesky_in_place(work, k) {
                let col = &mut self.rhs[..k];
                for j in 0..k {
                    col.fill(0.0);
                    col[j] = 1.0;
                    cholesky_solve(work, col, k);
                    for i in 0..k {
                        b.keff_inv[i * k + j] = col[i];
                    }
                }
            } else {
                b.keff_inv.fill(f64::NAN);
            }
        }
    }

    /// Lifts vehicle `vehicle` by `height` [m] at rest: every translational
    /// dof (those gravity acts on).
    pub fn lift(&mut self, vehicle: usize, height: f64) {
        let b = &self.blocks[vehicle];
        for k in 0..b.ndv {
            if b.gravity[k] != 0.0 {
                self.z[b.offset + k] += height;
            }
        }
        self.z1.copy_from_slice(&self.z);
    }

    /// Compression δ = b − ℓᵀZ of every tyre at the trial state (`base` =
    /// w + r per contact) [m]; 0 for a force contact.
    pub fn compression_into(&self, contacts: &[ContactRef], base: &[f64], out: &mut [f64]) {
        for (ci, c) in contacts.iter().enumerate() {
            out[ci] = if c.is_tyre {
                base[ci] - c.spring_end(&self.z1)
            } else {
                0.0
            };
        }
    }

    /// Z₀ = static equilibrium on the road heights `road` \[m\] (per contact,
    /// flat order), Ż₀ = 0.
    pub fn initialise(&mut self, problem: &Problem, contacts: &[ContactRef], road: &[f64]) {
        let mut wheel_road = Vec::new();
        for (vi, run) in problem.traffic.iter().enumerate() {
            wheel_road.clear();
            wheel_road.extend(
                contacts
                    .iter()
                    .zip(road)
                    .filter(|(c, _)| c.vehicle == vi)
                    .map(|(_, r)| *r),
            );
            let z = run.vehicle.static_equilibrium(&wheel_road);
            let o = self.blocks[vi].offset;
            self.z[o..o + z.len()].copy_from_slice(z.as_slice());
        }
        self.z_dot.fill(0.0);
        self.z_ddot.fill(0.0);
        self.z1.copy_from_slice(&self.z);
        self.z1_dot.fill(0.0);
        self.z1_ddot.fill(0.0);
    }

    /// Z̈₀ = M⁻¹ (F_g − K_v Z₀ − C_v Ż₀ + Σ ℓ_i F_i) with the contact forces
    /// `forces` [N] of the initial state (suspension only: the tyres are in F_i).
    pub fn initial_acceleration(&mut self, contacts: &[ContactRef], forces: &[f64]) {
        // The blocks hold K = K_v + Σ k_t ℓℓᵀ (likewise C), so the residual
        // F_g − K Z − C Ż gets the tyre part ℓ (k_t u + c_t u̇) added back below.
        for b in &self.blocks {
            let (o, k) = (b.offset, b.ndv);
            let res = &mut self.history[o..o + k];
            res.copy_from_slice(&b.gravity);
            for i in 0..k {
                let mut s = 0.0;
                for j in 0..k {
                    s += b.stiffness[i * k + j] * self.z[o + j]
                        + b.damping[i * k + j] * self.z_dot[o + j];
                }
                res[i] -= s;
            }
        }
        for (c, f) in contacts.iter().zip(forces) {
            if !c.is_tyre {
                continue;
            }
            let o = c.dof_offset;
            let u = c.spring_end(&self.z);
            let u_dot = c.spring_end(&self.z_dot);
            // Tyre part of K Z + C Ż added back, then the contact force itself.
            let tyre = c.kt * u + c.ct * u_dot;
            for (k, l) in c.ell.iter().enumerate() {
                self.history[o + k] += l * (tyre + f);
            }
        }
        for b in &self.blocks {
            let (o, k) = (b.offset, b.ndv);
            mat_vec(
                &b.mass_inv,
                &self.history[o..o + k],
                &mut self.z_ddot[o..o + k],
            );
        }
        self.z1_ddot.copy_from_slice(&self.z_ddot);
    }

    /// History terms of the step tₙ → tₙ₊₁.
    pub fn prepare(&mut self) {
        let nc = self.nc;
        for b in &self.blocks {
            let (o, k) = (b.offset, b.ndv);
            for i in 0..k {
                let mut s = b.gravity[i];
                for j in 0..k {
                    let (z, zd, zdd) = (self.z[o + j], self.z_dot[o + j], self.z_ddot[o + j]);
                    s += b.mass[i * k + j] * (nc.a0 * z + nc.a2 * zd + zdd)
                        + b.damping[i * k + j] * (nc.a1 * z + zd);
                }
                self.history[o + i] = s;
            }
        }
    }

    /// Trial state at tₙ₊₁ on the base motion `base` \[m\], `base_rate` [m/s]
    /// (per contact: w_i + r_i and ẇ_i + ṙ_i).
    pub fn trial(&mut self, contacts: &[ContactRef], base: &[f64], base_rate: &[f64]) {
        for (vi, b) in self.blocks.iter().enumerate() {
            let (o, k) = (b.offset, b.ndv);
            let rhs = &mut self.rhs[..k];
            rhs.copy_from_slice(&self.history[o..o + k]);
            for (ci, c) in contacts.iter().enumerate() {
                if c.is_tyre && c.vehicle == vi {
                    // A separated tyre's damping leaves the history term
                    // C (a1 Z + Ż) too: c_t ℓ (a1 u + u̇) comes back out.
                    let f = if self.touching[ci] {
                        c.kt * base[ci] + c.ct * base_rate[ci]
                    } else {
                        let o = c.dof_offset;
                        let mut s = 0.0;
                        for (k, l) in c.ell.iter().enumerate() {
                            s += l * (self.nc.a1 * self.z[o + k] + self.z_dot[o + k]);
                        }
                        -c.ct * s
                    };
                    for (r, l) in rhs.iter_mut().zip(&c.ell) {
                        *r += l * f;
                    }
                }
            }
            mat_vec(&b.keff_inv, rhs, &mut self.z1[o..o + k]);
            for j in o..o + k {
                let (v, a) = self
                    .nc
                    .rates(self.z1[j], self.z[j], self.z_dot[j], self.z_ddot[j]);
                self.z1_dot[j] = v;
                self.z1_ddot[j] = a;
            }
        }
    }

    /// Tyre forces G_i = k_t (b_i − ℓᵀZ) + c_t (ḃ_i − ℓᵀŻ) of the trial state
    /// [N, compression positive] (eq. 8, 10); prescribed loads for force contacts.
    pub fn forces_into(
        &self,
        contacts: &[ContactRef],
        base: &[f64],
        base_rate: &[f64],
        out: &mut [f64],
    ) {
        for (ci, c) in contacts.iter().enumerate() {
            out[ci] = if !self.touching[ci] {
                0.0
            } else if c.is_tyre {
                let o = c.dof_offset;
                let mut u = 0.0;
                let mut u_dot = 0.0;
                for (k, l) in c.ell.iter().enumerate() {
                    u += l * self.z1[o + k];
                    u_dot += l * self.z1_dot[o + k];
                }
                c.kt * (base[ci] - u) + c.ct * (base_rate[ci] - u_dot)
            } else {
                c.load
            };
        }
    }

    /// Accepts the trial as the state at tₙ₊₁.
    pub fn accept(&mut self) {
        std::mem::swap(&mut self.z, &mut self.z1);
        std::mem::swap(&mut self.z_dot, &mut self.z1_dot);
        std::mem::swap(&mut self.z_ddot, &mut self.z1_ddot);
        self.z1.copy_from_slice(&self.z);
        self.z1_dot.copy_from_slice(&self.z_dot);
        self.z1_ddot.copy_from_slice(&self.z_ddot);
    }

    /// Current state vector `level` (0: Z, 1: Ż, 2: Z̈).
    pub fn state_mut(&mut self, level: usize) -> &mut [f64] {
        match level {
            0 => &mut self.z,
            1 => &mut self.z_dot,
            _ => &mut self.z_ddot,
        }
    }

    /// Copies the current state out.
    pub fn state_into(&self, z: &mut [f64], z_dot: &mut [f64], z_ddot: &mut [f64]) {
        z.copy_from_slice(&self.z);
        z_dot.copy_from_slice(&self.z_dot);
        z_ddot.copy_from_slice(&self.z_ddot);
    }
}
