//! Contact with the table: `press` (push down on a point with a target normal force and
//! hold it) and `slide` (keep pressing while moving along a line on the table).

use super::common::{self, Start, TABLE_TOP, TARGET_RGBA, marker, non_negative, positive, range};
use super::{Outcome, Task, TaskRng, TaskView, Workspace};
use crate::error::Result;
use crate::model::{LinkId, RobotModel};
use crate::scene::Goal;
use crate::sim::Sim;
use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

/// Time constant of the low-pass filter on the measured contact force (s).
pub const FORCE_FILTER_S: f64 = 0.1;

/// How close to the standoff point the hand must come before it descends (m, scaled
/// with the robot's workspace).
pub const STANDOFF_ARRIVAL: f64 = 0.005;

/// Filtered force above which the hand counts as touching during a slide (N).
pub const MIN_CONTACT_FORCE: f64 = 1.0;

/// Which contact task.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Contact {
    /// Press a point and hold the force.
    Press,
    /// Press while moving along a line.
    Slide,
}

/// Settings of the contact tasks.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PressConfig {
    /// Registry name of the preset (not read back from a recording: the preset gives it).
    #[serde(skip_deserializing)]
    pub name: &'static str,
    /// Press or slide.
    pub kind: Contact,
    /// Target normal force, [min, max] (N). Default [5, 15] for press, [4, 8] for slide.
    pub force: [f64; 2],
    /// Press: allowed force error (N). Default 3.
    pub force_tolerance: f64,
    /// Allowed horizontal distance of the hand from the point or line (m). Default 0.02.
    pub tolerance: f64,
    /// Press: how long the force must stay within tolerance (s). Default 0.5.
    pub hold_time: f64,
    /// Slide: length of the line (m). Default 0.2.
    pub slide_length: f64,
    /// Slide: speed of the reference along the line (m/s). Default 0.1.
    pub slide_speed: f64,
    /// Slide: fraction of the sliding steps that must be in contact (filtered force ≥ 1 N)
    /// within twice `tolerance` of the moving reference. Default 0.9.
    pub contact_fraction: f64,
    /// Admittance gain k_f of the force reference (m/(s·N)): the task asks for a normal
    /// hand velocity −k_f (F* − F). Default 0.0001 for press, 0.00005 for slide. The
    /// arm's stiff joint servos and Rapier's contact make the force rise by about
    /// 10⁵ N per metre the hand is driven into the table, so k_f × 10⁵ N/m × Δt must
    /// stay well below 1 for the loop to settle; at 0.0005 a press on the UR10 or the
    /// Panda rang between lift-off and spikes of 100 N, and a slide bounced off the
    /// table.
    pub force_gain: f64,
    /// Height above the point (m, scaled with the workspace) that the hand first moves
    /// to, from where it descends at `approach_speed` until it touches (a guarded
    /// move). Default 0.03. 0 targets the point itself, so the hand lands at whatever
    /// speed the controller brings it (10 cm/s and 300–2700 N on the Panda).
    pub standoff: f64,
    /// Speed of the guarded descent from the standoff, and of the return when contact
    /// is lost (m/s). Default 0.02.
    pub approach_speed: f64,
    /// Time constant of the low-pass filter on the force the admittance law reads (s);
    /// 0 reads each step's force as measured. Default 0: a filter in the loop lags, and
    /// the law went on backing off from a force already gone (0.1 s pressed on 45 % of
    /// the UR10's seeds, against 100 % unfiltered). The success test always reads the
    /// force filtered at 0.1 s.
    pub control_filter: f64,
    /// Whether the goal holds the tool orientation: the hand's approach axis (the way its
    /// wrist points) straight down into the table, turned from the start orientation by
    /// the least rotation. Controllers with a pose task (`dls_pose`) hold it; the others
    /// control the position only. Default true.
    pub hold_orientation: bool,
    /// Episode time limit (s). Default 6 (press), 7 (slide).
    pub time_limit: f64,
    /// Whether `time_limit` is in the humanoid's seconds, stretched on a slower robot by
    /// its pace ([`Workspace::pace`](crate::model::Workspace::pace)). Default true.
    pub paced: bool,
}

impl PressConfig {
    /// `press`.
    pub fn press() -> Self {
        Self {
            name: "press",
            kind: Contact::Press,
            force: [5.0, 15.0],
            force_tolerance: 3.0,
            tolerance: 0.02,
            hold_time: 0.5,
            slide_length: 0.2,
            slide_speed: 0.1,
            contact_fraction: 0.9,
            force_gain: 0.0001,
            standoff: 0.03,
            approach_speed: 0.02,
            control_filter: 0.0,
            hold_orientation: true,
            time_limit: 6.0,
            paced: true,
        }
    }

    /// `slide`.
    pub fn slide() -> Self {
        Self {
            name: "slide",
            kind: Contact::Slide,
            force: [4.0, 8.0],
            time_limit: 7.0,
            paced: true,
            force_gain: 0.00005,
            ..Self::press()
        }
    }
}

/// Press and slide: the hand must push on the table top (0.75 m) with a seeded target
/// normal force F*, measured from Rapier's contact impulses on the robot (magnitude of
/// the total contact force from the scene, N), low-pass filtered with a 0.1 s time
/// constant.
///
/// The task exposes a hybrid position/force reference (Raibert & Craig 1981, at the
/// velocity level) so that any controller can follow it. The hand first moves to the
/// point raised by `standoff`, then descends at `approach_speed` (a guarded move) until
/// it touches. From then on the target is the hand's own height over the point (or the
/// moving slide reference): position control along the table, and along its normal the
/// hand velocity feed-forward −k_f (F* − F), an admittance law on the measured force
/// (press harder while the force is short, back off when it is over); while that force
/// is below 1 N (contact lost) it asks for `approach_speed` down instead. With
/// `hold_orientation` the goal also holds the tool pointing into the table. Controllers
/// that use the feed-forward (pinv, dls, dls_pose, qp, …) regulate the force; those that
/// ignore it do not.
///
/// `press` success: |F − F*| ≤ `force_tolerance` and the hand within `tolerance` of the
/// point horizontally, held for `hold_time`. `slide` success: after first contact the
/// reference moves along a 0.2 m line at 0.1 m/s; once it has arrived, the hand comes
/// within `tolerance` of the line's end before the time limit, and during the slide the hand touched the table (filtered
/// force ≥ 1 N) within 2 × `tolerance` of the moving reference on at least
/// `contact_fraction` of the steps. Rewards: `force` = −|F − F*|/F*, `position` =
/// −horizontal distance (m), `success`. Error: |F − F*| (N) for `press`, the horizontal
/// distance to the reference (m) for `slide`. Goal: as above, gaze point = the point.
/// Observation: measured force (N), target force (N), hand − reference (m).
#[derive(Debug, Clone)]
pub struct Press {
    config: PressConfig,
    hand: LinkId,
    start: Start,
    point: Vector3<f64>,
    direction: Vector3<f64>,
    target_force: f64,
    force: f64,
    /// The force the admittance law reads (N; filtered at `control_filter`).
    control_force: f64,
    /// Whether the guarded descent from the standoff has begun.
    descending: bool,
    /// The hand's approach axis in its own frame, if it has one.
    tool_axis: Option<Vector3<f64>>,
    touched_at: Option<f64>,
    hold: common::Hold,
    good_steps: usize,
    slide_steps: usize,
    goal: Goal,
    offset: Vector3<f64>,
    done: bool,
    /// The humanoid's scene on this robot.
    workspace: Workspace,
}

impl Press {
    /// A press or slide task for a model with a `hand` frame.
    pub fn new(model: &RobotModel, config: PressConfig) -> Result<Self> {
        common::validate(
            config.name,
            &[
                ("force", range(config.force) && config.force[0] > 0.0, "an ordered range of forces > 0 N"),
                ("force_tolerance", positive(config.force_tolerance), "a force > 0 N"),
                ("tolerance", positive(config.tolerance), "a distance > 0 m"),
                ("hold_time", non_negative(config.hold_time), "a time ≥ 0 s"),
                ("slide_length", positive(config.slide_length), "a length > 0 m"),
                ("slide_speed", positive(config.slide_speed), "a speed > 0 m/s"),
                ("contact_fraction", (0.0..=1.0).contains(&config.contact_fraction), "a fraction in [0, 1]"),
                ("force_gain", positive(config.force_gain), "a gain > 0 m/(s·N)"),
                ("standoff", non_negative(config.standoff), "a height ≥ 0 m"),
                ("approach_speed", positive(config.approach_speed), "a speed > 0 m/s"),
                ("control_filter", non_negative(config.control_filter), "a time ≥ 0 s"),
                ("time_limit", positive(config.time_limit), "a time > 0 s"),
            ],
            &config,
        )?;
        let hand = model.roles().hand;
        Ok(Self {
            hand,
            tool_axis: model.approach_axis(hand)?,
            start: Start::home(model),
            config,
            point: Vector3::zeros(),
            direction: Vector3::x(),
            target_force: 0.0,
            force: 0.0,
            control_force: 0.0,
            descending: false,
            touched_at: None,
            hold: common::Hold::default(),
            good_steps: 0,
            slide_steps: 0,
            goal: Goal::default(),
            offset: Vector3::zeros(),
            done: false,
            workspace: Workspace::of(model)?,
        })
    }

    /// Where the hand should be over the table now (m): the point, or for a slide the
    /// point moved along the line since first contact.
    fn reference(&self, time: f64) -> Vector3<f64> {
        match (self.config.kind, self.touched_at) {
            (Contact::Slide, Some(t0)) => {
                let ws = &self.workspace;
                let s = (ws.length(self.config.slide_speed) * (time - t0)).min(ws.length(self.config.slide_length));
                self.point + self.direction * s
            }
            _ => self.point,
        }
    }

    fn slide_time(&self) -> f64 {
        self.config.slide_length / self.config.slide_speed
    }
}

impl Task for Press {
    fn name(&self) -> &'static str {
        self.config.name
    }

    fn description(&self) -> &'static str {
        match self.config.kind {
            Contact::Press => "press the table at a point with 5–15 N (±3 N) for 0.5 s",
            Contact::Slide => "slide 0.2 m along a line on the table, touching it on 90 % of the way",
        }
    }

    fn params(&self) -> Vec<(String, String)> {
        common::params_of(&self.config)
    }

    fn time_limit(&self) -> f64 {
        common::deadline(&self.workspace, self.config.paced, self.config.time_limit)
    }

    fn reward_terms(&self) -> &'static [&'static str] {
        &["force", "position", "success"]
    }

    fn observation_names(&self) -> &'static [&'static str] {
        &[
            "force_n",
            "target_force_n",
            "hand_minus_reference_x_m",
            "hand_minus_reference_y_m",
            "hand_minus_reference_z_m",
        ]
    }

    fn reset(&mut self, rng: &mut TaskRng, sim: &mut Sim, q0: &mut [f64]) -> Result<()> {
        let model = sim.model().clone();
        self.start.draw(rng, &model, 0.1, q0)?;
        let ws = &self.workspace;
        self.point =
            ws.point(Vector3::new(common::uniform(rng, [0.42, 0.52]), common::uniform(rng, [-0.35, -0.2]), TABLE_TOP));
        let heading = common::uniform(rng, [1.2, 1.9]); // roughly leftward
        self.direction = Vector3::new(heading.cos(), heading.sin(), 0.0);
        self.target_force = common::uniform(rng, self.config.force);
        self.force = 0.0;
        self.control_force = 0.0;
        self.descending = false;
        self.touched_at = None;
        self.hold = common::Hold::default();
        self.good_steps = 0;
        self.slide_steps = 0;
        self.done = false;
        let start = model.frame_pose(q0, self.hand)?;
        self.offset = start.translation.vector - self.point;
        let hand_orientation = match self.tool_axis {
            Some(axis) if self.config.hold_orientation => Some(pointing_down(start.rotation, axis)),
            _ => None,
        };
        self.goal =
            Goal { hand_position: Some(self.point), gaze_point: Some(self.point), hand_orientation, ..Goal::default() };
        common::standard_scene(sim, ws)?;
        sim.add_object(marker("target", self.point, ws.length(0.015), TARGET_RGBA))?;
        if self.config.kind == Contact::Slide {
            sim.add_object(marker(
                "slide_end",
                self.point + self.direction * ws.length(self.config.slide_length),
                ws.length(0.015),
                TARGET_RGBA,
            ))?;
        }
        Ok(())
    }

    fn update(&mut self, time: f64, sim: &mut Sim) -> Result<()> {
        let reference = self.reference(time);
        self.goal.gaze_point = Some(reference);
        let standoff = Vector3::new(0.0, 0.0, self.workspace.length(self.config.standoff));
        if self.touched_at.is_none() && !self.descending {
            // Approach: to the standoff point, then the guarded descent from it.
            let arrived = (self.offset - standoff).norm() <= self.workspace.length(STANDOFF_ARRIVAL);
            self.descending = self.config.standoff > 0.0 && arrived;
            self.goal.hand_position = Some(reference + standoff);
            self.goal.hand_velocity = None;
        }
        if self.touched_at.is_some() || self.descending {
            // Hold the hand's height, move over the reference, and ask for the
            // admittance velocity along the normal (or the descent until contact).
            let z = reference.z + self.offset.z; // the hand's height at the last step
            self.goal.hand_position = Some(Vector3::new(reference.x, reference.y, z));
            let normal_speed = if self.touched_at.is_some() && self.control_force >= MIN_CONTACT_FORCE {
                -self.config.force_gain * (self.target_force - self.control_force)
            } else {
                -self.config.approach_speed
            };
            let along = if self.config.kind == Contact::Slide
                && self.touched_at.is_some_and(|t0| time < t0 + self.slide_time())
            {
                self.direction * self.workspace.length(self.config.slide_speed)
            } else {
                Vector3::zeros()
            };
            self.goal.hand_velocity = Some(along + Vector3::new(0.0, 0.0, normal_speed));
        }
        if self.config.kind == Contact::Slide {
            sim.set_object_pose("target", Isometry3::translation(reference.x, reference.y, reference.z))?;
        }
        Ok(())
    }

    fn goal(&self) -> &Goal {
        &self.goal
    }

    fn evaluate(&mut self, view: &TaskView, rewards: &mut [f64]) -> Outcome {
        let c = &self.config;
        let raw = if view.contacts.robot_scene_pairs > 0 { view.contacts.robot_scene_force } else { 0.0 };
        // First-order low-pass (time constant FORCE_FILTER_S): the solver's per-step
        // contact impulse jitters between steps even under a steady push.
        self.force += (raw - self.force) * (view.dt / FORCE_FILTER_S).min(1.0);
        self.control_force += (raw - self.control_force) * (view.dt / self.config.control_filter).min(1.0);
        if self.touched_at.is_none() && raw > 0.0 {
            self.touched_at = Some(view.time);
        }
        let hand = common::position(view.poses, self.hand);
        let reference = self.reference(view.time);
        self.offset = hand - reference;
        let horizontal = self.offset.xy().norm();
        let force_ok = (self.force - self.target_force).abs() <= c.force_tolerance;
        let success = match (c.kind, self.touched_at) {
            (Contact::Press, _) => self.hold.update(view.time, force_ok && horizontal <= c.tolerance, c.hold_time),
            (Contact::Slide, Some(t0)) => {
                if view.time <= t0 + self.slide_time() {
                    self.slide_steps += 1;
                    let touching = self.force >= MIN_CONTACT_FORCE;
                    self.good_steps += usize::from(touching && horizontal <= 2.0 * c.tolerance);
                } else {
                    let fraction = self.good_steps as f64 / self.slide_steps.max(1) as f64;
                    self.done = self.done || (horizontal <= c.tolerance && fraction >= c.contact_fraction);
                }
                self.done
            }
            (Contact::Slide, None) => false,
        };
        self.done |= success;
        common::write(
            rewards,
            &[-(self.force - self.target_force).abs() / self.target_force, -horizontal, f64::from(u8::from(success))],
        );
        common::reach_outcome(success, view.time, self.time_limit())
    }

    fn error(&self) -> f64 {
        match self.config.kind {
            Contact::Press => (self.force - self.target_force).abs(),
            Contact::Slide => self.offset.xy().norm(),
        }
    }

    fn error_unit(&self) -> &'static str {
        match self.config.kind {
            Contact::Press => "N",
            Contact::Slide => "m",
        }
    }

    fn success(&self) -> bool {
        self.done
    }

    fn observe(&self, out: &mut [f64]) {
        let o = self.offset;
        common::write(out, &[self.force, self.target_force, o.x, o.y, o.z]);
    }
}

/// The orientation `start` turned by the least rotation that points the hand's `axis`
/// (in the hand frame) straight down, −z (half a turn about x when it points straight up).
fn pointing_down(start: UnitQuaternion<f64>, axis: Vector3<f64>) -> UnitQuaternion<f64> {
    let turn = UnitQuaternion::rotation_between(&(start * axis), &-Vector3::z())
        .unwrap_or_else(|| UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI));
    turn * start
}
