//! Random traffic: vehicles arriving by lane from a seeded model (headways,
//! speeds, a weighted mix of vehicle templates, gross-weight scaling), and
//! the vehicle list it generates. Pure and deterministic: the same spec and
//! seed give the same list on every platform (ChaCha8, one stream per lane,
//! so adding a lane does not change the vehicles of the others).
//!
//! Not for: building the vehicles' models or placing them on the road
//! (`config::traffic`), nor stepping them (`solver::active`).
//!
//! Distributions:
//! - headways h [s]: shifted exponential `h = g + (μ − g) E`, E ~ Exp(1),
//!   μ = 3600 / flow the mean headway and g the minimum gap, so the arrivals
//!   are a Poisson process thinned by the gap; CDF `F(h) = 1 − exp(−(h − g)/(μ − g))`
//!   for h ≥ g. Or a given list of headways.
//! - speeds v [m/s] and gross weights W [N]: fixed, or normal N(mean, sd²)
//!   truncated to [min, max] by rejection; gross weights also from a table
//!   (each entry equally likely).

use crate::model::bridge::{Deck, LineSegment, ShapeSample};
use rand_chacha::rand_core::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::sync::Arc;

/// How vehicles arrive in one lane.
#[derive(Clone, Debug, PartialEq)]
pub enum Arrivals {
    /// Poisson arrivals with a minimum gap: headways `g + (μ − g) E`.
    Exponential {
        /// Mean headway μ = 3600 / flow [s].
        mean: f64,
        /// Minimum headway g [s], 0 ≤ g < μ.
        min_gap: f64,
    },
    /// The given headways [s], in order; arrivals stop when they run out.
    List(Vec<f64>),
}

/// A scalar drawn per vehicle: fixed, or a truncated normal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Scalar {
    /// Always this value.
    Fixed(f64),
    /// N(mean, sd²) truncated to [min, max] by rejection (min ≤ mean ≤ max).
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation (> 0).
        sd: f64,
        /// Lower bound.
        min: f64,
        /// Upper bound.
        max: f64,
    },
}

/// A template's gross weight per vehicle.
#[derive(Clone, Debug, PartialEq)]
pub enum GrossWeight {
    /// The template's own gross weight (no scaling).
    Template,
    /// A drawn value [N].
    Drawn(Scalar),
    /// One entry of this table of weights [N], each equally likely.
    Table(Vec<f64>),
}

/// One lane of traffic.
#[derive(Clone, Debug, PartialEq)]
pub struct LaneSpec {
    /// Lateral position y [m] of the lane's centre line.
    pub y: f64,
    /// Direction of travel: +1 towards +x, −1 towards −x.
    pub direction: f64,
    /// Headways.
    pub arrivals: Arrivals,
    /// Speed |v| [m/s].
    pub speed: Scalar,
}

/// One entry of the vehicle mix.
#[derive(Clone, Debug, PartialEq)]
pub struct MixEntry {
    /// Relative frequency (> 0; the weights need not sum to 1).
    pub weight: f64,
    /// Gross weight of each vehicle of this template.
    pub gross: GrossWeight,
}

/// The traffic model: lanes, mix, duration and seed.
#[derive(Clone, Debug, PartialEq)]
pub struct TrafficSpec {
    /// Vehicles arrive during [0, duration) [s].
    pub duration: f64,
    /// Seed of the generator.
    pub seed: u64,
    /// The lanes.
    pub lanes: Vec<LaneSpec>,
    /// The templates' mix, in template order.
    pub mix: Vec<MixEntry>,
}

/// One generated vehicle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GeneratedVehicle {
    /// Index in the generated list (ordered by entry time, then lane).
    pub id: usize,
    /// Template (index into the mix).
    pub template: usize,
    /// Lane (index into the lanes).
    pub lane: usize,
    /// Direction of travel ±1.
    pub direction: f64,
    /// Speed |v| [m/s].
    pub speed: f64,
    /// Gross weight W [N]; `None` for the template's own.
    pub gross_weight: Option<f64>,
    /// Time [s] its leading contact passes the join point (the settling
    /// distance before the deck).
    pub entry_time: f64,
}

/// Uniform draw in [0, 1) with 53 random bits.
fn uniform(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Standard normal draw (Box–Muller, one of the pair).
fn standard_normal(rng: &mut ChaCha8Rng) -> f64 {
    let u1 = 1.0 - uniform(rng); // (0, 1]
    let u2 = uniform(rng);
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

/// Rejection attempts of a truncated normal before its value is clamped
/// (only reached for a window many standard deviations away from the mean,
/// which validation rejects).
const MAX_REJECTIONS: usize = 10_000;

impl Scalar {
    /// One draw.
    pub fn draw(&self, rng: &mut ChaCha8Rng) -> f64 {
        match *self {
            Self::Fixed(v) => v,
            Self::Normal { mean, sd, min, max } => {
                for _ in 0..MAX_REJECTIONS {
                    let v = mean + sd * standard_normal(rng);
                    if (min..=max).contains(&v) {
                        return v;
                    }
                }
                mean.clamp(min, max)
            }
        }
    }
}

impl Arrivals {
    /// Mean headway [s] (the list's mean for a list; NaN for an empty one).
    pub fn mean_headway(&self) -> f64 {
        match self {
            Self::Exponential { mean, .. } => *mean,
            Self::List(h) => h.iter().sum::<f64>() / h.len() as f64,
        }
    }

    /// CDF F(h) of the shifted exponential headway (`None` for a list).
    pub fn cdf(&self, h: f64) -> Option<f64> {
        match *self {
            Self::Exponential { mean, min_gap } => Some(if h <= min_gap {
                0.0
            } else {
                1.0 - (-(h - min_gap) / (mean - min_gap)).exp()
            }),
            Self::List(_) => None,
        }
    }
}

/// The seeded stream of lane `lane`: one ChaCha8 stream per lane.
pub fn lane_rng(seed: u64, lane: usize) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(lane as u64);
    rng
}

/// Draws the headways of a lane until their sum reaches `duration` (or the
/// list runs out): the arrival times are their running sums.
pub fn headways(arrivals: &Arrivals, duration: f64, rng: &mut ChaCha8Rng) -> Vec<f64> {
    let mut out = Vec::new();
    let mut t = 0.0;
    match arrivals {
        Arrivals::Exponential { mean, min_gap } => loop {
            let e = -(1.0 - uniform(rng)).ln();
            let h = min_gap + (mean - min_gap) * e;
            t += h;
            if t >= duration {
                break;
            }
            out.push(h);
        },
        Arrivals::List(list) => {
            for &h in list {
                t += h;
                if t >= duration {
                    break;
                }
                out.push(h);
            }
        }
    }
    out
}

impl TrafficSpec {
    /// The generated vehicles, ordered by entry time (then lane). Per lane,
    /// each arrival draws, in order, its template, speed and gross weight.
    pub fn generate(&self) -> Vec<GeneratedVehicle> {
        let total: f64 = self.mix.iter().map(|m| m.weight).sum();
        let mut out = Vec::new();
        for (li, lane) in self.lanes.iter().enumerate() {
            let mut rng = lane_rng(self.seed, li);
            let heads = headways(&lane.arrivals, self.duration, &mut rng);
            let mut t = 0.0;
            for h in heads {
                t += h;
                let pick = uniform(&mut rng) * total;
                let mut template = self.mix.len() - 1;
                let mut acc = 0.0;
                for (k, m) in self.mix.iter().enumerate() {
                    acc += m.weight;
                    if pick < acc {
                        template = k;
                        break;
                    }
                }
                let speed = lane.speed.draw(&mut rng);
                let gross_weight = match &self.mix[template].gross {
                    GrossWeight::Template => None,
                    GrossWeight::Drawn(s) => Some(s.draw(&mut rng)),
                    GrossWeight::Table(w) => {
                        let k = ((uniform(&mut rng) * w.len() as f64) as usize).min(w.len() - 1);
                        Some(w[k])
                    }
                };
                out.push(GeneratedVehicle {
                    id: 0,
                    template,
                    lane: li,
                    direction: lane.direction,
                    speed,
                    gross_weight,
                    entry_time: t,
                });
            }
        }
        out.sort_by(|a, b| {
            a.entry_time
                .total_cmp(&b.entry_time)
                .then(a.lane.cmp(&b.lane))
        });
        for (i, v) in out.iter_mut().enumerate() {
            v.id = i;
        }
        out
    }
}

/// The Kolmogorov–Smirnov statistic D = sup |F_n(h) − F(h)| of a sample
/// against a continuous CDF.
pub fn ks_statistic(sample: &[f64], cdf: impl Fn(f64) -> f64) -> f64 {
    let mut s = sample.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len() as f64;
    let mut d: f64 = 0.0;
    for (i, &h) in s.iter().enumerate() {
        let f = cdf(h);
        d = d.max((i as f64 + 1.0) / n - f).max(f - i as f64 / n);
    }
    d
}

/// A deck shared between the problems of one traffic run (the full list and
/// the active vehicles' problem): forwards to one deck.
pub struct SharedDeck(pub Arc<dyn Deck + Send + Sync>);

impl Deck for SharedDeck {
    fn shape_at_into(&self, x: f64, y: f64, out: &mut ShapeSample) -> bool {
        self.0.shape_at_into(x, y, out)
    }
    fn x_range(&self) -> (f64, f64) {
        self.0.x_range()
    }
    fn y_range(&self) -> Option<(f64, f64)> {
        self.0.y_range()
    }
    fn line_segment_into(&self, x: f64, y: f64, out: &mut LineSegment) -> Option<bool> {
        self.0.line_segment_into(x, y, out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(arrivals: Arrivals) -> TrafficSpec {
        TrafficSpec {
            duration: 3600.0,
            seed: 3,
            lanes: vec![LaneSpec {
                y: 0.0,
                direction: 1.0,
                arrivals,
                speed: Scalar::Normal {
                    mean: 22.0,
                    sd: 3.0,
                    min: 15.0,
                    max: 30.0,
                },
            }],
            mix: vec![
                MixEntry {
                    weight: 3.0,
                    gross: GrossWeight::Template,
                },
                MixEntry {
                    weight: 1.0,
                    gross: GrossWeight::Table(vec![1.0, 2.0]),
                },
            ],
        }
    }

    #[test]
    fn same_seed_same_list_and_sorted() {
        let s = spec(Arrivals::Exponential {
            mean: 7.2,
            min_gap: 1.0,
        });
        let a = s.generate();
        assert_eq!(a, s.generate());
        assert!(a.windows(2).all(|w| w[0].entry_time <= w[1].entry_time));
        assert!(a.iter().all(|v| (15.0..=30.0).contains(&v.speed)));
        // 3600 s / 7.2 s = 500 expected arrivals; Poisson sd √500 ≈ 22.
        assert!((a.len() as f64 - 500.0).abs() < 5.0 * 22.4, "{}", a.len());
        let heavy = a.iter().filter(|v| v.template == 1).count() as f64;
        // Binomial(n, 1/4): 5 sd.
        let n = a.len() as f64;
        assert!((heavy - n / 4.0).abs() < 5.0 * (n * 0.25 * 0.75).sqrt());
    }

    #[test]
    fn headway_list_is_followed() {
        let s = spec(Arrivals::List(vec![0.0, 2.0, 3.0]));
        let t: Vec<f64> = s.generate().iter().map(|v| v.entry_time).collect();
        assert_eq!(t, vec![0.0, 2.0, 5.0]);
    }
}
