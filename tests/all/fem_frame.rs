//! The 3-D frame element against closed forms: rigid-body modes of a free
//! element (with and without rigid offsets, skew axes), cantilever tip
//! deflections PL³/3EI and torsion TL/GJ (exact for Hermite cubics), and the
//! simply supported beam's frequencies against (nπ/L)²√(EI/m) and the 2-D
//! `BeamModel`.

use faer::linalg::solvers::Solve;
use faer::{Mat, Side};
use nalgebra::{DMatrix, DVector};
use std::f64::consts::PI;
use vbi::model::bridge::beam::{BeamModel, BeamSection, Support};
use vbi::model::bridge::fem::dof::{RX, RY, RZ, U, V, W};
use vbi::model::bridge::fem::frame::FRAME_DOFS;
use vbi::model::bridge::fem::{FemMesh, FemModel, FrameElement, FrameSection};
use vbi::model::modal::ModalBasis;

/// A steel box member (illustrative): I_z = 4 I_y and a large torsion
/// constant keep the lateral and torsional families apart from the vertical one.
const STEEL: FrameSection = FrameSection {
    e: 2.1e11,
    g: 8.1e10,
    area: 0.05,
    iy: 0.02,
    iz: 0.08,
    j: 0.05,
    density: 7850.0,
};

fn rigid(p: [[f64; 3]; 2], m: usize) -> DVector<f64> {
    let mut r = DVector::zeros(FRAME_DOFS);
    for (end, x) in p.iter().enumerate() {
        let o = 6 * end;
        let (t, w) = if m < 3 {
            let mut t = [0.0; 3];
            t[m] = 1.0;
            (t, [0.0; 3])
        } else {
            let mut w = [0.0; 3];
            w[m - 3] = 1.0;
            ([0.0; 3], w)
        };
        r[o] = t[0] + w[1] * x[2] - w[2] * x[1];
        r[o + 1] = t[1] + w[2] * x[0] - w[0] * x[2];
        r[o + 2] = t[2] + w[0] * x[1] - w[1] * x[0];
        for k in 0..3 {
            r[o + 3 + k] = w[k];
        }
    }
    r
}

#[test]
fn free_element_has_six_rigid_body_modes_with_and_without_offsets() {
    let cases = [
        ([0.0, 0.0, 0.0], [4.0, 0.0, 0.0], [0.0; 3], [0.0; 3]),
        (
            [0.0, 0.0, 0.0],
            [4.0, 0.0, 0.0],
            [0.0, 0.0, -1.2],
            [0.0, 0.0, -1.2],
        ),
        (
            [1.0, -2.0, 0.5],
            [4.0, 2.0, 1.5],
            [0.3, -0.2, -1.0],
            [-0.1, 0.4, -0.7],
        ),
    ];
    for (a, b, ea, eb) in cases {
        let el = FrameElement::new(a, b, ea, eb, [0.0, 0.0, 1.0]).unwrap();
        let kf = el.stiffness(&STEEL);
        let k = DMatrix::from_fn(FRAME_DOFS, FRAME_DOFS, |i, j| kf[i][j]);
        let mut ev: Vec<f64> = k.clone().symmetric_eigenvalues().iter().copied().collect();
        ev.sort_by(f64::total_cmp);
        let max = ev[FRAME_DOFS - 1];
        let zeros = ev.iter().filter(|v| v.abs() <= 1e-12 * max).count();
        println!(
            "offsets {ea:?} {eb:?}: smallest |λ|/max {:.1e}, 7th {:.1e}",
            ev[5].abs() / max,
            ev[6] / max
        );
        // The softest deformation (torsion GJ/L against axial EA/L) is
        // ~1e-6 of the largest here; rounding is 1e-16.
        assert_eq!(zeros, 6, "{ev:?}");
        for m in 0..6 {
            let r = rigid([a, b], m);
            let e = (r.transpose() * &k * &r)[0];
            assert!(
                e.abs() <= 1e-12 * max * r.norm_squared(),
                "motion {m}: {e:e}"
            );
        }
        let mf = el.mass(&STEEL);
        let mm = DMatrix::from_fn(FRAME_DOFS, FRAME_DOFS, |i, j| mf[i][j]);
        // Rigid translations carry the member mass ρAL (the links are massless).
        let mass = STEEL.density * STEEL.area * el.length;
        for m in 0..3 {
            let r = rigid([a, b], m);
            let got = (r.transpose() * &mm * &r)[0];
            assert!((got - mass).abs() < 1e-12 * mass, "{got} vs {mass}");
        }
    }
}

/// Static solve on a model: displacement of `node` dof `d` under unit
/// load components `loads` = [(node, dof, value)].
fn solve(model: &FemModel, loads: &[(usize, usize, f64)]) -> Vec<f64> {
    let (k, _) = model.stiffness_and_mass();
    let n = model.free_dof_count();
    let mut rhs = Mat::<f64>::zeros(n, 1);
    for &(node, d, v) in loads {
        rhs[(model.dof(node, d).unwrap(), 0)] += v;
    }
    let llt = k.llt(Side::Lower).unwrap();
    llt.solve_in_place(rhs.as_mut());
    (0..n).map(|i| rhs[(i, 0)]).collect()
}

#[test]
fn cantilever_tip_deflection_and_torsion_are_exact() {
    let l = 6.0;
    for offset in [0.0, 1.5] {
        let mut mesh = FemMesh::new();
        let n = 3;
        let nodes: Vec<usize> = (0..=n)
            .map(|i| mesh.add_node([l * i as f64 / n as f64, 0.0, 0.0]))
            .collect();
        let e = [0.0, 0.0, -offset];
        for i in 0..n {
            mesh.add_frame([nodes[i], nodes[i + 1]], STEEL, [e, e], [0.0, 0.0, 1.0])
                .unwrap();
        }
        for d in 0..6 {
            mesh.fix(nodes[0], d);
        }
        let model = FemModel::new(mesh).unwrap();
        let tip = nodes[n];
        let (p, t) = (1.0e5, 2.0e4);
        let u = solve(&model, &[(tip, W, -p), (tip, V, p), (tip, RX, t)]);
        let at = |d| u[model.dof(tip, d).unwrap()];
        let w_exact = -p * l.powi(3) / (3.0 * STEEL.e * STEEL.iy);
        let v_exact = p * l.powi(3) / (3.0 * STEEL.e * STEEL.iz);
        let ry_exact = p * l * l / (2.0 * STEEL.e * STEEL.iy); // θy = −w′ > 0 for w′ < 0
                                                               // With a vertical offset d the lateral load acts d above the member's
                                                               // axis: extra torque −P d about x (load +y at height +d over the axis).
        let tx = t - p * offset;
        let rx_exact = tx * l / (STEEL.g * STEEL.j);
        let v_node = v_exact - rx_exact * offset; // node v = member v − θx·(−d)·(−1)
        println!(
            "offset {offset}: w {:.3e} (exact {w_exact:.3e}), θx {:.3e} (exact {rx_exact:.3e}), θy {:.3e}",
            at(W),
            at(RX),
            at(RY)
        );
        let rel = |a: f64, b: f64| (a - b).abs() / b.abs();
        // Hermite cubics are exact for end loads: rounding only.
        assert!(rel(at(W), w_exact) < 1e-10, "w {} vs {w_exact}", at(W));
        assert!(rel(at(RY), ry_exact) < 1e-10, "θy {} vs {ry_exact}", at(RY));
        assert!(rel(at(RX), rx_exact) < 1e-10, "θx {} vs {rx_exact}", at(RX));
        assert!(rel(at(V), v_node) < 1e-10, "v {} vs {v_node}", at(V));
        // The node sits d above the member axis: it moves u = d θy as the section rotates.
        let u_exact = offset * ry_exact;
        assert!(
            (at(U) - u_exact).abs() < 1e-10 * ry_exact * l,
            "u {} vs {u_exact}",
            at(U)
        );
        let _ = RZ;
    }
}

#[test]
fn simply_supported_frame_frequencies_match_closed_form_and_beam_model() {
    let (l, ne) = (30.0, 12);
    let mut mesh = FemMesh::new();
    let nodes: Vec<usize> = (0..=ne)
        .map(|i| mesh.add_node([l * i as f64 / ne as f64, 0.0, 0.0]))
        .collect();
    for i in 0..ne {
        mesh.add_frame(
            [nodes[i], nodes[i + 1]],
            STEEL,
            [[0.0; 3]; 2],
            [0.0, 0.0, 1.0],
        )
        .unwrap();
    }
    for d in [U, V, W, RX] {
        mesh.fix(nodes[0], d);
    }
    for d in [V, W, RX] {
        mesh.fix(nodes[ne], d);
    }
    let model = FemModel::new(mesh).unwrap();
    model.check_positive_definite().unwrap();
    let r = 12;
    let basis = model.modes(r).unwrap();
    let (_, mt) = model.stiffness_and_mass_triplets();
    // Vertical bending modes: kinetic energy > 99 % in (w, θy).
    let vertical: Vec<f64> = (0..r)
        .filter(|&j| {
            let (mut tot, mut vert) = (0.0, 0.0);
            for &(p, q, v) in &mt {
                let e = v * basis.phi_row(p)[j] * basis.phi_row(q)[j];
                tot += e;
                let is_v = |i: usize| matches!(model.free_dof(i), Some((_, W | RY)));
                if is_v(p) && is_v(q) {
                    vert += e;
                }
            }
            vert > 0.99 * tot
        })
        .map(|j| basis.omega()[j])
        .collect();
    let m = STEEL.density * STEEL.area;
    let beam = BeamModel::new(
        &[l],
        ne,
        BeamSection {
            ei: STEEL.e * STEEL.iy,
            mass_per_length: m,
        },
        &[Support::Pinned, Support::Roller],
    )
    .unwrap();
    let (kb, mb) = beam.stiffness_and_mass();
    let beam_modes = ModalBasis::compute(&kb, &mb, 4).unwrap();
    println!("n   closed form [Hz]   frame rel. err   frame vs BeamModel");
    assert!(vertical.len() >= 4, "{} vertical modes", vertical.len());
    for n in 1..=4 {
        let exact = (n as f64 * PI / l).powi(2) * (STEEL.e * STEEL.iy / m).sqrt();
        let w = vertical[n - 1];
        let e = (w - exact) / exact;
        let eb = (w - beam_modes.omega()[n - 1]) / beam_modes.omega()[n - 1];
        println!("{n} {:>16.5} {e:>16.2e} {eb:>18.2e}", exact / (2.0 * PI));
        // Same Hermite element as the 2-D beam: equal to rounding of the eigensolver.
        assert!(eb.abs() < 1e-10, "mode {n}: {eb:e}");
        // Consistent-mass Hermite cubics: an upper bound whose leading error
        // term is (nπh/L)⁴/1440 (h = L/12); higher terms O(h⁶) stay under 10 %
        // of it while nπh/L < 1.1 (n ≤ 4 here).
        let lead = (n as f64 * PI / ne as f64).powi(4) / 1440.0;
        println!("   leading-term estimate {lead:.2e}, ratio {:.4}", e / lead);
        assert!(
            e > 0.0 && (e / lead - 1.0).abs() < 0.1,
            "mode {n}: {e:e} vs {lead:e}"
        );
    }
}
