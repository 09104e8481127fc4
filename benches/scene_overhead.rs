//! Wall-time and size cost of the Foxglove scene channels (`/scene`, `/tf`):
//! runs a config with `--scene-rate` 0, 30 and 1000 Hz, interleaved, and
//! prints the median stepping-loop time (`RunOutcome::wall_time`), the
//! median time of the whole `execute` (setup, loop, and `finish`, which
//! compresses the last chunk) and the file size of each. The loop time alone
//! is biased: a run whose data crosses the 1 MiB MCAP chunk size compresses a
//! chunk inside the loop instead of in `finish`.
//!
//!     cargo bench --bench scene_overhead [-- CONFIG [REPETITIONS]]
//!
//! CONFIG defaults to configs/example1-case1.toml, REPETITIONS to 30.

mod common;

use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = common::args().into_iter();
    let config = args
        .next()
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("configs/example1-case1.toml"));
    let reps: usize = args.next().map(|s| s.parse()).transpose()?.unwrap_or(30);
    let loaded = vbi::config::load(&config, &[])?;
    let scenario = vbi::config::build_scenario(&loaded)?;
    let rates = [0.0, 30.0, 1000.0];
    let mut times: Vec<Vec<f64>> = vec![Vec::new(); rates.len()];
    let mut totals: Vec<Vec<f64>> = vec![Vec::new(); rates.len()];
    let mut sizes = vec![0u64; rates.len()];
    let out = std::env::temp_dir().join(format!("vbi-scene-overhead-{}.mcap", std::process::id()));
    for _ in 0..reps {
        for (i, &scene_rate) in rates.iter().enumerate() {
            let opts = vbi::run::RunOptions::new(&out).scene_rate(scene_rate);
            let started = std::time::Instant::now();
            let outcome = vbi::run::execute(&scenario, &loaded, &opts)?;
            totals[i].push(started.elapsed().as_secs_f64());
            times[i].push(outcome.wall_time.as_secs_f64());
            sizes[i] = std::fs::metadata(&out)?.len();
        }
    }
    let _ = std::fs::remove_file(&out);
    let median = |v: &mut Vec<f64>| {
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let base = median(&mut times[0].clone());
    let base_total = median(&mut totals[0].clone());
    println!(
        "{} ({} steps), {reps} runs each, dev profile unless built --release",
        config.display(),
        scenario.steps + 1
    );
    println!(
        "{:>10} {:>10} {:>8} {:>12} {:>8} {:>10}",
        "scene Hz", "loop [ms]", "vs off", "execute [ms]", "vs off", "file [kB]"
    );
    for (i, rate) in rates.iter().enumerate() {
        let (m, t) = (median(&mut times[i]), median(&mut totals[i]));
        println!(
            "{:>10} {:>10.3} {:>7.1}% {:>12.3} {:>7.1}% {:>10.1}",
            rate,
            1e3 * m,
            100.0 * (m / base - 1.0),
            1e3 * t,
            100.0 * (t / base_total - 1.0),
            sizes[i] as f64 / 1e3
        );
    }
    Ok(())
}
