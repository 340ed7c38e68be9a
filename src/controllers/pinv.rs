//! Pseudoinverse CLIK: q̇ = J⁺ (ẋ_d + K e).

use super::clik::Clik;
use super::params::{param_methods, param_set};
use super::{ControlInput, ControlReport, Controller, HandPosition};
use crate::error::Result;
use crate::model::RobotModel;

param_set! {
    /// The parameters of [`Pinv`].
    pub struct PinvParams {
        /// K in q̇ = J⁺(ẋ_d + K e).
        pub gain: f64, "1/s", Positive;
        /// √det(J Jᵀ) below which the status is singular.
        pub singular_below: f64, "m³", NonNegative;
    }
}

/// Closed-loop inverse kinematics with the Moore–Penrose pseudoinverse of the hand
/// position Jacobian, J⁺ = Jᵀ (J Jᵀ)⁻¹ (full row rank), and q̇ = J⁺ (ẋ_d + K e): the
/// minimum-norm joint velocity that makes the hand error decay as ė = −K e. Exact away
/// from singularities; near one, J⁺ — and q̇ — blow up (the clamp then saturates it).
/// Status: `singular` when √det(J Jᵀ) < `singular_below` or J Jᵀ cannot be inverted
/// (then the command is zero), `saturated` when clamped.
#[derive(Debug)]
pub struct Pinv {
    /// The law's parameters.
    pub params: PinvParams,
    clik: Clik,
}

impl std::fmt::Debug for Clik {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Clik").field("objective", &self.objective.name()).finish()
    }
}

impl Pinv {
    /// Default error gain K (1/s).
    pub const DEFAULT_GAIN: f64 = 5.0;

    /// A controller for the `hand` frame of `model`.
    pub fn new(model: &RobotModel) -> Result<Self> {
        Ok(Self {
            params: PinvParams { gain: Self::DEFAULT_GAIN, singular_below: 1e-3 },
            clik: Clik::new(Box::new(HandPosition::new(model, model.hand_frame())?), model),
        })
    }
}

impl Controller for Pinv {
    fn name(&self) -> &'static str {
        "pinv"
    }

    param_methods!();

    fn command(&mut self, input: &ControlInput, qdot: &mut [f64]) -> ControlReport {
        self.clik.command(input, self.params.gain, 0.0, |_| 0.0, self.params.singular_below, qdot)
    }
}
