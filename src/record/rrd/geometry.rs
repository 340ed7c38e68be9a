//! One solid (a URDF visual or a scene object) as a Rerun archetype.

use crate::model::{Geometry, TriangleMesh};
use ::rerun::{
    Boxes3D, Capsules3D, Color, Cylinders3D, Ellipsoids3D, EntityPath, FillMode, Mesh3D, RecordingStream,
    RecordingStreamResult, Transform3D,
};
use nalgebra::Isometry3;

/// A colour from 0–1 RGBA.
pub(super) fn color(rgba: [f32; 4]) -> Color {
    let byte = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    Color::from_unmultiplied_rgba(byte(rgba[0]), byte(rgba[1]), byte(rgba[2]), byte(rgba[3]))
}

/// An isometry as a Rerun transform (f32).
pub(super) fn transform(pose: &Isometry3<f64>) -> Transform3D {
    let t = pose.translation.vector;
    let q = pose.rotation;
    Transform3D::from_translation_rotation(
        [t.x as f32, t.y as f32, t.z as f32],
        ::rerun::Quaternion::from_xyzw([q.i as f32, q.j as f32, q.k as f32, q.w as f32]),
    )
}

/// Logs `geometry` in colour `rgba` at `path`, in the entity's own frame (a box, sphere
/// or cylinder centred at its origin, a capsule along z centred too, a mesh as it is),
/// static or at the stream's current time. A mesh whose data the recording lacks is
/// skipped (`false`).
pub(super) fn log_solid(
    rec: &RecordingStream,
    path: &EntityPath,
    geometry: &Geometry,
    rgba: [f32; 4],
    is_static: bool,
) -> RecordingStreamResult<bool> {
    let c = color(rgba);
    let log = |archetype: &dyn ::rerun::AsComponents| {
        if is_static { rec.log_static(path.clone(), archetype) } else { rec.log(path.clone(), archetype) }
    };
    match geometry {
        Geometry::Box { half_extents: h } => log(&Boxes3D::from_half_sizes([(h.x as f32, h.y as f32, h.z as f32)])
            .with_colors([c])
            .with_fill_mode(FillMode::Solid))?,
        Geometry::Sphere { radius } => {
            log(&Ellipsoids3D::from_radii([*radius as f32]).with_colors([c]).with_fill_mode(FillMode::Solid))?
        }
        Geometry::Cylinder { radius, length } => {
            log(&Cylinders3D::from_lengths_and_radii([*length as f32], [*radius as f32])
                .with_colors([c])
                .with_fill_mode(FillMode::Solid))?
        }
        Geometry::Capsule { radius, length } => {
            log(&Capsules3D::from_lengths_and_radii([*length as f32], [*radius as f32])
                .with_translations([(0.0, 0.0, -0.5 * *length as f32)])
                .with_colors([c]))?
        }
        Geometry::Mesh { mesh: Some(mesh), .. } => log(&mesh3d(mesh).with_albedo_factor(c.0))?,
        Geometry::Mesh { mesh: None, .. } => return Ok(false),
    }
    Ok(true)
}

/// A triangle mesh with area-weighted vertex normals, for shading.
fn mesh3d(mesh: &TriangleMesh) -> Mesh3D {
    let v = &mesh.vertices;
    let mut normals = vec![[0.0f32; 3]; v.len()];
    for t in &mesh.triangles {
        let [a, b, c] = t.map(|i| nalgebra::Vector3::from(v[i as usize]));
        let n = (b - a).cross(&(c - a)); // its length is twice the area
        for &i in t {
            let m = &mut normals[i as usize];
            m[0] += n.x;
            m[1] += n.y;
            m[2] += n.z;
        }
    }
    for n in &mut normals {
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        if len > 0.0 {
            n.iter_mut().for_each(|x| *x /= len);
        }
    }
    Mesh3D::new(v.iter().copied()).with_triangle_indices(mesh.triangles.iter().copied()).with_vertex_normals(normals)
}
