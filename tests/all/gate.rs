//! `vbi diff` as a trustworthy gate, bounded inputs, quiet broken pipes,
//! and the fuzz regression corpus — through the binary where a user would
//! meet them.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use crate::common::{scratch, stderr, stdout, vbi, write_config, QUARTER_CAR};

// `scratch_file` serves the AFL++ binaries only.
#[allow(dead_code)]
#[path = "../../fuzz/src/targets.rs"]
mod targets;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_vbi"))
}

/// Runs `config` (shipped, or a path) to `out`; panics with vbi's stderr
/// if it fails.
fn run_to(config: &Path, out: &Path, sets: &[&str]) {
    let mut args = vec![
        "run".to_owned(),
        config.display().to_string(),
        "-q".to_owned(),
        "-o".to_owned(),
        out.display().to_string(),
    ];
    for s in sets {
        args.push("--set".to_owned());
        args.push((*s).to_owned());
    }
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = vbi(&args, Path::new(ROOT));
    assert!(o.status.success(), "vbi run {config:?}: {}", stderr(&o));
}

fn code(o: &std::process::Output) -> Option<i32> {
    o.status.code()
}

#[test]
fn every_shipped_config_recording_agrees_with_itself_on_every_topic() {
    let dir = scratch("gate_self_diff");
    let mut configs: Vec<PathBuf> = std::fs::read_dir(Path::new(ROOT).join("configs"))
        .expect("configs")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    configs.sort();
    assert!(configs.len() >= 10, "{configs:?}");
    let names: Vec<String> = configs
        .iter()
        .map(|c| c.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    assert!(names.iter().any(|n| n == "two-trucks"));
    assert!(names.iter().any(|n| n == "three-span-two-lane"));
    for (config, name) in configs.iter().zip(&names) {
        let out = dir.join(format!("{name}.mcap"));
        run_to(config, &out, &[]);
        let p = out.display().to_string();
        // Every topic, /tf and /scene (several messages per log time) included.
        let o = vbi(&["diff", &p, &p, "--topic", "*"], &dir);
        assert_eq!(code(&o), Some(0), "{name}: {}{}", stdout(&o), stderr(&o));
        let o = vbi(&["diff", &p, &p], &dir);
        assert_eq!(code(&o), Some(0), "{name}: {}{}", stdout(&o), stderr(&o));
    }
}

/// A copy of `src` with one more message on `topic`: a duplicate of the
/// first one at the same log time (the `/run/summary` one, or a `/tf`
/// transform).
fn with_extra_message(src: &Path, dst: &Path, topic: &str) {
    let bytes = std::fs::read(src).expect("read");
    let mut writer = mcap::Writer::new(std::io::BufWriter::new(
        std::fs::File::create(dst).expect("create"),
    ))
    .expect("writer");
    let mut added = false;
    for m in mcap::MessageStream::new(&bytes).expect("stream") {
        let m = m.expect("message");
        writer.write(&m).expect("write");
        if !added && m.channel.topic == topic {
            writer.write(&m).expect("write extra");
            added = true;
        }
    }
    writer.finish().expect("finish");
    assert!(added, "{topic} has no message in {src:?}");
}

#[test]
fn an_extra_message_sharing_a_log_time_is_reported_in_both_directions() {
    let dir = scratch("gate_extra_message");
    let base = dir.join("base.mcap");
    run_to(&Path::new(ROOT).join("configs/two-trucks.toml"), &base, &[]);
    for topic in ["/tf", "/run/summary"] {
        let extra = dir.join("extra.mcap");
        with_extra_message(&base, &extra, topic);
        let (a, b) = (base.display().to_string(), extra.display().to_string());
        for (x, y) in [(&a, &b), (&b, &a)] {
            let o = vbi(&["diff", x, y, "--topic", topic, "--json"], &dir);
            assert_eq!(code(&o), Some(1), "{topic} {x} {y}: {}", stderr(&o));
            let report: serde_json::Value = serde_json::from_slice(&o.stdout).expect("json");
            let t = &report["topics"][0];
            assert_eq!(t["topic"], topic);
            let problems = t["problems"].as_array().expect("problems");
            assert!(
                problems
                    .iter()
                    .any(|p| p.as_str().unwrap_or("").contains("messages: ")),
                "{topic}: {problems:?}"
            );
        }
        // The original pairs with itself: the extra message is what differs.
        let o = vbi(&["diff", &a, &a, "--topic", topic], &dir);
        assert_eq!(code(&o), Some(0), "{}", stdout(&o));
    }
}

#[test]
fn a_topic_or_field_glob_that_matches_nothing_is_an_error_naming_the_nearest() {
    let dir = scratch("gate_globs");
    let rec = dir.join("r.mcap");
    run_to(
        &Path::new(ROOT).join("configs/moving-force.toml"),
        &rec,
        &[],
    );
    let r = rec.display().to_string();
    let o = vbi(&["diff", &r, &r, "--topic", "/bridge/midspn"], &dir);
    assert_eq!(code(&o), Some(2), "{}", stdout(&o));
    let e = stderr(&o);
    assert!(
        e.contains("--topic \"/bridge/midspn\" matches no topic"),
        "{e}"
    );
    assert!(e.contains("nearest is \"/bridge/midspan\""), "{e}");

    let o = vbi(&["diff", &r, &r, "--field", "dispacement"], &dir);
    assert_eq!(code(&o), Some(2), "{}", stdout(&o));
    let e = stderr(&o);
    assert!(
        e.contains("--field \"dispacement\" matches no field"),
        "{e}"
    );
    assert!(e.contains("nearest is \"displacement\""), "{e}");

    // A glob that matches is still fine, and the comparison is not empty.
    let o = vbi(&["diff", &r, &r, "--field", "displacement", "--json"], &dir);
    assert_eq!(code(&o), Some(0), "{}", stderr(&o));
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).expect("json");
    assert!(!report["fields"].as_array().expect("fields").is_empty());
}

/// Runs vbi with its standard output a pipe whose reader has gone.
fn closed_stdout(args: &[&str], cwd: &Path) -> std::process::Output {
    let mut child = bin()
        .args(args)
        .current_dir(cwd)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn");
    // Read one byte at most, then close the pipe, like `head -c1`.
    let mut out = child.stdout.take().expect("stdout");
    let mut first = [0u8; 1];
    let _ = out.read(&mut first);
    drop(out);
    child.wait_with_output().expect("wait")
}

#[test]
fn every_command_that_prints_ends_quietly_on_a_closed_pipe() {
    use std::os::unix::process::ExitStatusExt;
    let dir = scratch("gate_pipe");
    let rec = dir.join("r.mcap");
    run_to(
        &Path::new(ROOT).join("configs/moving-force.toml"),
        &rec,
        &[],
    );
    let r = rec.display().to_string();
    let cfg = Path::new(ROOT).join("configs/moving-force.toml");
    let c = cfg.display().to_string();
    let out = dir.join("again.mcap").display().to_string();
    let commands: Vec<Vec<&str>> = vec![
        vec!["--help"],
        vec!["info", &r],
        vec!["info", &r, "--json"],
        vec!["diff", &r, &r, "--all"],
        vec!["diff", &r, &r, "--json"],
        vec!["modes", &c],
        vec!["run", &c, "-o", &out],
        vec!["compare", &c],
        vec!["spectrum", &r, "--field", "/bridge/midspan.displacement"],
    ];
    for args in &commands {
        let o = closed_stdout(args, &dir);
        let e = stderr(&o);
        assert!(!e.contains("panicked"), "vbi {args:?}: {e}");
        assert_ne!(code(&o), Some(101), "vbi {args:?}: {e}");
        // Either it finished before writing (0) or SIGPIPE ended it.
        assert!(
            code(&o) == Some(0) || o.status.signal() == Some(libc::SIGPIPE),
            "vbi {args:?}: {:?} {e}",
            o.status
        );
    }
}

/// A beam config of `elements` per span.
fn beam(elements: &str) -> String {
    QUARTER_CAR.replace(
        "spans = [30.0]",
        &format!("spans = [30.0]\nelements_per_span = {elements}"),
    )
}

const PLATE: &str = r#"
[bridge]
type = "plate"
length = 30.0
width = 10.0
thickness = 0.8
E = 3.0e10
nu = 0.2
rho = 2500.0
elements_x = 20
elements_y = 1000
modes = 6

[[vehicles]]
type = "moving-force"
speed = 20.0
load = 1.0e5
"#;

fn many_vehicles(n: usize) -> String {
    let mut text =
        "[bridge]\nspans = [30.0]\nmodes = 6\nEI = 2.5e10\nmass_per_length = 1.0e4\n".to_owned();
    for i in 0..n {
        text.push_str(&format!(
            "[[vehicles]]\ntype = \"quarter-car\"\nspeed = 20.0\nstart_gap = {}\nbody_mass = 3600.0\naxle_mass = 400.0\nks = 2.0e5\ncs = 1.0e4\nkt = 1.6e6\nct = 500.0\n",
            i as f64 * 10.0
        ));
    }
    text
}

#[test]
fn oversized_counts_are_refused_with_the_estimate_and_the_limit() {
    let dir = scratch("gate_oversized");
    let cases = [
        ("beam-1e5.toml", beam("100000"), "bridge.elements_per_span"),
        (
            "beam-2e32.toml",
            beam("4294967296"),
            "bridge.elements_per_span",
        ),
        (
            "beam-2e63.toml",
            beam("9223372036854775807"),
            "bridge.elements_per_span",
        ),
        ("plate.toml", PLATE.to_owned(), "bridge.elements_y"),
        ("traffic.toml", many_vehicles(10_000), "vehicles"),
    ];
    for (name, text, key) in cases {
        let path = write_config(&dir, name, &text);
        let p = path.display().to_string();
        for cmd in ["run", "modes"] {
            let o = vbi(&[cmd, &p, "--max-memory", "4G"], &dir);
            let e = stderr(&o);
            assert_eq!(code(&o), Some(2), "{name} {cmd}: {e}");
            assert!(e.contains(&format!("`{key}`")), "{name}: {e}");
            assert!(e.contains("the model would need "), "{name}: {e}");
            assert!(e.contains("above the limit of 4.0 GiB"), "{name}: {e}");
            assert!(!e.contains("panicked"), "{name}: {e}");
        }
    }
}

#[test]
fn max_memory_sets_the_limit() {
    let dir = scratch("gate_max_memory");
    let path = write_config(&dir, "q.toml", QUARTER_CAR);
    let p = path.display().to_string();
    // The default limit lets a small beam through.
    let o = vbi(&["modes", &p], &dir);
    assert_eq!(code(&o), Some(0), "{}", stderr(&o));
    // 42 dofs: 10·42² + 42·6 words = 143 KB, plus the supersystem; 64 KiB is too little.
    let o = vbi(&["modes", &p, "--max-memory", "64K"], &dir);
    assert_eq!(code(&o), Some(2));
    let e = stderr(&o);
    assert!(e.contains("above the limit of 64.0 KiB"), "{e}");
    let o = vbi(&["modes", &p, "--max-memory", "1M"], &dir);
    assert_eq!(code(&o), Some(0), "{}", stderr(&o));
    let o = vbi(&["modes", &p, "--max-memory", "lots"], &dir);
    assert_eq!(code(&o), Some(2));
    assert!(stderr(&o).contains("is not a size"), "{}", stderr(&o));
}

#[test]
fn a_vehicle_type_error_is_reported_before_a_huge_bridge_is_built() {
    let dir = scratch("gate_order");
    // A bridge too large for any limit, and a mistyped vehicle key: the
    // vehicle is what is reported.
    let text = beam("4294967296").replace("speed = 20.0", "speed = \"fast\"");
    let path = write_config(&dir, "c.toml", &text);
    let o = vbi(&["run", &path.display().to_string()], &dir);
    assert_eq!(code(&o), Some(2));
    let e = stderr(&o);
    assert!(e.contains("vehicles.0.speed"), "{e}");
}

#[test]
fn many_bridge_tables_and_long_strings_give_short_errors() {
    let dir = scratch("gate_long");
    let mut text = QUARTER_CAR.replace("[bridge]", "[[bridge]]");
    for _ in 0..20_000 {
        text.push_str("[[bridge]]\nspans = [30.0]\n");
    }
    let path = write_config(&dir, "many.toml", &text);
    let o = vbi(&["run", &path.display().to_string()], &dir);
    assert_eq!(code(&o), Some(2));
    let e = stderr(&o);
    assert!(e.contains("bridge"), "{e}");
    assert!(e.len() < 1000, "{} bytes: {}", e.len(), &e[..300]);

    let long = "x".repeat(100_000);
    let text = QUARTER_CAR.replace("[bridge]", &format!("[bridge]\ntype = \"{long}\""));
    let path = write_config(&dir, "long.toml", &text);
    let o = vbi(&["run", &path.display().to_string()], &dir);
    assert_eq!(code(&o), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("unknown bridge type"),
        "{}",
        &e[..e.len().min(300)]
    );
    assert!(e.len() < 1000, "{} bytes", e.len());
}

/// Every input under `fuzz/<dir>/<target>/`: the crash inputs the fuzzer
/// found (and that were fixed) and the seeds.
fn inputs(dir: &str, target: &str) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> =
        std::fs::read_dir(Path::new(ROOT).join("fuzz").join(dir).join(target))
            .map(|d| d.filter_map(|e| e.ok()).map(|e| e.path()).collect())
            .unwrap_or_default();
    files.retain(|p| p.is_file() && p.file_name().is_none_or(|n| n != "README.md"));
    files.sort();
    files
}

#[test]
fn fuzz_crash_inputs_and_seeds_replay_without_panicking() {
    let dir = scratch("gate_fuzz_replay");
    let scratch_file = dir.join("input.mcap");
    let mut replayed = 0;
    for from in ["crashes", "seeds"] {
        for target in ["config", "mcap", "flatten"] {
            for input in inputs(from, target) {
                let data = std::fs::read(&input).expect("read input");
                match target {
                    "config" => targets::config(&data),
                    "mcap" => targets::mcap(&data, &scratch_file),
                    _ => targets::flatten(&data),
                }
                replayed += 1;
            }
        }
    }
    assert!(replayed >= 20, "{replayed} inputs");
}
