//! `vbi replay`: several recordings re-published as one, each under
//! `/runs/<name>/…`, and — with two inputs — the differences of every paired
//! numeric field on `/diff/<topic>` (aligned exactly as [`super::diff`]
//! aligns). This module holds what both outputs share (the inputs and their
//! names, the aligned differences) and the MCAP output; the Rerun output is
//! [`crate::viewer::rerun::replay`].
//!
//! In the MCAP output each input channel keeps its schema and message bytes,
//! except the 3-D scene: each run's frames are renamed into the run's own
//! namespace (`bridge` → `runs/<name>/bridge`, `vehicles/0` →
//! `runs/<name>/vehicles/0`) so that the transform tree keeps every run, and
//! a replay-wide `/tf` places run k's bridge in frame [`WORLD_FRAME`],
//! offset across the deck (run 0 at y = 0, run k at −k · spacing, 1.5 deck
//! widths or more) so
//! that the scenes sit side by side, each labelled with its name on
//! `/runs/labels`. Each run's attachments (its `config.toml`) are kept as
//! `runs/<name>/<attachment>`. Each `/diff/<topic>` channel carries a message type built for it,
//! `vbi.diff.<Topic>`, with one `double` field per paired field path
//! (`wheels[1].force` → `wheels_1_force`) holding a − b, so Foxglove plots
//! `/diff/vehicles/0/contacts.wheels_1_force` beside the runs' own series.

use super::engine::{diff_with_series, DiffOptions, Series};
use super::error::ReplayError;
use super::report::DiffReport;
use super::Alignment;
use crate::mcap_read::Recording;
use crate::record::proto::foxglove::{
    FrameTransform, FrameTransforms, SceneEntity, SceneUpdate, TextPrimitive,
};
use crate::record::topics::{time_ns, MESSAGE_ENCODING, SCHEMA_ENCODING};
use crate::record::{ChannelId, McapSink, RecordError, Topic};
use prost::Message;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

/// One recording to replay and the name its topics go under.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RunInput {
    /// Name under `/runs/`: the file stem unless given.
    pub name: String,
    /// The MCAP file.
    pub path: PathBuf,
}

/// Pairs `paths` with `names` (empty: the file stems), refusing what would
/// mix two runs up.
///
/// # Errors
/// [`ReplayError::Inputs`]: no input, a name count that does not match, a
/// name that is not a plain path segment, or two runs of one name.
pub fn run_inputs(paths: &[PathBuf], names: &[String]) -> Result<Vec<RunInput>, ReplayError> {
    let fail = |reason: String| Err(ReplayError::Inputs { reason });
    if paths.is_empty() {
        return fail("give at least one recording (.mcap)".into());
    }
    if !names.is_empty() && names.len() != paths.len() {
        return fail(format!(
            "{} --name for {} recordings: give one name per recording, in order, or none",
            names.len(),
            paths.len()
        ));
    }
    let mut out: Vec<RunInput> = Vec::with_capacity(paths.len());
    for (k, path) in paths.iter().enumerate() {
        let name = match names.get(k) {
            Some(n) => n.clone(),
            None => path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default(),
        };
        let plain = !name.is_empty()
            && name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.'));
        if !plain {
            return fail(format!(
                "run name {name:?} (of {}): use letters, digits, '_', '-' or '.' (--name NAME)",
                path.display()
            ));
        }
        if let Some(other) = out.iter().find(|r| r.name == name) {
            return fail(format!(
                "{} and {} would both replay as /runs/{name}: name them with --name A --name B",
                other.path.display(),
                path.display()
            ));
        }
        out.push(RunInput {
            name,
            path: path.clone(),
        });
    }
    Ok(out)
}

/// The differences of two runs: the diff report and, per topic, the paired
/// fields' aligned samples.
pub struct Differences {
    /// As `vbi diff` reports it.
    pub report: DiffReport,
    /// Per topic: field paths and rows (key in report units — s or m — and
    /// a − b per field, NaN where a field is not paired at that key).
    pub topics: BTreeMap<String, TopicDifferences>,
}

/// The aligned differences of one topic.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TopicDifferences {
    /// Field paths, e.g. `wheels[1].force`.
    pub fields: Vec<String>,
    /// (key, a − b per field).
    pub rows: Vec<(f64, Vec<f64>)>,
}

/// Aligns the runs `a` and `b` field by field (see [`super::diff`]); the
/// Foxglove scene (`/scene`, `/tf`) is left out.
///
/// # Errors
/// As [`super::diff`].
pub fn differences(a: &Path, b: &Path, options: &DiffOptions) -> Result<Differences, ReplayError> {
    let (report, mut series) = diff_with_series(a, b, options)?;
    // The scene's geometry is a drawing of the data, not data: not differenced.
    let drawing = [Topic::Scene.name(), Topic::Tf.name()];
    series.retain(|s| !drawing.contains(&s.topic));
    Ok(Differences {
        report,
        topics: group_by_topic(series),
    })
}

fn group_by_topic(series: Vec<Series>) -> BTreeMap<String, TopicDifferences> {
    let mut by_topic: BTreeMap<String, Vec<Series>> = BTreeMap::new();
    for s in series {
        by_topic.entry(s.topic.clone()).or_default().push(s);
    }
    by_topic
        .into_iter()
        .map(|(topic, fields)| {
            // Rows keyed by the exact key: every field of a topic is paired
            // at the same keys (one emit per aligned pair), a field missing
            // at a key stays NaN.
            let mut rows: BTreeMap<u64, Vec<f64>> = BTreeMap::new();
            let n = fields.len();
            for (k, s) in fields.iter().enumerate() {
                for &(key, a, b) in &s.points {
                    rows.entry(key.to_bits())
                        .or_insert_with(|| vec![f64::NAN; n])[k] = a - b;
                }
            }
            let mut rows: Vec<(f64, Vec<f64>)> = rows
                .into_iter()
                .map(|(bits, v)| (f64::from_bits(bits), v))
                .collect();
            rows.sort_by(|x, y| x.0.total_cmp(&y.0));
            (
                topic,
                TopicDifferences {
                    fields: fields.into_iter().map(|s| s.field).collect(),
                    rows,
                },
            )
        })
        .collect()
}

/// What a replay wrote.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ReplaySummary {
    /// Messages re-published per run name.
    pub messages: BTreeMap<String, u64>,
    /// `/diff/…` topics written, and their rows.
    pub diff_topics: BTreeMap<String, usize>,
    /// Set when the replay was interrupted: the latest log time written [s].
    /// The file is then valid, holds the messages written so far and ends
    /// with a `/run/summary` of status `INTERRUPTED`.
    pub interrupted: Option<f64>,
}

/// Topic of a run's channel in the replay, e.g. `/runs/a/bridge/midspan`.
pub fn run_topic(name: &str, topic: &str) -> String {
    format!("/runs/{name}/{}", topic.trim_start_matches('/'))
}

/// Topic of a topic's differences, e.g. `/diff/bridge/midspan`.
pub fn diff_topic(topic: &str) -> String {
    format!("/diff/{}", topic.trim_start_matches('/'))
}

/// Field name in a `vbi.diff.*` message for a field path: `wheels[1].force`
/// → `wheels_1_force` (a protobuf identifier).
pub fn diff_field_name(path: &str) -> String {
    let mut out = String::new();
    for c in path.chars() {
        match c {
            c if c.is_ascii_alphanumeric() => out.push(c),
            ']' => {}
            _ => {
                if !out.ends_with('_') {
                    out.push('_');
                }
            }
        }
    }
    let out = out.trim_end_matches('_').to_owned();
    if out.starts_with(|c: char| c.is_ascii_digit()) || out.is_empty() {
        format!("f_{out}")
    } else {
        out
    }
}

/// The `vbi.diff.<Topic>` message type of one topic's differences, as a
/// binary `FileDescriptorSet` (the MCAP schema data), and its full name.
pub fn diff_schema(topic: &str, fields: &[String]) -> (String, Vec<u8>) {
    use prost_types::field_descriptor_proto::{Label, Type};
    use prost_types::{
        DescriptorProto, FieldDescriptorProto, FileDescriptorProto, FileDescriptorSet,
    };
    let mut name: String = topic
        .split(|c: char| !c.is_ascii_alphanumeric())
        .filter(|s| !s.is_empty())
        .map(|s| {
            let mut c = s.chars();
            c.next()
                .map(|f| f.to_ascii_uppercase().to_string() + c.as_str())
                .unwrap_or_default()
        })
        .collect();
    if name.is_empty() || name.starts_with(|c: char| c.is_ascii_digit()) {
        name = format!("Topic{name}");
    }
    let mut used: BTreeMap<String, usize> = BTreeMap::new();
    let field = fields
        .iter()
        .enumerate()
        .map(|(k, path)| {
            let base = diff_field_name(path);
            let n = used.entry(base.clone()).or_insert(0);
            *n += 1;
            let unique = if *n == 1 { base } else { format!("{base}_{n}") };
            FieldDescriptorProto {
                name: Some(unique),
                number: Some(k as i32 + 1),
                label: Some(Label::Optional as i32),
                r#type: Some(Type::Double as i32),
                ..Default::default()
            }
        })
        .collect();
    let set = FileDescriptorSet {
        file: vec![FileDescriptorProto {
            name: Some(format!("vbi/diff/{name}.proto")),
            package: Some("vbi.diff".into()),
            message_type: vec![DescriptorProto {
                name: Some(name.clone()),
                field,
                ..Default::default()
            }],
            syntax: Some("proto3".into()),
            ..Default::default()
        }],
    };
    (format!("vbi.diff.{name}"), set.encode_to_vec())
}

/// Encodes one row of differences as a `vbi.diff.*` message (field k + 1 =
/// `values[k]`; NaN where unpaired).
pub fn encode_diff_row(values: &[f64], buf: &mut Vec<u8>) {
    buf.clear();
    for (k, v) in values.iter().enumerate() {
        // proto3: a zero is the default and is not written (so decoders
        // re-encode the same bytes).
        if *v != 0.0 {
            prost::encoding::double::encode(k as u32 + 1, v, buf);
        }
    }
}

/// Root frame of a replay: every run's bridge frame hangs from it.
pub const WORLD_FRAME: &str = "world";
/// Topic of the replay-wide transforms `world` → `runs/<name>/bridge`.
pub const REPLAY_TF: &str = "/tf";
/// Topic of the run labels of a replay's 3-D scene.
pub const LABELS_TOPIC: &str = "/runs/labels";
/// Spacing of two runs' bridges in a replay's 3-D scene, over the larger
/// of the deck width and 0.25 × the drawn road length \[-\] (room for the labels).
const RUN_SPACING: f64 = 1.5;

/// Frame `frame` of run `name` in a replay, e.g. `runs/a/vehicles/0`.
pub fn run_frame(name: &str, frame: &str) -> String {
    format!("runs/{name}/{frame}")
}

/// The (x0, x1, y0, y1) extent \[m\] of the meshes and lines of `update`,
/// `None` without geometry.
pub fn scene_extent(update: &SceneUpdate) -> Option<(f64, f64, f64, f64)> {
    let (mut x0, mut x1) = (f64::INFINITY, f64::NEG_INFINITY);
    let (mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY);
    for e in &update.entities {
        let points = e
            .triangles
            .iter()
            .flat_map(|t| t.points.iter())
            .chain(e.lines.iter().flat_map(|l| l.points.iter()));
        for p in points {
            x0 = x0.min(p.x);
            x1 = x1.max(p.x);
            y0 = y0.min(p.y);
            y1 = y1.max(p.y);
        }
    }
    (x1 >= x0 && y1 >= y0).then_some((x0, x1, y0, y1))
}

/// Spacing \[m\] a scene of extent `extent` needs beside another:
/// [`RUN_SPACING`] × the larger of its y extent and 0.25 × its x extent;
/// 0 without geometry.
pub fn scene_spacing(extent: Option<(f64, f64, f64, f64)>) -> f64 {
    extent.map_or(0.0, |(x0, x1, y0, y1)| {
        RUN_SPACING * (y1 - y0).max(0.25 * (x1 - x0))
    })
}

/// Renames the frames of one scene message into run `name`'s namespace.
fn rename_scene(name: &str, update: &mut SceneUpdate) {
    for e in &mut update.entities {
        e.frame_id = run_frame(name, &e.frame_id);
    }
}

fn rename_transform(name: &str, tf: &mut FrameTransform) {
    tf.parent_frame_id = run_frame(name, &tf.parent_frame_id);
    tf.child_frame_id = run_frame(name, &tf.child_frame_id);
}

/// A run's 3-D scene message re-encoded with its frames renamed; `None`
/// for a channel that is not part of the scene.
fn renamed(
    name: &str,
    schema: &str,
    data: &[u8],
    buf: &mut Vec<u8>,
) -> Option<Result<(), prost::DecodeError>> {
    let result = match schema {
        "foxglove.SceneUpdate" => SceneUpdate::decode(data).map(|mut m| {
            rename_scene(name, &mut m);
            reencode(&m, buf);
        }),
        "foxglove.FrameTransforms" => FrameTransforms::decode(data).map(|mut m| {
            m.transforms
                .iter_mut()
                .for_each(|tf| rename_transform(name, tf));
            reencode(&m, buf);
        }),
        "foxglove.FrameTransform" => FrameTransform::decode(data).map(|mut m| {
            rename_transform(name, &mut m);
            reencode(&m, buf);
        }),
        _ => return None,
    };
    Some(result)
}

fn reencode<M: Message>(m: &M, buf: &mut Vec<u8>) {
    buf.clear();
    buf.reserve(m.encoded_len());
    m.encode_raw(buf);
}

/// The extent of the first `/scene` frame of `rec` (see [`scene_extent`]).
///
/// # Errors
/// [`ReplayError`] of the recording.
pub fn first_scene_extent(rec: &Recording) -> Result<Option<(f64, f64, f64, f64)>, ReplayError> {
    let Some(ch) = rec.channels().values().find(|c| {
        rec.schema(c.schema_id)
            .is_some_and(|s| s.name == "foxglove.SceneUpdate")
    }) else {
        return Ok(None);
    };
    let mut stream = rec.messages(Some(std::iter::once(ch.id).collect()))?;
    let Some(m) = stream.next_message()? else {
        return Ok(None);
    };
    Ok(SceneUpdate::decode(m.data)
        .ok()
        .and_then(|u| scene_extent(&u)))
}

/// Lateral offsets \[m\] of the runs' bridges in a replay from the
/// spacing each scene needs: run 0 at 0, each next one the largest spacing
/// further towards −y.
pub fn run_offsets(widths: &[f64]) -> Vec<f64> {
    let spacing = widths.iter().copied().fold(0.0, f64::max);
    (0..widths.len()).map(|k| -(k as f64) * spacing).collect()
}

/// Re-publishes `inputs` into one MCAP at `out`, with `/diff/…` when there
/// are two (time alignment only: MCAP log times are times).
///
/// # Errors
/// [`ReplayError`] of an input, [`ReplayError::Inputs`] for position
/// alignment, [`ReplayError::Output`] if `out` cannot be written (no partial
/// file is left).
pub fn replay_to_mcap(
    inputs: &[RunInput],
    options: &DiffOptions,
    out: &Path,
) -> Result<ReplaySummary, ReplayError> {
    replay_to_mcap_until(inputs, options, out, &AtomicBool::new(false))
}

/// [`replay_to_mcap`], stopped early when `interrupt` is set (checked
/// before every message): the output is then closed as a valid MCAP with the
/// messages written so far and a `/run/summary` of status `INTERRUPTED`, and
/// [`ReplaySummary::interrupted`] is set.
///
/// # Errors
/// As [`replay_to_mcap`].
pub fn replay_to_mcap_until(
    inputs: &[RunInput],
    options: &DiffOptions,
    out: &Path,
    interrupt: &AtomicBool,
) -> Result<ReplaySummary, ReplayError> {
    if options.align == Alignment::Position {
        return Err(ReplayError::Inputs {
            reason: "--align position cannot be replayed into an MCAP (its log times are \
                     times): use --rerun, or align by time"
                .into(),
        });
    }
    let paths: Vec<&Path> = inputs.iter().map(|i| i.path.as_path()).collect();
    crate::record::output::refuse_inputs(out, &paths).map_err(|e| ReplayError::Inputs {
        reason: e.to_string(),
    })?;
    let out_err = |e: crate::record::RecordError| ReplayError::Output {
        path: out.to_path_buf(),
        reason: e.to_string(),
    };
    // Differences first: a failing input then leaves no output at all.
    let diffs = match inputs {
        [a, b] => Some(differences(&a.path, &b.path, options)?),
        _ => None,
    };
    let recordings: Vec<Recording> = inputs
        .iter()
        .map(|i| Recording::open(&i.path))
        .collect::<Result<_, _>>()?;
    let mut widths = Vec::with_capacity(recordings.len());
    for rec in &recordings {
        widths.push(scene_spacing(first_scene_extent(rec)?));
    }
    let offsets = run_offsets(&widths);
    let mut sink = McapSink::create(out).map_err(out_err)?;
    let mut summary = ReplaySummary::default();
    let with_scene: Vec<bool> = widths.iter().map(|w| *w > 0.0).collect();
    write_run_frames(&mut sink, inputs, &offsets, &with_scene).map_err(out_err)?;
    let mut buf = Vec::new();
    let mut last_ns = 0;
    for (input, rec) in inputs.iter().zip(&recordings) {
        let routes = add_run_channels(&mut sink, input, rec).map_err(out_err)?;
        for a in rec.attachment_data()? {
            sink.attach(
                &format!("runs/{}/{}", input.name, a.name),
                &a.media_type,
                &a.data,
            )
            .map_err(out_err)?;
        }
        let mut stream = rec.messages(None)?;
        let mut count = 0;
        while let Some(m) = stream.next_message()? {
            if interrupt.load(Ordering::Relaxed) {
                break;
            }
            let Some((id, schema, topic)) = routes.get(&m.channel) else {
                continue;
            };
            match schema
                .as_deref()
                .and_then(|s| renamed(&input.name, s, m.data, &mut buf))
            {
                Some(Ok(())) => sink.write_raw(*id, m.log_time, &buf).map_err(out_err)?,
                Some(Err(e)) => {
                    return Err(decode_error(
                        rec,
                        topic,
                        schema.as_deref().unwrap_or_default(),
                        m.log_time,
                        e,
                    ))
                }
                None => sink.write_raw(*id, m.log_time, m.data).map_err(out_err)?,
            }
            last_ns = last_ns.max(m.log_time);
            count += 1;
        }
        summary.messages.insert(input.name.clone(), count);
        if interrupt.load(Ordering::Relaxed) {
            break;
        }
    }
    if interrupt.load(Ordering::Relaxed) {
        let written: u64 = summary.messages.values().sum();
        let time = write_interrupted(&mut sink, written, last_ns).map_err(out_err)?;
        sink.finish().map_err(out_err)?;
        summary.interrupted = Some(time);
        return Ok(summary);
    }
    if let Some(d) = &diffs {
        write_diff_topics(&mut sink, d, &mut summary, &mut buf).map_err(out_err)?;
    }
    sink.finish().map_err(out_err)?;
    Ok(summary)
}

/// A message of `rec` on `topic` at `t` \[ns\] that does not decode as `schema`.
fn decode_error(
    rec: &Recording,
    topic: &str,
    schema: &str,
    t: u64,
    e: prost::DecodeError,
) -> ReplayError {
    ReplayError::Decode {
        path: rec.path().to_path_buf(),
        topic: topic.to_owned(),
        schema: schema.to_owned(),
        log_time_ns: t,
        reason: e.to_string(),
    }
}

/// The `/run/summary` of a replay stopped by a signal after `written`
/// messages, the last at `last_ns`; the simulated time reached \[s\].
fn write_interrupted(sink: &mut McapSink, written: u64, last_ns: u64) -> Result<f64, RecordError> {
    let ch = sink.add_topic(Topic::RunSummary)?;
    let time = last_ns as f64 / crate::record::topics::NS_PER_S;
    let message = crate::record::proto::RunSummary {
        method: "replay".to_owned(),
        status: crate::record::proto::Status::Interrupted as i32,
        failure_reason: format!(
            "replay interrupted by a signal (Ctrl-C, SIGTERM or SIGHUP) after {written} \
             messages; no /diff topics written"
        ),
        simulated_time: time,
        ..Default::default()
    };
    sink.write(ch, last_ns, &message)?;
    Ok(time)
}

/// Where the messages of one channel of a run go: the replay's channel,
/// the protobuf schema name when its messages are renamed into the run's
/// frames, and the input topic (for errors).
type Route = (ChannelId, Option<String>, String);

/// The channels of run `input` (recording `rec`) under `/runs/<name>`, and
/// its metadata records; the route of each input channel.
fn add_run_channels(
    sink: &mut McapSink,
    input: &RunInput,
    rec: &Recording,
) -> Result<BTreeMap<u16, Route>, RecordError> {
    let mut routes = BTreeMap::new();
    for ch in rec.channels().values() {
        let (name, encoding, data) = match rec.schema(ch.schema_id) {
            Some(s) => (s.name.as_str(), s.encoding.as_str(), s.data.as_slice()),
            None => ("", "", &[][..]),
        };
        let id = sink.add_raw_channel(
            &run_topic(&input.name, &ch.topic),
            name,
            encoding,
            data,
            &ch.message_encoding,
        )?;
        let protobuf = encoding == SCHEMA_ENCODING && ch.message_encoding == MESSAGE_ENCODING;
        routes.insert(
            ch.id,
            (id, protobuf.then(|| name.to_owned()), ch.topic.clone()),
        );
    }
    for (key, entries) in rec.metadata() {
        let entries: BTreeMap<String, String> = entries.clone();
        sink.write_metadata(&format!("runs/{}/{key}", input.name), &entries)?;
    }
    Ok(routes)
}

/// The frames that place each run's bridge side by side (`/tf`) and the
/// run's name above its deck; nothing if no run has a scene.
fn write_run_frames(
    sink: &mut McapSink,
    inputs: &[RunInput],
    offsets: &[f64],
    with_scene: &[bool],
) -> Result<(), RecordError> {
    if !with_scene.iter().any(|s| *s) {
        return Ok(());
    }
    // Where each run's bridge sits, and its name above the deck.
    let tf_ch = sink.add_channel(REPLAY_TF, &Topic::Tf.schema_name())?;
    let label_ch = sink.add_channel(LABELS_TOPIC, &Topic::Scene.schema_name())?;
    let mut tfs = FrameTransforms::default();
    let mut labels = SceneUpdate::default();
    for ((input, y), _) in inputs.iter().zip(offsets).zip(with_scene).filter(|x| *x.1) {
        let bridge = run_frame(&input.name, crate::scene::BRIDGE_FRAME);
        tfs.transforms.push(FrameTransform {
            timestamp: Some(prost_types::Timestamp::default()),
            parent_frame_id: WORLD_FRAME.to_owned(),
            child_frame_id: bridge.clone(),
            translation: Some(crate::record::proto::foxglove::Vector3 {
                x: 0.0,
                y: *y,
                z: 0.0,
            }),
            rotation: Some(crate::record::proto::foxglove::Quaternion {
                x: 0.0,
                y: 0.0,
                z: 0.0,
                w: 1.0,
            }),
        });
        labels.entities.push(SceneEntity {
            timestamp: Some(prost_types::Timestamp::default()),
            frame_id: bridge,
            id: format!("label/{}", input.name),
            frame_locked: true,
            texts: vec![TextPrimitive {
                pose: Some(crate::record::proto::foxglove::Pose {
                    position: Some(crate::record::proto::foxglove::Vector3 {
                        x: 0.0,
                        y: 0.0,
                        z: 1.0,
                    }),
                    orientation: None,
                }),
                billboard: true,
                font_size: 14.0,
                scale_invariant: true,
                color: Some(crate::record::proto::foxglove::Color {
                    r: 1.0,
                    g: 1.0,
                    b: 1.0,
                    a: 1.0,
                }),
                text: format!("run {}", input.name),
            }],
            ..Default::default()
        });
    }
    sink.write(tf_ch, 0, &tfs)?;
    sink.write(label_ch, 0, &labels)?;
    Ok(())
}

/// The `/diff/…` topics of `d`, one per topic with aligned rows, counted
/// in `summary`.
fn write_diff_topics(
    sink: &mut McapSink,
    d: &Differences,
    summary: &mut ReplaySummary,
    buf: &mut Vec<u8>,
) -> Result<(), RecordError> {
    for (topic, t) in &d.topics {
        if t.rows.is_empty() {
            continue;
        }
        let (schema_name, schema) = diff_schema(topic, &t.fields);
        let id = sink.add_raw_channel(
            &diff_topic(topic),
            &schema_name,
            SCHEMA_ENCODING,
            &schema,
            MESSAGE_ENCODING,
        )?;
        for (key, values) in &t.rows {
            encode_diff_row(values, buf);
            let ns = time_ns(*key);
            sink.write_raw(id, ns, buf)?;
        }
        summary.diff_topics.insert(diff_topic(topic), t.rows.len());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_default_to_stems_and_clash_is_refused() {
        let p = |s: &str| PathBuf::from(s);
        let got = run_inputs(&[p("a/coupled.mcap"), p("b/full.mcap")], &[]).unwrap();
        assert_eq!(got[0].name, "coupled");
        assert_eq!(got[1].name, "full");
        assert!(run_inputs(&[p("a/x.mcap"), p("b/x.mcap")], &[]).is_err());
        assert!(run_inputs(&[p("x.mcap")], &["bad name".into()]).is_err());
        assert!(run_inputs(&[p("x.mcap")], &["a".into(), "b".into()]).is_err());
        assert!(run_inputs(&[], &[]).is_err());
    }

    #[test]
    fn diff_schema_decodes_with_its_field_names() {
        let fields = vec![
            "wheels[1].force".to_string(),
            "q[3]".into(),
            "displacement".into(),
        ];
        let (name, set) = diff_schema("/vehicles/0/contacts", &fields);
        assert_eq!(name, "vbi.diff.Vehicles0Contacts");
        let pool = prost_reflect::DescriptorPool::decode(set.as_slice()).unwrap();
        let desc = pool.get_message_by_name(&name).unwrap();
        let mut buf = Vec::new();
        encode_diff_row(&[1.5, -2.0, 0.25], &mut buf);
        let msg = prost_reflect::DynamicMessage::decode(desc, buf.as_slice()).unwrap();
        let get = |f: &str| msg.get_field_by_name(f).unwrap().as_f64().unwrap();
        assert_eq!(
            (get("wheels_1_force"), get("q_3"), get("displacement")),
            (1.5, -2.0, 0.25)
        );
    }
}
