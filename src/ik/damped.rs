//! Damped least-squares algebra on preallocated buffers (no allocation per call).
//!
//! For a k×n Jacobian J and damping λ ≥ 0:
//! - J* = Jᵀ (J Jᵀ + λ² I)⁻¹ (the pseudoinverse J⁺ when λ = 0 and J has full row rank),
//! - N = I − J* J, the (damped) null-space projector.
//!
//! or, with the sharp filter ([`DampedInverse::factor_sharp`]), with A = J Jᵀ:
//! - J* = Jᵀ A (A² + λ⁴ I)⁻¹. Along a singular direction of J (σ, m/rad) J* divides by
//!   σ³/(σ⁴ + λ⁴) where damped least squares divides by σ/(σ² + λ²): the same as the
//!   pseudoinverse for σ ≫ λ, the same 1/(2λ) at σ = λ, but cubic instead of linear in σ
//!   for σ ≪ λ, so directions in which the joints move the hand little are left almost
//!   alone. The gain peaks at 3^¾/(4λ) ≈ 0.57/λ (at σ = 3^¼ λ), so ‖J* v‖ ≤ 0.57 ‖v‖/λ.
//!
//! The k×k system is solved by the crate's one dense Cholesky factorisation
//! ([`dense`](super::dense)), which fails here when a pivot of J Jᵀ + λ² I falls below
//! 1e-12 of its largest diagonal entry: at (or within rounding of) a singularity with λ = 0. Every method checks sizes and does nothing
//! (returning false) on a mismatch or without a successful factorisation.

use super::dense::{cholesky_factor_above, cholesky_substitute};
use nalgebra::{DMatrix, DVector};

/// Relative pivot below which J Jᵀ + λ² I counts as singular.
const PIVOT_TOLERANCE: f64 = 1e-12;

/// Scratch space for damped inverses of Jacobians with up to `k` rows and `n` columns.
#[derive(Debug, Clone)]
pub struct DampedInverse {
    /// Cholesky factor L of J Jᵀ + λ² I, or of A² + λ⁴ I with the sharp filter (lower
    /// triangle), k×k row-major in the first k² entries of a buffer for the largest k.
    factor: Vec<f64>,
    /// A = J Jᵀ (k×k row-major, as `factor`).
    gram: Vec<f64>,
    /// Whether the factor is the sharp filter's.
    sharp: bool,
    /// Right-hand sides, k×n (columns of J for the projector).
    rhs: DMatrix<f64>,
    /// A k-vector, and room for a copy of it.
    y: DVector<f64>,
    scratch: DVector<f64>,
    rows: usize,
    factored: bool,
}

impl DampedInverse {
    /// Buffers for Jacobians of at most `max_rows` rows and exactly `n` columns.
    pub fn new(max_rows: usize, n: usize) -> Self {
        Self {
            factor: vec![0.0; max_rows * max_rows],
            gram: vec![0.0; max_rows * max_rows],
            sharp: false,
            rhs: DMatrix::zeros(max_rows, n),
            y: DVector::zeros(max_rows),
            scratch: DVector::zeros(max_rows),
            rows: 0,
            factored: false,
        }
    }

    /// Factors J Jᵀ + λ² I for the first `k` rows of `j` (k ≤ max_rows). Returns false if
    /// it is not positive definite (J rank deficient and λ = 0).
    pub fn factor(&mut self, j: &DMatrix<f64>, k: usize, lambda: f64) -> bool {
        self.factor_with(j, k, lambda, false)
    }

    /// Factors A² + λ⁴ I, A = J Jᵀ, for the first `k` rows of `j`: the sharp filter (see
    /// the module). Returns false if it is not positive definite (J rank deficient and
    /// λ = 0).
    pub fn factor_sharp(&mut self, j: &DMatrix<f64>, k: usize, lambda: f64) -> bool {
        self.factor_with(j, k, lambda, true)
    }

    fn factor_with(&mut self, j: &DMatrix<f64>, k: usize, lambda: f64, sharp: bool) -> bool {
        self.factored = false;
        let max_rows = self.y.len();
        if k == 0 || k > max_rows || k > j.nrows() || j.ncols() != self.rhs.ncols() || !lambda.is_finite() {
            return false;
        }
        self.rows = k;
        self.sharp = sharp;
        // A = J Jᵀ, then J Jᵀ + λ² I or A² + λ⁴ I (lower triangle) into the factor.
        let a = &mut self.gram[..k * k];
        for r in 0..k {
            for c in 0..=r {
                let s = j.row(r).dot(&j.row(c));
                (a[r * k + c], a[c * k + r]) = (s, s);
            }
        }
        let l = &mut self.factor[..k * k];
        for r in 0..k {
            for c in 0..=r {
                l[r * k + c] = if sharp {
                    (0..k).map(|m| a[r * k + m] * a[m * k + c]).sum::<f64>() + if r == c { lambda.powi(4) } else { 0.0 }
                } else if r == c {
                    a[r * k + c] + lambda * lambda
                } else {
                    a[r * k + c]
                };
            }
        }
        let scale = (0..k).map(|a| l[a * k + a]).fold(0.0, f64::max).max(f64::MIN_POSITIVE);
        self.factored = cholesky_factor_above(l, k, PIVOT_TOLERANCE * scale);
        self.factored
    }

    /// out = J* v = Jᵀ (J Jᵀ + λ² I)⁻¹ v, after a successful [`DampedInverse::factor`] of `j`
    /// (`v` has at least k entries, `out` exactly n).
    pub fn apply(&mut self, j: &DMatrix<f64>, v: &[f64], out: &mut [f64]) -> bool {
        let k = self.rows;
        if !self.factored || v.len() < k || out.len() != j.ncols() || j.ncols() != self.rhs.ncols() {
            return false;
        }
        self.y.as_mut_slice()[..k].copy_from_slice(&v[..k]);
        self.solve_in_place();
        for (c, o) in out.iter_mut().enumerate() {
            *o = (0..k).map(|r| j[(r, c)] * self.y[r]).sum();
        }
        true
    }

    /// Writes N = I − J* J (n×n) into `projector`, after a successful factor of `j`.
    pub fn projector(&mut self, j: &DMatrix<f64>, projector: &mut DMatrix<f64>) -> bool {
        let (k, n) = (self.rows, j.ncols());
        if !self.factored || n != self.rhs.ncols() || projector.shape() != (n, n) {
            return false;
        }
        // X = (J Jᵀ + λ² I)⁻¹ J (A (A² + λ⁴ I)⁻¹ J sharp), column by column, into `rhs`.
        for c in 0..n {
            for r in 0..k {
                self.y[r] = j[(r, c)];
            }
            self.solve_in_place();
            for r in 0..k {
                self.rhs[(r, c)] = self.y[r];
            }
        }
        // N = I − Jᵀ X.
        for a in 0..n {
            for b in 0..n {
                let s: f64 = (0..k).map(|r| j[(r, a)] * self.rhs[(r, b)]).sum();
                projector[(a, b)] = if a == b { 1.0 - s } else { -s };
            }
        }
        true
    }

    /// y ← (J Jᵀ + λ² I)⁻¹ y, or A (A² + λ⁴ I)⁻¹ y with the sharp filter, in the first k
    /// entries of `y`, after a successful factor.
    fn solve_in_place(&mut self) {
        let k = self.rows;
        let y = &mut self.y.as_mut_slice()[..k];
        cholesky_substitute(&self.factor[..k * k], k, y);
        if self.sharp {
            let scratch = &mut self.scratch.as_mut_slice()[..k];
            scratch.copy_from_slice(y);
            for (r, out) in y.iter_mut().enumerate() {
                *out = (0..k).map(|c| self.gram[r * k + c] * scratch[c]).sum();
            }
        }
    }
}
