//! `reachlab bench [--json]`: the speed figures of this machine (medians of repeats).

use clap::Args;
use rand::SeedableRng;
use reachlab::controllers::{CONTROLLERS, ControlInput, make_controller};
use reachlab::env::gym::{Autoreset, Env, EnvConfig, VecEnv};
use reachlab::env::{Sim, SimConfig};
use reachlab::tasks::make_task;
use reachlab::{Result, RobotModel};
use serde_json::json;
use std::collections::BTreeMap;
use std::time::Instant;

#[derive(Args)]
pub struct BenchArgs {
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
    /// Env steps per measurement.
    #[arg(long, default_value_t = 3000)]
    steps: usize,
    /// Repeats of each measurement (the median is reported).
    #[arg(long, default_value_t = 3)]
    repeats: usize,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    if v.is_empty() { f64::NAN } else { v[v.len() / 2] }
}

/// Env steps per second of `reach` with `joint_velocity` actions (pre-generated uniform
/// samples, as the MuJoCo anchor does), finished episodes reset inside the timing.
fn env_rate(sim: SimConfig, steps: usize) -> Result<f64> {
    let mut env = reachlab::make("reach", EnvConfig { sim, ..Default::default() })?;
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(0);
    let actions: Vec<Vec<f32>> = (0..1000).map(|_| env.action_space().sample(&mut rng)).collect();
    let mut obs = vec![0.0; env.observation_space().dim()];
    env.reset_into(Some(0), &mut obs)?;
    let started = Instant::now();
    for k in 0..steps {
        let s = env.step_into(&actions[k % actions.len()], &mut obs)?;
        if s.terminated || s.truncated {
            env.reset_into(None, &mut obs)?;
        }
    }
    Ok(steps as f64 / started.elapsed().as_secs_f64())
}

/// Env steps per second (all envs together) of a `VecEnv` of `n` `reach` envs.
fn vec_rate(n: usize, steps: usize) -> Result<f64> {
    let mut vec = VecEnv::make("reach", n, EnvConfig::default(), Autoreset::NextStep)?;
    vec.reset(Some(0))?;
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(0);
    let space = reachlab::make("reach", EnvConfig::default())?.action_space().clone();
    let actions: Vec<Vec<f32>> = (0..100).map(|_| (0..n).flat_map(|_| space.sample(&mut rng)).collect()).collect();
    let rounds = steps / n;
    let started = Instant::now();
    for k in 0..rounds {
        vec.step(&actions[k % actions.len()])?;
    }
    Ok((rounds * n) as f64 / started.elapsed().as_secs_f64())
}

/// Median µs of one physics step (one substep of the default dt) of the humanoid alone.
fn physics_step_us(steps: usize) -> Result<f64> {
    let model = RobotModel::humanoid()?;
    let mut sim = Sim::new(&model, SimConfig { substeps: 1, ..SimConfig::default() })?;
    sim.reset(&model.mid_configuration())?;
    let forward: Vec<f64> = model.limits().map(|l| 0.1 * l.velocity).collect();
    let back: Vec<f64> = forward.iter().map(|v| -v).collect();
    let started = Instant::now();
    for k in 0..steps {
        sim.apply(if k % 100 < 50 { &forward } else { &back })?;
        sim.step()?;
    }
    Ok(started.elapsed().as_secs_f64() * 1e6 / steps as f64)
}

/// µs per control tick of every controller at the start of a `reach` episode.
fn control_ticks(ticks: usize) -> Result<BTreeMap<String, f64>> {
    let model = RobotModel::humanoid()?;
    let mut sim = Sim::new(&model, SimConfig::default())?;
    let mut task = make_task("reach", &model)?;
    let mut q = vec![0.0; model.dof()];
    task.reset(&mut <reachlab::tasks::TaskRng as SeedableRng>::seed_from_u64(1), &mut sim, &mut q)?;
    let qd = vec![0.0; model.dof()];
    let mut poses = model.new_link_poses();
    model.forward_kinematics(&q, &mut poses)?;
    let mut qdot = vec![0.0; model.dof()];
    let mut out = BTreeMap::new();
    for name in CONTROLLERS {
        let mut c = make_controller(name, &model)?;
        let input = ControlInput { model: &model, q: &q, qd: &qd, poses: &poses, goal: task.goal(), dt: 0.02 };
        c.command(&input, &mut qdot);
        let started = Instant::now();
        for _ in 0..ticks {
            std::hint::black_box(c.command(&input, &mut qdot));
        }
        out.insert(name.to_string(), started.elapsed().as_secs_f64() * 1e6 / ticks as f64);
    }
    Ok(out)
}

pub fn run(args: BenchArgs) -> Result<()> {
    let (steps, repeats) = (args.steps.max(100), args.repeats.max(1));
    let default = SimConfig::default();
    let pusher_period = SimConfig { substeps: 5, ..default };
    let mut rate = Vec::new();
    let mut rate_005 = Vec::new();
    let mut vec2 = Vec::new();
    let mut physics = Vec::new();
    for _ in 0..repeats {
        rate.push(env_rate(default, steps)?);
        rate_005.push(env_rate(pusher_period, steps)?);
        vec2.push(vec_rate(2, steps)?);
        physics.push(physics_step_us(steps)?);
    }
    let ticks = control_ticks(200)?;
    let (eps, eps_005) = (median(rate), median(rate_005));
    let out = json!({
        "machine": {
            "cpu": std::fs::read_to_string("/proc/cpuinfo").ok()
                .and_then(|s| s.lines().find(|l| l.starts_with("model name")).map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string())),
            "cores": std::thread::available_parallelism().map_or(1, |n| n.get()),
        },
        "task": "reach", "action_mode": "joint_velocity", "steps": steps, "repeats": repeats,
        "control_period_s": default.control_dt(),
        "env_steps_per_s": eps,
        "us_per_env_step": 1e6 / eps,
        "sim_ms_per_sim_s": 1e3 / (eps * default.control_dt()),
        "env_steps_per_s_at_0_05_s": eps_005,
        "us_per_env_step_at_0_05_s": 1e6 / eps_005,
        "sim_ms_per_sim_s_at_0_05_s": 1e3 / (eps_005 * pusher_period.control_dt()),
        "physics_step_us": median(physics),
        "physics_dt_s": default.dt,
        "control_tick_us": ticks,
        "vec_env_steps_per_s": median(vec2),
        "vec_env_envs": 2,
    });
    if args.json {
        println!("{}", serde_json::to_string_pretty(&out).unwrap_or_default());
        return Ok(());
    }
    println!("reach, joint_velocity actions, one thread (median of {repeats} × {steps} steps):");
    println!(
        "  control period 0.02 s: {eps:8.0} env steps/s  {:6.1} µs/step  {:6.1} ms per simulated s",
        1e6 / eps,
        1e3 / (eps * 0.02)
    );
    println!(
        "  control period 0.05 s: {eps_005:8.0} env steps/s  {:6.1} µs/step  {:6.1} ms per simulated s",
        1e6 / eps_005,
        1e3 / (eps_005 * pusher_period.control_dt())
    );
    println!("VecEnv of 2 (rayon): {:.0} env steps/s", out["vec_env_steps_per_s"].as_f64().unwrap_or(0.0));
    println!(
        "physics step (dt {} s, humanoid alone): {:.1} µs",
        default.dt,
        out["physics_step_us"].as_f64().unwrap_or(0.0)
    );
    println!("control tick (13 DoF, reach start):");
    for (name, us) in &out["control_tick_us"].as_object().cloned().unwrap_or_default() {
        println!("  {name:<10} {:8.1} µs", us.as_f64().unwrap_or(0.0));
    }
    Ok(())
}
