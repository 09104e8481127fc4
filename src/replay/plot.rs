//! `--plot`: an SVG overlay of the worst fields of a comparison, a and b on
//! one panel per field (plotters, SVG backend, no font files needed).
//!
//! The figures of a [`DiffReport`] are streamed; the plotted series are
//! gathered by a second streaming pass that keeps only the chosen fields,
//! decimated to at most [`MAX_POINTS`] points each, so a plot too stays
//! bounded in memory.

use std::path::Path;

use plotters::prelude::*;

use super::engine::{compare, CaptureSpec, DiffOptions, Series};
use super::report::{DiffReport, FieldDiff};
use super::ReplayError;

/// Most points drawn per series (one aligned sample in ⌈n / MAX_POINTS⌉).
pub const MAX_POINTS: u64 = 2000;
/// Width of the figure and height of one panel \[SVG px\].
const WIDTH: u32 = 960;
const PANEL_HEIGHT: u32 = 260;

/// Draws the `count` worst fields of `report` (the comparison of `a` and `b`
/// with `options`) that have more than one aligned sample into the SVG file
/// `out`. Returns how many fields were drawn (0: nothing to draw, no file).
///
/// # Errors
/// Those of the second pass over the recordings, and
/// [`ReplayError::Plot`] if the SVG cannot be drawn or written.
pub fn plot(
    a: &Path,
    b: &Path,
    options: &DiffOptions,
    report: &DiffReport,
    out: &Path,
    count: usize,
) -> Result<usize, ReplayError> {
    let chosen: Vec<&FieldDiff> = report
        .fields
        .iter()
        .filter(|f| f.figures.samples > 1)
        .take(count)
        .collect();
    if chosen.is_empty() {
        return Ok(0);
    }
    let spec: CaptureSpec = chosen
        .iter()
        .map(|f| {
            let stride = f.figures.samples.div_ceil(MAX_POINTS).max(1);
            (f.topic.clone(), f.field.clone(), stride)
        })
        .collect();
    let (_, series) = compare(a, b, options, &spec)?;
    draw(out, &chosen, &series, report).map_err(|reason| ReplayError::Plot {
        path: out.to_path_buf(),
        reason,
    })?;
    Ok(chosen.len())
}

fn draw(
    out: &Path,
    chosen: &[&FieldDiff],
    series: &[Series],
    report: &DiffReport,
) -> Result<(), String> {
    let n = chosen.len() as u32;
    let root = SVGBackend::new(out, (WIDTH, PANEL_HEIGHT * n)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let panels = root.split_evenly((chosen.len(), 1));
    let axis = match report.alignment {
        super::Alignment::Time => "t",
        super::Alignment::Position => "x of vehicle 0",
    };
    let label = |p: &Path| {
        p.file_name().map_or_else(
            || p.display().to_string(),
            |s| s.to_string_lossy().into_owned(),
        )
    };
    let (label_a, label_b) = (
        format!("a: {}", label(&report.a)),
        format!("b: {}", label(&report.b)),
    );
    for ((panel, field), s) in panels.iter().zip(chosen).zip(series) {
        let points = &s.points;
        let (mut x0, mut x1) = (f64::INFINITY, f64::NEG_INFINITY);
        let (mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY);
        for &(x, a, b) in points {
            x0 = x0.min(x);
            x1 = x1.max(x);
            for y in [a, b].into_iter().filter(|y| y.is_finite()) {
                y0 = y0.min(y);
                y1 = y1.max(y);
            }
        }
        if !(x0.is_finite() && y0.is_finite()) {
            continue;
        }
        if x1 <= x0 {
            x1 = x0 + 1.0;
        }
        let pad = if y1 > y0 {
            0.05 * (y1 - y0)
        } else {
            y0.abs().max(1.0) * 0.05
        };
        let (y0, y1) = (y0 - pad, y1 + pad);
        let caption = format!(
            "{}   max|a−b| = {:.3e} at {:.4} {}, rel L2 = {:.3e}",
            field.name(),
            field.figures.max_abs_diff,
            field.figures.max_at.unwrap_or(f64::NAN),
            report.unit,
            field.figures.rel_l2
        );
        let mut chart = ChartBuilder::on(panel)
            .caption(caption, ("sans-serif", 15))
            .margin(10)
            .x_label_area_size(32)
            .y_label_area_size(80)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .x_desc(format!("{axis} [{}]", report.unit))
            .y_label_formatter(&|y| format!("{y:.3e}"))
            .draw()
            .map_err(|e| e.to_string())?;
        chart
            .draw_series(LineSeries::new(points.iter().map(|p| (p.0, p.1)), BLUE))
            .map_err(|e| e.to_string())?
            .label(label_a.as_str())
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLUE));
        chart
            .draw_series(LineSeries::new(points.iter().map(|p| (p.0, p.2)), RED))
            .map_err(|e| e.to_string())?
            .label(label_b.as_str())
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RED));
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(|e| e.to_string())?;
    }
    root.present().map_err(|e| e.to_string())
}
