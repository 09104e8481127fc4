//! Reading the series a spectrum needs from a recording: the requested
//! fields (recorded or derived from the deck displacement under a wheel),
//! the vehicle's contacts (when it is on the bridge, where wheel 0 is), its
//! speed, and the `/run/summary` frequencies.

use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::path::Path;

use anyhow::{anyhow, bail, Context};
use vbi::mcap_read::Recording;
use vbi::record::topics::MESSAGE_ENCODING;
use vbi::record::Topic;
use vbi::replay::flatten::message_descriptor;
use vbi::replay::{FieldTable, Flattener};

/// Field paths of the vbi schemas read here (`schemas/vbi/*.proto`).
const ON_BRIDGE: &str = "on_bridge";
const WHEEL0_X: &str = "wheels[0].x";
const SPEED: &str = "speed";
const BRIDGE_HZ: &str = "frequencies_hz[";
const VEHICLE_HZ: &str = "vehicle_frequencies_hz[";
const DECK_DISPLACEMENT: &str = "deck_displacement";
const ROUGHNESS: &str = "roughness";

/// A channel computed from recorded ones.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Derived {
    /// d/dt of `wheels[i].deck_displacement` (deck only) \[m/s\].
    DeckVelocity,
    /// d²/dt² of `wheels[i].deck_displacement`: the contact-point response \[m/s²\].
    DeckAcceleration,
    /// d/dt of deck displacement + roughness (the road under the tyre) \[m/s\].
    RoadVelocity,
    /// d²/dt² of deck displacement + roughness \[m/s²\].
    RoadAcceleration,
}

impl Derived {
    const ALL: [(&'static str, Derived); 4] = [
        ("deck_velocity", Derived::DeckVelocity),
        ("deck_acceleration", Derived::DeckAcceleration),
        ("road_velocity", Derived::RoadVelocity),
        ("road_acceleration", Derived::RoadAcceleration),
    ];

    /// Derivative order (1 or 2).
    pub fn order(self) -> usize {
        match self {
            Derived::DeckVelocity | Derived::RoadVelocity => 1,
            Derived::DeckAcceleration | Derived::RoadAcceleration => 2,
        }
    }

    fn with_roughness(self) -> bool {
        matches!(self, Derived::RoadVelocity | Derived::RoadAcceleration)
    }
}

/// One `--field` resolved against the recording.
#[derive(Debug, Clone)]
pub struct FieldSpec {
    /// Topic of the field.
    pub topic: String,
    /// Field path as given, e.g. `z_ddot[0]`, `wheels[0].deck_acceleration`.
    pub path: String,
    /// `Some` for a derived channel: its kind and the recorded paths summed
    /// before differencing.
    pub derived: Option<(Derived, Vec<String>)>,
}

impl FieldSpec {
    /// Recorded paths this field is computed from.
    pub fn sources(&self) -> Vec<String> {
        match &self.derived {
            Some((_, sources)) => sources.clone(),
            None => vec![self.path.clone()],
        }
    }

    /// `topic.path`, Foxglove style.
    pub fn label(&self) -> String {
        format!("{}.{}", self.topic, self.path)
    }
}

/// The recorded values of the wanted paths of one topic.
#[derive(Debug, Default)]
pub struct TopicSeries {
    /// Log times \[ns\].
    pub times: Vec<u64>,
    /// Path → one value per message (NaN where a message lacks it).
    pub columns: BTreeMap<String, Vec<f64>>,
    /// Every numeric path of the first message (for error messages).
    pub available: Vec<String>,
    /// Text fields of the first message (e.g. `dof_names[0]`).
    pub texts: Vec<(String, String)>,
}

/// Splits `--field` values into topic and path: a value starting with `/`
/// names its topic (`/vehicles/0/contacts.wheels[0].force`, the longest
/// topic of the recording followed by `.`), any other uses `--topic`.
pub fn resolve_fields(
    recording: &Recording,
    default_topic: Option<&str>,
    fields: &[String],
) -> anyhow::Result<Vec<FieldSpec>> {
    let file = recording.path().display();
    let topics: BTreeSet<&str> = recording
        .channels()
        .values()
        .map(|c| c.topic.as_str())
        .collect();
    let list = || topics.iter().copied().collect::<Vec<_>>().join(", ");
    if let Some(t) = default_topic {
        if !topics.contains(t) {
            bail!(
                "{file}: no topic {t:?} (--topic); the recording has: {}",
                list()
            );
        }
    }
    let mut specs = Vec::new();
    for field in fields {
        let (topic, path) = if field.starts_with('/') {
            topics
                .iter()
                .filter(|t| {
                    field.len() > t.len() + 1
                        && field.starts_with(*t)
                        && field.as_bytes()[t.len()] == b'.'
                })
                .max_by_key(|t| t.len())
                .map(|t| (t.to_string(), field[t.len() + 1..].to_string()))
                .ok_or_else(|| {
                    anyhow!(
                        "{file}: --field {field:?} names no topic of the recording (write TOPIC.FIELD, e.g. /vehicles/0/state.z_ddot[0]); topics: {}",
                        list()
                    )
                })?
        } else {
            let topic = default_topic.ok_or_else(|| {
                anyhow!("--field {field:?} needs --topic (or write it as TOPIC.FIELD, e.g. /vehicles/0/state.z_ddot[0])")
            })?;
            (topic.to_string(), field.clone())
        };
        let derived = Derived::ALL.iter().find_map(|(name, kind)| {
            let wheel = path.strip_suffix(name)?.strip_suffix('.')?;
            Some((*kind, wheel.to_string()))
        });
        let derived = derived.map(|(kind, wheel)| {
            let mut sources = vec![format!("{wheel}.{DECK_DISPLACEMENT}")];
            if kind.with_roughness() {
                sources.push(format!("{wheel}.{ROUGHNESS}"));
            }
            (kind, sources)
        });
        specs.push(FieldSpec {
            topic,
            path,
            derived,
        });
    }
    Ok(specs)
}

/// One channel being read: its topic, flattener, columns, and the name of
/// each column if wanted.
type ChannelReader = (String, Flattener, FieldTable, Vec<Option<String>>);

/// Reads the columns that `want(topic, path)` selects from every topic in
/// `topics`, in one pass over the file.
pub fn read_topics(
    recording: &Recording,
    topics: &BTreeSet<String>,
    want: &dyn Fn(&str, &str) -> bool,
) -> anyhow::Result<BTreeMap<String, TopicSeries>> {
    let path = recording.path();
    let mut by_channel: HashMap<u16, ChannelReader> = HashMap::new();
    for channel in recording.channels().values() {
        if !topics.contains(&channel.topic) {
            continue;
        }
        if channel.message_encoding != MESSAGE_ENCODING {
            bail!(
                "{}: topic {} is {:?}, not protobuf: it cannot be read",
                path.display(),
                channel.topic,
                channel.message_encoding
            );
        }
        let schema = recording.schema(channel.schema_id).ok_or_else(|| {
            anyhow!(
                "{}: topic {} has no schema record",
                path.display(),
                channel.topic
            )
        })?;
        let descriptor = message_descriptor(schema).map_err(|reason| {
            anyhow!(
                "{}: the schema of topic {} is unusable: {reason}",
                path.display(),
                channel.topic
            )
        })?;
        by_channel.insert(
            channel.id,
            (
                channel.topic.clone(),
                Flattener::new(descriptor, 0, true),
                FieldTable::new(Vec::new()),
                Vec::new(),
            ),
        );
    }
    let mut out: BTreeMap<String, TopicSeries> = BTreeMap::new();
    let mut stream = recording.messages(Some(by_channel.keys().copied().collect()))?;
    while let Some(message) = stream.next_message()? {
        let Some((topic, flattener, table, names)) = by_channel.get_mut(&message.channel) else {
            continue;
        };
        let row = flattener.flatten(message.data, table).map_err(|reason| {
            anyhow!(
                "{}: a message on {topic} at {} ns does not decode: {reason}",
                path.display(),
                message.log_time
            )
        })?;
        // Name the new columns once.
        while names.len() < table.len() {
            let name = table.name(names.len()).unwrap_or_default().to_string();
            names.push(want(topic, &name).then_some(name));
        }
        let series = out.entry(topic.clone()).or_default();
        if series.times.is_empty() {
            series.available = (0..table.len())
                .filter_map(|i| table.name(i).map(str::to_string))
                .collect();
            series.texts = flattener.texts().map(<[_]>::to_vec).unwrap_or_default();
        }
        let n = series.times.len();
        series.times.push(message.log_time);
        for (column, name) in names.iter().enumerate() {
            let Some(name) = name else { continue };
            let values = series
                .columns
                .entry(name.clone())
                .or_insert_with(|| vec![f64::NAN; n]);
            values.resize(n, f64::NAN);
            values.push(row.get(column).copied().flatten().unwrap_or(f64::NAN));
        }
    }
    for series in out.values_mut() {
        let n = series.times.len();
        for values in series.columns.values_mut() {
            values.resize(n, f64::NAN);
        }
    }
    Ok(out)
}

/// A field's samples on a uniform time grid.
#[derive(Debug, Clone)]
pub struct Samples {
    /// Time of the first sample \[s\].
    pub t0: f64,
    /// Sample interval h \[s\].
    pub h: f64,
    /// Values.
    pub values: Vec<f64>,
    /// Trailing samples dropped because they were off the grid (a run's
    /// last step is always recorded, whatever `record_every`).
    pub dropped: usize,
}

/// The uniform grid of `times` \[ns\]: how many leading samples lie on it
/// (an interval that differs from the median interval by more than 2 ns —
/// the rounding of log times — or 10⁻⁴ of it ends it) and the mean interval h \[s\].
pub fn uniform_prefix(times: &[u64]) -> (usize, f64) {
    if times.len() < 2 {
        return (times.len(), f64::NAN);
    }
    let mut steps: Vec<u64> = times.windows(2).map(|w| w[1] - w[0]).collect();
    steps.sort_unstable();
    let median = steps[steps.len() / 2] as f64;
    let tolerance = (1e-4 * median).max(2.0);
    let n = 1 + times
        .windows(2)
        .take_while(|w| ((w[1] - w[0]) as f64 - median).abs() <= tolerance)
        .count();
    let h = (times[n - 1] - times[0]) as f64 / (n - 1).max(1) as f64 * 1e-9;
    (n, h)
}

/// The samples of `spec` on the recording's grid, derived channels differenced.
pub fn field_samples(
    file: &Path,
    spec: &FieldSpec,
    series: &TopicSeries,
) -> anyhow::Result<Samples> {
    if series.times.len() < 4 {
        bail!(
            "{}: {} has {} message(s); a spectrum needs at least 4 samples",
            file.display(),
            spec.topic,
            series.times.len()
        );
    }
    let (n, h) = uniform_prefix(&series.times);
    let dropped = series.times.len() - n;
    if n < series.times.len() && n < series.times.len() - 1 {
        bail!(
            "{}: {} is not uniformly sampled (sample {n} at {} ns is off the grid of the first {n}); a spectrum needs a uniform record",
            file.display(),
            spec.topic,
            series.times[n]
        );
    }
    let mut sum = vec![0.0; n];
    for source in spec.sources() {
        let values = series.columns.get(&source).ok_or_else(|| {
            let shown: Vec<&str> = series
                .available
                .iter()
                .map(String::as_str)
                .take(40)
                .collect();
            anyhow!(
                "{}: topic {} has no numeric field {source:?}{}; its fields: {}{}",
                file.display(),
                spec.topic,
                if spec.derived.is_some() {
                    format!(" (needed for the derived field {:?})", spec.path)
                } else {
                    String::new()
                },
                shown.join(", "),
                if series.available.len() > shown.len() {
                    ", …"
                } else {
                    ""
                }
            )
        })?;
        for (s, v) in sum.iter_mut().zip(values) {
            *s += v;
        }
    }
    if let Some(i) = sum.iter().position(|v| !v.is_finite()) {
        bail!(
            "{}: {} is missing or not finite at {} ns",
            file.display(),
            spec.label(),
            series.times[i]
        );
    }
    let values = match &spec.derived {
        None => sum,
        Some((kind, _)) => {
            let mut out = Vec::with_capacity(n);
            match kind.order() {
                1 => vbi::spectrum::derivative::first_difference_into(&sum, h, &mut out),
                _ => vbi::spectrum::derivative::second_difference_into(&sum, h, &mut out),
            }
            out
        }
    };
    Ok(Samples {
        t0: series.times.first().map_or(0.0, |&t| t as f64 * 1e-9),
        h,
        values,
        dropped,
    })
}

/// The vehicle a set of fields belongs to: the index of their
/// `/vehicles/<i>/…` topics (all must agree), else 0.
pub fn vehicle_of(file: &Path, specs: &[FieldSpec]) -> anyhow::Result<usize> {
    let mut found: Option<usize> = None;
    for spec in specs {
        if let Some(Topic::VehicleState(i) | Topic::VehicleContacts(i)) = Topic::parse(&spec.topic)
        {
            if found.is_some_and(|f| f != i) {
                bail!(
                    "{}: the fields belong to vehicles {} and {i}; --while on-bridge needs one vehicle (run once per vehicle)",
                    file.display(),
                    found.unwrap_or_default()
                );
            }
            found = Some(i);
        }
    }
    Ok(found.unwrap_or(0))
}

/// What the contacts and state of a vehicle say about its crossing.
#[derive(Debug, Clone, Copy)]
pub struct Crossing {
    /// First and last log time with a wheel on the bridge (the longest such run) \[s\].
    pub on: (f64, f64),
    /// Mean |speed| over that run \[m/s\].
    pub speed: f64,
    /// Length travelled on the deck by wheel 0, x at the run's last sample
    /// minus x at its first, plus one sample interval's travel \[m\].
    pub length: f64,
}

/// The crossing of vehicle `i` (`None` if no wheel is ever on the bridge).
pub fn crossing(contacts: &TopicSeries, state: Option<&TopicSeries>) -> Option<Crossing> {
    let n = contacts.times.len();
    let on: Vec<bool> = (0..n)
        .map(|k| {
            contacts
                .columns
                .iter()
                .filter(|(p, _)| p.ends_with(ON_BRIDGE))
                .any(|(_, v)| v[k] > 0.5)
        })
        .collect();
    // Longest run of samples with a wheel on the bridge.
    let (mut best, mut start) = ((0, 0), None);
    for k in 0..=n {
        let here = on.get(k).copied().unwrap_or(false);
        match (here, start) {
            (true, None) => start = Some(k),
            (false, Some(s)) => {
                if k - s > best.1 - best.0 {
                    best = (s, k);
                }
                start = None;
            }
            _ => {}
        }
    }
    if best.1 == best.0 {
        return None;
    }
    let (a, b) = (best.0, best.1 - 1);
    let t = |k: usize| contacts.times[k] as f64 * 1e-9;
    let speed = state
        .and_then(|s| {
            let v = s.columns.get(SPEED)?;
            let picked: Vec<f64> = s
                .times
                .iter()
                .zip(v)
                .filter(|(&tk, _)| tk >= contacts.times[a] && tk <= contacts.times[b])
                .map(|(_, v)| v.abs())
                .collect();
            (!picked.is_empty()).then(|| picked.iter().sum::<f64>() / picked.len() as f64)
        })
        .unwrap_or(f64::NAN);
    let h = if b > a {
        (t(b) - t(a)) / (b - a) as f64
    } else {
        0.0
    };
    let length = contacts
        .columns
        .get(WHEEL0_X)
        .map_or(f64::NAN, |x| (x[b] - x[a]).abs() + speed * h);
    Some(Crossing {
        on: (t(a), t(b)),
        speed,
        length,
    })
}

/// Whether a contacts column is needed for [`crossing`].
pub fn crossing_column(path: &str) -> bool {
    path.ends_with(ON_BRIDGE) || path == WHEEL0_X
}

/// Whether a state column is needed for [`crossing`].
pub fn speed_column(path: &str) -> bool {
    path == SPEED
}

/// Bridge and vehicle frequencies of `/run/summary` \[Hz\].
pub fn summary_frequencies(summary: Option<&TopicSeries>) -> (Vec<f64>, Vec<f64>) {
    let pick = |prefix: &str| -> Vec<f64> {
        summary
            .map(|s| {
                s.columns
                    .iter()
                    .filter(|(p, _)| p.starts_with(prefix))
                    .filter_map(|(p, v)| {
                        let i: usize = p[prefix.len()..].trim_end_matches(']').parse().ok()?;
                        Some((i, *v.last()?))
                    })
                    .collect::<BTreeMap<usize, f64>>()
                    .into_values()
                    .filter(|f| f.is_finite() && *f > 0.0)
                    .collect()
            })
            .unwrap_or_default()
    };
    (pick(BRIDGE_HZ), pick(VEHICLE_HZ))
}

/// Whether a summary column is needed for [`summary_frequencies`].
pub fn summary_column(path: &str) -> bool {
    path.starts_with(BRIDGE_HZ) || path.starts_with(VEHICLE_HZ)
}

/// A readable unit of a vbi field path, from its last component, or "" if unknown.
pub fn unit_of(path: &str, texts: &[(String, String)]) -> &'static str {
    let leaf = path.rsplit('.').next().unwrap_or(path);
    let (name, index) = match leaf.split_once('[') {
        Some((n, i)) => (n, i.trim_end_matches(']').parse::<usize>().ok()),
        None => (leaf, None),
    };
    // Vehicle dofs: a rotation's name says so (pitch, roll).
    let rotation = index.is_some_and(|i| {
        texts.iter().any(|(p, v)| {
            p == &format!("dof_names[{i}]") && (v.contains("pitch") || v.contains("roll"))
        })
    });
    match name {
        "z" => {
            if rotation {
                "rad"
            } else {
                "m"
            }
        }
        "z_dot" => {
            if rotation {
                "rad/s"
            } else {
                "m/s"
            }
        }
        "z_ddot" => {
            if rotation {
                "rad/s²"
            } else {
                "m/s²"
            }
        }
        "acceleration" | "deck_acceleration" | "road_acceleration" => "m/s²",
        "velocity" | "deck_velocity" | "road_velocity" | "speed" => "m/s",
        "displacement"
        | "static_displacement"
        | "deck_displacement"
        | "roughness"
        | "x"
        | "y"
        | "position" => "m",
        "force" | "static_force" => "N",
        _ => "",
    }
}

/// The dof name of a `z…[i]` path, if the state names it.
pub fn dof_name<'a>(path: &str, texts: &'a [(String, String)]) -> Option<&'a str> {
    let index = path.split_once('[')?.1.split_once(']')?.0;
    let key = format!("dof_names[{index}]");
    texts
        .iter()
        .find(|(p, _)| *p == key)
        .map(|(_, v)| v.as_str())
}

/// Context for the recording's path.
pub fn open(path: &Path) -> anyhow::Result<Recording> {
    Recording::open(path).with_context(|| "cannot open the recording for `vbi spectrum`")
}
