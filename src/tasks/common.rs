//! Pieces every task shares: the home posture and its seeded perturbation, the table and
//! ground, target markers, the hold-inside-a-tolerance rule, and config checks.

use super::{Outcome, TaskRng, Workspace};
use crate::error::{Error, Result};
use crate::model::{Geometry, LinkId, RobotModel};
use crate::scene::{Body, SceneObject};
use crate::sim::Sim;
use nalgebra::{Isometry3, Translation3, Vector3};
use rand::RngExt;

pub use crate::model::TABLE_TOP;

/// The table in front of the robot: top at 0.75 m, x from 0.35 to 0.95 m, y from −0.6
/// to 0.4 m.
pub fn table() -> SceneObject {
    SceneObject {
        id: "table".into(),
        geometry: Geometry::Box { half_extents: Vector3::new(0.30, 0.50, 0.5 * TABLE_TOP) },
        pose: Isometry3::translation(0.65, -0.10, 0.5 * TABLE_TOP),
        rgba: [0.55, 0.42, 0.30, 1.0],
        body: Body::Fixed,
    }
}

/// The ground: a slab whose top is the plane z = 0.
pub fn ground() -> SceneObject {
    SceneObject {
        id: "ground".into(),
        geometry: Geometry::Box { half_extents: Vector3::new(2.0, 2.0, 0.01) },
        pose: Isometry3::translation(0.0, 0.0, -0.01),
        rgba: [0.8, 0.8, 0.8, 1.0],
        body: Body::Fixed,
    }
}

/// A translucent sphere marking a point (viewers only; nothing collides with it).
pub fn marker(id: &str, at: Vector3<f64>, radius: f64, rgba: [f32; 4]) -> SceneObject {
    SceneObject {
        id: id.into(),
        geometry: Geometry::Sphere { radius },
        pose: Isometry3::from_parts(Translation3::from(at), Default::default()),
        rgba,
        body: Body::Marker,
    }
}

/// Colour of target markers.
pub const TARGET_RGBA: [f32; 4] = [0.1, 0.8, 0.2, 0.6];
/// Colour of obstacles.
pub const OBSTACLE_RGBA: [f32; 4] = [0.85, 0.25, 0.2, 0.9];

/// Empties the scene and adds the ground and the table, placed for the robot.
pub fn standard_scene(sim: &mut Sim, workspace: &Workspace) -> Result<()> {
    sim.clear_scene()?;
    sim.add_object(placed(workspace, ground()))?;
    sim.add_object(placed(workspace, table()))
}

/// A scene object of the humanoid's tasks, placed and scaled for the robot.
pub fn placed(workspace: &Workspace, o: SceneObject) -> SceneObject {
    let at = workspace.point(o.pose.translation.vector);
    SceneObject {
        geometry: workspace.geometry(o.geometry),
        pose: Isometry3::from_parts(Translation3::from(at), o.pose.rotation),
        ..o
    }
}

/// Where an episode starts: a posture of the robot's profile, and which joints get
/// start noise (the arm's, [`Roles::arm`](crate::model::Roles::arm)).
#[derive(Debug, Clone)]
pub struct Start {
    /// The posture (rad), model order.
    pub home: Vec<f64>,
    /// Joints that get start noise.
    pub noisy: Vec<bool>,
}

impl Start {
    /// The robot's rest posture, noise on the arm joints.
    pub fn home(model: &RobotModel) -> Self {
        Self { home: model.roles().rest.clone(), noisy: model.roles().arm.clone() }
    }

    /// The profile's posture `name` (over the rest posture), noise on the arm joints it
    /// does not set; an unknown name is an error listing the postures there are.
    pub fn posture(model: &RobotModel, name: &str) -> Result<Self> {
        let (home, set) = model.posture(name)?;
        let noisy = model.roles().arm.iter().zip(set).map(|(&arm, set)| arm && !set).collect();
        Ok(Self { home, noisy })
    }

    /// Writes home + U(−noise, noise) on the noisy joints, clamped into the limits, into q0.
    pub fn draw(&self, rng: &mut TaskRng, model: &RobotModel, noise: f64, q0: &mut [f64]) -> Result<()> {
        if q0.len() != model.dof() {
            return Err(Error::Dimension {
                what: "initial configuration buffer".into(),
                got: q0.len(),
                expected: model.dof(),
            });
        }
        for (((q, lim), &home), &noisy) in q0.iter_mut().zip(model.limits()).zip(&self.home).zip(&self.noisy) {
            let jitter = if noisy && noise > 0.0 { rng.random_range(-noise..=noise) } else { 0.0 };
            *q = lim.clamp_position(home + jitter);
        }
        Ok(())
    }
}

/// Checks a caller's start posture (n finite values inside the joint limits) and writes
/// it into `q0`; an error names the first joint that is off and its range.
pub fn set_start_posture(model: &RobotModel, posture: &[f64], q0: &mut [f64]) -> Result<()> {
    model.check_joint_vector("start posture", posture)?;
    for ((&q, lim), name) in posture.iter().zip(model.limits()).zip(model.joint_names()) {
        if !(lim.lower..=lim.upper).contains(&q) {
            return Err(Error::InvalidValue {
                what: format!("start posture of joint {name}"),
                why: format!("{q} is outside its limits [{}, {}]", lim.lower, lim.upper),
            });
        }
    }
    q0.copy_from_slice(posture);
    Ok(())
}

/// Success by holding: the error must stay within a tolerance for a hold time, counted
/// from the first sample inside.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Hold {
    /// Time the error came inside the tolerance, if it is inside (s).
    since: Option<f64>,
    /// Whether a hold has completed.
    done: bool,
}

impl Hold {
    /// Records the state at `time`: inside or not. Returns true once the hold of
    /// `hold_time` completes (and stays true).
    pub fn update(&mut self, time: f64, inside: bool, hold_time: f64) -> bool {
        self.since = if inside { self.since.or(Some(time)) } else { None };
        self.done |= self.since.is_some_and(|t| time - t >= hold_time - 1e-9);
        self.done
    }

    /// Whether a hold has completed.
    pub fn done(&self) -> bool {
        self.done
    }
}

/// The RMS of a signal sampled from a settle time on (tracking tasks score this).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Rms {
    sum: f64,
    count: usize,
}

impl Rms {
    /// Adds `value` sampled at `time` (s) if `time` ≥ `settle` (s).
    pub fn add(&mut self, time: f64, settle: f64, value: f64) {
        if time >= settle - 1e-9 {
            self.sum += value * value;
            self.count += 1;
        }
    }

    /// The RMS of the samples so far; `None` before the first.
    pub fn value(&self) -> Option<f64> {
        (self.count > 0).then(|| (self.sum / self.count as f64).sqrt())
    }
}

/// A task's time limit on the robot of `workspace` (s): `time_limit`, stretched by the
/// robot's pace when `paced` ([`Workspace::deadline`]).
pub fn deadline(workspace: &Workspace, paced: bool, time_limit: f64) -> f64 {
    if paced { workspace.deadline(time_limit) } else { time_limit }
}

/// `Terminated { success: true }` on success, `Truncated` at the time limit, else running.
pub fn reach_outcome(success: bool, time: f64, time_limit: f64) -> Outcome {
    if success {
        Outcome::Terminated { success: true }
    } else if time >= time_limit - 1e-9 {
        Outcome::Truncated
    } else {
        Outcome::Running
    }
}

/// Copies reward terms into the task's reward buffer.
pub fn write(out: &mut [f64], values: &[f64]) {
    for (o, v) in out.iter_mut().zip(values) {
        *o = *v;
    }
}

/// −w Σ q̇ᵢ² of a command (the control-effort reward term).
pub fn effort(weight: f64, command: &[f64]) -> f64 {
    -weight * command.iter().map(|v| v * v).sum::<f64>()
}

/// The world position of a link frame's origin in the view's poses.
pub fn position(poses: &crate::model::LinkPoses, link: LinkId) -> Vector3<f64> {
    poses.get(link).translation.vector
}

/// One config check: the field's name, whether it holds, and what is valid.
pub type Check = (&'static str, bool, &'static str);

/// The first failing check as an error naming the task, the field and what is valid.
pub fn validate(task: &str, checks: &[Check], config: &dyn std::fmt::Debug) -> Result<()> {
    match checks.iter().find(|(_, ok, _)| !ok) {
        Some((name, _, valid)) => Err(Error::InvalidValue {
            what: format!("{task} task config {name}"),
            why: format!("it must be {valid}; the config is {config:?}"),
        }),
        None => Ok(()),
    }
}

/// A finite value > 0.
pub fn positive(x: f64) -> bool {
    x.is_finite() && x > 0.0
}

/// A finite value ≥ 0.
pub fn non_negative(x: f64) -> bool {
    x.is_finite() && x >= 0.0
}

/// An ordered range of finite values.
pub fn range(r: [f64; 2]) -> bool {
    r[0].is_finite() && r[1].is_finite() && r[0] <= r[1]
}

/// Draws uniformly in [r₀, r₁] (r₀ when the range is empty).
pub fn uniform(rng: &mut TaskRng, r: [f64; 2]) -> f64 {
    if r[1] > r[0] { rng.random_range(r[0]..=r[1]) } else { r[0] }
}

/// A point at distance r, azimuth az (about world z from +x) and elevation el from `centre`.
pub fn spherical(centre: Vector3<f64>, r: f64, az: f64, el: f64) -> Vector3<f64> {
    centre + r * Vector3::new(el.cos() * az.cos(), el.cos() * az.sin(), el.sin())
}

/// Draws per target before a configuration is declared unsatisfiable.
pub const MAX_DRAWS: usize = 1000;

/// The error for a sampler that found nothing in [`MAX_DRAWS`] draws.
pub fn unsatisfiable(task: &str, what: &str, config: &dyn std::fmt::Debug) -> Error {
    Error::Infeasible {
        task: task.into(),
        why: format!("no {what} in {MAX_DRAWS} draws satisfied the constraints; the config is {config:?}"),
    }
}

/// Angle between a gaze frame's line of sight (its +x axis) and the direction to `point`
/// (rad, 0–π; π/2 when the point sits at the eye).
pub fn gaze_angle(poses: &crate::model::LinkPoses, gaze: LinkId, point: &Vector3<f64>) -> f64 {
    let eye = poses.get(gaze);
    let to_point = point - eye.translation.vector;
    let sight = eye.rotation * Vector3::x();
    let norm = to_point.norm();
    if norm < 1e-9 { std::f64::consts::FRAC_PI_2 } else { (sight.dot(&to_point) / norm).clamp(-1.0, 1.0).acos() }
}

/// A config's fields as (name, value) pairs, each value in JSON (strings bare).
pub fn params_of(config: &impl serde::Serialize) -> Vec<(String, String)> {
    let text = |v: serde_json::Value| match v {
        serde_json::Value::String(s) => s,
        other => other.to_string(),
    };
    match serde_json::to_value(config) {
        Ok(serde_json::Value::Object(fields)) => fields.into_iter().map(|(k, v)| (k, text(v))).collect(),
        _ => Vec::new(),
    }
}

/// `preset` with the fields named in `params` replaced (the one settings parser: values
/// in JSON, as [`params_of`] writes them). Unknown names and values of the wrong
/// type are errors naming the field. Fields the preset fixes (its name, a start
/// posture) keep the preset's value.
pub fn config_from<C: serde::Serialize + serde::de::DeserializeOwned>(
    task: &str,
    preset: &C,
    params: &std::collections::BTreeMap<String, String>,
) -> Result<C> {
    crate::fields::with_fields(&format!("{task} task parameters"), "parameter", preset, params)
}
