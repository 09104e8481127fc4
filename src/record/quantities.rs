//! The one table of recorded quantities: for every per-step field of a vbi
//! recording, its channel, its protobuf field name, its unit and how it is
//! read from a solver [`Snapshot`] (and written into its typed message).
//! The MCAP recorder fills its messages from it and the Rerun stream names,
//! labels and fills its series from it, so both sinks always carry the same
//! quantities: a new quantity of an existing channel is one entry here plus
//! its field in `schemas/vbi/*.proto`.
//!
//! Not for: the channels themselves ([`super::topics`]) or fields written
//! once per run (the probe's x, static wheel loads, a vehicle's speed).

use super::proto::{MidspanDeflection, ModalState, ProbeSample, VehicleState, WheelContact};
use super::topics::Topic;
use crate::config::Scenario;
use crate::solver::problem::{Snapshot, VehicleRun};
use std::ops::Range;

/// The probe's values at one step: dynamic deflection w [m], velocity ẇ
/// [m/s], acceleration ẅ [m/s²] and the quasi-static deflection [m].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ProbeValues {
    /// Dynamic deflection w [m, up positive].
    pub w: f64,
    /// Velocity ẇ [m/s].
    pub w_dot: f64,
    /// Acceleration ẅ [m/s²].
    pub w_ddot: f64,
    /// Quasi-static deflection under the static wheel loads [m].
    pub w_static: f64,
}

/// A named deck point's values at one step: displacement [m], velocity
/// [m/s], acceleration [m/s²] (as [`crate::solver::probe::PointProbe::dynamic`]).
pub type PointValues = (f64, f64, f64);

/// Where each vehicle's dofs and contacts sit in a [`Snapshot`]'s vectors:
/// found once per run from the traffic.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct TrafficLayout {
    /// Range of vehicle i's dofs in `Snapshot::z` (and `z_dot`, `z_ddot`).
    pub dofs: Vec<Range<usize>>,
    /// Range of vehicle i's contacts in `Snapshot::contact_*`.
    pub wheels: Vec<Range<usize>>,
}

impl TrafficLayout {
    /// The layout of `traffic` (vehicles in configuration order).
    pub fn new(traffic: &[VehicleRun]) -> Self {
        let (mut dof, mut wheel) = (0, 0);
        let mut layout = Self::default();
        for run in traffic {
            let (nd, nt) = (run.vehicle.dof_count(), run.vehicle.contacts.len());
            layout.dofs.push(dof..dof + nd);
            layout.wheels.push(wheel..wheel + nt);
            dof += nd;
            wheel += nt;
        }
        layout
    }
}

/// Everything a recorded step is read from.
#[derive(Clone, Copy)]
pub struct StepValues<'a> {
    /// The solver's state.
    pub snap: &'a Snapshot,
    /// The probe's values.
    pub probe: ProbeValues,
    /// The named deck points' values, in configuration order.
    pub points: &'a [PointValues],
    /// The vehicles and their motion.
    pub traffic: &'a [VehicleRun],
    /// Where each vehicle sits in the snapshot.
    pub layout: &'a TrafficLayout,
}

/// How a quantity is read and stored; the variant fixes its channel and
/// whether it is indexed (per mode, per dof, per wheel, per point).
#[derive(Clone, Copy)]
pub enum Source {
    /// `/bridge/midspan`: one value of the probe.
    Midspan {
        /// The value.
        read: fn(&ProbeValues) -> f64,
        /// Its field in the message.
        field: fn(&mut MidspanDeflection) -> &mut f64,
    },
    /// `/bridge/modal`: one value per mode.
    Modal {
        /// The values, one per mode.
        read: fn(&Snapshot) -> &[f64],
        /// Their field in the message.
        field: fn(&mut ModalState) -> &mut Vec<f64>,
    },
    /// `/bridge/probes`: one value per named deck point.
    Point {
        /// The value at one point.
        read: fn(&PointValues) -> f64,
        /// Its field in the point's sample.
        field: fn(&mut ProbeSample) -> &mut f64,
    },
    /// `/vehicles/<i>/state`: one value per dof of vehicle i.
    Dofs {
        /// The values of every vehicle's dofs (sliced by the layout).
        read: fn(&Snapshot) -> &[f64],
        /// Their field in the message.
        field: fn(&mut VehicleState) -> &mut Vec<f64>,
    },
    /// `/vehicles/<i>/state`: one value per vehicle, at time t [s].
    Vehicle {
        /// The value of one vehicle at time t.
        read: fn(&VehicleRun, f64) -> f64,
        /// Its field in the message.
        field: fn(&mut VehicleState) -> &mut f64,
    },
    /// `/vehicles/<i>/contacts`: one value per wheel of vehicle i.
    Wheel {
        /// The values of every contact (sliced by the layout).
        read: fn(&Snapshot) -> &[f64],
        /// Its field in one wheel's message.
        field: fn(&mut WheelContact) -> &mut f64,
    },
    /// `/vehicles/<i>/contacts`: one flag per wheel of vehicle i.
    WheelFlag {
        /// The flags of every contact (sliced by the layout).
        read: fn(&Snapshot) -> &[bool],
        /// Its field in one wheel's message.
        field: fn(&mut WheelContact) -> &mut bool,
    },
}

/// One recorded quantity.
#[derive(Clone, Copy)]
pub struct Quantity {
    /// Field name in the channel's message (the `.proto` field).
    pub field: &'static str,
    /// SI unit, as shown in plot legends.
    pub unit: &'static str,
    /// Whether the live Rerun stream carries it (flags and the lateral
    /// position of a wheel stay in the MCAP).
    pub live: bool,
    /// How it is read and stored.
    pub source: Source,
}

impl Quantity {
    /// The channel carrying this quantity for vehicle `vehicle` (ignored by
    /// the bridge channels).
    pub fn topic(&self, vehicle: usize) -> Topic {
        match self.source {
            Source::Midspan { .. } => Topic::Midspan,
            Source::Modal { .. } => Topic::Modal,
            Source::Point { .. } => Topic::Probes,
            Source::Dofs { .. } | Source::Vehicle { .. } => Topic::VehicleState(vehicle),
            Source::Wheel { .. } | Source::WheelFlag { .. } => Topic::VehicleContacts(vehicle),
        }
    }
}

/// Every per-step quantity of a vbi recording, channel by channel.
pub const QUANTITIES: &[Quantity] = &[
    Quantity {
        field: "displacement",
        unit: "m",
        live: true,
        source: Source::Midspan {
            read: |p| p.w,
            field: |m| &mut m.displacement,
        },
    },
    Quantity {
        field: "velocity",
        unit: "m/s",
        live: true,
        source: Source::Midspan {
            read: |p| p.w_dot,
            field: |m| &mut m.velocity,
        },
    },
    Quantity {
        field: "acceleration",
        unit: "m/s²",
        live: true,
        source: Source::Midspan {
            read: |p| p.w_ddot,
            field: |m| &mut m.acceleration,
        },
    },
    Quantity {
        field: "static_displacement",
        unit: "m",
        live: true,
        source: Source::Midspan {
            read: |p| p.w_static,
            field: |m| &mut m.static_displacement,
        },
    },
    Quantity {
        field: "displacement",
        unit: "m",
        live: true,
        source: Source::Point {
            read: |p| p.0,
            field: |m| &mut m.displacement,
        },
    },
    Quantity {
        field: "velocity",
        unit: "m/s",
        live: true,
        source: Source::Point {
            read: |p| p.1,
            field: |m| &mut m.velocity,
        },
    },
    Quantity {
        field: "acceleration",
        unit: "m/s²",
        live: true,
        source: Source::Point {
            read: |p| p.2,
            field: |m| &mut m.acceleration,
        },
    },
    // Modal coordinates of mass-normalised modes (Φᵀ M Φ = I).
    Quantity {
        field: "q",
        unit: "√kg·m",
        live: true,
        source: Source::Modal {
            read: |s| &s.q,
            field: |m| &mut m.q,
        },
    },
    Quantity {
        field: "q_dot",
        unit: "√kg·m/s",
        live: true,
        source: Source::Modal {
            read: |s| &s.q_dot,
            field: |m| &mut m.q_dot,
        },
    },
    Quantity {
        field: "q_ddot",
        unit: "√kg·m/s²",
        live: true,
        source: Source::Modal {
            read: |s| &s.q_ddot,
            field: |m| &mut m.q_ddot,
        },
    },
    // Vehicle dofs are displacements or rotations.
    Quantity {
        field: "z",
        unit: "m | rad",
        live: true,
        source: Source::Dofs {
            read: |s| &s.z,
            field: |m| &mut m.z,
        },
    },
    Quantity {
        field: "z_dot",
        unit: "m/s | rad/s",
        live: true,
        source: Source::Dofs {
            read: |s| &s.z_dot,
            field: |m| &mut m.z_dot,
        },
    },
    Quantity {
        field: "z_ddot",
        unit: "m/s² | rad/s²",
        live: true,
        source: Source::Dofs {
            read: |s| &s.z_ddot,
            field: |m| &mut m.z_ddot,
        },
    },
    Quantity {
        field: "position",
        unit: "m",
        live: true,
        source: Source::Vehicle {
            read: |run, t| run.start + run.velocity * t,
            field: |m| &mut m.position,
        },
    },
    Quantity {
        field: "force",
        unit: "N",
        live: true,
        source: Source::Wheel {
            read: |s| &s.contact_force,
            field: |m| &mut m.force,
        },
    },
    Quantity {
        field: "deck_displacement",
        unit: "m",
        live: true,
        source: Source::Wheel {
            read: |s| &s.deck_displacement,
            field: |m| &mut m.deck_displacement,
        },
    },
    Quantity {
        field: "roughness",
        unit: "m",
        live: true,
        source: Source::Wheel {
            read: |s| &s.roughness,
            field: |m| &mut m.roughness,
        },
    },
    Quantity {
        field: "x",
        unit: "m",
        live: true,
        source: Source::Wheel {
            read: |s| &s.contact_x,
            field: |m| &mut m.x,
        },
    },
    Quantity {
        field: "y",
        unit: "m",
        live: false,
        source: Source::Wheel {
            read: |s| &s.contact_y,
            field: |m| &mut m.y,
        },
    },
    Quantity {
        field: "on_bridge",
        unit: "",
        live: false,
        source: Source::WheelFlag {
            read: |s| &s.on_bridge,
            field: |m| &mut m.on_bridge,
        },
    },
    Quantity {
        field: "in_contact",
        unit: "",
        live: false,
        source: Source::WheelFlag {
            read: |s| &s.in_contact,
            field: |m| &mut m.in_contact,
        },
    },
    Quantity {
        field: "gap",
        unit: "m",
        live: true,
        source: Source::Wheel {
            read: |s| &s.gap,
            field: |m| &mut m.gap,
        },
    },
];

/// Fields written once per run, or by channels outside the per-step table,
/// with their units (for plot legends of replayed recordings).
const OTHER_UNITS: &[(&str, &str)] = &[
    ("x", "m"),
    ("y", "m"),
    ("speed", "m/s"),
    ("static_force", "N"),
    ("iterations", "-"),
    ("residual", "-"),
];

/// SI unit of a vbi field by its leaf name (`force` → `N`); empty when the
/// name is not one of vbi's.
pub fn unit_of(leaf: &str) -> &'static str {
    QUANTITIES
        .iter()
        .map(|q| (q.field, q.unit))
        .chain(OTHER_UNITS.iter().copied())
        .find(|(field, _)| *field == leaf)
        .map_or("", |(_, unit)| unit)
}

/// One scalar series of a run: a quantity of one owner (vehicle or named
/// point; 0 for the bridge channels) at one index (mode, dof or wheel; 0
/// for scalars).
#[derive(Clone, Copy)]
pub struct Series {
    /// The quantity.
    pub quantity: &'static Quantity,
    /// Vehicle or named point.
    pub owner: usize,
    /// Mode, dof or wheel within the owner.
    pub index: usize,
}

impl Series {
    /// The value of this series at one step (flags as 0 or 1).
    pub fn value(&self, v: &StepValues) -> f64 {
        let (o, i) = (self.owner, self.index);
        match self.quantity.source {
            Source::Midspan { read, .. } => read(&v.probe),
            Source::Modal { read, .. } => read(v.snap)[i],
            Source::Point { read, .. } => read(&v.points[o]),
            Source::Dofs { read, .. } => read(v.snap)[v.layout.dofs[o].start + i],
            Source::Vehicle { read, .. } => read(&v.traffic[o], v.snap.time),
            Source::Wheel { read, .. } => read(v.snap)[v.layout.wheels[o].start + i],
            Source::WheelFlag { read, .. } => {
                f64::from(u8::from(read(v.snap)[v.layout.wheels[o].start + i]))
            }
        }
    }

    /// The vehicle this series belongs to (`None` for the bridge's and the
    /// named points' series).
    pub fn vehicle(&self) -> Option<usize> {
        match self.quantity.source {
            Source::Midspan { .. } | Source::Modal { .. } | Source::Point { .. } => None,
            Source::Dofs { .. }
            | Source::Vehicle { .. }
            | Source::Wheel { .. }
            | Source::WheelFlag { .. } => Some(self.owner),
        }
    }

    /// The channel of this series.
    pub fn topic(&self) -> Topic {
        self.quantity.topic(self.owner)
    }

    /// The field path as the replay's flattener names it (`q[3]`,
    /// `wheels[1].force`, `probes[mid].displacement`).
    pub fn field_path(&self, scenario: &Scenario) -> String {
        let (f, i) = (self.quantity.field, self.index);
        match self.quantity.source {
            Source::Midspan { .. } | Source::Vehicle { .. } => f.to_owned(),
            Source::Modal { .. } | Source::Dofs { .. } => format!("{f}[{i}]"),
            Source::Point { .. } => {
                format!("probes[{}].{f}", scenario.model.probes[self.owner].name)
            }
            Source::Wheel { .. } | Source::WheelFlag { .. } => format!("wheels[{i}].{f}"),
        }
    }
}

/// Steps `[first, end)` at which vehicle `i` of `scenario` is recorded and
/// streamed: a traffic vehicle's from its join to its leave (it is not in the
/// supersystem otherwise), every step for a vehicle of `[[vehicles]]`.
pub fn vehicle_steps(scenario: &Scenario, i: usize) -> std::ops::Range<u64> {
    match &scenario.model.traffic {
        Some(t) => t.join_step(i, scenario.dt)..t.leave_step(i, scenario.dt),
        None => 0..u64::MAX,
    }
}

/// Every series of `scenario` whose quantity passes `keep`, bridge channels
/// first, then vehicle by vehicle, each in table order.
pub fn series(scenario: &Scenario, keep: impl Fn(&Quantity) -> bool) -> Vec<Series> {
    let problem = &scenario.model.problem;
    let layout = TrafficLayout::new(&problem.traffic);
    let mut out = Vec::new();
    let mut add = |quantity: &'static Quantity, owners: usize, len: &dyn Fn(usize) -> usize| {
        for owner in 0..owners {
            for index in 0..len(owner) {
                out.push(Series {
                    quantity,
                    owner,
                    index,
                });
            }
        }
    };
    for q in QUANTITIES.iter().filter(|q| keep(q)) {
        match q.source {
            Source::Midspan { .. } => add(q, 1, &|_| 1),
            Source::Point { .. } => add(q, scenario.model.probes.len(), &|_| 1),
            Source::Modal { .. } => add(q, 1, &|_| problem.mode_count()),
            _ => {}
        }
    }
    for vehicle in 0..problem.traffic.len() {
        for q in QUANTITIES.iter().filter(|q| keep(q)) {
            let n = match q.source {
                Source::Dofs { .. } => layout.dofs[vehicle].len(),
                Source::Vehicle { .. } => 1,
                Source::Wheel { .. } | Source::WheelFlag { .. } => layout.wheels[vehicle].len(),
                _ => continue,
            };
            for index in 0..n {
                out.push(Series {
                    quantity: q,
                    owner: vehicle,
                    index,
                });
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_quantity_has_a_unit_but_the_flags() {
        for q in QUANTITIES {
            let flag = matches!(q.source, Source::WheelFlag { .. });
            assert_eq!(q.unit.is_empty(), flag, "{}", q.field);
        }
        assert_eq!(unit_of("force"), "N");
        assert_eq!(unit_of("speed"), "m/s");
        assert_eq!(unit_of("q_ddot"), "√kg·m/s²");
        assert_eq!(unit_of("nothing"), "");
    }
}
