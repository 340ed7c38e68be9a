//! Damped least squares: q̇ = Jᵀ (J Jᵀ + λ² I)⁻¹ (ẋ_d + K e).

use super::clik::{Clik, norm};
use super::{ControlInput, ControlReport, ControlStatus, Controller, HandPosition, Param};
use super::{clamp_to_limits, positive, unknown_param};
use crate::error::Result;
use crate::model::RobotModel;

/// Damped least squares (Wampler; Nakamura–Hanafusa) on the hand position:
/// J* = Jᵀ (J Jᵀ + λ² I)⁻¹, q̇ = J* (ẋ_d + K e). The damping bounds ‖q̇‖ by
/// ‖ẋ_d + K e‖ / (2λ) at any configuration, at the price of a tracking error near
/// singularities. With `adaptive_below` = w₀ > 0 the damping adapts to the
/// manipulability w = √det(J Jᵀ): λ² = λ_max² (1 − (w/w₀)²) for w < w₀, else 0 (exact
/// pseudoinverse away from singularities). Status `singular` while the adaptive
/// damping is engaged (w < w₀), `saturated` when clamped.
#[derive(Debug)]
pub struct Dls {
    /// Error gain K (1/s).
    pub gain: f64,
    /// Damping λ, or λ_max when adaptive (m).
    pub lambda: f64,
    /// Manipulability w₀ below which the damping adapts; 0 = constant damping (m³).
    pub adaptive_below: f64,
    clik: Clik,
}

impl Dls {
    /// Default error gain K (1/s).
    pub const DEFAULT_GAIN: f64 = 5.0;
    /// Default damping λ (m).
    pub const DEFAULT_LAMBDA: f64 = 0.05;

    /// A controller for the `hand` frame of `model` with constant damping.
    pub fn new(model: &RobotModel) -> Result<Self> {
        Ok(Self {
            gain: Self::DEFAULT_GAIN,
            lambda: Self::DEFAULT_LAMBDA,
            adaptive_below: 0.0,
            clik: Clik::new(Box::new(HandPosition::new(model, "hand")?), model),
        })
    }

    /// The damping λ for manipulability `w` (m).
    pub fn damping(&self, w: f64) -> f64 {
        if self.adaptive_below <= 0.0 {
            self.lambda
        } else if w < self.adaptive_below {
            self.lambda * (1.0 - (w / self.adaptive_below).powi(2)).sqrt()
        } else {
            0.0
        }
    }
}

impl Controller for Dls {
    fn name(&self) -> &'static str {
        "dls"
    }

    fn params(&self) -> Vec<Param> {
        vec![
            Param { name: "gain", value: self.gain, unit: "1/s", doc: "K in q̇ = J*(ẋ_d + K e)" },
            Param { name: "lambda", value: self.lambda, unit: "m", doc: "damping λ (λ_max when adaptive)" },
            Param {
                name: "adaptive_below",
                value: self.adaptive_below,
                unit: "m³",
                doc: "w₀: damp only where √det(J Jᵀ) < w₀, λ² = λ_max²(1 − (w/w₀)²); 0 = constant λ",
            },
        ]
    }

    fn set_param(&mut self, name: &str, value: f64) -> Result<()> {
        match name {
            "gain" => self.gain = positive(name, value, false)?,
            "lambda" => self.lambda = positive(name, value, true)?,
            "adaptive_below" => self.adaptive_below = positive(name, value, true)?,
            _ => return Err(unknown_param(&self.params(), name)),
        }
        Ok(())
    }

    fn command(&mut self, input: &ControlInput, qdot: &mut [f64]) -> ControlReport {
        qdot.fill(0.0);
        let Some(eval) = self.clik.evaluate(input, self.gain) else { return ControlReport::infeasible() };
        let lambda = self.damping(eval.manipulability);
        let solved = self.clik.solve(lambda, qdot);
        let unclamped_norm = if solved { norm(qdot) } else { f64::INFINITY };
        let saturated = clamp_to_limits(input.model, input.q, input.dt, qdot);
        let engaged = self.adaptive_below > 0.0 && eval.manipulability < self.adaptive_below;
        let status = if !solved || engaged {
            ControlStatus::Singular
        } else if saturated {
            ControlStatus::Saturated
        } else {
            ControlStatus::Ok
        };
        ControlReport { status, error_norm: eval.error_norm, manipulability: eval.manipulability, unclamped_norm }
    }
}
