//! [`recover`]: a valid, indexed MCAP rebuilt from what a killed writer
//! left (`OUT.mcap.partial` after SIGKILL, a power cut, a full disk).
//!
//! The input is read as a stream of records from its start; every complete
//! record is kept — schemas, channels, metadata, attachments, and each chunk
//! whose content decompresses and matches its CRC, whole — and reading stops
//! at the first record that is cut short or damaged. Nothing after that
//! point is guessed at, so the messages recovered are an exact prefix of
//! what the writer wrote, in its order and with its bytes. The output ends
//! with a `/run/summary` of status `RECOVERED` whose `simulated_time` is the
//! last time recovered and whose peaks come from the recovered
//! `/bridge/midspan` samples (only the recorded, possibly decimated, steps).
//!
//! Memory: one record at a time (a chunk, ≈ 1 MB for vbi's writer), each
//! read only after its length is checked against the bytes left in the file.
//!
//! Not for: files that are complete (`vbi info` reads them), or repairing
//! damage in the middle of a file (everything after it is dropped).

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufReader, Read};
use std::path::Path;

use mcap::read::LinearReader;
use mcap::records::{op, Record};
use mcap::MAGIC;

use super::output::refuse_inputs;
use super::proto::{MidspanDeflection, RunSummary, Status};
use super::topics::{Topic, NS_PER_S, RUN_METADATA};
use super::{ChannelId, McapSink, RecordError};
use crate::mcap_read::{chunk_content, next_record};
use crate::solver::probe::PeakTracker;

/// What [`recover`] found and wrote.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Recovery {
    /// Messages copied (the `RECOVERED` summary not counted).
    pub messages: u64,
    /// Complete chunks copied.
    pub chunks: u64,
    /// Channels copied.
    pub channels: usize,
    /// Latest log time of a copied message [ns], if any.
    pub last_time_ns: Option<u64>,
    /// Bytes of the input up to the end of the last record kept.
    pub bytes_used: u64,
    /// Size of the input [bytes].
    pub bytes_total: u64,
    /// Why reading stopped ("end of file", "record cut short at byte N", …).
    pub stopped: String,
    /// Status of a `/run/summary` the input already held (the writer ended
    /// the run but was killed before the file's footer), if any.
    pub prior_status: Option<Status>,
}

/// The schemas and channels seen so far, and where each channel goes.
#[derive(Default)]
struct Routes {
    schemas: BTreeMap<u16, (String, String, Vec<u8>)>,
    /// Input channel id → output channel, and whether it is `/run/summary`
    /// or `/bridge/midspan`.
    channels: BTreeMap<u16, (ChannelId, Option<Topic>)>,
}

/// State of a recovery: the output and the figures gathered.
struct Rebuild {
    sink: McapSink,
    routes: Routes,
    report: Recovery,
    peaks: PeakTracker,
    summary_channel: Option<ChannelId>,
    prior_summary: Option<RunSummary>,
    run_metadata: BTreeMap<String, String>,
}

/// Rebuilds the recording `input` (a `.partial` left by a killed writer, or
/// any MCAP cut short) into a valid, indexed MCAP at `output`.
///
/// # Errors
/// [`RecordError::Read`] if `input` cannot be opened, is not a regular file
/// or does not start like an MCAP file; [`RecordError::Output`] if `output`
/// is `input`; any error writing `output` (nothing is left at `output` then).
pub fn recover(input: &Path, output: &Path) -> Result<Recovery, RecordError> {
    let read_error = |reason: String| RecordError::Read {
        path: input.to_path_buf(),
        reason,
    };
    refuse_inputs(output, &[input])?;
    let file = File::open(input).map_err(|e| read_error(format!("cannot open the file: {e}")))?;
    let meta = file
        .metadata()
        .map_err(|e| read_error(format!("cannot read the file: {e}")))?;
    if !meta.is_file() {
        return Err(read_error(
            "not a regular file: vbi recover reads a file on disk".to_owned(),
        ));
    }
    let total = meta.len();
    let mut reader = BufReader::with_capacity(1 << 20, file);
    let mut magic = [0u8; 8];
    if reader.read_exact(&mut magic).is_err() || magic != MAGIC {
        return Err(read_error(
            "not an MCAP file (it does not start with the MCAP magic bytes): nothing to recover"
                .to_owned(),
        ));
    }
    let mut rebuild = Rebuild {
        sink: McapSink::create(output)?,
        routes: Routes::default(),
        report: Recovery {
            bytes_total: total,
            bytes_used: MAGIC.len() as u64,
            ..Recovery::default()
        },
        peaks: PeakTracker::default(),
        summary_channel: None,
        prior_summary: None,
        run_metadata: BTreeMap::new(),
    };
    let mut at = MAGIC.len() as u64;
    let stopped = loop {
        let record = match next_record(&mut reader, at, total) {
            Ok(Some(r)) => r,
            Ok(None) => break "end of file".to_owned(),
            Err(stop) => break stop,
        };
        let (opcode, body) = record;
        let end = at + 9 + body.len() as u64;
        match rebuild.record(opcode, &body) {
            Ok(Step::Continue) => {}
            Ok(Step::End) => {
                rebuild.report.bytes_used = end;
                break "end of the data section (the file's summary is rebuilt)".to_owned();
            }
            Err(Damage::Input(why)) => break format!("damaged record at byte {at}: {why}"),
            Err(Damage::Output(e)) => return Err(e),
        }
        rebuild.report.bytes_used = end;
        at = end;
    };
    rebuild.report.stopped = stopped;
    rebuild.finish()
}

/// What to do after a record.
enum Step {
    Continue,
    /// The data section ended (a DataEnd or Footer record).
    End,
}

/// Why a record was not kept.
enum Damage {
    /// The input is damaged here: stop reading, keep what came before.
    Input(String),
    /// The output cannot be written: fail.
    Output(RecordError),
}

impl From<RecordError> for Damage {
    fn from(e: RecordError) -> Self {
        Damage::Output(e)
    }
}

impl Rebuild {
    fn record(&mut self, opcode: u8, body: &[u8]) -> Result<Step, Damage> {
        let bad = |e: mcap::McapError| Damage::Input(e.to_string());
        match opcode {
            op::DATA_END | op::FOOTER => return Ok(Step::End),
            op::SCHEMA | op::CHANNEL | op::MESSAGE => {
                let record = mcap::parse_record(opcode, body).map_err(bad)?;
                self.apply(record)?;
            }
            op::CHUNK => {
                let Record::Chunk { header, data } =
                    mcap::parse_record(opcode, body).map_err(bad)?
                else {
                    return Err(Damage::Input("not a chunk".to_owned()));
                };
                let content = chunk_content(&header, &data).map_err(bad)?;
                // The whole chunk or nothing: every inner record is parsed
                // before any is written.
                let records: Vec<Record<'_>> = LinearReader::sans_magic(&content)
                    .collect::<Result<_, _>>()
                    .map_err(bad)?;
                for record in records {
                    self.apply(record)?;
                }
                self.report.chunks += 1;
            }
            op::METADATA => {
                if let Record::Metadata(m) = mcap::parse_record(opcode, body).map_err(bad)? {
                    if m.name == RUN_METADATA {
                        self.run_metadata = m.metadata.clone();
                    }
                    self.sink.write_metadata(&m.name, &m.metadata)?;
                }
            }
            op::ATTACHMENT => {
                if let Record::Attachment { header, data, .. } =
                    mcap::parse_record(opcode, body).map_err(bad)?
                {
                    self.sink.attach(&header.name, &header.media_type, &data)?;
                }
            }
            // Header, indexes, statistics, unknown records: rebuilt or not needed.
            _ => {}
        }
        Ok(Step::Continue)
    }

    /// Copies a schema, channel or message record into the output.
    fn apply(&mut self, record: Record<'_>) -> Result<(), Damage> {
        match record {
            Record::Schema { header, data } => {
                self.routes.schemas.entry(header.id).or_insert((
                    header.name,
                    header.encoding,
                    data.into_owned(),
                ));
            }
            Record::Channel(ch) => {
                if self.routes.channels.contains_key(&ch.id) {
                    return Ok(());
                }
                let (name, encoding, data) = match self.routes.schemas.get(&ch.schema_id) {
                    Some((n, e, d)) => (n.as_str(), e.as_str(), d.as_slice()),
                    None if ch.schema_id == 0 => ("", "", &[][..]),
                    None => {
                        return Err(Damage::Input(format!(
                            "channel {} refers to schema {}, not defined before it",
                            ch.topic, ch.schema_id
                        )))
                    }
                };
                let id = self.sink.add_raw_channel(
                    &ch.topic,
                    name,
                    encoding,
                    data,
                    &ch.message_encoding,
                )?;
                let topic = Topic::parse(&ch.topic)
                    .filter(|t| matches!(t, Topic::RunSummary | Topic::Midspan))
                    .filter(|t| name == t.schema_name());
                if topic == Some(Topic::RunSummary) {
                    self.summary_channel = Some(id);
                }
                self.routes.channels.insert(ch.id, (id, topic));
                self.report.channels += 1;
            }
            Record::Message { header, data } => {
                let Some(&(id, topic)) = self.routes.channels.get(&header.channel_id) else {
                    return Err(Damage::Input(format!(
                        "a message on channel {}, not defined before it",
                        header.channel_id
                    )));
                };
                match topic {
                    Some(Topic::Midspan) => {
                        if let Ok(m) = <MidspanDeflection as prost::Message>::decode(&*data) {
                            let t = header.log_time as f64 / NS_PER_S;
                            self.peaks.update(t, m.displacement, m.static_displacement);
                        }
                    }
                    Some(Topic::RunSummary) => {
                        if let Ok(s) = <RunSummary as prost::Message>::decode(&*data) {
                            self.prior_summary = Some(s);
                        }
                    }
                    _ => {}
                }
                self.sink.write_raw(id, header.log_time, &data)?;
                self.report.messages += 1;
                let last = self.report.last_time_ns.get_or_insert(header.log_time);
                *last = (*last).max(header.log_time);
            }
            _ => {}
        }
        Ok(())
    }

    /// Appends the `RECOVERED` summary and closes the output.
    fn finish(mut self) -> Result<Recovery, RecordError> {
        let last_ns = self.report.last_time_ns.unwrap_or(0);
        let time = last_ns as f64 / NS_PER_S;
        let meta = &self.run_metadata;
        let dt: f64 = meta.get("dt").and_then(|v| v.parse().ok()).unwrap_or(0.0);
        let prior = self.prior_summary.take();
        self.report.prior_status = prior.as_ref().and_then(|s| Status::try_from(s.status).ok());
        let mut summary = prior.unwrap_or_else(|| RunSummary {
            method: meta.get("method").cloned().unwrap_or_default(),
            dt,
            stable_dt: meta
                .get("dt_stable_limit")
                .and_then(|v| v.parse().ok())
                .unwrap_or(0.0),
            steps: if dt > 0.0 {
                (time / dt).round() as u64
            } else {
                0
            },
            impact_factor: self.peaks.impact_factor(),
            max_dynamic_displacement: self.peaks.max_dynamic,
            max_static_displacement: self.peaks.max_static,
            time_of_max_dynamic: self.peaks.time_of_max_dynamic,
            ..RunSummary::default()
        });
        let was = match self.report.prior_status {
            Some(s) => format!("; the run had ended {}", s.as_str_name()),
            None => String::new(),
        };
        summary.status = Status::Recovered as i32;
        summary.simulated_time = time;
        summary.failure_reason = format!(
            "recovered by vbi recover: {} messages in {} complete chunks, up to t = {time:.6} s \
             ({} of {} bytes; {}){was}; peaks from the recorded samples only",
            self.report.messages,
            self.report.chunks,
            self.report.bytes_used,
            self.report.bytes_total,
            self.report.stopped,
        );
        let ch = match self.summary_channel {
            Some(ch) => ch,
            None => self.sink.add_topic(Topic::RunSummary)?,
        };
        self.sink.write(ch, last_ns, &summary)?;
        self.sink.finish()?;
        Ok(self.report)
    }
}
