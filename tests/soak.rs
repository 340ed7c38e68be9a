//! Soak: every task under its best controller with residual actions that are random,
//! saturating (all +1) or oscillating (±1 flipping at every control step), for
//! `REACHLAB_SOAK_STEPS` env steps in all (default 20,000, what CI runs; the long run is
//! `REACHLAB_SOAK_STEPS=1000000 cargo test --release --test soak -- --nocapture`).
//! No observation may be NaN or ±∞, no joint may pass its limit by more than 2e-3 rad,
//! the resident memory may not grow in the second half of the run, and the first
//! episode of every task and pattern replays bit for bit.

use rand::{RngExt, SeedableRng};
use reachlab::engine::replay::{Verdict, verify};
use reachlab::gym::{ActionMode, Env, EnvConfig};
use reachlab::tasks::TASKS;
use std::path::Path;

/// Resident memory of this process (kB), from /proc (0 where there is none).
fn rss_kb() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let line = status.lines().find(|l| l.starts_with("VmRSS:")).unwrap_or("");
    line.split_whitespace().nth(1).and_then(|v| v.parse().ok()).unwrap_or(0)
}

#[test]
fn every_task_survives_random_saturating_and_oscillating_actions() {
    let budget: usize = std::env::var("REACHLAB_SOAK_STEPS").ok().and_then(|v| v.parse().ok()).unwrap_or(20_000);
    let patterns = ["random", "saturating", "oscillating"];
    let per_run = (budget / (TASKS.len() * patterns.len())).max(1);
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("soak");
    let _ = std::fs::remove_dir_all(&out);
    let model = reachlab::RobotModel::humanoid().unwrap();
    let limits: Vec<_> = model.limits().cloned().collect();
    let n = model.dof();
    let (mut steps, mut episodes, mut worst_past_limit) = (0usize, 0usize, 0.0f64);
    let mut rng = rand::rngs::ChaCha8Rng::seed_from_u64(9);
    let start_kb = rss_kb();
    let mut middle_kb = start_kb;
    let mut recorded = vec![];
    for (r, (&task, pattern)) in TASKS.iter().flat_map(|t| patterns.iter().map(move |p| (t, *p))).enumerate() {
        if r == TASKS.len() * patterns.len() / 2 {
            middle_kb = rss_kb();
        }
        let dir = out.join(format!("{task}_{pattern}"));
        let action = ActionMode::Residual { controller: reachlab::eval::best_controller(task).into(), scale: 0.3 };
        let mut env =
            reachlab::make(task, EnvConfig { action, record: Some(dir.clone()), ..EnvConfig::default() }).unwrap();
        env.reset(Some(r as u64)).unwrap();
        // Only the first episode of each run is recorded (and replayed below).
        let mut recording = true;
        for k in 0..per_run {
            let a: Vec<f32> = match pattern {
                "random" => (0..n).map(|_| rng.random_range(-1.5f32..1.5)).collect(),
                "saturating" => vec![1.0; n],
                _ => vec![if k % 2 == 0 { 1.0 } else { -1.0 }; n],
            };
            let s = env.step(&a).unwrap();
            steps += 1;
            assert!(s.obs.iter().all(|v| v.is_finite()), "{task} {pattern} step {k}: {:?}", s.obs);
            for (i, lim) in limits.iter().enumerate() {
                let q = f64::from(s.obs[i]);
                worst_past_limit = worst_past_limit.max(lim.lower - q).max(q - lim.upper);
            }
            if s.terminated || s.truncated {
                episodes += 1;
                if recording {
                    recorded.push(dir.join(format!("{task}_residual_ep0.mcap")));
                    recording = false;
                    env = reachlab::make(task, EnvConfig { action: env.action_mode().clone(), ..EnvConfig::default() })
                        .unwrap();
                }
                env.reset(Some(r as u64 + 1000 * k as u64)).unwrap();
            }
        }
        if recording {
            recorded.push(dir.join(format!("{task}_residual_ep0.mcap")));
        }
        env.close().unwrap();
    }
    let end_kb = rss_kb();
    eprintln!(
        "soak: {steps} env steps, {episodes} episodes, worst joint past its limit {worst_past_limit:.1e} rad, resident memory {start_kb} → {middle_kb} → {end_kb} kB"
    );
    assert!(worst_past_limit <= 2e-3, "a joint went {worst_past_limit} rad past its limit");
    assert!(end_kb <= middle_kb + 64 * 1024, "memory grew from {middle_kb} to {end_kb} kB in the second half");
    for file in &recorded {
        match verify(file).unwrap() {
            Verdict::Identical { .. } => {}
            other => panic!("{}: {other:?}", file.display()),
        }
    }
}
