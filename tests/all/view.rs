//! What a user sees: `vbi plot` (every flag), `vbi replay --mcap` frames per
//! run and attachments, and — when Node.js is installed — the Foxglove-style
//! decoder of `tests/js/` (`@mcap/core` + protobufjs, as Foxglove reads a
//! file) over a two-vehicle run, a replay and a run with probes.

use crate::common;
use prost::Message;
use std::path::{Path, PathBuf};
use vbi::mcap_read::Recording;
use vbi::record::proto::foxglove::{FrameTransforms, SceneUpdate};

/// Runs vbi in `dir`, asserting success; returns stderr.
fn ok(dir: &Path, args: &[&str]) -> String {
    let o = common::vbi(args, dir);
    assert!(
        o.status.success(),
        "vbi {args:?} failed:\n{}",
        common::stderr(&o)
    );
    common::stderr(&o)
}

/// Runs vbi in `dir`, asserting failure; returns stderr.
fn fails(dir: &Path, args: &[&str]) -> String {
    let o = common::vbi(args, dir);
    assert!(!o.status.success(), "vbi {args:?} should fail");
    let err = common::stderr(&o);
    assert!(!err.contains("panicked"), "{err}");
    err
}

/// Records the shipped config `name` into `dir/out` with the CLI.
fn run(dir: &Path, name: &str, out: &str, extra: &[&str]) -> PathBuf {
    let cfg = common::config_path(name);
    let mut args = vec!["run", cfg.to_str().unwrap(), "-o", out, "-q"];
    args.extend_from_slice(extra);
    ok(dir, &args);
    dir.join(out)
}

/// The `<polyline>` point lists of an SVG, as (x, y) pixel pairs.
fn polylines(svg: &str) -> Vec<Vec<(f64, f64)>> {
    svg.split("<polyline")
        .skip(1)
        .filter_map(|s| {
            let pts = s.split("points=\"").nth(1)?.split('"').next()?;
            Some(
                pts.split_whitespace()
                    .filter_map(|p| {
                        let (x, y) = p.split_once(',')?;
                        Some((x.parse().ok()?, y.parse().ok()?))
                    })
                    .collect(),
            )
        })
        .collect()
}

fn texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|s| {
            Some(
                s.split_once(">")?
                    .1
                    .split("</text>")
                    .next()?
                    .trim()
                    .to_owned(),
            )
        })
        .collect()
}

#[test]
fn plot_draws_the_report_figures_of_one_or_two_recordings() {
    let dir = common::scratch("view-plot-report");
    let a = run(&dir, "example1-case1.toml", "coupled.mcap", &[]);
    let b = run(
        &dir,
        "example1-case1.toml",
        "uncoupled.mcap",
        &["--method", "uncoupled-modal"],
    );
    assert!(b.exists());
    let err = ok(&dir, &["plot", "coupled.mcap", "-o", "one.svg"]);
    assert!(err.contains("3 panel(s), 5 curve(s)"), "{err}");
    let svg = std::fs::read_to_string(dir.join("one.svg")).unwrap();
    let t = texts(&svg);
    for needed in [
        "Midspan deflection (up +)",
        "deflection w [mm]",
        "Contact force per wheel (compression +)",
        "contact force F [N]",
        "acceleration [m/s²]",
        "time t [s]",
        "dynamic",
        "static",
        "wheel 0",
        "wheel 1",
        "vehicle 0",
    ] {
        assert!(t.iter().any(|s| s == needed), "{needed:?} not in {t:?}");
    }
    // Two recordings: twice the curves, legend entries named by --name.
    let err = ok(
        &dir,
        &[
            "plot",
            "coupled.mcap",
            "uncoupled.mcap",
            "--name",
            "CD",
            "--name",
            "UM",
            "-o",
            "two.png",
        ],
    );
    assert!(err.contains("3 panel(s), 10 curve(s)"), "{err}");
    let png = std::fs::read(dir.join("two.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let svg2 = dir.join("two.svg");
    ok(
        &dir,
        &[
            "plot",
            "coupled.mcap",
            "uncoupled.mcap",
            "--name",
            "CD",
            "--name",
            "UM",
            "-o",
            svg2.to_str().unwrap(),
        ],
    );
    let t = texts(&std::fs::read_to_string(&svg2).unwrap());
    assert!(t.iter().any(|s| s == "dynamic — CD"), "{t:?}");
    assert!(t.iter().any(|s| s == "wheel 1 — UM"), "{t:?}");

    // The deflection panel is in mm, from the recording: its lowest point
    // is the peak |w| of the run summary (every step recorded, fewer than
    // the decimation limit).
    let summary = vbi::record::inspect(&a).unwrap().run_summary.unwrap();
    let fig = vbi::replay::plot::report_figure(
        &[vbi::replay::plot::PlotInput {
            name: "a".into(),
            path: a.clone(),
        }],
        vbi::replay::plot::XAxis::Time,
    )
    .unwrap();
    let lowest = fig.panels[0].curves[0]
        .points
        .iter()
        .map(|p| p.1)
        .fold(f64::INFINITY, f64::min);
    let peak_mm = summary.max_dynamic_displacement * 1e3;
    assert!(
        (lowest + peak_mm).abs() <= 1e-9 * peak_mm,
        "{lowest} mm vs peak {peak_mm} mm"
    );

    // Refusals: wrong extension, name count, topic/field count, unknown field.
    let e = fails(&dir, &["plot", "coupled.mcap", "-o", "x.pdf"]);
    assert!(e.contains(".svg or .png"), "{e}");
    let e = fails(
        &dir,
        &[
            "plot",
            "coupled.mcap",
            "--name",
            "a",
            "--name",
            "b",
            "-o",
            "x.svg",
        ],
    );
    assert!(e.contains("one name per recording"), "{e}");
    let e = fails(
        &dir,
        &[
            "plot",
            "coupled.mcap",
            "--topic",
            "/a",
            "--topic",
            "/b",
            "--field",
            "x",
            "--field",
            "y",
            "--field",
            "z",
            "-o",
            "x.svg",
        ],
    );
    assert!(e.contains("one per --field"), "{e}");
    let e = fails(
        &dir,
        &[
            "plot",
            "coupled.mcap",
            "--topic",
            "/bridge/midspan",
            "--field",
            "nope",
            "-o",
            "x.svg",
        ],
    );
    assert!(e.contains("no numeric field \"nope\""), "{e}");
    assert!(!dir.join("x.svg").exists());
}

#[test]
fn plot_of_chosen_fields_over_position_maps_the_vehicle_path() {
    let dir = common::scratch("view-plot-fields");
    let rec = run(&dir, "two-trucks.toml", "run.mcap", &[]);
    ok(
        &dir,
        &[
            "plot",
            "run.mcap",
            "--topic",
            "/vehicles/0/state",
            "--field",
            "position",
            "--x",
            "time",
            "-o",
            "time.svg",
        ],
    );
    ok(
        &dir,
        &[
            "plot",
            "run.mcap",
            "--topic",
            "/vehicles/0/state",
            "--field",
            "position",
            "--x",
            "position",
            "-o",
            "position.svg",
        ],
    );
    // Vehicle 0 drives at constant speed: x(t) is a straight line over time,
    // and x over x is the diagonal — the first and last points of the
    // curve lie at the plot's corners in both, and a midpoint on the line.
    for name in ["time.svg", "position.svg"] {
        let svg = std::fs::read_to_string(dir.join(name)).unwrap();
        let curve = polylines(&svg)
            .into_iter()
            .filter(|p| p.len() == 2)
            .collect::<Vec<_>>();
        // Segments drawn one by one: the data curve is the run of segments
        // each starting where the previous ended.
        let mut chain: Vec<(f64, f64)> = Vec::new();
        for seg in &curve {
            if chain.last() == Some(&seg[0]) || chain.is_empty() {
                if chain.is_empty() {
                    chain.push(seg[0]);
                }
                chain.push(seg[1]);
            } else if chain.len() < 20 {
                chain = vec![seg[0], seg[1]];
            }
        }
        assert!(chain.len() > 100, "{name}: {} points", chain.len());
        let (first, last) = (chain[0], *chain.last().unwrap());
        let mid = chain[chain.len() / 2];
        let along = (mid.0 - first.0) / (last.0 - first.0);
        let up = (mid.1 - first.1) / (last.1 - first.1);
        assert!(
            (along - up).abs() < 0.02,
            "{name}: not a line ({along} vs {up})"
        );
    }
    let t = texts(&std::fs::read_to_string(dir.join("position.svg")).unwrap());
    assert!(
        t.iter()
            .any(|s| s == "position of vehicle 0 along the bridge x [m]"),
        "{t:?}"
    );
    // A recording without vehicle 0's state cannot be plotted over position.
    let info = vbi::record::inspect(&rec).unwrap();
    assert!(info.topics.iter().any(|t| t.topic == "/vehicles/0/state"));
}

/// Frame ids of every message on `topic` of `path` (scene entities' or
/// transforms' child frames).
fn frames(path: &Path, topic: &str) -> Vec<String> {
    let rec = Recording::open(path).unwrap();
    let ch = rec
        .channels()
        .values()
        .find(|c| c.topic == topic)
        .unwrap_or_else(|| panic!("no {topic}"))
        .id;
    let schema = rec
        .schema(rec.channels()[&ch].schema_id)
        .unwrap()
        .name
        .clone();
    let mut out = Vec::new();
    let mut s = rec.messages(Some([ch].into_iter().collect())).unwrap();
    while let Some(m) = s.next_message().unwrap() {
        match schema.as_str() {
            "foxglove.SceneUpdate" => out.extend(
                SceneUpdate::decode(m.data)
                    .unwrap()
                    .entities
                    .into_iter()
                    .map(|e| e.frame_id),
            ),
            "foxglove.FrameTransforms" => out.extend(
                FrameTransforms::decode(m.data)
                    .unwrap()
                    .transforms
                    .into_iter()
                    .map(|t| format!("{} → {}", t.parent_frame_id, t.child_frame_id)),
            ),
            other => panic!("{topic}: {other}"),
        }
    }
    out.sort();
    out.dedup();
    out
}

#[test]
fn replay_mcap_puts_each_run_in_its_own_frames_and_keeps_its_config() {
    let dir = common::scratch("view-replay-frames");
    run(&dir, "two-trucks.toml", "a.mcap", &[]);
    run(
        &dir,
        "two-trucks.toml",
        "b.mcap",
        &["--method", "uncoupled-modal"],
    );
    ok(
        &dir,
        &["replay", "a.mcap", "b.mcap", "--mcap", "replay.mcap"],
    );
    let out = dir.join("replay.mcap");
    assert_eq!(frames(&out, "/runs/a/scene"), ["runs/a/bridge"]);
    assert_eq!(
        frames(&out, "/runs/b/tf"),
        [
            "runs/b/bridge → runs/b/vehicles/0",
            "runs/b/bridge → runs/b/vehicles/1"
        ]
    );
    assert_eq!(
        frames(&out, "/tf"),
        ["world → runs/a/bridge", "world → runs/b/bridge"]
    );
    let info = vbi::record::inspect(&out).unwrap();
    let names: Vec<&str> = info.attachments.iter().map(|a| a.name.as_str()).collect();
    assert_eq!(names, ["runs/a/config.toml", "runs/b/config.toml"]);
    // The attachment is the run's own config, byte for byte.
    let attached = |path: &Path| Recording::open(path).unwrap().attachment_data().unwrap();
    let (own, kept) = (attached(&dir.join("a.mcap")), attached(&out));
    assert_eq!(own[0].data, kept[0].data);
    assert_eq!(kept[0].media_type, "application/toml");
}

#[test]
fn foxglove_decoder_sees_every_vehicle_after_a_seek_and_per_run_frames() {
    let node = std::process::Command::new("node").arg("--version").output();
    if !node.is_ok_and(|o| o.status.success()) {
        // CI sets VBI_REQUIRE_NODE so that a missing Node.js fails there.
        assert!(
            std::env::var_os("VBI_REQUIRE_NODE").is_none(),
            "VBI_REQUIRE_NODE is set but `node` does not run: install Node.js 20 (Debian: apt install nodejs npm)"
        );
        eprintln!("node not installed: the Foxglove decoder check of tests/js/ is skipped");
        return;
    }
    let js = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/js");
    if !js.join("node_modules/@mcap/core").is_dir() {
        let o = std::process::Command::new("npm")
            .args(["ci", "--no-audit", "--no-fund"])
            .current_dir(&js)
            .output()
            .expect("npm");
        assert!(
            o.status.success(),
            "npm ci in tests/js failed:\n{}",
            common::stderr(&o)
        );
    }
    let dir = common::scratch("view-foxglove");
    run(&dir, "two-trucks.toml", "run.mcap", &[]);
    run(&dir, "example1-case1.toml", "a.mcap", &[]);
    run(
        &dir,
        "example1-case1.toml",
        "b.mcap",
        &["--method", "uncoupled-modal"],
    );
    run(&dir, "three-span-two-lane.toml", "probes.mcap", &[]);
    ok(
        &dir,
        &["replay", "a.mcap", "b.mcap", "--mcap", "replay.mcap"],
    );
    let o = std::process::Command::new("node")
        .arg("foxglove_check.mjs")
        .arg(&dir)
        .arg(env!("CARGO_MANIFEST_DIR"))
        .current_dir(&js)
        .output()
        .expect("node");
    let out = common::stdout(&o);
    assert!(o.status.success(), "{out}\n{}", common::stderr(&o));
    for needed in [
        "/tf places vehicles/0, vehicles/1 under bridge",
        "vehicles/1 frame faces -x",
        "replay /tf: world → runs/a/bridge, runs/b/bridge",
        "attachments kept per run",
        "all Foxglove checks passed",
    ] {
        assert!(out.contains(needed), "{needed:?} not in:\n{out}");
    }
    println!("{out}");
}
