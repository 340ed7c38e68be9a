//! Objective: point the line of sight at a target.

use crate::controllers::{ControlInput, Objective};
use crate::error::Result;
use crate::model::{LinkId, RobotModel};
use nalgebra::{DMatrix, Matrix3, Vector3};

/// Gaze objective for a camera frame C at p with axes (c_x, c_y, c_z) in world, line of
/// sight c_x, and target t: with r = ‖t − p‖ and d = (t − p)/r,
/// e = [c_y · d, c_z · d] (2 rows, ≈ azimuth and elevation of the target in the camera
/// frame, rad for small angles; zero when d = c_x). Roll about the line of sight is free,
/// so the task is 2-D. With J_v, J_ω the world-aligned Jacobian rows of C,
/// ∂(c·d)/∂q = (c × d)ᵀ J_ω − (1/r) cᵀ (I − d dᵀ) J_v, and J = −∂e/∂q.
/// A target behind the camera (c_x · d < 0) gets a unit-length error toward it, so the
/// false zero at d = −c_x is never a resting point. Needs `Goal::gaze_point`.
#[derive(Debug, Clone)]
pub struct Gaze {
    link: LinkId,
    full: DMatrix<f64>,
}

impl Gaze {
    /// Objective for frame `frame` (default use: `"gaze"`, line of sight = its +x axis).
    pub fn new(model: &RobotModel, frame: &str) -> Result<Self> {
        Ok(Self { link: model.link_id(frame)?, full: model.new_jacobian() })
    }

    /// Angle between the line of sight and the direction to `target` (rad, 0–π).
    pub fn angle(&self, input: &ControlInput, target: &Vector3<f64>) -> f64 {
        let pose = input.poses.get(self.link);
        let d = (target - pose.translation.vector).normalize();
        (pose.rotation * Vector3::x()).dot(&d).clamp(-1.0, 1.0).acos()
    }
}

impl Objective for Gaze {
    fn name(&self) -> &'static str {
        "gaze"
    }

    fn dim(&self) -> usize {
        2
    }

    fn evaluate(&mut self, input: &ControlInput, error: &mut [f64], jacobian: &mut DMatrix<f64>) -> bool {
        let Some(target) = input.goal.gaze_point else {
            return false;
        };
        if error.len() != 2 || jacobian.shape() != (2, self.full.ncols()) {
            return false;
        }
        let pose = input.poses.get(self.link);
        let u = target - pose.translation.vector;
        let r = u.norm();
        if r < 1e-9 {
            return false;
        }
        let d = u / r;
        let axes = [pose.rotation * Vector3::y(), pose.rotation * Vector3::z()];
        let mut e = [axes[0].dot(&d), axes[1].dot(&d)];
        if (pose.rotation * Vector3::x()).dot(&d) < 0.0 {
            let norm = (e[0] * e[0] + e[1] * e[1]).sqrt();
            e = if norm > 1e-12 { [e[0] / norm, e[1] / norm] } else { [1.0, 0.0] };
        }
        error.copy_from_slice(&e);
        if input.model.jacobian_into(input.poses, self.link, &Vector3::zeros(), &mut self.full).is_err() {
            return false;
        }
        let project = (Matrix3::identity() - d * d.transpose()) / r;
        for (row, c) in axes.iter().enumerate() {
            let w_lin = project * c; // (1/r)(I − d dᵀ) c
            let w_ang = c.cross(&d);
            for col in 0..self.full.ncols() {
                let jv = Vector3::new(self.full[(0, col)], self.full[(1, col)], self.full[(2, col)]);
                let jw = Vector3::new(self.full[(3, col)], self.full[(4, col)], self.full[(5, col)]);
                // J = −∂e/∂q = (1/r) cᵀ(I − d dᵀ) J_v − (c × d)ᵀ J_ω
                jacobian[(row, col)] = w_lin.dot(&jv) - w_ang.dot(&jw);
            }
        }
        true
    }
}
