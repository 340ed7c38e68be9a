//! Recordings for ROS 2 tools: [`export_ros2`] writes a recording as a rosbag2
//! directory that `ros2 bag info`, `ros2 bag play`, RViz, rosbags and
//! `mcap-ros2-support` read, with ROS 2 Jazzy's own message types.
//!
//! Topics (all stamped in simulated time from 0, which `/clock` publishes):
//! - `/clock` (`rosgraph_msgs/msg/Clock`) and `/joint_states` (`sensor_msgs/msg/JointState`:
//!   position and velocity of every joint) at every recorded state;
//! - `/joint_commands` (`sensor_msgs/msg/JointState`, velocity only): the command in force;
//! - `/tf` (`tf2_msgs/msg/TFMessage`): every moving joint's parent→child transform at
//!   every state, and `/tf_static`, latched, world→root and every fixed joint, so the
//!   bag stands alone without robot_state_publisher;
//! - `/robot_description` (`std_msgs/msg/String`, latched): the URDF, and `/robot`
//!   (`visualization_msgs/msg/MarkerArray`, latched): the robot's visuals, each locked
//!   to its link's frame, meshes as triangle lists from the recording's own meshes, so
//!   RViz draws the robot without the URDF's `package://` files;
//! - `/scene` (`visualization_msgs/msg/MarkerArray`): table, target, obstacles and the
//!   task's tolerance around its target or goal (a translucent sphere), complete at
//!   each publication (a `DELETEALL` first), and `/ee/path`: the
//!   hand's path as a line strip, with the cadence of the recording's own;
//! - `/contact_wrench` (`geometry_msgs/msg/WrenchStamped`, `world`): the total wrench the
//!   scene applies to the robot, about the world origin, at every contact publication.
//!
//! The MCAP also keeps the recording's metadata records (header, summary) and its robot
//! attachments, so `reachlab inspect` reads the bag's file like a recording.

mod bag;
mod messages;
mod schemas;

pub use bag::{BagWriter, Durability, Topic};
pub use schemas::{definition, schema_name, type_hash};

use super::cdr::string_message;
use super::convert::{Solid, nanos, solids};
use super::format::{
    CLOCK_TOPIC, CONTACT_WRENCH_TOPIC, HAND_PATH_TOPIC, JOINT_COMMANDS_TOPIC, JOINT_STATES_TOPIC,
    MESH_ATTACHMENT_PREFIX, ROBOT_DESCRIPTION_TOPIC, ROBOT_TOPIC, SCENE_TOPIC, TF_STATIC_TOPIC, TF_TOPIC,
    URDF_ATTACHMENT,
};
use super::hand::PathCadence;
use super::reader::bag_file;
use super::recorded::RecordedEpisode;
use crate::error::Result;
use messages::{Marker, MarkerKind, Transform};
use nalgebra::{Isometry3, Vector3};
use std::path::{Path, PathBuf};

/// Every topic a bag has, with its type and durability.
pub const ROS2_TOPICS: &[Topic] = &[
    Topic { name: CLOCK_TOPIC, ty: "rosgraph_msgs/Clock", durability: Durability::Volatile },
    Topic { name: JOINT_STATES_TOPIC, ty: "sensor_msgs/JointState", durability: Durability::Volatile },
    Topic { name: JOINT_COMMANDS_TOPIC, ty: "sensor_msgs/JointState", durability: Durability::Volatile },
    Topic { name: TF_TOPIC, ty: "tf2_msgs/TFMessage", durability: Durability::Volatile },
    Topic { name: TF_STATIC_TOPIC, ty: "tf2_msgs/TFMessage", durability: Durability::TransientLocal },
    Topic { name: ROBOT_DESCRIPTION_TOPIC, ty: "std_msgs/String", durability: Durability::TransientLocal },
    Topic { name: ROBOT_TOPIC, ty: "visualization_msgs/MarkerArray", durability: Durability::TransientLocal },
    Topic { name: SCENE_TOPIC, ty: "visualization_msgs/MarkerArray", durability: Durability::Volatile },
    Topic { name: HAND_PATH_TOPIC, ty: "visualization_msgs/MarkerArray", durability: Durability::Volatile },
    Topic { name: CONTACT_WRENCH_TOPIC, ty: "geometry_msgs/WrenchStamped", durability: Durability::Volatile },
];

/// What [`export_ros2`] wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct Ros2Bag {
    /// The bag's directory.
    pub dir: PathBuf,
    /// Its MCAP file.
    pub file: PathBuf,
    /// Messages written, over every topic.
    pub messages: u64,
}

/// Writes the recording `source` as the rosbag2 directory `dir` (which must not exist).
pub fn export_ros2(source: &Path, dir: &Path) -> Result<Ros2Bag> {
    let episode = RecordedEpisode::load(source)?;
    let (model, robot) = (&episode.model, &episode.robot);
    let mut bag = BagWriter::create(dir, ROS2_TOPICS)?;
    let names: Vec<String> = model.joint_names().map(String::from).collect();
    let link = |i: usize| model.links()[i].name.as_str();

    if let Some(urdf) = &robot.urdf {
        bag.write(ROBOT_DESCRIPTION_TOPIC, 0, &string_message(&String::from_utf8_lossy(urdf)))?;
        bag.attach(URDF_ATTACHMENT, "application/xml", urdf)?;
    }
    for (key, bytes) in &robot.meshes {
        bag.attach(&format!("{MESH_ATTACHMENT_PREFIX}{key}"), "application/octet-stream", bytes)?;
    }
    let mut fixed = vec![Transform { parent: "world", child: link(0), pose: model.roles().base }];
    fixed.extend(model.joints().iter().filter(|j| j.dof.is_none()).map(|j| Transform {
        parent: link(j.parent.0),
        child: link(j.child.0),
        pose: j.origin,
    }));
    bag.write(TF_STATIC_TOPIC, 0, &messages::tf(0, &fixed))?;
    bag.write(ROBOT_TOPIC, 0, &robot_markers(model))?;

    let (mut scene, mut contacts) = (episode.scene.iter().peekable(), episode.contacts.iter().peekable());
    // The task's tolerance (m) around its target or goal, if it has one.
    let tolerance = episode.header().get("task.tolerance").and_then(|t| t.parse::<f64>().ok()).filter(|t| *t > 0.0);
    // The scene and contacts published up to `until` (ns), in time order with the states.
    let mut publish_until = |bag: &mut BagWriter, until: u64| -> Result<()> {
        while let Some((t, shapes)) = scene.next_if(|(t, _)| nanos(*t) <= until) {
            bag.write(SCENE_TOPIC, nanos(*t), &scene_markers(nanos(*t), shapes, tolerance))?;
        }
        while let Some((t, points)) = contacts.next_if(|(t, _)| nanos(*t) <= until) {
            let (mut force, mut torque) = (Vector3::zeros(), Vector3::zeros());
            for p in points.iter().filter(|p| !p.self_contact) {
                force += p.force;
                torque += p.point.cross(&p.force);
            }
            bag.write(CONTACT_WRENCH_TOPIC, nanos(*t), &messages::wrench(nanos(*t), "world", &force, &torque))?;
        }
        Ok(())
    };
    let (mut poses, mut cadence, mut path) = (model.new_link_poses(), PathCadence::default(), Vec::new());
    let mut moving = Vec::new();
    for sample in &episode.joints {
        let ns = sample.time_ns;
        publish_until(&mut bag, ns)?;
        bag.write(CLOCK_TOPIC, ns, &messages::clock(ns))?;
        bag.write(JOINT_STATES_TOPIC, ns, &messages::joint_state(ns, &names, &sample.position, &sample.velocity))?;
        bag.write(JOINT_COMMANDS_TOPIC, ns, &messages::joint_state(ns, &names, &[], &sample.command))?;
        moving.clear();
        moving.extend(model.joints().iter().filter(|j| j.dof.is_some()).map(|j| Transform {
            parent: link(j.parent.0),
            child: link(j.child.0),
            pose: j.transform(&sample.position),
        }));
        bag.write(TF_TOPIC, ns, &messages::tf(ns, &moving))?;
        if model.forward_kinematics(&sample.position, &mut poses).is_ok() {
            let hand = poses.get(model.roles().hand).translation.vector;
            if cadence.step(&mut path, || hand) {
                let strip = Marker {
                    rgba: [0.2, 0.6, 1.0, 1.0],
                    points: path.clone(),
                    ..Marker::in_world(
                        "path",
                        0,
                        MarkerKind::LineStrip,
                        Isometry3::identity(),
                        Vector3::new(0.005, 0.0, 0.0),
                    )
                };
                bag.write(HAND_PATH_TOPIC, ns, &messages::marker_array(ns, None, &[strip]))?;
            }
        }
    }
    publish_until(&mut bag, u64::MAX)?;
    for (name, values) in &episode.metadata {
        bag.metadata(name, values.clone())?;
    }
    let (dir, file, messages) = bag.finish()?;
    Ok(Ros2Bag { dir, file, messages })
}

/// The scene's solids ([`solids`]) as markers in `world`, and with a `tolerance` (m) a
/// translucent sphere of that radius around the `target` or `goal` (namespace
/// `tolerance`).
fn scene_markers(ns: u64, shapes: &[super::recorded::Shape], tolerance: Option<f64>) -> Vec<u8> {
    let mut markers = Vec::new();
    for s in shapes {
        for solid in solids(&s.pose, &s.geometry) {
            markers.push(solid_marker("world", false, "scene", markers.len() as i32, &solid, s.rgba));
        }
    }
    let aim = shapes.iter().find(|s| s.id == "target" || s.id == "goal");
    if let (Some(aim), Some(radius)) = (aim, tolerance) {
        let sphere = Solid::Sphere(Isometry3::from(aim.pose.translation), 2.0 * radius);
        markers.push(solid_marker("world", false, "tolerance", 0, &sphere, [0.2, 0.8, 0.2, 0.25]));
    }
    messages::marker_array(ns, Some("scene"), &markers)
}

/// The marker that draws `solid` in `frame` (locked to it or not): a mesh as a triangle
/// list of its triangles' corners.
fn solid_marker<'a>(frame: &'a str, locked: bool, ns: &'a str, id: i32, solid: &Solid, rgba: [f32; 4]) -> Marker<'a> {
    let (kind, pose, scale, points) = match *solid {
        Solid::Cube(pose, size) => (MarkerKind::Cube, pose, size, Vec::new()),
        Solid::Sphere(pose, d) => (MarkerKind::Sphere, pose, Vector3::repeat(d), Vec::new()),
        Solid::Cylinder(pose, d, length) => (MarkerKind::Cylinder, pose, Vector3::new(d, d, length), Vec::new()),
        Solid::Mesh(pose, mesh) => {
            let corners =
                mesh.triangles.iter().flat_map(|t| t.map(|i| Vector3::from(mesh.vertices[i as usize].map(f64::from))));
            (MarkerKind::TriangleList, pose, Vector3::repeat(1.0), corners.collect())
        }
    };
    Marker { frame, frame_locked: locked, ns, id, kind, pose, scale, rgba, points }
}

/// Turns the closed recording `mcap` into the bag directory beside it
/// ([`RecordingFormat::output`](super::RecordingFormat::output)) and removes the MCAP;
/// an earlier bag of the same name (a directory with a `metadata.yaml`) is replaced,
/// as a run replaces its earlier files. Returns the bag's directory.
pub fn convert_in_place(mcap: &Path) -> Result<PathBuf> {
    let dir = super::RecordingFormat::Ros2.output(mcap);
    if bag_file(&dir).is_some() {
        std::fs::remove_dir_all(&dir).map_err(|source| crate::Error::Io {
            action: "cannot replace the earlier ROS 2 bag",
            path: dir.clone(),
            source,
        })?;
    }
    let bag = export_ros2(mcap, &dir)?;
    std::fs::remove_file(mcap).map_err(|source| crate::Error::Io {
        action: "cannot remove the intermediate recording",
        path: mcap.to_path_buf(),
        source,
    })?;
    Ok(bag.dir)
}

/// The robot's visuals at t = 0: a marker per solid of each visual ([`solids`]) in its
/// link's frame and locked to it, so `/tf` moves it.
fn robot_markers(model: &crate::RobotModel) -> Vec<u8> {
    let mut markers = Vec::new();
    for link in model.links() {
        for v in &link.visuals {
            for solid in solids(&v.origin, &v.geometry) {
                markers.push(solid_marker(&link.name, true, "robot", markers.len() as i32, &solid, v.rgba));
            }
        }
    }
    messages::marker_array(0, Some("robot"), &markers)
}
