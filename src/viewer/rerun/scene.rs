//! The 3-D scene in Rerun: each entity of a `foxglove.SceneUpdate` (the very
//! messages `/scene` carries, built by [`crate::scene`]) becomes archetypes
//! under `<prefix>scene/<entity id>`: triangle lists → `Mesh3D`, line strips
//! → `LineStrips3D`, cubes → `Boxes3D`, cylinders → `Cylinders3D`, arrows →
//! `Arrows3D`, texts → labelled `Points3D`. One drawing serves both viewers,
//! so the deformation scale stated in Foxglove is the one stated in Rerun.
//!
//! Poses are applied here (Rerun gets positions in the bridge frame);
//! Foxglove's colours are 0–1 floats, Rerun's 0–255 bytes.

use super::{write_error, RerunError};
use crate::record::proto::foxglove::{
    line_primitive, Color, Point3, Pose, Quaternion, SceneEntity, SceneUpdate, Vector3,
};
use ::rerun::{
    components::Radius, Arrows3D, Boxes3D, Cylinders3D, LineStrips3D, Mesh3D, Points3D,
    RecordingStream,
};

/// Logs every entity of `update` at the stream's current time.
///
/// # Errors
/// [`RerunError::Write`].
pub fn log_scene(
    rec: &RecordingStream,
    target: &str,
    prefix: &str,
    update: &SceneUpdate,
) -> Result<(), RerunError> {
    for entity in &update.entities {
        log_entity(rec, target, prefix, entity)?;
    }
    Ok(())
}

fn log_entity(
    rec: &RecordingStream,
    target: &str,
    prefix: &str,
    e: &SceneEntity,
) -> Result<(), RerunError> {
    let base = format!("{prefix}scene/{}", e.id);
    let err = |e| write_error(target, e);
    for (k, tri) in e.triangles.iter().enumerate() {
        let positions: Vec<[f32; 3]> = tri.points.iter().map(|p| placed(&tri.pose, p)).collect();
        let indices: Vec<[u32; 3]> = tri
            .indices
            .chunks_exact(3)
            .map(|t| [t[0], t[1], t[2]])
            .collect();
        let mut mesh = Mesh3D::new(positions).with_triangle_indices(indices);
        if let Some(c) = &tri.color {
            mesh = mesh.with_albedo_factor(rgba(c));
        }
        rec.log(indexed(&base, "mesh", k), &mesh).map_err(err)?;
    }
    if !e.lines.is_empty() {
        let mut strips: Vec<Vec<[f32; 3]>> = Vec::new();
        let (mut colors, mut radii) = (Vec::new(), Vec::new());
        for line in &e.lines {
            let points: Vec<[f32; 3]> = line.points.iter().map(|p| placed(&line.pose, p)).collect();
            let pieces: Vec<Vec<[f32; 3]>> = match line.r#type() {
                line_primitive::Type::LineList => {
                    points.chunks_exact(2).map(<[_]>::to_vec).collect()
                }
                line_primitive::Type::LineLoop => {
                    let mut closed = points.clone();
                    if let Some(first) = points.first() {
                        closed.push(*first);
                    }
                    vec![closed]
                }
                line_primitive::Type::LineStrip => vec![points],
            };
            let radius = if line.scale_invariant {
                Radius::new_ui_points(0.5 * line.thickness as f32)
            } else {
                Radius::new_scene_units(0.5 * line.thickness as f32)
            };
            for piece in pieces {
                strips.push(piece);
                colors.push(line.color.as_ref().map_or([255; 4], rgba));
                radii.push(radius);
            }
        }
        rec.log(
            format!("{base}/lines"),
            &LineStrips3D::new(strips)
                .with_colors(colors)
                .with_radii(radii),
        )
        .map_err(err)?;
    }
    if !e.cubes.is_empty() {
        let centers: Vec<[f32; 3]> = e.cubes.iter().map(|c| origin(&c.pose)).collect();
        let sizes: Vec<[f32; 3]> = e.cubes.iter().map(|c| vec3(&c.size)).collect();
        let quats: Vec<::rerun::Quaternion> =
            e.cubes.iter().map(|c| orientation(&c.pose)).collect();
        let colors: Vec<[u8; 4]> = e
            .cubes
            .iter()
            .map(|c| c.color.as_ref().map_or([255; 4], rgba))
            .collect();
        rec.log(
            format!("{base}/boxes"),
            &Boxes3D::from_centers_and_sizes(centers, sizes)
                .with_quaternions(quats)
                .with_colors(colors),
        )
        .map_err(err)?;
    }
    if !e.cylinders.is_empty() {
        let lengths: Vec<f32> = e.cylinders.iter().map(|c| vec3(&c.size)[2]).collect();
        let radii: Vec<f32> = e.cylinders.iter().map(|c| 0.5 * vec3(&c.size)[0]).collect();
        let centers: Vec<[f32; 3]> = e.cylinders.iter().map(|c| origin(&c.pose)).collect();
        let quats: Vec<::rerun::Quaternion> =
            e.cylinders.iter().map(|c| orientation(&c.pose)).collect();
        let colors: Vec<[u8; 4]> = e
            .cylinders
            .iter()
            .map(|c| c.color.as_ref().map_or([255; 4], rgba))
            .collect();
        rec.log(
            format!("{base}/cylinders"),
            &Cylinders3D::from_lengths_and_radii(lengths, radii)
                .with_centers(centers)
                .with_quaternions(quats)
                .with_colors(colors),
        )
        .map_err(err)?;
    }
    if !e.arrows.is_empty() {
        let origins: Vec<[f32; 3]> = e.arrows.iter().map(|a| origin(&a.pose)).collect();
        // A Foxglove arrow points along its pose's +x, shaft then head.
        let vectors: Vec<[f32; 3]> = e
            .arrows
            .iter()
            .map(|a| {
                let d = rotate(&a.pose, [a.shaft_length + a.head_length, 0.0, 0.0]);
                [d[0] as f32, d[1] as f32, d[2] as f32]
            })
            .collect();
        let radii: Vec<Radius> = e
            .arrows
            .iter()
            .map(|a| Radius::new_scene_units(0.5 * a.shaft_diameter as f32))
            .collect();
        let colors: Vec<[u8; 4]> = e
            .arrows
            .iter()
            .map(|a| a.color.as_ref().map_or([255; 4], rgba))
            .collect();
        rec.log(
            format!("{base}/arrows"),
            &Arrows3D::from_vectors(vectors)
                .with_origins(origins)
                .with_radii(radii)
                .with_colors(colors),
        )
        .map_err(err)?;
    }
    if !e.texts.is_empty() {
        let at: Vec<[f32; 3]> = e.texts.iter().map(|t| origin(&t.pose)).collect();
        let labels: Vec<String> = e.texts.iter().map(|t| t.text.clone()).collect();
        rec.log(
            format!("{base}/labels"),
            &Points3D::new(at)
                .with_labels(labels)
                .with_show_labels(true)
                .with_radii([Radius::new_ui_points(2.0)]),
        )
        .map_err(err)?;
    }
    Ok(())
}

fn indexed(base: &str, name: &str, k: usize) -> String {
    if k == 0 {
        format!("{base}/{name}")
    } else {
        format!("{base}/{name}_{k}")
    }
}

fn rgba(c: &Color) -> [u8; 4] {
    let byte = |v: f64| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    [byte(c.r), byte(c.g), byte(c.b), byte(c.a)]
}

fn vec3(v: &Option<Vector3>) -> [f32; 3] {
    v.as_ref()
        .map_or([0.0; 3], |v| [v.x as f32, v.y as f32, v.z as f32])
}

fn origin(pose: &Option<Pose>) -> [f32; 3] {
    vec3(&pose.as_ref().and_then(|p| p.position))
}

fn quaternion(pose: &Option<Pose>) -> Quaternion {
    pose.as_ref()
        .and_then(|p| p.orientation)
        .unwrap_or(Quaternion {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 1.0,
        })
}

fn orientation(pose: &Option<Pose>) -> ::rerun::Quaternion {
    let q = quaternion(pose);
    ::rerun::Quaternion::from_xyzw([q.x as f32, q.y as f32, q.z as f32, q.w as f32])
}

/// R(q) v for the pose's orientation.
fn rotate(pose: &Option<Pose>, v: [f64; 3]) -> [f64; 3] {
    let q = quaternion(pose);
    let (x, y, z, w) = (q.x, q.y, q.z, q.w);
    // t = 2 q_v × v; v' = v + w t + q_v × t
    let t = [
        2.0 * (y * v[2] - z * v[1]),
        2.0 * (z * v[0] - x * v[2]),
        2.0 * (x * v[1] - y * v[0]),
    ];
    [
        v[0] + w * t[0] + (y * t[2] - z * t[1]),
        v[1] + w * t[1] + (z * t[0] - x * t[2]),
        v[2] + w * t[2] + (x * t[1] - y * t[0]),
    ]
}

/// A primitive's point in the bridge frame: pose position + R p.
fn placed(pose: &Option<Pose>, p: &Point3) -> [f32; 3] {
    let r = rotate(pose, [p.x, p.y, p.z]);
    let o = origin(pose);
    [o[0] + r[0] as f32, o[1] + r[1] as f32, o[2] + r[2] as f32]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rotation_turns_x_into_the_quaternion_axis() {
        // 90° about z: x → y.
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let pose = Some(Pose {
            position: None,
            orientation: Some(Quaternion {
                x: 0.0,
                y: 0.0,
                z: h,
                w: h,
            }),
        });
        let r = rotate(&pose, [1.0, 0.0, 0.0]);
        assert!((r[0]).abs() < 1e-15 && (r[1] - 1.0).abs() < 1e-15 && r[2].abs() < 1e-15);
        assert_eq!(
            rgba(&Color {
                r: 1.0,
                g: 0.5,
                b: 0.0,
                a: 1.0
            }),
            [255, 128, 0, 255]
        );
    }
}
