//! Reading an MCAP file for [`inspect`](super::inspect()), streamed from
//! disk (one record in memory at a time; the summary path reads only the
//! summary section, the metadata records and the chunks holding
//! `/run/summary`) and robust against damaged input: every offset and length
//! taken from the file is checked against the file's size before use, chunks
//! are decompressed into buffers that grow with the real output, and chunk
//! CRCs are verified, so a bad file is an error, never a panic or an abort
//! on a huge allocation.

use std::borrow::Cow;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufReader, Read, Seek, SeekFrom};

use mcap::read::LinearReader;
use mcap::records::{op, Record};
use mcap::sans_io::{SummaryReadEvent, SummaryReader, SummaryReaderOptions};
use mcap::{McapError, Summary, MAGIC};

use super::topics::Topic;
use serde::Serialize;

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

/// One attachment of a recording.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct AttachmentInfo {
    /// Attachment name, e.g. `config.toml`.
    pub name: String,
    /// MIME type, e.g. `application/toml`.
    pub media_type: String,
    /// Size of the attached data \[bytes\].
    pub size_bytes: u64,
}

/// The `/run/summary` message found, still encoded.
pub(super) enum RunSummaryData {
    /// No `/run/summary` channel, or no message on it.
    Absent,
    /// The channel exists with this other schema name.
    WrongSchema(String),
    /// The encoded message.
    Message(Vec<u8>),
}

/// What either reading path collects.
pub(super) struct Contents {
    /// The MCAP header record, if the file starts with one.
    pub header: Option<mcap::records::Header>,
    /// Channels, sorted by topic.
    pub topics: Vec<TopicInfo>,
    /// Earliest and latest message log time [ns], if any message.
    pub time_ns: Option<(u64, u64)>,
    /// Metadata records, name → key → value (last record of a name wins).
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    /// Attachments in file order.
    pub attachments: Vec<AttachmentInfo>,
    /// The latest `/run/summary` message.
    pub run_summary: RunSummaryData,
}

/// A recording file opened for reading at offsets checked against its size.
pub(super) struct Source {
    file: File,
    /// File size [bytes].
    pub len: u64,
}

impl Source {
    /// Wraps an open regular file of `len` bytes.
    pub fn new(file: File, len: u64) -> Self {
        Self { file, len }
    }

    /// `length` bytes at `offset`, or [`McapError::BadIndex`] if that is not
    /// inside the file (checked before anything is allocated).
    fn read_at(&mut self, offset: u64, length: u64) -> Result<Vec<u8>, McapError> {
        let end = offset.checked_add(length).ok_or(McapError::BadIndex)?;
        if end > self.len {
            return Err(McapError::BadIndex);
        }
        self.file.seek(SeekFrom::Start(offset))?;
        let mut out = Vec::new();
        (&mut self.file).take(length).read_to_end(&mut out)?;
        if out.len() as u64 != length {
            return Err(McapError::UnexpectedEof);
        }
        Ok(out)
    }

    /// The open file (for the magic checks).
    pub fn file_mut(&mut self) -> &mut File {
        &mut self.file
    }

    /// The summary section, read through mcap's sans-I/O summary reader
    /// (`None` if the file has none); requests beyond the file are refused.
    pub fn summary(&mut self) -> Result<Option<Summary>, McapError> {
        let mut reader = SummaryReader::new_with_options(
            SummaryReaderOptions::default().with_file_size(self.len),
        );
        while let Some(event) = reader.next_event() {
            match event? {
                SummaryReadEvent::ReadRequest(n) => {
                    if n as u64 > self.len {
                        return Err(McapError::BadIndex);
                    }
                    let read = self.file.read(reader.insert(n))?;
                    reader.notify_read(read);
                }
                SummaryReadEvent::SeekRequest(to) => {
                    let pos = self.file.seek(to)?;
                    reader.notify_seeked(pos);
                }
            }
        }
        Ok(reader.finish())
    }

    /// The MCAP header record, the first record after the magic.
    fn header(&mut self) -> Result<Option<mcap::records::Header>, McapError> {
        self.file.seek(SeekFrom::Start(MAGIC.len() as u64))?;
        let mut reader = BufReader::new(&mut self.file);
        match next_record(&mut reader, MAGIC.len() as u64, self.len) {
            Ok(Some((op::HEADER, body))) => match mcap::parse_record(op::HEADER, &body)? {
                Record::Header(header) => Ok(Some(header)),
                _ => Ok(None),
            },
            Ok(_) => Ok(None),
            Err(reason) => Err(McapError::Io(std::io::Error::other(reason))),
        }
    }
}

/// The next record at byte `at` of a stream (opcode and body), `None` at a
/// clean end of file, or why it cannot be read whole. The body's length is
/// checked against the bytes left in the file (`total`) before anything is
/// allocated.
pub(super) fn next_record(
    reader: &mut impl Read,
    at: u64,
    total: u64,
) -> Result<Option<(u8, Vec<u8>)>, String> {
    let mut head = [0u8; 9];
    let mut got = 0;
    while got < head.len() {
        match reader.read(&mut head[got..]) {
            Ok(0) => break,
            Ok(n) => got += n,
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(format!("cannot read byte {at}: {e}")),
        }
    }
    if got == 0 {
        return Ok(None);
    }
    if got < head.len() {
        return Err(format!("record cut short at byte {at}"));
    }
    let mut len = [0u8; 8];
    len.copy_from_slice(&head[1..]);
    let len = u64::from_le_bytes(len);
    let left = total.saturating_sub(at.saturating_add(9));
    if len > left {
        return Err(format!(
            "record cut short at byte {at} (it says {len} bytes, {left} are left)"
        ));
    }
    let mut body = Vec::new();
    reader
        .take(len)
        .read_to_end(&mut body)
        .map_err(|e| format!("cannot read byte {at}: {e}"))?;
    if (body.len() as u64) < len {
        return Err(format!("record cut short at byte {at}"));
    }
    Ok(Some((head[0], body)))
}

/// Figures from the summary section; only the `/run/summary` message is read
/// from the data section, through the chunk indexes.
pub(super) fn from_summary(src: &mut Source, summary: &Summary) -> Result<Contents, McapError> {
    let header = src.header()?;
    let stats = summary.stats.clone().unwrap_or_default();
    let mut topics: Vec<(u16, TopicInfo)> = summary
        .channels
        .iter()
        .map(|(&id, channel)| {
            let (schema_name, schema_encoding) = channel
                .schema
                .as_ref()
                .map(|s| (s.name.clone(), s.encoding.clone()))
                .unwrap_or_default();
            let info = TopicInfo {
                topic: channel.topic.clone(),
                schema_name,
                schema_encoding,
                message_encoding: channel.message_encoding.clone(),
                message_count: stats.channel_message_counts.get(&id).copied().unwrap_or(0),
            };
            (id, info)
        })
        .collect();
    topics.sort_by(|a, b| (&a.1.topic, a.0).cmp(&(&b.1.topic, b.0)));

    let mut metadata = BTreeMap::new();
    for index in &summary.metadata_indexes {
        let record = src.read_at(index.offset, index.length)?;
        match single_record(&record)? {
            Record::Metadata(record) => {
                metadata.insert(record.name, record.metadata);
            }
            _ => return Err(McapError::BadIndex),
        }
    }
    let attachments = summary
        .attachment_indexes
        .iter()
        .map(|a| AttachmentInfo {
            name: a.name.clone(),
            media_type: a.media_type.clone(),
            size_bytes: a.data_size,
        })
        .collect();

    let run_topic = Topic::RunSummary.name();
    let run_channel = topics.iter().find(|(_, t)| t.topic == run_topic);
    let run_summary = match run_channel {
        None => RunSummaryData::Absent,
        Some((_, t)) if t.schema_name != Topic::RunSummary.schema_name() => {
            RunSummaryData::WrongSchema(t.schema_name.clone())
        }
        Some((_, t)) if t.message_count == 0 => RunSummaryData::Absent,
        Some(&(id, _)) => match last_message_in_chunks(src, summary, id)? {
            Some(data) => RunSummaryData::Message(data),
            // Counted but not in any chunk (an unchunked file): scan for it.
            None => {
                linear_scan(src)
                    .map_err(|e| McapError::Io(std::io::Error::other(e)))?
                    .run_summary
            }
        },
    };
    Ok(Contents {
        header,
        time_ns: (stats.message_count > 0)
            .then_some((stats.message_start_time, stats.message_end_time)),
        topics: topics.into_iter().map(|(_, t)| t).collect(),
        metadata,
        attachments,
        run_summary,
    })
}

/// Data of the latest (by log time, then file order) message on `channel`,
/// read only from the chunks whose index says they hold that channel.
fn last_message_in_chunks(
    src: &mut Source,
    summary: &Summary,
    channel: u16,
) -> Result<Option<Vec<u8>>, McapError> {
    let mut last: Option<(u64, Vec<u8>)> = None;
    for index in &summary.chunk_indexes {
        if !index.message_index_offsets.contains_key(&channel) {
            continue;
        }
        let record = src.read_at(index.chunk_start_offset, index.chunk_length)?;
        // Skip the opcode (1 byte) and record length (8 bytes).
        let body = record.get(9..).ok_or(McapError::BadIndex)?;
        let Record::Chunk { header, data } = mcap::parse_record(op::CHUNK, body)? else {
            return Err(McapError::BadIndex);
        };
        let content = chunk_content(&header, &data)?;
        for record in LinearReader::sans_magic(&content) {
            if let Record::Message { header, data } = record? {
                if header.channel_id == channel
                    && last.as_ref().is_none_or(|(t, _)| header.log_time >= *t)
                {
                    last = Some((header.log_time, data.into_owned()));
                }
            }
        }
    }
    Ok(last.map(|(_, data)| data))
}

/// Figures from reading every record (chunks decompressed), streamed, checking the
/// file's structure as it goes.
pub(super) fn linear_scan(src: &mut Source) -> Result<Contents, String> {
    let mut scan = Scan::default();
    let start = MAGIC.len() as u64;
    src.file
        .seek(SeekFrom::Start(start))
        .map_err(|e| e.to_string())?;
    let total = src.len;
    let mut reader = BufReader::with_capacity(1 << 20, &mut src.file);
    let mut at = start;
    let bad = |at: u64| move |e: McapError| format!("record at byte {at}: {e}");
    while let Some((opcode, body)) = next_record(&mut reader, at, total)? {
        match mcap::parse_record(opcode, &body).map_err(bad(at))? {
            Record::Chunk { header, data } => {
                let content = chunk_content(&header, &data).map_err(bad(at))?;
                for inner in LinearReader::sans_magic(&content) {
                    scan.record(inner.map_err(bad(at))?).map_err(bad(at))?;
                }
            }
            Record::Footer(_) => break,
            other => scan.record(other).map_err(bad(at))?,
        }
        at += 9 + body.len() as u64;
    }
    Ok(scan.finish())
}

/// State of a [`linear_scan`].
#[derive(Default)]
struct Scan {
    header: Option<mcap::records::Header>,
    schemas: BTreeMap<u16, (String, String)>,
    channels: BTreeMap<u16, mcap::records::Channel>,
    counts: BTreeMap<u16, u64>,
    time_ns: Option<(u64, u64)>,
    metadata: BTreeMap<String, BTreeMap<String, String>>,
    attachments: Vec<AttachmentInfo>,
    /// Latest `/run/summary` message: (log time [ns], data).
    run_message: Option<(u64, Vec<u8>)>,
}

impl Scan {
    fn record(&mut self, record: Record<'_>) -> Result<(), McapError> {
        match record {
            Record::Header(h) => self.header = Some(h),
            Record::Schema { header, .. } => {
                self.schemas
                    .insert(header.id, (header.name, header.encoding));
            }
            Record::Channel(channel) => {
                self.channels.insert(channel.id, channel);
            }
            Record::Message { header, data } => {
                let Some(channel) = self.channels.get(&header.channel_id) else {
                    return Err(McapError::UnknownChannel(
                        header.sequence,
                        header.channel_id,
                    ));
                };
                *self.counts.entry(header.channel_id).or_insert(0) += 1;
                let t = header.log_time;
                self.time_ns = Some(self.time_ns.map_or((t, t), |(s, e)| (s.min(t), e.max(t))));
                if Topic::parse(&channel.topic) == Some(Topic::RunSummary)
                    && self.run_message.as_ref().is_none_or(|(last, _)| t >= *last)
                {
                    self.run_message = Some((t, data.into_owned()));
                }
            }
            Record::Metadata(m) => {
                self.metadata.insert(m.name, m.metadata);
            }
            Record::Attachment { header, data, .. } => self.attachments.push(AttachmentInfo {
                name: header.name,
                media_type: header.media_type,
                size_bytes: data.len() as u64,
            }),
            _ => {}
        }
        Ok(())
    }

    fn finish(self) -> Contents {
        let run_topic = Topic::RunSummary.name();
        let mut run_summary = RunSummaryData::Absent;
        let mut topics = Vec::with_capacity(self.channels.len());
        for (id, channel) in self.channels {
            let (schema_name, schema_encoding) = self
                .schemas
                .get(&channel.schema_id)
                .cloned()
                .unwrap_or_default();
            if channel.topic == run_topic && schema_name != Topic::RunSummary.schema_name() {
                run_summary = RunSummaryData::WrongSchema(schema_name.clone());
            }
            topics.push(TopicInfo {
                topic: channel.topic,
                schema_name,
                schema_encoding,
                message_encoding: channel.message_encoding,
                message_count: self.counts.get(&id).copied().unwrap_or(0),
            });
        }
        topics.sort_by(|a, b| a.topic.cmp(&b.topic));
        if let (RunSummaryData::Absent, Some((_, data))) = (&run_summary, self.run_message) {
            run_summary = RunSummaryData::Message(data);
        }
        Contents {
            header: self.header,
            topics,
            time_ns: self.time_ns,
            metadata: self.metadata,
            attachments: self.attachments,
            run_summary,
        }
    }
}

/// The uncompressed records of a chunk, CRC-checked when the writer stored
/// a CRC. Decompression grows its buffer with the real output (at most the
/// declared size + 1 byte), so a damaged size field yields an error instead
/// of a huge up-front allocation that would abort the process.
pub(crate) fn chunk_content<'a>(
    header: &mcap::records::ChunkHeader,
    data: &'a [u8],
) -> Result<Cow<'a, [u8]>, McapError> {
    let content: Cow<'a, [u8]> = match header.compression.as_str() {
        "" => Cow::Borrowed(data),
        "zstd" => {
            let mut out = Vec::new();
            zstd::stream::read::Decoder::new(data)?
                .take(header.uncompressed_size.saturating_add(1))
                .read_to_end(&mut out)?;
            Cow::Owned(out)
        }
        "lz4" => {
            let mut out = Vec::new();
            lz4::Decoder::new(data)?
                .take(header.uncompressed_size.saturating_add(1))
                .read_to_end(&mut out)?;
            Cow::Owned(out)
        }
        other => return Err(McapError::UnsupportedCompression(other.to_owned())),
    };
    if content.len() as u64 != header.uncompressed_size {
        return Err(McapError::DecompressionError(format!(
            "chunk holds {} bytes, its header says {}",
            content.len(),
            header.uncompressed_size
        )));
    }
    if header.uncompressed_crc != 0 {
        let calculated = crc32fast::hash(&content);
        if calculated != header.uncompressed_crc {
            return Err(McapError::BadChunkCrc {
                saved: header.uncompressed_crc,
                calculated,
            });
        }
    }
    Ok(content)
}

/// The one record in `slice` (an indexed record, opcode and length included).
fn single_record(slice: &[u8]) -> Result<Record<'_>, McapError> {
    LinearReader::sans_magic(slice)
        .next()
        .ok_or(McapError::BadIndex)?
}
