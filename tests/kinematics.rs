//! Forward kinematics and Jacobians against Pinocchio fixtures
//! (tests/fixtures/*.json, made with ../shared/anchors/fk_jac.py) and against central
//! finite differences of our own FK.

use nalgebra::{DMatrix, Matrix3, Vector3};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use reachlab::RobotModel;
use reachlab::model::LinkPoses;
use serde_json::Value;

const FIXTURES: &[(&str, &str)] = &[
    ("humanoid", "hand"),
    ("humanoid", "gaze"),
    ("ur5", "ee_link"),
    ("panda", "panda_link8"),
    ("panda", "panda_hand"),
];

fn load(robot: &str) -> RobotModel {
    RobotModel::from_urdf_file(format!("{}/assets/{robot}.urdf", env!("CARGO_MANIFEST_DIR"))).unwrap()
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

#[test]
fn fk_and_jacobian_match_pinocchio() {
    for &(robot, frame) in FIXTURES {
        let model = load(robot);
        let path = format!("{}/tests/fixtures/{robot}_{frame}.json", env!("CARGO_MANIFEST_DIR"));
        let fixture: Value = serde_json::from_str(&std::fs::read_to_string(&path).unwrap()).unwrap();
        // Pinocchio orders joints its own way: map each of ours to its q and v index by name.
        let joints = fixture["model"]["joints"].as_array().unwrap();
        let index_of = |name: &str| {
            let j = joints.iter().find(|j| j["name"] == name).unwrap_or_else(|| panic!("{name} not in fixture"));
            (j["idx_q"].as_u64().unwrap() as usize, j["idx_v"].as_u64().unwrap() as usize)
        };
        let map: Vec<(usize, usize)> = model.joint_names().map(index_of).collect();
        let link = model.link_id(frame).unwrap();
        let results = fixture["results"].as_array().unwrap();
        assert!(results.len() >= 50, "{path}: only {} configurations", results.len());
        let mut worst = (0.0f64, 0.0f64, 0.0f64);
        for r in results {
            let pin_q = floats(&r["q"]);
            let q: Vec<f64> = map.iter().map(|&(iq, _)| pin_q[iq]).collect();
            let pose = model.frame_pose(&q, link).unwrap();
            let p = floats(&r["position"]);
            let dp = (pose.translation.vector - Vector3::from_column_slice(&p)).abs().max();
            let rows: Vec<Vec<f64>> = r["rotation"].as_array().unwrap().iter().map(floats).collect();
            let rot = Matrix3::from_fn(|i, k| rows[i][k]);
            let dr = (pose.rotation.to_rotation_matrix().matrix() - rot).abs().max();
            let jac = model.jacobian(&q, link, &Vector3::zeros()).unwrap();
            let pin_j: Vec<Vec<f64>> = r["jacobian"].as_array().unwrap().iter().map(floats).collect();
            let mut dj: f64 = 0.0;
            for (col, &(_, iv)) in map.iter().enumerate() {
                for row in 0..6 {
                    dj = dj.max((jac[(row, col)] - pin_j[row][iv]).abs());
                }
            }
            worst = (worst.0.max(dp), worst.1.max(dr), worst.2.max(dj));
        }
        eprintln!("{robot}/{frame}: max |Δp| {:.1e} m, |ΔR| {:.1e}, |ΔJ| {:.1e}", worst.0, worst.1, worst.2);
        assert!(worst.0 < 1e-9 && worst.1 < 1e-9 && worst.2 < 1e-9, "{robot}/{frame}: {worst:?}");
    }
}

/// Central difference of FK: linear rows from positions, angular rows from the
/// rotation increment R(q+h) R(q−h)ᵀ (world axes).
fn numeric_jacobian(model: &RobotModel, q: &[f64], link: reachlab::LinkId, local: &Vector3<f64>) -> DMatrix<f64> {
    let h = 1e-6;
    let mut j = DMatrix::zeros(6, model.dof());
    let mut poses: LinkPoses = model.new_link_poses();
    for i in 0..model.dof() {
        let mut at = |delta: f64| {
            let mut qq = q.to_vec();
            qq[i] += delta;
            model.forward_kinematics(&qq, &mut poses).unwrap();
            (poses.point(link, local), *poses.get(link))
        };
        let (pp, tp) = at(h);
        let (pm, tm) = at(-h);
        let w = (tp.rotation * tm.rotation.inverse()).scaled_axis() / (2.0 * h);
        j.fixed_view_mut::<3, 1>(0, i).copy_from(&((pp - pm) / (2.0 * h)));
        j.fixed_view_mut::<3, 1>(3, i).copy_from(&w);
    }
    j
}

#[test]
fn every_jacobian_matches_finite_differences() {
    let mut rng = StdRng::seed_from_u64(7);
    for robot in ["humanoid", "ur5", "panda"] {
        let model = load(robot);
        for _ in 0..20 {
            let q: Vec<f64> = model.limits().map(|l| rng.random_range(l.lower.max(-3.0)..=l.upper.min(3.0))).collect();
            for (li, _) in model.links().iter().enumerate() {
                let link = reachlab::LinkId(li);
                let local =
                    Vector3::new(rng.random_range(-0.1..0.1), rng.random_range(-0.1..0.1), rng.random_range(-0.1..0.1));
                let analytic = model.jacobian(&q, link, &local).unwrap();
                let numeric = numeric_jacobian(&model, &q, link, &local);
                let err = (analytic - &numeric).abs().max();
                assert!(err < 1e-7, "{robot} link {li}: |J − J_fd| = {err:e}");
            }
        }
    }
}

#[test]
fn humanoid_arm_is_srs_and_human_sized() {
    let model = load("humanoid");
    let mut rng = StdRng::seed_from_u64(5);
    let mut poses = model.new_link_poses();
    let id = |name: &str| model.link_id(name).unwrap();
    // Each joint's axis passes through its child link's origin; for a spherical joint
    // the three child origins must coincide at every configuration.
    let spherical = [
        ["r_shoulder_pitch_link", "r_shoulder_roll_link", "r_upper_arm"],
        ["r_wrist_pronation_link", "r_wrist_pitch_link", "r_hand_link"],
    ];
    for _ in 0..50 {
        let q: Vec<f64> = model.limits().map(|l| rng.random_range(l.lower..=l.upper)).collect();
        model.forward_kinematics(&q, &mut poses).unwrap();
        for group in spherical {
            let p0 = poses.get(id(group[0])).translation.vector;
            for name in &group[1..] {
                assert!((poses.get(id(name)).translation.vector - p0).norm() < 1e-12, "{name} off the joint centre");
            }
        }
        let at = |name: &str| poses.get(id(name)).translation.vector;
        let upper = (at("r_upper_arm") - at("r_forearm")).norm();
        let fore = (at("r_forearm") - at("r_wrist_pronation_link")).norm();
        let palm = (at("r_hand_link") - at("hand")).norm();
        assert!((upper - 0.30).abs() < 0.02 && (fore - 0.27).abs() < 0.02 && (palm - 0.08).abs() < 0.01);
    }
    let axes: Vec<_> = ["r_shoulder_pitch", "r_shoulder_roll", "r_shoulder_yaw"]
        .iter()
        .map(|n| model.joint(model.joint_id(n).unwrap()).unwrap().axis.into_inner())
        .collect();
    assert!(
        axes[0].dot(&axes[1]).abs() < 1e-12
            && axes[1].dot(&axes[2]).abs() < 1e-12
            && axes[0].dot(&axes[2]).abs() < 1e-12
    );
}

#[test]
fn wrong_length_configuration_is_an_error() {
    let model = load("ur5");
    let err = model.frame_pose(&[0.0; 3], model.link_id("ee_link").unwrap()).unwrap_err();
    assert_eq!(err.to_string(), "configuration q has 3 values; expected 6");
}
