//! [`Recording`]: an MCAP file opened for reading — header, schemas,
//! channels, counts, time span, metadata and attachments — from its summary
//! section when that is sound, from one pass over its data section when it
//! is missing or damaged.
//!
//! The summary section is parsed by the mcap crate's sans-I/O
//! [`SummaryReader`], fed from memory after its bytes are read whole (their
//! extent is checked against the file size) and their CRC is checked; every
//! index it yields (chunks, metadata, attachments) is checked to lie inside
//! the data section before it is used. The summary is only an index of the
//! data: if any of that fails, the data section is read instead.

use std::collections::{BTreeMap, BTreeSet};
use std::fs::File;
use std::io::{BufReader, Read, Seek, SeekFrom};
use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::contents::{Attachment, AttachmentInfo, ChannelInfo, Header, IndexSource, SchemaRecord};
use super::records::{le_u32, le_u64, read_range, read_up_to, RECORD_PREFIX_LEN};
use super::stream::{Layout, MessageStream, StreamPlan};
use super::ReadError;
use mcap::records::{op, ChunkIndex, Record};
use mcap::sans_io::{SummaryReadEvent, SummaryReader, SummaryReaderOptions};
use mcap::{McapError, Summary, MAGIC};

/// Length of the footer record: opcode, record length, `summary_start`,
/// `summary_offset_start`, `summary_crc` \[bytes\].
const FOOTER_RECORD_LEN: u64 = 1 + 8 + 8 + 8 + 4;
/// Length of the magic at either end of the file \[bytes\].
const MAGIC_LEN: u64 = MAGIC.len() as u64;
/// The footer bytes the summary CRC covers: all but the CRC field.
const FOOTER_CRC_COVERED: usize = 1 + 8 + 8 + 8;

/// An MCAP file opened for streaming: what its summary (or a first pass)
/// says, without the messages.
#[derive(Debug, Clone)]
pub struct Recording {
    path: PathBuf,
    /// End of the data section: the summary start, or the footer \[byte offset\].
    data_end: u64,
    header: Header,
    schemas: BTreeMap<u16, SchemaRecord>,
    channels: BTreeMap<u16, ChannelInfo>,
    metadata: BTreeMap<String, BTreeMap<String, String>>,
    attachments: Vec<AttachmentInfo>,
    /// Where each attachment's record is: (offset, length) \[bytes\].
    attachment_places: Vec<(u64, u64)>,
    message_count: u64,
    time_ns: Option<(u64, u64)>,
    index: IndexSource,
    layout: Layout,
    /// The first loose message out of log-time order (channel, log time):
    /// such a file cannot be streamed in order.
    disorder: Option<(u16, u64)>,
}

/// What a sound summary section gives.
struct Indexed {
    schemas: BTreeMap<u16, SchemaRecord>,
    channels: BTreeMap<u16, ChannelInfo>,
    metadata: BTreeMap<String, BTreeMap<String, String>>,
    attachments: Vec<(AttachmentInfo, (u64, u64))>,
    message_count: u64,
    time_ns: Option<(u64, u64)>,
    chunks: Vec<ChunkIndex>,
}

impl Recording {
    /// Opens `path` and reads its summary (or, without a sound one, scans
    /// its data section once).
    ///
    /// # Errors
    /// [`ReadError::Open`], [`ReadError::Io`], [`ReadError::NotRegular`],
    /// [`ReadError::NotMcap`], [`ReadError::Truncated`] or
    /// [`ReadError::Corrupt`].
    pub fn open(path: &Path) -> Result<Self, ReadError> {
        let io = |source| ReadError::Io {
            path: path.to_path_buf(),
            source,
        };
        let mut file = File::open(path).map_err(|source| ReadError::Open {
            path: path.to_path_buf(),
            source,
        })?;
        let meta = file.metadata().map_err(io)?;
        if !meta.is_file() {
            return Err(ReadError::NotRegular {
                path: path.to_path_buf(),
            });
        }
        let size = meta.len();
        let mut head = [0u8; MAGIC.len()];
        let head_len = read_up_to(&mut file, &mut head).map_err(io)?;
        if head_len < MAGIC.len() || head != MAGIC {
            return Err(ReadError::NotMcap {
                path: path.to_path_buf(),
            });
        }
        let truncated = || ReadError::Truncated {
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
        let mut recording = Recording {
            path: path.to_path_buf(),
            data_end: footer_start,
            header: read_header(&mut file).map_err(io)?,
            schemas: BTreeMap::new(),
            channels: BTreeMap::new(),
            metadata: BTreeMap::new(),
            attachments: Vec::new(),
            attachment_places: Vec::new(),
            message_count: 0,
            time_ns: None,
            index: IndexSource::LinearScan,
            layout: Layout::Linear,
            disorder: None,
        };
        let summary_start = le_u64(&tail[9..17]);
        if let Some(indexed) = recording.read_summary(&mut file, &tail, summary_start) {
            recording.data_end = summary_start;
            recording.schemas = indexed.schemas;
            recording.channels = indexed.channels;
            recording.metadata = indexed.metadata;
            (recording.attachments, recording.attachment_places) =
                indexed.attachments.into_iter().unzip();
            recording.message_count = indexed.message_count;
            recording.time_ns = indexed.time_ns;
            recording.index = IndexSource::Summary;
            recording.layout = Layout::Indexed(Arc::new(indexed.chunks));
            return Ok(recording);
        }
        recording.survey()?;
        Ok(recording)
    }

    /// The file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The MCAP header's `library` field (the writer).
    pub fn library(&self) -> &str {
        &self.header.library
    }

    /// The MCAP header (empty fields if the file's first record is none).
    pub fn header(&self) -> &Header {
        &self.header
    }

    /// Where the figures came from: the summary section or a linear scan.
    pub fn index(&self) -> IndexSource {
        self.index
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

    /// Attachments, in file order.
    pub fn attachments(&self) -> &[AttachmentInfo] {
        &self.attachments
    }

    /// Messages on all channels.
    pub fn message_count(&self) -> u64 {
        self.message_count
    }

    /// Earliest and latest message log time \[ns\], if any message.
    pub fn time_span_ns(&self) -> Option<(u64, u64)> {
        self.time_ns
    }

    /// A stream of the messages on `channels` (every channel if `None`) in
    /// log-time order; messages with equal log times keep their file order.
    ///
    /// # Errors
    /// [`ReadError::Order`] for an unchunked file whose messages are out of
    /// log-time order; [`ReadError::Io`] if the file cannot be opened again.
    pub fn messages(&self, channels: Option<BTreeSet<u16>>) -> Result<MessageStream, ReadError> {
        if let Some((channel, log_time_ns)) = self.disorder {
            return Err(ReadError::Order {
                path: self.path.clone(),
                topic: self
                    .channels
                    .get(&channel)
                    .map_or_else(|| format!("channel {channel}"), |c| c.topic.clone()),
                log_time_ns,
            });
        }
        self.stream(channels, false)
    }

    /// The data of the latest message on `channel` (by log time, then file
    /// order), reading only the chunks that hold the channel; `None` if it
    /// has no message. Works on files that [`messages`](Self::messages)
    /// refuses for their order.
    ///
    /// # Errors
    /// As [`MessageStream::advance`].
    pub fn last_message(&self, channel: u16) -> Result<Option<Vec<u8>>, ReadError> {
        let mut stream = self.stream(Some(BTreeSet::from([channel])), false)?;
        let mut last: Option<(u64, Vec<u8>)> = None;
        while let Some(m) = stream.next_message()? {
            if last.as_ref().is_none_or(|(t, _)| m.log_time >= *t) {
                last = Some((m.log_time, m.data.to_vec()));
            }
        }
        Ok(last.map(|(_, data)| data))
    }

    /// Every attachment with its data, in file order.
    ///
    /// # Errors
    /// [`ReadError::Io`], or [`ReadError::Corrupt`] if an attachment's place
    /// holds no attachment record.
    pub fn attachment_data(&self) -> Result<Vec<Attachment>, ReadError> {
        let mut file = File::open(&self.path).map_err(|source| self.io(source))?;
        let mut out = Vec::with_capacity(self.attachment_places.len());
        for &(offset, length) in &self.attachment_places {
            let record = read_range(&mut file, offset, length).map_err(|e| self.io(e))?;
            let not_attachment = || {
                self.corrupt(format!(
                    "the attachment index points at byte {offset}, which holds no attachment record"
                ))
            };
            if record.first() != Some(&op::ATTACHMENT) {
                return Err(not_attachment());
            }
            match mcap::parse_record(op::ATTACHMENT, &record[RECORD_PREFIX_LEN..]) {
                Ok(Record::Attachment { header, data, .. }) => out.push(Attachment {
                    name: header.name,
                    media_type: header.media_type,
                    data: data.into_owned(),
                }),
                _ => return Err(not_attachment()),
            }
        }
        Ok(out)
    }

    fn stream(
        &self,
        channels: Option<BTreeSet<u16>>,
        survey: bool,
    ) -> Result<MessageStream, ReadError> {
        let file = File::open(&self.path).map_err(|source| self.io(source))?;
        let mut reader = BufReader::new(file);
        reader
            .seek(SeekFrom::Start(MAGIC_LEN))
            .map_err(|e| self.io(e))?;
        let expected_count = (!survey).then(|| match &channels {
            None => self.message_count,
            Some(set) => set
                .iter()
                .filter_map(|id| self.channels.get(id))
                .map(|c| c.message_count)
                .sum(),
        });
        Ok(MessageStream::new(StreamPlan {
            path: self.path.clone(),
            reader,
            start: MAGIC_LEN,
            data_end: self.data_end,
            layout: self.layout.clone(),
            known_channels: (!survey).then(|| self.channels.keys().copied().collect()),
            expected_count,
            filter: channels,
            survey,
        }))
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

    /// What the summary section says, if the file has one that is sound
    /// and enough to stream by (statistics, channels, a chunk index for the
    /// messages); `None` sends the caller to the data section.
    fn read_summary(&self, file: &mut File, tail: &[u8], summary_start: u64) -> Option<Indexed> {
        let footer_start = self.data_end;
        if !(MAGIC_LEN..=footer_start).contains(&summary_start) {
            return None;
        }
        let size = footer_start + tail.len() as u64;
        // The summary section, footer and end magic: bounded by the file size.
        let section = read_range(file, summary_start, size - summary_start).ok()?;
        let summary_len = (footer_start - summary_start) as usize;
        let summary_crc = le_u32(&tail[25..29]);
        if summary_crc != 0 {
            let mut hasher = crc32fast::Hasher::new();
            hasher.update(&section[..summary_len]);
            hasher.update(&tail[..FOOTER_CRC_COVERED]);
            if hasher.finalize() != summary_crc {
                return None;
            }
        }
        let summary = parse_summary(&section, summary_start, size).ok()??;
        let data_end = summary_start;
        let stats = summary.stats.as_ref()?;
        if stats.message_count > 0
            && (summary.channels.is_empty() || summary.chunk_indexes.is_empty())
        {
            return None;
        }
        let inside = |offset: u64, length: u64| inside_data(offset, length, data_end);
        let mut chunks = summary.chunk_indexes.clone();
        if !chunks
            .iter()
            .all(|c| inside(c.chunk_start_offset, c.chunk_length))
        {
            return None;
        }
        chunks.sort_by_key(|c| (c.message_start_time, c.chunk_start_offset));
        let mut metadata = BTreeMap::new();
        for index in &summary.metadata_indexes {
            if !inside(index.offset, index.length) {
                return None;
            }
            let (name, entries) = read_metadata(file, index.offset, index.length)?;
            metadata.insert(name, entries);
        }
        let mut attachments = Vec::with_capacity(summary.attachment_indexes.len());
        for a in &summary.attachment_indexes {
            if !inside(a.offset, a.length) {
                return None;
            }
            let info = AttachmentInfo {
                name: a.name.clone(),
                media_type: a.media_type.clone(),
                size_bytes: a.data_size,
            };
            attachments.push((info, (a.offset, a.length)));
        }
        Some(Indexed {
            schemas: summary_schemas(&summary),
            channels: summary_channels(&summary, &stats.channel_message_counts)?,
            metadata,
            attachments,
            message_count: stats.message_count,
            time_ns: (stats.message_count > 0)
                .then_some((stats.message_start_time, stats.message_end_time)),
            chunks,
        })
    }

    /// The linear pass: schemas, channels, metadata, attachments, counts and
    /// the time span from every record. Chunks are indexed on the way, so a
    /// file whose messages all sit in chunks is then streamed by that index
    /// in log-time order, whatever the order of its chunks; loose messages
    /// (an unchunked file) are streamed in file order and must therefore be
    /// in log-time order.
    fn survey(&mut self) -> Result<(), ReadError> {
        let mut stream = self.stream(None, true)?;
        let mut last = 0u64;
        let mut disorder: Option<(u16, u64)> = None;
        let mut counts: BTreeMap<u16, u64> = BTreeMap::new();
        let mut span: Option<(u64, u64)> = None;
        while let Some(m) = stream.next_message()? {
            let (channel, t) = (m.channel, m.log_time);
            if t < last && disorder.is_none() {
                disorder = Some((channel, t));
            }
            last = last.max(t);
            span = Some(span.map_or((t, t), |(s, e)| (s.min(t), e.max(t))));
            *counts.entry(channel).or_insert(0) += 1;
        }
        let survey = stream.take_survey();
        self.schemas = survey.schemas;
        self.channels = survey.channels;
        self.metadata = survey.metadata;
        (self.attachments, self.attachment_places) = survey.attachments.into_iter().unzip();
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
        self.time_ns = span;
        if survey.loose == 0 {
            let mut chunks = survey.chunks;
            chunks.sort_by_key(|c| (c.message_start_time, c.chunk_start_offset));
            self.layout = Layout::Indexed(Arc::new(chunks));
        } else {
            self.disorder = disorder;
        }
        Ok(())
    }
}

/// Whether the record at `offset` of `length` bytes lies inside the data
/// section, which ends at `data_end`.
fn inside_data(offset: u64, length: u64, data_end: u64) -> bool {
    offset >= MAGIC_LEN
        && length >= RECORD_PREFIX_LEN as u64
        && offset
            .checked_add(length)
            .is_some_and(|end| end <= data_end)
}

/// The schema records of a summary.
fn summary_schemas(summary: &Summary) -> BTreeMap<u16, SchemaRecord> {
    summary
        .schemas
        .iter()
        .map(|(&id, s)| {
            let record = SchemaRecord {
                name: s.name.clone(),
                encoding: s.encoding.clone(),
                data: s.data.to_vec(),
            };
            (id, record)
        })
        .collect()
}

/// The channels of a summary with the statistics' message counts; `None`
/// if the statistics count messages on a channel the summary lacks.
fn summary_channels(
    summary: &Summary,
    counts: &BTreeMap<u16, u64>,
) -> Option<BTreeMap<u16, ChannelInfo>> {
    let mut channels: BTreeMap<u16, ChannelInfo> = summary
        .channels
        .iter()
        .map(|(&id, c)| {
            let info = ChannelInfo {
                id,
                topic: c.topic.clone(),
                schema_id: c.schema.as_ref().map_or(0, |s| s.id),
                message_encoding: c.message_encoding.clone(),
                message_count: 0,
            };
            (id, info)
        })
        .collect();
    for (id, &count) in counts {
        match channels.get_mut(id) {
            Some(channel) => channel.message_count = count,
            None if count == 0 => {}
            None => return None,
        }
    }
    Some(channels)
}

/// The metadata record a metadata index points at (name, entries); `None`
/// if the place holds no metadata record.
fn read_metadata(
    file: &mut File,
    offset: u64,
    length: u64,
) -> Option<(String, BTreeMap<String, String>)> {
    let record = read_range(file, offset, length).ok()?;
    if record[0] != op::METADATA {
        return None;
    }
    match mcap::parse_record(op::METADATA, &record[RECORD_PREFIX_LEN..]) {
        Ok(Record::Metadata(m)) => Some((m.name, m.metadata)),
        _ => None,
    }
}

/// The summary of a file of `file_size` bytes through mcap's sans-I/O
/// [`SummaryReader`], fed from `section`: the file's bytes from `start` to
/// its end. Requests outside `section` are refused.
fn parse_summary(section: &[u8], start: u64, file_size: u64) -> Result<Option<Summary>, McapError> {
    let mut reader =
        SummaryReader::new_with_options(SummaryReaderOptions::default().with_file_size(file_size));
    let mut pos = start;
    while let Some(event) = reader.next_event() {
        match event? {
            SummaryReadEvent::ReadRequest(n) => {
                let at = usize::try_from(pos - start).map_err(|_| McapError::BadIndex)?;
                let left = section.get(at..).unwrap_or_default();
                let k = n.min(left.len());
                if k == 0 {
                    return Err(McapError::UnexpectedEof);
                }
                reader.insert(k).copy_from_slice(&left[..k]);
                reader.notify_read(k);
                pos += k as u64;
            }
            SummaryReadEvent::SeekRequest(SeekFrom::Start(to)) if to >= start => {
                pos = to;
                reader.notify_seeked(to);
            }
            SummaryReadEvent::SeekRequest(_) => return Err(McapError::BadIndex),
        }
    }
    Ok(reader.finish())
}

/// The MCAP header record (empty fields if the first record is no header).
fn read_header(file: &mut File) -> std::io::Result<Header> {
    file.seek(SeekFrom::Start(MAGIC_LEN))?;
    let mut prefix = [0u8; RECORD_PREFIX_LEN];
    if read_up_to(file, &mut prefix)? < RECORD_PREFIX_LEN || prefix[0] != op::HEADER {
        return Ok(Header::default());
    }
    // A header holds two short strings; anything longer is not worth reading.
    let length = le_u64(&prefix[1..]).min(64 * 1024) as usize;
    let mut body = vec![0u8; length];
    let n = read_up_to(file, &mut body)?;
    match mcap::parse_record(op::HEADER, &body[..n]) {
        Ok(Record::Header(h)) => Ok(Header {
            library: h.library,
            profile: h.profile,
        }),
        _ => Ok(Header::default()),
    }
}
