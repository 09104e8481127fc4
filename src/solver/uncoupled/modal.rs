//! The bridge subsystem in the r-mode space (`uncoupled-modal`): the
//! decoupled modal equations ÿ_j + 2ξ_jω_j ẏ_j + ω_j² y_j = −Σ_i ψ_ij F_i
//! (eq. 6 with F_b = −Σ N_i F_i), each advanced by Newmark's average
//! acceleration with the scalar effective stiffness ω_j² + a0 + a1 2ξ_jω_j.
//! Same modes and damping as the coupled method, so the two differ only by
//! the time integrator and the iteration.

// Index loops mirror the equations and walk several arrays in step.
#![allow(clippy::needless_range_loop)]

use super::newmark::NewmarkConstants;
use super::BridgeSubsystem;
use crate::model::bridge::ShapeSample;
use crate::model::modal::ModalBasis;
use crate::solver::problem::Problem;

use crate::solver::dense::dot;

/// Modal bridge: y, ẏ, ÿ of r modes.
pub struct ModalBridge<'a> {
    modal: &'a ModalBasis,
    nc: NewmarkConstants,
    r: usize,
    /// 2ξ_jω_j [1/s].
    two_xi_omega: Vec<f64>,
    /// 1 / (ω_j² + a0 + a1 2ξ_jω_j) [s²].
    keff_inv: Vec<f64>,
    y: Vec<f64>,
    y_dot: Vec<f64>,
    y_ddot: Vec<f64>,
    /// Trial y at tₙ₊₁ and its rate.
    y1: Vec<f64>,
    y1_dot: Vec<f64>,
    /// History a0 y + a2 ẏ + ÿ + 2ξω (a1 y + ẏ) per mode.
    history: Vec<f64>,
    /// Per contact: ψ_i and ∂ψ_i/∂x, row-major nt × r.
    psi: Vec<f64>,
    dpsi: Vec<f64>,
}

impl<'a> ModalBridge<'a> {
    pub(crate) fn new(problem: &'a Problem, nc: NewmarkConstants) -> Self {
        let modal = &problem.modal;
        let r = modal.mode_count();
        let nt = problem.contact_count();
        let two_xi_omega = problem.two_xi_omega.clone();
        let keff_inv = modal
            .omega()
            .iter()
            .zip(&two_xi_omega)
            .map(|(w, c)| 1.0 / (w * w + nc.a0 + nc.a1 * c))
            .collect();
        Self {
            modal,
            nc,
            r,
            two_xi_omega,
            keff_inv,
            y: vec![0.0; r],
            y_dot: vec![0.0; r],
            y_ddot: vec![0.0; r],
            y1: vec![0.0; r],
            y1_dot: vec![0.0; r],
            history: vec![0.0; r],
            psi: vec![0.0; nt * r],
            dpsi: vec![0.0; nt * r],
        }
    }

    /// −Σ_i ψ_ij F_i for mode j.
    fn modal_load(&self, j: usize, forces: &[f64]) -> f64 {
        let r = self.r;
        -forces
            .iter()
            .enumerate()
            .map(|(i, f)| self.psi[i * r + j] * f)
            .sum::<f64>()
    }
}

impl BridgeSubsystem for ModalBridge<'_> {
    fn unknowns(&self) -> usize {
        self.r
    }

    fn set_contacts(&mut self, shapes: &[ShapeSample]) {
        let r = self.r;
        for (i, s) in shapes.iter().enumerate() {
            let (psi, dpsi) = (
                &mut self.psi[i * r..(i + 1) * r],
                &mut self.dpsi[i * r..(i + 1) * r],
            );
            self.modal.contact_vector_into(s, psi, dpsi);
        }
    }

    fn initialise(&mut self, forces: &[f64]) {
        self.y.fill(0.0);
        self.y_dot.fill(0.0);
        for j in 0..self.r {
            self.y_ddot[j] = self.modal_load(j, forces);
        }
    }

    fn prepare(&mut self) {
        let nc = self.nc;
        for j in 0..self.r {
            let (y, yd, ydd) = (self.y[j], self.y_dot[j], self.y_ddot[j]);
            self.history[j] =
                nc.a0 * y + nc.a2 * yd + ydd + self.two_xi_omega[j] * (nc.a1 * y + yd);
        }
    }

    fn trial(&mut self, forces: &[f64], velocity: &[f64], w: &mut [f64], w_dot: &mut [f64]) {
        let r = self.r;
        for j in 0..r {
            let y1 = (self.history[j] + self.modal_load(j, forces)) * self.keff_inv[j];
            self.y1[j] = y1;
            self.y1_dot[j] = self
                .nc
                .rates(y1, self.y[j], self.y_dot[j], self.y_ddot[j])
                .0;
        }
        for i in 0..w.len() {
            let psi = &self.psi[i * r..(i + 1) * r];
            let dpsi = &self.dpsi[i * r..(i + 1) * r];
            w[i] = dot(psi, &self.y1);
            w_dot[i] = dot(psi, &self.y1_dot) + velocity[i] * dot(dpsi, &self.y1);
        }
    }

    fn accept(&mut self) {
        for j in 0..self.r {
            let (v, a) = self
                .nc
                .rates(self.y1[j], self.y[j], self.y_dot[j], self.y_ddot[j]);
            self.y[j] = self.y1[j];
            self.y_dot[j] = v;
            self.y_ddot[j] = a;
        }
    }

    fn modal_state_into(&self, q: &mut [f64], q_dot: &mut [f64], q_ddot: &mut [f64]) {
        q.copy_from_slice(&self.y);
        q_dot.copy_from_slice(&self.y_dot);
        q_ddot.copy_from_slice(&self.y_ddot);
    }

    fn state_mut(&mut self, level: usize) -> &mut [f64] {
        match level {
            0 => &mut self.y,
            1 => &mut self.y_dot,
            _ => &mut self.y_ddot,
        }
    }
}
