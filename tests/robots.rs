//! The robot corpus: every URDF of the `example-robot-data` package (real robots with
//! STL, OBJ and DAE meshes), loaded as a user would, against Pinocchio.
//!
//! `.ci/run` installs the package into its venv; elsewhere set `REACHLAB_ROBOT_DATA` to
//! its `share/example-robot-data/robots` directory (without either, the test says so and
//! passes; under CI it fails). The reference, `tests/fixtures/robots/pinocchio.json`, is
//! the output of `tests/python/robot_fixtures.py` (Pinocchio 4.1).

use reachlab::RobotModel;
use reachlab::model::{Geometry, UrdfOptions};
use reachlab::sim::{Sim, SimConfig};
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::PathBuf;
use std::time::Instant;

/// URDFs that load for kinematics but cannot be simulated, and why (besides those with
/// no moving joints: free-flying bodies, and reachlab's robots are fixed-base).
const NOT_SIMULATED: &[(&str, &str, &str)] = &[(
    "romeo_description/urdf/romeo_laas_small.urdf",
    "no such file",
    "its visual meshes are Ogre .mesh files at file:///usr/Romeo/..., not in the package",
)];

mod common;

/// The `example-robot-data` robots directory, if this machine has it, and the fixture.
fn corpus() -> Option<(PathBuf, Value)> {
    let dir = common::robot_data()?;
    let fixture =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures/robots/pinocchio.json")).unwrap();
    Some((dir, serde_json::from_str(&fixture).unwrap()))
}

/// The robot `robot` (a path, as `--robot` takes it) with `hand`, its meshes found in the
/// corpus whose robots directory is `dir`.
fn load_robot(dir: &std::path::Path, robot: &str, hand: Option<&str>) -> RobotModel {
    let share = dir.parent().and_then(|p| p.parent()).unwrap().to_path_buf();
    let choice = reachlab::model::RobotChoice {
        package_path: vec![share],
        hand: hand.map(String::from),
        ..reachlab::model::RobotChoice::named(robot)
    };
    choice.load().unwrap_or_else(|e| panic!("{robot}: {e}"))
}

/// The success rate of `controller` on `task` over `seeds` (recording into `record`).
fn success_rate(
    model: &RobotModel,
    task: &str,
    controller: &str,
    seeds: &[u64],
    record: Option<&std::path::Path>,
) -> f64 {
    let names = |name: &str| vec![name.to_string()];
    let cells =
        reachlab::eval::evaluate(model, &names(task), &names(controller), &SimConfig::default(), seeds, record, 2)
            .unwrap_or_else(|e| panic!("{} {task}: {e}", model.name()));
    cells[0].success_rate
}

/// The contacts after one physics step at the robot's rest posture beside the tasks'
/// table.
fn contacts_at_rest(model: &RobotModel) -> reachlab::scene::ContactSummary {
    let mut sim = Sim::new(model, SimConfig::default()).unwrap();
    let workspace = reachlab::tasks::Workspace::of(model).unwrap();
    sim.add_object(reachlab::tasks::common::placed(&workspace, reachlab::tasks::table())).unwrap();
    sim.reset(&model.roles().rest).unwrap();
    sim.step().unwrap();
    sim.contacts()
}

/// The value a recording made before `task`'s setting `field` existed rebuilds it with.
fn recorded_default(task: &str, field: &str) -> Option<String> {
    let mut recorded = BTreeMap::new();
    reachlab::engine::compat::fill_task_settings(task, &mut recorded);
    recorded.remove(field)
}

fn floats(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

#[test]
fn every_urdf_pinocchio_loads_loads_here_with_the_same_kinematics() {
    let Some((dir, fixture)) = corpus() else { return };
    let robots = fixture["robots"].as_array().unwrap();
    let on_disk = walk(&dir);
    assert_eq!(on_disk.len(), robots.len(), "the fixture and the installed package list different URDFs");
    let kinematics_only = UrdfOptions::kinematics();
    let (mut loaded, mut pinocchio, mut worst) = (0, 0, 0.0f64);
    for robot in robots {
        let rel = robot["urdf"].as_str().unwrap();
        let path = dir.join(rel);
        let Some(configurations) = robot["configurations"].as_array() else {
            assert!(RobotModel::load(&path, &kinematics_only).is_err(), "{rel}: Pinocchio refuses it, we load it");
            continue;
        };
        pinocchio += 1;
        let model = RobotModel::load(&path, &kinematics_only).unwrap_or_else(|e| panic!("{rel}: {e}"));
        loaded += 1;
        assert_eq!(model.dof() as u64, robot["dof"].as_u64().unwrap(), "{rel}: degrees of freedom");
        for configuration in configurations {
            let mut q = vec![0.0; model.dof()];
            for (name, value) in configuration["q"].as_object().unwrap() {
                q[model.joint_id(name).unwrap_or_else(|e| panic!("{rel}: {e}")).0] = value.as_f64().unwrap();
            }
            let poses = model.link_poses(&q).unwrap();
            for (link, pose) in configuration["leaves"].as_object().unwrap() {
                let ours = poses.get(model.link_id(link).unwrap_or_else(|e| panic!("{rel}: {e}")));
                let p = floats(&pose["position"]);
                let r = floats(&pose["rotation"]);
                let rot = ours.rotation.to_rotation_matrix();
                for i in 0..3 {
                    worst = worst.max((ours.translation.vector[i] - p[i]).abs());
                    for k in 0..3 {
                        worst = worst.max((rot[(i, k)] - r[3 * i + k]).abs());
                    }
                }
                assert!(worst < 1e-9, "{rel}: link '{link}' differs from Pinocchio by {worst:e}");
            }
        }
    }
    eprintln!("{loaded} of {pinocchio} URDFs Pinocchio loads load here; worst pose difference {worst:.1e}");
    assert_eq!(loaded, pinocchio);
}

#[test]
fn every_urdf_with_its_meshes_builds_a_simulation_and_each_repair_is_listed() {
    let Some((dir, fixture)) = corpus() else { return };
    let mut repairs: BTreeMap<String, usize> = BTreeMap::new();
    let mut largest = (0, String::new());
    let mut table = String::from(
        "| robot | DoF | meshes | repairs | load (ms) | first Sim::new (ms) |\n|---|---|---|---|---|---|\n",
    );
    for robot in fixture["robots"].as_array().unwrap().iter().filter(|r| r.get("dof").is_some()) {
        let rel = robot["urdf"].as_str().unwrap();
        let start = Instant::now();
        let loaded = RobotModel::from_urdf_file(dir.join(rel));
        let load_ms = start.elapsed().as_secs_f64() * 1e3;
        let built = loaded.and_then(|model| Ok((Sim::new(&model, SimConfig::default())?, model)));
        let build_ms = start.elapsed().as_secs_f64() * 1e3 - load_ms;
        let no_joints = (robot["dof"] == 0).then_some((rel, "has no moving joints", "no moving joints"));
        if let Some((_, error, why)) = NOT_SIMULATED.iter().copied().find(|(r, ..)| *r == rel).or(no_joints) {
            let err = built.err().unwrap_or_else(|| panic!("{rel} is listed as not simulated, but it is")).to_string();
            assert!(err.contains(error), "{rel}: {err}");
            table += &format!("| `{rel}` | {} | — | — | — | not simulated: {why} |\n", robot["dof"]);
            continue;
        }
        let (mut sim, model) = built.unwrap_or_else(|e| panic!("{rel}: {e}"));
        for r in model.repairs() {
            let kind = r.problem.split_once(" (").map_or(r.problem.as_str(), |p| p.0);
            let kind = if kind.starts_with("has principal moments") { kind.rsplit(", ").next().unwrap() } else { kind };
            *repairs.entry(kind.to_string()).or_default() += 1;
        }
        let meshes = model.meshes().len();
        for (key, mesh) in model.meshes() {
            if mesh.triangles.len() > largest.0 {
                largest = (mesh.triangles.len(), key);
            }
        }
        for _ in 0..5 {
            sim.step().unwrap_or_else(|e| panic!("{rel}: {e}"));
        }
        let strict = UrdfOptions { strict: true, ..UrdfOptions::default() };
        match RobotModel::load(dir.join(rel), &strict) {
            Ok(_) => assert!(model.repairs().is_empty(), "{rel}: strict loads a URDF that needed repairs"),
            Err(e) => assert!(e.to_string().contains("strict"), "{rel}: {e}"),
        }
        table += &format!(
            "| `{rel}` | {} | {meshes} | {} | {load_ms:.0} | {build_ms:.0} |\n",
            model.dof(),
            model.repairs().len()
        );
    }
    eprintln!("{table}\nrepairs by kind: {repairs:?}\nlargest mesh: {} triangles ({})", largest.0, largest.1);
    let collision_meshes = |m: &RobotModel| {
        m.links().iter().flat_map(|l| &l.collisions).filter(|c| matches!(c.1, Geometry::Mesh { .. })).count()
    };
    let panda = RobotModel::from_urdf_file(dir.join("panda_description/urdf/panda.urdf")).unwrap();
    assert!(collision_meshes(&panda) > 0, "the Panda collides with its meshes");
}

fn walk(dir: &std::path::Path) -> Vec<PathBuf> {
    let mut out = vec![];
    for entry in std::fs::read_dir(dir).unwrap().flatten() {
        let path = entry.path();
        if path.is_dir() {
            out.extend(walk(&path));
        } else if path.extension().is_some_and(|e| e == "urdf") {
            out.push(path);
        }
    }
    out
}

/// The arms of the issue's list and their figures over 20 seeds, each through its
/// shipped profile (`assets/robots/`) with its meshes.
#[test]
fn five_arms_reach_avoid_the_pole_and_push_and_their_recordings_replay() {
    let Some((dir, _)) = corpus() else { return };
    let seeds: Vec<u64> = (0..20).collect();
    let tmp = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("five_arms");
    let mut pushed = vec![];
    for arm in ["panda", "ur5", "ur10", "xarm7", "so101"] {
        let model = load_robot(&dir, &format!("{}/assets/robots/{arm}.toml", env!("CARGO_MANIFEST_DIR")), None);
        let record = tmp.join(arm);
        let rate = |task: &str, controller: &str, record| success_rate(&model, task, controller, &seeds, record);
        let reach = rate("reach", "dls", Some(&record));
        let pole = rate("obstacle_pole", "qp", None);
        let push = rate("push", "dls", None);
        eprintln!(
            "{arm}: reach/dls {:.0} %, obstacle_pole/qp {:.0} %, push/dls {:.0} %",
            100.0 * reach,
            100.0 * pole,
            100.0 * push
        );
        assert!(reach >= 0.9, "{arm}: reach with dls {reach}");
        assert!(pole >= 0.6, "{arm}: obstacle_pole with qp {pole}");
        if model.profile().arm_joints.len() < 6 {
            let e = reachlab::tasks::make_task("reach_pose", &model).err().map(|e| e.to_string()).unwrap_or_default();
            assert!(e.contains("6 degrees of freedom") && e.contains("use `reach`"), "{arm}: reach_pose: {e}");
        }
        if push > 0.5 {
            pushed.push(arm);
        }
        // A recording carries the meshes: it replays bit for bit from the file alone.
        let file = record.join("reach/dls_seed3.mcap");
        let verdict = reachlab::engine::replay::verify(&file).unwrap_or_else(|e| panic!("{arm}: {e}"));
        assert!(matches!(verdict, reachlab::engine::replay::Verdict::Identical { .. }), "{arm}: {verdict:?}");
    }
    assert!(pushed.len() >= 2, "push succeeds on more than half the seeds only on {pushed:?}");
}

/// The robot profile docs/robots.md shows loads as it is (with the package path set).
#[test]
fn the_documented_robot_profile_loads() {
    let Some((dir, _)) = corpus() else { return };
    let share = dir.parent().and_then(|p| p.parent()).unwrap().to_path_buf();
    let doc = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/robots.md")).unwrap();
    let start = doc.find("```toml\n").unwrap() + "```toml\n".len();
    let toml = &doc[start..start + doc[start..].find("```").unwrap()];
    let path = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("documented_profile.toml");
    std::fs::write(&path, toml.replace("package_path = [\"../share\"]", &format!("package_path = [{:?}]", share)))
        .unwrap();
    let robot = reachlab::model::RobotChoice::named(path.to_str().unwrap()).load().unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(robot.profile().hand, "panda_hand_tcp");
    assert_eq!(robot.roles().acceleration[1], 7.5);
    robot.posture("stretched").unwrap();
}

/// The SO-101's collision meshes (up to 4,841 hull vertices) collide as hulls of at
/// most 64 of them, each within 3.1 mm of its exact hull; the sampled allowed-collision
/// matrix leaves out pairs, the same from the cache as computed; `reachlab list
/// --robot` shows what docs/robots.md says it shows, and the profile it prints loads
/// back as the same profile.
#[test]
fn a_mesh_arm_collides_as_capped_hulls_and_lists_them_with_its_collision_pairs() {
    let Some((dir, _)) = corpus() else { return };
    let share = dir.parent().and_then(|p| p.parent()).unwrap().to_path_buf();
    let profile = format!("{}/assets/robots/so101.toml", env!("CARGO_MANIFEST_DIR"));
    let model = load_robot(&dir, &profile, None);
    let mut most = 0;
    for link in model.links() {
        for (_, geometry) in &link.collisions {
            if let Geometry::Mesh { mesh: Some(mesh), filename, .. } = geometry {
                let capped = mesh.hull(64).unwrap();
                let exact = mesh.hull(0).unwrap();
                assert!(capped.vertices.len() <= 64 && capped.error <= 3.1e-3, "{filename}: {capped:?}");
                assert_eq!((exact.vertices.len(), exact.error), (capped.exact_vertices, 0.0), "{filename}");
                // A subset of the exact hull's vertices: inside it.
                assert!(capped.vertices.iter().all(|v| exact.vertices.contains(v)), "{filename}");
                most = most.max(exact.vertices.len());
            }
        }
    }
    assert!(most > 4000, "the SO-101's largest hull has {most} vertices");

    let pairs = |config: SimConfig| -> Vec<(String, String, reachlab::sim::PairClass)> {
        let sim = Sim::new(&model, config).unwrap();
        sim.collision_pairs().map(|(a, b, c)| (a.to_string(), b.to_string(), c)).collect()
    };
    let sampled = pairs(SimConfig::default());
    let unsampled = pairs(SimConfig { sampled_collision_pairs: false, ..SimConfig::default() });
    let skipped = |p: &[(String, String, reachlab::sim::PairClass)]| p.iter().filter(|x| x.2.ignored()).count();
    assert!(skipped(&sampled) > skipped(&unsampled), "{sampled:?}");
    // Pairs left out without sampling stay left out for the same reason.
    for (with, without) in sampled.iter().zip(&unsampled) {
        assert!(!without.2.ignored() || with.2 == without.2, "{with:?} vs {without:?}");
    }
    assert_eq!(pairs(SimConfig::default()), sampled, "from the process cache");

    let bin = env!("CARGO_BIN_EXE_reachlab");
    let cache = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("so101_cache");
    let _ = std::fs::remove_dir_all(&cache);
    let list = || {
        let o = std::process::Command::new(bin)
            .args(["list", "--robot", &profile])
            .env("REACHLAB_PACKAGE_PATH", &share)
            .env("REACHLAB_CACHE_DIR", &cache)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8(o.stdout).unwrap()
    };
    let (computed, cached) = (list(), list());
    assert_eq!(computed, cached, "a second process reads the disk cache and lists the same");
    assert!(std::fs::read_dir(cache.join("hulls")).unwrap().count() > 10 && cache.join("pairs").is_dir());
    let doc = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/robots.md")).unwrap();
    let (_, after) = doc.split_once("```text\n$ reachlab list --robot assets/robots/so101.toml\n").unwrap();
    for line in after.split_once("```").unwrap().0.lines().filter(|l| *l != "…") {
        assert!(computed.lines().any(|l| l == line), "docs/robots.md shows '{line}', not in:\n{computed}");
    }
    let checked = sampled.iter().filter(|p| !p.2.ignored()).count();
    assert!(computed.contains(&format!("# self-collision: {checked} of {} pairs", sampled.len())), "{computed}");

    let frozen = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("so101_frozen.toml");
    let urdf = "package://example-robot-data/robots/so_arm_description/urdf/so101.urdf";
    let body: String = computed.lines().filter(|l| !l.starts_with('#')).map(|l| format!("{l}\n")).collect();
    std::fs::write(&frozen, format!("urdf = {urdf:?}\n{body}")).unwrap();
    let back = load_robot(&dir, frozen.to_str().unwrap(), None);
    let sorted = |p: &reachlab::RobotProfile| {
        let mut p = p.clone();
        p.rest.sort_by(|a, b| a.0.cmp(&b.0));
        p.acceleration_limits.sort_by(|a, b| a.0.cmp(&b.0));
        p.postures.sort_by(|a, b| a.0.cmp(&b.0));
        p.postures.iter_mut().for_each(|(_, values)| values.sort_by(|a, b| a.0.cmp(&b.0)));
        p
    };
    assert_eq!(sorted(back.profile()), sorted(model.profile()));
}

/// The Kinova's rest-seeded start postures for the wall and the pole always put its
/// wrist within 3 cm of the obstacle, so those tasks had no start; the extra IK starts
/// (`start_searches`) find one on every seed, and the detour gets past the wall. A
/// recording made before them rebuilds its task with one IK start.
#[test]
fn the_kinova_finds_start_postures_clear_of_the_wall_and_the_pole() {
    let Some((dir, _)) = corpus() else { return };
    let model = load_robot(&dir, &format!("{}/assets/robots/kinova.toml", env!("CARGO_MANIFEST_DIR")), None);
    let names = |list: &[&str]| list.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    let seeds: Vec<u64> = (0..6).collect();
    let cells = reachlab::eval::evaluate(
        &model,
        &names(&["obstacle_wall", "obstacle_pole"]),
        &names(&["detour"]),
        &SimConfig::default(),
        &seeds,
        None,
        2,
    )
    .unwrap();
    for c in &cells {
        assert!(c.infeasible.is_none(), "{}: {:?}", c.task, c.infeasible);
        assert!(c.success_rate >= 0.5, "{}: {}", c.task, c.success_rate);
    }
    assert_eq!(recorded_default("obstacle_wall", "start_searches").as_deref(), Some("1"));
}

/// Every shipped profile's rest posture, where episodes start, is clear of the tasks'
/// table: after one physics step at rest no link touches it (the Z1's rest once put its
/// gripper 10 cm into the table, and every task began in contact).
#[test]
fn every_shipped_profile_rests_clear_of_the_table() {
    let Some((dir, _)) = corpus() else { return };
    for arm in ["panda", "ur5", "ur10", "xarm7", "so101", "z1", "kinova"] {
        let model = load_robot(&dir, &format!("{}/assets/robots/{arm}.toml", env!("CARGO_MANIFEST_DIR")), None);
        let contacts = contacts_at_rest(&model);
        assert_eq!(contacts.robot_scene_pairs, 0, "{arm} rests touching the table: {contacts:?}");
    }
}

/// Three arms that have no profile in `assets/robots/`, loaded as bare URDFs with at most
/// `--hand`: a 6-DoF arm (UR3), a 7-DoF arm (Baxter's right arm) and a humanoid's arm
/// with its torso fixed (Talos's left arm, whose hand is inferred: the palm its fingers
/// branch from, with a TCP 15 cm out at its jaws). From the inferred rest posture, which
/// is clear of the table and of the arm itself, `reach` with dls succeeds on at least 90 % of 20 seeds and
/// `obstacle_pole` with the QP on at least 60 % (the issue's must-hold; at q = 0 they
/// scored 0–85 % and 0–95 %).
#[test]
fn bare_urdfs_reach_and_pass_the_pole_from_their_inferred_rest() {
    let Some((dir, _)) = corpus() else { return };
    let seeds: Vec<u64> = (0..20).collect();
    for (urdf, hand, inferred_hand) in [
        ("ur_description/urdf/ur3_robot.urdf", None, "ee_link"),
        ("baxter_description/urdf/baxter.urdf", Some("right_gripper"), "right_gripper"),
        ("talos_data/robots/talos_left_arm.urdf", None, "gripper_left_base_link"),
    ] {
        let model = load_robot(&dir, dir.join(urdf).to_str().unwrap(), hand);
        assert_eq!(model.profile().hand, inferred_hand, "{urdf}");
        assert_eq!(model.profile().tcp.is_some(), urdf.contains("talos"), "{urdf}: tcp {:?}", model.profile().tcp);
        assert!(!model.profile().rest.is_empty(), "{urdf}: no rest inferred");
        let again = load_robot(&dir, dir.join(urdf).to_str().unwrap(), hand);
        assert_eq!(again.profile(), model.profile(), "{urdf}: the inference is deterministic");
        // The rest touches neither the table nor the arm itself.
        let contacts = contacts_at_rest(&model);
        assert_eq!((contacts.robot_scene_pairs, contacts.self_pairs), (0, 0), "{urdf} at rest: {contacts:?}");
        let rate = |task: &str, controller: &str| success_rate(&model, task, controller, &seeds, None);
        let (reach, pole) = (rate("reach", "dls"), rate("obstacle_pole", "qp"));
        eprintln!("{urdf}: reach/dls {:.0} %, obstacle_pole/qp {:.0} %", 100.0 * reach, 100.0 * pole);
        assert!(reach >= 0.9, "{urdf}: reach with dls {reach}");
        assert!(pole >= 0.6, "{urdf}: obstacle_pole with qp {pole}");
    }
}

/// On a left arm the humanoid's reach sector (to the right of the shoulder) is partly out
/// of reach: with `reachable_targets` off, some of Talos's left-arm targets are more than
/// 5 mm beyond what position IK within the limits attains; with it (the default) none is.
/// A recording made before the setting rebuilds its task with it off.
#[test]
fn reach_targets_out_of_an_arms_reach_are_redrawn() {
    use rand::SeedableRng;
    let Some((dir, _)) = corpus() else { return };
    let model = load_robot(&dir, dir.join("talos_data/robots/talos_left_arm.urdf").to_str().unwrap(), None);
    let hand = model.roles().hand;
    let unreachable = |reachable_targets: &str| {
        let params = BTreeMap::from([("reachable_targets".to_string(), reachable_targets.to_string())]);
        let mut task = reachlab::tasks::make_task_with("reach", &model, &params).unwrap();
        let mut sim = Sim::new(&model, SimConfig::default()).unwrap();
        let mut q = vec![0.0; model.dof()];
        (0..20)
            .filter(|&seed| {
                let mut rng = reachlab::tasks::TaskRng::seed_from_u64(seed);
                task.reset(&mut rng, &mut sim, &mut q).unwrap();
                let target = task.goal().hand_position.unwrap();
                // Many starts: the closest approach within the limits, as near as IK finds it.
                let mut draw = reachlab::tasks::TaskRng::seed_from_u64(7);
                let starts: Vec<Vec<f64>> = (0..16)
                    .map(|_| model.limits().map(|l| rand::RngExt::random_range(&mut draw, l.one_turn())).collect())
                    .chain([q.clone(), model.roles().rest.clone()])
                    .collect();
                let (miss, _) = reachlab::ik::hand_position_ik(&model, hand, &target, &starts, 300).unwrap();
                miss > 0.005
            })
            .count()
    };
    assert!(unreachable("false") > 0, "every target was reachable without the check: the test shows nothing");
    assert_eq!(unreachable("true"), 0);
    assert_eq!(recorded_default("reach", "reachable_targets").as_deref(), Some("false"));
}

/// A bare URDF's TCP is inferred from its hand's collision geometry: the farthest point
/// of the hand and its fingers along the approach axis (the way the wrist points). The
/// Panda's hand frame is `panda_hand` (the palm its fingers branch from), and its TCP
/// lies 11.3 cm along z, at the fingertips' ends (Franka's own `panda_hand_tcp`, the
/// fingertips' centre, is at 10.34 cm); a UR's `ee_link`, a flange with no geometry
/// beyond it, gets none. `list --robot` prints it, ready to freeze into a profile.
#[test]
fn a_bare_urdfs_tcp_is_the_farthest_point_of_its_hand_along_the_approach_axis() {
    let Some((dir, _)) = corpus() else { return };
    let load = |urdf: &str| load_robot(&dir, dir.join(urdf).to_str().unwrap(), None);
    let panda = load("panda_description/urdf/panda.urdf");
    assert_eq!(panda.profile().hand, "panda_hand");
    let [x, y, z] = panda.profile().tcp.expect("the Panda's hand has fingers beyond its origin");
    assert!(x == 0.0 && y == 0.0 && (0.105..0.12).contains(&z), "{:?}", panda.profile().tcp);
    assert_eq!(panda.links()[panda.roles().hand.0].name, reachlab::model::TCP_FRAME);
    assert!(panda.profile().to_toml().contains(&format!("tcp = [0, 0, {z}]")), "{}", panda.profile().to_toml());
    assert_eq!(load("ur_description/urdf/ur3_robot.urdf").profile().tcp, None);
}

/// The contact tasks on the arms whose stiff joints made them fail: the UR5, the UR10
/// and the Panda press 5–15 N, and the Panda slides, under the hybrid law (a guarded
/// descent from the standoff, admittance on the force as measured). The Panda's fingers
/// stay on the trunk's multibody (`SimConfig::whole_hand`): split off, a finger hung
/// from a body that cannot yield and was crushed against the table.
#[test]
fn stiff_arms_press_and_slide_with_their_fingers_on_the_trunk() {
    let Some((dir, _)) = corpus() else { return };
    let seeds: Vec<u64> = (100..110).collect();
    let profile = |arm: &str| format!("{}/assets/robots/{arm}.toml", env!("CARGO_MANIFEST_DIR"));
    let panda = load_robot(&dir, &profile("panda"), None);
    let multibodies =
        |whole_hand| Sim::new(&panda, SimConfig { whole_hand, ..SimConfig::default() }).unwrap().multibodies();
    assert_eq!((multibodies(true), multibodies(false)), (1, 2));
    for (arm, task, controller) in [
        ("panda", "press", "pinv"),
        ("panda", "press", "dls_pose"),
        ("panda", "slide", "pinv"),
        ("ur5", "press", "dls"),
        ("ur10", "press", "pinv"),
    ] {
        let model = if arm == "panda" { panda.clone() } else { load_robot(&dir, &profile(arm), None) };
        let rate = success_rate(&model, task, controller, &seeds, None);
        eprintln!("{arm}: {task}/{controller} {:.0} %", 100.0 * rate);
        assert!(rate >= 0.9, "{arm}: {task} with {controller}: {rate}");
    }
}

/// `track`'s path keeps the hand 2 cm (at the humanoid's size) above the table on every
/// arm, so the Z1's and the SO-101's jaws no longer meet it on the low stretches: both
/// track within 1 cm RMS.
#[test]
fn the_tracked_path_stays_above_the_table_and_the_small_arms_track_it() {
    use rand::SeedableRng;
    let Some((dir, _)) = corpus() else { return };
    for arm in ["z1", "so101"] {
        let model = load_robot(&dir, &format!("{}/assets/robots/{arm}.toml", env!("CARGO_MANIFEST_DIR")), None);
        let ws = reachlab::tasks::Workspace::of(&model).unwrap();
        let lowest_allowed = ws.height(reachlab::tasks::TABLE_TOP) + ws.length(0.02) - 1e-9;
        let mut sim = Sim::new(&model, SimConfig::default()).unwrap();
        for seed in 0..10 {
            let mut task = reachlab::tasks::make_task("track", &model).unwrap();
            let mut q = vec![0.0; model.dof()];
            task.reset(&mut reachlab::tasks::TaskRng::seed_from_u64(seed), &mut sim, &mut q).unwrap();
            for i in 0..250 {
                task.update(i as f64 * 0.02, &mut sim).unwrap();
                let z = task.goal().hand_position.unwrap().z;
                assert!(z >= lowest_allowed, "{arm} seed {seed}: the path dips to {z} m, below {lowest_allowed} m");
            }
        }
        let rate = success_rate(&model, "track", "pinv", &(100..110).collect::<Vec<_>>(), None);
        eprintln!("{arm}: track/pinv {:.0} %", 100.0 * rate);
        assert!(rate >= 0.9, "{arm}: track with pinv {rate}");
    }
    assert_eq!(recorded_default("track", "table_clearance").as_deref(), Some("null"));
}

/// The obstacle tasks on the arms that failed them: the QP's damper distances scale with
/// the arm's reach, so the SO-101 no longer starts inside its safety distance (the QP was
/// infeasible from the first tick), and the falling ball falls through the hand's way,
/// not onto the Kinova's wrist before it has moved. dls's damping scales with the reach
/// too.
#[test]
fn the_small_and_the_slow_arm_clear_the_wall_and_the_falling_ball() {
    let Some((dir, _)) = corpus() else { return };
    let seeds: Vec<u64> = (100..110).collect();
    let profile = |arm: &str| format!("{}/assets/robots/{arm}.toml", env!("CARGO_MANIFEST_DIR"));
    let param = |model: &RobotModel, name: &str| {
        let qp = reachlab::controllers::make_controller("qp", model).unwrap();
        qp.params().iter().find(|p| p.name == name).and_then(|p| p.value.as_f64()).unwrap()
    };
    let humanoid = RobotModel::humanoid().unwrap();
    assert_eq!((param(&humanoid, "safety"), param(&humanoid, "influence")), (0.03, 0.15));
    for (arm, task) in [("so101", "obstacle_wall"), ("so101", "obstacle_moving"), ("kinova", "obstacle_moving")] {
        let model = load_robot(&dir, &profile(arm), None);
        let reach = reachlab::tasks::Workspace::of(&model).unwrap().scale;
        assert!((param(&model, "safety") - 0.03 * reach).abs() < 1e-12, "{arm}");
        let rate = success_rate(&model, task, "qp", &seeds, None);
        eprintln!("{arm}: {task}/qp {:.0} %", 100.0 * rate);
        assert!(rate >= 0.9, "{arm}: {task} with qp {rate}");
    }
    assert_eq!(recorded_default("obstacle_moving", "clear_fall").as_deref(), Some("false"));
    // dls's damping scales alike: 5 cm on the humanoid left the UR10 (1.6 times its
    // reach) swinging at an unreachable target.
    let ur10 = load_robot(&dir, &profile("ur10"), None);
    let dls = reachlab::controllers::make_controller("dls", &ur10).unwrap();
    let lambda = dls.params().iter().find(|p| p.name == "lambda").and_then(|p| p.value.as_f64()).unwrap();
    let reach = reachlab::tasks::Workspace::of(&ur10).unwrap().scale;
    assert!((lambda - 0.05 * reach).abs() < 1e-12 && reach > 1.2, "λ {lambda}, reach ×{reach}");
    let rate = success_rate(&ur10, "unreachable", "dls", &seeds, None);
    assert!(rate >= 0.9, "ur10: unreachable with dls {rate}");
}

/// The Kinova's push: its open fingers hang 10 cm below its hand frame at rest, so at the
/// humanoid's 4.5 cm pushing height a finger tip scraped the table (317 of 400 steps, up
/// to 127 N), and its 0.63 rad/s joints move the hand at a third of the humanoid's speed
/// over a reach 1.26 times as long. The hand frame now pushes high enough that the
/// fingers clear the table by 1 cm (`hand_clearance`), and its deadlines stretch by its
/// pace (3, the cap): push 0 → 100 % with pinv on seeds 0–19 and 100–119. Recordings made
/// before either replay with the humanoid's height and seconds.
#[test]
fn the_kinova_pushes_with_its_fingers_clear_of_the_table_in_its_own_time() {
    let Some((dir, _)) = corpus() else { return };
    let kinova = load_robot(&dir, &format!("{}/assets/robots/kinova.toml", env!("CARGO_MANIFEST_DIR")), None);
    let humanoid = RobotModel::humanoid().unwrap();
    let depth = |m: &RobotModel| m.hand_depth(&m.roles().rest).unwrap().unwrap();
    assert!((0.09..0.12).contains(&depth(&kinova)), "the Kinova's fingers hang {} m below", depth(&kinova));
    assert!(depth(&humanoid) < 0.05, "the humanoid's hand hangs {} m below", depth(&humanoid));
    let pace = |m: &RobotModel| reachlab::tasks::Workspace::of(m).unwrap().pace;
    assert_eq!((pace(&humanoid), pace(&kinova)), (1.0, reachlab::model::MAX_PACE));
    let limit = |m: &RobotModel, params: &[(&str, &str)]| {
        let params = params.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect();
        reachlab::tasks::make_task_with("push", m, &params).unwrap().time_limit()
    };
    assert_eq!((limit(&humanoid, &[]), limit(&kinova, &[]), limit(&kinova, &[("paced", "false")])), (8.0, 24.0, 8.0));
    let seeds: Vec<u64> = (100..106).collect();
    let rate = success_rate(&kinova, "push", "pinv", &seeds, None);
    assert!(rate >= 0.9, "the Kinova pushes {rate} with pinv");
    for (task, field, old) in
        [("push", "hand_clearance", "null"), ("push", "paced", "false"), ("reach", "paced", "false")]
    {
        assert_eq!(recorded_default(task, field).as_deref(), Some(old), "{task}.{field}");
    }
}
