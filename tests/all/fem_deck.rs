//! The 3-D model's deck surface: the bucket-grid lookup on uneven spans,
//! continuity of ψ across ACM element edges, ∂ψ/∂x against finite
//! differences, Maxwell–Betti symmetry of the full-stiffness static
//! influence, no allocation in `shape_at_into`, and the `shell` config type
//! against the BFS `plate` on Example 2.

use crate::common;

use vbi::model::bridge::fem::{girder_bridge, FrameSection, GirderLayout, ShellSection};
use vbi::model::deck::ShapeSample;

/// Two uneven continuous spans (30 m in 10 elements, 20 m in 10): the
/// deck's elements are 3 m and 2 m long, so the bucket grid is finer than
/// some elements.
fn uneven() -> vbi::model::bridge::fem::FemBridge {
    girder_bridge(&GirderLayout {
        spans: vec![30.0, 20.0],
        width: 8.0,
        elements_per_span: 10,
        elements_y: 4,
        deck: ShellSection {
            e: 3.4e10,
            nu: 0.2,
            thickness: 0.25,
            density: 2500.0,
        },
        girders_y: vec![-2.0, 2.0],
        girder: FrameSection {
            e: 2.1e11,
            g: 8.1e10,
            area: 0.08,
            iy: 0.03,
            iz: 0.002,
            j: 4e-5,
            density: 7850.0,
        },
        offset: 1.0,
    })
    .unwrap()
}

fn w(b: &vbi::model::bridge::fem::FemBridge, u: &[f64], x: f64, y: f64) -> (f64, f64) {
    let mut s = ShapeSample::EMPTY;
    assert!(
        b.deck.shape_at_into(x, y, &mut s),
        "({x}, {y}) off the deck"
    );
    let v = (0..s.len).map(|k| s.n[k] * u[s.dof[k]]).sum();
    let d = (0..s.len).map(|k| s.dn_dx[k] * u[s.dof[k]]).sum();
    (v, d)
}

#[test]
fn lookup_continuity_slopes_and_reciprocity() {
    let b = uneven();
    assert_eq!(b.deck.element_count(), 80);
    let n = b.model.free_dof_count();
    // A smooth arbitrary dof vector (a mode would do; any vector tests the interpolation).
    let u: Vec<f64> = (0..n).map(|i| ((i as f64) * 0.37).sin() * 1e-3).collect();
    let mut s = ShapeSample::EMPTY;
    // Off the deck: nothing.
    for (x, y) in [(-0.1, 0.0), (50.1, 0.0), (10.0, 4.01), (f64::NAN, 0.0)] {
        assert!(!b.deck.shape_at_into(x, y, &mut s) && s.len == 0);
    }
    // w is continuous across every element edge (ACM is conforming in w):
    // across x-edges at x = 3, 6, … 30, 32, … and y-edges at y = −2, 0, 2.
    let mut worst: f64 = 0.0;
    let eps = 1e-9;
    for x in (1..10)
        .map(|i| 3.0 * i as f64)
        .chain((0..10).map(|i| 30.0 + 2.0 * i as f64))
    {
        for y in [-3.7, -1.1, 0.4, 2.9] {
            let (a, _) = w(&b, &u, x - eps, y);
            let (c, _) = w(&b, &u, x + eps, y);
            worst = worst.max((a - c).abs());
        }
    }
    for y in [-2.0, 0.0, 2.0] {
        for x in [1.3, 17.2, 31.1, 44.4] {
            let (a, _) = w(&b, &u, x, y - eps);
            let (c, _) = w(&b, &u, x, y + eps);
            worst = worst.max((a - c).abs());
        }
    }
    println!("largest jump of w across an edge: {worst:.2e} (|u| ≤ 1e-3)");
    // The jump is the slope times 2ε: O(1e-3 · 1e-9) at most.
    assert!(worst < 1e-11, "{worst:e}");
    // ∂ψ/∂x against a central difference inside elements (cubic in x: the
    // O(h²) truncation of a 1e-5 m step is 1e-10 relative).
    for (x, y) in [(1.3, -3.1), (14.2, 0.7), (31.7, 1.9), (47.9, -0.3)] {
        let h = 1e-5;
        let (_, d) = w(&b, &u, x, y);
        let fd = (w(&b, &u, x + h, y).0 - w(&b, &u, x - h, y).0) / (2.0 * h);
        assert!(
            (d - fd).abs() < 1e-7 * d.abs().max(1e-6),
            "({x}, {y}): {d} vs {fd}"
        );
    }
    // Maxwell–Betti: the deflection at P due to a unit load at Q equals that
    // at Q due to a unit load at P (K symmetric).
    let (p, q) = ((14.0, 1.0), (38.5, -2.5));
    let ip = b.deck.static_influence(&b.model, p.0, p.1).unwrap();
    let iq = b.deck.static_influence(&b.model, q.0, q.1).unwrap();
    let (wpq, wqp) = (
        ip.deflection_at(&b.deck, q.0, q.1),
        iq.deflection_at(&b.deck, p.0, p.1),
    );
    println!("w(P | unit load at Q) = {wpq:.6e} m, w(Q | unit load at P) = {wqp:.6e} m");
    assert!((wpq - wqp).abs() < 1e-10 * wpq.abs(), "{wpq} vs {wqp}");
    // A load in the first span lifts the second (continuous girders).
    let own = ip.deflection_at(&b.deck, p.0, p.1);
    assert!(own < 0.0 && wqp > 0.0, "own {own}, other span {wqp}");
    // Looking up the shape allocates nothing.
    let before = crate::alloc::allocations();
    let mut acc = 0.0;
    for k in 0..10_000 {
        let x = 50.0 * k as f64 / 10_000.0;
        b.deck
            .shape_at_into(x, -3.0 + 6.0 * ((k % 7) as f64 / 7.0), &mut s);
        acc += s.n[0];
    }
    assert_eq!(
        crate::alloc::allocations(),
        before,
        "shape_at_into allocated"
    );
    assert!(acc.is_finite());
}

#[test]
fn shell_config_type_matches_the_bfs_plate_on_example2() {
    let (_, plate) = common::scenario("example2.toml", &[]);
    let (_, shell) = common::scenario("example2.toml", &["bridge.type=shell"]);
    let (fp, fs) = (
        &plate.model.bridge_frequencies_hz,
        &shell.model.bridge_frequencies_hz,
    );
    println!("mode   plate (BFS) [Hz]   shell (ACM+Q6) [Hz]");
    for j in 0..6 {
        println!("{:>4} {:>18.5} {:>20.5}", j + 1, fp[j], fs[j]);
    }
    // Both 10 × 4 meshes are within 1.2e-4 of Lévy's 0.52491 Hz (BFS from
    // above, ACM measured +1.1e-4), so within 2e-4 of each other.
    assert!(
        (fs[0] - fp[0]).abs() < 2e-4 * fp[0],
        "{} vs {}",
        fs[0],
        fp[0]
    );
    let hp = vbi::run::midspan_history(&plate).unwrap().peaks;
    let hs = vbi::run::midspan_history(&shell).unwrap().peaks;
    println!(
        "static max: plate {:.5} mm, shell {:.5} mm; impact {:.4} vs {:.4}",
        1e3 * hp.max_static,
        1e3 * hs.max_static,
        hp.impact_factor(),
        hs.impact_factor()
    );
    // The static centre deflection is a global (beam-like) quantity: the two
    // elements agree to their discretisation error, well under 1 %.
    assert!((hs.max_static - hp.max_static).abs() < 1e-2 * hp.max_static);
}
