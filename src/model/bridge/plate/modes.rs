//! The lowest modes of the plate, `K_b φ = ω² M_b φ`, by a dense reduction
//! on the Cholesky factor of the *stiffness* (the dense analogue of
//! shift-invert at σ = 0): `K = L Lᵀ`, `A = L⁻¹ M L⁻ᵀ`, `A v = μ v` with
//! μ = 1/ω², and `φ = L⁻ᵀ v / √μ` (then `φᵀ M φ = vᵀ A v / μ = 1`).
//!
//! This is what [`ModalBasis::compute`] does for every model since the plate
//! showed why reducing on `M = L Lᵀ` fails: the BFS
//! consistent mass is badly conditioned (the twist dof w_xy carries almost no
//! mass), and that reduction's rounding, of order ε‖L⁻¹KL⁻ᵀ‖, reaches the
//! lowest eigenvalues — 1.3·10⁻⁴ relative on ω₁ of the 20 × 8 Example 2 mesh,
//! against a discretisation error of 10⁻⁷, and not monotone under nested
//! refinement. Here the wanted modes are the *largest* eigenvalues of A, so
//! their rounding is relative to themselves.

use faer::Mat;

use super::{PlateError, PlateModel};
use crate::model::modal::ModalBasis;

impl PlateModel {
    /// The lowest `r` mass-normalised modes (module docs). Dense O(N³):
    /// fine up to a few thousand dofs.
    pub fn modes(&self, r: usize) -> Result<ModalBasis, PlateError> {
        let (k, m) = self.stiffness_and_mass();
        lowest_modes(&k, &m, r)
    }
}

/// The lowest `r` modes of `K φ = ω² M φ` for symmetric positive definite
/// K and M, by [`ModalBasis::compute`] (module docs).
pub fn lowest_modes(k: &Mat<f64>, m: &Mat<f64>, r: usize) -> Result<ModalBasis, PlateError> {
    Ok(ModalBasis::compute(k, m, r)?)
}
