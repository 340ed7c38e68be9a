//! The physics: a Rapier world holding the robot as one fixed-root multibody and a
//! scene of static objects.

use super::rapier_robot::{self, ROBOT_TAG, RapierRobot, SCENE_GROUP, SCENE_TAG};
use super::{SceneObject, SimConfig};
use crate::error::{Error, Result, join_names};
use crate::model::{LinkId, RobotModel};
use nalgebra::Isometry3;
use rapier3d::prelude::*;

/// Robot–scene contact at the last physics step.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ContactSummary {
    /// Robot-link / scene-object collider pairs in contact.
    pub robot_scene_pairs: usize,
    /// Robot-link / robot-link pairs in contact (self-contact).
    pub self_pairs: usize,
    /// Deepest penetration among those contacts (m, ≥ 0).
    pub max_penetration: f64,
    /// Magnitude of the total contact force on the robot from the scene (N).
    pub robot_scene_force: f64,
}

/// A Rapier world built from a [`RobotModel`]: one multibody with a fixed root, joint
/// limits, velocity motors (max force = URDF effort), no sleeping, contacts between
/// adjacent links off, armature on every joint, gravity along world z, plus static
/// scene objects. Time advances in control steps of `substeps × dt`.
pub struct Sim {
    model: RobotModel,
    config: SimConfig,
    params: IntegrationParameters,
    pipeline: PhysicsPipeline,
    islands: IslandManager,
    broad_phase: BroadPhaseBvh,
    narrow_phase: NarrowPhase,
    bodies: RigidBodySet,
    colliders: ColliderSet,
    impulse_joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
    soft_bodies: SoftBodySet,
    ccd: CCDSolver,
    robot: RapierRobot,
    /// Per degree of freedom: (multibody link id, index into the generalized coordinates).
    dof_index: Vec<(usize, usize)>,
    scene: Vec<(SceneObject, Option<ColliderHandle>)>,
    command: Vec<f64>,
    /// Joint position reference q_ref (rad): the integral of the command, which the
    /// motors hold so that a velocity command does not drift under load.
    reference: Vec<f64>,
    /// Scratch for reading q (rad) without allocating.
    q_scratch: Vec<f64>,
    time: f64,
}

impl Sim {
    /// Builds the world for `model` with `config`; the robot starts at q = 0 at rest.
    /// Fails on mesh collision shapes, a robot without moving joints, or an invalid config.
    pub fn new(model: &RobotModel, config: SimConfig) -> Result<Self> {
        if model.dof() == 0 {
            return Err(Error::Sim(format!(
                "robot '{}' has no moving joints",
                model.name()
            )));
        }
        check_config(&config)?;
        let mut bodies = RigidBodySet::new();
        let mut colliders = ColliderSet::new();
        let mut multibody_joints = MultibodyJointSet::new();
        let robot = rapier_robot::build(
            model,
            &config,
            &mut bodies,
            &mut colliders,
            &mut multibody_joints,
        )?;
        let params = IntegrationParameters {
            dt: config.dt as f32,
            num_solver_iterations: config.solver_iterations as usize,
            num_internal_pgs_iterations: config.pgs_iterations as usize,
            num_internal_stabilization_iterations: config.stabilization_iterations as usize,
            ..IntegrationParameters::default()
        };
        let mut sim = Self {
            model: model.clone(),
            config,
            params,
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
            scene: Vec::new(),
            command: vec![0.0; model.dof()],
            reference: vec![0.0; model.dof()],
            q_scratch: vec![0.0; model.dof()],
            time: 0.0,
        };
        // A zero-length step applies mass properties and collapses the fixed root's six
        // free coordinates, after which the generalized-coordinate indices are final.
        sim.settle();
        sim.dof_index = (0..model.dof())
            .map(|d| {
                let (mb, link) = sim
                    .multibody_joints
                    .get(sim.robot.dof_joint[d])
                    .ok_or_else(lost)?;
                Ok((link, mb.link(link).ok_or_else(lost)?.assembly_id()))
            })
            .collect::<Result<_>>()?;
        let mb = sim.multibody_mut()?;
        mb.armature_mut().fill(config.armature as f32);
        let damping: Vec<f32> = model
            .joints()
            .iter()
            .filter(|j| j.kind.is_moving())
            .map(|j| j.damping as f32)
            .collect();
        for (d, &(_, idx)) in sim.dof_index.clone().iter().enumerate() {
            sim.multibody_mut()?.damping_mut()[idx] = damping[d];
        }
        Ok(sim)
    }

    /// The robot being simulated.
    pub fn model(&self) -> &RobotModel {
        &self.model
    }

    /// The settings in force.
    pub fn config(&self) -> &SimConfig {
        &self.config
    }

    /// Simulated time since the last [`Sim::reset`] (s).
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Whether non-adjacent robot links collide with each other (false only for robots
    /// with more than 31 collider-carrying bodies).
    pub fn self_collision(&self) -> bool {
        self.robot.self_collision
    }

    /// Puts the robot at `q` (clamped into the joint limits) with zero velocity and zero
    /// command, and restarts the clock. Fails if `q` has the wrong length or is not finite.
    pub fn reset(&mut self, q: &[f64]) -> Result<()> {
        self.model.check_joint_vector("initial configuration", q)?;
        let limits: Vec<_> = self.model.limits().copied().collect();
        let (dof_index, axes) = (self.dof_index.clone(), self.robot.dof_axis.clone());
        let mb = self.multibody_mut()?;
        for (d, &(link, idx)) in dof_index.iter().enumerate() {
            let target = limits[d].clamp_position(q[d]) as f32;
            let l = mb.link_mut(link).ok_or_else(lost)?;
            let current = l.joint.coords()[axes[d] as usize];
            l.joint.apply_displacement(&[target - current]);
            mb.generalized_velocity_mut()[idx] = 0.0;
        }
        self.command.fill(0.0);
        for (r, (&qi, lim)) in self
            .reference
            .iter_mut()
            .zip(q.iter().zip(self.model.limits()))
        {
            *r = lim.clamp_position(qi);
        }
        self.q_scratch.copy_from_slice(&self.reference);
        self.write_motors();
        let (mb, _) = self
            .multibody_joints
            .get_mut(self.robot.dof_joint[0])
            .ok_or_else(lost)?;
        mb.forward_kinematics(&self.bodies, false);
        mb.update_rigid_bodies(&mut self.bodies, true);
        self.time = 0.0;
        self.settle();
        Ok(())
    }

    /// Sets the joint-velocity command (rad/s, model order) used by the motors until the
    /// next call. Each entry is clamped to the joint's velocity limit. Fails on a wrong
    /// length or a non-finite value, leaving the previous command in place.
    pub fn apply(&mut self, qdot: &[f64]) -> Result<()> {
        self.model
            .check_joint_vector("joint velocity command", qdot)?;
        for ((c, &v), lim) in self.command.iter_mut().zip(qdot).zip(self.model.limits()) {
            *c = v.clamp(-lim.velocity, lim.velocity);
        }
        Ok(())
    }

    /// The command in force after clamping (rad/s).
    pub fn command(&self) -> &[f64] {
        &self.command
    }

    /// Advances one control step: `substeps` physics steps of `dt`. Fails if Rapier
    /// quarantined a body because its state became non-finite.
    pub fn step(&mut self) -> Result<()> {
        for _ in 0..self.config.substeps {
            self.write_motors();
            self.physics_step(&self.params.clone());
            self.advance_reference();
        }
        self.time += self.config.control_dt();
        if !self.pipeline.quarantine().is_empty() {
            return Err(Error::Sim(format!(
                "the physics state became non-finite at t = {:.3} s (Rapier quarantined {} bodies); check masses, inertias and commands",
                self.time,
                self.pipeline.quarantine().bodies().len()
            )));
        }
        Ok(())
    }

    /// Reads joint positions (rad or m) and velocities (rad/s or m/s) from Rapier.
    pub fn observe(&self, q: &mut [f64], qd: &mut [f64]) -> Result<()> {
        let n = self.model.dof();
        if q.len() != n || qd.len() != n {
            return Err(Error::Dimension {
                what: "observation buffer".into(),
                got: q.len().min(qd.len()),
                expected: n,
            });
        }
        let (mb, _) = self
            .multibody_joints
            .get(self.robot.dof_joint[0])
            .ok_or_else(lost)?;
        let v = mb.generalized_velocity();
        for (d, &(_, idx)) in self.dof_index.iter().enumerate() {
            qd[d] = v[idx] as f64;
        }
        self.read_positions(q);
        Ok(())
    }

    /// World pose of a link frame as Rapier has it (f32 precision).
    pub fn link_pose(&self, link: LinkId) -> Result<Isometry3<f64>> {
        let (body, offset) =
            self.robot
                .link_body
                .get(link.0)
                .ok_or_else(|| Error::InvalidValue {
                    what: "link id".into(),
                    why: format!(
                        "{} is out of range; the robot has {} links",
                        link.0,
                        self.model.links().len()
                    ),
                })?;
        let pose = self.bodies.get(*body).ok_or_else(lost)?.position();
        let iso: Isometry3<f32> = (*pose).into();
        Ok(iso.cast::<f64>() * offset)
    }

    /// Adds a scene object. A colliding object becomes a static collider the robot can
    /// touch; a non-colliding one (a target marker) exists only for viewers. Ids must be
    /// unique.
    pub fn add_object(&mut self, object: SceneObject) -> Result<()> {
        if self.scene.iter().any(|(o, _)| o.id == object.id) {
            return Err(Error::InvalidValue {
                what: "scene object id".into(),
                why: format!("'{}' is already used", object.id),
            });
        }
        let handle = if object.collides {
            let (builder, frame) = rapier_robot::collider_for(
                &object.geometry,
                &format!("scene object '{}'", object.id),
            )?;
            Some(
                self.colliders.insert(
                    builder
                        .position(rapier_robot::pose32(&object.pose) * frame)
                        .collision_groups(InteractionGroups::new(
                            SCENE_GROUP,
                            Group::ALL,
                            InteractionTestMode::And,
                        ))
                        .user_data(SCENE_TAG | self.scene.len() as u128),
                ),
            )
        } else {
            None
        };
        self.scene.push((object, handle));
        Ok(())
    }

    /// Adds `object`, or, if an object with its id exists, moves that one to its pose.
    pub fn place(&mut self, object: SceneObject) -> Result<()> {
        if self.scene.iter().any(|(o, _)| o.id == object.id) {
            self.set_object_pose(&object.id, object.pose)
        } else {
            self.add_object(object)
        }
    }

    /// Moves a scene object (and its collider) to a new world pose.
    pub fn set_object_pose(&mut self, id: &str, pose: Isometry3<f64>) -> Result<()> {
        let valid = join_names(self.scene.iter().map(|(o, _)| o.id.as_str()));
        let (object, handle) =
            self.scene
                .iter_mut()
                .find(|(o, _)| o.id == id)
                .ok_or_else(|| Error::UnknownName {
                    kind: "scene object",
                    name: id.to_string(),
                    valid,
                })?;
        object.pose = pose;
        if let Some(c) = handle.and_then(|h| self.colliders.get_mut(h)) {
            c.set_position(rapier_robot::pose32(&pose));
        }
        Ok(())
    }

    /// The scene objects, in the order they were added.
    pub fn objects(&self) -> impl Iterator<Item = &SceneObject> {
        self.scene.iter().map(|(o, _)| o)
    }

    /// Robot contacts after the last physics step.
    pub fn contacts(&self) -> ContactSummary {
        let mut summary = ContactSummary::default();
        let inv_dt = 1.0 / self.config.dt;
        for pair in self.narrow_phase.contact_pairs() {
            if !pair.has_any_active_contact() {
                continue;
            }
            let tag = |h| self.colliders.get(h).map_or(0, |c| c.user_data >> 64 << 64);
            let (a, b) = (tag(pair.collider1), tag(pair.collider2));
            let robot_scene =
                (a == ROBOT_TAG && b == SCENE_TAG) || (a == SCENE_TAG && b == ROBOT_TAG);
            if robot_scene {
                summary.robot_scene_pairs += 1;
                summary.robot_scene_force += pair.total_impulse().length() as f64 * inv_dt;
            } else if a == ROBOT_TAG && b == ROBOT_TAG {
                summary.self_pairs += 1;
            } else {
                continue;
            }
            for m in pair.manifolds() {
                for p in &m.points {
                    summary.max_penetration = summary.max_penetration.max(-(p.dist as f64));
                }
            }
        }
        summary
    }

    /// q_ref ← clamp(q_ref + q̇_cmd dt) into the joint limits and within
    /// [`MAX_REFERENCE_LEAD`] of the measured q (anti-windup when blocked by contact).
    fn advance_reference(&mut self) {
        let mut q = std::mem::take(&mut self.q_scratch);
        self.read_positions(&mut q);
        let dt = self.config.dt;
        for (((r, &c), &qi), lim) in self
            .reference
            .iter_mut()
            .zip(&self.command)
            .zip(&q)
            .zip(self.model.limits())
        {
            *r = lim.clamp_position(
                (*r + c * dt).clamp(qi - MAX_REFERENCE_LEAD, qi + MAX_REFERENCE_LEAD),
            );
        }
        self.q_scratch = q;
    }

    fn read_positions(&self, q: &mut [f64]) {
        let Some((mb, _)) = self.multibody_joints.get(self.robot.dof_joint[0]) else {
            return;
        };
        for ((qi, &(link, _)), axis) in q.iter_mut().zip(&self.dof_index).zip(&self.robot.dof_axis)
        {
            if let Some(l) = mb.link(link) {
                *qi = l.joint.coords()[*axis as usize] as f64;
            }
        }
    }

    /// Sets each motor to track (q_ref, v): force-based, damping `motor_factor`,
    /// stiffness chosen so that a position error decays at `drift_correction` 1/s. Near
    /// a limit the speed toward it is capped at distance / `limit_approach_time`, so
    /// joints brake before their stops instead of hitting them at full speed.
    fn write_motors(&mut self) {
        let (dt, damping) = (self.config.dt, self.config.motor_factor);
        let rate = self.config.drift_correction.min(0.5 / dt);
        let stiffness = (rate * damping / (1.0 - rate * dt)) as f32;
        let approach = self.config.limit_approach_time;
        let Some((mb, _)) = self.multibody_joints.get_mut(self.robot.dof_joint[0]) else {
            return;
        };
        for (d, lim) in self.model.limits().enumerate() {
            let q = self.q_scratch[d];
            let v = self.command[d].clamp(
                ((lim.lower - q) / approach).min(0.0),
                ((lim.upper - q) / approach).max(0.0),
            );
            if let Some(l) = mb.link_mut(self.dof_index[d].0) {
                l.joint.data.set_motor(
                    self.robot.dof_axis[d],
                    self.reference[d] as f32,
                    v as f32,
                    stiffness,
                    damping as f32,
                );
            }
        }
    }

    fn settle(&mut self) {
        let params = IntegrationParameters {
            dt: 0.0,
            ..self.params
        };
        self.physics_step(&params);
    }

    fn physics_step(&mut self, params: &IntegrationParameters) {
        self.pipeline.step(
            Vector::new(0.0, 0.0, self.config.gravity_z as f32),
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

    fn multibody_mut(&mut self) -> Result<&mut Multibody> {
        self.multibody_joints
            .get_mut(self.robot.dof_joint[0])
            .map(|(mb, _)| mb)
            .ok_or_else(lost)
    }
}

/// Largest lead of the position reference over the measured joint position (rad).
const MAX_REFERENCE_LEAD: f64 = 0.05;

fn lost() -> Error {
    Error::Sim("the robot's multibody is missing from the Rapier world".into())
}

fn check_config(c: &SimConfig) -> Result<()> {
    let positive = |x: f64| x.is_finite() && x > 0.0;
    let non_negative = |x: f64| x.is_finite() && x >= 0.0;
    let checks = [
        ("dt", positive(c.dt) && c.dt <= 0.1, "must be in (0, 0.1] s"),
        ("substeps", c.substeps >= 1, "must be at least 1"),
        (
            "solver_iterations",
            c.solver_iterations >= 1,
            "must be at least 1",
        ),
        (
            "pgs_iterations",
            c.pgs_iterations >= 1,
            "must be at least 1",
        ),
        (
            "motor_factor",
            positive(c.motor_factor),
            "must be finite and > 0",
        ),
        (
            "drift_correction",
            non_negative(c.drift_correction),
            "must be finite and ≥ 0 (1/s)",
        ),
        (
            "limit_approach_time",
            c.limit_approach_time.is_finite() && c.limit_approach_time >= c.dt,
            "must be finite and ≥ dt (s)",
        ),
        (
            "armature",
            non_negative(c.armature),
            "must be finite and ≥ 0 (kg·m²)",
        ),
        (
            "gravity_z",
            c.gravity_z.is_finite(),
            "must be finite (m/s²)",
        ),
    ];
    match checks.iter().find(|(_, ok, _)| !ok) {
        Some((what, _, why)) => Err(Error::InvalidValue {
            what: format!("sim config {what}"),
            why: (*why).into(),
        }),
        None => Ok(()),
    }
}
