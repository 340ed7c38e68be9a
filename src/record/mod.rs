//! Episode recordings: MCAP files with foxglove schemas that Foxglove and Rerun open,
//! and the reader behind `reachlab inspect`.
//!
//! Topics: `/robot_description` (URDF, ROS 2 `std_msgs/msg/String`, once at t = 0),
//! `/tf` (`foxglove.FrameTransforms`: world→root and one parent→child transform per
//! URDF joint, every control step), `/scene` (`foxglove.SceneUpdate`: ground, table,
//! target, obstacles; complete at every publication), `/joint_states`, `/controller`,
//! `/reward` (reachlab protobuf messages, see [`messages`]), `/log`
//! (`foxglove.Log`), and for robots with a `hand` frame `/ee/path`, `/ee/target` and
//! `/ee/manipulability` (see [`ellipsoid`]), `/contacts` (`foxglove.SceneUpdate`: contact
//! points and force arrows, see [`FORCE_SCALE`]) and for robots with a gaze frame `/gaze`
//! (its line of sight, see [`gaze_ray`]), and `/robot` (`foxglove.SceneUpdate`, once at
//! t = 0: the robot's visuals per link, meshes inline as binary STL). Log time is
//! simulated time from 0. Metadata records `reachlab`
//! (header) and `episode_summary`; attachments `robot.urdf` and one `mesh/...` per mesh;
//! every one of these names is in [`format`](mod@format), which writer and reader share. An
//! [`McapWriter`] writes one episode; a [`BackgroundWriter`] runs one on a thread of its
//! own; the engine's [`Recorder`](crate::engine::Recorder) is the observer that records
//! each episode through one. The engine's
//! [`replay`](crate::engine::replay) re-simulates a recording from the file alone and
//! checks it bit for bit.

mod background;
mod cdr;
mod convert;
pub mod format;
mod frame;
mod gaze;
mod hand;
mod joint_states;
mod live;
pub mod messages;
mod protobuf;
mod reader;
mod recorded;
mod recover;
pub mod ros2;
#[cfg(feature = "rerun")]
pub mod rrd;
mod topic;
mod touch;
mod writer;

pub use background::{BackgroundWriter, Closing};
pub use format::*;
pub use frame::StepFrame;
pub use gaze::{GAZE_RAY_LENGTH, gaze_ray};
pub use hand::{ELLIPSOID_SCALE, ellipsoid};
pub(crate) use joint_states::damaged;
pub use joint_states::{JointSample, RobotAttachments, attached_model, joint_states, read_robot};
pub use live::LiveServer;
pub use reader::{ChannelInfo, RecordingInfo, inspect};
pub use recorded::{LogLine, RecordedEpisode, RewardSample, Shape};
pub use recover::{Recovery, recover, recovered_path};
pub use ros2::{Ros2Bag, export_ros2};
#[cfg(feature = "rerun")]
pub use rrd::{RrdOptions, RrdSummary, TIMELINE, export_rrd};
pub use touch::FORCE_SCALE;
pub use writer::{FLUSH_PERIOD_S, McapWriter};
