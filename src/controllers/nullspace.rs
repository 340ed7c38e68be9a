//! Main task plus posture in its null space.

use super::clamp_to_limits;
use super::clik::{Clik, norm};
use super::params::{self, ParamSet, param_set};
use super::{ControlInput, ControlReport, ControlStatus, Controller, HandPosition, Objective, Param, Posture};
use crate::error::Result;
use crate::ik::DampedInverse;
use crate::model::RobotModel;
use nalgebra::DMatrix;
use std::collections::BTreeMap;

param_set! {
    /// The parameters of `nullspace` ([`NullSpaceForm::Projected`]).
    pub struct NullSpaceParams {
        /// K in q̇ = J*K e + N k(q_rest − q).
        pub gain: f64, "1/s", Positive;
        /// Posture gain k in the null space.
        pub posture_gain: f64, "1/s", NonNegative;
        /// Damping λ of J* = Jᵀ(J Jᵀ + λ² I)⁻¹.
        pub lambda: f64, "m", NonNegative;
        /// A: under acceleration limits the hand reference changes by at most A·Δt a tick
        /// from the hand velocity of the command in force (0 = off).
        pub task_acceleration: f64, "m/s²", NonNegative;
    }
}

param_set! {
    /// The parameters of `todorov` ([`NullSpaceForm::Todorov`]).
    pub struct TodorovParams {
        /// k₁ in u = k₁ Jᵀ(y* − y) + k₂ N(q* − q).
        pub gain: f64, "rad/(m²·s)", Positive;
        /// Posture gain k₂ in the null space.
        pub posture_gain: f64, "1/s", NonNegative;
        /// Damping λ of the projector's J* at a singularity.
        pub lambda: f64, "m", NonNegative;
    }
}

/// The law of a [`NullSpace`] controller, with its parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum NullSpaceLaw {
    /// `nullspace`.
    Projected(NullSpaceParams),
    /// `todorov`.
    Todorov(TodorovParams),
}

/// Which null-space law.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NullSpaceForm {
    /// q̇ = J* K e + (I − J⁺ J) k (q_rest − q), with J* the damped inverse (Liégeois).
    Projected,
    /// Todorov's push-to-goal with a posture term: u = k₁ Jᵀ (y* − y) + k₂ N (q* − q),
    /// N = I − J⁺ J.
    Todorov,
}

/// Hand position as the main task, a rest posture in its null space. The posture term
/// moves the redundant joints (13 DoF against 3 task rows) without, to first order,
/// moving the hand: N = I − J⁺J is the exact projector (J N = 0), while the task term
/// uses the damped J*. At a singularity, where J⁺ does not exist, N comes from the damped
/// inverse and the status is `singular`. The projected form limits its hand reference
/// under acceleration limits as [`Dls`](super::Dls) does (`task_acceleration`), and damps
/// it with λ = 0.06 m: with both, the stretched arm at an unreachable target no longer
/// swings a joint every tick (50 → 3 reversals a second; docs/physics.md, "Chatter").
#[derive(Debug)]
pub struct NullSpace {
    /// The law and its parameters.
    pub law: NullSpaceLaw,
    clik: Clik,
    posture: Posture,
    projector: DMatrix<f64>,
    inverse: DampedInverse,
    posture_error: Vec<f64>,
    posture_jacobian: DMatrix<f64>,
}

impl NullSpace {
    /// Default damping λ of the projected form's J* (m). Against 0.02 (older
    /// recordings keep theirs in their header, and replay as they ran): at the
    /// stretched singular posture a damped step along the elbow has loop gain
    /// K·Δt·e·c/λ² (e the unreachable part of the error, c the second-order lever of the
    /// elbow), above 2 at λ = 0.02 and below it at 0.06.
    pub const DEFAULT_LAMBDA: f64 = 0.06;

    /// A controller for the `hand` frame, posture toward the robot's rest posture ([`Roles::rest`](crate::model::Roles::rest)).
    pub fn new(model: &RobotModel, form: NullSpaceForm) -> Result<Self> {
        let n = model.dof();
        Ok(Self {
            law: match form {
                NullSpaceForm::Projected => NullSpaceLaw::Projected(NullSpaceParams {
                    gain: 5.0,
                    posture_gain: 1.0,
                    lambda: Self::DEFAULT_LAMBDA,
                    task_acceleration: super::Dls::DEFAULT_TASK_ACCELERATION * super::arm_size(model)?.sqrt(),
                }),
                NullSpaceForm::Todorov => {
                    NullSpaceLaw::Todorov(TodorovParams { gain: 20.0, posture_gain: 1.0, lambda: 0.02 })
                }
            },
            clik: Clik::new(Box::new(HandPosition::new(model, model.hand_frame())?), model),
            posture: Posture::new(model.roles().rest.clone()),
            projector: DMatrix::zeros(n, n),
            inverse: DampedInverse::new(3, n),
            posture_error: vec![0.0; n],
            posture_jacobian: DMatrix::zeros(n, n),
        })
    }

    /// The null-space projector N of the last tick (n×n).
    pub fn projector(&self) -> &DMatrix<f64> {
        &self.projector
    }

    /// The posture objective.
    pub fn posture(&self) -> &Posture {
        &self.posture
    }
}

impl Controller for NullSpace {
    fn name(&self) -> &'static str {
        match self.law {
            NullSpaceLaw::Projected(_) => "nullspace",
            NullSpaceLaw::Todorov(_) => "todorov",
        }
    }

    fn params(&self) -> Vec<Param> {
        match &self.law {
            NullSpaceLaw::Projected(p) => p.list(),
            NullSpaceLaw::Todorov(p) => p.list(),
        }
    }

    fn set_params(&mut self, fields: &BTreeMap<String, String>) -> Result<()> {
        let name = self.name();
        self.law = match &self.law {
            NullSpaceLaw::Projected(p) => NullSpaceLaw::Projected(params::with(name, p, fields)?),
            NullSpaceLaw::Todorov(p) => NullSpaceLaw::Todorov(params::with(name, p, fields)?),
        };
        Ok(())
    }

    fn command(&mut self, input: &ControlInput, qdot: &mut [f64]) -> ControlReport {
        qdot.fill(0.0);
        let n = self.projector.ncols();
        // (K, k, λ, A) of the projected form; Todorov's k₁ acts below, not through e.
        let (gain, posture_gain, lambda, task_acceleration) = match self.law {
            NullSpaceLaw::Projected(p) => (p.gain, p.posture_gain, p.lambda, p.task_acceleration),
            NullSpaceLaw::Todorov(p) => (0.0, p.posture_gain, p.lambda, 0.0),
        };
        if qdot.len() != n {
            return ControlReport::infeasible();
        }
        let Some(eval) = self.clik.evaluate(input, gain) else { return ControlReport::infeasible() };
        self.clik.limit_reference_change(input, task_acceleration);
        if !self.posture.evaluate(input, &mut self.posture_error, &mut self.posture_jacobian) {
            return ControlReport::infeasible();
        }
        let j = &self.clik.jacobian;
        // N = I − J⁺J exactly (λ = 0), so the posture term cannot move the hand; only at a
        // singularity, where J⁺ does not exist, the damped projector is used (reported).
        let exact = self.inverse.factor(j, 3, 0.0);
        if !exact && !self.inverse.factor(j, 3, lambda.max(1e-6)) {
            return ControlReport { status: ControlStatus::Singular, unclamped_norm: f64::INFINITY, ..eval.report() };
        }
        self.inverse.projector(j, &mut self.projector);
        match self.law {
            NullSpaceLaw::Projected(_) => {
                // Task term with the damped inverse J* = Jᵀ(J Jᵀ + λ² I)⁻¹.
                if !(self.clik.solve(lambda, qdot)) {
                    return ControlReport {
                        status: ControlStatus::Singular,
                        unclamped_norm: f64::INFINITY,
                        ..eval.report()
                    };
                }
            }
            NullSpaceLaw::Todorov(p) => {
                for (c, v) in qdot.iter_mut().enumerate() {
                    *v = p.gain * (0..3).map(|r| j[(r, c)] * self.clik.error[r]).sum::<f64>();
                }
            }
        }
        for (a, v) in qdot.iter_mut().enumerate() {
            *v += posture_gain * (0..n).map(|b| self.projector[(a, b)] * self.posture_error[b]).sum::<f64>();
        }
        let unclamped_norm = norm(qdot);
        let saturated = clamp_to_limits(input.model, input.q, input.dt, qdot);
        let status = ControlStatus::of(!exact, saturated);
        ControlReport { status, unclamped_norm, ..eval.report() }
    }
}
