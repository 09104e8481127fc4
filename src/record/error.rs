//! The one error type of the recording layer.

use std::path::PathBuf;

/// Everything that can go wrong while writing or reading a recording.
/// Losing data is always an error, never a warning.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// The recording (its `.partial` file) could not be created.
    #[error("cannot create recording {}: {source}", path.display())]
    Create {
        /// The file that could not be created.
        path: PathBuf,
        /// Why the operating system refused.
        source: std::io::Error,
    },
    /// The output path cannot be used, or its finished file cannot be put
    /// in place (see [`super::output`]).
    #[error(transparent)]
    Output(#[from] super::output::OutputError),
    /// Writing to the MCAP stream failed (disk full, I/O error, …).
    #[error("cannot write recording {}: {source}", path.display())]
    Write {
        /// The file being written (its `.partial` name).
        path: PathBuf,
        /// The MCAP writer's error.
        source: mcap::McapError,
    },
    /// Flushing, syncing or renaming the finished `.partial` file failed.
    #[error("cannot finish recording {}: {source}", path.display())]
    Finish {
        /// The final path of the recording.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// A channel was registered with a schema that is not in the vbi descriptor set.
    #[error("unknown schema {schema:?} for topic {topic:?} (not a message of schemas/vbi)")]
    UnknownSchema {
        /// The topic being registered.
        topic: String,
        /// The schema (message type) name asked for.
        schema: String,
    },
    /// The same topic was registered twice on one sink.
    #[error("topic {topic:?} is already registered")]
    DuplicateTopic {
        /// The topic.
        topic: String,
    },
    /// A [`super::ChannelId`] that this sink did not hand out.
    #[error("channel {channel} was not registered on this sink")]
    UnknownChannel {
        /// The raw channel index.
        channel: usize,
    },
    /// A message of one type was written to a channel of another.
    #[error("topic {topic:?} carries {expected}, not {got}")]
    SchemaMismatch {
        /// The channel's topic.
        topic: String,
        /// The channel's schema name.
        expected: String,
        /// The full name of the message type written.
        got: String,
    },
    /// A message could not be protobuf-encoded (cannot happen for a growable
    /// buffer; kept so that no encode path panics).
    #[error("cannot encode a message for topic {topic:?}: {source}")]
    Encode {
        /// The channel's topic.
        topic: String,
        /// prost's error.
        source: prost::EncodeError,
    },
    /// The descriptor set embedded by `build.rs` does not decode (a build bug).
    #[error("the embedded vbi FileDescriptorSet does not decode: {source}")]
    Descriptor {
        /// prost's error.
        source: prost::DecodeError,
    },
    /// A file could not be read as a vbi MCAP recording (missing, not MCAP,
    /// truncated, corrupt, or an undecodable vbi message).
    #[error("cannot read recording {}: {reason}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
}
