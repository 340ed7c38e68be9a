//! `reachlab bench [--json] [--settings | --scaling]`: the speed figures of this machine
//! (medians of repeats), the speed and accuracy of candidate physics settings, and how
//! the cost grows with degrees of freedom, obstacles and envs.

use super::settings::RobotArgs;
use clap::Args;
use reachlab::Result;
use reachlab::RobotModel;
use reachlab::bench::{
    PARALLEL_BLOCKS_PER_REPEAT, at, block_rounds, candidate_settings, control_ticks, env_rate, median, median_of,
    parallel, physics_step_us, pusher_setting, recording_overhead, settings_row, unless_stopped,
};
use reachlab::sim::SimConfig;
use serde_json::{Value, json};

#[derive(Args)]
pub struct BenchArgs {
    /// Print JSON instead of text.
    #[arg(long)]
    json: bool,
    /// Env steps per measurement (at least 100).
    #[arg(long, default_value_t = 3000)]
    steps: usize,
    /// Repeats of each measurement, the median reported (at least 1).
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
    /// The robot of the env-step rates and the physics step (the other figures are the
    /// humanoid's).
    #[command(flatten)]
    robot: RobotArgs,
    /// A simulator setting (a `SimConfig` field, as a run file sets it at its top level) applied to
    /// every setting measured, e.g. `--sim hull_vertices=0` for exact hulls (repeatable).
    #[arg(long = "sim", value_name = "NAME=VALUE")]
    sim: Vec<String>,
}

impl BenchArgs {
    /// `config` with the `--sim` settings applied.
    fn overlay(&self, config: SimConfig) -> Result<SimConfig> {
        config.with_settings(&super::settings::assignments("--sim", "hull_vertices=0", &self.sim)?)
    }
}

fn run_settings(args: &BenchArgs) -> Result<()> {
    let rows = candidate_settings()
        .into_iter()
        .map(|config| Ok(json!(settings_row(config, args.steps, args.repeats)?)))
        .collect::<Result<Vec<Value>>>()?;
    if args.json {
        out!(
            "{}",
            serde_json::to_string_pretty(&json!({ "machine": machine(), "settings": rows })).unwrap_or_default()
        );
        return Ok(());
    }
    out!(
        "| control period (s) | dt (s) | substeps | solver iterations × PGS / stabilisation sweeps | split branches | contact prediction (m) | contact recycling | env steps/s | µs/step | ms per simulated s | velocity tracking RMS | limit overshoot (rad) | hard-stop correction (rad) | push / press / slide success (%) | their limit violation (rad) | their max penetration (mm) |"
    );
    out!("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for r in &rows {
        let f = |k: &str| r[k].as_f64().unwrap_or(f64::NAN);
        let s = |k: &str| r["success_pct"][k].as_f64().unwrap_or(f64::NAN);
        out!(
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
    let (steps, repeats) = (args.steps, args.repeats);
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
        out!("{}", serde_json::to_string_pretty(&out).unwrap_or_default());
        return Ok(());
    }
    let us = |v: &Value| v["physics_step_us"].as_f64().unwrap_or(f64::NAN);
    out!("| generated arm DoF | physics step (µs) |\n|---|---|");
    for r in &dof {
        out!("| {} | {:.1} |", r["dof"], us(r));
    }
    out!("\n| humanoid + fixed spheres | physics step (µs) |\n|---|---|");
    for r in &obstacles {
        out!("| {} | {:.1} |", r["obstacles"], us(r));
    }
    out!(
        "\n| `reach` envs in a VecEnv | env steps/s | ÷ one thread | rollout ÷ one thread | free threads ÷ one thread | VecEnv ÷ free threads |\n|---|---|---|---|---|---|"
    );
    for r in &envs {
        let f = |k: &str| r[k].as_f64().unwrap_or(f64::NAN);
        out!(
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
        out!("{}", serde_json::to_string_pretty(out).unwrap_or_default());
        return Ok(());
    }
    let robot = out["robot"].as_str().unwrap_or("");
    out!("reach on {robot}, joint_velocity actions, one thread (median of {repeats} × {steps} steps):");
    for (label, rate, period) in rates {
        out!(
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

/// How many of the robot's collision shapes are meshes (collided as convex hulls).
fn mesh_colliders(robot: &RobotModel) -> usize {
    let shapes = robot.links().iter().flat_map(|l| &l.collisions);
    shapes.filter(|(_, g)| matches!(g, reachlab::model::Geometry::Mesh { .. })).count()
}

pub fn run(args: BenchArgs) -> Result<()> {
    if args.steps < 100 || args.repeats == 0 {
        return Err(reachlab::Error::InvalidValue {
            what: "bench measurement size".into(),
            why: format!(
                "--steps {} --repeats {}: give at least 100 steps and 1 repeat (fewer measure nothing)",
                args.steps, args.repeats
            ),
        });
    }
    if args.settings {
        return run_settings(&args);
    }
    if args.scaling {
        return run_scaling(&args);
    }
    let (steps, repeats) = (args.steps, args.repeats);
    let default = args.overlay(SimConfig::default())?;
    // (key suffix, label, setting); the first is the default.
    let settings = [
        ("", "0.02 s (the default: dt 0.02 × 1, split branches)", default),
        ("_at_0_05_s", "0.05 s (dt 0.01 × 5)", args.overlay(at(0.01, 5))?),
        ("_at_0_05_s_one_step", "0.05 s (dt 0.05 × 1)", args.overlay(at(0.05, 1))?),
        ("_at_0_05_s_split", "0.05 s (dt 0.05 × 1, split branches)", args.overlay(pusher_setting())?),
    ];
    let robot = args.robot.load()?;
    let bare = robot.clone().without_collisions();
    let mut samples = vec![Vec::new(); settings.len()];
    let (mut physics, mut physics_bare) = (vec![], vec![]);
    // Between measurements too: each episode's reset forgets a stop made before it.
    let generation = reachlab::engine::stop_generation();
    let checked = |figure: Result<f64>| unless_stopped(generation).and(figure);
    for _ in 0..repeats {
        for (i, &(_, _, config)) in settings.iter().enumerate() {
            samples[i].push(checked(env_rate(&robot, config, steps))?);
        }
        if !args.env_only {
            physics.push(checked(physics_step_us(&robot, 0, steps))?);
            physics_bare.push(checked(physics_step_us(&bare, 0, steps))?);
        }
    }
    let mut out = json!({
        "machine": machine(),
        "robot": robot.name(), "dof": robot.dof(), "mesh_colliders": mesh_colliders(&robot),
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
    unless_stopped(generation)?;
    let (physics, physics_bare) = (median(physics), median(physics_bare));
    let blocks = PARALLEL_BLOCKS_PER_REPEAT * repeats;
    let two = parallel(2, blocks, block_rounds(steps))?;
    unless_stopped(generation)?;
    let overhead = recording_overhead(repeats)?;
    unless_stopped(generation)?;
    if let Some(o) = out.as_object_mut() {
        o.extend([
            ("physics_step_us".into(), json!(physics)),
            ("physics_step_without_colliders_us".into(), json!(physics_bare)),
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
        out!("{}", serde_json::to_string_pretty(&out).unwrap_or_default());
        return Ok(());
    }
    print_rates(false, &out, &rates, repeats, steps)?;
    out!(
        "VecEnv of 2: {:.0} env steps/s, {:.2}× one thread ({:.2}× as a rollout); the same envs on two free threads: {:.2}× (VecEnv {:.0} % of that; medians of {} interleaved blocks)",
        two.vec_env_steps_per_s,
        two.vec_env_speedup,
        two.rollout_speedup,
        two.free_threads_speedup,
        100.0 * two.vec_env_efficiency,
        blocks
    );
    out!(
        "physics step (dt {} s, {} alone): {:.1} µs; without its {} colliders ({} of them mesh hulls) {:.1} µs",
        default.dt,
        robot.name(),
        physics,
        robot.links().iter().map(|l| l.collisions.len()).sum::<usize>(),
        mesh_colliders(&robot),
        physics_bare
    );
    out!(
        "recording (track, dls): {:+.1} % of the simulation thread's CPU time, {:+.1} % wall time per episode",
        100.0 * overhead.0,
        100.0 * overhead.1
    );
    out!("control tick (13 DoF, reach start):");
    for (name, us) in &ticks {
        out!("  {name:<16} {us:8.1} µs");
    }
    Ok(())
}
