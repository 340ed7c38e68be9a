//! Rapier's two ways of joining a robot's links, measured on the humanoid: one
//! reduced-coordinate multibody (what reachlab simulates) against rigid bodies held
//! together by impulse joints (Rapier's maximal-coordinate joints, solved with the
//! contacts). Both get the same bodies (the URDF's inertials, fixed joints merged), the
//! same joints and limits, the same velocity motors (damping
//! `SimConfig::motor_factor` = 1e5, force capped at the URDF effort), gravity, no
//! colliders, and reachlab's solver settings at its default dt of 0.02 s (one solver
//! iteration of 16 PGS and 4 stabilisation sweeps); the multibody keeps its armature.
//! Each chain runs once with force-based motors (reachlab's) and once with Rapier's
//! default, acceleration-based ones (the damping scaled by the joint's effective mass).
//!
//! Each chain runs the probe of `reachlab::sim::velocity_tracking_error` for 6 s (every
//! joint on a sinusoid from the middle of its range), then drives every joint at its
//! velocity limit into its upper and then its lower stop, 3 s each. It prints µs per
//! physics step (the median of 5 runs), the velocity tracking error (RMS of achieved −
//! commanded over the RMS of the command, each joint's rate its angle's change over
//! the step, read from the bodies), the worst
//! limit overshoot (rad) and how far the joints come apart: the worst distance between
//! a joint's two anchors (mm) and the worst twist about the axes it locks (rad); a
//! multibody has neither, by construction.
//!
//! `cargo run --release --example rapier_joint_chains`

use nalgebra::Isometry3;
use rapier3d::glamx::{Mat3, Quat, Vec3};
use rapier3d::prelude::*;
use reachlab::model::{JointKind, LinkId, RobotModel, pose32};
use std::time::Instant;

/// Physics step (s): reachlab's default control period, one step per period.
const DT: f32 = 0.02;
/// Motor damping (N·m·s/rad): `SimConfig::motor_factor`.
const MOTOR_DAMPING: f32 = 1e5;
/// Multibody armature (kg·m²): `SimConfig::armature`.
const ARMATURE: f32 = 0.01;

/// One way of simulating the chain.
struct Variant {
    name: &'static str,
    /// Impulse joints instead of one multibody.
    impulse: bool,
    motor: MotorModel,
    /// Rapier's `num_solver_iterations` (substeps of the constraint solver).
    solver_iterations: usize,
}

/// A joint of the chain, whichever set holds it.
#[derive(Clone, Copy)]
enum Handle {
    Multibody(MultibodyJointHandle),
    Impulse(ImpulseJointHandle),
}

/// One degree of freedom: its joint and the two bodies and frames it joins (the frames'
/// x axis is the joint axis).
struct Dof {
    handle: Handle,
    bodies: [RigidBodyHandle; 2],
    frames: [Pose; 2],
}

struct Chain {
    bodies: RigidBodySet,
    colliders: ColliderSet,
    impulse_joints: ImpulseJointSet,
    multibody_joints: MultibodyJointSet,
    pipeline: PhysicsPipeline,
    islands: IslandManager,
    broad_phase: BroadPhaseBvh,
    narrow_phase: NarrowPhase,
    params: IntegrationParameters,
    dofs: Vec<Dof>,
}

impl Chain {
    /// The humanoid at `q`, joined and solved as `variant` says.
    fn new(model: &RobotModel, q: &[f64], variant: &Variant) -> Option<Self> {
        let links = model.links();
        let poses = model.link_poses(q).ok()?;
        let mut owner = vec![0usize; links.len()]; // the link whose body carries each link
        let mut offset = vec![Isometry3::identity(); links.len()];
        for (li, link) in links.iter().enumerate().skip(1) {
            let joint = &model.joints()[link.parent_joint?];
            if joint.kind.is_moving() {
                owner[li] = li;
            } else {
                (owner[li], offset[li]) = (owner[joint.parent.0], offset[joint.parent.0] * joint.origin);
            }
        }
        let mut mass = vec![MassProperties::default(); links.len()];
        for (li, link) in links.iter().enumerate() {
            let i = &link.inertial;
            let (c, tensor) = (i.com.cast::<f32>(), Mat3::from_cols_slice(i.inertia.cast::<f32>().as_slice()));
            mass[owner[li]] += MassProperties::with_inertia_matrix(Vec3::new(c.x, c.y, c.z), i.mass as f32, tensor)
                .transform_by(&pose32(&offset[li]));
        }
        let mut bodies = RigidBodySet::new();
        let mut handles = vec![RigidBodyHandle::invalid(); links.len()];
        for li in (0..links.len()).filter(|&li| owner[li] == li) {
            let builder = if li == 0 { RigidBodyBuilder::fixed() } else { RigidBodyBuilder::dynamic() };
            let pose = pose32(poses.get(LinkId(li)));
            handles[li] = bodies.insert(builder.pose(pose).can_sleep(false).additional_mass_properties(mass[li]));
        }
        let (mut impulse_joints, mut multibody_joints) = (ImpulseJointSet::new(), MultibodyJointSet::new());
        let mut dofs = Vec::new();
        for joint in model.joints().iter().filter(|j| j.kind.is_moving()) {
            let a = joint.axis.cast::<f32>();
            let align = Quat::from_rotation_arc(Vec3::X, Vec3::new(a.x, a.y, a.z).normalize());
            let frame1 = pose32(&(offset[joint.parent.0] * joint.origin)) * Pose::from_rotation(align);
            let frame2 = Pose::from_rotation(align);
            let axis = JointAxis::AngX; // the humanoid's joints all turn
            let mut builder = GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES)
                .local_frame1(frame1)
                .local_frame2(frame2)
                .motor_model(axis, variant.motor)
                .motor_velocity(axis, 0.0, MOTOR_DAMPING)
                .motor_max_force(axis, joint.limits.effort as f32)
                .contacts_enabled(false);
            if joint.kind != JointKind::Continuous {
                builder = builder.limits(axis, [joint.limits.lower as f32, joint.limits.upper as f32]);
            }
            let pair = [handles[owner[joint.parent.0]], handles[joint.child.0]];
            let handle = if variant.impulse {
                Handle::Impulse(impulse_joints.insert(pair[0], pair[1], builder.build(), true))
            } else {
                Handle::Multibody(multibody_joints.insert(pair[0], pair[1], builder.build(), true)?)
            };
            dofs.push(Dof { handle, bodies: pair, frames: [frame1, frame2] });
        }
        let params = IntegrationParameters {
            dt: DT,
            num_solver_iterations: variant.solver_iterations,
            num_internal_pgs_iterations: 16,
            num_internal_stabilization_iterations: 4,
            ..IntegrationParameters::default()
        };
        let mut chain = Chain {
            bodies,
            colliders: ColliderSet::new(),
            impulse_joints,
            multibody_joints,
            pipeline: PhysicsPipeline::new(),
            islands: IslandManager::new(),
            broad_phase: BroadPhaseBvh::new(),
            narrow_phase: NarrowPhase::new(),
            params,
            dofs,
        };
        chain.step(0.0); // applies the mass properties, as reachlab's World does
        if let Some(Handle::Multibody(root)) = chain.dofs.first().map(|d| d.handle) {
            // A multibody starts at q = 0: move its joints to q, then its bodies.
            for (dof, &target) in chain.dofs.iter().zip(q) {
                let Handle::Multibody(h) = dof.handle else { continue };
                let (mb, link) = chain.multibody_joints.get_mut(h)?;
                let l = mb.link_mut(link)?;
                let current = l.joint.coords()[JointAxis::AngX as usize];
                l.joint.apply_displacement(&[target as f32 - current]);
            }
            let (mb, _) = chain.multibody_joints.get_mut(root)?;
            mb.armature_mut().fill(ARMATURE);
            mb.forward_kinematics(&chain.bodies, false);
            mb.update_rigid_bodies(&mut chain.bodies, true);
        }
        Some(chain)
    }

    fn step(&mut self, dt: f32) {
        let params = IntegrationParameters { dt, ..self.params };
        self.pipeline.step(
            Vector::new(0.0, 0.0, -9.81),
            &params,
            &mut self.islands,
            &mut self.broad_phase,
            &mut self.narrow_phase,
            &mut self.bodies,
            &mut self.colliders,
            &mut self.impulse_joints,
            &mut self.multibody_joints,
            &mut SoftBodySet::new(),
            &mut CCDSolver::new(),
            &(),
            &(),
        );
    }

    fn set_velocity(&mut self, d: usize, v: f32) {
        let data = match self.dofs[d].handle {
            Handle::Impulse(h) => self.impulse_joints.get_mut(h, false).map(|j| &mut j.data),
            Handle::Multibody(h) => {
                self.multibody_joints.get_mut(h).and_then(|(mb, link)| mb.link_mut(link)).map(|l| &mut l.joint.data)
            }
        };
        if let Some(data) = data {
            data.set_motor_velocity(JointAxis::AngX, v, MOTOR_DAMPING);
        }
    }

    /// Joint d's angle (rad), its anchors' separation (m) and its twist about the axes it
    /// locks (rad), from its bodies.
    fn read(&self, d: usize) -> (f32, f32, f32) {
        let dof = &self.dofs[d];
        let (Some(b1), Some(b2)) = (self.bodies.get(dof.bodies[0]), self.bodies.get(dof.bodies[1])) else {
            return (f32::NAN, f32::NAN, f32::NAN);
        };
        let (f1, f2) = (*b1.position() * dof.frames[0], *b2.position() * dof.frames[1]);
        let relative = f1.inverse() * f2;
        let angle = 2.0 * relative.rotation.x.atan2(relative.rotation.w);
        let angle = (angle + std::f32::consts::PI).rem_euclid(std::f32::consts::TAU) - std::f32::consts::PI;
        let twist = 2.0 * relative.rotation.y.hypot(relative.rotation.z).min(1.0).asin();
        (angle, (f1.translation - f2.translation).length(), twist)
    }
}

/// What one run measured.
struct Figures {
    us_per_step: f64,
    tracking: f64,
    overshoot_rad: f64,
    separation_mm: f64,
    twist_rad: f64,
}

fn run(model: &RobotModel, variant: &Variant) -> Option<Figures> {
    let mut chain = Chain::new(model, &model.mid_configuration(), variant)?;
    let limits: Vec<_> = model.limits().copied().collect();
    let (mut err2, mut cmd2, mut overshoot, mut separation, mut twist) = (0.0f64, 0.0, 0.0, 0.0, 0.0);
    let mut command = vec![0.0f64; limits.len()];
    let mut previous: Vec<f32> = (0..limits.len()).map(|d| chain.read(d).0).collect();
    let start = Instant::now();
    let tracking_steps = (6.0 / DT) as usize;
    let stop_steps = (3.0 / DT) as usize;
    for k in 0..tracking_steps + 2 * stop_steps {
        let t = k as f64 * DT as f64;
        for (i, (c, lim)) in command.iter_mut().zip(&limits).enumerate() {
            *c = if k < tracking_steps {
                let w = 2.0 * std::f64::consts::PI * (0.3 + 0.1 * i as f64);
                (0.25 * (lim.upper - lim.lower) * w).min(0.5 * lim.velocity) * (w * t).cos()
            } else if k < tracking_steps + stop_steps {
                lim.velocity
            } else {
                -lim.velocity
            };
        }
        for (d, &c) in command.iter().enumerate() {
            chain.set_velocity(d, c as f32);
        }
        chain.step(DT);
        for (d, (&c, lim)) in command.iter().zip(&limits).enumerate() {
            let (angle, gap, off_axis) = chain.read(d);
            // The rate over the step: Rapier leaves a multibody's body velocities a
            // step behind its generalized ones, so both chains are read from positions.
            let rate = (angle - previous[d]) as f64 / DT as f64;
            previous[d] = angle;
            if k < tracking_steps {
                err2 += (rate - c).powi(2);
                cmd2 += c.powi(2);
            }
            overshoot = overshoot.max(lim.violation(angle as f64));
            separation = separation.max(gap as f64);
            twist = twist.max(off_axis as f64);
        }
    }
    let us_per_step = start.elapsed().as_secs_f64() * 1e6 / (tracking_steps + 2 * stop_steps) as f64;
    Some(Figures {
        us_per_step,
        tracking: (err2 / cmd2).sqrt(),
        overshoot_rad: overshoot,
        separation_mm: separation * 1e3,
        twist_rad: twist,
    })
}

fn main() {
    let Ok(model) = RobotModel::humanoid() else {
        eprintln!("the humanoid did not load");
        std::process::exit(1);
    };
    println!("humanoid, {} DoF, dt {DT} s, 6 s of sinusoids then 6 s against the stops", model.dof());
    println!("chain, motors                     µs/step  tracking RMS  overshoot (rad)  separation (mm)  twist (rad)");
    let variant = |name, impulse, motor, solver_iterations| Variant { name, impulse, motor, solver_iterations };
    let (force, acceleration) = (MotorModel::ForceBased, MotorModel::AccelerationBased);
    let variants = [
        variant("multibody, force-based", false, force, 1),
        variant("multibody, acceleration-based", false, acceleration, 1),
        variant("impulse joints, force-based", true, force, 1),
        variant("impulse joints, accel.-based", true, acceleration, 1),
        variant("impulse joints, 4 iterations", true, force, 4),
        variant("impulse joints, 16 iterations", true, force, 16),
    ];
    for v in &variants {
        let name = v.name;
        let mut runs: Vec<Figures> = (0..5).filter_map(|_| run(&model, v)).collect();
        runs.sort_by(|a, b| a.us_per_step.total_cmp(&b.us_per_step));
        let Some(f) = runs.get(runs.len() / 2) else {
            eprintln!("Rapier refused the {name} chain");
            std::process::exit(1);
        };
        println!(
            "{name:<31} {:>7.1}  {:>11.2} %  {:>15.2e}  {:>15.3}  {:>11.2e}",
            f.us_per_step,
            100.0 * f.tracking,
            f.overshoot_rad,
            f.separation_mm,
            f.twist_rad
        );
    }
}
