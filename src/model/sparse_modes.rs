//! The lowest r modes of a large sparse model, K φ = ω² M φ, by shift-invert
//! Lanczos in the M-inner product with full reorthogonalisation, on faer's
//! sparse Cholesky of K − σM (factorised once). The dense solver in
//! [`super::modal`] is right up to a few thousand dofs; this one scales with
//! the factor's fill, not with N².
//!
//! Operator: Op = (K − σM)⁻¹ M, self-adjoint in ⟨x, y⟩_M; its largest
//! eigenvalues θ = 1/(ω² − σ) belong to the lowest ω². The Krylov space grows
//! until the r lowest Ritz pairs have residual |β_m s_mi| ≤ tol·θ_i.

use super::modal::{ModalBasis, ModalError};
use faer::linalg::solvers::SolveCore;
use faer::sparse::{SparseColMat, Triplet};
use faer::{Conj, MatMut, Side};
use rand_chacha::rand_core::{Rng, SeedableRng};

/// A symmetric sparse matrix given by its lower and upper entries (both).
pub type SparseSym = SparseColMat<usize, f64>;

/// Builds a sparse matrix from (row, col, value) triplets; duplicates are summed.
pub fn sparse_from_triplets(
    n: usize,
    entries: &[(usize, usize, f64)],
) -> Result<SparseSym, ModalError> {
    let triplets: Vec<Triplet<usize, usize, f64>> = entries
        .iter()
        .map(|&(i, j, v)| Triplet::new(i, j, v))
        .collect();
    SparseColMat::try_new_from_triplets(n, n, &triplets).map_err(|_| ModalError::Shape {
        k_rows: n,
        k_cols: n,
        m_rows: n,
        m_cols: n,
    })
}

/// y = A x for a compressed sparse column matrix.
fn sparse_mul_into(a: &SparseSym, x: &[f64], y: &mut [f64]) {
    y.fill(0.0);
    let sym = a.symbolic();
    let (col_ptr, row_idx, val) = (sym.col_ptr(), sym.row_idx(), a.val());
    for (j, xj) in x.iter().enumerate() {
        for p in col_ptr[j]..col_ptr[j + 1] {
            y[row_idx[p]] += val[p] * xj;
        }
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(p, q)| p * q).sum()
}

/// Relative residual tolerance of the Ritz pairs.
const TOLERANCE: f64 = 1e-13;

/// Lowest `r` modes of (K, M), mass-normalised, by shift-invert Lanczos with
/// shift `sigma` [rad²/s²] (0 for a supported structure; a small negative
/// value if K is only semi-definite). Deterministic: the start vector comes
/// from a fixed-seed RNG.
pub fn lowest_modes(
    k: &SparseSym,
    m: &SparseSym,
    r: usize,
    sigma: f64,
) -> Result<ModalBasis, ModalError> {
    let n = k.nrows();
    if r == 0 {
        return Err(ModalError::NoModes);
    }
    if r > n {
        return Err(ModalError::TooManyModes {
            requested: r,
            available: n,
        });
    }
    // A = K − σM (both symmetric, so one pass over the union of patterns).
    let mut entries = Vec::with_capacity(k.compute_nnz() + m.compute_nnz());
    for (mat, scale) in [(k, 1.0), (m, -sigma)] {
        let sym = mat.symbolic();
        for j in 0..n {
            for p in sym.col_ptr()[j]..sym.col_ptr()[j + 1] {
                entries.push((sym.row_idx()[p], j, scale * mat.val()[p]));
            }
        }
    }
    let a = sparse_from_triplets(n, &entries)?;
    let llt = a
        .sp_cholesky(Side::Lower)
        .map_err(|_| ModalError::MassNotPositiveDefinite { pivot: 0 })?;

    let max_dim = n.min(10 * r + 100);
    let mut basis: Vec<Vec<f64>> = Vec::new();
    let mut m_basis: Vec<Vec<f64>> = Vec::new();
    let (mut alpha, mut beta) = (Vec::<f64>::new(), Vec::<f64>::new());
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0x5eed);
    // Uniform on [−½, ½) from the top 53 bits: portable across platforms.
    let mut q: Vec<f64> = (0..n)
        .map(|_| (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64 - 0.5)
        .collect();
    let mut mq = vec![0.0; n];
    sparse_mul_into(m, &q, &mut mq);
    let norm = dot(&q, &mq).sqrt();
    q.iter_mut().for_each(|v| *v /= norm);
    mq.iter_mut().for_each(|v| *v /= norm);
    let mut w = vec![0.0; n];
    let mut mw = vec![0.0; n];
    let mut check_at = (2 * r + 10).min(max_dim);
    loop {
        // w = Op q = A⁻¹ (M q)
        w.copy_from_slice(&mq);
        llt.solve_in_place_with_conj(Conj::No, MatMut::from_column_major_slice_mut(&mut w, n, 1));
        let a_j = dot(&w, &mq);
        basis.push(std::mem::take(&mut q));
        m_basis.push(std::mem::take(&mut mq));
        alpha.push(a_j);
        // Full reorthogonalisation in the M-inner product, twice ("twice is enough").
        for _ in 0..2 {
            for (qi, mqi) in basis.iter().zip(&m_basis) {
                let c = dot(&w, mqi);
                w.iter_mut().zip(qi).for_each(|(wv, qv)| *wv -= c * qv);
            }
        }
        sparse_mul_into(m, &w, &mut mw);
        let b_j = dot(&w, &mw).max(0.0).sqrt();
        let dim = basis.len();
        let exhausted = b_j <= 1e-14 * a_j.abs().max(f64::MIN_POSITIVE) || dim == max_dim;
        if dim >= check_at || exhausted {
            if let Some((omega2, vectors)) =
                ritz_modes(&basis, &alpha, &beta, b_j, r, sigma, exhausted)?
            {
                // Ritz vectors Q s with Qᵀ M Q = I and orthonormal s are mass-normalised.
                let phi = faer::Mat::from_fn(n, r, |i, j| vectors[j][i]);
                let omega = omega2.iter().map(|w2| w2.sqrt()).collect();
                return ModalBasis::from_mass_normalised(omega, phi.as_ref());
            }
            check_at = (dim + r.max(10)).min(max_dim);
        }
        if exhausted {
            return Err(ModalError::NoConvergence);
        }
        beta.push(b_j);
        q = w.iter().map(|v| v / b_j).collect();
        mq = mw.iter().map(|v| v / b_j).collect();
    }
}

/// Ritz pairs of the tridiagonal T; `None` while the r lowest modes have not converged.
#[allow(clippy::type_complexity)]
fn ritz_modes(
    basis: &[Vec<f64>],
    alpha: &[f64],
    beta: &[f64],
    beta_last: f64,
    r: usize,
    sigma: f64,
    exhausted: bool,
) -> Result<Option<(Vec<f64>, Vec<Vec<f64>>)>, ModalError> {
    let dim = alpha.len();
    if dim < r {
        return if exhausted {
            Err(ModalError::NoConvergence)
        } else {
            Ok(None)
        };
    }
    let mut t = nalgebra::DMatrix::zeros(dim, dim);
    for i in 0..dim {
        t[(i, i)] = alpha[i];
        if i + 1 < dim {
            t[(i, i + 1)] = beta[i];
            t[(i + 1, i)] = beta[i];
        }
    }
    let eig = t.symmetric_eigen();
    let mut order: Vec<usize> = (0..dim).collect();
    // Largest θ first ↔ lowest ω².
    order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]));
    let n = basis[0].len();
    let mut omega2 = Vec::with_capacity(r);
    let mut vectors = Vec::with_capacity(r);
    for &i in order.iter().take(r) {
        let theta = eig.eigenvalues[i];
        let residual = (beta_last * eig.eigenvectors[(dim - 1, i)]).abs();
        if !exhausted && residual > TOLERANCE * theta.abs() {
            return Ok(None);
        }
        if theta <= 0.0 {
            return Err(ModalError::NonPositiveEigenvalue {
                mode: omega2.len() + 1,
                omega_squared: theta,
            });
        }
        let mut phi = vec![0.0; n];
        for (k, qk) in basis.iter().enumerate() {
            let s = eig.eigenvectors[(k, i)];
            phi.iter_mut().zip(qk).for_each(|(p, q)| *p += s * q);
        }
        omega2.push(sigma + 1.0 / theta);
        vectors.push(phi);
    }
    Ok(Some((omega2, vectors)))
}
