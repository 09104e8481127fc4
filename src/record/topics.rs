//! The channel registry: every topic of a vbi recording and the protobuf
//! schema (message type) it carries, declared once here. Callers name a
//! [`Topic`]; they never spell a topic string.
//!
//! | topic                    | schema                  |
//! |--------------------------|-------------------------|
//! | `/bridge/midspan`        | `vbi.MidspanDeflection` |
//! | `/bridge/modal`          | `vbi.ModalState`        |
//! | `/bridge/probes`         | `vbi.DeckProbes`        |
//! | `/vehicles/<i>/state`    | `vbi.VehicleState`      |
//! | `/vehicles/<i>/contacts` | `vbi.WheelContacts`     |
//! | `/run/summary`           | `vbi.RunSummary`        |
//! | `/solver/iterations`     | `vbi.SolverIterations`  |
//! | `/traffic/vehicles`      | `vbi.TrafficVehicles`   |
//! | `/scene`                 | `foxglove.SceneUpdate`  |
//! | `/tf`                    | `foxglove.FrameTransforms`|
//!
//! `<i>` is the 0-based vehicle index in configuration order. `/scene` and
//! `/tf` are the 3-D view for Foxglove (see [`crate::scene`]), written at the
//! scene rate rather than every recorded step.

use std::fmt;

use prost::Name;

use super::proto;

/// Message encoding of every vbi channel (MCAP well-known encoding).
pub const MESSAGE_ENCODING: &str = "protobuf";
/// Schema encoding of every vbi schema record (MCAP well-known encoding).
pub const SCHEMA_ENCODING: &str = "protobuf";
/// Name of the MCAP metadata record describing a run (program, method, Δt,
/// the resolved config, …).
pub const RUN_METADATA: &str = "vbi.run";

/// Nanoseconds per second, the MCAP log-time unit.
pub const NS_PER_S: f64 = 1e9;

/// MCAP log time [ns from t = 0] of simulated time `t` [s]: rounded to the
/// nearest nanosecond, negative times clamped to 0.
pub fn time_ns(t: f64) -> u64 {
    (t * NS_PER_S).round().max(0.0) as u64
}

const MIDSPAN: &str = "/bridge/midspan";
const MODAL: &str = "/bridge/modal";
const PROBES: &str = "/bridge/probes";
const RUN_SUMMARY: &str = "/run/summary";
const SOLVER_ITERATIONS: &str = "/solver/iterations";
const TRAFFIC_VEHICLES: &str = "/traffic/vehicles";
const SCENE: &str = "/scene";
const TF: &str = "/tf";
/// The topics that only feed a 3-D viewer (the scene and its transforms):
/// derived from the other channels, so `vbi diff` leaves them out unless
/// asked.
pub const VIEWER_TOPICS: [&str; 2] = [SCENE, TF];
const VEHICLES_PREFIX: &str = "/vehicles/";
const VEHICLE_STATE_SUFFIX: &str = "/state";
const VEHICLE_CONTACTS_SUFFIX: &str = "/contacts";

/// One channel of a vbi recording.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Topic {
    /// `/bridge/midspan` → [`proto::MidspanDeflection`].
    Midspan,
    /// `/bridge/modal` → [`proto::ModalState`].
    Modal,
    /// `/bridge/probes` → [`proto::DeckProbes`]: the named probe points of
    /// the config, per recorded step (only when probes are declared).
    Probes,
    /// `/vehicles/<i>/state` → [`proto::VehicleState`], vehicle `i` (0-based).
    VehicleState(usize),
    /// `/vehicles/<i>/contacts` → [`proto::WheelContacts`], vehicle `i` (0-based).
    VehicleContacts(usize),
    /// `/run/summary` → [`proto::RunSummary`], one message at the end of a run.
    RunSummary,
    /// `/solver/iterations` → [`proto::SolverIterations`], per recorded step
    /// of the uncoupled (iterative) methods only.
    SolverIterations,
    /// `/traffic/vehicles` → [`proto::TrafficVehicles`], one message at the
    /// end of a `[traffic]` run: the generated list and per-vehicle maxima.
    TrafficVehicles,
    /// `/scene` → [`proto::foxglove::SceneUpdate`]: deck, vehicles and
    /// contact forces drawn for Foxglove's 3-D panel.
    Scene,
    /// `/tf` → [`proto::foxglove::FrameTransforms`]: the pose of every
    /// vehicle's frame in the bridge frame, one message per scene frame.
    Tf,
}

impl Topic {
    /// The MCAP topic string, e.g. `/vehicles/1/state`.
    pub fn name(&self) -> String {
        match self {
            Topic::Midspan => MIDSPAN.to_owned(),
            Topic::Modal => MODAL.to_owned(),
            Topic::Probes => PROBES.to_owned(),
            Topic::VehicleState(i) => format!("{VEHICLES_PREFIX}{i}{VEHICLE_STATE_SUFFIX}"),
            Topic::VehicleContacts(i) => format!("{VEHICLES_PREFIX}{i}{VEHICLE_CONTACTS_SUFFIX}"),
            Topic::RunSummary => RUN_SUMMARY.to_owned(),
            Topic::SolverIterations => SOLVER_ITERATIONS.to_owned(),
            Topic::TrafficVehicles => TRAFFIC_VEHICLES.to_owned(),
            Topic::Scene => SCENE.to_owned(),
            Topic::Tf => TF.to_owned(),
        }
    }

    /// Full protobuf name of the message type this topic carries, which is
    /// also the MCAP schema name, e.g. `vbi.VehicleState`.
    pub fn schema_name(&self) -> String {
        match self {
            Topic::Midspan => proto::MidspanDeflection::full_name(),
            Topic::Modal => proto::ModalState::full_name(),
            Topic::Probes => proto::DeckProbes::full_name(),
            Topic::VehicleState(_) => proto::VehicleState::full_name(),
            Topic::VehicleContacts(_) => proto::WheelContacts::full_name(),
            Topic::RunSummary => proto::RunSummary::full_name(),
            Topic::SolverIterations => proto::SolverIterations::full_name(),
            Topic::TrafficVehicles => proto::TrafficVehicles::full_name(),
            Topic::Scene => proto::foxglove::SceneUpdate::full_name(),
            Topic::Tf => proto::foxglove::FrameTransforms::full_name(),
        }
    }

    /// The topic a topic string names, or `None` if it is not a vbi topic
    /// (inverse of [`Topic::name`]; vehicle indices are plain decimal).
    pub fn parse(topic: &str) -> Option<Topic> {
        match topic {
            MIDSPAN => return Some(Topic::Midspan),
            MODAL => return Some(Topic::Modal),
            PROBES => return Some(Topic::Probes),
            RUN_SUMMARY => return Some(Topic::RunSummary),
            SOLVER_ITERATIONS => return Some(Topic::SolverIterations),
            TRAFFIC_VEHICLES => return Some(Topic::TrafficVehicles),
            SCENE => return Some(Topic::Scene),
            TF => return Some(Topic::Tf),
            _ => {}
        }
        let rest = topic.strip_prefix(VEHICLES_PREFIX)?;
        let (index, kind): (&str, fn(usize) -> Topic) =
            if let Some(index) = rest.strip_suffix(VEHICLE_STATE_SUFFIX) {
                (index, Topic::VehicleState)
            } else if let Some(index) = rest.strip_suffix(VEHICLE_CONTACTS_SUFFIX) {
                (index, Topic::VehicleContacts)
            } else {
                return None;
            };
        // Canonical decimal only ("01" or "+1" would not round-trip through `name`).
        let canonical = !index.is_empty()
            && index.bytes().all(|b| b.is_ascii_digit())
            && (index == "0" || !index.starts_with('0'));
        if !canonical {
            return None;
        }
        index.parse().ok().map(kind)
    }
}

impl fmt::Display for Topic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_through_parse() {
        for topic in [
            Topic::Midspan,
            Topic::Modal,
            Topic::Probes,
            Topic::VehicleState(0),
            Topic::VehicleState(12),
            Topic::VehicleContacts(3),
            Topic::RunSummary,
            Topic::SolverIterations,
            Topic::TrafficVehicles,
            Topic::Scene,
            Topic::Tf,
        ] {
            assert_eq!(Topic::parse(&topic.name()), Some(topic));
        }
        for bad in [
            "/vehicles/01/state",
            "/vehicles//state",
            "/vehicles/1/pose",
            "/bridge",
        ] {
            assert_eq!(Topic::parse(bad), None, "{bad}");
        }
    }

    #[test]
    fn schema_names_are_the_proto_full_names() {
        assert_eq!(Topic::Midspan.schema_name(), "vbi.MidspanDeflection");
        assert_eq!(Topic::Modal.schema_name(), "vbi.ModalState");
        assert_eq!(Topic::Probes.schema_name(), "vbi.DeckProbes");
        assert_eq!(Topic::VehicleState(1).schema_name(), "vbi.VehicleState");
        assert_eq!(Topic::VehicleContacts(1).schema_name(), "vbi.WheelContacts");
        assert_eq!(Topic::RunSummary.schema_name(), "vbi.RunSummary");
        assert_eq!(
            Topic::SolverIterations.schema_name(),
            "vbi.SolverIterations"
        );
        assert_eq!(Topic::VehicleContacts(7).name(), "/vehicles/7/contacts");
        assert_eq!(Topic::Scene.schema_name(), "foxglove.SceneUpdate");
        assert_eq!(Topic::Tf.schema_name(), "foxglove.FrameTransforms");
        assert_eq!(
            (Topic::Scene.name(), Topic::Tf.name()),
            ("/scene".into(), "/tf".into())
        );
    }
}
