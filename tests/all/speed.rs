//! The fast paths agree with the slow ones: a deck's line segments give the
//! same shape functions as its point samples, and the threaded MCAP sink
//! writes the same bytes on every run of a recording many batches long.

use crate::common;

use vbi::model::deck::{LineSegment, ShapeSample};

/// N_k and ∂N_k/∂x from a segment's cubics at x, by dof.
fn from_segment(seg: &LineSegment, x: f64) -> Vec<(usize, f64, f64)> {
    let xi = (x - seg.x0) / seg.h;
    (0..seg.len)
        .map(|k| {
            let c = seg.coef[k];
            let n = c[0] + xi * (c[1] + xi * (c[2] + xi * c[3]));
            let dn = (c[1] + xi * (2.0 * c[2] + xi * 3.0 * c[3])) / seg.h;
            (seg.dof[k], n, dn)
        })
        .collect()
}

/// Every deck with segments: at points across the deck (element interiors,
/// nodes, ends) the segment reproduces `shape_at_into` to rounding, and is
/// off the deck exactly where the sample is.
#[test]
fn line_segments_reproduce_the_point_shape_functions() {
    for (config, overrides) in [
        ("example1-case1.toml", &[][..]),
        ("two-span-200.toml", &[]),
        ("example2.toml", &[]),
        ("three-span-two-lane.toml", &[]),
        (
            "three-span-two-lane.toml",
            &["bridge.continuity=\"simple-spans\""],
        ),
    ] {
        let (_, sc) = common::scenario(config, overrides);
        let deck = &sc.model.problem.deck;
        let (x0, x1) = deck.x_range();
        let ys: Vec<f64> = match deck.y_range() {
            Some((a, b)) => vec![a, 0.37 * a + 0.63 * b, 0.5 * (a + b), b],
            None => vec![0.0],
        };
        let (mut seg, mut sample) = (LineSegment::EMPTY, ShapeSample::EMPTY);
        let mut checked = 0;
        for &y in &ys {
            for i in 0..=997 {
                let x = x0 - 0.01 * (x1 - x0) + 1.02 * (x1 - x0) * i as f64 / 997.0;
                let on = deck.shape_at_into(x, y, &mut sample);
                let hit = deck.line_segment_into(x, y, &mut seg);
                assert_eq!(hit, Some(on), "{config}: on-deck flag at ({x}, {y})");
                if !on {
                    continue;
                }
                assert!(seg.x0 <= x + 1e-12 && x <= seg.x0 + seg.h + 1e-12);
                let got = from_segment(&seg, x);
                assert_eq!(got.len(), sample.len, "{config}: dofs at ({x}, {y})");
                for (k, (dof, n, dn)) in got.iter().enumerate() {
                    assert_eq!(*dof, sample.dof[k]);
                    // Values ≤ ~1 (or ~h for slope dofs): 1e-12 is rounding.
                    let scale = 1.0 + seg.h;
                    assert!((n - sample.n[k]).abs() < 1e-12 * scale, "{config}: N");
                    assert!(
                        (dn - sample.dn_dx[k]).abs() < 1e-11 * scale / seg.h,
                        "{config}: dN/dx {dn} vs {}",
                        sample.dn_dx[k]
                    );
                }
                checked += 1;
            }
        }
        assert!(checked > 900, "{config}: {checked} points on the deck");
    }
}

/// A run of ~200 sink batches and several zstd chunks, recorded twice
/// through the writer thread: the same bytes.
#[test]
fn a_long_threaded_recording_is_byte_identical_run_to_run() {
    let dir = common::scratch("speed-threaded");
    let (loaded, sc) = common::scenario("example1-case2.toml", &["solver.dt=1e-5"]);
    let mut files = Vec::new();
    for i in 0..2 {
        let out = dir.join(format!("run{i}.mcap"));
        let opts = vbi::run::RunOptions::new(&out);
        vbi::run::execute(&sc, &loaded, &opts).expect("run");
        files.push(std::fs::read(&out).expect("read"));
    }
    assert!(files[0].len() > 4_000_000, "{} bytes", files[0].len());
    assert!(files[0] == files[1], "two runs wrote different bytes");
}
