//! The bridge's finite-element matrices on the free dofs, kept besides the
//! modal basis for the `uncoupled-full` method: K_b, M_b (sparse) and how
//! its damping C_b is formed. No solving here (`solver::uncoupled::full`).

use faer::sparse::{SparseColMat, Triplet};
use faer::Mat;
use thiserror::Error;

/// FE matrices that cannot be stored.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Error)]
pub enum FeMatricesError {
    /// An index out of range or too many entries for a sparse matrix.
    #[error("the FE matrices could not be stored as sparse matrices")]
    Sparse,
}

/// The bridge damping of the full model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum FullDamping {
    /// Undamped.
    None,
    /// Rayleigh C_b = a0 M_b + a1 K_b (a0 [1/s], a1 \[s\]).
    Rayleigh {
        /// Mass-proportional coefficient a0 [1/s].
        a0: f64,
        /// Stiffness-proportional coefficient a1 \[s\].
        a1: f64,
    },
    /// The modal damping matrix of the kept modes, (M_b Φ) diag(2ξω) (M_b Φ)ᵀ
    /// with the problem's `two_xi_omega`; modes above r undamped.
    KeptModes,
}

/// The bridge's finite-element matrices on the free dofs: sparse, both
/// triangles stored.
#[derive(Clone, Debug)]
pub struct FullModel {
    /// Stiffness K_b [N/m, N, N m].
    pub stiffness: SparseColMat<usize, f64>,
    /// Consistent mass M_b [kg, kg m, kg m²].
    pub mass: SparseColMat<usize, f64>,
    /// How C_b is formed.
    pub damping: FullDamping,
}

fn to_sparse(a: &Mat<f64>) -> Result<SparseColMat<usize, f64>, FeMatricesError> {
    let mut triplets = Vec::new();
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            let v = a[(i, j)];
            if v != 0.0 {
                triplets.push(Triplet::new(i, j, v));
            }
        }
    }
    SparseColMat::try_new_from_triplets(a.nrows(), a.ncols(), &triplets)
        .map_err(|_| FeMatricesError::Sparse)
}

impl FullModel {
    /// From dense K_b, M_b (exact zeros dropped).
    pub fn from_dense(
        k: &Mat<f64>,
        m: &Mat<f64>,
        damping: FullDamping,
    ) -> Result<Self, FeMatricesError> {
        Ok(Self {
            stiffness: to_sparse(k)?,
            mass: to_sparse(m)?,
            damping,
        })
    }

    /// From (row, col, value) triplets of K_b and M_b on `n` free dofs,
    /// duplicates summed (both triangles given).
    pub fn from_triplets(
        n: usize,
        k: &[(usize, usize, f64)],
        m: &[(usize, usize, f64)],
        damping: FullDamping,
    ) -> Result<Self, FeMatricesError> {
        let sparse = |t: &[(usize, usize, f64)]| {
            let t: Vec<Triplet<usize, usize, f64>> =
                t.iter().map(|&(i, j, v)| Triplet::new(i, j, v)).collect();
            SparseColMat::try_new_from_triplets(n, n, &t).map_err(|_| FeMatricesError::Sparse)
        };
        Ok(Self {
            stiffness: sparse(k)?,
            mass: sparse(m)?,
            damping,
        })
    }

    /// Number of free dofs N.
    pub fn dof_count(&self) -> usize {
        self.stiffness.nrows()
    }
}
