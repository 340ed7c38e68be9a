//! Objective: bring a point on a link (by default the hand) to a target position.

use super::{ControlInput, Objective};
use crate::error::Result;
use crate::model::{LinkId, RobotModel};
use nalgebra::{DMatrix, Vector3};

/// Position objective for a link-fixed point p(q):
/// e = y* − p(q) (m, 3 rows), J = J_v(q), the linear rows of the point's geometric
/// Jacobian (m/rad). The target y* is [`Goal::hand_position`](super::Goal).
#[derive(Debug, Clone)]
pub struct HandPosition {
    link: LinkId,
    point: Vector3<f64>,
    full: DMatrix<f64>,
}

impl HandPosition {
    /// Objective for the origin of frame `frame` (default use: `"hand"`).
    pub fn new(model: &RobotModel, frame: &str) -> Result<Self> {
        Ok(Self { link: model.link_id(frame)?, point: Vector3::zeros(), full: model.new_jacobian() })
    }

    /// The link whose point is controlled.
    pub fn link(&self) -> LinkId {
        self.link
    }
}

impl Objective for HandPosition {
    fn name(&self) -> &'static str {
        "hand_position"
    }

    fn dim(&self) -> usize {
        3
    }

    fn evaluate(&mut self, input: &ControlInput, error: &mut [f64], jacobian: &mut DMatrix<f64>) -> bool {
        let Some(target) = input.goal.hand_position else {
            return false;
        };
        if error.len() != 3 || jacobian.shape() != (3, self.full.ncols()) {
            return false;
        }
        let p = input.poses.point(self.link, &self.point);
        let e = target - p;
        error.copy_from_slice(e.as_slice());
        if input.model.jacobian_into(input.poses, self.link, &self.point, &mut self.full).is_err() {
            return false;
        }
        jacobian.copy_from(&self.full.rows(0, 3));
        true
    }
}
