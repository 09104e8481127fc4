//! The default layout. Left: the 3-D view above the run summary (and, in a
//! tab beside it, the modal coordinates, whose many series would crowd a
//! plot of their own). Right, stacked: midspan deflection (dynamic and
//! static), contact force per wheel, vehicle body acceleration, each view
//! titled with its quantity and unit; a replay of two runs adds the
//! differences a − b, one view per quantity (Δ w alone, Δ F, Δ body
//! acceleration) in tabs, so a small Δ displacement is not flattened beside
//! a large Δ acceleration. The time panel opens on `sim_time` (or
//! `position_mm` for differences aligned by position), playing the run in
//! about ten seconds.

use super::SIM_TIME;
use ::rerun::blueprint::{
    Blueprint, ContainerLike, Horizontal, Spatial3DView, Tabs, TextDocumentView, TimePanel,
    TimeSeriesView, Vertical,
};

/// Seconds of wall-clock time the time panel plays a run in.
const PLAYBACK_SECONDS: f64 = 10.0;

/// The layout of one live run with `vehicles` vehicles, lasting `duration` \[s\].
pub fn run_blueprint(vehicles: usize, duration: f64) -> Blueprint {
    layout(&[String::new()], vehicles, false, SIM_TIME, duration)
}

/// The layout of a replay of runs `names` (entities under `runs/<name>/`),
/// with the views of the differences when `with_diff`; `timeline` is the
/// one the time panel opens on.
pub fn replay_blueprint(
    names: &[String],
    vehicles: usize,
    with_diff: bool,
    timeline: &str,
    duration: f64,
) -> Blueprint {
    let prefixes: Vec<String> = names.iter().map(|n| format!("runs/{n}/")).collect();
    layout(&prefixes, vehicles, with_diff, timeline, duration)
}

fn layout(
    prefixes: &[String],
    vehicles: usize,
    with_diff: bool,
    timeline: &str,
    duration: f64,
) -> Blueprint {
    let query = |suffix: &str| -> Vec<String> {
        prefixes.iter().map(|p| format!("+ /{p}{suffix}")).collect()
    };
    let mut midspan = query("bridge/midspan/displacement");
    midspan.extend(query("bridge/midspan/static_displacement"));
    let (mut forces, mut accel) = (Vec::new(), Vec::new());
    for i in 0..vehicles.max(1) {
        forces.extend(query(&format!("vehicles/{i}/contacts/force/**")));
        accel.extend(query(&format!("vehicles/{i}/state/z_ddot/0")));
    }
    let mut plots: Vec<ContainerLike> = vec![
        TimeSeriesView::new("Midspan deflection w [m] (up +; static grey)")
            .with_contents(midspan)
            .into(),
        TimeSeriesView::new("Contact force per wheel F [N] (compression +)")
            .with_contents(forces)
            .into(),
        TimeSeriesView::new("Vehicle body acceleration [m/s²] (bounce)")
            .with_contents(accel)
            .into(),
    ];
    if with_diff {
        plots.push(
            Tabs::new([
                TimeSeriesView::new("Δ midspan deflection w a − b [m]")
                    .with_contents(["+ /diff/bridge/midspan/displacement"])
                    .into(),
                TimeSeriesView::new("Δ contact force F a − b [N]")
                    .with_contents(["+ /diff/vehicles/*/contacts/force/**"])
                    .into(),
                TimeSeriesView::new("Δ body acceleration a − b [m/s²]")
                    .with_contents(["+ /diff/vehicles/*/state/z_ddot/0"])
                    .into(),
                TimeSeriesView::new("Δ midspan velocity, acceleration")
                    .with_contents([
                        "+ /diff/bridge/midspan/velocity",
                        "+ /diff/bridge/midspan/acceleration",
                    ])
                    .into(),
            ])
            .into(),
        );
    }
    let mut below: Vec<ContainerLike> = prefixes
        .iter()
        .map(|p| {
            let name = p.trim_start_matches("runs/").trim_end_matches('/');
            let title = if name.is_empty() {
                "Run summary".to_owned()
            } else {
                format!("Summary: {name}")
            };
            TextDocumentView::new(title)
                .with_contents([format!("+ /{p}run/summary")])
                .into()
        })
        .collect();
    below.push(
        TimeSeriesView::new("Modal coordinates q [√kg·m]")
            .with_contents(query("bridge/modal/q/**"))
            .into(),
    );
    let left = Vertical::new([
        Spatial3DView::new("Bridge 3-D (vertical × deformation scale)")
            .with_origin("/")
            .with_contents(query("scene/**"))
            .into(),
        Tabs::new(below).into(),
    ])
    .with_row_shares([3.0f32, 1.0]);
    let root = Horizontal::new([left.into(), Vertical::new(plots).into()])
        .with_column_shares([1.0f32, 1.15]);
    let speed = if duration.is_finite() && duration > 0.0 {
        (duration / PLAYBACK_SECONDS).clamp(1e-3, 1.0)
    } else {
        1.0
    };
    Blueprint::new(root)
        .with_time_panel(
            TimePanel::new()
                .with_timeline(timeline)
                .with_playback_speed(speed),
        )
        .with_auto_views(false)
}
