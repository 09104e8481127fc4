//! `vbi replay … --rerun TARGET`: each recording's protobuf channels
//! flattened (any schema, from its embedded descriptors) into scalar series
//! under `runs/<name>/<topic>/<field>` (the paths of
//! [`crate::viewer::paths`], as a live run uses), each run's `/scene`
//! re-drawn under `runs/<name>/scene`, and with two runs the differences
//! a − b under `diff/<topic>/<field>`, aligned as `vbi diff` aligns.
//!
//! Timelines: `sim_time` from each message's log time; `step` from it and
//! the run's `dt` (metadata `vbi.run`); differences aligned by position go
//! on a `position_mm` sequence timeline instead.

use super::blueprint::replay_blueprint;
use super::scene::log_scene;
use super::style::series_style;
use super::{
    open, recording_id, send_properties, summary_text, write_error, RerunError, SIM_TIME, STEP,
};
use crate::mcap_read::{ReadError, Recording};
use crate::record::proto::foxglove::SceneUpdate;
use crate::record::proto::RunSummary;
use crate::record::topics::{MESSAGE_ENCODING, SCHEMA_ENCODING};
use crate::replay::flatten::message_descriptor;
use crate::replay::relog::{differences, first_scene_extent, run_offsets, scene_spacing, RunInput};
use crate::replay::{Alignment, DiffOptions, FieldTable, Flattener, ReplayError};
use crate::viewer::paths::{entity_path, series_name};
use crate::viewer::RerunTarget;
use ::rerun::{
    components::Radius, Points3D, RecordingStream, Scalars, SeriesLines, TextDocument, TimeColumn,
    Transform3D, ViewCoordinates,
};
use prost::Message;
use std::collections::BTreeMap;

/// Why a replay into Rerun failed.
#[derive(Debug, thiserror::Error)]
pub enum ReplayToRerunError {
    /// An input could not be read or aligned.
    #[error(transparent)]
    Replay(#[from] ReplayError),
    /// The stream failed.
    #[error(transparent)]
    Rerun(#[from] RerunError),
}

impl From<ReadError> for ReplayToRerunError {
    fn from(e: ReadError) -> Self {
        Self::Replay(e.into())
    }
}

/// What a replay sent.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RerunReplaySummary {
    /// Scalar series per run name.
    pub series: BTreeMap<String, usize>,
    /// Scene frames per run name.
    pub scene_frames: BTreeMap<String, usize>,
    /// Difference series.
    pub diff_series: usize,
}

/// One entity's samples.
#[derive(Default)]
struct Column {
    field: String,
    times: Vec<f64>,
    steps: Vec<i64>,
    values: Vec<f64>,
}

/// Replays `inputs` into one Rerun stream at `target`.
///
/// # Errors
/// [`ReplayToRerunError`].
pub fn replay_to_rerun(
    inputs: &[RunInput],
    options: &DiffOptions,
    target: &RerunTarget,
) -> Result<RerunReplaySummary, ReplayToRerunError> {
    let diffs = match inputs {
        [a, b] => Some(differences(&a.path, &b.path, options)?),
        _ => None,
    };
    let recordings: Vec<Recording> = inputs
        .iter()
        .map(|i| Recording::open(&i.path))
        .collect::<Result<_, _>>()?;
    let vehicles = recordings
        .iter()
        .map(|r| {
            r.channels()
                .values()
                .filter(|c| c.topic.ends_with("/contacts") && c.topic.starts_with("/vehicles/"))
                .count()
        })
        .max()
        .unwrap_or(0);
    let names: Vec<String> = inputs.iter().map(|i| i.name.clone()).collect();
    let identity: String = inputs
        .iter()
        .map(|i| format!("{}={}\n", i.name, i.path.display()))
        .collect();
    let meta = |r: &Recording, key: &str| -> String {
        r.metadata()
            .get(crate::record::topics::RUN_METADATA)
            .and_then(|m| m.get(key))
            .cloned()
            .unwrap_or_default()
    };
    // `example1-case1 · coupled vs uncoupled-modal`, or the run names when
    // the configs differ.
    let configs: Vec<String> = recordings.iter().map(|r| meta(r, "name")).collect();
    let methods: Vec<String> = recordings.iter().map(|r| meta(r, "method")).collect();
    let title = if configs.iter().all(|c| *c == configs[0]) && !configs[0].is_empty() {
        format!("{} · {}", configs[0], methods.join(" vs "))
    } else {
        format!("replay {}", names.join(" vs "))
    };
    let duration = recordings
        .iter()
        .filter_map(|r| {
            let steps: f64 = meta(r, "steps").parse().ok()?;
            let dt: f64 = meta(r, "dt").parse().ok()?;
            Some(steps * dt)
        })
        .fold(0.0, f64::max);
    let timeline = match (options.align, &diffs) {
        (Alignment::Position, Some(_)) => "position_mm",
        _ => SIM_TIME,
    };
    let rec = open(
        target,
        &recording_id(&identity),
        &title,
        replay_blueprint(&names, vehicles, diffs.is_some(), timeline, duration),
    )?;
    let t = target.to_string();
    rec.log_static("runs", &ViewCoordinates::RIGHT_HAND_Z_UP())
        .map_err(|e| write_error(&t, e))?;
    for (input, r) in inputs.iter().zip(&recordings) {
        let entries = ["name", "method", "dt", "steps", "version"].map(|key| (key, meta(r, key)));
        send_properties(&rec, &t, &format!("runs/{}", input.name), &entries)?;
    }
    // Scenes side by side across the deck, each labelled with its run.
    let mut extents = Vec::with_capacity(recordings.len());
    for r in &recordings {
        extents.push(first_scene_extent(r)?);
    }
    let spacings: Vec<f64> = extents.iter().map(|e| scene_spacing(*e)).collect();
    let offsets = run_offsets(&spacings);
    if inputs.len() > 1 {
        for ((input, extent), y) in inputs.iter().zip(&extents).zip(&offsets) {
            let Some((x0, x1, _, y1)) = extent else {
                continue;
            };
            let base = format!("runs/{}/scene", input.name);
            rec.log_static(
                base.as_str(),
                &Transform3D::from_translation([0.0, *y as f32, 0.0]),
            )
            .map_err(|e| write_error(&t, e))?;
            rec.log_static(
                format!("{base}/run_label"),
                &Points3D::new([[
                    (0.5 * (x0 + x1)) as f32,
                    *y1 as f32,
                    (0.3 * (x1 - x0)) as f32,
                ]])
                .with_labels([format!("run {}", input.name)])
                .with_show_labels(true)
                .with_radii([Radius::new_ui_points(3.0)]),
            )
            .map_err(|e| write_error(&t, e))?;
        }
    }
    let mut summary = RerunReplaySummary::default();
    let n = inputs.len();
    for (k, (input, recording)) in inputs.iter().zip(&recordings).enumerate() {
        let (series, frames) = replay_one(&rec, &t, input, recording, (k, n))?;
        summary.series.insert(input.name.clone(), series);
        summary.scene_frames.insert(input.name.clone(), frames);
    }
    if let Some(d) = diffs {
        for (topic, td) in &d.topics {
            for (k, field) in td.fields.iter().enumerate() {
                let path = entity_path("diff", topic, field);
                rec.log_static(
                    path.as_str(),
                    &SeriesLines::new()
                        .with_names([format!("Δ {}", series_name(field))])
                        .with_widths([1.5]),
                )
                .map_err(|e| write_error(&t, e))?;
                let keys = td.rows.iter().map(|(key, _)| *key);
                let index = match options.align {
                    Alignment::Time => TimeColumn::new_duration_secs(SIM_TIME, keys),
                    Alignment::Position => TimeColumn::new_sequence(
                        "position_mm",
                        keys.map(|x| (x * 1e3).round() as i64),
                    ),
                };
                let values = td.rows.iter().map(|(_, v)| v[k]);
                let columns = Scalars::new(values)
                    .columns_of_unit_batches()
                    .map_err(|e| write_error(&t, e))?;
                rec.send_columns(path.as_str(), [index], columns)
                    .map_err(|e| write_error(&t, e))?;
                summary.diff_series += 1;
            }
        }
    }
    rec.flush_blocking().map_err(|e| write_error(&t, e))?;
    Ok(summary)
}

/// Sends one run; returns (series, scene frames).
fn replay_one(
    rec: &RecordingStream,
    target: &str,
    input: &RunInput,
    recording: &Recording,
    slot: (usize, usize),
) -> Result<(usize, usize), ReplayToRerunError> {
    let prefix = format!("runs/{}", input.name);
    let dt: Option<f64> = recording
        .metadata()
        .get(crate::record::topics::RUN_METADATA)
        .and_then(|m| m.get("dt"))
        .and_then(|v| v.parse().ok())
        .filter(|dt: &f64| *dt > 0.0);
    // Per channel: how its messages are read.
    enum Route {
        Scene,
        Summary,
        Fields {
            topic: String,
            flattener: Box<Flattener>,
            table: FieldTable,
            columns: Vec<Option<usize>>,
        },
    }
    let mut routes: BTreeMap<u16, Route> = BTreeMap::new();
    for ch in recording.channels().values() {
        let Some(schema) = recording.schema(ch.schema_id) else {
            continue;
        };
        if schema.encoding != SCHEMA_ENCODING || ch.message_encoding != MESSAGE_ENCODING {
            continue;
        }
        if schema.name == "foxglove.SceneUpdate" {
            routes.insert(ch.id, Route::Scene);
            continue;
        }
        if schema.name == "vbi.RunSummary" {
            routes.insert(ch.id, Route::Summary);
            continue;
        }
        if schema.name.starts_with("foxglove.") {
            // `/tf` repeats the body poses the scene already draws.
            continue;
        }
        let descriptor = message_descriptor(schema).map_err(|reason| ReplayError::Schema {
            path: recording.path().to_path_buf(),
            topic: ch.topic.clone(),
            schema: schema.name.clone(),
            reason,
        })?;
        routes.insert(
            ch.id,
            Route::Fields {
                topic: ch.topic.clone(),
                flattener: Box::new(Flattener::new(descriptor, 0, false)),
                table: FieldTable::new(Vec::new()),
                columns: Vec::new(),
            },
        );
    }
    let mut entities: Vec<(String, Column)> = Vec::new();
    let mut index: BTreeMap<String, usize> = BTreeMap::new();
    let mut frames = 0;
    let mut stream = recording.messages(None)?;
    let mut seq: u64 = 0;
    while let Some(m) = stream.next_message()? {
        let Some(route) = routes.get_mut(&m.channel) else {
            continue;
        };
        let t = m.log_time as f64 * 1e-9;
        let step = match dt {
            Some(dt) => (t / dt).round() as i64,
            None => seq as i64,
        };
        seq += 1;
        match route {
            Route::Summary => {
                // A summary of another version's schema is simply not shown.
                if let Ok(summary) = RunSummary::decode(m.data) {
                    rec.log_static(
                        format!("{prefix}/run/summary"),
                        &TextDocument::new(summary_text(&summary)),
                    )
                    .map_err(|e| write_error(target, e))?;
                }
            }
            Route::Scene => {
                let update = SceneUpdate::decode(m.data).map_err(|e| ReplayError::Decode {
                    path: recording.path().to_path_buf(),
                    topic: "/scene".into(),
                    schema: "foxglove.SceneUpdate".into(),
                    log_time_ns: m.log_time,
                    reason: e.to_string(),
                })?;
                rec.set_duration_secs(SIM_TIME, t);
                rec.set_time_sequence(STEP, step);
                log_scene(rec, target, &format!("{prefix}/"), &update)?;
                frames += 1;
            }
            Route::Fields {
                topic,
                flattener,
                table,
                columns,
            } => {
                let row =
                    flattener
                        .flatten(m.data, table)
                        .map_err(|reason| ReplayError::Decode {
                            path: recording.path().to_path_buf(),
                            topic: topic.clone(),
                            schema: flattener.type_name().to_owned(),
                            log_time_ns: m.log_time,
                            reason,
                        })?;
                for (id, v) in row.iter().enumerate() {
                    let Some(v) = v else { continue };
                    if columns.len() <= id {
                        columns.resize(id + 1, None);
                    }
                    let slot = *columns[id].get_or_insert_with(|| {
                        let field = table.name(id).unwrap_or_default().to_owned();
                        let path = entity_path(&prefix, topic, &field);
                        *index.entry(path.clone()).or_insert_with(|| {
                            entities.push((
                                path,
                                Column {
                                    field,
                                    ..Default::default()
                                },
                            ));
                            entities.len() - 1
                        })
                    });
                    let c = &mut entities[slot].1;
                    c.times.push(t);
                    c.steps.push(step);
                    c.values.push(*v);
                }
            }
        }
    }
    // Vehicle i's first wheel in traffic order, from the contact paths seen.
    let mut per_vehicle: BTreeMap<usize, usize> = BTreeMap::new();
    for (path, _) in &entities {
        let rest = path.strip_prefix(&format!("{prefix}/vehicles/"));
        if let Some((i, j)) = rest.and_then(|r| {
            let mut p = r.split('/');
            let i: usize = p.next()?.parse().ok()?;
            (p.next()? == "contacts" && p.next()? == "force").then_some(())?;
            Some((i, p.next()?.parse::<usize>().ok()?))
        }) {
            let n = per_vehicle.entry(i).or_insert(0);
            *n = (*n).max(j + 1);
        }
    }
    let vehicles = per_vehicle.keys().next_back().map_or(0, |i| i + 1);
    let mut first_wheel = vec![0; vehicles];
    let mut wheels = 0;
    for (i, first) in first_wheel.iter_mut().enumerate() {
        *first = wheels;
        wheels += per_vehicle.get(&i).copied().unwrap_or(0);
    }
    for (path, c) in &entities {
        let local = path
            .strip_prefix(&format!("{prefix}/"))
            .unwrap_or(path.as_str());
        rec.log_static(
            path.as_str(),
            &series_style(
                local,
                &c.field,
                Some(slot),
                &input.name,
                &first_wheel,
                wheels,
            ),
        )
        .map_err(|e| write_error(target, e))?;
        let columns = Scalars::new(c.values.iter().copied())
            .columns_of_unit_batches()
            .map_err(|e| write_error(target, e))?;
        rec.send_columns(
            path.as_str(),
            [
                TimeColumn::new_duration_secs(SIM_TIME, c.times.iter().copied()),
                TimeColumn::new_sequence(STEP, c.steps.iter().copied()),
            ],
            columns,
        )
        .map_err(|e| write_error(target, e))?;
    }
    Ok((entities.len(), frames))
}
