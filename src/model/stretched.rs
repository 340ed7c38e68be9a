//! The `stretched` posture of a robot whose profile names none, inferred from its
//! kinematics: the arm as straight as its limits allow, where `singular_start` begins.
//!
//! Over the rest posture, the joints that position the hand (the profile's three
//! positioning joints, else every arm joint but the first, which on an arm standing on
//! a table turns it about the vertical) are set, by coordinate ascent, to maximise
//! ‖p_hand − p_shoulder‖ + [`HEIGHT_WEIGHT`] · (z_hand − z_shoulder): the hand as far
//! from the shoulder as it goes (the arm straight, a singular posture: the Jacobian
//! loses the rank along it) and, of the straight postures, the one pointing highest,
//! clear of the table. Deterministic: a grid of [`GRID`] values per joint over its
//! range (one turn for a continuous joint), then two finer passes, three sweeps each; a
//! joint keeps its rest value unless another is better by more than 1 µm.

use super::{LinkPoses, RobotModel};
use crate::error::Result;

/// Weight of the hand's height over the shoulder against its distance (m per m).
pub const HEIGHT_WEIGHT: f64 = 0.1;
/// Values tried per joint in the first pass.
const GRID: usize = 72;
/// Values tried per joint in each finer pass.
const FINE_TRIES: usize = 16;
/// Improvements smaller than this keep a joint where it is (m).
const MIN_GAIN: f64 = 1e-6;

/// The stretched posture's values, by joint name, for the joints it sets.
pub(crate) fn infer(model: &RobotModel) -> Result<Vec<(String, f64)>> {
    let roles = model.roles();
    let joints: Vec<usize> = match roles.positioning {
        Some(p) => p.to_vec(),
        None => (0..model.dof()).filter(|&i| roles.arm[i]).skip(1).collect(),
    };
    let mut q = roles.rest.clone();
    let mut poses = model.new_link_poses();
    let score = |q: &[f64], poses: &mut LinkPoses| -> Result<f64> {
        model.forward_kinematics(q, poses)?;
        let d = poses.get(roles.hand).translation.vector - poses.get(roles.shoulder).translation.vector;
        Ok(d.norm() + HEIGHT_WEIGHT * d.z)
    };
    let limits: Vec<_> = model.limits().cloned().collect();
    let mut best = score(&q, &mut poses)?;
    // Pass 0 spans each range in GRID steps; pass p > 0 searches ± (range / GRID) / 4^(p−1)
    // about the value so far in FINE_TRIES steps.
    for pass in 0..3 {
        for _ in 0..3 {
            for &j in &joints {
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
                    let s = score(&q, &mut poses)?;
                    if s > best + MIN_GAIN {
                        (best, chosen) = (s, q[j]);
                    }
                }
                q[j] = chosen;
            }
        }
    }
    let names: Vec<&str> = model.joint_names().collect();
    // Rounded to 1 mrad (or 1 µm), so a profile printed with it reads well; the limits
    // still hold (the posture is clamped into them where it is used).
    Ok(joints.iter().map(|&j| (names[j].to_string(), (1e3 * q[j]).round() / 1e3)).collect())
}
