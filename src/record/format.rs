//! The recording format's names, the one place the writer, the reader, the recovery
//! and the replay take them from: topics and their schemas, metadata records, header
//! keys and attachments. Changing one here changes every side at once.

/// The robot's URDF (ROS 2 `std_msgs/msg/String`, once at t = 0).
pub const ROBOT_DESCRIPTION_TOPIC: &str = "/robot_description";
/// world→root and one parent→child transform per URDF joint, every control step.
pub const TF_TOPIC: &str = "/tf";
/// Ground, table, target and obstacles, complete at every publication.
pub const SCENE_TOPIC: &str = "/scene";
/// Joint positions, velocities and commands ([`JointStates`](super::messages::JointStates)).
pub const JOINT_STATES_TOPIC: &str = "/joint_states";
/// The controller's report ([`ControllerState`](super::messages::ControllerState)).
pub const CONTROLLER_TOPIC: &str = "/controller";
/// The task's reward terms ([`RewardTerms`](super::messages::RewardTerms)).
pub const REWARD_TOPIC: &str = "/reward";
/// Warnings and notes of the run (`foxglove.Log`).
pub const LOG_TOPIC: &str = "/log";
/// The hand's path so far.
pub const HAND_PATH_TOPIC: &str = "/ee/path";
/// The hand's target.
pub const HAND_TARGET_TOPIC: &str = "/ee/target";
/// The hand's manipulability ellipsoid.
pub const MANIPULABILITY_TOPIC: &str = "/ee/manipulability";
/// Contact points and force arrows.
pub const CONTACTS_TOPIC: &str = "/contacts";
/// The gaze frame's line of sight.
pub const GAZE_TOPIC: &str = "/gaze";
/// The robot's visual geometry, once at t = 0: one entity per link in the link's frame,
/// meshes inline as binary STL, so a viewer draws the robot without resolving the
/// URDF's `package://` paths.
pub const ROBOT_TOPIC: &str = "/robot";

/// A ROS 2 bag's simulated time (`rosgraph_msgs/msg/Clock`, [`ros2`](super::ros2)).
pub const CLOCK_TOPIC: &str = "/clock";
/// A ROS 2 bag's commands in force (`sensor_msgs/msg/JointState`, velocity only).
pub const JOINT_COMMANDS_TOPIC: &str = "/joint_commands";
/// A ROS 2 bag's fixed transforms, latched (`tf2_msgs/msg/TFMessage`).
pub const TF_STATIC_TOPIC: &str = "/tf_static";
/// A ROS 2 bag's total contact wrench on the robot (`geometry_msgs/msg/WrenchStamped`).
pub const CONTACT_WRENCH_TOPIC: &str = "/contact_wrench";

/// Topics every recording has, with their schemas.
pub const TOPICS: &[(&str, &str)] = &[
    (ROBOT_DESCRIPTION_TOPIC, "std_msgs/msg/String"),
    (TF_TOPIC, "foxglove.FrameTransforms"),
    (SCENE_TOPIC, "foxglove.SceneUpdate"),
    (JOINT_STATES_TOPIC, "jointstates.JointStates"),
    (CONTROLLER_TOPIC, "controllerstate.ControllerState"),
    (REWARD_TOPIC, "rewardterms.RewardTerms"),
    (LOG_TOPIC, "foxglove.Log"),
    (HAND_PATH_TOPIC, "foxglove.PosesInFrame"),
    (HAND_TARGET_TOPIC, "foxglove.PoseInFrame"),
    (MANIPULABILITY_TOPIC, "foxglove.SceneUpdate"),
    (CONTACTS_TOPIC, "foxglove.SceneUpdate"),
    (GAZE_TOPIC, "foxglove.SceneUpdate"),
    (ROBOT_TOPIC, "foxglove.SceneUpdate"),
];

/// Name of the metadata record holding the episode header (version, task, controller,
/// parameters, seed, dt, substeps).
pub const HEADER_METADATA: &str = "reachlab";
/// Name of the metadata record holding the episode summary, written at the end.
pub const SUMMARY_METADATA: &str = "episode_summary";
/// Name of the metadata record a recovered file gets: the source file, what was
/// damaged in it and up to when it was readable.
pub const RECOVERED_METADATA: &str = "recovered";

/// The header key of the robot's roles ([`RobotProfile`](crate::model::RobotProfile) as
/// JSON).
pub const PROFILE_KEY: &str = "robot.profile";

/// Name of the URDF attachment.
pub const URDF_ATTACHMENT: &str = "robot.urdf";
/// Name prefix of the attachments that hold the robot's meshes: `mesh/` then the
/// mesh's [`mesh_key`](crate::model::mesh_key) (URDF filename and scale); the data is
/// [`TriangleMesh::to_bytes`](crate::model::TriangleMesh::to_bytes), zstd-compressed
/// (MCAP compresses messages, not attachments). With them a recording replays, and
/// shows its robot, on a machine without the mesh files.
pub const MESH_ATTACHMENT_PREFIX: &str = "mesh/";

/// How episodes are recorded: `foxglove` (the default), an MCAP file of Foxglove's
/// protobuf schemas (`FILE.mcap`), or `ros2`, a rosbag2 directory of ROS 2 Jazzy's
/// message types (`FILE/`, [`ros2`](super::ros2)), written from the MCAP when the
/// episode's file closes, on the recorder thread.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RecordingFormat {
    /// `FILE.mcap`, Foxglove's schemas.
    #[default]
    Foxglove,
    /// `FILE/`, a ROS 2 bag.
    Ros2,
}

impl RecordingFormat {
    /// Every format's name.
    pub const NAMES: &[&str] = &["foxglove", "ros2"];

    /// The format named `name` (`foxglove` or `ros2`).
    pub fn named(name: &str) -> crate::Result<Self> {
        match name {
            "foxglove" => Ok(Self::Foxglove),
            "ros2" => Ok(Self::Ros2),
            _ => Err(crate::Error::UnknownName {
                kind: "recording format",
                name: name.to_string(),
                valid: Self::NAMES.join(", "),
            }),
        }
    }

    /// Where an episode recorded to `mcap` ends up: `mcap` itself, or for `ros2` the
    /// bag directory beside it without the extension.
    pub fn output(self, mcap: &std::path::Path) -> std::path::PathBuf {
        match self {
            Self::Foxglove => mcap.to_path_buf(),
            Self::Ros2 => mcap.with_extension(""),
        }
    }
}
