//! [`inspect`]: what a recording holds — topics, counts, time span, metadata,
//! attachments and the run's [`RunSummary`] — without decoding every message.
//!
//! The summary section (statistics and indexes) is used when the file has one;
//! otherwise, or when it is damaged, the whole file is scanned linearly. A
//! file that is missing, not MCAP, truncated or corrupt gives
//! [`RecordError::Read`] with the reason; nothing here panics on bad input.
//!
//! The reading itself lives in `scan.rs`, the report in `table.rs`
//! ([`RecordingInfo::to_table`]).
//!
//! Not for: decoding or comparing message streams (replay).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use mcap::MAGIC;
use serde::Serialize;

use super::proto::RunSummary;
use super::scan::{from_summary, linear_scan, RunSummaryData, Source};
pub use super::scan::{AttachmentInfo, TopicInfo};
use super::topics::{Topic, NS_PER_S};
use super::RecordError;
use std::io::{Read as _, Seek as _};

/// Where [`inspect`] took its figures from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum IndexSource {
    /// The MCAP summary section (statistics, channel and chunk indexes).
    Summary,
    /// A linear scan of every record (file without a usable summary).
    LinearScan,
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
    let file =
        std::fs::File::open(path).map_err(|e| read_error(format!("cannot open the file: {e}")))?;
    let meta = file
        .metadata()
        .map_err(|e| read_error(format!("cannot read the file: {e}")))?;
    if !meta.is_file() {
        // A device or a pipe may never end (`/dev/zero`): refused unread.
        return Err(read_error(
            "not a regular file (a device, pipe or directory): give a recording file".to_owned(),
        ));
    }
    let len = meta.len();
    let mut src = Source::new(file, len);
    let mut ends = [[0u8; 8]; 2];
    let read_ends = |src: &mut Source, ends: &mut [[u8; 8]; 2]| -> std::io::Result<()> {
        src.file_mut().read_exact(&mut ends[0])?;
        src.file_mut().seek(std::io::SeekFrom::End(-8))?;
        src.file_mut().read_exact(&mut ends[1])
    };
    let ends_read = len >= 8 && read_ends(&mut src, &mut ends).is_ok();
    if !ends_read || ends[0] != *MAGIC {
        return Err(read_error(
            "not an MCAP file (it does not start with the MCAP magic bytes)".to_owned(),
        ));
    }
    if ends[1] != *MAGIC || len < 2 * MAGIC.len() as u64 {
        return Err(read_error(format!(
            "truncated MCAP file ({len} bytes, no end magic): the writer did not finish; \
             `vbi recover {}` rebuilds a valid recording from its complete chunks",
            path.display()
        )));
    }
    let summary = match src.summary() {
        Ok(Some(summary)) if summary.stats.is_some() => Some(summary),
        // No summary, or a damaged one: the linear scan checks every record.
        Ok(_) | Err(_) => None,
    };
    let contents = match &summary {
        Some(summary) => from_summary(&mut src, summary).map_err(|e| e.to_string()),
        None => linear_scan(&mut src),
    }
    .map_err(|e| read_error(format!("corrupt MCAP file: {e}")))?;
    let run_summary = match contents.run_summary {
        RunSummaryData::Absent => None,
        RunSummaryData::WrongSchema(schema) => {
            return Err(read_error(format!(
                "channel {} carries {schema:?}, not {}",
                Topic::RunSummary.name(),
                Topic::RunSummary.schema_name()
            )))
        }
        RunSummaryData::Message(data) => {
            Some(prost::Message::decode(data.as_slice()).map_err(|e| {
                read_error(format!(
                    "the message on {} does not decode as {}: {e}",
                    Topic::RunSummary.name(),
                    Topic::RunSummary.schema_name()
                ))
            })?)
        }
    };
    let (library, profile) = contents
        .header
        .map(|h| (h.library, h.profile))
        .unwrap_or_default();
    Ok(RecordingInfo {
        path: path.to_path_buf(),
        library,
        profile,
        index: if summary.is_some() {
            IndexSource::Summary
        } else {
            IndexSource::LinearScan
        },
        message_count: contents.topics.iter().map(|t| t.message_count).sum(),
        time_span: contents.time_ns.map(|(s, e)| TimeSpan::from_ns(s, e)),
        topics: contents.topics,
        metadata: contents.metadata,
        attachments: contents.attachments,
        run_summary,
    })
}
