//! `reachlab eval`: every controller on every task over the same seeds, one table.

use super::settings::{PhysicsArgs, RobotArgs};
use clap::Args;
use reachlab::Result;
use reachlab::eval::{Format, evaluate, grid, render};
use reachlab::sim::SimConfig;
use std::path::PathBuf;

#[derive(Args)]
pub struct EvalArgs {
    /// Comma-separated task names, or `all`.
    #[arg(long, default_value = "all")]
    tasks: String,
    /// Comma-separated controller names, or `all`.
    #[arg(long, default_value = "all")]
    controllers: String,
    /// Episodes per task × controller; episode i uses seed S + i.
    #[arg(long, default_value_t = 20)]
    episodes: u64,
    /// Seed of the first episode.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Output format.
    #[arg(long, value_enum, default_value = "md")]
    format: Format,
    /// Record every episode under `logs/eval/TASK/CONTROLLER_seedS.mcap`.
    #[arg(long)]
    record: bool,
    /// Folder for `--record` [default: logs/eval].
    #[arg(long, default_value = "logs/eval")]
    out: PathBuf,
    #[command(flatten)]
    physics: PhysicsArgs,
    #[command(flatten)]
    robot: RobotArgs,
    /// Worker threads [default: the number of cores].
    #[arg(long)]
    threads: Option<usize>,
}

pub fn run(args: EvalArgs) -> Result<()> {
    let model = args.robot.load()?;
    // Given `all`, every task and controller the robot can do.
    let grid = grid(&model, &args.tasks, &args.controllers)?;
    for why in &grid.skipped {
        eprintln!("skipped {why}");
    }
    let (tasks, controllers) = (grid.tasks, grid.controllers);
    let threads = args.threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let started = std::time::Instant::now();
    let record = args.record.then_some(args.out.as_path());
    let mut sim = SimConfig::default();
    args.physics.apply(&mut sim)?;
    let seeds: Vec<u64> = (0..args.episodes).map(|i| args.seed.wrapping_add(i)).collect();
    let cells = evaluate(&model, &tasks, &controllers, &sim, &seeds, record, threads)?;
    out!("{}", render(&cells, args.format, args.episodes, args.seed));
    eprintln!(
        "{} tasks × {} controllers × {} episodes in {:.1} s wall on {threads} threads",
        tasks.len(),
        controllers.len(),
        args.episodes,
        started.elapsed().as_secs_f64()
    );
    Ok(())
}
