//! The robot: its visuals, each link's pose every step, the hand's path and
//! manipulability ellipsoid, and the line of sight.

use super::geometry::{color, log_solid, transform};
use crate::model::{LinkId, LinkPoses, RobotModel};
use crate::record::gaze::{GAZE_RAY_LENGTH, GAZE_RGBA, gaze_ray};
use crate::record::hand::PathCadence;
use crate::record::{ELLIPSOID_SCALE, JointSample, ellipsoid};
use ::rerun::{Ellipsoids3D, EntityPath, FillMode, LineStrips3D, RecordingStream, RecordingStreamResult};
use nalgebra::DMatrix;

/// Colour of the hand's path (teal) and of the manipulability ellipsoid (translucent blue,
/// as on `/ee/manipulability`).
const PATH_RGBA: [f32; 4] = [0.1, 0.75, 0.7, 1.0];
const ELLIPSOID_RGBA: [f32; 4] = [0.2, 0.5, 1.0, 0.35];

/// The robot's entities, and the buffers to log them every step without allocating
/// more than the path.
pub(super) struct RobotEntities {
    links: Vec<EntityPath>,
    geometry: usize,
    poses: LinkPoses,
    jacobian: DMatrix<f64>,
    hand: LinkId,
    gaze: Option<LinkId>,
    path: Vec<[f32; 3]>,
    cadence: PathCadence,
}

impl RobotEntities {
    /// Logs the visuals of every link (static, under `world/robot/<link>/visual<k>`).
    pub fn new(rec: &RecordingStream, model: &RobotModel) -> RecordingStreamResult<Self> {
        let links: Vec<EntityPath> = model
            .links()
            .iter()
            .map(|l| EntityPath::from_iter(["world", "robot", l.name.as_str()].map(Into::into)))
            .collect();
        let mut geometry = 0;
        for (link, path) in model.links().iter().zip(&links) {
            for (k, visual) in link.visuals.iter().enumerate() {
                let path = path.join(&EntityPath::from_single_string(format!("visual{k}")));
                rec.log_static(path.clone(), &transform(&visual.origin))?;
                geometry += usize::from(log_solid(rec, &path, &visual.geometry, visual.rgba, true)?);
            }
        }
        Ok(Self {
            links,
            geometry,
            poses: model.new_link_poses(),
            jacobian: model.new_jacobian(),
            hand: model.roles().hand,
            gaze: model.roles().gaze,
            path: Vec::new(),
            cadence: PathCadence::default(),
        })
    }

    /// Visual entities logged.
    pub fn geometry_entities(&self) -> usize {
        self.geometry
    }

    /// Logs the robot at the joint state `sample`, at the stream's current time: every
    /// link's world pose, the hand's path (every few steps, as on `/ee/path`), its
    /// manipulability ellipsoid and the line of sight.
    pub fn log(
        &mut self,
        rec: &RecordingStream,
        model: &RobotModel,
        sample: &JointSample,
    ) -> RecordingStreamResult<()> {
        if model.forward_kinematics(&sample.position, &mut self.poses).is_err() {
            return Ok(()); // a state of the wrong size: `RecordedEpisode::load` refuses those
        }
        for (k, path) in self.links.iter().enumerate() {
            rec.log(path.clone(), &transform(self.poses.get(LinkId(k))))?;
        }
        let hand = *self.poses.get(self.hand);
        let p = hand.translation.vector;
        if self.cadence.step(&mut self.path, || [p.x as f32, p.y as f32, p.z as f32]) {
            let strip =
                LineStrips3D::new([self.path.iter().copied()]).with_colors([color(PATH_RGBA)]).with_radii([0.003]);
            rec.log("world/hand/path", &strip)?;
        }
        if model.jacobian_into(&self.poses, self.hand, &nalgebra::Vector3::zeros(), &mut self.jacobian).is_ok() {
            let (axes, rotation) = ellipsoid(&self.jacobian);
            let half = axes * ELLIPSOID_SCALE;
            let (p, q) = (hand.translation.vector, rotation);
            let shape = Ellipsoids3D::from_centers_and_half_sizes(
                [(p.x as f32, p.y as f32, p.z as f32)],
                [(half.x as f32, half.y as f32, half.z as f32)],
            )
            .with_quaternions([::rerun::Quaternion::from_xyzw([q.i as f32, q.j as f32, q.k as f32, q.w as f32])])
            .with_colors([color(ELLIPSOID_RGBA)])
            .with_fill_mode(FillMode::Solid);
            rec.log("world/hand/manipulability", &shape)?;
        }
        if let Some(gaze) = self.gaze {
            let (origin, direction) = gaze_ray(gaze, &self.poses);
            let end = origin + direction * GAZE_RAY_LENGTH;
            let ray = LineStrips3D::new([[
                [origin.x as f32, origin.y as f32, origin.z as f32],
                [end.x as f32, end.y as f32, end.z as f32],
            ]])
            .with_colors([color(GAZE_RGBA)])
            .with_radii([0.002]);
            rec.log("world/gaze", &ray)?;
        }
        Ok(())
    }
}
