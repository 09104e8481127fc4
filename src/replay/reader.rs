//! [`Recording`]: an MCAP file opened for streaming, and [`MessageStream`],
//! its messages in log-time order, one chunk in memory at a time.
//!
//! Nothing here trusts the file: the footer, summary and every index are
//! bounds-checked against the file size before use, chunks are decompressed
//! through [`crate::record::chunk_content`] (which grows its buffer with the
//! real output and checks the CRC, so a damaged size field is an error and
//! never an abort on a huge allocation), and every record length is checked
//! against the space left. A missing, non-MCAP, truncated or corrupt file is a
//! [`ReplayError`] naming it.
//!
//! Two ways through a file:
//! - indexed (the usual case, every vbi recording): the summary section gives
//!   schemas, channels, message counts and the chunk index; chunks are loaded
//!   in order of their first log time and merged, so memory holds the chunks
//!   whose time ranges overlap (one, for a writer that writes in time order);
//! - surveyed (no summary, or no chunk index): a first pass collects schemas,
//!   channels, metadata and counts, and indexes the chunks it meets, which
//!   are then streamed as above; messages outside chunks (an unchunked file)
//!   are read in file order, so they must be in log-time order.
//!
//! Not for: decoding message contents ([`super::flatten`]).

use std::collections::{BTreeMap, BTreeSet};
use std::fs::File;
use std::io::{BufReader, Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use mcap::records::{op, ChunkIndex, Record};
use mcap::MAGIC;

use super::ReplayError;

/// Length of the footer record: opcode, record length, `summary_start`,
/// `summary_offset_start`, `summary_crc` \[bytes\].
const FOOTER_RECORD_LEN: u64 = 1 + 8 + 8 + 8 + 4;
/// Length of the magic at either end of the file \[bytes\].
const MAGIC_LEN: u64 = MAGIC.len() as u64;
/// Opcode and record length before every record body \[bytes\].
const RECORD_PREFIX_LEN: usize = 1 + 8;
/// A message record's fixed header: channel id (2), sequence (4), log time
/// (8), publish time (8) \[bytes\].
const MESSAGE_HEADER_LEN: usize = 2 + 4 + 8 + 8;

/// A schema record of a recording.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SchemaRecord {
    /// Schema name; for protobuf, the message type's full name.
    pub name: String,
    /// Schema encoding, e.g. `protobuf`, `jsonschema`.
    pub encoding: String,
    /// Schema data; for protobuf, a binary `FileDescriptorSet`.
    pub data: Vec<u8>,
}

/// One channel of a recording.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ChannelInfo {
    /// MCAP channel id.
    pub id: u16,
    /// Topic, e.g. `/bridge/midspan`.
    pub topic: String,
    /// Id of the channel's schema record (0: schemaless).
    pub schema_id: u16,
    /// Message encoding, e.g. `protobuf`.
    pub message_encoding: String,
    /// Number of messages on the channel.
    pub message_count: u64,
}

/// How the messages of a file are reached.
#[derive(Debug, Clone)]
enum Layout {
    /// Through the chunk index, sorted by (first log time, file offset).
    Indexed(Arc<Vec<ChunkIndex>>),
    /// By reading the data section in file order.
    Linear,
}

/// An MCAP file opened for streaming: what its summary (or a first pass)
/// says, without the messages.
#[derive(Debug, Clone)]
pub struct Recording {
    path: PathBuf,
    /// End of the data section: the summary start, or the footer \[byte offset\].
    data_end: u64,
    library: String,
    schemas: BTreeMap<u16, SchemaRecord>,
    channels: BTreeMap<u16, ChannelInfo>,
    metadata: BTreeMap<String, BTreeMap<String, String>>,
    message_count: u64,
    layout: Layout,
}

/// One message of a [`MessageStream`], borrowed from its chunk.
#[derive(Debug, Clone, Copy)]
pub struct MessageRef<'a> {
    /// MCAP channel id.
    pub channel: u16,
    /// Log time \[ns\].
    pub log_time: u64,
    /// Encoded message.
    pub data: &'a [u8],
}

impl Recording {
    /// Opens `path` and reads its summary (or, without one, scans it once).
    ///
    /// # Errors
    /// [`ReplayError::Io`], [`ReplayError::NotMcap`], [`ReplayError::Truncated`],
    /// [`ReplayError::Corrupt`], or [`ReplayError::Order`] for an unindexed
    /// file whose messages cannot be streamed in log-time order.
    pub fn open(path: &Path) -> Result<Self, ReplayError> {
        let io = |source| ReplayError::Io {
            path: path.to_path_buf(),
            source,
        };
        let mut file = File::open(path).map_err(io)?;
        let size = file.metadata().map_err(io)?.len();
        let mut head = [0u8; MAGIC.len()];
        let head_len = read_up_to(&mut file, &mut head).map_err(io)?;
        if head_len < MAGIC.len() || head != MAGIC {
            return Err(ReplayError::NotMcap {
                path: path.to_path_buf(),
            });
        }
        let truncated = || ReplayError::Truncated {
            path: path.to_path_buf(),
            size,
        };
        let footer_start = size
            .checked_sub(MAGIC_LEN + FOOTER_RECORD_LEN)
            .filter(|&start| start >= MAGIC_LEN)
            .ok_or_else(truncated)?;
        let mut tail = [0u8; (FOOTER_RECORD_LEN + MAGIC_LEN) as usize];
        file.seek(SeekFrom::Start(footer_start)).map_err(io)?;
        file.read_exact(&mut tail).map_err(io)?;
        let footer_len = FOOTER_RECORD_LEN as usize;
        if &tail[footer_len..] != MAGIC || tail[0] != op::FOOTER || le_u64(&tail[1..9]) != 20 {
            return Err(truncated());
        }
        let summary_start = le_u64(&tail[9..17]);
        let summary_crc = le_u32(&tail[25..29]);
        let mut recording = Recording {
            path: path.to_path_buf(),
            data_end: footer_start,
            library: String::new(),
            schemas: BTreeMap::new(),
            channels: BTreeMap::new(),
            metadata: BTreeMap::new(),
            message_count: 0,
            layout: Layout::Linear,
        };
        if summary_start != 0 {
            if !(MAGIC_LEN..=footer_start).contains(&summary_start) {
                return Err(recording.corrupt(format!(
                    "the footer puts the summary at byte {summary_start}, outside the file"
                )));
            }
            recording.data_end = summary_start;
            let summary =
                read_range(&mut file, summary_start, footer_start - summary_start).map_err(io)?;
            if summary_crc != 0 {
                let mut hasher = crc32fast::Hasher::new();
                hasher.update(&summary);
                hasher.update(&tail[..25]);
                let calculated = hasher.finalize();
                if calculated != summary_crc {
                    return Err(recording.corrupt(format!(
                        "summary section CRC {calculated:08x} does not match the footer's {summary_crc:08x}"
                    )));
                }
            }
            if recording.read_summary(&mut file, &summary)? {
                recording.library = read_library(&mut file).map_err(io)?;
                return Ok(recording);
            }
        }
        // No usable summary: one pass over the data section instead.
        recording.schemas.clear();
        recording.channels.clear();
        recording.metadata.clear();
        recording.layout = Layout::Linear;
        recording.survey()?;
        recording.library = read_library(&mut file).map_err(io)?;
        Ok(recording)
    }

    /// The file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The MCAP header's `library` field (the writer).
    pub fn library(&self) -> &str {
        &self.library
    }

    /// Channels by id.
    pub fn channels(&self) -> &BTreeMap<u16, ChannelInfo> {
        &self.channels
    }

    /// The schema record `id`, if the file has it (0 never: schemaless).
    pub fn schema(&self, id: u16) -> Option<&SchemaRecord> {
        self.schemas.get(&id)
    }

    /// Metadata records: name → key → value (the last record of a name wins).
    pub fn metadata(&self) -> &BTreeMap<String, BTreeMap<String, String>> {
        &self.metadata
    }

    /// Messages on all channels.
    pub fn message_count(&self) -> u64 {
        self.message_count
    }

    /// A stream of the messages on `channels` (every channel if `None`) in
    /// log-time order; messages with equal log times keep their file order.
    ///
    /// # Errors
    /// [`ReplayError::Io`] if the file cannot be opened again.
    pub fn messages(&self, channels: Option<BTreeSet<u16>>) -> Result<MessageStream, ReplayError> {
        let file = File::open(&self.path).map_err(|source| ReplayError::Io {
            path: self.path.clone(),
            source,
        })?;
        let mut reader = BufReader::new(file);
        let position = match &self.layout {
            Layout::Indexed(_) => MAGIC_LEN,
            Layout::Linear => {
                reader
                    .seek(SeekFrom::Start(MAGIC_LEN))
                    .map_err(|source| ReplayError::Io {
                        path: self.path.clone(),
                        source,
                    })?;
                MAGIC_LEN
            }
        };
        Ok(MessageStream {
            path: self.path.clone(),
            reader,
            data_end: self.data_end,
            layout: self.layout.clone(),
            known_channels: Some(self.channels.keys().copied().collect()),
            expected_count: Some(match &channels {
                None => self.message_count,
                Some(set) => set
                    .iter()
                    .filter_map(|id| self.channels.get(id))
                    .map(|c| c.message_count)
                    .sum(),
            }),
            filter: channels,
            next_chunk: 0,
            position,
            done: false,
            loaded: Vec::new(),
            current: None,
            yielded: 0,
            survey: None,
        })
    }

    fn corrupt(&self, reason: String) -> ReplayError {
        ReplayError::Corrupt {
            path: self.path.clone(),
            reason,
        }
    }

    /// Reads the summary section. `Ok(false)` when it lacks what streaming
    /// by index needs (statistics, channels, a chunk index for the messages):
    /// the caller falls back to a linear pass.
    fn read_summary(&mut self, file: &mut File, summary: &[u8]) -> Result<bool, ReplayError> {
        let mut stats = None;
        let mut chunks = Vec::new();
        let mut metadata_indexes = Vec::new();
        let (mut schemas, mut channels) = (BTreeMap::new(), BTreeMap::new());
        let walked = for_each_record(summary, |offset, opcode, body| {
            let record = mcap::parse_record(opcode, body)
                .map_err(|e| format!("summary record at summary byte {offset}: {e}"))?;
            match record {
                Record::Schema { header, data } => {
                    schemas.insert(
                        header.id,
                        SchemaRecord {
                            name: header.name,
                            encoding: header.encoding,
                            data: data.into_owned(),
                        },
                    );
                }
                Record::Channel(channel) => {
                    channels.insert(
                        channel.id,
                        ChannelInfo {
                            id: channel.id,
                            topic: channel.topic,
                            schema_id: channel.schema_id,
                            message_encoding: channel.message_encoding,
                            message_count: 0,
                        },
                    );
                }
                Record::Statistics(s) => stats = Some(s),
                Record::ChunkIndex(index) => chunks.push(index),
                Record::MetadataIndex(index) => metadata_indexes.push(index),
                _ => {}
            }
            Ok(())
        });
        match walked {
            Ok(()) => {}
            Err(RecordsError::Overrun { offset }) => {
                return Err(self.corrupt(format!(
                    "the summary record at summary byte {offset} overruns the summary section"
                )))
            }
            Err(RecordsError::Inner(reason)) => return Err(self.corrupt(reason)),
        }
        self.schemas = schemas;
        self.channels = channels;
        for index in &metadata_indexes {
            let record = self.indexed_record(file, index.offset, index.length, "metadata")?;
            match mcap::parse_record(op::METADATA, &record) {
                Ok(Record::Metadata(m)) => {
                    self.metadata.insert(m.name, m.metadata);
                }
                Ok(_) | Err(_) => {
                    return Err(self.corrupt(format!(
                        "the metadata index points at byte {}, which holds no metadata record",
                        index.offset
                    )))
                }
            }
        }
        let Some(stats) = stats else {
            return Ok(false);
        };
        if self.channels.is_empty() && stats.message_count > 0 {
            return Ok(false);
        }
        if chunks.is_empty() && stats.message_count > 0 {
            return Ok(false);
        }
        for (id, count) in &stats.channel_message_counts {
            match self.channels.get_mut(id) {
                Some(channel) => channel.message_count = *count,
                None if *count == 0 => {}
                None => {
                    return Err(self.corrupt(format!(
                        "the statistics count {count} messages on channel {id}, which the summary does not declare"
                    )))
                }
            }
        }
        for index in &chunks {
            let end = index.chunk_start_offset.checked_add(index.chunk_length);
            if index.chunk_start_offset < MAGIC_LEN || end.is_none_or(|end| end > self.data_end) {
                return Err(self.corrupt(format!(
                    "a chunk index points at bytes {}..+{}, outside the data section",
                    index.chunk_start_offset, index.chunk_length
                )));
            }
        }
        chunks.sort_by_key(|c| (c.message_start_time, c.chunk_start_offset));
        self.message_count = stats.message_count;
        self.layout = Layout::Indexed(Arc::new(chunks));
        Ok(true)
    }

    /// The body of the record at `offset` with total length `length`
    /// (opcode and length prefix included), bounds-checked.
    fn indexed_record(
        &self,
        file: &mut File,
        offset: u64,
        length: u64,
        what: &str,
    ) -> Result<Vec<u8>, ReplayError> {
        let end = offset.checked_add(length);
        if offset < MAGIC_LEN
            || length < RECORD_PREFIX_LEN as u64
            || end.is_none_or(|end| end > self.data_end)
        {
            return Err(self.corrupt(format!(
                "a {what} index points at bytes {offset}..+{length}, outside the data section"
            )));
        }
        let bytes = read_range(file, offset, length).map_err(|source| ReplayError::Io {
            path: self.path.clone(),
            source,
        })?;
        Ok(bytes[RECORD_PREFIX_LEN..].to_vec())
    }

    /// The linear pass: schemas, channels, metadata and counts from every
    /// record. Chunks are indexed on the way, so a file whose messages all
    /// sit in chunks is then streamed by that index in log-time order,
    /// whatever the order of its chunks; loose messages (an unchunked file)
    /// are streamed in file order and must therefore be in log-time order.
    fn survey(&mut self) -> Result<(), ReplayError> {
        let mut stream = self.messages(None)?;
        stream.known_channels = None;
        stream.expected_count = None;
        stream.survey = Some(Survey::default());
        let mut last = 0u64;
        let mut disorder: Option<(u16, u64)> = None;
        let mut counts: BTreeMap<u16, u64> = BTreeMap::new();
        while let Some(m) = stream.next_message()? {
            let (channel, log_time) = (m.channel, m.log_time);
            if log_time < last && disorder.is_none() {
                disorder = Some((channel, log_time));
            }
            last = last.max(log_time);
            *counts.entry(channel).or_insert(0) += 1;
        }
        let survey = stream.survey.take().unwrap_or_default();
        if let (Some((channel, log_time)), true) = (disorder, survey.loose > 0) {
            let topic = survey
                .channels
                .get(&channel)
                .map_or_else(|| format!("channel {channel}"), |c| c.topic.clone());
            return Err(ReplayError::Order {
                path: self.path.clone(),
                topic,
                log_time_ns: log_time,
            });
        }
        self.schemas = survey.schemas;
        self.channels = survey.channels;
        self.metadata = survey.metadata;
        for (id, count) in counts {
            match self.channels.get_mut(&id) {
                Some(channel) => channel.message_count = count,
                None => {
                    return Err(self.corrupt(format!(
                        "{count} messages on channel {id}, which no channel record declares"
                    )))
                }
            }
        }
        self.message_count = self.channels.values().map(|c| c.message_count).sum();
        if survey.loose == 0 {
            let mut chunks = survey.chunks;
            chunks.sort_by_key(|c| (c.message_start_time, c.chunk_start_offset));
            self.layout = Layout::Indexed(Arc::new(chunks));
        }
        Ok(())
    }
}

/// What a linear pass collects besides messages.
#[derive(Debug, Default)]
struct Survey {
    schemas: BTreeMap<u16, SchemaRecord>,
    channels: BTreeMap<u16, ChannelInfo>,
    metadata: BTreeMap<String, BTreeMap<String, String>>,
    /// An index of the chunks met (message index offsets unknown: empty).
    chunks: Vec<ChunkIndex>,
    /// Messages outside any chunk.
    loose: u64,
}

impl Survey {
    fn record(&mut self, record: Record<'_>) {
        match record {
            Record::Schema { header, data } => {
                self.schemas.entry(header.id).or_insert(SchemaRecord {
                    name: header.name,
                    encoding: header.encoding,
                    data: data.into_owned(),
                });
            }
            Record::Channel(channel) => {
                self.channels.entry(channel.id).or_insert(ChannelInfo {
                    id: channel.id,
                    topic: channel.topic,
                    schema_id: channel.schema_id,
                    message_encoding: channel.message_encoding,
                    message_count: 0,
                });
            }
            Record::Metadata(m) => {
                self.metadata.insert(m.name, m.metadata);
            }
            _ => {}
        }
    }
}

/// One message's place in a decompressed chunk.
#[derive(Debug, Clone, Copy)]
struct Entry {
    log_time: u64,
    channel: u16,
    /// Data range in the chunk content \[bytes\].
    start: usize,
    end: usize,
}

/// A decompressed chunk (or a lone message) and the next message to yield.
#[derive(Debug)]
struct ChunkCursor {
    content: Vec<u8>,
    /// Messages sorted by log time (stable: file order among equal times).
    entries: Vec<Entry>,
    next: usize,
}

impl ChunkCursor {
    fn head(&self) -> Option<&Entry> {
        self.entries.get(self.next)
    }
}

/// The messages of a [`Recording`] in log-time order (see
/// [`Recording::messages`]). Call [`next_message`](Self::next_message) until
/// it returns `None`.
#[derive(Debug)]
pub struct MessageStream {
    path: PathBuf,
    reader: BufReader<File>,
    data_end: u64,
    layout: Layout,
    /// Channels a message may name (`None` during the survey, which learns them).
    known_channels: Option<BTreeSet<u16>>,
    /// Messages the statistics promise on the streamed channels, checked at the end.
    expected_count: Option<u64>,
    filter: Option<BTreeSet<u16>>,
    /// Indexed: the next chunk index to load.
    next_chunk: usize,
    /// Linear: the next record's file offset.
    position: u64,
    /// Linear: the data section is exhausted.
    done: bool,
    /// Loaded chunks in load order (indexed: those overlapping in time).
    loaded: Vec<ChunkCursor>,
    /// Which loaded chunk the last yielded message came from.
    current: Option<usize>,
    yielded: u64,
    survey: Option<Survey>,
}

impl MessageStream {
    /// Moves to the next message in log-time order; `false` at the end.
    /// The message is then [`current`](Self::current).
    ///
    /// # Errors
    /// [`ReplayError::Corrupt`] for a damaged chunk or record, or a message
    /// count that disagrees with the statistics; [`ReplayError::Io`] for a
    /// read failure.
    pub fn advance(&mut self) -> Result<bool, ReplayError> {
        if let Some(i) = self.current.take() {
            if let Some(cursor) = self.loaded.get_mut(i) {
                cursor.next += 1;
                if cursor.head().is_none() {
                    self.loaded.remove(i);
                }
            }
        }
        self.fill()?;
        let best = self
            .loaded
            .iter()
            .enumerate()
            .filter_map(|(i, c)| c.head().map(|e| (e.log_time, i)))
            .min();
        let Some((_, i)) = best else {
            if let Some(expected) = self.expected_count.take() {
                if self.yielded != expected {
                    return Err(self.corrupt(format!(
                        "the statistics count {expected} messages on the channels read, but the file holds {}",
                        self.yielded
                    )));
                }
            }
            return Ok(false);
        };
        self.current = Some(i);
        self.yielded += 1;
        Ok(true)
    }

    /// The message [`advance`](Self::advance) moved to (`None` before the
    /// first call and at the end).
    pub fn current(&self) -> Option<MessageRef<'_>> {
        let cursor = self.loaded.get(self.current?)?;
        let e = cursor.head()?;
        Some(MessageRef {
            channel: e.channel,
            log_time: e.log_time,
            data: cursor.content.get(e.start..e.end)?,
        })
    }

    /// [`advance`](Self::advance), then [`current`](Self::current).
    ///
    /// # Errors
    /// As [`advance`](Self::advance).
    pub fn next_message(&mut self) -> Result<Option<MessageRef<'_>>, ReplayError> {
        if self.advance()? {
            Ok(self.current())
        } else {
            Ok(None)
        }
    }

    fn corrupt(&self, reason: String) -> ReplayError {
        ReplayError::Corrupt {
            path: self.path.clone(),
            reason,
        }
    }

    fn io(&self, source: std::io::Error) -> ReplayError {
        ReplayError::Io {
            path: self.path.clone(),
            source,
        }
    }

    /// Loads chunks until the earliest pending message is known: every chunk
    /// that starts no later than the earliest loaded head (indexed), or the
    /// next unit with messages (linear).
    fn fill(&mut self) -> Result<(), ReplayError> {
        match self.layout.clone() {
            Layout::Indexed(chunks) => loop {
                let earliest = self
                    .loaded
                    .iter()
                    .filter_map(|c| c.head().map(|e| e.log_time))
                    .min();
                let Some(index) = chunks.get(self.next_chunk) else {
                    return Ok(());
                };
                if earliest.is_some_and(|t| index.message_start_time > t) {
                    return Ok(());
                }
                self.next_chunk += 1;
                if let Some(cursor) = self.load_indexed(index)? {
                    self.loaded.push(cursor);
                }
            },
            Layout::Linear => {
                while self.loaded.is_empty() && !self.done {
                    if let Some(cursor) = self.load_linear()? {
                        self.loaded.push(cursor);
                    }
                }
                Ok(())
            }
        }
    }

    fn load_indexed(&mut self, index: &ChunkIndex) -> Result<Option<ChunkCursor>, ReplayError> {
        if let Some(filter) = &self.filter {
            // A writer that omits message indexes leaves the map empty: load those chunks.
            let offsets = &index.message_index_offsets;
            if !offsets.is_empty() && !offsets.keys().any(|c| filter.contains(c)) {
                return Ok(None);
            }
        }
        let offset = index.chunk_start_offset;
        let record = read_range(self.reader.get_mut(), offset, index.chunk_length)
            .map_err(|e| self.io(e))?;
        if record.len() < RECORD_PREFIX_LEN
            || record[0] != op::CHUNK
            || le_u64(&record[1..9]) != index.chunk_length - RECORD_PREFIX_LEN as u64
        {
            return Err(self.corrupt(format!(
                "the chunk index points at byte {offset}, which holds no chunk of the indexed length"
            )));
        }
        self.chunk_cursor(offset, &record[RECORD_PREFIX_LEN..])
            .map(Some)
    }

    /// Decompresses the chunk record `body` (found at file offset `offset`)
    /// and lists its messages.
    fn chunk_cursor(&mut self, offset: u64, body: &[u8]) -> Result<ChunkCursor, ReplayError> {
        let (header, data) = match mcap::parse_record(op::CHUNK, body) {
            Ok(Record::Chunk { header, data }) => (header, data),
            Ok(_) => return Err(self.corrupt(format!("no chunk at byte {offset}"))),
            Err(e) => return Err(self.corrupt(format!("chunk at byte {offset}: {e}"))),
        };
        let content = crate::record::chunk_content(&header, &data)
            .map_err(|e| self.corrupt(format!("chunk at byte {offset}: {}", with_source(&e))))?
            .into_owned();
        let mut entries = Vec::new();
        let filter = self.filter.as_ref();
        let known = self.known_channels.as_ref();
        let mut survey = self.survey.take();
        let mut unknown_channel = None;
        let walked = for_each_record(&content, |at, opcode, record| {
            match opcode {
                op::MESSAGE => {
                    let Some(entry) = message_entry(at, record) else {
                        return Err(format!("short message record at chunk byte {at}"));
                    };
                    if known.is_some_and(|k| !k.contains(&entry.channel)) {
                        unknown_channel.get_or_insert(entry.channel);
                    } else if filter.is_none_or(|f| f.contains(&entry.channel)) {
                        entries.push(entry);
                    }
                }
                op::SCHEMA | op::CHANNEL | op::METADATA => {
                    if let Some(survey) = survey.as_mut() {
                        let record = mcap::parse_record(opcode, record)
                            .map_err(|e| format!("record at chunk byte {at}: {e}"))?;
                        survey.record(record);
                    }
                }
                _ => {}
            }
            Ok(())
        });
        self.survey = survey;
        match walked {
            Ok(()) => {}
            Err(RecordsError::Overrun { offset: at }) => {
                return Err(self.corrupt(format!(
                    "chunk at byte {offset}: the record at chunk byte {at} overruns the chunk"
                )))
            }
            Err(RecordsError::Inner(reason)) => {
                return Err(self.corrupt(format!("chunk at byte {offset}: {reason}")))
            }
        }
        if let Some(channel) = unknown_channel {
            return Err(self.corrupt(format!(
                "chunk at byte {offset} holds a message on channel {channel}, which the file does not declare"
            )));
        }
        entries.sort_by_key(|e| e.log_time);
        Ok(ChunkCursor {
            content,
            entries,
            next: 0,
        })
    }

    /// Reads the next top-level record of the data section; a chunk or a
    /// message becomes a cursor (if it holds wanted messages).
    fn load_linear(&mut self) -> Result<Option<ChunkCursor>, ReplayError> {
        let at = self.position;
        if at >= self.data_end {
            self.done = true;
            return Ok(None);
        }
        let mut prefix = [0u8; RECORD_PREFIX_LEN];
        if self.data_end - at < RECORD_PREFIX_LEN as u64 {
            return Err(self.corrupt(format!("the record at byte {at} overruns the data section")));
        }
        self.reader
            .read_exact(&mut prefix)
            .map_err(|e| self.io(e))?;
        let opcode = prefix[0];
        let length = le_u64(&prefix[1..]);
        let body_start = at + RECORD_PREFIX_LEN as u64;
        let end = body_start
            .checked_add(length)
            .filter(|&end| end <= self.data_end)
            .ok_or_else(|| {
                self.corrupt(format!(
                    "the record at byte {at} (opcode {opcode:#04x}, {length} bytes) overruns the data section"
                ))
            })?;
        self.position = end;
        let wanted = matches!(opcode, op::CHUNK | op::MESSAGE)
            || (self.survey.is_some() && matches!(opcode, op::SCHEMA | op::CHANNEL | op::METADATA));
        if opcode == op::DATA_END || opcode == op::FOOTER {
            self.done = true;
            return Ok(None);
        }
        if !wanted {
            self.reader
                .seek_relative(length as i64)
                .map_err(|e| self.io(e))?;
            return Ok(None);
        }
        // `length` fits in the file, so this allocation is bounded by its size.
        let mut body = vec![0u8; length as usize];
        self.reader.read_exact(&mut body).map_err(|e| self.io(e))?;
        match opcode {
            op::CHUNK => {
                let cursor = self.chunk_cursor(at, &body)?;
                if let Some(survey) = self.survey.as_mut() {
                    let times = cursor.entries.iter().map(|e| e.log_time);
                    survey.chunks.push(ChunkIndex {
                        message_start_time: times.clone().min().unwrap_or(0),
                        message_end_time: times.max().unwrap_or(0),
                        chunk_start_offset: at,
                        chunk_length: RECORD_PREFIX_LEN as u64 + length,
                        message_index_offsets: BTreeMap::new(),
                        message_index_length: 0,
                        compression: String::new(),
                        compressed_size: 0,
                        uncompressed_size: 0,
                    });
                }
                Ok(Some(cursor))
            }
            op::MESSAGE => {
                let Some(entry) = message_entry(0, &body) else {
                    return Err(self.corrupt(format!("short message record at byte {at}")));
                };
                if self
                    .known_channels
                    .as_ref()
                    .is_some_and(|k| !k.contains(&entry.channel))
                {
                    return Err(self.corrupt(format!(
                        "the message at byte {at} is on channel {}, which the file does not declare",
                        entry.channel
                    )));
                }
                if let Some(survey) = self.survey.as_mut() {
                    survey.loose += 1;
                }
                if self
                    .filter
                    .as_ref()
                    .is_some_and(|f| !f.contains(&entry.channel))
                {
                    return Ok(None);
                }
                let entry = Entry {
                    start: entry.start - RECORD_PREFIX_LEN,
                    end: entry.end - RECORD_PREFIX_LEN,
                    ..entry
                };
                Ok(Some(ChunkCursor {
                    content: body,
                    entries: vec![entry],
                    next: 0,
                }))
            }
            _ => {
                let record = mcap::parse_record(opcode, &body)
                    .map_err(|e| self.corrupt(format!("record at byte {at}: {e}")))?;
                if let Some(survey) = self.survey.as_mut() {
                    survey.record(record);
                }
                Ok(None)
            }
        }
    }
}

/// A message record's entry, `body` being the record body that starts
/// [`RECORD_PREFIX_LEN`] bytes after `record_at` in its buffer.
fn message_entry(record_at: usize, body: &[u8]) -> Option<Entry> {
    if body.len() < MESSAGE_HEADER_LEN {
        return None;
    }
    let start = record_at + RECORD_PREFIX_LEN;
    Some(Entry {
        channel: u16::from_le_bytes([body[0], body[1]]),
        log_time: le_u64(&body[6..14]),
        start: start + MESSAGE_HEADER_LEN,
        end: start + body.len(),
    })
}

/// Why [`for_each_record`] stopped.
enum RecordsError<E> {
    /// The record at this offset claims more bytes than are left.
    Overrun { offset: usize },
    /// The callback's error.
    Inner(E),
}

/// Calls `f(offset, opcode, body)` for every record of `buf` (records laid
/// end to end, no magic), checking each length against the bytes left.
fn for_each_record<E>(
    buf: &[u8],
    mut f: impl FnMut(usize, u8, &[u8]) -> Result<(), E>,
) -> Result<(), RecordsError<E>> {
    let mut at = 0usize;
    while at < buf.len() {
        let overrun = RecordsError::Overrun { offset: at };
        let Some(prefix) = buf.get(at..at + RECORD_PREFIX_LEN) else {
            return Err(overrun);
        };
        let length = usize::try_from(le_u64(&prefix[1..]))
            .map_err(|_| RecordsError::Overrun { offset: at })?;
        let start = at + RECORD_PREFIX_LEN;
        let Some(body) = start
            .checked_add(length)
            .and_then(|end| buf.get(start..end))
        else {
            return Err(overrun);
        };
        f(at, prefix[0], body).map_err(RecordsError::Inner)?;
        at = start + length;
    }
    Ok(())
}

/// The MCAP header's `library` (empty if the first record is no header).
fn read_library(file: &mut File) -> std::io::Result<String> {
    file.seek(SeekFrom::Start(MAGIC_LEN))?;
    let mut prefix = [0u8; RECORD_PREFIX_LEN];
    if read_up_to(file, &mut prefix)? < RECORD_PREFIX_LEN || prefix[0] != op::HEADER {
        return Ok(String::new());
    }
    // A header holds two short strings; anything longer is not worth reading.
    let length = le_u64(&prefix[1..]).min(64 * 1024) as usize;
    let mut body = vec![0u8; length];
    let n = read_up_to(file, &mut body)?;
    match mcap::parse_record(op::HEADER, &body[..n]) {
        Ok(Record::Header(h)) => Ok(h.library),
        _ => Ok(String::new()),
    }
}

/// An mcap error with its cause (its `Io` variant alone says only "I/O error").
fn with_source(e: &mcap::McapError) -> String {
    match std::error::Error::source(e) {
        Some(source) => format!("{e}: {source}"),
        None => e.to_string(),
    }
}

/// `length` bytes from `offset` (the caller has checked they are in the file).
fn read_range(file: &mut File, offset: u64, length: u64) -> std::io::Result<Vec<u8>> {
    file.seek(SeekFrom::Start(offset))?;
    let mut buf = Vec::new();
    file.take(length).read_to_end(&mut buf)?;
    if buf.len() as u64 != length {
        return Err(std::io::Error::new(
            std::io::ErrorKind::UnexpectedEof,
            format!("the file ends inside bytes {offset}..+{length}"),
        ));
    }
    Ok(buf)
}

/// Reads until `buf` is full or the file ends; the number of bytes read.
fn read_up_to(file: &mut File, buf: &mut [u8]) -> std::io::Result<usize> {
    let mut filled = 0;
    while filled < buf.len() {
        match file.read(&mut buf[filled..])? {
            0 => break,
            n => filled += n,
        }
    }
    Ok(filled)
}

fn le_u64(b: &[u8]) -> u64 {
    let mut a = [0u8; 8];
    a.copy_from_slice(&b[..8]);
    u64::from_le_bytes(a)
}

fn le_u32(b: &[u8]) -> u32 {
    let mut a = [0u8; 4];
    a.copy_from_slice(&b[..4]);
    u32::from_le_bytes(a)
}
