//! The default layout: the 3-D view on the left; on the right, stacked
//! time-series views of the midspan deflection, the contact forces and the
//! modal coordinates. Replays get one set of plots holding every run (and
//! the differences in their own view).

use ::rerun::blueprint::{
    Blueprint, ContainerLike, Horizontal, Spatial3DView, TimeSeriesView, Vertical,
};

/// The layout of one live run with `vehicles` vehicles.
pub fn run_blueprint(vehicles: usize) -> Blueprint {
    layout(&[String::new()], vehicles, false)
}

/// The layout of a replay of runs `names` (entities under `runs/<name>/`),
/// with a view of the differences when `with_diff`.
pub fn replay_blueprint(names: &[String], vehicles: usize, with_diff: bool) -> Blueprint {
    let prefixes: Vec<String> = names.iter().map(|n| format!("runs/{n}/")).collect();
    layout(&prefixes, vehicles, with_diff)
}

fn layout(prefixes: &[String], vehicles: usize, with_diff: bool) -> Blueprint {
    let query = |suffix: &str| -> Vec<String> {
        prefixes.iter().map(|p| format!("+ /{p}{suffix}")).collect()
    };
    let mut midspan = query("bridge/midspan/displacement");
    midspan.extend(query("bridge/midspan/static_displacement"));
    let mut forces = Vec::new();
    for i in 0..vehicles.max(1) {
        forces.extend(query(&format!("vehicles/{i}/contacts/force/**")));
    }
    let mut plots: Vec<ContainerLike> = vec![
        TimeSeriesView::new("Midspan deflection")
            .with_contents(midspan)
            .into(),
        TimeSeriesView::new("Contact forces")
            .with_contents(forces)
            .into(),
        TimeSeriesView::new("Modal coordinates")
            .with_contents(query("bridge/modal/q/**"))
            .into(),
    ];
    if with_diff {
        plots.push(
            TimeSeriesView::new("Differences (a − b)")
                .with_contents(["+ /diff/bridge/midspan/**", "+ /diff/vehicles/**"])
                .into(),
        );
    }
    let root = Horizontal::new([
        Spatial3DView::new("Bridge 3-D")
            .with_origin("/")
            .with_contents(query("scene/**"))
            .into(),
        Vertical::new(plots).into(),
    ]);
    Blueprint::new(root)
}
