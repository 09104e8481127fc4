//! `vbi spectrum REC.mcap --topic T --field F [--field F2 …] [--window hann|none]
//! [--segment SECONDS] [--while on-bridge|all] [--scale psd|amplitude] [--pad N]
//! [--fmax HZ] [--peaks N] [--json] [--plot OUT.svg|png]`.
//!
//! The spectrum of recorded (or derived) channels for drive-by studies:
//! arguments → a validated plan → one pass over the recording
//! ([`series`]) → Welch spectra and peaks ([`vbi::spectrum`]) → table or
//! JSON, and a plot ([`plot`]) with the bridge and vehicle frequencies of
//! `/run/summary` and the shifted lines f_b ± v/(2L) as reference lines.

pub(crate) mod glyphs;
mod plot;
mod series;

use std::collections::BTreeSet;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Context};
use clap::{Args, ValueEnum};
use serde::Serialize;
use vbi::record::Topic;
use vbi::spectrum::{find_peaks, welch, Scale, Spectrum, WelchOptions, Window};

use series::Crossing;

#[derive(Debug, Args)]
pub struct SpectrumArgs {
    /// Recording (MCAP).
    recording: PathBuf,
    /// Topic of the fields, e.g. /vehicles/0/state (not needed for fields written TOPIC.FIELD).
    #[arg(long, value_name = "TOPIC")]
    topic: Option<String>,
    /// Field path, e.g. 'z_ddot[0]', 'wheels[0].deck_acceleration' (derived), or
    /// '/vehicles/0/contacts.wheels[0].force'; repeatable, one spectrum each.
    #[arg(long = "field", value_name = "FIELD", required = true)]
    fields: Vec<String>,
    /// Data window of each segment.
    #[arg(long, value_enum, default_value_t = WindowArg::Hann)]
    window: WindowArg,
    /// Welch segment length [s] (default: the whole selected record, one segment).
    #[arg(long, value_name = "SECONDS")]
    segment: Option<f64>,
    /// Which samples: the whole record, or while the vehicle has a wheel on the bridge.
    #[arg(long = "while", value_name = "WHEN", value_enum, default_value_t = WhileArg::All)]
    during: WhileArg,
    /// Power spectral density [unit²/Hz] or amplitude spectrum [unit].
    #[arg(long, value_enum, default_value_t = ScaleArg::Psd)]
    scale: ScaleArg,
    /// Zero-padding factor (finer bins; the resolution 1/T stays).
    #[arg(long, value_name = "N", default_value_t = 1)]
    pad: usize,
    /// Highest frequency listed, written and drawn [Hz] (default: 1.5 × the
    /// highest of the first bridge and the vehicle frequencies, at most Nyquist).
    #[arg(long, value_name = "HZ")]
    fmax: Option<f64>,
    /// Number of peaks listed per field (most prominent first).
    #[arg(long, value_name = "N", default_value_t = 8)]
    peaks: usize,
    /// Print JSON (figures, peaks and the spectrum up to --fmax) instead of a table.
    #[arg(long)]
    json: bool,
    /// Also draw the spectra with the reference lines (SVG or PNG by extension).
    #[arg(long, value_name = "OUT.svg|png")]
    plot: Option<PathBuf>,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum WindowArg {
    /// Periodic Hann window.
    Hann,
    /// Rectangular window (no window).
    None,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum WhileArg {
    /// Only samples while a wheel of the vehicle is on the bridge (the
    /// longest such run; the vehicle of the fields' /vehicles/<i>/ topic, else 0).
    OnBridge,
    /// Every sample.
    All,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
enum ScaleArg {
    /// One-sided power spectral density.
    Psd,
    /// One-sided amplitude spectrum.
    Amplitude,
}

/// Reference lines of a drive-by spectrum \[Hz\].
#[derive(Debug, Clone, Serialize)]
pub struct References {
    /// Bridge frequencies f_b of `/run/summary`.
    pub bridge_hz: Vec<f64>,
    /// Vehicle frequencies (on rigid ground) of `/run/summary`.
    pub vehicle_hz: Vec<f64>,
    /// Mean speed v on the bridge \[m/s\] (null without a crossing).
    pub speed: Option<f64>,
    /// Length L travelled on the deck \[m\].
    pub length: Option<f64>,
    /// v/(2L): the shift of f_b in the vehicle response.
    pub shift_hz: Option<f64>,
    /// v/L: the driving frequency (twice π v/L in rad/s).
    pub driving_hz: Option<f64>,
}

impl References {
    /// Labelled lines up to `fmax`: (label, frequency, kind).
    pub fn lines(&self, fmax: f64) -> Vec<(String, f64, LineKind)> {
        let mut out = Vec::new();
        for (j, &f) in self.bridge_hz.iter().enumerate() {
            if f <= fmax {
                out.push((format!("f_b{}", j + 1), f, LineKind::Bridge));
            }
            if let Some(d) = self.shift_hz {
                for (sign, s) in [("−", -1.0), ("+", 1.0)] {
                    let g = f + s * d;
                    if g > 0.0 && g <= fmax {
                        out.push((format!("f_b{} {sign} v/2L", j + 1), g, LineKind::Shifted));
                    }
                }
            }
        }
        for (j, &f) in self.vehicle_hz.iter().enumerate() {
            if f <= fmax {
                out.push((format!("f_v{}", j + 1), f, LineKind::Vehicle));
            }
        }
        if let Some(f) = self.driving_hz.filter(|&f| f <= fmax) {
            out.push(("v/L".into(), f, LineKind::Driving));
        }
        out
    }
}

/// What a reference line is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LineKind {
    Bridge,
    Shifted,
    Vehicle,
    Driving,
}

/// One field's spectrum and figures, as printed and as JSON.
#[derive(Debug, Serialize)]
pub struct FieldSpectrum {
    pub topic: String,
    pub field: String,
    /// The recorded paths a derived field is differenced from.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub derived_from: Option<Vec<String>>,
    /// Unit of the field ("" if unknown).
    pub unit: String,
    /// Samples used, first and last time \[s\], sampling rate \[Hz\].
    pub samples: usize,
    pub t_start: f64,
    pub t_end: f64,
    pub rate_hz: f64,
    /// Trailing samples off the record's time grid, not used (a run's last
    /// step is recorded whatever `record_every`).
    pub dropped_off_grid: usize,
    pub window: String,
    pub scale: String,
    pub segment_s: f64,
    pub segments: usize,
    pub nfft: usize,
    /// 1/T of one segment \[Hz\].
    pub resolution_hz: f64,
    /// Bin spacing Δf \[Hz\].
    pub bin_width_hz: f64,
    /// Equivalent noise bandwidth \[Hz\].
    pub noise_bandwidth_hz: f64,
    /// Σ PSD Δf, the window-weighted mean square, and their relative difference.
    pub parseval_sum: f64,
    pub mean_square: f64,
    pub parseval_error: f64,
    pub peaks: Vec<PeakRow>,
    /// Bin frequencies \[Hz\] and values up to fmax.
    pub frequency_hz: Vec<f64>,
    pub values: Vec<f64>,
}

/// A peak with its nearest reference line.
#[derive(Debug, Serialize)]
pub struct PeakRow {
    pub frequency_hz: f64,
    pub value: f64,
    pub prominence: f64,
    /// Nearest reference line and its distance in bins of 1/T (resolution).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub nearest: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub offset_resolutions: Option<f64>,
}

#[derive(Debug, Serialize)]
struct Output<'a> {
    recording: String,
    during: &'static str,
    fmax_hz: f64,
    references: &'a References,
    fields: &'a [FieldSpectrum],
}

pub fn run(args: SpectrumArgs) -> anyhow::Result<ExitCode> {
    if let Some(s) = args.segment {
        if !(s.is_finite() && s > 0.0) {
            bail!("--segment {s}: a segment length must be a positive number of seconds");
        }
    }
    if let Some(f) = args.fmax {
        if !(f.is_finite() && f > 0.0) {
            bail!("--fmax {f}: it must be a positive frequency in Hz");
        }
    }
    if args.pad == 0 || args.pad > 64 {
        bail!("--pad {}: the zero-padding factor must be 1 … 64", args.pad);
    }
    if let Some(out) = &args.plot {
        vbi::record::output::refuse_inputs(out, &[&args.recording])?;
        plot::Format::of(out)?;
    }
    let file = args.recording.as_path();
    let recording = series::open(file)?;
    let specs = series::resolve_fields(&recording, args.topic.as_deref(), &args.fields)?;
    let vehicle = series::vehicle_of(file, &specs)?;
    let contacts_topic = Topic::VehicleContacts(vehicle).name();
    let state_topic = Topic::VehicleState(vehicle).name();
    let summary_topic = Topic::RunSummary.name();
    let mut topics: BTreeSet<String> = specs.iter().map(|s| s.topic.clone()).collect();
    for t in [&contacts_topic, &state_topic, &summary_topic] {
        if recording.channels().values().any(|c| &c.topic == t) {
            topics.insert(t.clone());
        }
    }
    let wanted: Vec<(String, String)> = specs
        .iter()
        .flat_map(|s| s.sources().into_iter().map(|p| (s.topic.clone(), p)))
        .collect();
    let want = |topic: &str, path: &str| {
        wanted.iter().any(|(t, p)| t == topic && p == path)
            || (topic == contacts_topic && series::crossing_column(path))
            || (topic == state_topic && series::speed_column(path))
            || (topic == summary_topic && series::summary_column(path))
    };
    let data = series::read_topics(&recording, &topics, &want)?;
    let crossing: Option<Crossing> = data
        .get(&contacts_topic)
        .and_then(|c| series::crossing(c, data.get(&state_topic)));
    if args.during == WhileArg::OnBridge && crossing.is_none() {
        bail!(
            "{}: --while on-bridge: no wheel of vehicle {vehicle} is ever on the bridge ({contacts_topic}); use --while all",
            file.display()
        );
    }
    let (bridge_hz, vehicle_hz) = series::summary_frequencies(data.get(&summary_topic));
    let references = References {
        bridge_hz,
        vehicle_hz,
        speed: crossing.map(|c| c.speed).filter(|v| v.is_finite()),
        length: crossing
            .map(|c| c.length)
            .filter(|l| l.is_finite() && *l > 0.0),
        shift_hz: crossing
            .map(|c| c.speed / (2.0 * c.length))
            .filter(|f| f.is_finite() && *f > 0.0),
        driving_hz: crossing
            .map(|c| c.speed / c.length)
            .filter(|f| f.is_finite() && *f > 0.0),
    };
    let scale = match args.scale {
        ScaleArg::Psd => Scale::Psd,
        ScaleArg::Amplitude => Scale::Amplitude,
    };
    let window = match args.window {
        WindowArg::Hann => Window::Hann,
        WindowArg::None => Window::Rectangular,
    };
    let mut results = Vec::new();
    let mut spectra: Vec<Spectrum> = Vec::new();
    let mut fmax_used = f64::INFINITY;
    for spec in &specs {
        let empty = series::TopicSeries::default();
        let topic_series = data.get(&spec.topic).unwrap_or(&empty);
        let samples = series::field_samples(file, spec, topic_series)?;
        // Select the on-bridge samples (times within the crossing, to 1 µs).
        let (first, count) = match (args.during, crossing) {
            (WhileArg::OnBridge, Some(c)) => {
                let t = |k: usize| samples.t0 + k as f64 * samples.h;
                let first = (0..samples.values.len()).find(|&k| t(k) >= c.on.0 - 1e-6);
                let last = (0..samples.values.len())
                    .rev()
                    .find(|&k| t(k) <= c.on.1 + 1e-6);
                match (first, last) {
                    (Some(a), Some(b)) if b >= a => (a, b - a + 1),
                    _ => bail!(
                        "{}: {} has no sample while vehicle {vehicle} is on the bridge (t = {:.4} … {:.4} s)",
                        file.display(),
                        spec.label(),
                        c.on.0,
                        c.on.1
                    ),
                }
            }
            _ => (0, samples.values.len()),
        };
        let x = &samples.values[first..first + count];
        let rate = 1.0 / samples.h;
        let segment = match args.segment {
            None => None,
            Some(s) => {
                let n = (s * rate).round() as usize;
                if n > x.len() {
                    bail!(
                        "--segment {s}: longer than the {:.4} s selected of {} ({} samples at {rate:.6} Hz); choose at most that, or omit --segment",
                        x.len() as f64 / rate,
                        spec.label(),
                        x.len()
                    );
                }
                Some(n)
            }
        };
        let options = WelchOptions {
            window,
            segment,
            overlap: 0.5,
            pad: args.pad,
        };
        let spectrum = welch(x, rate, &options)
            .with_context(|| format!("{}: spectrum of {}", file.display(), spec.label()))?;
        let nyquist = rate / 2.0;
        let fmax = args
            .fmax
            .unwrap_or_else(|| default_fmax(&references))
            .min(nyquist);
        fmax_used = fmax_used.min(fmax);
        let last = ((fmax / spectrum.bin_width()).floor() as usize).min(spectrum.psd.len() - 1);
        let values = spectrum.values(scale);
        let lines = references.lines(fmax);
        let peaks = find_peaks(values, spectrum.bin_width(), last)
            .into_iter()
            .take(args.peaks)
            .map(|p| {
                let near = lines.iter().min_by(|a, b| {
                    (a.1 - p.frequency)
                        .abs()
                        .total_cmp(&(b.1 - p.frequency).abs())
                });
                PeakRow {
                    frequency_hz: p.frequency,
                    value: p.value,
                    prominence: p.prominence,
                    nearest: near.map(|n| n.0.clone()),
                    offset_resolutions: near.map(|n| (p.frequency - n.1) / spectrum.resolution()),
                }
            })
            .collect();
        let texts = &topic_series.texts;
        let unit = series::unit_of(&spec.path, texts).to_string();
        results.push(FieldSpectrum {
            topic: spec.topic.clone(),
            field: match series::dof_name(&spec.path, texts) {
                Some(name) if spec.path.starts_with('z') => spec.path.clone() + " (" + name + ")",
                _ => spec.path.clone(),
            },
            derived_from: spec.derived.as_ref().map(|(_, s)| s.clone()),
            unit,
            samples: spectrum.samples_used,
            t_start: samples.t0 + first as f64 * samples.h,
            t_end: samples.t0 + (first + spectrum.samples_used - 1) as f64 * samples.h,
            rate_hz: rate,
            dropped_off_grid: samples.dropped,
            window: window.name().into(),
            scale: scale.name().into(),
            segment_s: spectrum.segment as f64 / rate,
            segments: spectrum.segments,
            nfft: spectrum.nfft,
            resolution_hz: spectrum.resolution(),
            bin_width_hz: spectrum.bin_width(),
            noise_bandwidth_hz: spectrum.noise_bandwidth,
            parseval_sum: spectrum.parseval_sum(),
            mean_square: spectrum.mean_square,
            parseval_error: spectrum.parseval_error(),
            peaks,
            frequency_hz: (0..=last).map(|k| spectrum.frequency(k)).collect(),
            values: values[..=last].to_vec(),
        });
        spectra.push(spectrum);
    }
    let during = match args.during {
        WhileArg::OnBridge => "on-bridge",
        WhileArg::All => "all",
    };
    if args.json {
        let out = Output {
            recording: file.display().to_string(),
            during,
            fmax_hz: fmax_used,
            references: &references,
            fields: &results,
        };
        println!(
            "{}",
            serde_json::to_string_pretty(&out).context("cannot encode the spectrum as JSON")?
        );
    } else {
        print!("{}", table(file, during, &references, &results, scale));
    }
    if let Some(out) = &args.plot {
        plot::draw(out, &results, &references, fmax_used, scale)?;
        eprintln!("plot of {} spectrum(s): {}", results.len(), out.display());
    }
    Ok(ExitCode::SUCCESS)
}

/// 1.5 × the highest of the first bridge frequency and the vehicle
/// frequencies (the drive-by band); 25 Hz without any.
fn default_fmax(r: &References) -> f64 {
    let top = r
        .bridge_hz
        .first()
        .into_iter()
        .chain(&r.vehicle_hz)
        .copied()
        .fold(0.0, f64::max);
    if top > 0.0 {
        1.5 * top
    } else {
        25.0
    }
}

fn table(
    file: &std::path::Path,
    during: &str,
    r: &References,
    fields: &[FieldSpectrum],
    scale: Scale,
) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    let _ = writeln!(s, "{}", file.display());
    let list = |v: &[f64]| {
        v.iter()
            .map(|f| format!("{f:.4}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let _ = writeln!(s, "bridge frequencies [Hz]: {}", list(&r.bridge_hz));
    let _ = writeln!(s, "vehicle frequencies [Hz]: {}", list(&r.vehicle_hz));
    if let (Some(v), Some(l), Some(d)) = (r.speed, r.length, r.shift_hz) {
        let _ = writeln!(
            s,
            "crossing: v = {v:.4} m/s over L = {l:.4} m: v/(2L) = {d:.5} Hz, driving frequency v/L = {:.5} Hz",
            2.0 * d
        );
    }
    for f in fields {
        let unit = if f.unit.is_empty() {
            "unit"
        } else {
            f.unit.as_str()
        };
        let vunit = match scale {
            Scale::Psd => format!("({unit})²/Hz"),
            Scale::Amplitude => unit.to_string(),
        };
        let _ = writeln!(s);
        let _ = writeln!(
            s,
            "{}.{}{} [{unit}], {during}: t = {:.4} … {:.4} s, {} samples at {:.4} Hz{}",
            f.topic,
            f.field,
            f.derived_from
                .as_ref()
                .map(|d| format!(
                    " (derived: d{}/dt{} of {})",
                    if f.field.contains("acceleration") {
                        "²"
                    } else {
                        ""
                    },
                    if f.field.contains("acceleration") {
                        "²"
                    } else {
                        ""
                    },
                    d.join(" + ")
                ))
                .unwrap_or_default(),
            f.t_start,
            f.t_end,
            f.samples,
            f.rate_hz,
            if f.dropped_off_grid > 0 {
                format!(
                    " ({} trailing sample(s) off the time grid not used)",
                    f.dropped_off_grid
                )
            } else {
                String::new()
            }
        );
        let _ = writeln!(
            s,
            "{} [{vunit}], {} window, {} segment(s) of {:.4} s, N_fft = {}: resolution 1/T = {:.5} Hz, bins Δf = {:.5} Hz, noise bandwidth {:.5} Hz",
            f.scale, f.window, f.segments, f.segment_s, f.nfft, f.resolution_hz, f.bin_width_hz, f.noise_bandwidth_hz
        );
        let _ = writeln!(
            s,
            "Parseval: Σ PSD Δf = {:.6e}, windowed mean square = {:.6e}, relative difference {:.2e}",
            f.parseval_sum, f.mean_square, f.parseval_error
        );
        let _ = writeln!(
            s,
            "{:>12} {:>14} {:>14}   nearest reference",
            "f [Hz]", "value", "prominence"
        );
        for p in &f.peaks {
            let near = match (&p.nearest, p.offset_resolutions) {
                (Some(n), Some(o)) => format!("{n} ({o:+.2} × 1/T)"),
                _ => String::new(),
            };
            let _ = writeln!(
                s,
                "{:>12.5} {:>14.4e} {:>14.4e}   {near}",
                p.frequency_hz, p.value, p.prominence
            );
        }
    }
    s
}
