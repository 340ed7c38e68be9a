//! `reach`: bring the hand to a seeded random point in front of the robot and hold it.

use super::{Outcome, Task, TaskView};
use crate::controllers::Goal;
use crate::env::{SceneObject, Sim};
use crate::error::{Error, Result};
use crate::model::{Geometry, LinkId, RobotModel};
use nalgebra::{Isometry3, Translation3, Vector3};
use rand::RngExt;
use rand::rngs::StdRng;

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
    goal: Goal,
    target: Vector3<f64>,
    held: f64,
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
            goal: Goal::default(),
            target: Vector3::zeros(),
            held: 0.0,
            error: f64::INFINITY,
        })
    }

    /// The current target (m, world).
    pub fn target(&self) -> Vector3<f64> {
        self.target
    }

    fn draw_target(&self, rng: &mut StdRng, start: &Vector3<f64>) -> Vector3<f64> {
        let c = &self.config;
        let mut best = self.shoulder + Vector3::new(c.radius[0], 0.0, 0.0);
        for _ in 0..1000 {
            let r = rng.random_range(c.radius[0]..=c.radius[1]);
            let az = rng.random_range(c.azimuth[0]..=c.azimuth[1]);
            let el = rng.random_range(c.elevation[0]..=c.elevation[1]);
            let p = self.shoulder + r * Vector3::new(el.cos() * az.cos(), el.cos() * az.sin(), el.sin());
            best = p;
            if p.z >= c.min_height && (p - start).norm() >= c.min_travel {
                break;
            }
        }
        best
    }
}

fn check(c: &ReachConfig) -> Result<()> {
    let ordered = |r: [f64; 2]| r[0].is_finite() && r[1].is_finite() && r[0] <= r[1];
    let ok = c.tolerance > 0.0
        && c.hold_time >= 0.0
        && c.time_limit > 0.0
        && ordered(c.radius)
        && c.radius[0] > 0.0
        && ordered(c.azimuth)
        && ordered(c.elevation)
        && c.min_height.is_finite()
        && c.min_travel >= 0.0
        && c.start_noise >= 0.0
        && c.effort_weight >= 0.0;
    if ok {
        Ok(())
    } else {
        Err(Error::InvalidValue {
            what: "reach task config".into(),
            why: format!("{c:?}: tolerances, times and weights must be positive and ranges ordered [min, max]"),
        })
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

    fn reset(&mut self, rng: &mut StdRng, sim: &mut Sim, q0: &mut [f64]) -> Result<()> {
        let model = sim.model().clone();
        model.check_joint_vector("initial configuration buffer", q0)?;
        for (i, (q, lim)) in q0.iter_mut().zip(model.limits()).enumerate() {
            let name = &model.joint(crate::JointId(i)).name;
            let noisy = name.starts_with("torso") || name.starts_with("r_");
            let noise = if noisy { rng.random_range(-self.config.start_noise..=self.config.start_noise) } else { 0.0 };
            *q = lim.clamp_position(self.home[i] + noise);
        }
        let start = model.frame_pose(q0, self.hand)?.translation.vector;
        self.target = self.draw_target(rng, &start);
        self.goal = Goal { hand_position: Some(self.target), gaze_point: Some(self.target) };
        self.held = 0.0;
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
        self.held = if self.error <= self.config.tolerance { self.held + view.dt } else { 0.0 };
        let success = self.held >= self.config.hold_time - 1e-9;
        let effort: f64 = view.command.iter().map(|v| v * v).sum();
        rewards[0] = -self.error;
        rewards[1] = -self.config.effort_weight * effort;
        rewards[2] = if success { 1.0 } else { 0.0 };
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
