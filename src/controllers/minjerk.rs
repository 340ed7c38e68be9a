//! Minimum-jerk reference for the hand target (Flash & Hogan 1985).

use super::params::{self, ParamSet, param_set};
use super::{ControlInput, ControlReport, Controller, Param};
use crate::error::Result;
use crate::model::{LinkId, RobotModel};
use crate::scene::Goal;
use nalgebra::Vector3;
use std::collections::BTreeMap;

param_set! {
    /// The parameters of [`MinJerk`]'s reference (the wrapped controller has its own).
    pub struct MinJerkParams {
        /// Shortest movement time T of the reference.
        pub duration: f64, "s", Positive;
        /// Peak hand speed: T ≥ 1.875 D / max_speed for a movement of D (0 = no bound).
        pub max_speed: f64, "m/s", NonNegative;
    }
}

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

/// Peak hand speed of a minimum-jerk movement over distance D in time T, as a multiple
/// of D/T: max of 30s²(1 − s)² at s = ½.
const PEAK_SPEED_RATIO: f64 = 1.875;

/// Wraps a controller: instead of the task's hand target it receives a minimum-jerk
/// reference x_d(t), ẋ_d(t) from where the hand was when the target appeared to the
/// target: bell-shaped hand speed, as in human reaching. A movement over distance D
/// takes T = max(`duration`, 1.875 D / `max_speed`), so its peak hand speed 1.875 D/T
/// stays within `max_speed` (0 = no bound: T = `duration`). A target that jumps by more
/// than 5 cm starts a new movement from the current reference; one that drifts (a
/// moving goal) keeps the timing and moves the endpoint, with the task's target
/// velocity added to ẋ_d. `reachlab run --controller minjerk` wraps `dls`.
#[derive(Debug)]
pub struct MinJerk<C> {
    inner: C,
    /// The reference's parameters.
    pub params: MinJerkParams,
    hand: LinkId,
    start: Vector3<f64>,
    target: Option<Vector3<f64>>,
    elapsed: f64,
    /// T of the movement under way (s).
    movement: f64,
}

impl<C: Controller> MinJerk<C> {
    /// Default peak hand speed on the humanoid (m/s; × √[`arm_size`](super::arm_size) on
    /// another arm). Recordings made before it replay with 0, no bound.
    pub const DEFAULT_MAX_SPEED: f64 = 1.2;

    /// Wraps `inner` for the `hand` frame of `model`, T ≥ 1 s.
    pub fn new(inner: C, model: &RobotModel) -> Result<Self> {
        let duration = 1.0;
        Ok(Self {
            inner,
            params: MinJerkParams { duration, max_speed: Self::DEFAULT_MAX_SPEED * super::arm_size(model)?.sqrt() },
            hand: model.roles().hand,
            start: Vector3::zeros(),
            target: None,
            elapsed: 0.0,
            movement: duration,
        })
    }

    /// T of a movement over `distance` D (m): T = max(`duration`, 1.875 D / `max_speed`)
    /// (s), so that its peak hand speed 1.875 D/T is within `max_speed`; T = `duration`
    /// when `max_speed` is 0. A changed `duration` or `max_speed` takes effect at the next
    /// movement.
    pub fn movement_time(&self, distance: f64) -> f64 {
        let MinJerkParams { duration, max_speed } = self.params;
        if max_speed > 0.0 { duration.max(PEAK_SPEED_RATIO * distance / max_speed) } else { duration }
    }
}

impl<C: Controller> Controller for MinJerk<C> {
    fn name(&self) -> &'static str {
        "minjerk"
    }

    fn params(&self) -> Vec<Param> {
        let mut p = self.params.list();
        p.extend(self.inner.params());
        p
    }

    fn set_params(&mut self, fields: &BTreeMap<String, String>) -> Result<()> {
        params::set_wrapped(self.name(), &mut self.params, &mut self.inner, fields)
    }

    fn validate(&self) -> Result<()> {
        self.inner.validate()
    }

    fn wrapped(&self) -> Option<&dyn Controller> {
        Some(&self.inner)
    }

    fn reset(&mut self) {
        self.target = None;
        self.elapsed = 0.0;
        self.inner.reset();
    }

    fn command(&mut self, input: &ControlInput, qdot: &mut [f64]) -> ControlReport {
        let Some(target) = input.goal.hand_position else { return self.inner.command(input, qdot) };
        let new_start = match self.target {
            // A target that jumps (or the first one): a new movement from the current
            // reference (or the hand).
            Some(old) if (old - target).norm() > RETARGET_JUMP => {
                Some(min_jerk(&self.start, &old, self.movement, self.elapsed).0)
            }
            None => Some(input.poses.get(self.hand).translation.vector),
            // A target that drifts (a moving goal): keep the timing, move the endpoint.
            Some(_) => None,
        };
        if let Some(start) = new_start {
            self.start = start;
            self.elapsed = 0.0;
            self.movement = self.movement_time((target - start).norm());
        }
        self.target = Some(target);
        let (x, mut v) = min_jerk(&self.start, &target, self.movement, self.elapsed);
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
