//! [`McapSink`]: writes typed protobuf channels into an MCAP file.
//!
//! The file is written as `<path>.partial` next to `path` and renamed to
//! `path` only by [`McapSink::finish`], so a reader never sees a half-written
//! recording under its final name; a sink dropped without `finish` (an error
//! or a panic in the run) deletes its partial file.
//!
//! Determinism: the same calls give byte-identical files. Every timestamp is
//! simulated time, attachments carry log/create time 0, and zstd always runs
//! with exactly one worker thread: streaming multi-threaded zstd output is
//! reproducible and independent of the worker count (but differs from the
//! single-threaded mode, zstd issue #2238), so a thread count taken from the
//! machine is never used. The worker moves compression off the solver's core.
//!
//! Not for: choosing what to record or when (the solver's sink caller does).

use std::borrow::Cow;
use std::collections::BTreeMap;
use std::ffi::OsString;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use mcap::records::{MessageHeader, Metadata};
use mcap::{Attachment, Compression, WriteOptions, Writer};

use super::proto::DescriptorIndex;
use super::topics::{Topic, MESSAGE_ENCODING, SCHEMA_ENCODING};
use super::RecordError;

/// A channel registered on one [`McapSink`] (returned by
/// [`McapSink::add_channel`]); pass it to [`McapSink::write`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ChannelId(usize);

impl ChannelId {
    /// Registration index on its sink (0 for the first channel added).
    pub fn index(self) -> usize {
        self.0
    }
}

/// Per-channel bookkeeping, set once at registration.
#[derive(Debug)]
struct ChannelSlot {
    /// The MCAP channel id.
    mcap_id: u16,
    /// MCAP `sequence` of the next message on this channel (0, 1, 2, …).
    sequence: u32,
    /// Topic string (for error messages only).
    topic: String,
    /// Full protobuf name of the channel's message type.
    schema: String,
}

/// Removes the `.partial` file on drop unless disarmed (after the rename).
#[derive(Debug)]
struct PartialFile {
    path: PathBuf,
    armed: bool,
}

impl Drop for PartialFile {
    fn drop(&mut self) {
        if self.armed {
            // Nothing useful can be done about a failure while unwinding; the
            // name ends in `.partial`, so a leftover is never taken for a recording.
            let _ = std::fs::remove_file(&self.path);
        }
    }
}

/// An MCAP recording being written: zstd-compressed chunks, message encoding
/// `"protobuf"`, one schema record per message type holding a binary
/// `FileDescriptorSet` (the schema file that defines the type, with its
/// imports and comments; see [`DescriptorIndex::schema_for`]). Register channels once, then [`write`](Self::write)
/// messages stamped with simulated time, then [`finish`](Self::finish).
pub struct McapSink {
    // Field order matters: the writer (and its file handle) drops before the
    // guard deletes the partial file.
    writer: Writer<BufWriter<File>>,
    partial: PartialFile,
    path: PathBuf,
    channels: Vec<ChannelSlot>,
    /// The vbi message types and their schema-record descriptor sets.
    descriptors: DescriptorIndex,
    /// Encode buffer reused by every [`write`](Self::write).
    buffer: Vec<u8>,
}

impl std::fmt::Debug for McapSink {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("McapSink")
            .field("path", &self.path)
            .field("channels", &self.channels)
            .finish_non_exhaustive()
    }
}

/// `<path>.partial`, in the same directory as `path`.
pub fn partial_path(path: &Path) -> PathBuf {
    let mut name = OsString::from(path.as_os_str());
    name.push(".partial");
    PathBuf::from(name)
}

impl McapSink {
    /// Starts a recording that [`finish`](Self::finish) will leave at `path`
    /// (written meanwhile as `<path>.partial`, replaced if it exists).
    ///
    /// # Errors
    /// [`RecordError::Create`] if `path` is a directory or the partial file
    /// cannot be created (missing directory, no permission, …);
    /// [`RecordError::Write`] if the MCAP header cannot be written.
    pub fn create(path: &Path) -> Result<Self, RecordError> {
        if path.is_dir() {
            return Err(RecordError::Create {
                path: path.to_path_buf(),
                source: std::io::Error::new(
                    std::io::ErrorKind::IsADirectory,
                    "the path is a directory",
                ),
            });
        }
        let partial_path = partial_path(path);
        let file = File::create(&partial_path).map_err(|source| RecordError::Create {
            path: path.to_path_buf(),
            source,
        })?;
        // From here on, the guard deletes the partial file on every error path.
        let partial = PartialFile {
            path: partial_path,
            armed: true,
        };
        let descriptors =
            DescriptorIndex::vbi().map_err(|source| RecordError::Descriptor { source })?;
        let options = WriteOptions::new()
            .compression(Some(Compression::Zstd))
            // Level 1: solver time series are dense doubles that compress
            // little better at higher levels, while level 3's compressor was
            // a fifth of a recorded step's time.
            .compression_level(1)
            .compression_threads(1)
            .library(format!(
                "vbi/{} mcap-rust/{}",
                env!("CARGO_PKG_VERSION"),
                mcap::VERSION
            ));
        let writer = options
            .create(BufWriter::new(file))
            .map_err(|source| RecordError::Write {
                path: partial.path.clone(),
                source,
            })?;
        Ok(Self {
            writer,
            partial,
            path: path.to_path_buf(),
            channels: Vec::new(),
            descriptors,
            buffer: Vec::new(),
        })
    }

    /// Final path of the recording (where [`finish`](Self::finish) puts it).
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Registers `topic` carrying protobuf messages of type `schema_name`
    /// (full name, e.g. `vbi.ModalState`). The schema record is written once
    /// per message type, however many channels share it. Registration
    /// allocates; do it before the run.
    ///
    /// # Errors
    /// [`RecordError::DuplicateTopic`], [`RecordError::UnknownSchema`] (not a
    /// message of `schemas/vbi`), or [`RecordError::Write`].
    pub fn add_channel(
        &mut self,
        topic: &str,
        schema_name: &str,
    ) -> Result<ChannelId, RecordError> {
        let Some(schema_data) = self.descriptors.schema_for(schema_name) else {
            return Err(RecordError::UnknownSchema {
                topic: topic.to_owned(),
                schema: schema_name.to_owned(),
            });
        };
        self.add_raw_channel(
            topic,
            schema_name,
            SCHEMA_ENCODING,
            &schema_data,
            MESSAGE_ENCODING,
        )
    }

    /// Registers `topic` with a schema given in full (name, encoding, data)
    /// and a message encoding: how a replay re-publishes another
    /// recording's channel as it was, or a schema built at run time.
    ///
    /// # Errors
    /// [`RecordError::DuplicateTopic`] or [`RecordError::Write`].
    pub fn add_raw_channel(
        &mut self,
        topic: &str,
        schema_name: &str,
        schema_encoding: &str,
        schema_data: &[u8],
        message_encoding: &str,
    ) -> Result<ChannelId, RecordError> {
        if self.channels.iter().any(|c| c.topic == topic) {
            return Err(RecordError::DuplicateTopic {
                topic: topic.to_owned(),
            });
        }
        // `add_schema` returns the existing id for identical content.
        let schema_id = self
            .writer
            .add_schema(schema_name, schema_encoding, schema_data)
            .map_err(|source| self.write_error(source))?;
        let mcap_id = self
            .writer
            .add_channel(schema_id, topic, message_encoding, &BTreeMap::new())
            .map_err(|source| self.write_error(source))?;
        self.channels.push(ChannelSlot {
            mcap_id,
            sequence: 0,
            topic: topic.to_owned(),
            schema: schema_name.to_owned(),
        });
        Ok(ChannelId(self.channels.len() - 1))
    }

    /// Writes already-encoded `data` on channel `ch` at `log_time_ns`.
    ///
    /// # Errors
    /// [`RecordError::UnknownChannel`] or [`RecordError::Write`].
    pub fn write_raw(
        &mut self,
        ch: ChannelId,
        log_time_ns: u64,
        data: &[u8],
    ) -> Result<(), RecordError> {
        let Some(slot) = self.channels.get_mut(ch.0) else {
            return Err(RecordError::UnknownChannel { channel: ch.0 });
        };
        let header = MessageHeader {
            channel_id: slot.mcap_id,
            sequence: slot.sequence,
            log_time: log_time_ns,
            publish_time: log_time_ns,
        };
        slot.sequence = slot.sequence.wrapping_add(1);
        self.writer
            .write_to_known_channel(&header, data)
            .map_err(|source| RecordError::Write {
                path: self.partial.path.clone(),
                source,
            })
    }

    /// Registers a vbi [`Topic`] with its schema (the registry's pairing).
    ///
    /// # Errors
    /// As [`add_channel`](Self::add_channel).
    pub fn add_topic(&mut self, topic: Topic) -> Result<ChannelId, RecordError> {
        self.add_channel(&topic.name(), &topic.schema_name())
    }

    /// Writes `msg` on channel `ch` at simulated time `log_time_ns` [ns from
    /// t = 0] (also its publish time; the MCAP sequence is the channel's own
    /// message counter). Encodes into one reused buffer: no allocation once
    /// the buffer has grown to the largest message.
    ///
    /// # Errors
    /// [`RecordError::UnknownChannel`], [`RecordError::SchemaMismatch`] (`M`
    /// is not the channel's message type), or [`RecordError::Write`].
    pub fn write<M: prost::Message + prost::Name>(
        &mut self,
        ch: ChannelId,
        log_time_ns: u64,
        msg: &M,
    ) -> Result<(), RecordError> {
        let Some(slot) = self.channels.get(ch.0) else {
            return Err(RecordError::UnknownChannel { channel: ch.0 });
        };
        if !is_full_name::<M>(&slot.schema) {
            return Err(RecordError::SchemaMismatch {
                topic: slot.topic.clone(),
                expected: slot.schema.clone(),
                got: M::full_name(),
            });
        }
        self.buffer.clear();
        // Encoding into a Vec cannot run out of capacity, the only way `encode` fails.
        if let Err(source) = msg.encode(&mut self.buffer) {
            return Err(RecordError::Encode {
                topic: slot.topic.clone(),
                source,
            });
        }
        // Moved out and back (no allocation) so `write_raw` can borrow self.
        let buffer = std::mem::take(&mut self.buffer);
        let written = self.write_raw(ch, log_time_ns, &buffer);
        self.buffer = buffer;
        written
    }

    /// Writes an MCAP metadata record `name` with `entries` (e.g. the
    /// configuration, the vbi version).
    ///
    /// # Errors
    /// [`RecordError::Write`].
    pub fn write_metadata(
        &mut self,
        name: &str,
        entries: &BTreeMap<String, String>,
    ) -> Result<(), RecordError> {
        let metadata = Metadata {
            name: name.to_owned(),
            metadata: entries.clone(),
        };
        self.writer
            .write_metadata(&metadata)
            .map_err(|source| self.write_error(source))
    }

    /// Attaches a file (e.g. the input TOML) under `name` with MIME type
    /// `media_type`. Log and create times are 0, for determinism.
    ///
    /// # Errors
    /// [`RecordError::Write`].
    pub fn attach(&mut self, name: &str, media_type: &str, data: &[u8]) -> Result<(), RecordError> {
        let attachment = Attachment {
            log_time: 0,
            create_time: 0,
            name: name.to_owned(),
            media_type: media_type.to_owned(),
            data: Cow::Borrowed(data),
        };
        self.writer
            .attach(&attachment)
            .map_err(|source| self.write_error(source))
    }

    /// Writes the summary section and footer, syncs the file to disk and
    /// renames `<path>.partial` to `path`.
    ///
    /// # Errors
    /// [`RecordError::Write`] or [`RecordError::Finish`]; the partial file is
    /// deleted in either case.
    pub fn finish(self) -> Result<(), RecordError> {
        let McapSink {
            mut writer,
            mut partial,
            path,
            ..
        } = self;
        writer.finish().map_err(|source| RecordError::Write {
            path: partial.path.clone(),
            source,
        })?;
        let finish_error = |source| RecordError::Finish {
            path: path.clone(),
            source,
        };
        let file = writer
            .into_inner()
            .into_inner()
            .map_err(|e| finish_error(e.into_error()))?;
        file.sync_all().map_err(finish_error)?;
        drop(file);
        std::fs::rename(&partial.path, &path).map_err(finish_error)?;
        partial.armed = false;
        Ok(())
    }

    fn write_error(&self, source: mcap::McapError) -> RecordError {
        RecordError::Write {
            path: self.partial.path.clone(),
            source,
        }
    }
}

/// Whether `full` is `M`'s full protobuf name (`PACKAGE.NAME`), compared
/// without allocating.
fn is_full_name<M: prost::Name>(full: &str) -> bool {
    let (package, name) = (M::PACKAGE, M::NAME);
    if package.is_empty() {
        return full == name;
    }
    full.len() == package.len() + 1 + name.len()
        && full.starts_with(package)
        && full.ends_with(name)
        && full.as_bytes().get(package.len()) == Some(&b'.')
}
