//! Wall-time cost of the Rerun stream (`--rerun save:…`, feature `rerun`)
//! and of the scene channel: runs a config interleaved as (a) MCAP only, no
//! scene; (b) MCAP with the scene at 30 Hz; (c) (b) plus `--rerun
//! save:PATH.rrd`; and prints the median stepping-loop time, the median time
//! of the whole `execute` (which includes flushing the Rerun stream) and the
//! output sizes.
//!
//!     cargo bench --features rerun --bench rerun_overhead [-- CONFIG [REPETITIONS]]
//!
//! CONFIG defaults to configs/example1-case1.toml, REPETITIONS to 20.

mod common;

use std::path::PathBuf;
use vbi::viewer::RerunTarget;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = common::args().into_iter();
    let config = args
        .next()
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("configs/example1-case1.toml"));
    let reps: usize = args.next().map(|s| s.parse()).transpose()?.unwrap_or(20);
    let loaded = vbi::config::load(&config, &[])?;
    let scenario = vbi::config::build_scenario(&loaded)?;
    let tmp = std::env::temp_dir();
    let id = std::process::id();
    let out = tmp.join(format!("vbi-rerun-overhead-{id}.mcap"));
    let rrd = tmp.join(format!("vbi-rerun-overhead-{id}.rrd"));
    let cases: [(&str, f64, bool); 3] = [
        ("mcap, no scene", 0.0, false),
        ("mcap + scene 30 Hz", 30.0, false),
        ("+ --rerun save", 30.0, true),
    ];
    let mut loops: Vec<Vec<f64>> = vec![Vec::new(); cases.len()];
    let mut totals: Vec<Vec<f64>> = vec![Vec::new(); cases.len()];
    let mut sizes = vec![(0u64, 0u64); cases.len()];
    for _ in 0..reps {
        for (i, &(_, scene_rate, rerun)) in cases.iter().enumerate() {
            let mut opts = vbi::run::RunOptions::new(&out);
            opts.scene_rate = scene_rate;
            opts.rerun = rerun.then(|| RerunTarget::Save(rrd.clone()));
            let started = std::time::Instant::now();
            let outcome = vbi::run::execute(&scenario, &loaded, &opts)?;
            totals[i].push(started.elapsed().as_secs_f64());
            loops[i].push(outcome.wall_time.as_secs_f64());
            let rrd_size = if rerun {
                std::fs::metadata(&rrd)?.len()
            } else {
                0
            };
            sizes[i] = (std::fs::metadata(&out)?.len(), rrd_size);
        }
    }
    let _ = std::fs::remove_file(&out);
    let _ = std::fs::remove_file(&rrd);
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let base = median(&mut loops[0].clone());
    let base_total = median(&mut totals[0].clone());
    println!(
        "{} ({} steps), {reps} runs each (release if built --release)",
        config.display(),
        scenario.steps + 1
    );
    println!(
        "{:>20} {:>10} {:>8} {:>13} {:>8} {:>10} {:>10}",
        "case", "loop [ms]", "vs (a)", "execute [ms]", "vs (a)", "mcap [kB]", "rrd [kB]"
    );
    for (i, (name, _, _)) in cases.iter().enumerate() {
        let (l, t) = (median(&mut loops[i]), median(&mut totals[i]));
        println!(
            "{:>20} {:>10.3} {:>7.1}% {:>13.3} {:>7.1}% {:>10.1} {:>10.1}",
            name,
            1e3 * l,
            100.0 * (l / base - 1.0),
            1e3 * t,
            100.0 * (t / base_total - 1.0),
            sizes[i].0 as f64 / 1e3,
            sizes[i].1 as f64 / 1e3
        );
    }
    Ok(())
}
