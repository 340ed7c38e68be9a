//! `reachlab ik`: batch inverse kinematics for a file of target poses.

use super::progress::Progress;
use clap::Args;
use reachlab::ik::{Chain, IkOptions, IkResult, IkSolver, METHODS, Method, pose_from_rows};
use reachlab::{Error, Result, RobotModel};
use serde::Deserialize;
use serde_json::json;
use std::path::PathBuf;
use std::time::Instant;

#[derive(Args)]
pub struct IkArgs {
    /// The robot's URDF [default: the built-in humanoid].
    #[arg(long)]
    urdf: Option<PathBuf>,
    /// The chain's base link.
    #[arg(long)]
    base: String,
    /// The chain's tip link (the frame whose pose is the target).
    #[arg(long)]
    tip: String,
    /// Problems: `{"targets": [[16 numbers, row-major 4×4 base←tip], …], "q0": [[n numbers], …]}`
    /// (q0 optional: search s starts at q0[s], random starts after them).
    #[arg(long, value_name = "FILE.json")]
    problems: PathBuf,
    /// The iteration rule.
    #[arg(long, default_value = "lm-chan", value_parser = clap::builder::PossibleValuesParser::new(METHODS))]
    method: String,
    /// Damping λ of an lm-* method [defaults: wampler 1e-4, chan 0.1, sugihara 1e-4, restart 0.1].
    #[arg(long)]
    lambda: Option<f64>,
    /// Most searches per problem.
    #[arg(long, default_value_t = 100)]
    searches: usize,
    /// Most steps per search (E is evaluated at the start and after each step; every
    /// evaluation counts as an iteration, so a search counts at most ITERS + 1).
    #[arg(long, default_value_t = 30)]
    iters: usize,
    /// Success when E = ½ eᵀe < tol.
    #[arg(long, default_value_t = 1e-6)]
    tol: f64,
    /// Seed of the random starts after the given ones.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Keep every iterate within the joint limits (projection).
    #[arg(long)]
    limits: bool,
    /// Where to write the results JSON.
    #[arg(long, value_name = "RESULTS.json")]
    out: PathBuf,
}

/// The problems file (other keys, such as the anchor script's model notes, are ignored).
#[derive(Deserialize)]
struct Problems {
    targets: Vec<Vec<f64>>,
    #[serde(default)]
    q0: Vec<Vec<f64>>,
}

pub fn run(args: IkArgs) -> Result<()> {
    let model = match &args.urdf {
        Some(path) => RobotModel::load(path, &reachlab::model::UrdfOptions::kinematics())?,
        None => RobotModel::humanoid()?,
    };
    let chain = Chain::new(&model, &args.base, &args.tip)?;
    reachlab::files::check_not_input(&args.problems, &args.out, "ik --out")?;
    let text = std::fs::read_to_string(&args.problems).map_err(|source| Error::Io {
        action: "cannot read problems",
        path: args.problems.clone(),
        source,
    })?;
    let problems: Problems = serde_json::from_str(&text).map_err(|e| Error::InvalidValue {
        what: format!("problems file {}", args.problems.display()),
        why: format!("{e}; expected {{\"targets\": [[16 numbers], …], \"q0\": [[{} numbers], …]}}", chain.dof()),
    })?;
    let targets = problems
        .targets
        .iter()
        .enumerate()
        .map(|(i, m)| pose_from_rows(&format!("target {i}"), m))
        .collect::<Result<Vec<_>>>()?;
    let options = IkOptions {
        method: Method::parse(&args.method, args.lambda)?,
        searches: args.searches,
        iters: args.iters,
        tol: args.tol,
        limits: args.limits,
        seed: args.seed,
        weights: [1.0; 6],
    };
    let mut solver = IkSolver::new(chain, options)?;
    let mut result = IkResult::new(solver.chain().dof());
    let mut rows = Vec::with_capacity(targets.len());
    let mut times = Vec::with_capacity(targets.len());
    let mut progress = Progress::new(targets.len() as u64, "problems");
    let mut stopped = false;
    let generation = reachlab::engine::stop_generation();
    for target in &targets {
        let started = Instant::now();
        // Ctrl-C: the problems done so far are written, marked, and the command stops.
        if reachlab::engine::stopped_since(generation) {
            stopped = true;
            break;
        }
        match solver.solve_into(target, &problems.q0, &mut result) {
            Ok(()) => {}
            Err(Error::Stopped { .. }) => {
                stopped = true;
                break;
            }
            Err(e) => return Err(e),
        }
        times.push(started.elapsed().as_secs_f64() * 1e6);
        rows.push(result.clone());
        progress.inc();
    }
    drop(progress);
    let summary = summarize(&rows, &times);
    let out = json!({
        "method": solver.options().method.label(),
        "searches": args.searches,
        "iters": args.iters,
        "tol": args.tol,
        "limits": if args.limits { "projected: every iterate clamped into the joint limits" } else { "not enforced" },
        "results": rows.iter().map(|r| json!({
            "success": r.success, "iterations": r.iterations, "searches": r.searches,
            "residual": r.residual, "q": r.q, "status": r.status,
        })).collect::<Vec<_>>(),
        "summary": summary,
        "stopped": stopped.then(|| format!("by a signal after {} of {} problems", rows.len(), targets.len())),
    });
    std::fs::write(&args.out, serde_json::to_string_pretty(&out).unwrap_or_default()).map_err(|source| Error::Io {
        action: "cannot write results",
        path: args.out.clone(),
        source,
    })?;
    out!(
        "{}: {} problems, {:.2} % solved, mean {:.2} iterations, mean {:.1} µs per problem → {}",
        solver.options().method.label(),
        rows.len(),
        summary["success_rate"].as_f64().unwrap_or(0.0) * 100.0,
        summary["mean_iterations"].as_f64().unwrap_or(f64::NAN),
        summary["mean_time_us"].as_f64().unwrap_or(f64::NAN),
        args.out.display()
    );
    if stopped {
        return Err(Error::Stopped {
            done: format!("{} of {} problems, written to {}", rows.len(), targets.len(), args.out.display()),
        });
    }
    Ok(())
}

/// The table's statistics: iterations and searches over the solved problems (as in the
/// paper), time over all.
fn summarize(rows: &[IkResult], times: &[f64]) -> serde_json::Value {
    let solved: Vec<&IkResult> = rows.iter().filter(|r| r.success).collect();
    let mean = |v: &[f64]| if v.is_empty() { f64::NAN } else { v.iter().sum::<f64>() / v.len() as f64 };
    let mut iterations: Vec<f64> = solved.iter().map(|r| r.iterations as f64).collect();
    let median = reachlab::eval::median(&mut iterations).unwrap_or(f64::NAN);
    let searches: Vec<f64> = solved.iter().map(|r| r.searches as f64).collect();
    json!({
        "problems": rows.len(),
        "success_rate": solved.len() as f64 / rows.len().max(1) as f64,
        "mean_iterations": mean(&iterations),
        "median_iterations": median,
        "mean_searches": mean(&searches),
        "max_searches": searches.iter().copied().fold(0.0, f64::max),
        "mean_time_us": mean(times),
    })
}
