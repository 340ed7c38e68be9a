//! Keeping a joint-velocity command inside the robot's limits.

use crate::model::RobotModel;

/// Makes `qdot` (rad/s) respect the robot's limits, in place, and returns true if it
/// had to change it.
///
/// 1. Position limits over the next `dt` seconds, joint by joint: q̇ᵢ is clipped to
///    `[(lᵢ − qᵢ)/dt, (uᵢ − qᵢ)/dt]` (a joint at a limit may only move back; a joint
///    past one may only return). Clipping one joint leaves the others free, so a
///    single joint at its stop does not freeze the arm.
/// 2. Velocity limits: the whole vector is scaled down uniformly, keeping its
///    direction, until every `|q̇ᵢ| ≤ vᵢ`.
///
/// Non-finite entries become 0. If `q` or `qdot` does not have n entries the command is
/// zeroed (and true returned): no motion is safer than a half-checked one. Allocation-free.
pub fn clamp_to_limits(model: &RobotModel, q: &[f64], dt: f64, qdot: &mut [f64]) -> bool {
    if q.len() != model.dof() || qdot.len() != model.dof() {
        qdot.fill(0.0);
        return true;
    }
    let mut changed = false;
    let mut scale: f64 = 1.0;
    for ((v, &qi), lim) in qdot.iter_mut().zip(q).zip(model.limits()) {
        let (lo, hi) = lim.velocity_bounds(qi, dt);
        let clipped = if v.is_finite() { v.clamp(lo, hi) } else { 0.0 };
        if clipped != *v {
            *v = clipped;
            changed = true;
        }
        if v.abs() > lim.velocity {
            scale = scale.min(lim.velocity / v.abs());
        }
    }
    if scale < 1.0 {
        qdot.iter_mut().for_each(|v| *v *= scale);
        changed = true;
    }
    changed
}
