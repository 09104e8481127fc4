//! Timing of the sparse shift-invert Lanczos eigen solution:
//!
//!     cargo run --release --example sparse_eigen
//!
//! The lowest 20 modes of a 100,000-dof two-span beam (50,000 Hermite
//! elements), with the first frequency checked against the dense-free closed
//! form of a simply supported span.

use std::time::Instant;
use vbi::model::beam::{BeamModel, BeamSection, Support};
use vbi::model::sparse_modes::{lowest_modes, sparse_from_triplets};

fn main() -> anyhow::Result<()> {
    let (l, ei, m) = (40.0, 3.0e10, 1.2e4);
    for elements in [5_000usize, 50_000] {
        let beam = BeamModel::new(
            &[l],
            elements,
            BeamSection {
                ei,
                mass_per_length: m,
            },
            &[Support::Pinned, Support::Roller],
        )?;
        let started = Instant::now();
        let (kt, mt) = beam.stiffness_and_mass_triplets();
        let n = beam.free_dof_count();
        let k = sparse_from_triplets(n, &kt)?;
        let mm = sparse_from_triplets(n, &mt)?;
        let assembled = started.elapsed();
        let modes = lowest_modes(&k, &mm, 20, 0.0)?;
        let total = started.elapsed();
        let exact1 = (std::f64::consts::PI / l).powi(2) * (ei / m).sqrt();
        println!(
            "{n:>7} dofs: 20 modes in {:.2} s (assembly {:.2} s); f1 = {:.6} Hz, rel. error vs closed form {:.1e}; f20 = {:.3} Hz",
            total.as_secs_f64(),
            assembled.as_secs_f64(),
            modes.frequencies_hz()[0],
            (modes.omega()[0] - exact1).abs() / exact1,
            modes.frequencies_hz()[19]
        );
    }
    Ok(())
}
