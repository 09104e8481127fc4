//! Example 1 (seed paper, Tables 1–2): impact factors of the simply supported
//! beam crossed by the two-dof rigid bar, both cases, all six α, checked
//! against a second method of our own on the same model: a classical RK4
//! integration (step dt_max/20) of the same coupled modal equations, written
//! here from the dense supersystem matrices M̃, C̃(t), K̃(t), F(t) of
//! docs/formulation.md, sharing nothing with the stepper but the model.
//!
//! The paper's Table 2 is printed beside ours for the record; it is not the
//! bar (docs/formulation.md: it cannot be reproduced from Table 1 as printed).

use crate::common;

use nalgebra::{DMatrix, DVector};
use vbi::config::Scenario;
use vbi::model::deck::ShapeSample;
use vbi::model::vehicle::ContactLaw;

const ALPHAS: [f64; 6] = [0.31, 1.0, 1.5, 2.0, 2.5, 3.0];
const PAPER_CASE1: [f64; 6] = [1.266, 1.396, 1.603, 1.685, 1.667, 1.610];
const PAPER_CASE2: [f64; 6] = [1.214, 1.361, 1.560, 1.635, 1.619, 1.570];

/// Dense supersystem of one vehicle at time t: returns (M̃, C̃, K̃, F).
fn supersystem(sc: &Scenario, t: f64) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>, DVector<f64>) {
    let p = &sc.model.problem;
    let r = p.mode_count();
    let run = &p.traffic[0];
    let v = &run.vehicle;
    let nd = v.dof_count();
    let n = r + nd;
    let mut m = DMatrix::zeros(n, n);
    let mut c = DMatrix::zeros(n, n);
    let mut k = DMatrix::zeros(n, n);
    let mut f = DVector::zeros(n);
    for j in 0..r {
        m[(j, j)] = 1.0;
        c[(j, j)] = p.two_xi_omega[j];
        k[(j, j)] = p.modal.omega()[j].powi(2);
    }
    m.view_mut((r, r), (nd, nd)).copy_from(&v.mass);
    c.view_mut((r, r), (nd, nd)).copy_from(&v.damping);
    k.view_mut((r, r), (nd, nd)).copy_from(&v.stiffness);
    f.rows_mut(r, nd).copy_from(&v.gravity);
    let mut shape = ShapeSample::EMPTY;
    let (mut psi, mut dpsi) = (vec![0.0; r], vec![0.0; r]);
    for (i, contact) in v.contacts.iter().enumerate() {
        let ContactLaw::Tyre { ell, kt, ct } = &contact.law else {
            panic!("Example 1 has spring contacts only");
        };
        let x = run.contact_x(i, t);
        p.deck.shape_at_into(x, 0.0, &mut shape);
        p.modal.contact_vector_into(&shape, &mut psi, &mut dpsi);
        let mut g = DVector::zeros(n);
        let mut h = DVector::zeros(n);
        for j in 0..r {
            g[j] = psi[j];
            h[j] = run.velocity * dpsi[j];
        }
        for d in 0..nd {
            g[r + d] = -ell[d];
        }
        // C̃ += c g gᵀ; K̃ += g (k g + c v ∂ψ/∂x)ᵀ; smooth deck (r = 0).
        c += *ct * &g * g.transpose();
        k += &g * (*kt * &g + *ct * &h).transpose();
    }
    (m, c, k, f)
}

/// RK4 on (δ, δ̇) from the same initial state; returns max |midspan|.
fn rk4_max_midspan(sc: &Scenario, h: f64) -> f64 {
    let p = &sc.model.problem;
    let r = p.mode_count();
    let v = &p.traffic[0].vehicle;
    let n = r + v.dof_count();
    let mut d = DVector::zeros(n);
    let z0 = v.static_equilibrium(&[0.0, 0.0]);
    d.rows_mut(r, z0.len()).copy_from(&z0);
    let mut dv = DVector::zeros(n);
    let accel = |t: f64, d: &DVector<f64>, dv: &DVector<f64>| {
        let (m, c, k, f) = supersystem(sc, t);
        let rhs = f - c * dv - k * d;
        m.lu().solve(&rhs).expect("M̃ is invertible")
    };
    let probe = &sc.model.probe.psi;
    let mid = |d: &DVector<f64>| (0..r).map(|j| probe[j] * d[j]).sum::<f64>();
    let t_end = sc.model.crossing_time;
    let steps = (t_end / h).ceil() as usize;
    let mut max_w: f64 = 0.0;
    for s in 0..steps {
        let t = s as f64 * h;
        let a1 = accel(t, &d, &dv);
        let (d2, v2) = (&d + 0.5 * h * &dv, &dv + 0.5 * h * &a1);
        let a2 = accel(t + 0.5 * h, &d2, &v2);
        let (d3, v3) = (&d + 0.5 * h * &v2, &dv + 0.5 * h * &a2);
        let a3 = accel(t + 0.5 * h, &d3, &v3);
        let (d4, v4) = (&d + h * &v3, &dv + h * &a3);
        let a4 = accel(t + h, &d4, &v4);
        d += h / 6.0 * (&dv + 2.0 * &v2 + 2.0 * &v3 + &v4);
        dv += h / 6.0 * (&a1 + 2.0 * &a2 + 2.0 * &a3 + &a4);
        max_w = max_w.max(mid(&d).abs());
    }
    max_w
}

#[test]
fn impact_factors_agree_with_an_independent_integration() {
    println!("case  alpha  vbi (coupled CD)  RK4 reference  rel.diff   paper Table 2");
    for (case, config, paper) in [
        (1, "example1-case1.toml", PAPER_CASE1),
        (2, "example1-case2.toml", PAPER_CASE2),
    ] {
        for (alpha, paper_if) in ALPHAS.iter().zip(paper) {
            let (_, sc) = common::scenario(config, &[&format!("vehicles.0.alpha={alpha}")]);
            let h = vbi::run::midspan_history(&sc).expect("run");
            let if_vbi = h.peaks.impact_factor();
            let max_rk4 = rk4_max_midspan(&sc, sc.stability.dt_max / 20.0);
            let if_rk4 = max_rk4 / h.peaks.max_static;
            let rel = (if_vbi - if_rk4).abs() / if_rk4;
            println!(
                "{case:>4}  {alpha:>5}  {if_vbi:>16.4}  {if_rk4:>13.4}  {rel:>9.2e}   {paper_if:.3}"
            );
            // The bar: the two methods agree within 1 %.
            assert!(rel < 0.01, "case {case}, α = {alpha}: {if_vbi} vs {if_rk4}");
        }
    }
}
