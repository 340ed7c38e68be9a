//! nalgebra / scene types → foxglove message types.

use crate::model::Geometry;
use crate::scene::SceneObject;
use foxglove::messages::{
    Color, CubePrimitive, CylinderPrimitive, ModelPrimitive, Pose, Quaternion, SceneEntity, SceneUpdate,
    SpherePrimitive, Timestamp, Vector3,
};
use nalgebra::{Isometry3, UnitQuaternion};

/// Simulated time (s, ≥ 0) → nanoseconds for MCAP log times.
pub fn nanos(t: f64) -> u64 {
    (t.max(0.0) * 1e9).round() as u64
}

/// Simulated time (s) → protobuf timestamp.
pub fn timestamp(t: f64) -> Timestamp {
    let ns = nanos(t);
    Timestamp::new((ns / 1_000_000_000) as u32, (ns % 1_000_000_000) as u32)
}

/// A vector (m).
pub fn vector(v: &nalgebra::Vector3<f64>) -> Vector3 {
    Vector3 { x: v.x, y: v.y, z: v.z }
}

/// A unit quaternion.
pub fn quaternion(q: &UnitQuaternion<f64>) -> Quaternion {
    Quaternion { x: q.i, y: q.j, z: q.k, w: q.w }
}

/// A pose.
pub fn pose(iso: &Isometry3<f64>) -> Pose {
    Pose { position: Some(vector(&iso.translation.vector)), orientation: Some(quaternion(&iso.rotation)) }
}

/// A colour, 0–1 each.
pub fn color(rgba: [f32; 4]) -> Color {
    Color { r: rgba[0] as f64, g: rgba[1] as f64, b: rgba[2] as f64, a: rgba[3] as f64 }
}

/// A scene object as a foxglove scene entity in the `world` frame, with a stable id.
pub fn entity(object: &SceneObject, t: f64) -> SceneEntity {
    let mut e = SceneEntity {
        timestamp: Some(timestamp(t)),
        frame_id: "world".into(),
        id: object.id.clone(),
        ..Default::default()
    };
    add_shape(&mut e, &object.pose, &object.geometry, object.rgba);
    e
}

/// One solid of a drawn shape, how both recording profiles draw it ([`solids`]).
#[derive(Debug, Clone, Copy)]
pub(crate) enum Solid<'a> {
    /// A box: its pose and full sides (m).
    Cube(Isometry3<f64>, nalgebra::Vector3<f64>),
    /// A sphere: its pose and diameter (m).
    Sphere(Isometry3<f64>, f64),
    /// A cylinder along its z: its pose, diameter and length (m).
    Cylinder(Isometry3<f64>, f64, f64),
    /// A mesh: its pose and its (scaled) triangles.
    Mesh(Isometry3<f64>, &'a crate::model::TriangleMesh),
}

/// The solids that draw `geometry` at `at`: boxes, spheres, cylinders and meshes as
/// themselves, a capsule as its cylinder and two end spheres, nothing for a mesh whose
/// triangles were not read.
pub(crate) fn solids<'a>(at: &Isometry3<f64>, geometry: &'a Geometry) -> impl Iterator<Item = Solid<'a>> + use<'a> {
    let [a, b, c] = match geometry {
        Geometry::Box { half_extents } => [Some(Solid::Cube(*at, half_extents * 2.0)), None, None],
        Geometry::Sphere { radius } => [Some(Solid::Sphere(*at, 2.0 * radius)), None, None],
        Geometry::Cylinder { radius, length } => [Some(Solid::Cylinder(*at, 2.0 * radius, *length)), None, None],
        Geometry::Capsule { radius, length } => {
            let end =
                |side: f64| Solid::Sphere(at * nalgebra::Translation3::new(0.0, 0.0, side * length), 2.0 * radius);
            [Some(Solid::Cylinder(*at, 2.0 * radius, *length)), Some(end(-0.5)), Some(end(0.5))]
        }
        Geometry::Mesh { mesh: Some(mesh), .. } => [Some(Solid::Mesh(*at, mesh)), None, None],
        Geometry::Mesh { mesh: None, .. } => [None, None, None],
    };
    [a, b, c].into_iter().flatten()
}

/// Adds `geometry` at `at` (in the entity's frame) to `e`, its [`solids`] as primitives:
/// a mesh as a `ModelPrimitive` carrying its binary STL.
pub fn add_shape(e: &mut SceneEntity, at: &Isometry3<f64>, geometry: &Geometry, rgba: [f32; 4]) {
    let c = Some(color(rgba));
    for solid in solids(at, geometry) {
        match solid {
            Solid::Cube(at, size) => {
                e.cubes.push(CubePrimitive { pose: Some(pose(&at)), size: Some(vector(&size)), color: c })
            }
            Solid::Sphere(at, d) => e.spheres.push(SpherePrimitive {
                pose: Some(pose(&at)),
                size: Some(Vector3 { x: d, y: d, z: d }),
                color: c,
            }),
            Solid::Cylinder(at, d, length) => e.cylinders.push(CylinderPrimitive {
                pose: Some(pose(&at)),
                size: Some(Vector3 { x: d, y: d, z: length }),
                bottom_scale: 1.0,
                top_scale: 1.0,
                color: c,
            }),
            Solid::Mesh(at, mesh) => e.models.push(ModelPrimitive {
                pose: Some(pose(&at)),
                scale: Some(Vector3 { x: 1.0, y: 1.0, z: 1.0 }),
                color: c,
                override_color: true,
                url: String::new(),
                media_type: "model/stl".into(),
                data: mesh.stl(),
            }),
        }
    }
}

/// The robot's visuals as one entity per link that has any (id and frame the link's
/// name, locked to that frame, so `/tf` moves it), at t = 0.
pub fn robot_update(model: &crate::RobotModel) -> SceneUpdate {
    let entities = model
        .links()
        .iter()
        .filter(|link| !link.visuals.is_empty())
        .map(|link| {
            let mut e = SceneEntity {
                timestamp: Some(timestamp(0.0)),
                frame_id: link.name.clone(),
                id: link.name.clone(),
                frame_locked: true,
                ..Default::default()
            };
            for v in &link.visuals {
                add_shape(&mut e, &v.origin, &v.geometry, v.rgba);
            }
            e
        })
        .collect();
    SceneUpdate { deletions: vec![], entities }
}
