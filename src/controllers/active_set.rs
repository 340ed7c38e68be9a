//! A dense primal active-set solver for small strictly convex QPs.
//!
//! minimise ½ xᵀ P x + cᵀ x subject to A x ≤ b, with P symmetric positive definite,
//! started from a feasible point. Each iteration solves the equality-constrained
//! subproblem on the working set W by the range-space method:
//! p = −P⁻¹ (g + A_Wᵀ λ) with (A_W P⁻¹ A_Wᵀ) λ = −A_W P⁻¹ g, g = P x + c, so
//! P⁻¹ g = x + P⁻¹ c. A zero step
//! with λ ≥ 0 is optimal; otherwise the most negative multiplier leaves W, or the step
//! is cut at the first blocking constraint, which joins W (Nocedal & Wright, alg. 16.3).
//! P⁻¹ and P⁻¹ aᵢᵀ for every row are formed once per solve, and the working set's
//! Schur complement gains or loses one row and column as rows join or leave, so an
//! iteration costs one k×k Cholesky of it; nothing is allocated. A row with
//! a single nonzero (a bound on one variable, most of the QP's rows) is multiplied in
//! one operation, which gives the same value as the full dot product.

use crate::ik::dense::{cholesky_factor, cholesky_solve, cholesky_substitute};
use nalgebra::{DMatrix, DVector};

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
    /// The problem is larger than the workspace (n variables, m rows) was made for.
    TooLarge,
}

/// The solver's workspace for up to `n` variables and `rows` constraint rows.
#[derive(Debug, Clone)]
pub struct ActiveSet {
    n: usize,
    rows: usize,
    /// P⁻¹ (n×n, row-major).
    p_inv: Vec<f64>,
    /// Row i: (P⁻¹ aᵢᵀ)ᵀ (rows×n, row-major).
    h: Vec<f64>,
    /// The rows of A (rows×n, row-major).
    a_rows: Vec<f64>,
    /// Per row: its only nonzero (column, value), if it has exactly one.
    unit: Vec<Option<(usize, f64)>>,
    /// bᵢ − aᵢ x, kept up to date along the steps.
    slack: Vec<f64>,
    /// aᵢ p for the current step p.
    a_step: Vec<f64>,
    /// Scratch n×n (the Cholesky factor of P), then k×k (the Schur complement).
    scratch: Vec<f64>,
    /// The Schur complement A_W P⁻¹ A_Wᵀ by working-set position (rows×rows, row-major;
    /// the lower triangle, the one the Cholesky reads).
    schur: Vec<f64>,
    working: Vec<usize>,
    in_working: Vec<bool>,
    /// P⁻¹ c.
    p_inv_c: Vec<f64>,
    p_inv_g: Vec<f64>,
    step: Vec<f64>,
    lambda: Vec<f64>,
}

impl ActiveSet {
    /// A workspace for QPs of `n` variables and at most `rows` constraint rows.
    pub fn new(n: usize, rows: usize) -> Self {
        Self {
            n,
            rows,
            p_inv: vec![0.0; n * n],
            h: vec![0.0; rows * n],
            a_rows: vec![0.0; rows * n],
            unit: vec![None; rows],
            slack: vec![0.0; rows],
            a_step: vec![0.0; rows],
            scratch: vec![0.0; n * n],
            schur: vec![0.0; rows * rows],
            working: Vec::with_capacity(rows),
            in_working: vec![false; rows],
            p_inv_c: vec![0.0; n],
            p_inv_g: vec![0.0; n],
            step: vec![0.0; n],
            lambda: vec![0.0; n],
        }
    }

    /// Solves the QP from the feasible start `x` (overwritten with the solution). Uses the
    /// first `m` rows of `a` and `b`. Returns the number of iterations.
    pub fn solve(
        &mut self,
        p: &DMatrix<f64>,
        c: &DVector<f64>,
        a: &DMatrix<f64>,
        b: &DVector<f64>,
        m: usize,
        x: &mut DVector<f64>,
    ) -> Result<usize, ActiveSetFailure> {
        const TOL: f64 = 1e-10;
        let n = self.n;
        if p.nrows() != n || p.ncols() != n || x.len() != n || a.ncols() != n || m > self.rows.min(a.nrows()) {
            return Err(ActiveSetFailure::TooLarge);
        }
        for i in 0..m {
            for j in 0..n {
                self.a_rows[i * n + j] = a[(i, j)];
            }
            let row = &self.a_rows[i * n..(i + 1) * n];
            let mut nonzeros = row.iter().enumerate().filter(|(_, v)| **v != 0.0);
            self.unit[i] = match (nonzeros.next(), nonzeros.next()) {
                (Some((j, &v)), None) => Some((j, v)),
                _ => None,
            };
            self.slack[i] = b[i] - row_dot(row, self.unit[i], x.as_slice());
        }
        if self.slack[..m].iter().any(|&s| s < -1e-9) {
            return Err(ActiveSetFailure::InfeasibleStart);
        }
        self.invert(p)?;
        for i in 0..m {
            let row = &self.a_rows[i * n..(i + 1) * n];
            for r in 0..n {
                self.h[i * n + r] = row_dot(row, self.unit[i], &self.p_inv[r * n..(r + 1) * n]);
            }
        }
        self.working.clear();
        for i in 0..m {
            self.in_working[i] = false;
            if self.slack[i].abs() <= 1e-12 {
                self.join(i);
            }
        }
        // P⁻¹ g = P⁻¹ (P x + c) = x + P⁻¹ c.
        for r in 0..n {
            self.p_inv_c[r] = dot(&self.p_inv[r * n..(r + 1) * n], c.as_slice());
        }
        for iteration in 0..(4 * (n + m)).max(50) {
            for r in 0..n {
                self.p_inv_g[r] = x[r] + self.p_inv_c[r];
            }
            let k = self.working.len();
            if k > n {
                return Err(ActiveSetFailure::Degenerate);
            }
            // λ = −S⁻¹ A_W P⁻¹ g with the Schur complement S = A_W P⁻¹ A_Wᵀ.
            for (r, &wr) in self.working.iter().enumerate() {
                self.scratch[r * k..r * k + r + 1].copy_from_slice(&self.schur[r * self.rows..r * self.rows + r + 1]);
                self.lambda[r] = -row_dot(&self.a_rows[wr * n..(wr + 1) * n], self.unit[wr], &self.p_inv_g);
            }
            if k > 0 && !cholesky_solve(&mut self.scratch[..k * k], k, &mut self.lambda[..k]) {
                return Err(ActiveSetFailure::Degenerate);
            }
            self.step.iter_mut().zip(&self.p_inv_g).for_each(|(s, pg)| *s = -pg);
            for (&w, &l) in self.working.iter().zip(&self.lambda[..k]) {
                self.step.iter_mut().zip(&self.h[w * n..(w + 1) * n]).for_each(|(s, h)| *s -= l * h);
            }
            if dot(&self.step, &self.step).sqrt() <= TOL * (1.0 + x.norm()) {
                match self.lambda[..k].iter().enumerate().min_by(|a, b| a.1.total_cmp(b.1)) {
                    Some((w, &l)) if l < -TOL => self.leave(w),
                    _ => return Ok(iteration + 1),
                }
                continue;
            }
            let mut alpha = 1.0;
            let mut blocking = None;
            for i in 0..m {
                let ap = row_dot(&self.a_rows[i * n..(i + 1) * n], self.unit[i], &self.step);
                self.a_step[i] = ap;
                if !self.in_working[i] && ap > TOL {
                    let room = self.slack[i] / ap;
                    if room < alpha {
                        alpha = room.max(0.0);
                        blocking = Some(i);
                    }
                }
            }
            for (xi, s) in x.iter_mut().zip(&self.step) {
                *xi += alpha * s;
            }
            for (slack, ap) in self.slack[..m].iter_mut().zip(&self.a_step) {
                *slack -= alpha * ap;
            }
            if let Some(i) = blocking {
                self.join(i);
            }
        }
        Err(ActiveSetFailure::IterationLimit)
    }

    /// Row `i` joins the working set: the Schur complement gains its row.
    fn join(&mut self, i: usize) {
        let (n, k) = (self.n, self.working.len());
        self.working.push(i);
        self.in_working[i] = true;
        let (row, unit) = (&self.a_rows[i * n..(i + 1) * n], self.unit[i]);
        for (s, &ws) in self.working.iter().enumerate() {
            self.schur[k * self.rows + s] = row_dot(row, unit, &self.h[ws * n..(ws + 1) * n]);
        }
    }

    /// The row at working-set position `w` leaves: the Schur complement loses its row
    /// and column.
    fn leave(&mut self, w: usize) {
        let leaving = self.working.remove(w);
        self.in_working[leaving] = false;
        let rows = self.rows;
        for r in w..self.working.len() {
            for s in 0..=r {
                self.schur[r * rows + s] = self.schur[(r + 1) * rows + s + usize::from(s >= w)];
            }
        }
    }

    /// P⁻¹ into `p_inv`, from one Cholesky factor and n substitutions.
    fn invert(&mut self, p: &DMatrix<f64>) -> Result<(), ActiveSetFailure> {
        let n = self.n;
        for r in 0..n {
            for j in 0..n {
                self.scratch[r * n + j] = p[(r, j)];
            }
        }
        if !cholesky_factor(&mut self.scratch[..n * n], n) {
            return Err(ActiveSetFailure::NotConvex);
        }
        for col in 0..n {
            self.step.fill(0.0);
            self.step[col] = 1.0;
            cholesky_substitute(&self.scratch[..n * n], n, &mut self.step);
            for r in 0..n {
                self.p_inv[r * n + col] = self.step[r];
            }
        }
        Ok(())
    }
}

/// row · v, in one multiply when `unit` names the row's only nonzero (the other terms
/// of the full sum are exact zeros, so the value is the same).
fn row_dot(row: &[f64], unit: Option<(usize, f64)>, v: &[f64]) -> f64 {
    match unit {
        Some((j, a)) => a * v[j],
        None => dot(row, v),
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}
