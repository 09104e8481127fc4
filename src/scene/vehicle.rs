//! A vehicle drawn from its state: a box for the body, moving along x with
//! the vehicle and in bounce and pitch about its rest pose, a wheel on the
//! drawn road under each contact, and an arrow per contact force.
//!
//! Which dofs are the body's is read from the dof names the presets give:
//! `bounce` (rigid bar, truck, half car) or `body` (quarter car) for the
//! vertical translation [m], `pitch` [rad, nose up] for the rotation. A
//! vehicle without them (a moving force, a custom model) rides at the mean
//! drawn deck height under its contacts, level.

use std::ops::Range;

use crate::record::proto::foxglove::{Pose, Quaternion, Vector3};
use crate::solver::problem::{Snapshot, VehicleRun};

/// Body length over the longest contact lever arm (the box covers every contact).
const LENGTH_OVER_ARM: f64 = 2.3;
/// Body length of a single-contact vehicle, as a fraction of the deck length.
const POINT_VEHICLE_FRACTION: f64 = 0.05;

/// How one vehicle is drawn, fixed for a run.
#[derive(Clone, Debug)]
pub(super) struct VehicleGlyph {
    /// Its dofs in `Snapshot::z`.
    pub dofs: Range<usize>,
    /// Its contacts in `Snapshot::contact_*`.
    pub contacts: Range<usize>,
    /// Local index of the body's vertical translation dof, if any.
    bounce: Option<usize>,
    /// Local index of the body's pitch dof, if any.
    pitch: Option<usize>,
    /// Bounce and pitch at static equilibrium on flat rigid ground [m, rad]:
    /// the drawn motion is measured from them (the static sag is not drawn).
    rest: (f64, f64),
    /// Position x [m] at t = 0 and signed speed [m/s].
    start: f64,
    velocity: f64,
    /// Direction of travel, ±1.
    direction: f64,
    /// Path y [m].
    lane: f64,
    /// Box size (length, width, height) [m].
    pub size: (f64, f64, f64),
    /// Wheel radius [m].
    pub wheel_radius: f64,
    /// Height of the box centre above the road at rest [m].
    pub rest_height: f64,
}

impl VehicleGlyph {
    pub fn new(
        run: &VehicleRun,
        dofs: Range<usize>,
        contacts: Range<usize>,
        deck_length: f64,
        lane_width: f64,
    ) -> Self {
        let v = &run.vehicle;
        let find = |names: &[&str]| v.dof_names.iter().position(|n| names.contains(&n.as_str()));
        let bounce = find(&["bounce", "body"]);
        let pitch = find(&["pitch"]);
        let z0 = v.static_equilibrium(&vec![0.0; v.contacts.len()]);
        let at = |i: Option<usize>| i.and_then(|i| z0.get(i).copied()).unwrap_or(0.0);
        let size = box_size(run, deck_length, lane_width);
        let height = size.2;
        let wheel_radius = 0.12 * height;
        Self {
            dofs,
            contacts,
            bounce,
            pitch,
            rest: (at(bounce), at(pitch)),
            start: run.start,
            velocity: run.velocity,
            direction: run.direction(),
            lane: run.lane,
            size,
            wheel_radius,
            // Wheels, a suspension gap of a quarter of the box height, the box.
            rest_height: 2.0 * wheel_radius + 0.25 * height + 0.5 * height,
        }
    }

    /// Pose of the body (the box centre, at the vehicle's reference point) in
    /// the bridge frame, vertical motion drawn × `scale`:
    /// x = start + v t, y = lane, z = rest_height + N (z_b − z_b,rest)
    /// (or N · mean w_i without a bounce dof), and a rotation about +y by
    /// −direction · N (θ − θ_rest), so that nose up lifts the front.
    pub fn body_pose(&self, snap: &Snapshot, scale: f64) -> Pose {
        let z = &snap.z[self.dofs.clone()];
        let lift = match self.bounce {
            Some(b) => z.get(b).map_or(0.0, |zb| zb - self.rest.0),
            None => {
                let w = &snap.deck_displacement[self.contacts.clone()];
                w.iter().sum::<f64>() / (w.len().max(1) as f64)
            }
        };
        let pitch = self
            .pitch
            .and_then(|p| z.get(p))
            .map_or(0.0, |th| th - self.rest.1);
        let angle = -self.direction * scale * pitch;
        Pose {
            position: Some(Vector3 {
                x: self.start + self.velocity * snap.time,
                y: self.lane,
                z: self.rest_height + scale * lift,
            }),
            orientation: Some(about_y(angle)),
        }
    }
}

/// Box size (length, width, height) [m] of a vehicle on a deck of length
/// `deck_length` [m] with a drawn lane `lane_width` [m] wide: long enough to
/// cover every contact, 0.35 of that high.
pub(super) fn box_size(run: &VehicleRun, deck_length: f64, lane_width: f64) -> (f64, f64, f64) {
    let arm = run
        .vehicle
        .contacts
        .iter()
        .fold(0.0f64, |m, c| m.max(c.offset.abs()));
    let length = if arm > 0.0 {
        LENGTH_OVER_ARM * arm
    } else {
        POINT_VEHICLE_FRACTION * deck_length
    };
    (length, 0.6 * lane_width, 0.35 * length)
}

/// Unit quaternion of a rotation by `angle` [rad] about +y.
pub(super) fn about_y(angle: f64) -> Quaternion {
    let (s, c) = (0.5 * angle).sin_cos();
    Quaternion {
        x: 0.0,
        y: s,
        z: 0.0,
        w: c,
    }
}

/// Unit quaternion of a rotation by `angle` [rad] about +x.
pub(super) fn about_x(angle: f64) -> Quaternion {
    let (s, c) = (0.5 * angle).sin_cos();
    Quaternion {
        x: s,
        y: 0.0,
        z: 0.0,
        w: c,
    }
}
