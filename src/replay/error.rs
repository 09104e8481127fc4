//! The one error type of the replay layer. Every variant names the file it
//! is about, so a message alone tells the user which input to fix.

use std::path::PathBuf;

use crate::mcap_read::ReadError;

/// Everything that can go wrong while reading or comparing recordings.
/// Bad input is always one of these, never a panic.
#[derive(Debug, thiserror::Error)]
pub enum ReplayError {
    /// The file could not be opened or read.
    #[error("cannot read {}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// A device, pipe or directory given as a recording.
    #[error("{} is not a regular file (a device, pipe or directory): give a recording file", path.display())]
    NotRegular {
        /// The path.
        path: PathBuf,
    },
    /// The file does not start with the MCAP magic bytes.
    #[error("{} is not an MCAP file (it does not start with the MCAP magic bytes)", path.display())]
    NotMcap {
        /// The file.
        path: PathBuf,
    },
    /// The file starts like an MCAP file but has no footer and end magic:
    /// the writer did not finish, or the file was cut.
    #[error(
        "{} is a truncated MCAP file ({size} bytes, no footer or end magic): the writer did not finish or the file was cut",
        path.display()
    )]
    Truncated {
        /// The file.
        path: PathBuf,
        /// Its size \[bytes\].
        size: u64,
    },
    /// A record of the file is damaged (bad length, CRC, index or encoding).
    #[error("{} is a corrupt MCAP file: {reason}", path.display())]
    Corrupt {
        /// The file.
        path: PathBuf,
        /// What is wrong, with the byte offset where known.
        reason: String,
    },
    /// A channel's protobuf schema record does not hold a usable
    /// `FileDescriptorSet` for its message type.
    #[error("{}: the schema {schema:?} of topic {topic} is unusable: {reason}", path.display())]
    Schema {
        /// The file.
        path: PathBuf,
        /// The channel's topic.
        topic: String,
        /// The schema (message type) name.
        schema: String,
        /// Why it cannot be used.
        reason: String,
    },
    /// A message does not decode with its channel's schema.
    #[error(
        "{}: a message on {topic} at log time {log_time_ns} ns does not decode as {schema}: {reason}",
        path.display()
    )]
    Decode {
        /// The file.
        path: PathBuf,
        /// The channel's topic.
        topic: String,
        /// The schema (message type) name.
        schema: String,
        /// The message's log time \[ns\].
        log_time_ns: u64,
        /// prost-reflect's error.
        reason: String,
    },
    /// An unchunked file whose messages are not in log-time order, so it
    /// cannot be streamed in order.
    #[error(
        "{}: the message on {topic} at {log_time_ns} ns is out of log-time order, and messages outside chunks cannot be sorted without reading the whole file",
        path.display()
    )]
    Order {
        /// The file.
        path: PathBuf,
        /// The channel's topic.
        topic: String,
        /// The first log time found out of order \[ns\].
        log_time_ns: u64,
    },
    /// Alignment by position is impossible for this file.
    #[error("{}: cannot align by position: {reason}", path.display())]
    Position {
        /// The file.
        path: PathBuf,
        /// Why (no leading-vehicle channel, it does not move, …).
        reason: String,
    },
    /// The tolerance file is unreadable or invalid.
    #[error("tolerance file {}: {reason}", path.display())]
    Tolerances {
        /// The TOML file.
        path: PathBuf,
        /// What is wrong, with the key where known.
        reason: String,
    },
    /// The SVG plot could not be drawn or written.
    #[error("cannot write plot {}: {reason}", path.display())]
    Plot {
        /// The output file.
        path: PathBuf,
        /// plotters' or the operating system's error.
        reason: String,
    },
    /// The replay inputs are unusable (names, count).
    #[error("replay: {reason}")]
    Inputs {
        /// What is wrong with the inputs and how to fix it.
        reason: String,
    },
    /// The replay's output could not be written.
    #[error("cannot write {}: {reason}", path.display())]
    Output {
        /// The output path.
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// The golden-recording manifest is unreadable or invalid.
    /// A `--topic` or `--field` glob that selects nothing.
    #[error("{reason}")]
    Selection {
        /// The glob, what it was matched against, and the nearest name.
        reason: String,
    },
    #[error("golden manifest {}: {reason}", path.display())]
    Manifest {
        /// The manifest file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
}

impl From<ReadError> for ReplayError {
    fn from(e: ReadError) -> Self {
        match e {
            ReadError::Open { path, source } | ReadError::Io { path, source } => {
                ReplayError::Io { path, source }
            }
            ReadError::NotRegular { path } => ReplayError::NotRegular { path },
            ReadError::NotMcap { path } => ReplayError::NotMcap { path },
            ReadError::Truncated { path, size } => ReplayError::Truncated { path, size },
            ReadError::Corrupt { path, reason } => ReplayError::Corrupt { path, reason },
            ReadError::Order {
                path,
                topic,
                log_time_ns,
            } => ReplayError::Order {
                path,
                topic,
                log_time_ns,
            },
        }
    }
}
