//! `reachlab bench [--json] [--settings | --scaling]`: the speed figures of this machine
//! (medians of repeats), the speed and accuracy of candidate physics settings, and how
//! the cost grows with degrees of freedom, obstacles and envs.

use clap::Args;
use nalgebra::Isometry3;
use rand::SeedableRng;
use reachlab::controllers::{CONTROLLERS, ControlInput, ControlStatus, make_controller};
use reachlab::engine::{Engine, run_episode};
use reachlab::eval::evaluate;
use reachlab::gym::{Autoreset, Env, EnvConfig, VecEnv};
use reachlab::model::Geometry;
use reachlab::scene::Goal;
use reachlab::scene::{Body, SceneObject};
use reachlab::sim::{Sim, SimConfig, accuracy};
use reachlab::tasks::{TaskRng, make_task};
use reachlab::{Result, RobotModel};
use serde_json::{Value, json};
use std::collections::BTreeMap;
use std::sync::Arc;
use std::time::{Duration, Instant};

use super::obstacle_ring::clear_obstacles;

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
    /// Instead: speed and accuracy (velocity tracking, limit overshoot, push/press/slide
    /// success) of candidate physics settings at control periods 0.02 and 0.05 s.
    #[arg(long, conflicts_with = "scaling")]
    settings: bool,
    /// Instead: physics step cost against degrees of freedom (generated arms of 7, 13,
    /// 20, 32) and obstacles (0–50), and VecEnv throughput against the number of envs.
    #[arg(long, conflicts_with = "env_only")]
    scaling: bool,
    /// Only the `reach` env-step rates (quick, for interleaving with another benchmark
    /// on a machine whose speed drifts, as `bench/compare.sh` does).
    #[arg(long, conflicts_with = "settings")]
    env_only: bool,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    if v.is_empty() { f64::NAN } else { v[v.len() / 2] }
}

/// The median of `repeats` runs of `f`.
fn median_of(repeats: usize, mut f: impl FnMut() -> Result<f64>) -> Result<f64> {
    Ok(median((0..repeats.max(1)).map(|_| f()).collect::<Result<_>>()?))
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

/// A `VecEnv` of `reach` envs at the default settings, one per seed (env seeded s takes
/// the `joint_velocity` actions drawn from s, so the same seed gives the same episodes in
/// any vector env), on `threads` worker threads besides the caller's.
struct VecStepper {
    vec: VecEnv<reachlab::gym::TaskEnv>,
    /// Per env, its cycle of actions.
    streams: Arc<Vec<Vec<Vec<f32>>>>,
    /// One round's actions, `[N × act_dim]`.
    round: Vec<f32>,
    /// Rounds run so far (the position in the cycles).
    next: usize,
}

/// Actions per env before its cycle repeats.
const ACTION_CYCLE: usize = 1000;

impl VecStepper {
    fn new(seeds: std::ops::Range<u64>, threads: usize) -> Result<Self> {
        let envs = seeds.clone().map(|_| reachlab::make("reach", EnvConfig::default())).collect::<Result<_>>()?;
        let mut vec = VecEnv::with_threads(envs, Autoreset::NextStep, threads)?;
        vec.reset(Some(seeds.start))?;
        let space = reachlab::make("reach", EnvConfig::default())?.action_space().clone();
        let streams: Vec<Vec<Vec<f32>>> = seeds
            .map(|seed| {
                let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(seed);
                (0..ACTION_CYCLE).map(|_| space.sample(&mut rng)).collect()
            })
            .collect();
        let round = vec![0.0; vec.len() * vec.act_dim()];
        Ok(Self { vec, streams: Arc::new(streams), round, next: 0 })
    }

    /// Seconds of wall time for `rounds` vector steps (one env step per env each).
    fn run(&mut self, rounds: usize) -> Result<f64> {
        let started = Instant::now();
        for _ in 0..rounds {
            let k = self.next % ACTION_CYCLE;
            for (row, stream) in self.round.chunks_mut(self.vec.act_dim()).zip(self.streams.iter()) {
                row.copy_from_slice(&stream[k]);
            }
            self.vec.step(&self.round)?;
            self.next += 1;
        }
        Ok(started.elapsed().as_secs_f64())
    }

    /// Seconds of wall time for the same `rounds` steps of every env as one
    /// [`VecEnv::rollout`], each env with its cycle of actions.
    fn roll(&mut self, rounds: usize) -> Result<f64> {
        let (streams, start) = (self.streams.clone(), self.next);
        let started = Instant::now();
        self.vec
            .rollout(rounds, move |i, t, _, action| action.copy_from_slice(&streams[i][(start + t) % ACTION_CYCLE]))?;
        self.next += rounds;
        Ok(started.elapsed().as_secs_f64())
    }
}

/// Throughput of N `reach` envs (seeds 0..N) on all cores, each as a ratio to the same
/// envs stepped in turn on one thread (a `VecEnv` without worker threads, as Gymnasium's
/// `SyncVectorEnv` does; as fast per env step as one env alone, within 1 %).
struct Parallel {
    /// Env steps per second (all envs together) of a `VecEnv` on all cores.
    vec_env_steps_per_s: f64,
    /// The VecEnv's rate ÷ the one-thread rate.
    vec_env_speedup: f64,
    /// The same envs and actions as one [`VecEnv::rollout`] per block, so that no env
    /// waits for another between steps: its rate ÷ the one-thread rate.
    rollout_speedup: f64,
    /// The envs split into one `VecEnv` per core, on threads that never wait for each
    /// other (the sum of their rates): what the machine gives these envs without a
    /// lockstep round, the ceiling of the `VecEnv`.
    free_threads_speedup: f64,
    /// `vec_env_speedup / free_threads_speedup`: the share of that ceiling the VecEnv gets.
    vec_env_efficiency: f64,
}

/// Blocks of [`parallel`] per `--repeats`, and rounds per block as a share of `--steps`.
const PARALLEL_BLOCKS_PER_REPEAT: usize = 10;
const STEPS_PER_BLOCK_ROUND: usize = 30;

/// Rounds per block of [`parallel`] for `--steps` (100 for the default 3000).
fn block_rounds(steps: usize) -> usize {
    (steps / STEPS_PER_BLOCK_ROUND).max(10)
}

/// Long enough for every idle worker of the variant just measured to stop spinning
/// (they spin up to 2 ms) before the next variant starts.
const SETTLE: Duration = Duration::from_millis(3);

/// [`Parallel`] for `n` envs, measured in `blocks` interleaved blocks of `rounds` rounds:
/// half of them on one thread, all on the VecEnv, as a rollout, on free threads (the
/// caller's and ones spawned for the whole measurement), the other half on one thread.
/// Every variant walks the same episodes at the same pace; each block's ratios are
/// against its one-thread rounds, so a drift of the machine's speed (on a VM it moves by
/// 1.2× within seconds) cancels, and the medians are reported.
fn parallel(n: usize, blocks: usize, rounds: usize) -> Result<Parallel> {
    let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
    let threads = cores.min(n).max(1);
    let mut one_thread = VecStepper::new(0..n as u64, 0)?;
    let mut vec = VecStepper::new(0..n as u64, threads - 1)?;
    let mut rolls = VecStepper::new(0..n as u64, threads - 1)?;
    // Free threads: contiguous seed ranges, the first on the caller's thread.
    let share = |t: usize| (t * n / threads) as u64..((t + 1) * n / threads) as u64;
    let mut mine = VecStepper::new(share(0), 0)?;
    // Per helper: "run a block", its env steps/s for the block (gone if it panicked), and
    // its handle.
    let mut helpers = Vec::new();
    for t in 1..threads {
        let envs = share(t).count() as f64;
        let mut stepper = VecStepper::new(share(t), 0)?;
        let (go, blocks_to_run) = std::sync::mpsc::channel::<()>();
        let (done, rate) = std::sync::mpsc::channel::<Result<f64>>();
        let helper = std::thread::spawn(move || {
            while blocks_to_run.recv().is_ok() {
                if done.send(stepper.run(rounds).map(|secs| envs * rounds as f64 / secs)).is_err() {
                    return;
                }
            }
        });
        helpers.push((go, rate, helper));
    }
    let thread_gone = || reachlab::Error::Sim("a bench thread stopped".into());
    let steps = (n * rounds) as f64;
    let settled = |secs: f64| {
        std::thread::sleep(SETTLE);
        secs
    };
    let (mut rates, mut vec_speedups, mut roll_speedups, mut free_speedups, mut efficiencies) =
        (vec![], vec![], vec![], vec![], vec![]);
    for _ in 0..blocks.max(1) {
        let before = settled(one_thread.run(rounds / 2)?);
        let vec_rate = steps / settled(vec.run(rounds)?);
        let roll_rate = steps / settled(rolls.roll(rounds)?);
        for (go, _, _) in &helpers {
            go.send(()).map_err(|_| thread_gone())?;
        }
        let mut free_rate = (share(0).count() * rounds) as f64 / mine.run(rounds)?;
        for (_, rate, _) in &helpers {
            free_rate += rate.recv().map_err(|_| thread_gone())??;
        }
        let one_rate = steps / settled(before + one_thread.run(rounds - rounds / 2)?);
        rates.push(vec_rate);
        vec_speedups.push(vec_rate / one_rate);
        roll_speedups.push(roll_rate / one_rate);
        free_speedups.push(free_rate / one_rate);
        efficiencies.push(vec_rate / free_rate);
    }
    for (go, _, helper) in helpers {
        drop(go);
        let _ = helper.join();
    }
    Ok(Parallel {
        vec_env_steps_per_s: median(rates),
        vec_env_speedup: median(vec_speedups),
        rollout_speedup: median(roll_speedups),
        free_threads_speedup: median(free_speedups),
        vec_env_efficiency: median(efficiencies),
    })
}

/// A fixed 3 cm sphere, the i-th of a ring around the humanoid's right forearm.
fn obstacle_sphere(i: usize) -> SceneObject {
    let a = i as f64 * 0.7;
    SceneObject {
        id: format!("obstacle{i}"),
        geometry: Geometry::Sphere { radius: 0.03 },
        pose: Isometry3::translation(0.45 + 0.1 * a.cos(), -0.25 + 0.1 * a.sin(), 0.9 + 0.01 * i as f64),
        rgba: [0.8, 0.2, 0.2, 1.0],
        body: Body::Fixed,
    }
}

/// Median µs of one physics step (one substep of the default dt) of `model` with
/// `obstacles` fixed spheres, every joint swinging back and forth at 0.1 of its limit.
fn physics_step_us(model: &RobotModel, obstacles: usize, steps: usize) -> Result<f64> {
    let mut sim = Sim::new(model, SimConfig { substeps: 1, ..SimConfig::default() })?;
    for i in 0..obstacles {
        sim.add_object(obstacle_sphere(i))?;
    }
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

/// µs per control tick (median of 5 blocks of `ticks`) of every controller at the start
/// of a `reach` episode, and of
/// the QP with 10 obstacle spheres near the arm (`qp_10_obstacles`, see
/// [`clear_obstacles`]).
fn control_ticks(ticks: usize) -> Result<BTreeMap<String, f64>> {
    let model = RobotModel::humanoid()?;
    let mut sim = Sim::new(&model, SimConfig::default())?;
    // The goal at the start of `task`'s seed-1 episode, and the arm's configuration there.
    let mut start = |task: &str| -> Result<(Goal, Vec<f64>)> {
        let mut task = make_task(task, &model)?;
        let mut q = vec![0.0; model.dof()];
        task.reset(&mut <TaskRng as SeedableRng>::seed_from_u64(1), &mut sim, &mut q)?;
        Ok((task.goal().clone(), q))
    };
    let (reach, q) = start("reach")?;
    // dls_pose needs a hand orientation, which `reach` does not set: it gets
    // `reach_pose`'s goal, timed at the same configuration.
    let (reach_pose, _) = start("reach_pose")?;
    let qd = vec![0.0; model.dof()];
    let mut poses = model.new_link_poses();
    model.forward_kinematics(&q, &mut poses)?;
    let obstacles = clear_obstacles(&model, &q, &poses, &reach, 10)?;
    let crowded = Goal { obstacles: obstacles.into(), ..reach.clone() };
    let mut qdot = vec![0.0; model.dof()];
    let mut out = BTreeMap::new();
    let goal_for = |name: &str| if name == "dls_pose" { &reach_pose } else { &reach };
    let cases =
        CONTROLLERS.iter().map(|&name| (name, name, goal_for(name))).chain([("qp_10_obstacles", "qp", &crowded)]);
    for (label, name, goal) in cases {
        let mut c = make_controller(name, &model)?;
        let input = ControlInput { model: &model, q: &q, qd: &qd, poses: &poses, goal, dt: 0.02 };
        if c.command(&input, &mut qdot).status == ControlStatus::Infeasible {
            return Err(reachlab::Error::Sim(format!(
                "{label}: the benchmark's goal is infeasible, so its tick would time nothing"
            )));
        }
        let blocks = (0..5).map(|_| {
            let started = Instant::now();
            for _ in 0..ticks {
                std::hint::black_box(c.command(&input, &mut qdot));
            }
            started.elapsed().as_secs_f64() * 1e6 / ticks as f64
        });
        out.insert(label.to_string(), median(blocks.collect()));
    }
    Ok(out)
}

/// CPU time this thread has used (s): unlike wall time, it leaves out the time the OS
/// (or a VM's host) gave the core to someone else.
fn thread_cpu_s() -> f64 {
    let mut t = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: clock_gettime writes one timespec into the valid, exclusively borrowed `t`.
    let ok = unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut t) } == 0;
    if ok { t.tv_sec as f64 + 1e-9 * t.tv_nsec as f64 } else { f64::NAN }
}

/// This thread's CPU time and the wall time (s) of one `track` episode (5 s) under
/// `dls` from `seed`, recorded or not (to a new file, as `reachlab run` writes them).
/// Recording's encoding, compression and writing run on its own thread, which the CPU
/// time leaves out and the wall time includes only where it holds the simulation up.
fn episode_time_s(seed: u64, record: bool) -> Result<(f64, f64)> {
    let model = RobotModel::humanoid()?;
    let mut engine = Engine::new(&model, make_task("track", &model)?, SimConfig::default())?;
    let mut controller = make_controller("dls", &model)?;
    let file = std::env::temp_dir().join(format!("reachlab-bench-{}.mcap", std::process::id()));
    let _ = std::fs::remove_file(&file);
    let (cpu, wall) = (thread_cpu_s(), Instant::now());
    run_episode(&mut engine, controller.as_mut(), seed, record.then_some(file.as_path()))?;
    let spent = (thread_cpu_s() - cpu, wall.elapsed().as_secs_f64());
    let _ = std::fs::remove_file(&file);
    Ok(spent)
}

/// Recording's cost as a fraction of an unrecorded episode's: (recorded − unrecorded) /
/// unrecorded, on the simulation thread's CPU time and on wall time, the median over
/// 20 × `repeats` interleaved pairs of episodes (this VM's speed moves by tens of
/// percent from one episode to the next, so it takes many pairs).
fn recording_overhead(repeats: usize) -> Result<(f64, f64)> {
    let (mut cpu, mut wall) = (Vec::new(), Vec::new());
    for seed in 0..20 * repeats.max(1) as u64 {
        let bare = episode_time_s(seed % 4, false)?;
        let recorded = episode_time_s(seed % 4, true)?;
        cpu.push(recorded.0 / bare.0 - 1.0);
        wall.push(recorded.1 / bare.1 - 1.0);
    }
    Ok((median(cpu), median(wall)))
}

/// The default physics at a control period of dt × substeps (s).
fn at(dt: f64, substeps: u32) -> SimConfig {
    SimConfig { dt, substeps, ..SimConfig::default() }
}

/// The setting `reachlab bench` compares with Pusher-v5 (control period 0.05 s): one
/// physics step per env step, the head a multibody of its own.
fn pusher_setting() -> SimConfig {
    SimConfig { split_branches: true, ..at(0.05, 1) }
}

/// The settings `--settings` compares: the default, one physics step per control step
/// at both periods, the steps in between, fewer sweeps, split branches, Rapier's
/// shorter-sighted or recycled contacts, and two solver iterations (substeps).
fn candidate_settings() -> [SimConfig; 15] {
    let (default, pusher) = (SimConfig::default(), pusher_setting());
    let sweeps =
        |pgs, stabilization| SimConfig { pgs_iterations: pgs, stabilization_iterations: stabilization, ..at(0.05, 1) };
    [
        default,
        SimConfig { split_branches: true, ..default },
        SimConfig { contact_prediction: 0.01, ..default },
        SimConfig { contact_recycling: true, ..default },
        at(0.02, 1),
        SimConfig { split_branches: true, ..at(0.02, 1) },
        at(0.01, 5),
        at(0.025, 2),
        at(0.05, 1),
        pusher,
        SimConfig { contact_prediction: 0.01, ..pusher },
        SimConfig { contact_recycling: true, ..pusher },
        SimConfig { solver_iterations: 2, ..pusher },
        sweeps(12, 2),
        sweeps(8, 1),
    ]
}

/// Speed and accuracy of one setting: reach env rate, tracking error, limit overshoot,
/// and for dls, qp and minjerk on push, press and slide the mean success (%), the worst
/// limit violation and the deepest penetration.
fn settings_row(config: SimConfig, steps: usize, repeats: usize) -> Result<Value> {
    let model = RobotModel::humanoid()?;
    let rate = median_of(repeats, || env_rate(config, steps))?;
    let names = |list: &[&str]| list.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    let threads = std::thread::available_parallelism().map_or(1, |n| n.get());
    let cells = evaluate(
        &names(&["push", "press", "slide"]),
        &names(&["dls", "qp", "minjerk"]),
        &config,
        20,
        0,
        None,
        threads,
    )?;
    let mut success = BTreeMap::new();
    for task in ["push", "press", "slide"] {
        let rates: Vec<f64> = cells.iter().filter(|c| c.task == task).map(|c| c.success_rate).collect();
        success.insert(task, 100.0 * rates.iter().sum::<f64>() / rates.len().max(1) as f64);
    }
    let limits = accuracy::limit_overshoot(&model, config, 3.0)?;
    Ok(json!({
        "control_period_s": config.control_dt(), "dt_s": config.dt, "substeps": config.substeps,
        "solver_iterations": config.solver_iterations,
        "pgs_iterations": config.pgs_iterations, "stabilization_iterations": config.stabilization_iterations,
        "split_branches": config.split_branches, "contact_prediction_m": config.contact_prediction,
        "contact_recycling": config.contact_recycling,
        "env_steps_per_s": rate, "us_per_env_step": 1e6 / rate, "sim_ms_per_sim_s": 1e3 / (rate * config.control_dt()),
        "velocity_tracking_rms": accuracy::velocity_tracking_error(&model, config, 6.0)?,
        "limit_overshoot_rad": limits.overshoot_rad,
        "hard_stop_correction_rad": limits.stop_correction_rad,
        "success_pct": success,
        "contact_task_limit_violation_rad": cells.iter().map(|c| c.max_limit_violation_rad).fold(0.0, f64::max),
        "contact_task_penetration_m": cells.iter().map(|c| c.max_penetration_m).fold(0.0, f64::max),
    }))
}

fn run_settings(args: &BenchArgs) -> Result<()> {
    let rows = candidate_settings()
        .into_iter()
        .map(|config| settings_row(config, args.steps, args.repeats))
        .collect::<Result<Vec<_>>>()?;
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&json!({ "machine": machine(), "settings": rows })).unwrap_or_default()
        );
        return Ok(());
    }
    println!(
        "| control period (s) | dt (s) | substeps | solver iterations × PGS / stabilisation sweeps | split branches | contact prediction (m) | contact recycling | env steps/s | µs/step | ms per simulated s | velocity tracking RMS | limit overshoot (rad) | hard-stop correction (rad) | push / press / slide success (%) | their limit violation (rad) | their max penetration (mm) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for r in &rows {
        let f = |k: &str| r[k].as_f64().unwrap_or(f64::NAN);
        let s = |k: &str| r["success_pct"][k].as_f64().unwrap_or(f64::NAN);
        println!(
            "| {} | {} | {} | {} × {} / {} | {} | {} | {} | {:.0} | {:.0} | {:.1} | {:.2} % | {:.1e} | {:.1e} | {:.0} / {:.0} / {:.0} | {:.1e} | {:.1} |",
            f("control_period_s"),
            f("dt_s"),
            f("substeps"),
            f("solver_iterations"),
            f("pgs_iterations"),
            f("stabilization_iterations"),
            yes_no(&r["split_branches"]),
            f("contact_prediction_m"),
            yes_no(&r["contact_recycling"]),
            f("env_steps_per_s"),
            f("us_per_env_step"),
            f("sim_ms_per_sim_s"),
            100.0 * f("velocity_tracking_rms"),
            f("limit_overshoot_rad"),
            f("hard_stop_correction_rad"),
            s("push"),
            s("press"),
            s("slide"),
            f("contact_task_limit_violation_rad"),
            1e3 * f("contact_task_penetration_m")
        );
    }
    Ok(())
}

fn yes_no(flag: &Value) -> &'static str {
    if flag.as_bool().unwrap_or(false) { "yes" } else { "no" }
}

fn run_scaling(args: &BenchArgs) -> Result<()> {
    let (steps, repeats) = (args.steps.max(100), args.repeats);
    let mut dof = Vec::new();
    for n in [7usize, 13, 20, 32] {
        let model = RobotModel::serial_arm(n)?;
        dof.push(json!({ "dof": n, "physics_step_us": median_of(repeats, || physics_step_us(&model, 0, steps))? }));
    }
    let humanoid = RobotModel::humanoid()?;
    let mut obstacles = Vec::new();
    for n in [0usize, 5, 10, 20, 50] {
        obstacles.push(
            json!({ "obstacles": n, "physics_step_us": median_of(repeats, || physics_step_us(&humanoid, n, steps))? }),
        );
    }
    let mut envs = Vec::new();
    for n in [2usize, 4, 8] {
        let p = parallel(n, PARALLEL_BLOCKS_PER_REPEAT * repeats, block_rounds(steps))?;
        envs.push(json!({
            "envs": n, "env_steps_per_s": p.vec_env_steps_per_s, "speedup": p.vec_env_speedup,
            "rollout_speedup": p.rollout_speedup, "free_threads_speedup": p.free_threads_speedup,
            "efficiency": p.vec_env_efficiency,
        }));
    }
    let out = json!({ "machine": machine(), "dof": dof, "obstacles": obstacles, "envs": envs });
    if args.json {
        println!("{}", serde_json::to_string_pretty(&out).unwrap_or_default());
        return Ok(());
    }
    let us = |v: &Value| v["physics_step_us"].as_f64().unwrap_or(f64::NAN);
    println!("| generated arm DoF | physics step (µs) |\n|---|---|");
    for r in &dof {
        println!("| {} | {:.1} |", r["dof"], us(r));
    }
    println!("\n| humanoid + fixed spheres | physics step (µs) |\n|---|---|");
    for r in &obstacles {
        println!("| {} | {:.1} |", r["obstacles"], us(r));
    }
    println!(
        "\n| `reach` envs in a VecEnv | env steps/s | ÷ one thread | rollout ÷ one thread | free threads ÷ one thread | VecEnv ÷ free threads |\n|---|---|---|---|---|---|"
    );
    for r in &envs {
        let f = |k: &str| r[k].as_f64().unwrap_or(f64::NAN);
        println!(
            "| {} | {:.0} | {:.2}× | {:.2}× | {:.2}× | {:.0} % |",
            r["envs"],
            f("env_steps_per_s"),
            f("speedup"),
            f("rollout_speedup"),
            f("free_threads_speedup"),
            100.0 * f("efficiency")
        );
    }
    Ok(())
}

/// Prints the `reach` rates: `out` as JSON, or a line per control period.
fn print_rates(as_json: bool, out: &Value, rates: &[(&str, f64, f64)], repeats: usize, steps: usize) -> Result<()> {
    if as_json {
        println!("{}", serde_json::to_string_pretty(out).unwrap_or_default());
        return Ok(());
    }
    println!("reach, joint_velocity actions, one thread (median of {repeats} × {steps} steps):");
    for (label, rate, period) in rates {
        println!(
            "  control period {label}: {rate:8.0} env steps/s  {:6.1} µs/step  {:6.1} ms per simulated s",
            1e6 / rate,
            1e3 / (rate * period)
        );
    }
    Ok(())
}

fn machine() -> Value {
    json!({
        "cpu": std::fs::read_to_string("/proc/cpuinfo").ok()
            .and_then(|s| s.lines().find(|l| l.starts_with("model name")).map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string())),
        "cores": std::thread::available_parallelism().map_or(1, |n| n.get()),
    })
}

pub fn run(args: BenchArgs) -> Result<()> {
    if args.settings {
        return run_settings(&args);
    }
    if args.scaling {
        return run_scaling(&args);
    }
    let (steps, repeats) = (args.steps.max(100), args.repeats.max(1));
    let default = SimConfig::default();
    // (key suffix, label, setting); the first is the default.
    let settings = [
        ("", "0.02 s (dt 0.01 × 2)", default),
        ("_at_0_05_s", "0.05 s (dt 0.01 × 5)", SimConfig { substeps: 5, ..default }),
        ("_at_0_05_s_one_step", "0.05 s (dt 0.05 × 1)", at(0.05, 1)),
        ("_at_0_05_s_split", "0.05 s (dt 0.05 × 1, split branches)", pusher_setting()),
    ];
    let humanoid = RobotModel::humanoid()?;
    let mut samples = vec![Vec::new(); settings.len()];
    let mut physics = vec![];
    for _ in 0..repeats {
        for (i, &(_, _, config)) in settings.iter().enumerate() {
            samples[i].push(env_rate(config, steps)?);
        }
        if !args.env_only {
            physics.push(physics_step_us(&humanoid, 0, steps)?);
        }
    }
    let mut out = json!({
        "machine": machine(),
        "task": "reach", "action_mode": "joint_velocity", "steps": steps, "repeats": repeats,
        "control_period_s": default.control_dt(),
    });
    let mut rates = Vec::new();
    for ((suffix, label, config), samples) in settings.iter().zip(samples) {
        let eps = median(samples);
        if let Some(o) = out.as_object_mut() {
            o.insert(format!("env_steps_per_s{suffix}"), json!(eps));
            o.insert(format!("us_per_env_step{suffix}"), json!(1e6 / eps));
            o.insert(format!("sim_ms_per_sim_s{suffix}"), json!(1e3 / (eps * config.control_dt())));
        }
        rates.push((*label, eps, config.control_dt()));
    }
    if args.env_only {
        return print_rates(args.json, &out, &rates, repeats, steps);
    }
    let ticks = control_ticks(200)?;
    let physics = median(physics);
    let blocks = PARALLEL_BLOCKS_PER_REPEAT * repeats;
    let two = parallel(2, blocks, block_rounds(steps))?;
    let overhead = recording_overhead(repeats)?;
    if let Some(o) = out.as_object_mut() {
        o.extend([
            ("physics_step_us".into(), json!(physics)),
            ("physics_dt_s".into(), json!(default.dt)),
            ("control_tick_us".into(), json!(ticks)),
            ("vec_env_steps_per_s".into(), json!(two.vec_env_steps_per_s)),
            ("vec_env_envs".into(), json!(2)),
            ("vec_env_speedup".into(), json!(two.vec_env_speedup)),
            ("vec_env_rollout_speedup".into(), json!(two.rollout_speedup)),
            ("vec_env_free_threads_speedup".into(), json!(two.free_threads_speedup)),
            ("vec_env_efficiency".into(), json!(two.vec_env_efficiency)),
            ("recording_overhead".into(), json!(overhead.0)),
            ("recording_overhead_wall".into(), json!(overhead.1)),
        ]);
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&out).unwrap_or_default());
        return Ok(());
    }
    print_rates(false, &out, &rates, repeats, steps)?;
    println!(
        "VecEnv of 2: {:.0} env steps/s, {:.2}× one thread ({:.2}× as a rollout); the same envs on two free threads: {:.2}× (VecEnv {:.0} % of that; medians of {} interleaved blocks)",
        two.vec_env_steps_per_s,
        two.vec_env_speedup,
        two.rollout_speedup,
        two.free_threads_speedup,
        100.0 * two.vec_env_efficiency,
        blocks
    );
    println!("physics step (dt {} s, humanoid alone): {:.1} µs", default.dt, physics);
    println!(
        "recording (track, dls): {:+.1} % of the simulation thread's CPU time, {:+.1} % wall time per episode",
        100.0 * overhead.0,
        100.0 * overhead.1
    );
    println!("control tick (13 DoF, reach start):");
    for (name, us) in &ticks {
        println!("  {name:<16} {us:8.1} µs");
    }
    Ok(())
}
