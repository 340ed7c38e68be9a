//! Learning to reach with the gym interface: the cross-entropy method on a linear
//! policy with `joint_velocity` actions, no ML framework.
//!
//! The policy maps the hand-to-target offset to torso and arm joint velocities,
//! a = clip(W · 10 (p* − p_hand)) with W ∈ ℝ^{9×3} (27 numbers; neck and eyes stay
//! still). First it explores with random actions and fits a linear model of how actions
//! move the hand (least squares); the model's transpose is the starting policy. Then CEM
//! samples a population of W from a diagonal Gaussian around it, scores each by its mean
//! return over a few seeded episodes (`VecEnv::finish_episodes`: the envs in parallel,
//! each until its episode ends), and refits the Gaussian to the best few. The learned
//! mean and random actions are both tested on held-out seeds.
//!
//! `cargo run --release --example learn_reach` (a few seconds); `tests/gym.rs` runs a
//! smaller budget.

use rand::{RngExt, SeedableRng};
use reachlab::RobotModel;
use reachlab::gym::{Autoreset, EnvConfig, TaskEnv, VecEnv};
use reachlab::tasks::{Reach, ReachConfig};

/// The target − hand entries of the observation: after q, q̇ (13 each), the hand position
/// and quaternion (7) and the target (3).
const OFFSET: std::ops::Range<usize> = 36..39;
/// Longer than any episode here (the 5 s `reach` at 0.02 s per step).
const MAX_EPISODE_STEPS: usize = 1000;
/// The policy's inputs: the three offset entries.
const FEATURES: usize = 3;
/// The joints it drives: torso (2) and right arm (7); neck and eyes stay still.
const DRIVEN: usize = 9;

/// A training budget.
#[derive(Debug, Clone, Copy)]
pub struct Budget {
    /// CEM iterations.
    pub iterations: usize,
    /// Policies sampled per iteration.
    pub population: usize,
    /// Best policies kept to refit the Gaussian.
    pub elite: usize,
    /// Episodes per policy evaluation.
    pub episodes: usize,
    /// Held-out episodes for the final comparison.
    pub test_episodes: usize,
    /// Exploration steps (per training env) for the hand-motion model.
    pub explore_steps: usize,
}

/// What training gave.
#[derive(Debug, Clone)]
pub struct Report {
    /// Mean return of the elite at each iteration.
    pub elite_returns: Vec<f64>,
    /// Success rate of the learned policy on held-out seeds.
    pub learned_success: f64,
    /// Success rate of uniformly random actions on the same seeds.
    pub random_success: f64,
}

fn act(w: &[f64], obs: &[f32], out: &mut [f32]) {
    let f: Vec<f64> = obs[OFFSET].iter().map(|o| 10.0 * f64::from(*o)).collect();
    out.fill(0.0);
    for (j, a) in out.iter_mut().take(DRIVEN).enumerate() {
        let v: f64 = (0..FEATURES).map(|k| w[j * FEATURES + k] * f[k]).sum();
        *a = v.clamp(-1.0, 1.0) as f32;
    }
}

/// Runs one episode per env of `vec` from seeds `seed + i` with policy `w` (or random
/// actions when `None`), the envs in parallel, each until its episode ends; returns
/// (mean return, success rate).
fn evaluate(vec: &mut VecEnv<TaskEnv>, w: Option<&[f64]>, seed: u64) -> (f64, f64) {
    let n = vec.len();
    vec.reset(Some(seed)).expect("reset");
    let w = w.map(<[f64]>::to_vec);
    let r = vec
        .finish_episodes(MAX_EPISODE_STEPS, move |i, t, obs, a| match &w {
            Some(w) => act(w, obs, a),
            None => {
                let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(seed ^ ((i as u64) << 32) ^ t as u64);
                a.iter_mut().for_each(|x| *x = rng.random_range(-1.0..=1.0));
            }
        })
        .expect("episodes");
    let (mut returns, mut success) = (vec![0.0; n], vec![false; n]);
    for (i, &len) in r.lengths.iter().enumerate() {
        let outcomes = &r.outcomes[i * r.steps..i * r.steps + len];
        returns[i] = outcomes.iter().map(|o| o.reward).sum();
        success[i] = outcomes.last().is_some_and(|o| o.success);
    }
    let mean = returns.iter().sum::<f64>() / n as f64;
    (mean, success.iter().filter(|s| **s).count() as f64 / n as f64)
}

/// Trains with `budget` and compares with random actions on held-out seeds.
///
/// 1. Explore: random actions for `explore_steps` steps per training env; fit the linear
///    model Δp_hand ≈ Ĵ a (3 × 9) by least squares.
/// 2. Initialise CEM at the model's transpose policy W₀ = Ĵᵀ (scaled), then refine W by
///    CEM on the mean return.
pub fn train(budget: Budget, seed: u64) -> Report {
    // Training episodes end after 2 s (a typed constructor with a shorter limit); the test
    // uses the registered `reach` with its 5 s.
    let short = || {
        let model = RobotModel::humanoid()?;
        let task = Reach::new(&model, ReachConfig { time_limit: 2.0, ..ReachConfig::reach() })?;
        TaskEnv::new(model, Box::new(task), EnvConfig::default())
    };
    let envs = (0..budget.episodes).map(|_| short()).collect::<reachlab::Result<Vec<_>>>().expect("env");
    let mut train_env = VecEnv::new(envs, Autoreset::NextStep).expect("env");
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(seed);
    let model = explore(&mut train_env, budget.explore_steps, &mut rng);
    let dim = DRIVEN * FEATURES;
    // W₀ = Ĵᵀ / ‖Ĵ‖ (Frobenius): the model's transpose, with entries of order one.
    let norm = model.iter().map(|x| x * x).sum::<f64>().sqrt().max(1e-9);
    let mut mean: Vec<f64> = (0..dim).map(|i| model[(i % FEATURES) * DRIVEN + i / FEATURES] / norm).collect();
    let mut std = vec![0.3; dim];
    let mut elite_returns = vec![];
    for _ in 0..budget.iterations {
        // The same training seeds every iteration (common random numbers).
        let mut scored: Vec<(f64, Vec<f64>)> = (0..budget.population)
            .map(|k| {
                let w: Vec<f64> = if k == 0 {
                    mean.clone() // keep the current mean in the race
                } else {
                    mean.iter().zip(&std).map(|(m, s)| m + s * gaussian(&mut rng)).collect()
                };
                (evaluate(&mut train_env, Some(&w), 1000).0, w)
            })
            .collect();
        scored.sort_by(|a, b| b.0.total_cmp(&a.0));
        let elite = &scored[..budget.elite];
        for k in 0..dim {
            let m = elite.iter().map(|(_, w)| w[k]).sum::<f64>() / elite.len() as f64;
            let v = elite.iter().map(|(_, w)| (w[k] - m).powi(2)).sum::<f64>() / elite.len() as f64;
            mean[k] = m;
            std[k] = v.sqrt() + 0.01;
        }
        elite_returns.push(elite.iter().map(|(r, _)| r).sum::<f64>() / elite.len() as f64);
    }
    let mut test_env =
        VecEnv::make("reach", budget.test_episodes, EnvConfig::default(), Autoreset::NextStep).expect("env");
    let held_out = 1_000_000;
    let learned_success = evaluate(&mut test_env, Some(&mean), held_out).1;
    let random_success = evaluate(&mut test_env, None, held_out).1;
    Report { elite_returns, learned_success, random_success }
}

/// Random actions on the driven joints; least squares for Δp_hand ≈ Ĵ a. Returns Ĵ
/// row-major (3 × DRIVEN), m per step per unit action.
fn explore(vec: &mut VecEnv<TaskEnv>, steps: usize, rng: &mut impl rand::Rng) -> Vec<f64> {
    let (n, obs_dim, act_dim) = (vec.len(), vec.obs_dim(), vec.act_dim());
    let hand = |obs: &[f32], i: usize| -> [f64; 3] {
        let o = &obs[i * obs_dim + 26..i * obs_dim + 29];
        [f64::from(o[0]), f64::from(o[1]), f64::from(o[2])]
    };
    let mut before = vec.reset(Some(500)).expect("reset").to_vec();
    let mut actions = vec![0.0f32; n * act_dim];
    // Normal equations: (Σ a aᵀ) Ĵᵀ = Σ a Δpᵀ.
    let mut ata = nalgebra::DMatrix::<f64>::zeros(DRIVEN, DRIVEN);
    let mut atp = nalgebra::DMatrix::<f64>::zeros(DRIVEN, 3);
    for _ in 0..steps {
        for i in 0..n {
            for j in 0..DRIVEN {
                actions[i * act_dim + j] = rng.random_range(-1.0..=1.0);
            }
        }
        let step = vec.step(&actions).expect("step");
        for i in 0..n {
            if step.outcomes[i].terminated() || step.outcomes[i].truncated() || step.outcomes[i].time_s == 0.0 {
                continue; // an episode boundary: no transition
            }
            let (p0, p1) = (hand(&before, i), hand(step.obs, i));
            let a = &actions[i * act_dim..i * act_dim + DRIVEN];
            for r in 0..DRIVEN {
                for c in 0..DRIVEN {
                    ata[(r, c)] += f64::from(a[r]) * f64::from(a[c]);
                }
                for c in 0..3 {
                    atp[(r, c)] += f64::from(a[r]) * (p1[c] - p0[c]);
                }
            }
        }
        before.copy_from_slice(step.obs);
    }
    let jt = ata.lu().solve(&atp).unwrap_or_else(|| nalgebra::DMatrix::zeros(DRIVEN, 3));
    (0..3).flat_map(|r| (0..DRIVEN).map(move |c| (r, c))).map(|(r, c)| jt[(c, r)]).collect()
}

fn gaussian(rng: &mut impl rand::Rng) -> f64 {
    let u1: f64 = rng.random_range(f64::EPSILON..1.0);
    let u2: f64 = rng.random_range(0.0..1.0);
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

#[allow(dead_code)]
fn main() {
    let budget = Budget { iterations: 8, population: 12, elite: 3, episodes: 6, test_episodes: 40, explore_steps: 50 };
    let started = std::time::Instant::now();
    let r = train(budget, 1);
    for (i, ret) in r.elite_returns.iter().enumerate() {
        println!("iteration {i:>2}: elite mean return {ret:.2}");
    }
    println!(
        "held-out success: learned {:.0} % vs random actions {:.0} % ({:.1} s)",
        100.0 * r.learned_success,
        100.0 * r.random_success,
        started.elapsed().as_secs_f64()
    );
}
