//! The central-difference stability limit of the coupled system (paper §4.2,
//! Figure 17): Δt ≤ T_min/π = 2/ω_max, with ω_max the highest undamped
//! frequency of the coupled system, which moves with the vehicles. We sample
//! the crossing, assemble M̃^{-1/2} K̃ M̃^{-1/2} (symmetric part; the convective
//! c_t v ∂ψ/∂x term is a small non-symmetric perturbation covered by the margin
//! of `dt = "auto"`) and take its largest eigenvalue.

use crate::model::deck::ShapeSample;
use crate::solver::problem::Problem;
use nalgebra::{DMatrix, DVector};

/// The stable time step and where it comes from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StabilityLimit {
    /// Largest stable Δt [s] = 2/ω_max.
    pub dt_max: f64,
    /// Highest coupled circular frequency ω_max [rad/s].
    pub omega_max: f64,
    /// Shortest period T_min = 2π/ω_max [s].
    pub period_min: f64,
    /// Time [s] of the sampled configuration that sets the limit.
    pub at_time: f64,
}

/// Fraction of the stable limit that `dt = "auto"` uses.
pub const AUTO_FRACTION: f64 = 0.8;

/// Above this size the exact eigenvalue is replaced by a Gershgorin bound
/// (conservative: it can only lower the limit).
const DENSE_EIGEN_MAX: usize = 400;

/// Computes the stability limit over `samples` instants evenly spread on [0, t_end].
pub fn stability_limit(problem: &Problem, t_end: f64, samples: usize) -> StabilityLimit {
    let r = problem.mode_count();
    let n = r + problem.vehicle_dof_count();
    let offsets = problem.vehicle_offsets();
    // T = blockdiag(I, L_v⁻¹) with M_v = L Lᵀ, so T M̃ Tᵀ = I.
    let l_inv: Vec<DMatrix<f64>> = problem
        .traffic
        .iter()
        .map(|run| {
            let m = &run.vehicle.mass;
            m.clone()
                .cholesky()
                .and_then(|c| c.l().try_inverse())
                .unwrap_or_else(|| DMatrix::zeros(m.nrows(), m.ncols()))
        })
        .collect();
    let mut base = DMatrix::zeros(n, n);
    for (j, w) in problem.modal.omega().iter().enumerate() {
        base[(j, j)] = w * w;
    }
    for (vi, run) in problem.traffic.iter().enumerate() {
        let o = r + offsets[vi];
        let k = run.vehicle.dof_count();
        let block = &l_inv[vi] * &run.vehicle.stiffness * l_inv[vi].transpose();
        base.view_mut((o, o), (k, k)).copy_from(&block);
    }
    // Per tyre: (vehicle, contact, −L_v⁻¹ℓ, k_t), the vehicle part of g
    // being constant.
    let mut tyres = Vec::new();
    for (vi, run) in problem.traffic.iter().enumerate() {
        for (ci, c) in run.vehicle.contacts.iter().enumerate() {
            let crate::model::vehicle::ContactLaw::Tyre { ell, kt, .. } = &c.law else {
                continue;
            };
            tyres.push((vi, ci, -(&l_inv[vi] * ell), *kt));
        }
    }
    let mut shape = ShapeSample::EMPTY;
    let mut psi = vec![0.0; r * tyres.len()];
    let mut dpsi = vec![0.0; r];
    let samples = samples.max(2);
    let mut best = (0.0_f64, 0.0_f64);
    // λ of the samples with every tyre off the deck (ψ = +0): their
    // matrices have the same bits, so one eigen solve serves them all.
    let mut off_deck: Option<f64> = None;
    let mut a = base.clone();
    for s in 0..samples {
        let t = t_end * s as f64 / (samples - 1) as f64;
        let mut all_off = true;
        for (k, (vi, ci, _, _)) in tyres.iter().enumerate() {
            let run = &problem.traffic[*vi];
            let x = run.contact_x(*ci, t);
            let y = run.contact_y(*ci);
            problem.deck.shape_at_into(x, y, &mut shape);
            let p = &mut psi[k * r..(k + 1) * r];
            problem.modal.contact_vector_into(&shape, p, &mut dpsi);
            all_off &= p.iter().all(|v| v.to_bits() == 0);
        }
        let known = if all_off { off_deck } else { None };
        let lambda_max = known.unwrap_or_else(|| {
            a.copy_from(&base);
            for (k, (vi, _, lg, kt)) in tyres.iter().enumerate() {
                let mut g = DVector::zeros(n);
                g.rows_mut(0, r).copy_from_slice(&psi[k * r..(k + 1) * r]);
                g.rows_mut(r + offsets[*vi], lg.len()).copy_from(lg);
                a += *kt * &g * g.transpose();
            }
            if n <= DENSE_EIGEN_MAX {
                a.symmetric_eigenvalues().max()
            } else {
                (0..n)
                    .map(|i| (0..n).map(|j| a[(i, j)].abs()).sum::<f64>())
                    .fold(0.0, f64::max)
            }
        });
        if all_off {
            off_deck = Some(lambda_max);
        }
        if lambda_max > best.0 {
            best = (lambda_max, t);
        }
    }
    let omega_max = best.0.max(f64::MIN_POSITIVE).sqrt();
    StabilityLimit {
        dt_max: 2.0 / omega_max,
        omega_max,
        period_min: 2.0 * std::f64::consts::PI / omega_max,
        at_time: best.1,
    }
}
