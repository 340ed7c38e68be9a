//! Commands a real arm can execute: the change of a joint-velocity command from one
//! control tick to the next bounded by the joint's acceleration limit, and no joint
//! driven toward a stop faster than it can brake for.

use super::JointLimits;

/// The velocity bounds (rad/s or m/s) a joint at `q` may be commanded for one tick of
/// `dt` with acceleration limit `a`, having been commanded `previous`:
///
/// - the velocity limit, |v| ≤ v_max;
/// - the acceleration limit, |v − previous| ≤ a·dt;
/// - viability (Del Prete 2018, "Joint position and velocity bounds in discrete-time
///   acceleration/torque control"): after a tick at v the joint must still brake to a
///   stop before its limit at a, d − v·dt ≥ v²/(2a) with d the distance to the limit, so
///   v ≤ −a·dt + √(a²dt² + 2a·d) toward the upper stop, and the same toward the lower.
///
/// When `previous` is already outside the viable bounds (a contact pushed the joint),
/// the bounds are what braking at `a` reaches from it.
pub fn bounds(q: f64, previous: f64, limits: &JointLimits, a: f64, dt: f64) -> (f64, f64) {
    let hi = limits.velocity.min(braking_speed(limits.upper - q, a, dt));
    let lo = (-limits.velocity).max(-braking_speed(q - limits.lower, a, dt));
    let (reach_lo, reach_hi) = (previous - a * dt, previous + a * dt);
    if reach_hi < lo {
        return (reach_hi, reach_hi);
    }
    if reach_lo > hi {
        return (reach_lo, reach_lo);
    }
    (lo.max(reach_lo), hi.min(reach_hi))
}

/// The fastest approach (rad/s or m/s) toward a stop `room` away that still brakes in
/// time at deceleration `a` after one tick of `dt` at that speed (Del Prete 2018):
/// v = −a·dt + √(a²dt² + 2a·room), from room − v·dt ≥ v²/(2a); 0 at (or past) the stop,
/// unbounded for an infinite room.
pub fn braking_speed(room: f64, a: f64, dt: f64) -> f64 {
    if room.is_finite() { -a * dt + (a * a * dt * dt + 2.0 * a * room.max(0.0)).sqrt() } else { f64::INFINITY }
}

/// A change of a command below this (rad/s or m/s) is rounding, not a limit at work: a
/// controller that plans with [`bounds`] (the QP) lands on them within it.
const ROUNDING: f64 = 1e-9;

/// Moves `command` (one entry per joint) into [`bounds`] by scaling its change from
/// `previous` with one factor s ∈ [0, 1] for every joint, so the step keeps its direction
/// in joint space, then clamping each joint whose bounds exclude even its previous
/// command. A joint that asks for its bound within rounding is clamped onto it and
/// does not set s (else a planner landing 1e-12 over a bound its previous command sat
/// on would freeze every joint's change). Returns whether the command changed by more
/// than rounding.
pub fn limit(command: &mut [f64], previous: &[f64], q: &[f64], limits: &[JointLimits], accel: &[f64], dt: f64) -> bool {
    let mut scale: f64 = 1.0;
    for j in 0..command.len() {
        let (lo, hi) = bounds(q[j], previous[j], &limits[j], accel[j], dt);
        let (p, change) = (previous[j], command[j] - previous[j]);
        if p < lo || p > hi || change == 0.0 || (lo - ROUNDING..=hi + ROUNDING).contains(&command[j]) {
            continue;
        }
        let room = if change > 0.0 { hi - p } else { lo - p };
        scale = scale.min((room / change).clamp(0.0, 1.0));
    }
    let mut changed = false;
    for j in 0..command.len() {
        let (lo, hi) = bounds(q[j], previous[j], &limits[j], accel[j], dt);
        let scaled = if scale < 1.0 { previous[j] + scale * (command[j] - previous[j]) } else { command[j] };
        let v = scaled.max(lo).min(hi);
        changed |= (v - command[j]).abs() > ROUNDING;
        command[j] = v;
    }
    changed
}
