//! The comparison itself: pairs the two recordings' channels by topic,
//! streams both files at once in key order, routes each message through its
//! topic's flattener and aligner into per-field accumulators, and assembles
//! the [`DiffReport`].

use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::path::Path;

use prost_reflect::MessageDescriptor;

use super::align::{AlignStats, Aligner, Alignment, PositionClock, Sample};
use super::flatten::{message_descriptor, FieldTable, Flattener};
use super::metadata::metadata_diff;
use super::metrics::FieldAccumulator;
use super::report::{DiffReport, FieldDiff, SkippedChannel, TextDiff, TopicDiff};
use super::tolerance::{Glob, Tolerances};
use super::ReplayError;
use crate::mcap_read::{MessageStream, Recording};
use crate::record::Topic;

/// The protobuf encoding name (MCAP well-known encodings).
/// The encoding of vbi channels and schemas.
const PROTOBUF: &str = crate::record::topics::MESSAGE_ENCODING;
/// Field of the leading vehicle's state that [`Alignment::Position`] uses.
const POSITION_FIELD: &str = "position";
/// Shared time grids: the fraction of samples that must coincide exactly
/// for messages present in one run only to count as a difference.
const SHARED_GRID_FRACTION: f64 = 0.9;

/// What to compare and how.
#[derive(Debug, Clone, Default)]
pub struct DiffOptions {
    /// Topics to compare (globs; empty: all).
    pub topics: Vec<Glob>,
    /// Field paths to compare (globs; empty: all).
    pub fields: Vec<Glob>,
    /// Topics left out (globs), even when `topics` selects them.
    pub exclude: Vec<Glob>,
    /// What samples are aligned by.
    pub align: Alignment,
    /// When fields count as equal.
    pub tolerances: Tolerances,
}

/// Aligned samples of one field kept for a plot: (at, a, b), one in `stride`.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Topic.
    pub topic: String,
    /// Field path.
    pub field: String,
    /// (key in report units, a, b).
    pub points: Vec<(f64, f64, f64)>,
}

/// Which fields to keep series of: (topic, field, stride); `*` as topic or
/// field captures every one (one series each, in order of appearance, after
/// the series of the exact entries, which keep their order).
pub(super) type CaptureSpec = Vec<(String, String, u64)>;

/// Wildcard of a [`CaptureSpec`] entry.
const ANY: &str = "*";

/// Compares `a` and `b` like [`diff`] and also returns every paired field's
/// aligned samples (key in report units, a, b): what `vbi replay` plots as
/// the differences of two runs.
///
/// # Errors
/// As [`diff`].
pub fn diff_with_series(
    a: &Path,
    b: &Path,
    options: &DiffOptions,
) -> Result<(DiffReport, Vec<Series>), ReplayError> {
    compare(a, b, options, &vec![(ANY.to_owned(), ANY.to_owned(), 1)])
}

/// Compares the recordings `a` and `b` (see the module docs of
/// [`crate::replay`]).
///
/// # Errors
/// Any [`ReplayError`] of either file: unreadable, not MCAP, truncated,
/// corrupt, an unusable schema, an undecodable message, or (aligning by
/// position) no moving leading vehicle.
pub fn diff(a: &Path, b: &Path, options: &DiffOptions) -> Result<DiffReport, ReplayError> {
    compare(a, b, options, &CaptureSpec::new()).map(|(report, _)| report)
}

/// One recording's channel of a paired topic.
struct Side {
    channel: u16,
    descriptor: MessageDescriptor,
    count: u64,
}

/// A recording's compared channels by topic.
type ChannelsByTopic = BTreeMap<String, Side>;

/// The one message of a one-message topic: its sample and text fields.
type DirectSample = (Sample, Vec<(String, String)>);

/// One lane of a topic: its messages of one identity
/// ([`Flattener::identity`]) and one rank among the messages of that
/// identity at the same log time, aligned on their own.
struct Lane {
    /// The identity values and the rank, for messages.
    name: String,
    aligner: Aligner,
}

/// A topic being compared.
struct TopicState {
    topic: String,
    schemas: [String; 2],
    counts: [u64; 2],
    table: FieldTable,
    flatteners: [Flattener; 2],
    /// Whether this is a one-message topic compared directly.
    is_direct: bool,
    /// The coarser recording (0 = a, 1 = b).
    coarse: usize,
    /// Lanes in order of appearance, and their index by (identity, rank).
    lanes: Vec<Lane>,
    lane_index: HashMap<(String, u32), usize>,
    /// Per recording: the key of its last message and, at that key, how
    /// many messages of each identity it has had.
    at_key: [Option<f64>; 2],
    ranks: [HashMap<String, u32>; 2],
    /// One-message topics: each side's sample and texts.
    direct: [Option<DirectSample>; 2],
    acc: Vec<FieldAccumulator>,
    /// Column → (capture series index, stride), resolved as columns appear.
    capture_cols: Vec<Option<(usize, u64)>>,
    paired: u64,
    /// Messages whose key is undefined (position mode: outside the vehicle's record).
    unkeyed: [u64; 2],
}

pub(super) fn compare(
    a: &Path,
    b: &Path,
    options: &DiffOptions,
    capture: &CaptureSpec,
) -> Result<(DiffReport, Vec<Series>), ReplayError> {
    let recs = [Recording::open(a)?, Recording::open(b)?];
    let excluded = |topic: &str| options.exclude.iter().any(|g| g.matches(topic));
    let selected = |topic: &str| {
        (options.topics.is_empty() || options.topics.iter().any(|g| g.matches(topic)))
            && !excluded(topic)
    };
    let mut excluded_topics: Vec<String> = recs
        .iter()
        .flat_map(|rec| rec.channels().values())
        .map(|c| c.topic.clone())
        .filter(|t| excluded(t))
        .collect();
    excluded_topics.sort();
    excluded_topics.dedup();

    let (mut by_topic, skipped) = channels_by_topic(&recs, &selected)?;
    check_topic_globs(&recs, options)?;
    let mut topics_only: [Vec<String>; 2] = [Vec::new(), Vec::new()];
    for side in 0..2 {
        topics_only[side] = by_topic[side]
            .keys()
            .filter(|t| !by_topic[1 - side].contains_key(*t))
            .cloned()
            .collect();
    }

    let (mut states, routes) = pair_topics(&mut by_topic, options);

    let mut clocks = match options.align {
        Alignment::Time => None,
        Alignment::Position => Some([position_clock(&recs[0])?, position_clock(&recs[1])?]),
    };
    let sign = travel_sign(&clocks, &recs)?;
    let to_report = |key: f64| key * options.align.key_to_report() * sign;

    let mut streams = [
        recs[0].messages(Some(routes[0].keys().copied().collect::<BTreeSet<u16>>()))?,
        recs[1].messages(Some(routes[1].keys().copied().collect::<BTreeSet<u16>>()))?,
    ];
    let mut series: Vec<Series> = capture
        .iter()
        .filter(|(topic, field, _)| topic != ANY && field != ANY)
        .map(|(topic, field, _)| Series {
            topic: topic.clone(),
            field: field.clone(),
            points: Vec::new(),
        })
        .collect();

    // Heads: (alive, key) of each stream; key None = outside the position clock.
    let mut heads: [Option<Option<f64>>; 2] = [None, None];
    for side in 0..2 {
        heads[side] = head_key(&mut streams[side], &mut clocks, side)?;
    }
    loop {
        let side = match heads {
            [None, None] => break,
            [Some(_), None] => 0,
            [None, Some(_)] => 1,
            [Some(ka), Some(kb)] => match (ka, kb) {
                (None, _) => 0,
                (_, None) => 1,
                (Some(ka), Some(kb)) => usize::from(kb < ka),
            },
        };
        let key = heads[side].flatten();
        if let Some(m) = streams[side].current() {
            let Some(&index) = routes[side].get(&m.channel) else {
                return Err(ReplayError::Corrupt {
                    path: recs[side].path().to_path_buf(),
                    reason: format!("a message on undeclared channel {}", m.channel),
                });
            };
            let state = &mut states[index];
            let row = state.flatteners[side]
                .flatten(m.data, &mut state.table)
                .map_err(|reason| ReplayError::Decode {
                    path: recs[side].path().to_path_buf(),
                    topic: state.topic.clone(),
                    schema: state.schemas[side].clone(),
                    log_time_ns: m.log_time,
                    reason,
                })?;
            let identity = state.flatteners[side].identity().to_owned();
            state.take_sample(side, key, &identity, row, capture, &mut series, &to_report);
        }
        heads[side] = head_key(&mut streams[side], &mut clocks, side)?;
    }

    check_field_globs(&states, options)?;
    let tolerances = &options.tolerances;
    let mut topic_diffs = Vec::new();
    let mut field_diffs = Vec::new();
    for state in states {
        let (topic, fields) = state.finish(tolerances, &to_report);
        topic_diffs.push(topic);
        field_diffs.extend(fields);
    }
    field_diffs.sort_by(FieldDiff::worst_first);
    let report = DiffReport::new(
        [recs[0].path().to_path_buf(), recs[1].path().to_path_buf()],
        options.align,
        tolerances.default_tolerance(),
        topics_only,
        excluded_topics,
        skipped,
        metadata_diff(recs[0].metadata(), recs[1].metadata()),
        topic_diffs,
        field_diffs,
    );
    Ok((report, series))
}

/// The selected channels of each recording by topic (a topic's second
/// channel keyed `topic (channel id)`), and the non-protobuf ones skipped.
fn channels_by_topic(
    recs: &[Recording; 2],
    selected: &dyn Fn(&str) -> bool,
) -> Result<([ChannelsByTopic; 2], Vec<SkippedChannel>), ReplayError> {
    let mut skipped = Vec::new();
    let mut by_topic: [ChannelsByTopic; 2] = [BTreeMap::new(), BTreeMap::new()];
    for (side, rec) in recs.iter().enumerate() {
        for channel in rec.channels().values() {
            if !selected(&channel.topic) {
                continue;
            }
            let schema = rec.schema(channel.schema_id);
            let protobuf = channel.message_encoding == PROTOBUF
                && schema.is_some_and(|s| s.encoding == PROTOBUF);
            let Some(schema) = schema.filter(|_| protobuf) else {
                skipped.push(SkippedChannel {
                    recording: side_name(side).to_owned(),
                    topic: channel.topic.clone(),
                    message_encoding: channel.message_encoding.clone(),
                    schema_encoding: schema.map(|s| s.encoding.clone()).unwrap_or_default(),
                });
                continue;
            };
            let descriptor = message_descriptor(schema).map_err(|reason| ReplayError::Schema {
                path: rec.path().to_path_buf(),
                topic: channel.topic.clone(),
                schema: schema.name.clone(),
                reason,
            })?;
            let mut key = channel.topic.clone();
            if by_topic[side].contains_key(&key) {
                key = format!("{} (channel {})", channel.topic, channel.id);
            }
            by_topic[side].insert(
                key,
                Side {
                    channel: channel.id,
                    descriptor,
                    count: channel.message_count,
                },
            );
        }
    }
    Ok((by_topic, skipped))
}

/// Every `--topic` glob names a topic of either recording.
fn check_topic_globs(recs: &[Recording; 2], options: &DiffOptions) -> Result<(), ReplayError> {
    let all_topics: BTreeSet<&str> = recs
        .iter()
        .flat_map(|rec| rec.channels().values())
        .map(|c| c.topic.as_str())
        .collect();
    for glob in &options.topics {
        if !all_topics.iter().any(|t| glob.matches(t)) {
            return Err(no_match(
                "--topic",
                glob,
                "topic of either recording",
                &all_topics,
            ));
        }
    }
    Ok(())
}

/// The topics present in both recordings, each with its state, and per
/// recording the route channel id → topic state.
fn pair_topics(
    by_topic: &mut [ChannelsByTopic; 2],
    options: &DiffOptions,
) -> (Vec<TopicState>, [HashMap<u16, usize>; 2]) {
    let mut states: Vec<TopicState> = Vec::new();
    let mut routes: [HashMap<u16, usize>; 2] = [HashMap::new(), HashMap::new()];
    let [sides_a, sides_b] = by_topic;
    for (topic, sa) in std::mem::take(sides_a) {
        let Some(sb) = sides_b.remove(&topic) else {
            continue;
        };
        let direct = sa.count == 1 && sb.count == 1;
        // The coarser run: fewer messages; the first recording on a tie.
        let coarse = usize::from(sb.count < sa.count);
        routes[0].insert(sa.channel, states.len());
        routes[1].insert(sb.channel, states.len());
        states.push(TopicState {
            schemas: [
                sa.descriptor.full_name().to_owned(),
                sb.descriptor.full_name().to_owned(),
            ],
            counts: [sa.count, sb.count],
            table: FieldTable::new(options.fields.clone()),
            flatteners: [
                Flattener::new(sa.descriptor, 0, direct),
                Flattener::new(sb.descriptor, 1, direct),
            ],
            is_direct: direct,
            coarse,
            lanes: Vec::new(),
            lane_index: HashMap::new(),
            at_key: [None, None],
            ranks: [HashMap::new(), HashMap::new()],
            direct: [None, None],
            acc: Vec::new(),
            capture_cols: Vec::new(),
            paired: 0,
            unkeyed: [0, 0],
            topic,
        });
    }
    (states, routes)
}

/// The direction both leading vehicles travel in (1 in time alignment); an
/// error when they travel opposite ways.
fn travel_sign(
    clocks: &Option<[PositionClock; 2]>,
    recs: &[Recording; 2],
) -> Result<f64, ReplayError> {
    Ok(match clocks {
        Some([ca, cb]) => {
            if ca.sign() != cb.sign() {
                return Err(ReplayError::Position {
                    path: recs[1].path().to_path_buf(),
                    reason: format!(
                        "its leading vehicle travels the other way from the one in {}",
                        recs[0].path().display()
                    ),
                });
            }
            ca.sign()
        }
        None => 1.0,
    })
}

/// Every `--field` glob names a field of the compared topics.
fn check_field_globs(states: &[TopicState], options: &DiffOptions) -> Result<(), ReplayError> {
    if !options.fields.is_empty() {
        let mut paths: BTreeSet<&str> = BTreeSet::new();
        let mut selected: BTreeSet<&str> = BTreeSet::new();
        for state in states {
            paths.extend(state.table.all_paths());
            selected.extend((0..state.table.len()).filter_map(|id| state.table.name(id)));
        }
        for glob in &options.fields {
            if !selected.iter().any(|f| glob.matches(f)) {
                return Err(no_match(
                    "--field",
                    glob,
                    "field of the compared topics",
                    &paths,
                ));
            }
        }
    }
    Ok(())
}

/// Advances `stream` to its next message and returns `Some(key)` (the key
/// `None` outside the position clock's span), or `None` at its end.
fn head_key(
    stream: &mut MessageStream,
    clocks: &mut Option<[PositionClock; 2]>,
    side: usize,
) -> Result<Option<Option<f64>>, ReplayError> {
    if !stream.advance()? {
        return Ok(None);
    }
    let Some(m) = stream.current() else {
        return Ok(None);
    };
    match clocks {
        None => Ok(Some(Some(m.log_time as f64))),
        Some(clocks) => Ok(Some(clocks[side].key_at(m.log_time)?)),
    }
}

/// The position clock of a recording: its `/vehicles/0/state` channel.
fn position_clock(rec: &Recording) -> Result<PositionClock, ReplayError> {
    let topic = Topic::VehicleState(0).name();
    let error = |reason: String| ReplayError::Position {
        path: rec.path().to_path_buf(),
        reason,
    };
    let Some(channel) = rec.channels().values().find(|c| c.topic == topic) else {
        return Err(error(format!("it has no {topic} channel")));
    };
    let schema = rec
        .schema(channel.schema_id)
        .filter(|s| s.encoding == PROTOBUF && channel.message_encoding == PROTOBUF)
        .ok_or_else(|| error(format!("{topic} is not a protobuf channel")))?;
    let descriptor = message_descriptor(schema).map_err(|reason| ReplayError::Schema {
        path: rec.path().to_path_buf(),
        topic: topic.clone(),
        schema: schema.name.clone(),
        reason,
    })?;
    if descriptor.get_field_by_name(POSITION_FIELD).is_none() {
        return Err(error(format!(
            "{topic} ({}) has no field {POSITION_FIELD:?}",
            descriptor.full_name()
        )));
    }
    let stream = rec.messages(Some(BTreeSet::from([channel.id])))?;
    let table = FieldTable::new(vec![Glob::new(POSITION_FIELD)]);
    PositionClock::new(
        rec.path(),
        stream,
        Flattener::new(descriptor, 0, false),
        table,
    )
}

/// The error for a `--topic`/`--field` glob that matches none of `names`,
/// with the nearest name.
fn no_match(option: &str, glob: &Glob, what: &str, names: &BTreeSet<&str>) -> ReplayError {
    let candidates: Vec<&str> = names.iter().copied().collect();
    let pattern = crate::model::budget::clip(glob.as_str(), 80);
    // The edit distance is quadratic in the lengths: a bounded prefix suffices.
    let word: String = glob.as_str().chars().take(200).collect();
    let hint = match crate::config::load::nearest(&word, &candidates) {
        Some(best) => format!("; the nearest is {best:?}"),
        None => format!("; there is no {what}"),
    };
    ReplayError::Selection {
        reason: format!(
            "{option} {pattern:?} matches no {what}{hint} (globs: `*` any text, `?` one character)"
        ),
    }
}

fn side_name(side: usize) -> &'static str {
    if side == 0 {
        "a"
    } else {
        "b"
    }
}

impl TopicState {
    /// Routes one flattened message of recording `side` at alignment key
    /// `key` (`None`: outside the position clock's span).
    #[allow(clippy::too_many_arguments)]
    fn take_sample(
        &mut self,
        side: usize,
        key: Option<f64>,
        identity: &str,
        row: Vec<Option<f64>>,
        capture: &CaptureSpec,
        series: &mut Vec<Series>,
        to_report: &impl Fn(f64) -> f64,
    ) {
        let n = self.table.len();
        if self.acc.len() < n {
            self.acc.resize_with(n, FieldAccumulator::default);
        }
        if self.capture_cols.len() < n {
            for id in self.capture_cols.len()..n {
                let name = self.table.name(id).unwrap_or_default();
                let found = capture.iter().enumerate().find(|(_, (t, f, _))| {
                    (*t == self.topic || t == ANY) && (f == name || f == ANY)
                });
                let slot = found.map(|(k, (t, f, stride))| {
                    let index = if t == ANY || f == ANY {
                        series.push(Series {
                            topic: self.topic.clone(),
                            field: name.to_owned(),
                            points: Vec::new(),
                        });
                        series.len() - 1
                    } else {
                        capture[..k]
                            .iter()
                            .filter(|(t, f, _)| t != ANY && f != ANY)
                            .count()
                    };
                    (index, (*stride).max(1))
                });
                self.capture_cols.push(slot);
            }
        }
        if self.is_direct {
            // One message each: compared directly, whatever its key.
            let at = key.unwrap_or(f64::NAN);
            for (id, v) in row.iter().enumerate() {
                if let Some(v) = v {
                    self.acc[id].raw(side, to_report(at), *v);
                }
            }
            let texts = self.flatteners[side]
                .texts()
                .map(<[_]>::to_vec)
                .unwrap_or_default();
            self.direct[side] = Some((
                Sample {
                    key: at,
                    values: row,
                },
                texts,
            ));
            return;
        }
        let Some(key) = key else {
            self.unkeyed[side] += 1;
            return;
        };
        let at = to_report(key);
        for (id, v) in row.iter().enumerate() {
            if let Some(v) = v {
                self.acc[id].raw(side, at, *v);
            }
        }
        let lane = self.lane(side, key, identity);
        let aligner = &mut self.lanes[lane].aligner;
        let (acc, cols, paired) = (&mut self.acc, &self.capture_cols, &mut self.paired);
        aligner.push(side, Sample { key, values: row }, &mut |key, a, b| {
            let at = to_report(key);
            let n = a.len().max(b.len());
            for (id, field) in acc.iter_mut().enumerate().take(n) {
                let (va, vb) = (a.get(id).copied().flatten(), b.get(id).copied().flatten());
                field.pair(at, va, vb);
                if let (Some(Some((s, stride))), Some(va), Some(vb)) = (cols.get(id), va, vb) {
                    if *paired % stride == 0 {
                        series[*s].points.push((at, va, vb));
                    }
                }
            }
            *paired += 1;
        });
    }

    /// The lane of a message of recording `side` at `key` with `identity`:
    /// its rank is the number of messages of that identity the recording
    /// had before it at the same key, so the k-th such message of a is
    /// paired with the k-th of b, whichever recording comes first.
    fn lane(&mut self, side: usize, key: f64, identity: &str) -> usize {
        if self.at_key[side] != Some(key) {
            self.at_key[side] = Some(key);
            self.ranks[side].clear();
        }
        let rank = match self.ranks[side].get_mut(identity) {
            Some(r) => {
                *r += 1;
                *r
            }
            None => {
                self.ranks[side].insert(identity.to_owned(), 0);
                0
            }
        };
        let coarse = self.coarse;
        let lanes = &mut self.lanes;
        *self
            .lane_index
            .entry((identity.to_owned(), rank))
            .or_insert_with(|| {
                lanes.push(Lane {
                    name: lane_name(identity, rank),
                    aligner: Aligner::new(coarse),
                });
                lanes.len() - 1
            })
    }

    /// The topic's report and its fields' reports.
    fn finish(
        mut self,
        tolerances: &Tolerances,
        to_report: &impl Fn(f64) -> f64,
    ) -> (TopicDiff, Vec<FieldDiff>) {
        let n = self.table.len();
        if self.acc.len() < n {
            self.acc.resize_with(n, FieldAccumulator::default);
        }
        let mut problems = Vec::new();
        let mut texts = Vec::new();
        let mut coarse = None;
        let stats = match self.is_direct {
            false => {
                let c = self.coarse;
                coarse = Some(c);
                let mut total = AlignStats::default();
                let named = self.lanes.len() > 1;
                for lane in std::mem::take(&mut self.lanes) {
                    let stats = lane.aligner.finish();
                    let mut found = Vec::new();
                    self.align_problems(&stats, c, to_report, &mut found);
                    for p in found {
                        problems.push(if named {
                            format!("{}: {p}", lane.name)
                        } else {
                            p
                        });
                    }
                    total.merge(&stats);
                }
                Some(total)
            }
            true => {
                if let [Some((sa, ta)), Some((sb, tb))] = &self.direct {
                    let n = sa.values.len().max(sb.values.len());
                    for id in 0..n {
                        let va = sa.values.get(id).copied().flatten();
                        let vb = sb.values.get(id).copied().flatten();
                        self.acc[id].pair_direct(va, vb);
                    }
                    self.paired = 1;
                    texts = text_diffs(ta, tb);
                    if !texts.is_empty() {
                        problems.push(format!("{} text field(s) differ", texts.len()));
                    }
                }
                None
            }
        };
        let mut fields_only: [Vec<String>; 2] = [Vec::new(), Vec::new()];
        let mut fields = Vec::new();
        for id in 0..n {
            let name = self.table.name(id).unwrap_or_default().to_owned();
            let seen = [self.table.seen(id, 0), self.table.seen(id, 1)];
            if seen != [true, true] {
                let side = usize::from(!seen[0]);
                fields_only[side].push(name);
                continue;
            }
            let tolerance = tolerances.for_field(&self.topic, &name);
            fields.push(FieldDiff::new(
                self.topic.clone(),
                name,
                self.acc[id].figures(),
                tolerance,
            ));
        }
        for (side, only) in fields_only.iter().enumerate() {
            if !only.is_empty() {
                problems.push(format!(
                    "{} field(s) only in {}",
                    only.len(),
                    side_name(side)
                ));
            }
        }
        if self.unkeyed != [0, 0] {
            problems.push(format!(
                "{} message(s) of a and {} of b lie outside the leading vehicle's record and were not aligned",
                self.unkeyed[0], self.unkeyed[1]
            ));
        }
        let topic = TopicDiff {
            topic: self.topic,
            schemas: self.schemas,
            messages: self.counts,
            compared: self.paired,
            coarse: coarse.map(|c| side_name(c).to_owned()),
            alignment: stats,
            fields_only_a: std::mem::take(&mut fields_only[0]),
            fields_only_b: std::mem::take(&mut fields_only[1]),
            texts,
            problems,
        };
        (topic, fields)
    }

    /// Structural differences seen by the aligner: no overlap, messages of
    /// one run missing from a shared grid, spans that differ by more than a
    /// coarse spacing.
    fn align_problems(
        &self,
        stats: &AlignStats,
        coarse: usize,
        to_report: &impl Fn(f64) -> f64,
        problems: &mut Vec<String>,
    ) {
        let [na, nb] = stats.count;
        if na == 0 || nb == 0 {
            if na + nb > 0 {
                problems.push(format!("messages: {na} in a, {nb} in b"));
            }
            return;
        }
        let compared = stats.exact + stats.interpolated;
        if compared == 0 {
            problems.push("the runs do not overlap".to_owned());
            return;
        }
        let inside = [na - stats.outside[0], nb - stats.outside[1]];
        if stats.exact as f64 >= SHARED_GRID_FRACTION * inside[0].max(inside[1]) as f64
            && stats.unmatched != [0, 0]
        {
            problems.push(format!(
                "on their shared grid, {} message(s) of a and {} of b have no counterpart in the other",
                stats.unmatched[0], stats.unmatched[1]
            ));
        }
        let (Some(first_c), Some(last_c)) = (stats.first[coarse], stats.last[coarse]) else {
            return;
        };
        let spacing = if stats.count[coarse] > 1 {
            (last_c - first_c) / (stats.count[coarse] - 1) as f64
        } else {
            0.0
        };
        let slack = spacing * (1.0 + 1e-9);
        if let ([Some(fa), Some(fb)], [Some(la), Some(lb)]) = (stats.first, stats.last) {
            if (fa - fb).abs() > slack || (la - lb).abs() > slack {
                problems.push(format!(
                    "spans differ by more than one coarse spacing: a covers [{:.6}, {:.6}], b [{:.6}, {:.6}]",
                    to_report(fa),
                    to_report(la),
                    to_report(fb),
                    to_report(lb)
                ));
            }
        }
    }
}

/// Text fields that differ between two one-message topics.
fn text_diffs(a: &[(String, String)], b: &[(String, String)]) -> Vec<TextDiff> {
    let ma: BTreeMap<&str, &str> = a.iter().map(|(k, v)| (k.as_str(), v.as_str())).collect();
    let mb: BTreeMap<&str, &str> = b.iter().map(|(k, v)| (k.as_str(), v.as_str())).collect();
    let keys: BTreeSet<&str> = ma.keys().chain(mb.keys()).copied().collect();
    keys.into_iter()
        .filter(|k| ma.get(k) != mb.get(k))
        .map(|k| TextDiff {
            field: k.to_owned(),
            a: ma.get(k).map(|s| (*s).to_owned()),
            b: mb.get(k).map(|s| (*s).to_owned()),
        })
        .collect()
}

/// A lane's name in messages: its identity values and, past the first, its
/// rank at its log time (`truck-1`, `message 2 at its time`).
fn lane_name(identity: &str, rank: u32) -> String {
    let values: Vec<&str> = identity.split('\u{1f}').filter(|v| !v.is_empty()).collect();
    let values = crate::model::budget::clip(&values.join(", "), 60);
    match (values.is_empty(), rank) {
        (true, r) => format!("message {} at its time", r + 1),
        (false, 0) => values,
        (false, r) => format!("{values} (message {} at its time)", r + 1),
    }
}
