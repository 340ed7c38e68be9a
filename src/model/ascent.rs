//! Coordinate ascent over some of a robot's joints: the deterministic search the inferred
//! postures (`stretched.rs`, `rest.rs`) share.
//!
//! Each joint in turn is set to the best of a grid of [`GRID`] values over its range (one
//! turn for a continuous joint), three sweeps over the joints; then two finer passes,
//! each searching ± (range / [`GRID`]) / 4^(pass − 1) about the value so far in
//! [`FINE_TRIES`] steps, three sweeps each. A joint keeps its value unless another is
//! better by more than [`MIN_GAIN`].

use super::{JointLimits, RobotModel};
use crate::error::Result;

/// Values tried per joint in the first pass.
const GRID: usize = 72;
/// Values tried per joint in each finer pass.
const FINE_TRIES: usize = 16;
/// Improvements smaller than this keep a joint where it is (units of the score).
const MIN_GAIN: f64 = 1e-6;

/// Maximises `score` over the joints `joints` (model indices) of `q`, starting from `q`
/// and leaving the best configuration found there; returns its score.
pub(super) fn ascend(
    limits: &[JointLimits],
    joints: &[usize],
    q: &mut [f64],
    mut score: impl FnMut(&[f64]) -> Result<f64>,
) -> Result<f64> {
    let mut best = score(q)?;
    for pass in 0..3 {
        for _ in 0..3 {
            for &j in joints {
                let (start, end) = limits[j].one_turn().into_inner();
                let (lo, hi, tries) = if pass == 0 {
                    (start, end, GRID)
                } else {
                    let half = (end - start) / GRID as f64 / 4f64.powi(pass - 1);
                    ((q[j] - half).max(start), (q[j] + half).min(end), FINE_TRIES)
                };
                let mut chosen = q[j];
                for k in 0..=tries {
                    q[j] = lo + (hi - lo) * k as f64 / tries as f64;
                    let s = score(q)?;
                    if s > best + MIN_GAIN {
                        (best, chosen) = (s, q[j]);
                    }
                }
                q[j] = chosen;
            }
        }
    }
    Ok(best)
}

/// The values of `joints` in `q` by joint name, each rounded to 1 mrad (or 1 µm), so a
/// profile printed with the posture reads well.
pub(super) fn posture(model: &RobotModel, joints: &[usize], q: &[f64]) -> Vec<(String, f64)> {
    let names: Vec<&str> = model.joint_names().collect();
    joints.iter().map(|&j| (names[j].to_string(), (1e3 * q[j]).round() / 1e3)).collect()
}
