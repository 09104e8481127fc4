//! `vbi replay … --mcap OUT`: the runs re-published as they were under
//! `/runs/<name>`, and `/diff/<topic>` holding a − b aligned as `vbi diff`
//! aligns — checked against the diff report, the official Python readers and
//! `rerun mcap check`.

use crate::common;

use prost_reflect::{DescriptorPool, DynamicMessage};
use std::path::{Path, PathBuf};
use vbi::mcap_read::Recording;
use vbi::replay::relog::{replay_to_mcap, run_inputs};
use vbi::replay::{Alignment, DiffOptions};

fn record(dir: &Path, name: &str, overrides: &[&str]) -> PathBuf {
    let out = dir.join(format!("{name}.mcap"));
    common::record("example1-case2.toml", overrides, &out, 30.0);
    out
}

fn counts(path: &Path) -> std::collections::BTreeMap<String, u64> {
    let rec = Recording::open(path).expect("open");
    rec.channels()
        .values()
        .map(|c| (c.topic.clone(), c.message_count))
        .collect()
}

#[test]
fn replay_into_mcap_carries_both_runs_and_their_aligned_differences() {
    let dir = common::scratch("replay-mcap");
    let a = record(&dir, "coarse", &["solver.dt=1e-4"]);
    let b = record(&dir, "fine", &["solver.dt=0.7e-4"]);
    let out = dir.join("replay.mcap");
    let inputs = run_inputs(&[a.clone(), b.clone()], &[]).unwrap();
    let options = DiffOptions::default();
    let summary = replay_to_mcap(&inputs, &options, &out).expect("replay");

    // Every channel of each run, every message, under /runs/<stem>.
    let replayed = counts(&out);
    for (name, path) in [("coarse", &a), ("fine", &b)] {
        for (topic, n) in counts(path) {
            let t = format!("/runs/{name}{topic}");
            assert_eq!(replayed.get(&t), Some(&n), "{t}");
        }
    }
    assert!(
        !replayed.contains_key("/diff/scene"),
        "the drawing is not differenced"
    );
    assert_eq!(summary.diff_topics["/diff/bridge/midspan"], 1796);

    // /diff/bridge/midspan.displacement = a − b: its max |·| is the diff report's.
    let report = vbi::replay::diff(&a, &b, &options).expect("diff");
    let want = report
        .fields
        .iter()
        .find(|f| f.topic == "/bridge/midspan" && f.field == "displacement")
        .expect("field")
        .figures
        .max_abs_diff;
    let rec = Recording::open(&out).unwrap();
    let ch = rec
        .channels()
        .values()
        .find(|c| c.topic == "/diff/bridge/midspan")
        .unwrap();
    let schema = rec.schema(ch.schema_id).unwrap();
    assert_eq!(schema.name, "vbi.diff.BridgeMidspan");
    let pool = DescriptorPool::decode(schema.data.as_slice()).unwrap();
    let desc = pool.get_message_by_name(&schema.name).unwrap();
    let mut stream = rec.messages(Some([ch.id].into())).unwrap();
    let mut max = 0.0f64;
    let mut n = 0;
    while let Some(m) = stream.next_message().unwrap() {
        let msg = DynamicMessage::decode(desc.clone(), m.data).unwrap();
        let d = msg
            .get_field_by_name("displacement")
            .unwrap()
            .as_f64()
            .unwrap();
        max = max.max(d.abs());
        n += 1;
    }
    assert_eq!(n, 1796);
    println!("max |a − b| midspan: replay {max:.6e} m, vbi diff {want:.6e} m");
    assert!(want > 1e-7, "the two time steps differ measurably");
    assert_eq!(max, want, "the same aligned pairs, the same difference");

    // The official readers decode every channel, incl. the run-time schemas.
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/decode_all.py");
    let py = common::python().arg(&script).arg(&out).output().expect(
        "python3 (python3 -m venv .venv && .venv/bin/pip install -r tests/python/requirements.txt)",
    );
    assert!(
        py.status.success(),
        "decode_all.py: {}\n{}",
        String::from_utf8_lossy(&py.stdout),
        String::from_utf8_lossy(&py.stderr)
    );
    let check = common::rerun_cli()
        .args(["mcap", "check"])
        .arg(&out)
        .output()
        .expect("rerun CLI (python3 -m venv .venv && .venv/bin/pip install -r tests/python/requirements.txt)");
    assert!(
        check.status.success(),
        "rerun mcap check: {}",
        String::from_utf8_lossy(&check.stdout)
    );
}

#[test]
fn replay_refuses_what_would_mix_runs_up() {
    let dir = common::scratch("replay-refuse");
    let a = record(&dir, "x", &["solver.dt=1e-4"]);
    let out = dir.join("r.mcap");
    let twice = run_inputs(&[a.clone(), a.clone()], &[]);
    assert!(twice.unwrap_err().to_string().contains("--name"));
    let inputs = run_inputs(&[a.clone(), a.clone()], &["one".into(), "two".into()]).unwrap();
    let by_position = DiffOptions {
        align: Alignment::Position,
        ..DiffOptions::default()
    };
    let e = replay_to_mcap(&inputs, &by_position, &out).unwrap_err();
    assert!(e.to_string().contains("--rerun"), "{e}");
    assert!(!out.exists());
    let e = replay_to_mcap(&inputs[..1], &DiffOptions::default(), &a).unwrap_err();
    assert!(e.to_string().contains("one of the inputs"), "{e}");
    // Same run under two names: every difference is exactly zero.
    let s = replay_to_mcap(&inputs, &DiffOptions::default(), &out).unwrap();
    assert_eq!(s.messages["one"], s.messages["two"]);
}
