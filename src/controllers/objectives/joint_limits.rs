//! Objective: keep clear of joint limits.

use crate::controllers::{ControlInput, Objective};
use crate::model::RobotModel;
use nalgebra::DMatrix;

/// Joint-limit avoidance: inside a band of `margin` × range next to each limit the
/// error pushes back toward the free interior, elsewhere it is 0:
/// eᵢ = max(0, lᵢ + m rᵢ − qᵢ) − max(0, qᵢ − (uᵢ − m rᵢ)) (rad), and J = −∂e/∂q:
/// Jᵢᵢ = 1 inside a band, 0 outside. Continuous joints contribute 0.
#[derive(Debug, Clone)]
pub struct JointLimits {
    lower: Vec<f64>,
    upper: Vec<f64>,
}

impl JointLimits {
    /// Avoidance with a band of `margin` (fraction of each joint's range, 0–0.5).
    pub fn new(model: &RobotModel, margin: f64) -> Self {
        let m = margin.clamp(0.0, 0.5);
        let (lower, upper) = model
            .limits()
            .map(|l| {
                let r = l.upper - l.lower;
                if r.is_finite() { (l.lower + m * r, l.upper - m * r) } else { (f64::NEG_INFINITY, f64::INFINITY) }
            })
            .unzip();
        Self { lower, upper }
    }
}

impl Objective for JointLimits {
    fn name(&self) -> &'static str {
        "joint_limits"
    }

    fn dim(&self) -> usize {
        self.lower.len()
    }

    fn evaluate(&mut self, input: &ControlInput, error: &mut [f64], jacobian: &mut DMatrix<f64>) -> bool {
        let n = self.lower.len();
        if input.q.len() != n || error.len() != n || jacobian.shape() != (n, n) {
            return false;
        }
        jacobian.fill(0.0);
        for i in 0..n {
            let q = input.q[i];
            error[i] = (self.lower[i] - q).max(0.0) - (q - self.upper[i]).max(0.0);
            jacobian[(i, i)] = if q < self.lower[i] || q > self.upper[i] { 1.0 } else { 0.0 };
        }
        true
    }
}
