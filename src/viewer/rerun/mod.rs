//! The Rerun side (cargo feature `rerun`): opening a recording stream at a
//! [`RerunTarget`], batching time series into columns, converting the
//! Foxglove 3-D scene into Rerun archetypes, and the default blueprint.
//!
//! Timelines: `sim_time` (a duration, the simulated time) and `step` (the
//! solver's step index). The SDK's wall-clock `log_time` timeline is turned
//! off and the recording id is derived from the run, so one run gives one
//! stream, whenever it is made.
//!
//! - [`columns`]: [`SeriesColumns`], scalar series sent with `send_columns`.
//! - [`scene`]: `foxglove.SceneUpdate` → meshes, line strips, boxes,
//!   cylinders, arrows and labels.
//! - [`blueprint`]: the 3-D view beside midspan, contact-force and
//!   body-acceleration plots, the summary and the modal coordinates.
//! - [`style`]: series names, colours and widths from the shared palette.
//! - [`live`]: [`RerunSink`], the [`crate::record::Sink`] of `vbi run --rerun`.
//! - [`replay`]: recordings (and their differences) into one stream.

pub mod blueprint;
pub mod columns;
pub mod live;
pub mod replay;
pub mod scene;
pub mod style;

pub use columns::SeriesColumns;
pub use live::RerunSink;

use super::RerunTarget;
use ::rerun::{RecordingStream, RecordingStreamBuilder};
use thiserror::Error;

/// Application id of every vbi stream (the viewer groups recordings by it).
pub const APPLICATION_ID: &str = "vbi";
/// Name of the simulated-time timeline (a duration).
pub const SIM_TIME: &str = "sim_time";
/// Name of the step-index timeline (a sequence).
pub const STEP: &str = "step";

/// A Rerun stream that could not be opened or written.
#[derive(Debug, Error)]
pub enum RerunError {
    /// The target refused the stream (unwritable file, no viewer, bad URL).
    #[error("cannot open the Rerun stream {target}: {reason}")]
    Open {
        /// Where it was to go.
        target: String,
        /// The SDK's reason.
        reason: String,
    },
    /// Data could not be serialised or sent.
    #[error("Rerun stream {target}: {reason}")]
    Write {
        /// Where it goes.
        target: String,
        /// The SDK's reason.
        reason: String,
    },
}

/// Opens a stream to `target` named `recording_id` (deterministic: the same
/// run gives the same id), with `blueprint` as its active layout, and the
/// wall-clock timeline off.
///
/// # Errors
/// [`RerunError::Open`] with the SDK's reason.
pub fn open(
    target: &RerunTarget,
    recording_id: &str,
    recording_name: &str,
    blueprint: ::rerun::blueprint::Blueprint,
) -> Result<RecordingStream, RerunError> {
    let builder = RecordingStreamBuilder::new(APPLICATION_ID)
        .recording_id(recording_id.to_owned())
        .recording_name(recording_name)
        .with_blueprint(blueprint);
    let opened = match target {
        RerunTarget::Save(path) => {
            if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
                if !dir.is_dir() {
                    return Err(RerunError::Open {
                        target: target.to_string(),
                        reason: format!("directory {} does not exist", dir.display()),
                    });
                }
            }
            builder.save(path)
        }
        RerunTarget::Spawn => builder.spawn(),
        RerunTarget::Connect(url) => builder.connect_grpc_opts(url.clone()),
    };
    let rec = opened.map_err(|e| RerunError::Open {
        target: target.to_string(),
        reason: e.to_string(),
    })?;
    rec.set_log_time_enabled(false);
    rec.set_log_tick_enabled(false);
    rec.send_recording_name(recording_name)
        .map_err(|e| write_error(&target.to_string(), e))?;
    Ok(rec)
}

/// A deterministic recording id for a run: FNV-1a of its text identity
/// (resolved config and method), as 32 hex digits of a UUID-shaped string.
pub fn recording_id(identity: &str) -> String {
    let mut h: u128 = 0x6c62_272e_07bb_0142_62b8_2175_6295_c58d;
    for b in identity.bytes() {
        h ^= u128::from(b);
        h = h.wrapping_mul(0x0000_0000_0100_0000_0000_0000_0000_013b);
    }
    let s = format!("{h:032x}");
    format!(
        "{}-{}-{}-{}-{}",
        &s[0..8],
        &s[8..12],
        &s[12..16],
        &s[16..20],
        &s[20..32]
    )
}

/// Logs `entries` (name, value) as the recording's properties under
/// `group` (e.g. `vbi`, `runs/a`), shown in the viewer's recording panel.
///
/// # Errors
/// [`RerunError::Write`].
pub fn send_properties(
    rec: &RecordingStream,
    target: &str,
    group: &str,
    entries: &[(&'static str, String)],
) -> Result<(), RerunError> {
    let mut values = ::rerun::AnyValues::default();
    for (key, value) in entries {
        values = values.with_component::<::rerun::components::Text>(*key, [value.as_str()]);
    }
    rec.send_property(group, &values)
        .map_err(|e| write_error(target, e))
}

/// The run summary as the layout's text view shows it.
pub fn summary_text(summary: &crate::record::proto::RunSummary) -> String {
    let mut text = format!(
        "impact factor {:.4}\n\
         max |w| dynamic {:.4} mm, static {:.4} mm (midspan)\n\
         {} steps of dt = {:.4e} s, method {}",
        summary.impact_factor,
        summary.max_dynamic_displacement * 1e3,
        summary.max_static_displacement * 1e3,
        summary.steps,
        summary.dt,
        summary.method,
    );
    if !summary.failure_reason.is_empty() {
        text.push_str(&format!("\n{}", summary.failure_reason));
    }
    text
}

/// Maps an SDK error to [`RerunError::Write`] for `target`.
pub(crate) fn write_error(target: &str, e: impl std::fmt::Display) -> RerunError {
    RerunError::Write {
        target: target.to_owned(),
        reason: e.to_string(),
    }
}
