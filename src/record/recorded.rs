//! An episode read back from its recording: the robot, the header, and per step the
//! joint state, rewards, task error and scene. Behind `reachlab plot` and `snapshot`.

use super::format::{CONTACTS_TOPIC, JOINT_COMMANDS_TOPIC, JOINT_STATES_TOPIC, LOG_TOPIC, REWARD_TOPIC, SCENE_TOPIC};
use super::joint_states::{JointSample, attached_model, decode_joint_samples};
use super::protobuf::Value;
use super::protobuf::for_each_field;
use super::reader::{inspect, read_topics};
use crate::error::Result;
use crate::model::{Geometry, RobotModel};
use crate::scene::ContactPoint;
use foxglove::Decode;
use foxglove::messages::{Log, Pose, SceneUpdate};
use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use std::collections::BTreeMap;
use std::path::Path;

/// One `/reward` message.
#[derive(Debug, Clone, PartialEq)]
pub struct RewardSample {
    /// Simulated time (s).
    pub time_s: f64,
    /// Term values, in the order of [`RecordedEpisode::reward_names`].
    pub values: Vec<f64>,
    /// Sum of the terms.
    pub total: f64,
    /// The task's main error after the step (unit: header `task_error_unit`).
    pub error: f64,
}

/// A solid in the scene at one moment: a scene entity's primitive, in world
/// coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct Shape {
    /// The entity id (`table`, `target`, `obstacle0`, …).
    pub id: String,
    /// Box, sphere or cylinder (m).
    pub geometry: Geometry,
    /// Pose in `world` (m).
    pub pose: Isometry3<f64>,
    /// Colour, 0–1 each.
    pub rgba: [f32; 4],
}

/// A recording, decoded.
pub struct RecordedEpisode {
    /// The robot, from the attached URDF.
    pub model: RobotModel,
    /// The attachments it was built from: the URDF and the meshes.
    pub robot: super::RobotAttachments,
    /// Every metadata record by name: the header ([`RecordedEpisode::header`]),
    /// `episode_summary`, ….
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    /// Every `/joint_states` message (the first is the state after reset).
    pub joints: Vec<JointSample>,
    /// Reward term names, in recorded order.
    pub reward_names: Vec<String>,
    /// Every `/reward` message (one per control step).
    pub rewards: Vec<RewardSample>,
    /// Every `/scene` publication: its time (s) and the complete scene.
    pub scene: Vec<(f64, Vec<Shape>)>,
    /// Every `/contacts` publication: its time (s) and every contact point then (none
    /// in recordings made before contacts were recorded).
    pub contacts: Vec<(f64, Vec<ContactPoint>)>,
    /// Every `/log` line.
    pub log: Vec<LogLine>,
}

/// One `/log` line.
#[derive(Debug, Clone, PartialEq)]
pub struct LogLine {
    /// Simulated time (s).
    pub time_s: f64,
    /// Whether it is a warning (otherwise information).
    pub warning: bool,
    /// The text.
    pub message: String,
}

impl RecordedEpisode {
    /// Reads a recording. A damaged file is an error that says what was damaged (use
    /// `reachlab recover` first); so is one without the robot attachment, and a ROS 2 bag
    /// (whose messages are ROS 2's, not the Foxglove profile's this reads).
    pub fn load(path: &Path) -> Result<Self> {
        let damaged = |why: String| super::damaged(path, why);
        let info = inspect(path)?;
        if info.count(JOINT_COMMANDS_TOPIC) > 0 {
            return Err(damaged(
                concat!(
                    "it is a ROS 2 bag: plots, snapshots and exports read the Foxglove recording it was made ",
                    "from (`reachlab run` without `--format ros2`); `inspect` and `replay --verify` read bags too"
                )
                .into(),
            ));
        }
        let data = read_topics(path, &[JOINT_STATES_TOPIC, REWARD_TOPIC, SCENE_TOPIC, CONTACTS_TOPIC, LOG_TOPIC])?;
        let [joint_messages, reward_messages, scene_messages, contact_messages, log_messages]: [Vec<_>; 5] =
            data.messages.try_into().unwrap_or_default();
        let joints = decode_joint_samples(path, joint_messages)?;
        let robot = super::RobotAttachments { urdf: data.urdf, meshes: data.meshes };
        let model = attached_model(path, &robot, info.header().unwrap_or(&BTreeMap::new()))?;
        let mut reward_names = Vec::new();
        let mut rewards = Vec::new();
        for (ns, data) in reward_messages {
            let sample = decode_reward(&data, ns, &mut reward_names)
                .ok_or_else(|| damaged("a /reward message does not decode".into()))?;
            rewards.push(sample);
        }
        let mut scene = Vec::new();
        for (ns, data) in scene_messages {
            let update = SceneUpdate::decode(data.as_slice())
                .map_err(|e| damaged(format!("a /scene message does not decode: {e}")))?;
            scene.push((ns as f64 * 1e-9, shapes(&update)));
        }
        let mut contacts = Vec::new();
        for (ns, data) in contact_messages {
            let points = SceneUpdate::decode(data.as_slice()).ok().and_then(|u| super::touch::decode_contacts(&u));
            contacts
                .push((ns as f64 * 1e-9, points.ok_or_else(|| damaged("a /contacts message does not decode".into()))?));
        }
        let mut log = Vec::new();
        for (ns, data) in log_messages {
            let line =
                Log::decode(data.as_slice()).map_err(|e| damaged(format!("a /log message does not decode: {e}")))?;
            let warning = line.level >= foxglove::messages::log::Level::Warning as i32;
            log.push(LogLine { time_s: ns as f64 * 1e-9, warning, message: line.message });
        }
        Ok(Self { model, robot, metadata: info.metadata, joints, reward_names, rewards, scene, contacts, log })
    }

    /// The `reachlab` header metadata (empty if the file has none).
    pub fn header(&self) -> &BTreeMap<String, String> {
        static NONE: BTreeMap<String, String> = BTreeMap::new();
        self.metadata.get(super::format::HEADER_METADATA).unwrap_or(&NONE)
    }

    /// The recorded joint state in force at time `t` (s): the last one at or before it.
    pub fn joints_at(&self, t: f64) -> Option<&JointSample> {
        let ns = (t.max(0.0) * 1e9).round() as u64;
        self.joints.iter().take_while(|s| s.time_ns <= ns).last()
    }

    /// The scene in force at time `t` (s): the last publication at or before it.
    pub fn scene_at(&self, t: f64) -> &[Shape] {
        self.scene.iter().take_while(|(time, _)| *time <= t + 1e-9).last().map_or(&[], |(_, s)| s.as_slice())
    }

    /// Simulated time of the last recorded state (s).
    pub fn duration_s(&self) -> f64 {
        self.joints.last().map_or(0.0, |s| s.time_ns as f64 * 1e-9)
    }
}

/// `RewardTerms`: 2 = repeated `RewardTerm {1: name, 2: value}`, 3 = total, 4 = error.
/// Names are collected into `names` the first time they appear.
fn decode_reward(data: &[u8], ns: u64, names: &mut Vec<String>) -> Option<RewardSample> {
    let mut sample = RewardSample { time_s: ns as f64 * 1e-9, values: Vec::new(), total: 0.0, error: 0.0 };
    let mut term_ok = true;
    for_each_field(data, |field, value| match (field, value) {
        (2, Value::Bytes(term)) => {
            let (mut name, mut v) = (String::new(), 0.0);
            term_ok &= for_each_field(term, |f, x| match (f, x) {
                (1, Value::Bytes(b)) => name = String::from_utf8_lossy(b).into_owned(),
                (2, x) => v = x.double(),
                _ => {}
            })
            .is_some();
            let i = names.iter().position(|n| *n == name).unwrap_or_else(|| {
                names.push(name);
                names.len() - 1
            });
            sample.values.resize(sample.values.len().max(i + 1), 0.0);
            sample.values[i] = v;
        }
        (3, x) => sample.total = x.double(),
        (4, x) => sample.error = x.double(),
        _ => {}
    })?;
    term_ok.then_some(sample)
}

/// The isometry of a foxglove pose (identity for what is missing).
pub(crate) fn isometry(pose: Option<&Pose>) -> Isometry3<f64> {
    let p = pose.and_then(|p| p.position.as_ref()).map_or(Vector3::zeros(), |v| Vector3::new(v.x, v.y, v.z));
    let q = pose.and_then(|p| p.orientation.as_ref()).map_or(UnitQuaternion::identity(), |q| {
        UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q.w, q.x, q.y, q.z))
    });
    Isometry3::from_parts(Translation3::from(p), q)
}

fn rgba(c: Option<&foxglove::messages::Color>) -> [f32; 4] {
    c.map_or([0.5, 0.5, 0.5, 1.0], |c| [c.r as f32, c.g as f32, c.b as f32, c.a as f32])
}

/// The boxes, spheres and cylinders of a scene update (entities are in `world`).
fn shapes(update: &SceneUpdate) -> Vec<Shape> {
    let size = |s: Option<&foxglove::messages::Vector3>| s.map_or(Vector3::zeros(), |v| Vector3::new(v.x, v.y, v.z));
    let mut out = Vec::new();
    for e in &update.entities {
        let mut add = |geometry, pose: Option<&Pose>, color| {
            out.push(Shape { id: e.id.clone(), geometry, pose: isometry(pose), rgba: rgba(color) })
        };
        for c in &e.cubes {
            add(Geometry::Box { half_extents: size(c.size.as_ref()) * 0.5 }, c.pose.as_ref(), c.color.as_ref());
        }
        for s in &e.spheres {
            add(Geometry::Sphere { radius: size(s.size.as_ref()).x * 0.5 }, s.pose.as_ref(), s.color.as_ref());
        }
        for c in &e.cylinders {
            let d = size(c.size.as_ref());
            add(Geometry::Cylinder { radius: d.x * 0.5, length: d.z }, c.pose.as_ref(), c.color.as_ref());
        }
    }
    out
}
