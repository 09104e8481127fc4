//! The flat shell element (ACM plate + Q6 membrane + drilling penalty) and
//! the shell deck against closed forms: zero-energy modes of a free element,
//! constant-strain and constant-curvature patch tests, mass totals, Lévy
//! frequencies of a plate simply supported on two opposite edges (with their
//! convergence order), SPD assembled matrices and mechanism errors.

// Index loops mirror the equations and walk several arrays in step.
#![allow(clippy::needless_range_loop)]

use crate::common;

use common::levy::levy_modes;
use nalgebra::{DMatrix, DVector};
use std::f64::consts::PI;
use vbi::model::bridge::fem::shell::{ShellElement, CORNERS, NODE_DOFS, SHELL_DOFS};
use vbi::model::bridge::fem::{shell_deck, FemError, FemMesh, FemModel, ShellSection};
use vbi::model::bridge::plate::{EdgeSupport, PlateEdges};

/// Example 2's deck (seed Figure 12, corrected density 350 kg/m³).
const L: f64 = 80.0;
const B: f64 = 8.0;
const SECTION: ShellSection = ShellSection {
    e: 3.0e10,
    nu: 0.2,
    thickness: 0.8,
    density: 350.0,
};

fn dmat(k: &[[f64; SHELL_DOFS]; SHELL_DOFS]) -> DMatrix<f64> {
    DMatrix::from_fn(SHELL_DOFS, SHELL_DOFS, |i, j| k[i][j])
}

/// The six rigid motions of the element's nodes at (x, y, 0): translations
/// and small rotations about the origin.
fn rigid_motions(a: f64, b: f64) -> Vec<DVector<f64>> {
    (0..6)
        .map(|m| {
            let mut r = DVector::zeros(SHELL_DOFS);
            for (i, &(cx, cy)) in CORNERS.iter().enumerate() {
                let (x, y, z) = (cx * a, cy * b, 0.0);
                let o = NODE_DOFS * i;
                let (t, w) = if m < 3 {
                    let mut t = [0.0; 3];
                    t[m] = 1.0;
                    (t, [0.0; 3])
                } else {
                    let mut w = [0.0; 3];
                    w[m - 3] = 1.0;
                    ([0.0; 3], w)
                };
                // u = t + ω × x
                r[o] = t[0] + w[1] * z - w[2] * y;
                r[o + 1] = t[1] + w[2] * x - w[0] * z;
                r[o + 2] = t[2] + w[0] * y - w[1] * x;
                r[o + 3] = w[0];
                r[o + 4] = w[1];
                r[o + 5] = w[2];
            }
            r
        })
        .collect()
}

#[test]
fn free_element_has_exactly_six_zero_energy_modes() {
    let (a, b) = (1.3, 0.8);
    let el = ShellElement::new(a, b).unwrap();
    let k = dmat(&el.stiffness(&SECTION));
    assert!((&k - k.transpose()).abs().max() <= 1e-12 * k.abs().max());
    let mut ev: Vec<f64> = k.clone().symmetric_eigenvalues().iter().copied().collect();
    ev.sort_by(f64::total_cmp);
    let max = ev[SHELL_DOFS - 1];
    println!(
        "shell eigenvalues / max: {:?}",
        ev.iter().map(|v| v / max).collect::<Vec<_>>()
    );
    // Zero to rounding (1e-12 of the largest) for the six rigid motions; the
    // smallest deformation mode (the drilling penalty, α = 1e-3) is ~1e-6.
    let zeros = ev.iter().filter(|v| v.abs() <= 1e-12 * max).count();
    assert_eq!(zeros, 6, "eigenvalues / max: {:?}", ev);
    assert!(ev[6] > 1e-8 * max, "7th eigenvalue {}", ev[6] / max);
    // And they are the rigid motions: zero strain energy, rigid rotations included.
    for (m, r) in rigid_motions(a, b).iter().enumerate() {
        let energy = (r.transpose() * &k * r)[0];
        assert!(
            energy.abs() <= 1e-12 * max * r.norm_squared(),
            "motion {m}: {energy}"
        );
    }
    // Consistent mass: the rigid translations carry the element mass ρtab.
    let m = dmat(&el.mass(&SECTION));
    let mass = SECTION.density * SECTION.thickness * a * b;
    for (d, r) in rigid_motions(a, b).iter().take(3).enumerate() {
        let got = (r.transpose() * &m * r)[0];
        assert!(
            (got - mass).abs() <= 1e-12 * mass,
            "dir {d}: {got} vs {mass}"
        );
    }
    let mev = m.symmetric_eigenvalues();
    assert!(mev.min() > 0.0, "M not positive definite: {}", mev.min());
}

/// Full (unsupported) assembly of shells on a structured grid with column
/// widths `xs` and row heights `ys`; returns K and node positions.
fn patch(xs: &[f64], ys: &[f64]) -> (DMatrix<f64>, Vec<(f64, f64)>) {
    let (cols, rows) = (xs.len() + 1, ys.len() + 1);
    let mut pos = Vec::new();
    let mut y = 0.0;
    for iy in 0..rows {
        let mut x = 0.0;
        for ix in 0..cols {
            pos.push((x, y));
            if ix < xs.len() {
                x += xs[ix];
            }
        }
        if iy < ys.len() {
            y += ys[iy];
        }
    }
    let n = NODE_DOFS * pos.len();
    let mut k = DMatrix::zeros(n, n);
    for iy in 0..ys.len() {
        for ix in 0..xs.len() {
            let n0 = iy * cols + ix;
            let nodes = [n0, n0 + 1, n0 + cols + 1, n0 + cols];
            let ke = ShellElement::new(xs[ix], ys[iy])
                .unwrap()
                .stiffness(&SECTION);
            for a in 0..SHELL_DOFS {
                for b in 0..SHELL_DOFS {
                    let ga = NODE_DOFS * nodes[a / NODE_DOFS] + a % NODE_DOFS;
                    let gb = NODE_DOFS * nodes[b / NODE_DOFS] + b % NODE_DOFS;
                    k[(ga, gb)] += ke[a][b];
                }
            }
        }
    }
    (k, pos)
}

#[test]
fn patch_tests_constant_strain_and_constant_curvature() {
    // A 3 × 3 patch of unequal rectangles: the four interior nodes are free,
    // the twelve boundary nodes carry the exact field.
    let (xs, ys) = ([0.7, 1.3, 0.9], [0.6, 1.1, 0.8]);
    let (k, pos) = patch(&xs, &ys);
    // u = a0 + a1 x + a2 y, v = b0 + b1 x + b2 y (constant strain), θz = ω =
    // ½(b1 − a2); w quadratic (constant curvature), θx = w_y, θy = −w_x.
    let (a, bb) = ([1e-3, 2e-4, -3e-4], [-5e-4, 4e-4, 1e-4]);
    let c = [1e-3, 2e-3, -1e-3, 3e-4, -2e-4, 5e-4];
    let exact = |x: f64, y: f64| -> [f64; 6] {
        [
            a[0] + a[1] * x + a[2] * y,
            bb[0] + bb[1] * x + bb[2] * y,
            c[0] + c[1] * x + c[2] * y + c[3] * x * x + c[4] * x * y + c[5] * y * y,
            c[2] + c[4] * x + 2.0 * c[5] * y,
            -(c[1] + 2.0 * c[3] * x + c[4] * y),
            0.5 * (bb[1] - a[2]),
        ]
    };
    let cols = xs.len() + 1;
    let interior: Vec<usize> = (0..pos.len())
        .filter(|&n| {
            let (ix, iy) = (n % cols, n / cols);
            ix > 0 && ix < xs.len() && iy > 0 && iy < ys.len()
        })
        .collect();
    let n = k.nrows();
    let free: Vec<usize> = interior
        .iter()
        .flat_map(|&nd| (0..NODE_DOFS).map(move |d| NODE_DOFS * nd + d))
        .collect();
    let fixed: Vec<usize> = (0..n).filter(|i| !free.contains(i)).collect();
    let mut u_exact = DVector::zeros(n);
    for (nd, &(x, y)) in pos.iter().enumerate() {
        for (d, v) in exact(x, y).iter().enumerate() {
            u_exact[NODE_DOFS * nd + d] = *v;
        }
    }
    let kff = DMatrix::from_fn(free.len(), free.len(), |i, j| k[(free[i], free[j])]);
    let kfb = DMatrix::from_fn(free.len(), fixed.len(), |i, j| k[(free[i], fixed[j])]);
    let ub = DVector::from_fn(fixed.len(), |i, _| u_exact[fixed[i]]);
    let uf = kff.lu().solve(&(-(kfb * ub))).unwrap();
    let mut worst = [0.0f64; NODE_DOFS];
    for (i, &g) in free.iter().enumerate() {
        let d = g % NODE_DOFS;
        worst[d] = worst[d].max((uf[i] - u_exact[g]).abs());
    }
    println!("patch test max |error| per dof (u, v, w, θx, θy, θz): {worst:?}");
    // Relative to the field's size (~1e-3): rounding of a 24-dof solve.
    for (d, e) in worst.iter().enumerate() {
        assert!(*e < 1e-14, "dof {d}: error {e:e}");
    }
    // The exact field is in equilibrium at the interior: K u_exact vanishes
    // there (the residual the patch test asks for), to rounding.
    let res = &k * &u_exact;
    let scale = k.abs().max() * u_exact.abs().max();
    for &g in &free {
        assert!(
            res[g].abs() < 1e-12 * scale,
            "residual at {g}: {:e}",
            res[g] / scale
        );
    }
}

// ---- Lévy closed form (as in tests/plate.rs): w = Y(y) sin(αx), simply
// supported at x = 0, a, free at y = ±c.

/// Lévy wavenumbers k ≤ k_max, ascending (sign scan + bisection).
fn levy_k(a: f64, b: f64, nu: f64, k_max: f64) -> Vec<f64> {
    levy_modes(a, b, nu, k_max).iter().map(|m| m.k).collect()
}

fn levy_omega(k: f64) -> f64 {
    k * k * (SECTION.flexural_rigidity() / (SECTION.density * SECTION.thickness)).sqrt()
}

/// The bending-dominated (kinetic energy > 99 % in w, θx, θy) mode frequencies
/// ω [rad/s] among the lowest `r` modes of the n × m shell deck.
fn bending_omegas(nx: usize, ny: usize, r: usize) -> Vec<f64> {
    let bridge = shell_deck(L, B, nx, ny, SECTION, PlateEdges::default()).unwrap();
    let model = &bridge.model;
    let basis = model.modes(r).unwrap();
    let (_, mt) = model.stiffness_and_mass_triplets();
    let bending = |i: usize| {
        let (_, d) = model.free_dof(i).unwrap();
        (2..=4).contains(&d)
    };
    (0..r)
        .filter(|&j| {
            let (mut total, mut bend) = (0.0, 0.0);
            for &(p, q, v) in &mt {
                let e = v * basis.phi_row(p)[j] * basis.phi_row(q)[j];
                total += e;
                if bending(p) && bending(q) {
                    bend += e;
                }
            }
            bend > 0.99 * total
        })
        .map(|j| basis.omega()[j])
        .collect()
}

#[test]
fn shell_deck_frequencies_converge_to_levy() {
    let meshes = [(10, 4), (20, 8), (40, 16)];
    let modes: Vec<Vec<f64>> = meshes
        .iter()
        .map(|&(nx, ny)| bending_omegas(nx, ny, 20))
        .collect();
    let count = 8;
    for m in &modes {
        assert!(m.len() >= count, "only {} bending modes", m.len());
    }
    let k_max = 1.5 * (modes[2][count - 1] / levy_omega(1.0)).sqrt();
    let levy = levy_k(L, B, SECTION.nu, k_max);
    println!("mode   Lévy f [Hz]   rel. error 10×4      20×8     40×16   order p");
    for j in 0..count {
        let exact = levy_omega(levy[j]);
        let e: Vec<f64> = modes.iter().map(|m| (m[j] - exact) / exact).collect();
        let p = (e[1].abs() / e[2].abs()).log2();
        println!(
            "{:>4} {:>13.5} {:>16.2e} {:>9.2e} {:>9.2e} {:>8.2}",
            j + 1,
            exact / (2.0 * PI),
            e[0],
            e[1],
            e[2],
            p
        );
        // ACM is non-conforming: not a bound, but convergent at O(h²) in
        // the eigenvalues (the curvature error is O(h)).
        assert!(
            e[2].abs() < e[1].abs() && e[1].abs() < e[0].abs(),
            "mode {}: {e:?}",
            j + 1
        );
        assert!((1.7..2.5).contains(&p), "mode {}: order {p}", j + 1);
        // The finest mesh (h = 2 × 0.5 m) within 0.5 %.
        assert!(e[2].abs() < 5e-3, "mode {}: {}", j + 1, e[2]);
    }
}

#[test]
fn assembled_matrices_spd_and_mechanisms_named() {
    let bridge = shell_deck(20.0, 6.0, 8, 4, SECTION, PlateEdges::default()).unwrap();
    bridge.model.check_positive_definite().unwrap();
    let (k, m) = bridge.model.stiffness_and_mass();
    let n = k.nrows();
    let mut asym: f64 = 0.0;
    for i in 0..n {
        for j in 0..n {
            asym = asym
                .max((k[(i, j)] - k[(j, i)]).abs())
                .max((m[(i, j)] - m[(j, i)]).abs());
        }
    }
    assert_eq!(asym, 0.0, "K and M are assembled symmetric exactly");
    use faer::Side;
    assert!(m.llt(Side::Lower).is_ok(), "M positive definite");

    // One simply supported edge: the deck can rotate about it.
    let one = PlateEdges {
        end: EdgeSupport::Free,
        ..PlateEdges::default()
    };
    match shell_deck(20.0, 6.0, 8, 4, SECTION, one) {
        Err(FemError::Mechanism { motion }) => {
            assert!(motion.contains("rotation about y"), "{motion}")
        }
        other => panic!("expected a mechanism, got {other:?}"),
    }
    // A node no element reaches.
    let mut mesh = FemMesh::new();
    let n0 = mesh.add_node([0.0, 0.0, 0.0]);
    let n1 = mesh.add_node([1.0, 0.0, 0.0]);
    let n2 = mesh.add_node([1.0, 1.0, 0.0]);
    let n3 = mesh.add_node([0.0, 1.0, 0.0]);
    let lone = mesh.add_node([5.0, 5.0, 0.0]);
    mesh.add_shell([n0, n1, n2, n3], SECTION).unwrap();
    for n in [n0, n1, n2, n3] {
        for d in 0..6 {
            mesh.fix(n, d);
        }
    }
    match FemModel::new(mesh) {
        Err(FemError::Unrestrained { node, dof }) => {
            assert_eq!((node, dof), (lone, "u"));
        }
        other => panic!("expected an unrestrained dof, got {other:?}"),
    }
}
