//! Rerun streams (cargo feature `rerun`; `cargo test --features rerun --test
//! rerun_stream`): a saved run and a replay are accepted by the official
//! Rerun CLI of the SDK's version (`rerun rrd verify`, from `rerun-sdk` on
//! PyPI, see tests/python/requirements.txt), the same run gives the same
//! stream (`rerun rrd compare`), and the live stream's entity paths are the
//! ones a replay of the run's MCAP gives.

mod common;

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use vbi::mcap_read::Recording;
use vbi::replay::relog::run_inputs;
use vbi::replay::{DiffOptions, FieldTable, Flattener};
use vbi::viewer::paths::entity_path;
use vbi::viewer::rerun::live::live_series;
use vbi::viewer::rerun::replay::replay_to_rerun;
use vbi::viewer::RerunTarget;

fn rerun_cli(args: &[&str], files: &[&Path]) -> (bool, String) {
    let out = common::rerun_cli()
        .args(args)
        .args(files)
        .output()
        .expect("the Rerun CLI: python3 -m venv .venv && .venv/bin/pip install -r tests/python/requirements.txt (rerun-sdk ships it)");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    (out.status.success(), text)
}

/// Runs `config` recording `mcap` and streaming to `rrd`.
fn run(config: &str, overrides: &[&str], mcap: &Path, rrd: &Path) {
    let (loaded, scenario) = common::scenario(config, overrides);
    let mut opts = vbi::run::RunOptions::new(mcap);
    opts.rerun = Some(RerunTarget::Save(rrd.to_path_buf()));
    vbi::run::execute(&scenario, &loaded, &opts).expect("run");
}

#[test]
fn a_saved_run_passes_rerun_rrd_verify_and_repeats_exactly() {
    let dir = common::scratch("rerun-save");
    let (m1, r1) = (dir.join("a.mcap"), dir.join("a.rrd"));
    let (m2, r2) = (dir.join("b.mcap"), dir.join("b.rrd"));
    run("example1-case2.toml", &[], &m1, &r1);
    run("example1-case2.toml", &[], &m2, &r2);
    let (ok, text) = rerun_cli(&["rrd", "verify"], &[&r1]);
    assert!(ok, "rerun rrd verify: {text}");
    let (ok, text) = rerun_cli(&["rrd", "compare", "--unordered"], &[&r1, &r2]);
    assert!(ok, "same run, same stream: rerun rrd compare: {text}");
    // A different run is a different stream (the comparison has teeth).
    let (m3, r3) = (dir.join("c.mcap"), dir.join("c.rrd"));
    run("example1-case2.toml", &["vehicles.0.alpha=2.0"], &m3, &r3);
    let (ok, _) = rerun_cli(&["rrd", "compare", "--unordered"], &[&r1, &r3]);
    assert!(!ok, "runs at different speeds must not compare equal");
}

#[test]
fn live_entity_paths_are_those_of_a_replay_of_the_mcap() {
    let dir = common::scratch("rerun-paths");
    let (mcap, rrd) = (dir.join("t.mcap"), dir.join("t.rrd"));
    run("two-trucks.toml", &[], &mcap, &rrd);
    let (_, scenario) = common::scenario("two-trucks.toml", &[]);
    let live = check_paths(&scenario, &mcap);
    // Two three-axle trucks: wheels 0–2 each.
    assert!(live.contains("vehicles/1/contacts/force/2"));
    assert!(!live.contains("vehicles/1/contacts/force/3"));
    assert!(live.contains("bridge/modal/q/0"));
    assert!(live.contains("bridge/midspan/displacement"));
    let (ok, text) = rerun_cli(&["rrd", "verify"], &[&rrd]);
    assert!(ok, "rerun rrd verify: {text}");
    // Named probes too (three on the three-span deck).
    let (m3, r3) = (dir.join("s.mcap"), dir.join("s.rrd"));
    let every = ["solver.record_every=20"];
    run("three-span-two-lane.toml", &every, &m3, &r3);
    let (_, three) = common::scenario("three-span-two-lane.toml", &every);
    let live = check_paths(&three, &m3);
    let probe = &three.model.probes[0].name;
    assert!(
        live.contains(&format!("bridge/probes/displacement/{probe}")),
        "{live:?}"
    );
    let (ok, text) = rerun_cli(&["rrd", "verify"], &[&r3]);
    assert!(ok, "rerun rrd verify: {text}");
}

/// Checks that every live path of `scenario` is the path the replay rule
/// gives a numeric field of its recording `mcap`; returns the live paths.
fn check_paths(scenario: &vbi::config::Scenario, mcap: &Path) -> BTreeSet<String> {
    let live: BTreeSet<String> = live_series(scenario).into_iter().map(|(p, _)| p).collect();
    // Every numeric field of the recording, named by the replay's rule.
    let rec = Recording::open(mcap).unwrap();
    let mut replayed = BTreeSet::new();
    for ch in rec.channels().values() {
        let schema = rec.schema(ch.schema_id).unwrap();
        if schema.name.starts_with("foxglove.") {
            continue;
        }
        let desc = vbi::replay::flatten::message_descriptor(schema).unwrap();
        let mut fl = Flattener::new(desc, 0, false);
        let mut table = FieldTable::new(Vec::new());
        let mut stream = rec.messages(Some([ch.id].into())).unwrap();
        if let Some(m) = stream.next_message().unwrap() {
            fl.flatten(m.data, &mut table).unwrap();
        }
        for id in 0..table.len() {
            replayed.insert(entity_path("", &ch.topic, table.name(id).unwrap()));
        }
    }
    let missing: Vec<&String> = live.difference(&replayed).collect();
    assert!(
        missing.is_empty(),
        "live paths a replay would not give: {missing:?}"
    );
    live
}

#[test]
fn a_replay_of_two_runs_with_differences_passes_rerun_rrd_verify() {
    let dir = common::scratch("rerun-replay");
    let a: PathBuf = dir.join("coupled.mcap");
    let b: PathBuf = dir.join("uncoupled.mcap");
    run("example1-case2.toml", &[], &a, &dir.join("a.rrd"));
    run(
        "example1-case2.toml",
        &["solver.method=\"uncoupled-modal\""],
        &b,
        &dir.join("b.rrd"),
    );
    let out = dir.join("replay.rrd");
    let inputs = run_inputs(&[a, b], &[]).unwrap();
    let s = replay_to_rerun(
        &inputs,
        &DiffOptions::default(),
        &RerunTarget::Save(out.clone()),
    )
    .expect("replay");
    assert!(s.series["coupled"] > 20, "{s:?}");
    assert!(s.scene_frames["coupled"] >= 5, "{s:?}");
    assert!(s.diff_series > 20, "{s:?}");
    let (ok, text) = rerun_cli(&["rrd", "verify"], &[&out]);
    assert!(ok, "rerun rrd verify: {text}");
    // What the viewer shows, as `rerun rrd print -vvv` dumps it: the
    // recording's name and properties, series named and coloured from the
    // palette (run a blue, run b orange), the summaries, and a blueprint
    // with the differences split per quantity.
    let (ok, dump) = rerun_cli(&["rrd", "print", "-vvv"], &[&out]);
    assert!(ok, "rerun rrd print: {}", &dump[..dump.len().min(2000)]);
    let rgba = |c: vbi::palette::Rgb| u32::from_be_bytes([c.0, c.1, c.2, 255]).to_string();
    for needed in [
        "[example1-case2 · coupled vs uncoupled-modal]".to_owned(),
        "[dynamic w [m] — coupled]".into(),
        "[static w [m] — uncoupled]".into(),
        "[wheel 1 F [N] — uncoupled]".into(),
        format!("[{}]", rgba(vbi::palette::run(0))),
        format!("[{}]", rgba(vbi::palette::run(1))),
        "[uncoupled-modal]".into(),
        "[Summary: coupled]".into(),
        "[Midspan deflection w [m] (up +; static grey)]".into(),
        "[Contact force per wheel F [N] (compression +)]".into(),
        "[Δ midspan deflection w a − b [m]]".into(),
        "[Δ contact force F a − b [N]]".into(),
        "[sim_time]".into(),
        "impact factor ".into(),
        "run coupled".into(),
    ] {
        assert!(dump.contains(&needed), "{needed:?} not in the replay's rrd");
    }
}

/// Entity paths holding scalar series in an `.rrd`, from `rerun rrd print`
/// (one line per chunk: `Chunk(…) with N rows (…) - /PATH - data columns: […]`).
fn scalar_paths(rrd: &Path) -> BTreeSet<String> {
    let (ok, text) = rerun_cli(&["rrd", "print"], &[rrd]);
    assert!(ok, "rerun rrd print: {text}");
    text.lines()
        .filter(|l| l.starts_with("Chunk(") && l.contains("Scalars"))
        .filter_map(|l| {
            let (_, rest) = l.split_once(" - /")?;
            let (path, _) = rest.split_once(" - data columns")?;
            Some(path.to_owned())
        })
        .collect()
}

/// Through the binary: `vbi run … --rerun save:X.rrd` writes a stream that
/// `rerun rrd verify` accepts, with the series paths `vbi replay` of the
/// same run's MCAP gives (under `runs/<name>/`).
#[test]
fn vbi_run_rerun_save_writes_a_verified_stream_on_the_replay_paths() {
    let dir = common::scratch("rerun-cli");
    let config = common::config_path("two-trucks.toml");
    let (mcap, rrd, replayed) = (dir.join("t.mcap"), dir.join("t.rrd"), dir.join("r.rrd"));
    let save = format!("save:{}", rrd.display());
    let o = common::vbi(
        &[
            "run",
            config.to_str().unwrap(),
            "-o",
            mcap.to_str().unwrap(),
            "--rerun",
            &save,
        ],
        &dir,
    );
    assert_eq!(o.status.code(), Some(0), "{}", common::stderr(&o));
    assert!(common::stderr(&o).contains("streamed to Rerun"));
    assert!(vbi::record::inspect(&mcap).unwrap().run_summary.is_some());
    let (ok, text) = rerun_cli(&["rrd", "verify"], &[&rrd]);
    assert!(ok, "rerun rrd verify: {text}");
    let save = format!("save:{}", replayed.display());
    let o = common::vbi(
        &[
            "replay",
            mcap.to_str().unwrap(),
            "--name",
            "t",
            "--rerun",
            &save,
        ],
        &dir,
    );
    assert_eq!(o.status.code(), Some(0), "{}", common::stderr(&o));
    let live = scalar_paths(&rrd);
    let replay: BTreeSet<String> = scalar_paths(&replayed)
        .into_iter()
        .filter_map(|p| p.strip_prefix("runs/t/").map(str::to_owned))
        .collect();
    assert!(live.contains("vehicles/1/contacts/force/2"), "{live:?}");
    assert!(live.contains("bridge/midspan/displacement"), "{live:?}");
    let missing: Vec<&String> = live.difference(&replay).collect();
    assert!(
        missing.is_empty(),
        "live paths the replay lacks: {missing:?}"
    );
    println!(
        "{} live series paths, all among the replay's {}",
        live.len(),
        replay.len()
    );
}

/// Rows per entity path of the scalar chunks in an `.rrd`, summed over its
/// chunks (`rerun rrd print`: `Chunk(…) with N rows (…) - /PATH - data columns: […]`).
fn scalar_rows(rrd: &Path) -> BTreeMap<String, u64> {
    let (ok, text) = rerun_cli(&["rrd", "print"], &[rrd]);
    assert!(ok, "rerun rrd print: {text}");
    let mut rows = BTreeMap::new();
    for line in text.lines() {
        if !(line.starts_with("Chunk(") && line.contains("Scalars")) {
            continue;
        }
        let parsed = line.split_once(" with ").and_then(|(_, rest)| {
            let (n, rest) = rest.split_once(" rows")?;
            let (_, rest) = rest.split_once(" - /")?;
            let (path, _) = rest.split_once(" - data columns")?;
            Some((path.to_owned(), n.trim().parse::<u64>().ok()?))
        });
        let (path, n) = parsed.unwrap_or_else(|| panic!("unexpected chunk line: {line}"));
        *rows.entry(path).or_insert(0) += n;
    }
    rows
}

/// A traffic run streams each vehicle only from its join to its leave, as
/// its MCAP records it: a vehicle's series hold exactly the recorded steps
/// of its window, the bridge's every recorded step.
#[test]
fn a_traffic_stream_holds_each_vehicle_only_while_it_is_active() {
    let dir = common::scratch("rerun-traffic");
    let short = ["traffic.duration=20.0"];
    let (mcap, rrd) = (dir.join("t.mcap"), dir.join("t.rrd"));
    run("traffic-two-lane.toml", &short, &mcap, &rrd);
    let (ok, text) = rerun_cli(&["rrd", "verify"], &[&rrd]);
    assert!(ok, "rerun rrd verify: {text}");
    let (_, sc) = common::scenario("traffic-two-lane.toml", &short);
    let traffic = sc.model.traffic.as_ref().expect("traffic");
    let every = sc.record_every.max(1);
    let recorded = |w: std::ops::Range<u64>| {
        (w.start..w.end.min(sc.steps + 1))
            .filter(|k| k % every == 0 || *k == sc.steps)
            .count() as u64
    };
    let rows = scalar_rows(&rrd);
    let all = recorded(0..u64::MAX);
    assert_eq!(
        rows.get("bridge/midspan/displacement"),
        Some(&all),
        "{rows:?}"
    );
    let n = traffic.generated.len();
    assert!(n >= 3, "{n} vehicles");
    for i in 0..n {
        let expected = recorded(traffic.join_step(i, sc.dt)..traffic.leave_step(i, sc.dt));
        assert!(
            expected > 0 && expected < all,
            "vehicle {i}: {expected} of {all}"
        );
        for path in [
            format!("vehicles/{i}/contacts/force/0"),
            format!("vehicles/{i}/state/z/0"),
        ] {
            assert_eq!(rows.get(&path), Some(&expected), "{path}");
        }
    }
    println!("{n} vehicles, each streamed over its own window of the {all} recorded steps");
}
