//! [`RecordingInfo::to_table`]: the human-readable report of [`inspect`](super::inspect()).

use std::fmt::Write as _;

use super::inspect::{IndexSource, RecordingInfo};

impl RecordingInfo {
    /// A human-readable report: header, topics table, metadata, attachments
    /// and the run summary. Numbers are printed to 6 significant digits.
    pub fn to_table(&self) -> String {
        let mut out = String::new();
        // `write!` into a String cannot fail.
        let _ = writeln!(out, "recording  {}", self.path.display());
        let _ = writeln!(out, "library    {}", self.library);
        if !self.profile.is_empty() {
            let _ = writeln!(out, "profile    {}", self.profile);
        }
        let source = match self.index {
            IndexSource::Summary => "summary section",
            IndexSource::LinearScan => "linear scan (no usable summary section)",
        };
        let _ = writeln!(out, "read from  {source}");
        match &self.time_span {
            Some(span) => {
                let _ = writeln!(
                    out,
                    "messages   {} over t = {} … {} s ({} s)",
                    self.message_count,
                    sig6(span.start_s),
                    sig6(span.end_s),
                    sig6(span.duration_s)
                );
            }
            None => {
                let _ = writeln!(out, "messages   0");
            }
        }

        out.push('\n');
        let headers = ["topic", "schema", "encoding", "messages"];
        let rows: Vec<[String; 4]> = self
            .topics
            .iter()
            .map(|t| {
                [
                    t.topic.clone(),
                    t.schema_name.clone(),
                    t.message_encoding.clone(),
                    t.message_count.to_string(),
                ]
            })
            .collect();
        let mut widths = headers.map(str::len);
        for row in &rows {
            for (w, cell) in widths.iter_mut().zip(row) {
                *w = (*w).max(cell.chars().count());
            }
        }
        let [w0, w1, w2, w3] = widths;
        let _ = writeln!(
            out,
            "{:<w0$}  {:<w1$}  {:<w2$}  {:>w3$}",
            headers[0], headers[1], headers[2], headers[3]
        );
        for [a, b, c, d] in &rows {
            let _ = writeln!(out, "{a:<w0$}  {b:<w1$}  {c:<w2$}  {d:>w3$}");
        }

        if !self.metadata.is_empty() {
            out.push_str("\nmetadata\n");
            for (name, entries) in &self.metadata {
                let _ = writeln!(out, "  {name}");
                for (key, value) in entries {
                    // Multi-line values (the resolved config) would swamp the
                    // table; `--json` has them whole.
                    let lines = value.lines().count();
                    if lines > 1 {
                        let _ = writeln!(out, "    {key} = ({lines} lines; see --json)");
                    } else {
                        let _ = writeln!(out, "    {key} = {value}");
                    }
                }
            }
        }
        if !self.attachments.is_empty() {
            out.push_str("\nattachments\n");
            for a in &self.attachments {
                let _ = writeln!(
                    out,
                    "  {} ({}, {} bytes)",
                    a.name, a.media_type, a.size_bytes
                );
            }
        }
        if let Some(run) = &self.run_summary {
            out.push_str("\nrun summary\n");
            let status = run.status().as_str_name();
            let mut line = |key: &str, value: String| {
                let _ = writeln!(out, "  {key:<26} {value}");
            };
            line("status", status.to_owned());
            if !run.failure_reason.is_empty() {
                line("failure reason", run.failure_reason.clone());
            }
            line("method", run.method.clone());
            line("steps", run.steps.to_string());
            line("dt [s]", sig6(run.dt));
            if run.stable_dt > 0.0 {
                line("stable dt, coupled [s]", sig6(run.stable_dt));
            }
            line("simulated time [s]", sig6(run.simulated_time));
            line("decimation", run.decimation.to_string());
            line("impact factor", sig6(run.impact_factor));
            line(
                "max dynamic displ. [m]",
                format!(
                    "{} at t = {} s",
                    sig6(run.max_dynamic_displacement),
                    sig6(run.time_of_max_dynamic)
                ),
            );
            line("max static displ. [m]", sig6(run.max_static_displacement));
            line("max acceleration [m/s²]", sig6(run.max_acceleration));
            line("min contact force [N]", sig6(run.min_contact_force));
            if run.tensile_contacts > 0 {
                line(
                    "tensile contacts",
                    format!(
                        "{} ({} episodes), first at t = {} s, x = {} m (vehicle {} wheel {}); \
                         most tensile {} N",
                        run.tensile_contacts,
                        run.tensile_episodes,
                        sig6(run.first_tensile_time),
                        sig6(run.first_tensile_x),
                        run.first_tensile_vehicle,
                        run.first_tensile_wheel,
                        sig6(run.most_tensile_force)
                    ),
                );
            } else {
                line("tensile contacts", "0".to_owned());
            }
            if run.separations > 0 {
                line(
                    "separations",
                    format!(
                        "{}, first at t = {} s; airborne {} s (summed over wheels)",
                        run.separations,
                        sig6(run.first_separation_time),
                        sig6(run.airborne_time)
                    ),
                );
            }
            line("max gap [m]", sig6(run.max_gap));
            line("bridge frequencies [Hz]", list6(&run.frequencies_hz));
            line(
                "vehicle frequencies [Hz]",
                list6(&run.vehicle_frequencies_hz),
            );
        }
        out
    }
}

/// `x` to 6 significant digits: fixed notation for 1e-3 ≤ |x| < 1e6, else
/// scientific.
fn sig6(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let magnitude = x.abs().log10().floor();
    if (-3.0..6.0).contains(&magnitude) {
        // magnitude ∈ [−3, 5], so 0 ≤ decimals ≤ 8.
        let decimals = (5.0 - magnitude) as usize;
        format!("{x:.decimals$}")
    } else {
        format!("{x:.5e}")
    }
}

/// Comma-separated [`sig6`] values.
fn list6(values: &[f64]) -> String {
    values
        .iter()
        .map(|&v| sig6(v))
        .collect::<Vec<_>>()
        .join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sig6_keeps_six_significant_digits() {
        assert_eq!(sig6(1.234_567_89), "1.23457");
        assert_eq!(sig6(-0.001_234_567), "-0.00123457");
        assert_eq!(sig6(123_456.7), "123457");
        assert_eq!(sig6(1.5e-5), "1.50000e-5");
        assert_eq!(sig6(0.0), "0");
    }
}
