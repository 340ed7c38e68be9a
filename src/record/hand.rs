//! The hand's own channels: its path, its target, and its manipulability ellipsoid.

use super::convert::{self, nanos, timestamp};
use super::topic::Topic;
use crate::model::{LinkId, LinkPoses, RobotModel};
use foxglove::Context;
use foxglove::messages::{Color, PoseInFrame, PosesInFrame, SceneEntity, SceneUpdate, SpherePrimitive};
use nalgebra::{DMatrix, Isometry3, Matrix3, Rotation3, UnitQuaternion, Vector3};

/// A hand pose joins the path every this many steps (0.04 s at the default 50 Hz).
const PATH_EVERY: usize = 2;
/// The path is published every this many steps (complete each time, so seeking works).
const PUBLISH_EVERY: usize = 5;
/// Poses the published path keeps (the newest; 20 s at the default rate), so the cost
/// of a publication stays bounded in long episodes.
const PATH_POSES: usize = 500;

/// When the hand's path grows and is published, the same in the MCAP and the `.rrd`: a
/// point every [`PATH_EVERY`] steps (the first step's included), the newest
/// [`PATH_POSES`] kept, published every [`PUBLISH_EVERY`] steps.
#[derive(Debug, Default)]
pub(crate) struct PathCadence {
    steps: usize,
}

impl PathCadence {
    /// Counts a step: pushes `point()` onto `path` when it is the step's turn (dropping
    /// the oldest at the cap); whether the path is due for publication now.
    pub fn step<T>(&mut self, path: &mut Vec<T>, point: impl FnOnce() -> T) -> bool {
        self.steps += 1;
        if self.steps % PATH_EVERY == 1 || PATH_EVERY == 1 {
            if path.len() == PATH_POSES {
                path.remove(0);
            }
            path.push(point());
        }
        self.steps % PUBLISH_EVERY == 0
    }
}
/// Display scale of the ellipsoid's axes (s·rad): an axis σᵢ uᵢ (m per rad of joint
/// motion) is drawn σᵢ × this long.
pub const ELLIPSOID_SCALE: f64 = 0.2;

/// `/ee/path` (foxglove.PosesInFrame: the hand frame's poses so far, every 0.04 s, the
/// newest 500 of them, published every 5 steps), `/ee/target` (foxglove.PoseInFrame: the task's hand target,
/// every step it has one) and `/ee/manipulability` (foxglove.SceneUpdate: entity
/// `manipulability`, an ellipsoid at the hand whose semi-axes are σᵢ uᵢ × 0.2 from the
/// SVD J_v = U Σ Vᵀ of the hand's linear Jacobian, so it flattens as the arm nears a
/// singularity).
pub(crate) struct HandChannels {
    path: Topic<PosesInFrame>,
    target: Topic<PoseInFrame>,
    mobility: Topic<SceneUpdate>,
    hand: LinkId,
    jacobian: DMatrix<f64>,
    path_msg: PosesInFrame,
    target_msg: PoseInFrame,
    mobility_msg: SceneUpdate,
    cadence: PathCadence,
}

impl HandChannels {
    /// The channels for a model with a `hand` frame (`None` otherwise).
    pub fn new(context: &std::sync::Arc<Context>, model: &RobotModel) -> Option<Self> {
        let hand = model.roles().hand;
        let entity = SceneEntity {
            frame_id: "world".into(),
            id: "manipulability".into(),
            spheres: vec![SpherePrimitive {
                color: Some(Color { r: 0.2, g: 0.5, b: 1.0, a: 0.35 }),
                ..Default::default()
            }],
            ..Default::default()
        };
        Some(Self {
            path: Topic::new(context, super::format::HAND_PATH_TOPIC),
            target: Topic::new(context, super::format::HAND_TARGET_TOPIC),
            mobility: Topic::new(context, super::format::MANIPULABILITY_TOPIC),
            hand,
            jacobian: model.new_jacobian(),
            path_msg: PosesInFrame { frame_id: "world".into(), ..Default::default() },
            target_msg: PoseInFrame { frame_id: "world".into(), ..Default::default() },
            mobility_msg: SceneUpdate { deletions: vec![], entities: vec![entity] },
            cadence: PathCadence::default(),
        })
    }

    /// Records the hand at time `t` (s) after a control step, for the link poses `poses`.
    pub fn step(&mut self, model: &RobotModel, t: f64, poses: &LinkPoses, target: Option<&Vector3<f64>>) {
        if model.jacobian_into(poses, self.hand, &Vector3::zeros(), &mut self.jacobian).is_err() {
            return;
        }
        let (ns, stamp) = (nanos(t), timestamp(t));
        let hand = *poses.get(self.hand);
        if self.cadence.step(&mut self.path_msg.poses, || convert::pose(&hand)) {
            self.path_msg.timestamp = Some(stamp);
            self.path.log(&self.path_msg, ns);
        }
        if let Some(p) = target {
            self.target_msg.timestamp = Some(stamp);
            self.target_msg.pose = Some(convert::pose(&Isometry3::translation(p.x, p.y, p.z)));
            self.target.log(&self.target_msg, ns);
        }
        let (axes, rotation) = ellipsoid(&self.jacobian);
        let e = &mut self.mobility_msg.entities[0];
        e.timestamp = Some(stamp);
        if let Some(s) = e.spheres.first_mut() {
            let pose = Isometry3::from_parts(hand.translation, rotation);
            s.pose = Some(convert::pose(&pose));
            s.size = Some(convert::vector(&(axes * 2.0 * ELLIPSOID_SCALE)));
        }
        self.mobility.log(&self.mobility_msg, ns);
    }
}

/// Semi-axis lengths σᵢ (m/rad) and the orientation of the manipulability ellipsoid of
/// the linear rows of `j` (6×n): eigen-decomposition J_v J_vᵀ = U Σ² Uᵀ, U made a proper
/// rotation.
pub fn ellipsoid(j: &DMatrix<f64>) -> (Vector3<f64>, UnitQuaternion<f64>) {
    let jv = j.rows(0, 3);
    let m: Matrix3<f64> = Matrix3::from_fn(|r, c| jv.row(r).dot(&jv.row(c)));
    let eig = m.symmetric_eigen();
    let mut u = eig.eigenvectors;
    if u.determinant() < 0.0 {
        u.column_mut(2).neg_mut();
    }
    let axes = eig.eigenvalues.map(|l| l.max(0.0).sqrt());
    (axes, UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(u)))
}
