//! Random traffic (`[traffic]`): a one-vehicle traffic equals the plain
//! config bit for bit; headways follow their distribution (Kolmogorov–
//! Smirnov); moving-force traffic is the superposition of each force alone;
//! the active-set stepping equals keeping every vehicle active; steps between
//! joins and leaves allocate nothing; bad input names its key; the shipped
//! config runs through the binary.

use crate::common;
use std::ops::ControlFlow;
use vbi::config::Scenario;
use vbi::model::traffic::{headways, ks_statistic, lane_rng, Arrivals, SharedDeck};
use vbi::solver::problem::Problem;
use vbi::solver::Stepper;

/// Every method a traffic runs with.
const METHODS: [&str; 4] = [
    "coupled",
    "coupled-implicit",
    "uncoupled-modal",
    "uncoupled-full",
];

const BEAM: &str = r#"
[bridge]
type = "beam"
spans = [30.0]
elements_per_span = 20
modes = 8
EI = 2.5e10
mass_per_length = 1.0e4
[bridge.damping]
ratio = 0.02
"#;

const TRUCK_KEYS: &str = r#"type = "truck"
body_mass = 2.2e4
pitch_inertia = 1.7e5
axles = [
  { offset = 3.5, mass = 700.0, ks = 1.0e6, cs = 1.5e4, kt = 3.5e6, ct = 2.0e3 },
  { offset = -1.5, mass = 1100.0, ks = 2.0e6, cs = 2.5e4, kt = 7.0e6, ct = 4.0e3 },
]
"#;

const ROUGH: &str = r#"
[roughness]
kind = "iso"
class = "B"
seed = 3
n_min = 0.05
n_max = 4.0
"#;

fn build(dir: &std::path::Path, name: &str, text: &str) -> Scenario {
    let path = common::write_config(dir, name, text);
    let loaded = vbi::config::load(&path, &[]).expect("load");
    vbi::config::build_scenario(&loaded).expect("scenario")
}

/// The steps at which a vehicle of `sc`'s traffic joins or leaves, sorted.
fn event_steps(sc: &Scenario) -> Vec<u64> {
    let traffic = sc.model.traffic.as_ref().expect("traffic");
    let mut events: Vec<u64> = (0..traffic.generated.len())
        .flat_map(|i| [traffic.join_step(i, sc.dt), traffic.leave_step(i, sc.dt)])
        .collect();
    events.sort_unstable();
    events.dedup();
    events
}

/// Steps `sc`'s traffic with the active set, calling `on_step` after every
/// step.
fn step_traffic(
    sc: &Scenario,
    on_step: &mut dyn FnMut(&vbi::solver::active::ActiveStep<'_>) -> ControlFlow<()>,
) {
    let traffic = sc.model.traffic.as_ref().expect("traffic");
    let builder: &vbi::solver::active::BuildStepper<'_> =
        &|p, k| vbi::run::active_stepper(sc, p, k);
    vbi::solver::active::step_active(
        &sc.model.problem,
        traffic,
        sc.dt,
        sc.steps,
        builder,
        on_step,
    )
    .expect("active-set run");
}

fn build_err(dir: &std::path::Path, name: &str, text: &str) -> String {
    let path = common::write_config(dir, name, text);
    let loaded = vbi::config::load(&path, &[]).expect("load");
    match vbi::config::build_scenario(&loaded) {
        Ok(_) => panic!("{name}: accepted"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn one_vehicle_traffic_equals_the_plain_config_bit_for_bit() {
    let dir = common::scratch("traffic_flow_one_vehicle");
    for method in METHODS {
        let solver = format!("[solver]\nmethod = \"{method}\"\ntail = 0.5\n");
        let plain = format!(
            "{BEAM}{ROUGH}{solver}[[vehicles]]\nspeed = 20.0\nstart_gap = 12.0\n{TRUCK_KEYS}"
        );
        let traffic = format!(
            "{BEAM}{ROUGH}{solver}[traffic]\nduration = 1.0\nsettling = 12.0\n\
             [[traffic.lanes]]\nheadways = [0.0]\nspeed = 20.0\n\
             [[traffic.mix]]\n[traffic.mix.vehicle]\n{TRUCK_KEYS}"
        );
        let a = build(&dir, "plain.toml", &plain);
        let b = build(&dir, "traffic.toml", &traffic);
        assert!(b.model.traffic.is_some());
        assert_eq!(a.dt.to_bits(), b.dt.to_bits(), "{method}: dt");
        assert_eq!(a.steps, b.steps, "{method}: steps");
        let ha = vbi::run::midspan_history(&a).expect("plain");
        let hb = vbi::run::midspan_history(&b).expect("traffic");
        assert_eq!(ha.displacement.len(), hb.displacement.len());
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(
            bits(&ha.displacement),
            bits(&hb.displacement),
            "{method}: w"
        );
        assert_eq!(
            bits(&ha.static_displacement),
            bits(&hb.static_displacement),
            "{method}: static w"
        );
        let peak = ha.peaks.max_dynamic;
        assert!(peak > 1e-4, "{method}: the truck loads the beam ({peak} m)");
        println!(
            "{method}: {} steps bit-identical, max |w| = {peak:.6e} m",
            ha.displacement.len()
        );
    }
}

#[test]
fn exponential_headways_pass_kolmogorov_smirnov() {
    // 20 000 headways of a 900 veh/h lane with a 1 s minimum gap.
    let arrivals = Arrivals::Exponential {
        mean: 4.0,
        min_gap: 1.0,
    };
    let mut rng = lane_rng(11, 0);
    let h = headways(&arrivals, 80_000.0, &mut rng);
    let n = h.len();
    assert!((19_000..21_000).contains(&n), "{n} headways");
    assert!(h.iter().all(|&x| x >= 1.0));
    let d = ks_statistic(&h, |x| arrivals.cdf(x).expect("cdf"));
    // Critical value of D at α = 0.05: 1.358 / √n (asymptotic).
    let critical = 1.358 / (n as f64).sqrt();
    println!("KS: n = {n}, D = {d:.5}, D_crit(5 %) = {critical:.5}");
    assert!(d < critical, "D = {d} ≥ {critical}");
    // The statistic for this fixed seed, pinned (a change of the generator
    // shows here).
    assert!((d - pinned_ks()).abs() < 1e-12, "D = {d:.15}");
    // A wrong distribution (no gap) is rejected by the same test.
    let wrong = ks_statistic(&h, |x| 1.0 - (-x / 4.0).exp());
    assert!(wrong > 10.0 * critical, "D against Exp(4 s) = {wrong}");
    let mean = h.iter().sum::<f64>() / n as f64;
    // Mean 4 s, sd 3 s: 5 standard errors.
    assert!(
        (mean - 4.0).abs() < 5.0 * 3.0 / (n as f64).sqrt(),
        "mean {mean}"
    );
}

fn pinned_ks() -> f64 {
    PINNED_KS
}

const PINNED_KS: f64 = 0.006_002_276_301_471;

/// The probe's deflection of each vehicle alone, stepped with every vehicle
/// kept active (the method's plain stepper on a problem of that vehicle only).
fn alone(sc: &Scenario, i: usize) -> Vec<f64> {
    use vbi::config::schema::Method;
    use vbi::solver::uncoupled::UncoupledStepper;
    let full = &sc.model.problem;
    let traffic = sc.model.traffic.as_ref().expect("traffic");
    let p = Problem {
        modal: full.modal.clone(),
        two_xi_omega: full.two_xi_omega.clone(),
        deck: Box::new(SharedDeck(traffic.deck.clone())),
        roughness: full.roughness.clone(),
        traffic: vec![full.traffic[i].clone()],
        fe: full.fe.clone(),
    };
    let mut stepper: Box<dyn Stepper> = match sc.method {
        Method::Coupled => {
            Box::new(vbi::solver::coupled::CoupledStepper::new(&p, sc.dt).expect("s"))
        }
        Method::CoupledImplicit => {
            Box::new(vbi::solver::implicit::ImplicitStepper::new(&p, sc.dt, sc.rho_inf).expect("s"))
        }
        Method::UncoupledModal => {
            Box::new(UncoupledStepper::modal(&p, sc.dt, sc.iteration).expect("s"))
        }
        Method::UncoupledFull => {
            Box::new(UncoupledStepper::full(&p, sc.dt, sc.iteration).expect("s"))
        }
    };
    (0..=sc.steps)
        .map(|_| {
            stepper.advance().expect("step");
            sc.model.probe.dynamic(stepper.snapshot()).0
        })
        .collect()
}

const FORCES: &str = r#"
[traffic]
duration = 4.0
seed = 5
settling = 5.0
[[traffic.lanes]]
y = -1.8
headways = [0.0, 0.9, 1.7]
speed = { mean = 22.0, sd = 3.0, min = 16.0, max = 28.0 }
[[traffic.lanes]]
y = 1.8
direction = "backward"
headways = [0.4, 1.1]
speed = 18.0
[[traffic.mix]]
gross_weights = [6.0e4, 1.2e5, 2.0e5]
[traffic.mix.vehicle]
type = "moving-force"
load = 1.0e5
"#;

#[test]
fn moving_force_traffic_is_the_superposition_of_each_force_alone() {
    let dir = common::scratch("traffic_flow_superposition");
    for method in METHODS {
        let text = format!("{BEAM}{FORCES}[solver]\nmethod = \"{method}\"\ntail = 0.5\n");
        let sc = build(&dir, "forces.toml", &text);
        let traffic = sc.model.traffic.as_ref().expect("traffic");
        assert_eq!(traffic.generated.len(), 5);
        assert!(traffic.max_active(sc.dt) >= 2, "forces meet on the span");
        let h = vbi::run::midspan_history(&sc).expect("traffic run");
        let mut sum = vec![0.0; h.displacement.len()];
        for i in 0..traffic.generated.len() {
            for (s, w) in sum.iter_mut().zip(alone(&sc, i)) {
                *s += w;
            }
        }
        let peak = h.displacement.iter().fold(0.0_f64, |m, w| m.max(w.abs()));
        let err = h
            .displacement
            .iter()
            .zip(&sum)
            .fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
        println!("{method}: max |w| = {peak:.6e} m, superposition error {err:.3e} m");
        // Round-off of r-term sums over ~10⁴ steps: well below 1e-12 relative.
        assert!(peak > 1e-4);
        assert!(err <= 1e-12 * peak, "{method}: {err:e} vs {peak:e}");
    }
}

/// Trucks on a smooth road: joining in static equilibrium a settling
/// distance before the deck is what keeping them active from t = 0 gives
/// (they stay in equilibrium on the flat approach). The uncoupled methods
/// iterate the forces to 1e-12 here, so that both runs are converged to
/// round-off (at the default 1e-6 they differ by the iteration's own error,
/// the two runs' interfaces having different sizes).
#[test]
fn active_set_matches_every_vehicle_kept_active() {
    let dir = common::scratch("traffic_flow_all_active");
    for method in METHODS {
        let tol = if method.starts_with("uncoupled") {
            "tol = 1.0e-12\n"
        } else {
            ""
        };
        let text = format!(
            "{BEAM}[solver]\nmethod = \"{method}\"\ntail = 0.5\n{tol}[traffic]\nduration = 6.0\n\
             seed = 2\nsettling = 10.0\n\
             [[traffic.lanes]]\nflow = 1800.0\nmin_gap = 0.5\nspeed = 20.0\n\
             [[traffic.lanes]]\ny = 1.8\ndirection = \"backward\"\nflow = 1200.0\nspeed = 25.0\n\
             [[traffic.mix]]\ngross_weight = {{ mean = 2.0e5, sd = 3.0e4, min = 1.2e5, max = 2.8e5 }}\n\
             [traffic.mix.vehicle]\n{TRUCK_KEYS}"
        );
        let sc = build(&dir, "trucks.toml", &text);
        let traffic = sc.model.traffic.as_ref().expect("traffic");
        let n = traffic.generated.len();
        assert!(n >= 3, "{n} vehicles");
        let h = vbi::run::midspan_history(&sc).expect("traffic run");
        let mut all = vbi::run::stepper_for(&sc).expect("all-active stepper");
        let mut err: f64 = 0.0;
        let mut peak: f64 = 0.0;
        for w in &h.displacement {
            all.advance().expect("step");
            let v = sc.model.probe.dynamic(all.snapshot()).0;
            err = err.max((v - w).abs());
            peak = peak.max(v.abs());
        }
        println!(
            "{method}: {n} trucks, at most {} at once, max |w| = {peak:.6e} m, \
             active vs all-active {err:.3e} m",
            traffic.max_active(sc.dt)
        );
        // Off-deck vehicles in equilibrium on a flat road drift only by
        // round-off of their static solve (~1e-16 relative per step).
        assert!(peak > 1e-3);
        assert!(err <= 1e-9 * peak, "{method}: {err:e} vs {peak:e}");
    }
}

/// Example 1's bridge and rigid bar as a traffic with unilateral tyres: the
/// bars' wheels hop off the deck and land again while other bars join and
/// leave. At every step the active-set run's contact state (which wheels
/// touch, each airborne tyre's gap), wheel forces and midspan equal keeping
/// every bar active, so a wheel in the air at a join or leave stays in the
/// air with its free end where it was (the contact state is carried with
/// the levels). The deck is smooth, so the bars off it stand in equilibrium
/// in the all-active run.
///
/// The direct methods agree to round-off over the whole run. The iterative
/// ones differ from the start by what their tolerance leaves (the two runs
/// iterate on different sets), and a grazing landing some steps later can
/// then fall one step apart: they are compared up to the first such flip,
/// which must not be at a join or leave.
#[test]
fn active_set_carries_wheels_in_the_air_across_joins_and_leaves() {
    let dir = common::scratch("traffic_flow_unilateral");
    for method in METHODS {
        let iterative = method.starts_with("uncoupled");
        // 1e-11 is below what the iteration reaches on these stiff tyres.
        let tol = if iterative { "tol = 1.0e-10\n" } else { "" };
        let text = format!(
            "[bridge]\ntype = \"beam\"\nspans = [1.1938]\nelements_per_span = 20\n\
             supports = [\"pinned\", \"roller\"]\nmodes = 10\nE = 10.48e10\nI = 0.9448e-8\n\
             A = 0.51e-2\nrho = 2.9602e3\n\
             [solver]\nmethod = \"{method}\"\ndt = 2.0e-5\ntail = 0.05\n{tol}\
             [traffic]\nduration = 0.9\nseed = 3\nsettling = 0.3\n\
             [[traffic.lanes]]\nflow = 20000.0\nmin_gap = 0.08\nspeed = 10.66\n\
             [[traffic.mix]]\n[traffic.mix.vehicle]\ntype = \"rigid-bar\"\n\
             contact = \"unilateral\"\nmass = 5.40247\ninertia = 0.56825\nk1 = 2.164e8\n\
             k2 = 1.803e8\nc1 = 6.0e3\nc2 = 5.0e3\na1 = 0.348\na2 = 0.371\n"
        );
        let sc = build(&dir, "hopping-bars.toml", &text);
        let traffic = sc.model.traffic.as_ref().expect("traffic");
        let n = traffic.generated.len();
        let events = event_steps(&sc);
        let mut first_wheel = vec![0];
        for run in &sc.model.problem.traffic {
            first_wheel.push(first_wheel.last().unwrap() + run.vehicle.contacts.len());
        }
        let mut all = vbi::run::stepper_for(&sc).expect("all-active stepper");
        let mut midspan = (0.0f64, 0.0f64);
        let mut gap = (0.0f64, 0.0f64);
        let mut force = (0.0f64, 0.0f64);
        let (mut airborne_steps, mut compared) = (0u64, 0u64);
        let mut flip = None;
        // Joins and leaves at which a wheel of an active bar was in the air.
        let mut events_in_the_air = 0;
        step_traffic(&sc, &mut |view| {
            all.advance().expect("all-active step");
            let (a, b) = (view.full, all.snapshot());
            // The active bars' wheels (the others are off the deck).
            let wheels = || {
                view.vehicles
                    .iter()
                    .flat_map(|&i| first_wheel[i]..first_wheel[i + 1])
            };
            if let Some(c) = wheels().find(|&c| a.in_contact[c] != b.in_contact[c]) {
                flip = Some((view.step, c));
                return ControlFlow::Break(());
            }
            let mut any_in_air = false;
            for c in wheels() {
                any_in_air |= !b.in_contact[c];
                gap.0 = gap.0.max((a.gap[c] - b.gap[c]).abs());
                gap.1 = gap.1.max(b.gap[c]);
                force.0 = force.0.max((a.contact_force[c] - b.contact_force[c]).abs());
                force.1 = force.1.max(b.contact_force[c].abs());
            }
            compared += 1;
            airborne_steps += u64::from(any_in_air);
            if any_in_air && events.binary_search(&view.step).is_ok() {
                events_in_the_air += 1;
            }
            let (v, w) = (sc.model.probe.dynamic(b).0, sc.model.probe.dynamic(a).0);
            midspan.0 = midspan.0.max((v - w).abs());
            midspan.1 = midspan.1.max(v.abs());
            ControlFlow::Continue(())
        });
        println!(
            "{method}: {n} bars, at most {} at once; {compared} of {} steps compared, a wheel \
             in the air at {airborne_steps} of them and at {events_in_the_air} joins or leaves \
             ({flip:?} first differs); active vs all-active: midspan {:.3e} of {:.3e} m, gap \
             {:.3e} of {:.3e} m, wheel force {:.3e} of {:.3e} N",
            traffic.max_active(sc.dt),
            sc.steps + 1,
            midspan.0,
            midspan.1,
            gap.0,
            gap.1,
            force.0,
            force.1,
        );
        assert!(
            events_in_the_air >= 2,
            "{method}: {events_in_the_air} joins or leaves with a wheel in the air"
        );
        assert!(gap.1 > 1e-5, "{method}: no tyre lifted off");
        if iterative {
            let (k, _) = flip.unwrap_or((u64::MAX, 0));
            let near = events.iter().any(|&e| k >= e && k <= e + 2);
            assert!(
                !near,
                "{method}: the contact state differs at {k}, by a join or leave"
            );
            // What the tolerance leaves, grown through the bounces before
            // the flip (measured: 1e-5 of the midspan, 2e-3 of the largest
            // gap, 1e-2 of the largest wheel force).
            assert!(
                midspan.0 <= 1e-4 * midspan.1,
                "{method}: midspan {midspan:?}"
            );
            assert!(gap.0 <= 1e-2 * gap.1, "{method}: gap {gap:?}");
            assert!(force.0 <= 3e-2 * force.1, "{method}: force {force:?}");
        } else {
            assert_eq!(
                flip, None,
                "{method}: the contact state differs (step, contact)"
            );
            assert!(
                midspan.0 <= 1e-12 * midspan.1,
                "{method}: midspan {midspan:?}"
            );
            assert!(gap.0 <= 1e-15, "{method}: gap {gap:?}");
            assert!(force.0 <= 1e-12 * force.1, "{method}: force {force:?}");
        }
    }
}

/// Steps between joins and leaves allocate nothing, for every method; a
/// join or leave still builds a stepper for the new set, and the test
/// prints what that allocates.
#[test]
fn steps_between_joins_and_leaves_allocate_nothing() {
    let dir = common::scratch("traffic_flow_alloc");
    for method in METHODS {
        let text = format!(
            "{BEAM}{ROUGH}[solver]\nmethod = \"{method}\"\ntail = 0.5\n[traffic]\nduration = 5.0\nseed = 4\n\
             [[traffic.lanes]]\nflow = 2000.0\nspeed = 20.0\n\
             [[traffic.mix]]\n[traffic.mix.vehicle]\n{TRUCK_KEYS}"
        );
        let sc = build(&dir, "alloc.toml", &text);
        let traffic = sc.model.traffic.as_ref().expect("traffic");
        let n = traffic.generated.len();
        let events = event_steps(&sc);
        let (mut quiet, mut allocated) = (0u64, 0usize);
        let (mut changes, mut at_changes) = (0u64, 0usize);
        let mut last = crate::alloc::allocations();
        let mut checksum = 0.0;
        step_traffic(&sc, &mut |view| {
            let now = crate::alloc::allocations();
            if view.step > 0 && events.binary_search(&view.step).is_err() {
                quiet += 1;
                allocated += now - last;
            } else if view.step > 0 {
                changes += 1;
                at_changes += now - last;
            }
            checksum += sc.model.probe.dynamic(view.full).0;
            last = crate::alloc::allocations();
            ControlFlow::Continue(())
        });
        assert!(checksum.is_finite());
        println!(
            "{method}: {n} vehicles, {quiet} steps between events, {allocated} allocations; \
             {changes} joins/leaves, {:.0} allocations each (the new stepper)",
            at_changes as f64 / changes.max(1) as f64
        );
        assert!(quiet > 1000);
        assert_eq!(allocated, 0, "{method}");
    }
}

#[test]
fn bad_traffic_input_names_the_key() {
    let dir = common::scratch("traffic_flow_errors");
    let lane = "[[traffic.lanes]]\nflow = 600.0\nspeed = 20.0\n";
    let mix = format!("[[traffic.mix]]\n[traffic.mix.vehicle]\n{TRUCK_KEYS}");
    for (name, body, key, hint) in [
        (
            "unknown", format!("[traffic]\nduration = 10.0\nsed = 3\n{lane}{mix}"),
            "traffic.sed", "seed",
        ),
        (
            "gap",
            format!("[traffic]\nduration = 10.0\n[[traffic.lanes]]\nflow = 3600.0\nmin_gap = 2.0\nspeed = 20.0\n{mix}"),
            "traffic.lanes.0.min_gap", "mean headway",
        ),
        (
            "both",
            format!("[traffic]\nduration = 10.0\n[[traffic.lanes]]\nflow = 600.0\nheadways = [1.0]\nspeed = 20.0\n{mix}"),
            "traffic.lanes.0.flow", "exactly one",
        ),
        (
            "speed",
            format!("[traffic]\nduration = 10.0\n[[traffic.lanes]]\nflow = 600.0\nspeed = {{ mean = 30.0, sd = 2.0, min = 10.0, max = 20.0 }}\n{mix}"),
            "traffic.lanes.0.speed", "min <= mean <= max",
        ),
        (
            "template",
            format!("[traffic]\nduration = 10.0\n{lane}[[traffic.mix]]\nweight = 1.0\n"),
            "traffic.mix.0.vehicle", "[traffic.mix.vehicle]",
        ),
        (
            "type",
            format!("[traffic]\nduration = 10.0\n{lane}[[traffic.mix]]\n[traffic.mix.vehicle]\ntype = \"truk\"\n"),
            "traffic.mix.0.vehicle.type", "truck",
        ),
        (
            "weight",
            format!("[traffic]\nduration = 10.0\n{lane}[[traffic.mix]]\ngross_weight = -1.0\n[traffic.mix.vehicle]\n{TRUCK_KEYS}"),
            "traffic.mix.0.gross_weight", "> 0",
        ),
        (
            "contact",
            format!("[traffic]\nduration = 10.0\n{lane}[[traffic.mix]]\n[traffic.mix.vehicle]\ncontact = \"sticky\"\n{TRUCK_KEYS}"),
            "traffic.mix.0.vehicle.contact", "`bilateral` or `unilateral`",
        ),
        (
            "motion",
            format!("[traffic]\nduration = 10.0\n{lane}[[traffic.mix]]\n[traffic.mix.vehicle]\nspeed = 20.0\n{TRUCK_KEYS}"),
            "traffic.mix.0.vehicle.speed", "[[traffic.lanes]] entry sets",
        ),
        (
            "huge",
            format!("[traffic]\nduration = 1.0e9\n{lane}{mix}"),
            "traffic.duration", "shorten",
        ),
    ] {
        let err = build_err(&dir, &format!("{name}.toml"), &format!("{BEAM}{body}"));
        assert!(err.contains(key), "{name}: {err}");
        assert!(err.contains(hint), "{name}: {err}");
        assert!(err.contains(&format!("{name}.toml")), "{name}: {err}");
    }
    // Both [traffic] and [[vehicles]].
    let both = format!(
        "{BEAM}[[vehicles]]\nspeed = 20.0\n{TRUCK_KEYS}[traffic]\nduration = 10.0\n{lane}{mix}"
    );
    let err = build_err(&dir, "mixed.toml", &both);
    assert!(err.contains("either [traffic] or [[vehicles]]"), "{err}");
}

/// The `/traffic/vehicles` message and the `traffic` metadata of a recording.
fn traffic_of(path: &std::path::Path) -> (vbi::record::proto::TrafficVehicles, String) {
    use prost::Message;
    let rec = vbi::mcap_read::Recording::open(path).expect("open");
    let ch = rec
        .channels()
        .values()
        .find(|c| c.topic == "/traffic/vehicles")
        .expect("/traffic/vehicles channel")
        .id;
    assert_eq!(rec.channels()[&ch].message_count, 1);
    let mut stream = rec.messages(Some([ch].into())).expect("stream");
    let msg = stream.next_message().expect("read").expect("one message");
    let list = vbi::record::proto::TrafficVehicles::decode(msg.data).expect("decode");
    let meta = rec.metadata()["vbi.run"]["traffic"].clone();
    (list, meta)
}

#[test]
fn vbi_run_records_the_shipped_two_lane_traffic() {
    let dir = common::scratch("traffic_flow_cli");
    let cfg = common::config_path("traffic-two-lane.toml");
    let cfg = cfg.to_str().expect("path");
    let run = |out: &str, extra: &[&str]| {
        let mut args = vec!["run", cfg, "-o", out, "-q", "--scene-rate", "0"];
        args.extend_from_slice(extra);
        let o = common::vbi(&args, &dir);
        assert_eq!(o.status.code(), Some(0), "{}", common::stderr(&o));
        dir.join(out)
    };
    let a = run("a.mcap", &[]);
    let (list, meta) = traffic_of(&a);
    let n = list.vehicles.len();
    // 60 s of 600 + 400 vehicles/h: about 17 expected.
    assert!((5..40).contains(&n), "{n} vehicles");
    assert_eq!(list.seed, 1);
    assert_eq!(meta.lines().count(), n + 1, "{meta}");
    assert!(list.max_active >= 1);
    let lanes: std::collections::BTreeSet<u32> = list.vehicles.iter().map(|v| v.lane).collect();
    assert_eq!(lanes.len(), 2, "both lanes carry traffic");
    for v in &list.vehicles {
        assert!(v.exit_time > v.entry_time);
        assert!(v.max_displacement > 0.0 && v.max_wheel_force > 0.0, "{v:?}");
        if v.kind == "truck" {
            assert!((1.5e5..=3.5e5).contains(&v.gross_weight), "{v:?}");
        }
    }
    // The record's maximum is the largest of the per-vehicle maxima.
    let summary = {
        use prost::Message;
        let rec = vbi::mcap_read::Recording::open(&a).expect("open");
        let ch = rec
            .channels()
            .values()
            .find(|c| c.topic == "/run/summary")
            .expect("summary")
            .id;
        let mut stream = rec.messages(Some([ch].into())).expect("stream");
        let msg = stream
            .next_message()
            .expect("read")
            .expect("summary message");
        vbi::record::proto::RunSummary::decode(msg.data).expect("decode")
    };
    let best = list
        .vehicles
        .iter()
        .map(|v| v.max_displacement)
        .fold(0.0, f64::max);
    // Each vehicle's maximum is taken over part of the record: none exceeds
    // the record's, and the largest is close to it (the record's may fall in
    // the free vibration just after an exit).
    let record = summary.max_dynamic_displacement;
    println!("record max |w| = {record:.6e} m, largest per-vehicle {best:.6e} m");
    assert!(best <= record && best > 0.5 * record, "{best} vs {record}");
    // Same seed: byte-identical recording; another seed: another traffic.
    let b = run("b.mcap", &[]);
    assert_eq!(std::fs::read(&a).expect("a"), std::fs::read(&b).expect("b"));
    let c = run("c.mcap", &["--set", "traffic.seed=7"]);
    let (other, _) = traffic_of(&c);
    assert_eq!(other.seed, 7);
    assert_ne!(
        other
            .vehicles
            .iter()
            .map(|v| v.entry_time)
            .collect::<Vec<_>>(),
        list.vehicles
            .iter()
            .map(|v| v.entry_time)
            .collect::<Vec<_>>()
    );
    println!(
        "{n} vehicles, at most {} at once; seed 7: {} vehicles",
        list.max_active,
        other.vehicles.len()
    );
}

#[test]
fn vbi_sweep_varies_the_traffic_flow_and_draws_a_seed_per_realisation() {
    let dir = common::scratch("traffic_flow_sweep");
    let base = common::write_config(
        &dir,
        "base.toml",
        &format!(
            "{BEAM}[solver]\ntail = 0.2\n[traffic]\nduration = 20.0\n\
             [[traffic.lanes]]\nflow = 1800.0\nspeed = 20.0\n\
             [[traffic.mix]]\n[traffic.mix.vehicle]\ntype = \"moving-force\"\nload = 1.0e5\n"
        ),
    );
    let file = common::write_config(
        &dir,
        "sweep.toml",
        &format!(
            "base = \"{}\"\nseed = 3\nsamples = 2\n[grid]\n\"traffic.lanes.0.flow\" = [1200.0, 2400.0]\n",
            base.display()
        ),
    );
    let sweep = vbi::sweep::plan::Sweep::load(&file).expect("sweep");
    let runs: Vec<_> = (0..sweep.len()).map(|i| sweep.run(i)).collect();
    assert_eq!(runs.len(), 4);
    let seeds: std::collections::BTreeSet<u64> =
        runs.iter().filter_map(|r| r.traffic_seed).collect();
    assert_eq!(seeds.len(), 2, "a traffic seed per realisation");
    assert_eq!(
        runs[0].traffic_seed, runs[2].traffic_seed,
        "common random numbers"
    );
    assert!(runs[0]
        .overrides(vbi::sweep::plan::Record::None)
        .iter()
        .any(|o| o.starts_with("traffic.seed=")));
    let out = dir.join("out");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_vbi"))
        .args(["sweep", "-q", "--jobs", "1", "--output"])
        .arg(&out)
        .arg(&file)
        .output()
        .expect("run vbi sweep");
    let err = String::from_utf8_lossy(&o.stderr);
    println!("{err}");
    assert!(o.status.success(), "{err}");
    assert!(err.contains("4 runs (0 resumed), 0 failed"), "{err}");
}

/// Recorded steps k of `0..=steps` in `window` (every `every`-th and the last).
fn recorded_in(window: std::ops::Range<u64>, steps: u64, every: u64) -> u64 {
    (window.start..window.end.min(steps + 1))
        .filter(|k| k % every == 0 || *k == steps)
        .count() as u64
}

/// A traffic recording holds each vehicle's channels only between its join
/// and leave, and the tools read such recordings: `vbi info`, `vbi diff`
/// (each vehicle paired over its window with a run of another method on
/// the same steps), `vbi replay --mcap`.
#[test]
fn traffic_recordings_hold_each_vehicle_only_while_active() {
    let dir = common::scratch("traffic_flow_windows");
    let cfg = common::config_path("traffic-two-lane.toml");
    let cfg = cfg.to_str().expect("path");
    let short = "traffic.duration=20.0";
    let (_, sc) = common::scenario("traffic-two-lane.toml", &[short]);
    let traffic = sc.model.traffic.as_ref().expect("traffic");
    let dt = format!("solver.dt={:e}", sc.dt);
    let run = |out: &str, method: &str| {
        let method = format!("solver.method=\"{method}\"");
        let args = [
            "run",
            cfg,
            "-o",
            out,
            "-q",
            "--scene-rate",
            "0",
            "--set",
            short,
            "--set",
            &dt,
            "--set",
            &method,
        ];
        let o = common::vbi(&args, &dir);
        assert_eq!(o.status.code(), Some(0), "{}", common::stderr(&o));
        dir.join(out)
    };
    let a = run("coupled.mcap", "coupled");
    let b = run("uncoupled.mcap", "uncoupled-modal");
    let rec = vbi::mcap_read::Recording::open(&a).expect("open");
    let count = |topic: String| {
        rec.channels()
            .values()
            .find(|c| c.topic == topic)
            .map(|c| c.message_count)
            .expect("channel")
    };
    let every = sc.record_every.max(1);
    let all_steps = recorded_in(0..u64::MAX, sc.steps, every);
    let n = traffic.generated.len();
    let mut vehicle_messages = 0;
    for i in 0..n {
        let window = traffic.join_step(i, sc.dt)..traffic.leave_step(i, sc.dt);
        let expected = recorded_in(window, sc.steps, every);
        assert_eq!(
            count(format!("/vehicles/{i}/state")),
            expected,
            "vehicle {i}"
        );
        assert_eq!(
            count(format!("/vehicles/{i}/contacts")),
            expected,
            "vehicle {i}"
        );
        assert!(
            expected > 0 && expected < all_steps,
            "vehicle {i}: {expected}"
        );
        vehicle_messages += expected;
    }
    println!(
        "{n} vehicles: {vehicle_messages} vehicle-state messages instead of {} ({all_steps} \
         recorded steps each)",
        n as u64 * all_steps
    );
    let (list, _) = traffic_of(&a);
    assert_eq!(list.vehicles.len(), n);

    let o = common::vbi(&["info", a.to_str().expect("path")], &dir);
    assert_eq!(o.status.code(), Some(0), "{}", common::stderr(&o));
    let info = String::from_utf8_lossy(&o.stdout);
    assert!(info.contains("/vehicles/0/state"), "{info}");

    let report = vbi::replay::diff(&a, &b, &vbi::replay::DiffOptions::default()).expect("diff");
    let z = |i: usize| {
        report
            .fields
            .iter()
            .find(|f| f.topic == format!("/vehicles/{i}/state") && f.field == "z[0]")
            .expect("z[0] compared")
    };
    for i in 0..n {
        let f = z(i);
        assert_eq!(f.figures.missing, [0, 0], "vehicle {i}: {f:?}");
        assert_eq!(
            f.figures.samples,
            count(format!("/vehicles/{i}/state")),
            "vehicle {i}"
        );
    }
    let o = common::vbi(
        &[
            "diff",
            a.to_str().expect("a"),
            b.to_str().expect("b"),
            "--topic",
            "/vehicles/*",
        ],
        &dir,
    );
    assert!(
        matches!(o.status.code(), Some(0 | 1)),
        "{}",
        common::stderr(&o)
    );

    let replayed = dir.join("replay.mcap");
    let o = common::vbi(
        &[
            "replay",
            a.to_str().expect("a"),
            b.to_str().expect("b"),
            "--mcap",
            replayed.to_str().expect("out"),
        ],
        &dir,
    );
    assert_eq!(o.status.code(), Some(0), "{}", common::stderr(&o));
    let out = vbi::mcap_read::Recording::open(&replayed).expect("replayed recording");
    assert!(out
        .channels()
        .values()
        .any(|c| c.topic.ends_with("/vehicles/0/state") && c.message_count > 0));
    println!(
        "coupled vs uncoupled-modal: {} fields compared, worst {} ratio {:.3e}",
        report.fields.len(),
        report.fields[0].name(),
        report.fields[0].ratio
    );
}
