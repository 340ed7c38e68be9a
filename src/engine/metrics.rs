//! What an episode did, tallied step by step by the engine.

use super::observer::LimitHit;
use crate::controllers::{ControlReport, ControlStatus};
use crate::model::{LinkId, LinkPoses, RobotModel};
use crate::sim::Sim;
use crate::tasks::{ERROR_UNITS, Outcome, Task, TaskView};
use nalgebra::Vector3;
use serde::{Deserialize, Deserializer, Serialize};
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::Instant;

/// A joint within this distance of a limit has hit it (rad or m).
const LIMIT_HIT_MARGIN: f64 = 1e-3;

/// A change of a joint's command larger than this counts toward chatter (rad/s or m/s).
pub const CHATTER_STEP: f64 = 0.1;

/// The most reversals of one joint's command (changes larger than [`CHATTER_STEP`]
/// against the direction of its previous such change) within one second, the last
/// round(1 s / control period) ticks, that a command may make under
/// [`SimConfig::chatter_stop`](crate::sim::SimConfig::chatter_stop): the eval's chatter
/// bound (reversals per joint per second).
pub const MAX_CHATTER_PER_S: usize = 3;

/// What one episode did. Its JSON (serde) reads back equal, bit for bit: how an
/// episode run elsewhere (a Ray worker) comes back.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeMetrics {
    /// Seed of the episode's random draws.
    pub seed: u64,
    /// Whether the task ended in success.
    pub success: bool,
    /// How it ended ([`Outcome::Running`] for an episode ended early by its caller).
    pub outcome: Outcome,
    /// Control steps taken.
    pub steps: usize,
    /// Simulated time (s).
    pub sim_time_s: f64,
    /// Task error at the end, in `error_unit`.
    pub final_error: f64,
    /// Smallest task error during the episode.
    pub min_error: f64,
    /// Unit of the task error ("m", "rad", "N").
    #[serde(deserialize_with = "error_unit")]
    pub error_unit: Unit,
    /// Simulated time at which the task terminated in success (s); `None` for a failure
    /// and for tracking tasks, which are scored at the time limit.
    pub time_to_success_s: Option<f64>,
    /// Distance travelled by the robot's hand frame (m).
    pub path_length_m: f64,
    /// Control steps that ended with a robot link touching a scene object.
    pub contact_steps: usize,
    /// Control steps that ended with two robot links touching each other.
    pub self_contact_steps: usize,
    /// Deepest penetration of any contact (m).
    pub max_penetration_m: f64,
    /// Largest joint-limit violation at any physics step (rad).
    pub max_limit_violation_rad: f64,
    /// Largest distance a hard joint stop put a joint back at any physics step (rad; 0
    /// with [`SimConfig::hard_joint_stops`](crate::sim::SimConfig::hard_joint_stops) off):
    /// how far past its stop the solver's step alone would have left it.
    pub max_stop_correction_rad: f64,
    /// Times a joint came within 1 mrad of a limit (each logged on `/log`).
    pub limit_hits: usize,
    /// RMS over joints and steps of achieved − commanded joint velocity (rad/s).
    pub rms_velocity_error: f64,
    /// Fraction of control ticks whose command a controller scaled to fit the limits.
    pub saturated_fraction: f64,
    /// Largest commanded acceleration of any joint, |q̇ᶜₖ − q̇ᶜₖ₋₁| / Δt over control
    /// ticks k (rad/s² or m/s²), the command before the first tick being 0 (the robot
    /// starts at rest).
    pub peak_command_acceleration: f64,
    /// [`peak_command_acceleration`](Self::peak_command_acceleration) as a fraction of
    /// the joint's own acceleration limit (the robot profile's), the worst joint's: at
    /// most 1 with [`SimConfig::acceleration_limits`](crate::sim::SimConfig::acceleration_limits).
    pub peak_command_acceleration_ratio: f64,
    /// Chatter of the worst joint: the most reversals of its command within any one
    /// second of simulated time (over the whole episode when it is shorter), a
    /// reversal being a change larger than [`CHATTER_STEP`] against the direction of
    /// the joint's previous such change (a command that swings back and forth). A
    /// window, not the episode's average: a burst of chatter counts however long the
    /// episode, and one swerve in an episode of 0.2 s is one reversal, not five a second.
    pub chatter_per_s: f64,
    /// Fraction of control ticks whose command the acceleration limits changed
    /// ([`SimConfig::acceleration_limits`](crate::sim::SimConfig::acceleration_limits)).
    pub acceleration_limited_fraction: f64,
    /// When the episode ended in a chatter stop, the simulated time of the command it
    /// refused (s; [`SimConfig::chatter_stop`](crate::sim::SimConfig::chatter_stop)):
    /// executing it would have reversed a joint's command more than
    /// [`MAX_CHATTER_PER_S`] times within one second. `None` otherwise.
    #[serde(default)]
    pub chatter_stop_s: Option<f64>,
    /// With a chatter stop, the name of the joint (as the model names it) whose command
    /// would have reversed too often; `None` when the episode did not stop.
    #[serde(default)]
    pub chatter_stop_joint: Option<String>,
    /// Sum of all reward terms over the episode.
    pub total_reward: f64,
    /// Wall-clock time of the episode (s).
    pub wall_time_s: f64,
    /// The recording, if one was written.
    pub file: Option<PathBuf>,
}

impl EpisodeMetrics {
    /// Why the episode ended in a chatter stop, in one line (`None` when it did not).
    pub fn chatter_stop_reason(&self) -> Option<String> {
        let (t, joint) = (self.chatter_stop_s?, self.chatter_stop_joint.as_deref()?);
        Some(format!(
            "protective stop at {t:.2} s: {joint}'s command would have reversed more than {MAX_CHATTER_PER_S} times within 1 s"
        ))
    }

    /// The metrics as strings, for the `episode_summary` metadata record.
    pub fn to_map(&self) -> BTreeMap<String, String> {
        let mut map = BTreeMap::new();
        if let Ok(serde_json::Value::Object(o)) = serde_json::to_value(self) {
            for (k, v) in o {
                let text = match v {
                    serde_json::Value::String(s) => s,
                    other => other.to_string(),
                };
                map.insert(k, text);
            }
        }
        map
    }
}

/// A unit's name (written as a path so that serde reads it through [`error_unit`]
/// instead of borrowing it from the input).
type Unit = &'static str;

/// An error unit read back as the one it names.
fn error_unit<'de, D: Deserializer<'de>>(d: D) -> std::result::Result<&'static str, D::Error> {
    let unit = String::deserialize(d)?;
    ERROR_UNITS.into_iter().find(|u| *u == unit).ok_or_else(|| {
        serde::de::Error::custom(format!("unknown error unit '{unit}'; valid: {}", ERROR_UNITS.join(", ")))
    })
}

/// Whether a command change `change` of a joint whose last change larger than
/// [`CHATTER_STEP`] had direction `last` (−1, 0 or 1) reverses it, and the direction of
/// its last such change after this one.
fn reversal(change: f64, last: i8) -> (bool, i8) {
    if change.abs() > CHATTER_STEP {
        let direction = if change > 0.0 { 1 } else { -1 };
        (last == -direction, direction)
    } else {
        (false, last)
    }
}

/// The running sums of an episode (reset to zero at each start).
#[derive(Debug, Clone, Copy, Default)]
struct Sums {
    steps: usize,
    contact_steps: usize,
    self_contact_steps: usize,
    max_penetration: f64,
    min_error: f64,
    path_length: f64,
    velocity_err2: f64,
    saturated: usize,
    limit_hits: usize,
    total_reward: f64,
    peak_acceleration: f64,
    peak_acceleration_ratio: f64,
    /// The most reversals of one joint within any window so far.
    worst_reversals: usize,
}

/// What the engine tallies behind [`EpisodeMetrics`] (allocation-free per step).
pub(super) struct Tally {
    hand: LinkId,
    sums: Sums,
    hand_before: Vector3<f64>,
    /// Whether each joint is at a limit (a hit counts again only once it has left).
    at_limit: Vec<bool>,
    /// The limit hits of the last step.
    new_hits: Vec<LimitHit>,
    /// Per joint: the command of the last tick, the direction of its last change larger
    /// than [`CHATTER_STEP`] (−1, 0 or 1), and its reversals within the last window.
    command_before: Vec<f64>,
    last_change: Vec<i8>,
    reversals: Vec<usize>,
    /// Ticks in one second (the chatter window), and for joint j and tick k whether it
    /// reversed, at `reversed[j * window + k % window]`.
    window: usize,
    reversed: Vec<bool>,
    /// The chatter stop, if the episode ended in one: time (s) and joint.
    stop: Option<(f64, usize)>,
    started: Instant,
}

impl Tally {
    /// A tally for `model` stepped every `dt` seconds.
    pub(super) fn new(model: &RobotModel, dt: f64) -> Self {
        let window = (1.0 / dt).round().max(1.0) as usize;
        Self {
            hand: model.roles().hand,
            sums: Sums::default(),
            hand_before: Vector3::zeros(),
            at_limit: vec![false; model.dof()],
            new_hits: Vec::with_capacity(model.dof()),
            command_before: vec![0.0; model.dof()],
            last_change: vec![0; model.dof()],
            reversals: vec![0; model.dof()],
            window,
            reversed: vec![false; model.dof() * window],
            stop: None,
            started: Instant::now(),
        }
    }

    /// Back to zero at the start of an episode whose link poses are `poses` and whose
    /// task error is `error`.
    pub(super) fn reset(&mut self, poses: &LinkPoses, error: f64) {
        self.sums = Sums { min_error: error, ..Sums::default() };
        self.hand_before = poses.get(self.hand).translation.vector;
        self.at_limit.fill(false);
        self.new_hits.clear();
        self.command_before.fill(0.0);
        self.last_change.fill(0);
        self.reversals.fill(0);
        self.reversed.fill(false);
        self.stop = None;
        self.started = Instant::now();
    }

    /// Control steps since the reset.
    pub(super) fn steps(&self) -> usize {
        self.sums.steps
    }

    /// Adds one control step: the view after it, the controller's report (if a
    /// controller ran), the step's reward and the task's error after it.
    pub(super) fn step(&mut self, view: &TaskView, report: Option<&ControlReport>, reward: f64, error: f64) {
        let s = &mut self.sums;
        s.steps += 1;
        s.contact_steps += usize::from(view.contacts.robot_scene_pairs > 0);
        s.self_contact_steps += usize::from(view.contacts.self_pairs > 0);
        s.max_penetration = s.max_penetration.max(view.contacts.max_penetration);
        s.saturated += usize::from(report.is_some_and(|r| r.status == ControlStatus::Saturated));
        s.total_reward += reward;
        s.min_error = s.min_error.min(error);
        let hand = view.poses.get(self.hand).translation.vector;
        s.path_length += (hand - self.hand_before).norm();
        self.hand_before = hand;
        s.velocity_err2 += view.qd.iter().zip(view.command).map(|(v, c)| (v - c).powi(2)).sum::<f64>();
        self.new_hits.clear();
        for (joint, ((&q, lim), at)) in view.q.iter().zip(view.model.limits()).zip(self.at_limit.iter_mut()).enumerate()
        {
            let (below, above) = (q - lim.lower, lim.upper - q);
            if !*at && below.min(above) <= LIMIT_HIT_MARGIN {
                s.limit_hits += 1;
                self.new_hits.push(LimitHit { joint, upper: above < below, q });
            }
            *at = below.min(above) <= 2.0 * LIMIT_HIT_MARGIN;
        }
        let tick = self.sums.steps % self.window;
        let limits = &view.model.roles().acceleration;
        for (j, &c) in view.command.iter().enumerate() {
            let change = c - self.command_before[j];
            let acceleration = change.abs() / view.dt;
            let (reversed, direction, reversals) = self.windowed_reversal(j, tick, change);
            self.last_change[j] = direction;
            self.reversed[j * self.window + tick] = reversed;
            self.reversals[j] = reversals;
            self.command_before[j] = c;
            let s = &mut self.sums;
            s.peak_acceleration = s.peak_acceleration.max(acceleration);
            s.peak_acceleration_ratio = s.peak_acceleration_ratio.max(acceleration / limits[j]);
            s.worst_reversals = s.worst_reversals.max(reversals);
        }
    }

    /// The first joint that `command`, executed at the next step, would make reverse
    /// more than [`MAX_CHATTER_PER_S`] times within the window ending there, as
    /// [`Tally::step`] would count it; `None` when none would.
    pub(super) fn chatter_beyond_bound(&self, command: &[f64]) -> Option<usize> {
        let tick = (self.sums.steps + 1) % self.window;
        command.iter().enumerate().find_map(|(j, &c)| {
            let (reversed, _, reversals) = self.windowed_reversal(j, tick, c - self.command_before[j]);
            (reversed && reversals > MAX_CHATTER_PER_S).then_some(j)
        })
    }

    /// Joint `j`'s command change `change` (rad/s) entered at window slot `tick`: whether
    /// it reverses the joint's last change, the direction of the last change after it,
    /// and the joint's reversals within the window ending there (the slot's old entry
    /// leaves it as this one comes in).
    fn windowed_reversal(&self, j: usize, tick: usize, change: f64) -> (bool, i8, usize) {
        let (reversed, direction) = reversal(change, self.last_change[j]);
        let leaving = usize::from(self.reversed[j * self.window + tick]);
        (reversed, direction, self.reversals[j] - leaving + usize::from(reversed))
    }

    /// Notes that the episode ended in a chatter stop at `time_s` (s) on `joint`.
    pub(super) fn chatter_stop(&mut self, time_s: f64, joint: usize) {
        self.stop = Some((time_s, joint));
    }

    /// The joints that hit a limit at the last step.
    pub(super) fn new_hits(&self) -> &[LimitHit] {
        &self.new_hits
    }

    /// The metrics so far, with the task's and the simulator's share.
    pub(super) fn metrics(&self, seed: u64, outcome: Outcome, task: &dyn Task, sim: &Sim) -> EpisodeMetrics {
        let s = &self.sums;
        let n = self.at_limit.len().max(1);
        EpisodeMetrics {
            seed,
            success: task.success() && self.stop.is_none(),
            outcome,
            steps: s.steps,
            sim_time_s: sim.time(),
            final_error: task.error(),
            min_error: s.min_error,
            error_unit: task.error_unit(),
            // Tracking tasks decide success at the time limit: no time to success there.
            time_to_success_s: (outcome == Outcome::Terminated { success: true }).then(|| sim.time()),
            path_length_m: s.path_length,
            contact_steps: s.contact_steps,
            self_contact_steps: s.self_contact_steps,
            max_penetration_m: s.max_penetration,
            max_limit_violation_rad: sim.max_limit_violation(),
            max_stop_correction_rad: sim.max_stop_correction(),
            limit_hits: s.limit_hits,
            rms_velocity_error: (s.velocity_err2 / (s.steps.max(1) * n) as f64).sqrt(),
            saturated_fraction: s.saturated as f64 / s.steps.max(1) as f64,
            peak_command_acceleration: s.peak_acceleration,
            peak_command_acceleration_ratio: s.peak_acceleration_ratio,
            chatter_per_s: s.worst_reversals as f64,
            acceleration_limited_fraction: sim.acceleration_limited_ticks() as f64 / s.steps.max(1) as f64,
            chatter_stop_s: self.stop.map(|(t, _)| t),
            chatter_stop_joint: self.stop.and_then(|(_, j)| sim.model().joint_names().nth(j)).map(String::from),
            total_reward: s.total_reward,
            wall_time_s: self.started.elapsed().as_secs_f64(),
            file: None,
        }
    }
}
