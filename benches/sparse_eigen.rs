//! Timing of the sparse shift-invert Lanczos eigen solution:
//!
//!     cargo bench --bench sparse_eigen
//!
//! The lowest 20 modes of BFS plate decks of growing size (Example 2's deck,
//! 80 m × 8 m, simply supported on its short edges), up to ~100,000 dofs,
//! with the dense solver as the reference where it still fits.

use std::time::Instant;
use vbi::model::bridge::plate::{PlateEdges, PlateModel, PlateSection};
use vbi::model::modal::ModalBasis;
use vbi::model::sparse_modes::{lowest_modes, sparse_from_triplets};

fn main() -> anyhow::Result<()> {
    let section = PlateSection {
        e: 3.0e10,
        nu: 0.2,
        thickness: 0.8,
        density: 350.0,
    };
    for (nx, ny) in [(40, 8), (100, 20), (250, 40), (500, 50)] {
        let plate = PlateModel::new(80.0, 8.0, nx, ny, section, PlateEdges::default())?;
        let n = plate.free_dof_count();
        let started = Instant::now();
        let (kt, mt) = plate.stiffness_and_mass_triplets();
        let k = sparse_from_triplets(n, &kt)?;
        let m = sparse_from_triplets(n, &mt)?;
        let modes = lowest_modes(&k, &m, 20, 0.0)?;
        let sparse_s = started.elapsed().as_secs_f64();
        let reference = if n <= 3000 {
            let (kd, md) = plate.stiffness_and_mass();
            let dense = ModalBasis::compute(&kd, &md, 20)?;
            let worst = (0..20)
                .map(|j| (dense.omega()[j] - modes.omega()[j]).abs() / dense.omega()[j])
                .fold(0.0, f64::max);
            format!("max rel. diff vs dense {worst:.1e}")
        } else {
            String::from("(dense too large)")
        };
        println!(
            "{nx:>4} x {ny:<3} {n:>7} dofs: 20 modes in {sparse_s:>7.2} s; f1 = {:.4} Hz, f20 = {:.3} Hz {reference}",
            modes.frequencies_hz()[0],
            modes.frequencies_hz()[19]
        );
    }
    Ok(())
}
