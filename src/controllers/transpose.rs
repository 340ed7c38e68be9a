//! Jacobian-transpose push-to-goal: q̇ = k Jᵀ (y* − y).

use super::params::{param_methods, param_set};
use super::{ControlInput, ControlReport, ControlStatus, Controller, HandPosition, Objective, clamp_to_limits};
use crate::error::Result;
use crate::model::{RobotModel, manipulability};
use nalgebra::DMatrix;

param_set! {
    /// The parameters of [`Transpose`].
    pub struct TransposeParams {
        /// k in q̇ = k Jᵀ(y* − y): hand speed ≈ k J Jᵀ e.
        pub gain: f64, "rad/(m²·s)", Positive;
    }
}

/// The simplest reaching law (Schaal; Todorov's "push toward the goal"): the hand
/// position error e = y* − y (m) is pulled back through the Jacobian transpose,
/// q̇ = k Jᵀ e (rad/s), then clamped to the robot's limits. It needs no inverse, so it
/// never blows up at singularities, but it slows down where J Jᵀ is small.
#[derive(Debug, Clone)]
pub struct Transpose {
    /// The law's parameters.
    pub params: TransposeParams,
    objective: HandPosition,
    error: [f64; 3],
    jacobian: DMatrix<f64>,
}

impl Transpose {
    /// Default gain k (rad/(m²·s)).
    pub const DEFAULT_GAIN: f64 = 20.0;

    /// A controller for the `hand` frame of `model`.
    pub fn new(model: &RobotModel) -> Result<Self> {
        Ok(Self {
            params: TransposeParams { gain: Self::DEFAULT_GAIN },
            objective: HandPosition::new(model, model.hand_frame())?,
            error: [0.0; 3],
            jacobian: DMatrix::zeros(3, model.dof()),
        })
    }
}

impl Controller for Transpose {
    fn name(&self) -> &'static str {
        "transpose"
    }

    param_methods!();

    fn command(&mut self, input: &ControlInput, qdot: &mut [f64]) -> ControlReport {
        qdot.fill(0.0);
        let n = self.jacobian.ncols();
        if qdot.len() != n || input.q.len() != n || !self.objective.evaluate(input, &mut self.error, &mut self.jacobian)
        {
            return ControlReport::infeasible();
        }
        for (i, v) in qdot.iter_mut().enumerate() {
            let column = self.jacobian.column(i);
            *v = self.params.gain * (column[0] * self.error[0] + column[1] * self.error[1] + column[2] * self.error[2]);
        }
        let unclamped_norm = qdot.iter().map(|v| v * v).sum::<f64>().sqrt();
        let saturated = clamp_to_limits(input.model, input.q, input.dt, qdot);
        ControlReport {
            unclamped_norm,
            status: ControlStatus::of(false, saturated),
            error_norm: (self.error[0].powi(2) + self.error[1].powi(2) + self.error[2].powi(2)).sqrt(),
            manipulability: manipulability(&self.jacobian, 0..3),
        }
    }
}
