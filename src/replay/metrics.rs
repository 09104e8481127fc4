//! Streaming difference figures of one field: fed one aligned pair at a
//! time, it keeps a handful of sums and extremes, never the samples.
//!
//! Over the aligned samples k = 1…n (a from the first recording, b from the
//! second, one of them interpolated onto the other's grid):
//!
//! - max |a_k − b_k| and the key (time or position) where it occurs;
//! - RMS difference √(Σ (a_k − b_k)² / n);
//! - relative L2 difference ‖a − b‖₂ / ‖a‖₂ (a is the reference; 0 when both
//!   norms are 0, ∞ when only ‖a‖ is);
//! - scale max_k max(|a_k|, |b_k|), what `rtol` is relative to;
//! - each recording's peak max |v| over its own raw samples (not
//!   interpolated), with its sign and key.
//!
//! A NaN against a number, or two different infinities, count as an infinite
//! difference; equal values (NaN with NaN included) as none.

use serde::Serialize;

/// The largest-magnitude value of one recording's field.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Peak {
    /// The value, with its sign (field unit).
    pub value: f64,
    /// Where: time \[s\] or leading-vehicle position \[m\].
    pub at: f64,
}

/// Running figures of one field (see the module docs).
#[derive(Debug, Clone, Default)]
pub struct FieldAccumulator {
    samples: u64,
    sum_d2: f64,
    sum_a2: f64,
    max_abs: f64,
    max_at: Option<f64>,
    scale: f64,
    missing: [u64; 2],
    peaks: [Option<Peak>; 2],
}

/// The figures of one field at the end of a comparison.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FieldFigures {
    /// Aligned samples where both recordings have the field.
    pub samples: u64,
    /// max |a − b| (field unit).
    pub max_abs_diff: f64,
    /// Key of the maximum difference (report units); `None` without samples
    /// and for one-message topics.
    pub max_at: Option<f64>,
    /// RMS of a − b (field unit).
    pub rms_diff: f64,
    /// ‖a − b‖₂ / ‖a‖₂ \[1\].
    pub rel_l2: f64,
    /// max max(|a|, |b|) over the aligned samples (field unit).
    pub scale: f64,
    /// Aligned samples where a (index 0) or b (index 1) lacks the field.
    pub missing: [u64; 2],
    /// Peak of a (index 0) and of b (index 1) over their own samples.
    pub peaks: [Option<Peak>; 2],
}

/// |a − b| with the NaN and infinity conventions of the module docs.
pub fn abs_diff(a: f64, b: f64) -> f64 {
    if a == b || (a.is_nan() && b.is_nan()) {
        0.0
    } else {
        let d = (a - b).abs();
        if d.is_nan() {
            f64::INFINITY
        } else {
            d
        }
    }
}

impl FieldAccumulator {
    /// Adds one aligned pair at `key`; `None` where a recording lacks the field.
    pub fn pair(&mut self, key: f64, a: Option<f64>, b: Option<f64>) {
        self.add(Some(key), a, b);
    }

    /// Adds the pair of a one-message topic, which has no common key (each
    /// message keeps its own, in its peak).
    pub fn pair_direct(&mut self, a: Option<f64>, b: Option<f64>) {
        self.add(None, a, b);
    }

    fn add(&mut self, key: Option<f64>, a: Option<f64>, b: Option<f64>) {
        let (a, b) = match (a, b) {
            (Some(a), Some(b)) => (a, b),
            (None, Some(_)) => return self.missing[0] += 1,
            (Some(_), None) => return self.missing[1] += 1,
            (None, None) => return,
        };
        self.samples += 1;
        let d = abs_diff(a, b);
        if d > self.max_abs || self.samples == 1 {
            self.max_abs = d;
            self.max_at = key;
        }
        if d.is_finite() {
            self.sum_d2 += d * d;
        } else {
            self.sum_d2 = f64::INFINITY;
        }
        if a.is_finite() {
            self.sum_a2 += a * a;
        }
        for v in [a, b] {
            if v.is_finite() {
                self.scale = self.scale.max(v.abs());
            }
        }
    }

    /// Adds a raw sample of recording `side` (0 = a, 1 = b) at `key`, for its peak.
    pub fn raw(&mut self, side: usize, key: f64, value: f64) {
        if value.is_nan() {
            return;
        }
        let peak = &mut self.peaks[side];
        if peak.is_none_or(|p| value.abs() > p.value.abs()) {
            *peak = Some(Peak { value, at: key });
        }
    }

    /// The figures so far.
    pub fn figures(&self) -> FieldFigures {
        let n = self.samples;
        let rms_diff = if n == 0 {
            0.0
        } else {
            (self.sum_d2 / n as f64).sqrt()
        };
        let rel_l2 = if self.sum_d2 == 0.0 {
            0.0
        } else if self.sum_a2 == 0.0 {
            f64::INFINITY
        } else {
            (self.sum_d2 / self.sum_a2).sqrt()
        };
        FieldFigures {
            samples: n,
            max_abs_diff: self.max_abs,
            max_at: self.max_at,
            rms_diff,
            rel_l2,
            scale: self.scale,
            missing: self.missing,
            peaks: self.peaks,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn figures_of_a_known_pair_of_series() {
        // a = (1, 2, 3), b = (1, 2.5, 2): d = (0, 0.5, 1).
        let mut acc = FieldAccumulator::default();
        for (k, (a, b)) in [(1.0, 1.0), (2.0, 2.5), (3.0, 2.0)].into_iter().enumerate() {
            acc.pair(k as f64, Some(a), Some(b));
            acc.raw(0, k as f64, a);
            acc.raw(1, k as f64, b);
        }
        let f = acc.figures();
        assert_eq!(f.samples, 3);
        assert_eq!(f.max_abs_diff, 1.0);
        assert_eq!(f.max_at, Some(2.0));
        assert!((f.rms_diff - (1.25f64 / 3.0).sqrt()).abs() < 1e-15);
        assert!((f.rel_l2 - (1.25f64 / 14.0).sqrt()).abs() < 1e-15);
        assert_eq!(f.scale, 3.0);
        assert_eq!(
            f.peaks[0],
            Some(Peak {
                value: 3.0,
                at: 2.0
            })
        );
        assert_eq!(
            f.peaks[1],
            Some(Peak {
                value: 2.5,
                at: 1.0
            })
        );
    }

    #[test]
    fn nan_against_a_number_is_an_infinite_difference() {
        assert_eq!(abs_diff(f64::NAN, 1.0), f64::INFINITY);
        assert_eq!(abs_diff(f64::NAN, f64::NAN), 0.0);
        assert_eq!(abs_diff(f64::INFINITY, f64::INFINITY), 0.0);
        assert_eq!(abs_diff(f64::INFINITY, f64::NEG_INFINITY), f64::INFINITY);
        let mut acc = FieldAccumulator::default();
        acc.pair(0.0, Some(0.0), Some(0.0));
        acc.pair(1.0, None, Some(1.0));
        let f = acc.figures();
        assert_eq!((f.rel_l2, f.missing), (0.0, [1, 0]));
    }
}
