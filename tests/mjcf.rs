//! MJCF robots loaded as a user loads them, against MuJoCo itself: the 12 robots of the
//! robosuite 1.5.2 wheel and Gymnasium's Pusher-v5 arm.
//!
//! `.ci/run` unpacks them into `target/ci-corpus`; elsewhere set `REACHLAB_MJCF_DATA` to
//! a directory holding robosuite's `models/assets` (`robots/<name>/robot.xml`) and
//! `pusher_v5.xml` (without either, the tests say so and pass; under CI they fail). The
//! reference, `tests/fixtures/mjcf/mujoco.json`, is the output of
//! `tests/python/mjcf_fixtures.py` (MuJoCo 4.2.0).

use nalgebra::{Matrix3, Vector3};
use reachlab::RobotModel;
use reachlab::model::UrdfOptions;
use serde_json::Value;
use std::path::{Path, PathBuf};

mod common;

/// reachlab's own model of every rule the loader follows (`tests/fixtures/mjcf`).
const FEATURES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/mjcf/features.xml");

/// The MJCF file of fixture robot `name` (`ROBOT` or `ROBOT+GRIPPER`) in the corpus `dir`.
fn model_path(dir: &Path, name: &str) -> PathBuf {
    match name.split('+').next().unwrap_or(name) {
        "features" => PathBuf::from(FEATURES),
        "pusher" => dir.join("pusher_v5.xml"),
        robot => dir.join("robots").join(robot).join("robot.xml"),
    }
}

fn fixture() -> Value {
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/mjcf/mujoco.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn vector(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

#[test]
fn every_body_and_site_is_where_mujoco_puts_it_and_weighs_what_mujoco_says() {
    let Some(dir) = common::mjcf_data() else { return };
    let fixture = fixture();
    let robots = fixture["robots"].as_array().unwrap();
    assert_eq!(robots.len(), 20, "the 12 robosuite robots, 6 with a gripper, Pusher and reachlab's own");
    for robot in robots {
        let name = robot["name"].as_str().unwrap();
        let path = model_path(&dir, name);
        // A gripper attached as MuJoCo's MjSpec attached it.
        let attach = robot.get("attach").map(|a| reachlab::model::Attachment {
            mjcf: dir.join(a["mjcf"].as_str().unwrap()),
            body: a["body"].as_str().unwrap().to_string(),
            prefix: a["prefix"].as_str().unwrap().to_string(),
        });
        let options = UrdfOptions { attach: attach.into_iter().collect(), ..UrdfOptions::kinematics() };
        let model = RobotModel::load(&path, &options).unwrap_or_else(|e| panic!("{name}: {e}"));
        let (mut frames, mut worst) = (0, 0.0f64);
        for configuration in robot["configurations"].as_array().unwrap() {
            let values = configuration["q"].as_object().unwrap();
            let q: Vec<f64> = model
                .joint_names()
                .map(|j| {
                    values.get(j).and_then(Value::as_f64).unwrap_or_else(|| panic!("{name}: MuJoCo has no joint {j}"))
                })
                .collect();
            // Pusher's object and goal slide on their own joints, in trees the loader drops.
            let dropped = if name == "pusher" { 4 } else { 0 };
            assert_eq!(q.len() + dropped, values.len(), "{name}: every MuJoCo hinge and slide of the arm is a joint");
            let poses = model.link_poses(&q).unwrap();
            for (frame, pose) in configuration["frames"].as_object().unwrap() {
                let Ok(link) = model.link_id(frame) else {
                    // Bodies of a tree the loader drops (Pusher's object and goal).
                    assert!(
                        name == "pusher" && ["object", "goal"].contains(&frame.as_str()),
                        "{name}: no frame {frame}"
                    );
                    continue;
                };
                let ours = poses.get(link);
                let p = vector(&pose["position"]);
                let r = vector(&pose["rotation"]);
                let r = Matrix3::from_row_slice(&r);
                let dp = (ours.translation.vector - Vector3::new(p[0], p[1], p[2])).amax();
                let dr = (ours.rotation.to_rotation_matrix().matrix() - r).amax();
                worst = worst.max(dp).max(dr);
                assert!(dp < 1e-9 && dr < 1e-9, "{name} {frame}: position off {dp:e} m, rotation off {dr:e}");
                frames += 1;
            }
        }
        eprintln!("{name}: {frames} body and site poses, worst {worst:.1e}");
        for body in robot["bodies"].as_array().unwrap() {
            let body_name = body["name"].as_str().unwrap();
            let Ok(link) = model.link_id(body_name) else { continue };
            let mass = body["mass"].as_f64().unwrap();
            let repaired = model.repairs().iter().any(|r| r.element == format!("link '{body_name}'"));
            if mass == 0.0 || repaired {
                continue; // a frame, or a link whose inertia the simulator's floors raised (reported)
            }
            let tolerance = if body["written"].as_bool().unwrap() { 1e-9 } else { 1e-6 };
            let ours = model.links()[link.0].inertial;
            let relative = |a: f64, b: f64, scale: f64| (a - b).abs() / scale.max(1e-12);
            assert!(
                relative(ours.mass, mass, mass) < tolerance,
                "{name} {body_name}: mass {} vs MuJoCo's {mass}",
                ours.mass
            );
            let com = vector(&body["com"]);
            let dc = (ours.com - Vector3::new(com[0], com[1], com[2])).amax();
            assert!(dc < tolerance, "{name} {body_name}: centre of mass off by {dc:e} m");
            let inertia = Matrix3::from_row_slice(&vector(&body["inertia"]));
            let di = (ours.inertia - inertia).amax();
            assert!(
                relative(di, 0.0, inertia.amax()) < tolerance,
                "{name} {body_name}: inertia off by {di:e}: {} vs {inertia}",
                ours.inertia
            );
        }
    }
}

/// A fresh directory under the test target's temporary directory.
fn dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn the_model_carries_keyframe_efforts_damping_sites_and_says_what_it_left_out() {
    let choice = reachlab::model::RobotChoice::named(FEATURES);
    let model = choice.load().unwrap();
    let names: Vec<&str> = model.joint_names().collect();
    assert_eq!(names, ["shoulder", "elbow", "slide", "joint3"], "unnamed joints are named by MuJoCo's id");
    // The `home` keyframe, not the first, is the rest posture.
    let rest: Vec<(String, f64)> = model.profile().rest.clone();
    let expected = [("shoulder", 0.1), ("elbow", 0.2), ("slide", 0.03), ("joint3", 0.4)];
    assert_eq!(rest, expected.map(|(n, v)| (n.to_string(), v)));
    let joint = |name: &str| model.joints().iter().find(|j| j.name == name).unwrap();
    // A motor's ctrlrange × gear (15) under the joint's actuatorfrcrange (12), a position
    // actuator's forcerange × gear; no actuator: the default.
    assert_eq!(joint("shoulder").limits.effort, 12.0);
    assert_eq!(joint("elbow").limits.effort, 14.0);
    assert_eq!(joint("joint3").limits.effort, reachlab::model::DEFAULT_EFFORT);
    // A velocity actuator's range is the joint's velocity limit; none: the default.
    assert_eq!(joint("slide").limits.velocity, 0.3);
    assert_eq!(joint("joint3").limits.velocity, reachlab::model::DEFAULT_VELOCITY[0]);
    // Degrees (the compiler's unit) to radians, the class's range and damping.
    assert!((joint("shoulder").limits.upper - 90f64.to_radians()).abs() < 1e-15);
    assert!((joint("elbow").limits.lower + 120f64.to_radians()).abs() < 1e-15);
    assert_eq!(joint("elbow").damping, 0.5);
    assert!(joint("joint3").limits.lower.is_infinite(), "a hinge without a range is continuous");
    model.link_id("tool").expect("a site is a frame");
    let repairs: Vec<String> = model.repairs().iter().map(ToString::to_string).collect();
    let reported = |what: &str| repairs.iter().any(|r| r.contains(what));
    assert!(reported("<geom name=\"floor\">") && reported("features.xml:11"), "{repairs:?}");
    assert!(reported("is an ellipsoid"), "{repairs:?}");
    // Strict refuses what the URDF cannot carry.
    let strict = reachlab::model::RobotChoice { strict: true, ..choice };
    let e = strict.load().unwrap_err().to_string();
    assert!(e.contains("floor") && e.contains("strict"), "{e}");
}

#[test]
fn an_mjcf_robot_runs_an_episode_that_replays_bit_for_bit_with_its_meshes_embedded() {
    use reachlab::engine::replay::{Verdict, verify};
    let Some(corpus) = common::mjcf_data() else { return };
    let panda = model_path(&corpus, "panda");
    let model = reachlab::model::RobotChoice::named(panda.to_str().unwrap()).load().unwrap();
    let out = dir("mjcf_replay");
    let path = out.join("reach.mcap");
    let task = reachlab::tasks::make_task("reach", &model).unwrap();
    let mut engine = reachlab::engine::Engine::new(&model, task, reachlab::sim::SimConfig::default()).unwrap();
    let mut c = reachlab::controllers::make_controller("dls", &model).unwrap();
    let metrics = reachlab::engine::run_episode(&mut engine, c.as_mut(), 3, Some(&path)).unwrap();
    assert!(metrics.success, "the robosuite Panda reaches: {metrics:?}");
    // The meshes travel in the file: replay reads none from disk.
    let bytes = std::fs::read(&path).unwrap();
    assert!(bytes.windows(9).any(|w| w == b"link0.stl"), "the meshes are attached");
    assert_eq!(verify(&path).unwrap(), Verdict::Identical { steps: metrics.steps });
}

/// Writes `files` (name, text) into a fresh directory; returns the first's path.
fn write_model(name: &str, files: &[(&str, &str)]) -> PathBuf {
    let d = dir(name);
    for (file, text) in files {
        std::fs::write(d.join(file), text).unwrap();
    }
    d.join(files[0].0)
}

#[test]
fn a_malformed_model_gets_an_error_naming_the_element_and_file() {
    let body = |inner: &str| format!("<mujoco><worldbody><body name=\"b\">{inner}</body></worldbody></mujoco>");
    let cases: Vec<(&str, String, &[&str])> = vec![
        ("unknown", body("<gizmo/>"), &["<gizmo>", "unknown element", "m.xml:1"]),
        ("number", body("<joint name=\"j\" range=\"0 x\"/><geom size=\"0.1\"/>"), &["<joint name=\"j\">", "range=\"0 x\""]),
        ("type", body("<joint name=\"j\" type=\"screw\"/>"), &["type=\"screw\"", "hinge, slide, ball, free"]),
        ("ball", body("<joint name=\"j\" type=\"ball\"/>"), &["ball joints are not supported"]),
        ("class", body("<geom class=\"nope\" size=\"0.1\"/>"), &["class 'nope' is not a defined class", "main"]),
        (
            "childclass",
            "<mujoco><worldbody><body childclass=\"nope\"><geom size=\"0.1\"/></body></worldbody></mujoco>".into(),
            &["childclass 'nope' is not a defined class"],
        ),
        ("size", body("<geom type=\"box\" size=\"0.1 0.1\"/>"), &["half-size z", "size[2]"]),
        ("orientation", body("<geom size=\"1\" quat=\"1 0 0 0\" euler=\"0 0 0\"/>"), &["quat and euler"]),
        (
            "mesh",
            "<mujoco><asset><mesh name=\"m\" file=\"absent.stl\"/></asset><worldbody><body><geom type=\"mesh\" mesh=\"m\"/></body></worldbody></mujoco>".into(),
            &["absent.stl", "cannot read"],
        ),
        ("unnamed mesh", body("<geom type=\"mesh\" mesh=\"x\"/>"), &["mesh 'x' is not an <asset> mesh"]),
        ("xml", "<mujoco><worldbody>".into(), &["not well-formed XML", "m.xml"]),
        ("root", "<robot name=\"r\"/>".into(), &["<robot>", "a URDF's is <robot>"]),
        ("empty", "<mujoco><worldbody/></mujoco>".into(), &["has no <body>"]),
    ];
    for (label, text, needles) in &cases {
        let path = write_model(&format!("mjcf_bad_{}", label.replace(' ', "_")), &[("m.xml", text)]);
        let e = RobotModel::load(&path, &UrdfOptions::default()).expect_err(label).to_string();
        for needle in *needles {
            assert!(e.contains(needle), "{label}: {e:?} lacks {needle:?}");
        }
    }
    // An include cycle, and elements nested deeper than any model.
    let cycle = write_model(
        "mjcf_bad_cycle",
        &[
            ("m.xml", "<mujoco><include file=\"a.xml\"/></mujoco>"),
            ("a.xml", "<mujoco><include file=\"m.xml\"/></mujoco>"),
        ],
    );
    let e = RobotModel::load(&cycle, &UrdfOptions::default()).unwrap_err().to_string();
    assert!(e.contains("include cycle") && e.contains("a.xml:1"), "{e}");
    let deep = format!("<mujoco><worldbody>{}{}</worldbody></mujoco>", "<body>".repeat(5000), "</body>".repeat(5000));
    let e = RobotModel::load(write_model("mjcf_bad_deep", &[("m.xml", &deep)]), &UrdfOptions::default()).unwrap_err();
    assert!(e.to_string().contains("nested more than"), "{e}");
    // Deep through includes: each file shallow, the spliced tree not.
    let nest = |n: usize, inner: &str| format!("{}{inner}{}", "<body>".repeat(n), "</body>".repeat(n));
    let outer = format!("<mujoco><worldbody>{}</worldbody></mujoco>", nest(150, "<include file=\"a.xml\"/>"));
    let inner = format!("<mujoco>{}</mujoco>", nest(100, ""));
    let chain = write_model("mjcf_bad_deep_include", &[("m.xml", &outer), ("a.xml", &inner)]);
    let e = RobotModel::load(&chain, &UrdfOptions::default()).unwrap_err().to_string();
    assert!(e.contains("nested more than") && e.contains("a.xml") && e.contains("included at"), "{e}");
}

/// Gymnasium's Pusher-v5 has no gravity (`<option gravity="0 0 0">`): its arm, whose
/// 2 N·m actuators could not hold it up under 9.81 m/s², reaches in reachlab as in
/// MuJoCo, and the episode replays bit for bit (the gravity travels in the profile).
#[test]
fn pushers_arm_keeps_its_files_gravity_reaches_and_replays() {
    use reachlab::engine::replay::{Verdict, verify};
    let Some(corpus) = common::mjcf_data() else { return };
    let pusher = model_path(&corpus, "pusher");
    let model = reachlab::model::RobotChoice::named(pusher.to_str().unwrap()).load().unwrap();
    assert_eq!(model.profile().gravity_z, Some(0.0));
    let path = dir("mjcf_pusher").join("reach.mcap");
    let task = reachlab::tasks::make_task("reach", &model).unwrap();
    let mut engine = reachlab::engine::Engine::new(&model, task, reachlab::sim::SimConfig::default()).unwrap();
    let mut c = reachlab::controllers::make_controller("dls", &model).unwrap();
    let metrics = reachlab::engine::run_episode(&mut engine, c.as_mut(), 1, Some(&path)).unwrap();
    assert!(metrics.success, "Pusher's arm reaches: {metrics:?}");
    assert_eq!(verify(&path).unwrap(), Verdict::Identical { steps: metrics.steps });
}

/// The shipped robosuite xArm7 profile closes its gripper: with robosuite's open jaws the
/// cube slipped between them and `push` failed on these seeds (pinv, no contact in 400
/// steps); closed, the jaws push it home.
#[test]
fn the_robosuite_xarm7_pushes_with_its_gripper_closed() {
    let Some(corpus) = common::mjcf_data() else { return };
    let model = shipped_profile(&corpus, "robosuite_xarm7");
    let driver = model.joint_names().position(|n| n == "gripper0_left_driver_joint").unwrap();
    assert_eq!(model.roles().rest[driver], 0.8, "the rest closes the gripper");
    let names = |name: &str| vec![name.to_string()];
    let sim = reachlab::sim::SimConfig::default();
    let cells =
        reachlab::eval::evaluate(&model, &names("push"), &names("pinv"), &sim, &[100, 101, 102], None, 2).unwrap();
    assert_eq!(cells[0].success_rate, 1.0, "{:?}", cells[0]);
}

/// The shipped profile `assets/robots/NAME.toml`, its `package://robosuite/` in `corpus`.
fn shipped_profile(corpus: &Path, name: &str) -> RobotModel {
    let root = corpus.join("../../..").canonicalize().unwrap();
    let shipped = std::fs::read_to_string(format!("{}/assets/robots/{name}.toml", env!("CARGO_MANIFEST_DIR")))
        .unwrap()
        .replace("package://robosuite/", &format!("{}/robosuite/", root.display()));
    let profile = dir(&format!("mjcf_{name}")).join(format!("{name}.toml"));
    std::fs::write(&profile, shipped).unwrap();
    reachlab::model::RobotChoice::named(profile.to_str().unwrap()).load().unwrap()
}

/// At an unreachable target the Sawyer's stretched arm can roll right_j2 against
/// right_j4 for millimetres of hand motion per radian: damped least squares kept it
/// rolling (never settled: 0 % on 40 seeds), the sharp filter its profile gives `dls`
/// leaves that direction still. The profile's parameters are what every front end's
/// `dls` starts from, a recording replays with them, and `--param` goes over them.
#[test]
fn the_sawyer_settles_at_an_unreachable_target_with_its_profiles_dls() {
    use reachlab::engine::replay::{Verdict, verify};
    let Some(corpus) = common::mjcf_data() else { return };
    let model = shipped_profile(&corpus, "robosuite_sawyer");
    let run = |sharp: bool, seed: u64, record: Option<&Path>| {
        let task = reachlab::tasks::make_task("unreachable", &model).unwrap();
        let mut engine = reachlab::engine::Engine::new(&model, task, reachlab::sim::SimConfig::default()).unwrap();
        let mut c = reachlab::controllers::make_controller("dls", &model).unwrap();
        let own = c.params().into_iter().find(|p| p.name == "sharp_filter").unwrap();
        assert_eq!(own.value.to_string(), "true", "the profile's dls");
        if !sharp {
            // Damped least squares as on any other robot: its default λ, scaled by reach.
            let lambda =
                reachlab::controllers::Dls::DEFAULT_LAMBDA * reachlab::model::Workspace::of(&model).unwrap().scale;
            let plain = [("sharp_filter", "false".to_string()), ("lambda", lambda.to_string())];
            c.set_params(&plain.into_iter().map(|(k, v)| (k.to_string(), v)).collect()).unwrap();
        }
        reachlab::engine::run_episode(&mut engine, c.as_mut(), seed, record).unwrap()
    };
    let path = dir("mjcf_sawyer_unreachable").join("unreachable.mcap");
    for seed in 0..3 {
        let m = run(true, seed, (seed == 0).then_some(path.as_path()));
        assert!(m.success, "seed {seed}, the sharp filter: {m:?}");
        assert!(!run(false, seed, None).success, "seed {seed}: damped least squares settled after all");
    }
    assert!(matches!(verify(&path).unwrap(), Verdict::Identical { .. }));
}
