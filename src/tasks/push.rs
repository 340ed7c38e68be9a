//! `push`: push a free cube across the table into a goal region. The cube is not
//! actuated: the hand moves it only through contact (under-actuated).

use super::common::{self, Hold, Start, TABLE_TOP, TARGET_RGBA, marker, non_negative, positive};
use super::{Outcome, Task, TaskRng, TaskView, Workspace};
use crate::error::Result;
use crate::model::{Geometry, LinkId, RobotModel};
use crate::scene::Goal;
use crate::scene::{Body, SceneObject, SmoothPoint};
use crate::sim::Sim;
use nalgebra::{Isometry3, Vector3};
use serde::{Deserialize, Serialize};

/// Settings of the push task.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PushConfig {
    /// Half edge of the cube (m). Default 0.03.
    pub half_size: f64,
    /// Mass of the cube (kg). Default 0.2.
    pub mass: f64,
    /// Distance from the cube's start to the goal centre, [min, max] (m). Default [0.1, 0.15].
    pub distance: [f64; 2],
    /// Goal radius: the cube's centre must come within it horizontally (m). Default 0.03.
    pub tolerance: f64,
    /// How long the cube must stay inside (s). Default 0.25.
    pub hold_time: f64,
    /// Episode time limit (s). Default 8.
    pub time_limit: f64,
    /// Whether `time_limit` is in the humanoid's seconds, stretched on a slower robot by
    /// its pace ([`Workspace::pace`](crate::model::Workspace::pace)). Default true.
    pub paced: bool,
    /// ω (1/s): the hand reference follows the point its phase aims at as a critically
    /// damped second-order system, r̈ = ω²(p − r) − 2ω ṙ, so a phase change or a re-aim
    /// at the moving cube is a smooth move, not a step that every law turns into a jump
    /// of its command. Default 8 (95 % of a step in 0.6 s); 0 = the reference jumps to
    /// the point.
    pub aim_frequency: f64,
    /// How far above the table the hand's lowest point stays while it pushes (m), the
    /// hand and fingers as posed at the start ([`RobotModel::hand_depth`]): the hand
    /// frame pushes at 4.5 cm above the table, or higher by what this needs. Default
    /// 0.01; `None` = always at 4.5 cm, whatever hangs below the hand frame.
    pub hand_clearance: Option<f64>,
}

impl Default for PushConfig {
    fn default() -> Self {
        Self {
            half_size: 0.03,
            mass: 0.2,
            distance: [0.1, 0.15],
            tolerance: 0.03,
            hold_time: 0.25,
            time_limit: 8.0,
            paced: true,
            aim_frequency: 8.0,
            hand_clearance: Some(0.01),
        }
    }
}

/// How far behind the cube's face the hand lines up before pushing (m).
const STANDOFF: f64 = 0.07;
/// How far ahead of its contact point the pushing reference leads (m).
const LEAD: f64 = 0.04;
/// Lateral misalignment of the hand from the push line that restarts the approach (m).
const REALIGN: f64 = 0.025;
/// Height of the hand frame above the table top while pushing (m), at least.
const PUSH_HEIGHT: f64 = 0.045;
/// Height of the approach above the pushing height (m).
const CLEARANCE: f64 = 0.1;

/// Where the pushing reference is in its cycle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Phase {
    /// Above the line-up point behind the cube.
    Above,
    /// Down at the line-up point.
    LineUp,
    /// Pushing through the cube toward the goal.
    Push,
}

/// Push: a cube (default 6 cm, 0.2 kg, Rapier dynamic body with friction 0.5) starts on
/// the table in front of the hand; a goal region 0.1–0.15 m away is drawn in a random
/// horizontal direction away from the body. Success: the cube's centre within
/// `tolerance` of the goal centre horizontally for `hold_time`.
///
/// The task exposes a pushing reference that any hand controller can follow (as a
/// pick-and-place task would expose a grasp pose): with u the horizontal unit vector from
/// the cube to the goal, the hand goes above the line-up point c − u (h + 7 cm), down to
/// it, then pushes with the target c − u h + 4 cm u, re-aimed at every tick from the
/// cube's current position; if the cube slides off the push line by more than 2.5 cm the
/// hand lifts and lines up again. All of it at the pushing height: the hand frame 4.5 cm
/// above the table, or higher by what [`PushConfig::hand_clearance`] needs. The reference moves to each of these points smoothly
/// (critically damped at `aim_frequency` ω = 8 /s), not in steps. Rewards:
/// `cube_to_goal` = −horizontal distance (m), `hand_to_cube` = −distance (m), `success`.
/// Goal: hand position = the reference, gaze point = the cube. Observation: cube position
/// (m), goal − cube (m), hand − cube (m).
#[derive(Debug, Clone)]
pub struct Push {
    config: PushConfig,
    hand: LinkId,
    start: Start,
    goal_centre: Vector3<f64>,
    cube: Vector3<f64>,
    hand_at: Vector3<f64>,
    cube_index: usize,
    /// The hand frame's height while pushing (m, world z).
    push_height: f64,
    phase: Phase,
    hold: Hold,
    goal: Goal,
    /// The smoothed hand reference ([`PushConfig::aim_frequency`]).
    aim: SmoothPoint,
    /// The humanoid's scene on this robot.
    workspace: Workspace,
}

impl Push {
    /// A push task for a model with a `hand` frame.
    pub fn new(model: &RobotModel, config: PushConfig) -> Result<Self> {
        common::validate(
            "push",
            &[
                ("half_size", positive(config.half_size) && config.half_size <= 0.1, "a size in (0, 0.1] m"),
                ("mass", positive(config.mass), "a mass > 0 kg"),
                ("distance", common::range(config.distance) && config.distance[0] > 0.0, "an ordered range > 0 m"),
                ("tolerance", positive(config.tolerance), "a distance > 0 m"),
                ("hold_time", non_negative(config.hold_time), "a time ≥ 0 s"),
                ("time_limit", positive(config.time_limit), "a time > 0 s"),
                ("aim_frequency", non_negative(config.aim_frequency), "a frequency ≥ 0 1/s (0 = no smoothing)"),
                ("hand_clearance", config.hand_clearance.is_none_or(non_negative), "a height ≥ 0 m, or null"),
            ],
            &config,
        )?;
        Ok(Self {
            hand: model.roles().hand,
            start: Start::home(model),
            config,
            goal_centre: Vector3::zeros(),
            cube: Vector3::zeros(),
            hand_at: Vector3::zeros(),
            cube_index: 0,
            push_height: 0.0,
            phase: Phase::Above,
            hold: Hold::default(),
            goal: Goal::default(),
            aim: SmoothPoint::at_rest(Vector3::zeros()),
            workspace: Workspace::of(model)?,
        })
    }

    /// The horizontal unit vector from the cube to the goal.
    fn direction(&self) -> Vector3<f64> {
        let d = Vector3::new(self.goal_centre.x - self.cube.x, self.goal_centre.y - self.cube.y, 0.0);
        if d.norm() < 1e-9 { Vector3::x() } else { d.normalize() }
    }

    /// The pushing reference for the current phase, advancing the phase (m).
    fn reference(&mut self) -> Vector3<f64> {
        let u = self.direction();
        let ws = &self.workspace;
        let h = ws.length(self.config.half_size);
        let height = Vector3::new(0.0, 0.0, self.push_height);
        let flat = |p: Vector3<f64>| Vector3::new(p.x, p.y, 0.0);
        let line_up = flat(self.cube - u * (h + ws.length(STANDOFF))) + height;
        let above = line_up + Vector3::new(0.0, 0.0, ws.length(CLEARANCE));
        let offset = flat(self.hand_at - self.cube);
        let lateral = (offset - u * offset.dot(&u)).norm();
        let behind = -offset.dot(&u);
        let near = |p: &Vector3<f64>, r: f64| (self.hand_at - p).norm() < r;
        self.phase = match self.phase {
            Phase::Above if near(&above, ws.length(0.03)) => Phase::LineUp,
            Phase::LineUp if near(&line_up, ws.length(0.015)) => Phase::Push,
            Phase::Push if lateral > ws.length(REALIGN) || behind < 0.0 => Phase::Above,
            phase => phase,
        };
        match self.phase {
            Phase::Above => above,
            Phase::LineUp => line_up,
            Phase::Push => flat(self.cube - u * h + u * ws.length(LEAD)) + height,
        }
    }

    /// Horizontal distance from the cube's centre to the goal's (m).
    fn cube_error(&self) -> f64 {
        (self.goal_centre - self.cube).xy().norm()
    }
}

impl Task for Push {
    fn name(&self) -> &'static str {
        "push"
    }

    fn description(&self) -> &'static str {
        "push a free cube 0.1–0.15 m across the table into a 3 cm goal region"
    }

    fn params(&self) -> Vec<(String, String)> {
        common::params_of(&self.config)
    }

    fn time_limit(&self) -> f64 {
        common::deadline(&self.workspace, self.config.paced, self.config.time_limit)
    }

    fn reward_terms(&self) -> &'static [&'static str] {
        &["cube_to_goal", "hand_to_cube", "success"]
    }

    fn observation_names(&self) -> &'static [&'static str] {
        &[
            "cube_x_m",
            "cube_y_m",
            "cube_z_m",
            "goal_minus_cube_x_m",
            "goal_minus_cube_y_m",
            "hand_minus_cube_x_m",
            "hand_minus_cube_y_m",
            "hand_minus_cube_z_m",
        ]
    }

    fn reset(&mut self, rng: &mut TaskRng, sim: &mut Sim, q0: &mut [f64]) -> Result<()> {
        let model = sim.model().clone();
        self.start.draw(rng, &model, 0.05, q0)?;
        let ws = self.workspace;
        let h = self.config.half_size;
        self.cube = ws.point(Vector3::new(
            common::uniform(rng, [0.45, 0.52]),
            common::uniform(rng, [-0.3, -0.18]),
            TABLE_TOP + h,
        ));
        let h = ws.length(h);
        // Away from the body: forward, or forward and to either side.
        let heading = common::uniform(rng, [-0.8, 1.2]);
        let distance = ws.length(common::uniform(rng, self.config.distance));
        self.goal_centre = self.cube + distance * Vector3::new(heading.cos(), heading.sin(), 0.0);
        self.hand_at = model.frame_pose(q0, self.hand)?.translation.vector;
        self.push_height = ws.height(TABLE_TOP + PUSH_HEIGHT);
        if let (Some(clearance), Some(depth)) = (self.config.hand_clearance, model.hand_depth(q0)?) {
            self.push_height = self.push_height.max(ws.height(TABLE_TOP) + depth + ws.length(clearance));
        }
        self.phase = Phase::Above;
        self.hold = Hold::default();
        let reference = self.reference();
        self.aim = SmoothPoint::at_rest(reference);
        self.goal = Goal { hand_position: Some(reference), gaze_point: Some(self.cube), ..Goal::default() };
        common::standard_scene(sim, &ws)?;
        let mass = self.config.mass * ws.scale.powi(3); // the same density
        sim.add_object(SceneObject {
            id: "cube".into(),
            geometry: Geometry::Box { half_extents: Vector3::repeat(h) },
            pose: Isometry3::translation(self.cube.x, self.cube.y, self.cube.z),
            rgba: [0.2, 0.4, 0.9, 1.0],
            body: Body::Dynamic { mass },
        })?;
        self.cube_index = sim.object_index("cube")?;
        let g = self.goal_centre;
        let top = ws.height(TABLE_TOP) + 0.002;
        sim.add_object(marker("goal", Vector3::new(g.x, g.y, top), self.config.tolerance, TARGET_RGBA))
    }

    fn update(&mut self, _time: f64, sim: &mut Sim) -> Result<()> {
        let aim = self.reference();
        let reference = self.aim.follow(aim, self.config.aim_frequency, sim.config().control_dt());
        self.goal.hand_position = Some(reference);
        self.goal.gaze_point = Some(self.cube);
        Ok(())
    }

    fn goal(&self) -> &Goal {
        &self.goal
    }

    fn evaluate(&mut self, view: &TaskView, rewards: &mut [f64]) -> Outcome {
        if let Some(cube) = view.objects.get(self.cube_index) {
            self.cube = cube.pose.translation.vector;
        }
        self.hand_at = common::position(view.poses, self.hand);
        let error = self.cube_error();
        let success = self.hold.update(view.time, error <= self.config.tolerance, self.config.hold_time);
        common::write(rewards, &[-error, -(self.hand_at - self.cube).norm(), f64::from(u8::from(success))]);
        common::reach_outcome(success, view.time, self.time_limit())
    }

    fn error(&self) -> f64 {
        self.cube_error()
    }

    fn success(&self) -> bool {
        self.hold.done()
    }

    fn observe(&self, out: &mut [f64]) {
        let (c, g, h) = (self.cube, self.goal_centre - self.cube, self.hand_at - self.cube);
        common::write(out, &[c.x, c.y, c.z, g.x, g.y, h.x, h.y, h.z]);
    }
}
