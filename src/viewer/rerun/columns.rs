//! Scalar time series batched into columns: one row per recorded step is
//! appended to preallocated vectors (no allocation per step), and every
//! `batch` rows each series goes out as one `send_columns` chunk on the
//! `sim_time` and `step` timelines — the SDK's per-call cost is paid once per
//! batch, not per sample.

use super::{write_error, RerunError, SIM_TIME, STEP};
use ::rerun::{RecordingStream, Scalars, SeriesLines, TimeColumn};

/// Rows per `send_columns` chunk: large enough to amortise the call, small
/// enough that a live viewer updates several times a second.
pub const DEFAULT_BATCH: usize = 4096;

/// Series that share one time column (the fields of one or more topics
/// sampled at the same steps).
pub struct SeriesColumns {
    target: String,
    times: Vec<f64>,
    steps: Vec<i64>,
    paths: Vec<String>,
    values: Vec<Vec<f64>>,
    cursor: usize,
    batch: usize,
}

impl SeriesColumns {
    /// Series at `paths` (entity paths), each styled by its `SeriesLines`
    /// (name, colour, width; see [`super::style`]), logged once as static.
    ///
    /// # Errors
    /// [`RerunError::Write`] if the styling cannot be logged.
    pub fn new(
        rec: &RecordingStream,
        target: &str,
        series: Vec<(String, SeriesLines)>,
        batch: usize,
    ) -> Result<Self, RerunError> {
        let batch = batch.max(1);
        for (path, lines) in &series {
            rec.log_static(path.as_str(), lines)
                .map_err(|e| write_error(target, e))?;
        }
        let n = series.len();
        Ok(Self {
            target: target.to_owned(),
            times: Vec::with_capacity(batch),
            steps: Vec::with_capacity(batch),
            paths: series.into_iter().map(|(p, _)| p).collect(),
            values: (0..n).map(|_| Vec::with_capacity(batch)).collect(),
            cursor: 0,
            batch,
        })
    }

    /// Number of series.
    pub fn len(&self) -> usize {
        self.paths.len()
    }

    /// Whether there are no series.
    pub fn is_empty(&self) -> bool {
        self.paths.is_empty()
    }

    /// Starts a row at simulated time `t` [s], step `step`; the next
    /// [`push`](Self::push) calls fill the series in construction order.
    pub fn row(&mut self, t: f64, step: i64) {
        debug_assert!(self.times.is_empty() || self.cursor == self.paths.len());
        self.times.push(t);
        self.steps.push(step);
        self.cursor = 0;
    }

    /// Appends the next series' value to the current row.
    pub fn push(&mut self, v: f64) {
        if let Some(col) = self.values.get_mut(self.cursor) {
            col.push(v);
        }
        self.cursor += 1;
    }

    /// Sends the batch when it is full.
    ///
    /// # Errors
    /// [`RerunError::Write`].
    pub fn flush_if_full(&mut self, rec: &RecordingStream) -> Result<(), RerunError> {
        if self.times.len() >= self.batch {
            self.flush(rec)
        } else {
            Ok(())
        }
    }

    /// Sends every buffered row, one chunk per series, and empties the
    /// buffers (keeping their capacity).
    ///
    /// # Errors
    /// [`RerunError::Write`].
    pub fn flush(&mut self, rec: &RecordingStream) -> Result<(), RerunError> {
        if self.times.is_empty() {
            return Ok(());
        }
        let rows = self.times.len();
        let sim_time = TimeColumn::new_duration_secs(SIM_TIME, self.times.iter().copied());
        let step = TimeColumn::new_sequence(STEP, self.steps.iter().copied());
        for (path, values) in self.paths.iter().zip(&mut self.values) {
            // A row cut short (an error mid-row) is padded rather than misaligned.
            values.resize(rows, f64::NAN);
            let columns = Scalars::new(values.iter().copied())
                .columns_of_unit_batches()
                .map_err(|e| write_error(&self.target, e))?;
            rec.send_columns(path.as_str(), [sim_time.clone(), step.clone()], columns)
                .map_err(|e| write_error(&self.target, e))?;
            values.clear();
        }
        self.times.clear();
        self.steps.clear();
        Ok(())
    }
}
