//! A dense primal active-set solver for small strictly convex QPs.
//!
//! minimise ½ xᵀ P x + cᵀ x subject to A x ≤ b, with P symmetric positive definite,
//! started from a feasible point. Each iteration solves the equality-constrained
//! subproblem on the working set W by the range-space method:
//! p = −P⁻¹ (g + A_Wᵀ λ) with (A_W P⁻¹ A_Wᵀ) λ = −A_W P⁻¹ g, g = P x + c. A zero step
//! with λ ≥ 0 is optimal; otherwise the most negative multiplier leaves W, or the step
//! is cut at the first blocking constraint, which joins W (Nocedal & Wright, alg. 16.3).

use nalgebra::{Cholesky, DMatrix, DVector, Dyn};

/// Why the active-set solver stopped without a solution.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ActiveSetFailure {
    /// P is not positive definite.
    NotConvex,
    /// The starting point violates a constraint.
    InfeasibleStart,
    /// The working set became degenerate (dependent active rows).
    Degenerate,
    /// No convergence within the iteration limit.
    IterationLimit,
}

/// Solves the QP from the feasible start `x` (overwritten with the solution). Uses the
/// first `m` rows of `a` and `b`. Returns the number of iterations.
pub fn solve(
    p: &DMatrix<f64>,
    c: &DVector<f64>,
    a: &DMatrix<f64>,
    b: &DVector<f64>,
    m: usize,
    x: &mut DVector<f64>,
) -> Result<usize, ActiveSetFailure> {
    const TOL: f64 = 1e-10;
    let n = p.nrows();
    let chol: Cholesky<f64, Dyn> = Cholesky::new(p.clone()).ok_or(ActiveSetFailure::NotConvex)?;
    if (0..m).any(|i| a.row(i).dot(&x.transpose()) > b[i] + 1e-9) {
        return Err(ActiveSetFailure::InfeasibleStart);
    }
    let mut working: Vec<usize> = (0..m).filter(|&i| (a.row(i).dot(&x.transpose()) - b[i]).abs() <= 1e-12).collect();
    for iteration in 0..(4 * (n + m)).max(50) {
        let g = p * &*x + c;
        let k = working.len();
        let pinv_g = chol.solve(&g);
        let (step, lambda) = if k == 0 {
            (-pinv_g, DVector::zeros(0))
        } else {
            let aw = DMatrix::from_fn(k, n, |r, col| a[(working[r], col)]);
            let pinv_awt = chol.solve(&aw.transpose());
            let schur = &aw * &pinv_awt;
            let lambda = Cholesky::new(schur).ok_or(ActiveSetFailure::Degenerate)?.solve(&(-(&aw * &pinv_g)));
            (-(pinv_g + &pinv_awt * &lambda), lambda)
        };
        if step.norm() <= TOL * (1.0 + x.norm()) {
            match lambda.iter().enumerate().min_by(|a, b| a.1.total_cmp(b.1)) {
                Some((i, &l)) if l < -TOL => {
                    working.remove(i);
                }
                _ => return Ok(iteration + 1),
            }
            continue;
        }
        let mut alpha = 1.0;
        let mut blocking = None;
        for i in (0..m).filter(|i| !working.contains(i)) {
            let ap = a.row(i).dot(&step.transpose());
            if ap > TOL {
                let room = (b[i] - a.row(i).dot(&x.transpose())) / ap;
                if room < alpha {
                    alpha = room.max(0.0);
                    blocking = Some(i);
                }
            }
        }
        *x += &step * alpha;
        if let Some(i) = blocking {
            working.push(i);
        }
    }
    Err(ActiveSetFailure::IterationLimit)
}
