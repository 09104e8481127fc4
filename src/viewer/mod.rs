//! Streams for viewers besides the MCAP recording: the Rerun SDK (cargo
//! feature `rerun`), fed live by `vbi run --rerun …` and from recordings by
//! `vbi replay`.
//!
//! - [`target`]: where a stream goes (`save:PATH`, `spawn`, `connect[=URL]`);
//!   parsed in every build, so a build without the feature can say so.
//! - [`paths`]: the one rule from an MCAP topic and a flattened field path to
//!   a Rerun entity path, with its series name and unit.
//! - `rerun` (feature `rerun`): the recording stream, the column batcher, the
//!   3-D scene converter and the default blueprint.
//!
//! Not for: the MCAP channels themselves ([`crate::record`]), drawing the
//! scene ([`crate::scene`], whose Foxglove messages the Rerun side converts)
//! or the colours every view shares ([`crate::palette`]).

pub mod paths;
#[cfg(feature = "rerun")]
pub mod rerun;
pub mod target;

pub use target::{RerunTarget, TargetError};

/// Whether this build can stream to Rerun (the cargo feature `rerun`).
pub const RERUN_ENABLED: bool = cfg!(feature = "rerun");
