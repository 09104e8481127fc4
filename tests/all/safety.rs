//! Output safety through the binary: concurrent runs to one output, outputs
//! that are inputs, special files, long names, SIGTERM/SIGHUP/SIGINT during
//! `run` and `replay --mcap`, `vbi recover` on killed runs and cut files,
//! `vbi info` on endless input, LZ4 recordings.
//!
//! Killed and interrupted files are checked with vbi itself and with the
//! official Python reader (`mcap` on PyPI, see `common::python`).

use crate::common::{self, stderr, stdout, vbi};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// A moving-force crossing long enough (5·10⁶ steps, ≈ 3 s in a test build)
/// to be signalled or killed part-way, recorded sparsely to keep files small.
const LONG: [&str; 7] = [
    "--set",
    "solver.dt=4e-7",
    "--record-every",
    "50",
    "--scene-rate",
    "0",
    "-q",
];

fn spawn(args: &[&str], cwd: &Path) -> Child {
    Command::new(env!("CARGO_BIN_EXE_vbi"))
        .args(args)
        .current_dir(cwd)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn vbi")
}

fn signal(child: &Child, name: &str) {
    let ok = Command::new("kill")
        .args([format!("-{name}"), child.id().to_string()])
        .status()
        .expect("kill(1)")
        .success();
    assert!(ok, "kill -{name} failed");
}

/// Waits until `path` exists with at least `bytes` bytes (the run is writing).
fn wait_for(path: &Path, bytes: u64) {
    let start = Instant::now();
    while std::fs::metadata(path).map_or(true, |m| m.len() < bytes) {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "{} never reached {bytes} bytes",
            path.display()
        );
        std::thread::sleep(Duration::from_millis(5));
    }
}

fn info_json(path: &Path, cwd: &Path) -> serde_json::Value {
    let o = vbi(&["info", "--json", path.to_str().unwrap()], cwd);
    assert_eq!(o.status.code(), Some(0), "vbi info: {}", stderr(&o));
    serde_json::from_str(&stdout(&o)).expect("info JSON")
}

fn status(info: &serde_json::Value) -> String {
    info["run_summary"]["status"]
        .as_str()
        .map(str::to_owned)
        .unwrap_or_else(|| info["run_summary"]["status"].to_string())
}

/// The official Python reader on `files`: for each, the messages read with
/// the summary (seeking) and without (non-seeking, up to the first error),
/// whether the messages of each file (its /run/summary left out) are a
/// prefix of the reference's, and how many reference messages lie at or
/// before the file's last log time.
const PY_READER: &str = r#"
import json, sys
from mcap.reader import make_reader, NonSeekingReader

def messages(path, seeking):
    out = []
    with open(path, "rb") as f:
        try:
            reader = make_reader(f) if seeking else NonSeekingReader(f)
            it = reader.iter_messages(log_time_order=False) if seeking else reader.iter_messages()
            for schema, channel, message in it:
                out.append((channel.topic, message.log_time, bytes(message.data)))
        except Exception as e:
            if seeking:
                return None
    return out

ref = sys.argv[1]
full = messages(ref, True)
report = []
for path in sys.argv[2:]:
    seek = messages(path, True)
    linear = messages(path, False)
    body = [m for m in (seek or []) if m[0] != "/run/summary"]
    last = max((m[1] for m in body), default=-1)
    report.append({
        "upto_last_time": sum(1 for m in full if m[1] <= last),
        "path": path,
        "seeking": None if seek is None else len(seek),
        "non_seeking": len(linear),
        "prefix": body == full[:len(body)],
    })
print(json.dumps({"reference": len(full), "files": report}))
"#;

fn python_report(dir: &Path, reference: &Path, files: &[PathBuf]) -> serde_json::Value {
    let script = dir.join("reader.py");
    std::fs::write(&script, PY_READER).unwrap();
    let o = common::python()
        .arg(&script)
        .arg(reference)
        .args(files)
        .output()
        .expect("python3 with the mcap package (tests/python/requirements.txt)");
    assert!(o.status.success(), "reader.py: {}", stderr(&o));
    serde_json::from_str(&stdout(&o)).expect("reader JSON")
}

fn moving_force(dir: &Path) -> PathBuf {
    let cfg = dir.join("c.toml");
    std::fs::copy(common::config_path("moving-force.toml"), &cfg).unwrap();
    cfg
}

#[test]
fn concurrent_runs_to_one_output_leave_one_valid_file() {
    let dir = common::scratch("safety_concurrent");
    moving_force(&dir);
    let mut args = vec!["run", "c.toml", "-o", "same.mcap"];
    args.extend(LONG);
    let children: Vec<Child> = (0..4).map(|_| spawn(&args, &dir)).collect();
    let outputs: Vec<_> = children
        .into_iter()
        .map(|c| c.wait_with_output().unwrap())
        .collect();
    let won = outputs
        .iter()
        .filter(|o| o.status.code() == Some(0))
        .count();
    let lost: Vec<_> = outputs
        .iter()
        .filter(|o| o.status.code() != Some(0))
        .collect();
    for o in &lost {
        assert_eq!(o.status.code(), Some(2), "{}", stderr(o));
        assert!(
            stderr(o).contains("is being written by another vbi process"),
            "{}",
            stderr(o)
        );
    }
    println!("4 concurrent runs: {won} completed, {} refused", lost.len());
    assert!(won >= 1 && !lost.is_empty(), "the runs overlap: one wins");
    let out = dir.join("same.mcap");
    assert_eq!(status(&info_json(&out, &dir)), "COMPLETED");
    assert!(!dir.join("same.mcap.partial").exists());
    let py = python_report(&dir, &out, std::slice::from_ref(&out));
    let f = &py["files"][0];
    assert_eq!(f["seeking"], py["reference"]);
    assert_eq!(f["non_seeking"], py["reference"], "{py}");
}

#[test]
fn sigterm_and_sighup_during_run_close_a_valid_interrupted_file() {
    let dir = common::scratch("safety_sigterm_run");
    moving_force(&dir);
    for sig in ["TERM", "HUP", "INT"] {
        let out = format!("{sig}.mcap");
        let mut args = vec!["run", "c.toml", "-o", &out];
        args.extend(LONG);
        let child = spawn(&args, &dir);
        wait_for(&dir.join(format!("{out}.partial")), 200_000);
        signal(&child, sig);
        let o = child.wait_with_output().unwrap();
        assert_eq!(o.status.code(), Some(2), "SIG{sig}: {}", stderr(&o));
        assert!(stderr(&o).contains("interrupted at t ="), "{}", stderr(&o));
        let path = dir.join(&out);
        let info = info_json(&path, &dir);
        assert_eq!(status(&info), "INTERRUPTED", "SIG{sig}");
        assert_eq!(info["index"], "summary");
        let reason = info["run_summary"]["failure_reason"].as_str().unwrap();
        assert!(reason.contains("SIGTERM"), "{reason}");
        let t = info["run_summary"]["simulated_time"].as_f64().unwrap();
        assert!(t > 0.0 && t < 2.0, "stopped part-way: t = {t}");
        assert!(!dir.join(format!("{out}.partial")).exists());
        let py = python_report(&dir, &path, std::slice::from_ref(&path));
        assert_eq!(py["files"][0]["non_seeking"], py["reference"], "{py}");
        println!(
            "SIG{sig}: INTERRUPTED at t = {t} s, {} messages",
            py["reference"]
        );
    }
}

#[test]
fn signals_during_replay_mcap_close_a_valid_interrupted_file() {
    let dir = common::scratch("safety_sigterm_replay");
    moving_force(&dir);
    // A large input (every step recorded) so the replay takes a while.
    let o = vbi(
        &[
            "run",
            "c.toml",
            "-o",
            "in.mcap",
            "--set",
            "solver.dt=2e-6",
            "--scene-rate",
            "0",
            "-q",
        ],
        &dir,
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    for sig in ["TERM", "INT"] {
        let out = format!("replay-{sig}.mcap");
        let child = spawn(&["replay", "in.mcap", "--mcap", &out], &dir);
        wait_for(&dir.join(format!("{out}.partial")), 100_000);
        signal(&child, sig);
        let o = child.wait_with_output().unwrap();
        assert_eq!(o.status.code(), Some(2), "SIG{sig}: {}", stderr(&o));
        assert!(stderr(&o).contains("replay interrupted"), "{}", stderr(&o));
        assert!(!dir.join(format!("{out}.partial")).exists());
        let path = dir.join(&out);
        let info = info_json(&path, &dir);
        assert_eq!(status(&info), "INTERRUPTED", "SIG{sig}");
        let py = python_report(&dir, &path, std::slice::from_ref(&path));
        assert_eq!(py["files"][0]["non_seeking"], py["reference"], "{py}");
        println!("replay SIG{sig}: INTERRUPTED, {} messages", py["reference"]);
    }
    // Hundreds of MB of recordings: kept only when an assertion failed.
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn recover_rebuilds_an_exact_prefix_of_killed_runs() {
    let dir = common::scratch("safety_recover_killed");
    moving_force(&dir);
    let mut args = vec!["run", "c.toml", "-o", "ref.mcap"];
    args.extend(LONG);
    let o = vbi(&args, &dir);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let reference = dir.join("ref.mcap");
    let full = std::fs::metadata(&reference).unwrap().len();
    // Kill instants: when the partial file reaches these fractions of the
    // complete file's size (a fixed, spread set).
    let mut recovered = Vec::new();
    let mut partial_sizes = Vec::new();
    let mut used = Vec::new();
    for (k, fraction) in [0.07, 0.29, 0.52, 0.83].iter().enumerate() {
        let out = format!("killed{k}.mcap");
        let mut args = vec!["run", "c.toml", "-o", &out];
        args.extend(LONG);
        let mut child = spawn(&args, &dir);
        let partial = dir.join(format!("{out}.partial"));
        wait_for(&partial, (full as f64 * fraction) as u64);
        child.kill().unwrap(); // SIGKILL
        child.wait().unwrap();
        assert!(!dir.join(&out).exists());
        partial_sizes.push(std::fs::metadata(&partial).unwrap().len());
        let rec = dir.join(format!("rec{k}.mcap"));
        let o = vbi(
            &[
                "recover",
                partial.to_str().unwrap(),
                "-o",
                rec.to_str().unwrap(),
                "--json",
            ],
            &dir,
        );
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        let info = info_json(&rec, &dir);
        assert_eq!(status(&info), "RECOVERED");
        let report: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
        let last = report["last_time_s"].as_f64().unwrap();
        used.push(report["bytes_used"].as_u64().unwrap());
        let t = info["run_summary"]["simulated_time"].as_f64().unwrap();
        assert_eq!(t, last, "the summary's time is the last recovered");
        recovered.push((partial, rec));
    }
    let mut files: Vec<PathBuf> = recovered.iter().map(|(_, r)| r.clone()).collect();
    files.extend(recovered.iter().map(|(p, _)| p.clone()));
    let py = python_report(&dir, &reference, &files);
    let n = recovered.len();
    for k in 0..n {
        let rec = &py["files"][k];
        let partial = &py["files"][n + k];
        assert_eq!(rec["prefix"], true, "{py}");
        // Recovered messages (their RECOVERED summary not counted) against
        // what the official reader gets from the killed file without a summary.
        let got = rec["seeking"].as_u64().unwrap() - 1;
        let official = partial["non_seeking"].as_u64().unwrap();
        let upto = rec["upto_last_time"].as_u64().unwrap();
        println!(
            "kill at {} bytes: recovered {got} messages ({} bytes used), the complete run has \
             {upto} up to that time (of {}); official non-seeking reader on the killed file: {official}",
            partial_sizes[k], used[k], py["reference"]
        );
        assert!(
            got >= official,
            "{got} recovered, {official} by the official reader"
        );
        assert!(got as f64 >= 0.99 * upto as f64, "{got} of {upto} messages");
        assert!(got > 0 || partial_sizes[k] < 1_000_000);
    }
    // Hundreds of MB of recordings: kept only when an assertion failed.
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn recover_takes_every_prefix_of_a_cut_file() {
    let dir = common::scratch("safety_recover_prefixes");
    moving_force(&dir);
    let o = vbi(&["run", "c.toml", "-o", "ref.mcap", "-q"], &dir);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let reference = dir.join("ref.mcap");
    let bytes = std::fs::read(&reference).unwrap();
    // Cut points: a fixed linear congruential sequence over the file, and
    // the whole file without its last byte.
    let mut x: u64 = 12345;
    let mut cuts: Vec<usize> = (0..12)
        .map(|_| {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (x >> 33) as usize % bytes.len()
        })
        .collect();
    cuts.push(bytes.len() - 1);
    cuts.sort_unstable();
    let mut files = Vec::new();
    let mut previous = 0;
    for (k, &cut) in cuts.iter().enumerate() {
        let cut_path = dir.join(format!("cut{k}.mcap.partial"));
        std::fs::write(&cut_path, &bytes[..cut.max(8)]).unwrap();
        let o = vbi(&["recover", cut_path.to_str().unwrap(), "--json"], &dir);
        assert_eq!(o.status.code(), Some(0), "cut at {cut}: {}", stderr(&o));
        let report: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
        let got = report["messages"].as_u64().unwrap();
        assert!(
            got >= previous,
            "a longer prefix recovers no fewer messages"
        );
        previous = got;
        let out = dir.join(format!("cut{k}.recovered.mcap"));
        assert_eq!(report["output"], out.to_str().unwrap());
        files.push(out);
    }
    let py = python_report(&dir, &reference, &files);
    for f in py["files"].as_array().unwrap() {
        assert_eq!(f["prefix"], true, "{py}");
    }
    // Cut in the footer only: every message is there, and the RECOVERED summary.
    let last = &py["files"][cuts.len() - 1];
    let all = py["reference"].as_u64().unwrap();
    assert_eq!(last["seeking"].as_u64(), Some(all + 1), "{py}");
    let info = info_json(files.last().unwrap(), &dir);
    assert_eq!(status(&info), "RECOVERED");
    assert!(
        info["run_summary"]["failure_reason"]
            .as_str()
            .unwrap()
            .contains("the run had ended COMPLETED"),
        "{info}"
    );
}

#[test]
fn outputs_that_are_inputs_are_refused() {
    let dir = common::scratch("safety_inputs");
    let cfg = moving_force(&dir);
    let text = std::fs::read(&cfg).unwrap();
    let refused = |o: &std::process::Output, what: &str| {
        assert_eq!(o.status.code(), Some(2), "{what}: {}", stderr(o));
        assert!(
            stderr(o).contains("writing it would destroy the input"),
            "{what}: {}",
            stderr(o)
        );
    };
    refused(
        &vbi(&["run", "c.toml", "-o", "c.toml", "-q"], &dir),
        "-o CONFIG",
    );
    std::fs::hard_link(&cfg, dir.join("link.mcap")).unwrap();
    refused(
        &vbi(&["run", "c.toml", "-o", "link.mcap", "-q"], &dir),
        "-o a hard link of the config",
    );
    refused(
        &vbi(
            &["run", "c.toml", "-o", "./../safety_inputs/c.toml", "-q"],
            &dir,
        ),
        "-o another spelling",
    );
    assert_eq!(std::fs::read(&cfg).unwrap(), text, "the config is intact");

    let o = vbi(&["run", "c.toml", "-o", "a.mcap", "-q"], &dir);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let a = std::fs::read(dir.join("a.mcap")).unwrap();
    refused(
        &vbi(&["diff", "a.mcap", "a.mcap", "--plot", "a.mcap"], &dir),
        "--plot A",
    );
    refused(
        &vbi(&["replay", "a.mcap", "--mcap", "a.mcap"], &dir),
        "replay --mcap A",
    );
    refused(
        &vbi(&["recover", "a.mcap", "-o", "a.mcap"], &dir),
        "recover -o IN",
    );
    refused(
        &vbi(
            &[
                "spectrum",
                "a.mcap",
                "--field",
                "displacement",
                "--plot",
                "a.mcap",
            ],
            &dir,
        ),
        "spectrum --plot A",
    );
    assert_eq!(
        std::fs::read(dir.join("a.mcap")).unwrap(),
        a,
        "the recording is intact"
    );
}

#[test]
fn special_files_are_written_through_and_long_names_work() {
    let dir = common::scratch("safety_special");
    moving_force(&dir);
    let null = Path::new("/dev/null");
    if null.exists() {
        let o = vbi(&["run", "c.toml", "-o", "/dev/null", "-q"], &dir);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        use std::os::unix::fs::FileTypeExt;
        let kind = std::fs::symlink_metadata(null).unwrap().file_type();
        assert!(kind.is_char_device(), "/dev/null is still a device");
    }
    // A FIFO is written as a stream: what comes out is the whole recording.
    let fifo = dir.join("pipe");
    let made = Command::new("mkfifo").arg(&fifo).status().unwrap();
    assert!(made.success());
    let reader = std::thread::spawn({
        let fifo = fifo.clone();
        move || std::fs::read(fifo).unwrap()
    });
    let o = vbi(&["run", "c.toml", "-o", "pipe", "-q"], &dir);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let streamed = reader.join().unwrap();
    std::fs::write(dir.join("streamed.mcap"), &streamed).unwrap();
    let info = info_json(&dir.join("streamed.mcap"), &dir);
    assert_eq!(status(&info), "COMPLETED");

    // Names of 248–255 bytes: the temporary name still fits.
    for len in [248, 255] {
        let name = "n".repeat(len - 5) + ".mcap";
        let o = vbi(&["run", "c.toml", "-o", &name, "-q"], &dir);
        assert_eq!(o.status.code(), Some(0), "{len} bytes: {}", stderr(&o));
        assert_eq!(status(&info_json(&dir.join(&name), &dir)), "COMPLETED");
    }
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().ends_with(".partial"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

#[test]
fn info_refuses_endless_input_and_reads_lz4() {
    let dir = common::scratch("safety_info");
    if Path::new("/dev/zero").exists() {
        let start = Instant::now();
        let o = vbi(&["info", "/dev/zero"], &dir);
        assert_eq!(o.status.code(), Some(2));
        assert!(stderr(&o).contains("not a regular file"), "{}", stderr(&o));
        assert!(start.elapsed() < Duration::from_secs(10));
    }
    moving_force(&dir);
    let o = vbi(&["run", "c.toml", "-o", "z.mcap", "-q"], &dir);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    // The same messages re-written with LZ4 chunks by the mcap crate.
    let bytes = std::fs::read(dir.join("z.mcap")).unwrap();
    let lz4 = dir.join("lz4.mcap");
    {
        let file = std::io::BufWriter::new(std::fs::File::create(&lz4).unwrap());
        let mut w = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Lz4))
            .create(file)
            .unwrap();
        for m in mcap::MessageStream::new(&bytes).unwrap() {
            w.write(&m.unwrap()).unwrap();
        }
        w.finish().unwrap();
    }
    let a = info_json(&dir.join("z.mcap"), &dir);
    let b = info_json(&lz4, &dir);
    assert_eq!(a["message_count"], b["message_count"]);
    assert_eq!(status(&b), "COMPLETED");
    let o = vbi(&["diff", "z.mcap", "lz4.mcap"], &dir);
    assert_eq!(o.status.code(), Some(0), "{}{}", stdout(&o), stderr(&o));
}

#[test]
fn a_vehicle_crossing_within_one_step_is_a_failure_not_a_nan() {
    let dir = common::scratch("safety_one_step");
    moving_force(&dir);
    let o = vbi(
        &[
            "run",
            "c.toml",
            "-o",
            "fast.mcap",
            "-q",
            "--set",
            "vehicles.0.speed=1e6",
        ],
        &dir,
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("crossed the bridge within one step"),
        "{}",
        stderr(&o)
    );
    let info = info_json(&dir.join("fast.mcap"), &dir);
    assert_eq!(status(&info), "FAILED");
    // At a normal speed the same config completes.
    let o = vbi(&["run", "c.toml", "-o", "slow.mcap", "-q"], &dir);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}
