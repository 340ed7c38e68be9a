//! The Rapier state of one episode: the sets, the pipeline and the robot's multibody.
//! It is rebuilt from scratch at every reset, so no solver cache, warm start or island
//! state carries from one episode into the next and a seed alone fixes an episode.

use super::SimConfig;
use super::rapier_robot::{self, ROBOT_TAG, RapierRobot, SCENE_GROUP, SCENE_TAG};
use crate::error::{Error, Result};
use crate::model::{JointLimits, RobotModel};
use crate::scene::{Body, SceneObject};
use nalgebra::Isometry3;
use rapier3d::parry::query;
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
    /// Per degree of freedom: its index in its multibody's generalized coordinates.
    dof_index: Vec<usize>,
    /// Per degree of freedom: whether its joint has limits in Rapier (a continuous one has none).
    limited: Vec<bool>,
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
                normalized_prediction_distance: config.contact_prediction as f32,
                contact_recycling: config.contact_recycling,
                max_ccd_substeps: usize::from(config.continuous_collision),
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
            limited: Vec::new(),
        };
        // A zero-length step applies mass properties and collapses the fixed roots' six
        // free coordinates, after which the generalized-coordinate indices are final.
        world.settle();
        world.dof_index = world
            .robot
            .dof_joint
            .iter()
            .map(|&h| {
                let (mb, link) = world.multibody_joints.get(h).ok_or_else(lost)?;
                Ok(mb.link(link).ok_or_else(lost)?.assembly_id())
            })
            .collect::<Result<_>>()?;
        world.limited = (0..world.robot.dof_joint.len())
            .map(|d| {
                let link = world.dof_link(d).ok_or_else(lost)?;
                Ok(link.joint().data.limit_axes.contains(JointAxesMask::from(world.robot.dof_axis[d])))
            })
            .collect::<Result<_>>()?;
        for &h in &world.robot.multibodies {
            let (mb, _) = world.multibody_joints.get_mut(h).ok_or_else(lost)?;
            mb.armature_mut().fill(config.armature as f32);
        }
        let damping = model.joints().iter().filter(|j| j.kind.is_moving()).map(|j| j.damping as f32);
        for ((&h, &idx), d) in world.robot.dof_joint.iter().zip(&world.dof_index).zip(damping) {
            let (mb, _) = world.multibody_joints.get_mut(h).ok_or_else(lost)?;
            mb.damping_mut()[idx] = d;
        }
        Ok(world)
    }

    /// The multibody carrying degree of freedom `d`, and the link of its joint there.
    fn dof_link(&self, d: usize) -> Option<&MultibodyLink> {
        let (mb, link) = self.multibody_joints.get(self.robot.dof_joint[d])?;
        mb.link(link)
    }

    /// Inserts a scene object (its collider tagged with `index`, and a rigid body for a
    /// kinematic or dynamic one); a marker gets nothing.
    pub fn add_scene_object(&mut self, object: &SceneObject, index: usize) -> Result<SceneHandle> {
        if !object.body.collides() {
            return Ok(SceneHandle::default());
        }
        let what = format!("scene object '{}'", object.id);
        let (builder, frame) = rapier_robot::collider_for(&object.geometry, &what, false, 0)?;
        let builder = builder
            .collision_groups(InteractionGroups::new(SCENE_GROUP, Group::ALL, InteractionTestMode::And))
            .user_data(SCENE_TAG | index as u128);
        let pose = crate::model::pose32(&object.pose);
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
        let pose32 = crate::model::pose32(pose);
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

    /// Smallest signed distance (m) between a robot collider and a scene collider at
    /// their current poses, from parry directly (not from the narrow phase's contacts):
    /// negative by the penetration depth where two overlap; +∞ without scene colliders.
    pub fn scene_clearance(&self) -> f64 {
        let tagged = |tag: u128| self.colliders.iter().map(|(_, c)| c).filter(move |&c| rapier_robot::tag(c) == tag);
        let mut closest = f64::INFINITY;
        for a in tagged(ROBOT_TAG) {
            for b in tagged(SCENE_TAG) {
                let signed = match query::distance(a.position(), a.shape(), b.position(), b.shape()) {
                    Ok(d) if d.distance > 0.0 => Some(d.distance),
                    Ok(_) => query::contact(a.position(), a.shape(), b.position(), b.shape(), 0.0)
                        .ok()
                        .flatten()
                        .map(|c| c.dist.min(0.0)),
                    Err(_) => None,
                };
                closest = signed.map_or(closest, |d| closest.min(d as f64));
            }
        }
        closest
    }

    /// The world pose of a scene object's rigid body, if it has one.
    pub fn scene_body_pose(&self, handle: SceneHandle) -> Option<Isometry3<f64>> {
        let body = self.bodies.get(handle.body?)?;
        let iso: nalgebra::Isometry3<f32> = (*body.position()).into();
        Some(iso.cast::<f64>())
    }

    /// Joint positions (rad or m), model order.
    pub fn read_positions(&self, q: &mut [f64]) {
        for (d, (qi, axis)) in q.iter_mut().zip(&self.robot.dof_axis).enumerate() {
            if let Some(l) = self.dof_link(d) {
                *qi = l.joint.coords()[*axis as usize] as f64;
            }
        }
    }

    /// Joint velocities (rad/s or m/s), model order.
    pub fn read_velocities(&self, qd: &mut [f64]) {
        for ((qdi, &h), &idx) in qd.iter_mut().zip(&self.robot.dof_joint).zip(&self.dof_index) {
            if let Some((mb, _)) = self.multibody_joints.get(h) {
                *qdi = mb.generalized_velocity()[idx] as f64;
            }
        }
    }

    /// Moves every joint to `q` (already within limits) at rest and updates link poses.
    pub fn set_positions(&mut self, q: &[f64], place_colliders: bool) -> Result<()> {
        for (((&h, &idx), axis), &target) in
            self.robot.dof_joint.iter().zip(&self.dof_index).zip(&self.robot.dof_axis).zip(q)
        {
            let (mb, link) = self.multibody_joints.get_mut(h).ok_or_else(lost)?;
            let l = mb.link_mut(link).ok_or_else(lost)?;
            let current = l.joint.coords()[*axis as usize];
            l.joint.apply_displacement(&[target as f32 - current]);
            mb.generalized_velocity_mut()[idx] = 0.0;
        }
        for i in 0..self.robot.multibodies.len() {
            self.refresh_poses(i)?;
        }
        // Rapier moves the colliders of a multibody's links only when it integrates a
        // step: put them on their bodies, so the first step's contacts are those of `q`
        // (SimConfig::reset_colliders).
        let bodies = &self.bodies;
        for (_, collider) in self.colliders.iter_mut().filter(|_| place_colliders) {
            if let (Some(body), Some(&local)) =
                (collider.parent().and_then(|h| bodies.get(h)), collider.position_wrt_parent())
            {
                collider.set_position(*body.position() * local);
            }
        }
        self.settle();
        Ok(())
    }

    /// Puts every joint that ended a step outside `limits` (model order) back on its
    /// stop, and stops its motion through the stop: an inelastic hard stop. Rapier's own
    /// limit arms only once a joint is past it and pushes it back softly over several
    /// steps, so a contact impulse can carry a joint well past its stop within one large
    /// step. Returns the largest correction (rad or m; 0 when every joint was inside).
    pub fn enforce_limits<'a>(&mut self, limits: impl Iterator<Item = &'a JointLimits>) -> Result<f64> {
        let mut worst = 0.0f64;
        for (((&h, &idx), axis), lim) in
            self.robot.dof_joint.iter().zip(&self.dof_index).zip(&self.robot.dof_axis).zip(limits)
        {
            let (mb, link) = self.multibody_joints.get_mut(h).ok_or_else(lost)?;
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
            for i in 0..self.robot.multibodies.len() {
                self.refresh_poses(i)?;
            }
        }
        Ok(worst)
    }

    /// Recomputes the link poses of multibody `i` (of `robot.multibodies`) from its joint
    /// coordinates; a branch's mount first moves onto the body it follows. Trunk first,
    /// then branches parents first, so every mount follows an up-to-date body.
    fn refresh_poses(&mut self, i: usize) -> Result<()> {
        if let Some(mount) = i.checked_sub(1).and_then(|m| self.robot.mounts.get(m)) {
            let pose = *self.bodies.get(mount.follows).ok_or_else(lost)?.position();
            self.bodies.get_mut(mount.body).ok_or_else(lost)?.set_position(pose, false);
        }
        let (mb, _) = self.multibody_joints.get_mut(self.robot.multibodies[i]).ok_or_else(lost)?;
        mb.forward_kinematics(&self.bodies, i > 0);
        mb.update_rigid_bodies(&mut self.bodies, true);
        Ok(())
    }

    /// Sets motor d to track position `target` (rad) and velocity `velocity` (rad/s)
    /// with the given stiffness and damping (force-based model).
    pub fn set_motor(&mut self, d: usize, target: f64, velocity: f64, stiffness: f32, damping: f32) {
        let axis = self.robot.dof_axis[d];
        if let Some((mb, link)) = self.multibody_joints.get_mut(self.robot.dof_joint[d])
            && let Some(l) = mb.link_mut(link)
        {
            l.joint.data.set_motor(axis, target as f32, velocity as f32, stiffness, damping);
        }
    }

    /// One physics step of `params.dt`, after which every split-off branch moves with
    /// the body it grows from; fails if Rapier quarantined a body.
    pub fn step(&mut self) -> Result<()> {
        let params = self.params;
        if params.num_solver_iterations == 1 {
            self.gate_limit_rows();
        }
        self.physics_step(&params);
        for i in 1..self.robot.multibodies.len() {
            self.refresh_poses(i)?;
        }
        let quarantined = self.pipeline.quarantine().bodies().len();
        if quarantined > 0 {
            return Err(Error::Sim(format!(
                "the physics state became non-finite (Rapier quarantined {quarantined} bodies); check masses, inertias and commands"
            )));
        }
        Ok(())
    }

    /// Keeps a joint's Rapier limit in the coming step only where it can act. Rapier
    /// builds a constraint row for every limited joint at every step, each with a
    /// solve of the multibody's mass matrix, although the row's impulse bounds are
    /// [0, 0] unless the joint is already past its limit; and the limit clamps the
    /// motor's target velocity to what reaches the limit within the step. So a limit
    /// stays on for a step only if the joint is past it (q < lo or q > hi) or the
    /// motor's target velocity v leaves the range in one step (v < (lo − q)/Δt or
    /// v > (hi − q)/Δt, Rapier's own f32 test); otherwise its row could not change a
    /// single bit of the step, which is then cheaper by that row. With more than one
    /// solver iteration Rapier substeps, q moves between substeps, and every limit
    /// stays on. Joints without limits (continuous ones) are left alone.
    fn gate_limit_rows(&mut self) {
        let inv_dt = self.params.inv_dt();
        let dofs = self.robot.dof_joint.iter().zip(&self.robot.dof_axis).zip(&self.limited);
        for ((&h, &axis), _) in dofs.filter(|(_, limited)| **limited) {
            let Some((mb, link)) = self.multibody_joints.get_mut_internal(h) else { continue };
            let Some(l) = mb.link_mut(link) else { continue };
            let i = axis as usize;
            let (q, data) = (l.joint.coords()[i], &mut l.joint.data);
            let (lo, hi, v) = (data.limits[i].min, data.limits[i].max, data.motors[i].target_vel);
            let inside = !(q < lo || hi < q);
            let motor_free = !(v < (lo - q) * inv_dt || v > (hi - q) * inv_dt);
            data.limit_axes.set(JointAxesMask::from(axis), !(inside && motor_free));
        }
    }

    /// A zero-length step: applies pending changes and refreshes contacts.
    fn settle(&mut self) {
        let params = IntegrationParameters { dt: 0.0, ..self.params };
        self.physics_step(&params);
    }

    fn physics_step(&mut self, params: &IntegrationParameters) {
        let hooks: &dyn PhysicsHooks = match &self.robot.pair_filter {
            Some(filter) => filter,
            None => &(),
        };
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
            hooks,
            &(),
        );
    }
}
