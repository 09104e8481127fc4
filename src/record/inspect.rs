//! [`inspect`]: what a recording holds — topics, counts, time span, metadata,
//! attachments and the run's [`RunSummary`] — without decoding every message.
//!
//! Read through [`crate::mcap_read::Recording`]: the summary section
//! (statistics and indexes) when the file has a sound one, otherwise a
//! linear scan of the whole file. A file that is missing, not MCAP,
//! truncated or corrupt gives [`RecordError::Read`] with the reason; nothing
//! here panics on bad input. The report lives in `table.rs`
//! ([`RecordingInfo::to_table`]).
//!
//! Not for: decoding or comparing message streams (replay).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Serialize;

pub use crate::mcap_read::{AttachmentInfo, IndexSource};
use crate::mcap_read::{ReadError, Recording};

use super::proto::RunSummary;
use super::topics::{Topic, NS_PER_S};
use super::RecordError;

/// One channel of a recording.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct TopicInfo {
    /// Topic string, e.g. `/bridge/midspan`.
    pub topic: String,
    /// Schema name (protobuf full name), empty for a schemaless channel.
    pub schema_name: String,
    /// Schema encoding, `protobuf` for vbi channels.
    pub schema_encoding: String,
    /// Message encoding, `protobuf` for vbi channels.
    pub message_encoding: String,
    /// Number of messages on the channel.
    pub message_count: u64,
}

/// Simulated time covered by the messages.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TimeSpan {
    /// Earliest message log time \[s\].
    pub start_s: f64,
    /// Latest message log time \[s\].
    pub end_s: f64,
    /// `end_s − start_s` \[s\].
    pub duration_s: f64,
}

impl TimeSpan {
    fn from_ns(start_ns: u64, end_ns: u64) -> Self {
        // u64 ns → f64 s is exact below 2^53 ns ≈ 104 days of simulated time.
        let (start_s, end_s) = (start_ns as f64 / NS_PER_S, end_ns as f64 / NS_PER_S);
        TimeSpan {
            start_s,
            end_s,
            duration_s: end_s - start_s,
        }
    }
}

/// What a recording holds (see [`inspect`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RecordingInfo {
    /// The file inspected.
    pub path: PathBuf,
    /// The MCAP header's `library` (which writer made the file).
    pub library: String,
    /// The MCAP header's `profile` (empty for vbi).
    pub profile: String,
    /// Where the figures came from.
    pub index: IndexSource,
    /// Messages on all channels.
    pub message_count: u64,
    /// Simulated time covered; `None` when there are no messages.
    pub time_span: Option<TimeSpan>,
    /// Channels, sorted by topic.
    pub topics: Vec<TopicInfo>,
    /// Metadata records: name → key → value. Of several records with one name,
    /// the last in the file wins.
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    /// Attachments, in file order.
    pub attachments: Vec<AttachmentInfo>,
    /// The last message on `/run/summary` (latest log time), decoded, if any.
    pub run_summary: Option<RunSummary>,
}

/// Reads what the recording at `path` holds.
///
/// # Errors
/// [`RecordError::Read`] if the file cannot be read, is not MCAP, is
/// truncated or corrupt, or its `/run/summary` message is not a decodable
/// `vbi.RunSummary`.
pub fn inspect(path: &Path) -> Result<RecordingInfo, RecordError> {
    let read_error = |reason: String| RecordError::Read {
        path: path.to_path_buf(),
        reason,
    };
    let recording = Recording::open(path).map_err(|e| read_error(reason(path, e)))?;
    let mut topics: Vec<(u16, TopicInfo)> = recording
        .channels()
        .values()
        .map(|c| {
            let (schema_name, schema_encoding) = recording
                .schema(c.schema_id)
                .map(|s| (s.name.clone(), s.encoding.clone()))
                .unwrap_or_default();
            let info = TopicInfo {
                topic: c.topic.clone(),
                schema_name,
                schema_encoding,
                message_encoding: c.message_encoding.clone(),
                message_count: c.message_count,
            };
            (c.id, info)
        })
        .collect();
    topics.sort_by(|a, b| (&a.1.topic, a.0).cmp(&(&b.1.topic, b.0)));
    let run_summary = run_summary(&recording, &topics)
        .map_err(|e| read_error(e.unwrap_or_else(|e| reason(path, e))))?;
    let header = recording.header();
    Ok(RecordingInfo {
        path: path.to_path_buf(),
        library: header.library.clone(),
        profile: header.profile.clone(),
        index: recording.index(),
        message_count: topics.iter().map(|(_, t)| t.message_count).sum(),
        time_span: recording
            .time_span_ns()
            .map(|(s, e)| TimeSpan::from_ns(s, e)),
        topics: topics.into_iter().map(|(_, t)| t).collect(),
        metadata: recording.metadata().clone(),
        attachments: recording.attachments().to_vec(),
        run_summary,
    })
}

/// The latest message on `/run/summary`, decoded; `None` without one. The
/// error is a reason (`Ok`) or a reading failure (`Err`).
fn run_summary(
    recording: &Recording,
    topics: &[(u16, TopicInfo)],
) -> Result<Option<RunSummary>, Result<String, ReadError>> {
    let topic = Topic::RunSummary;
    let Some((id, info)) = topics.iter().find(|(_, t)| t.topic == topic.name()) else {
        return Ok(None);
    };
    if info.schema_name != topic.schema_name() {
        return Err(Ok(format!(
            "channel {} carries {:?}, not {}",
            topic.name(),
            info.schema_name,
            topic.schema_name()
        )));
    }
    let Some(data) = recording.last_message(*id).map_err(Err)? else {
        return Ok(None);
    };
    prost::Message::decode(data.as_slice())
        .map(Some)
        .map_err(|e| {
            Ok(format!(
                "the message on {} does not decode as {}: {e}",
                topic.name(),
                topic.schema_name()
            ))
        })
}

/// What `vbi info` says about a file it cannot read.
fn reason(path: &Path, e: ReadError) -> String {
    match e {
        ReadError::Open { source, .. } => format!("cannot open the file: {source}"),
        ReadError::Io { source, .. } => format!("cannot read the file: {source}"),
        ReadError::NotRegular { .. } => {
            "not a regular file (a device, pipe or directory): give a recording file".to_owned()
        }
        ReadError::NotMcap { .. } => {
            "not an MCAP file (it does not start with the MCAP magic bytes)".to_owned()
        }
        ReadError::Truncated { size, .. } => format!(
            "truncated MCAP file ({size} bytes, no end magic): the writer did not finish; \
             `vbi recover {}` rebuilds a valid recording from its complete chunks",
            path.display()
        ),
        ReadError::Corrupt { reason, .. } => format!("corrupt MCAP file: {reason}"),
        ReadError::Order { .. } => format!("corrupt MCAP file: {e}"),
    }
}
