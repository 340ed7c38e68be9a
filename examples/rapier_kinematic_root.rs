//! A minimal reproduction, for Rapier's issue tracker, of why `SimConfig::split_branches`
//! roots a split-off branch on a *fixed* body it moves after each step rather than on a
//! kinematic one: in Rapier 0.36.1 a multibody whose root is `kinematic_position_based`
//! moves its joints twice as far per step as its generalized velocity says. One revolute
//! joint with a velocity motor at 1 rad/s, no gravity, 100 steps of 0.01 s, once on a
//! fixed root and once on a kinematic root that stays put. It prints
//!
//! ```text
//!   fixed root      angle 1.000 rad, reported velocity 1.000 rad/s
//!   kinematic root  angle 2.000 rad, reported velocity 1.000 rad/s
//! ```
//!
//! `cargo run --release --example rapier_kinematic_root`

use rapier3d::prelude::*;

/// (joint angle after 1 s in rad, reported joint velocity in rad/s).
fn spin(root: RigidBodyBuilder) -> (f32, f32) {
    let mut bodies = RigidBodySet::new();
    let mut colliders = ColliderSet::new();
    let mut multibody_joints = MultibodyJointSet::new();
    let base = bodies.insert(root);
    let arm = bodies.insert(RigidBodyBuilder::dynamic().translation(Vector::new(0.5, 0.0, 0.0)));
    colliders.insert_with_parent(ColliderBuilder::cuboid(0.25, 0.05, 0.05).density(1.0), arm, &mut bodies);
    let hinge = RevoluteJointBuilder::new(Vector::Z)
        .local_anchor2(Vector::new(-0.5, 0.0, 0.0))
        .motor_model(MotorModel::ForceBased)
        .motor_velocity(1.0, 1e4)
        .motor_max_force(1e6);
    let Some(joint) = multibody_joints.insert(base, arm, hinge, true) else {
        return (f32::NAN, f32::NAN);
    };
    let params = IntegrationParameters { dt: 0.01, ..IntegrationParameters::default() };
    let (mut pipeline, mut islands, mut broad_phase, mut narrow_phase) =
        (PhysicsPipeline::new(), IslandManager::new(), BroadPhaseBvh::new(), NarrowPhase::new());
    let (mut impulse_joints, mut soft_bodies, mut ccd) = (ImpulseJointSet::new(), SoftBodySet::new(), CCDSolver::new());
    for _ in 0..100 {
        pipeline.step(
            Vector::ZERO,
            &params,
            &mut islands,
            &mut broad_phase,
            &mut narrow_phase,
            &mut bodies,
            &mut colliders,
            &mut impulse_joints,
            &mut multibody_joints,
            &mut soft_bodies,
            &mut ccd,
            &(),
            &(),
        );
    }
    let Some((multibody, link)) = multibody_joints.get(joint) else {
        return (f32::NAN, f32::NAN);
    };
    let angle = multibody.link(link).map_or(f32::NAN, |l| l.joint.coords()[JointAxis::AngX as usize]);
    let velocity = multibody.generalized_velocity().iter().next_back().copied().unwrap_or(f32::NAN);
    (angle, velocity)
}

fn main() {
    println!("velocity motor at 1 rad/s for 1 s (expected: angle 1 rad, velocity 1 rad/s)");
    for (name, root) in
        [("fixed root", RigidBodyBuilder::fixed()), ("kinematic root", RigidBodyBuilder::kinematic_position_based())]
    {
        let (angle, velocity) = spin(root);
        println!("  {name:<15} angle {angle:.3} rad, reported velocity {velocity:.3} rad/s");
    }
}
