//! Differential IK as a constrained convex QP (NEO / HARMONIOUS style).

use super::clik::{Clik, norm};
use super::{ControlInput, ControlReport, ControlStatus, Controller, HandPosition, ObstacleDistance, Param};
use super::{positive, unknown_param};
use crate::error::Result;
use crate::model::RobotModel;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus};

/// Largest number of link–obstacle dampers per tick (the closest pairs).
const MAX_DAMPERS: usize = 16;

/// One tick solves, for the joint velocity q̇ (rad/s),
///
/// minimise ½ w ‖J q̇ − v‖² + ½ μ ‖q̇‖², v = ẋ_d + K e (the hand task, least squares:
/// the task is a soft objective, its residual the slack),
///
/// subject to
/// - joint velocity limits and position limits over the next step:
///   max(−v̄, (l − q)/dt) ≤ q̇ ≤ min(v̄, (u − q)/dt);
/// - a velocity damper for every link–obstacle pair closer than d_i (Faverjon–Tournassoud):
///   ḋ = ∂d/∂q · q̇ ≥ −ξ (d − d_s)/(d_i − d_s), so a link can approach an obstacle only
///   ever more slowly and never closer than d_s.
///
/// Solved by Clarabel (interior point, pure Rust). Status `infeasible` (zero command)
/// when the solver finds no solution, for example when a link already sits inside d_s
/// and the limits leave no way out; `saturated` when a bound or damper is active.
pub struct Qp {
    /// Task gain K (1/s).
    pub gain: f64,
    /// Task weight w.
    pub task_weight: f64,
    /// Velocity damping μ (regularises redundant joints).
    pub damping: f64,
    /// Influence distance d_i (m).
    pub influence: f64,
    /// Safety distance d_s (m).
    pub safety: f64,
    /// Damper gain ξ (m/s).
    pub damper_gain: f64,
    clik: Clik,
    distances: ObstacleDistance,
}

impl std::fmt::Debug for Qp {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Qp")
            .field("gain", &self.gain)
            .field("influence", &self.influence)
            .field("safety", &self.safety)
            .finish()
    }
}

impl Qp {
    /// A QP controller for the `hand` frame with obstacle dampers for every link.
    pub fn new(model: &RobotModel) -> Result<Self> {
        let influence = 0.15;
        Ok(Self {
            gain: 5.0,
            task_weight: 1.0,
            damping: 1e-3,
            influence,
            safety: 0.03,
            damper_gain: 0.5,
            clik: Clik::new(Box::new(HandPosition::new(model, "hand")?), model),
            distances: ObstacleDistance::new(model, influence, MAX_DAMPERS),
        })
    }
}

impl Controller for Qp {
    fn name(&self) -> &'static str {
        "qp"
    }

    fn params(&self) -> Vec<Param> {
        vec![
            Param { name: "gain", value: self.gain, unit: "1/s", doc: "K in v = ẋ_d + K e" },
            Param { name: "task_weight", value: self.task_weight, unit: "", doc: "w on ‖J q̇ − v‖²" },
            Param { name: "damping", value: self.damping, unit: "", doc: "μ on ‖q̇‖²" },
            Param {
                name: "influence",
                value: self.influence,
                unit: "m",
                doc: "d_i: dampers act on pairs closer than this",
            },
            Param { name: "safety", value: self.safety, unit: "m", doc: "d_s: links never come closer than this" },
            Param {
                name: "damper_gain",
                value: self.damper_gain,
                unit: "m/s",
                doc: "ξ in ḋ ≥ −ξ(d − d_s)/(d_i − d_s)",
            },
        ]
    }

    fn set_param(&mut self, name: &str, value: f64) -> Result<()> {
        match name {
            "gain" => self.gain = positive(name, value, false)?,
            "task_weight" => self.task_weight = positive(name, value, false)?,
            "damping" => self.damping = positive(name, value, false)?,
            "influence" => {
                self.influence = positive(name, value, false)?;
                self.distances.influence = self.influence;
            }
            "safety" => self.safety = positive(name, value, true)?,
            "damper_gain" => self.damper_gain = positive(name, value, false)?,
            _ => return Err(unknown_param(&self.params(), name)),
        }
        Ok(())
    }

    fn command(&mut self, input: &ControlInput, qdot: &mut [f64]) -> ControlReport {
        qdot.fill(0.0);
        let n = self.clik.jacobian.ncols();
        if qdot.len() != n || self.influence <= self.safety {
            return ControlReport::infeasible();
        }
        let Some(eval) = self.clik.evaluate(input, self.gain) else { return ControlReport::infeasible() };
        let (j, v, w) = (&self.clik.jacobian, &self.clik.reference, self.task_weight);
        // P = w JᵀJ + μ I (upper triangle, column-major), c = −w Jᵀ v.
        let (mut colptr, mut rowval, mut nzval) = (vec![0usize], Vec::new(), Vec::new());
        for col in 0..n {
            for row in 0..=col {
                let mut x = w * j.column(row).dot(&j.column(col));
                if row == col {
                    x += self.damping;
                }
                rowval.push(row);
                nzval.push(x);
            }
            colptr.push(rowval.len());
        }
        let p = CscMatrix::new(n, n, colptr, rowval, nzval);
        let c: Vec<f64> =
            (0..n).map(|col| -w * j.column(col).iter().zip(v.iter()).map(|(a, b)| a * b).sum::<f64>()).collect();
        // Rows: q̇ ≤ hi (n), −q̇ ≤ −lo (n), −∂d/∂q q̇ ≤ ξ (d − d_s)/(d_i − d_s) (m).
        let rows = self.distances.rows(input);
        let m = rows.len();
        let mut b = Vec::with_capacity(2 * n + m);
        let mut lo = Vec::with_capacity(n);
        for (&qi, lim) in input.q.iter().zip(input.model.limits()) {
            let (l, h) = lim.velocity_bounds(qi, input.dt);
            b.push(h.min(lim.velocity));
            lo.push(l.max(-lim.velocity));
        }
        b.extend(lo.iter().map(|l| -l));
        for r in rows {
            b.push(self.damper_gain * (r.distance - self.safety) / (self.influence - self.safety));
        }
        let (mut colptr, mut rowval, mut nzval) = (vec![0usize], Vec::new(), Vec::new());
        for col in 0..n {
            rowval.extend([col, n + col]);
            nzval.extend([1.0, -1.0]);
            for (k, r) in rows.iter().enumerate() {
                if r.gradient[col] != 0.0 {
                    rowval.push(2 * n + k);
                    nzval.push(-r.gradient[col]);
                }
            }
            colptr.push(rowval.len());
        }
        let a = CscMatrix::new(2 * n + m, n, colptr, rowval, nzval);
        let settings = DefaultSettings { verbose: false, max_iter: 50, ..DefaultSettings::default() };
        let cones = [NonnegativeConeT(2 * n + m)];
        let Ok(mut solver) = DefaultSolver::new(&p, &c, &a, &b, &cones, settings) else {
            return ControlReport::infeasible();
        };
        solver.solve();
        if !matches!(solver.solution.status, SolverStatus::Solved | SolverStatus::AlmostSolved) {
            return ControlReport { status: ControlStatus::Infeasible, ..eval.report() };
        }
        qdot.copy_from_slice(&solver.solution.x);
        // Active constraints: slack (b − A q̇) near zero.
        let active = solver.solution.s.iter().any(|s| *s < 1e-6);
        let unclamped_norm = norm(qdot);
        let status = if active { ControlStatus::Saturated } else { ControlStatus::Ok };
        ControlReport { status, unclamped_norm, ..eval.report() }
    }
}
