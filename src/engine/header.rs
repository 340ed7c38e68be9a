//! The header recorded with every episode: everything needed to rebuild it.

use super::CommandSource;
use crate::record::PROFILE_KEY;
use crate::sim::Sim;
use crate::tasks::Task;
use std::collections::BTreeMap;

/// The header of an episode: the reachlab version, the robot, the task and its
/// parameters, what commands it ([`CommandSource::describe`]), the seed and how many
/// episodes were drawn from it before, and every simulator setting.
pub fn episode_header(
    sim: &Sim,
    task: &dyn Task,
    source: &(impl CommandSource + ?Sized),
    seed: u64,
    episode_since_seed: u64,
) -> BTreeMap<String, String> {
    let mut h = BTreeMap::new();
    h.insert("reachlab_version".into(), env!("CARGO_PKG_VERSION").into());
    h.insert("robot".into(), sim.model().name().into());
    if let Ok(profile) = serde_json::to_string(sim.model().profile()) {
        h.insert(PROFILE_KEY.into(), profile);
    }
    h.insert("task".into(), task.name().into());
    for (k, v) in task.params() {
        h.insert(format!("task.{k}"), v);
    }
    h.insert("task_error_unit".into(), task.error_unit().into());
    source.describe(&mut h);
    h.insert("seed".into(), seed.to_string());
    h.insert("episode_since_seed".into(), episode_since_seed.to_string());
    if let Ok(serde_json::Value::Object(o)) = serde_json::to_value(sim.config()) {
        for (k, v) in o {
            h.insert(format!("sim.{k}"), v.to_string());
        }
    }
    h.insert("control_dt".into(), sim.config().control_dt().to_string());
    h
}
