//! Tasks sized to the robot. Every task is written for the built-in humanoid (a right
//! arm of 0.65 m whose shoulder stands 0.62 m above a table); a [`Workspace`] carries
//! its points, lengths and scene objects onto another robot by one similarity, so a
//! 0.3 m desktop arm and a 1.3 m industrial arm get the same episodes in proportion.

use super::TaskRng;
use super::common::TABLE_TOP;
use crate::error::Result;
use crate::model::{Geometry, HUMANOID_URDF, RobotModel, RobotProfile};
use crate::scene::SceneObject;
use nalgebra::{Isometry3, Translation3, Vector3};
use rand::{RngExt, SeedableRng};
use std::sync::OnceLock;

/// The humanoid's arm reach: shoulder centre to palm centre with the arm straight (m).
pub const HUMANOID_REACH: f64 = 0.65;

/// Configurations sampled to measure a robot's reach.
const REACH_SAMPLES: usize = 2000;

/// The map from the humanoid's task geometry onto one robot:
/// `p ↦ to + scale (p − from)`, where `from` is the humanoid's table top below its
/// shoulder, `to` the point of the robot's mounting surface (its base height) below its
/// shoulder, and `scale` the robot's reach over [`HUMANOID_REACH`]. The robot's reach
/// is the largest distance from its shoulder to its hand over configurations of its arm
/// joints sampled uniformly within their limits (FK, fixed seed). For the humanoid the
/// map is the identity, exactly.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Workspace {
    /// Whether this is the humanoid, whose tasks need no mapping.
    identity: bool,
    /// Reach of this robot over the humanoid's (dimensionless).
    pub scale: f64,
    /// The humanoid's table top below its shoulder (m, world).
    pub from: Vector3<f64>,
    /// This robot's mounting surface below its shoulder (m, world).
    pub to: Vector3<f64>,
}

impl Workspace {
    /// The map for `model` (see [`Workspace`]).
    pub fn of(model: &RobotModel) -> Result<Self> {
        let from = humanoid_table_point()?;
        if model.urdf() == HUMANOID_URDF && *model.profile() == RobotProfile::humanoid() {
            return Ok(Self { identity: true, scale: 1.0, from, to: from });
        }
        let roles = model.roles();
        let shoulder = model.frame_pose(&roles.rest, roles.shoulder)?.translation.vector;
        let limits: Vec<_> = model.limits().copied().collect();
        let mut rng = TaskRng::seed_from_u64(0);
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
        let scale = if reach > 1e-3 { reach / HUMANOID_REACH } else { 1.0 };
        Ok(Self { identity: false, scale, from, to: Vector3::new(shoulder.x, shoulder.y, roles.base.translation.z) })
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

    /// A range of lengths (m) of the humanoid's tasks on this robot.
    pub fn lengths(&self, r: [f64; 2]) -> [f64; 2] {
        r.map(|l| self.length(l))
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

    /// A scene object of the humanoid's tasks, placed and scaled for this robot.
    pub fn object(&self, o: SceneObject) -> SceneObject {
        if self.identity {
            return o;
        }
        let at = self.point(o.pose.translation.vector);
        SceneObject {
            geometry: self.geometry(o.geometry),
            pose: Isometry3::from_parts(Translation3::from(at), o.pose.rotation),
            ..o
        }
    }
}

/// The humanoid's table top below its shoulder at rest (m, world), computed once.
fn humanoid_table_point() -> Result<Vector3<f64>> {
    static POINT: OnceLock<Vector3<f64>> = OnceLock::new();
    if let Some(p) = POINT.get() {
        return Ok(*p);
    }
    let humanoid = RobotModel::humanoid()?;
    let roles = humanoid.roles();
    let shoulder = humanoid.frame_pose(&roles.rest, roles.shoulder)?.translation.vector;
    Ok(*POINT.get_or_init(|| Vector3::new(shoulder.x, shoulder.y, TABLE_TOP)))
}
