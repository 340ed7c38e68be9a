//! `reach`: bring the hand to a seeded random point in front of the robot and hold it.

use super::TaskRng;
use super::{Outcome, Task, TaskView};
use crate::controllers::Goal;
use crate::env::{SceneObject, Sim};
use crate::error::{Error, Result};
use crate::model::{Geometry, LinkId, RobotModel};
use nalgebra::{Isometry3, Translation3, Vector3};
use rand::RngExt;

/// Settings of the reach task (all defaults in [`ReachConfig::default`]).
#[derive(Debug, Clone, PartialEq)]
pub struct ReachConfig {
    /// Success radius around the target (m). Default 0.02.
    pub tolerance: f64,
    /// How long the hand must stay inside the radius (s). Default 0.25.
    pub hold_time: f64,
    /// Episode time limit (s). Default 5.
    pub time_limit: f64,
    /// Target distance from the shoulder, [min, max] (m). Default [0.30, 0.58]
    /// (the arm reaches 0.65 m from shoulder to palm centre).
    pub radius: [f64; 2],
    /// Target azimuth about world z from straight ahead, [min, max] (rad; negative =
    /// to the robot's right, the arm's side). Default [−1.2, 0.35].
    pub azimuth: [f64; 2],
    /// Target elevation from the shoulder's horizontal plane, [min, max] (rad).
    /// Default [−0.7, 0.35].
    pub elevation: [f64; 2],
    /// Lowest target height (m): keeps targets above the table top (0.75 m). Default 0.85.
    pub min_height: f64,
    /// Targets closer than this to the starting hand position are redrawn (m). Default 0.15.
    pub min_travel: f64,
    /// Uniform noise added to the home posture of every arm and torso joint (rad). Default 0.1.
    pub start_noise: f64,
    /// Weight of the control-effort term −w Σ q̇ᵢ² (s²/rad²). Default 0.001.
    pub effort_weight: f64,
}

impl Default for ReachConfig {
    fn default() -> Self {
        Self {
            tolerance: 0.02,
            hold_time: 0.25,
            time_limit: 5.0,
            radius: [0.30, 0.58],
            azimuth: [-1.2, 0.35],
            elevation: [-0.7, 0.35],
            min_height: 0.85,
            min_travel: 0.15,
            start_noise: 0.1,
            effort_weight: 0.001,
        }
    }
}

/// Home posture of the humanoid, by joint name (rad): forearm forward at waist height,
/// head tilted down toward the table. Joints not named start at 0.
pub const HOME: &[(&str, f64)] =
    &[("torso_pitch", 0.1), ("r_shoulder_pitch", 0.2), ("r_shoulder_roll", 0.15), ("r_elbow", 1.3), ("neck_tilt", 0.5)];

/// The table in front of the robot: top at 0.75 m, front edge 0.35 m ahead.
pub fn table() -> SceneObject {
    SceneObject {
        id: "table".into(),
        geometry: Geometry::Box { half_extents: Vector3::new(0.30, 0.50, 0.375) },
        pose: Isometry3::translation(0.65, -0.10, 0.375),
        rgba: [0.55, 0.42, 0.30, 1.0],
        collides: true,
    }
}

/// The ground: a slab whose top is the plane z = 0.
pub fn ground() -> SceneObject {
    SceneObject {
        id: "ground".into(),
        geometry: Geometry::Box { half_extents: Vector3::new(2.0, 2.0, 0.01) },
        pose: Isometry3::translation(0.0, 0.0, -0.01),
        rgba: [0.8, 0.8, 0.8, 1.0],
        collides: true,
    }
}

/// Reach: the hand frame's origin must come within `tolerance` of a target drawn
/// uniformly in a spherical sector in front of the right shoulder (radius, azimuth,
/// elevation ranges; above `min_height`) and stay there for `hold_time`.
///
/// Rewards (after each physics step): `distance` = −‖p_hand − p*‖ (m), `control_effort`
/// = −w Σ q̇ᵢ² of the command, `success` = 1 on the step the hold completes.
/// Outcome: `Terminated { success: true }` when the hold completes, `Truncated` at the
/// time limit. Goal: hand position = target, gaze point = target.
#[derive(Debug, Clone)]
pub struct Reach {
    config: ReachConfig,
    hand: LinkId,
    shoulder: Vector3<f64>,
    home: Vec<f64>,
    /// Which joints get start noise (torso and right arm).
    noisy: Vec<bool>,
    goal: Goal,
    target: Vector3<f64>,
    /// Time the hand entered the success radius, if it is inside (s).
    inside_since: Option<f64>,
    error: f64,
}

impl Reach {
    /// A reach task for a model with a `hand` frame and a `r_upper_arm` link (the
    /// humanoid).
    pub fn new(model: &RobotModel, config: ReachConfig) -> Result<Self> {
        check(&config)?;
        let hand = model.link_id("hand")?;
        let shoulder_link = model.link_id("r_upper_arm")?;
        let mut home = vec![0.0; model.dof()];
        for &(name, value) in HOME {
            if let Ok(j) = model.joint_id(name) {
                home[j.0] = value;
            }
        }
        let shoulder = model.frame_pose(&home, shoulder_link)?.translation.vector;
        Ok(Self {
            config,
            hand,
            shoulder,
            home,
            noisy: model.joint_names().map(|n| n.starts_with("torso") || n.starts_with("r_")).collect(),
            goal: Goal::default(),
            target: Vector3::zeros(),
            inside_since: None,
            error: f64::INFINITY,
        })
    }

    /// The current target (m, world).
    pub fn target(&self) -> Vector3<f64> {
        self.target
    }

    /// Rejection-samples the target: uniform in radius, azimuth and elevation about the
    /// shoulder, kept if it is above `min_height` and `min_travel` from the start.
    fn draw_target(&self, rng: &mut TaskRng, start: &Vector3<f64>) -> Result<Vector3<f64>> {
        let c = &self.config;
        for _ in 0..MAX_DRAWS {
            let r = rng.random_range(c.radius[0]..=c.radius[1]);
            let az = rng.random_range(c.azimuth[0]..=c.azimuth[1]);
            let el = rng.random_range(c.elevation[0]..=c.elevation[1]);
            let p = self.shoulder + r * Vector3::new(el.cos() * az.cos(), el.cos() * az.sin(), el.sin());
            if p.z >= c.min_height && (p - start).norm() >= c.min_travel {
                return Ok(p);
            }
        }
        Err(Error::InvalidValue {
            what: "reach task config".into(),
            why: format!(
                "no target in {MAX_DRAWS} draws satisfied min_height = {} m and min_travel = {} m within radius {:?} m, azimuth {:?} rad, elevation {:?} rad",
                c.min_height, c.min_travel, c.radius, c.azimuth, c.elevation
            ),
        })
    }
}

/// Draws per target before the configuration is declared unsatisfiable.
const MAX_DRAWS: usize = 1000;

fn check(c: &ReachConfig) -> Result<()> {
    let finite = |x: f64| x.is_finite();
    let range = |r: [f64; 2]| finite(r[0]) && finite(r[1]) && r[0] <= r[1];
    let checks = [
        ("tolerance", finite(c.tolerance) && c.tolerance > 0.0, "a finite distance > 0 m"),
        ("hold_time", finite(c.hold_time) && c.hold_time >= 0.0, "a finite time ≥ 0 s"),
        ("time_limit", finite(c.time_limit) && c.time_limit > 0.0, "a finite time > 0 s"),
        ("radius", range(c.radius) && c.radius[0] > 0.0, "an ordered range [min, max] of distances > 0 m"),
        ("azimuth", range(c.azimuth), "an ordered range [min, max] of angles (rad)"),
        ("elevation", range(c.elevation), "an ordered range [min, max] of angles (rad)"),
        ("min_height", finite(c.min_height), "a finite height (m)"),
        ("min_travel", finite(c.min_travel) && c.min_travel >= 0.0, "a finite distance ≥ 0 m"),
        ("start_noise", finite(c.start_noise) && c.start_noise >= 0.0, "a finite angle ≥ 0 rad"),
        ("effort_weight", finite(c.effort_weight) && c.effort_weight >= 0.0, "a finite weight ≥ 0"),
    ];
    match checks.iter().find(|(_, ok, _)| !ok) {
        Some((name, _, valid)) => Err(Error::InvalidValue {
            what: format!("reach task config {name}"),
            why: format!("it must be {valid}; the config is {c:?}"),
        }),
        None => Ok(()),
    }
}

impl Task for Reach {
    fn name(&self) -> &'static str {
        "reach"
    }

    fn params(&self) -> Vec<(&'static str, String)> {
        let c = &self.config;
        vec![
            ("tolerance_m", c.tolerance.to_string()),
            ("hold_time_s", c.hold_time.to_string()),
            ("time_limit_s", c.time_limit.to_string()),
            ("radius_m", format!("{:?}", c.radius)),
            ("azimuth_rad", format!("{:?}", c.azimuth)),
            ("elevation_rad", format!("{:?}", c.elevation)),
            ("min_height_m", c.min_height.to_string()),
            ("min_travel_m", c.min_travel.to_string()),
            ("start_noise_rad", c.start_noise.to_string()),
            ("effort_weight", c.effort_weight.to_string()),
        ]
    }

    fn time_limit(&self) -> f64 {
        self.config.time_limit
    }

    fn reward_terms(&self) -> &'static [&'static str] {
        &["distance", "control_effort", "success"]
    }

    fn reset(&mut self, rng: &mut TaskRng, sim: &mut Sim, q0: &mut [f64]) -> Result<()> {
        let model = sim.model();
        model.check_joint_vector("initial configuration buffer", q0)?;
        let noise = self.config.start_noise;
        for (((q, lim), &home), &noisy) in q0.iter_mut().zip(model.limits()).zip(&self.home).zip(&self.noisy) {
            let jitter = if noisy { rng.random_range(-noise..=noise) } else { 0.0 };
            *q = lim.clamp_position(home + jitter);
        }
        let start = model.frame_pose(q0, self.hand)?.translation.vector;
        self.target = self.draw_target(rng, &start)?;
        self.goal = Goal { hand_position: Some(self.target), gaze_point: Some(self.target), ..Goal::default() };
        self.inside_since = None;
        self.error = (start - self.target).norm();
        sim.place(ground())?;
        sim.place(table())?;
        sim.place(SceneObject {
            id: "target".into(),
            geometry: Geometry::Sphere { radius: self.config.tolerance },
            pose: Isometry3::from_parts(Translation3::from(self.target), Default::default()),
            rgba: [0.1, 0.8, 0.2, 0.6],
            collides: false,
        })
    }

    fn goal(&self) -> &Goal {
        &self.goal
    }

    fn evaluate(&mut self, view: &TaskView, rewards: &mut [f64]) -> Outcome {
        let hand = view.poses.get(self.hand).translation.vector;
        self.error = (hand - self.target).norm();
        // The hold runs from the first sample inside the radius.
        self.inside_since =
            if self.error <= self.config.tolerance { self.inside_since.or(Some(view.time)) } else { None };
        let success = self.inside_since.is_some_and(|t| view.time - t >= self.config.hold_time - 1e-9);
        let effort: f64 = view.command.iter().map(|v| v * v).sum();
        let terms = [-self.error, -self.config.effort_weight * effort, if success { 1.0 } else { 0.0 }];
        for (r, t) in rewards.iter_mut().zip(terms) {
            *r = t;
        }
        if success {
            Outcome::Terminated { success: true }
        } else if view.time >= self.config.time_limit - 1e-9 {
            Outcome::Truncated
        } else {
            Outcome::Running
        }
    }

    fn error(&self) -> f64 {
        self.error
    }
}
