//! Sizes of the drawn objects and the deformation scale, chosen once from the
//! problem's dimensions so that any bridge, from Example 1's 1.2 m beam to a
//! 40 m span, gives a readable scene. Only the look depends on these numbers;
//! the drawn positions do not (see [`super`] for what is true to scale).

use crate::solver::probe::MidspanProbe;
use crate::solver::problem::Problem;

/// Drawn peak deflection the automatic scale aims at, as a fraction of the
/// deck length: large enough to see, small enough that the deck still reads
/// as a deck. The chosen 1-2-5 scale gives between 40 % of it and all of it.
pub const TARGET_DEFLECTION_FRACTION: f64 = 0.1;

/// The deformation scale N for a deck of length `length` [m] whose static
/// deflection is about `static_deflection` [m]: the largest of 1, 2, 5 × 10^k
/// with N·|static_deflection| ≤ [`TARGET_DEFLECTION_FRACTION`]·length, and
/// never below 1 (a scene never shrinks the motion). Returns 1 when the
/// deflection is zero or not finite.
pub fn nice_scale(static_deflection: f64, length: f64) -> f64 {
    let d = static_deflection.abs();
    if !(d.is_finite() && d > 0.0 && length.is_finite() && length > 0.0) {
        return 1.0;
    }
    let raw = TARGET_DEFLECTION_FRACTION * length / d;
    if raw <= 1.0 {
        return 1.0;
    }
    let decade = 10f64.powf(raw.log10().floor());
    let mut best = decade;
    for m in [2.0, 5.0, 10.0] {
        if m * decade <= raw {
            best = m * decade;
        }
    }
    best.max(1.0)
}

/// An estimate of the largest static deflection at the probe [m]: every
/// static wheel load placed on the probe point, Σ |P_i · δ(x_p, y_i)| with δ
/// the probe's influence line. An upper bound of the quasi-static peak for a
/// single span, cheap to evaluate once.
pub fn static_deflection_estimate(problem: &Problem, probe: &MidspanProbe) -> f64 {
    let mut c = 0;
    let mut sum = 0.0;
    for run in &problem.traffic {
        for i in 0..run.vehicle.contacts.len() {
            let load = probe.static_loads.get(c).copied().unwrap_or(0.0);
            sum += (load * (probe.influence)(probe.x, run.contact_y(i))).abs();
            c += 1;
        }
    }
    sum
}

/// Drawn sizes [m] shared by every object of a scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Dimensions {
    /// Deck extent along x: (start, end) [m].
    pub deck_x: (f64, f64),
    /// Centre line of the drawn deck strip, y [m].
    pub deck_y: f64,
    /// Width of the drawn deck strip [m]: the lane width.
    pub deck_width: f64,
    /// Road drawn beyond the deck (approach and exit), x extent [m].
    pub road_x: (f64, f64),
    /// Shaft diameter of the force arrows [m].
    pub arrow_diameter: f64,
    /// Arrow length per newton of contact force [m/N].
    pub arrow_per_newton: f64,
}

/// Fraction of the deck length drawn as the lane width of a 2-D beam.
const LANE_FRACTION: f64 = 0.08;
/// Arrow length of the largest static wheel load, as a fraction of the deck length.
const ARROW_FRACTION: f64 = 0.1;

impl Dimensions {
    pub fn of(problem: &Problem) -> Self {
        let deck_x = problem.deck.x_range();
        let length = (deck_x.1 - deck_x.0).abs().max(f64::MIN_POSITIVE);
        let (mut y_lo, mut y_hi) = (f64::INFINITY, f64::NEG_INFINITY);
        let (mut x_lo, mut x_hi) = deck_x;
        let t_end = problem.crossing_end_time();
        for run in &problem.traffic {
            for i in 0..run.vehicle.contacts.len() {
                let y = run.contact_y(i);
                y_lo = y_lo.min(y);
                y_hi = y_hi.max(y);
                for t in [0.0, t_end] {
                    let x = run.contact_x(i, t);
                    if x.is_finite() {
                        x_lo = x_lo.min(x);
                        x_hi = x_hi.max(x);
                    }
                }
            }
        }
        if !(y_lo.is_finite() && y_hi.is_finite()) {
            (y_lo, y_hi) = (0.0, 0.0);
        }
        let loads = problem.static_wheel_loads();
        let f_ref = loads
            .iter()
            .fold(0.0f64, |m, f| m.max(f.abs()))
            .max(f64::MIN_POSITIVE);
        Self {
            deck_x,
            deck_y: 0.5 * (y_lo + y_hi),
            deck_width: (LANE_FRACTION * length).max(1.5 * (y_hi - y_lo)),
            road_x: (x_lo.min(deck_x.0), x_hi.max(deck_x.1)),
            arrow_diameter: 0.004 * length,
            arrow_per_newton: ARROW_FRACTION * length / f_ref,
        }
    }

    /// Deck length L [m].
    pub fn length(&self) -> f64 {
        (self.deck_x.1 - self.deck_x.0).abs()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nice_scales_are_one_two_five_decades_within_the_target() {
        // L = 1 m, target 0.1 m: 1 mm → raw 100 → 100; 1.9 mm → raw 52.6 → 50;
        // 3 mm → raw 33.3 → 20; 0.2 m → raw 0.5 → 1 (never shrinks).
        assert_eq!(nice_scale(1e-3, 1.0), 100.0);
        assert_eq!(nice_scale(-1.9e-3, 1.0), 50.0);
        assert_eq!(nice_scale(3e-3, 1.0), 20.0);
        assert_eq!(nice_scale(0.2, 1.0), 1.0);
        assert_eq!(nice_scale(0.0, 1.0), 1.0);
        assert_eq!(nice_scale(f64::NAN, 1.0), 1.0);
        for d in [1e-6, 3.3e-5, 6.01e-4, 7e-4, 2e-2] {
            let n = nice_scale(d, 30.0);
            let drawn = n * d / 30.0;
            assert!(
                (0.4 * TARGET_DEFLECTION_FRACTION..=TARGET_DEFLECTION_FRACTION).contains(&drawn)
                    || n == 1.0,
                "d = {d}: N = {n}, drawn {drawn}"
            );
        }
    }
}
