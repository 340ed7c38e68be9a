//! Damped least squares: q̇ = Jᵀ (J Jᵀ + λ² I)⁻¹ (ẋ_d + K e).

use super::clik::Clik;
use super::params::{param_methods, param_set};
use super::{ControlInput, ControlReport, Controller, HandPose, HandPosition};
use crate::error::Result;
use crate::model::{RobotModel, Workspace};

param_set! {
    /// The parameters of [`Dls`] (`dls` and `dls_pose`).
    pub struct DlsParams {
        /// K in q̇ = J*(ẋ_d + K e).
        pub gain: f64, "1/s", Positive;
        /// Damping λ (λ_max when adaptive).
        pub lambda: f64, "m", NonNegative;
        /// w₀: damp only where √det(J Jᵀ) < w₀, λ² = λ_max²(1 − (w/w₀)²); 0 = constant λ.
        pub adaptive_below: f64, "m³", NonNegative;
        /// √det(J Jᵀ) below which the status is singular (m³·rad³ for `dls_pose`).
        pub singular_below: f64, "m³", NonNegative;
        /// A: under acceleration limits the hand reference changes by at most A·Δt a tick
        /// from the hand velocity of the command in force (0 = off).
        pub task_acceleration: f64, "m/s²", NonNegative;
        /// The filter along each singular direction of J (σ, m/rad): false = damped least
        /// squares' σ/(σ² + λ²); true = the sharp filter σ³/(σ⁴ + λ⁴), q̇ = Jᵀ A (A² +
        /// λ⁴ I)⁻¹ (ẋ_d + K e) with A = J Jᵀ, which leaves directions that move the hand
        /// little per radian almost still (a stretched arm's slow roll toward an
        /// unreachable target; the Sawyer's profile sets it).
        #[serde(deserialize_with = "super::params::switch")]
        pub sharp_filter: bool, "switch", Any;
    }
}

/// Damped least squares (Wampler; Nakamura–Hanafusa) on the hand position:
/// J* = Jᵀ (J Jᵀ + λ² I)⁻¹, q̇ = J* (ẋ_d + K e). The damping bounds ‖q̇‖ by
/// ‖ẋ_d + K e‖ / (2λ) at any configuration, at the price of a tracking error near
/// singularities. With `adaptive_below` = w₀ > 0 the damping adapts to the
/// manipulability w = √det(J Jᵀ): λ² = λ_max² (1 − (w/w₀)²) for w < w₀, else 0 (exact
/// pseudoinverse away from singularities). Status `singular` while the adaptive
/// damping is engaged (w < w₀) or w < `singular_below`, `saturated` when clamped.
#[derive(Debug)]
pub struct Dls {
    /// The law's parameters.
    pub params: DlsParams,
    name: &'static str,
    clik: Clik,
}

impl Dls {
    /// Default error gain K (1/s).
    pub const DEFAULT_GAIN: f64 = 5.0;
    /// Default damping λ on the humanoid (m; × the arm's reach relative to the
    /// humanoid's on another arm, [`Workspace::scale`]: a damping of 5 cm is a tenth of
    /// the humanoid's reach and too little for the UR10's, whose `unreachable` it left at
    /// 0 % against 95 % with 8 cm).
    pub const DEFAULT_LAMBDA: f64 = 0.05;
    /// Default A (m/s²) on the humanoid (× √[`arm_size`](super::arm_size) on another
    /// arm), as the QP's: it stops the stretched arm swinging at an unreachable target
    /// (50 → 3 reversals of a joint in a second; docs/physics.md, "Chatter").
    /// Recordings made before it replay with 0, off.
    pub const DEFAULT_TASK_ACCELERATION: f64 = 10.0;

    /// A controller for the `hand` frame of `model` with constant damping.
    pub fn new(model: &RobotModel) -> Result<Self> {
        Ok(Self {
            params: DlsParams {
                gain: Self::DEFAULT_GAIN,
                lambda: Self::DEFAULT_LAMBDA * Workspace::of(model)?.scale,
                adaptive_below: 0.0,
                singular_below: 1e-3,
                task_acceleration: Self::DEFAULT_TASK_ACCELERATION * super::arm_size(model)?.sqrt(),
                sharp_filter: false,
            },
            name: "dls",
            clik: Clik::new(Box::new(HandPosition::new(model, model.hand_frame())?), model),
        })
    }

    /// `dls_pose`: the same law on the 6-row hand pose task (position, m, and orientation,
    /// rad; [`HandPose`]), for tasks that set a hand orientation. Its manipulability is in
    /// m³·rad³, so `singular_below` defaults to 1e-4; its reference is not limited
    /// (`task_acceleration` 0: one hand acceleration does not bound a reference of m/s and
    /// rad/s).
    pub fn pose(model: &RobotModel) -> Result<Self> {
        let dls = Self::new(model)?;
        Ok(Self {
            params: DlsParams { singular_below: 1e-4, task_acceleration: 0.0, ..dls.params },
            name: "dls_pose",
            clik: Clik::new(Box::new(HandPose::new(model, model.hand_frame())?), model),
        })
    }

    /// The damping λ for manipulability `w` (m).
    pub fn damping(&self, w: f64) -> f64 {
        Self::damping_for(self.params.lambda, self.params.adaptive_below, w)
    }

    fn damping_for(lambda: f64, w0: f64, w: f64) -> f64 {
        if w0 <= 0.0 {
            lambda
        } else if w < w0 {
            lambda * (1.0 - (w / w0).powi(2)).sqrt()
        } else {
            0.0
        }
    }
}

impl Controller for Dls {
    fn name(&self) -> &'static str {
        self.name
    }

    param_methods!();

    fn command(&mut self, input: &ControlInput, qdot: &mut [f64]) -> ControlReport {
        let p = self.params;
        let damping = |w: f64| Self::damping_for(p.lambda, p.adaptive_below, w);
        self.clik.sharp = p.sharp_filter;
        self.clik.command(input, p.gain, p.task_acceleration, damping, p.singular_below.max(p.adaptive_below), qdot)
    }
}
