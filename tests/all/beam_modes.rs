//! Closed-form checks of the Euler–Bernoulli beam model and its modal basis:
//! natural frequencies of simple, clamped, cantilever and two-span beams;
//! mass normalisation; static influence lines against textbook deflection
//! formulas; deck interpolation; Rayleigh damping.

use std::f64::consts::PI;

use faer::{Mat, Side};
use vbi::model::bridge::beam::{BeamError, BeamModel, BeamSection, Support};
use vbi::model::deck::ShapeSample;
use vbi::model::modal::{ModalBasis, ModalDamping, RayleighDamping};

/// Example 1's beam (seed paper): L = 1.1938 m, E = 10.48e10 Pa,
/// I = 0.9448e-8 m⁴, A = 0.51e-2 m², ρ = 2960.2 kg/m³.
const L: f64 = 1.1938;
const SECTION: BeamSection = BeamSection {
    ei: 10.48e10 * 0.9448e-8,
    mass_per_length: 2960.2 * 0.51e-2,
};

fn simple_beam(elements: usize) -> BeamModel {
    BeamModel::new(&[L], elements, SECTION, &[Support::Pinned, Support::Roller]).unwrap()
}

/// √(EI/m) [m²/s]: ω = (β)² √(EI/m) with β [1/m].
fn c() -> f64 {
    (SECTION.ei / SECTION.mass_per_length).sqrt()
}

/// Asserts ω_n within `tol` relative of `(β_n L / L)² √(EI/m)` and prints
/// the errors.
fn check_frequencies(name: &str, basis: &ModalBasis, span: f64, beta_l: &[f64], tol: f64) {
    for (n, (&w, &bl)) in basis.omega().iter().zip(beta_l).enumerate() {
        let exact = (bl / span).powi(2) * c();
        let rel = (w - exact) / exact;
        println!(
            "{name}: mode {}: ω = {w:.6} rad/s, exact {exact:.6}, rel. error {rel:+.3e}",
            n + 1
        );
        assert!(rel.abs() < tol, "{name} mode {}: rel. error {rel:e}", n + 1);
    }
}

#[test]
fn simply_supported_frequencies_within_0p1_percent() {
    let beam = simple_beam(20);
    let (k, m) = beam.stiffness_and_mass();
    let basis = ModalBasis::compute(&k, &m, 5).unwrap();
    let beta_l: Vec<f64> = (1..=5).map(|n| n as f64 * PI).collect();
    // Hermite elements converge as h⁴ in frequency; with 20 elements mode 5
    // (4 elements per half-wave) is well inside the 0.1 % required.
    check_frequencies("simple", &basis, L, &beta_l, 1e-3);
    let f1 = basis.frequencies_hz()[0];
    println!("simple: f1 = {f1:.4} Hz");
    assert!((f1 - basis.omega()[0] / (2.0 * PI)).abs() < 1e-12);
}

#[test]
fn fixed_fixed_frequencies_within_0p1_percent() {
    let beam = BeamModel::new(&[L], 20, SECTION, &[Support::Fixed, Support::Fixed]).unwrap();
    let (k, m) = beam.stiffness_and_mass();
    let basis = ModalBasis::compute(&k, &m, 4).unwrap();
    // cos βL cosh βL = 1.
    let beta_l = [4.730_040_745, 7.853_204_624, 10.995_607_838, 14.137_165_491];
    check_frequencies("fixed-fixed", &basis, L, &beta_l, 1e-3);
}

#[test]
fn cantilever_frequencies_within_0p1_percent() {
    let beam = BeamModel::new(&[L], 20, SECTION, &[Support::Fixed, Support::Free]).unwrap();
    let (k, m) = beam.stiffness_and_mass();
    let basis = ModalBasis::compute(&k, &m, 4).unwrap();
    // cos βL cosh βL = −1.
    let beta_l = [1.875_104_069, 4.694_091_133, 7.854_757_438, 10.995_540_735];
    check_frequencies("cantilever", &basis, L, &beta_l, 1e-3);
}

#[test]
fn two_span_continuous_beam() {
    // Two equal pinned spans: mode 1 is antisymmetric with the middle support
    // a node, i.e. the single simple span's first mode; mode 2 is symmetric,
    // zero slope at the middle: a fixed–pinned span (tan βL = tanh βL).
    let span = L / 2.0;
    let beam = BeamModel::new(
        &[span, span],
        10,
        SECTION,
        &[Support::Pinned, Support::Pinned, Support::Roller],
    )
    .unwrap();
    let (k, m) = beam.stiffness_and_mass();
    let basis = ModalBasis::compute(&k, &m, 2).unwrap();
    check_frequencies("two-span", &basis, span, &[PI, 3.926_602_312], 1e-3);

    // The same 10-element span alone gives the identical discrete mode
    // (the antisymmetric extension satisfies the FE equations exactly), so
    // only rounding separates them: 1e-9 relative.
    let one = BeamModel::new(&[span], 10, SECTION, &[Support::Pinned, Support::Roller]).unwrap();
    let (k1, m1) = one.stiffness_and_mass();
    let w1 = ModalBasis::compute(&k1, &m1, 1).unwrap().omega()[0];
    let rel = (basis.omega()[0] - w1) / w1;
    println!("two-span: ω1 vs single-span FE ω1: rel. difference {rel:+.3e}");
    assert!(rel.abs() < 1e-9);
}

#[test]
fn mechanism_is_rejected() {
    let err = BeamModel::new(&[L], 8, SECTION, &[Support::Roller, Support::Free]).unwrap_err();
    assert_eq!(
        err,
        BeamError::Mechanism {
            vertical: 1,
            clamped: 0
        }
    );
    println!("mechanism error: {err}");
}

#[test]
fn matrices_symmetric_positive_definite_and_modes_mass_normalised() {
    for supports in [
        [Support::Pinned, Support::Roller],
        [Support::Fixed, Support::Free],
        [Support::Fixed, Support::Pinned],
    ] {
        let beam = BeamModel::new(&[L], 20, SECTION, &supports).unwrap();
        let (k, m) = beam.stiffness_and_mass();
        let n = beam.free_dof_count();
        assert_eq!((k.nrows(), m.nrows()), (n, n));
        // Symmetric element matrices added in the same order: bitwise equal.
        for i in 0..n {
            for j in 0..n {
                assert_eq!(k[(i, j)], k[(j, i)]);
                assert_eq!(m[(i, j)], m[(j, i)]);
            }
        }
        assert!(k.llt(Side::Lower).is_ok(), "{supports:?}: K not SPD");
        assert!(m.llt(Side::Lower).is_ok(), "{supports:?}: M not SPD");
        let eig = k.self_adjoint_eigenvalues(Side::Lower).unwrap();
        assert!(eig[0] > 0.0, "{supports:?}: λ_min(K) = {}", eig[0]);

        let r = 8;
        let basis = ModalBasis::compute(&k, &m, r).unwrap();
        let phi = Mat::from_fn(n, r, |i, j| basis.phi_row(i)[j]);
        let pmp = phi.transpose() * &m * &phi;
        let pkp = phi.transpose() * &k * &phi;
        let w_max2 = basis.omega()[r - 1].powi(2);
        let mut worst_m: f64 = 0.0;
        let mut worst_k: f64 = 0.0;
        for i in 0..r {
            for j in 0..r {
                let id = if i == j { 1.0 } else { 0.0 };
                worst_m = worst_m.max((pmp[(i, j)] - id).abs());
                let wk = if i == j {
                    basis.omega()[i].powi(2)
                } else {
                    0.0
                };
                worst_k = worst_k.max((pkp[(i, j)] - wk).abs() / w_max2);
            }
        }
        println!(
            "{supports:?}: |ΦᵀMΦ − I|max = {worst_m:.2e}, |ΦᵀKΦ − Ω²|max/ω_r² = {worst_k:.2e}"
        );
        // Dense EVD of a well-conditioned reduced matrix: rounding level.
        assert!(worst_m < 1e-10);
        assert!(worst_k < 1e-10);
        for j in 1..r {
            assert!(basis.omega()[j] > basis.omega()[j - 1]);
        }
    }
}

#[test]
fn mode_signs_are_deterministic() {
    let beam = simple_beam(20);
    let (k, m) = beam.stiffness_and_mass();
    let a = ModalBasis::compute(&k, &m, 5).unwrap();
    let b = ModalBasis::compute(&k, &m, 5).unwrap();
    for dof in 0..beam.free_dof_count() {
        assert_eq!(a.phi_row(dof), b.phi_row(dof));
    }
    // Mode 1's largest component is the midspan deflection (node 10): positive.
    let mid = beam.w_dof(10).unwrap();
    assert!(a.phi_row(mid)[0] > 0.0);
}

#[test]
fn static_midspan_deflection_closed_forms() {
    let beam = simple_beam(20);
    let ei = SECTION.ei;
    let mid = beam.static_influence(L / 2.0).unwrap();
    let quarter = beam.static_influence(L / 4.0).unwrap();

    // Hermite elements are nodally exact for point loads (the Green's
    // function is cubic between loads), so only rounding remains: 1e-10.
    let cases = [
        // (influence, x_load, exact)
        (&mid, L / 2.0, -L.powi(3) / (48.0 * ei)),
        // P at a = L/2, deflection at x = L/4 ≤ a: −P b x (L² − b² − x²)/(6 L EI)
        // with b = L − a = L/2: −11 L³/(768 EI).
        (&quarter, L / 2.0, -11.0 * L.powi(3) / (768.0 * ei)),
        // Reciprocity: load at L/4, deflection at L/2, same value.
        (&mid, L / 4.0, -11.0 * L.powi(3) / (768.0 * ei)),
        // P at a = 0.33 L (not a node), deflection at x = L/2 ≥ a:
        // −P a (L − x)(2 L x − x² − a²)/(6 L EI). The probe's element is
        // unloaded, so its cubic interpolation is exact too.
        (&mid, 0.33 * L, {
            let (a, x) = (0.33 * L, L / 2.0);
            -a * (L - x) * (2.0 * L * x - x * x - a * a) / (6.0 * L * ei)
        }),
    ];
    for (infl, x_load, exact) in cases {
        let got = infl.deflection_at(&beam, x_load);
        let rel = (got - exact) / exact;
        println!(
            "static: probe {:.4} m, load {x_load:.4} m: {got:.6e} m vs {exact:.6e} m (rel {rel:+.2e})",
            infl.x_probe()
        );
        assert!(rel.abs() < 1e-10);
    }
    // Off the beam: no deflection.
    assert_eq!(mid.deflection_at(&beam, -0.1), 0.0);
    assert_eq!(mid.deflection_at(&beam, L + 0.1), 0.0);
    // At the supports the influence is zero (w is constrained there).
    assert_eq!(mid.deflection_at(&beam, 0.0), 0.0);
    assert_eq!(mid.deflection_at(&beam, L), 0.0);
    assert!(matches!(
        beam.static_influence(1.5 * L),
        Err(BeamError::ProbeOffBeam { .. })
    ));
}

#[test]
fn static_influence_is_reciprocal_at_arbitrary_points() {
    // Two-span beam, points inside elements (not nodes): G(a, b) = G(b, a)
    // holds exactly in the discrete model (N_aᵀ K⁻¹ N_b); rounding, 1e-12.
    let beam = BeamModel::new(
        &[0.7, 0.9],
        7,
        SECTION,
        &[Support::Fixed, Support::Pinned, Support::Roller],
    )
    .unwrap();
    let points = [0.137, 0.52, 0.71, 1.234, 1.55];
    let lines: Vec<_> = points
        .iter()
        .map(|&x| beam.static_influence(x).unwrap())
        .collect();
    for (i, &a) in points.iter().enumerate() {
        for (j, &b) in points.iter().enumerate() {
            let gab = lines[i].deflection_at(&beam, b);
            let gba = lines[j].deflection_at(&beam, a);
            assert!(
                (gab - gba).abs() <= 1e-12 * gab.abs().max(gba.abs()),
                "G({a}, {b}) = {gab} vs G({b}, {a}) = {gba}"
            );
        }
    }
}

/// Solves K u = −N(x_load) (unit downward force) on the free dofs.
fn static_solution(beam: &BeamModel, x_load: f64) -> Vec<f64> {
    use faer::linalg::solvers::Solve;
    let (k, _) = beam.stiffness_and_mass();
    let mut s = ShapeSample::EMPTY;
    assert!(beam.shape_at_into(x_load, &mut s));
    let mut f = Mat::<f64>::zeros(beam.free_dof_count(), 1);
    for i in 0..s.len {
        f[(s.dof[i], 0)] -= s.n[i];
    }
    k.llt(Side::Lower).unwrap().solve_in_place(f.as_mut());
    (0..beam.free_dof_count()).map(|i| f[(i, 0)]).collect()
}

#[test]
fn shape_interpolation_reproduces_static_field() {
    // Unit downward load at midspan (a node): the exact deflection is cubic
    // in every element, w(x) = −x (3L² − 4x²)/(48 EI), w' = −(3L² − 12x²)/(48 EI)
    // for x ≤ L/2, mirrored beyond, so the Hermite interpolation of the FE
    // solution must reproduce it everywhere, not just at nodes (rounding, 1e-10
    // of the peak).
    let beam = simple_beam(20);
    let ei = SECTION.ei;
    let u = static_solution(&beam, L / 2.0);
    let peak = L.powi(3) / (48.0 * ei);
    let slope_peak = 3.0 * L * L / (48.0 * ei);
    let mut s = ShapeSample::EMPTY;
    for i in 0..=97 {
        let x = L * i as f64 / 97.0;
        assert!(beam.shape_at_into(x, &mut s));
        assert!(s.len <= 4);
        let w: f64 = (0..s.len).map(|k| s.n[k] * u[s.dof[k]]).sum();
        let dw: f64 = (0..s.len).map(|k| s.dn_dx[k] * u[s.dof[k]]).sum();
        let (xm, sign) = if x <= L / 2.0 {
            (x, 1.0)
        } else {
            (L - x, -1.0)
        };
        let exact = -xm * (3.0 * L * L - 4.0 * xm * xm) / (48.0 * ei);
        let exact_slope = -sign * (3.0 * L * L - 12.0 * xm * xm) / (48.0 * ei);
        assert!((w - exact).abs() < 1e-10 * peak, "x = {x}: {w} vs {exact}");
        assert!(
            (dw - exact_slope).abs() < 1e-10 * slope_peak,
            "x = {x}: {dw} vs {exact_slope}"
        );
    }
    // At nodes the interpolation returns the nodal unknowns themselves.
    for (node, &x) in beam.node_x().iter().enumerate() {
        assert!(beam.shape_at_into(x, &mut s));
        let w: f64 = (0..s.len).map(|k| s.n[k] * u[s.dof[k]]).sum();
        let nodal = beam.w_dof(node).map_or(0.0, |d| u[d]);
        assert!((w - nodal).abs() <= 1e-15 * peak, "node {node}");
    }
    // Off the deck: false and an empty sample, even after a filled one.
    assert!(beam.shape_at_into(0.3, &mut s) && s.len > 0);
    assert!(!beam.shape_at_into(-1e-9, &mut s));
    assert_eq!(s.len, 0);
    assert!(!beam.shape_at_into(L + 1e-9, &mut s));
    assert_eq!(s.len, 0);
}

#[test]
fn contact_vector_matches_mode_shapes() {
    let beam = simple_beam(20);
    let (k, m) = beam.stiffness_and_mass();
    let r = 3;
    let basis = ModalBasis::compute(&k, &m, r).unwrap();
    let mut s = ShapeSample::EMPTY;
    let mut psi = vec![0.0; r];
    let mut dpsi = vec![0.0; r];

    // At a node, ψ is Φ's w row and ∂ψ/∂x its θ row (exactly: N = 1, 0).
    let node = 7;
    assert!(beam.shape_at_into(beam.node_x()[node], &mut s));
    basis.contact_vector_into(&s, &mut psi, &mut dpsi);
    let w_row = basis.phi_row(beam.w_dof(node).unwrap());
    let t_row = basis.phi_row(beam.theta_dof(node).unwrap());
    for j in 0..r {
        assert!((psi[j] - w_row[j]).abs() < 1e-14 * w_row[j].abs().max(1.0));
        assert!((dpsi[j] - t_row[j]).abs() < 1e-12 * t_row[j].abs().max(1.0));
    }

    // Against the continuous mass-normalised modes √(2/(mL)) sin(k x),
    // k = nπ/L. The cubic Hermite interpolant of sin(k x) errs by at most
    // (kh)⁴/384 in value and (√3/216)(kh)³ in slope (relative to the
    // amplitude and to k × amplitude); the FE mode is not exactly that
    // interpolant, so allow twice those bounds.
    let h = L / 20.0;
    let amp = (2.0 / (SECTION.mass_per_length * L)).sqrt();
    let mut worst_w = [0.0f64; 3];
    let mut worst_slope = [0.0f64; 3];
    for i in 0..51 {
        // Off-node points (ξ varies), away from the supports.
        let x = L * (i as f64 + 0.37) / 51.0;
        assert!(beam.shape_at_into(x, &mut s));
        basis.contact_vector_into(&s, &mut psi, &mut dpsi);
        for j in 0..r {
            let kn = (j + 1) as f64 * PI / L;
            worst_w[j] = worst_w[j].max((psi[j] - amp * (kn * x).sin()).abs() / amp);
            worst_slope[j] =
                worst_slope[j].max((dpsi[j] - amp * kn * (kn * x).cos()).abs() / (amp * kn));
        }
    }
    println!(
        "contact vector vs sin modes, max error / amplitude: ψ {worst_w:?}, ∂ψ/∂x {worst_slope:?}"
    );
    for j in 0..r {
        let kh = (j + 1) as f64 * PI / L * h;
        let tol_w = 2.0 * kh.powi(4) / 384.0;
        let tol_slope = 2.0 * 3f64.sqrt() / 216.0 * kh.powi(3);
        println!(
            "  mode {}: ψ tol {tol_w:.2e}, ∂ψ/∂x tol {tol_slope:.2e}",
            j + 1
        );
        assert!(
            worst_w[j] < tol_w,
            "mode {}: ψ error {:e}",
            j + 1,
            worst_w[j]
        );
        assert!(
            worst_slope[j] < tol_slope,
            "mode {}: ∂ψ/∂x error {:e}",
            j + 1,
            worst_slope[j]
        );
    }

    // Off the deck: ψ = 0 and ∂ψ/∂x = 0, overwriting stale values.
    psi.fill(7.0);
    dpsi.fill(7.0);
    assert!(!beam.shape_at_into(L + 0.5, &mut s));
    basis.contact_vector_into(&s, &mut psi, &mut dpsi);
    assert!(psi.iter().chain(&dpsi).all(|&v| v == 0.0));
}

#[test]
fn rayleigh_reproduces_target_ratios() {
    let beam = simple_beam(20);
    let (k, m) = beam.stiffness_and_mass();
    let basis = ModalBasis::compute(&k, &m, 4).unwrap();
    let w = basis.omega();
    // Table 1, case 2: 2 % on mode 1 and 5 % on mode 2.
    let ray = RayleighDamping::from_two_modes(w[0], 0.02, w[1], 0.05).unwrap();
    let mut c = vec![0.0; w.len()];
    ray.modal_damping_into(w, &mut c);
    let xi: Vec<f64> = c.iter().zip(w).map(|(c, w)| c / (2.0 * w)).collect();
    println!(
        "Rayleigh a0 = {:.6} 1/s, a1 = {:.6e} s, ξ = {xi:.5?}",
        ray.a0, ray.a1
    );
    // A 2×2 solve: rounding only.
    assert!((xi[0] - 0.02).abs() < 1e-12);
    assert!((xi[1] - 0.05).abs() < 1e-12);
    // Beyond mode 2 the stiffness term dominates: ξ grows with ω.
    assert!(xi[3] > xi[2] && xi[2] > xi[1]);
    assert_eq!(ModalDamping::from(ray).two_xi_omega(w), c);
}

#[test]
fn per_step_calls_allocate_nothing() {
    let beam = simple_beam(20);
    let (k, m) = beam.stiffness_and_mass();
    let basis = ModalBasis::compute(&k, &m, 5).unwrap();
    let infl = beam.static_influence(L / 2.0).unwrap();
    let ray =
        RayleighDamping::from_two_modes(basis.omega()[0], 0.02, basis.omega()[1], 0.05).unwrap();
    let mut s = ShapeSample::EMPTY;
    let mut psi = vec![0.0; 5];
    let mut dpsi = vec![0.0; 5];
    let mut c = vec![0.0; 5];
    let before = crate::alloc::allocations();
    let mut sum = 0.0;
    for i in 0..200 {
        let x = -0.1 + (L + 0.2) * i as f64 / 199.0;
        beam.shape_at_into(x, &mut s);
        basis.contact_vector_into(&s, &mut psi, &mut dpsi);
        sum += infl.deflection_at(&beam, x) + psi[0] + dpsi[4];
        ray.modal_damping_into(basis.omega(), &mut c);
    }
    let after = crate::alloc::allocations();
    assert!(sum.is_finite());
    assert_eq!(after - before, 0, "allocations in per-step calls");
}
