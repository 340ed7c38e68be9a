//! The Rapier state of one episode: the sets, the pipeline and the robot's multibody.
//! It is rebuilt from scratch at every reset, so no solver cache, warm start or island
//! state carries from one episode into the next and a seed alone fixes an episode.

use super::rapier_robot::{self, RapierRobot, SCENE_GROUP, SCENE_TAG};
use super::{Body, SceneObject, SimConfig};
use crate::error::{Error, Result};
use crate::model::{JointLimits, RobotModel};
use nalgebra::Isometry3;
use rapier3d::prelude::*;

/// The Rapier parts of one scene object (none for a marker).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct SceneHandle {
    pub collider: Option<ColliderHandle>,
    pub body: Option<RigidBodyHandle>,
    /// The collider's pose in the object's frame (a cylinder turned from y onto z).
    frame: Pose,
}

pub(crate) struct World {
    pub params: IntegrationParameters,
    gravity: Vector,
    pipeline: PhysicsPipeline,
    islands: IslandManager,
    broad_phase: BroadPhaseBvh,
    pub narrow_phase: NarrowPhase,
    pub bodies: RigidBodySet,
    pub colliders: ColliderSet,
    impulse_joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
    soft_bodies: SoftBodySet,
    ccd: CCDSolver,
    pub robot: RapierRobot,
    /// Per degree of freedom: (multibody link id, index into the generalized coordinates).
    pub dof_index: Vec<(usize, usize)>,
}

pub(crate) fn lost() -> Error {
    Error::Sim("the robot's multibody is missing from the Rapier world".into())
}

impl World {
    pub fn build(model: &RobotModel, config: &SimConfig) -> Result<Self> {
        let mut bodies = RigidBodySet::new();
        let mut colliders = ColliderSet::new();
        let mut multibody_joints = MultibodyJointSet::new();
        let robot = rapier_robot::build(model, config, &mut bodies, &mut colliders, &mut multibody_joints)?;
        let mut world = Self {
            params: IntegrationParameters {
                dt: config.dt as f32,
                num_solver_iterations: config.solver_iterations as usize,
                num_internal_pgs_iterations: config.pgs_iterations as usize,
                num_internal_stabilization_iterations: config.stabilization_iterations as usize,
                ..IntegrationParameters::default()
            },
            gravity: Vector::new(0.0, 0.0, config.gravity_z as f32),
            pipeline: PhysicsPipeline::new(),
            islands: IslandManager::new(),
            broad_phase: BroadPhaseBvh::new(),
            narrow_phase: NarrowPhase::new(),
            bodies,
            colliders,
            impulse_joints: ImpulseJointSet::new(),
            multibody_joints,
            soft_bodies: SoftBodySet::new(),
            ccd: CCDSolver::new(),
            robot,
            dof_index: Vec::new(),
        };
        // A zero-length step applies mass properties and collapses the fixed root's six
        // free coordinates, after which the generalized-coordinate indices are final.
        world.settle();
        world.dof_index = world
            .robot
            .dof_joint
            .iter()
            .map(|&h| {
                let (mb, link) = world.multibody_joints.get(h).ok_or_else(lost)?;
                Ok((link, mb.link(link).ok_or_else(lost)?.assembly_id()))
            })
            .collect::<Result<_>>()?;
        let damping: Vec<f32> =
            model.joints().iter().filter(|j| j.kind.is_moving()).map(|j| j.damping as f32).collect();
        let dof_index = world.dof_index.clone();
        let mb = world.multibody_mut()?;
        mb.armature_mut().fill(config.armature as f32);
        for (&(_, idx), d) in dof_index.iter().zip(damping) {
            mb.damping_mut()[idx] = d;
        }
        Ok(world)
    }

    pub fn multibody(&self) -> Result<&Multibody> {
        self.multibody_joints.get(self.robot.dof_joint[0]).map(|(mb, _)| mb).ok_or_else(lost)
    }

    pub fn multibody_mut(&mut self) -> Result<&mut Multibody> {
        self.multibody_joints.get_mut(self.robot.dof_joint[0]).map(|(mb, _)| mb).ok_or_else(lost)
    }

    /// Inserts a scene object (its collider tagged with `index`, and a rigid body for a
    /// kinematic or dynamic one); a marker gets nothing.
    pub fn add_scene_object(&mut self, object: &SceneObject, index: usize) -> Result<SceneHandle> {
        if !object.body.collides() {
            return Ok(SceneHandle::default());
        }
        let what = format!("scene object '{}'", object.id);
        let (builder, frame) = rapier_robot::collider_for(&object.geometry, &what)?;
        let builder = builder
            .collision_groups(InteractionGroups::new(SCENE_GROUP, Group::ALL, InteractionTestMode::And))
            .user_data(SCENE_TAG | index as u128);
        let pose = rapier_robot::pose32(&object.pose);
        let body = match object.body {
            Body::Marker | Body::Fixed => None,
            Body::Kinematic => Some(RigidBodyBuilder::kinematic_position_based()),
            Body::Dynamic { mass } => {
                if !(mass.is_finite() && mass > 0.0) {
                    return Err(Error::InvalidValue {
                        what: format!("mass of {what}"),
                        why: format!("{mass} kg is not a finite mass > 0"),
                    });
                }
                Some(RigidBodyBuilder::dynamic().can_sleep(false))
            }
        };
        let Some(body) = body else {
            let collider = self.colliders.insert(builder.position(pose * frame));
            return Ok(SceneHandle { collider: Some(collider), body: None, frame });
        };
        let handle = self.bodies.insert(body.pose(pose));
        let builder = match object.body {
            Body::Dynamic { mass } => builder.mass(mass as f32),
            _ => builder,
        };
        let collider = self.colliders.insert_with_parent(builder.position(frame), handle, &mut self.bodies);
        Ok(SceneHandle { collider: Some(collider), body: Some(handle), frame })
    }

    /// Takes a scene object's collider and body out of the world.
    pub fn remove_scene_object(&mut self, handle: SceneHandle) {
        if let Some(body) = handle.body {
            self.bodies.remove(
                body,
                &mut self.islands,
                &mut self.colliders,
                &mut self.impulse_joints,
                &mut self.multibody_joints,
                &mut self.soft_bodies,
                true,
            );
        } else if let Some(collider) = handle.collider {
            self.colliders.remove(collider, &mut self.islands, &mut self.bodies, &mut self.soft_bodies, false);
        }
    }

    /// Moves a scene object: a fixed collider is teleported, a kinematic body moves there
    /// during the next step, a dynamic body is teleported and stopped.
    pub fn move_scene_object(&mut self, handle: SceneHandle, pose: &Isometry3<f64>) {
        let pose32 = rapier_robot::pose32(pose);
        if let Some(body) = handle.body.and_then(|h| self.bodies.get_mut(h)) {
            if body.is_kinematic() {
                body.set_next_kinematic_position(pose32);
            } else {
                body.set_position(pose32, true);
                body.set_linvel(Vector::ZERO, true);
                body.set_angvel(AngVector::ZERO, true);
            }
        } else if let Some(c) = handle.collider.and_then(|h| self.colliders.get_mut(h)) {
            c.set_position(pose32 * handle.frame);
        }
    }

    /// The world pose of a scene object's rigid body, if it has one.
    pub fn scene_body_pose(&self, handle: SceneHandle) -> Option<Isometry3<f64>> {
        let body = self.bodies.get(handle.body?)?;
        let iso: nalgebra::Isometry3<f32> = (*body.position()).into();
        Some(iso.cast::<f64>())
    }

    /// Joint positions (rad or m), model order.
    pub fn read_positions(&self, q: &mut [f64]) {
        let Ok(mb) = self.multibody() else { return };
        for ((qi, &(link, _)), axis) in q.iter_mut().zip(&self.dof_index).zip(&self.robot.dof_axis) {
            if let Some(l) = mb.link(link) {
                *qi = l.joint.coords()[*axis as usize] as f64;
            }
        }
    }

    /// Joint velocities (rad/s or m/s), model order.
    pub fn read_velocities(&self, qd: &mut [f64]) {
        let Ok(mb) = self.multibody() else { return };
        let v = mb.generalized_velocity();
        for (qdi, &(_, idx)) in qd.iter_mut().zip(&self.dof_index) {
            *qdi = v[idx] as f64;
        }
    }

    /// Moves every joint to `q` (already within limits) at rest and updates link poses.
    pub fn set_positions(&mut self, q: &[f64]) -> Result<()> {
        let (dof_index, axes) = (self.dof_index.clone(), self.robot.dof_axis.clone());
        let mb = self.multibody_mut()?;
        for ((&(link, idx), axis), &target) in dof_index.iter().zip(&axes).zip(q) {
            let l = mb.link_mut(link).ok_or_else(lost)?;
            let current = l.joint.coords()[*axis as usize];
            l.joint.apply_displacement(&[target as f32 - current]);
            mb.generalized_velocity_mut()[idx] = 0.0;
        }
        let (mb, _) = self.multibody_joints.get_mut(self.robot.dof_joint[0]).ok_or_else(lost)?;
        mb.forward_kinematics(&self.bodies, false);
        mb.update_rigid_bodies(&mut self.bodies, true);
        self.settle();
        Ok(())
    }

    /// Puts every joint that ended a step outside `limits` (model order) back on its
    /// stop, and stops its motion through the stop: an inelastic hard stop. Rapier's own
    /// limit arms only once a joint is past it and pushes it back softly over several
    /// steps, so a contact impulse can carry a joint well past its stop within one large
    /// step. Returns the largest correction (rad or m; 0 when every joint was inside).
    pub fn enforce_limits<'a>(&mut self, limits: impl Iterator<Item = &'a JointLimits>) -> Result<f64> {
        let (mb, _) = self.multibody_joints.get_mut(self.robot.dof_joint[0]).ok_or_else(lost)?;
        let mut worst = 0.0f64;
        for ((&(link, idx), axis), lim) in self.dof_index.iter().zip(&self.robot.dof_axis).zip(limits) {
            let Some(l) = mb.link_mut(link) else { continue };
            let q = l.joint.coords()[*axis as usize] as f64;
            let stop = lim.clamp_position(q);
            if stop == q {
                continue;
            }
            l.joint.apply_displacement(&[(stop - q) as f32]);
            let v = &mut mb.generalized_velocity_mut()[idx];
            if (*v as f64) * (q - stop) > 0.0 {
                *v = 0.0;
            }
            worst = worst.max((q - stop).abs());
        }
        if worst > 0.0 {
            mb.forward_kinematics(&self.bodies, false);
            mb.update_rigid_bodies(&mut self.bodies, false);
        }
        Ok(worst)
    }

    /// Sets motor d to track position `target` (rad) and velocity `velocity` (rad/s)
    /// with the given stiffness and damping (force-based model).
    pub fn set_motor(&mut self, d: usize, target: f64, velocity: f64, stiffness: f32, damping: f32) {
        let (link, axis) = (self.dof_index[d].0, self.robot.dof_axis[d]);
        if let Ok(mb) = self.multibody_mut()
            && let Some(l) = mb.link_mut(link)
        {
            l.joint.data.set_motor(axis, target as f32, velocity as f32, stiffness, damping);
        }
    }

    /// One physics step of `params.dt`; fails if Rapier quarantined a body.
    pub fn step(&mut self) -> Result<()> {
        let params = self.params;
        self.physics_step(&params);
        let quarantined = self.pipeline.quarantine().bodies().len();
        if quarantined > 0 {
            return Err(Error::Sim(format!(
                "the physics state became non-finite (Rapier quarantined {quarantined} bodies); check masses, inertias and commands"
            )));
        }
        Ok(())
    }

    /// A zero-length step: applies pending changes and refreshes contacts.
    fn settle(&mut self) {
        let params = IntegrationParameters { dt: 0.0, ..self.params };
        self.physics_step(&params);
    }

    fn physics_step(&mut self, params: &IntegrationParameters) {
        self.pipeline.step(
            self.gravity,
            params,
            &mut self.islands,
            &mut self.broad_phase,
            &mut self.narrow_phase,
            &mut self.bodies,
            &mut self.colliders,
            &mut self.impulse_joints,
            &mut self.multibody_joints,
            &mut self.soft_bodies,
            &mut self.ccd,
            &(),
            &(),
        );
    }
}
