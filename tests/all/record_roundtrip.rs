//! MCAP write → read round trips of the recording layer (`vbi::record`):
//! a synthetic recording with every channel type and two vehicles, read back
//! with the `mcap` crate, with `inspect`, and with the official Python
//! packages (tests/python/decode_all.py).
//!
//! Floats are compared exactly: protobuf stores an f64 as its 8 bytes, so a
//! round trip that changes a single bit is a bug, not a tolerance question.

use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use mcap::{MessageStream, Summary};
use prost::{Message, Name};
use vbi::config::schema::ChunkCompression;
use vbi::record::mcap_sink::partial_path;
use vbi::record::proto::{
    DescriptorIndex, MidspanDeflection, ModalState, RunSummary, Status, VehicleState, WheelContact,
    WheelContacts, FILE_DESCRIPTOR_SET,
};
use vbi::record::{inspect, inspect::IndexSource, McapSink, RecordError, Topic};

/// Recorded steps per channel.
const STEPS: u64 = 300;
/// Recording interval Δt = 1 ms [ns].
const DT_NS: u64 = 1_000_000;
const DT_S: f64 = 1e-3;
const VEHICLES: usize = 2;
const MODES: usize = 3;
/// Channels per recording: midspan, modal, 2 × (state, contacts), summary.
const CHANNELS: usize = 2 + 2 * VEHICLES + 1;
const CONFIG_TOML: &str = "[bridge]\nlength = 25.0\n";

/// A fresh, empty scratch directory for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("record_roundtrip")
        .join(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create scratch dir");
    dir
}

fn time(k: u64) -> f64 {
    k as f64 * DT_S
}

fn midspan(k: u64) -> MidspanDeflection {
    let phase = PI * k as f64 / STEPS as f64;
    MidspanDeflection {
        displacement: -2.5e-3 * phase.sin() - 1e-5 * (40.0 * phase).sin(),
        velocity: -2.5e-3 * phase.cos() * PI / (STEPS as f64 * DT_S),
        acceleration: 0.3 * (40.0 * phase).cos(),
        static_displacement: -2.5e-3 * phase.sin(),
        x: 12.5,
    }
}

fn modal(k: u64) -> ModalState {
    let t = time(k);
    let mode = |j: usize, d: u32| {
        let w = 2.0 * PI * 4.0 * (j + 1).pow(2) as f64;
        let amplitude = 1e-2 / (j + 1) as f64 * w.powi(d as i32);
        amplitude * (w * t + d as f64 * PI / 2.0).sin()
    };
    ModalState {
        q: (0..MODES).map(|j| mode(j, 0)).collect(),
        q_dot: (0..MODES).map(|j| mode(j, 1)).collect(),
        q_ddot: (0..MODES).map(|j| mode(j, 2)).collect(),
    }
}

fn vehicle_state(i: usize, k: u64) -> VehicleState {
    let t = time(k);
    let speed = if i == 0 { 20.0 } else { -15.0 };
    VehicleState {
        dof_names: vec!["bounce".to_owned(), "pitch".to_owned()],
        z: vec![-0.01 + 1e-3 * (9.0 * t).sin(), 1e-4 * (11.0 * t).cos()],
        z_dot: vec![9e-3 * (9.0 * t).cos(), -1.1e-3 * (11.0 * t).sin()],
        z_ddot: vec![-8.1e-2 * (9.0 * t).sin(), -1.21e-2 * (11.0 * t).cos()],
        position: if i == 0 { -2.0 } else { 27.0 } + speed * t,
        speed,
    }
}

fn contacts(i: usize, k: u64) -> WheelContacts {
    let state = vehicle_state(i, k);
    let wheels = [-1.5, 1.5]
        .iter()
        .enumerate()
        .map(|(axle, &offset)| {
            let x = state.position + offset;
            let on_bridge = (0.0..=25.0).contains(&x);
            WheelContact {
                x,
                y: if i == 0 { -1.75 } else { 1.75 },
                force: 4.9e4 + 1e3 * (axle as f64 + 1.0) * (7.0 * time(k)).sin(),
                deck_displacement: if on_bridge {
                    -1e-3 * (PI * x / 25.0).sin()
                } else {
                    0.0
                },
                roughness: 2e-3 * (0.7 * x).sin(),
                on_bridge,
                static_force: 4.9e4,
                ..Default::default()
            }
        })
        .collect();
    WheelContacts { wheels }
}

fn run_summary() -> RunSummary {
    RunSummary {
        impact_factor: 1.137,
        max_dynamic_displacement: 2.51e-3,
        max_static_displacement: 2.5e-3,
        time_of_max_dynamic: 0.151,
        steps: STEPS * 10,
        dt: DT_S / 10.0,
        method: "coupled-central-difference".to_owned(),
        frequencies_hz: vec![4.0, 16.0, 36.0],
        vehicle_frequencies_hz: vec![1.43, 1.98, 1.43, 1.98],
        status: Status::Completed as i32,
        failure_reason: String::new(),
        simulated_time: time(STEPS),
        max_acceleration: 0.3,
        min_contact_force: 4.7e4,
        decimation: 10,
        stable_dt: 2.0e-4,
        ..RunSummary::default()
    }
}

fn metadata() -> BTreeMap<String, String> {
    BTreeMap::from([
        ("vbi_version".to_owned(), "0.1.0".to_owned()),
        ("seed".to_owned(), "42".to_owned()),
    ])
}

/// The synthetic recording: every channel type, two vehicles, STEPS samples
/// each at t = k·Δt, one run summary at t = STEPS·Δt, one metadata record,
/// one attachment.
fn write_synthetic(path: &Path) -> Result<(), RecordError> {
    write_synthetic_compressed(path, ChunkCompression::Zstd)
}

/// [`write_synthetic`] with chunks compressed by `compression`.
fn write_synthetic_compressed(
    path: &Path,
    compression: ChunkCompression,
) -> Result<(), RecordError> {
    let mut sink = McapSink::create_compressed(path, compression)?;
    let midspan_ch = sink.add_topic(Topic::Midspan)?;
    let modal_ch = sink.add_topic(Topic::Modal)?;
    let mut vehicle_chs = Vec::new();
    for i in 0..VEHICLES {
        vehicle_chs.push((
            sink.add_topic(Topic::VehicleState(i))?,
            sink.add_topic(Topic::VehicleContacts(i))?,
        ));
    }
    let summary_ch = sink.add_topic(Topic::RunSummary)?;
    sink.write_metadata("run", &metadata())?;
    sink.attach("config.toml", "application/toml", CONFIG_TOML.as_bytes())?;
    for k in 0..STEPS {
        let t_ns = k * DT_NS;
        sink.write(midspan_ch, t_ns, &midspan(k))?;
        sink.write(modal_ch, t_ns, &modal(k))?;
        for (i, &(state_ch, contacts_ch)) in vehicle_chs.iter().enumerate() {
            sink.write(state_ch, t_ns, &vehicle_state(i, k))?;
            sink.write(contacts_ch, t_ns, &contacts(i, k))?;
        }
    }
    sink.write(summary_ch, STEPS * DT_NS, &run_summary())?;
    sink.finish()
}

/// The same content through the raw `mcap` writer with no summary section at
/// all, so `inspect` must fall back to its linear scan.
fn write_without_summary(path: &Path) {
    let file = std::io::BufWriter::new(std::fs::File::create(path).expect("create"));
    let mut writer = mcap::WriteOptions::new()
        .compression_threads(0)
        .emit_statistics(false)
        .emit_summary_offsets(false)
        .emit_message_indexes(false)
        .emit_chunk_indexes(false)
        .emit_attachment_indexes(false)
        .emit_metadata_indexes(false)
        .repeat_channels(false)
        .repeat_schemas(false)
        .create(file)
        .expect("mcap writer");
    let mut channel = |topic: Topic| {
        let schema = writer
            .add_schema(&topic.schema_name(), "protobuf", FILE_DESCRIPTOR_SET)
            .expect("schema");
        writer
            .add_channel(schema, &topic.name(), "protobuf", &BTreeMap::new())
            .expect("channel")
    };
    let ids: Vec<u16> = [
        Topic::Midspan,
        Topic::Modal,
        Topic::VehicleState(0),
        Topic::VehicleContacts(0),
        Topic::VehicleState(1),
        Topic::VehicleContacts(1),
        Topic::RunSummary,
    ]
    .into_iter()
    .map(&mut channel)
    .collect();
    writer
        .write_metadata(&mcap::records::Metadata {
            name: "run".to_owned(),
            metadata: metadata(),
        })
        .expect("metadata");
    writer
        .attach(&mcap::Attachment {
            log_time: 0,
            create_time: 0,
            name: "config.toml".to_owned(),
            media_type: "application/toml".to_owned(),
            data: CONFIG_TOML.as_bytes().into(),
        })
        .expect("attach");
    let mut put = |id: u16, sequence: u32, t_ns: u64, data: Vec<u8>| {
        let header = mcap::records::MessageHeader {
            channel_id: id,
            sequence,
            log_time: t_ns,
            publish_time: t_ns,
        };
        writer
            .write_to_known_channel(&header, &data)
            .expect("message");
    };
    for k in 0..STEPS {
        let (t_ns, seq) = (k * DT_NS, k as u32);
        put(ids[0], seq, t_ns, midspan(k).encode_to_vec());
        put(ids[1], seq, t_ns, modal(k).encode_to_vec());
        for i in 0..VEHICLES {
            put(
                ids[2 + 2 * i],
                seq,
                t_ns,
                vehicle_state(i, k).encode_to_vec(),
            );
            put(ids[3 + 2 * i], seq, t_ns, contacts(i, k).encode_to_vec());
        }
    }
    put(ids[6], 0, STEPS * DT_NS, run_summary().encode_to_vec());
    writer.finish().expect("finish");
}

/// Checks one message against the generator it was written from.
fn check_message(topic: Topic, k: u64, data: &[u8]) {
    match topic {
        Topic::Midspan => assert_eq!(MidspanDeflection::decode(data).unwrap(), midspan(k)),
        Topic::Modal => assert_eq!(ModalState::decode(data).unwrap(), modal(k)),
        Topic::VehicleState(i) => {
            assert_eq!(VehicleState::decode(data).unwrap(), vehicle_state(i, k))
        }
        Topic::VehicleContacts(i) => {
            assert_eq!(WheelContacts::decode(data).unwrap(), contacts(i, k))
        }
        Topic::RunSummary => assert_eq!(RunSummary::decode(data).unwrap(), run_summary()),
        // Not written by this synthetic recording (uncoupled methods only).
        Topic::SolverIterations => panic!("unexpected /solver/iterations message"),
        // The synthetic recording has no 3-D scene (tests/scene.rs covers it).
        Topic::Scene | Topic::Tf | Topic::Probes | Topic::TrafficVehicles => {
            panic!("unexpected {topic} in the synthetic recording")
        }
    }
}

#[test]
fn messages_schemas_and_counts_round_trip_through_the_mcap_reader() {
    let dir = scratch("round_trip");
    let path = dir.join("synthetic.mcap");
    write_synthetic(&path).expect("write");
    assert!(
        !partial_path(&path).exists(),
        "finish must rename the partial file"
    );
    let bytes = std::fs::read(&path).expect("read");

    let mut counts: BTreeMap<String, u64> = BTreeMap::new();
    for message in MessageStream::new(&bytes).expect("stream") {
        let message = message.expect("message");
        let channel = &message.channel;
        let topic = Topic::parse(&channel.topic).expect("a vbi topic");
        assert_eq!(channel.message_encoding, "protobuf");
        let schema = channel.schema.as_ref().expect("every channel has a schema");
        assert_eq!(schema.encoding, "protobuf");
        assert_eq!(schema.name, topic.schema_name());
        // The schema data is a FileDescriptorSet holding the channel's message type.
        let fds = prost_types::FileDescriptorSet::decode(&schema.data[..]).expect("descriptor set");
        let (package, name) = schema.name.split_once('.').expect("package.Message");
        assert!(fds
            .file
            .iter()
            .any(|f| f.package() == package && f.message_type.iter().any(|m| m.name() == name)));
        // ... with the schema comments (units) kept as source info.
        assert!(fds.file.iter().all(|f| f.source_code_info.is_some()));

        let count = counts.entry(channel.topic.clone()).or_insert(0);
        // The sequence is the per-channel counter; publish time = log time = k·Δt.
        assert_eq!(u64::from(message.sequence), *count, "{}", channel.topic);
        assert_eq!(message.publish_time, message.log_time);
        let k = if topic == Topic::RunSummary {
            STEPS
        } else {
            *count
        };
        assert_eq!(message.log_time, k * DT_NS, "{}", channel.topic);
        check_message(topic, k, &message.data);
        *count += 1;
    }
    assert_eq!(counts.len(), CHANNELS);
    for (topic, count) in &counts {
        let expected = if topic == "/run/summary" { 1 } else { STEPS };
        assert_eq!(*count, expected, "{topic}");
    }

    // Summary section: statistics agree, one schema record per message type
    // (the two vehicles share theirs), zstd chunks.
    let summary = Summary::read(&bytes)
        .expect("summary")
        .expect("has a summary");
    let stats = summary.stats.as_ref().expect("statistics");
    assert_eq!(stats.message_count, 6 * STEPS + 1);
    assert_eq!(stats.channel_count as usize, CHANNELS);
    assert_eq!(stats.schema_count, 5);
    assert_eq!((stats.metadata_count, stats.attachment_count), (1, 1));
    assert_eq!(
        (stats.message_start_time, stats.message_end_time),
        (0, STEPS * DT_NS)
    );
    assert!(!summary.chunk_indexes.is_empty());
    assert!(summary
        .chunk_indexes
        .iter()
        .all(|c| c.compression == "zstd"));
}

#[test]
fn the_embedded_descriptor_set_holds_every_schema_file() {
    let fds = prost_types::FileDescriptorSet::decode(FILE_DESCRIPTOR_SET).expect("decodes");
    let files: Vec<&str> = fds.file.iter().map(|f| f.name()).collect();
    assert_eq!(
        files,
        [
            "vbi/bridge.proto",
            "vbi/run.proto",
            "vbi/solver.proto",
            "vbi/traffic.proto",
            "vbi/vehicle.proto"
        ]
    );
    assert!(fds
        .file
        .iter()
        .all(|f| f.package() == "vbi" && f.syntax() == "proto3"));
    let index = DescriptorIndex::vbi().expect("index");
    for topic in [
        Topic::Midspan,
        Topic::Modal,
        Topic::VehicleState(0),
        Topic::VehicleContacts(0),
        Topic::RunSummary,
        Topic::SolverIterations,
    ] {
        assert!(index.contains(&topic.schema_name()), "{topic}");
    }
}

#[test]
fn the_same_input_gives_byte_identical_files() {
    let dir = scratch("deterministic");
    let (a, b) = (dir.join("a.mcap"), dir.join("b.mcap"));
    write_synthetic(&a).expect("write a");
    write_synthetic(&b).expect("write b");
    let (a, b) = (std::fs::read(a).unwrap(), std::fs::read(b).unwrap());
    assert!(a.len() > 1000, "a real recording ({} bytes)", a.len());
    assert!(
        a == b,
        "recordings differ ({} vs {} bytes)",
        a.len(),
        b.len()
    );
}

#[test]
fn an_unwritable_path_errors_without_leaving_a_file() {
    let dir = scratch("unwritable");
    let path = dir.join("no_such_dir").join("run.mcap");
    match McapSink::create(&path) {
        Err(RecordError::Create { path: p, source }) => {
            assert_eq!(p, path);
            assert_eq!(source.kind(), std::io::ErrorKind::NotFound);
            let message = RecordError::Create { path: p, source }.to_string();
            assert!(message.contains("cannot create recording") && message.contains("run.mcap"));
        }
        other => panic!("expected RecordError::Create, got {other:?}"),
    }
    assert!(!path.exists() && !partial_path(&path).exists());

    // A directory is not a recording either.
    assert!(matches!(
        McapSink::create(&dir),
        Err(RecordError::Create { .. })
    ));
    assert!(!partial_path(&dir).exists());
}

#[test]
fn a_sink_dropped_without_finish_deletes_its_partial_file() {
    let dir = scratch("dropped");
    let path = dir.join("dropped.mcap");
    {
        let mut sink = McapSink::create(&path).expect("create");
        let ch = sink.add_topic(Topic::Midspan).expect("channel");
        sink.write(ch, 0, &midspan(1)).expect("write");
        assert!(partial_path(&path).exists(), "writes go to <path>.partial");
        assert!(!path.exists());
    }
    assert!(!path.exists() && !partial_path(&path).exists());

    // The same when a panic unwinds through the run.
    let panicking = path.clone();
    let result = std::panic::catch_unwind(move || {
        let mut sink = McapSink::create(&panicking).expect("create");
        let ch = sink.add_topic(Topic::Modal).expect("channel");
        sink.write(ch, 0, &modal(0)).expect("write");
        panic!("solver blew up");
    });
    assert!(result.is_err());
    assert!(!path.exists() && !partial_path(&path).exists());
}

#[test]
fn misuse_is_a_structured_error() {
    let dir = scratch("misuse");
    let mut sink = McapSink::create(&dir.join("misuse.mcap")).expect("create");
    let ch = sink.add_topic(Topic::Midspan).expect("channel");
    assert!(matches!(
        sink.add_topic(Topic::Midspan),
        Err(RecordError::DuplicateTopic { .. })
    ));
    assert!(matches!(
        sink.add_channel("/bridge/other", "vbi.NoSuchMessage"),
        Err(RecordError::UnknownSchema { .. })
    ));
    match sink.write(ch, 0, &modal(0)) {
        Err(RecordError::SchemaMismatch { expected, got, .. }) => {
            assert_eq!(expected, MidspanDeflection::full_name());
            assert_eq!(got, ModalState::full_name());
        }
        other => panic!("expected SchemaMismatch, got {other:?}"),
    }
    // Nested message types are registrable schemas too.
    sink.add_channel("/debug/wheel", "vbi.WheelContact")
        .expect("nested type");
}

#[test]
fn inspect_reads_the_summary_and_agrees_with_a_linear_scan() {
    let dir = scratch("inspect");
    let path = dir.join("synthetic.mcap");
    write_synthetic(&path).expect("write");
    let info = inspect(&path).expect("inspect");
    assert_eq!(info.index, IndexSource::Summary);
    assert!(info.library.starts_with("vbi/"), "{}", info.library);
    assert_eq!(info.message_count, 6 * STEPS + 1);
    let span = info.time_span.expect("time span");
    // Exact: k·Δt in ns converts to s without rounding for these magnitudes
    // (300 000 000 ns / 1e9 is the double nearest 0.3).
    assert_eq!((span.start_s, span.end_s, span.duration_s), (0.0, 0.3, 0.3));
    let topics: Vec<(&str, &str, u64)> = info
        .topics
        .iter()
        .map(|t| (t.topic.as_str(), t.schema_name.as_str(), t.message_count))
        .collect();
    assert_eq!(
        topics,
        [
            ("/bridge/midspan", "vbi.MidspanDeflection", STEPS),
            ("/bridge/modal", "vbi.ModalState", STEPS),
            ("/run/summary", "vbi.RunSummary", 1),
            ("/vehicles/0/contacts", "vbi.WheelContacts", STEPS),
            ("/vehicles/0/state", "vbi.VehicleState", STEPS),
            ("/vehicles/1/contacts", "vbi.WheelContacts", STEPS),
            ("/vehicles/1/state", "vbi.VehicleState", STEPS),
        ]
    );
    assert!(info
        .topics
        .iter()
        .all(|t| t.message_encoding == "protobuf" && t.schema_encoding == "protobuf"));
    assert_eq!(info.metadata.get("run"), Some(&metadata()));
    assert_eq!(info.attachments.len(), 1);
    assert_eq!(info.attachments[0].name, "config.toml");
    assert_eq!(info.attachments[0].size_bytes, CONFIG_TOML.len() as u64);
    assert_eq!(info.run_summary.as_ref(), Some(&run_summary()));

    let table = info.to_table();
    for needle in [
        "/vehicles/1/contacts",
        "vbi.WheelContacts",
        "COMPLETED",
        "1.13700",
        "config.toml",
    ] {
        assert!(table.contains(needle), "table lacks {needle:?}:\n{table}");
    }
    let json = serde_json::to_value(&info).expect("serialize");
    assert_eq!(json["run_summary"]["status"], "COMPLETED");
    assert_eq!(json["index"], "summary");

    // The same content without a summary section: the linear scan finds the same.
    let bare = dir.join("no_summary.mcap");
    write_without_summary(&bare);
    assert!(Summary::read(&std::fs::read(&bare).unwrap())
        .unwrap()
        .is_none());
    let scanned = inspect(&bare).expect("inspect without summary");
    assert_eq!(scanned.index, IndexSource::LinearScan);
    assert_eq!(scanned.topics, info.topics);
    assert_eq!(scanned.message_count, info.message_count);
    assert_eq!(scanned.time_span, info.time_span);
    assert_eq!(scanned.metadata, info.metadata);
    assert_eq!(scanned.attachments, info.attachments);
    assert_eq!(scanned.run_summary, info.run_summary);
}

#[test]
fn a_file_without_summary_streams_every_message_and_its_attachment() {
    let dir = scratch("stream_no_summary");
    let bare = dir.join("no_summary.mcap");
    write_without_summary(&bare);
    let rec = vbi::mcap_read::Recording::open(&bare).expect("open");
    assert_eq!(rec.index(), IndexSource::LinearScan);
    let topic_of: BTreeMap<u16, String> = rec
        .channels()
        .values()
        .map(|c| (c.id, c.topic.clone()))
        .collect();
    // Every message once, in log-time order (the writer's first chunk holds
    // only schemas and channels).
    let mut counts: BTreeMap<String, u64> = BTreeMap::new();
    let mut last = 0;
    let mut stream = rec.messages(None).expect("stream");
    while let Some(m) = stream.next_message().expect("message") {
        assert!(m.log_time >= last, "{} after {last}", m.log_time);
        last = m.log_time;
        *counts.entry(topic_of[&m.channel].clone()).or_default() += 1;
    }
    let per_step: u64 = counts.values().sum::<u64>() - 1;
    assert_eq!(per_step, 6 * STEPS);
    assert_eq!(counts[&Topic::RunSummary.name()], 1);
    assert!(counts
        .iter()
        .all(|(t, &n)| n == STEPS || *t == Topic::RunSummary.name()));
    // One channel alone: exactly what was written on it.
    let midspan = rec
        .channels()
        .values()
        .find(|c| c.topic == Topic::Midspan.name())
        .expect("midspan channel")
        .id;
    let mut stream = rec
        .messages(Some(std::collections::BTreeSet::from([midspan])))
        .expect("stream");
    let mut k = 0;
    while let Some(m) = stream.next_message().expect("message") {
        assert_eq!(m.log_time, k * DT_NS);
        check_message(Topic::Midspan, k, m.data);
        k += 1;
    }
    assert_eq!(k, STEPS);
    // The attachment, found by the scan, with its bytes.
    let attached = rec.attachment_data().expect("attachments");
    assert_eq!(attached.len(), 1);
    assert_eq!(attached[0].name, "config.toml");
    assert_eq!(attached[0].data, CONFIG_TOML.as_bytes());
}

/// The reason of a [`RecordError::Read`], or a panic naming what came instead.
fn read_reason(result: Result<vbi::record::RecordingInfo, RecordError>) -> String {
    match result {
        Err(RecordError::Read { reason, .. }) => reason,
        other => panic!("expected RecordError::Read, got {other:?}"),
    }
}

#[test]
fn inspect_rejects_missing_non_mcap_and_truncated_files_clearly() {
    let dir = scratch("bad_files");
    let missing = read_reason(inspect(&dir.join("missing.mcap")));
    assert!(missing.contains("cannot open"), "{missing}");

    let text = dir.join("notes.mcap");
    std::fs::write(&text, "not a recording\n").unwrap();
    let reason = read_reason(inspect(&text));
    assert!(reason.contains("not an MCAP file"), "{reason}");
    std::fs::write(&text, "").unwrap();
    assert!(read_reason(inspect(&text)).contains("not an MCAP file"));

    let good = dir.join("good.mcap");
    write_synthetic(&good).expect("write");
    let bytes = std::fs::read(&good).unwrap();
    let cut = dir.join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let reason = read_reason(inspect(&cut));
    assert!(reason.contains("truncated"), "{reason}");
    let message = RecordError::Read {
        path: cut.clone(),
        reason,
    }
    .to_string();
    assert!(message.contains("cut.mcap"), "{message}");

    // Every cut length fails cleanly (no panic), right down to the magic.
    for len in (0..bytes.len()).step_by(97) {
        std::fs::write(&cut, &bytes[..len]).unwrap();
        assert!(
            inspect(&cut).is_err(),
            "cut at {len} of {} bytes",
            bytes.len()
        );
    }
    // Damage inside the file (both magics intact) never panics either.
    for at in (16..bytes.len() - 16).step_by(211) {
        let mut damaged = bytes.clone();
        damaged[at] ^= 0xA5;
        std::fs::write(&cut, &damaged).unwrap();
        let _ = inspect(&cut);
    }
}

/// Runs tests/python/decode_all.py on the synthetic recording at `path` and
/// checks it decoded every channel with its message count.
fn python_decodes_every_channel(script: &Path, path: &Path) {
    let output = match crate::common::python().arg(script).arg(path).output() {
        Ok(output) => output,
        Err(e) => panic!(
            "cannot run python3 ({e}); install Python 3, then \
             `python3 -m venv .venv && .venv/bin/pip install -r tests/python/requirements.txt`"
        ),
    };
    let stdout = String::from_utf8_lossy(&output.stdout);
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_ne!(
        output.status.code(),
        Some(3),
        "the Python MCAP packages are missing: run `python3 -m venv .venv && .venv/bin/pip install -r tests/python/requirements.txt`\n{stderr}"
    );
    assert!(
        output.status.success(),
        "decode_all.py failed ({}):\n{stdout}\n{stderr}",
        output.status
    );
    let lines: Vec<&str> = stdout.lines().collect();
    assert_eq!(lines.len(), CHANNELS, "{stdout}");
    for topic in [
        Topic::Midspan,
        Topic::Modal,
        Topic::VehicleState(0),
        Topic::VehicleContacts(0),
        Topic::VehicleState(1),
        Topic::VehicleContacts(1),
        Topic::RunSummary,
    ] {
        let count = if topic == Topic::RunSummary { 1 } else { STEPS };
        let line = format!("{} {} {count}", topic.name(), topic.schema_name());
        assert!(
            lines.contains(&line.as_str()),
            "missing {line:?} in:\n{stdout}"
        );
    }
}

#[test]
fn the_official_python_packages_decode_every_channel() {
    let dir = scratch("python");
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/python/decode_all.py");
    // Every chunk codec `solver.compression` offers.
    for compression in ChunkCompression::ALL {
        let path = dir.join(format!("synthetic-{}.mcap", compression.name()));
        write_synthetic_compressed(&path, compression).expect("write");
        python_decodes_every_channel(&script, &path);
    }
    // A registered channel without messages is a failure, not a silent pass.
    let sparse = dir.join("sparse.mcap");
    let mut sink = McapSink::create(&sparse).expect("create");
    sink.add_topic(Topic::Midspan).expect("channel");
    let modal_ch = sink.add_topic(Topic::Modal).expect("channel");
    sink.write(modal_ch, 0, &modal(0)).expect("write");
    sink.finish().expect("finish");
    let output = crate::common::python()
        .arg(&script)
        .arg(&sparse)
        .output()
        .expect("python3 ran above");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert_eq!(output.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("EMPTY /bridge/midspan"), "{stderr}");
}
