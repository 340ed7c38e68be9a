//! Haviland & Corke (2023), Part I, Table 1, with reachlab's solvers beside Robotics
//! Toolbox's C++ ones measured in the same run (`bench/ik_table.sh` runs both).
//!
//! ```sh
//! cargo run --release --example ik_table -- UR5_PROBLEMS.json [RTB_RESULTS.json] [--panda N]
//! ```
//! UR5_PROBLEMS.json is `rtb_table1.py --dump-problems` output (targets and the 100
//! shared starts); RTB_RESULTS.json its `--out` (rows of the C++ solvers). With
//! `--panda N` it also draws N Panda targets (FK of uniform q within the limits, seed
//! 0) and 100 starts, and compares LM (Chan λ=0.1) with LM-restart, limits enforced.

use nalgebra::Isometry3;
use rand::{RngExt, SeedableRng};
use reachlab::RobotModel;
use reachlab::ik::{Chain, IkOptions, IkResult, IkSolver, Method, pose_from_rows};
use serde_json::Value;
use std::time::Instant;

/// Table 1 as printed in the paper's companion notebook: (method, searches) → (mean
/// iterations, median iterations, infeasible %, mean searches).
const PAPER: &[(&str, usize, [f64; 4])] = &[
    ("NR (pinv=False)", 1, [21.06, 16.0, 11.02, 1.0]),
    ("GN (pinv=False)", 1, [21.41, 16.0, 11.0, 1.0]),
    ("NR (pinv=True)", 1, [21.15, 16.0, 11.1, 1.0]),
    ("GN (pinv=True)", 1, [21.91, 16.0, 10.73, 1.0]),
    ("LM (Wampler λ=0.0001)", 1, [20.41, 14.0, 9.21, 1.0]),
    ("LM (Wampler λ=0.000001)", 1, [30.42, 17.0, 5.35, 1.0]),
    ("LM (Chan λ=1)", 1, [16.58, 14.0, 10.11, 1.0]),
    ("LM (Chan λ=0.1)", 1, [9.43, 9.0, 9.61, 1.0]),
    ("LM (Sugihara λ=0.001)", 1, [20.54, 15.0, 10.24, 1.0]),
    ("LM (Sugihara λ=0.0001)", 1, [17.01, 14.0, 10.11, 1.0]),
    ("NR (pinv=False)", 100, [29.94, 18.0, 0.0, 1.46]),
    ("GN (pinv=False)", 100, [30.51, 18.0, 0.0, 1.48]),
    ("NR (pinv=True)", 100, [30.17, 18.0, 0.0, 1.47]),
    ("GN (pinv=True)", 100, [30.07, 18.0, 0.0, 1.47]),
    ("LM (Wampler λ=0.0001)", 100, [25.16, 15.0, 0.0, 1.35]),
    ("LM (Wampler λ=0.000001)", 100, [29.13, 18.0, 0.0, 1.44]),
    ("LM (Chan λ=1)", 100, [22.6, 15.0, 0.0, 1.25]),
    ("LM (Chan λ=0.1)", 100, [15.33, 9.0, 0.0, 1.2]),
    ("LM (Sugihara λ=0.001)", 100, [26.49, 16.0, 0.0, 1.35]),
    ("LM (Sugihara λ=0.0001)", 100, [23.04, 15.0, 0.0, 1.26]),
];

/// The table's methods, as (command-line name, λ).
const METHODS: &[(&str, Option<f64>)] = &[
    ("nr", None),
    ("gn", None),
    ("nr-pinv", None),
    ("gn-pinv", None),
    ("lm-wampler", Some(1e-4)),
    ("lm-wampler", Some(1e-6)),
    ("lm-chan", Some(1.0)),
    ("lm-chan", Some(0.1)),
    ("lm-sugihara", Some(1e-3)),
    ("lm-sugihara", Some(1e-4)),
];

struct Row {
    success_pct: f64,
    mean_it: f64,
    median_it: f64,
    mean_searches: f64,
    max_searches: usize,
    mean_us: f64,
}

fn run(
    chain: &Chain,
    method: Method,
    searches: usize,
    iters: usize,
    limits: bool,
    t: &[Isometry3<f64>],
    q0: &[Vec<f64>],
) -> Row {
    let options = IkOptions { method, searches, iters, limits, ..Default::default() };
    let mut solver = IkSolver::new(chain.clone(), options).unwrap();
    let mut r = IkResult::new(chain.dof());
    let (mut its, mut searched, mut total_us) = (Vec::new(), Vec::new(), 0.0);
    for target in t {
        let started = Instant::now();
        solver.solve_into(target, &q0[..searches.min(q0.len())], &mut r).unwrap();
        total_us += started.elapsed().as_secs_f64() * 1e6;
        if r.success {
            its.push(r.iterations as f64);
            searched.push(r.searches);
        }
    }
    its.sort_by(f64::total_cmp);
    let k = its.len().max(1);
    Row {
        success_pct: 100.0 * its.len() as f64 / t.len() as f64,
        mean_it: its.iter().sum::<f64>() / k as f64,
        median_it: if its.is_empty() {
            f64::NAN
        } else if its.len() % 2 == 1 {
            its[its.len() / 2]
        } else {
            0.5 * (its[its.len() / 2 - 1] + its[its.len() / 2])
        },
        mean_searches: searched.iter().sum::<usize>() as f64 / k as f64,
        max_searches: searched.iter().copied().max().unwrap_or(0),
        mean_us: total_us / t.len() as f64,
    }
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array().map(|a| a.iter().filter_map(Value::as_f64).collect()).unwrap_or_default()
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let panda_n =
        args.iter().position(|a| a == "--panda").and_then(|i| args.get(i + 1)).and_then(|n| n.parse::<usize>().ok());
    let files: Vec<&String> = args.iter().take_while(|a| *a != "--panda").collect();
    let Some(problems) = files.first() else {
        eprintln!("usage: ik_table UR5_PROBLEMS.json [RTB_RESULTS.json] [--panda N]");
        std::process::exit(2);
    };
    let data: Value = serde_json::from_str(&std::fs::read_to_string(problems).unwrap()).unwrap();
    let targets: Vec<Isometry3<f64>> =
        data["targets"].as_array().unwrap().iter().map(|t| pose_from_rows("target", &numbers(t)).unwrap()).collect();
    let q0: Vec<Vec<f64>> = data["q0"].as_array().unwrap().iter().map(numbers).collect();
    let rtb: Vec<Value> = files
        .get(1)
        .map(|f| {
            serde_json::from_str::<Value>(&std::fs::read_to_string(f).unwrap()).unwrap()["rows"]
                .as_array()
                .cloned()
                .unwrap_or_default()
        })
        .unwrap_or_default();
    let model = RobotModel::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/ur5.urdf")).unwrap();
    let chain = Chain::new(&model, "base_link", "ee_link").unwrap();
    println!("UR5, {} targets, tol 1e-6, joint limits not enforced (as in the paper)\n", targets.len());
    println!(
        "| method | searches × iters | success % | mean it | median it | infeasible % | mean / max searches | µs per problem | RTB C++ µs (same run) | RTB ÷ ours | paper mean it / infeasible % |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    for (searches, iters) in [(1usize, 500usize), (100, 30)] {
        let mut methods: Vec<Method> = METHODS.iter().map(|(n, l)| Method::parse(n, *l).unwrap()).collect();
        if searches == 100 {
            methods.push(Method::parse("lm-restart", None).unwrap());
        }
        for m in methods {
            let row = run(&chain, m, searches, iters, false, &targets, &q0);
            let label = m.label(); // Rust prints λ as 1 and 0.000001, the paper's forms
            let rtb_name = label.replace("λ=1)", "λ=1.0)").replace("λ=0.000001", "λ=1e-06");
            let cpp = rtb.iter().find(|r| r["method"] == rtb_name.as_str() && r["slimit"] == searches as u64);
            let cpp_us = cpp.and_then(|r| r["mean_time_us"].as_f64());
            let paper = PAPER.iter().find(|(n, s, _)| *n == label && *s == searches).map(|p| p.2);
            println!(
                "| {label} | {searches} × {iters} | {:.2} | {:.2} | {:.1} | {:.2} | {:.2} / {} | {:.1} | {} | {} | {} |",
                row.success_pct,
                row.mean_it,
                row.median_it,
                100.0 - row.success_pct,
                row.mean_searches,
                row.max_searches,
                row.mean_us,
                cpp_us.map_or("–".into(), |u| format!("{u:.1}")),
                cpp_us.map_or("–".into(), |u| format!("{:.1}×", u / row.mean_us)),
                paper.map_or("–".into(), |p| format!("{} / {}", p[0], p[2])),
            );
        }
    }
    if let Some(note) = rtb.iter().find(|r| r["slimit"] == 100).and_then(|r| r["q0_restarts"].as_str()) {
        println!("\nRTB C++ restarts with 100 searches: {note}.");
    }
    if let Some(n) = panda_n {
        let model = RobotModel::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/panda.urdf")).unwrap();
        let chain = Chain::new(&model, "panda_link0", "panda_hand").unwrap();
        let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(0);
        let mut draw = || -> Vec<f64> { chain.limits().iter().map(|l| rng.random_range(l.lower..=l.upper)).collect() };
        let targets: Vec<Isometry3<f64>> = (0..n).map(|_| chain.pose(&draw())).collect();
        let q0: Vec<Vec<f64>> = (0..100).map(|_| draw()).collect();
        println!(
            "\nPanda (7 DoF, panda_link0 → panda_hand), {n} targets, 100 searches × 30 iterations, joint limits enforced (iterates clamped)\n"
        );
        println!("| method | success % | mean it | median it | mean / max searches | µs per problem |");
        println!("|---|---|---|---|---|---|");
        for m in [Method::parse("lm-chan", Some(0.1)).unwrap(), Method::parse("lm-restart", None).unwrap()] {
            let row = run(&chain, m, 100, 30, true, &targets, &q0);
            println!(
                "| {} | {:.2} | {:.2} | {:.1} | {:.2} / {} | {:.1} |",
                m.label(),
                row.success_pct,
                row.mean_it,
                row.median_it,
                row.mean_searches,
                row.max_searches,
                row.mean_us
            );
        }
    }
}
