//! Strict hierarchical task priority over any number of levels.

use super::clamp_to_limits;
use super::clik::{norm, task_manipulability};
use super::params::{self, ParamSet, param_set};
use super::{ControlInput, ControlReport, ControlStatus, Controller, Gaze, HandPosition, Objective, Param, Posture};
use crate::error::Result;
use crate::ik::DampedInverse;
use crate::model::RobotModel;
use nalgebra::DMatrix;
use std::collections::BTreeMap;

param_set! {
    /// The parameters of [`Priority`]: its damping and each level's gain Kᵢ.
    pub struct PriorityParams {
        /// λ of every level (0 = strict; > 0 = singularity-robust).
        pub damping: f64, "m or rad", NonNegative;
        /// Gain Kᵢ of the gaze level (robots with a gaze frame only).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        pub gaze_gain: Option<f64>, "1/s", NonNegative;
        /// Gain Kᵢ of the hand-position level.
        pub hand_gain: f64, "1/s", NonNegative;
        /// Gain Kᵢ of the rest-posture level.
        pub posture_gain: f64, "1/s", NonNegative;
    }
}

/// Damping floor for levels below the first, whose projected Jacobians are rank
/// deficient by construction (rad or m).
const LOWER_LEVEL_DAMPING: f64 = 1e-4;

struct Level {
    objective: Box<dyn Objective>,
    /// Kᵢ (1/s), from [`PriorityParams`].
    gain: f64,
    error: Vec<f64>,
    reference: Vec<f64>,
    jacobian: DMatrix<f64>,
    projected: DMatrix<f64>,
}

/// Recursive null-space projection (Siciliano–Slotine 1991) with augmented Jacobians.
/// With N₀ = I, q̇₀ = 0 and, for level i with error eᵢ, gain Kᵢ, Jacobian Jᵢ:
/// J̃ᵢ = Jᵢ Nᵢ₋₁, q̇ᵢ = q̇ᵢ₋₁ + J̃ᵢ* (ẋ_d,i + Kᵢ eᵢ − Jᵢ q̇ᵢ₋₁), and
/// Nᵢ = I − J_Aᵀ (J_A J_Aᵀ + λ² I)⁻¹ J_A with the augmented Jacobian J_A = [J₁; …; Jᵢ],
/// where J̃* = J̃ᵀ (J̃ J̃ᵀ + λ² I)⁻¹. Every correction lies in the range of Nᵢ₋₁, so a
/// lower level never changes the velocity of a higher one; Nᵢ is computed undamped from
/// J_A so it stays an exact projector (a projector built from a damped J̃* leaks, and the
/// next level amplifies the leak). λ = 0 (default) solves every level exactly; λ > 0
/// damps each level's J̃* (the singularity-robust variant, Chiaverini) while keeping
/// strictness. The last level may have more rows than freedoms left (a posture) and is
/// solved with a 1e-4 damping floor. Default stack: gaze at the target, then hand
/// position, then posture. Status `singular` when a level above the last or J_A loses
/// rank (the floor is used then), `saturated` when clamped. A level whose target the goal
/// does not set (no hand target in a gaze task) is skipped; `infeasible` only when no
/// level has a target. The report's error and manipulability are those
/// of the main (hand-position) level.
pub struct Priority {
    levels: Vec<Level>,
    params: PriorityParams,
    main: usize,
    nullspace: DMatrix<f64>,
    augmented: DMatrix<f64>,
    inverse: DampedInverse,
    augmented_inverse: DampedInverse,
    delta: Vec<f64>,
    residual: Vec<f64>,
}

impl std::fmt::Debug for Priority {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let names: Vec<_> = self.levels.iter().map(|l| l.objective.name()).collect();
        f.debug_struct("Priority").field("levels", &names).field("params", &self.params).finish()
    }
}

impl Priority {
    /// A stack of objectives from highest to lowest priority, with gains from `params`
    /// ([`Priority::gains`]); `main` is the level whose error the report gives. Fails on
    /// an empty stack or `main` outside it.
    fn new(model: &RobotModel, levels: Vec<Box<dyn Objective>>, main: usize, params: PriorityParams) -> Result<Self> {
        if main >= levels.len() {
            return Err(crate::Error::InvalidValue {
                what: "priority stack".into(),
                why: format!("main level {main} of a stack of {} levels", levels.len()),
            });
        }
        let n = model.dof();
        let max_rows = levels.iter().map(|o| o.dim()).max().unwrap_or(1);
        let total_rows: usize = levels.iter().map(|o| o.dim()).sum::<usize>().max(1);
        let levels = levels
            .into_iter()
            .map(|objective| {
                let k = objective.dim();
                Level {
                    objective,
                    gain: 0.0,
                    error: vec![0.0; k],
                    reference: vec![0.0; k],
                    jacobian: DMatrix::zeros(k, n),
                    projected: DMatrix::zeros(k, n),
                }
            })
            .collect::<Vec<_>>();
        let mut priority = Self {
            main,
            levels,
            params,
            nullspace: DMatrix::identity(n, n),
            augmented: DMatrix::zeros(total_rows, n),
            inverse: DampedInverse::new(max_rows, n),
            augmented_inverse: DampedInverse::new(total_rows, n),
            delta: vec![0.0; n],
            residual: vec![0.0; max_rows],
        };
        priority.gains();
        Ok(priority)
    }

    /// Sets each level's Kᵢ from the parameters, by its objective.
    fn gains(&mut self) {
        let p = self.params;
        for level in &mut self.levels {
            level.gain = match level.objective.name() {
                "gaze" => p.gaze_gain.unwrap_or(0.0),
                "hand_position" => p.hand_gain,
                _ => p.posture_gain,
            };
        }
    }

    /// Gaze at the target (the profile's gaze frame, if the robot has one), then hand
    /// position (its hand), then the rest posture.
    /// Gains 20, 5 and 1 (1/s), λ = 0.
    pub fn default_stack(model: &RobotModel) -> Result<Self> {
        let mut levels: Vec<Box<dyn Objective>> = vec![];
        let mut params = PriorityParams { damping: 0.0, gaze_gain: None, hand_gain: 5.0, posture_gain: 1.0 };
        if let Some(gaze) = &model.profile().gaze {
            levels.push(Box::new(Gaze::new(model, &gaze.frame)?));
            params.gaze_gain = Some(20.0);
        }
        let main = levels.len();
        levels.push(Box::new(HandPosition::new(model, model.hand_frame())?));
        levels.push(Box::new(Posture::new(model.roles().rest.clone())));
        Self::new(model, levels, main, params)
    }

    /// The null-space projector of all levels above the last one at the last tick (n×n).
    pub fn nullspace(&self) -> &DMatrix<f64> {
        &self.nullspace
    }

    /// The law over the first `count` levels, before clamping to the limits (the
    /// report's status is `singular` or `ok`). [`Controller::command`] is this over all
    /// levels followed by the clamp.
    pub fn solve_levels(&mut self, input: &ControlInput, count: usize, qdot: &mut [f64]) -> ControlReport {
        let n = qdot.len();
        qdot.fill(0.0);
        if input.q.len() != n || n != self.nullspace.ncols() {
            return ControlReport::infeasible();
        }
        self.nullspace.fill_with_identity();
        let mut singular = false;
        let mut report = ControlReport::infeasible();
        let mut stacked = 0; // rows of the augmented Jacobian so far
        let mut evaluated = 0; // levels that had a target
        let last = count.min(self.levels.len()).saturating_sub(1);
        for (i, level) in self.levels.iter_mut().enumerate().take(count) {
            if !level.objective.evaluate(input, &mut level.error, &mut level.jacobian) {
                continue; // a level without a target (a gaze task sets no hand) adds nothing
            }
            evaluated += 1;
            let k = level.error.len();
            level.objective.velocity(input, &mut level.reference);
            for r in 0..k {
                let jq: f64 = (0..n).map(|c| level.jacobian[(r, c)] * qdot[c]).sum();
                self.residual[r] = level.reference[r] + level.gain * level.error[r] - jq;
            }
            for r in 0..k {
                for c in 0..n {
                    level.projected[(r, c)] = (0..n).map(|m| level.jacobian[(r, m)] * self.nullspace[(m, c)]).sum();
                }
            }
            let solved = self.inverse.factor(&level.projected, k, self.params.damping);
            // The last level may have more rows than freedoms left (a posture): that needs
            // the floor by construction. Any other level needing it is singular.
            singular |= !solved && i < last;
            if (solved || self.inverse.factor(&level.projected, k, self.params.damping.max(LOWER_LEVEL_DAMPING)))
                && self.inverse.apply(&level.projected, &self.residual, &mut self.delta)
            {
                // Δ lies in the range of N already; projecting it again removes the
                // rounding that a damped, rank-deficient J̃* amplifies.
                for (a, v) in qdot.iter_mut().enumerate() {
                    *v += (0..n).map(|b| self.nullspace[(a, b)] * self.delta[b]).sum::<f64>();
                }
            } else {
                singular = true;
            }
            if i == self.main {
                report.error_norm = level.error.iter().map(|e| e * e).sum::<f64>().sqrt();
                report.manipulability = task_manipulability(&level.jacobian, k);
            }
            if i < last {
                // N ← I − J_A⁺ J_A with this level's rows appended to J_A, undamped so N
                // stays an exact projector (also in the damped variant).
                self.augmented.rows_mut(stacked, k).copy_from(&level.jacobian);
                stacked += k;
                if !self.augmented_inverse.factor(&self.augmented, stacked, 0.0) {
                    singular = true;
                    if !self.augmented_inverse.factor(&self.augmented, stacked, LOWER_LEVEL_DAMPING) {
                        return ControlReport { status: ControlStatus::Singular, unclamped_norm: norm(qdot), ..report };
                    }
                }
                self.augmented_inverse.projector(&self.augmented, &mut self.nullspace);
            }
        }
        if evaluated == 0 {
            return ControlReport::infeasible();
        }
        report.unclamped_norm = norm(qdot);
        report.status = ControlStatus::of(singular, false);
        report
    }
}

impl Controller for Priority {
    fn name(&self) -> &'static str {
        "priority"
    }

    fn params(&self) -> Vec<Param> {
        self.params.list()
    }

    fn set_params(&mut self, fields: &BTreeMap<String, String>) -> Result<()> {
        self.params = params::with(self.name(), &self.params, fields)?;
        self.gains();
        Ok(())
    }

    fn command(&mut self, input: &ControlInput, qdot: &mut [f64]) -> ControlReport {
        let mut report = self.solve_levels(input, self.levels.len(), qdot);
        if report.status != ControlStatus::Infeasible
            && clamp_to_limits(input.model, input.q, input.dt, qdot)
            && report.status == ControlStatus::Ok
        {
            report.status = ControlStatus::Saturated;
        }
        report
    }
}
