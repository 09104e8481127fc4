//! Recording: typed protobuf channels written into MCAP, and their inspection.
//!
//! - [`proto`]: the message types generated from `schemas/vbi/*.proto` and
//!   the descriptor set embedded in every recording.
//! - [`topics`]: the channel registry, topic ↔ schema, declared once.
//! - [`quantities`]: the one table of per-step quantities (channel, field,
//!   unit, how read from a snapshot), used by every sink.
//! - [`sink`]: the [`Sink`] trait a run's loop feeds, and the fan-out [`Sinks`].
//! - [`recorder`]: [`McapRecorder`], the MCAP sink of a run.
//! - [`mcap_sink`]: [`McapSink`], the writer (`.partial` then rename).
//! - [`output`]: safe output paths (lock, temporary name, special files,
//!   outputs that are inputs refused), for every file vbi writes.
//! - [`recover`](mod@recover): [`recover()`], a valid MCAP rebuilt from the
//!   complete chunks of a file whose writer was killed.
//! - [`inspect`](mod@inspect): [`inspect()`] → [`RecordingInfo`], what a recording holds.
//!
//! Timestamps are simulated time in ns from t = 0; nothing reads a clock, so
//! the same input gives a byte-identical recording.
//!
//! Not for: deciding when to record (the run's loop) or comparing
//! recordings (replay).

mod error;
pub mod inspect;
pub mod mcap_sink;
pub mod output;
pub mod proto;
pub mod quantities;
pub mod recorder;
pub mod recover;
pub mod sink;
mod table;
pub mod topics;

pub use error::RecordError;
pub use inspect::{inspect, RecordingInfo};
pub use mcap_sink::{ChannelId, McapSink};
pub use recorder::{McapRecorder, SceneInfo};
pub use recover::{recover, Recovery};
pub use sink::{SceneFrame, Sink, SinkError, Sinks, StepRecord};
pub use topics::{Topic, VIEWER_TOPICS};
