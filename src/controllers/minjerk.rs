//! Minimum-jerk reference for the hand target (Flash & Hogan 1985).

use super::{ControlInput, ControlReport, Controller, Param, positive, set_inner_param};
use crate::error::Result;
use crate::model::{LinkId, RobotModel};
use crate::scene::Goal;
use nalgebra::Vector3;

/// Position and velocity of the minimum-jerk path from `start` to `end` over `duration`
/// seconds at time `t`: with s = clamp(t/T, 0, 1),
/// x(t) = x₀ + (x₁ − x₀)(10s³ − 15s⁴ + 6s⁵), ẋ(t) = (x₁ − x₀)(30s² − 60s³ + 30s⁴)/T.
pub fn min_jerk(start: &Vector3<f64>, end: &Vector3<f64>, duration: f64, t: f64) -> (Vector3<f64>, Vector3<f64>) {
    let s = (t / duration).clamp(0.0, 1.0);
    let shape = s * s * s * (10.0 - 15.0 * s + 6.0 * s * s);
    let rate = if t >= duration { 0.0 } else { 30.0 * s * s * (1.0 - s) * (1.0 - s) / duration };
    (start + (end - start) * shape, (end - start) * rate)
}

/// Target displacement treated as a new movement rather than drift (m).
const RETARGET_JUMP: f64 = 0.05;

/// Wraps a controller: instead of the task's hand target it receives a minimum-jerk
/// reference x_d(t), ẋ_d(t) from where the hand was when the target appeared to the
/// target, over `duration` seconds: bell-shaped hand speed, as in human reaching. A
/// target that jumps by more than 5 cm starts a new movement from the current reference;
/// one that drifts (a moving goal) keeps the timing and moves the endpoint, with the
/// task's target velocity added to ẋ_d. `reachlab run --controller minjerk` wraps `dls`.
#[derive(Debug)]
pub struct MinJerk<C> {
    inner: C,
    /// Movement duration T (s).
    pub duration: f64,
    hand: LinkId,
    start: Vector3<f64>,
    target: Option<Vector3<f64>>,
    elapsed: f64,
}

impl<C: Controller> MinJerk<C> {
    /// Wraps `inner` for the `hand` frame of `model`, T = 1 s.
    pub fn new(inner: C, model: &RobotModel) -> Result<Self> {
        Ok(Self { inner, duration: 1.0, hand: model.roles().hand, start: Vector3::zeros(), target: None, elapsed: 0.0 })
    }
}

impl<C: Controller> Controller for MinJerk<C> {
    fn name(&self) -> &'static str {
        "minjerk"
    }

    fn params(&self) -> Vec<Param> {
        let mut p =
            vec![Param { name: "duration", value: self.duration, unit: "s", doc: "movement time T of the reference" }];
        p.extend(self.inner.params());
        p
    }

    fn set_param(&mut self, name: &str, value: f64) -> Result<()> {
        match name {
            "duration" => self.duration = positive(name, value, false)?,
            _ => {
                let all = self.params();
                set_inner_param(&mut self.inner, &all, name, value)?
            }
        }
        Ok(())
    }

    fn validate(&self) -> Result<()> {
        self.inner.validate()
    }

    fn inner(&self) -> Option<&'static str> {
        Some(self.inner.name())
    }

    fn recorded_default(&self, name: &str) -> Option<f64> {
        self.inner.recorded_default(name)
    }

    fn reset(&mut self) {
        self.target = None;
        self.elapsed = 0.0;
        self.inner.reset();
    }

    fn command(&mut self, input: &ControlInput, qdot: &mut [f64]) -> ControlReport {
        let Some(target) = input.goal.hand_position else { return self.inner.command(input, qdot) };
        match self.target {
            // A target that jumps (or the first one): a new movement from the current
            // reference (or the hand).
            Some(old) if (old - target).norm() > RETARGET_JUMP => {
                self.start = min_jerk(&self.start, &old, self.duration, self.elapsed).0;
                self.elapsed = 0.0;
            }
            None => {
                self.start = input.poses.get(self.hand).translation.vector;
                self.elapsed = 0.0;
            }
            // A target that drifts (a moving goal): keep the timing, move the endpoint.
            Some(_) => {}
        }
        self.target = Some(target);
        let (x, mut v) = min_jerk(&self.start, &target, self.duration, self.elapsed);
        if let Some(target_velocity) = input.goal.hand_velocity {
            v += target_velocity;
        }
        self.elapsed += input.dt;
        let goal = Goal { hand_position: Some(x), hand_velocity: Some(v), ..input.goal.clone() };
        let inner_input = ControlInput { goal: &goal, ..*input };
        let mut report = self.inner.command(&inner_input, qdot);
        // Report the error to the task's target, not to the moving reference.
        report.error_norm = (target - input.poses.get(self.hand).translation.vector).norm();
        report
    }
}
