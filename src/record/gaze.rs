//! `/gaze`: the robot's line of sight.

use super::convert::{self, nanos, timestamp};
use super::topic::Topic;
use crate::model::{LinkId, LinkPoses, RobotModel};
use foxglove::Context;
use foxglove::messages::{LinePrimitive, Point3, SceneEntity, SceneUpdate, line_primitive};
use nalgebra::Vector3;

/// How far the drawn line of sight reaches (m).
pub const GAZE_RAY_LENGTH: f64 = 1.5;
/// Colour of the line of sight (yellow).
pub(crate) const GAZE_RGBA: [f32; 4] = [1.0, 0.85, 0.1, 1.0];

/// The gaze frame's origin and its line of sight, the frame's +x axis (unit, world),
/// at `poses`.
pub fn gaze_ray(gaze: LinkId, poses: &LinkPoses) -> (Vector3<f64>, Vector3<f64>) {
    let pose = poses.get(gaze);
    (pose.translation.vector, pose.rotation * Vector3::x())
}

/// `/gaze` (foxglove.SceneUpdate, entity `gaze` in `world`): a line from the gaze
/// frame along its line of sight, [`GAZE_RAY_LENGTH`] long, every step; for robots with
/// a gaze frame only.
pub(crate) struct GazeChannel {
    channel: Topic<SceneUpdate>,
    gaze: LinkId,
    message: SceneUpdate,
}

impl GazeChannel {
    /// The channel for a model with a gaze frame (`None` otherwise).
    pub fn new(context: &std::sync::Arc<Context>, model: &RobotModel) -> Option<Self> {
        let gaze = model.roles().gaze?;
        let line = LinePrimitive {
            r#type: line_primitive::Type::LineStrip as i32,
            thickness: 0.004,
            color: Some(convert::color(GAZE_RGBA)),
            points: vec![Point3::default(); 2],
            ..Default::default()
        };
        let entity =
            SceneEntity { frame_id: "world".into(), id: "gaze".into(), lines: vec![line], ..Default::default() };
        Some(Self {
            channel: Topic::new(context, super::format::GAZE_TOPIC),
            gaze,
            message: SceneUpdate { deletions: vec![], entities: vec![entity] },
        })
    }

    /// Records the line of sight at time `t` (s) for the link poses `poses`.
    pub fn step(&mut self, t: f64, poses: &LinkPoses) {
        let (origin, direction) = gaze_ray(self.gaze, poses);
        let end = origin + direction * GAZE_RAY_LENGTH;
        let e = &mut self.message.entities[0];
        e.timestamp = Some(timestamp(t));
        if let Some(line) = e.lines.first_mut() {
            line.points[0] = Point3 { x: origin.x, y: origin.y, z: origin.z };
            line.points[1] = Point3 { x: end.x, y: end.y, z: end.z };
        }
        self.channel.log(&self.message, nanos(t));
    }
}
