//! The bridge's modal basis (the lowest r modes of `K_b φ = ω² M_b φ`,
//! mass-normalised), the contact vector `ψ = Φᵀ N` that couples a moving
//! point to the modes, and modal damping (docs/formulation.md, "Bridge", eq. 6
//! and eq. 12).
//!
//! Deck-model agnostic: it sees only dense `K_b`, `M_b` and [`ShapeSample`]s,
//! so beams and plates share it. It does not integrate anything in time.

use faer::linalg::solvers::{LltError, SelfAdjointEigen};
use faer::linalg::triangular_solve::{
    solve_lower_triangular_in_place, solve_upper_triangular_in_place,
};
use faer::{Mat, MatRef, Par, Side};

use super::bridge::ShapeSample;

/// Why a modal basis or a damping model could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModalError {
    /// Zero modes were asked for.
    #[error("at least one mode is needed")]
    NoModes,
    /// More modes were asked for than there are free dofs.
    #[error("{requested} modes requested but the model has only {available} free dofs")]
    TooManyModes {
        /// Modes asked for, r.
        requested: usize,
        /// Free dofs N.
        available: usize,
    },
    /// K and M are not square matrices of the same size.
    #[error("K is {k_rows}×{k_cols} but M is {m_rows}×{m_cols}; both must be N×N")]
    Shape {
        /// Rows of K.
        k_rows: usize,
        /// Columns of K.
        k_cols: usize,
        /// Rows of M.
        m_rows: usize,
        /// Columns of M.
        m_cols: usize,
    },
    /// The Cholesky factorisation of K met a non-positive pivot: the model is a
    /// mechanism (too few supports).
    #[error("the stiffness matrix is not positive definite (pivot {pivot}): add supports")]
    StiffnessNotPositiveDefinite {
        /// Index of the failing pivot.
        pivot: usize,
    },
    /// The Cholesky factorisation of M met a non-positive pivot.
    #[error("the mass matrix is not positive definite (pivot {pivot})")]
    MassNotPositiveDefinite {
        /// Index of the failing pivot.
        pivot: usize,
    },
    /// The symmetric eigensolver did not converge.
    #[error("the symmetric eigensolver did not converge")]
    NoConvergence,
    /// A retained eigenvalue ω² is not positive: K is singular or indefinite.
    #[error("mode {mode} has ω² = {omega_squared} rad²/s²; K must be positive definite")]
    NonPositiveEigenvalue {
        /// Zero-based mode index.
        mode: usize,
        /// The eigenvalue ω² [rad²/s²].
        omega_squared: f64,
    },
    /// A damping ratio is negative, ≥ 1 or not finite.
    #[error("damping ratio ξ = {xi} must be finite and in [0, 1)")]
    DampingRatio {
        /// The offending ratio ξ [-].
        xi: f64,
    },
    /// The two Rayleigh target frequencies are not positive or not distinct.
    #[error("Rayleigh damping needs two distinct positive frequencies, got {omega_i} and {omega_j} rad/s")]
    RayleighFrequencies {
        /// First target ω_i [rad/s].
        omega_i: f64,
        /// Second target ω_j [rad/s].
        omega_j: f64,
    },
}

/// The lowest r modes of the free-dof bridge model, `ω_j` ascending and
/// `φ_jᵀ M_b φ_k = δ_jk`.
#[derive(Clone, Debug)]
pub struct ModalBasis {
    /// Circular frequencies ω_j [rad/s], ascending.
    omega: Vec<f64>,
    /// Φ row-major, N_free × r: row `dof` holds that dof's value in each mode.
    phi_rows: Vec<f64>,
    /// Number of modes r.
    r: usize,
}

impl ModalBasis {
    /// Solves `K φ = ω² M φ` for the lowest `r` modes.
    ///
    /// faer 0.24 has no symmetric-definite generalized eigensolver (only the
    /// general QZ `generalized_eigen`, complex and unnormalised), so this
    /// reduces to standard form on the stiffness factor `K = L Lᵀ`:
    /// `A = L⁻¹ M L⁻ᵀ`, `A v = v/ω²` (faer's self-adjoint EVD), `φ = L⁻ᵀ v ω`.
    /// Dense O(N³): fine up to a few thousand dofs; beyond, see
    /// [`super::sparse_modes`].
    ///
    /// Each mode's sign is fixed for determinism: its largest-magnitude
    /// component (the first, if several are within 1e-8 relative of the
    /// largest) is made positive.
    pub fn compute(k: &Mat<f64>, m: &Mat<f64>, r: usize) -> Result<Self, ModalError> {
        let n = k.nrows();
        if k.ncols() != n || m.nrows() != n || m.ncols() != n {
            return Err(ModalError::Shape {
                k_rows: k.nrows(),
                k_cols: k.ncols(),
                m_rows: m.nrows(),
                m_cols: m.ncols(),
            });
        }
        if r == 0 {
            return Err(ModalError::NoModes);
        }
        if r > n {
            return Err(ModalError::TooManyModes {
                requested: r,
                available: n,
            });
        }

        // Reduce on the Cholesky factor of the stiffness, K = L Lᵀ:
        // A = L⁻¹ M L⁻ᵀ, A v = μ v with μ = 1/ω² (the dense analogue of
        // shift-invert at σ = 0). The wanted modes are then A's *largest*
        // eigenvalues, so their rounding is relative to themselves; reducing on
        // M instead leaves the lowest modes with an error of order
        // ε·ω_max²/ω₁² (measured: residuals up to 0.9 ‖Kφ‖ on a 120-element
        // beam, 1.3e-4 on ω₁ of a BFS plate whose twist dofs carry little mass).
        // A massless dof is a modelling error (an infinite frequency), caught
        // here rather than hidden behind μ = 0 modes.
        m.llt(Side::Lower)
            .map_err(|LltError::NonPositivePivot { index }| {
                ModalError::MassNotPositiveDefinite { pivot: index }
            })?;
        let llt = k
            .llt(Side::Lower)
            .map_err(|LltError::NonPositivePivot { index }| {
                ModalError::StiffnessNotPositiveDefinite { pivot: index }
            })?;
        let l = llt.L();
        let mut x = m.clone();
        solve_lower_triangular_in_place(l, x.as_mut(), Par::Seq);
        let mut a = x.transpose().to_owned();
        solve_lower_triangular_in_place(l, a.as_mut(), Par::Seq);
        // Remove the rounding asymmetry before the symmetric solver reads
        // only one triangle.
        for j in 0..n {
            for i in (j + 1)..n {
                let s = 0.5 * (a[(i, j)] + a[(j, i)]);
                a[(i, j)] = s;
                a[(j, i)] = s;
            }
        }
        let evd = SelfAdjointEigen::new(a.as_ref(), Side::Lower)
            .map_err(|_| ModalError::NoConvergence)?;
        let mu = evd.S().column_vector();
        let u = evd.U();
        // μ ascending: the lowest frequencies are the last columns.
        let mut omega = Vec::with_capacity(r);
        let mut phi = Mat::<f64>::zeros(n, r);
        for j in 0..r {
            let col = n - 1 - j;
            let mu_j = mu[col];
            if !(mu_j.is_finite() && mu_j > 0.0) {
                return Err(ModalError::MassNotPositiveDefinite { pivot: col });
            }
            let scale = 1.0 / mu_j.sqrt();
            omega.push(scale);
            for i in 0..n {
                phi[(i, j)] = u[(i, col)] * scale;
            }
        }
        // φ = L⁻ᵀ v / √μ, mass-normalised: φᵀMφ = vᵀAv/μ = 1.
        solve_upper_triangular_in_place(l.transpose(), phi.as_mut(), Par::Seq);

        let phi_rows = sign_fixed_rows(phi.as_ref());
        Ok(Self { omega, phi_rows, r })
    }

    /// A basis from modes solved elsewhere (e.g. a reduction better
    /// conditioned for a given element's mass matrix): `omega` [rad/s]
    /// ascending, finite and positive, and the columns of `phi` (N × r)
    /// mass-normalised, `φ_jᵀ M φ_j = 1`, which the caller guarantees. Signs
    /// are fixed as in [`Self::compute`].
    pub fn from_mass_normalised(omega: Vec<f64>, phi: MatRef<'_, f64>) -> Result<Self, ModalError> {
        let r = omega.len();
        if r == 0 {
            return Err(ModalError::NoModes);
        }
        if phi.ncols() != r || phi.nrows() < r {
            return Err(ModalError::TooManyModes {
                requested: r,
                available: phi.nrows().min(phi.ncols()),
            });
        }
        for (j, w) in omega.iter().enumerate() {
            let ascending = j == 0 || *w >= omega[j - 1];
            if !(w.is_finite() && *w > 0.0 && ascending) {
                return Err(ModalError::NonPositiveEigenvalue {
                    mode: j,
                    omega_squared: w * w,
                });
            }
        }
        Ok(Self {
            phi_rows: sign_fixed_rows(phi),
            omega,
            r,
        })
    }

    /// Circular frequencies ω_j [rad/s], ascending.
    pub fn omega(&self) -> &[f64] {
        &self.omega
    }

    /// Natural frequencies f_j = ω_j / 2π \[Hz\], ascending.
    pub fn frequencies_hz(&self) -> Vec<f64> {
        self.omega
            .iter()
            .map(|w| w / (2.0 * std::f64::consts::PI))
            .collect()
    }

    /// Number of modes r.
    pub fn mode_count(&self) -> usize {
        self.r
    }

    /// Number of free dofs N (rows of Φ).
    pub fn dof_count(&self) -> usize {
        self.phi_rows.len() / self.r
    }

    /// Row `dof` of Φ: that free dof's value in each of the r modes
    /// [m or rad per unit modal coordinate, kg^-½]. Empty if `dof` is out of
    /// range.
    pub fn phi_row(&self, dof: usize) -> &[f64] {
        self.phi_rows
            .get(dof * self.r..(dof + 1) * self.r)
            .unwrap_or(&[])
    }

    /// Fills the contact vector of one deck point (docs/formulation.md, "Contact vector", paper eq. 12):
    /// `ψ_j = Σ_k n_k Φ[dof_k, j]` and `∂ψ_j/∂x = Σ_k dn_dx_k Φ[dof_k, j]`
    /// [m/unit modal coordinate, and per m]. Both outputs must have length
    /// [`Self::mode_count`]; they are zero when `s.len == 0` (off the deck).
    /// Allocates nothing.
    pub fn contact_vector_into(&self, s: &ShapeSample, psi: &mut [f64], dpsi_dx: &mut [f64]) {
        debug_assert_eq!(psi.len(), self.r);
        debug_assert_eq!(dpsi_dx.len(), self.r);
        psi.fill(0.0);
        dpsi_dx.fill(0.0);
        for k in 0..s.len {
            let row = self.phi_row(s.dof[k]);
            let (n, dn) = (s.n[k], s.dn_dx[k]);
            for ((p, dp), &phi) in psi.iter_mut().zip(dpsi_dx.iter_mut()).zip(row) {
                *p += n * phi;
                *dp += dn * phi;
            }
        }
    }
}

/// Rayleigh damping `C_b = a0 M_b + a1 K_b`, so that in mode j
/// `2 ξ_j ω_j = a0 + a1 ω_j²` (docs/formulation.md, "Bridge").
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RayleighDamping {
    /// Mass-proportional coefficient a0 [1/s].
    pub a0: f64,
    /// Stiffness-proportional coefficient a1 \[s\].
    pub a1: f64,
}

impl RayleighDamping {
    /// The coefficients that give ratio `xi_i` at `omega_i` [rad/s] and
    /// `xi_j` at `omega_j`: the 2×2 solve of `a0 + a1 ω² = 2 ξ ω` at both.
    /// Note that a0 may come out negative (when ξ_j/ξ_i > ω_j/ω_i), which
    /// gives negative damping below `√(−a0/a1)`; the caller's mode set
    /// decides whether that matters.
    pub fn from_two_modes(
        omega_i: f64,
        xi_i: f64,
        omega_j: f64,
        xi_j: f64,
    ) -> Result<Self, ModalError> {
        check_ratio(xi_i)?;
        check_ratio(xi_j)?;
        let positive = |w: f64| w.is_finite() && w > 0.0;
        if !(positive(omega_i) && positive(omega_j)) || omega_i == omega_j {
            return Err(ModalError::RayleighFrequencies { omega_i, omega_j });
        }
        let a1 = 2.0 * (xi_j * omega_j - xi_i * omega_i) / (omega_j * omega_j - omega_i * omega_i);
        let a0 = 2.0 * xi_i * omega_i - a1 * omega_i * omega_i;
        Ok(Self { a0, a1 })
    }

    /// Writes `2 ξ_j ω_j = a0 + a1 ω_j²` [1/s] for each `omega` [rad/s].
    pub fn modal_damping_into(&self, omega: &[f64], two_xi_omega: &mut [f64]) {
        debug_assert_eq!(omega.len(), two_xi_omega.len());
        for (c, &w) in two_xi_omega.iter_mut().zip(omega) {
            *c = self.a0 + self.a1 * w * w;
        }
    }
}

/// How the bridge's modal damping is specified.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ModalDamping {
    /// Undamped: `2 ξ_j ω_j = 0`.
    None,
    /// One ratio ξ [-] for every mode: `2 ξ ω_j`.
    Uniform(f64),
    /// Rayleigh: `a0 + a1 ω_j²` (a0 [1/s], a1 \[s\]).
    Rayleigh {
        /// Mass-proportional coefficient a0 [1/s].
        a0: f64,
        /// Stiffness-proportional coefficient a1 \[s\].
        a1: f64,
    },
}

impl ModalDamping {
    /// A uniform ratio, validated to be finite and in [0, 1).
    pub fn uniform(xi: f64) -> Result<Self, ModalError> {
        check_ratio(xi)?;
        Ok(Self::Uniform(xi))
    }

    /// The modal damping terms `2 ξ_j ω_j` [1/s] of eq. 6 for each `omega`
    /// [rad/s]. Called once at setup.
    pub fn two_xi_omega(&self, omega: &[f64]) -> Vec<f64> {
        match *self {
            Self::None => vec![0.0; omega.len()],
            Self::Uniform(xi) => omega.iter().map(|w| 2.0 * xi * w).collect(),
            Self::Rayleigh { a0, a1 } => {
                let mut out = vec![0.0; omega.len()];
                RayleighDamping { a0, a1 }.modal_damping_into(omega, &mut out);
                out
            }
        }
    }
}

impl From<RayleighDamping> for ModalDamping {
    fn from(r: RayleighDamping) -> Self {
        Self::Rayleigh { a0: r.a0, a1: r.a1 }
    }
}

/// Φ row-major with each mode's largest-magnitude component (the first
/// within 1e-8 relative of the largest) made positive, for determinism.
fn sign_fixed_rows(phi: MatRef<'_, f64>) -> Vec<f64> {
    let (n, r) = (phi.nrows(), phi.ncols());
    let mut phi_rows = vec![0.0; n * r];
    for j in 0..r {
        let col = phi.col(j);
        let peak = (0..n).map(|i| col[i].abs()).fold(0.0, f64::max);
        let lead = (0..n)
            .find(|&i| col[i].abs() >= (1.0 - 1e-8) * peak)
            .unwrap_or(0);
        let sign = if col[lead] < 0.0 { -1.0 } else { 1.0 };
        for i in 0..n {
            phi_rows[i * r + j] = sign * col[i];
        }
    }
    phi_rows
}

fn check_ratio(xi: f64) -> Result<(), ModalError> {
    if xi.is_finite() && (0.0..1.0).contains(&xi) {
        Ok(())
    } else {
        Err(ModalError::DampingRatio { xi })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two-dof spring–mass chain with a closed-form spectrum:
    /// K = k [2 −1; −1 1], M = m I → ω² = (k/m)(3 ∓ √5)/2.
    fn chain() -> (Mat<f64>, Mat<f64>) {
        let (k, m) = (400.0, 2.0);
        let kk = Mat::from_fn(2, 2, |i, j| k * [[2.0, -1.0], [-1.0, 1.0]][i][j]);
        let mm = Mat::from_fn(2, 2, |i, j| if i == j { m } else { 0.0 });
        (kk, mm)
    }

    #[test]
    fn two_dof_chain_matches_closed_form() {
        let (k, m) = chain();
        let basis = ModalBasis::compute(&k, &m, 2).unwrap();
        let s5 = 5f64.sqrt();
        let expect = [
            (200.0 * (3.0 - s5) / 2.0).sqrt(),
            (200.0 * (3.0 + s5) / 2.0).sqrt(),
        ];
        for (w, e) in basis.omega().iter().zip(expect) {
            // Dense EVD of a 2×2: rounding only, 1e-12 relative.
            assert!((w - e).abs() < 1e-12 * e, "{w} vs {e}");
        }
        // Mode 1 of the chain is in phase, largest component (dof 1) positive.
        assert!(basis.phi_row(1)[0] > 0.0 && basis.phi_row(0)[0] > 0.0);
        // Mass normalisation: m Σ φ² = 1.
        for j in 0..2 {
            let norm = 2.0 * (basis.phi_row(0)[j].powi(2) + basis.phi_row(1)[j].powi(2));
            assert!((norm - 1.0).abs() < 1e-12);
        }
        assert!(basis.phi_row(2).is_empty());
        assert_eq!(basis.dof_count(), 2);
    }

    #[test]
    fn mode_count_is_validated() {
        let (k, m) = chain();
        assert_eq!(
            ModalBasis::compute(&k, &m, 0).err(),
            Some(ModalError::NoModes)
        );
        assert_eq!(
            ModalBasis::compute(&k, &m, 3).err(),
            Some(ModalError::TooManyModes {
                requested: 3,
                available: 2
            })
        );
        let singular = Mat::from_fn(2, 2, |_, _| 1.0);
        assert!(matches!(
            ModalBasis::compute(&k, &singular, 1),
            Err(ModalError::MassNotPositiveDefinite { .. })
        ));
    }

    #[test]
    fn damping_variants() {
        let omega = [10.0, 40.0];
        let uni = ModalDamping::uniform(0.02).unwrap().two_xi_omega(&omega);
        assert_eq!(uni, vec![0.4, 1.6]);
        assert_eq!(ModalDamping::None.two_xi_omega(&omega), vec![0.0, 0.0]);
        assert!(ModalDamping::uniform(-0.1).is_err());
        assert!(ModalDamping::uniform(1.0).is_err());
        assert!(RayleighDamping::from_two_modes(10.0, 0.02, 10.0, 0.05).is_err());
        assert!(RayleighDamping::from_two_modes(0.0, 0.02, 10.0, 0.05).is_err());
    }
}
