//! Position-only inverse kinematics of one frame on the whole robot.

use super::DampedInverse;
use crate::error::Result;
use crate::model::{LinkId, LinkPoses, RobotModel};
use nalgebra::Vector3;

/// min over q within the limits of ‖p_hand(q) − target‖ (m) and the q that attains it, by
/// Levenberg–Marquardt from each of `starts` (`iterations` steps each): a step Δq = Jᵀ(J Jᵀ + λ²I)⁻¹ e with the
/// columns of joints pinned at a limit (and pushed further out) removed, the result
/// clamped into the limits, accepted if it lowers the distance (λ halves) or rejected
/// (λ doubles).
pub fn hand_position_ik(
    model: &RobotModel,
    hand: LinkId,
    target: &Vector3<f64>,
    starts: &[Vec<f64>],
    iterations: usize,
) -> Result<(f64, Vec<f64>)> {
    let n = model.dof();
    let mut poses = model.new_link_poses();
    let mut jacobian = model.new_jacobian();
    let mut solver = DampedInverse::new(3, n);
    let mut step = vec![0.0; n];
    let mut trial = vec![0.0; n];
    let mut best = (f64::INFINITY, Vec::new());
    let distance = |q: &[f64], poses: &mut LinkPoses| -> Result<f64> {
        model.forward_kinematics(q, poses)?;
        Ok((target - poses.get(hand).translation.vector).norm())
    };
    for start in starts {
        let mut q = start.clone();
        let mut lambda = 0.1;
        let mut current = distance(&q, &mut poses)?;
        for _ in 0..iterations {
            model.forward_kinematics(&q, &mut poses)?;
            let e = target - poses.get(hand).translation.vector;
            model.jacobian_into(&poses, hand, &Vector3::zeros(), &mut jacobian)?;
            // Gradient of ½‖e‖² is −Jᵀe: a joint at a limit whose descent points out stays put.
            for (c, (&qi, lim)) in q.iter().zip(model.limits()).enumerate() {
                let descent: f64 = (0..3).map(|r| jacobian[(r, c)] * e[r]).sum();
                if (qi <= lim.lower && descent < 0.0) || (qi >= lim.upper && descent > 0.0) {
                    jacobian.column_mut(c).fill(0.0);
                }
            }
            if !(solver.factor(&jacobian, 3, lambda) && solver.apply(&jacobian, e.as_slice(), &mut step)) {
                break;
            }
            for (((t, &qi), s), lim) in trial.iter_mut().zip(&q).zip(&step).zip(model.limits()) {
                *t = lim.clamp_position(qi + s);
            }
            let next = distance(&trial, &mut poses)?;
            if next < current {
                q.copy_from_slice(&trial);
                current = next;
                lambda = (lambda * 0.5).max(1e-4);
            } else {
                lambda *= 2.0;
                if lambda > 10.0 {
                    break;
                }
            }
        }
        if current < best.0 {
            best = (current, q);
        }
    }
    Ok(best)
}
