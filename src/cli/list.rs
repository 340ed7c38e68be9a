//! `reachlab list`: every task and controller with parameters, defaults and units, and
//! the shipped robots; `reachlab list --robot X`: one robot's profile (as a profile
//! file's TOML), collision hulls and self-collision pairs.

use super::settings::{PhysicsArgs, RobotArgs};
use reachlab::controllers::{CONTROLLERS, make_controller};
use reachlab::gym::{ActionMode, ENVS, Env, EnvConfig};
use reachlab::model::{Geometry, Workspace};
use reachlab::sim::{PairClass, Sim, SimConfig};
use reachlab::tasks::{TASKS, make_task};
use reachlab::{Result, RobotModel};

#[derive(clap::Args, Debug)]
pub struct ListArgs {
    /// With --robot: list that robot instead.
    #[command(flatten)]
    robot: RobotArgs,
    /// The simulator settings the robot's colliders are built with (hull cap, pairs).
    #[command(flatten)]
    physics: PhysicsArgs,
}

pub fn run(args: ListArgs) -> Result<()> {
    if args.robot.given() {
        return list_robot(&args);
    }
    let model = RobotModel::humanoid()?;
    out!("controllers:");
    for name in CONTROLLERS {
        let c = make_controller(name, &model)?;
        out!("  {name}");
        for p in c.params() {
            out!("    --param {}={}   [{}] {}", p.name, p.value, p.unit, p.doc);
        }
    }
    out!("tasks:");
    for name in TASKS {
        let t = make_task(name, &model)?;
        out!("  {name}: {}", t.description());
        out!("    time limit {} s · error in {}", t.time_limit(), t.error_unit());
        out!("    rewards: {}", t.reward_terms().join(", "));
        out!("    observation: {}", t.observation_names().join(", "));
        for (k, v) in t.params() {
            out!("    {k} = {v}");
        }
    }
    out!("gym envs (reachlab::make(NAME, config)): one per task");
    for name in ENVS {
        let env = reachlab::make(name, EnvConfig::default())?;
        out!("  {name}: observation [{}] float32", env.observation_space().dim());
    }
    let modes = [ActionMode::JointVelocity, ActionMode::hand_velocity(), ActionMode::residual()];
    let modes: Vec<String> = modes.iter().map(|m| format!("{} [{}]", m.name(), m.dim(13))).collect();
    out!("  action modes: {}", modes.join(", "));
    out!("robots (--robot NAME, or a URDF with --hand LINK, or a robot profile .toml):");
    for name in reachlab::model::SHIPPED_ROBOTS {
        let robot = reachlab::model::RobotChoice::named(name).load()?;
        let p = robot.profile();
        out!(
            "  {name}: {} DoF, hand '{}', {} arm joints, gaze {}",
            robot.dof(),
            p.hand,
            p.arm_joints.len(),
            p.gaze.as_ref().map_or("none", |g| g.frame.as_str())
        );
    }
    Ok(())
}

/// One robot: its profile, each collision mesh's hull and the self-collision pairs.
fn list_robot(args: &ListArgs) -> Result<()> {
    let model = args.robot.load()?;
    let mut config = SimConfig::default();
    args.physics.apply(&mut config)?;
    out!(
        "# {}: {} DoF; its profile as a robot profile file's TOML (add `urdf = \"PATH\"`):",
        model.name(),
        model.dof()
    );
    for line in model.profile().to_toml().lines() {
        out!("{line}");
    }
    let ws = Workspace::of(&model)?;
    out!("");
    out!(
        "# tasks on it: lengths × {:.3} (its reach over the humanoid's), deadlines × {:.2} (its pace)",
        ws.scale,
        ws.pace
    );
    let cap = config.hull_vertices as usize;
    out!("");
    out!(
        "# collision meshes: convex-hull vertices exact → used (hull_vertices = {cap}), farthest exact vertex outside"
    );
    for link in model.links() {
        for (_, geometry) in &link.collisions {
            if let Geometry::Mesh { filename, mesh: Some(mesh), .. } = geometry {
                match mesh.hull(cap) {
                    Some(h) => out!(
                        "#   {}: {}: {} → {}, {:.2} mm",
                        link.name,
                        filename,
                        h.exact_vertices,
                        h.vertices.len(),
                        1e3 * h.error
                    ),
                    None => out!("#   {}: {}: flat, no hull", link.name, filename),
                }
            }
        }
    }
    let sim = Sim::new(&model, config)?;
    let pairs: Vec<(&str, &str, PairClass)> = sim.collision_pairs().collect();
    let checked = pairs.iter().filter(|p| !p.2.ignored()).count();
    out!("");
    out!("# self-collision: {checked} of {} pairs of collision bodies checked", pairs.len());
    for (a, b, class) in pairs {
        out!("#   {a} – {b}: {}", class.name());
    }
    Ok(())
}
