//! A vehicle drawn from its state: a box for the body, moving along x with
//! the vehicle and in bounce, pitch and roll about its rest pose, a wheel on the
//! drawn road under each contact, and an arrow per contact force.
//!
//! Which dofs are the body's is read from the dof names the presets give:
//! `bounce` (rigid bar, truck, half car) or `body` (quarter car) for the
//! vertical translation \[m\], `pitch` [rad, nose up] and `roll` [rad, left
//! side up] (the 7-dof car) for the rotations. A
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
    /// Local index of the body's roll dof, if any.
    roll: Option<usize>,
    /// Bounce, pitch and roll at static equilibrium on flat rigid ground
    /// \[m, rad, rad\]: the drawn motion is measured from them (the static
    /// sag is not drawn).
    rest: (f64, f64, f64),
    /// Position x \[m\] at t = 0 and signed speed [m/s].
    start: f64,
    velocity: f64,
    /// Direction of travel, ±1.
    direction: f64,
    /// Path y \[m\].
    lane: f64,
    /// Box size (length, width, height) \[m\].
    pub size: (f64, f64, f64),
    /// Wheel radius \[m\].
    pub wheel_radius: f64,
    /// Height of the box centre above the road at rest \[m\].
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
        let roll = find(&["roll"]);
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
            roll,
            rest: (at(bounce), at(pitch), at(roll)),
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
        let roll = self
            .roll
            .and_then(|r| z.get(r))
            .map_or(0.0, |phi| phi - self.rest.2);
        // The vehicle's left is +y travelling towards +x: left side up is a
        // positive rotation about +x then, a negative one travelling back.
        let roll_angle = self.direction * scale * roll;
        Pose {
            position: Some(Vector3 {
                x: self.start + self.velocity * snap.time,
                y: self.lane,
                z: self.rest_height + scale * lift,
            }),
            orientation: Some(compose(about_y(angle), about_x(roll_angle))),
        }
    }
}

/// Box size (length, width, height) \[m\] of a vehicle on a deck of length
/// `deck_length` \[m\] with a drawn lane `lane_width` \[m\] wide: long enough to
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

/// Unit quaternion of a rotation by `angle` \[rad\] about +y.
pub(super) fn about_y(angle: f64) -> Quaternion {
    let (s, c) = (0.5 * angle).sin_cos();
    Quaternion {
        x: 0.0,
        y: s,
        z: 0.0,
        w: c,
    }
}

impl VehicleGlyph {
    /// Orientation of the vehicle's frame (`/tf`) for the body pose `pose`:
    /// the body's, turned 180° about its own z when the vehicle travels
    /// towards −x, so the frame's +x is the direction of travel.
    pub fn frame_orientation(&self, pose: &Pose) -> Quaternion {
        let q = pose.orientation.unwrap_or(Quaternion {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 1.0,
        });
        if self.direction < 0.0 {
            compose(
                q,
                Quaternion {
                    x: 0.0,
                    y: 0.0,
                    z: 1.0,
                    w: 0.0,
                },
            )
        } else {
            q
        }
    }
}

/// The rotation `a` after `b` (Hamilton product a b): pitch of the rolled body.
fn compose(a: Quaternion, b: Quaternion) -> Quaternion {
    Quaternion {
        w: a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z,
        x: a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
        y: a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
        z: a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w,
    }
}

/// Unit quaternion of a rotation by `angle` \[rad\] about +x.
pub(super) fn about_x(angle: f64) -> Quaternion {
    let (s, c) = (0.5 * angle).sin_cos();
    Quaternion {
        x: s,
        y: 0.0,
        z: 0.0,
        w: c,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// R(q) v.
    fn rotate(q: Quaternion, v: [f64; 3]) -> [f64; 3] {
        let p = Quaternion {
            x: v[0],
            y: v[1],
            z: v[2],
            w: 0.0,
        };
        let conj = Quaternion {
            x: -q.x,
            y: -q.y,
            z: -q.z,
            w: q.w,
        };
        let r = compose(compose(q, p), conj);
        [r.x, r.y, r.z]
    }

    #[test]
    fn roll_lifts_the_left_side_and_pitch_then_tilts_it() {
        // Roll alone by +0.1 rad about +x: the left side (+y) goes up by sin 0.1.
        let left = rotate(about_x(0.1), [0.0, 1.0, 0.0]);
        assert!((left[2] - 0.1f64.sin()).abs() < 1e-15);
        // Pitch after roll = R_y(a) R_x(b), checked on both axes.
        let (a, b) = (0.2f64, 0.1f64);
        let q = compose(about_y(a), about_x(b));
        let x = rotate(q, [1.0, 0.0, 0.0]);
        let y = rotate(q, [0.0, 1.0, 0.0]);
        let want_x = [a.cos(), 0.0, -a.sin()];
        let want_y = [a.sin() * b.sin(), b.cos(), a.cos() * b.sin()];
        for k in 0..3 {
            assert!((x[k] - want_x[k]).abs() < 1e-15, "x {x:?}");
            assert!((y[k] - want_y[k]).abs() < 1e-15, "y {y:?}");
        }
    }
}
