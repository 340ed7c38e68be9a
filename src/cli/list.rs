//! `reachlab list`: every task and controller with parameters, defaults and units, and
//! the shipped robots.

use reachlab::controllers::{CONTROLLERS, make_controller};
use reachlab::gym::{ActionMode, ENVS, Env, EnvConfig};
use reachlab::tasks::{TASKS, make_task};
use reachlab::{Result, RobotModel};

pub fn run() -> Result<()> {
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
