//! Example 2 of the seed paper (section 4.2, Figure 12, Tables 3–4): the
//! 80 × 8 m plate deck crossed on its centre line by the seven-dof car, run
//! coupled at 8, 20 and 40 m/s and checked against a second method of our
//! own: classical RK4 (step dt_max/10) on the same modal equations, written
//! here matrix-free from the supersystem sums of docs/formulation.md, sharing
//! nothing with the stepper but the model. Table 3 is printed beside ours.

// Index loops mirror the equations and walk several arrays in step.
#![allow(clippy::needless_range_loop)]

use crate::common;

use nalgebra::DVector;
use vbi::config::Scenario;
use vbi::model::deck::ShapeSample;
use vbi::model::vehicle::ContactLaw;
use vbi::solver::coupled::CoupledStepper;
use vbi::solver::Stepper;

const CONFIG: &str = "example2.toml";
const PAPER_BRIDGE: [(usize, f64); 3] = [(1, 0.52), (2, 2.16), (20, 93.33)];
const PAPER_VEHICLE: [f64; 7] = [2.310, 2.780, 2.978, 4.954, 5.940, 6.810, 7.960];

#[test]
fn table3_frequencies_beside_the_paper() {
    let (_, shipped) = common::scenario(CONFIG, &[]);
    let (_, printed) = common::scenario(CONFIG, &["bridge.rho=3500"]);
    let (fs, fp) = (
        &shipped.model.bridge_frequencies_hz,
        &printed.model.bridge_frequencies_hz,
    );
    println!("bridge  paper [Hz]  rho=350 (shipped)  rho=3500 (as printed)");
    for (j, paper) in PAPER_BRIDGE {
        println!(
            "f{j:<5} {paper:>11.2} {:>18.4} {:>22.4}",
            fs[j - 1],
            fp[j - 1]
        );
    }
    println!("vehicle paper [Hz]  ours (Car7Dof::table4 geometry)  diff");
    let fv = &shipped.model.vehicle_frequencies_hz[0];
    for (j, paper) in PAPER_VEHICLE.iter().enumerate() {
        println!(
            "f{:<5} {paper:>11.3} {:>18.3} {:>+17.1} %",
            j + 1,
            fv[j],
            100.0 * (fv[j] - paper) / paper
        );
    }
    // ρ = 350 reproduces Table 3's f1 to its printed precision (0.52 Hz).
    assert!((fs[0] - 0.52).abs() < 0.005, "f1 = {}", fs[0]);
    // Frequencies scale as 1/√ρ: the printed density is ten times too heavy.
    for (a, b) in fs.iter().zip(fp) {
        assert!((a / b - 10f64.sqrt()).abs() < 1e-9, "{a} / {b}");
    }
    assert_eq!(fv.len(), 7);
}

/// δ̈ of the supersystem at time t, matrix-free: bridge rows
/// `−2ξω ẏ − ω² y − Σ ψ_i s_i`, vehicle rows `M_v⁻¹(F_g − C_v Ż − K_v Z + Σ ℓ_i s_i)`
/// with the tyre force `s_i = k_t (g_i·δ) + c_t (g_i·δ̇ + v ∂ψ_i/∂x·y)`,
/// g_i = (ψ_i, −ℓ_i) (docs/formulation.md, "The supersystem"; smooth deck).
fn accel(sc: &Scenario, t: f64, d: &DVector<f64>, dv: &DVector<f64>) -> DVector<f64> {
    let p = &sc.model.problem;
    let r = p.mode_count();
    let run = &p.traffic[0];
    let v = &run.vehicle;
    let nd = v.dof_count();
    let mut f = DVector::zeros(r + nd);
    for j in 0..r {
        f[j] = -p.two_xi_omega[j] * dv[j] - p.modal.omega()[j].powi(2) * d[j];
    }
    let (z, zd) = (d.rows(r, nd), dv.rows(r, nd));
    let fv = &v.gravity - &v.damping * zd - &v.stiffness * z;
    f.rows_mut(r, nd).copy_from(&fv);
    let mut shape = ShapeSample::EMPTY;
    let (mut psi, mut dpsi) = (vec![0.0; r], vec![0.0; r]);
    for (i, c) in v.contacts.iter().enumerate() {
        let ContactLaw::Tyre { ell, kt, ct } = &c.law else {
            panic!("the car has tyres only");
        };
        p.deck
            .shape_at_into(run.contact_x(i, t), run.contact_y(i), &mut shape);
        p.modal.contact_vector_into(&shape, &mut psi, &mut dpsi);
        let w: f64 = (0..r).map(|j| psi[j] * d[j]).sum();
        let w_dot: f64 = (0..r)
            .map(|j| psi[j] * dv[j] + run.velocity * dpsi[j] * d[j])
            .sum();
        let s = kt * (w - ell.dot(&z)) + ct * (w_dot - ell.dot(&zd));
        for j in 0..r {
            f[j] -= psi[j] * s;
        }
        for k in 0..nd {
            f[r + k] += ell[k] * s;
        }
    }
    let mut a = f;
    let minv = v.mass.clone().try_inverse().expect("M_v is invertible");
    let av = &minv * a.rows(r, nd);
    a.rows_mut(r, nd).copy_from(&av);
    a
}

/// RK4 from the same initial state (bridge at rest, car in static
/// equilibrium on rigid ground); max |w| at the probe over [0, t_end].
fn rk4_max_probe(sc: &Scenario, t_end: f64, h: f64) -> f64 {
    let p = &sc.model.problem;
    let r = p.mode_count();
    let v = &p.traffic[0].vehicle;
    let mut d = DVector::zeros(r + v.dof_count());
    let z0 = v.static_equilibrium(&vec![0.0; v.contacts.len()]);
    d.rows_mut(r, z0.len()).copy_from(&z0);
    let mut dv = DVector::zeros(d.len());
    let psi = &sc.model.probe.psi;
    let steps = (t_end / h).ceil() as usize;
    let h = t_end / steps as f64;
    let mut max_w: f64 = 0.0;
    for s in 0..steps {
        let t = s as f64 * h;
        let a1 = accel(sc, t, &d, &dv);
        let (d2, v2) = (&d + 0.5 * h * &dv, &dv + 0.5 * h * &a1);
        let a2 = accel(sc, t + 0.5 * h, &d2, &v2);
        let (d3, v3) = (&d + 0.5 * h * &v2, &dv + 0.5 * h * &a2);
        let a3 = accel(sc, t + 0.5 * h, &d3, &v3);
        let (d4, v4) = (&d + h * &v3, &dv + h * &a3);
        let a4 = accel(sc, t + h, &d4, &v4);
        d += h / 6.0 * (&dv + 2.0 * &v2 + 2.0 * &v3 + &v4);
        dv += h / 6.0 * (&a1 + 2.0 * &a2 + 2.0 * &a3 + &a4);
        max_w = max_w.max((0..r).map(|j| psi[j] * d[j]).sum::<f64>().abs());
    }
    max_w
}

#[test]
fn coupled_runs_at_three_speeds_agree_with_rk4() {
    println!("v [m/s]  dt [s]    dt_max [s]  steps  max |w_c| [mm]  static [mm]  impact  RK4 impact  rel.diff");
    for speed in [8.0, 20.0, 40.0] {
        let (_, sc) = common::scenario(CONFIG, &[&format!("vehicles.0.speed={speed}")]);
        let hist = vbi::run::midspan_history(&sc).expect("run");
        let peaks = hist.peaks;
        let t_end = sc.steps as f64 * sc.dt;
        let max_rk4 = rk4_max_probe(&sc, t_end, sc.stability.dt_max / 10.0);
        let (if_cd, if_rk4) = (peaks.impact_factor(), max_rk4 / peaks.max_static);
        let rel = (if_cd - if_rk4).abs() / if_rk4;
        println!(
            "{speed:>7} {:>8.5} {:>11.5} {:>6} {:>15.4} {:>12.4} {if_cd:>7.4} {if_rk4:>11.4} {rel:>9.2e}",
            sc.dt,
            sc.stability.dt_max,
            sc.steps,
            1e3 * peaks.max_dynamic,
            1e3 * peaks.max_static,
        );
        // The two methods agree within 1 % (the bar of Example 1).
        assert!(rel < 0.01, "v = {speed}: {if_cd} vs {if_rk4}");
        // b/L = 0.1 with free sides: the plate bends as a beam, between
        // cylindrical bending (EI = D b, the sides held straight) and plane
        // stress (EI = E b h³/12, free anticlastic curvature), which differ
        // by the factor 1 − ν² = 0.96.
        let stiff = beam_max_centre_deflection(&sc, 1.0 - 0.2 * 0.2);
        let soft = beam_max_centre_deflection(&sc, 1.0);
        println!(
            "        static bracket from beam theory: {:.4} … {:.4} mm",
            1e3 * stiff,
            1e3 * soft
        );
        assert!(stiff < peaks.max_static && peaks.max_static < soft);
    }
}

/// Largest centre deflection [m] of a simple beam (span L, EI = E b h³ /
/// 12 `factor`) under the car's static wheel loads, over its positions: a
/// load P at a ≤ L/2 from a support deflects the centre by
/// P a (3L² − 4a²) / 48EI.
fn beam_max_centre_deflection(sc: &Scenario, factor: f64) -> f64 {
    let (l, b, e, h) = (80.0, 8.0, 3.0e10, 0.8f64);
    let ei = e * b * h.powi(3) / (12.0 * factor);
    let run = &sc.model.problem.traffic[0];
    let loads = run.vehicle.static_wheel_loads();
    let centre = |a: f64| {
        let a = a.min(l - a);
        if a <= 0.0 {
            0.0
        } else {
            a * (3.0 * l * l - 4.0 * a * a) / (48.0 * ei)
        }
    };
    (0..=8000)
        .map(|k| {
            let x_ref = -3.0 + 86.0 * k as f64 / 8000.0;
            loads
                .iter()
                .zip(&run.vehicle.contacts)
                .map(|(p, c)| p * centre(x_ref + c.offset))
                .sum::<f64>()
        })
        .fold(0.0, f64::max)
}

#[test]
fn a_centred_symmetric_car_does_not_roll_and_an_offset_one_does() {
    for (lane, rolls) in [(0.0, false), (2.0, true)] {
        let (_, sc) = common::scenario(
            CONFIG,
            &["vehicles.0.speed=40", &format!("vehicles.0.lane={lane}")],
        );
        let mut stepper = CoupledStepper::new(&sc.model.problem, sc.dt).expect("stepper");
        let (mut pitch, mut roll): (f64, f64) = (0.0, 0.0);
        for _ in 0..=sc.steps {
            stepper.advance().expect("step");
            let z = &stepper.snapshot().z;
            pitch = pitch.max(z[1].abs());
            roll = roll.max(z[2].abs());
        }
        println!("lane y = {lane} m: max |pitch| = {pitch:.3e} rad, max |roll| = {roll:.3e} rad");
        if rolls {
            // Torsional modes load the left and right wheels unequally.
            assert!(roll > 1e-3 * pitch, "roll {roll:e} vs pitch {pitch:e}");
        } else {
            // Left–right symmetry: roll is rounding only.
            assert!(roll < 1e-9 * pitch, "roll {roll:e} vs pitch {pitch:e}");
        }
    }
}

#[test]
fn plate_config_errors_name_the_key_and_the_fix() {
    let dir = common::scratch("example2_config_errors");
    let text = std::fs::read_to_string(common::config_path(CONFIG)).expect("read config");
    let cases = [
        ("length = 80.0", "lenght = 80.0", "bridge.lenght"),
        ("lane = 0.0", "lane = 3.5", "vehicles.0.lane"),
        ("modes = 20", "modes = 201", "bridge.modes"),
        ("type = \"plate\"", "type = \"plates\"", "bridge.type"),
        (
            "modes = 20",
            "modes = 20\nspans = [40.0, 30.0]",
            "bridge.spans",
        ),
        (
            "modes = 20",
            "modes = 20\nspans = [30.0, 50.0]",
            "bridge.elements_x",
        ),
        ("track = 1.5", "track = -1.5", "vehicles.0.track"),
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
