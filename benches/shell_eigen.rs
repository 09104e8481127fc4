//! Times the lowest 20 modes of a ~100,000-dof flat-shell deck (an eigen
//! solution that scales): Example 2's 80 × 8 m deck in 400 × 41
//! shells (6 dofs a node), simply supported on its short edges, solved by
//! shift-invert Lanczos on faer's sparse Cholesky.
//!
//!     cargo bench --bench shell_eigen [-- nx ny]

mod common;

use std::time::Instant;
use vbi::model::bridge::fem::{shell_deck, ShellSection};
use vbi::model::bridge::plate::PlateEdges;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<usize> = common::args()
        .iter()
        .map(|a| a.parse())
        .collect::<Result<_, _>>()?;
    let (nx, ny) = match args[..] {
        [nx, ny] => (nx, ny),
        _ => (400, 41),
    };
    let section = ShellSection {
        e: 3.0e10,
        nu: 0.2,
        thickness: 0.8,
        density: 350.0,
    };
    let t0 = Instant::now();
    let bridge = shell_deck(80.0, 8.0, nx, ny, section, PlateEdges::default())?;
    let t_mesh = t0.elapsed().as_secs_f64();
    let model = &bridge.model;
    println!(
        "mesh {nx} × {ny} shells, {} nodes, {} free dofs (built in {t_mesh:.2} s)",
        model.node_count(),
        model.free_dof_count()
    );
    let t1 = Instant::now();
    let basis = model.modes(20)?;
    let t_eig = t1.elapsed().as_secs_f64();
    println!("lowest 20 modes in {t_eig:.2} s (assembly + sparse Cholesky + Lanczos)");
    for (j, f) in basis.frequencies_hz().iter().enumerate() {
        println!("f{:<3} {f:>12.6} Hz", j + 1);
    }
    Ok(())
}
