//! The ROS 2 messages a bag carries, encoded as CDR field by field in the order of
//! their Jazzy definitions ([`schemas`](super::schemas)).

use crate::record::cdr::Cdr;
use nalgebra::{Isometry3, Vector3};

/// `builtin_interfaces/Time` of `ns` nanoseconds of simulated time.
fn time(c: &mut Cdr, ns: u64) {
    c.i32((ns / 1_000_000_000) as i32).u32((ns % 1_000_000_000) as u32);
}

/// `std_msgs/Header`.
fn header(c: &mut Cdr, ns: u64, frame: &str) {
    time(c, ns);
    c.string(frame);
}

/// `geometry_msgs/Vector3` (or `Point`).
fn vector(c: &mut Cdr, v: &Vector3<f64>) {
    c.f64(v.x).f64(v.y).f64(v.z);
}

/// `geometry_msgs/Transform` (or `Pose`): translation, then the quaternion x, y, z, w.
fn transform(c: &mut Cdr, x: &Isometry3<f64>) {
    vector(c, &x.translation.vector);
    let q = x.rotation;
    c.f64(q.i).f64(q.j).f64(q.k).f64(q.w);
}

/// `rosgraph_msgs/msg/Clock`.
pub fn clock(ns: u64) -> Vec<u8> {
    let mut c = Cdr::new();
    time(&mut c, ns);
    c.finish()
}

/// `sensor_msgs/msg/JointState`: the named joints' positions (rad or m) and velocities
/// (rad/s or m/s), an empty slice for a field not given; no efforts (the simulator's
/// joint torques are not recorded).
pub fn joint_state(ns: u64, names: &[String], position: &[f64], velocity: &[f64]) -> Vec<u8> {
    let mut c = Cdr::new();
    header(&mut c, ns, "");
    c.count(names.len());
    for name in names {
        c.string(name);
    }
    c.f64s(position).f64s(velocity).f64s(&[]);
    c.finish()
}

/// One `geometry_msgs/TransformStamped`: the pose of `child` in `parent` (m).
pub struct Transform<'a> {
    /// The parent frame.
    pub parent: &'a str,
    /// The child frame.
    pub child: &'a str,
    /// The child's pose in the parent.
    pub pose: Isometry3<f64>,
}

/// `tf2_msgs/msg/TFMessage`, every transform stamped `ns`.
pub fn tf(ns: u64, transforms: &[Transform]) -> Vec<u8> {
    let mut c = Cdr::new();
    c.count(transforms.len());
    for t in transforms {
        header(&mut c, ns, t.parent);
        c.string(t.child);
        transform(&mut c, &t.pose);
    }
    c.finish()
}

/// `geometry_msgs/msg/WrenchStamped` in `frame`: force (N) and torque (N·m).
pub fn wrench(ns: u64, frame: &str, force: &Vector3<f64>, torque: &Vector3<f64>) -> Vec<u8> {
    let mut c = Cdr::new();
    header(&mut c, ns, frame);
    vector(&mut c, force);
    vector(&mut c, torque);
    c.finish()
}

/// What a `visualization_msgs/Marker` draws (its `type`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MarkerKind {
    /// `CUBE` (scale: the box's full sides).
    Cube = 1,
    /// `SPHERE` (scale: the diameters).
    Sphere = 2,
    /// `CYLINDER` along z (scale: diameters, then the length).
    Cylinder = 3,
    /// `LINE_STRIP` through `points` (scale.x: the line width).
    LineStrip = 4,
    /// `TRIANGLE_LIST`: every three `points` a triangle (scale: 1, 1, 1).
    TriangleList = 11,
}

/// One marker to add (action `ADD`).
pub struct Marker<'a> {
    /// The frame its pose is in (`world`, or a link's name).
    pub frame: &'a str,
    /// Whether it moves with its frame (a link's) rather than staying where it was drawn.
    pub frame_locked: bool,
    /// The namespace (`scene`, `path`, `robot`).
    pub ns: &'a str,
    /// Its id within the namespace.
    pub id: i32,
    /// What it draws.
    pub kind: MarkerKind,
    /// Its pose (m).
    pub pose: Isometry3<f64>,
    /// Its scale (m), as the kind says.
    pub scale: Vector3<f64>,
    /// Colour, 0–1 each.
    pub rgba: [f32; 4],
    /// The points of a line strip or a triangle list (m; empty otherwise).
    pub points: Vec<Vector3<f64>>,
}

impl<'a> Marker<'a> {
    /// A marker in `world` that stays where it is drawn.
    pub fn in_world(ns: &'a str, id: i32, kind: MarkerKind, pose: Isometry3<f64>, scale: Vector3<f64>) -> Self {
        Self { frame: "world", frame_locked: false, ns, id, kind, pose, scale, rgba: [1.0; 4], points: Vec::new() }
    }
}

/// `visualization_msgs/msg/MarkerArray`: with `clear`, a `DELETEALL` marker first (a
/// complete scene replaces the last), then each marker.
pub fn marker_array(ns: u64, clear: Option<&str>, markers: &[Marker]) -> Vec<u8> {
    let mut c = Cdr::new();
    c.count(markers.len() + usize::from(clear.is_some()));
    if let Some(namespace) = clear {
        let all = Marker {
            rgba: [0.0; 4],
            ..Marker::in_world(namespace, 0, MarkerKind::Cube, Isometry3::identity(), Vector3::zeros())
        };
        marker(&mut c, ns, &all, DELETEALL);
    }
    for m in markers {
        marker(&mut c, ns, m, ADD);
    }
    c.finish()
}

/// A marker's `action`: add (or modify) it.
const ADD: i32 = 0;
/// A marker's `action`: delete every marker of its namespace.
const DELETEALL: i32 = 3;

/// One `visualization_msgs/Marker` (type 0 with `DELETEALL`): no lifetime, no texture,
/// no mesh resource.
fn marker(c: &mut Cdr, ns: u64, m: &Marker, action: i32) {
    header(c, ns, m.frame);
    let kind = if action == DELETEALL { 0 } else { m.kind as i32 };
    c.string(m.ns).i32(m.id).i32(kind).i32(action);
    transform(c, &m.pose);
    vector(c, &m.scale);
    for x in m.rgba {
        c.f32(x);
    }
    time(c, 0); // lifetime: forever
    c.u8(u8::from(m.frame_locked));
    c.count(m.points.len());
    for p in &m.points {
        vector(c, p);
    }
    c.count(0); // colors
    c.string(""); // texture_resource
    header(c, 0, ""); // texture: sensor_msgs/CompressedImage
    c.string("").count(0);
    c.count(0); // uv_coordinates
    c.string("").string(""); // text, mesh_resource
    c.string("").count(0); // mesh_file
    c.u8(0); // mesh_use_embedded_materials
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hex(bytes: &[u8]) -> String {
        bytes.iter().map(|b| format!("{b:02x}")).collect()
    }

    /// The bytes rosbags' Jazzy typestore serialises for the same messages (alignment of
    /// the float64s after strings and int32s, empty sequences, nested types).
    #[test]
    fn messages_encode_byte_for_byte_as_rosbags_serialises_them() {
        let ns = 1_500_000_000;
        let names = ["a".to_string(), "bc".to_string()];
        assert_eq!(
            hex(&joint_state(ns, &names, &[1.0, 2.0], &[])),
            "00010000010000000065cd1d0100000000000000020000000200000061000000030000006263000002000000000000000000f03f00000000000000400000000000000000"
        );
        let points = [Vector3::new(0.1, 0.2, 0.3), Vector3::new(0.4, 0.5, 0.6)];
        let markers = [
            Marker {
                rgba: [1.0, 0.0, 0.0, 1.0],
                ..Marker::in_world(
                    "scene",
                    1,
                    MarkerKind::Cube,
                    Isometry3::translation(1.0, 2.0, 3.0),
                    Vector3::repeat(1.0),
                )
            },
            Marker {
                rgba: [0.2, 0.6, 1.0, 1.0],
                points: points.to_vec(),
                ..Marker::in_world(
                    "path",
                    0,
                    MarkerKind::LineStrip,
                    Isometry3::identity(),
                    Vector3::new(0.005, 0.0, 0.0),
                )
            },
        ];
        // A DELETEALL, a cube and a line strip of two points.
        let expected = concat!(
            "0001000003000000010000000065cd1d06000000776f726c64000000060000007363656e650000000000000000000000",
            "030000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000000",
            "00000000000000000000f03f000000000000000000000000000000000000000000000000000000000000000000000000",
            "000000000000000000000000000000000000000000000000010000000000000000000000000000000100000000000000",
            "010000000000000000000000000000000100000000000000010000000000000001000000000000000000000000000000",
            "010000000065cd1d06000000776f726c64000000060000007363656e6500000001000000010000000000000000000000",
            "0000f03f0000000000000040000000000000084000000000000000000000000000000000000000000000000000000000",
            "0000f03f000000000000f03f000000000000f03f000000000000f03f0000803f00000000000000000000803f00000000",
            "000000000000000000000000000000000100000000000000000000000000000001000000000000000100000000000000",
            "00000000000000000100000000000000010000000000000001000000000000000000000000000000010000000065cd1d",
            "06000000776f726c64000000050000007061746800000000000000000400000000000000000000000000000000000000",
            "000000000000000000000000000000000000000000000000000000000000000000000000000000000000f03f7b14ae47",
            "e17a743f00000000000000000000000000000000cdcc4c3e9a99193f0000803f0000803f000000000000000000000000",
            "020000009a9999999999b93f9a9999999999c93f333333333333d33f9a9999999999d93f000000000000e03f33333333",
            "3333e33f0000000001000000000000000000000000000000010000000000000001000000000000000000000000000000",
            "0100000000000000010000000000000001000000000000000000000000",
        );
        assert_eq!(hex(&marker_array(ns, Some("scene"), &markers)), expected);
    }
}
