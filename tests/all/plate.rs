//! The BFS plate deck against closed forms: Lévy frequencies (two opposite
//! edges simply supported, the others free) and their convergence, Navier
//! frequencies and static deflection (all edges simply supported), the
//! element's rigid modes and patch test, SPD assembled matrices, ψ against
//! the mode shapes, and the static influence surface (Maxwell–Betti).

// Index loops mirror the equations and walk several arrays in step.
#![allow(clippy::needless_range_loop)]

use crate::common;

use common::levy::{levy_modes, levy_shape};
use faer::linalg::solvers::SelfAdjointEigen;
use faer::{Mat, Side};
use std::f64::consts::PI;
use vbi::model::bridge::plate::element::{ELEMENT_DOFS, NODE_CORNERS, NODE_DOFS};
use vbi::model::bridge::plate::{
    BfsElement, EdgeSupport, PlateEdges, PlateError, PlateModel, PlateSection,
};
use vbi::model::deck::ShapeSample;

/// Example 2's plate (seed Figure 12) with the corrected density 350 kg/m³.
const L: f64 = 80.0;
const B: f64 = 8.0;
const SECTION: PlateSection = PlateSection {
    e: 3.0e10,
    nu: 0.2,
    thickness: 0.8,
    density: 350.0,
};

fn example2_plate(nx: usize, ny: usize) -> PlateModel {
    PlateModel::new(L, B, nx, ny, SECTION, PlateEdges::default()).unwrap()
}

/// Lévy ω [rad/s] of wavenumber k: ω = k² √(D/ρh).
fn levy_omega(k: f64) -> f64 {
    k * k * (SECTION.flexural_rigidity() / SECTION.mass_per_area()).sqrt()
}

#[test]
fn frequencies_converge_to_levy_from_above() {
    let meshes = [(10, 4), (14, 6), (20, 8)];
    let r = 20;
    let modes: Vec<_> = meshes
        .iter()
        .map(|&(nx, ny)| example2_plate(nx, ny).modes(r).unwrap())
        .collect();
    // Cut-off wavenumber: 1.5 × the finest mesh's 20th mode.
    let k_max = 1.5 * (modes[2].omega()[r - 1] / levy_omega(1.0)).sqrt();
    let levy = levy_modes(L, B, SECTION.nu, k_max);
    assert!(levy.len() >= r, "only {} Lévy roots found", levy.len());
    println!("mode  m sym   Lévy f [Hz]   rel. error 10×4    14×6      20×8    order p");
    let mut errors = vec![[0.0; 3]; r];
    for j in 0..r {
        let exact = levy_omega(levy[j].k);
        for (e, basis) in errors[j].iter_mut().zip(&modes) {
            *e = (basis.omega()[j] - exact) / exact;
        }
        // p from the two finest meshes, h ratio 20/14.
        let p = (errors[j][1] / errors[j][2]).ln() / (20.0f64 / 14.0).ln();
        println!(
            "{:>4} {:>2} {:>3} {:>13.5} {:>16.2e} {:>9.2e} {:>9.2e} {:>9.2}",
            j + 1,
            levy[j].m,
            if levy[j].sym { "s" } else { "a" },
            exact / (2.0 * PI),
            errors[j][0],
            errors[j][1],
            errors[j][2],
            p
        );
        // A conforming element with consistent mass is a Rayleigh–Ritz
        // method: every frequency is an upper bound (up to rounding) ...
        for e in errors[j] {
            assert!(e > -1e-9, "mode {}: below the exact value ({e:e})", j + 1);
        }
        // ... refining the mesh must lower it ...
        assert!(
            errors[j][1] < errors[j][0] && errors[j][2] < errors[j][1],
            "mode {}: errors {:?} do not decrease",
            j + 1,
            errors[j]
        );
        // ... at the rate of theory, O(h⁴) for bicubic elements (eigenvalue
        // error O(h^{2(p−1)}), p = 3); the torsional modes are still slightly
        // pre-asymptotic on these meshes (measured 3.2–4.1).
        assert!((3.0..4.5).contains(&p), "mode {}: order {p}", j + 1);
    }
    // The paper's 10 × 4 mesh: the first two modes (the beam-like bending
    // modes that dominate the response) within 0.1 %.
    assert!(errors[0][0] < 1e-3 && errors[1][0] < 1e-3);
}

// ---- Navier closed forms: all four edges simply supported ----

fn all_simple() -> PlateEdges {
    PlateEdges {
        start: EdgeSupport::Simple,
        end: EdgeSupport::Simple,
        left: EdgeSupport::Simple,
        right: EdgeSupport::Simple,
    }
}

#[test]
fn navier_frequencies_and_central_deflection() {
    let (a, b) = (6.0, 4.0);
    let d = SECTION.flexural_rigidity();
    let rho_h = SECTION.mass_per_area();
    // ω_mn = π²(m²/a² + n²/b²) √(D/ρh).
    let mut exact: Vec<f64> = (1..8)
        .flat_map(|m| (1..8).map(move |n| (m as f64, n as f64)))
        .map(|(m, n)| PI * PI * (m * m / (a * a) + n * n / (b * b)) * (d / rho_h).sqrt())
        .collect();
    exact.sort_by(f64::total_cmp);
    // w at the centre under a central unit load: (4/abD π⁴) Σ sin²(mπ/2) sin²(nπ/2)
    // / (m²/a² + n²/b²)², odd m, n (Timoshenko & Woinowsky-Krieger §29); the
    // tail beyond m, n = 2001 is below 10⁻⁹ relative.
    let mut series = 0.0;
    for m in (1..2002).step_by(2) {
        for n in (1..2002).step_by(2) {
            let (m, n) = (m as f64, n as f64);
            series += 1.0 / (m * m / (a * a) + n * n / (b * b)).powi(2);
        }
    }
    let w_exact = -4.0 / (a * b * d * PI.powi(4)) * series;
    println!("mesh   f1 err     f2 err     f6 err     w_c [m/N]       err");
    let mut last = [f64::INFINITY; 4];
    for (nx, ny) in [(3, 2), (6, 4), (12, 8)] {
        let plate = PlateModel::new(a, b, nx, ny, SECTION, all_simple()).unwrap();
        let basis = plate.modes(6).unwrap();
        let e: Vec<f64> = (0..6)
            .map(|j| (basis.omega()[j] - exact[j]) / exact[j])
            .collect();
        let w = plate
            .static_influence(0.5 * a, 0.0)
            .unwrap()
            .deflection_at(&plate, 0.5 * a, 0.0);
        let ew = (w - w_exact).abs() / w_exact.abs();
        println!(
            "{nx:>2}×{ny:<2} {:>9.2e} {:>9.2e} {:>9.2e} {w:>14.6e} {ew:>9.2e}",
            e[0], e[1], e[5]
        );
        // Rayleigh–Ritz upper bounds that decrease under refinement.
        for (j, ej) in e.iter().enumerate() {
            assert!(*ej > -1e-9, "{nx}×{ny} mode {}: {ej:e}", j + 1);
        }
        let now = [e[0], e[1], e[5], ew];
        for (n, l) in now.iter().zip(last) {
            assert!(*n < l, "{nx}×{ny}: {now:?} not below {last:?}");
        }
        if nx == 12 {
            // Frequencies converge as h⁴ (≥ 3.8 measured over 6×4 → 12×8);
            // the point-load deflection only as h²: the Kirchhoff solution
            // has an r² ln r singularity under the load.
            let p_f = (last[0] / now[0]).log2();
            let p_w = (last[3] / now[3]).log2();
            println!("order: f1 {p_f:.2}, w_c {p_w:.2}");
            assert!(p_f > 3.8 && p_w > 1.8, "orders {p_f}, {p_w}");
            // The 12 × 8 mesh: f1 within 10⁻⁵, the point-load deflection within 1 %.
            assert!(now[0] < 1e-5 && now[3] < 1e-2, "{now:?}");
        }
        last = now;
    }
}

// ---- the element: rigid modes, patch test ----

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(p, q)| p * q).sum()
}

fn mat_vec(
    k: &[[f64; ELEMENT_DOFS]; ELEMENT_DOFS],
    u: &[f64; ELEMENT_DOFS],
) -> [f64; ELEMENT_DOFS] {
    std::array::from_fn(|i| dot(&k[i], u))
}

#[test]
fn free_element_has_exactly_the_three_rigid_modes() {
    let el = BfsElement::new(3.0, 1.2);
    let d = SECTION.flexural_rigidity();
    let k = el.stiffness(d, SECTION.nu);
    let kk = Mat::from_fn(ELEMENT_DOFS, ELEMENT_DOFS, |i, j| k[i][j]);
    let evd = SelfAdjointEigen::new(kk.as_ref(), Side::Lower).unwrap();
    let s = evd.S().column_vector();
    let top = s[ELEMENT_DOFS - 1];
    let zero = (0..ELEMENT_DOFS)
        .filter(|&i| s[i].abs() < 1e-12 * top)
        .count();
    println!(
        "K_e eigenvalues / max: {:?}",
        (0..5).map(|i| s[i] / top).collect::<Vec<_>>()
    );
    assert_eq!(zero, 3, "zero-energy modes");
    assert!(
        s[3] > 1e-8 * top,
        "the fourth eigenvalue {} is not clearly positive",
        s[3]
    );
    // w = 1, x, y are the null space: K_e u = 0 to rounding.
    let scale = top;
    for (name, u) in [
        ("w = 1", el.nodal_values(|_, _| [1.0, 0.0, 0.0, 0.0])),
        ("w = x", el.nodal_values(|x, _| [x, 1.0, 0.0, 0.0])),
        ("w = y", el.nodal_values(|_, y| [y, 0.0, 1.0, 0.0])),
    ] {
        let f = mat_vec(&k, &u);
        let norm = f.iter().map(|v| v.abs()).fold(0.0, f64::max);
        assert!(norm < 1e-12 * scale, "{name}: |K u| = {norm:e}");
    }
    // Twist w = xy is not free: U = ½ uᵀKu = D (1 − ν) A exactly.
    let u = el.nodal_values(|x, y| [x * y, y, x, 1.0]);
    let energy = 0.5 * dot(&u, &mat_vec(&k, &u));
    let want = d * (1.0 - SECTION.nu) * el.hx * el.hy;
    assert!((energy - want).abs() < 1e-12 * want, "{energy} vs {want}");
}

#[test]
fn patch_test_on_unequal_elements() {
    // A 3 × 3 patch of unequal rectangles under the constant-curvature field
    // w = c1 x² + c2 xy + c3 y² + linear terms: the interior nodes carry no
    // force (K u = 0 there) and the energy is ½ D A [κx² + κy² + 2ν κx κy
    // + 2(1 − ν) κxy²] exactly.
    let xs = [0.0, 1.3, 2.1, 4.0];
    let ys = [0.0, 0.7, 1.9, 2.5];
    let (c1, c2, c3) = (0.4, -0.25, 0.3);
    let field = |x: f64, y: f64| {
        [
            c1 * x * x + c2 * x * y + c3 * y * y + 0.2 * x - 0.1 * y + 0.05,
            2.0 * c1 * x + c2 * y + 0.2,
            c2 * x + 2.0 * c3 * y - 0.1,
            c2,
        ]
    };
    let d = SECTION.flexural_rigidity();
    let nu = SECTION.nu;
    let mut force = vec![[0.0; NODE_DOFS]; 16];
    let mut energy = 0.0;
    for ey in 0..3 {
        for ex in 0..3 {
            let el = BfsElement::new(xs[ex + 1] - xs[ex], ys[ey + 1] - ys[ey]);
            let u = el.nodal_values(|x, y| field(xs[ex] + x, ys[ey] + y));
            let f = mat_vec(&el.stiffness(d, nu), &u);
            energy += 0.5 * dot(&u, &f);
            for (k, &(cx, cy)) in NODE_CORNERS.iter().enumerate() {
                let node = (ey + cy) * 4 + ex + cx;
                for dof in 0..NODE_DOFS {
                    force[node][dof] += f[k * NODE_DOFS + dof];
                }
            }
        }
    }
    let (kx, ky, kxy) = (2.0 * c1, 2.0 * c3, c2);
    let area = 4.0 * 2.5;
    let want =
        0.5 * d * area * (kx * kx + ky * ky + 2.0 * nu * kx * ky + 2.0 * (1.0 - nu) * kxy * kxy);
    assert!((energy - want).abs() < 1e-12 * want, "{energy} vs {want}");
    let boundary = force.iter().flatten().map(|v| v.abs()).fold(0.0, f64::max);
    for node in [5, 6, 9, 10] {
        for (dof, f) in force[node].iter().enumerate() {
            assert!(
                f.abs() < 1e-12 * boundary,
                "interior node {node} dof {dof}: {f:e}"
            );
        }
    }
}

// ---- assembled matrices ----

#[test]
fn assembled_matrices_are_symmetric_positive_definite() {
    let clamped_start = PlateEdges {
        start: EdgeSupport::Clamped,
        end: EdgeSupport::Free,
        left: EdgeSupport::Free,
        right: EdgeSupport::Free,
    };
    let adjacent = PlateEdges {
        start: EdgeSupport::Simple,
        end: EdgeSupport::Free,
        left: EdgeSupport::Simple,
        right: EdgeSupport::Free,
    };
    for edges in [PlateEdges::default(), all_simple(), clamped_start, adjacent] {
        let plate = PlateModel::new(12.0, 5.0, 6, 3, SECTION, edges).unwrap();
        let (k, m) = plate.stiffness_and_mass();
        let n = k.nrows();
        for (name, a) in [("K", &k), ("M", &m)] {
            let asym = (0..n)
                .flat_map(|i| (0..n).map(move |j| (i, j)))
                .map(|(i, j)| (a[(i, j)] - a[(j, i)]).abs())
                .fold(0.0, f64::max);
            assert!(asym == 0.0, "{name} asymmetric by {asym:e} for {edges:?}");
            // Cholesky succeeds exactly when the matrix is positive definite.
            assert!(a.llt(Side::Lower).is_ok(), "{name} not PD for {edges:?}");
        }
        // And the smallest eigenvalue of the pencil is positive: no rigid mode left.
        assert!(plate.modes(1).unwrap().omega()[0] > 0.0);
    }
    // One simply supported edge leaves the rotation about it free.
    let hinge = PlateEdges {
        end: EdgeSupport::Free,
        ..PlateEdges::default()
    };
    assert_eq!(
        PlateModel::new(12.0, 5.0, 6, 3, SECTION, hinge).err(),
        Some(PlateError::Mechanism {
            supported: 1,
            clamped: 0
        })
    );
    // Free-dof count: 4 per node minus (w, w_y) on the 2 × (ny + 1) supported nodes.
    let plate = example2_plate(10, 4);
    assert_eq!(plate.free_dof_count(), 4 * 55 - 2 * 2 * 5);
}

// ---- the deck: ψ against the mode shapes, lookup, static influence ----

/// ψ and ∂ψ/∂x of all modes at (x, y).
fn psi_at(
    plate: &PlateModel,
    basis: &vbi::model::modal::ModalBasis,
    x: f64,
    y: f64,
) -> (Vec<f64>, Vec<f64>) {
    let r = basis.mode_count();
    let mut s = ShapeSample::EMPTY;
    assert!(
        plate.shape_at_into(x, y, &mut s),
        "({x}, {y}) is on the deck"
    );
    let (mut psi, mut dpsi) = (vec![0.0; r], vec![0.0; r]);
    basis.contact_vector_into(&s, &mut psi, &mut dpsi);
    (psi, dpsi)
}

#[test]
fn psi_reproduces_the_mode_shapes() {
    let plate = example2_plate(20, 8);
    let basis = plate.modes(4).unwrap();
    // At a node, ψ_j is exactly that node's w entry of φ_j, from either side.
    for node in [0, 37, 100, plate.node_count() - 1] {
        let (x, y) = plate.node_xy(node);
        let (psi, _) = psi_at(&plate, &basis, x, y);
        for j in 0..4 {
            let phi = plate.dof(node, 0).map_or(0.0, |d| basis.phi_row(d)[j]);
            assert!(
                (psi[j] - phi).abs() < 1e-15,
                "node {node} mode {j}: {} vs {phi}",
                psi[j]
            );
        }
    }
    // Inside elements, against the mass-normalised Lévy shapes of mode 1
    // (m = 1, symmetric: bending) and mode 4 (m = 1, antisymmetric: torsion).
    let k_max = 1.2 * (basis.omega()[3] / levy_omega(1.0)).sqrt();
    let levy = levy_modes(L, B, SECTION.nu, k_max);
    for (j, mode) in [(0, levy[0]), (3, levy[3])] {
        assert_eq!((mode.m, mode.sym), (1, j == 0));
        // ∫∫ ρh φ² dA = ρh (L/2) ∫ Y² dy (Simpson, 2000 panels: exact to 1e-12).
        let n = 2000;
        let y2: f64 = (0..=n)
            .map(|i| {
                let y = -0.5 * B + B * i as f64 / n as f64;
                let w = if i == 0 || i == n {
                    1.0
                } else if i % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
                w * levy_shape(mode, L, B, SECTION.nu, 0.5 * L, y).0.powi(2)
            })
            .sum::<f64>()
            * B
            / (3.0 * n as f64);
        let norm = 1.0 / (SECTION.mass_per_area() * 0.5 * L * y2).sqrt();
        let (mut err, mut derr, mut peak, mut dpeak) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        let mut sign = 0.0;
        for (x, y) in [
            (13.7, 0.3),
            (40.0, 3.9),
            (61.1, -2.2),
            (5.05, -3.95),
            (72.0, 1.1),
        ] {
            let (psi, dpsi) = psi_at(&plate, &basis, x, y);
            let (w, wx) = levy_shape(mode, L, B, SECTION.nu, x, y);
            let (w, wx) = (norm * w, norm * wx);
            if sign == 0.0 {
                sign = (psi[j] * w).signum();
            }
            err = err.max((psi[j] - sign * w).abs());
            derr = derr.max((dpsi[j] - sign * wx).abs());
            peak = peak.max(w.abs());
            dpeak = dpeak.max(wx.abs());
        }
        println!(
            "mode {}: max |ψ − φ| / max|φ| = {:.2e}, ∂ψ/∂x: {:.2e}",
            j + 1,
            err / peak,
            derr / dpeak
        );
        // Bicubic interpolation of a converged mode: 10⁻⁴ of the amplitude
        // (measured ~10⁻⁶ … 10⁻⁵; the slope one order of h less accurate).
        assert!(err < 1e-4 * peak && derr < 1e-3 * dpeak, "mode {}", j + 1);
    }
}

#[test]
fn element_lookup_is_exact_at_edges_and_refuses_off_deck_points() {
    let plate = example2_plate(10, 4);
    assert_eq!(plate.locate(0.0, -4.0), Some((0, 0, 0.0, 0.0)));
    assert_eq!(plate.locate(80.0, 4.0), Some((9, 3, 1.0, 1.0)));
    // An interior element edge belongs to the lower element, at ξ = 1.
    assert_eq!(plate.locate(16.0, 0.0), Some((1, 1, 1.0, 1.0)));
    assert_eq!(plate.locate(17.0, -1.5), Some((2, 1, 0.125, 0.25)));
    let mut s = ShapeSample::EMPTY;
    for (x, y) in [
        (-1e-9, 0.0),
        (80.0 + 1e-9, 0.0),
        (10.0, 4.0 + 1e-9),
        (f64::NAN, 0.0),
    ] {
        assert!(
            !plate.shape_at_into(x, y, &mut s) && s.len == 0,
            "({x}, {y})"
        );
    }
    // On the supported start edge w and w_y of its two nodes are held: 12 of 16 dofs left.
    assert!(plate.shape_at_into(0.0, 0.5, &mut s));
    assert_eq!(s.len, 12);
    // Across an interior edge the interpolation is C¹: both sides agree.
    let basis = plate.modes(6).unwrap();
    let (a, da) = psi_at(&plate, &basis, 24.0 - 1e-9, 1.3);
    let (b, db) = psi_at(&plate, &basis, 24.0 + 1e-9, 1.3);
    for j in 0..6 {
        assert!(
            (a[j] - b[j]).abs() < 1e-12 && (da[j] - db[j]).abs() < 1e-10,
            "mode {j}"
        );
    }
}

#[test]
fn static_influence_is_reciprocal_and_spectral() {
    // Maxwell–Betti: the deflection at P under a unit load at Q equals the
    // deflection at Q under a unit load at P.
    let plate = example2_plate(10, 4);
    let (p, q) = ((40.0, 0.0), (23.0, -2.7));
    let at_p = plate.static_influence(p.0, p.1).unwrap();
    let at_q = plate.static_influence(q.0, q.1).unwrap();
    let (w_pq, w_qp) = (
        at_p.deflection_at(&plate, q.0, q.1),
        at_q.deflection_at(&plate, p.0, p.1),
    );
    assert!((w_pq - w_qp).abs() < 1e-12 * w_pq.abs(), "{w_pq} vs {w_qp}");
    assert!(w_pq < 0.0, "a downward load deflects the deck downwards");
    // With every mode kept, K⁻¹ = Σ φ φᵀ / ω²: w = −Σ ψ_j(P) ψ_j(Q) / ω_j².
    let small = PlateModel::new(20.0, 6.0, 4, 2, SECTION, PlateEdges::default()).unwrap();
    let basis = small.modes(small.free_dof_count()).unwrap();
    let infl = small.static_influence(10.0, 0.0).unwrap();
    let (pp, _) = psi_at(&small, &basis, 10.0, 0.0);
    let (pq, _) = psi_at(&small, &basis, 13.3, 1.7);
    let spectral: f64 = -(0..basis.mode_count())
        .map(|j| pp[j] * pq[j] / basis.omega()[j].powi(2))
        .sum::<f64>();
    let direct = infl.deflection_at(&small, 13.3, 1.7);
    assert!(
        (spectral - direct).abs() < 1e-9 * direct.abs(),
        "{spectral} vs {direct}"
    );
    assert_eq!(infl.deflection_at(&small, 21.0, 0.0), 0.0);
    assert!(matches!(
        small.static_influence(10.0, 3.5),
        Err(PlateError::ProbeOffDeck { .. })
    ));
}
