//! Golden regression: every case of `recordings/golden/cases.toml` is run
//! again and compared with its recording by `vbi::replay::diff`, at the
//! manifest's tolerance (rtol 1e-9 of each field's peak; its comment says
//! why).
//!
//! After a deliberate change of results, rewrite the recordings instead:
//! `VBI_BLESS=1 cargo test --test all golden::` (the name is rustc's: the
//! new output is blessed as the expected one), and say in the commit why the
//! goldens moved (`vbi diff OLD NEW` shows by how much).

use crate::common;

use std::path::PathBuf;
use vbi::replay::golden::{GoldenManifest, MANIFEST};
use vbi::replay::DiffOptions;

#[test]
fn fresh_runs_match_their_golden_recordings() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let manifest = GoldenManifest::load(&root.join(MANIFEST)).expect("manifest");
    assert!(manifest.cases.len() >= 5, "the paper's cases");
    let dir = common::scratch("golden");
    let options = DiffOptions {
        tolerances: manifest.tolerances(),
        ..DiffOptions::default()
    };
    let bless = std::env::var_os("VBI_BLESS").is_some_and(|v| !v.is_empty() && v != "0");
    for case in &manifest.cases {
        let golden = manifest.recording(case);
        if bless {
            let loaded = vbi::config::load(&root.join(&case.config), &case.set).expect("config");
            let scenario = vbi::config::build_scenario(&loaded).expect("scenario");
            let opts = vbi::run::RunOptions::new(&golden).scene_rate(0.0);
            let outcome = vbi::run::execute(&scenario, &loaded, &opts).expect("run");
            println!(
                "blessed {}: {} steps, impact factor {:.4}, {} bytes",
                golden.display(),
                outcome.summary.steps,
                outcome.summary.impact_factor,
                std::fs::metadata(&golden).expect("written").len()
            );
            continue;
        }
        let size = std::fs::metadata(&golden)
            .expect("golden recording exists")
            .len();
        assert!(
            size < 200_000,
            "{}: {size} bytes; keep goldens small",
            case.name
        );
        let loaded = vbi::config::load(&root.join(&case.config), &case.set).expect("config");
        let scenario = vbi::config::build_scenario(&loaded).expect("scenario");
        let fresh = dir.join(format!("{}.mcap", case.name));
        let opts = vbi::run::RunOptions::new(&fresh).scene_rate(0.0);
        vbi::run::execute(&scenario, &loaded, &opts).expect("run");
        let report = vbi::replay::diff(&golden, &fresh, &options).expect("diff");
        let worst = report.fields.first().expect("fields");
        println!(
            "{}: {} fields, worst {} max |a-b| = {:e} (ratio to tolerance {:e}), {} bytes",
            case.name,
            report.fields.len(),
            worst.name(),
            worst.figures.max_abs_diff,
            worst.ratio,
            size
        );
        // The configuration is part of the regression: a changed default or
        // resolution shows here even if the numbers happen to agree.
        let config: Vec<_> = report
            .metadata
            .iter()
            .filter(|m| m.key.starts_with("config"))
            .collect();
        assert!(
            config.is_empty(),
            "{}: config changed: {config:?}",
            case.name
        );
        assert!(
            report.topics.len() >= 5,
            "{}: {} topics",
            case.name,
            report.topics.len()
        );
        assert!(
            !report.differs,
            "{}:\n{}",
            case.name,
            report.to_table(false, false)
        );
    }
}
