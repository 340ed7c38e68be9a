//! Choosing a robot: shipped names, URDFs with roles from flags, robot profiles, and
//! the errors a wrong name gets. Needs no external robot data.

use reachlab::model::{RobotChoice, SHIPPED_ROBOTS};
use reachlab::tasks::make_task;
use std::path::PathBuf;

fn assets() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets")
}

/// Loads a profile of the shipped Panda URDF, hand `panda_link8`, with `body` after
/// those two keys, written in `tmp(dir)`.
fn panda_profile(dir: &str, body: &str) -> reachlab::Result<reachlab::RobotModel> {
    let (path, urdf) = (tmp(dir).join("arm.toml"), assets().join("panda.urdf"));
    std::fs::write(&path, format!("urdf = {:?}\nhand = \"panda_link8\"\n{body}", urdf.to_str().unwrap())).unwrap();
    RobotChoice::named(path.to_str().unwrap()).load()
}

fn tmp(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("robot_choice").join(name);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn every_shipped_robot_loads_with_its_roles() {
    for name in SHIPPED_ROBOTS {
        let robot = RobotChoice::named(name).load().unwrap();
        let roles = robot.roles();
        assert!(roles.arm.iter().any(|&a| a), "{name}: no arm joints");
        // The rest posture is inside the limits and the hand is above the base.
        for (q, lim) in roles.rest.iter().zip(robot.limits()) {
            assert!(lim.violation(*q) == 0.0, "{name}: rest {q} outside [{}, {}]", lim.lower, lim.upper);
        }
        let hand = robot.frame_pose(&roles.rest, roles.hand).unwrap().translation.vector;
        assert!(hand.z > roles.base.translation.z, "{name}: hand at rest below the base: {hand:?}");
    }
    assert_eq!(RobotChoice::named("panda").load().unwrap().profile().hand, "panda_hand");
    assert_eq!(RobotChoice::default().load().unwrap().name(), "reachlab_humanoid");
}

#[test]
fn a_urdf_takes_its_roles_from_the_flags_or_its_longest_chain() {
    let urdf = assets().join("panda.urdf").display().to_string();
    let inferred = RobotChoice::named(&urdf).load().unwrap();
    assert_eq!(inferred.profile().hand, "panda_hand", "the end of the longest chain");
    assert_eq!(inferred.profile().arm_joints.len(), 7);
    assert_eq!(inferred.profile().shoulder, "panda_link1");
    let named = RobotChoice {
        hand: Some("panda_link5".into()),
        base_link: Some("panda_link2".into()),
        ..RobotChoice::named(&urdf)
    };
    let arm = named.load().unwrap().profile().arm_joints.clone();
    assert_eq!(arm, ["panda_joint3", "panda_joint4", "panda_joint5"], "the joints from the base to the hand");
    let gaze =
        RobotChoice { hand: Some("panda_link5".into()), gaze: Some("panda_hand".into()), ..RobotChoice::named(&urdf) };
    let role = gaze.load().unwrap().profile().gaze.clone().unwrap();
    assert_eq!(role.joints, ["panda_joint6", "panda_joint7"], "the gaze chain's joints that are not the arm's");
}

#[test]
fn wrong_names_are_errors_that_list_the_valid_ones() {
    let urdf = assets().join("panda.urdf").display().to_string();
    let err = |choice: RobotChoice| choice.load().unwrap_err().to_string();
    let e = err(RobotChoice::named("pandaa"));
    assert!(e.contains("unknown robot 'pandaa'") && e.contains("humanoid, panda, ur5") && e.contains(".toml"), "{e}");
    let e = err(RobotChoice { hand: Some("palm".into()), ..RobotChoice::named(&urdf) });
    assert!(e.contains("frame 'palm' not found") && e.contains("panda_hand"), "{e}");
    let e = err(RobotChoice {
        hand: Some("panda_link3".into()),
        base_link: Some("panda_hand".into()),
        ..RobotChoice::named(&urdf)
    });
    assert!(e.contains("not on the chain") && e.contains("panda_link0"), "{e}");
    let e = err(RobotChoice { hand: Some("hand".into()), ..RobotChoice::named("humanoid") });
    assert!(e.contains("--hand") && e.contains("names its own roles"), "{e}");
    let e = err(RobotChoice { base_link: Some("panda_link2".into()), ..RobotChoice::named(&urdf) });
    assert!(e.contains("--base") && e.contains("needs --hand"), "{e}");
}

#[test]
fn a_robot_profile_names_its_urdf_roles_rest_and_base() {
    let dir = tmp("profile");
    std::fs::copy(assets().join("panda.urdf"), dir.join("arm.urdf")).unwrap();
    let write = |text: &str| {
        let path = dir.join("arm.toml");
        std::fs::write(&path, text).unwrap();
        RobotChoice::named(&path.display().to_string()).load()
    };
    let robot = write(
        "urdf = \"arm.urdf\"\nhand = \"panda_link8\"\nbase = { xyz = [0.5, 0, 0.2], rpy = [0, 0, 0] }\n[rest]\npanda_joint4 = -1.5\n",
    )
    .unwrap();
    assert_eq!(robot.profile().hand, "panda_link8");
    assert_eq!(robot.roles().rest[3], -1.5);
    assert_eq!(robot.roles().base.translation.vector, nalgebra::Vector3::new(0.5, 0.0, 0.2));
    // Tasks are placed about the moved robot: the reach targets lie about its shoulder.
    make_task("reach", &robot).unwrap();
    let e = write("urdf = \"arm.urdf\"\nhand = \"gripper\"\n").unwrap_err().to_string();
    assert!(e.contains("frame 'gripper' not found") && e.contains("panda_link8"), "{e}");
    let e = write("urdf = \"arm.urdf\"\nhand = \"panda_link8\"\n[rest]\nelbow = 1.0\n").unwrap_err().to_string();
    assert!(e.contains("joint 'elbow' not found") && e.contains("panda_joint4"), "{e}");
    let e = write("urdf = \"arm.urdf\"\nhands = \"panda_link8\"\n").unwrap_err().to_string();
    assert!(e.contains("unknown field `hands`") && e.contains("arm.toml"), "{e}");
    let e = write("urdf = \"package://nowhere/arm.urdf\"\n").unwrap_err().to_string();
    assert!(e.contains("package://nowhere/arm.urdf") && e.contains("looked in"), "{e}");
}

#[test]
fn tasks_a_robot_cannot_do_fail_at_creation_and_say_why() {
    let panda = RobotChoice::named("panda").load().unwrap();
    // singular_start runs on it, from its inferred stretched posture (below).
    for (task, says) in [("gaze", "no gaze frame"), ("reach_gaze", "no gaze frame")] {
        let e = make_task(task, &panda).err().unwrap_or_else(|| panic!("{task} accepted the Panda")).to_string();
        assert!(e.contains(says), "{task}: {e}");
    }
}

#[test]
fn the_tasks_scenes_scale_with_the_robot_and_stay_put_for_the_humanoid() {
    use reachlab::tasks::Workspace;
    let humanoid = RobotChoice::named("humanoid").load().unwrap();
    let p = nalgebra::Vector3::new(0.4, -0.3, 0.9);
    assert_eq!(Workspace::of(&humanoid).unwrap().point(p), p, "the humanoid's map is the identity, exactly");
    let ur5 = Workspace::of(&RobotChoice::named("ur5").load().unwrap()).unwrap();
    let panda = Workspace::of(&RobotChoice::named("panda").load().unwrap()).unwrap();
    for (name, ws) in [("ur5", ur5), ("panda", panda)] {
        assert!((0.8..1.3).contains(&ws.scale), "{name}: scale {}", ws.scale);
        assert_eq!(ws.height(reachlab::tasks::TABLE_TOP), 0.0, "{name}: the table is the arm's mounting surface");
    }
}

/// An arm whose profile names no `stretched` posture gets one from its kinematics: of
/// 5,000 random settings of the joints it sets (the rest at rest), none scores higher
/// on its objective, ‖p_hand − p_shoulder‖ + 0.1 (z_hand − z_shoulder), by more than
/// 1 mm; it points up, and `singular_start` is built from it. The humanoid keeps its own.
#[test]
fn an_arm_without_a_stretched_posture_gets_its_straightest_one() {
    use rand::{RngExt, SeedableRng};
    for name in ["ur5", "panda"] {
        let robot = reachlab::model::RobotChoice::named(name).load().unwrap();
        let (q, set) = robot.posture("stretched").unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(set.iter().any(|&s| s), "{name}");
        let roles = robot.roles();
        let reach = |q: &[f64]| {
            let poses = robot.link_poses(q).unwrap();
            poses.get(roles.hand).translation.vector - poses.get(roles.shoulder).translation.vector
        };
        let score = |q: &[f64]| {
            let d = reach(q);
            d.norm() + 0.1 * d.z
        };
        let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(1);
        let limits: Vec<_> = robot.limits().cloned().collect();
        let best = (0..5000)
            .map(|_| {
                let mut r = roles.rest.clone();
                for (i, ri) in r.iter_mut().enumerate().filter(|(i, _)| set[*i]) {
                    *ri = rng.random_range(limits[i].one_turn());
                }
                score(&r)
            })
            .fold(f64::MIN, f64::max);
        assert!(score(&q) >= best - 1e-3, "{name}: {} against {best}", score(&q));
        let stretched = reach(&q);
        assert!(stretched.z > 0.5 * stretched.norm(), "{name} points up: {stretched:?}");
        reachlab::tasks::make_task("singular_start", &robot).unwrap();
    }
    let humanoid = reachlab::RobotModel::humanoid().unwrap();
    let own = &humanoid.profile().postures.iter().find(|(n, _)| n == "stretched").unwrap().1;
    assert_eq!(
        own.iter().map(|(n, _)| n.as_str()).collect::<Vec<_>>(),
        ["r_shoulder_pitch", "r_shoulder_roll", "r_elbow"]
    );
}

/// A profile's `tcp` puts a fixed frame `tcp` at that offset from the hand, and it is
/// the hand from then on: tasks and controllers place it, `list` prints it, a second
/// profile moves it instead of adding another, and a bad offset is refused.
#[test]
fn a_profile_tcp_is_the_hand_every_task_and_controller_uses() {
    let write = |body: &str| panda_profile("tcp", body);
    let robot = write("tcp = [0, 0, 0.1]\n").unwrap();
    let tcp = robot.link_id(reachlab::model::TCP_FRAME).unwrap();
    assert_eq!(robot.roles().hand, tcp);
    assert_eq!(robot.hand_frame(), "tcp");
    let q = robot.roles().rest.clone();
    let flange = robot.frame_pose(&q, robot.link_id("panda_link8").unwrap()).unwrap();
    let at = robot.frame_pose(&q, tcp).unwrap();
    assert!((at.translation.vector - (flange * nalgebra::Point3::new(0.0, 0.0, 0.1)).coords).norm() < 1e-12);
    assert!(((at.translation.vector - flange.translation.vector).norm() - 0.1).abs() < 1e-12);
    assert!(robot.profile().to_toml().contains("tcp = [0, 0, 0.1]\n"));
    // The controllers drive the tcp: dls brings it, not the flange, onto a reach target
    // (the task measures the tcp; a flange-driven arm would stay 0.1 m off).
    for seed in 0..3 {
        let sim = reachlab::sim::SimConfig::default();
        let m = reachlab::eval::run_one(&robot, "reach", "dls", &sim, seed, None).unwrap();
        assert!(m.success && m.final_error < 0.02, "seed {seed}: {m:?}");
    }
    let again = robot.clone().with_profile(robot.profile().clone()).unwrap();
    assert_eq!(again.links().len(), robot.links().len(), "a second profile moves the frame");
    let e = write("tcp = [0, nan, 0.1]\n").unwrap_err().to_string();
    assert!(e.contains("tcp") && e.contains("not finite"), "{e}");
}

/// A profile's `[controllers.NAME]` tables are the robot's own controller parameters:
/// the controller of that name starts from them (others do not), `list` prints them,
/// and a wrong controller, parameter or value is refused before anything runs (the
/// engine checks them), naming the table.
#[test]
fn a_profile_sets_its_robots_own_controller_parameters() {
    let write = |body: &str| panda_profile("controllers", body);
    let robot = write("[controllers.dls]\nsharp_filter = true\nlambda = 0.03\n").unwrap();
    let params = |name: &str| {
        let c = reachlab::controllers::make_controller(name, &robot).unwrap();
        c.params().into_iter().map(|p| (p.name, p.value.to_string())).collect::<std::collections::BTreeMap<_, _>>()
    };
    assert_eq!(params("dls")["sharp_filter"], "true");
    assert_eq!(params("dls")["lambda"], "0.03");
    assert_eq!(params("dls_pose")["sharp_filter"], "false", "only the controller the table names");
    assert!(robot.profile().to_toml().contains("\n[controllers.dls]\nlambda = 0.03\nsharp_filter = true\n"));
    let refused = |body: &str| {
        let robot = write(body).unwrap();
        let task = make_task("reach", &robot).unwrap();
        let sim = reachlab::sim::SimConfig::default();
        reachlab::engine::Engine::new(&robot, task, sim).err().expect("the engine refuses it").to_string()
    };
    let e = refused("[controllers.dlss]\nlambda = 0.03\n");
    assert!(e.contains("[controllers.dlss]") && e.contains("dls_pose"), "{e}");
    let e = refused("[controllers.dls]\nlamda = 0.03\n");
    assert!(e.contains("[controllers.dls]") && e.contains("lamda") && e.contains("lambda"), "{e}");
    let e = refused("[controllers.dls]\nlambda = -1\n");
    assert!(e.contains("[controllers.dls]") && e.contains("lambda"), "{e}");
}
