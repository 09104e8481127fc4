mod common;
use vbi::run::compare::{relative_l2, run_method};

#[test]
fn explore() {
    for cfg in ["example1-case2.toml", "bench-20modes-4axles.toml"] {
        let (_, fine) = common::scenario(cfg, &["bridge.modes=20"]);
        let dt = fine.stability.dt_max / 2.0;
        let t_end = fine.steps as f64 * fine.dt;
        for modes in [2, 3, 5, 10, 20] {
            let mut runs = vec![];
            for m in ["coupled", "uncoupled-full"] {
                let (_, mut s) = common::scenario(cfg, &[&format!("solver.method=\"{m}\""), &format!("bridge.modes={modes}")]);
                s.dt = dt;
                s.steps = (t_end / s.dt).ceil() as u64;
                match run_method(&s, 1) {
                    Ok(r) => runs.push(r),
                    Err(e) => println!("{m}: {e}"),
                }
            }
            let r = &runs[1];
            println!("  {cfg} modes {modes} dt {dt:e}: L2 {:.3e} iters {:?} IF {:.5} {:.5}", relative_l2(&runs[0].history, &r.history), r.history.mean_iterations(), runs[0].impact_factor(), r.impact_factor());
        }
    }
}
