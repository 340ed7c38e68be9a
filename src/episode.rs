//! Running one episode: task reset → control ticks (controller → sim → task) → metrics,
//! optionally recorded to MCAP.

use crate::controllers::{ControlInput, ControlStatus, Controller};
use crate::env::Sim;
use crate::error::Result;
use crate::record::{BackgroundRecorder, LiveServer, StepFrame};
use crate::tasks::{Outcome, Task, TaskView};
use rand::SeedableRng;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// Set by [`request_stop`]: every running episode ends at its next control step.
static STOP: AtomicBool = AtomicBool::new(false);

/// Asks every running episode to end at its next control step with
/// [`Error::Interrupted`](crate::Error::Interrupted), closing its recording properly
/// (what a SIGINT or SIGTERM handler calls; safe from any thread).
pub fn request_stop() {
    STOP.store(true, Ordering::Relaxed);
}

/// Whether a stop was requested.
pub fn stop_requested() -> bool {
    STOP.load(Ordering::Relaxed)
}

/// What one episode did.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EpisodeMetrics {
    /// Seed of the episode's random draws.
    pub seed: u64,
    /// Whether the task ended in success.
    pub success: bool,
    /// How it ended.
    pub outcome: Outcome,
    /// Control steps taken.
    pub steps: usize,
    /// Simulated time (s).
    pub sim_time_s: f64,
    /// Task error at the end, in `error_unit`.
    pub final_error: f64,
    /// Smallest task error during the episode.
    pub min_error: f64,
    /// Unit of the task error ("m", "rad", "N").
    pub error_unit: &'static str,
    /// Simulated time at which the task terminated in success (s); `None` for a failure
    /// and for tracking tasks, which are scored at the time limit.
    pub time_to_success_s: Option<f64>,
    /// Distance travelled by the `hand` frame (m; 0 for a robot without one).
    pub path_length_m: f64,
    /// Control steps that ended with a robot link touching a scene object.
    pub contact_steps: usize,
    /// Control steps that ended with two robot links touching each other.
    pub self_contact_steps: usize,
    /// Deepest penetration of any contact (m).
    pub max_penetration_m: f64,
    /// Largest joint-limit violation at any physics step (rad).
    pub max_limit_violation_rad: f64,
    /// Largest distance a hard joint stop put a joint back at any physics step (rad; 0
    /// with [`SimConfig::hard_joint_stops`](crate::env::SimConfig::hard_joint_stops) off):
    /// how far past its stop the solver's step alone would have left it.
    pub max_stop_correction_rad: f64,
    /// Times a joint came within 1 mrad of a limit (each logged on `/log`).
    pub limit_hits: usize,
    /// RMS over joints and steps of achieved − commanded joint velocity (rad/s).
    pub rms_velocity_error: f64,
    /// Fraction of control ticks whose command was scaled to fit the limits.
    pub saturated_fraction: f64,
    /// Sum of all reward terms over the episode.
    pub total_reward: f64,
    /// Wall-clock time of the episode (s).
    pub wall_time_s: f64,
    /// The recording, if one was written.
    pub file: Option<PathBuf>,
}

impl EpisodeMetrics {
    /// The metrics as strings, for the `episode_summary` metadata record.
    pub fn to_map(&self) -> BTreeMap<String, String> {
        let mut map = BTreeMap::new();
        if let Ok(serde_json::Value::Object(o)) = serde_json::to_value(self) {
            for (k, v) in o {
                let text = match v {
                    serde_json::Value::String(s) => s,
                    other => other.to_string(),
                };
                map.insert(k, text);
            }
        }
        map
    }
}

/// The header recorded with every episode: everything needed to rebuild it. `controller`
/// is `None` when actions come straight from a policy (gym `joint_velocity`).
pub fn episode_header(
    sim: &Sim,
    task: &dyn Task,
    controller: Option<&dyn Controller>,
    seed: u64,
) -> BTreeMap<String, String> {
    let mut h = BTreeMap::new();
    h.insert("reachlab_version".into(), env!("CARGO_PKG_VERSION").into());
    h.insert("robot".into(), sim.model().name().into());
    h.insert("task".into(), task.name().into());
    for (k, v) in task.params() {
        h.insert(format!("task.{k}"), v);
    }
    h.insert("task_error_unit".into(), task.error_unit().into());
    h.insert("controller".into(), controller.map_or("none", |c| c.name()).into());
    if let Some(c) = controller {
        if let Some(inner) = c.inner() {
            h.insert("controller.inner".into(), inner.into());
        }
        for p in c.params() {
            h.insert(format!("controller.{}", p.name), p.value.to_string());
        }
    }
    h.insert("seed".into(), seed.to_string());
    if let Ok(serde_json::Value::Object(o)) = serde_json::to_value(sim.config()) {
        for (k, v) in o {
            h.insert(format!("sim.{k}"), v.to_string());
        }
    }
    h.insert("control_dt".into(), sim.config().control_dt().to_string());
    h
}

/// Runs one episode of `task` under `controller` in `sim`, seeded with `seed`,
/// recording to `record` if given. On an error mid-episode the recording is closed
/// with everything up to the error and a `/log` line saying what went wrong.
pub fn run_episode(
    sim: &mut Sim,
    task: &mut dyn Task,
    controller: &mut dyn Controller,
    seed: u64,
    record: Option<&Path>,
) -> Result<EpisodeMetrics> {
    run_episode_with(sim, task, controller, seed, record, None)
}

/// [`run_episode`] served live: the recording's channels also go to the clients of
/// `live` (a Foxglove WebSocket server), and the episode runs in real time (one
/// simulated second per wall second) so they can watch it.
pub fn run_live_episode(
    sim: &mut Sim,
    task: &mut dyn Task,
    controller: &mut dyn Controller,
    seed: u64,
    record: &Path,
    live: &LiveServer,
) -> Result<EpisodeMetrics> {
    run_episode_with(sim, task, controller, seed, Some(record), Some(live))
}

fn run_episode_with(
    sim: &mut Sim,
    task: &mut dyn Task,
    controller: &mut dyn Controller,
    seed: u64,
    record: Option<&Path>,
    live: Option<&LiveServer>,
) -> Result<EpisodeMetrics> {
    let started = Instant::now();
    let mut rng = crate::tasks::TaskRng::seed_from_u64(seed);
    let mut q = vec![0.0; sim.model().dof()];
    task.reset(&mut rng, sim, &mut q)?;
    sim.reset(&q)?;
    controller.reset();
    let header = || episode_header(sim, task, Some(controller), seed);
    // Encoding and writing run on the recorder's own thread.
    let mut recorder = match record {
        Some(path) => Some(BackgroundRecorder::create(path, sim.model(), controller.name(), &header(), live)?),
        None => None,
    };
    if let Some(r) = &mut recorder {
        r.scene(0.0, sim.objects())?;
        r.log(
            0.0,
            false,
            &format!("episode start: task {} controller {} seed {seed}", task.name(), controller.name()),
        )?;
        // The header and the scene reach the disk before the first step: a crash keeps them.
        r.flush()?;
    }
    let result = episode_loop(sim, task, controller, recorder.as_mut(), live, &mut q, seed);
    let mut metrics = match result {
        Ok(m) => m,
        Err(e) => {
            if let Some(r) = &mut recorder {
                // The episode's own error is the one to report.
                let _ = r.log(sim.time(), true, &format!("episode aborted: {e}"));
            }
            return Err(e);
        }
    };
    metrics.wall_time_s = started.elapsed().as_secs_f64();
    if let Some(mut r) = recorder.take() {
        let line = if metrics.success { "success" } else { "no success" };
        r.log(sim.time(), !metrics.success, &format!("episode end: {line} after {:.2} s", metrics.sim_time_s))?;
        metrics.file = Some(r.path().to_path_buf());
        r.finish(&metrics.to_map())?;
    }
    Ok(metrics)
}

fn episode_loop(
    sim: &mut Sim,
    task: &mut dyn Task,
    controller: &mut dyn Controller,
    mut recorder: Option<&mut BackgroundRecorder>,
    live: Option<&LiveServer>,
    q: &mut [f64],
    seed: u64,
) -> Result<EpisodeMetrics> {
    let started = Instant::now();
    let model = sim.model().clone();
    let n = model.dof();
    let dt = sim.config().control_dt();
    // The runner enforces the time limit too, so no task can run forever.
    let max_steps = (task.time_limit() / dt - 1e-9).ceil().max(1.0) as usize;
    let hand = model.link_id("hand").ok();
    let mut qd = vec![0.0; n];
    let mut command = vec![0.0; n];
    let mut rewards = vec![0.0; task.reward_terms().len()];
    let mut poses = model.new_link_poses();
    let mut at_limit = vec![false; n];
    sim.observe(q, &mut qd)?;
    model.forward_kinematics(q, &mut poses)?;
    if let Some(r) = recorder.as_deref_mut() {
        r.state(0.0, q, &qd, sim.command())?;
    }
    let mut m = EpisodeMetrics {
        seed,
        success: false,
        outcome: Outcome::Running,
        steps: 0,
        sim_time_s: 0.0,
        final_error: task.error(),
        min_error: task.error(),
        error_unit: task.error_unit(),
        contact_steps: 0,
        self_contact_steps: 0,
        max_penetration_m: 0.0,
        time_to_success_s: None,
        path_length_m: 0.0,
        max_limit_violation_rad: 0.0,
        max_stop_correction_rad: 0.0,
        limit_hits: 0,
        rms_velocity_error: 0.0,
        saturated_fraction: 0.0,
        total_reward: 0.0,
        wall_time_s: 0.0,
        file: None,
    };
    let (mut velocity_err2, mut saturated) = (0.0, 0usize);
    let hand_at = |poses: &crate::model::LinkPoses| hand.map(|h| poses.get(h).translation.vector);
    let mut hand_before = hand_at(&poses);
    let mut scene_recorded = sim.scene_revision();
    while !m.outcome.is_done() {
        if stop_requested() {
            return Err(crate::Error::Interrupted { time_s: sim.time() });
        }
        task.update(sim.time(), sim)?;
        let input = ControlInput { model: &model, q, qd: &qd, poses: &poses, goal: task.goal(), dt };
        let report = controller.command(&input, &mut command);
        if report.status == ControlStatus::Saturated {
            saturated += 1;
        }
        sim.apply(&command)?;
        sim.step()?;
        sim.observe(q, &mut qd)?;
        model.forward_kinematics(q, &mut poses)?;
        let view = TaskView::after_step(&model, sim, q, &qd, &poses);
        m.contact_steps += usize::from(view.contacts.robot_scene_pairs > 0);
        m.self_contact_steps += usize::from(view.contacts.self_pairs > 0);
        m.max_penetration_m = m.max_penetration_m.max(view.contacts.max_penetration);
        m.outcome = task.evaluate(&view, &mut rewards);
        m.steps += 1;
        if m.steps >= max_steps && !m.outcome.is_done() {
            m.outcome = Outcome::Truncated;
        }
        m.total_reward += rewards.iter().sum::<f64>();
        m.final_error = task.error();
        m.min_error = m.min_error.min(m.final_error);
        let hand_now = hand_at(&poses);
        if let (Some(a), Some(b)) = (hand_before, hand_now) {
            m.path_length_m += (b - a).norm();
        }
        hand_before = hand_now;
        velocity_err2 += qd.iter().zip(sim.command()).map(|(v, c)| (v - c).powi(2)).sum::<f64>();
        for (d, ((&qi, lim), hit)) in q.iter().zip(model.limits()).zip(at_limit.iter_mut()).enumerate() {
            let distance = (qi - lim.lower).min(lim.upper - qi);
            if !*hit && distance <= LIMIT_HIT_MARGIN {
                m.limit_hits += 1;
                if let Some(r) = recorder.as_deref_mut() {
                    let side = if qi - lim.lower < lim.upper - qi { "lower" } else { "upper" };
                    let name = model.joint_names().nth(d).unwrap_or("?");
                    r.log(sim.time(), false, &format!("limit hit: {name} at its {side} limit (q = {qi:.4} rad)"))?;
                }
            }
            *hit = distance <= 2.0 * LIMIT_HIT_MARGIN;
        }
        if let Some(r) = recorder.as_deref_mut() {
            if sim.scene_revision() != scene_recorded {
                r.scene(sim.time(), sim.objects())?;
                scene_recorded = sim.scene_revision();
            }
            r.step(&StepFrame {
                time: sim.time(),
                q,
                qd: &qd,
                command: sim.command(),
                report: &report,
                reward_names: task.reward_terms(),
                rewards: &rewards,
                hand_target: task.goal().hand_position,
                task_error: task.error(),
            })?;
        }
        if let Some(live) = live {
            live.broadcast_time(sim.time());
            let due = std::time::Duration::from_secs_f64(sim.time());
            if let Some(wait) = due.checked_sub(started.elapsed()) {
                std::thread::sleep(wait);
            }
        }
    }
    m.success = task.success();
    m.sim_time_s = sim.time();
    // Tracking tasks decide success at the time limit: no time to success there.
    if m.outcome == (Outcome::Terminated { success: true }) {
        m.time_to_success_s = Some(sim.time());
    }
    m.max_limit_violation_rad = sim.max_limit_violation();
    m.max_stop_correction_rad = sim.max_stop_correction();
    m.rms_velocity_error = (velocity_err2 / (m.steps.max(1) * n) as f64).sqrt();
    m.saturated_fraction = saturated as f64 / m.steps.max(1) as f64;
    Ok(m)
}

/// A joint within this distance of a limit has hit it (rad or m).
const LIMIT_HIT_MARGIN: f64 = 1e-3;
