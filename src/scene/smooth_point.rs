//! A point that follows a target smoothly: what a hand reference does when the point it
//! aims at jumps (a task's next phase, a planner's next waypoint).

use nalgebra::Vector3;

/// A point r (m) with its velocity ṙ (m/s) that follows a target p as the critically
/// damped second-order system r̈ = ω²(p − r) − 2ω ṙ: a step of p becomes a smooth move
/// (95 % of it in 4.7/ω s, velocity and position continuous) instead of a step that a
/// resolved-rate law turns into a jump of its command.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SmoothPoint {
    /// r (m).
    pub position: Vector3<f64>,
    /// ṙ (m/s).
    pub velocity: Vector3<f64>,
}

impl SmoothPoint {
    /// At rest at `position` (m).
    pub fn at_rest(position: Vector3<f64>) -> Self {
        Self { position, velocity: Vector3::zeros() }
    }

    /// Advances by `dt` (s) toward `target` (m), held for the step, at ω = `omega`
    /// (1/s), solved exactly so it is stable at any ω·dt: with x = r − p,
    /// x(t) = (x₀ + (ṙ₀ + ω x₀) t) e^(−ωt) and ṙ(t) = (ṙ₀ − ω (ṙ₀ + ω x₀) t) e^(−ωt).
    /// Returns the new r. ω ≤ 0 (or not finite) jumps to the target and stops there.
    pub fn follow(&mut self, target: Vector3<f64>, omega: f64, dt: f64) -> Vector3<f64> {
        if !(omega > 0.0 && omega.is_finite()) {
            *self = Self::at_rest(target);
            return target;
        }
        let x = self.position - target;
        let rise = self.velocity + omega * x;
        let decay = (-omega * dt).exp();
        self.position = target + (x + rise * dt) * decay;
        self.velocity = (self.velocity - omega * rise * dt) * decay;
        self.position
    }
}
