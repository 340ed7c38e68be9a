//! The `stretched` posture of a robot whose profile names none, inferred from its
//! kinematics: the arm as straight as its limits allow, where `singular_start` begins.
//!
//! Over the rest posture, the joints that position the hand (the profile's three
//! positioning joints, else every arm joint but the first, which on an arm standing on
//! a table turns it about the vertical) are set, by coordinate ascent, to maximise
//! ‖p_hand − p_shoulder‖ + [`HEIGHT_WEIGHT`] · (z_hand − z_shoulder): the hand as far
//! from the shoulder as it goes (the arm straight, a singular posture: the Jacobian
//! loses the rank along it) and, of the straight postures, the one pointing highest,
//! clear of the table. Deterministic: coordinate ascent from the rest posture
//! (`ascent.rs`).

use super::RobotModel;
use crate::error::Result;

/// Weight of the hand's height over the shoulder against its distance (m per m).
pub const HEIGHT_WEIGHT: f64 = 0.1;

/// The stretched posture's values, by joint name, for the joints it sets.
pub(crate) fn infer(model: &RobotModel) -> Result<Vec<(String, f64)>> {
    let roles = model.roles();
    let joints: Vec<usize> = match roles.positioning {
        Some(p) => p.to_vec(),
        None => (0..model.dof()).filter(|&i| roles.arm[i]).skip(1).collect(),
    };
    let mut q = roles.rest.clone();
    let mut poses = model.new_link_poses();
    let score = |q: &[f64]| -> Result<f64> {
        model.forward_kinematics(q, &mut poses)?;
        let d = poses.get(roles.hand).translation.vector - poses.get(roles.shoulder).translation.vector;
        Ok(d.norm() + HEIGHT_WEIGHT * d.z)
    };
    let limits: Vec<_> = model.limits().cloned().collect();
    super::ascent::ascend(&limits, &joints, &mut q, score)?;
    // The limits still hold: the posture is clamped into them where it is used.
    Ok(super::ascent::posture(model, &joints, &q))
}
