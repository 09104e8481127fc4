//! Every flag of `vbi run`, `diff`, `replay`, `compare`, `modes` and `info`,
//! through the real binary: each test checks the flag's effect on the
//! output (a file, an exit code, a changed figure), not only that it parses.

use crate::common;

use common::{stderr, stdout, vbi, QUARTER_CAR};
use std::path::{Path, PathBuf};
use vbi::record::{inspect, RecordingInfo};

/// A scratch directory holding `car.toml` (the quarter car).
fn setup(test: &str) -> (PathBuf, PathBuf) {
    let dir = common::scratch(&format!("flags-{test}"));
    let cfg = common::write_config(&dir, "car.toml", QUARTER_CAR);
    (dir, cfg)
}

/// `vbi run CONFIG -o OUT EXTRA…`, which must succeed (its report printed:
/// no terminal, so no progress bar).
fn run_ok(dir: &Path, cfg: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec!["run", cfg.to_str().unwrap(), "-o", out.to_str().unwrap()];
    args.extend_from_slice(extra);
    let o = vbi(&args, dir);
    assert_eq!(o.status.code(), Some(0), "{args:?}: {}", stderr(&o));
    o
}

fn count(info: &RecordingInfo, topic: &str) -> u64 {
    info.topics
        .iter()
        .find(|t| t.topic == topic)
        .map_or(0, |t| t.message_count)
}

fn has_topic(info: &RecordingInfo, topic: &str) -> bool {
    info.topics.iter().any(|t| t.topic == topic)
}

/// Files under `dir` whose name contains `needle` (for the refusals of a
/// build without Rerun).
#[cfg(not(feature = "rerun"))]
fn files_with(dir: &Path, needle: &str) -> Vec<PathBuf> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.to_string_lossy().contains(needle))
        .collect()
}

/// The impact factor printed by `vbi run`.
fn impact_factor(o: &std::process::Output) -> f64 {
    let text = stdout(o);
    let rest = text
        .split("impact factor ")
        .nth(1)
        .unwrap_or_else(|| panic!("no impact factor in {text}"));
    rest.split_whitespace().next().unwrap().parse().unwrap()
}

// ---------------------------------------------------------------- vbi run

#[test]
fn run_output_and_default_output() {
    let (dir, cfg) = setup("run-output");
    let out = dir.join("chosen.mcap");
    run_ok(&dir, &cfg, &out, &[]);
    assert!(inspect(&out).unwrap().run_summary.is_some());
    // Without -o: recordings/<config stem>.mcap under the working directory.
    let o = vbi(&["run", cfg.to_str().unwrap(), "-q"], &dir);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let default = dir.join("recordings").join("car.mcap");
    assert!(inspect(&default).unwrap().run_summary.is_some());
    assert_eq!(
        std::fs::read(&out).unwrap(),
        std::fs::read(&default).unwrap(),
        "same run, same bytes"
    );
}

#[test]
fn run_set_changes_the_run() {
    let (dir, cfg) = setup("run-set");
    let (a, b) = (dir.join("a.mcap"), dir.join("b.mcap"));
    let fast = run_ok(&dir, &cfg, &a, &[]);
    let slow = run_ok(&dir, &cfg, &b, &["--set", "vehicles.0.speed=10"]);
    let (ia, ib) = (inspect(&a).unwrap(), inspect(&b).unwrap());
    // Half the speed, twice the crossing time: about twice the steps.
    let (sa, sb) = (
        ia.run_summary.unwrap().steps as f64,
        ib.run_summary.unwrap().steps as f64,
    );
    assert!((sb / sa - 2.0).abs() < 0.01, "{sa} {sb}");
    assert_ne!(impact_factor(&fast), impact_factor(&slow));
}

#[test]
fn run_method_selects_the_solver() {
    let (dir, cfg) = setup("run-method");
    let out = dir.join("m.mcap");
    run_ok(&dir, &cfg, &out, &["--method", "uncoupled-modal"]);
    let info = inspect(&out).unwrap();
    assert_eq!(info.metadata["vbi.run"]["method"], "uncoupled-modal");
    assert_eq!(info.run_summary.clone().unwrap().method, "uncoupled-modal");
    assert!(has_topic(&info, "/solver/iterations"));
    // A method that does not exist is a usage error listing the choices.
    let o = vbi(
        &["run", cfg.to_str().unwrap(), "--method", "euler", "-q"],
        &dir,
    );
    assert_eq!(o.status.code(), Some(2));
    let msg = stderr(&o);
    assert!(
        msg.contains("coupled") && msg.contains("uncoupled-full"),
        "{msg}"
    );
}

#[test]
fn run_record_every_decimates_the_channels() {
    let (dir, cfg) = setup("run-every");
    let (a, b) = (dir.join("a.mcap"), dir.join("b.mcap"));
    run_ok(&dir, &cfg, &a, &["--scene-rate", "0"]);
    run_ok(
        &dir,
        &cfg,
        &b,
        &["--scene-rate", "0", "--record-every", "10"],
    );
    let (ia, ib) = (inspect(&a).unwrap(), inspect(&b).unwrap());
    let steps = ia.run_summary.clone().unwrap().steps;
    assert_eq!(count(&ia, "/bridge/midspan"), steps + 1);
    // Every 10th step, plus the last one when it is not a multiple of 10.
    let expected = steps / 10 + 1 + u64::from(steps % 10 != 0);
    assert_eq!(count(&ib, "/bridge/midspan"), expected);
    assert_eq!(ib.run_summary.unwrap().decimation, 10);
}

/// Every message of an MCAP file: channel topic, sequence, log time, bytes.
fn messages(path: &Path) -> Vec<(String, u32, u64, Vec<u8>)> {
    let bytes = std::fs::read(path).unwrap();
    mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| {
            let m = m.unwrap();
            (
                m.channel.topic.clone(),
                m.sequence,
                m.log_time,
                m.data.into_owned(),
            )
        })
        .collect()
}

#[test]
fn run_compression_chooses_the_chunk_codec_and_keeps_the_messages() {
    let (dir, cfg) = setup("run-compression");
    let runs = [("zstd", "zstd"), ("lz4", "lz4"), ("none", "")];
    let mut sizes = Vec::new();
    for (flag, _) in runs {
        let out = dir.join(format!("{flag}.mcap"));
        run_ok(&dir, &cfg, &out, &["--compression", flag, "-q"]);
        sizes.push(std::fs::metadata(&out).unwrap().len());
    }
    let default = dir.join("default.mcap");
    run_ok(&dir, &cfg, &default, &["-q"]);
    let reference = messages(&dir.join("zstd.mcap"));
    assert!(reference.len() > 1000, "{}", reference.len());
    for (flag, codec) in runs {
        let out = dir.join(format!("{flag}.mcap"));
        let bytes = std::fs::read(&out).unwrap();
        let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
        assert!(!summary.chunk_indexes.is_empty());
        assert!(
            summary.chunk_indexes.iter().all(|c| c.compression == codec),
            "{flag}: {:?}",
            summary.chunk_indexes[0].compression
        );
        // The codec changes the chunks' bytes, never what they hold.
        assert!(messages(&out) == reference, "{flag}: messages differ");
    }
    // zstd is the default; compressed files are smaller than stored ones.
    let bytes = std::fs::read(&default).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    assert!(summary
        .chunk_indexes
        .iter()
        .all(|c| c.compression == "zstd"));
    assert!(messages(&default) == reference);
    assert!(sizes[0] < sizes[2] && sizes[1] < sizes[2], "{sizes:?}");
    // The same key in the config file; an unknown codec names the key and the choices.
    let o = vbi(
        &[
            "run",
            cfg.to_str().unwrap(),
            "-q",
            "-o",
            "x.mcap",
            "--set",
            "solver.compression=\"gzip\"",
        ],
        &dir,
    );
    assert_ne!(o.status.code(), Some(0));
    let msg = stderr(&o);
    assert!(
        msg.contains("solver.compression") && msg.contains("lz4"),
        "{msg}"
    );
    assert!(!dir.join("x.mcap").exists());
    let o = vbi(
        &["run", cfg.to_str().unwrap(), "--compression", "gzip"],
        &dir,
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

#[test]
fn run_scene_rate_sets_the_scene_frames() {
    let (dir, cfg) = setup("run-scene");
    let (none, ten) = (dir.join("none.mcap"), dir.join("ten.mcap"));
    run_ok(&dir, &cfg, &none, &["--scene-rate", "0"]);
    run_ok(&dir, &cfg, &ten, &["--scene-rate", "10"]);
    let (i0, i10) = (inspect(&none).unwrap(), inspect(&ten).unwrap());
    assert!(!has_topic(&i0, "/scene") && !has_topic(&i0, "/tf"));
    // Frames at t = 0, 0.1, … up to the end of the run.
    let summary = i10.run_summary.clone().unwrap();
    let frames = (summary.simulated_time * 10.0 + 1e-9).floor() as u64 + 1;
    assert_eq!(count(&i10, "/scene"), frames);
    assert_eq!(i10.metadata["vbi.run"]["scene_rate"], "10");
    let o = vbi(
        &["run", cfg.to_str().unwrap(), "--scene-rate", "-1", "-q"],
        &dir,
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

#[test]
fn run_quiet_prints_nothing_and_records_the_same() {
    let (dir, cfg) = setup("run-quiet");
    let (a, b) = (dir.join("a.mcap"), dir.join("b.mcap"));
    let loud = run_ok(&dir, &cfg, &a, &[]);
    let quiet = run_ok(&dir, &cfg, &b, &["-q"]);
    // The report goes; no progress bar either way (not a terminal).
    assert!(stdout(&loud).contains("impact factor"), "{}", stdout(&loud));
    assert!(
        stderr(&loud).contains("next: `vbi info"),
        "{}",
        stderr(&loud)
    );
    assert_eq!(stdout(&quiet), "");
    assert_eq!(stderr(&quiet), "");
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
}

#[test]
fn run_json_prints_the_summary_for_scripts() {
    let (dir, cfg) = setup("run-json");
    let out = dir.join("j.mcap");
    let o = run_ok(&dir, &cfg, &out, &["--json"]);
    let json: serde_json::Value = serde_json::from_str(&stdout(&o)).expect("JSON on stdout");
    let summary = inspect(&out).unwrap().run_summary.unwrap();
    assert_eq!(json["impact_factor"].as_f64(), Some(summary.impact_factor));
    assert_eq!(json["steps"].as_u64(), Some(summary.steps));
    assert_eq!(json["dt"].as_f64(), Some(summary.dt));
    assert_eq!(json["status"], "COMPLETED");
    assert_eq!(json["method"], "coupled");
    assert_eq!(json["output"].as_str(), out.to_str());
    assert!(json["stable_dt"].as_f64().unwrap() >= summary.dt);
    assert_eq!(stderr(&o), "", "nothing but the JSON");
    // With -q as well: still the JSON.
    let q = run_ok(&dir, &cfg, &out, &["--json", "-q"]);
    assert!(serde_json::from_str::<serde_json::Value>(&stdout(&q)).is_ok());
}

#[test]
fn run_says_when_it_replaces_a_file_and_which_limit_binds() {
    let (dir, cfg) = setup("run-replace");
    let out = dir.join("r.mcap");
    let first = run_ok(&dir, &cfg, &out, &[]);
    assert!(!stderr(&first).contains("replaced"), "{}", stderr(&first));
    assert!(
        stderr(&first).contains("(stable limit "),
        "{}",
        stderr(&first)
    );
    let again = run_ok(&dir, &cfg, &out, &["--set", "vehicles.0.speed=15"]);
    assert!(
        stderr(&again).contains("replaced the earlier file"),
        "{}",
        stderr(&again)
    );
    // The uncoupled method has no stability limit: none is printed.
    let newmark = run_ok(&dir, &cfg, &out, &["--method", "uncoupled-modal"]);
    assert!(
        !stderr(&newmark).contains("stable limit"),
        "{}",
        stderr(&newmark)
    );
}

#[cfg(not(feature = "rerun"))]
#[test]
fn run_rerun_without_the_feature_exits_2_and_writes_nothing() {
    let (dir, cfg) = setup("run-rerun");
    let out = dir.join("out.mcap");
    let o = vbi(
        &[
            "run",
            cfg.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--rerun",
            "save:x.rrd",
            "-q",
        ],
        &dir,
    );
    let msg = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{msg}");
    assert!(
        msg.contains("cargo build --release --features rerun"),
        "{msg}"
    );
    assert!(files_with(&dir, ".mcap").is_empty(), "left an MCAP");
    assert!(files_with(&dir, ".rrd").is_empty(), "left an .rrd");
    assert!(!dir.join("recordings").exists());
    // A malformed target is a usage error whatever the build.
    let o = vbi(
        &["run", cfg.to_str().unwrap(), "--rerun", "save:x.mcap"],
        &dir,
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains(".rrd"), "{}", stderr(&o));
}

// ---------------------------------------------------------------- vbi diff

/// Two recordings of the quarter car: `a` as shipped and `b` with a body
/// mass 0.1 % heavier (the same steps, slightly different figures).
fn two_runs(test: &str) -> (PathBuf, PathBuf, PathBuf) {
    let (dir, cfg) = setup(test);
    let (a, b) = (dir.join("a.mcap"), dir.join("b.mcap"));
    let every = ["--record-every", "20", "--scene-rate", "0"];
    run_ok(&dir, &cfg, &a, &every);
    let mut heavier = every.to_vec();
    heavier.extend(["--set", "vehicles.0.body_mass=3603.6"]);
    run_ok(&dir, &cfg, &b, &heavier);
    (dir, a, b)
}

fn diff(dir: &Path, a: &Path, b: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec!["diff", a.to_str().unwrap(), b.to_str().unwrap()];
    args.extend_from_slice(extra);
    vbi(&args, dir)
}

fn diff_json(dir: &Path, a: &Path, b: &Path, extra: &[&str]) -> (i32, serde_json::Value) {
    let mut args = vec!["--json"];
    args.extend_from_slice(extra);
    let o = diff(dir, a, b, &args);
    let code = o.status.code().unwrap();
    assert!(code < 2, "{}", stderr(&o));
    (
        code,
        serde_json::from_slice(&o.stdout).expect("JSON report"),
    )
}

fn compared_topics(report: &serde_json::Value) -> Vec<String> {
    let mut t: Vec<String> = report["fields"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["topic"].as_str().unwrap().to_owned())
        .collect();
    t.dedup();
    t
}

#[test]
fn diff_exit_codes_json_and_tolerances() {
    let (dir, a, b) = two_runs("diff-tol");
    // Identical files: exit 0; different ones: exit 1.
    assert_eq!(diff(&dir, &a, &a, &[]).status.code(), Some(0));
    let table = diff(&dir, &a, &b, &[]);
    assert_eq!(table.status.code(), Some(1));
    assert!(serde_json::from_slice::<serde_json::Value>(&table.stdout).is_err());
    let (code, report) = diff_json(&dir, &a, &b, &[]);
    assert_eq!((code, report["differs"].as_bool()), (1, Some(true)));
    // --rtol: 0.1 % of mass moves no field by 10 % of its peak.
    let (code, report) = diff_json(&dir, &a, &b, &["--rtol", "0.1"]);
    assert_eq!(code, 0, "{report}");
    assert_eq!(report["tolerance"]["rtol"].as_f64(), Some(0.1));
    // --atol: 1 m or N or … covers every field but the forces (~40 kN).
    let (code, report) = diff_json(&dir, &a, &b, &["--atol", "1"]);
    assert_eq!(code, 1);
    let over: Vec<&str> = report["fields"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|f| !f["within"].as_bool().unwrap())
        .map(|f| f["field"].as_str().unwrap())
        .collect();
    assert!(
        !over.is_empty() && over.iter().all(|f| f.contains("force")),
        "{over:?}"
    );
    // --tolerances: a file loosening the forces on top of --atol 1.
    let tol = common::write_config(
        &dir,
        "tol.toml",
        "[[rule]]\nfield = \"*force\"\nrtol = 0.1\n",
    );
    let (code, _) = diff_json(
        &dir,
        &a,
        &b,
        &["--atol", "1", "--tolerances", tol.to_str().unwrap()],
    );
    assert_eq!(code, 0);
    let o = diff(&dir, &a, &b, &["--rtol", "-1"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn diff_topic_field_and_align_select_what_is_compared() {
    let (dir, a, b) = two_runs("diff-select");
    let (_, all) = diff_json(&dir, &a, &b, &[]);
    assert!(compared_topics(&all).len() > 2);
    let (_, mid) = diff_json(&dir, &a, &b, &["--topic", "/bridge/midspan"]);
    assert_eq!(compared_topics(&mid), ["/bridge/midspan"]);
    let (_, field) = diff_json(&dir, &a, &b, &["--field", "displacement"]);
    let fields = field["fields"].as_array().unwrap();
    assert!(!fields.is_empty());
    assert!(
        fields.iter().all(|f| f["field"] == "displacement"),
        "{field}"
    );
    let (_, time) = diff_json(&dir, &a, &b, &["--align", "time"]);
    let (_, pos) = diff_json(&dir, &a, &b, &["--align", "position"]);
    assert_eq!(time["alignment"], "time");
    assert_eq!(pos["alignment"], "position");
    assert_ne!(time["unit"], pos["unit"]);
}

#[test]
fn diff_plot_writes_an_svg_of_the_asked_number_of_fields() {
    let (dir, a, b) = two_runs("diff-plot");
    let svg = dir.join("worst.svg");
    let o = diff(
        &dir,
        &a,
        &b,
        &["--plot", svg.to_str().unwrap(), "--plot-fields", "2"],
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("plot of the 2 worst field(s)"),
        "{}",
        stderr(&o)
    );
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(
        text.starts_with("<svg") || text.contains("<svg"),
        "not an SVG"
    );
    let o = diff(
        &dir,
        &a,
        &b,
        &["--plot", svg.to_str().unwrap(), "--plot-fields", "3"],
    );
    assert!(
        stderr(&o).contains("plot of the 3 worst field(s)"),
        "{}",
        stderr(&o)
    );
    // --plot-fields without --plot is a usage error.
    let o = diff(&dir, &a, &b, &["--plot-fields", "3"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--plot"), "{}", stderr(&o));
}

// ---------------------------------------------------------------- vbi replay

#[test]
fn replay_mcap_names_and_align() {
    let (dir, a, b) = two_runs("replay");
    let out = dir.join("replay.mcap");
    let args = |extra: &[&str]| {
        let mut v = vec![
            "replay".to_owned(),
            a.to_str().unwrap().to_owned(),
            b.to_str().unwrap().to_owned(),
            "--mcap".to_owned(),
            out.to_str().unwrap().to_owned(),
        ];
        v.extend(extra.iter().map(|s| s.to_string()));
        v
    };
    let run = |extra: &[&str]| {
        let v = args(extra);
        let refs: Vec<&str> = v.iter().map(String::as_str).collect();
        vbi(&refs, &dir)
    };
    let o = run(&[]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let info = inspect(&out).unwrap();
    assert!(
        has_topic(&info, "/runs/a/bridge/midspan"),
        "{:?}",
        info.topics
    );
    assert!(info.topics.iter().any(|t| t.topic.starts_with("/diff/")));
    let o = run(&["--name", "light", "--name", "heavy"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let info = inspect(&out).unwrap();
    assert!(has_topic(&info, "/runs/light/bridge/midspan"));
    assert!(has_topic(&info, "/runs/heavy/bridge/midspan"));
    assert!(!has_topic(&info, "/runs/a/bridge/midspan"));
    // One name for two recordings is refused.
    assert_eq!(run(&["--name", "only"]).status.code(), Some(2));
    // --align time is the MCAP's own; position alignment is refused there.
    assert_eq!(run(&["--align", "time"]).status.code(), Some(0));
    let o = run(&["--align", "position"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--align position"), "{}", stderr(&o));
    // An output is required.
    let o = vbi(&["replay", a.to_str().unwrap()], &dir);
    assert_eq!(o.status.code(), Some(2));
}

#[cfg(not(feature = "rerun"))]
#[test]
fn replay_rerun_without_the_feature_exits_2_and_writes_nothing() {
    let (dir, a, _) = two_runs("replay-rerun");
    let o = vbi(
        &["replay", a.to_str().unwrap(), "--rerun", "save:r.rrd"],
        &dir,
    );
    assert_eq!(o.status.code(), Some(2));
    let msg = stderr(&o);
    assert!(msg.contains("--features rerun"), "{msg}");
    assert!(msg.contains("--mcap OUT.mcap"), "{msg}");
    assert!(files_with(&dir, ".rrd").is_empty());
}

// ---------------------------------------------------------------- vbi compare

#[test]
fn compare_methods_set_and_repeat() {
    let (dir, cfg) = setup("compare");
    let c = cfg.to_str().unwrap();
    let o = vbi(
        &["compare", c, "--methods", "coupled,uncoupled-modal"],
        &dir,
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let table = stdout(&o);
    assert!(
        table.contains("uncoupled-modal") && !table.contains("uncoupled-full"),
        "{table}"
    );
    let o = vbi(&["compare", c, "--methods", "coupled"], &dir);
    let one = stdout(&o);
    assert!(!one.contains("uncoupled"), "{one}");
    // --set reaches every method: a 4-mode bridge in the header.
    let o = vbi(
        &[
            "compare",
            c,
            "--methods",
            "coupled",
            "--set",
            "bridge.modes=4",
        ],
        &dir,
    );
    assert!(stdout(&o).contains("4 mode(s)"), "{}", stdout(&o));
    assert!(one.contains("6 mode(s)"), "{one}");
    let o = vbi(
        &["compare", c, "--methods", "coupled", "--repeat", "2"],
        &dir,
    );
    assert_eq!(o.status.code(), Some(0));
    for bad in [&["--repeat", "0"][..], &["--methods", "euler"][..]] {
        let mut args = vec!["compare", c];
        args.extend_from_slice(bad);
        let o = vbi(&args, &dir);
        assert_eq!(o.status.code(), Some(2), "{bad:?}");
        assert!(stderr(&o).contains(bad[0]), "{}", stderr(&o));
    }
}

#[test]
fn compare_json_has_one_object_per_method() {
    let (dir, cfg) = setup("compare-json");
    let c = cfg.to_str().unwrap();
    let o = vbi(
        &[
            "compare",
            c,
            "--methods",
            "coupled,uncoupled-modal",
            "--json",
        ],
        &dir,
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let json: serde_json::Value = serde_json::from_str(&stdout(&o)).expect("JSON");
    assert_eq!(json["reference"], "coupled");
    let methods = json["methods"].as_array().unwrap();
    assert_eq!(methods.len(), 2);
    assert_eq!(methods[0]["method"], "coupled");
    assert_eq!(methods[0]["relative_l2"].as_f64(), Some(0.0));
    assert!(methods[0]["mean_iterations"].is_null());
    // The modal iteration follows the coupled method closely and iterates.
    let l2 = methods[1]["relative_l2"].as_f64().unwrap();
    assert!(l2 > 0.0 && l2 < 1e-2, "{l2}");
    assert!(methods[1]["mean_iterations"].as_f64().unwrap() >= 1.0);
    let f = |m: &serde_json::Value| m["impact_factor"].as_f64().unwrap();
    assert!((f(&methods[0]) - f(&methods[1])).abs() < 1e-2);
}

// ---------------------------------------------------------------- vbi modes, info

#[test]
fn modes_set_changes_the_mode_count() {
    let (dir, cfg) = setup("modes");
    let o = vbi(
        &["modes", cfg.to_str().unwrap(), "--set", "bridge.modes=3"],
        &dir,
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stdout(&o).contains("bridge: 3 modes"), "{}", stdout(&o));
}

#[test]
fn info_table_and_json() {
    let (dir, cfg) = setup("info");
    let out = dir.join("i.mcap");
    run_ok(&dir, &cfg, &out, &["--record-every", "50"]);
    let o = vbi(&["info", out.to_str().unwrap()], &dir);
    assert_eq!(o.status.code(), Some(0));
    assert!(stdout(&o).contains("/bridge/midspan"));
    assert!(serde_json::from_slice::<serde_json::Value>(&o.stdout).is_err());
    let o = vbi(&["info", out.to_str().unwrap(), "--json"], &dir);
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON");
    let info = inspect(&out).unwrap();
    let midspan = json["topics"]
        .as_array()
        .unwrap()
        .iter()
        .find(|t| t["topic"] == "/bridge/midspan")
        .unwrap();
    assert_eq!(
        midspan["message_count"].as_u64(),
        Some(count(&info, "/bridge/midspan"))
    );
    let o = vbi(&["info", dir.join("missing.mcap").to_str().unwrap()], &dir);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn run_long_output_flag_writes_where_it_says() {
    let (dir, cfg) = setup("run-long-output");
    let out = dir.join("long-form.mcap");
    let o = vbi(
        &[
            "run",
            cfg.to_str().unwrap(),
            "--output",
            out.to_str().unwrap(),
        ],
        &dir,
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    // The file named by --output holds the run; the default path was not used.
    let summary = inspect(&out).unwrap().run_summary.expect("summary");
    assert!(summary.impact_factor > 1.0, "{}", summary.impact_factor);
    assert!(!dir.join("recordings").exists());
    assert!(stderr(&o).contains("long-form.mcap"), "{}", stderr(&o));
}
