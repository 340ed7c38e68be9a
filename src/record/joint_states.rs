//! Reading a recording's `/joint_states` and its robot back.

use super::cdr::CdrReader;
use super::format::{JOINT_COMMANDS_TOPIC, JOINT_STATES_TOPIC, PROFILE_KEY, URDF_ATTACHMENT};
use super::protobuf::for_each_field;
use super::reader::read_topics;
use crate::error::{Error, Result};
use crate::model::{RobotModel, RobotProfile, TriangleMesh, UrdfOptions};
use std::collections::BTreeMap;
use std::path::Path;

/// One recorded `/joint_states` message.
#[derive(Debug, Clone, PartialEq)]
pub struct JointSample {
    /// Log time (ns, simulated).
    pub time_ns: u64,
    /// Joint positions (rad or m).
    pub position: Vec<f64>,
    /// Joint velocities (rad/s or m/s).
    pub velocity: Vec<f64>,
    /// The command in force (rad/s or m/s).
    pub command: Vec<f64>,
}

/// A recording error: the file and what is wrong with it.
pub(crate) fn damaged(path: &Path, why: String) -> Error {
    Error::Recording { path: path.to_path_buf(), why }
}

/// The robot of a recording: its URDF and mesh attachments (what [`read_robot`]
/// returns) with the roles its header records (`robot.profile`, JSON). Meshes come
/// from the file only, never from disk. A recording made before profiles were
/// recorded is the humanoid's, whose roles are [`RobotProfile::humanoid`].
pub fn attached_model(path: &Path, robot: &RobotAttachments, header: &BTreeMap<String, String>) -> Result<RobotModel> {
    let urdf = robot.urdf.as_ref().ok_or_else(|| damaged(path, format!("it has no `{URDF_ATTACHMENT}` attachment")))?;
    let mut options = UrdfOptions::kinematics();
    for (key, bytes) in &robot.meshes {
        let mesh = zstd::bulk::decompress(bytes, TriangleMesh::MAX_BYTES)
            .map_err(|e| e.to_string())
            .and_then(|raw| TriangleMesh::from_bytes(&raw))
            .map_err(|why| damaged(path, format!("its mesh attachment '{key}' does not decode: {why}")))?;
        options.embedded.insert(key.clone(), std::sync::Arc::new(mesh));
    }
    let model = RobotModel::from_urdf_str_with(&String::from_utf8_lossy(urdf), &options)?;
    let profile = match header.get(PROFILE_KEY) {
        Some(json) => serde_json::from_str(json)
            .map_err(|e| damaged(path, format!("its header's `{PROFILE_KEY}` does not parse: {e}")))?,
        None if model.name() == RobotModel::humanoid_name() => RobotProfile::humanoid(),
        None => return Ok(model),
    };
    model.with_profile(profile)
}

/// The `/joint_states` messages of a recording, decoded; of a ROS 2 bag's file (which
/// has `/joint_commands`), its `sensor_msgs/msg/JointState`s with their commands.
pub fn joint_states(path: &Path) -> Result<Vec<JointSample>> {
    let mut data = read_topics(path, &[JOINT_STATES_TOPIC, JOINT_COMMANDS_TOPIC])?;
    let (states, commands) = (std::mem::take(&mut data.messages[0]), std::mem::take(&mut data.messages[1]));
    if commands.is_empty() { decode_joint_samples(path, states) } else { ros2_joint_samples(path, states, commands) }
}

/// `/joint_states` messages (log time, payload) decoded; `path` names the file in the error.
pub(crate) fn decode_joint_samples(path: &Path, messages: Vec<(u64, Vec<u8>)>) -> Result<Vec<JointSample>> {
    messages
        .into_iter()
        .map(|(time_ns, data)| {
            decode_joint_states(&data).map(|(position, velocity, command)| JointSample {
                time_ns,
                position,
                velocity,
                command,
            })
        })
        .collect::<Option<Vec<_>>>()
        .ok_or_else(|| damaged(path, "a /joint_states message does not decode".into()))
}

/// A ROS 2 bag's joint samples: position and velocity from `/joint_states`, the command
/// in force from `/joint_commands`'s velocity, paired in order (`path` names the file in
/// the error).
fn ros2_joint_samples(
    path: &Path,
    states: Vec<(u64, Vec<u8>)>,
    commands: Vec<(u64, Vec<u8>)>,
) -> Result<Vec<JointSample>> {
    if states.len() != commands.len() {
        return Err(damaged(path, format!("{} joint states but {} commands", states.len(), commands.len())));
    }
    states
        .into_iter()
        .zip(commands)
        .map(|((time_ns, state), (command_ns, command))| {
            let (position, velocity) = ros2_joint_state(&state)?;
            let (_, command) = ros2_joint_state(&command)?;
            (command_ns == time_ns).then_some(JointSample { time_ns, position, velocity, command })
        })
        .collect::<Option<Vec<_>>>()
        .ok_or_else(|| damaged(path, "a /joint_states or /joint_commands message does not decode".into()))
}

/// The position and velocity of a `sensor_msgs/msg/JointState` in CDR (its stamp, names
/// and effort skipped), `None` if it does not decode.
fn ros2_joint_state(data: &[u8]) -> Option<(Vec<f64>, Vec<f64>)> {
    let mut r = CdrReader::new(data)?;
    r.u32()?;
    r.u32()?;
    r.skip_string()?;
    for _ in 0..r.u32()? {
        r.skip_string()?;
    }
    Some((r.f64s()?, r.f64s()?))
}

/// Fields 3, 4, 5 (position, velocity, command) of a `JointStates` protobuf message.
fn decode_joint_states(data: &[u8]) -> Option<(Vec<f64>, Vec<f64>, Vec<f64>)> {
    let [mut p, mut v, mut c] = [Vec::new(), Vec::new(), Vec::new()];
    for_each_field(data, |field, value| match field {
        3 => value.doubles(&mut p),
        4 => value.doubles(&mut v),
        5 => value.doubles(&mut c),
        _ => {}
    })?;
    Some((p, v, c))
}

/// A recording's robot attachments: the URDF and the meshes.
#[derive(Debug, Clone, Default)]
pub struct RobotAttachments {
    /// The URDF's bytes, if the file has them.
    pub urdf: Option<Vec<u8>>,
    /// The meshes: (key, bytes), see [`MESH_ATTACHMENT_PREFIX`](super::MESH_ATTACHMENT_PREFIX).
    pub meshes: Vec<(String, Vec<u8>)>,
}

/// The robot attachments of a recording.
pub fn read_robot(path: &Path) -> Result<RobotAttachments> {
    let data = read_topics(path, &[])?;
    Ok(RobotAttachments { urdf: data.urdf, meshes: data.meshes })
}
