//! `vbi spectrum` and drive-by identification, against closed forms:
//!
//! - Yang, Lin & Yau (J. Sound Vib. 272, 2004): a sprung mass crossing a
//!   simply supported beam at a small mass ratio, without roughness. Under
//!   the moving-load approximation the contact point moves as
//!   u_c = Y(t) sin ω_d t, Y the first-mode response to the moving weight,
//!   so the vehicle acceleration is a sum of cosines at 2ω_d (driving,
//!   v/L in Hz), ω_b ∓ ω_d (the bridge frequency shifted by v/(2L)) and
//!   ω_v (the vehicle's own frequency) with amplitudes in closed form.
//! - The bridge frequency identified from the shipped slow crossing
//!   `configs/drive-by.toml` against `vbi modes`.
//! - Parseval: Σ PSD Δf against the windowed mean square.
//! - Every flag of `vbi spectrum` run on the binary.

use crate::common;

use std::collections::BTreeSet;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;
use vbi::mcap_read::Recording;
use vbi::replay::flatten::message_descriptor;
use vbi::replay::{FieldTable, Flattener};

fn vbi(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_vbi"))
        .args(args)
        .output()
        .expect("run vbi")
}

fn ok(o: &Output) -> String {
    assert!(
        o.status.success(),
        "vbi failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Runs `config` with `sets` into `dir/name.mcap`.
fn record(dir: &Path, name: &str, config: &Path, sets: &[&str]) -> PathBuf {
    let out = dir.join(format!("{name}.mcap"));
    let mut args = vec![
        "run",
        config.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "-q",
    ];
    for s in sets {
        args.push("--set");
        args.push(s);
    }
    ok(&vbi(&args));
    out
}

fn spectrum_json(rec: &Path, extra: &[&str]) -> Value {
    let mut args = vec!["spectrum", rec.to_str().unwrap(), "--json"];
    args.extend_from_slice(extra);
    serde_json::from_str(&ok(&vbi(&args))).expect("JSON")
}

fn f(v: &Value) -> f64 {
    v.as_f64().expect("number")
}

/// (frequency, value, prominence) of a field's peaks.
fn peaks(field: &Value) -> Vec<(f64, f64, f64)> {
    field["peaks"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| (f(&p["frequency_hz"]), f(&p["value"]), f(&p["prominence"])))
        .collect()
}

/// The peak nearest `target` [Hz].
fn nearest(peaks: &[(f64, f64, f64)], target: f64) -> (f64, f64, f64) {
    *peaks
        .iter()
        .min_by(|a, b| (a.0 - target).abs().total_cmp(&(b.0 - target).abs()))
        .expect("a peak")
}

/// Log times [s] and the values of `field` on `topic`, read back with the
/// replay reader.
fn series(rec: &Path, topic: &str, field: &str) -> (Vec<f64>, Vec<f64>) {
    let recording = Recording::open(rec).unwrap();
    let channel = recording
        .channels()
        .values()
        .find(|c| c.topic == topic)
        .unwrap()
        .clone();
    let descriptor = message_descriptor(recording.schema(channel.schema_id).unwrap()).unwrap();
    let mut flattener = Flattener::new(descriptor, 0, false);
    let mut table = FieldTable::new(Vec::new());
    let mut stream = recording
        .messages(Some(BTreeSet::from([channel.id])))
        .unwrap();
    let (mut t, mut x) = (Vec::new(), Vec::new());
    while let Some(m) = stream.next_message().unwrap() {
        let row = flattener.flatten(m.data, &mut table).unwrap();
        let column = (0..table.len())
            .find(|&i| table.name(i) == Some(field))
            .unwrap();
        t.push(m.log_time as f64 * 1e-9);
        x.push(row[column].unwrap());
    }
    (t, x)
}

/// The closed form of Yang, Lin & Yau (2004) for a sprung mass m_v, k_v
/// crossing a simple beam (first mode, EI, m, L) at speed v from rest:
/// the cosines (amplitude [m/s²], ω [rad/s]) of the vehicle acceleration.
struct Yang {
    terms: Vec<(f64, f64)>,
}

impl Yang {
    fn new(ei: f64, m: f64, l: f64, m_v: f64, k_v: f64, v: f64) -> Self {
        let g = 9.81;
        let w_b = (PI / l).powi(2) * (ei / m).sqrt();
        let w_d = PI * v / l;
        let w_v = (k_v / m_v).sqrt();
        let s = w_d / w_b;
        // Y(t) = −a [sin ω_d t − S sin ω_b t], a = (2P/mL)/(ω_b² − ω_d²), P = m_v g.
        let a = 2.0 * m_v * g / (m * l) / (w_b * w_b - w_d * w_d);
        // u_c = Y sin ω_d t as cosines (amplitude, ω).
        let contact = [
            (-a / 2.0, 0.0),
            (a / 2.0, 2.0 * w_d),
            (a * s / 2.0, w_b - w_d),
            (-a * s / 2.0, w_b + w_d),
        ];
        // q̈ + ω_v² q = ω_v² u_c from rest: particular cosines plus C cos ω_v t.
        let h = |w: f64| w_v * w_v / (w_v * w_v - w * w);
        let c: f64 = -contact.iter().map(|(ai, wi)| ai * h(*wi)).sum::<f64>();
        let mut terms: Vec<(f64, f64)> = contact[1..]
            .iter()
            .map(|(ai, wi)| (-wi * wi * ai * h(*wi), *wi))
            .collect();
        terms.push((-w_v * w_v * c, w_v));
        Self { terms }
    }

    fn acceleration(&self, t: f64) -> f64 {
        self.terms.iter().map(|(a, w)| a * (w * t).cos()).sum()
    }
}

/// Least-squares cosine and sine coefficients of `x(t)` at the angular
/// frequencies `w` (normal equations, nalgebra).
fn fit(t: &[f64], x: &[f64], w: &[f64]) -> (Vec<f64>, Vec<f64>, f64) {
    let n = 2 * w.len();
    let basis = |tk: f64, j: usize| {
        let wj = w[j / 2];
        if j.is_multiple_of(2) {
            (wj * tk).cos()
        } else {
            (wj * tk).sin()
        }
    };
    let mut a = nalgebra::DMatrix::<f64>::zeros(n, n);
    let mut b = nalgebra::DVector::<f64>::zeros(n);
    for (&tk, &xk) in t.iter().zip(x) {
        for i in 0..n {
            b[i] += basis(tk, i) * xk;
            for j in 0..n {
                a[(i, j)] += basis(tk, i) * basis(tk, j);
            }
        }
    }
    let c = a.lu().solve(&b).expect("solvable");
    let residual = t
        .iter()
        .zip(x)
        .map(|(&tk, &xk)| {
            let model: f64 = (0..n).map(|j| c[j] * basis(tk, j)).sum();
            (xk - model).powi(2)
        })
        .sum::<f64>()
        .sqrt()
        / x.iter().map(|v| v * v).sum::<f64>().sqrt();
    let cos = (0..w.len()).map(|j| c[2 * j]).collect();
    let sin = (0..w.len()).map(|j| c[2 * j + 1]).collect();
    (cos, sin, residual)
}

const EI: f64 = 4.8125e9;
const M: f64 = 2303.0;
const L: f64 = 25.0;

/// A beam of the drive-by config's deck, one mode, crossed by a sprung
/// mass of mass ratio 1/1000 at `v`.
fn yang_config(dir: &Path, v: f64, m_v: f64, k_v: f64) -> PathBuf {
    common::write_config(
        dir,
        "yang.toml",
        &format!(
            r#"
[bridge]
spans = [{L}]
elements_per_span = 20
modes = 1
EI = {EI}
mass_per_length = {M}

[[vehicles]]
type = "custom"
speed = {v}
dofs = ["body"]
mass = [[{m_v}]]
stiffness = [[0.0]]
contacts = [{{ ell = [1.0], kt = {k_v} }}]

# One mode and a soft vehicle would allow dt ≈ 0.07 s, where central
# differences distort the 3.6 Hz line (ω dt ≈ 1.6): a fine step instead.
[solver]
dt = 1.0e-3
"#
        ),
    )
}

#[test]
fn yang_closed_form_lines_of_the_vehicle_response() {
    let dir = common::scratch("spectrum-yang");
    let f_v = 2.075;
    for v in [2.0, 10.0] {
        // The closed form neglects the vehicle's effect on the bridge, an
        // O(μ) error (μ = m_v/(mL)): it must fall with μ.
        let mut worst = Vec::new();
        for mu in [1e-3, 1e-4] {
            let m_v = mu * M * L;
            let k_v = m_v * (2.0 * PI * f_v).powi(2);
            let cfg = yang_config(&dir, v, m_v, k_v);
            let rec = record(&dir, &format!("yang-{v}-{mu}"), &cfg, &[]);
            let yang = Yang::new(EI, M, L, m_v, k_v, v);
            // The simulated body acceleration against the closed form, component by component.
            let (t, x) = series(&rec, "/vehicles/0/state", "z_ddot[0]");
            let w: Vec<f64> = yang.terms.iter().map(|p| p.1).collect();
            let (cos, sin, residual) = fit(&t, &x, &w);
            let norm = |g: &dyn Fn(f64, f64) -> f64| {
                t.iter()
                    .zip(&x)
                    .map(|(&tk, &xk)| g(tk, xk).powi(2))
                    .sum::<f64>()
                    .sqrt()
            };
            let rel =
                norm(&|tk, xk| xk - yang.acceleration(tk)) / norm(&|tk, _| yang.acceleration(tk));
            println!(
                "v = {v} m/s, μ = {mu:.0e}: ‖a_sim − a_Yang‖/‖a_Yang‖ = {rel:.3e}, residual of the 4-line fit {residual:.3e}"
            );
            let names = ["2ω_d (v/L)", "ω_b − ω_d", "ω_b + ω_d", "ω_v"];
            let mut e_max = 0.0f64;
            for (j, name) in names.iter().enumerate() {
                let exact = yang.terms[j].0;
                let e = (cos[j] - exact).abs() / exact.abs();
                e_max = e_max.max(e);
                println!(
                    "  {name:>10} at {:.4} Hz: closed form {exact:+.4e} m/s², fitted cos {:+.4e} (rel. err {e:.2e}), sin {:+.2e}",
                    w[j] / (2.0 * PI),
                    cos[j],
                    sin[j]
                );
            }
            worst.push(e_max);
            if mu > 5e-4 {
                continue;
            }
            // The spectrum's peaks, each within one bin of resolution 1/T.
            let j = spectrum_json(
                &rec,
                &[
                    "--topic",
                    "/vehicles/0/state",
                    "--field",
                    "z_ddot[0]",
                    "--while",
                    "on-bridge",
                    "--window",
                    "none",
                    "--pad",
                    "16",
                    "--fmax",
                    "6",
                    "--peaks",
                    "12",
                ],
            );
            let field = &j["fields"][0];
            let p = peaks(field);
            let res = f(&field["resolution_hz"]);
            let r = &j["references"];
            let f_b = f(&r["bridge_hz"][0]);
            let f_v = f(&r["vehicle_hz"][0]);
            let shift = f(&r["shift_hz"]);
            let driving = f(&r["driving_hz"]);
            assert!(
                (shift - v / (2.0 * L)).abs() < 1e-3 * shift,
                "v/(2L) {shift}"
            );
            println!(
                "  spectrum (rectangular window): 1/T = {res:.4} Hz; peak frequencies {:.4?} Hz",
                p.iter().map(|q| q.0).collect::<Vec<_>>()
            );
            for (name, target) in [
                ("v/L", driving),
                ("f_v", f_v),
                ("f_b − v/(2L)", f_b - shift),
                ("f_b + v/(2L)", f_b + shift),
            ] {
                let near = nearest(&p, target);
                println!(
                    "  {name:>12} = {target:.4} Hz: peak at {:.4} Hz ({:+.2} × 1/T)",
                    near.0,
                    (near.0 - target) / res
                );
                assert!((near.0 - target).abs() <= res, "{name}");
            }
        }
        println!(
            "  worst component error: μ = 1e-3 {:.2e}, μ = 1e-4 {:.2e}",
            worst[0], worst[1]
        );
        // Linear in μ: a tenth of μ, well under a fifth of the error; and
        // under 1 % at μ = 1e-4 (dt = 1 ms adds ~1e-5).
        assert!(worst[1] < 0.2 * worst[0] && worst[1] < 0.01, "{worst:?}");
    }
}

/// `vbi modes CONFIG`: the bridge frequencies it prints [Hz].
fn modes(config: &Path, sets: &[&str]) -> Vec<f64> {
    let mut args = vec!["modes", config.to_str().unwrap()];
    for s in sets {
        args.push("--set");
        args.push(s);
    }
    let out = ok(&vbi(&args));
    out.lines()
        .skip_while(|l| !l.contains("f [Hz]"))
        .skip(1)
        .take_while(|l| !l.trim().is_empty())
        .map(|l| l.split_whitespace().nth(1).unwrap().parse().unwrap())
        .collect()
}

const BODY: &str = "/vehicles/0/state.z_ddot[0]";
const DECK: &str = "/vehicles/0/contacts.wheels[0].deck_acceleration";
const ROAD: &str = "/vehicles/0/contacts.wheels[0].road_acceleration";

fn drive_by_spectra(rec: &Path) -> Value {
    spectrum_json(
        rec,
        &[
            "--field",
            BODY,
            "--field",
            DECK,
            "--field",
            ROAD,
            "--while",
            "on-bridge",
            "--pad",
            "8",
            "--peaks",
            "20",
        ],
    )
}

#[test]
fn bridge_frequency_from_the_shipped_slow_crossing() {
    let dir = common::scratch("spectrum-drive-by");
    let config = common::config_path("drive-by.toml");
    let f_modes = modes(&config, &[])[0];
    let rec = record(&dir, "smooth", &config, &[]);
    let j = drive_by_spectra(&rec);
    let r = &j["references"];
    // `vbi modes` prints 6 decimals.
    assert!(
        (f(&r["bridge_hz"][0]) - f_modes).abs() < 1e-6,
        "summary = vbi modes"
    );
    assert!((f(&r["speed"]) - 2.0).abs() < 1e-9);
    for (k, name) in [(0, "body"), (1, "contact point")] {
        let field = &j["fields"][k];
        let p = peaks(field);
        // The most prominent peak of the smooth crossing is the bridge's.
        let top = p[0];
        let err = (top.0 - f_modes) / f_modes;
        println!(
            "{name}: identified f_b = {:.4} Hz, vbi modes {f_modes:.4} Hz, error {:+.3} % (1/T = {:.4} Hz)",
            top.0,
            100.0 * err,
            f(&field["resolution_hz"])
        );
        assert!(err.abs() < 0.01, "{name}: {err}");
        assert!(f(&field["parseval_error"]) < 1e-12);
    }
}

#[test]
fn iso_class_a_roughness_body_loses_the_bridge_peak() {
    let dir = common::scratch("spectrum-rough");
    let config = common::config_path("drive-by.toml");
    let f_b = modes(&config, &[])[0];
    let seeds = 1..=8;
    // How often each response's most prominent peak identifies f_b, i.e.
    // lies within one resolution 1/T of it (the criterion of the smooth
    // closed-form test).
    let mut found = [0usize; 3];
    let mut errors: [Vec<f64>; 3] = Default::default();
    for seed in seeds.clone() {
        let seed_set = format!("roughness.seed={seed}");
        let rec = record(
            &dir,
            &format!("rough-{seed}"),
            &config,
            &["roughness.kind=iso", "roughness.class=A", &seed_set],
        );
        let j = drive_by_spectra(&rec);
        let f_v = f(&j["references"]["vehicle_hz"][0]);
        let mut row = format!("seed {seed}:");
        for (k, name) in ["body", "deck", "road"].iter().enumerate() {
            let field = &j["fields"][k];
            let res = f(&field["resolution_hz"]);
            let p = peaks(field);
            let top = p[0].0;
            // Rank (by prominence) of the first peak within 1/T of f_b.
            let rank = p.iter().position(|q| (q.0 - f_b).abs() <= res);
            if (top - f_b).abs() <= res {
                found[k] += 1;
                errors[k].push(100.0 * (top - f_b) / f_b);
            }
            // The spectrum's largest value within ±1/T of f_b against its maximum.
            let freq = field["frequency_hz"].as_array().unwrap();
            let vals = field["values"].as_array().unwrap();
            let (mut near, mut all) = (0.0f64, 0.0f64);
            for (fr, v) in freq.iter().zip(vals) {
                all = all.max(f(v));
                if (f(fr) - f_b).abs() <= res {
                    near = near.max(f(v));
                }
            }
            row += &format!(
                "  {name}: top {top:.3} Hz, f_b peak rank {}, PSD near f_b / max {:.1e};",
                rank.map_or("-".to_string(), |r| (r + 1).to_string()),
                near / all
            );
            if k == 0 {
                // The body's spectrum is the vehicle's own line, within 1/T.
                assert!((top - f_v).abs() <= res, "seed {seed}: body top {top}");
            }
        }
        println!("{row}");
    }
    for (k, name) in ["body", "deck contact", "road contact"].iter().enumerate() {
        println!(
            "{name}: top peak within 1/T of f_b in {} / 8 seeds, errors {:.2?} %",
            found[k], errors[k]
        );
    }
    assert_eq!(
        found[0], 0,
        "the body keeps no bridge peak on a class A road"
    );
    assert_eq!(found[2], 0, "the road under the tyre is roughness");
    assert!(
        found[1] > 4,
        "the deck contact point recovers f_b in most seeds"
    );
}

#[test]
fn parseval_to_round_off() {
    let dir = common::scratch("spectrum-parseval");
    let rec = record(
        &dir,
        "p",
        &common::config_path("drive-by.toml"),
        &["roughness.kind=iso", "roughness.class=A"],
    );
    for window in ["hann", "none"] {
        for extra in [vec![], vec!["--segment", "3"], vec!["--pad", "5"]] {
            let mut args = vec!["--field", BODY, "--field", DECK, "--window", window];
            args.extend(extra.iter().copied());
            let j = spectrum_json(&rec, &args);
            for field in j["fields"].as_array().unwrap() {
                let e = f(&field["parseval_error"]);
                println!(
                    "{window} {extra:?} {}: Σ PSD Δf = {:.9e}, mean square {:.9e}, rel. {e:.1e}",
                    field["field"],
                    f(&field["parseval_sum"]),
                    f(&field["mean_square"])
                );
                assert!(e < 1e-12, "{e}");
            }
        }
    }
}

#[test]
fn every_flag_changes_the_output() {
    let dir = common::scratch("spectrum-flags");
    let rec = record(
        &dir,
        "f",
        &common::config_path("drive-by.toml"),
        &["solver.tail=2.0"],
    );
    let base = spectrum_json(
        &rec,
        &["--topic", "/vehicles/0/state", "--field", "z_ddot[0]"],
    );
    let b = &base["fields"][0];
    assert_eq!(f(&b["segments"]), 1.0);
    assert_eq!(b["window"], "hann");
    assert_eq!(b["scale"], "psd");
    // --while on-bridge: fewer samples (the 2 s tail is cut), t_end at the exit.
    let on = spectrum_json(&rec, &["--field", BODY, "--while", "on-bridge"]);
    let o = &on["fields"][0];
    assert!(f(&o["samples"]) < f(&b["samples"]));
    assert!((f(&o["t_end"]) - 12.5).abs() < 0.01, "{}", o["t_end"]);
    assert!((f(&b["t_end"]) - 14.5).abs() < 0.01, "{}", b["t_end"]);
    // --window none: noise bandwidth 1 bin instead of 1.5.
    let none = spectrum_json(&rec, &["--field", BODY, "--window", "none"]);
    let n = &none["fields"][0];
    assert_eq!(n["window"], "none");
    assert!((f(&n["noise_bandwidth_hz"]) / f(&n["resolution_hz"]) - 1.0).abs() < 1e-12);
    assert!((f(&b["noise_bandwidth_hz"]) / f(&b["resolution_hz"]) - 1.5).abs() < 1e-3);
    // --segment 2: several 50 %-overlapping segments, resolution 0.5 Hz.
    let seg = spectrum_json(&rec, &["--field", BODY, "--segment", "2"]);
    let s = &seg["fields"][0];
    assert!(f(&s["segments"]) >= 13.0, "{}", s["segments"]);
    assert!((f(&s["resolution_hz"]) - 0.5).abs() < 1e-3);
    // --pad 4: four times the bins, same resolution.
    let pad = spectrum_json(&rec, &["--field", BODY, "--pad", "4"]);
    let p = &pad["fields"][0];
    assert_eq!(f(&p["nfft"]), 4.0 * f(&b["nfft"]));
    assert_eq!(f(&p["resolution_hz"]), f(&b["resolution_hz"]));
    // --scale amplitude: the amplitude of the vehicle line, not its PSD.
    let amp = spectrum_json(&rec, &["--field", BODY, "--scale", "amplitude"]);
    assert_eq!(amp["fields"][0]["scale"], "amplitude");
    assert_ne!(amp["fields"][0]["values"], b["values"]);
    // --fmax and --peaks.
    let lim = spectrum_json(&rec, &["--field", BODY, "--fmax", "1.0", "--peaks", "2"]);
    let l = &lim["fields"][0];
    let freqs = l["frequency_hz"].as_array().unwrap();
    assert!(f(freqs.last().unwrap()) <= 1.0);
    assert!(l["peaks"].as_array().unwrap().len() <= 2);
    assert!(peaks(l).iter().all(|q| q.0 <= 1.0));
    // The default band: 1.5 × the highest of f_b1 and f_v.
    assert!((f(&base["fmax_hz"]) - 1.5 * f(&base["references"]["bridge_hz"][0])).abs() < 1e-9);
    // Without --json: a table with the resolution and the Parseval figure.
    let table = ok(&vbi(&["spectrum", rec.to_str().unwrap(), "--field", BODY]));
    assert!(table.contains("resolution 1/T ="), "{table}");
    assert!(table.contains("Parseval"), "{table}");
    // --plot: SVG and PNG.
    for ext in ["svg", "png"] {
        let out = dir.join(format!("s.{ext}"));
        ok(&vbi(&[
            "spectrum",
            rec.to_str().unwrap(),
            "--field",
            BODY,
            "--field",
            DECK,
            "--plot",
            out.to_str().unwrap(),
        ]));
        let bytes = std::fs::read(&out).unwrap();
        if ext == "png" {
            assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
            // Width 1000, height two panels of 380 (IHDR).
            assert_eq!(u32::from_be_bytes(bytes[16..20].try_into().unwrap()), 1000);
            assert_eq!(u32::from_be_bytes(bytes[20..24].try_into().unwrap()), 760);
        } else {
            let text = String::from_utf8(bytes).unwrap();
            assert!(text.contains("frequency f [Hz]") && text.contains("f_b1 = 3.633 Hz"));
        }
    }
}

#[test]
fn decimated_record_drops_the_off_grid_last_step() {
    // 4460 steps, one in 7 recorded: the last step (always recorded) is
    // off the 7-step grid and is left out; the spectrum uses 638 samples
    // at a seventh of the step rate.
    let dir = common::scratch("spectrum-decimated");
    let config = common::config_path("drive-by.toml");
    let full = record(&dir, "full", &config, &[]);
    let rec = record(&dir, "every7", &config, &["solver.record_every=7"]);
    let a = &spectrum_json(&full, &["--field", BODY])["fields"][0];
    let b = &spectrum_json(&rec, &["--field", BODY])["fields"][0];
    assert_eq!(f(&a["dropped_off_grid"]), 0.0);
    assert_eq!(f(&b["dropped_off_grid"]), 1.0);
    assert_eq!(f(&b["samples"]), 638.0);
    assert!((f(&a["rate_hz"]) / f(&b["rate_hz"]) - 7.0).abs() < 1e-9);
    let table = ok(&vbi(&["spectrum", rec.to_str().unwrap(), "--field", BODY]));
    assert!(
        table.contains("1 trailing sample(s) off the time grid not used"),
        "{table}"
    );
}

#[test]
fn bad_input_names_the_file_and_the_fix() {
    let dir = common::scratch("spectrum-bad");
    let rec = record(&dir, "b", &common::config_path("drive-by.toml"), &[]);
    let r = rec.to_str().unwrap();
    let cases: [(&[&str], &[&str]); 7] = [
        (
            &["--topic", "/nope", "--field", "x"],
            &["b.mcap", "no topic \"/nope\"", "/vehicles/0/state"],
        ),
        (
            &["--field", "/vehicles/0/state.nope"],
            &["b.mcap", "no numeric field \"nope\"", "z_ddot[0]"],
        ),
        (&["--field", "z_ddot[0]"], &["needs --topic"]),
        (
            &["--field", "/vehicles/0/state.z_ddot[0]", "--segment", "100"],
            &["--segment 100", "longer than"],
        ),
        (
            &["--field", "/vehicles/0/state.z_ddot[0]", "--plot", "x.pdf"],
            &[".svg or .png"],
        ),
        (
            &["--field", "/vehicles/0/state.wheels[0].deck_acceleration"],
            &["wheels[0].deck_displacement", "derived"],
        ),
        (
            &["--field", "/vehicles/0/state.z_ddot[0]", "--pad", "0"],
            &["--pad 0"],
        ),
    ];
    for (args, needles) in cases {
        let mut all = vec!["spectrum", r];
        all.extend_from_slice(args);
        let o = vbi(&all);
        let msg = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {msg}");
        assert!(!msg.contains("panicked"), "{msg}");
        for n in needles {
            assert!(msg.contains(n), "{args:?}: `{n}` missing from {msg}");
        }
    }
}
