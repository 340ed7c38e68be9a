//! The shared core of the resolved-rate controllers: evaluate one objective, then
//! q̇ = J* (ẋ_d + K e) with a damped inverse J* (CLIK, Siciliano).

use super::{ControlInput, ControlReport, ControlStatus, Objective, clamp_to_limits};
use crate::error::Result;
use crate::ik::DampedInverse;
use crate::model::RobotModel;
use crate::model::manipulability;
use nalgebra::{DMatrix, Vector3};
use std::sync::OnceLock;

/// One objective with its buffers, and optionally a joint mask (columns outside the
/// mask are zeroed, so only those joints move).
pub(crate) struct Clik {
    pub objective: Box<dyn Objective>,
    pub error: Vec<f64>,
    pub reference: Vec<f64>,
    pub jacobian: DMatrix<f64>,
    pub solver: DampedInverse,
    mask: Option<Vec<bool>>,
    /// J q̇ of the command in force (k entries; [`Clik::limit_reference_change`]).
    followed: Vec<f64>,
    /// Whether [`Clik::solve`] uses the sharp filter ([`DampedInverse::factor_sharp`]).
    pub sharp: bool,
}

/// What evaluating the objective gave.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Evaluation {
    pub error_norm: f64,
    pub manipulability: f64,
}

impl Evaluation {
    /// A report with this evaluation's error and manipulability (status ok, nothing clamped).
    pub fn report(&self) -> ControlReport {
        ControlReport {
            status: ControlStatus::Ok,
            error_norm: self.error_norm,
            manipulability: self.manipulability,
            unclamped_norm: 0.0,
        }
    }
}

impl Clik {
    pub fn new(objective: Box<dyn Objective>, model: &RobotModel) -> Self {
        let (k, n) = (objective.dim(), model.dof());
        Self {
            objective,
            error: vec![0.0; k],
            reference: vec![0.0; k],
            jacobian: DMatrix::zeros(k, n),
            solver: DampedInverse::new(k, n),
            mask: None,
            followed: vec![0.0; k],
            sharp: false,
        }
    }

    /// Restricts motion to the joints where `mask` is true.
    pub fn with_mask(mut self, mask: Vec<bool>) -> Self {
        self.mask = Some(mask);
        self
    }

    /// Evaluates e and J (masked), and the reference ẋ_d + K e into `reference`.
    pub fn evaluate(&mut self, input: &ControlInput, gain: f64) -> Option<Evaluation> {
        if input.q.len() != self.jacobian.ncols()
            || !self.objective.evaluate(input, &mut self.error, &mut self.jacobian)
        {
            return None;
        }
        if let Some(mask) = &self.mask {
            for (c, &keep) in mask.iter().enumerate() {
                if !keep {
                    self.jacobian.column_mut(c).fill(0.0);
                }
            }
        }
        self.objective.velocity(input, &mut self.reference);
        for (r, e) in self.reference.iter_mut().zip(&self.error) {
            *r += gain * e;
        }
        let k = self.error.len();
        Some(Evaluation {
            error_norm: self.error.iter().map(|e| e * e).sum::<f64>().sqrt(),
            manipulability: task_manipulability(&self.jacobian, k),
        })
    }

    /// Under acceleration limits (`input.acceleration`), limits how fast the reference
    /// may change: with u = J q̇ₖ₋₁ the task velocity the command in force
    /// (`input.command`, rad/s) gives and most = `task_acceleration` (m/s² for the hand
    /// position) × Δt, the reference v becomes u + min(1, most / ‖v − u‖)(v − u), so it
    /// asks at most `most` more than the arm already does, in the direction it asked. A
    /// reference the arm can follow within its acceleration limits keeps a solver's
    /// optimum inside them, instead of pinned to their corners and jumping between them
    /// from tick to tick (bang-bang chatter). Nothing changes without the limits, when the
    /// command does not have n entries or `task_acceleration` is not positive and finite
    /// (0 = off).
    pub fn limit_reference_change(&mut self, input: &ControlInput, task_acceleration: f64) {
        let (command, most) = (input.command, task_acceleration * input.dt);
        if input.acceleration.is_none() || command.len() != self.jacobian.ncols() || !(most > 0.0 && most.is_finite()) {
            return;
        }
        let mut gap2 = 0.0;
        for (r, (u, v)) in self.followed.iter_mut().zip(&self.reference).enumerate() {
            *u = self.jacobian.row(r).iter().zip(command).map(|(j, c)| j * c).sum();
            gap2 += (v - *u).powi(2);
        }
        let gap = gap2.sqrt();
        if gap > most {
            for (v, u) in self.reference.iter_mut().zip(&self.followed) {
                *v = u + most / gap * (*v - u);
            }
        }
    }

    /// out = Jᵀ (J Jᵀ + λ² I)⁻¹ reference, or with [`Clik::sharp`] Jᵀ A (A² + λ⁴ I)⁻¹
    /// reference, A = J Jᵀ ([`DampedInverse::factor_sharp`]). False if the system is
    /// singular (λ = 0) or `out` does not have n entries; `out` is then zero.
    pub fn solve(&mut self, lambda: f64, out: &mut [f64]) -> bool {
        let k = self.error.len();
        let factored = if self.sharp {
            self.solver.factor_sharp(&self.jacobian, k, lambda)
        } else {
            self.solver.factor(&self.jacobian, k, lambda)
        };
        if !(factored && self.solver.apply(&self.jacobian, &self.reference, out)) {
            out.fill(0.0);
            return false;
        }
        true
    }

    /// The whole resolved-rate tick: evaluate; under acceleration limits, let the
    /// reference ask at most `task_acceleration` × Δt more than the command in force gives
    /// ([`Clik::limit_reference_change`]; 0 = off); q̇ = J*(ẋ_d + K e) with the damping
    /// `damping(w)` for manipulability w (through the sharp filter with [`Clik::sharp`]);
    /// clamp. Status `singular` when J Jᵀ cannot be inverted or w < `singular_below`,
    /// `saturated` when clamped, `infeasible` when the objective has no target or a buffer
    /// has the wrong size.
    pub fn command(
        &mut self,
        input: &ControlInput,
        gain: f64,
        task_acceleration: f64,
        damping: impl Fn(f64) -> f64,
        singular_below: f64,
        qdot: &mut [f64],
    ) -> ControlReport {
        qdot.fill(0.0);
        if qdot.len() != self.jacobian.ncols() {
            return ControlReport::infeasible();
        }
        let Some(eval) = self.evaluate(input, gain) else { return ControlReport::infeasible() };
        self.limit_reference_change(input, task_acceleration);
        let solved = self.solve(damping(eval.manipulability), qdot);
        let unclamped_norm = if solved { norm(qdot) } else { f64::INFINITY };
        let saturated = clamp_to_limits(input.model, input.q, input.dt, qdot);
        let status = ControlStatus::of(!solved || eval.manipulability < singular_below, saturated);
        ControlReport { status, unclamped_norm, ..eval.report() }
    }
}

/// √det(J Jᵀ) of a k-row task Jacobian; NaN for tasks of more than 6 rows (posture).
pub(crate) fn task_manipulability(j: &DMatrix<f64>, k: usize) -> f64 {
    if k <= 6 { manipulability(j, 0..k) } else { f64::NAN }
}

/// ‖v‖ (Euclidean).
pub(crate) fn norm(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// The size of `model`'s arm for weights tuned on the humanoid (the QP's, the reference
/// limit's), relative to it: s = s₀(model) / s₀(humanoid), s₀ = ‖J(q_rest)‖²_F / 3 the
/// mean squared singular value of the hand-position Jacobian at the rest posture
/// (m²/rad²). μ‖q̇‖² and λ‖q̇ − q̇ₖ₋₁‖² compete with ‖J q̇‖², so weights tuned on one arm
/// scale with s on another; a hand acceleration the joints give scales with √s. Exactly
/// 1 for the humanoid; 0.22 for the SO-101, 0.6 for the Panda, 0.8 for the UR5, 1.6 for
/// the UR10.
pub fn arm_size(model: &RobotModel) -> Result<f64> {
    static HUMANOID: OnceLock<f64> = OnceLock::new();
    let humanoid = match HUMANOID.get() {
        Some(&s) => s,
        None => {
            let s = hand_jacobian_size(&RobotModel::humanoid()?)?;
            *HUMANOID.get_or_init(|| s)
        }
    };
    let own = hand_jacobian_size(model)?;
    Ok(if own > 0.0 && humanoid > 0.0 { own / humanoid } else { 1.0 })
}

/// s₀ = ‖J(q_rest)‖²_F / 3 of the hand-position Jacobian (m²/rad²).
fn hand_jacobian_size(model: &RobotModel) -> Result<f64> {
    let hand = model.link_id(model.hand_frame())?;
    let j = model.jacobian(&model.roles().rest, hand, &Vector3::zeros())?;
    Ok(j.rows(0, 3).iter().map(|x| x * x).sum::<f64>() / 3.0)
}
