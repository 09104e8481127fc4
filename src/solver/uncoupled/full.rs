//! The bridge subsystem on the full finite-element model (`uncoupled-full`):
//! M_b Ü + C_b U̇ + K_b U = −Σ_i N_i F_i on all N free dofs, advanced by
//! Newmark's average acceleration. The effective stiffness
//! K_eff = K_b + 4/Δt² M_b + 2/Δt C_b is constant and factorised once with
//! faer's sparse Cholesky (AMD ordering, simplicial or supernodal as faer
//! chooses); every iteration is then one pair of sparse triangular solves.
//! The beam's matrices are banded (2 dofs per node, half-bandwidth 3), so
//! the factor has about 4N non-zeros and a solve costs O(N), against O(N²)
//! for a dense factor: sparse is the right tool already at N ≈ 40.
//!
//! Damping C_b (docs/formulation.md, "Bridge"):
//! - Rayleigh pairs in the config: C_b = a0 M_b + a1 K_b, whose modal damping
//!   a0 + a1 ω_j² is exactly what the modal methods use on the kept modes.
//! - One uniform ratio ξ: no Rayleigh pair reproduces ξ on every mode, so we
//!   use the modal damping matrix of the r kept modes,
//!   C_b = (M_b Φ) diag(2ξω_j) (M_b Φ)ᵀ, which gives each kept mode exactly
//!   the coupled method's 2ξω_j and leaves the modes above r undamped. It is
//!   dense but of rank r, so K_eff = A + B E Bᵀ (A = K_b + a0 M_b, B = M_b Φ,
//!   E = a1 diag(2ξω)) is solved by the Woodbury identity on the sparse
//!   factor of A and one r×r Cholesky, both computed once.
//!
//! The modal channels record the M-orthogonal projection y = Φᵀ M_b U (and
//! likewise ẏ, ÿ), so the midspan channel is the projection of the FE state on
//! the r kept modes; the per-contact deck displacement is N_iᵀ U itself.

// Index loops mirror the equations and walk several arrays in step.
#![allow(clippy::needless_range_loop)]

use super::newmark::NewmarkConstants;
use super::BridgeSubsystem;
use crate::model::bridge::fe_matrices::{FullDamping, FullModel};
use crate::model::bridge::ShapeSample;
use crate::solver::dense::{cholesky_in_place, cholesky_solve};
use crate::solver::problem::Problem;
use crate::solver::SolverError;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, LltRef, SymbolicCholesky, SymmetricOrdering,
};
use faer::sparse::{SparseColMat, SparseColMatRef, Triplet};
use faer::{Conj, MatMut, Par, Side};

const METHOD: &str = "uncoupled-full";

/// y += s · A x for a sparse A (all stored entries).
fn spmv_add(a: SparseColMatRef<'_, usize, f64>, x: &[f64], y: &mut [f64], s: f64) {
    let sym = a.symbolic();
    let (col_ptr, row_idx, val) = (sym.col_ptr(), sym.row_idx(), a.val());
    for j in 0..a.ncols() {
        let xj = s * x[j];
        if xj == 0.0 {
            continue;
        }
        for p in col_ptr[j]..col_ptr[j + 1] {
            y[row_idx[p]] += val[p] * xj;
        }
    }
}

/// Maps any factorisation failure to [`SolverError::Singular`].
fn singular<E>(what: &'static str) -> impl Fn(E) -> SolverError {
    move |_| SolverError::Singular { what }
}

/// A sparse Cholesky factor with its own solve workspace, so solving allocates nothing.
struct SparseLlt {
    symbolic: SymbolicCholesky<usize>,
    values: Vec<f64>,
    stack: MemBuffer,
}

impl SparseLlt {
    fn new(a: SparseColMatRef<'_, usize, f64>, what: &'static str) -> Result<Self, SolverError> {
        let symbolic = factorize_symbolic_cholesky(
            a.symbolic(),
            Side::Lower,
            SymmetricOrdering::Amd,
            Default::default(),
        )
        .map_err(singular(what))?;
        let mut values = vec![0.0; symbolic.len_val()];
        let mut work = MemBuffer::try_new(
            symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()),
        )
        .map_err(singular(what))?;
        symbolic
            .factorize_numeric_llt(
                &mut values,
                a,
                Side::Lower,
                LltRegularization::default(),
                Par::Seq,
                MemStack::new(&mut work),
                Default::default(),
            )
            .map_err(singular(what))?;
        let stack = MemBuffer::try_new(symbolic.solve_in_place_scratch::<f64>(1, Par::Seq))
            .map_err(singular(what))?;
        Ok(Self {
            symbolic,
            values,
            stack,
        })
    }

    /// x ← A⁻¹ x. Allocates nothing.
    fn solve_in_place(&mut self, x: &mut [f64]) {
        let n = x.len();
        let rhs = MatMut::from_column_major_slice_mut(x, n, 1);
        LltRef::new(&self.symbolic, &self.values).solve_in_place_with_conj(
            Conj::No,
            rhs,
            Par::Seq,
            MemStack::new(&mut self.stack),
        );
    }
}

/// The rank-r damping of [`FullDamping::KeptModes`] in the Woodbury form.
struct LowRankDamping {
    /// Damped kept modes (2ξω > 0) and their 2ξω [1/s].
    modes: Vec<usize>,
    coef: Vec<f64>,
    /// W = A⁻¹ B_d, mode-major m × N (B_d: the damped columns of B = M Φ).
    w: Vec<f64>,
    /// Cholesky factor of S = E⁻¹ + B_dᵀ W, m×m.
    s_factor: Vec<f64>,
}

/// aᵀb with four independent partial sums, so that the compiler can
/// vectorise it (a plain `sum` is sequential in floating point).
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len());
    let (a4, b4) = (a[..n].chunks_exact(4), b[..n].chunks_exact(4));
    let (ra, rb) = (a4.remainder(), b4.remainder());
    let mut acc = [0.0; 4];
    for (x, y) in a4.zip(b4) {
        for l in 0..4 {
            acc[l] += x[l] * y[l];
        }
    }
    let tail: f64 = ra.iter().zip(rb).map(|(x, y)| x * y).sum();
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

/// y += s x.
fn axpy(s: f64, x: &[f64], y: &mut [f64]) {
    for (yi, xi) in y.iter_mut().zip(x) {
        *yi += s * xi;
    }
}

impl LowRankDamping {
    /// out += B_d diag(2ξω) B_dᵀ v (`bt` = (M Φ)ᵀ mode-major r × N; scratch ≥ m).
    fn add_product(&self, bt: &[f64], v: &[f64], out: &mut [f64], scratch: &mut [f64]) {
        let n = v.len();
        for (a, &j) in self.modes.iter().enumerate() {
            scratch[a] = self.coef[a] * dot(&bt[j * n..(j + 1) * n], v);
        }
        for (a, &j) in self.modes.iter().enumerate() {
            axpy(scratch[a], &bt[j * n..(j + 1) * n], out);
        }
    }

    /// x ← x − W S⁻¹ B_dᵀ x: the Woodbury correction after x = A⁻¹ rhs.
    fn correct(&self, bt: &[f64], x: &mut [f64], scratch: &mut [f64]) {
        let (n, m) = (x.len(), self.modes.len());
        for (a, &j) in self.modes.iter().enumerate() {
            scratch[a] = dot(&bt[j * n..(j + 1) * n], x);
        }
        cholesky_solve(&self.s_factor, &mut scratch[..m], m);
        for a in 0..m {
            axpy(-scratch[a], &self.w[a * n..(a + 1) * n], x);
        }
    }
}

/// Full-model bridge: U, U̇, Ü on N free dofs.
pub struct FullBridge<'a> {
    fe: &'a FullModel,
    nc: NewmarkConstants,
    n: usize,
    r: usize,
    /// Bᵀ = (M_b Φ)ᵀ, mode-major r × N: the projection y = Bᵀ U.
    bt: Vec<f64>,
    factor: SparseLlt,
    low_rank: Option<LowRankDamping>,
    /// Scratch for the low-rank terms (length r).
    scratch: Vec<f64>,
    /// Rayleigh a0, a1 (zero otherwise).
    c_mass: f64,
    c_stiff: f64,
    u: Vec<f64>,
    u_dot: Vec<f64>,
    u_ddot: Vec<f64>,
    /// Trial U at tₙ₊₁.
    u1: Vec<f64>,
    history: Vec<f64>,
    tmp_m: Vec<f64>,
    tmp_k: Vec<f64>,
    shapes: Vec<ShapeSample>,
}

impl<'a> FullBridge<'a> {
    pub(crate) fn new(problem: &'a Problem, nc: NewmarkConstants) -> Result<Self, SolverError> {
        let fe = problem.fe.as_ref().ok_or(SolverError::Unsupported {
            method: METHOD,
            reason: "this deck model provides no finite-element matrices",
        })?;
        let n = fe.dof_count();
        let modal = &problem.modal;
        let r = modal.mode_count();
        if modal.dof_count() != n || fe.mass.nrows() != n {
            return Err(SolverError::Unsupported {
                method: METHOD,
                reason: "the FE matrices and the modal basis have different sizes",
            });
        }
        // Bᵀ = (M Φ)ᵀ, mode by mode (M symmetric).
        let mut bt = vec![0.0; r * n];
        let mut phi_col = vec![0.0; n];
        for j in 0..r {
            for k in 0..n {
                phi_col[k] = modal.phi_row(k)[j];
            }
            spmv_add(fe.mass.as_ref(), &phi_col, &mut bt[j * n..(j + 1) * n], 1.0);
        }
        let (c_mass, c_stiff) = match fe.damping {
            FullDamping::Rayleigh { a0, a1 } => (a0, a1),
            FullDamping::None | FullDamping::KeptModes => (0.0, 0.0),
        };
        // A = (1 + a1 c_k) K + (a0 + a1 c_m) M.
        let mut triplets = Vec::new();
        for (mat, scale) in [
            (&fe.stiffness, 1.0 + nc.a1 * c_stiff),
            (&fe.mass, nc.a0 + nc.a1 * c_mass),
        ] {
            let sym = mat.symbolic();
            for j in 0..n {
                for p in sym.col_ptr()[j]..sym.col_ptr()[j + 1] {
                    triplets.push(Triplet::new(sym.row_idx()[p], j, scale * mat.val()[p]));
                }
            }
        }
        let a = SparseColMat::try_new_from_triplets(n, n, &triplets).map_err(|_| {
            SolverError::Unsupported {
                method: METHOD,
                reason: "the effective stiffness could not be assembled",
            }
        })?;
        let mut factor = SparseLlt::new(
            a.as_ref(),
            "effective stiffness K + 4M/Δt² + 2C/Δt (not positive definite)",
        )?;
        let low_rank = match fe.damping {
            FullDamping::KeptModes => {
                low_rank_damping(&mut factor, &bt, n, &problem.two_xi_omega, nc)?
            }
            _ => None,
        };
        Ok(Self {
            fe,
            nc,
            n,
            r,
            bt,
            factor,
            low_rank,
            scratch: vec![0.0; r],
            c_mass,
            c_stiff,
            u: vec![0.0; n],
            u_dot: vec![0.0; n],
            u_ddot: vec![0.0; n],
            u1: vec![0.0; n],
            history: vec![0.0; n],
            tmp_m: vec![0.0; n],
            tmp_k: vec![0.0; n],
            shapes: vec![ShapeSample::EMPTY; problem.contact_count()],
        })
    }

    /// x ← K_eff⁻¹ x (with the Woodbury correction for low-rank damping).
    fn solve_in_place(&mut self, x: &mut [f64]) {
        self.factor.solve_in_place(x);
        if let Some(lr) = &self.low_rank {
            lr.correct(&self.bt, x, &mut self.scratch);
        }
    }
}

/// W = A⁻¹ B_d and the factor of S = E⁻¹ + B_dᵀ W, E = a1 diag(2ξω), over
/// the kept modes with 2ξω > 0.
fn low_rank_damping(
    factor: &mut SparseLlt,
    bt: &[f64],
    n: usize,
    two_xi_omega: &[f64],
    nc: NewmarkConstants,
) -> Result<Option<LowRankDamping>, SolverError> {
    let modes: Vec<usize> = (0..two_xi_omega.len())
        .filter(|&j| two_xi_omega[j] > 0.0)
        .collect();
    let m = modes.len();
    if m == 0 {
        return Ok(None);
    }
    let coef: Vec<f64> = modes.iter().map(|&j| two_xi_omega[j]).collect();
    let mut w = vec![0.0; m * n];
    for (a, &j) in modes.iter().enumerate() {
        let col = &mut w[a * n..(a + 1) * n];
        col.copy_from_slice(&bt[j * n..(j + 1) * n]);
        factor.solve_in_place(col);
    }
    let mut s = vec![0.0; m * m];
    for (a, &ja) in modes.iter().enumerate() {
        for c in 0..m {
            s[a * m + c] = dot(&bt[ja * n..(ja + 1) * n], &w[c * n..(c + 1) * n]);
        }
        s[a * m + a] += 1.0 / (nc.a1 * coef[a]);
    }
    if !cholesky_in_place(&mut s, m) {
        return Err(SolverError::Singular {
            what: "Woodbury capacitance matrix of the modal damping",
        });
    }
    Ok(Some(LowRankDamping {
        modes,
        coef,
        w,
        s_factor: s,
    }))
}

impl BridgeSubsystem for FullBridge<'_> {
    fn unknowns(&self) -> usize {
        self.n
    }

    fn set_contacts(&mut self, shapes: &[ShapeSample]) {
        self.shapes.copy_from_slice(shapes);
    }

    fn initialise(&mut self, forces: &[f64]) {
        self.u.fill(0.0);
        self.u_dot.fill(0.0);
        self.u1.fill(0.0);
        // M Ü₀ = −Σ N_i F_i (U₀ = U̇₀ = 0). M is factorised only here, at
        // construction, and only when a contact starts on the deck.
        let mut load = vec![0.0; self.n];
        for (s, f) in self.shapes.iter().zip(forces) {
            for k in 0..s.len {
                load[s.dof[k]] -= s.n[k] * f;
            }
        }
        if load.iter().all(|v| *v == 0.0) {
            self.u_ddot.fill(0.0);
            return;
        }
        match SparseLlt::new(self.fe.mass.as_ref(), "mass matrix") {
            Ok(mut m) => {
                m.solve_in_place(&mut load);
                self.u_ddot.copy_from_slice(&load);
            }
            // M_b was factorised when the modes were computed, so this cannot
            // fail for a model that got here; a NaN would surface as divergence.
            Err(_) => self.u_ddot.fill(f64::NAN),
        }
    }

    fn prepare(&mut self) {
        let nc = self.nc;
        // history = M (a0 U + a2 U̇ + Ü) + C (a1 U + U̇), C = c_m M + c_k K (+ low rank).
        for k in 0..self.n {
            let damp = nc.a1 * self.u[k] + self.u_dot[k];
            self.tmp_m[k] =
                nc.a0 * self.u[k] + nc.a2 * self.u_dot[k] + self.u_ddot[k] + self.c_mass * damp;
            self.tmp_k[k] = damp;
        }
        self.history.fill(0.0);
        spmv_add(self.fe.mass.as_ref(), &self.tmp_m, &mut self.history, 1.0);
        if self.c_stiff != 0.0 {
            spmv_add(
                self.fe.stiffness.as_ref(),
                &self.tmp_k,
                &mut self.history,
                self.c_stiff,
            );
        }
        if let Some(lr) = &self.low_rank {
            lr.add_product(&self.bt, &self.tmp_k, &mut self.history, &mut self.scratch);
        }
    }

    fn trial(&mut self, forces: &[f64], velocity: &[f64], w: &mut [f64], w_dot: &mut [f64]) {
        let mut x = std::mem::take(&mut self.u1);
        x.copy_from_slice(&self.history);
        for (s, f) in self.shapes.iter().zip(forces) {
            for k in 0..s.len {
                x[s.dof[k]] -= s.n[k] * f;
            }
        }
        self.solve_in_place(&mut x);
        for (i, s) in self.shapes.iter().enumerate() {
            let (mut wi, mut vi, mut slope) = (0.0, 0.0, 0.0);
            for k in 0..s.len {
                let d = s.dof[k];
                let ud = self
                    .nc
                    .rates(x[d], self.u[d], self.u_dot[d], self.u_ddot[d])
                    .0;
                wi += s.n[k] * x[d];
                vi += s.n[k] * ud;
                slope += s.dn_dx[k] * x[d];
            }
            w[i] = wi;
            w_dot[i] = vi + velocity[i] * slope;
        }
        self.u1 = x;
    }

    fn accept(&mut self) {
        for k in 0..self.n {
            let (v, a) = self
                .nc
                .rates(self.u1[k], self.u[k], self.u_dot[k], self.u_ddot[k]);
            self.u[k] = self.u1[k];
            self.u_dot[k] = v;
            self.u_ddot[k] = a;
        }
    }

    fn modal_state_into(&self, q: &mut [f64], q_dot: &mut [f64], q_ddot: &mut [f64]) {
        let n = self.n;
        for j in 0..self.r {
            let row = &self.bt[j * n..(j + 1) * n];
            q[j] = dot(row, &self.u);
            q_dot[j] = dot(row, &self.u_dot);
            q_ddot[j] = dot(row, &self.u_ddot);
        }
    }

    fn state_mut(&mut self, level: usize) -> &mut [f64] {
        match level {
            0 => &mut self.u,
            1 => &mut self.u_dot,
            _ => &mut self.u_ddot,
        }
    }
}
