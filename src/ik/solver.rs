//! The batch solver: searches from given or random starts, each a bounded number of
//! iterations of a [`Method`], until E = ½ eᵀWe < tol.

use super::chain::Chain;
use super::dense::{MAX_DOF, cholesky_solve, lu_solve, sym_pinv_solve};
use super::method::Method;
use crate::error::{Error, Result};
use nalgebra::{Isometry3, Matrix3, Vector3};
use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};
use serde::Serialize;

/// Settings of a solve.
#[derive(Debug, Clone, PartialEq)]
pub struct IkOptions {
    /// The iteration rule.
    pub method: Method,
    /// Most searches (restarts) per problem.
    pub searches: usize,
    /// Most steps per search. E is evaluated at the start and after each step, and
    /// every evaluation counts as an iteration, as in the paper's solvers: a search
    /// counts at most `iters` + 1.
    pub iters: usize,
    /// Success when E = ½ eᵀWe < tol (m² and rad², mixed as in the paper).
    pub tol: f64,
    /// Enforce joint limits: every iterate is projected (clamped) into the limits, so
    /// a solution is always within them. Off by default, as in the paper.
    pub limits: bool,
    /// Seed of the random starts used once the given starts run out.
    pub seed: u64,
    /// Diagonal of W: weights of (vx, vy, vz, ωx, ωy, ωz) error rows.
    pub weights: [f64; 6],
}

impl Default for IkOptions {
    fn default() -> Self {
        Self {
            method: Method::LmChan { lambda: 0.1 },
            searches: 100,
            iters: 30,
            tol: 1e-6,
            limits: false,
            seed: 0,
            weights: [1.0; 6],
        }
    }
}

/// How a solve ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum IkStatus {
    /// E < tol.
    Converged,
    /// Every search used its iterations without reaching tol (unreachable, or too few
    /// searches); `q` is the best configuration seen.
    NotConverged,
}

/// The result of one problem.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct IkResult {
    /// The solution (rad or m), or the configuration with the smallest E seen.
    pub q: Vec<f64>,
    /// E < tol.
    pub success: bool,
    /// Iterations over all searches (error evaluations: a search that succeeds after k
    /// steps counts k + 1).
    pub iterations: usize,
    /// Searches used (the successful one included).
    pub searches: usize,
    /// E at `q`.
    pub residual: f64,
    /// How it ended.
    pub status: IkStatus,
}

impl IkResult {
    /// An empty result for a chain of `n` joints, to reuse across [`IkSolver::solve_into`].
    pub fn new(n: usize) -> Self {
        Self {
            q: vec![0.0; n],
            success: false,
            iterations: 0,
            searches: 0,
            residual: f64::INFINITY,
            status: IkStatus::NotConverged,
        }
    }
}

/// A row-major 4×4 homogeneous transform (16 numbers) as an isometry. The rotation
/// block must be orthonormal with determinant +1 (to 1e-6), the last row 0 0 0 1, and the
/// position within [`MAX_TARGET_DISTANCE`] of the base; `what` names the value in the error.
pub fn pose_from_rows(what: &str, m: &[f64]) -> Result<Isometry3<f64>> {
    let bad = |why: String| Error::InvalidValue { what: what.into(), why };
    if m.len() != 16 {
        return Err(bad(format!("{} numbers; a pose is 16 (row-major 4×4)", m.len())));
    }
    if m.iter().any(|x| !x.is_finite()) {
        return Err(bad("non-finite entries".into()));
    }
    let r = Matrix3::new(m[0], m[1], m[2], m[4], m[5], m[6], m[8], m[9], m[10]);
    let orthonormal = (r.transpose() * r - Matrix3::identity()).abs().max() < 1e-6 && r.determinant() > 0.0;
    if !orthonormal || (m[12], m[13], m[14], m[15]) != (0.0, 0.0, 0.0, 1.0) {
        return Err(bad("not a rigid transform (orthonormal rotation, det +1, last row 0 0 0 1)".into()));
    }
    let reach = (m[3] * m[3] + m[7] * m[7] + m[11] * m[11]).sqrt();
    if reach > MAX_TARGET_DISTANCE {
        return Err(bad(format!(
            "its position is {reach:e} m from the base; targets farther than {MAX_TARGET_DISTANCE:e} m are refused (their error overflows)"
        )));
    }
    let rotation = nalgebra::UnitQuaternion::from_matrix(&r);
    Ok(Isometry3::from_parts(nalgebra::Translation3::new(m[3], m[7], m[11]), rotation))
}

/// Farthest target position accepted (m from the chain's base): beyond it ½‖e‖² of any
/// robot overflows or loses every digit of its arm's contribution.
pub const MAX_TARGET_DISTANCE: f64 = 1e6;

/// e = [t* − t; angle-axis of R* Rᵀ] in base axes (Robotics Toolbox `angle_axis`,
/// including its handling of R* Rᵀ symmetric: zero for a trace > 0, else π/2 (diag + 1)).
pub fn pose_error(t: &Isometry3<f64>, target: &Isometry3<f64>) -> [f64; 6] {
    let dp = target.translation.vector - t.translation.vector;
    let r: Matrix3<f64> =
        target.rotation.to_rotation_matrix().matrix() * t.rotation.to_rotation_matrix().matrix().transpose();
    let li = Vector3::new(r[(2, 1)] - r[(1, 2)], r[(0, 2)] - r[(2, 0)], r[(1, 0)] - r[(0, 1)]);
    let ln = li.norm();
    let a = if ln < 1e-14 {
        if r.trace() > 0.0 {
            Vector3::zeros()
        } else {
            std::f64::consts::FRAC_PI_2 * (r.diagonal() + Vector3::repeat(1.0))
        }
    } else {
        li * ((ln.atan2(r.trace() - 1.0)) / ln)
    };
    [dp.x, dp.y, dp.z, a.x, a.y, a.z]
}

/// Iterations between two looks at the stop requests ([`crate::engine::request_stop`]).
const STOP_CHECK_EVERY: usize = 1024;

/// Solves IK problems on one chain. Holds the random generator for starts, so a
/// sequence of problems is reproducible from the seed. No heap allocation per
/// iteration or per problem (with [`IkSolver::solve_into`]).
pub struct IkSolver {
    chain: Chain,
    options: IkOptions,
    rng: ChaCha8Rng,
}

impl IkSolver {
    /// A solver for `chain`. Fails for settings out of range, and for Newton–Raphson
    /// without pseudoinverse on a chain whose Jacobian is not square (n ≠ 6).
    pub fn new(chain: Chain, options: IkOptions) -> Result<Self> {
        let bad = |what: &str, why: String| Err(Error::InvalidValue { what: what.into(), why });
        if options.searches == 0 {
            return bad("searches", "0; at least 1".into());
        }
        if options.iters == 0 {
            return bad("iters", "0; at least 1".into());
        }
        if !(options.tol.is_finite() && options.tol > 0.0) {
            return bad("tol", format!("{}; a finite value > 0", options.tol));
        }
        if options.weights.iter().any(|w| !(w.is_finite() && *w >= 0.0)) {
            return bad("weights", format!("{:?}; finite values ≥ 0", options.weights));
        }
        if options.method == (Method::NewtonRaphson { pinv: false }) && chain.dof() != 6 {
            return bad(
                "method nr",
                format!("it inverts J, which is 6×{} here; use nr-pinv for a chain that is not 6-DoF", chain.dof()),
            );
        }
        let rng = ChaCha8Rng::seed_from_u64(options.seed);
        Ok(Self { chain, options, rng })
    }

    /// The chain.
    pub fn chain(&self) -> &Chain {
        &self.chain
    }

    /// The settings.
    pub fn options(&self) -> &IkOptions {
        &self.options
    }

    /// Solves for `target` (T_base←tip); search s starts at `starts[s]` while there are
    /// any, then at a random configuration within the limits. Allocates the result.
    pub fn solve(&mut self, target: &Isometry3<f64>, starts: &[Vec<f64>]) -> Result<IkResult> {
        let mut out = IkResult::new(self.chain.dof());
        self.solve_into(target, starts, &mut out)?;
        Ok(out)
    }

    /// [`IkSolver::solve`] into a reused result. Fails only for a start of the wrong
    /// length or with non-finite values, or a non-finite target.
    pub fn solve_into(&mut self, target: &Isometry3<f64>, starts: &[Vec<f64>], out: &mut IkResult) -> Result<()> {
        let n = self.chain.dof();
        let finite_target =
            target.translation.vector.iter().chain(target.rotation.coords.iter()).all(|x| x.is_finite());
        if !finite_target {
            return Err(Error::InvalidValue { what: "IK target".into(), why: "it has non-finite entries".into() });
        }
        for (s, q0) in starts.iter().enumerate() {
            if q0.len() != n {
                return Err(Error::Dimension { what: format!("start q0[{s}]"), got: q0.len(), expected: n });
            }
            if q0.iter().any(|x| !x.is_finite()) {
                return Err(Error::InvalidValue { what: format!("start q0[{s}]"), why: "non-finite entries".into() });
            }
        }
        out.q.resize(n, 0.0);
        out.success = false;
        out.iterations = 0;
        out.searches = 0;
        out.residual = f64::INFINITY;
        out.status = IkStatus::NotConverged;
        let mut q = [0.0; MAX_DOF];
        let generation = crate::stop::stop_generation();
        for s in 0..self.options.searches {
            match starts.get(s) {
                Some(q0) => q[..n].copy_from_slice(q0),
                None => {
                    for (i, qi) in q[..n].iter_mut().enumerate() {
                        let (lo, hi) = self.chain.sampling_range(i);
                        *qi = self.rng.random_range(lo..=hi);
                    }
                }
            }
            out.searches = s + 1;
            if self.search(target, &mut q[..n], out, generation) {
                out.success = true;
                out.status = IkStatus::Converged;
                return Ok(());
            }
            if crate::stop::stopped_since(generation) {
                return Err(Error::Stopped { done: format!("{} searches of this problem", s + 1) });
            }
        }
        Ok(())
    }

    /// One search from `q`: true on success (then `out.q`, `out.residual` hold it); given
    /// up when a stop is requested after `generation`.
    fn search(&self, target: &Isometry3<f64>, q: &mut [f64], out: &mut IkResult, generation: u64) -> bool {
        let n = q.len();
        let o = &self.options;
        let w = &o.weights;
        let mut j = [0.0; 6 * MAX_DOF];
        let mut a = [0.0; MAX_DOF * MAX_DOF];
        let mut v = [0.0; MAX_DOF * MAX_DOF];
        let mut history = [f64::INFINITY; 64];
        // E is evaluated at the start and after each of up to `iters` steps; every
        // evaluation counts as an iteration (as in the paper's solvers).
        for k in 0..=o.iters {
            // A stop request ends the search within a few thousand iterations.
            if k % STOP_CHECK_EVERY == STOP_CHECK_EVERY - 1 && crate::stop::stopped_since(generation) {
                return false;
            }
            out.iterations += 1;
            let t = self.chain.pose_and_jacobian(q, &mut j[..6 * n]);
            let e = pose_error(&t, target);
            let energy = 0.5 * (0..6).map(|r| w[r] * e[r] * e[r]).sum::<f64>();
            if energy < out.residual {
                out.residual = energy;
                out.q.copy_from_slice(q);
            }
            if energy < o.tol {
                return true;
            }
            if k == o.iters {
                break;
            }
            if let Method::LmRestart { patience, .. } = o.method {
                let p = patience.min(history.len() - 1);
                history[k % history.len()] = energy;
                if k >= p && energy > 1e4 * o.tol && energy > 0.5 * history[(k - p) % history.len()] {
                    return false;
                }
            }
            // g = JᵀWe (n), and δ from the method.
            let mut g = [0.0; MAX_DOF];
            for (i, gi) in g[..n].iter_mut().enumerate() {
                *gi = (0..6).map(|r| j[r * n + i] * w[r] * e[r]).sum();
            }
            let solved = match o.method {
                Method::NewtonRaphson { pinv: false } => {
                    let mut delta = e;
                    let ok = lu_solve(&mut j[..36], 6, &mut delta);
                    g[..6].copy_from_slice(&delta);
                    ok
                }
                Method::NewtonRaphson { pinv: true } => {
                    // J⁺e = (JᵀJ)⁺ Jᵀe; for a square J of full rank that is J⁻¹e.
                    let mut delta = e;
                    if n == 6 && lu_solve(&mut j[..36], 6, &mut delta) {
                        g[..6].copy_from_slice(&delta);
                    } else {
                        let _ = self.chain.pose_and_jacobian(q, &mut j[..6 * n]); // LU overwrote J
                        normal_matrix(&j, n, &[1.0; 6], &mut a);
                        for (i, gi) in g[..n].iter_mut().enumerate() {
                            *gi = (0..6).map(|r| j[r * n + i] * e[r]).sum();
                        }
                        sym_pinv_solve(&mut a[..n * n], n, &mut g[..n], &mut v[..n * n]);
                    }
                    true
                }
                Method::GaussNewton { pinv } => {
                    normal_matrix(&j, n, w, &mut a);
                    if pinv {
                        // The pseudoinverse equals the inverse while JᵀWJ is positive
                        // definite: Cholesky first, the eigen decomposition when it fails.
                        // (A failed factorisation leaves g as it was.)
                        if !cholesky_solve(&mut a[..n * n], n, &mut g[..n]) {
                            normal_matrix(&j, n, w, &mut a);
                            sym_pinv_solve(&mut a[..n * n], n, &mut g[..n], &mut v[..n * n]);
                        }
                        true
                    } else {
                        cholesky_solve(&mut a[..n * n], n, &mut g[..n]) || {
                            // JᵀWJ is only semidefinite: LU tells singular from indefinite.
                            normal_matrix(&j, n, w, &mut a);
                            lu_solve(&mut a[..n * n], n, &mut g[..n])
                        }
                    }
                }
                Method::LmWampler { lambda } => damped(&j, n, w, lambda, &mut a, &mut g),
                Method::LmChan { lambda } | Method::LmRestart { lambda, .. } => {
                    damped(&j, n, w, lambda * energy, &mut a, &mut g)
                }
                Method::LmSugihara { lambda } => damped(&j, n, w, energy + lambda, &mut a, &mut g),
            };
            if !solved || g[..n].iter().any(|x| !x.is_finite()) {
                return false; // singular: this search cannot go on
            }
            for (i, (qi, d)) in q.iter_mut().zip(&g[..n]).enumerate() {
                *qi += d;
                if o.limits && !self.chain.is_continuous(i) {
                    let l = &self.chain.limits()[i];
                    *qi = qi.clamp(l.lower, l.upper);
                }
            }
        }
        false
    }
}

/// A = JᵀWJ (n×n, row-major) from a row-major 6×n J.
fn normal_matrix(j: &[f64], n: usize, w: &[f64; 6], a: &mut [f64]) {
    for r in 0..n {
        for c in r..n {
            let s: f64 = (0..6).map(|k| j[k * n + r] * w[k] * j[k * n + c]).sum();
            a[r * n + c] = s;
            a[c * n + r] = s;
        }
    }
}

/// g ← (JᵀWJ + μI)⁻¹ g.
fn damped(j: &[f64], n: usize, w: &[f64; 6], mu: f64, a: &mut [f64], g: &mut [f64]) -> bool {
    normal_matrix(j, n, w, a);
    for i in 0..n {
        a[i * n + i] += mu;
    }
    cholesky_solve(&mut a[..n * n], n, &mut g[..n]) || {
        normal_matrix(j, n, w, a);
        for i in 0..n {
            a[i * n + i] += mu;
        }
        lu_solve(&mut a[..n * n], n, &mut g[..n])
    }
}
