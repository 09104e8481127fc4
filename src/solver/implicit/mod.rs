//! The coupled modal/physical supersystem stepped implicitly: Newmark's
//! average acceleration (trapezoidal rule) or generalized-α (Chung & Hulbert
//! 1993), unconditionally stable, the contact coupling solved exactly every
//! step by Sherman–Morrison–Woodbury. Derivation in `docs/implicit.md`,
//! summarised here.
//!
//! Not for: the explicit central-difference stepper ([`crate::solver::coupled`])
//! or the iterative uncoupled methods ([`crate::solver::uncoupled`]).
//!
//! # The system
//!
//! With δ = (y, Z₁ … Zₙ), per tyre contact i the vector gᵢ = (ψᵢ, −ℓᵢ) and
//! hᵢ = (∂ψᵢ/∂x, 0), the tyre force (compression positive, docs/formulation.md, paper eq. 8)
//!
//!   fᵢ = k_t (gᵢᵀδ + rᵢ) + c_t (gᵢᵀδ̇ + vᵢ hᵢᵀδ + ṙᵢ)
//!
//! and the equations of motion read M δ̈ + N(t, δ, δ̇) = 0 with
//!
//!   N(t, δ, δ̇) = C_b δ̇ + K_b δ − F_g + Σ_tyres gᵢ fᵢ + Σ_forces (ψᵢ P_i, 0).
//!
//! M = blockdiag(I, M_v…), C_b = blockdiag(diag 2ξω, C_v…), K_b =
//! blockdiag(diag ω², K_v…) are constant and block-diagonal; the contact part
//! is linear in δ with the time-varying matrices
//!
//!   C(t) − C_b = Σ c_t g gᵀ   (rank ≤ nt, symmetric),
//!   K(t) − K_b = Σ k_t g gᵀ + Σ c_t v g hᵀ   (each rank 1, the second one
//!                                             not symmetric).
//!
//! # The step
//!
//! Generalized-α in its weighted-residual form: with x_{n+1−α} = (1−α)x_{n+1} + α xₙ,
//!
//!   (1−α_m) M aₙ₊₁ + α_m M aₙ + (1−α_f) Nₙ₊₁ + α_f Nₙ = 0,
//!   dₙ₊₁ = d* + βh² aₙ₊₁,  d* = dₙ + h vₙ + (½−β)h² aₙ,
//!   vₙ₊₁ = v* + γh aₙ₊₁,   v* = vₙ + (1−γ)h aₙ,
//!
//! α_m = (2ρ∞−1)/(ρ∞+1), α_f = ρ∞/(ρ∞+1), γ = ½ − α_m + α_f, β = ¼(1−α_m+α_f)²
//! (second order, spectral radius ρ∞ at infinite frequency). ρ∞ = 1 is taken as
//! α_m = α_f = 0, β = ¼, γ = ½: Newmark's average acceleration, to which the
//! family reduces at ρ∞ = 1 when the initial acceleration is consistent (it is:
//! a₀ = −M⁻¹N₀); it conserves the discrete energy of a time-invariant undamped
//! system exactly. N is affine in (δ, δ̇), so substituting dₙ₊₁, vₙ₊₁ gives one
//! linear system per step, no iteration:
//!
//!   A aₙ₊₁ = −α_m M aₙ − α_f Nₙ − (1−α_f) N(tₙ₊₁, d*, v*),
//!   A = (1−α_m) M + (1−α_f)(γh C(tₙ₊₁) + βh² K(tₙ₊₁)) = B + Σ_tyres gᵢ uᵢᵀ,
//!
//! B = (1−α_m) M + (1−α_f)(γh C_b + βh² K_b)   (constant, block-diagonal:
//!      r scalars and one ndv×ndv block per vehicle, inverted once in `new`),
//! uᵢ = pᵢ gᵢ + sᵢ hᵢ,  pᵢ = (1−α_f)(γh c_t + βh² k_t),  sᵢ = (1−α_f)βh² c_t vᵢ.
//!
//! The three contact terms of each tyre collapse into one dyad gᵢuᵢᵀ, so the
//! update has rank m ≤ nt (m = tyre contacts; point forces add nothing to A),
//! not 2nt. Woodbury with G = \[gᵢ\], U = \[uᵢ\]:
//!
//!   A⁻¹ = B⁻¹ − W S⁻¹ Uᵀ B⁻¹,  W = B⁻¹G,  S = I_m + UᵀW   (m×m),
//!   uₐ = pₐ ĝₐ,  ĝₐ = (ψₐ + σₐ ∂ψₐ/∂x, −ℓₐ),  σₐ = sₐ/pₐ,
//!   S_ab = δ_ab + p_a (ψ̂_aᵀ B_r⁻¹ ψ_b + [same vehicle] ℓ_aᵀ B_v⁻¹ ℓ_b).
//!
//! Constant (built in `new`): B⁻¹, B_v⁻¹ℓ_b and the m×m matrix ℓ_aᵀB_v⁻¹ℓ_b.
//! Per step: ψ, ∂ψ/∂x and the road under each contact, ψ̂ and B_r⁻¹ψ_b (m·r
//! each), S (m²·r), an LU of S with partial pivoting (S is not symmetric once
//! v ≠ 0 and c_t ≠ 0), and the rank-m correction: O(m² r + m³ + Σ ndv²) per
//! step, the same order as the explicit damped step, no global matrix ever
//! formed. Since N is affine, the new tyre forces follow from the solved
//! multipliers, fₙ₊₁ = f* + λ'/(1−α_f) (λ' = S⁻¹UᵀB⁻¹rhs = Uᵀaₙ₊₁), with no
//! second pass over the modes.
//!
//! The modal part of each level is held in zero-padded four-lane chunks
//! ([`crate::solver::lanes`]); for one to four tyres (one vehicle) S, its
//! right-hand side and the correction each take one pass over the modes and
//! the LU runs on fixed-size arrays, with the general code's operations in
//! the same order.

// Index loops mirror the equations and walk several arrays in step.
#![allow(clippy::needless_range_loop)]

pub mod time_step;

use crate::solver::contact::{active_set_solve_limit, ContactState};
use crate::solver::contact_shape::ContactShapes;
use crate::solver::dense::{dot, fixed_square, mat_vec_add, row_major, Square, Strided};
use crate::solver::lanes::{self, columns_in_lanes, lane_count, to_lanes, Lane, Portable, Wide};
use crate::solver::problem::{ContactRef, Problem, Snapshot};
use crate::solver::SolverError;

/// Generalized-α parameters (Chung & Hulbert 1993) for a spectral radius ρ∞.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AlphaParameters {
    /// Weight α_m \[-\] of the previous acceleration in the inertia term.
    pub alpha_m: f64,
    /// Weight α_f \[-\] of the previous residual in the force terms.
    pub alpha_f: f64,
    /// Newmark β \[-\].
    pub beta: f64,
    /// Newmark γ \[-\].
    pub gamma: f64,
}

impl AlphaParameters {
    /// The parameters for ρ∞ ∈ [0, 1]; ρ∞ = 1 gives Newmark's average
    /// acceleration (α_m = α_f = 0, β = ¼, γ = ½). `None` outside [0, 1].
    pub fn for_rho_inf(rho_inf: f64) -> Option<Self> {
        if !(0.0..=1.0).contains(&rho_inf) {
            return None;
        }
        if rho_inf == 1.0 {
            return Some(Self {
                alpha_m: 0.0,
                alpha_f: 0.0,
                beta: 0.25,
                gamma: 0.5,
            });
        }
        let alpha_m = (2.0 * rho_inf - 1.0) / (rho_inf + 1.0);
        let alpha_f = rho_inf / (rho_inf + 1.0);
        let gamma = 0.5 - alpha_m + alpha_f;
        let beta = 0.25 * (1.0 - alpha_m + alpha_f).powi(2);
        Some(Self {
            alpha_m,
            alpha_f,
            beta,
            gamma,
        })
    }
}

/// One vehicle's constant blocks, row-major ndv×ndv.
struct VehicleBlock {
    /// Offset of its dofs in δ (after the r modal coordinates).
    offset: usize,
    ndv: usize,
    mass: Vec<f64>,
    damping: Vec<f64>,
    stiffness: Vec<f64>,
    /// B_v⁻¹ = ((1−α_m)M_v + (1−α_f)(γh C_v + βh² K_v))⁻¹.
    b_inv: Vec<f64>,
    /// B_v⁻¹, C_v and K_v by columns, four rows per lane
    /// ([`lanes::matvec_columns`]).
    b_inv_columns: Vec<Lane>,
    damping_columns: Vec<Lane>,
    stiffness_columns: Vec<Lane>,
    gravity: Vec<f64>,
    velocity: f64,
}

/// Implicit stepper of the coupled supersystem. Built once (every buffer
/// allocated in [`ImplicitStepper::new`]); [`ImplicitStepper::step`] allocates nothing.
pub struct ImplicitStepper<'a> {
    problem: &'a Problem,
    dt: f64,
    params: AlphaParameters,
    r: usize,
    /// Lanes of the modal part ([`crate::solver::lanes`]); each level's
    /// vehicle dofs start at `4 * rl`.
    rl: usize,
    n: usize,
    contacts: Vec<ContactRef>,
    omega2: Vec<Lane>,
    two_xi_omega: Vec<Lane>,
    /// B_r⁻¹ per mode.
    b_inv_modal: Vec<Lane>,
    vehicles: Vec<VehicleBlock>,
    /// Indices of the tyre contacts: the columns of G and U.
    tyres: Vec<usize>,
    /// Positions in `tyres` of the contacts in this solve's update (all of
    /// them unless a unilateral tyre has separated).
    woodbury: Vec<usize>,
    /// Which contacts touch the deck (docs/liftoff.md).
    contact: ContactState,
    /// Per contact: compression δ = w + r − u of the state held and of the
    /// step's trial [m] (unilateral runs).
    compression_held: Vec<f64>,
    compression: Vec<f64>,
    /// The step's right-hand side before the contact terms, and d*, v*: an
    /// active-set change solves the step again from them (unilateral runs).
    rhs_base: Vec<f64>,
    d_star: Vec<f64>,
    v_star: Vec<f64>,
    /// Per vehicle: M_v⁻¹, row-major.
    mass_inv: Vec<Vec<f64>>,
    /// Per tyre: B_v⁻¹ ℓ (its vehicle's dofs), constant.
    binv_ell: Vec<Vec<f64>>,
    /// m×m: ℓ_aᵀ B_v⁻¹ ℓ_b for tyres on the same vehicle, else 0; constant.
    ell_binv_ell: Vec<f64>,
    /// Per tyre: p = (1−α_f)(γh c_t + βh² k_t) and s/v = (1−α_f)βh² c_t.
    p: Vec<f64>,
    s_per_speed: Vec<f64>,
    d: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    /// Nₙ (kept only for α_f ≠ 0).
    n_prev: Vec<f64>,
    /// Right-hand side, then the solution aₙ₊₁.
    rhs: Vec<f64>,
    /// Per contact: force fᵢ \[N\] and deck displacement wᵢ \[m\] at the current state.
    force: Vec<f64>,
    deck_w: Vec<f64>,
    /// Per contact: ψ and ∂ψ/∂x.
    shapes: ContactShapes,
    /// Per contact: r, ṙ = v r'(x).
    road: Vec<f64>,
    road_rate: Vec<f64>,
    /// Woodbury buffers: B_r⁻¹ψ_b (m×r), ψ̂ₐ = ψₐ + σₐ∂ψₐ/∂x (m×r), S (m×m),
    /// pivots, λ (m).
    wr: Vec<Lane>,
    psi_hat: Vec<Lane>,
    s: Vec<f64>,
    pivots: Vec<usize>,
    lambda: Vec<f64>,
    /// One vehicle's dofs of scratch in lanes (the largest ndv).
    vehicle_lanes: Vec<Lane>,
    /// Index of the state held (t = step · dt).
    step: u64,
    /// False until the first [`Self::step`] has handed out the initial state.
    started: bool,
    snapshot: Snapshot,
}

impl<'a> ImplicitStepper<'a> {
    /// Prepares the stepper at t = 0 (bridge at rest and undeformed, every
    /// vehicle in static equilibrium on the road under its wheels, the
    /// consistent acceleration a₀ = −M⁻¹N₀) for step `dt` \[s\] and spectral
    /// radius `rho_inf` ∈ [0, 1].
    pub fn new(problem: &'a Problem, dt: f64, rho_inf: f64) -> Result<Self, SolverError> {
        Self::new_at(problem, dt, rho_inf, 0)
    }

    /// [`Self::new`] holding the state of step `first` (t = first · Δt):
    /// bridge at rest, every vehicle in static equilibrium then. A traffic
    /// run starts one per change of the vehicles on the bridge and carries
    /// the state over with [`Self::levels_mut`].
    pub fn new_at(
        problem: &'a Problem,
        dt: f64,
        rho_inf: f64,
        first: u64,
    ) -> Result<Self, SolverError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(SolverError::TimeStep { dt });
        }
        let params = AlphaParameters::for_rho_inf(rho_inf).ok_or(SolverError::Unsupported {
            method: "coupled-implicit",
            reason: "solver.rho_inf must be in [0, 1]",
        })?;
        let AlphaParameters {
            alpha_m,
            alpha_f,
            beta,
            gamma,
        } = params;
        let (cm, cf) = (1.0 - alpha_m, 1.0 - alpha_f);
        let r = problem.mode_count();
        let rl = lane_count(r);
        let nv = problem.vehicle_dof_count();
        let n = 4 * rl + nv;
        let nt = problem.contact_count();
        let contacts = problem.flat_contacts();
        let omega2: Vec<f64> = problem.modal.omega().iter().map(|w| w * w).collect();
        let two_xi_omega = problem.two_xi_omega.clone();
        let b_inv_modal: Vec<f64> = omega2
            .iter()
            .zip(&two_xi_omega)
            .map(|(w2, c)| 1.0 / (cm + cf * (gamma * dt * c + beta * dt * dt * w2)))
            .collect();
        let mut vehicles = Vec::with_capacity(problem.traffic.len());
        for (run, offset) in problem.traffic.iter().zip(problem.vehicle_offsets()) {
            let v = &run.vehicle;
            let b =
                &v.mass * cm + (&v.damping * (gamma * dt) + &v.stiffness * (beta * dt * dt)) * cf;
            let b_inv = b.try_inverse().ok_or(SolverError::Singular {
                what: "vehicle block (1−α_m)M_v + (1−α_f)(γΔt C_v + βΔt² K_v)",
            })?;
            vehicles.push(VehicleBlock {
                offset: 4 * rl + offset,
                ndv: v.dof_count(),
                mass: row_major(&v.mass),
                damping: row_major(&v.damping),
                stiffness: row_major(&v.stiffness),
                b_inv: row_major(&b_inv),
                b_inv_columns: columns_in_lanes(&b_inv),
                damping_columns: columns_in_lanes(&v.damping),
                stiffness_columns: columns_in_lanes(&v.stiffness),
                gravity: v.gravity.iter().copied().collect(),
                velocity: run.velocity,
            });
        }
        let tyres: Vec<usize> = (0..nt).filter(|&i| contacts[i].is_tyre).collect();
        let m = tyres.len();
        let binv_ell: Vec<Vec<f64>> = tyres
            .iter()
            .map(|&ci| {
                let c = &contacts[ci];
                let mut out = vec![0.0; c.ndv];
                mat_vec_add(&vehicles[c.vehicle].b_inv, &c.ell, &mut out, 1.0);
                out
            })
            .collect();
        let mut ell_binv_ell = vec![0.0; m * m];
        for (a, &ca) in tyres.iter().enumerate() {
            for (b, &cb) in tyres.iter().enumerate() {
                if contacts[ca].vehicle == contacts[cb].vehicle {
                    ell_binv_ell[a * m + b] = dot(&contacts[ca].ell, &binv_ell[b]);
                }
            }
        }
        let p = tyres
            .iter()
            .map(|&ci| cf * (gamma * dt * contacts[ci].ct + beta * dt * dt * contacts[ci].kt))
            .collect();
        let s_per_speed = tyres
            .iter()
            .map(|&ci| cf * beta * dt * dt * contacts[ci].ct)
            .collect();
        let mass_inv: Vec<Vec<f64>> = problem
            .traffic
            .iter()
            .map(|run| {
                run.vehicle
                    .mass
                    .clone()
                    .try_inverse()
                    .map(|m| row_major(&m))
                    .ok_or(SolverError::Singular {
                        what: "vehicle mass matrix",
                    })
            })
            .collect::<Result<_, _>>()?;
        let max_ndv = vehicles.iter().map(|v| v.ndv).max().unwrap_or(0);
        let contact = ContactState::new(problem, &contacts, dt);
        // The restart buffers are sized only when a tyre may separate.
        let restart = if contact.any_unilateral() { n } else { 0 };
        let mut stepper = Self {
            problem,
            dt,
            params,
            r,
            rl,
            n,
            contacts,
            omega2: to_lanes(&omega2),
            two_xi_omega: to_lanes(&two_xi_omega),
            b_inv_modal: to_lanes(&b_inv_modal),
            vehicles,
            tyres,
            woodbury: (0..m).collect(),
            contact,
            compression_held: vec![0.0; nt],
            compression: vec![0.0; nt],
            rhs_base: vec![0.0; restart],
            d_star: vec![0.0; restart],
            v_star: vec![0.0; restart],
            mass_inv,
            binv_ell,
            ell_binv_ell,
            p,
            s_per_speed,
            d: vec![0.0; n],
            v: vec![0.0; n],
            a: vec![0.0; n],
            n_prev: vec![0.0; n],
            rhs: vec![0.0; n],
            force: vec![0.0; nt],
            deck_w: vec![0.0; nt],
            shapes: ContactShapes::new(problem, dt),
            road: vec![0.0; nt],
            road_rate: vec![0.0; nt],
            wr: vec![[0.0; 4]; m * rl],
            psi_hat: vec![[0.0; 4]; m * rl],
            s: vec![0.0; m * m],
            pivots: vec![0; m],
            lambda: vec![0.0; m],
            vehicle_lanes: vec![[0.0; 4]; lane_count(max_ndv)],
            step: first,
            started: false,
            snapshot: Snapshot::for_problem(problem),
        };
        stepper.initialise();
        Ok(stepper)
    }

    /// δ₀ from static equilibrium on the road, δ̇₀ = 0, a₀ = −M⁻¹N(0, δ₀, 0).
    fn initialise(&mut self) {
        self.update_contacts(Portable, self.step as f64 * self.dt);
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
            self.d[off..off + z.len()].copy_from_slice(z.as_slice());
        }
        self.consistent_acceleration();
    }

    /// a = −M⁻¹N(t, d, v) at the state and contact data held (and Nₙ, the
    /// forces, the snapshot with them).
    fn consistent_acceleration(&mut self) {
        let r = self.r;
        let mut res = std::mem::take(&mut self.n_prev);
        let mut force = std::mem::take(&mut self.force);
        let mut deck_w = std::mem::take(&mut self.deck_w);
        self.residual_into(
            Portable,
            &self.d,
            &self.v,
            &mut res,
            &mut force,
            &mut deck_w,
        );
        self.deck_w = deck_w;
        for j in 0..r {
            self.a[j] = -res[j];
        }
        for (vb, minv) in self.vehicles.iter().zip(&self.mass_inv) {
            let (o, k) = (vb.offset, vb.ndv);
            self.a[o..o + k].fill(0.0);
            mat_vec_add(minv, &res[o..o + k], &mut self.a[o..o + k], -1.0);
        }
        self.n_prev = res;
        self.force = force;
        if self.contact.any_unilateral() {
            self.compression_into_held();
        }
        self.fill_snapshot();
    }

    /// Lifts vehicle `vehicle` by `height` [m] (every translational dof,
    /// those gravity acts on) and releases it at rest above the road: its
    /// unilateral tyres separate at once (free ends unloaded) and the
    /// acceleration is the consistent one without them (−g for a rigid
    /// body). The drop test of docs/liftoff.md. Call before the first
    /// [`Self::step`].
    pub fn release_vehicle(&mut self, vehicle: usize, height: f64) {
        let vb = &self.vehicles[vehicle];
        for k in 0..vb.ndv {
            if vb.gravity[k] != 0.0 {
                self.d[vb.offset + k] += height;
            }
        }
        for ci in 0..self.contacts.len() {
            if self.contacts[ci].vehicle == vehicle {
                self.contact.separate(ci);
            }
        }
        self.consistent_acceleration();
    }

    /// Compression δ = w + r − u of every tyre at the state held, into
    /// `compression_held` (`deck_w` current).
    fn compression_into_held(&mut self) {
        Self::compression_of(
            &self.contacts,
            &self.deck_w,
            &self.road,
            &self.d[4 * self.rl..],
            &mut self.compression_held,
        );
    }

    /// δ = w + r − ℓᵀZ per tyre contact (0 for a force contact).
    fn compression_of(
        contacts: &[ContactRef],
        deck_w: &[f64],
        road: &[f64],
        z: &[f64],
        out: &mut [f64],
    ) {
        for (ci, c) in contacts.iter().enumerate() {
            out[ci] = if c.is_tyre {
                deck_w[ci] + road[ci] - c.spring_end(z)
            } else {
                0.0
            };
        }
    }

    /// Contact positions, ψ, ∂ψ/∂x and roughness at time t.
    #[inline(always)]
    fn update_contacts<W: Wide>(&mut self, w: W, t: f64) {
        let problem = self.problem;
        for (ci, c) in self.contacts.iter().enumerate() {
            let run = &problem.traffic[c.vehicle];
            let x = run.contact_x(c.local, t);
            let y = run.contact_y(c.local);
            let on = self.shapes.update(w, problem, ci, x, y);
            let (rough, rate) = problem.road_under(run, (x, y), self.dt);
            self.road[ci] = rough;
            self.road_rate[ci] = rate;
            self.snapshot.contact_x[ci] = x;
            self.snapshot.contact_y[ci] = y;
            self.snapshot.on_bridge[ci] = on;
            self.snapshot.roughness[ci] = rough;
        }
    }

    /// The contact forces fᵢ and deck displacements wᵢ = ψᵢᵀy at (d, v) and
    /// the contact data held (one fused pass over ψ, ∂ψ/∂x per contact).
    #[inline(always)]
    fn forces_into<W: Wide>(
        &self,
        wide: W,
        d: &[f64],
        v: &[f64],
        force: &mut [f64],
        deck_w: &mut [f64],
    ) {
        let rp = 4 * self.rl;
        let (dm, vm) = (modal(d, self.rl), modal(v, self.rl));
        for (ci, c) in self.contacts.iter().enumerate() {
            let psi = self.shapes.psi_lanes(ci);
            let dpsi = self.shapes.dpsi_lanes(ci);
            let (w, w_dot, slope) = lanes::dot3(wide, psi, dpsi, dm, vm);
            deck_w[ci] = w;
            force[ci] = if !self.contact.is_active(ci) {
                0.0
            } else if c.is_tyre {
                let (u, u_dot) = (c.spring_end(&d[rp..]), c.spring_end(&v[rp..]));
                let conv = self.vehicles[c.vehicle].velocity * slope;
                c.kt * (w - u + self.road[ci]) + c.ct * (w_dot - u_dot + conv + self.road_rate[ci])
            } else {
                c.load
            };
        }
    }

    /// out = N(t, d, v) at the contact data held, and the contact forces fᵢ.
    #[inline(always)]
    fn residual_into<W: Wide>(
        &self,
        w: W,
        d: &[f64],
        v: &[f64],
        out: &mut [f64],
        force: &mut [f64],
        deck_w: &mut [f64],
    ) {
        let (rl, rp) = (self.rl, 4 * self.rl);
        for vb in &self.vehicles {
            let (o, k) = (vb.offset, vb.ndv);
            let seg = &mut out[o..o + k];
            let kl = lane_count(k);
            if kl <= RESIDUAL_LANES {
                // C_v v and K_v d four rows per lane, each row summed in order.
                let (mut cv, mut kd) = ([[0.0; 4]; RESIDUAL_LANES], [[0.0; 4]; RESIDUAL_LANES]);
                lanes::matvec_columns(w, &vb.damping_columns, &v[o..o + k], &mut cv[..kl]);
                lanes::matvec_columns(w, &vb.stiffness_columns, &d[o..o + k], &mut kd[..kl]);
                let rows = cv.as_flattened().iter().zip(kd.as_flattened());
                for ((s, g), (c, k)) in seg.iter_mut().zip(&vb.gravity).zip(rows) {
                    *s = -g + c + k;
                }
            } else {
                for (i, s) in seg.iter_mut().enumerate() {
                    *s = -vb.gravity[i]
                        + dot(&vb.damping[i * k..(i + 1) * k], &v[o..o + k])
                        + dot(&vb.stiffness[i * k..(i + 1) * k], &d[o..o + k]);
                }
            }
        }
        self.forces_into(w, d, v, force, deck_w);
        // The modal part: C_r v + K_r d, then + f ψ per contact in order
        // (up to four contacts in the same pass over the modes).
        let (damping, stiffness) = (
            (&self.two_xi_omega[..], modal(v, rl)),
            (&self.omega2[..], modal(d, rl)),
        );
        let shapes = (&force[..], self.shapes.psi_all());
        let out_modal = modal_mut(out, rl);
        lanes::by_contact_count!(self.contacts.len(), N =>
            lanes::combine2_and_combination::<W, N>(w, damping, stiffness, shapes, out_modal),
            _ => {
                lanes::combine2(w, damping, stiffness, out_modal);
                for (ci, &f) in force.iter().enumerate() {
                    lanes::axpy(w, f, self.shapes.psi_lanes(ci), out_modal);
                }
            }
        );
        for (c, &f) in self.contacts.iter().zip(force.iter()) {
            if c.is_tyre {
                let o = rp + c.dof_offset;
                for (k, l) in c.ell.iter().enumerate() {
                    out[o + k] -= f * l;
                }
            }
        }
    }

    /// Time step Δt \[s\].
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// The generalized-α parameters in use.
    pub fn parameters(&self) -> AlphaParameters {
        self.params
    }

    /// One level of the state held, d (0), v (1), a (2) or Nₙ (3): the r
    /// modal coordinates, and each vehicle's dofs in problem order.
    pub(crate) fn level_parts_mut(&mut self, level: usize) -> (&mut [f64], &mut [f64]) {
        let x = match level {
            0 => &mut self.d,
            1 => &mut self.v,
            2 => &mut self.a,
            _ => &mut self.n_prev,
        };
        let (modal, vehicles) = x.split_at_mut(4 * self.rl);
        (&mut modal[..self.r], vehicles)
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

    /// The first call hands out the initial state (t = 0); every later call
    /// advances from tₙ to tₙ₊₁ and fills [`Self::snapshot`] with the state at
    /// tₙ₊₁. Allocates nothing. Panics where [`Self::try_step`] fails (only
    /// with unilateral contacts: bilateral steps cannot fail).
    pub fn step(&mut self) {
        if let Err(e) = self.try_step() {
            panic!("{e}");
        }
    }

    /// [`Self::step`], failing when the unilateral contacts find no
    /// consistent active set within [`active_set_solve_limit`] solves.
    ///
    /// Under unilateral contact the step is an active-set loop on the state
    /// at tₙ₊₁ (docs/liftoff.md): solve with the current active contacts;
    /// release those whose force came out tensile and restore those whose
    /// gap closed ([`ContactState::settle`]); solve the step again from the
    /// same predictor until nothing changes.
    pub fn try_step(&mut self) -> Result<(), SolverError> {
        #[cfg(target_arch = "x86_64")]
        if let Some(avx2) = lanes::Avx2::detect() {
            // SAFETY: the CPU supports AVX2 (the token exists).
            return unsafe { self.try_step_avx2(avx2) };
        }
        self.try_step_body(Portable)
    }

    /// [`Self::try_step_body`] compiled for AVX2 (same results, wider lanes:
    /// [`crate::solver::simd`]).
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn try_step_avx2(&mut self, avx2: lanes::Avx2) -> Result<(), SolverError> {
        self.try_step_body(avx2)
    }

    /// [`Self::try_step`]'s body, inlined into each instruction-set variant.
    #[inline(always)]
    fn try_step_body<W: Wide>(&mut self, w: W) -> Result<(), SolverError> {
        if !self.started {
            self.started = true;
            return Ok(());
        }
        let (r, n, h) = (self.r, self.n, self.dt);
        let AlphaParameters {
            alpha_m,
            alpha_f,
            beta,
            gamma,
        } = self.params;
        let t1 = (self.step + 1) as f64 * h;

        // rhs = −α_m M aₙ − α_f Nₙ (zero for the trapezoidal rule).
        if alpha_m != 0.0 || alpha_f != 0.0 {
            for j in 0..r {
                self.rhs[j] = -alpha_m * self.a[j] - alpha_f * self.n_prev[j];
            }
            for vb in &self.vehicles {
                let (o, k) = (vb.offset, vb.ndv);
                for i in 0..k {
                    self.rhs[o + i] = -alpha_m
                        * dot(&vb.mass[i * k..(i + 1) * k], &self.a[o..o + k])
                        - alpha_f * self.n_prev[o + i];
                }
            }
        } else {
            self.rhs.fill(0.0);
        }
        // Predictors d*, v* in place.
        let (cd, cv) = ((0.5 - beta) * h * h, (1.0 - gamma) * h);
        for ((d, v), a) in self.d[..n]
            .iter_mut()
            .zip(&mut self.v[..n])
            .zip(&self.a[..n])
        {
            *d += h * *v + cd * a;
            *v += cv * a;
        }
        self.update_contacts(w, t1);
        let unilateral = self.contact.any_unilateral();
        if unilateral {
            self.rhs_base.copy_from_slice(&self.rhs);
            self.d_star.copy_from_slice(&self.d);
            self.v_star.copy_from_slice(&self.v);
            self.contact.begin_step();
        }
        let limit = active_set_solve_limit(self.contacts.len());
        let mut solves = 0;
        loop {
            solves += 1;
            self.solve_from_predictor(w);
            if !unilateral {
                break;
            }
            Self::compression_of(
                &self.contacts,
                &self.deck_w,
                &self.road,
                &self.d[4 * self.rl..],
                &mut self.compression,
            );
            let Some(ci) =
                self.contact
                    .settle(&self.force, &self.compression, &self.compression_held)
            else {
                break;
            };
            if solves >= limit {
                let c = &self.contacts[ci];
                return Err(SolverError::ContactCycle {
                    step: self.step + 1,
                    time: t1,
                    vehicle: c.vehicle,
                    wheel: c.local,
                    solves,
                });
            }
            self.rhs.copy_from_slice(&self.rhs_base);
            self.d.copy_from_slice(&self.d_star);
            self.v.copy_from_slice(&self.v_star);
        }
        if unilateral {
            self.compression_held.copy_from_slice(&self.compression);
        }
        self.step += 1;
        self.fill_snapshot();
        Ok(())
    }

    /// The step's solve from the predictor held in `d`, `v` and the
    /// right-hand side so far in `rhs`, with the active contacts: leaves
    /// aₙ₊₁, dₙ₊₁, vₙ₊₁, the forces fₙ₊₁, wₙ₊₁ and Nₙ₊₁ (α_f ≠ 0) behind.
    #[inline(always)]
    fn solve_from_predictor<W: Wide>(&mut self, w: W) {
        let (rl, n, h) = (self.rl, self.n, self.dt);
        let AlphaParameters {
            alpha_f,
            beta,
            gamma,
            ..
        } = self.params;
        self.woodbury.clear();
        for (a, &ca) in self.tyres.iter().enumerate() {
            if self.contact.is_active(ca) {
                self.woodbury.push(a);
            }
        }
        // rhs −= (1−α_f) N(tₙ₊₁, d*, v*); `n_prev` is scratch here, `force`
        // and `deck_w` hold f* and w* at the predictor.
        let mut res = std::mem::take(&mut self.n_prev);
        let mut force = std::mem::take(&mut self.force);
        let mut deck_w = std::mem::take(&mut self.deck_w);
        self.residual_into(w, &self.d, &self.v, &mut res, &mut force, &mut deck_w);
        let cf = 1.0 - alpha_f;
        for (x, r) in self.rhs[..n].iter_mut().zip(&res[..n]) {
            *x -= cf * r;
        }
        self.solve_in_place(w);

        // aₙ₊₁ = rhs; correct d, v.
        let (bd, gv) = (beta * h * h, gamma * h);
        for (((a, d), v), &x) in self.a[..n]
            .iter_mut()
            .zip(&mut self.d[..n])
            .zip(&mut self.v[..n])
            .zip(&self.rhs[..n])
        {
            *a = x;
            *d += bd * x;
            *v += gv * x;
        }
        if alpha_f != 0.0 {
            // Nₙ₊₁ for the next step's weighting, with fₙ₊₁ and wₙ₊₁.
            self.residual_into(w, &self.d, &self.v, &mut res, &mut force, &mut deck_w);
        } else {
            // N is affine: fₙ₊₁ − f* = uᵀaₙ₊₁ = λ' (the solved Woodbury
            // multipliers, module docs), no second force evaluation.
            for (a, &pa) in self.woodbury.iter().enumerate() {
                force[self.tyres[pa]] += self.lambda[a];
            }
            // wₙ₊₁ = ψᵀd, four contacts at a time in one pass over the modes.
            lanes::dots_each(w, self.shapes.psi_all(), modal(&self.d, rl), &mut deck_w);
        }
        self.n_prev = res;
        self.force = force;
        self.deck_w = deck_w;
    }

    /// rhs ← A⁻¹ rhs by Woodbury (module docs): u = B⁻¹ rhs, then
    /// u − W S⁻¹ Uᵀ u.
    #[inline(always)]
    fn solve_in_place<W: Wide>(&mut self, w: W) {
        let (rl, rp) = (self.rl, 4 * self.rl);
        lanes::scale(w, &self.b_inv_modal, modal_mut(&mut self.rhs, rl));
        for vb in &self.vehicles {
            let (o, k) = (vb.offset, vb.ndv);
            let product = &mut self.vehicle_lanes[..lane_count(k)];
            lanes::matvec_columns(w, &vb.b_inv_columns, &self.rhs[o..o + k], product);
            // 0 + 1·(B_v⁻¹x)ᵢ: the bits of adding the product into a zeroed
            // block, as the general matrix-vector kernel does.
            for (out, p) in self.rhs[o..o + k].iter_mut().zip(product.as_flattened()) {
                *out = 0.0 + 1.0 * p;
            }
        }
        // The update holds the active tyres (`woodbury`, all of them unless
        // some separated), compact index a at tyre position pa; `p`,
        // `binv_ell` and `ell_binv_ell` (stride: all tyres) are per tyre.
        let m = self.woodbury.len();
        if m == 0 {
            return;
        }
        // Per tyre in the update, one pass over the modes: B_r⁻¹ψ (W's
        // modal part) and uₐ = pₐ ĝₐ's ĝₐ = (ψₐ + σₐ ∂ψₐ/∂x, −ℓₐ), σₐ = sₐ/pₐ.
        for (a, &pa) in self.woodbury.iter().enumerate() {
            let ca = self.tyres[pa];
            let p = self.p[pa];
            let sa = self.s_per_speed[pa] * self.vehicles[self.contacts[ca].vehicle].velocity;
            let sigma = if p != 0.0 { sa / p } else { 0.0 };
            let psi_a = self.shapes.psi_lanes(ca);
            let dpsi_a = self.shapes.dpsi_lanes(ca);
            let wr = &mut self.wr[a * rl..(a + 1) * rl];
            let hat = &mut self.psi_hat[a * rl..(a + 1) * rl];
            lanes::product_and_add_scaled(w, &self.b_inv_modal, (psi_a, sigma, dpsi_a), wr, hat);
        }
        // One to four tyres in the update (one vehicle) take fixed-size
        // passes; any other count the general ones, with the same operations
        // in the same order.
        lanes::by_contact_count!(m, N =>
            self.modal_update_fixed::<N, W>(w),
            _ => self.modal_update_general(w),
        );
        for (b, &pb) in self.woodbury.iter().enumerate() {
            let cb = self.tyres[pb];
            let lb = self.lambda[b];
            let o = rp + self.contacts[cb].dof_offset;
            for (k, x) in self.binv_ell[pb].iter().enumerate() {
                self.rhs[o + k] += lb * x;
            }
        }
    }

    /// The modal part of the Woodbury solve for any number m of tyres in the
    /// update: S (stride m), λ = p (ψ̂ᵀx − ℓᵀx), the LU solve and
    /// x − Σ λ_b B_r⁻¹ψ_b. S = I + UᵀB⁻¹G is nonsingular whenever A is
    /// (det A = det B · det S); a zero pivot can only come from
    /// non-physical input and leaves NaN multipliers, caught as a
    /// non-finite state by the divergence check.
    #[inline(always)]
    fn modal_update_general<W: Wide>(&mut self, w: W) {
        let (rl, rp) = (self.rl, 4 * self.rl);
        let (m, m_all) = (self.woodbury.len(), self.tyres.len());
        for (a, &pa) in self.woodbury.iter().enumerate() {
            let ca = self.tyres[pa];
            let p = self.p[pa];
            let hat = &self.psi_hat[a * rl..(a + 1) * rl];
            for (b, &pb) in self.woodbury.iter().enumerate() {
                let wr = &self.wr[b * rl..(b + 1) * rl];
                let v = p * (lanes::dot(w, hat, wr) + self.ell_binv_ell[pa * m_all + pb]);
                self.s[a * m + b] = v + if a == b { 1.0 } else { 0.0 };
            }
            let lu = self.contacts[ca].spring_end(&self.rhs[rp..]);
            self.lambda[a] = p * (lanes::dot(w, hat, modal(&self.rhs, rl)) - lu);
        }
        let mut s = Strided {
            entries: &mut self.s[..m * m],
            size: m,
        };
        if lu_in_place(&mut s, &mut self.pivots) {
            lu_solve(&s, &self.pivots, &mut self.lambda);
        } else {
            self.lambda[..m].fill(f64::NAN);
        }
        // x − λ w, as x + (−λ) w: the same bits.
        let x = modal_mut(&mut self.rhs, rl);
        for b in 0..m {
            lanes::axpy(w, -self.lambda[b], &self.wr[b * rl..(b + 1) * rl], x);
        }
    }

    /// [`Self::modal_update_general`] for exactly N tyres: the N² dots
    /// ψ̂ₐᵀ(B_r⁻¹ψ_b) and the N dots ψ̂ₐᵀx in one pass over the modes each
    /// ([`lanes::gram_full`], [`lanes::dots_with`]), the LU on N×N arrays
    /// ([`lu_solve_fixed`]) and the correction in one pass
    /// ([`lanes::subtract_combination`]): each sum and product as the
    /// general code's.
    #[inline(always)]
    fn modal_update_fixed<const N: usize, W: Wide>(&mut self, w: W) {
        let (rl, rp, m_all) = (self.rl, 4 * self.rl, self.tyres.len());
        let Some(positions) = self.woodbury.get(..N) else {
            return;
        };
        let (mut hat, mut wr): ([&[Lane]; N], [&[Lane]; N]) = ([&[]; N], [&[]; N]);
        for b in 0..N {
            hat[b] = &self.psi_hat[b * rl..(b + 1) * rl];
            wr[b] = &self.wr[b * rl..(b + 1) * rl];
        }
        let gram = lanes::gram_full(w, hat, wr);
        let modal_dots = lanes::dots_with(w, hat, modal(&self.rhs, rl));
        for (a, &pa) in positions.iter().enumerate() {
            let p = self.p[pa];
            for (b, &pb) in positions.iter().enumerate() {
                let v = p * (gram[a][b] + self.ell_binv_ell[pa * m_all + pb]);
                self.s[a * N + b] = v + if a == b { 1.0 } else { 0.0 };
            }
            let lu = self.contacts[self.tyres[pa]].spring_end(&self.rhs[rp..]);
            self.lambda[a] = p * (modal_dots[a] - lu);
        }
        if !lu_solve_fixed::<N>(&self.s, &mut self.lambda) {
            self.lambda[..N].fill(f64::NAN);
        }
        let x = modal_mut(&mut self.rhs, rl);
        lanes::subtract_combination::<W, N>(w, &self.lambda, &self.wr, x);
    }

    /// Complete state at the current step.
    #[inline(always)]
    fn fill_snapshot(&mut self) {
        let (r, rp) = (self.r, 4 * self.rl);
        let snap = &mut self.snapshot;
        snap.time = self.step as f64 * self.dt;
        snap.step = self.step;
        snap.q.copy_from_slice(&self.d[..r]);
        snap.q_dot.copy_from_slice(&self.v[..r]);
        snap.q_ddot.copy_from_slice(&self.a[..r]);
        snap.z.copy_from_slice(&self.d[rp..]);
        snap.z_dot.copy_from_slice(&self.v[rp..]);
        snap.z_ddot.copy_from_slice(&self.a[rp..]);
        snap.contact_force.copy_from_slice(&self.force);
        snap.deck_displacement.copy_from_slice(&self.deck_w);
        if self.contact.any_unilateral() {
            self.contact.fill_snapshot(snap, &self.compression_held);
        } else {
            crate::solver::contact::bilateral_gaps_into(&self.contacts, snap);
        }
    }

    /// The complete state at the time of the last [`Self::step`].
    pub fn snapshot(&self) -> &Snapshot {
        &self.snapshot
    }
}

/// Lanes of the residual's on-stack vehicle products: vehicles of up to 32
/// dofs take them; larger ones the row-wise dots (the same sums).
const RESIDUAL_LANES: usize = 8;

/// The modal lanes of a level (its first `4 * rl` entries).
#[inline(always)]
fn modal(x: &[f64], rl: usize) -> &[Lane] {
    x[..4 * rl].as_chunks::<4>().0
}

/// [`modal`] for writing.
#[inline(always)]
fn modal_mut(x: &mut [f64], rl: usize) -> &mut [Lane] {
    x[..4 * rl].as_chunks_mut::<4>().0
}

/// LU with partial pivoting in place (unit lower L below the diagonal, U on
/// and above it); false on a zero or non-finite pivot.
#[inline(always)]
fn lu_in_place<S: Square>(s: &mut S, pivots: &mut [usize]) -> bool {
    let m = s.size();
    for k in 0..m {
        let mut p = k;
        let mut best = s.at(k, k).abs();
        for i in k + 1..m {
            let v = s.at(i, k).abs();
            if v > best {
                best = v;
                p = i;
            }
        }
        if !(best > 0.0 && best.is_finite()) {
            return false;
        }
        pivots[k] = p;
        if p != k {
            s.swap_rows(k, p);
        }
        let inv = 1.0 / s.at(k, k);
        for i in k + 1..m {
            let l = s.at(i, k) * inv;
            s.put(i, k, l);
            for j in k + 1..m {
                s.put(i, j, s.at(i, j) - l * s.at(k, j));
            }
        }
    }
    true
}

/// Solves (LU) x = b in place after [`lu_in_place`].
#[inline(always)]
fn lu_solve<S: Square>(s: &S, pivots: &[usize], b: &mut [f64]) {
    let m = s.size();
    for k in 0..m {
        b.swap(k, pivots[k]);
    }
    for i in 0..m {
        let mut v = b[i];
        for j in 0..i {
            v -= s.at(i, j) * b[j];
        }
        b[i] = v;
    }
    for i in (0..m).rev() {
        let mut v = b[i];
        for j in i + 1..m {
            v -= s.at(i, j) * b[j];
        }
        b[i] = v / s.at(i, i);
    }
}

/// b ← S⁻¹ b for S of exactly N×N (row-major): [`lu_in_place`] and
/// [`lu_solve`] on an N×N array, whose known size lets the loops unroll
/// (one vehicle's one to four tyres). False on a zero or non-finite pivot.
#[inline(always)]
fn lu_solve_fixed<const N: usize>(s: &[f64], b: &mut [f64]) -> bool {
    let (Some(mut a), Some(b)) = (fixed_square::<N>(s), b.get_mut(..N)) else {
        return false;
    };
    let mut pivots = [0; N];
    if !lu_in_place(&mut a, &mut pivots) {
        return false;
    }
    lu_solve(&a, &pivots, b);
    true
}

#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use super::ImplicitStepper;
    use crate::solver::lanes::{Avx2, Portable};
    use crate::solver::simd::{has_avx2, testing};

    /// The AVX2 copy of the step gives the scalar copy's bits on every step
    /// of whole crossings, trapezoidal and generalized-α.
    #[test]
    fn avx2_step_reproduces_the_scalar_bits() {
        if !has_avx2() {
            eprintln!("no AVX2 on this CPU: nothing to compare");
            return;
        }
        for (config, overrides) in testing::CASES {
            let sc = testing::scenario(config, overrides);
            let p = &sc.model.problem;
            for rho_inf in [1.0, 0.8] {
                let mut scalar = ImplicitStepper::new(p, sc.dt, rho_inf).expect("stepper");
                let mut wide = ImplicitStepper::new(p, sc.dt, rho_inf).expect("stepper");
                let avx2 = Avx2::detect().expect("AVX2 (checked above)");
                for _ in 0..=sc.steps {
                    scalar.try_step_body(Portable).expect("step");
                    // SAFETY: the CPU supports AVX2 (checked above).
                    unsafe { wide.try_step_avx2(avx2) }.expect("step");
                    testing::assert_same_bits(scalar.snapshot(), wide.snapshot(), config);
                }
            }
        }
    }
}

#[cfg(test)]
mod small_solve_tests {
    use super::{lu_in_place, lu_solve, lu_solve_fixed};
    use crate::solver::dense::Strided;

    /// The fixed-size LU gives the general one's bits, pivoting included,
    /// and refuses a singular matrix.
    #[test]
    fn the_fixed_size_lu_gives_the_bits_of_the_general_one() {
        for seed in [0.1, 1.7, 4.2, 9.9] {
            for n in 1..=4 {
                // Small diagonal, so the pivot search swaps rows.
                let s: Vec<f64> = (0..n * n)
                    .map(|k| {
                        ((k as f64 + seed) * 0.731).sin()
                            + if k % (n + 1) == 0 { 1e-3 } else { 0.0 }
                    })
                    .collect();
                let b: Vec<f64> = (0..n).map(|k| (k as f64 - seed).cos() * 1e3).collect();
                let (mut lu, mut pivots, mut general) = (s.clone(), vec![0; n], b.clone());
                let mut lu = Strided {
                    entries: &mut lu,
                    size: n,
                };
                assert!(lu_in_place(&mut lu, &mut pivots));
                lu_solve(&lu, &pivots, &mut general);
                let mut fixed = b.clone();
                let ok = match n {
                    1 => lu_solve_fixed::<1>(&s, &mut fixed),
                    2 => lu_solve_fixed::<2>(&s, &mut fixed),
                    3 => lu_solve_fixed::<3>(&s, &mut fixed),
                    _ => lu_solve_fixed::<4>(&s, &mut fixed),
                };
                assert!(ok);
                let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
                assert_eq!(bits(&fixed), bits(&general), "n = {n}, seed {seed}");
            }
        }
        let mut rhs = [1.0, 1.0];
        assert!(!lu_solve_fixed::<2>(&[1.0, 2.0, 2.0, 4.0], &mut rhs));
    }
}
