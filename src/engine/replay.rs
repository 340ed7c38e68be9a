//! Re-simulating a recorded episode from the file alone, and comparing every state.

use super::{CommandSource, Engine, EpisodeMetrics, Observer, RESET_OPTIONS_KEY, Recorder, ResetEvent, StepEvent};
use crate::controllers::{ControlInput, ControlReport, Controller, MinJerk, make_controller};
use crate::error::Result;
use crate::model::RobotModel;
use crate::record::{JointSample, attached_model, damaged, inspect, joint_states, read_robot};
use crate::sim::{Sim, SimConfig};
use crate::tasks::{ResetOptions, TaskRng, make_task_with};
use rand::SeedableRng;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::Path;

/// Where a re-simulation first differs from its recording.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Divergence {
    /// Control step (0 = the state after reset).
    pub step: usize,
    /// Simulated time of the step (s).
    pub time_s: f64,
    /// The channel that differs (`/joint_states`, `episode` for the episode's length, or
    /// `episode_summary` for a summary entry).
    pub channel: &'static str,
    /// The field, with the joint (`position[5] (r_elbow)`).
    pub field: String,
    /// The recorded value.
    pub recorded: f64,
    /// The re-simulated value.
    pub replayed: f64,
}

/// The result of [`verify`].
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Verdict {
    /// Every recorded state was reproduced bit for bit.
    Identical {
        /// Control steps compared (after the initial state).
        steps: usize,
    },
    /// The first difference.
    Diverged(Divergence),
}

/// What a recording needs to be re-simulated, rebuilt from its header and attachment.
pub struct Rebuilt {
    /// The robot, the task and the simulator with the recorded settings.
    pub engine: Engine,
    /// The controller with the recorded parameters; `None` for gym episodes, whose
    /// recorded commands are applied instead.
    pub controller: Option<Box<dyn Controller>>,
    /// The episode generator, advanced to the recorded episode.
    pub rng: TaskRng,
    /// The recorded seed.
    pub seed: u64,
    /// Episodes drawn from the seed before the recorded one.
    pub episode_since_seed: u64,
    /// What the episode's reset fixed instead of drawing it.
    pub options: ResetOptions,
}

/// Most episodes of a seeded stream replay draws again to reach a recorded one (a
/// million resets take minutes; a damaged header must not make replay run for days).
const MAX_EPISODES_SINCE_SEED: u64 = 1_000_000;

/// Rebuilds robot, simulator, task, controller and generator from a recording. Fails,
/// saying why, for a file written by another reachlab version, one without a header or
/// robot attachment, or one whose header names a task or parameter this version lacks.
pub fn rebuild(path: &Path) -> Result<Rebuilt> {
    let info = inspect(path)?;
    let header = info.header().ok_or_else(|| damaged(path, "it has no `reachlab` header metadata".into()))?;
    let get = |key: &str| header.get(key).ok_or_else(|| damaged(path, format!("its header has no `{key}`")));
    let version = get("reachlab_version")?;
    if version != env!("CARGO_PKG_VERSION") {
        return Err(damaged(
            path,
            format!(
                "it was recorded by reachlab {version}; this is {}: replay needs the same version",
                env!("CARGO_PKG_VERSION")
            ),
        ));
    }
    let model = attached_model(path, &read_robot(path)?, header)?;
    if get("robot")? != model.name() {
        return Err(damaged(
            path,
            format!("its header names robot '{}' but the attached URDF is '{}'", get("robot")?, model.name()),
        ));
    }
    let section = |prefix: &str| section(header, prefix);
    let sim_config = recorded_sim_config(header)?;
    let mut task_params = section("task.");
    super::compat::fill_task_settings(get("task")?, &mut task_params);
    let task = make_task_with(get("task")?, &model, &task_params)?;
    let seed_text = get("seed")?;
    let seed: u64 = seed_text.parse().map_err(|_| damaged(path, format!("its seed '{seed_text}' is not a number")))?;
    let mut rng = TaskRng::seed_from_u64(seed);
    let gym = header.contains_key("gym.action_mode");
    let controller =
        if gym { None } else { Some(controller_from(&model, get("controller")?, &section("controller."))?) };
    // An episode may be the k-th of its seeded stream (a gym env's): draw the k before
    // it. Recordings made before the engine name it `gym.episode_since_seed`.
    let earlier_text = header.get("episode_since_seed").or_else(|| header.get("gym.episode_since_seed"));
    let episode_since_seed: u64 = match earlier_text {
        None => 0,
        Some(k) => k.parse().map_err(|_| damaged(path, format!("its episode_since_seed '{k}' is not a number")))?,
    };
    if episode_since_seed > MAX_EPISODES_SINCE_SEED {
        return Err(damaged(
            path,
            format!(
                "its episode_since_seed {episode_since_seed} is more than {MAX_EPISODES_SINCE_SEED} episodes to draw again"
            ),
        ));
    }
    let options: ResetOptions = match header.get(RESET_OPTIONS_KEY) {
        None => ResetOptions::default(),
        Some(json) => serde_json::from_str(json)
            .map_err(|e| damaged(path, format!("its `{RESET_OPTIONS_KEY}` does not parse: {e}")))?,
    };
    let mut sim_scratch = Sim::new(&model, sim_config)?;
    let mut scratch_task = make_task_with(get("task")?, &model, &task_params)?;
    let mut q = vec![0.0; model.dof()];
    for _ in 0..episode_since_seed {
        scratch_task.reset(&mut rng, &mut sim_scratch, &mut q)?;
    }
    Ok(Rebuilt { engine: Engine::new(&model, task, sim_config)?, controller, rng, seed, episode_since_seed, options })
}

/// The simulator settings a recording's header (its `sim.*` keys) stands for. A setting
/// the header lacks was added after the recording was made and takes the value it ran
/// with ([`compat::sim_config`](super::compat::sim_config)); an unknown or malformed one
/// is an error.
pub fn recorded_sim_config(header: &BTreeMap<String, String>) -> Result<SimConfig> {
    super::compat::sim_config().with_settings(&section(header, "sim."))
}

/// The header's keys that start with `prefix`, without it.
fn section(header: &BTreeMap<String, String>, prefix: &str) -> BTreeMap<String, String> {
    header.iter().filter_map(|(k, v)| k.strip_prefix(prefix).map(|k| (k.to_string(), v.clone()))).collect()
}

/// A controller by registry name with recorded parameters (`inner` rebuilds a
/// minimum-jerk wrapper around the controller it wrapped); a parameter the recording
/// lacks takes the value recordings ran with before it existed
/// ([`compat::controller_parameter`](super::compat::controller_parameter)).
fn controller_from(model: &RobotModel, name: &str, params: &BTreeMap<String, String>) -> Result<Box<dyn Controller>> {
    let mut c: Box<dyn Controller> = match params.get("inner") {
        Some(inner) if name == "minjerk" && inner != "dls" => {
            Box::new(MinJerk::new(make_controller(inner, model)?, model)?)
        }
        _ => make_controller(name, model)?,
    };
    let mut recorded: BTreeMap<String, String> =
        params.iter().filter(|(k, _)| k.as_str() != "inner").map(|(k, v)| (k.clone(), v.clone())).collect();
    for p in c.params() {
        if let Some(value) = super::compat::controller_parameter(c.as_ref(), p.name) {
            recorded.entry(p.name.to_string()).or_insert_with(|| value.to_string());
        }
    }
    c.set_params(&recorded)?;
    Ok(c)
}

/// A recording's commands, one per control step (after the simulator's clamp, as
/// recorded): what a gym episode's policy sent, applied again.
struct RecordedCommands<'a> {
    samples: &'a [JointSample],
    next: usize,
}

impl CommandSource for RecordedCommands<'_> {
    fn source_name(&self) -> &str {
        "recorded"
    }
    fn restart(&mut self) {
        self.next = 1;
    }
    fn write_command(&mut self, _input: &ControlInput, command: &mut [f64]) -> Option<ControlReport> {
        let recorded = self.samples.get(self.next).map_or(&[][..], |s| &s.command);
        for (c, r) in command.iter_mut().zip(recorded) {
            *c = *r;
        }
        self.next += 1;
        None
    }
    fn describe(&self, header: &mut BTreeMap<String, String>) {
        header.insert("controller".into(), "none".into());
    }
}

/// Compares every state the engine reaches with the recorded one, bit for bit, and
/// keeps the first difference. The commands are compared only where a controller made
/// them again: replaying a gym episode applies the recorded ones, so comparing them
/// would check nothing.
struct Compare<'a> {
    samples: &'a [JointSample],
    names: Vec<String>,
    commands: bool,
    divergence: Option<Divergence>,
}

impl Compare<'_> {
    fn check(&mut self, step: usize, q: &[f64], qd: &[f64], command: &[f64]) {
        if self.divergence.is_some() {
            return;
        }
        let Some(sample) = self.samples.get(step) else { return };
        let time_s = sample.time_ns as f64 * 1e-9;
        let fields = [
            ("position", &sample.position, q),
            ("velocity", &sample.velocity, qd),
            ("command", &sample.command, command),
        ];
        let compared = if self.commands { 3 } else { 2 };
        for (field, recorded, replayed) in fields.into_iter().take(compared) {
            let differs = |field: String, recorded: f64, replayed: f64| Divergence {
                step,
                time_s,
                channel: crate::record::JOINT_STATES_TOPIC,
                field,
                recorded,
                replayed,
            };
            if recorded.len() != replayed.len() {
                let d = differs(format!("{field} (length)"), recorded.len() as f64, replayed.len() as f64);
                self.divergence = Some(d);
                return;
            }
            if let Some(i) = (0..recorded.len()).find(|&i| recorded[i].to_bits() != replayed[i].to_bits()) {
                let joint = self.names.get(i).map_or("?", String::as_str);
                self.divergence = Some(differs(format!("{field}[{i}] ({joint})"), recorded[i], replayed[i]));
                return;
            }
        }
    }
}

impl Observer for Compare<'_> {
    fn on_reset(&mut self, e: &ResetEvent) -> Result<()> {
        self.check(0, e.q, e.qd, e.command);
        Ok(())
    }
    fn on_step(&mut self, e: &StepEvent) -> Result<()> {
        self.check(e.step, e.frame.q, e.frame.qd, e.frame.command);
        let recorded_steps = self.samples.len() - 1;
        if self.divergence.is_none() && e.outcome.is_done() && e.step < recorded_steps {
            self.divergence = Some(Divergence {
                step: e.step,
                time_s: e.frame.time,
                channel: "episode",
                field: "length (steps)".into(),
                recorded: recorded_steps as f64,
                replayed: e.step as f64,
            });
        }
        Ok(())
    }
}

/// Re-simulates a recording from the file alone (robot, task, controller, simulator
/// settings and seed from its header and attachment) and compares every recorded
/// `/joint_states` — positions, velocities and commands — bit for bit, then the
/// episode summary against the re-simulated one. Gym episodes apply their recorded
/// commands instead of a controller (so their positions and velocities are compared,
/// not the commands they were given).
pub fn verify(path: &Path) -> Result<Verdict> {
    let samples = joint_states(path)?;
    if samples.is_empty() {
        return Err(damaged(path, "it has no /joint_states messages".into()));
    }
    let Rebuilt { mut engine, mut controller, mut rng, seed, episode_since_seed, options } = rebuild(path)?;
    let mut compare = Compare {
        samples: &samples,
        names: engine.model().joint_names().map(String::from).collect(),
        commands: controller.is_some(),
        divergence: None,
    };
    let mut recorded = RecordedCommands { samples: &samples, next: 1 };
    let source: &mut dyn CommandSource = match controller.as_mut() {
        Some(c) => c,
        None => &mut recorded,
    };
    engine.reset_with(&mut rng, seed, episode_since_seed, &options, source, &mut compare)?;
    let summary = inspect(path)?.summary().cloned();
    // A chatter stop refused one command after the last recorded state.
    let stopped = summary.as_ref().is_some_and(|s| s.get("chatter_stop_s").is_some_and(|t| t.parse::<f64>().is_ok()));
    // A recording cut short (an interrupted run) is compared as far as it goes.
    while engine.is_running() && engine.steps() + 1 < samples.len() && compare.divergence.is_none() {
        engine.step(source, &mut compare)?;
    }
    if stopped && compare.commands && engine.is_running() && compare.divergence.is_none() {
        engine.step(source, &mut compare)?;
    }
    if compare.divergence.is_none()
        && let Some(summary) = &summary
    {
        let mut replayed = engine.metrics().to_map();
        source.summarise(&mut replayed);
        // Replayed commands come without the controller's reports, whose saturation the
        // recorded summary counted, and as the acceleration limits left them, so the
        // limits find nothing left to change. A gym episode's refused action is not in
        // its recording, so its stop is not re-enacted.
        if controller.is_none() {
            replayed.remove("saturated_fraction");
            replayed.remove("acceleration_limited_fraction");
            if stopped {
                for key in ["outcome", "success", "chatter_stop_s", "chatter_stop_joint"] {
                    replayed.remove(key);
                }
            }
        }
        compare.divergence = summary_divergence(summary, &replayed, engine.steps(), engine.sim().time());
    }
    Ok(match compare.divergence {
        Some(d) => Verdict::Diverged(d),
        None => Verdict::Identical { steps: engine.steps() },
    })
}

/// The first entry of a recorded episode summary that the re-simulated episode's does
/// not reproduce (wall time and the file's name aside; entries only one side has, as
/// in summaries written by earlier versions, are skipped).
fn summary_divergence(
    recorded: &BTreeMap<String, String>,
    replayed: &BTreeMap<String, String>,
    step: usize,
    time_s: f64,
) -> Option<Divergence> {
    let (key, value, again) = recorded
        .iter()
        .filter(|(k, _)| !["wall_time_s", "file"].contains(&k.as_str()))
        .find_map(|(k, v)| replayed.get(k).filter(|r| *r != v).map(|r| (k, v, r)))?;
    let number = |text: &str| text.parse().unwrap_or(f64::NAN);
    Some(Divergence {
        step,
        time_s,
        channel: crate::record::SUMMARY_METADATA,
        field: format!("{key} (recorded {value}, replayed {again})"),
        recorded: number(value),
        replayed: number(again),
    })
}

/// Re-runs a recorded `run` episode and records it again to `out` (after a schema
/// change, say). Gym episodes cannot be re-recorded this way: their actions came from a
/// policy.
pub fn rerecord(path: &Path, out: &Path) -> Result<EpisodeMetrics> {
    crate::files::check_not_input(path, out, "replay --out")?;
    let Rebuilt { mut engine, controller, mut rng, seed, episode_since_seed, options } = rebuild(path)?;
    let mut controller = controller.ok_or_else(|| {
        damaged(path, "it is a gym episode (actions from a policy): `replay --verify` checks it, `--out` needs a controller episode".into())
    })?;
    let mut recorder = Recorder::to_file(out, None);
    engine.reset_with(&mut rng, seed, episode_since_seed, &options, controller.as_mut(), &mut recorder)?;
    let mut metrics = engine.run_to_end(controller.as_mut(), &mut recorder)?;
    recorder.close()?;
    metrics.file = Some(out.to_path_buf());
    Ok(metrics)
}
