//! Tasks sized to the robot. Every task is written for the built-in humanoid (a right
//! arm on a torso, its shoulder 0.62 m above a table); a [`Workspace`] carries its
//! points, lengths and shapes onto another robot by one similarity, so a 0.3 m desktop
//! arm and a 1.3 m industrial arm get the same episodes in proportion (and an inferred
//! rest posture puts the hand where the humanoid's rests, in proportion: `rest.rs`).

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
}

impl Workspace {
    /// The map for `model` (see [`Workspace`]).
    pub fn of(model: &RobotModel) -> Result<Self> {
        let humanoid = humanoid_measure()?;
        let from = Vector3::new(humanoid.shoulder.x, humanoid.shoulder.y, TABLE_TOP);
        if model.urdf() == HUMANOID_URDF && *model.profile() == RobotProfile::humanoid() {
            return Ok(Self { identity: true, scale: 1.0, from, to: from, rest_hand: humanoid.hand });
        }
        let robot = Measure::of(model)?;
        let scale = if robot.reach > 1e-3 { robot.reach / humanoid.reach } else { 1.0 };
        let mut table = robot.shoulder.z - scale * (humanoid.shoulder.z - TABLE_TOP);
        if stands_on_its_base(model)? {
            table = table.max(model.roles().base.translation.z);
        }
        let to = Vector3::new(robot.shoulder.x, robot.shoulder.y, table);
        Ok(Self { identity: false, scale, from, to, rest_hand: to + scale * (humanoid.hand - from) })
    }

    /// A point of the humanoid's tasks on this robot (m, world).
    pub fn point(&self, p: Vector3<f64>) -> Vector3<f64> {
        if self.identity { p } else { self.to + self.scale * (p - self.from) }
    }

    /// A height of the humanoid's tasks on this robot (m, world z).
    pub fn height(&self, z: f64) -> f64 {
        if self.identity { z } else { self.to.z + self.scale * (z - self.from.z) }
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

/// A robot's shoulder and hand at rest (m, world) and its reach (m).
#[derive(Debug, Clone, Copy)]
struct Measure {
    shoulder: Vector3<f64>,
    hand: Vector3<f64>,
    reach: f64,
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
        Ok(Self { shoulder, hand, reach })
    }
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
