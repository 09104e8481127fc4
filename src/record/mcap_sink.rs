//! [`McapSink`]: writes typed protobuf channels into an MCAP file.
//!
//! The file is written through an [`OutputFile`]: as `<path>.partial` next
//! to `path` (locked, so a second writer of the same output is refused) and
//! renamed to `path` only by [`McapSink::finish`], so a reader never sees a
//! half-written recording under its final name; a sink dropped without
//! `finish` (an error or a panic in the run) deletes its partial file. A
//! special file (`/dev/null`) is written directly.
//!
//! Determinism: the same calls give byte-identical files. Every timestamp is
//! simulated time, attachments carry log/create time 0, and zstd runs in its
//! single-threaded mode on the writer thread (never with a worker count
//! taken from the machine: multi-threaded zstd output differs from the
//! single-threaded mode, zstd issue #2238).
//!
//! Threads: the caller's thread only encodes each message (protobuf) into a
//! batch buffer; a writer thread owned by the sink takes full batches over a
//! bounded channel and feeds the MCAP writer and zstd, so the solver never
//! waits for compression (only, once [`BATCHES_IN_FLIGHT`] batches are
//! queued, for the writer to catch up, which bounds memory). Every call
//! (channel, message, metadata, attachment) reaches the writer in call order
//! and each message carries its own channel, sequence and time, so the file
//! is the same whatever the thread timing. An I/O error on the writer thread
//! is returned by the next call that hands it work, or by
//! [`McapSink::finish`].
//!
//! Not for: choosing what to record or when (the solver's sink caller does).

use std::borrow::Cow;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{self, Receiver, Sender, SyncSender};
use std::thread::JoinHandle;

use mcap::records::{MessageHeader, Metadata};
use mcap::{Attachment, Compression, WriteOptions, Writer};

pub use super::output::partial_path;
use super::output::{OutputError, OutputFile};
use super::proto::DescriptorIndex;
use super::topics::{Topic, MESSAGE_ENCODING, SCHEMA_ENCODING};
use super::RecordError;
use crate::config::schema::ChunkCompression;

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
    /// MCAP `sequence` of the next message on this channel (0, 1, 2, …).
    sequence: u32,
    /// Topic string (for error messages only).
    topic: String,
    /// Full protobuf name of the channel's message type.
    schema: String,
}

/// An MCAP recording being written: zstd-compressed chunks, message encoding
/// `"protobuf"`, one schema record per message type holding a binary
/// `FileDescriptorSet` (the schema file that defines the type, with its
/// imports and comments; see [`DescriptorIndex::schema_for`]). Register channels once, then [`write`](Self::write)
/// messages stamped with simulated time, then [`finish`](Self::finish).
pub struct McapSink {
    /// Work for the writer thread (`None` once finished or dropped).
    jobs: Option<SyncSender<Job>>,
    /// Emptied batch buffers coming back from the writer thread.
    recycled: Receiver<Vec<u8>>,
    /// The writer thread; it returns the MCAP writer, or its first error.
    worker: Option<JoinHandle<Result<McapWriter, mcap::McapError>>>,
    /// The output (temporary file, lock, final rename); `None` once committed.
    output: Option<OutputFile>,
    path: PathBuf,
    channels: Vec<ChannelSlot>,
    /// The vbi message types and their schema-record descriptor sets.
    descriptors: DescriptorIndex,
    /// Messages not yet handed to the writer thread, each framed as
    /// channel index (u32), sequence (u32), log time (u64), length (u32),
    /// then its encoded bytes (all little-endian).
    batch: Vec<u8>,
}

type McapWriter = Writer<BufWriter<SinkFile>>;

/// The file under the MCAP writer. A regular (temporary) file seeks as
/// usual; a special file written directly (`/dev/null`, a pipe) cannot, so
/// the writer runs with seeking disabled and the position is counted here
/// (the only "seeks" left are to where the stream already is).
///
/// A regular file also starts the kernel's write-back of what it holds every
/// [`WRITEBACK_BYTES`], so that the sync before the final rename
/// ([`OutputFile::commit`]) waits only for the last few megabytes instead of
/// the whole recording (Example 1 at dt = 2e-6: 42 MB, 0.1 s of `fsync`).
struct SinkFile {
    file: File,
    /// Bytes written so far, for a file that does not seek.
    written: Option<u64>,
    /// Bytes written since write-back was last started (regular file).
    unsynced: u64,
}

/// Capacity of the buffer in front of the file. The mcap writer hands it
/// every record field by field (uncompressed chunks too); 8 kB writes cost
/// this VM 0.23 s per 60 MB against 0.13 s for 64 kB and larger ones (`dd
/// conv=fsync`).
const WRITE_BUFFER_BYTES: usize = 1 << 20;

/// Bytes written to a regular file between two starts of write-back.
const WRITEBACK_BYTES: u64 = 4 << 20;

impl SinkFile {
    /// Asks the kernel to start writing the file's dirty pages to disk, and
    /// returns at once (`sync_file_range` with `SYNC_FILE_RANGE_WRITE` only).
    /// Advisory: a file system that refuses it changes nothing, since
    /// [`OutputFile::commit`]'s `fsync` is what makes the file durable.
    fn start_writeback(&mut self) {
        use std::os::fd::AsRawFd;
        self.unsynced = 0;
        // SAFETY: a plain system call on a descriptor this struct owns; it
        // reads no memory of ours. Offset 0 and length 0 mean the whole file.
        let _ = unsafe {
            libc::sync_file_range(self.file.as_raw_fd(), 0, 0, libc::SYNC_FILE_RANGE_WRITE)
        };
    }
}

impl std::io::Write for SinkFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        let n = self.file.write(buf)?;
        match &mut self.written {
            Some(w) => *w += n as u64,
            None => {
                self.unsynced += n as u64;
                if self.unsynced >= WRITEBACK_BYTES {
                    self.start_writeback();
                }
            }
        }
        Ok(n)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.file.flush()
    }
}

impl std::io::Seek for SinkFile {
    fn seek(&mut self, to: std::io::SeekFrom) -> std::io::Result<u64> {
        use std::io::SeekFrom;
        let Some(at) = self.written else {
            return self.file.seek(to);
        };
        match to {
            SeekFrom::Current(0) | SeekFrom::End(0) => Ok(at),
            SeekFrom::Start(p) if p == at => Ok(at),
            _ => Err(std::io::Error::new(
                std::io::ErrorKind::Unsupported,
                "the output is written as a stream and cannot seek",
            )),
        }
    }
}

/// Bytes of messages gathered before a batch goes to the writer thread.
const BATCH_BYTES: usize = 64 * 1024;

/// Batches queued for the writer thread before a write waits for it.
pub const BATCHES_IN_FLIGHT: usize = 8;

/// Framing bytes in front of each message in a batch.
const FRAME: usize = 20;

/// Work for the writer thread, in call order.
enum Job {
    Channel {
        schema_name: String,
        schema_encoding: String,
        schema_data: Vec<u8>,
        topic: String,
        message_encoding: String,
    },
    Messages(Vec<u8>),
    Metadata(Metadata),
    Attachment {
        name: String,
        media_type: String,
        data: Vec<u8>,
    },
}

/// The writer thread: applies every job in order; after the first error it
/// only drains the queue, and returns that error.
fn write_jobs(
    mut writer: McapWriter,
    jobs: Receiver<Job>,
    recycle: Sender<Vec<u8>>,
) -> Result<McapWriter, mcap::McapError> {
    let mut ids: Vec<u16> = Vec::new();
    let mut failed = None;
    for job in jobs {
        if failed.is_some() {
            continue;
        }
        let done = match job {
            Job::Channel {
                schema_name,
                schema_encoding,
                schema_data,
                topic,
                message_encoding,
            } => writer
                // `add_schema` returns the existing id for identical content.
                .add_schema(&schema_name, &schema_encoding, &schema_data)
                .and_then(|schema_id| {
                    writer.add_channel(schema_id, &topic, &message_encoding, &BTreeMap::new())
                })
                .map(|id| ids.push(id)),
            Job::Messages(mut batch) => {
                let done = write_batch(&mut writer, &ids, &batch);
                batch.clear();
                // The sink may be gone already; the buffer is then just freed.
                let _ = recycle.send(batch);
                done
            }
            Job::Metadata(metadata) => writer.write_metadata(&metadata),
            Job::Attachment {
                name,
                media_type,
                data,
            } => writer.attach(&Attachment {
                log_time: 0,
                create_time: 0,
                name,
                media_type,
                data: Cow::Owned(data),
            }),
        };
        if let Err(e) = done {
            failed = Some(e);
        }
    }
    match failed {
        Some(e) => Err(e),
        None => Ok(writer),
    }
}

/// Writes every framed message of `batch` (see [`McapSink`]'s `batch`).
fn write_batch(writer: &mut McapWriter, ids: &[u16], batch: &[u8]) -> Result<(), mcap::McapError> {
    let word =
        |at: usize| u32::from_le_bytes([batch[at], batch[at + 1], batch[at + 2], batch[at + 3]]);
    let mut at = 0;
    while at + FRAME <= batch.len() {
        let channel = word(at) as usize;
        let sequence = word(at + 4);
        let mut time = [0u8; 8];
        time.copy_from_slice(&batch[at + 8..at + 16]);
        let log_time = u64::from_le_bytes(time);
        let len = word(at + 16) as usize;
        let data = &batch[at + FRAME..at + FRAME + len];
        let Some(&channel_id) = ids.get(channel) else {
            return Err(mcap::McapError::UnknownChannel(sequence, channel as u16));
        };
        let header = MessageHeader {
            channel_id,
            sequence,
            log_time,
            publish_time: log_time,
        };
        writer.write_to_known_channel(&header, data)?;
        at += FRAME + len;
    }
    Ok(())
}

impl Drop for McapSink {
    fn drop(&mut self) {
        // Without `finish`: stop the writer thread and let it close the file
        // before the guard (dropped after this) deletes the partial file.
        self.jobs = None;
        if let Some(worker) = self.worker.take() {
            let _ = worker.join();
        }
    }
}

impl std::fmt::Debug for McapSink {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("McapSink")
            .field("path", &self.path)
            .field("channels", &self.channels)
            .finish_non_exhaustive()
    }
}

impl McapSink {
    /// Starts a recording that [`finish`](Self::finish) will leave at `path`
    /// (written meanwhile as `<path>.partial`, replaced if it exists).
    ///
    /// # Errors
    /// [`RecordError::Output`] if another process is writing `path` or it is
    /// a dangling symbolic link;
    /// [`RecordError::Create`] if `path` is a directory or the partial file
    /// cannot be created (missing directory, no permission, …);
    /// [`RecordError::Write`] if the MCAP header cannot be written.
    pub fn create(path: &Path) -> Result<Self, RecordError> {
        Self::create_compressed(path, ChunkCompression::default())
    }

    /// [`create`](Self::create) with the chunks compressed by `compression`
    /// instead of the default (zstd). The messages and their order are the
    /// same whatever the choice; only the chunks, and the offsets in the
    /// indexes that point into the file, differ.
    ///
    /// # Errors
    /// As [`create`](Self::create).
    pub fn create_compressed(
        path: &Path,
        compression: ChunkCompression,
    ) -> Result<Self, RecordError> {
        let create_error = |source| RecordError::Create {
            path: path.to_path_buf(),
            source,
        };
        let output = OutputFile::create(path).map_err(|e| match e {
            OutputError::Io { source, .. } => create_error(source),
            OutputError::IsDirectory { .. } => create_error(std::io::Error::new(
                std::io::ErrorKind::IsADirectory,
                "the path is a directory",
            )),
            other => RecordError::Output(other),
        })?;
        // From here on, dropping `output` deletes the partial file on every error path.
        let file = SinkFile {
            file: output.try_clone()?,
            written: output.is_direct().then_some(0),
            unsynced: 0,
        };
        let descriptors =
            DescriptorIndex::vbi().map_err(|source| RecordError::Descriptor { source })?;
        let options = WriteOptions::new()
            .compression(match compression {
                ChunkCompression::Zstd => Some(Compression::Zstd),
                ChunkCompression::Lz4 => Some(Compression::Lz4),
                ChunkCompression::None => None,
            })
            // Level 1 (zstd's fastest here; lz4's default fast mode): solver
            // time series are dense doubles that compress little better at
            // higher levels, while zstd's level 3 was a fifth of a recorded
            // step's time.
            .compression_level(1)
            // No zstd worker: the mcap writer feeds zstd one small write per
            // record field, and in zstd's multi-threaded mode every such
            // write takes the worker's mutex. Measured on Example 1 at
            // dt = 2e-6 (`cargo bench --bench record_throughput`), whole
            // process, best of 7: 1.095 s with one worker, 0.680 s without.
            .compression_threads(0)
            .disable_seeking(output.is_direct())
            .library(format!(
                "vbi/{} mcap-rust/{}",
                env!("CARGO_PKG_VERSION"),
                mcap::VERSION
            ));
        let writer = options
            .create(BufWriter::with_capacity(WRITE_BUFFER_BYTES, file))
            .map_err(|source| RecordError::Write {
                path: output.written_path().to_path_buf(),
                source,
            })?;
        let (jobs, queue) = mpsc::sync_channel(BATCHES_IN_FLIGHT);
        let (recycle, recycled) = mpsc::channel();
        let worker = std::thread::Builder::new()
            .name("vbi-mcap-writer".into())
            .spawn(move || write_jobs(writer, queue, recycle))
            .map_err(create_error)?;
        Ok(Self {
            jobs: Some(jobs),
            recycled,
            worker: Some(worker),
            output: Some(output),
            path: path.to_path_buf(),
            channels: Vec::new(),
            descriptors,
            batch: Vec::with_capacity(BATCH_BYTES + 4096),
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
        self.send(Job::Channel {
            schema_name: schema_name.to_owned(),
            schema_encoding: schema_encoding.to_owned(),
            schema_data: schema_data.to_vec(),
            topic: topic.to_owned(),
            message_encoding: message_encoding.to_owned(),
        })?;
        self.channels.push(ChannelSlot {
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
        if ch.0 >= self.channels.len() {
            return Err(RecordError::UnknownChannel { channel: ch.0 });
        }
        let start = self.batch.len();
        self.batch.extend_from_slice(&[0; FRAME]);
        self.batch.extend_from_slice(data);
        self.frame(ch, start, log_time_ns)
    }

    /// Fills the frame of the message that starts at `start` in the batch
    /// (its bytes follow) and hands the batch over once it is full.
    fn frame(&mut self, ch: ChannelId, start: usize, log_time_ns: u64) -> Result<(), RecordError> {
        let len = self.batch.len() - start - FRAME;
        let slot = &mut self.channels[ch.0];
        let head = &mut self.batch[start..start + FRAME];
        head[..4].copy_from_slice(&(ch.0 as u32).to_le_bytes());
        head[4..8].copy_from_slice(&slot.sequence.to_le_bytes());
        head[8..16].copy_from_slice(&log_time_ns.to_le_bytes());
        head[16..].copy_from_slice(&(len as u32).to_le_bytes());
        slot.sequence = slot.sequence.wrapping_add(1);
        if self.batch.len() >= BATCH_BYTES {
            self.flush_batch()?;
        }
        Ok(())
    }

    /// Hands the pending messages to the writer thread.
    fn flush_batch(&mut self) -> Result<(), RecordError> {
        if self.batch.is_empty() {
            return Ok(());
        }
        let fresh = self
            .recycled
            .try_recv()
            .unwrap_or_else(|_| Vec::with_capacity(BATCH_BYTES + 4096));
        let full = std::mem::replace(&mut self.batch, fresh);
        self.send_now(Job::Messages(full))
    }

    /// Sends `job` after the pending messages (call order is file order).
    fn send(&mut self, job: Job) -> Result<(), RecordError> {
        self.flush_batch()?;
        self.send_now(job)
    }

    fn send_now(&mut self, job: Job) -> Result<(), RecordError> {
        let sent = match &self.jobs {
            Some(jobs) => jobs.send(job).is_ok(),
            None => false,
        };
        if sent {
            Ok(())
        } else {
            // The writer thread is gone: it stopped on an error (or panicked).
            Err(self.worker_error())
        }
    }

    /// The writer thread's error, once it has stopped.
    fn worker_error(&mut self) -> RecordError {
        self.jobs = None;
        let source = match self.worker.take().map(JoinHandle::join) {
            Some(Ok(Err(e))) => e,
            _ => mcap::McapError::Io(std::io::Error::other("the MCAP writer thread stopped")),
        };
        self.write_error(source)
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
    /// message counter). Encodes straight into the batch buffer that goes to
    /// the writer thread (buffers are recycled: no allocation once the
    /// batches in flight exist).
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
        let start = self.batch.len();
        self.batch.extend_from_slice(&[0; FRAME]);
        // Encoding into a Vec cannot run out of capacity, the only way `encode` fails.
        if let Err(source) = msg.encode(&mut self.batch) {
            self.batch.truncate(start);
            return Err(RecordError::Encode {
                topic: slot.topic.clone(),
                source,
            });
        }
        self.frame(ch, start, log_time_ns)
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
        self.send(Job::Metadata(Metadata {
            name: name.to_owned(),
            metadata: entries.clone(),
        }))
    }

    /// Attaches a file (e.g. the input TOML) under `name` with MIME type
    /// `media_type`. Log and create times are 0, for determinism.
    ///
    /// # Errors
    /// [`RecordError::Write`].
    pub fn attach(&mut self, name: &str, media_type: &str, data: &[u8]) -> Result<(), RecordError> {
        self.send(Job::Attachment {
            name: name.to_owned(),
            media_type: media_type.to_owned(),
            data: data.to_vec(),
        })
    }

    /// Writes the summary section and footer, syncs the file to disk and
    /// renames `<path>.partial` to `path`.
    ///
    /// # Errors
    /// [`RecordError::Write`] or [`RecordError::Finish`]; the partial file is
    /// deleted in either case.
    pub fn finish(mut self) -> Result<(), RecordError> {
        self.flush_batch()?;
        self.jobs = None;
        let mut writer = match self.worker.take().map(JoinHandle::join) {
            Some(Ok(Ok(writer))) => writer,
            Some(Ok(Err(source))) => return Err(self.write_error(source)),
            _ => {
                let source =
                    mcap::McapError::Io(std::io::Error::other("the MCAP writer thread stopped"));
                return Err(self.write_error(source));
            }
        };
        writer.finish().map_err(|source| self.write_error(source))?;
        let path = self.path.clone();
        let finish_error = |source| RecordError::Finish {
            path: path.clone(),
            source,
        };
        // Flushed here; `commit` syncs the file (the same one) and renames it.
        let file = writer
            .into_inner()
            .into_inner()
            .map_err(|e| finish_error(e.into_error()))?;
        drop(file);
        match self.output.take() {
            Some(output) => Ok(output.commit()?),
            None => Ok(()),
        }
    }

    fn write_error(&self, source: mcap::McapError) -> RecordError {
        RecordError::Write {
            path: self
                .output
                .as_ref()
                .map_or(self.path.as_path(), |o| o.written_path())
                .to_path_buf(),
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
