//! Objective: stay near a rest posture.

use crate::controllers::{ControlInput, Objective};
use nalgebra::DMatrix;

/// Posture objective: e = W (q_rest − q) (rad, n rows), J = W with W = diag(w) ≥ 0.
/// Used at the bottom of a priority stack or in the null space of the main task.
#[derive(Debug, Clone)]
pub struct Posture {
    rest: Vec<f64>,
    weights: Vec<f64>,
}

impl Posture {
    /// Posture objective toward `rest` (rad) with unit weights.
    pub fn new(rest: Vec<f64>) -> Self {
        let weights = vec![1.0; rest.len()];
        Self { rest, weights }
    }

    /// Sets the per-joint weights w (dimensionless, ≥ 0); a vector of the wrong length
    /// leaves the objective unevaluable (it reports no target).
    pub fn with_weights(mut self, weights: Vec<f64>) -> Self {
        self.weights = weights;
        self
    }

    /// The rest posture (rad).
    pub fn rest(&self) -> &[f64] {
        &self.rest
    }

    /// The posture cost ½ Σ wᵢ² (q_rest,i − qᵢ)² (rad²).
    pub fn cost(&self, q: &[f64]) -> f64 {
        0.5 * q.iter().zip(&self.rest).zip(&self.weights).map(|((qi, ri), wi)| (wi * (ri - qi)).powi(2)).sum::<f64>()
    }
}

impl Objective for Posture {
    fn name(&self) -> &'static str {
        "posture"
    }

    fn dim(&self) -> usize {
        self.rest.len()
    }

    fn evaluate(&mut self, input: &ControlInput, error: &mut [f64], jacobian: &mut DMatrix<f64>) -> bool {
        let n = self.rest.len();
        if input.q.len() != n || self.weights.len() != n || error.len() != n || jacobian.shape() != (n, n) {
            return false;
        }
        jacobian.fill(0.0);
        for i in 0..n {
            error[i] = self.weights[i] * (self.rest[i] - input.q[i]);
            jacobian[(i, i)] = self.weights[i];
        }
        true
    }
}
