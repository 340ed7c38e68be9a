//! Tasks sized to the robot. Every task is written for the built-in humanoid (a right
//! arm on a torso, its shoulder 0.62 m above a table); a [`Workspace`] carries its
//! points, lengths and shapes onto another robot by one similarity, so a 0.3 m desktop
//! arm and a 1.3 m industrial arm get the same episodes in proportion (and an inferred
//! rest posture puts the hand where the humanoid's rests, in proportion: `rest.rs`);
//! its [`pace`](Workspace::pace) stretches their deadlines on a slower arm.

use super::{Geometry, HUMANOID_URDF, RobotModel, RobotProfile};
use crate::error::Result;
use nalgebra::Vector3;
use rand::{RngExt, SeedableRng};
use std::sync::OnceLock;

/// Height of the humanoid's table top (m, world z): every task is written for it.
pub const TABLE_TOP: f64 = 0.75;

/// Configurations sampled to measure a robot's reach.
const REACH_SAMPLES: usize = 2000;

/// The map from the humanoid's task geometry onto one robot:
/// `p ↦ to + scale (p − from)`. `scale` is the robot's reach over the humanoid's, a
/// reach being the largest distance from the shoulder (at rest) to the hand over
/// configurations of the arm joints drawn uniformly within their limits (FK, a fixed
/// seed; the humanoid's, torso included, is 0.9 m). `from` is the humanoid's table top
/// below its shoulder; `to` is the point below this robot's shoulder at the same height
/// in proportion (`scale` × 0.62 m below the shoulder), raised to the robot's base if
/// that is higher and the arm stands on its base (its first joint turns about the
/// vertical), as an arm mounted on the table does. For the humanoid the map is the
/// identity, exactly.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Workspace {
    /// Whether this is the humanoid, whose tasks need no mapping.
    identity: bool,
    /// Reach of this robot over the humanoid's (dimensionless).
    pub scale: f64,
    /// The humanoid's table top below its shoulder (m, world).
    pub from: Vector3<f64>,
    /// This robot's table top below its shoulder (m, world).
    pub to: Vector3<f64>,
    /// Where the humanoid's hand rests, mapped onto this robot (m, world): the middle of
    /// its tasks' workspace, where an inferred rest posture puts the hand.
    pub rest_hand: Vector3<f64>,
    /// How much longer this robot takes to move its hand across its tasks than the
    /// humanoid across its own (dimensionless, ≥ 1): `scale` × the humanoid's hand speed
    /// at rest over this robot's (each the median over directions of the fastest hand
    /// motion within the joints' velocity limits), at least 1, at most [`MAX_PACE`].
    /// Deadlines are stretched by it ([`Workspace::deadline`]); 1 for the humanoid.
    pub pace: f64,
}

/// The longest a robot's deadlines are stretched ([`Workspace::pace`]).
pub const MAX_PACE: f64 = 3.0;

impl Workspace {
    /// The map for `model` (see [`Workspace`]).
    pub fn of(model: &RobotModel) -> Result<Self> {
        let humanoid = humanoid_measure()?;
        let from = Vector3::new(humanoid.shoulder.x, humanoid.shoulder.y, TABLE_TOP);
        if model.urdf() == HUMANOID_URDF && *model.profile() == RobotProfile::humanoid() {
            return Ok(Self { identity: true, scale: 1.0, from, to: from, rest_hand: humanoid.hand, pace: 1.0 });
        }
        let robot = Measure::of(model)?;
        let scale = if robot.reach > 1e-3 { robot.reach / humanoid.reach } else { 1.0 };
        let mut table = robot.shoulder.z - scale * (humanoid.shoulder.z - TABLE_TOP);
        if stands_on_its_base(model)? {
            table = table.max(model.roles().base.translation.z);
        }
        let to = Vector3::new(robot.shoulder.x, robot.shoulder.y, table);
        let pace =
            if robot.speed > 0.0 { (scale * humanoid.speed / robot.speed).clamp(1.0, MAX_PACE) } else { MAX_PACE };
        Ok(Self { identity: false, scale, from, to, rest_hand: to + scale * (humanoid.hand - from), pace })
    }

    /// A point of the humanoid's tasks on this robot (m, world).
    pub fn point(&self, p: Vector3<f64>) -> Vector3<f64> {
        if self.identity { p } else { self.to + self.scale * (p - self.from) }
    }

    /// A height of the humanoid's tasks on this robot (m, world z).
    pub fn height(&self, z: f64) -> f64 {
        if self.identity { z } else { self.to.z + self.scale * (z - self.from.z) }
    }

    /// A deadline (s) of the humanoid's tasks on this robot: `t` × [`Workspace::pace`].
    pub fn deadline(&self, t: f64) -> f64 {
        t * self.pace
    }

    /// A length (m) of the humanoid's tasks on this robot.
    pub fn length(&self, l: f64) -> f64 {
        if self.identity { l } else { self.scale * l }
    }

    /// A shape of the humanoid's tasks, scaled to this robot.
    pub fn geometry(&self, g: Geometry) -> Geometry {
        if self.identity {
            return g;
        }
        let s = self.scale;
        match g {
            Geometry::Box { half_extents } => Geometry::Box { half_extents: s * half_extents },
            Geometry::Sphere { radius } => Geometry::Sphere { radius: s * radius },
            Geometry::Cylinder { radius, length } => Geometry::Cylinder { radius: s * radius, length: s * length },
            Geometry::Capsule { radius, length } => Geometry::Capsule { radius: s * radius, length: s * length },
            Geometry::Mesh { filename, scale, mesh } => Geometry::Mesh { filename, scale, mesh },
        }
    }
}

/// Whether the arm stands on its base, as on a table: its first arm joint turns about the
/// vertical (within 25°) at rest, as every table arm's does (a humanoid's arm, hung
/// from a shoulder, starts with a horizontal axis).
fn stands_on_its_base(model: &RobotModel) -> Result<bool> {
    let roles = model.roles();
    let Some(first) = model.joints().iter().find(|j| j.dof.is_some_and(|d| roles.arm[d.0])) else {
        return Ok(false);
    };
    let axis = model.frame_pose(&roles.rest, first.child)?.rotation * first.axis.into_inner();
    Ok(axis.z.abs() > 25f64.to_radians().cos())
}

/// Hand directions [`Measure::speed`] is taken over.
const SPEED_DIRECTIONS: usize = 64;

/// A robot's shoulder and hand at rest (m, world), its reach (m) and its hand speed at
/// rest (m/s).
#[derive(Debug, Clone, Copy)]
struct Measure {
    shoulder: Vector3<f64>,
    hand: Vector3<f64>,
    reach: f64,
    speed: f64,
}

impl Measure {
    fn of(model: &RobotModel) -> Result<Self> {
        let roles = model.roles();
        let shoulder = model.frame_pose(&roles.rest, roles.shoulder)?.translation.vector;
        let hand = model.frame_pose(&roles.rest, roles.hand)?.translation.vector;
        let limits: Vec<_> = model.limits().copied().collect();
        let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(0);
        let mut q = roles.rest.clone();
        let mut poses = model.new_link_poses();
        let mut reach: f64 = 0.0;
        for _ in 0..REACH_SAMPLES {
            for (i, lim) in limits.iter().enumerate().filter(|(i, _)| roles.arm[*i]) {
                let (lo, hi) = if lim.lower.is_finite() && lim.upper.is_finite() {
                    (lim.lower, lim.upper)
                } else {
                    (-std::f64::consts::PI, std::f64::consts::PI)
                };
                q[i] = lo + (hi - lo) * rng.random::<f64>();
            }
            model.forward_kinematics(&q, &mut poses)?;
            reach = reach.max((poses.get(roles.hand).translation.vector - shoulder).norm());
        }
        Ok(Self { shoulder, hand, reach, speed: hand_speed(model)? })
    }
}

/// How fast the arm moves its hand from rest (m/s): over [`SPEED_DIRECTIONS`] unit
/// directions d spread evenly on the sphere (a Fibonacci lattice), the median of the
/// largest speed s along d with every arm joint within its velocity limit, the joint
/// velocities being the least-norm ones, q̇ = J⁺ d s (J the hand's 3×n position
/// Jacobian over the arm joints): s(d) = minᵢ vᵢ / |(J⁺ d)ᵢ|. Infinite when no arm
/// joint limits its speed; 0 when the hand cannot move at rest (J rank-deficient).
fn hand_speed(model: &RobotModel) -> Result<f64> {
    let roles = model.roles();
    let full = model.jacobian(&roles.rest, roles.hand, &Vector3::zeros())?;
    let arm: Vec<usize> = (0..model.dof()).filter(|&i| roles.arm[i]).collect();
    let j = nalgebra::DMatrix::from_fn(3, arm.len(), |r, c| full[(r, arm[c])]);
    let Some(inverse) = (&j * j.transpose()).try_inverse() else { return Ok(0.0) };
    let pinv = j.transpose() * inverse;
    let limits: Vec<f64> = model.limits().map(|l| l.velocity).collect();
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let mut speeds: Vec<f64> = (0..SPEED_DIRECTIONS)
        .map(|k| {
            let z = 1.0 - (2 * k + 1) as f64 / SPEED_DIRECTIONS as f64;
            let r = (1.0 - z * z).sqrt();
            let d = Vector3::new(r * (golden * k as f64).cos(), r * (golden * k as f64).sin(), z);
            let qd = &pinv * d;
            arm.iter()
                .enumerate()
                .filter(|&(_, &i)| limits[i] > 0.0 && limits[i].is_finite())
                .map(|(c, &i)| limits[i] / qd[c].abs())
                .fold(f64::INFINITY, f64::min)
        })
        .collect();
    speeds.sort_by(f64::total_cmp);
    Ok(speeds[SPEED_DIRECTIONS / 2])
}

/// The humanoid's [`Measure`], computed once.
fn humanoid_measure() -> Result<Measure> {
    static MEASURE: OnceLock<Measure> = OnceLock::new();
    if let Some(m) = MEASURE.get() {
        return Ok(*m);
    }
    let measure = Measure::of(&RobotModel::humanoid()?)?;
    Ok(*MEASURE.get_or_init(|| measure))
}

/// The humanoid's reach (m; see [`Workspace`]).
pub(super) fn humanoid_reach() -> Result<f64> {
    Ok(humanoid_measure()?.reach)
}
