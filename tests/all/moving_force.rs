//! A constant force crossing an undamped simply supported beam against the
//! closed-form modal series (Frýba; tests/common/fryba.rs).

use crate::common;

use common::fryba::{midspan as closed_form_midspan, EI, L, P};

#[test]
fn midspan_history_and_daf_match_the_modal_series() {
    let static_mid = P * L.powi(3) / (48.0 * EI);
    println!("speed [m/s]  DAF vbi   DAF series  rel. diff   max history error / max|w|");
    for speed in [10.0, 40.0, 80.0] {
        let (_, mut sc) = common::scenario(
            "moving-force.toml",
            &[&format!("vehicles.0.speed={speed}"), "solver.tail=0"],
        );
        // Fine step (a tenth of the stable limit) so the comparison sees the
        // spatial model, not time-step error.
        sc.dt = sc.stability.dt_max / 10.0;
        sc.steps = (sc.model.crossing_time / sc.dt).floor() as u64;
        let h = vbi::run::midspan_history(&sc).expect("run");
        let mut max_err: f64 = 0.0;
        let mut max_ref: f64 = 0.0;
        for (t, w) in h.time.iter().zip(&h.displacement) {
            let exact = -closed_form_midspan(speed, *t, 400);
            max_err = max_err.max((w - exact).abs());
            max_ref = max_ref.max(exact.abs());
        }
        let daf = h.peaks.max_dynamic / static_mid;
        let daf_ref = max_ref / static_mid;
        let rel = (daf - daf_ref).abs() / daf_ref;
        println!(
            "{speed:>10}  {daf:>8.5}  {daf_ref:>10.5}  {rel:>9.2e}   {:.2e}",
            max_err / max_ref
        );
        // 0.5 %: the bar; 10 modes of a 20-element beam are far inside it.
        assert!(rel < 5e-3, "DAF {daf} vs series {daf_ref}");
        assert!(
            max_err / max_ref < 5e-3,
            "history error {max_err} of {max_ref}"
        );
        // The static reference is the full-stiffness influence line: at
        // midspan it is exactly P L³/48EI.
        let static_peak = h.peaks.max_static;
        assert!((static_peak - static_mid).abs() < 1e-3 * static_mid);
    }
}
