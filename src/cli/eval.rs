//! `reachlab eval`: every controller on every task over the same seeds, one table.

use super::settings::PhysicsArgs;
use clap::{Args, ValueEnum};
use reachlab::Result;
use reachlab::controllers::CONTROLLERS;
use reachlab::eval::{csv, evaluate, markdown, success_grid};
use reachlab::sim::SimConfig;
use reachlab::tasks::TASKS;
use std::path::PathBuf;

#[derive(Clone, Copy, ValueEnum)]
pub enum Format {
    /// One Markdown row per task × controller with every figure.
    Md,
    /// Success rates only, tasks × controllers.
    Grid,
    Csv,
    Json,
}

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
    /// Worker threads [default: the number of cores].
    #[arg(long)]
    threads: Option<usize>,
}

fn names(list: &str, all: &[&str]) -> Vec<String> {
    if list == "all" {
        all.iter().map(|s| s.to_string()).collect()
    } else {
        list.split(',').map(|s| s.trim().to_string()).filter(|s| !s.is_empty()).collect()
    }
}

pub fn run(args: EvalArgs) -> Result<()> {
    let tasks = names(&args.tasks, TASKS);
    let controllers = names(&args.controllers, CONTROLLERS);
    let threads = args.threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let started = std::time::Instant::now();
    let record = args.record.then_some(args.out.as_path());
    let mut sim = SimConfig::default();
    args.physics.apply(&mut sim)?;
    let cells = evaluate(&tasks, &controllers, &sim, args.episodes, args.seed, record, threads)?;
    match args.format {
        Format::Md => print!("{}", markdown(&cells)),
        Format::Grid => print!("{}", success_grid(&cells)),
        Format::Csv => print!("{}", csv(&cells)),
        Format::Json => {
            println!("{}", serde_json::json!({ "cells": cells, "episodes": args.episodes, "seed": args.seed }))
        }
    }
    eprintln!(
        "{} tasks × {} controllers × {} episodes in {:.1} s wall on {threads} threads",
        tasks.len(),
        controllers.len(),
        args.episodes,
        started.elapsed().as_secs_f64()
    );
    Ok(())
}
