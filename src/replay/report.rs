//! [`DiffReport`]: the outcome of comparing two recordings, as data (it
//! serialises to JSON for machines) and as an aligned text table for people
//! ([`DiffReport::to_table`], worst field first, coloured on request).
//!
//! Not for: drawing ([`super::plot`]).

use std::cmp::Ordering;
use std::fmt::Write as _;
use std::path::PathBuf;

use serde::Serialize;

use super::align::{AlignStats, Alignment};
use super::metadata::MetadataDiff;
use super::metrics::{FieldFigures, Peak};
use super::tolerance::Tolerance;

/// A channel not compared because it is not protobuf-encoded.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct SkippedChannel {
    /// `a` or `b`.
    pub recording: String,
    /// Topic.
    pub topic: String,
    /// The channel's message encoding, e.g. `json`.
    pub message_encoding: String,
    /// Its schema's encoding (empty if schemaless).
    pub schema_encoding: String,
}

/// A text field of a one-message topic that differs.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct TextDiff {
    /// Field path.
    pub field: String,
    /// Value in a (`None`: absent).
    pub a: Option<String>,
    /// Value in b (`None`: absent).
    pub b: Option<String>,
}

/// How one topic present in both recordings compared.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TopicDiff {
    /// Topic.
    pub topic: String,
    /// Message type (full name) in a and in b.
    pub schemas: [String; 2],
    /// Messages in a and in b.
    pub messages: [u64; 2],
    /// Aligned samples compared (1 for a one-message topic).
    pub compared: u64,
    /// The coarser recording, whose samples are the grid (`a` or `b`);
    /// `None` for a one-message topic, compared directly.
    pub coarse: Option<String>,
    /// Alignment counts and spans (keys in ns or m); `None` if direct.
    pub alignment: Option<AlignStats>,
    /// Field paths present only in a.
    pub fields_only_a: Vec<String>,
    /// Field paths present only in b.
    pub fields_only_b: Vec<String>,
    /// Differing text fields (one-message topics).
    pub texts: Vec<TextDiff>,
    /// Structural differences (each makes the recordings differ).
    pub problems: Vec<String>,
}

/// How one numeric field compared.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FieldDiff {
    /// Topic.
    pub topic: String,
    /// Field path, e.g. `wheels\[1\].force`.
    pub field: String,
    /// The figures; keys (`max_at`, peaks' `at`) in the report's unit.
    #[serde(flatten)]
    pub figures: FieldFigures,
    /// The tolerance applied.
    pub tolerance: Tolerance,
    /// max |a − b| over the allowed bound (≤ 1 within tolerance).
    pub ratio: f64,
    /// Within tolerance: compared at least once, never missing on one side,
    /// max |a − b| ≤ atol + rtol · scale.
    pub within: bool,
}

impl FieldDiff {
    /// Judges `figures` against `tolerance`.
    pub fn new(topic: String, field: String, figures: FieldFigures, tolerance: Tolerance) -> Self {
        let ratio = tolerance.ratio(figures.max_abs_diff, figures.scale);
        let within = figures.samples > 0
            && figures.missing == [0, 0]
            && figures.max_abs_diff <= tolerance.bound(figures.scale);
        Self {
            topic,
            field,
            figures,
            tolerance,
            ratio,
            within,
        }
    }

    /// `topic.field`, as Foxglove names a plotted field.
    pub fn name(&self) -> String {
        format!("{}.{}", self.topic, self.field)
    }

    /// Order: failing fields first, then by ratio, relative L2 and max
    /// difference (largest first), then by name.
    pub fn worst_first(a: &FieldDiff, b: &FieldDiff) -> Ordering {
        a.within
            .cmp(&b.within)
            .then(b.ratio.total_cmp(&a.ratio))
            .then(b.figures.rel_l2.total_cmp(&a.figures.rel_l2))
            .then(b.figures.max_abs_diff.total_cmp(&a.figures.max_abs_diff))
            .then(a.topic.cmp(&b.topic))
            .then(a.field.cmp(&b.field))
    }
}

/// The outcome of comparing recording a with recording b.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DiffReport {
    /// Recording a (the reference of the relative L2 norm).
    pub a: PathBuf,
    /// Recording b.
    pub b: PathBuf,
    /// What samples were aligned by.
    pub alignment: Alignment,
    /// Unit of every key in the report (`s` or `m`).
    pub unit: String,
    /// The default tolerance.
    pub tolerance: Tolerance,
    /// Topics only in a.
    pub topics_only_a: Vec<String>,
    /// Topics only in b.
    pub topics_only_b: Vec<String>,
    /// Channels not compared (not protobuf).
    pub skipped: Vec<SkippedChannel>,
    /// Metadata differences (informational: they do not make runs differ).
    pub metadata: Vec<MetadataDiff>,
    /// Topics present in both, sorted by topic.
    pub topics: Vec<TopicDiff>,
    /// Numeric fields, worst first.
    pub fields: Vec<FieldDiff>,
    /// Whether the recordings differ: a topic in one only, a structural
    /// problem of a topic, or a field outside tolerance.
    pub differs: bool,
}

impl DiffReport {
    /// Assembles a report and decides whether the recordings differ.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn new(
        paths: [PathBuf; 2],
        alignment: Alignment,
        tolerance: Tolerance,
        topics_only: [Vec<String>; 2],
        skipped: Vec<SkippedChannel>,
        metadata: Vec<MetadataDiff>,
        topics: Vec<TopicDiff>,
        fields: Vec<FieldDiff>,
    ) -> Self {
        let [a, b] = paths;
        let [topics_only_a, topics_only_b] = topics_only;
        let differs = !topics_only_a.is_empty()
            || !topics_only_b.is_empty()
            || topics.iter().any(|t| !t.problems.is_empty())
            || fields.iter().any(|f| !f.within);
        Self {
            a,
            b,
            alignment,
            unit: alignment.unit().to_owned(),
            tolerance,
            topics_only_a,
            topics_only_b,
            skipped,
            metadata,
            topics,
            fields,
            differs,
        }
    }

    /// The exit code of `vbi diff`: 0 within tolerance, 1 differ.
    pub fn exit_code(&self) -> u8 {
        u8::from(self.differs)
    }

    /// The field `field` of `topic`, if compared.
    pub fn field(&self, topic: &str, field: &str) -> Option<&FieldDiff> {
        self.fields
            .iter()
            .find(|f| f.topic == topic && f.field == field)
    }

    /// The topic `topic`, if present in both.
    pub fn topic(&self, topic: &str) -> Option<&TopicDiff> {
        self.topics.iter().find(|t| t.topic == topic)
    }

    /// The report as a table for a terminal; ANSI colours if `colour`.
    pub fn to_table(&self, colour: bool) -> String {
        let paint = |code: &str, text: &str| {
            if colour {
                format!("\x1b[{code}m{text}\x1b[0m")
            } else {
                text.to_owned()
            }
        };
        let mut out = String::new();
        let _ = writeln!(out, "a: {}", self.a.display());
        let _ = writeln!(out, "b: {}", self.b.display());
        let _ = writeln!(
            out,
            "aligned by {} [{}]; default tolerance rtol = {:e}, atol = {:e}",
            match self.alignment {
                Alignment::Time => "log time",
                Alignment::Position => "leading-vehicle position",
            },
            self.unit,
            self.tolerance.rtol,
            self.tolerance.atol
        );
        if !self.metadata.is_empty() {
            let _ = writeln!(out, "\nmetadata differences (informational):");
            let width = self
                .metadata
                .iter()
                .map(|m| m.record.len() + 1 + m.key.len())
                .max()
                .unwrap_or(0);
            for m in &self.metadata {
                let key = format!("{}/{}", m.record, m.key);
                let _ = writeln!(
                    out,
                    "  {key:<width$}  a: {}  b: {}",
                    shorten(m.a.as_deref()),
                    shorten(m.b.as_deref())
                );
            }
        }
        for (side, only) in [("a", &self.topics_only_a), ("b", &self.topics_only_b)] {
            if !only.is_empty() {
                let _ = writeln!(
                    out,
                    "\n{} {}",
                    paint("31", &format!("topics only in {side}:")),
                    only.join(", ")
                );
            }
        }
        if !self.skipped.is_empty() {
            let _ = writeln!(out, "\nskipped (not protobuf):");
            for s in &self.skipped {
                let _ = writeln!(
                    out,
                    "  {}: {} (message encoding {:?}, schema encoding {:?})",
                    s.recording, s.topic, s.message_encoding, s.schema_encoding
                );
            }
        }
        let troubled: Vec<&TopicDiff> = self
            .topics
            .iter()
            .filter(|t| !t.problems.is_empty() || t.schemas[0] != t.schemas[1])
            .collect();
        if !troubled.is_empty() {
            let _ = writeln!(out, "\ntopics:");
            for t in troubled {
                if t.schemas[0] != t.schemas[1] {
                    let _ = writeln!(
                        out,
                        "  {}: schema {} in a, {} in b (fields paired by path)",
                        t.topic, t.schemas[0], t.schemas[1]
                    );
                }
                for p in &t.problems {
                    let _ = writeln!(out, "  {}: {}", t.topic, paint("31", p));
                }
                for (side, only) in [("a", &t.fields_only_a), ("b", &t.fields_only_b)] {
                    if !only.is_empty() {
                        let _ = writeln!(
                            out,
                            "  {}: fields only in {side}: {}",
                            t.topic,
                            only.join(", ")
                        );
                    }
                }
                for d in &t.texts {
                    let _ = writeln!(out, "  {}.{}: a {:?}, b {:?}", t.topic, d.field, d.a, d.b);
                }
            }
        }
        if !self.fields.is_empty() {
            let names: Vec<String> = self.fields.iter().map(FieldDiff::name).collect();
            let width = names
                .iter()
                .map(|n| n.chars().count())
                .max()
                .unwrap_or(5)
                .max(5);
            let unit = &self.unit;
            let _ = writeln!(
                out,
                "\n{:<6} {:<width$} {:>8} {:>10} {:>11} {:>10} {:>10} {:>11} {:>11} {:>11} {:>11}",
                "",
                "field",
                "n",
                "max|a−b|",
                format!("at [{unit}]"),
                "rms",
                "rel L2",
                "peak a",
                format!("at [{unit}]"),
                "peak b",
                format!("at [{unit}]"),
            );
            for (f, name) in self.fields.iter().zip(&names) {
                let status = if f.within {
                    paint("32", "ok    ")
                } else {
                    paint("1;31", "DIFF  ")
                };
                let fig = &f.figures;
                let _ = writeln!(
                    out,
                    "{status} {name:<width$} {:>8} {:>10} {:>11} {:>10} {:>10} {:>11} {:>11} {:>11} {:>11}",
                    fig.samples,
                    sci(fig.max_abs_diff),
                    fig.max_at.map_or_else(|| "-".to_owned(), fixed),
                    sci(fig.rms_diff),
                    sci(fig.rel_l2),
                    peak_value(fig.peaks[0]),
                    peak_at(fig.peaks[0]),
                    peak_value(fig.peaks[1]),
                    peak_at(fig.peaks[1]),
                );
            }
        }
        let failing = self.fields.iter().filter(|f| !f.within).count();
        let verdict = if self.differs {
            paint("1;31", "recordings differ")
        } else {
            paint("32", "recordings agree within tolerance")
        };
        let _ = writeln!(
            out,
            "\n{} field(s) compared on {} topic(s), {failing} outside tolerance: {verdict}",
            self.fields.len(),
            self.topics.len()
        );
        out
    }
}

/// A metadata value on one line, at most 60 characters.
fn shorten(value: Option<&str>) -> String {
    let Some(v) = value else {
        return "(absent)".to_owned();
    };
    let line = v.replace('\n', "⏎");
    if line.chars().count() > 60 {
        format!("{}…", line.chars().take(59).collect::<String>())
    } else {
        line
    }
}

fn sci(x: f64) -> String {
    if x == 0.0 {
        "0".to_owned()
    } else {
        format!("{x:.3e}")
    }
}

fn fixed(x: f64) -> String {
    format!("{x:.6}")
}

fn peak_value(p: Option<Peak>) -> String {
    p.map_or_else(|| "-".to_owned(), |p| format!("{:.4e}", p.value))
}

fn peak_at(p: Option<Peak>) -> String {
    p.map_or_else(|| "-".to_owned(), |p| fixed(p.at))
}
