//! The controller suite: objective Jacobians against finite differences, null-space and
//! priority invariants (proptest), singular behaviour of pinv against DLS, and every
//! controller on seeded reach episodes in the simulator.

use nalgebra::{DMatrix, UnitQuaternion, Vector3};
use proptest::prelude::*;
use reachlab::RobotModel;
use reachlab::controllers::{
    ControlInput, ControlStatus, Controller, Dls, Gaze, HandPose, HandPosition, JointLimits, Objective, Pinv, Posture,
    Priority, make_controller,
};
use reachlab::engine::{Engine, run_episode};
use reachlab::ik::DampedInverse;
use reachlab::model::LinkPoses;
use reachlab::scene::Goal;
use reachlab::sim::{Sim, SimConfig};
use reachlab::tasks::make_task;

fn humanoid() -> RobotModel {
    RobotModel::humanoid().unwrap()
}

/// A configuration inside the limits from numbers in [0, 1].
fn config(model: &RobotModel, unit: &[f64]) -> Vec<f64> {
    model.limits().zip(unit).map(|(l, u)| l.lower + u * (l.upper - l.lower)).collect()
}

fn poses(model: &RobotModel, q: &[f64]) -> LinkPoses {
    let mut p = model.new_link_poses();
    model.forward_kinematics(q, &mut p).unwrap();
    p
}

/// e(q) of an objective.
fn error_at(objective: &mut dyn Objective, model: &RobotModel, q: &[f64], goal: &Goal) -> Vec<f64> {
    let p = poses(model, q);
    let qd = vec![0.0; q.len()];
    let input = ControlInput::kinematic(model, q, &qd, &p, goal, 0.02);
    let mut e = vec![0.0; objective.dim()];
    let mut j = DMatrix::zeros(objective.dim(), q.len());
    assert!(objective.evaluate(&input, &mut e, &mut j), "{} not evaluable", objective.name());
    e
}

/// Largest |J + ∂e/∂q| (the sign convention is ė = −J q̇), ∂e/∂q by central differences.
fn jacobian_gap(objective: &mut dyn Objective, model: &RobotModel, q: &[f64], goal: &Goal) -> f64 {
    let p = poses(model, q);
    let qd = vec![0.0; q.len()];
    let input = ControlInput::kinematic(model, q, &qd, &p, goal, 0.02);
    let (k, n) = (objective.dim(), q.len());
    let mut e = vec![0.0; k];
    let mut j = DMatrix::zeros(k, n);
    assert!(objective.evaluate(&input, &mut e, &mut j));
    let h = 1e-6;
    let mut worst: f64 = 0.0;
    for c in 0..n {
        let (mut qp, mut qm) = (q.to_vec(), q.to_vec());
        qp[c] += h;
        qm[c] -= h;
        let (ep, em) = (error_at(objective, model, &qp, goal), error_at(objective, model, &qm, goal));
        for r in 0..k {
            worst = worst.max((j[(r, c)] + (ep[r] - em[r]) / (2.0 * h)).abs());
        }
    }
    worst
}

#[test]
fn every_objective_jacobian_matches_finite_differences() {
    let model = humanoid();
    let mut state = 0.37f64;
    let mut next = || {
        state = (state * 997.0 + 0.123).fract();
        state
    };
    for _ in 0..10 {
        let unit: Vec<f64> = (0..model.dof()).map(|_| 0.1 + 0.8 * next()).collect();
        let q = config(&model, &unit);
        let p = poses(&model, &q);
        let hand = p.get(model.link_id("hand").unwrap());
        let gaze = p.get(model.link_id("gaze").unwrap());
        let goal = Goal {
            hand_position: Some(hand.translation.vector + Vector3::new(0.1, -0.05, 0.08)),
            // The angle-axis error's derivative is J_ω only near zero error: stay within 1e-4 rad.
            hand_orientation: Some(UnitQuaternion::from_scaled_axis(Vector3::new(1e-4, 0.0, 0.0)) * hand.rotation),
            gaze_point: Some(gaze.translation.vector + gaze.rotation * Vector3::new(0.6, 0.1, -0.2)),
            ..Goal::default()
        };
        let mut objectives: Vec<(Box<dyn Objective>, f64)> = vec![
            (Box::new(HandPosition::new(&model, "hand").unwrap()), 1e-7),
            (Box::new(HandPose::new(&model, "hand").unwrap()), 1e-4),
            (Box::new(Gaze::new(&model, "gaze").unwrap()), 1e-7),
            (Box::new(Posture::new(model.roles().rest.clone()).with_weights(vec![0.5; 13])), 1e-7),
            (Box::new(JointLimits::new(&model, 0.3)), 1e-7),
        ];
        for (objective, tolerance) in objectives.iter_mut() {
            let gap = jacobian_gap(objective.as_mut(), &model, &q, &goal);
            assert!(gap < *tolerance, "{}: |J + ∂e/∂q| = {gap:e}", objective.name());
        }
        // The gaze error is the angle, also for targets to the side of and behind the camera.
        for direction in [Vector3::new(0.1, 0.9, 0.2), Vector3::new(-0.8, 0.3, -0.2)] {
            let behind = Goal { gaze_point: Some(gaze.translation.vector + gaze.rotation * direction), ..goal.clone() };
            let mut g = Gaze::new(&model, "gaze").unwrap();
            let gap = jacobian_gap(&mut g, &model, &q, &behind);
            assert!(gap < 1e-6, "gaze toward {direction:?}: |J + ∂e/∂q| = {gap:e}");
            let e = error_at(&mut g, &model, &q, &behind);
            let angle = direction.normalize().x.acos();
            assert!(((e[0] * e[0] + e[1] * e[1]).sqrt() - angle).abs() < 1e-9, "‖e‖ is not the gaze angle");
        }
    }
}

fn hand_jacobian(model: &RobotModel, q: &[f64]) -> DMatrix<f64> {
    let j = model.jacobian(q, model.link_id("hand").unwrap(), &Vector3::zeros()).unwrap();
    j.rows(0, 3).into_owned()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn null_space_projectors_annihilate_the_task(unit in proptest::collection::vec(0.05f64..0.95, 13)) {
        let model = humanoid();
        let q = config(&model, &unit);
        let j = hand_jacobian(&model, &q);
        let mut inverse = DampedInverse::new(3, 13);
        prop_assume!(inverse.factor(&j, 3, 0.0));
        let mut n = DMatrix::zeros(13, 13);
        inverse.projector(&j, &mut n);
        prop_assert!((&j * &n).abs().max() < 1e-9, "|J N| = {}", (&j * &n).abs().max());
        prop_assert!((&n * &n - &n).abs().max() < 1e-9, "N is not idempotent");
    }

    #[test]
    fn the_sharp_filter_divides_each_singular_direction_by_its_cubic_gain(
        unit in proptest::collection::vec(0.05f64..0.95, 13),
        lambda in 0.005f64..0.2,
    ) {
        let model = humanoid();
        let q = config(&model, &unit);
        let j = hand_jacobian(&model, &q);
        let v = [0.3, -0.2, 0.1];
        let mut inverse = DampedInverse::new(3, 13);
        prop_assert!(inverse.factor_sharp(&j, 3, lambda));
        let mut out = vec![0.0; 13];
        prop_assert!(inverse.apply(&j, &v, &mut out));
        // Σ σ³/(σ⁴ + λ⁴) (uᵢ·v) vᵢ from the SVD J = U Σ Vᵀ.
        let svd = j.clone().svd(true, true);
        let (u, vt) = (svd.u.unwrap(), svd.v_t.unwrap());
        let mut expected = nalgebra::DVector::zeros(13);
        for (i, &sigma) in svd.singular_values.iter().enumerate() {
            let along: f64 = (0..3).map(|r| u[(r, i)] * v[r]).sum();
            expected += vt.row(i).transpose() * (sigma.powi(3) / (sigma.powi(4) + lambda.powi(4)) * along);
        }
        let gap = out.iter().zip(expected.iter()).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        prop_assert!(gap < 1e-9 * (1.0 + expected.norm()), "sharp J* v off the SVD's by {gap:e}");
        // Its projector annihilates J up to the filter: J N = J − J J* J.
        let mut n = DMatrix::zeros(13, 13);
        prop_assert!(inverse.projector(&j, &mut n));
        let jn = &j * &n;
        let mut direct = j.clone();
        for (i, &sigma) in svd.singular_values.iter().enumerate() {
            let keep = sigma.powi(4) / (sigma.powi(4) + lambda.powi(4));
            direct -= u.column(i) * vt.row(i) * (sigma * keep);
        }
        prop_assert!((&jn - &direct).abs().max() < 1e-9, "J N is not J − J J* J");
    }

    #[test]
    fn a_null_space_posture_step_lowers_the_cost_and_leaves_the_hand_still(unit in proptest::collection::vec(0.05f64..0.95, 13)) {
        let model = humanoid();
        let q = config(&model, &unit);
        let posture = Posture::new(model.roles().rest.clone());
        let j = hand_jacobian(&model, &q);
        let mut inverse = DampedInverse::new(3, 13);
        prop_assume!(inverse.factor(&j, 3, 0.0));
        let mut n = DMatrix::zeros(13, 13);
        inverse.projector(&j, &mut n);
        let e = nalgebra::DVector::from_iterator(13, posture.rest().iter().zip(&q).map(|(r, qi)| r - qi));
        let step = &n * &e;
        prop_assert!((&j * &step).norm() < 1e-9 * (1.0 + step.norm()));
        let eps = 1e-3;
        let moved: Vec<f64> = q.iter().zip(step.iter()).map(|(a, b)| a + eps * b).collect();
        prop_assert!(posture.cost(&moved) <= posture.cost(&q) + 1e-15);
    }

    #[test]
    fn lower_priority_levels_never_disturb_higher_ones(unit in proptest::collection::vec(0.1f64..0.9, 13)) {
        let model = humanoid();
        let q = config(&model, &unit);
        let p = poses(&model, &q);
        let hand = p.get(model.link_id("hand").unwrap()).translation.vector;
        let gaze = p.get(model.link_id("gaze").unwrap());
        let goal = Goal {
            hand_position: Some(hand + Vector3::new(0.05, 0.02, -0.03)),
            gaze_point: Some(gaze.translation.vector + gaze.rotation * Vector3::new(0.5, 0.1, -0.1)),
            ..Goal::default()
        };
        let qd = vec![0.0; 13];
        let input = ControlInput::kinematic(&model, &q, &qd, &p, &goal, 0.02);
        let mut priority = Priority::default_stack(&model).unwrap();
        let mut with = [vec![0.0; 13], vec![0.0; 13], vec![0.0; 13]];
        for (count, out) in with.iter_mut().enumerate() {
            let report = priority.solve_levels(&input, count + 1, out);
            prop_assume!(report.status == ControlStatus::Ok);
        }
        // Task velocities of each level: J q̇ with 1, 2 and 3 levels.
        let mut gaze_objective = Gaze::new(&model, "gaze").unwrap();
        let (mut e, mut jg) = (vec![0.0; 2], DMatrix::zeros(2, 13));
        gaze_objective.evaluate(&input, &mut e, &mut jg);
        let jh = hand_jacobian(&model, &q);
        let v = |j: &DMatrix<f64>, qdot: &[f64]| j * nalgebra::DVector::from_column_slice(qdot);
        let gaze_alone = v(&jg, &with[0]);
        prop_assert!((v(&jg, &with[1]) - &gaze_alone).norm() < 1e-9);
        prop_assert!((v(&jg, &with[2]) - &gaze_alone).norm() < 1e-9);
        prop_assert!((v(&jh, &with[2]) - v(&jh, &with[1])).norm() < 1e-9);
        // Where level 1 is feasible it is met exactly: J₁ q̇ = K₁ e₁.
        let k1 = 20.0;
        prop_assert!((gaze_alone - nalgebra::DVector::from_column_slice(&e) * k1).norm() < 1e-9);
    }
}

/// A 3-DoF arm (base yaw, shoulder pitch, elbow pitch; 0.5 m links) ending in `hand`.
fn three_link_arm() -> RobotModel {
    let link = |name: &str| {
        format!(
            r#"<link name="{name}"><inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>"#
        )
    };
    let joint = |name: &str, parent: &str, child: &str, z: f64, axis: &str| {
        format!(
            r#"<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/><origin xyz="0 0 {z}"/><axis xyz="{axis}"/><limit lower="-3" upper="3" effort="100" velocity="2"/></joint>"#
        )
    };
    let urdf = format!(
        r#"<robot name="arm3"><link name="base"/>{}{}{}{}{}{}<joint name="tip" type="fixed"><parent link="l3"/><child link="hand"/><origin xyz="0 0 0.5"/></joint></robot>"#,
        link("l1"),
        link("l2"),
        link("l3"),
        link("hand"),
        joint("yaw", "base", "l1", 0.0, "0 0 1"),
        joint("shoulder", "l1", "l2", 0.0, "0 1 0") + &joint("elbow", "l2", "l3", 0.5, "0 1 0"),
    );
    RobotModel::from_urdf_str(&urdf).unwrap()
}

#[test]
fn near_a_singularity_pinv_blows_up_while_dls_stays_bounded() {
    let model = three_link_arm();
    // Almost stretched straight up, the target 2 m further along the arm: out of reach.
    let q = [0.0, 0.0, 1e-4];
    let p = poses(&model, &q);
    let hand = p.get(model.link_id("hand").unwrap()).translation.vector;
    let goal = Goal { hand_position: Some(hand + Vector3::new(0.0, 0.0, 2.0)), ..Goal::default() };
    let qd = [0.0; 3];
    let input = ControlInput::kinematic(&model, &q, &qd, &p, &goal, 0.02);
    let mut out = [0.0; 3];
    let mut pinv = Pinv::new(&model).unwrap();
    let pinv_report = pinv.command(&input, &mut out);
    let mut dls = Dls::new(&model).unwrap();
    let dls_report = dls.command(&input, &mut out);
    // DLS: ‖q̇‖ ≤ ‖K e‖ / (2λ) everywhere.
    let bound = Dls::DEFAULT_GAIN * 2.0 / (2.0 * Dls::DEFAULT_LAMBDA);
    eprintln!(
        "pinv ‖q̇‖ = {:.3e} rad/s, dls ‖q̇‖ = {:.3e} rad/s (bound {bound})",
        pinv_report.unclamped_norm, dls_report.unclamped_norm
    );
    assert!(pinv_report.unclamped_norm > 1e3, "pinv did not blow up: {}", pinv_report.unclamped_norm);
    assert!(dls_report.unclamped_norm <= bound + 1e-9, "dls exceeded its bound: {}", dls_report.unclamped_norm);
    assert_eq!(pinv_report.status, ControlStatus::Singular);
    // Exactly stretched: J Jᵀ is singular, pinv says so and does not move.
    let q = [0.0, 0.0, 0.0];
    let p = poses(&model, &q);
    let input = ControlInput { q: &q, poses: &p, ..input };
    let report = pinv.command(&input, &mut out);
    assert_eq!(report.status, ControlStatus::Singular);
    assert_eq!(out, [0.0; 3]);
    // DLS still moves toward a target off the arm's axis there, with a bounded command.
    let side = Goal { hand_position: Some(hand + Vector3::new(0.5, 0.0, 0.5)), ..Goal::default() };
    let input = ControlInput { goal: &side, ..input };
    let report = dls.command(&input, &mut out);
    assert!(report.unclamped_norm.is_finite() && report.unclamped_norm > 0.0 && out.iter().any(|v| v.abs() > 1e-3));
}

#[test]
fn every_reaching_controller_succeeds_on_seeded_reaches_within_the_limits() {
    let model = humanoid();
    let mut engine = Engine::new(&model, make_task("reach", &model).unwrap(), SimConfig::default()).unwrap();
    for name in ["pinv", "dls", "nullspace", "todorov", "priority", "minjerk", "qp", "extended"] {
        let mut controller = make_controller(name, &model).unwrap();
        let mut successes = 0;
        for seed in 0..20 {
            let m = run_episode(&mut engine, controller.as_mut(), seed, None).unwrap();
            successes += m.success as usize;
            assert!(
                m.max_limit_violation_rad <= 2e-3,
                "{name} seed {seed}: limit passed by {}",
                m.max_limit_violation_rad
            );
        }
        assert!(successes >= 18, "{name}: {successes}/20 reaches");
    }
}

/// Gaze angle error (rad) during a reach under `controller`, ignoring the first `settle` s.
/// Closes the loop for `steps` control steps from the state `sim` was reset to, calling
/// `watch` with each tick's input (and the sim time) before the controller acts.
fn closed_loop(
    controller: &mut dyn Controller,
    sim: &mut Sim,
    goal: &Goal,
    steps: usize,
    mut watch: impl FnMut(&ControlInput, f64),
) {
    let model = sim.model().clone();
    controller.reset();
    let (mut q, mut qd, mut cmd) = (vec![0.0; 13], vec![0.0; 13], vec![0.0; 13]);
    for _ in 0..steps {
        sim.observe(&mut q, &mut qd).unwrap();
        let p = poses(&model, &q);
        let input = ControlInput::kinematic(&model, &q, &qd, &p, goal, 0.02);
        watch(&input, sim.time());
        controller.command(&input, &mut cmd);
        sim.apply(&cmd).unwrap();
        sim.step().unwrap();
    }
}

/// A reach episode's sim and task after reset with `seed`, and the start configuration.
fn reach_start(seed: u64) -> (Sim, Box<dyn reachlab::tasks::Task>, Vec<f64>) {
    let model = humanoid();
    let mut sim = Sim::new(&model, SimConfig::default()).unwrap();
    let mut task = make_task("reach", &model).unwrap();
    let mut rng = <reachlab::tasks::TaskRng as rand::SeedableRng>::seed_from_u64(seed);
    let mut q = vec![0.0; 13];
    task.reset(&mut rng, &mut sim, &mut q).unwrap();
    sim.reset(&q).unwrap();
    (sim, task, q)
}

/// Gaze angle error (rad) during a reach under `controller`, ignoring the first `settle` s.
fn worst_gaze_error(controller: &mut dyn Controller, seed: u64, settle: f64) -> f64 {
    let (mut sim, task, _) = reach_start(seed);
    let gaze = Gaze::new(&humanoid(), "gaze").unwrap();
    let target = task.goal().gaze_point.unwrap();
    let mut worst: f64 = 0.0;
    closed_loop(controller, &mut sim, task.goal(), 100, |input, t| {
        if t >= settle {
            worst = worst.max(gaze.angle(input, &target));
        }
    });
    worst
}

#[test]
fn priority_keeps_the_gaze_on_the_target_while_reaching() {
    let model = humanoid();
    for seed in 0..5 {
        let mut priority = make_controller("priority", &model).unwrap();
        let worst = worst_gaze_error(priority.as_mut(), seed, 0.5);
        assert!(worst.to_degrees() < 2.0, "seed {seed}: gaze off by {:.2}°", worst.to_degrees());
    }
    // The gaze controller alone does the same with the head only.
    let mut gaze = make_controller("gaze", &model).unwrap();
    let worst = worst_gaze_error(gaze.as_mut(), 0, 0.5);
    assert!(worst.to_degrees() < 2.0, "gaze controller off by {:.2}°", worst.to_degrees());
    // Without a gaze objective the head does not follow: the check above can fail.
    let mut dls = make_controller("dls", &model).unwrap();
    assert!(worst_gaze_error(dls.as_mut(), 0, 0.5).to_degrees() > 2.0);
}

#[test]
fn minimum_jerk_reference_starts_and_ends_at_rest() {
    use reachlab::controllers::min_jerk;
    let (a, b) = (Vector3::new(0.0, 0.0, 0.0), Vector3::new(0.3, -0.1, 0.2));
    let (x0, v0) = min_jerk(&a, &b, 1.0, 0.0);
    let (xm, vm) = min_jerk(&a, &b, 1.0, 0.5);
    let (x1, v1) = min_jerk(&a, &b, 1.0, 1.0);
    assert!((x0 - a).norm() < 1e-12 && v0.norm() < 1e-12 && (x1 - b).norm() < 1e-12 && v1.norm() < 1e-12);
    assert!((xm - (a + b) * 0.5).norm() < 1e-12);
    // Peak speed of a minimum-jerk profile: 1.875 × distance / T, at mid-time.
    assert!((vm.norm() - 1.875 * (b - a).norm()).abs() < 1e-12);
    // The velocity is the derivative of the position.
    let h = 1e-6;
    let fd = (min_jerk(&a, &b, 1.0, 0.3 + h).0 - min_jerk(&a, &b, 1.0, 0.3 - h).0) / (2.0 * h);
    assert!((fd - min_jerk(&a, &b, 1.0, 0.3).1).norm() < 1e-8);
}

#[test]
fn the_null_space_controller_posture_term_leaves_the_hand_still() {
    use reachlab::controllers::{NullSpace, NullSpaceForm};
    let model = humanoid();
    let q = config(&model, &[0.4, 0.5, 0.3, 0.4, 0.5, 0.5, 0.5, 0.4, 0.6, 0.5, 0.5, 0.5, 0.5]);
    let p = poses(&model, &q);
    let hand = p.get(model.link_id("hand").unwrap()).translation.vector;
    // Hand already at its target: only the posture term acts, and J q̇ must vanish.
    let goal = Goal { hand_position: Some(hand), ..Goal::default() };
    let qd = vec![0.0; 13];
    let input = ControlInput::kinematic(&model, &q, &qd, &p, &goal, 10.0);
    for form in [NullSpaceForm::Projected, NullSpaceForm::Todorov] {
        let mut c = NullSpace::new(&model, form).unwrap();
        c.set_param("posture_gain", 0.01).unwrap(); // keep it below the velocity limits: no clamp
        let mut out = vec![0.0; 13];
        let report = c.command(&input, &mut out);
        assert_eq!(report.status, ControlStatus::Ok);
        let v = hand_jacobian(&model, &q) * nalgebra::DVector::from_column_slice(&out);
        assert!(out.iter().any(|x| x.abs() > 1e-6), "{form:?}: the posture term did nothing");
        assert!(v.norm() < 1e-12, "{form:?}: posture moved the hand at {} m/s", v.norm());
        assert!((&hand_jacobian(&model, &q) * c.projector()).abs().max() < 1e-12);
    }
}

#[test]
fn priority_without_a_hand_target_skips_that_level() {
    let model = humanoid();
    let q = model.mid_configuration();
    let p = poses(&model, &q);
    let goal = Goal { gaze_point: Some(Vector3::new(1.0, 0.0, 1.0)), ..Goal::default() };
    let qd = vec![0.0; 13];
    let input = ControlInput::kinematic(&model, &q, &qd, &p, &goal, 0.02);
    let mut out = vec![1.0; 13];
    let report = Priority::default_stack(&model).unwrap().command(&input, &mut out);
    assert_ne!(report.status, ControlStatus::Infeasible);
    assert!(report.error_norm.is_nan(), "no hand level, no hand error: {report:?}");
    // The gaze level still acts: the neck and eyes turn toward the point.
    assert!(out[9..].iter().any(|v| v.abs() > 1e-3), "{out:?}");
}

#[test]
fn minimum_jerk_follows_a_drifting_target_and_restarts_on_a_jump() {
    use reachlab::controllers::{MinJerk, min_jerk};
    let model = humanoid();
    let q = model.roles().rest.clone();
    let p = poses(&model, &q);
    let hand = p.get(model.roles().hand).translation.vector;
    let qd = vec![0.0; 13];
    let mut c = MinJerk::new(Dls::new(&model).unwrap(), &model).unwrap();
    let mut out = vec![0.0; 13];
    let tick = |c: &mut MinJerk<Dls>, target: Vector3<f64>, out: &mut [f64]| {
        let goal = Goal { hand_position: Some(target), ..Goal::default() };
        c.command(&ControlInput::kinematic(&model, &q, &qd, &p, &goal, 0.02), out);
    };
    // What the wrapped dls commands toward a reference x moving at v.
    let inner = |x: Vector3<f64>, v: Vector3<f64>| {
        let goal = Goal { hand_position: Some(x), hand_velocity: Some(v), ..Goal::default() };
        let mut out = vec![0.0; 13];
        Dls::new(&model).unwrap().command(&ControlInput::kinematic(&model, &q, &qd, &p, &goal, 0.02), &mut out);
        out
    };
    let close = |a: &[f64], b: &[f64]| a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-9);
    // A target drifting 2 mm per tick: the reference keeps its timing and moves along.
    let first = hand + Vector3::new(0.2, 0.0, 0.0);
    let mut elapsed = 0.0;
    for k in 0..25 {
        let target = first + Vector3::new(0.002 * k as f64, 0.0, 0.0);
        tick(&mut c, target, &mut out);
        let (x, v) = min_jerk(&hand, &target, 1.0, elapsed);
        assert!(close(&out, &inner(x, v)), "tick {k}: the drifting target restarted the reference");
        elapsed += 0.02;
    }
    // Held until the movement is over: the reference rests on the target.
    let held = first + Vector3::new(0.048, 0.0, 0.0);
    for _ in 0..40 {
        tick(&mut c, held, &mut out);
    }
    assert!(close(&out, &inner(held, Vector3::zeros())), "the reference did not arrive");
    // A jump of 30 cm starts a new movement from where the reference is: at the jump
    // the reference has not moved, half a movement later it is halfway, on the
    // minimum-jerk path from the old target to the new one.
    let jumped = hand + Vector3::new(0.1, 0.3, 0.0);
    tick(&mut c, jumped, &mut out);
    assert!(close(&out, &inner(held, Vector3::zeros())), "the jump moved the reference at once");
    assert!(!close(&out, &inner(jumped, Vector3::zeros())), "the jump was treated as drift");
    let mut elapsed = 0.02;
    for _ in 1..25 {
        tick(&mut c, jumped, &mut out);
        elapsed += 0.02;
    }
    let (x, v) = min_jerk(&held, &jumped, 1.0, elapsed - 0.02);
    assert!(close(&out, &inner(x, v)), "half a movement after the jump the reference is off its path");
}

/// Min distance (m) between any robot link and the obstacle over a reach, with the
/// obstacle (a 5 cm sphere) placed halfway along the straight line from the start hand
/// position to the target, under `controller`.
fn closest_approach(controller: &mut dyn Controller, seed: u64) -> f64 {
    use reachlab::controllers::ObstacleDistance;
    use reachlab::model::Geometry;
    use reachlab::scene::Obstacle;
    use reachlab::scene::SceneObject;
    let model = humanoid();
    let (mut sim, task, q) = reach_start(seed);
    let start = poses(&model, &q).get(model.link_id("hand").unwrap()).translation.vector;
    let target = task.goal().hand_position.unwrap();
    let center = start + (target - start) * 0.5;
    let geometry = Geometry::Sphere { radius: 0.05 };
    let pose = nalgebra::Isometry3::translation(center.x, center.y, center.z);
    sim.place(SceneObject {
        id: "obstacle".into(),
        geometry: geometry.clone(),
        pose,
        rgba: [1.0, 0.0, 0.0, 1.0],
        body: reachlab::scene::Body::Fixed,
    })
    .unwrap();
    sim.reset(&q).unwrap();
    let goal = Goal { obstacles: vec![Obstacle::fixed(geometry, pose)].into(), ..task.goal().clone() };
    let mut gauge = ObstacleDistance::new(&model, 1.0, 4);
    let mut closest = f64::INFINITY;
    closed_loop(controller, &mut sim, &goal, 150, |input, _| {
        if let Some(r) = gauge.rows(input).first() {
            closest = closest.min(r.distance);
        }
    });
    closest
}

#[test]
fn qp_keeps_every_link_clear_of_an_obstacle_that_transpose_hits() {
    let model = humanoid();
    let mut hits = 0;
    for seed in 0..5 {
        let mut transpose = make_controller("transpose", &model).unwrap();
        let pushed = closest_approach(transpose.as_mut(), seed);
        hits += (pushed <= 0.005) as usize;
        for active_set in [1.0, 0.0] {
            let mut qp = make_controller("qp", &model).unwrap();
            qp.set_param("active_set", active_set).unwrap();
            let guarded = closest_approach(qp.as_mut(), seed);
            eprintln!("seed {seed}: transpose comes to {pushed:.4} m, qp (active_set {active_set}) to {guarded:.4} m");
            // d_s = 0.03 m; one control step of discretisation may eat a few millimetres.
            assert!(guarded >= 0.025, "seed {seed}: qp came within {guarded} m of the obstacle");
        }
    }
    assert!(hits >= 3, "transpose hit the obstacle in only {hits} of 5 reaches: the scene does not block the path");
}

#[test]
fn the_obstacle_distance_gradient_matches_finite_differences() {
    use reachlab::controllers::ObstacleDistance;
    use reachlab::model::Geometry;
    use reachlab::scene::Obstacle;
    let model = humanoid();
    let q = config(&model, &[0.5, 0.5, 0.3, 0.4, 0.5, 0.6, 0.5, 0.4, 0.6, 0.5, 0.5, 0.5, 0.5]);
    let p = poses(&model, &q);
    let hand = p.get(model.link_id("hand").unwrap()).translation.vector;
    let obstacle = Obstacle::fixed(
        Geometry::Box { half_extents: Vector3::new(0.05, 0.08, 0.04) },
        nalgebra::Isometry3::translation(hand.x + 0.12, hand.y - 0.03, hand.z + 0.02),
    );
    let goal = Goal { obstacles: vec![obstacle].into(), ..Goal::default() };
    let mut d = ObstacleDistance::new(&model, 1.0, 1);
    let distance = |q: &[f64], d: &mut ObstacleDistance| {
        let p = poses(&model, q);
        let qd = vec![0.0; 13];
        let input = ControlInput::kinematic(&model, q, &qd, &p, &goal, 0.02);
        let r = d.rows(&input)[0].clone();
        (r.distance, r.gradient)
    };
    let (d0, gradient) = distance(&q, &mut d);
    assert!(d0 > 0.0 && d0 < 0.2, "{d0}");
    for c in 0..13 {
        let h = 1e-5;
        let (mut qp, mut qm) = (q.clone(), q.clone());
        qp[c] += h;
        qm[c] -= h;
        let fd = (distance(&qp, &mut d).0 - distance(&qm, &mut d).0) / (2.0 * h);
        // parry computes in f32: about 1e-7 m of noise over 2e-5 rad.
        assert!((fd - gradient[c]).abs() < 5e-3, "joint {c}: ∂d/∂q {} vs finite difference {fd}", gradient[c]);
    }
}

#[test]
fn the_active_set_and_interior_point_solvers_agree() {
    use reachlab::controllers::Qp;
    use reachlab::model::Geometry;
    use reachlab::scene::Obstacle;
    let model = humanoid();
    let mut state = 0.61f64;
    let mut next = || {
        state = (state * 991.0 + 0.377).fract();
        state
    };
    let mut active_dampers = 0;
    for _ in 0..20 {
        let unit: Vec<f64> = (0..13).map(|_| 0.15 + 0.7 * next()).collect();
        let q = config(&model, &unit);
        let p = poses(&model, &q);
        let hand = p.get(model.link_id("hand").unwrap()).translation.vector;
        // A target 20 cm away and a sphere 5-10 cm from the hand, between the two.
        let target = hand + Vector3::new(0.2 * next() - 0.1, 0.2 * next() - 0.1, 0.15);
        let centre = hand + (target - hand).normalize() * (0.09 + 0.05 * next());
        let obstacle = Obstacle::fixed(
            Geometry::Sphere { radius: 0.03 },
            nalgebra::Isometry3::translation(centre.x, centre.y, centre.z),
        );
        let goal = Goal { hand_position: Some(target), obstacles: vec![obstacle].into(), ..Goal::default() };
        let qd = vec![0.0; 13];
        let input = ControlInput::kinematic(&model, &q, &qd, &p, &goal, 0.02);
        let (mut a, mut b) = (vec![0.0; 13], vec![0.0; 13]);
        let mut dense = Qp::new(&model).unwrap();
        let mut interior = Qp::new(&model).unwrap();
        interior.params.active_set = false;
        let ra = dense.command(&input, &mut a);
        let rb = interior.command(&input, &mut b);
        assert_eq!(ra.status, rb.status);
        let gap = a.iter().zip(&b).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
        // The interior point stops at its default tolerances and μ = 1e-3 leaves P
        // ill-conditioned: its q̇ is within 1e-3 rad/s (0.1 % of a 1 rad/s limit;
        // measured up to 5.6e-4 over these 20 problems).
        assert!(gap < 1e-3, "solutions differ by {gap} rad/s");
        active_dampers += (ra.status == ControlStatus::Saturated) as usize;
    }
    assert!(active_dampers > 0, "no instance had an active constraint: the comparison tests little");
}

#[test]
fn the_extended_jacobian_makes_the_posture_stationary_and_reports_its_singularities() {
    use reachlab::controllers::Extended;
    let model = humanoid();
    let rest = model.roles().rest.clone();
    // Run to convergence on a reachable target, then check the posture gradient has no
    // component left in the task's null space: N ∇H ≈ 0 (what the extra rows demand).
    let mut q = config(&model, &[0.5, 0.5, 0.4, 0.3, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]);
    let target =
        poses(&model, &q).get(model.link_id("hand").unwrap()).translation.vector + Vector3::new(0.05, 0.05, 0.05);
    let goal = Goal { hand_position: Some(target), ..Goal::default() };
    let null_gradient = |q: &[f64]| {
        let j = hand_jacobian(&model, q);
        let mut inverse = DampedInverse::new(3, 13);
        assert!(inverse.factor(&j, 3, 0.0));
        let mut n = DMatrix::zeros(13, 13);
        inverse.projector(&j, &mut n);
        (n * nalgebra::DVector::from_iterator(13, q.iter().zip(&rest).map(|(a, b)| a - b))).norm()
    };
    let before = null_gradient(&q);
    let mut c = Extended::new(&model).unwrap();
    c.params.posture_gain = 3.0; // g decays as e^(−3t): 1e-5 of its start after 4 s
    let qd = vec![0.0; 13];
    let mut out = vec![0.0; 13];
    for _ in 0..250 {
        let p = poses(&model, &q);
        let input = ControlInput::kinematic(&model, &q, &qd, &p, &goal, 0.02);
        let report = c.command(&input, &mut out);
        assert_ne!(report.status, ControlStatus::Singular);
        for (qi, v) in q.iter_mut().zip(&out) {
            *qi += v * 0.02;
        }
    }
    let p = poses(&model, &q);
    let hand = p.get(model.link_id("hand").unwrap()).translation.vector;
    assert!((hand - target).norm() < 1e-4, "the task did not converge");
    let after = null_gradient(&q);
    assert!(after < 1e-4 * (1.0 + before), "N ∇H went from {before} to {after}");
    // With the arm and wrist stretched and the shoulder roll at 0, the shoulder-pitch and
    // elbow axes are parallel and J_a = (shoulder pitch, roll, elbow) loses rank: the
    // method is singular there and says so.
    let mut q = model.mid_configuration();
    let straight =
        ["r_shoulder_roll", "r_shoulder_yaw", "r_elbow", "r_wrist_pronation", "r_wrist_pitch", "r_wrist_yaw"];
    for (name, value) in straight.iter().map(|n| (*n, 0.0)) {
        q[model.joint_id(name).unwrap().0] = value;
    }
    let p = poses(&model, &q);
    let input = ControlInput::kinematic(&model, &q, &qd, &p, &goal, 0.02);
    assert_eq!(c.command(&input, &mut out).status, ControlStatus::Singular);
    assert!(out.iter().all(|v| *v == 0.0));
}

#[test]
fn detour_plans_a_clear_path_over_a_wall_and_passes_through_without_obstacles() {
    use reachlab::controllers::{Detour, Qp};
    use reachlab::model::Geometry;
    use reachlab::scene::Obstacle;
    let model = humanoid();
    let q = model.roles().rest.clone();
    let p = poses(&model, &q);
    let hand = p.get(model.link_id("hand").unwrap()).translation.vector;
    let target = hand + Vector3::new(0.0, 0.35, 0.0);
    let middle = 0.5 * (hand + target);
    let wall = Obstacle::fixed(
        Geometry::Box { half_extents: Vector3::new(0.2, 0.01, 0.08) },
        nalgebra::Isometry3::translation(middle.x, middle.y, middle.z - 0.05),
    );
    let goal = Goal { hand_position: Some(target), obstacles: vec![wall.clone()].into(), ..Goal::default() };
    let qd = vec![0.0; model.dof()];
    let input = ControlInput::kinematic(&model, &q, &qd, &p, &goal, 0.02);
    let mut detour = Detour::new(Qp::new(&model).unwrap(), &model).unwrap();
    let mut out = vec![0.0; model.dof()];
    let report = detour.command(&input, &mut out);
    let path: Vec<Vector3<f64>> = std::iter::once(hand).chain(detour.waypoints().iter().copied()).collect();
    assert!(path.len() >= 3, "a straight path through the wall: {path:?}");
    assert_eq!(*path.last().unwrap(), target);
    for w in path.windows(2) {
        for k in 0..=50 {
            let x = w[0].lerp(&w[1], k as f64 / 50.0);
            assert!(wall.distance(&x) >= 0.06, "the path passes {} m from the wall at {x:?}", wall.distance(&x));
        }
    }
    assert!(path.iter().any(|w| w.z > middle.z + 0.03 + 0.06), "the way round is over the top: {path:?}");
    assert!((report.error_norm - 0.35).abs() < 1e-9, "error is to the task's target, not the waypoint");
    // No obstacles: exactly the inner controller.
    let free = Goal { hand_position: Some(target), ..Goal::default() };
    let input = ControlInput { goal: &free, ..input };
    let mut inner_out = vec![0.0; model.dof()];
    detour.reset(); // the QP's smoothing remembers the last command
    detour.command(&input, &mut out);
    Qp::new(&model).unwrap().command(&input, &mut inner_out);
    assert_eq!(out, inner_out);
}

/// The extended Jacobian at the humanoid's stretched arm: its partition (shoulder pitch,
/// shoulder roll, elbow) is singular with the elbow straight, so the exact law reports
/// `singular` and stands still; damped (λ > 0, singularity-robust) it moves the hand
/// toward the target with a bounded command.
#[test]
fn the_damped_extended_jacobian_moves_off_a_straight_elbow() {
    let model = humanoid();
    let (q, _) = model.posture("stretched").unwrap();
    let p = poses(&model, &q);
    let hand = p.get(model.roles().hand).translation.vector;
    let goal = Goal { hand_position: Some(hand + Vector3::new(-0.15, 0.1, 0.05)), ..Goal::default() };
    let qd = vec![0.0; model.dof()];
    let input = ControlInput::kinematic(&model, &q, &qd, &p, &goal, 0.02);
    let mut out = vec![0.0; model.dof()];
    let mut extended = make_controller("extended", &model).unwrap();
    assert_eq!(extended.command(&input, &mut out).status, ControlStatus::Singular);
    assert!(out.iter().all(|&v| v == 0.0));
    extended.set_param("damping", 0.1).unwrap();
    let report = extended.command(&input, &mut out);
    assert_ne!(report.status, ControlStatus::Singular);
    assert!(report.unclamped_norm.is_finite() && report.unclamped_norm < 20.0, "{}", report.unclamped_norm);
    let jacobian = hand_jacobian(&model, &q);
    let hand_velocity = &jacobian * nalgebra::DVector::from_column_slice(&out);
    let toward =
        Vector3::new(hand_velocity[0], hand_velocity[1], hand_velocity[2]).dot(&(goal.hand_position.unwrap() - hand));
    assert!(toward > 0.0, "the damped law moves the hand away from the target: {hand_velocity}");
}

/// Every controller's parameters come from one typed struct: listed with their units,
/// set by name as JSON text, switches read from the `1` / `0` that recordings made
/// before the switches were typed wrote, and a wrapper's unknown name listed against
/// its own parameters and the wrapped controller's, changing nothing.
#[test]
fn controller_parameters_are_typed_and_set_through_one_path() {
    use reachlab::controllers::{ParamValue, make_controller};
    use std::collections::BTreeMap;
    let model = RobotModel::humanoid().unwrap();
    let set = |c: &mut dyn Controller, name: &str, value: &str| {
        c.set_params(&BTreeMap::from([(name.to_string(), value.to_string())]))
    };
    let value = |c: &dyn Controller, name: &str| c.params().into_iter().find(|p| p.name == name).unwrap().value;
    let mut qp = make_controller("qp", &model).unwrap();
    for (text, on) in [("false", false), ("true", true), ("0", false), ("1", true)] {
        set(qp.as_mut(), "active_set", text).unwrap();
        assert_eq!(value(qp.as_ref(), "active_set"), ParamValue::Switch(on), "{text}");
    }
    assert_eq!(value(qp.as_ref(), "gain"), ParamValue::Number(5.0));
    assert!(qp.params().iter().all(|p| !p.unit.is_empty() && !p.doc.is_empty()));
    for name in reachlab::controllers::CONTROLLERS {
        let c = make_controller(name, &model).unwrap();
        assert!(!c.params().is_empty(), "{name} lists no parameters");
        let mut names: Vec<_> = c.params().iter().map(|p| p.name).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), c.params().len(), "{name}: a parameter listed twice");
    }
    let mut detour = make_controller("detour", &model).unwrap();
    let before = detour.params();
    let fields = BTreeMap::from([("margin".to_string(), "0.1".to_string()), ("gian".to_string(), "1".to_string())]);
    let e = detour.set_params(&fields).unwrap_err().to_string();
    assert!(e.contains("'gian'") && e.contains("margin") && e.contains("influence"), "{e}");
    let fields = BTreeMap::from([("margin".to_string(), "0.1".to_string()), ("gain".to_string(), "-1".to_string())]);
    assert!(detour.set_params(&fields).is_err());
    assert_eq!(detour.params(), before, "a refused change left a parameter changed");
    // todorov has no reference to limit, and a robot without a gaze frame no gaze level.
    assert!(set(make_controller("todorov", &model).unwrap().as_mut(), "task_acceleration", "1").is_err());
    let arm = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/planar_arm.urdf");
    let arm = reachlab::model::RobotChoice::named(arm).load().unwrap();
    let priority = make_controller("priority", &arm).unwrap();
    let names: Vec<_> = priority.params().iter().map(|p| p.name).collect();
    assert_eq!(names, ["damping", "hand_gain", "posture_gain"]);
    let humanoid = make_controller("priority", &model).unwrap();
    assert_eq!(value(humanoid.as_ref(), "gaze_gain"), ParamValue::Number(20.0));
}
