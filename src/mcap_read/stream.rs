//! [`MessageStream`]: the messages of a [`Recording`](super::Recording) in
//! log-time order, one chunk in memory at a time (those whose time ranges
//! overlap, for a writer that does not write in time order).
//!
//! Indexed files stream by their chunk index, chunks loaded in order of
//! their first log time and merged; files without one are read record by
//! record in file order (loose messages must then be in log-time order,
//! which [`Recording::messages`](super::Recording::messages) checks). Every
//! record length is checked against the space left and every chunk goes
//! through [`chunk_content`].

use std::collections::{BTreeMap, BTreeSet};
use std::fs::File;
use std::io::{BufReader, Read};
use std::path::PathBuf;
use std::sync::Arc;

use mcap::records::{op, ChunkIndex, Record};

use super::contents::{AttachmentInfo, ChannelInfo, SchemaRecord};
use super::records::{
    chunk_content, for_each_record, le_u64, read_range, with_source, RecordsError,
    RECORD_PREFIX_LEN,
};
use super::ReadError;

/// A message record's fixed header: channel id (2), sequence (4), log time
/// (8), publish time (8) \[bytes\].
const MESSAGE_HEADER_LEN: usize = 2 + 4 + 8 + 8;

/// How the messages of a file are reached.
#[derive(Debug, Clone)]
pub(super) enum Layout {
    /// Through the chunk index, sorted by (first log time, file offset).
    Indexed(Arc<Vec<ChunkIndex>>),
    /// By reading the data section in file order.
    Linear,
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

/// What a linear pass collects besides messages.
#[derive(Debug, Default)]
pub(super) struct Survey {
    pub schemas: BTreeMap<u16, SchemaRecord>,
    pub channels: BTreeMap<u16, ChannelInfo>,
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    /// Attachments and where their records are (offset, length) \[bytes\].
    pub attachments: Vec<(AttachmentInfo, (u64, u64))>,
    /// An index of the chunks met (message index offsets unknown: empty).
    pub chunks: Vec<ChunkIndex>,
    /// Messages outside any chunk.
    pub loose: u64,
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

/// The messages of a [`Recording`](super::Recording) in log-time order (see
/// [`Recording::messages`](super::Recording::messages)). Call
/// [`next_message`](Self::next_message) until it returns `None`.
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

/// What a [`MessageStream`] is opened with.
pub(super) struct StreamPlan {
    pub path: PathBuf,
    /// The file, positioned just after the start magic.
    pub reader: BufReader<File>,
    pub start: u64,
    pub data_end: u64,
    pub layout: Layout,
    pub known_channels: Option<BTreeSet<u16>>,
    pub expected_count: Option<u64>,
    pub filter: Option<BTreeSet<u16>>,
    /// Collect schemas, channels, metadata, attachments and chunks on the way.
    pub survey: bool,
}

impl MessageStream {
    pub(super) fn new(plan: StreamPlan) -> Self {
        MessageStream {
            path: plan.path,
            reader: plan.reader,
            data_end: plan.data_end,
            layout: plan.layout,
            known_channels: plan.known_channels,
            expected_count: plan.expected_count,
            filter: plan.filter,
            next_chunk: 0,
            position: plan.start,
            done: false,
            loaded: Vec::new(),
            current: None,
            yielded: 0,
            survey: plan.survey.then(Survey::default),
        }
    }

    /// What the survey collected (empty if the stream was not surveying).
    pub(super) fn take_survey(&mut self) -> Survey {
        self.survey.take().unwrap_or_default()
    }

    /// Moves to the next message in log-time order; `false` at the end.
    /// The message is then [`current`](Self::current).
    ///
    /// # Errors
    /// [`ReadError::Corrupt`] for a damaged chunk or record, or a message
    /// count that disagrees with the statistics; [`ReadError::Io`] for a
    /// read failure.
    pub fn advance(&mut self) -> Result<bool, ReadError> {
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
    pub fn next_message(&mut self) -> Result<Option<MessageRef<'_>>, ReadError> {
        if self.advance()? {
            Ok(self.current())
        } else {
            Ok(None)
        }
    }

    fn corrupt(&self, reason: String) -> ReadError {
        ReadError::Corrupt {
            path: self.path.clone(),
            reason,
        }
    }

    fn io(&self, source: std::io::Error) -> ReadError {
        ReadError::Io {
            path: self.path.clone(),
            source,
        }
    }

    /// Loads chunks until the earliest pending message is known: every chunk
    /// that starts no later than the earliest loaded head (indexed), or the
    /// next unit with messages (linear).
    fn fill(&mut self) -> Result<(), ReadError> {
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
                    self.keep(cursor);
                }
            },
            Layout::Linear => {
                while self.loaded.is_empty() && !self.done {
                    if let Some(cursor) = self.load_linear()? {
                        self.keep(cursor);
                    }
                }
                Ok(())
            }
        }
    }

    /// Keeps `cursor` if it holds a message to yield. A chunk with none (a
    /// writer's first chunk holds only schemas and channels; a filter may
    /// skip all of a chunk) must not stay loaded: the linear pass loads the
    /// next record only once nothing is loaded.
    fn keep(&mut self, cursor: ChunkCursor) {
        if cursor.head().is_some() {
            self.loaded.push(cursor);
        }
    }

    fn load_indexed(&mut self, index: &ChunkIndex) -> Result<Option<ChunkCursor>, ReadError> {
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
    fn chunk_cursor(&mut self, offset: u64, body: &[u8]) -> Result<ChunkCursor, ReadError> {
        let (header, data) = match mcap::parse_record(op::CHUNK, body) {
            Ok(Record::Chunk { header, data }) => (header, data),
            Ok(_) => return Err(self.corrupt(format!("no chunk at byte {offset}"))),
            Err(e) => return Err(self.corrupt(format!("chunk at byte {offset}: {e}"))),
        };
        let content = chunk_content(&header, &data)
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
    fn load_linear(&mut self) -> Result<Option<ChunkCursor>, ReadError> {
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
            || (self.survey.is_some()
                && matches!(
                    opcode,
                    op::SCHEMA | op::CHANNEL | op::METADATA | op::ATTACHMENT
                ));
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
            op::CHUNK => self.linear_chunk(at, &body).map(Some),
            op::MESSAGE => self.loose_message(at, body),
            _ => self.survey_record(at, opcode, &body).map(|()| None),
        }
    }

    /// The chunk record `body` at file offset `at`, as a cursor; the survey
    /// indexes it if it holds messages.
    fn linear_chunk(&mut self, at: u64, body: &[u8]) -> Result<ChunkCursor, ReadError> {
        let cursor = self.chunk_cursor(at, body)?;
        if let Some(survey) = self.survey.as_mut().filter(|_| cursor.head().is_some()) {
            let times = cursor.entries.iter().map(|e| e.log_time);
            survey.chunks.push(ChunkIndex {
                message_start_time: times.clone().min().unwrap_or(0),
                message_end_time: times.max().unwrap_or(0),
                chunk_start_offset: at,
                chunk_length: (RECORD_PREFIX_LEN + body.len()) as u64,
                message_index_offsets: BTreeMap::new(),
                message_index_length: 0,
                compression: String::new(),
                compressed_size: 0,
                uncompressed_size: 0,
            });
        }
        Ok(cursor)
    }

    /// The message record `body` at file offset `at`, outside any chunk, as
    /// a cursor of its own (`None` if the filter skips its channel).
    fn loose_message(&mut self, at: u64, body: Vec<u8>) -> Result<Option<ChunkCursor>, ReadError> {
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

    /// A schema, channel, metadata or attachment record `body` at file
    /// offset `at`, parsed for the survey.
    fn survey_record(&mut self, at: u64, opcode: u8, body: &[u8]) -> Result<(), ReadError> {
        let record = mcap::parse_record(opcode, body)
            .map_err(|e| self.corrupt(format!("record at byte {at}: {e}")))?;
        if let Some(survey) = self.survey.as_mut() {
            if let Record::Attachment { header, data, .. } = record {
                let info = AttachmentInfo {
                    name: header.name,
                    media_type: header.media_type,
                    size_bytes: data.len() as u64,
                };
                let place = (at, (RECORD_PREFIX_LEN + body.len()) as u64);
                survey.attachments.push((info, place));
            } else {
                survey.record(record);
            }
        }
        Ok(())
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
