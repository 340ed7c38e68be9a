//! Re-simulating a recorded episode from the file alone, and comparing every state.

use super::protobuf::for_each_field;
use super::reader::{inspect, read_topics};
use super::writer::URDF_ATTACHMENT;
use crate::controllers::{ControlInput, Controller, MinJerk, make_controller};
use crate::env::{Sim, SimConfig};
use crate::episode::{EpisodeMetrics, run_episode};
use crate::error::{Error, Result};
use crate::model::RobotModel;
use crate::tasks::{Task, TaskRng, TaskView, make_task_with};
use rand::SeedableRng;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::Path;

/// One recorded `/joint_states` message.
#[derive(Debug, Clone, PartialEq)]
pub struct JointSample {
    /// Log time (ns, simulated).
    pub time_ns: u64,
    /// Joint positions (rad or m).
    pub position: Vec<f64>,
    /// Joint velocities (rad/s or m/s).
    pub velocity: Vec<f64>,
    /// The command in force (rad/s or m/s).
    pub command: Vec<f64>,
}

/// Where a re-simulation first differs from its recording.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Divergence {
    /// Control step (0 = the state after reset).
    pub step: usize,
    /// Simulated time of the step (s).
    pub time_s: f64,
    /// The channel that differs (`/joint_states`, or `episode` for the episode's length).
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
    /// The robot, from the attached URDF.
    pub model: RobotModel,
    /// The simulator with the recorded settings.
    pub sim: Sim,
    /// The task with the recorded parameters.
    pub task: Box<dyn Task>,
    /// The controller with the recorded parameters; `None` for gym episodes, whose
    /// recorded commands are applied instead.
    pub controller: Option<Box<dyn Controller>>,
    /// The episode generator, advanced to the recorded episode.
    pub rng: TaskRng,
    /// The recorded seed.
    pub seed: u64,
}

fn damaged(path: &Path, why: String) -> Error {
    Error::Recording { path: path.to_path_buf(), why }
}

/// Rebuilds model, simulator, task, controller and generator from a recording. Fails,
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
    let model = attached_model(path, read_topics(path, &[])?.urdf)?;
    if get("robot")? != model.name() {
        return Err(damaged(
            path,
            format!("its header names robot '{}' but the attached URDF is '{}'", get("robot")?, model.name()),
        ));
    }
    let section = |prefix: &str| section(header, prefix);
    let sim_config = recorded_sim_config(header)?;
    let sim = Sim::new(&model, sim_config)?;
    let task = make_task_with(get("task")?, &model, &section("task."))?;
    let seed_text = get("seed")?;
    let seed: u64 = seed_text.parse().map_err(|_| damaged(path, format!("its seed '{seed_text}' is not a number")))?;
    let mut rng = TaskRng::seed_from_u64(seed);
    let gym = header.contains_key("gym.action_mode");
    let controller =
        if gym { None } else { Some(controller_from(&model, get("controller")?, &section("controller."))?) };
    // A gym episode may be the k-th of its seeded stream: draw the k before it.
    let earlier: u64 = header.get("gym.episode_since_seed").and_then(|k| k.parse().ok()).unwrap_or(0);
    let mut sim_scratch = Sim::new(&model, sim_config)?;
    let mut scratch_task = make_task_with(get("task")?, &model, &section("task."))?;
    let mut q = vec![0.0; model.dof()];
    for _ in 0..earlier {
        scratch_task.reset(&mut rng, &mut sim_scratch, &mut q)?;
    }
    Ok(Rebuilt { model, sim, task, controller, rng, seed })
}

/// The simulator settings a recording's header (its `sim.*` keys) stands for. A setting
/// the header lacks was added after the recording was made and takes the value it ran
/// with ([`SimConfig::recorded_preset`]); an unknown or malformed one is an error.
pub fn recorded_sim_config(header: &BTreeMap<String, String>) -> Result<SimConfig> {
    crate::tasks::common::config_from("simulator", &SimConfig::recorded_preset(), &section(header, "sim."))
}

/// The header's keys that start with `prefix`, without it.
fn section(header: &BTreeMap<String, String>, prefix: &str) -> BTreeMap<String, String> {
    header.iter().filter_map(|(k, v)| k.strip_prefix(prefix).map(|k| (k.to_string(), v.clone()))).collect()
}

/// A controller by registry name with recorded parameters (`inner` rebuilds a
/// minimum-jerk wrapper around the controller it wrapped).
fn controller_from(model: &RobotModel, name: &str, params: &BTreeMap<String, String>) -> Result<Box<dyn Controller>> {
    let mut c: Box<dyn Controller> = match params.get("inner") {
        Some(inner) if name == "minjerk" && inner != "dls" => {
            Box::new(MinJerk::new(make_controller(inner, model)?, model)?)
        }
        _ => make_controller(name, model)?,
    };
    for (k, v) in params.iter().filter(|(k, _)| k.as_str() != "inner") {
        let value: f64 = v.parse().map_err(|_| Error::InvalidValue {
            what: format!("recorded controller parameter {k}"),
            why: format!("'{v}' is not a number"),
        })?;
        c.set_param(k, value)?;
    }
    Ok(c)
}

/// The robot of a recording, from its URDF attachment (as [`read_topics`] returns it).
pub(crate) fn attached_model(path: &Path, urdf: Option<Vec<u8>>) -> Result<RobotModel> {
    let urdf = urdf.ok_or_else(|| damaged(path, format!("it has no `{URDF_ATTACHMENT}` attachment")))?;
    RobotModel::from_urdf_str(&String::from_utf8_lossy(&urdf))
}

/// The `/joint_states` messages of a recording, decoded.
pub fn joint_states(path: &Path) -> Result<Vec<JointSample>> {
    let mut data = read_topics(path, &["/joint_states"])?;
    decode_joint_samples(path, std::mem::take(&mut data.messages[0]))
}

/// `/joint_states` messages (log time, payload) decoded; `path` names the file in the error.
pub(crate) fn decode_joint_samples(path: &Path, messages: Vec<(u64, Vec<u8>)>) -> Result<Vec<JointSample>> {
    messages
        .into_iter()
        .map(|(time_ns, data)| {
            decode_joint_states(&data).map(|(position, velocity, command)| JointSample {
                time_ns,
                position,
                velocity,
                command,
            })
        })
        .collect::<Option<Vec<_>>>()
        .ok_or_else(|| damaged(path, "a /joint_states message does not decode".into()))
}

/// Fields 3, 4, 5 (position, velocity, command) of a `JointStates` protobuf message.
fn decode_joint_states(data: &[u8]) -> Option<(Vec<f64>, Vec<f64>, Vec<f64>)> {
    let [mut p, mut v, mut c] = [Vec::new(), Vec::new(), Vec::new()];
    for_each_field(data, |field, value| match field {
        3 => value.doubles(&mut p),
        4 => value.doubles(&mut v),
        5 => value.doubles(&mut c),
        _ => {}
    })?;
    Some((p, v, c))
}

/// Re-simulates a recording from the file alone (robot, task, controller, simulator
/// settings and seed from its header and attachment) and compares every recorded
/// `/joint_states` — positions, velocities and commands — bit for bit. Gym episodes
/// apply their recorded commands instead of a controller.
pub fn verify(path: &Path) -> Result<Verdict> {
    let samples = joint_states(path)?;
    let Rebuilt { model, mut sim, mut task, mut controller, mut rng, .. } = rebuild(path)?;
    let n = model.dof();
    let mut q = vec![0.0; n];
    task.reset(&mut rng, &mut sim, &mut q)?;
    sim.reset(&q)?;
    if let Some(c) = controller.as_mut() {
        c.reset();
    }
    let (mut qd, mut command) = (vec![0.0; n], vec![0.0; n]);
    let mut poses = model.new_link_poses();
    let mut rewards = vec![0.0; task.reward_terms().len()];
    let dt = sim.config().control_dt();
    sim.observe(&mut q, &mut qd)?;
    model.forward_kinematics(&q, &mut poses)?;
    let names: Vec<&str> = model.joint_names().collect();
    let compare = |step: usize, sample: &JointSample, q: &[f64], qd: &[f64], cmd: &[f64]| -> Option<Divergence> {
        let fields =
            [("position", &sample.position, q), ("velocity", &sample.velocity, qd), ("command", &sample.command, cmd)];
        for (field, recorded, replayed) in fields {
            if recorded.len() != replayed.len() {
                return Some(Divergence {
                    step,
                    time_s: sample.time_ns as f64 * 1e-9,
                    channel: "/joint_states",
                    field: format!("{field} (length)"),
                    recorded: recorded.len() as f64,
                    replayed: replayed.len() as f64,
                });
            }
            if let Some(i) = (0..recorded.len()).find(|&i| recorded[i].to_bits() != replayed[i].to_bits()) {
                return Some(Divergence {
                    step,
                    time_s: sample.time_ns as f64 * 1e-9,
                    channel: "/joint_states",
                    field: format!("{field}[{i}] ({})", names.get(i).copied().unwrap_or("?")),
                    recorded: recorded[i],
                    replayed: replayed[i],
                });
            }
        }
        None
    };
    let Some(first) = samples.first() else {
        return Err(damaged(path, "it has no /joint_states messages".into()));
    };
    if let Some(d) = compare(0, first, &q, &qd, sim.command()) {
        return Ok(Verdict::Diverged(d));
    }
    for (step, sample) in samples.iter().enumerate().skip(1) {
        task.update(sim.time(), &mut sim)?;
        match controller.as_mut() {
            Some(c) => {
                let input = ControlInput { model: &model, q: &q, qd: &qd, poses: &poses, goal: task.goal(), dt };
                c.command(&input, &mut command);
            }
            None => {
                for (c, recorded) in command.iter_mut().zip(&sample.command) {
                    *c = *recorded;
                }
            }
        }
        sim.apply(&command)?;
        sim.step()?;
        sim.observe(&mut q, &mut qd)?;
        model.forward_kinematics(&q, &mut poses)?;
        let view = TaskView::after_step(&model, &sim, &q, &qd, &poses);
        let outcome = task.evaluate(&view, &mut rewards);
        if let Some(d) = compare(step, sample, &q, &qd, sim.command()) {
            return Ok(Verdict::Diverged(d));
        }
        if outcome.is_done() && step + 1 < samples.len() {
            return Ok(Verdict::Diverged(Divergence {
                step,
                time_s: sim.time(),
                channel: "episode",
                field: "length (steps)".into(),
                recorded: (samples.len() - 1) as f64,
                replayed: step as f64,
            }));
        }
    }
    Ok(Verdict::Identical { steps: samples.len() - 1 })
}

/// Re-runs a recorded `run` episode and records it again to `out` (after a schema
/// change, say). Gym episodes cannot be re-recorded this way: their actions came from a
/// policy.
pub fn rerecord(path: &Path, out: &Path) -> Result<EpisodeMetrics> {
    let Rebuilt { mut sim, mut task, controller, seed, .. } = rebuild(path)?;
    let mut controller = controller.ok_or_else(|| {
        damaged(path, "it is a gym episode (actions from a policy): `replay --verify` checks it, `--out` needs a controller episode".into())
    })?;
    run_episode(&mut sim, task.as_mut(), controller.as_mut(), seed, Some(out))
}
