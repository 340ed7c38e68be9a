//! The extended-Jacobian method (Baillieul; Schaal's notes): redundancy resolved by
//! making the posture cost stationary in the task's null space.

use super::clik::{Clik, norm};
use super::params::{param_methods, param_set};
use super::{ControlInput, ControlReport, ControlStatus, Controller, HandPosition, clamp_to_limits};
use crate::error::{Error, Result};
use crate::ik::DampedInverse;
use crate::model::{LinkId, LinkPoses, RobotModel};
use nalgebra::{DMatrix, Matrix3, Vector3};

param_set! {
    /// The parameters of [`Extended`].
    pub struct ExtendedParams {
        /// K in the task rows ẋ_d + K e.
        pub gain: f64, "1/s", Positive;
        /// k in the condition rows −k g.
        pub posture_gain: f64, "1/s", NonNegative;
        /// λ of the extended system (0 = exact; > 0 = singularity-robust).
        pub damping: f64, "m or rad", NonNegative;
    }
}

/// For the 3-row hand task J = [J_a J_b] (J_a: three chosen joints, J_b: the other
/// n − 3) the columns of Z = [−J_a⁻¹ J_b; I] span the null space of J. The posture cost
/// H = ½ ‖q − q_rest‖² is stationary on the self-motion manifold when
/// g(q) = Zᵀ ∇H = ∇H_b − (J_a⁻¹ J_b)ᵀ ∇H_a = 0 (n − 3 conditions). The extended
/// Jacobian stacks them under the task, J_ext = [J; ∂g/∂q] (n×n, ∂g/∂q by central
/// differences of g), and each tick solves the square system
/// J_ext q̇ = [ẋ_d + K e; −k g] exactly. It is singular where J is (kinematic
/// singularity), where J_a is (the chosen partition fails), or where ∂g/∂q loses rank
/// (algorithmic singularities): then the status is `singular` and the command zero.
/// With `damping` λ > 0 the system is solved in the damped least-squares sense instead,
/// q̇ = J_extᵀ (J_ext J_extᵀ + λ² I)⁻¹ [ẋ_d + K e; −k g] (singularity-robust, as
/// Chiaverini 1997 damps task priority), so the command stays bounded through the
/// kinematic and algorithmic singularities, and J_a⁻ᵀ in g is damped alike,
/// J_a (J_aᵀ J_a + λ² I)⁻¹, so a straight elbow no longer stops it.
pub struct Extended {
    /// The law's parameters (λ = 0, exact, by default).
    pub params: ExtendedParams,
    inverse: DampedInverse,
    solution: Vec<f64>,
    clik: Clik,
    hand: LinkId,
    /// The three joints of J_a: shoulder pitch, shoulder roll and elbow when present.
    partition: [usize; 3],
    rest: Vec<f64>,
    poses: LinkPoses,
    full: DMatrix<f64>,
    q: Vec<f64>,
    g: Vec<f64>,
    g_plus: Vec<f64>,
    system: DMatrix<f64>,
    rhs: Vec<f64>,
}

impl std::fmt::Debug for Extended {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Extended").field("params", &self.params).field("partition", &self.partition).finish()
    }
}

impl Extended {
    /// The extended-Jacobian controller for the robot's hand, J_a = the columns of its
    /// profile's positioning joints (the humanoid's r_shoulder_pitch, r_shoulder_roll,
    /// r_elbow), or of the three arm joints that span the most at the rest posture
    /// ([`widest_partition`]) where the profile names none, posture toward the robot's rest posture ([`Roles::rest`](crate::model::Roles::rest)).
    pub fn new(model: &RobotModel) -> Result<Self> {
        let n = model.dof();
        if n < 4 {
            return Err(Error::InvalidValue {
                what: "extended Jacobian".into(),
                why: format!("needs a redundant robot (n > 3 joints), this one has {n}"),
            });
        }
        let partition = match model.roles().positioning {
            Some(joints) => joints,
            None => widest_partition(model)?,
        };
        Ok(Self {
            params: ExtendedParams { gain: 5.0, posture_gain: 1.0, damping: 0.0 },
            inverse: DampedInverse::new(n, n),
            solution: vec![0.0; n],
            clik: Clik::new(Box::new(HandPosition::new(model, model.hand_frame())?), model),
            hand: model.roles().hand,
            partition,
            rest: model.roles().rest.clone(),
            poses: model.new_link_poses(),
            full: model.new_jacobian(),
            q: vec![0.0; n],
            g: vec![0.0; n - 3],
            g_plus: vec![0.0; n - 3],
            system: DMatrix::zeros(n, n),
            rhs: vec![0.0; n],
        })
    }

    /// g(q) = ∇H_b − (J_a⁻¹ J_b)ᵀ ∇H_a into `out` (n − 3 values); false where J_a is singular.
    fn conditions(&mut self, model: &RobotModel, q: &[f64], out_plus: bool) -> bool {
        let hand = self.hand;
        if model.forward_kinematics(q, &mut self.poses).is_err()
            || model.jacobian_into(&self.poses, hand, &Vector3::zeros(), &mut self.full).is_err()
        {
            return false;
        }
        let ja = Matrix3::from_fn(|r, c| self.full[(r, self.partition[c])]);
        let grad_a = Vector3::from_fn(|i, _| q[self.partition[i]] - self.rest[self.partition[i]]);
        // y = J_a⁻ᵀ ∇H_a (damped: J_a (J_aᵀ J_a + λ² I)⁻¹ ∇H_a), then g_b = ∇H_b − J_bᵀ y.
        let y = if self.params.damping > 0.0 {
            let Some(inv) = (ja.transpose() * ja + Matrix3::identity() * self.params.damping.powi(2)).try_inverse()
            else {
                return false;
            };
            ja * inv * grad_a
        } else {
            // |det J_a| against the scale of its entries: below 1e-6 the partition is singular.
            if ja.determinant().abs() < PARTITION_TOLERANCE * ja.norm().powi(3) {
                return false;
            }
            let Some(ja_inv) = ja.try_inverse() else { return false };
            ja_inv.transpose() * grad_a
        };
        let out = if out_plus { &mut self.g_plus } else { &mut self.g };
        let free = (0..q.len()).filter(|c| !self.partition.contains(c));
        for (slot, c) in out.iter_mut().zip(free) {
            let jb = Vector3::new(self.full[(0, c)], self.full[(1, c)], self.full[(2, c)]);
            *slot = (q[c] - self.rest[c]) - jb.dot(&y);
        }
        true
    }
}

/// The three arm joints ([`Roles::arm`](crate::model::Roles::arm)) whose columns of the
/// hand's linear Jacobian at the rest posture have the largest |det J_a| relative to
/// the product of their norms (the most independent directions, whatever the lever
/// arms), the first such triple in model order. Fails on an arm of fewer than three
/// joints or one whose every triple is singular there.
pub fn widest_partition(model: &RobotModel) -> Result<[usize; 3]> {
    let roles = model.roles();
    let mut poses = model.new_link_poses();
    let mut jacobian = model.new_jacobian();
    model.forward_kinematics(&roles.rest, &mut poses)?;
    model.jacobian_into(&poses, roles.hand, &Vector3::zeros(), &mut jacobian)?;
    let arm: Vec<usize> = (0..model.dof()).filter(|&i| roles.arm[i]).collect();
    let column = |c: usize| Vector3::from_fn(|r, _| jacobian[(r, c)]);
    let mut best = (0.0, None);
    for (i, &a) in arm.iter().enumerate() {
        for (j, &b) in arm.iter().enumerate().skip(i + 1) {
            for &c in &arm[j + 1..] {
                let (ca, cb, cc) = (column(a), column(b), column(c));
                let scale = ca.norm() * cb.norm() * cc.norm();
                let spread = if scale > 0.0 { ca.cross(&cb).dot(&cc).abs() / scale } else { 0.0 };
                if spread > best.0 + 1e-12 {
                    best = (spread, Some([a, b, c]));
                }
            }
        }
    }
    best.1.filter(|_| best.0 > PARTITION_TOLERANCE).ok_or_else(|| Error::InvalidValue {
        what: "extended Jacobian".into(),
        why: format!("no three of the {} arm joints move the hand independently at the rest posture", arm.len()),
    })
}

/// Relative |det J_a| below which the joint partition counts as singular.
const PARTITION_TOLERANCE: f64 = 1e-6;

/// Solves the square system `a x = b` in place by Gaussian elimination with partial
/// pivoting (`a` is destroyed, `b` becomes x). False if a pivot is below 1e-10 of the
/// largest entry (singular).
fn solve_square(a: &mut DMatrix<f64>, b: &mut [f64]) -> bool {
    let n = b.len();
    let scale = a.iter().fold(0.0f64, |m, x| m.max(x.abs())).max(f64::MIN_POSITIVE);
    for col in 0..n {
        let pivot = (col..n).max_by(|&i, &j| a[(i, col)].abs().total_cmp(&a[(j, col)].abs())).unwrap_or(col);
        if a[(pivot, col)].abs() < 1e-10 * scale {
            return false;
        }
        if pivot != col {
            a.swap_rows(pivot, col);
            b.swap(pivot, col);
        }
        for row in col + 1..n {
            let f = a[(row, col)] / a[(col, col)];
            for c in col..n {
                a[(row, c)] -= f * a[(col, c)];
            }
            b[row] -= f * b[col];
        }
    }
    for row in (0..n).rev() {
        let s: f64 = (row + 1..n).map(|c| a[(row, c)] * b[c]).sum();
        b[row] = (b[row] - s) / a[(row, row)];
    }
    true
}

impl Controller for Extended {
    fn name(&self) -> &'static str {
        "extended"
    }

    param_methods!();

    fn command(&mut self, input: &ControlInput, qdot: &mut [f64]) -> ControlReport {
        qdot.fill(0.0);
        let n = self.system.ncols();
        if qdot.len() != n || input.q.len() != n {
            return ControlReport::infeasible();
        }
        let Some(eval) = self.clik.evaluate(input, self.params.gain) else { return ControlReport::infeasible() };
        let singular =
            ControlReport { status: ControlStatus::Singular, unclamped_norm: f64::INFINITY, ..eval.report() };
        for r in 0..3 {
            for c in 0..n {
                self.system[(r, c)] = self.clik.jacobian[(r, c)];
            }
            self.rhs[r] = self.clik.reference[r];
        }
        // ∂g/∂q by central differences, column by column.
        let h = 1e-6;
        self.q.copy_from_slice(input.q);
        for c in 0..n {
            self.q[c] = input.q[c] + h;
            let q = std::mem::take(&mut self.q);
            let ok_plus = self.conditions(input.model, &q, true);
            self.q = q;
            self.q[c] = input.q[c] - h;
            let q = std::mem::take(&mut self.q);
            let ok_minus = self.conditions(input.model, &q, false);
            self.q = q;
            self.q[c] = input.q[c];
            if !(ok_plus && ok_minus) {
                return singular;
            }
            for k in 0..n - 3 {
                self.system[(3 + k, c)] = (self.g_plus[k] - self.g[k]) / (2.0 * h);
            }
        }
        let q = std::mem::take(&mut self.q);
        let ok = self.conditions(input.model, &q, false);
        self.q = q;
        if !ok {
            return singular;
        }
        for k in 0..n - 3 {
            self.rhs[3 + k] = -self.params.posture_gain * self.g[k];
        }
        if self.params.damping > 0.0 {
            if !(self.inverse.factor(&self.system, n, self.params.damping)
                && self.inverse.apply(&self.system, &self.rhs, &mut self.solution))
            {
                return singular;
            }
            qdot.copy_from_slice(&self.solution);
        } else if solve_square(&mut self.system, &mut self.rhs) {
            qdot.copy_from_slice(&self.rhs);
        } else {
            return singular;
        }
        let unclamped_norm = norm(qdot);
        let saturated = clamp_to_limits(input.model, input.q, input.dt, qdot);
        let status = ControlStatus::of(false, saturated);
        ControlReport { status, unclamped_norm, ..eval.report() }
    }
}
