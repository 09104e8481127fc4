//! The lowest modes of the plate, `K_b φ = ω² M_b φ`, by a dense reduction
//! on the Cholesky factor of the *stiffness* (the dense analogue of
//! shift-invert at σ = 0): `K = L Lᵀ`, `A = L⁻¹ M L⁻ᵀ`, `A v = μ v` with
//! μ = 1/ω², and `φ = L⁻ᵀ v / √μ` (then `φᵀ M φ = vᵀ A v / μ = 1`).
//!
//! Why not [`ModalBasis::compute`], which reduces on `M = L Lᵀ`: the BFS
//! consistent mass is badly conditioned (the twist dof w_xy carries almost no
//! mass), and that reduction's rounding, of order ε‖L⁻¹KL⁻ᵀ‖, reaches the
//! lowest eigenvalues — 1.3·10⁻⁴ relative on ω₁ of the 20 × 8 Example 2 mesh,
//! against a discretisation error of 10⁻⁷, and not monotone under nested
//! refinement. Here the wanted modes are the *largest* eigenvalues of A, so
//! their rounding is relative to themselves.

use faer::linalg::solvers::{LltError, SelfAdjointEigen};
use faer::linalg::triangular_solve::{
    solve_lower_triangular_in_place, solve_upper_triangular_in_place,
};
use faer::{Mat, Par, Side};

use super::{PlateError, PlateModel};
use crate::model::modal::{ModalBasis, ModalError};

impl PlateModel {
    /// The lowest `r` mass-normalised modes (module docs). Dense O(N³):
    /// fine up to a few thousand dofs.
    pub fn modes(&self, r: usize) -> Result<ModalBasis, PlateError> {
        let (k, m) = self.stiffness_and_mass();
        lowest_modes(&k, &m, r)
    }
}

/// The lowest `r` modes of `K φ = ω² M φ` for symmetric positive definite
/// K and M (module docs).
pub fn lowest_modes(k: &Mat<f64>, m: &Mat<f64>, r: usize) -> Result<ModalBasis, PlateError> {
    let n = k.nrows();
    if r == 0 {
        return Err(ModalError::NoModes.into());
    }
    if r > n {
        return Err(ModalError::TooManyModes {
            requested: r,
            available: n,
        }
        .into());
    }
    let llt = k
        .llt(Side::Lower)
        .map_err(
            |LltError::NonPositivePivot { index }| PlateError::NotPositiveDefinite { pivot: index },
        )?;
    let l = llt.L();
    // X = L⁻¹ M; A = L⁻¹ Xᵀ = L⁻¹ M L⁻ᵀ (M symmetric).
    let mut x = m.clone();
    solve_lower_triangular_in_place(l, x.as_mut(), Par::Seq);
    let mut a = x.transpose().to_owned();
    solve_lower_triangular_in_place(l, a.as_mut(), Par::Seq);
    for j in 0..n {
        for i in (j + 1)..n {
            let s = 0.5 * (a[(i, j)] + a[(j, i)]);
            a[(i, j)] = s;
            a[(j, i)] = s;
        }
    }
    let evd = SelfAdjointEigen::new(a.as_ref(), Side::Lower)
        .map_err(|_| PlateError::from(ModalError::NoConvergence))?;
    let mu = evd.S().column_vector();
    let u = evd.U();
    // Ascending μ: the lowest frequencies are the last columns.
    let mut omega = Vec::with_capacity(r);
    let mut phi = Mat::<f64>::zeros(n, r);
    for j in 0..r {
        let col = n - 1 - j;
        let mu_j = mu[col];
        if !(mu_j.is_finite() && mu_j > 0.0) {
            return Err(ModalError::MassNotPositiveDefinite { pivot: col }.into());
        }
        omega.push(1.0 / mu_j.sqrt());
        let scale = 1.0 / mu_j.sqrt();
        for i in 0..n {
            phi[(i, j)] = u[(i, col)] * scale;
        }
    }
    solve_upper_triangular_in_place(l.transpose(), phi.as_mut(), Par::Seq);
    Ok(ModalBasis::from_mass_normalised(omega, phi.as_ref())?)
}
