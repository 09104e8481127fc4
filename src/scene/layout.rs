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

/// Largest drawn road roughness, as a fraction of the lowest vehicle box:
/// vehicles respond to the road with motions of its size or a couple of
/// times it, so this keeps bouncing and pitching boxes readable on a rough
/// road (at the price of a smaller drawn deck sag there).
pub const ROUGHNESS_BOX_FRACTION: f64 = 0.5;

/// Fewest scene frames the automatic scene rate gives a run, so that the 3-D
/// view moves smoothly beside the plots even over a crossing of a fraction
/// of a second.
pub const MIN_SCENE_FRAMES: f64 = 100.0;

/// The automatic scene rate \[Hz of simulated time\] of a run of `steps`
/// steps of `dt` \[s\]: `base` (the CLI's 30 Hz), raised to give at least
/// [`MIN_SCENE_FRAMES`] frames over the run, and never above one frame per
/// step. `base` for a run of no length.
pub fn auto_scene_rate(base: f64, steps: u64, dt: f64) -> f64 {
    let duration = steps as f64 * dt;
    if !(duration.is_finite() && duration > 0.0 && dt > 0.0) {
        return base;
    }
    base.max(MIN_SCENE_FRAMES / duration).min(1.0 / dt).max(0.0)
}

/// Road profile samples taken to find its largest |r|.
const ROUGHNESS_SAMPLES: usize = 4096;

/// The largest of 1, 2, 5 × 10^k that is ≤ `raw`, and never below 1 (a
/// scene never shrinks the motion); 1 when `raw` is not a finite number > 1.
pub fn nice_floor(raw: f64) -> f64 {
    if !(raw.is_finite() && raw > 1.0) {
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

/// The deformation scale N for a deck of length `length` \[m\] whose static
/// deflection is about `static_deflection` \[m\]: [`nice_floor`] of
/// [`TARGET_DEFLECTION_FRACTION`]·length / |static_deflection|, so that
/// N·|static_deflection| ≤ that fraction of the length. 1 when the
/// deflection is zero or not finite.
pub fn nice_scale(static_deflection: f64, length: f64) -> f64 {
    let d = static_deflection.abs();
    if !(d.is_finite() && d > 0.0 && length.is_finite() && length > 0.0) {
        return 1.0;
    }
    nice_floor(TARGET_DEFLECTION_FRACTION * length / d)
}

/// The scale a scene of `problem` is drawn with: [`nice_floor`] of the
/// smaller of TARGET_DEFLECTION_FRACTION·L / δ_s (δ_s from
/// [`static_deflection_estimate`]) and ROUGHNESS_BOX_FRACTION·h / r_max (h
/// the lowest vehicle box, r_max the largest |road roughness| between the
/// first and last contact positions). On a smooth road only the first counts.
pub fn automatic_scale(problem: &Problem, probe: &MidspanProbe) -> f64 {
    let dims = Dimensions::of(problem);
    let length = dims.length();
    let static_deflection = static_deflection_estimate(problem, probe);
    let mut raw = if static_deflection.is_finite() && static_deflection > 0.0 {
        TARGET_DEFLECTION_FRACTION * length / static_deflection
    } else {
        f64::INFINITY
    };
    let r_max = roughness_amplitude(problem, dims.road_x);
    let box_height = problem
        .traffic
        .iter()
        .map(|run| super::vehicle::box_size(run, length, dims.deck_width).2)
        .fold(f64::INFINITY, f64::min);
    if r_max > 0.0 && box_height.is_finite() {
        raw = raw.min(ROUGHNESS_BOX_FRACTION * box_height / r_max);
    }
    nice_floor(raw)
}

/// Largest |r(x)| \[m\] of the road profile over `road_x` \[m\], sampled at
/// 4096 points (0 on a smooth road).
pub fn roughness_amplitude(problem: &Problem, road_x: (f64, f64)) -> f64 {
    let (a, b) = road_x;
    (0..ROUGHNESS_SAMPLES)
        .map(|j| a + (b - a) * j as f64 / (ROUGHNESS_SAMPLES - 1) as f64)
        .map(|x| problem.roughness.eval(x).0.abs())
        .filter(|r| r.is_finite())
        .fold(0.0, f64::max)
}

/// An estimate of the largest static deflection at the probe \[m\]: every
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

/// Drawn sizes \[m\] shared by every object of a scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Dimensions {
    /// Deck extent along x: (start, end) \[m\].
    pub deck_x: (f64, f64),
    /// Centre line of the drawn deck strip, y \[m\].
    pub deck_y: f64,
    /// Width of the drawn deck strip \[m\]: the lane width.
    pub deck_width: f64,
    /// Road drawn beyond the deck (approach and exit), x extent \[m\].
    pub road_x: (f64, f64),
    /// Shaft diameter of the force arrows \[m\].
    pub arrow_diameter: f64,
    /// Arrow length per newton of contact force \[m/N\].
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

    /// Deck length L \[m\].
    pub fn length(&self) -> f64 {
        (self.deck_x.1 - self.deck_x.0).abs()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nice_floors_are_one_two_five_decades() {
        assert_eq!(nice_floor(7.0), 5.0);
        assert_eq!(nice_floor(19.99), 10.0);
        assert_eq!(nice_floor(20.0), 20.0);
        assert_eq!(nice_floor(999.0), 500.0);
        assert_eq!(nice_floor(0.3), 1.0);
        assert_eq!(nice_floor(f64::INFINITY), 1.0);
    }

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
