//! Aligning two runs' samples of one topic: by log time, or by the leading
//! vehicle's position, interpolating the finer run onto the coarser one.
//!
//! Samples arrive in key order per recording, and the two recordings are
//! merged by key, so the [`Aligner`] holds only the finer run's previous
//! sample and the coarser run's samples that wait for the finer run's next
//! one: memory is bounded by the fields times the aligned window, never by
//! the length of the runs. Each coarse sample inside the finer run's span is
//! paired with the finer run linearly interpolated at its key (or taken as
//! is where the keys are equal); coarse samples outside that span, and fine
//! samples outside the coarse span, are counted, not compared.
//!
//! The coarser run of a topic is the one with fewer messages (the first
//! recording on a tie): over the same span, that is the larger spacing.
//!
//! Not for: the figures computed from the pairs ([`super::metrics`]).

use std::collections::VecDeque;

use serde::Serialize;

use super::flatten::{FieldTable, Flattener};
use super::ReplayError;
use crate::mcap_read::MessageStream;

/// What samples are aligned by.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Alignment {
    /// MCAP log time (simulated time); keys in ns, reported in s.
    #[default]
    Time,
    /// Position x of the leading vehicle (`/vehicles/0/state.position`) at
    /// the message's log time; keys and reports in m. For runs at different
    /// speeds.
    Position,
}

impl Alignment {
    /// Factor from a key to the reported unit (s for time, m for position).
    pub fn key_to_report(self) -> f64 {
        match self {
            Alignment::Time => 1e-9,
            Alignment::Position => 1.0,
        }
    }

    /// The reported unit.
    pub fn unit(self) -> &'static str {
        match self {
            Alignment::Time => "s",
            Alignment::Position => "m",
        }
    }
}

/// One message of a recording, flattened: its alignment key and a row of
/// its topic's [`FieldTable`] columns.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// Alignment key: log time \[ns\] or signed position \[m\].
    pub key: f64,
    /// Value of each column, `None` where the message lacks it.
    pub values: Vec<Option<f64>>,
}

/// Counts and spans of one topic's alignment.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct AlignStats {
    /// Samples received from a (0) and b (1).
    pub count: [u64; 2],
    /// First and last key of each recording.
    pub first: [Option<f64>; 2],
    /// Last key of each recording.
    pub last: [Option<f64>; 2],
    /// Samples of each recording outside the other's span (not compared).
    pub outside: [u64; 2],
    /// Coarse samples paired with a fine sample at the same key.
    pub exact: u64,
    /// Coarse samples paired with an interpolated fine value.
    pub interpolated: u64,
    /// Samples of each recording with no sample at the same key in the
    /// other, between the first and the last exact pair (the ends of runs
    /// of slightly different length are a span difference, not this).
    pub unmatched: [u64; 2],
}

impl AlignStats {
    /// Adds the counts of `other` (another lane of the same topic); spans
    /// become the union of both.
    pub fn merge(&mut self, other: &AlignStats) {
        let min = |a: Option<f64>, b: Option<f64>| match (a, b) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        };
        let max = |a: Option<f64>, b: Option<f64>| match (a, b) {
            (Some(a), Some(b)) => Some(a.max(b)),
            (a, b) => a.or(b),
        };
        for side in 0..2 {
            self.count[side] += other.count[side];
            self.first[side] = min(self.first[side], other.first[side]);
            self.last[side] = max(self.last[side], other.last[side]);
            self.outside[side] += other.outside[side];
            self.unmatched[side] += other.unmatched[side];
        }
        self.exact += other.exact;
        self.interpolated += other.interpolated;
    }
}

/// Pairs the samples of one topic (see the module docs).
#[derive(Debug)]
pub struct Aligner {
    coarse: usize,
    fine_prev: Option<Sample>,
    pending: VecDeque<Sample>,
    /// Fine samples received since the last coarse sample, and whether one
    /// of those sits exactly at that coarse sample's key (and so is inside).
    fine_since_coarse: u64,
    fine_at_last_coarse: bool,
    /// Whether the fine run's previous sample was paired exactly.
    fine_prev_matched: bool,
    /// Unmatched samples of each recording since the last exact pair.
    since_exact: [u64; 2],
    stats: AlignStats,
}

impl Aligner {
    /// An aligner whose coarser recording is `coarse` (0 = a, 1 = b).
    pub fn new(coarse: usize) -> Self {
        Self {
            coarse,
            fine_prev: None,
            pending: VecDeque::new(),
            fine_since_coarse: 0,
            fine_at_last_coarse: false,
            fine_prev_matched: false,
            since_exact: [0, 0],
            stats: AlignStats::default(),
        }
    }

    /// The coarser recording (0 = a, 1 = b).
    pub fn coarse(&self) -> usize {
        self.coarse
    }

    /// Takes the next sample of recording `side`; calls `emit(key, a, b)`
    /// for every pair it completes.
    pub fn push(
        &mut self,
        side: usize,
        sample: Sample,
        emit: &mut impl FnMut(f64, &[Option<f64>], &[Option<f64>]),
    ) {
        let s = &mut self.stats;
        s.count[side] += 1;
        s.first[side].get_or_insert(sample.key);
        s.last[side] = Some(sample.key);
        if side == self.coarse {
            if s.count[side] == 1 {
                // Fine samples before the first coarse one are outside its span,
                // except one at the same key.
                let at_key = self.fine_prev.as_ref().is_some_and(|p| p.key == sample.key);
                s.outside[1 - side] += self.fine_since_coarse - u64::from(at_key);
            }
            self.fine_since_coarse = 0;
            self.fine_at_last_coarse = false;
            if self.fine_prev.as_ref().is_some_and(|p| p.key == sample.key) {
                self.fine_prev_matched = true;
                self.exact_pair();
                if let Some(prev) = &self.fine_prev {
                    let pair = self.order(&sample.values, &prev.values);
                    emit(sample.key, pair.0, pair.1);
                }
            } else {
                self.pending.push_back(sample);
            }
            return;
        }
        self.fine_since_coarse += 1;
        if self.fine_prev.is_some() && !self.fine_prev_matched {
            self.since_exact[side] += 1;
        }
        let mut matched = false;
        if s.count[self.coarse] > 0 && s.last[self.coarse] == Some(sample.key) {
            self.fine_at_last_coarse = true;
        }
        while let Some(c) = self.pending.front() {
            if c.key > sample.key {
                break;
            }
            let Some(c) = self.pending.pop_front() else {
                break;
            };
            if c.key == sample.key {
                matched = true;
                self.exact_pair();
                let pair = self.order(&c.values, &sample.values);
                emit(c.key, pair.0, pair.1);
            } else if let Some(prev) = &self.fine_prev {
                self.stats.interpolated += 1;
                self.since_exact[self.coarse] += 1;
                let w = (c.key - prev.key) / (sample.key - prev.key);
                let fine = interpolate(&prev.values, &sample.values, w);
                let pair = self.order(&c.values, &fine);
                emit(c.key, pair.0, pair.1);
            } else {
                self.stats.outside[self.coarse] += 1;
            }
        }
        self.fine_prev = Some(sample);
        self.fine_prev_matched = matched;
    }

    /// Counts an exact pair; unmatched samples since the previous one lie
    /// between two exact pairs.
    fn exact_pair(&mut self) {
        if self.stats.exact > 0 {
            for side in 0..2 {
                self.stats.unmatched[side] += self.since_exact[side];
            }
        }
        self.since_exact = [0, 0];
        self.stats.exact += 1;
    }

    /// (a, b) from (coarse row, fine row).
    fn order<'r>(
        &self,
        coarse: &'r [Option<f64>],
        fine: &'r [Option<f64>],
    ) -> (&'r [Option<f64>], &'r [Option<f64>]) {
        if self.coarse == 0 {
            (coarse, fine)
        } else {
            (fine, coarse)
        }
    }

    /// Ends the alignment: coarse samples still waiting lie beyond the fine
    /// run; fine samples since the last coarse one beyond the coarse run.
    pub fn finish(mut self) -> AlignStats {
        let fine = 1 - self.coarse;
        self.stats.outside[self.coarse] += self.pending.len() as u64;
        self.stats.outside[fine] += self.fine_since_coarse - u64::from(self.fine_at_last_coarse);
        self.stats
    }
}

/// `v0 + w (v1 − v0)` per column, for 0 < w < 1; `None` where either lacks it.
fn interpolate(v0: &[Option<f64>], v1: &[Option<f64>], w: f64) -> Vec<Option<f64>> {
    let n = v0.len().max(v1.len());
    (0..n)
        .map(
            |i| match (v0.get(i).copied().flatten(), v1.get(i).copied().flatten()) {
                (Some(a), Some(b)) => Some(if a == b { a } else { a + w * (b - a) }),
                _ => None,
            },
        )
        .collect()
}

/// The leading vehicle's position as a function of log time, read from its
/// own stream of one recording, for [`Alignment::Position`].
///
/// Queries must come in non-decreasing log time (as a merged message stream
/// gives them); the clock keeps only the two samples around the query. The
/// key is `sign · x`, with the sign of the vehicle's direction of travel, so
/// keys increase along every run; a vehicle that stands still or turns back
/// cannot order a run and is an error.
#[derive(Debug)]
pub struct PositionClock {
    path: std::path::PathBuf,
    stream: MessageStream,
    flattener: Flattener,
    table: FieldTable,
    /// Samples (log time \[ns\], signed position \[m\]) around the last query.
    window: VecDeque<(u64, f64)>,
    sign: f64,
    done: bool,
}

impl PositionClock {
    /// A clock reading the position column `position` of `stream` (the
    /// leading vehicle's channel only), decoded by `flattener`.
    ///
    /// # Errors
    /// [`ReplayError::Position`] if the vehicle never moves; read and decode
    /// errors of the stream.
    pub fn new(
        path: &std::path::Path,
        stream: MessageStream,
        flattener: Flattener,
        table: FieldTable,
    ) -> Result<Self, ReplayError> {
        let mut clock = Self {
            path: path.to_path_buf(),
            stream,
            flattener,
            table,
            window: VecDeque::new(),
            sign: 1.0,
            done: false,
        };
        // Read ahead to the first move to learn the direction of travel.
        loop {
            if !clock.read_one(false)? {
                return Err(clock.error("the leading vehicle never moves".to_owned()));
            }
            let (first, last) = (clock.window.front(), clock.window.back());
            if let (Some(&(_, x0)), Some(&(_, x1))) = (first, last) {
                if x1 != x0 {
                    clock.sign = (x1 - x0).signum();
                    for sample in &mut clock.window {
                        sample.1 *= clock.sign;
                    }
                    return Ok(clock);
                }
            }
        }
    }

    /// `sign · x` → x \[m\].
    pub fn sign(&self) -> f64 {
        self.sign
    }

    fn error(&self, reason: String) -> ReplayError {
        ReplayError::Position {
            path: self.path.clone(),
            reason,
        }
    }

    /// Appends the next position sample; `false` at the end of the stream.
    fn read_one(&mut self, signed: bool) -> Result<bool, ReplayError> {
        let Some(m) = self.stream.next_message()? else {
            self.done = true;
            return Ok(false);
        };
        let t = m.log_time;
        let row = self
            .flattener
            .flatten(m.data, &mut self.table)
            .map_err(|reason| {
                self.error(format!("a message at {t} ns does not decode: {reason}"))
            })?;
        let Some(x) = row.first().copied().flatten() else {
            return Err(self.error(format!("the message at {t} ns has no position")));
        };
        let x = if signed { self.sign * x } else { x };
        if signed {
            if let Some(&(_, prev)) = self.window.back() {
                if x < prev {
                    return Err(self.error(format!(
                        "the leading vehicle turns back at {t} ns: positions must be monotonic to align by them"
                    )));
                }
            }
        }
        self.window.push_back((t, x));
        Ok(true)
    }

    /// The key (signed position \[m\]) at log time `t` \[ns\], interpolated
    /// linearly; `None` outside the vehicle channel's time span.
    ///
    /// # Errors
    /// As [`PositionClock::new`], and for a vehicle that turns back.
    pub fn key_at(&mut self, t: u64) -> Result<Option<f64>, ReplayError> {
        while !self.done && self.window.back().is_none_or(|&(tb, _)| tb < t) {
            self.read_one(true)?;
        }
        while self.window.len() > 2 && self.window.get(1).is_some_and(|&(t1, _)| t1 <= t) {
            self.window.pop_front();
        }
        let mut it = self.window.iter();
        let Some(&(t0, x0)) = it.next() else {
            return Ok(None);
        };
        if t == t0 {
            return Ok(Some(x0));
        }
        match it.next() {
            Some(&(t1, x1)) if t0 < t && t <= t1 => {
                if t == t1 {
                    return Ok(Some(x1));
                }
                let w = (t - t0) as f64 / (t1 - t0) as f64;
                Ok(Some(x0 + w * (x1 - x0)))
            }
            _ => Ok(None),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(key: f64, v: f64) -> Sample {
        Sample {
            key,
            values: vec![Some(v)],
        }
    }

    /// Runs `a` and `b` (key, value) through an aligner, merged by key.
    fn align(
        coarse: usize,
        a: &[(f64, f64)],
        b: &[(f64, f64)],
    ) -> (Vec<(f64, f64, f64)>, AlignStats) {
        let mut merged: Vec<(f64, usize, f64)> = a
            .iter()
            .map(|&(k, v)| (k, 0, v))
            .chain(b.iter().map(|&(k, v)| (k, 1, v)))
            .collect();
        merged.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
        let mut aligner = Aligner::new(coarse);
        let mut pairs = Vec::new();
        for (k, side, v) in merged {
            aligner.push(side, sample(k, v), &mut |key, a, b| {
                pairs.push((key, a[0].unwrap(), b[0].unwrap()))
            });
        }
        (pairs, aligner.finish())
    }

    #[test]
    fn the_finer_run_is_interpolated_onto_the_coarser() {
        // a: every 2 from 0 to 8 (coarse); b = 10 k on every 1 from 1 to 9.
        let a: Vec<_> = (0..5).map(|i| (2.0 * i as f64, -1.0)).collect();
        let b: Vec<_> = (1..10)
            .map(|i| (i as f64 + 0.5, 10.0 * (i as f64 + 0.5)))
            .collect();
        let (pairs, stats) = align(0, &a, &b);
        // Coarse keys 2, 4, 6, 8 lie inside b's span [1.5, 9.5]; 0 does not.
        let keys: Vec<f64> = pairs.iter().map(|p| p.0).collect();
        assert_eq!(keys, vec![2.0, 4.0, 6.0, 8.0]);
        for (k, _, b) in &pairs {
            assert!((b - 10.0 * k).abs() < 1e-12, "b({k}) = {b}");
        }
        assert_eq!(stats.outside, [1, 2]);
        assert_eq!((stats.exact, stats.interpolated), (0, 4));
    }

    #[test]
    fn equal_grids_pair_exactly_either_way_round() {
        let a: Vec<_> = (0..4).map(|i| (i as f64, i as f64)).collect();
        let b: Vec<_> = (0..4).map(|i| (i as f64, 2.0 * i as f64)).collect();
        for coarse in [0, 1] {
            let (pairs, stats) = align(coarse, &a, &b);
            assert_eq!(pairs.len(), 4);
            assert!(pairs.iter().all(|&(k, x, y)| x == k && y == 2.0 * k));
            assert_eq!((stats.exact, stats.outside), (4, [0, 0]));
        }
    }

    #[test]
    fn a_message_missing_inside_a_shared_grid_is_unmatched_but_not_at_the_ends() {
        let a: Vec<_> = (0..10).map(|i| (i as f64, 0.0)).collect();
        let mut b = a.clone();
        b.remove(4);
        // b (fewer messages) is the grid; a's sample at 4 has no counterpart.
        let (pairs, stats) = align(1, &a, &b);
        assert_eq!((pairs.len(), stats.exact, stats.unmatched), (9, 9, [1, 0]));
        // One run a little longer: the extra end sample is a span matter.
        let (_, stats) = align(1, &a, &a[..9]);
        assert_eq!((stats.unmatched, stats.outside), ([0, 0], [1, 0]));
        let (_, stats) = align(0, &a[1..], &a);
        assert_eq!((stats.unmatched, stats.outside), ([0, 0], [0, 1]));
    }

    #[test]
    fn fine_samples_beyond_the_coarse_span_are_counted() {
        let a = [(1.0, 0.0), (3.0, 0.0)];
        let b: Vec<_> = (0..6).map(|i| (i as f64, 0.0)).collect();
        let (pairs, stats) = align(0, &a, &b);
        assert_eq!(pairs.len(), 2);
        // b at 0 before, b at 4 and 5 after a's span.
        assert_eq!(stats.outside, [0, 3]);
    }
}
