//! Multi-span plate decks: one plate continuous over line supports at the
//! piers, and independent simply supported spans (the Senneterre layout),
//! against closed forms (Lévy, the two-span continuous beam) and against
//! their own single spans.

// Index loops mirror the equations.
#![allow(clippy::needless_range_loop)]

use crate::common;

use common::levy::levy_modes;
use std::f64::consts::PI;
use vbi::model::bridge::beam::{BeamModel, BeamSection, Support};
use vbi::model::bridge::plate::{PlateEdges, PlateModel, PlateSection, SimpleSpans};
use vbi::model::deck::{Deck, ShapeSample};

/// Example 2's plate section (seed Figure 12, corrected density).
const SECTION: PlateSection = PlateSection {
    e: 3.0e10,
    nu: 0.2,
    thickness: 0.8,
    density: 350.0,
};

/// Lévy ω [rad/s] of wavenumber k: ω = k² √(D/ρh).
fn levy_omega(k: f64) -> f64 {
    k * k * (SECTION.flexural_rigidity() / SECTION.mass_per_area()).sqrt()
}

#[test]
fn two_equal_continuous_spans_have_the_single_span_frequency_first() {
    // Two 40 m spans, 8 m wide, 10 × 4 elements each. The first mode is
    // antisymmetric about the pier: each half is the single span's first
    // mode (w = 0 and zero moment at the pier are that mode's own end
    // conditions), so in the FE space too it is exactly the single span's
    // FE mode, and its frequency is the Lévy one to the 10 × 4 mesh's
    // discretisation error (< 1e-3, tests/plate.rs).
    let (l, b) = (40.0, 8.0);
    let two =
        PlateModel::continuous(&[l, l], &[10, 10], b, 4, SECTION, PlateEdges::default()).unwrap();
    let one = PlateModel::new(l, b, 10, 4, SECTION, PlateEdges::default()).unwrap();
    let (w2, w1) = (two.modes(4).unwrap(), one.modes(2).unwrap());
    let levy = levy_modes(
        l,
        b,
        SECTION.nu,
        1.2 * (w1.omega()[1] / levy_omega(1.0)).sqrt(),
    );
    let exact = levy_omega(levy[0].k);
    let rel_fe = (w2.omega()[0] - w1.omega()[0]).abs() / w1.omega()[0];
    let rel_levy = (w2.omega()[0] - exact) / exact;
    println!(
        "f1: two spans {:.6} Hz, one span (FE) {:.6} Hz, Lévy {:.6} Hz; \
         FE match {rel_fe:.2e}, vs Lévy {rel_levy:.2e}; f2 (symmetric) {:.6} Hz",
        w2.omega()[0] / (2.0 * PI),
        w1.omega()[0] / (2.0 * PI),
        exact / (2.0 * PI),
        w2.omega()[1] / (2.0 * PI)
    );
    // The same FE mode: equal to rounding of the two eigen solutions.
    assert!(rel_fe < 1e-9, "{rel_fe:e}");
    // Rayleigh–Ritz: above Lévy, within the mesh's error.
    assert!(rel_levy > -1e-9 && rel_levy < 1e-3, "{rel_levy:e}");
    // The symmetric mode (the pier acting as a clamp, by symmetry) is the
    // beam's 1.5625² ≈ 2.44 times stiffer ω² ratio: ω ratio 1.5625 for a
    // propped cantilever (β l = 3.9266 vs π), here for the plate strip.
    let ratio = w2.omega()[1] / w2.omega()[0];
    let beam_ratio = (3.926_602_312_047_919 / PI).powi(2);
    assert!(
        (ratio - beam_ratio).abs() < 0.02 * beam_ratio,
        "ω2/ω1 = {ratio}, propped cantilever {beam_ratio}"
    );
    // The pier line holds w = 0 across the full width.
    let mut s = ShapeSample::EMPTY;
    let r = w2.mode_count();
    let (mut psi, mut dpsi) = (vec![0.0; r], vec![0.0; r]);
    for y in [-4.0, -1.3, 0.0, 2.9, 4.0] {
        assert!(two.shape_at_into(l, y, &mut s));
        w2.contact_vector_into(&s, &mut psi, &mut dpsi);
        assert!(
            psi.iter().all(|p| p.abs() < 1e-12),
            "w at the pier: {psi:?}"
        );
    }
}

#[test]
fn independent_spans_keep_each_spans_own_frequencies() {
    let (lengths, cols) = ([25.0, 32.0, 25.0], [5, 6, 5]);
    let spans: Vec<PlateModel> = lengths
        .iter()
        .zip(cols)
        .map(|(&l, n)| PlateModel::new(l, 10.0, n, 4, SECTION, PlateEdges::default()).unwrap())
        .collect();
    let own: Vec<Vec<f64>> = spans
        .iter()
        .map(|s| s.modes(12).unwrap().omega().to_vec())
        .collect();
    let deck = SimpleSpans::new(spans).unwrap();
    let r = 12;
    let basis = deck.modes(r).unwrap();
    let mut union: Vec<f64> = own.concat();
    union.sort_by(f64::total_cmp);
    for j in 0..r {
        // Exactly the spans' own eigen solutions, merged: the same numbers.
        assert_eq!(basis.omega()[j], union[j], "mode {j}");
    }
    // The 32 m span is the softest; the two 25 m spans are equal, so each
    // of their modes comes twice.
    assert_eq!(basis.omega()[0], own[1][0]);
    assert_eq!(basis.omega()[1], own[0][0]);
    assert_eq!(basis.omega()[2], own[0][0]);
    println!(
        "simple spans f [Hz]: {:?}",
        basis
            .frequencies_hz()
            .iter()
            .map(|f| (f * 1e4).round() / 1e4)
            .collect::<Vec<_>>()
    );
    // Each mode lives in one span: ψ is zero in the others.
    let mut s = ShapeSample::EMPTY;
    let (mut psi, mut dpsi) = (vec![0.0; r], vec![0.0; r]);
    assert!(Deck::shape_at_into(&deck, 40.0, 1.0, &mut s));
    basis.contact_vector_into(&s, &mut psi, &mut dpsi);
    let nonzero = psi.iter().filter(|p| p.abs() > 0.0).count();
    let middle = (0..r)
        .filter(|&j| own[1].contains(&basis.omega()[j]))
        .count();
    assert_eq!(
        nonzero, middle,
        "only the middle span's modes move x = 40 m"
    );
    // A probe in span 2 feels nothing from a load in span 1.
    let inf = deck.static_influence(41.0, 0.0).unwrap();
    assert_eq!(inf.deflection_at(&deck, 12.5, 0.0), 0.0);
    assert!(inf.deflection_at(&deck, 41.0, 0.0) < 0.0);
    assert_eq!(deck.x_range(), (0.0, 82.0));
    assert!(!Deck::shape_at_into(&deck, 82.1, 0.0, &mut s));
}

#[test]
fn a_load_in_one_span_lifts_the_next() {
    // Two 40 m spans continuous over the pier, 8 m wide. Beam theory
    // (three-moment equation) for a unit load at midspan of span 1: the
    // pier moment −3Pl/32 lifts the middle of span 2 by w = 3 P l³ / (512 EI).
    let (l, b) = (40.0, 8.0);
    let plate =
        PlateModel::continuous(&[l, l], &[10, 10], b, 4, SECTION, PlateEdges::default()).unwrap();
    let probe = plate.static_influence(1.5 * l, 0.0).unwrap();
    // A unit load spread across the width (Simpson on 9 points), as a beam sees it.
    let n = 8;
    let uplift: f64 = (0..=n)
        .map(|i| {
            let y = -0.5 * b + b * i as f64 / n as f64;
            let w = if i == 0 || i == n {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            w / (3.0 * n as f64) * probe.deflection_at(&plate, 0.5 * l, y)
        })
        .sum();
    let down = probe.deflection_at(&plate, 1.5 * l, 0.0);
    // The plate strip bends like a beam of EI between E h³ b / 12 (free
    // anticlastic curvature) and D b = that / (1 − ν²) (none).
    let ei = SECTION.e * SECTION.thickness.powi(3) * b / 12.0;
    let beam = 3.0 * l.powi(3) / (512.0 * ei);
    // The same with the crate's own beam (cross-check of the formula).
    let bm = BeamModel::new(
        &[l, l],
        20,
        BeamSection {
            ei,
            mass_per_length: 1.0,
        },
        &[Support::Pinned, Support::Roller, Support::Roller],
    )
    .unwrap();
    let beam_fe = bm
        .static_influence(1.5 * l)
        .unwrap()
        .deflection_at(&bm, 0.5 * l);
    println!(
        "uplift at midspan 2 under a unit load at midspan 1: plate {uplift:.4e} m/N, \
         beam 3l³/512EI {beam:.4e} m/N (beam FE {beam_fe:.4e}); own-span deflection {down:.4e} m/N"
    );
    assert!(uplift > 0.0, "the adjacent span must rise");
    assert!((beam_fe - beam).abs() < 1e-9 * beam, "{beam_fe} vs {beam}");
    let ratio = uplift / beam;
    assert!(
        ratio > (1.0 - SECTION.nu * SECTION.nu) - 0.01 && ratio < 1.01,
        "plate / beam = {ratio}"
    );
    // A load at the point itself pushes it down.
    assert!(down < 0.0);
}

#[test]
fn spans_refuse_unmatched_meshes() {
    let e = PlateModel::continuous(&[20.0, 30.0], &[4], 8.0, 2, SECTION, PlateEdges::default());
    assert!(e.is_err());
    let msg = e.err().unwrap().to_string();
    assert!(msg.contains("per span"), "{msg}");
}

#[test]
fn independent_spans_must_share_the_width() {
    let a = PlateModel::new(20.0, 8.0, 4, 2, SECTION, PlateEdges::default()).unwrap();
    let b = PlateModel::new(20.0, 9.0, 4, 2, SECTION, PlateEdges::default()).unwrap();
    let err = SimpleSpans::new(vec![a, b])
        .expect_err("refused")
        .to_string();
    assert!(err.contains("same width") && err.contains("9"), "{err}");
    assert!(SimpleSpans::new(Vec::new()).is_err());
}
