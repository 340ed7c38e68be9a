//! Pseudoinverse CLIK: q̇ = J⁺ (ẋ_d + K e).

use super::clik::{Clik, singular_below_param};
use super::{ControlInput, ControlReport, Controller, HandPosition, Param};
use super::{positive, unknown_param};
use crate::error::Result;
use crate::model::RobotModel;

/// Closed-loop inverse kinematics with the Moore–Penrose pseudoinverse of the hand
/// position Jacobian, J⁺ = Jᵀ (J Jᵀ)⁻¹ (full row rank), and q̇ = J⁺ (ẋ_d + K e): the
/// minimum-norm joint velocity that makes the hand error decay as ė = −K e. Exact away
/// from singularities; near one, J⁺ — and q̇ — blow up (the clamp then saturates it).
/// Status: `singular` when √det(J Jᵀ) < `singular_below` or J Jᵀ cannot be inverted
/// (then the command is zero), `saturated` when clamped.
#[derive(Debug)]
pub struct Pinv {
    /// Error gain K (1/s).
    pub gain: f64,
    /// Manipulability below which the status is `singular` (m³).
    pub singular_below: f64,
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
            gain: Self::DEFAULT_GAIN,
            singular_below: 1e-3,
            clik: Clik::new(Box::new(HandPosition::new(model, model.hand_frame())?), model),
        })
    }
}

impl Controller for Pinv {
    fn name(&self) -> &'static str {
        "pinv"
    }

    fn params(&self) -> Vec<Param> {
        vec![
            Param { name: "gain", value: self.gain, unit: "1/s", doc: "K in q̇ = J⁺(ẋ_d + K e)" },
            singular_below_param(self.singular_below),
        ]
    }

    fn set_param(&mut self, name: &str, value: f64) -> Result<()> {
        match name {
            "gain" => self.gain = positive(name, value, false)?,
            "singular_below" => self.singular_below = positive(name, value, true)?,
            _ => return Err(unknown_param(&self.params(), name)),
        }
        Ok(())
    }

    fn command(&mut self, input: &ControlInput, qdot: &mut [f64]) -> ControlReport {
        self.clik.command(input, self.gain, 0.0, |_| 0.0, self.singular_below, qdot)
    }
}
