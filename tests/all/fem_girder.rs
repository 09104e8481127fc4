//! The shell-on-girders bridge (`[bridge] type = "girder"`, configs/two-girder.toml):
//! the composite first bending frequency against the transformed-section
//! closed form with the offset's parallel-axis term, a torsion mode, the
//! continuous two-span variant, and a coupled run of the seven-dof car in an
//! off-centre lane through the public API.

use crate::common;

use std::f64::consts::PI;
use vbi::model::bridge::fem::{girder_bridge, FemBridge, FrameSection, GirderLayout, ShellSection};
use vbi::model::deck::ShapeSample;

const CONFIG: &str = "two-girder.toml";

/// The values of configs/two-girder.toml (sources cited there).
fn layout(spans: Vec<f64>) -> GirderLayout {
    GirderLayout {
        spans,
        width: 10.0,
        elements_per_span: 40,
        elements_y: 10,
        deck: ShellSection {
            e: 3.4e10,
            nu: 0.2,
            thickness: 0.25,
            density: 2500.0,
        },
        girders_y: vec![-3.0, 3.0],
        girder: FrameSection {
            e: 2.1e11,
            g: 8.1e10,
            area: 0.0942,
            iy: 0.0428,
            iz: 0.00285,
            j: 5.0e-5,
            density: 7850.0,
        },
        offset: 1.054,
    }
}

/// Composite beam theory: EI of the transformed section (slab E_c b t at
/// z = 0, k girders E_s A_s at z = −d, about the elastic neutral axis) and
/// the mass per length; returns (EI [N m²], m [kg/m], EI without composite action).
fn composite(l: &GirderLayout) -> (f64, f64, f64) {
    let (d, g) = (l.deck, l.girder);
    let k = l.girders_y.len() as f64;
    let ea_d = d.e * l.width * d.thickness;
    let ea_g = k * g.e * g.area;
    let z_na = -ea_g * l.offset / (ea_d + ea_g);
    let own = d.e * l.width * d.thickness.powi(3) / 12.0 + k * g.e * g.iy;
    let ei = own + ea_d * z_na * z_na + ea_g * (l.offset + z_na).powi(2);
    let m = d.density * l.width * d.thickness + k * g.density * g.area;
    (ei, m, own)
}

/// w of mode j at (x, y) on the deck.
fn w_at(b: &FemBridge, basis: &vbi::model::modal::ModalBasis, j: usize, x: f64, y: f64) -> f64 {
    let mut s = ShapeSample::EMPTY;
    assert!(b.deck.shape_at_into(x, y, &mut s));
    (0..s.len)
        .map(|k| s.n[k] * basis.phi_row(s.dof[k])[j])
        .sum()
}

#[test]
fn composite_bending_frequency_and_a_torsion_mode() {
    let l = layout(vec![40.0]);
    let bridge = girder_bridge(&l).unwrap();
    bridge.model.check_positive_definite().unwrap();
    let basis = bridge.model.modes(6).unwrap();
    let (ei, m, ei_bare) = composite(&l);
    let span = l.spans[0];
    let f_closed = (PI / span).powi(2) * (ei / m).sqrt() / (2.0 * PI);
    let f_bare = (PI / span).powi(2) * (ei_bare / m).sqrt() / (2.0 * PI);
    let f = basis.frequencies_hz();
    println!("free dofs {}", bridge.model.free_dof_count());
    println!("modes [Hz]: {f:.4?}");
    // Classify by the deck's w at midspan over the girders.
    let mut kinds = Vec::new();
    for j in 0..6 {
        let (wl, wr) = (
            w_at(&bridge, &basis, j, 0.5 * span, 3.0),
            w_at(&bridge, &basis, j, 0.5 * span, -3.0),
        );
        let sym = (wl - wr).abs() / (wl.abs() + wr.abs()).max(1e-300);
        let anti = (wl + wr).abs() / (wl.abs() + wr.abs()).max(1e-300);
        kinds.push((sym, anti, wl));
        println!(
            "mode {}: w(L/2, +3) = {wl:+.3e}, w(L/2, −3) = {wr:+.3e}",
            j + 1
        );
    }
    let e = (f[0] - f_closed) / f_closed;
    println!(
        "f1 = {:.4} Hz; composite closed form {f_closed:.4} Hz (rel. err {e:+.2e}); \
         without composite action {f_bare:.4} Hz",
        f[0]
    );
    // Mode 1 is the symmetric vertical bending mode ...
    assert!(kinds[0].0 < 1e-8, "mode 1 not symmetric: {:?}", kinds[0]);
    // ... below plane-section composite theory (which forbids shear lag in
    // the 10 m slab and the slab's transverse flexibility), by less than 2 %:
    // the whole width is effective by EN 1994-2 5.4.1.2 (b_e = L/8 = 5 m ≥ the
    // 3 m half-spacing and the 2 m cantilever), so shear lag is slight.
    assert!(e < 0.0 && e > -0.02, "f1 {} vs {f_closed}: {e:e}", f[0]);
    // Without the offset's parallel-axis terms the frequency would be 38 % lower.
    assert!(f_bare < 0.7 * f[0]);
    // A torsion mode: the two girders move in opposition.
    let torsion = (0..6).find(|&j| kinds[j].1 < 1e-8 && kinds[j].2.abs() > 1e-6);
    println!("torsion mode: {:?}", torsion.map(|j| (j + 1, f[j])));
    assert_eq!(torsion, Some(1), "the second mode is the torsion mode");
}

#[test]
fn two_equal_continuous_spans_keep_the_simple_span_frequency() {
    // For a continuous beam of two equal spans, mode 1 is antisymmetric with
    // zero moment over the pier, so it equals the simple span's f1 exactly in
    // beam theory; in 3-D the pier line is held (w = 0 across by antisymmetry)
    // where the abutments hold only the bearings, a small difference.
    let mut one = layout(vec![30.0]);
    one.elements_per_span = 20;
    let mut two = layout(vec![30.0, 30.0]);
    two.elements_per_span = 20;
    let f1 = girder_bridge(&one)
        .unwrap()
        .model
        .modes(1)
        .unwrap()
        .frequencies_hz()[0];
    let b2 = girder_bridge(&two).unwrap();
    let basis = b2.model.modes(2).unwrap();
    let f2 = basis.frequencies_hz();
    let anti = w_at(&b2, &basis, 0, 15.0, 0.0) + w_at(&b2, &basis, 0, 45.0, 0.0);
    println!(
        "simple span f1 = {f1:.4} Hz; two spans f1 = {:.4}, f2 = {:.4} Hz",
        f2[0], f2[1]
    );
    // Mode 1 of the two spans is antisymmetric about the pier, up to the
    // fixed abutment at x = 0 (u held there, free at x = 2L), which the
    // mirror image does not share: the deck's longitudinal inertia, reacted
    // at deck level above the neutral axis, tilts the balance (measured 5e-3) ...
    let rel = anti.abs() / w_at(&b2, &basis, 0, 15.0, 0.0).abs();
    println!("antisymmetry defect {rel:.2e}");
    assert!(rel < 1e-2, "{anti:e}");
    // ... at the simple span's frequency within 0.5 % (the pier-line effect above).
    assert!((f2[0] - f1).abs() / f1 < 5e-3, "{} vs {f1}", f2[0]);
}

#[test]
fn car_in_an_off_centre_lane_crosses_the_two_girder_bridge() {
    let (_, sc) = common::scenario(CONFIG, &[]);
    let t = std::time::Instant::now();
    let hist = vbi::run::midspan_history(&sc).expect("run");
    let peaks = hist.peaks;
    let impact = peaks.impact_factor();
    // Closed-form bracket of the static centre deflection: composite beam
    // theory under the car's wheel loads, P a (3L² − 4a²)/48EI per wheel.
    let (ei, _, _) = composite(&layout(vec![40.0]));
    let run = &sc.model.problem.traffic[0];
    let loads = run.vehicle.static_wheel_loads();
    let l = 40.0;
    let beam = (0..=4000)
        .map(|k| {
            let x = -3.0 + 46.0 * k as f64 / 4000.0;
            loads
                .iter()
                .zip(&run.vehicle.contacts)
                .map(|(p, c)| {
                    let a = (x + c.offset).clamp(0.0, l);
                    let a = a.min(l - a);
                    p * a * (3.0 * l * l - 4.0 * a * a) / (48.0 * ei)
                })
                .sum::<f64>()
        })
        .fold(0.0, f64::max);
    println!(
        "{} steps of {:.2e} s in {:.2} s; max |w_c| dynamic {:.4} mm, static {:.4} mm \
         (composite beam {:.4} mm), impact factor {impact:.4}",
        sc.steps,
        sc.dt,
        t.elapsed().as_secs_f64(),
        1e3 * peaks.max_dynamic,
        1e3 * peaks.max_static,
        1e3 * beam
    );
    assert!(peaks.max_dynamic.is_finite() && peaks.max_dynamic > 0.0);
    // The FE deck is softer than plane-section beam theory (shear lag, slab
    // bending between the girders under the wheels), and not by more than a
    // quarter for a 1.5 m track between girders 6 m apart.
    assert!(peaks.max_static > beam && peaks.max_static < 1.25 * beam);
    // A light car at 25 m/s on a smooth deck: a small dynamic amplification.
    assert!(impact > 1.0 && impact < 1.3, "impact {impact}");
}

#[test]
fn single_girder_on_fork_bearings_and_layout_errors() {
    // One central open plate girder under the 10 m slab: fork bearings (θx
    // held) keep the deck from spinning about it, but its Saint-Venant
    // stiffness GJ is tiny, so the first mode is torsion (antisymmetric in y)
    // and the composite bending mode comes after it.
    let mut one = layout(vec![40.0]);
    one.girders_y = vec![0.0];
    one.elements_per_span = 20;
    let b = girder_bridge(&one).unwrap();
    let basis = b.model.modes(4).unwrap();
    let f = basis.frequencies_hz();
    let (ei, m, _) = composite(&one);
    let closed = (PI / 40.0).powi(2) * (ei / m).sqrt() / (2.0 * PI);
    let sym = |j: usize| {
        let (l, r) = (
            w_at(&b, &basis, j, 20.0, 4.0),
            w_at(&b, &basis, j, 20.0, -4.0),
        );
        (l - r).abs() < 1e-6 * (l.abs() + r.abs())
    };
    let anti = |j: usize| {
        let (l, r) = (
            w_at(&b, &basis, j, 20.0, 4.0),
            w_at(&b, &basis, j, 20.0, -4.0),
        );
        (l + r).abs() < 1e-6 * (l.abs() + r.abs())
    };
    let bending = (0..4).find(|&j| sym(j)).expect("a symmetric mode");
    println!(
        "single girder: f = {f:.4?} Hz; mode 1 antisymmetric: {}; bending mode {} at {:.4} Hz, \
         composite closed form {closed:.4} Hz",
        anti(0),
        bending + 1,
        f[bending]
    );
    assert!(anti(0), "mode 1 is torsion");
    // Shear lag is stronger with one girder under 5 m of slab each side
    // (EN 1994-2: b_e = L/8 = 5 m per side, at the limit of full width):
    // below the plane-section value, by less than 5 %.
    let e = (f[bending] - closed) / closed;
    println!("rel. err {e:+.2e}");
    assert!(e < 0.0 && e > -0.05, "{e}");
    // A girder between node lines is refused with the fix in the message.
    let mut off = layout(vec![40.0]);
    off.girders_y = vec![-3.3, 3.0];
    let err = girder_bridge(&off).unwrap_err().to_string();
    assert!(
        err.contains("girders.y") && err.contains("elements_y"),
        "{err}"
    );
}

#[test]
fn girder_config_errors_name_the_key() {
    let dir = common::scratch("girder_config_errors");
    let text = std::fs::read_to_string(common::config_path(CONFIG)).expect("read config");
    let cases = [
        ("lane = -1.75", "lane = -4.5", "vehicles.0.lane"),
        ("y = [-3.0, 3.0]", "y = [-3.3, 3.0]", "bridge"),
        ("Iy = 0.0428", "Iy = -0.0428", "bridge.girders.Iy"),
        (
            "offset = 1.054",
            "offset = 1.054\nofset = 1.0",
            "bridge.girders.ofset",
        ),
    ];
    for (from, to, key) in cases {
        assert!(text.contains(from), "{from}");
        let path = common::write_config(&dir, "bad.toml", &text.replacen(from, to, 1));
        let loaded = vbi::config::load(&path, &[]).expect("valid TOML");
        let err = match vbi::config::build_model(&loaded) {
            Ok(_) => panic!("`{to}` was accepted"),
            Err(e) => e.to_string(),
        };
        println!("{err}");
        assert!(err.contains(&format!("`{key}`")), "{to}: {err}");
    }
}
