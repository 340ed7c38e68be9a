//! Objective: point the line of sight at a target.

use crate::controllers::{ControlInput, Objective};
use crate::error::Result;
use crate::model::{LinkId, RobotModel};
use nalgebra::{DMatrix, Matrix3, Vector3};

/// Gaze objective for a camera frame C at p with axes (c_x, c_y, c_z) in world, line of
/// sight c_x, and target t. With r = ‖t − p‖, d = (t − p)/r, x = c_x·d and the lateral
/// components s = (c_y·d, c_z·d), ρ = ‖s‖, the angle off the line of sight is
/// θ = atan2(ρ, x) and the error is
/// e = θ s/ρ (2 rows, rad): the angle, in the direction of the target as seen in the
/// image (≈ azimuth and elevation for small angles). ‖e‖ = θ, so it is zero only when
/// the camera looks at the target, never when it looks away (a target behind the camera
/// has θ near π). Roll about the line of sight is free, so the task is 2-D.
/// With J_v, J_ω the world-aligned Jacobian rows of C, ∂(c·d)/∂q = (c × d)ᵀ J_ω −
/// (1/r) cᵀ (I − d dᵀ) J_v for each axis c, and by the chain rule
/// ∂e/∂q = [(θ/ρ) I + (xρ − θ)/ρ³ s sᵀ] ∂s/∂q − s ∂x/∂q; J = −∂e/∂q.
/// Needs `Goal::gaze_point`.
#[derive(Debug, Clone)]
pub struct Gaze {
    link: LinkId,
    full: DMatrix<f64>,
}

impl Gaze {
    /// Objective for frame `frame` (the profile's gaze frame; line of sight = its +x axis).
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
        let c = [pose.rotation * Vector3::x(), pose.rotation * Vector3::y(), pose.rotation * Vector3::z()];
        let x = c[0].dot(&d);
        let lateral = [c[1].dot(&d), c[2].dot(&d)];
        let rho = (lateral[0] * lateral[0] + lateral[1] * lateral[1]).sqrt();
        // e = θ s/ρ and its partial derivatives A = ∂e/∂s (2×2), b = ∂e/∂x (2).
        let (e, a, b) = if rho > 1e-9 {
            let theta = rho.atan2(x);
            let k = (x * rho - theta) / (rho * rho * rho);
            let a = [
                [theta / rho + k * lateral[0] * lateral[0], k * lateral[0] * lateral[1]],
                [k * lateral[1] * lateral[0], theta / rho + k * lateral[1] * lateral[1]],
            ];
            ([theta / rho * lateral[0], theta / rho * lateral[1]], a, [-lateral[0], -lateral[1]])
        } else if x > 0.0 {
            ([lateral[0] / x, lateral[1] / x], [[1.0 / x, 0.0], [0.0, 1.0 / x]], [0.0, 0.0])
        } else {
            // Exactly behind: any direction is as good; turn about the camera's z axis.
            let pi = std::f64::consts::PI;
            ([pi, 0.0], [[pi, 0.0], [0.0, pi]], [0.0, 0.0])
        };
        error.copy_from_slice(&e);
        if input.model.jacobian_into(input.poses, self.link, &Vector3::zeros(), &mut self.full).is_err() {
            return false;
        }
        let project = (Matrix3::identity() - d * d.transpose()) / r;
        // Rows ∂(c·d)/∂q = (c × d)ᵀ J_ω − (1/r) cᵀ(I − d dᵀ) J_v, as (angular, linear) weights.
        let weights: [(Vector3<f64>, Vector3<f64>); 3] = c.map(|axis| (axis.cross(&d), project * axis));
        for col in 0..self.full.ncols() {
            let jv = Vector3::new(self.full[(0, col)], self.full[(1, col)], self.full[(2, col)]);
            let jw = Vector3::new(self.full[(3, col)], self.full[(4, col)], self.full[(5, col)]);
            let grad = weights.map(|(w_ang, w_lin)| w_ang.dot(&jw) - w_lin.dot(&jv));
            for row in 0..2 {
                let de = a[row][0] * grad[1] + a[row][1] * grad[2] + b[row] * grad[0];
                jacobian[(row, col)] = -de;
            }
        }
        true
    }
}
