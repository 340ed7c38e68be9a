//! Differential IK as a constrained convex QP (NEO / HARMONIOUS style).

use super::active_set::{ActiveSet, ActiveSetFailure};
use super::clik::{Clik, arm_size, norm};
use super::params::{param_methods, param_set};
use super::{ControlInput, ControlReport, ControlStatus, Controller, HandPosition, ObstacleDistance};
use crate::error::Result;
use crate::model::acceleration;
use crate::model::{RobotModel, Workspace};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus};
use nalgebra::{DMatrix, DVector};

/// Largest number of link–obstacle dampers per tick (the closest pairs).
const MAX_DAMPERS: usize = 16;

param_set! {
    /// The parameters of [`Qp`] (and of [`Detour`](super::Detour)'s inner QP).
    pub struct QpParams {
        /// K in v = ẋ_d + K e.
        pub gain: f64, "1/s", Positive;
        /// w on ‖J q̇ − v‖².
        pub task_weight: f64, "1", Positive;
        /// μ on ‖q̇‖²: damps the null-space motion the task leaves free.
        pub damping: f64, "1", Positive;
        /// d_i: dampers act on link–obstacle pairs closer than this.
        pub influence: f64, "m", Positive;
        /// d_s: links never come closer than this (below d_i).
        pub safety: f64, "m", NonNegative;
        /// ξ in ḋ ≥ −ξ(d − d_s)/(d_i − d_s).
        pub damper_gain: f64, "m/s", Positive;
        /// λ on ‖q̇ − q̇ₖ₋₁‖²: a cost on changing the command, against chatter (0 = off).
        pub smoothing: f64, "1", NonNegative;
        /// A: under acceleration limits, with a damper in play, the hand reference
        /// changes by at most A·Δt a tick (0 = off).
        pub task_acceleration: f64, "m/s²", NonNegative;
        /// A_clear: the same limit while no damper is in play (0 = off).
        pub clear_task_acceleration: f64, "m/s²", NonNegative;
        /// The solver: true = the dense active set, false = Clarabel's interior point
        /// (1 / 0 in recordings made before switches were typed).
        #[serde(deserialize_with = "super::params::switch")]
        pub active_set: bool, "switch", Any;
    }
}

/// One tick solves, for the joint velocity q̇ (rad/s),
///
/// minimise ½ w ‖J q̇ − v‖² + ½ μ ‖q̇‖² + ½ λ ‖q̇ − q̇ₖ₋₁‖², v = ẋ_d + K e (the hand
/// task, least squares: the task is a soft objective, its residual the slack; μ, the
/// param `damping`, damps the null-space motion the task leaves free; λ, the param
/// `smoothing`, puts a cost on changing the last tick's command, against the zig-zag of
/// a command pressed against its bounds; [`Qp::DEFAULT_DAMPING`], [`Qp::DEFAULT_SMOOTHING`]).
/// With acceleration limits in force and a damper in play, v may also change by at most
/// A·Δt (m/s) a tick from the hand velocity the command in force gives, A the param
/// `task_acceleration` ([`Qp::DEFAULT_TASK_ACCELERATION`], m/s²;
/// `Clik::limit_reference_change`): a reference the arm can follow keeps the optimum
/// inside the acceleration bounds instead of jumping between their corners as the
/// dampers switch; with no damper in play, by at most A_clear·Δt, A_clear the param
/// `clear_task_acceleration` ([`Qp::DEFAULT_CLEAR_TASK_ACCELERATION`]),
///
/// subject to
/// - joint velocity limits and position limits over the next step:
///   max(−v̄, (l − q)/dt) ≤ q̇ ≤ min(v̄, (u − q)/dt); with acceleration limits in force
///   ([`ControlInput::acceleration`]) instead the bounds a real arm can run from the
///   command in force, |q̇ − q̇ₖ₋₁| ≤ a·dt with braking room before each stop
///   ([`acceleration::bounds`]);
/// - a velocity damper for every link–obstacle pair closer than d_i (Faverjon–Tournassoud):
///   ḋ = ∂d/∂q · q̇ + n₁ · v_obstacle ≥ −ξ (d − d_s)/(d_i − d_s), so a link can approach
///   an obstacle (or be approached by a moving one) only ever more
///   slowly and never closer than d_s; with acceleration limits, also no faster than
///   it can brake for, and relaxed where the bounds cannot meet it (see `build`).
///
/// Solved by a dense primal active-set method ([`active_set`](super::active_set),
/// default) or by Clarabel (interior point, pure Rust; param `active_set = 0`). The
/// active set starts from rest, or under acceleration limits from the command in force;
/// when that start violates a damper (a link already inside d_s, or closing in faster
/// than it may), it has no start and that QP goes to Clarabel. Status `infeasible`
/// (zero command) when no solution exists; `saturated` when a bound or damper is active.
pub struct Qp {
    /// The law's parameters.
    pub params: QpParams,
    /// The last tick's command q̇ₖ₋₁ (rad/s; 0 at the start of an episode).
    previous: DVector<f64>,
    clik: Clik,
    distances: ObstacleDistance,
    p: DMatrix<f64>,
    c: DVector<f64>,
    a: DMatrix<f64>,
    b: DVector<f64>,
    x: DVector<f64>,
    /// The active-set workspace.
    solver: ActiveSet,
}

impl std::fmt::Debug for Qp {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Qp").field("params", &self.params).finish()
    }
}

impl Qp {
    /// Default velocity damping μ on the humanoid (× [`arm_size`](super::arm_size) on
    /// another arm). With the smoothing below, μ is what stops the null-space motion the
    /// task leaves free; 1e-3 let it slosh from joint to joint against the acceleration
    /// bounds (docs/physics.md, "Chatter").
    pub const DEFAULT_DAMPING: f64 = 0.03;

    /// Default smoothing λ on the humanoid (× [`arm_size`](super::arm_size) on another
    /// arm), chosen with μ and A over the 20-seed eval grid under acceleration limits
    /// (docs/physics.md, "Chatter"). Recordings made before the parameter existed replay
    /// with 0 ([`engine::compat`](crate::engine::compat)).
    pub const DEFAULT_SMOOTHING: f64 = 0.1;

    /// Default A (m/s²) on the humanoid (× √[`arm_size`](super::arm_size) on another
    /// arm): how fast the hand reference may change under acceleration limits while a
    /// damper is in play. 10 keeps the QP's obstacle cells of the eval grid at ≤ 3
    /// reversals per joint per second, 15 lets `obstacle_wall` chatter again; applied
    /// without dampers too it costs `slide`, `unreachable` and `push` 10–25 points
    /// (docs/physics.md, "Chatter"). Recordings made before it replay with 0, off.
    pub const DEFAULT_TASK_ACCELERATION: f64 = 10.0;

    /// Default A_clear (m/s²) on the humanoid (× √[`arm_size`](super::arm_size)): how fast
    /// the hand reference may change under acceleration limits while no damper is in
    /// play. 30 stops the stretched arm's elbow swinging at an unreachable target (4 → 2
    /// reversals of a joint in a second) and costs `slide` and `singular_start` 5
    /// points; 20 costs `slide` 15 (docs/physics.md, "Chatter"). Recordings made before
    /// it replay with 0, off.
    pub const DEFAULT_CLEAR_TASK_ACCELERATION: f64 = 30.0;

    /// A QP controller for the `hand` frame with obstacle dampers for every link.
    /// The defaults are the humanoid's; on another arm μ and λ scale with its size s
    /// and A and A_clear with √s ([`arm_size`](super::arm_size)), and d_i and d_s with
    /// its reach, as the tasks' scenes do ([`Workspace::scale`]).
    pub fn new(model: &RobotModel) -> Result<Self> {
        let reach = Workspace::of(model)?.scale;
        let influence = 0.15 * reach;
        let size = arm_size(model)?;
        Ok(Self {
            params: QpParams {
                gain: 5.0,
                task_weight: 1.0,
                damping: Self::DEFAULT_DAMPING * size,
                influence,
                safety: 0.03 * reach,
                damper_gain: 0.5,
                smoothing: Self::DEFAULT_SMOOTHING * size,
                task_acceleration: Self::DEFAULT_TASK_ACCELERATION * size.sqrt(),
                clear_task_acceleration: Self::DEFAULT_CLEAR_TASK_ACCELERATION * size.sqrt(),
                active_set: true,
            },
            previous: DVector::zeros(model.dof()),
            clik: Clik::new(Box::new(HandPosition::new(model, model.hand_frame())?), model),
            distances: ObstacleDistance::new(model, influence, MAX_DAMPERS),
            p: DMatrix::zeros(model.dof(), model.dof()),
            c: DVector::zeros(model.dof()),
            a: DMatrix::zeros(2 * model.dof() + MAX_DAMPERS, model.dof()),
            b: DVector::zeros(2 * model.dof() + MAX_DAMPERS),
            x: DVector::zeros(model.dof()),
            solver: ActiveSet::new(model.dof(), 2 * model.dof() + MAX_DAMPERS),
        })
    }
}

impl Controller for Qp {
    fn name(&self) -> &'static str {
        "qp"
    }

    param_methods!();

    fn reset(&mut self) {
        self.previous.fill(0.0);
    }

    fn validate(&self) -> Result<()> {
        let QpParams { safety, influence, .. } = self.params;
        if safety >= influence {
            return Err(crate::Error::InvalidValue {
                what: "qp parameters safety and influence".into(),
                why: format!(
                    "safety {} m is not below influence {} m: the dampers would leave no room to move (give safety < influence)",
                    safety, influence
                ),
            });
        }
        Ok(())
    }

    fn command(&mut self, input: &ControlInput, qdot: &mut [f64]) -> ControlReport {
        qdot.fill(0.0);
        let n = self.clik.jacobian.ncols();
        let sized = |v: &[f64]| v.len() == n;
        if !sized(qdot)
            || !sized(input.command)
            || !input.acceleration.is_none_or(sized)
            || self.params.influence <= self.params.safety
        {
            return ControlReport::infeasible();
        }
        let Some(eval) = self.clik.evaluate(input, self.params.gain) else { return ControlReport::infeasible() };
        let m = self.build(input);
        let solved = if self.params.active_set {
            // The start: the command in force moved into the bounds (a point the
            // acceleration bounds always contain), or rest.
            for i in 0..n {
                self.x[i] = match input.acceleration {
                    Some(_) => input.command[i].max(-self.b[n + i]).min(self.b[i]),
                    None => 0.0,
                };
            }
            match self.solver.solve(&self.p, &self.c, &self.a, &self.b, m, &mut self.x) {
                Ok(_) => true,
                // The start violates a damper when a link is already inside d_s (or,
                // with acceleration bounds, closing in faster than it may): the interior
                // point method needs no feasible start, so it solves the same QP.
                Err(ActiveSetFailure::InfeasibleStart) => self.solve_clarabel(m),
                Err(_) => false,
            }
        } else {
            self.solve_clarabel(m)
        };
        if !solved {
            self.previous.fill(0.0);
            return ControlReport { status: ControlStatus::Infeasible, ..eval.report() };
        }
        qdot.copy_from_slice(self.x.as_slice());
        self.previous.copy_from(&self.x);
        let active = (0..m).any(|i| self.b[i] - (0..n).map(|j| self.a[(i, j)] * self.x[j]).sum::<f64>() < 1e-6);
        let status = ControlStatus::of(false, active);
        ControlReport { status, unclamped_norm: norm(qdot), ..eval.report() }
    }
}

impl Qp {
    /// Fills P = w JᵀJ + (μ + λ) I, c = −w Jᵀ v − λ q̇ₖ₋₁ and the constraint rows A q̇ ≤ b:
    /// q̇ ≤ hi (n), −q̇ ≤ −lo (n), −∂d/∂q q̇ ≤ ξ (d − d_s)/(d_i − d_s) (one per damper).
    /// With acceleration limits in the input, q̇ₖ₋₁ is the command in force, [lo, hi]
    /// are [`acceleration::bounds`] around it, v asks at most A·Δt more than J q̇ₖ₋₁ when
    /// there is a damper ([`Qp::DEFAULT_TASK_ACCELERATION`]) and A_clear·Δt when there is
    /// none ([`Qp::DEFAULT_CLEAR_TASK_ACCELERATION`]), each damper's approach is
    /// also at most the speed that brakes before d_s at a_d = ½ Σⱼ |∂d/∂qⱼ| aⱼ (half the rate at which the
    /// joints' limits aⱼ can change ḋ; [`acceleration::braking_speed`]), and a damper the
    /// bounds cannot meet is relaxed to the least −ḋ they allow (its slack: brake as
    /// hard as the arm can), so that no damper alone makes the QP infeasible. Returns
    /// the number of constraint rows.
    fn build(&mut self, input: &ControlInput) -> usize {
        let n = self.p.nrows();
        let QpParams { task_weight, damping, influence, safety, damper_gain, smoothing, .. } = self.params;
        self.distances.distances.influence = influence;
        let rows = self.distances.rows(input);
        let previous = match input.acceleration {
            Some(_) => input.command,
            None => self.previous.as_slice(),
        };
        let most = if rows.is_empty() { self.params.clear_task_acceleration } else { self.params.task_acceleration };
        self.clik.limit_reference_change(input, most);
        let (j, v, w) = (&self.clik.jacobian, &self.clik.reference, task_weight);
        for (row, &before) in previous.iter().enumerate() {
            for col in 0..n {
                self.p[(row, col)] =
                    w * j.column(row).dot(&j.column(col)) + if row == col { damping + smoothing } else { 0.0 };
            }
            self.c[row] = -w * j.column(row).iter().zip(v.iter()).map(|(a, b)| a * b).sum::<f64>() - smoothing * before;
        }
        self.a.fill(0.0);
        for (i, (&qi, lim)) in input.q.iter().zip(input.model.limits()).enumerate() {
            let (lo, hi) = match input.acceleration {
                Some(accel) => acceleration::bounds(qi, previous[i], lim, accel[i], input.dt),
                None => {
                    let (lo, hi) = lim.velocity_bounds(qi, input.dt);
                    (lo.max(-lim.velocity), hi.min(lim.velocity))
                }
            };
            self.a[(i, i)] = 1.0;
            self.b[i] = hi;
            self.a[(n + i, i)] = -1.0;
            self.b[n + i] = -lo;
        }
        for (k, r) in rows.iter().enumerate() {
            let row = 2 * n + k;
            for col in 0..n {
                self.a[(row, col)] = -r.gradient[col];
            }
            let room = r.distance - safety;
            let approach = damper_gain * room / (influence - safety);
            self.b[row] = match input.acceleration {
                None => approach + r.obstacle_rate,
                Some(accel) => {
                    // ḋ's acceleration the joints can give, and the least −ḋ the bounds allow.
                    let (mut reach, mut least) = (0.0, 0.0);
                    for (col, (&g, &a)) in r.gradient.iter().zip(accel).enumerate() {
                        reach += g.abs() * a;
                        least += (-g * self.b[col]).min(g * self.b[n + col]);
                    }
                    // A link no joint moves (reach 0, the base) has nothing to brake.
                    let braking = if reach > 0.0 {
                        acceleration::braking_speed(room, 0.5 * reach, input.dt)
                    } else {
                        f64::INFINITY
                    };
                    (approach.min(braking) + r.obstacle_rate).max(least)
                }
            };
        }
        2 * n + rows.len()
    }

    /// Solves the built QP with Clarabel into `x`.
    fn solve_clarabel(&mut self, m: usize) -> bool {
        let n = self.p.nrows();
        let (mut colptr, mut rowval, mut nzval) = (vec![0usize], Vec::new(), Vec::new());
        for col in 0..n {
            for row in 0..=col {
                rowval.push(row);
                nzval.push(self.p[(row, col)]);
            }
            colptr.push(rowval.len());
        }
        let p = CscMatrix::new(n, n, colptr, rowval, nzval);
        let (mut colptr, mut rowval, mut nzval) = (vec![0usize], Vec::new(), Vec::new());
        for col in 0..n {
            for row in 0..m {
                if self.a[(row, col)] != 0.0 {
                    rowval.push(row);
                    nzval.push(self.a[(row, col)]);
                }
            }
            colptr.push(rowval.len());
        }
        let a = CscMatrix::new(m, n, colptr, rowval, nzval);
        let settings = DefaultSettings { verbose: false, max_iter: 50, ..DefaultSettings::default() };
        let cones = [NonnegativeConeT(m)];
        let Ok(mut solver) = DefaultSolver::new(&p, self.c.as_slice(), &a, &self.b.as_slice()[..m], &cones, settings)
        else {
            return false;
        };
        solver.solve();
        if !matches!(solver.solution.status, SolverStatus::Solved | SolverStatus::AlmostSolved) {
            return false;
        }
        self.x.as_mut_slice().copy_from_slice(&solver.solution.x);
        true
    }
}
