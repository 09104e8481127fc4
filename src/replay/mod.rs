//! Replay: reading any MCAP recording back and comparing two of them field
//! by field — the library behind `vbi diff` and the golden regression tests.
//!
//! [`diff`] opens both files, pairs their channels by topic, decodes every
//! protobuf channel from the `FileDescriptorSet` embedded in its schema
//! record (so recordings of older schema versions and other tools' files
//! compare too; other encodings are listed as skipped), flattens each
//! message's numeric fields by path (`q[3]`, `wheels\[1\].force`), aligns the
//! two runs by log time or by the leading vehicle's position, interpolating
//! the finer run onto the coarser, and accumulates per field max |a − b| and
//! where, RMS, relative L2 and both peaks. One-message topics
//! (`/run/summary`) are compared directly. The [`DiffReport`] lists topics,
//! fields and messages present in one file only, metadata (configuration)
//! differences, and decides, with the [`Tolerances`], whether the
//! recordings differ.
//!
//! Data flow, all streaming (memory ∝ fields × aligned window, not file size):
//!
//! ```text
//! mcap_read (chunks, time order)  ─┐  merge by key   flatten      align        metrics
//! mcap_read (chunks, time order)  ─┴───────────────▶ (prost-     ─▶ (interp. ─▶ (sums,     ─▶ report
//!                                                      reflect)      finer run)   extremes)
//! ```
//!
//! - [`flatten`]: descriptor lookup, [`Flattener`], [`FieldTable`].
//! - [`align`]: [`Alignment`], [`Aligner`], [`PositionClock`].
//! - [`metrics`]: [`FieldAccumulator`] → [`FieldFigures`].
//! - [`tolerance`]: [`Tolerances`] (TOML), [`Glob`].
//! - [`metadata`]: metadata and configuration differences.
//! - [`report`]: [`DiffReport`], table and JSON; [`plot`](mod@plot): SVG.
//! - [`golden`]: the manifest of the golden regression recordings.
//! - [`relog`]: `vbi replay` — recordings re-published under `/runs/<name>`, with `/diff/…`.
//!
//! Not for: reading MCAP records ([`crate::mcap_read`]), writing
//! recordings ([`crate::record`]) or running scenarios.

pub mod align;
mod engine;
mod error;
pub mod flatten;
pub mod golden;
pub mod metadata;
pub mod metrics;
pub mod plot;
pub mod relog;
pub mod report;
pub mod tolerance;

pub use align::{AlignStats, Aligner, Alignment, PositionClock, Sample};
pub use engine::{diff, diff_with_series, DiffOptions, Series};
pub use error::ReplayError;
pub use flatten::{FieldTable, Flattener};
pub use metrics::{FieldAccumulator, FieldFigures, Peak};
pub use plot::plot;
pub use report::{DiffReport, FieldDiff, TopicDiff};
pub use tolerance::{Glob, Tolerance, Tolerances};
