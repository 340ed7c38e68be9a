//! `reachlab eval`: every controller on every task over the same seeds, one table.

use super::settings::{PhysicsArgs, RobotArgs};
use clap::{Args, ValueEnum};
use reachlab::controllers::CONTROLLERS;
use reachlab::eval::{csv, evaluate, markdown, success_grid};
use reachlab::sim::SimConfig;
use reachlab::tasks::TASKS;
use reachlab::{Error, Result};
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
    #[command(flatten)]
    robot: RobotArgs,
    /// Worker threads [default: the number of cores].
    #[arg(long)]
    threads: Option<usize>,
}

/// The names of a comma-separated list, or every name for `all`. An empty list, an
/// empty entry or a name given twice is an error saying what is valid.
fn names(flag: &str, list: &str, all: &[&str]) -> Result<Vec<String>> {
    if list == "all" {
        return Ok(all.iter().map(|s| s.to_string()).collect());
    }
    let invalid = |why: String| Error::InvalidValue {
        what: format!("--{flag}"),
        why: format!("{why}; give names separated by commas, from: {}, or all", all.join(", ")),
    };
    let mut names: Vec<String> = vec![];
    for name in list.split(',').map(str::trim) {
        if name.is_empty() {
            return Err(invalid(format!("'{list}' has an empty name")));
        }
        if names.iter().any(|n| n == name) {
            return Err(invalid(format!("'{name}' is given twice")));
        }
        names.push(name.to_string());
    }
    Ok(names)
}

/// Keeps the names `make` accepts, saying on stderr why each other one is left out.
fn keep_possible(kind: &str, names: &mut Vec<String>, make: impl Fn(&str) -> Result<()>) {
    names.retain(|name| match make(name) {
        Ok(()) => true,
        Err(e) => {
            eprintln!("skipped {kind} {name}: {e}");
            false
        }
    });
}

pub fn run(args: EvalArgs) -> Result<()> {
    let model = args.robot.load()?;
    // Given `all`, every task and controller the robot can do.
    let mut tasks = names("tasks", &args.tasks, TASKS)?;
    if args.tasks == "all" {
        keep_possible("task", &mut tasks, |t| reachlab::tasks::make_task(t, &model).map(drop));
    }
    let mut controllers = names("controllers", &args.controllers, CONTROLLERS)?;
    if args.controllers == "all" {
        keep_possible("controller", &mut controllers, |c| reachlab::controllers::make_controller(c, &model).map(drop));
    }
    let threads = args.threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get()));
    let started = std::time::Instant::now();
    let record = args.record.then_some(args.out.as_path());
    let mut sim = SimConfig::default();
    args.physics.apply(&mut sim)?;
    let seeds: Vec<u64> = (0..args.episodes).map(|i| args.seed.wrapping_add(i)).collect();
    let cells = evaluate(&model, &tasks, &controllers, &sim, &seeds, record, threads)?;
    match args.format {
        Format::Md => out!("{}", markdown(&cells).trim_end()),
        Format::Grid => out!("{}", success_grid(&cells).trim_end()),
        Format::Csv => out!("{}", csv(&cells).trim_end()),
        Format::Json => {
            out!("{}", serde_json::json!({ "cells": cells, "episodes": args.episodes, "seed": args.seed }))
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
