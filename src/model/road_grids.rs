//! Sampled road grids shared between profiles: a parameter study draws a
//! few road realisations (one per sample index) for many runs, and each run
//! would otherwise synthesise its road again (an inverse FFT over the
//! whole period).
//!
//! A grid is keyed by the exact bits of everything it depends on
//! ([`RoughnessSeries::grid_key`]: harmonics, period, start), so a shared grid
//! is bit for bit the one the run would have synthesised; the travel range's
//! end, which differs with the speed, stays per profile. Bounded in bytes,
//! the oldest grid dropped first.
//!
//! Not for: the spectrum or the phases ([`crate::model::roughness`]).

use crate::model::roughness::{RoughnessProfile, RoughnessSample, RoughnessSeries};
use std::collections::{HashMap, VecDeque};
use std::sync::{Arc, Mutex};

/// Most bytes of grids kept by default (256 grids of 16 384 samples).
pub const DEFAULT_BUDGET: usize = 64 << 20;

/// Grids by key, synthesised once each (thread-safe).
pub struct RoadGrids {
    state: Mutex<State>,
    budget: usize,
}

#[derive(Default)]
struct State {
    map: HashMap<Vec<u64>, Arc<[RoughnessSample]>>,
    /// Keys in insertion order (the eviction order).
    order: VecDeque<Vec<u64>>,
    bytes: usize,
    synthesised: u64,
}

impl Default for RoadGrids {
    fn default() -> Self {
        Self::with_budget(DEFAULT_BUDGET)
    }
}

impl RoadGrids {
    /// A cache keeping at most `budget` bytes of grids (at least the last one).
    pub fn with_budget(budget: usize) -> Self {
        Self {
            state: Mutex::new(State::default()),
            budget,
        }
    }

    /// How many distinct grids were synthesised (one that two threads
    /// raced for counts once).
    pub fn synthesised(&self) -> u64 {
        self.lock().synthesised
    }

    /// The grid of `series` (which has harmonics), synthesised on first use.
    pub fn grid(&self, series: &RoughnessSeries) -> Arc<[RoughnessSample]> {
        let key = series.grid_key();
        if let Some(g) = self.lock().map.get(&key) {
            return g.clone();
        }
        // Outside the lock: another thread may synthesise the same grid
        // meanwhile, with the same bits; the first one in is kept.
        let grid = RoughnessProfile::synthesise(series);
        let mut state = self.lock();
        if let Some(g) = state.map.get(&key) {
            return g.clone();
        }
        state.synthesised += 1;
        let size = std::mem::size_of_val(&*grid);
        while state.bytes + size > self.budget {
            let Some(old) = state.order.pop_front() else {
                break;
            };
            if let Some(g) = state.map.remove(&old) {
                state.bytes -= std::mem::size_of_val(&*g);
            }
        }
        state.bytes += size;
        state.order.push_back(key.clone());
        state.map.insert(key, grid.clone());
        grid
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, State> {
        self.state.lock().unwrap_or_else(|p| p.into_inner())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::roughness::{IsoClass, RoughnessSpec, Tracks};

    fn iso(class: IsoClass, seed: u64) -> RoughnessSpec {
        RoughnessSpec::Iso {
            class,
            seed,
            n_min: 0.05,
            n_max: 5.0,
        }
    }

    /// Profiles through the cache equal those synthesised alone (every
    /// sample's bits, the range end per profile), and the runs of one
    /// realisation share one grid whatever their travel range's end (the
    /// period is 60 m for both ends here).
    #[test]
    fn shared_grids_give_the_profiles_synthesised_alone() {
        let grids = RoadGrids::default();
        for tracks in [Tracks::Same, Tracks::Independent] {
            for (spec, x_end) in [
                (iso(IsoClass::A, 3), 45.0),
                (iso(IsoClass::A, 3), 48.5),
                (iso(IsoClass::C, 3), 45.0),
                (iso(IsoClass::A, 4), 45.0),
            ] {
                let alone =
                    RoughnessProfile::generate_tracks(&spec, tracks, -10.0, x_end, 60.0).unwrap();
                let shared = RoughnessProfile::generate_tracks_in(
                    &spec,
                    tracks,
                    -10.0,
                    x_end,
                    60.0,
                    Some(&grids),
                )
                .unwrap();
                assert_eq!(alone, shared);
                for x in [-10.0, -3.3, 0.0, 17.25, 44.9, x_end, 70.0] {
                    let (a, b) = (alone.eval_at(x, -1.0), shared.eval_at(x, -1.0));
                    assert_eq!(
                        (a.0.to_bits(), a.1.to_bits()),
                        (b.0.to_bits(), b.1.to_bits())
                    );
                }
            }
        }
        // Same: 3 series (A/3 twice); independent: each left track again
        // plus 3 right tracks.
        assert_eq!(grids.synthesised(), 6);
    }

    /// Over its budget the cache drops its oldest grids (and synthesises
    /// them again when asked), keeping at least the newest.
    #[test]
    fn the_budget_drops_the_oldest_grid() {
        let grids = RoadGrids::with_budget(1);
        let profile = |seed| {
            RoughnessProfile::generate_tracks_in(
                &iso(IsoClass::B, seed),
                Tracks::Same,
                0.0,
                20.0,
                40.0,
                Some(&grids),
            )
            .unwrap()
        };
        let first = profile(1);
        assert_eq!(profile(1), first);
        assert_eq!(grids.synthesised(), 1);
        profile(2);
        assert_eq!(grids.synthesised(), 2);
        assert_eq!(profile(1), first);
        assert_eq!(grids.synthesised(), 3);
    }
}
