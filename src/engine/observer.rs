//! What watches an episode: the MCAP recorder, the live view, a replay's comparison.

use super::EpisodeMetrics;
use crate::error::{Error, Result};
use crate::model::RobotModel;
use crate::record::StepFrame;
use crate::scene::SceneObject;
use crate::tasks::Outcome;
use std::collections::BTreeMap;

/// A joint that came within 1 mrad of a limit at a step (counted again only after it
/// has moved 2 mrad away).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LimitHit {
    /// Model index of the joint.
    pub joint: usize,
    /// Whether it is the upper limit (else the lower).
    pub upper: bool,
    /// The joint's position (rad or m).
    pub q: f64,
}

/// The start of an episode, after the reset.
#[derive(Debug, Clone, Copy)]
pub struct ResetEvent<'a> {
    /// The robot.
    pub model: &'a RobotModel,
    /// Everything needed to rebuild the episode ([`episode_header`](super::episode_header)).
    pub header: &'a BTreeMap<String, String>,
    /// Name of the command source (a controller's registry name, a gym action mode).
    pub source: &'a str,
    /// The task's registry name.
    pub task: &'a str,
    /// The seed of the episode generator.
    pub seed: u64,
    /// The scene.
    pub objects: &'a [SceneObject],
    /// Counts changes of scene poses ([`Sim::scene_revision`](crate::sim::Sim::scene_revision)).
    pub scene_revision: u64,
    /// Joint positions (rad or m).
    pub q: &'a [f64],
    /// Joint velocities (rad/s or m/s).
    pub qd: &'a [f64],
    /// The command in force (rad/s or m/s; zero after a reset).
    pub command: &'a [f64],
}

/// One control step, after the task's evaluation.
#[derive(Debug, Clone, Copy)]
pub struct StepEvent<'a> {
    /// The robot.
    pub model: &'a RobotModel,
    /// Control steps since the reset, this one included (1 for the first).
    pub step: usize,
    /// The step as the recorder writes it: time after the step (s), the state read back,
    /// the command applied, the controller's report (for a command straight from an
    /// action or a recording: status ok, the task's error, manipulability NaN, the
    /// command's norm), the reward terms, the hand target and the task's error; no
    /// contacts (an observer that wants them asks `sim`).
    pub frame: StepFrame<'a>,
    /// The simulator after the step, for what an observer asks of it (the recorder
    /// asks for the [contact points](crate::sim::Sim::contact_points)).
    pub sim: &'a crate::sim::Sim,
    /// The scene after the step.
    pub objects: &'a [SceneObject],
    /// Counts changes of scene poses ([`Sim::scene_revision`](crate::sim::Sim::scene_revision)).
    pub scene_revision: u64,
    /// Joints that hit a limit at this step.
    pub limit_hits: &'a [LimitHit],
    /// How the episode stands after the step.
    pub outcome: Outcome,
}

/// Watches an episode without changing it. Every hook returns an error to end the
/// episode (a recording that cannot be written, a replay that diverged is not one:
/// it is a result).
pub trait Observer {
    /// After a reset.
    fn on_reset(&mut self, _event: &ResetEvent) -> Result<()> {
        Ok(())
    }
    /// After each control step.
    fn on_step(&mut self, _event: &StepEvent) -> Result<()> {
        Ok(())
    }
    /// When an episode ends (the task ended it, the time limit, or its caller):
    /// simulated time (s), its metrics and the summary to record (the metrics as
    /// strings plus what the command source adds).
    fn on_end(&mut self, _time: f64, _metrics: &EpisodeMetrics, _summary: &BTreeMap<String, String>) -> Result<()> {
        Ok(())
    }
    /// When a step failed with `error` at simulated time `time` (s); the episode is over.
    fn on_abort(&mut self, _time: f64, _error: &Error) -> Result<()> {
        Ok(())
    }
}

/// Nobody watches.
impl Observer for () {}

/// An observer that may be absent.
impl<O: Observer> Observer for Option<O> {
    fn on_reset(&mut self, e: &ResetEvent) -> Result<()> {
        self.as_mut().map_or(Ok(()), |o| o.on_reset(e))
    }
    fn on_step(&mut self, e: &StepEvent) -> Result<()> {
        self.as_mut().map_or(Ok(()), |o| o.on_step(e))
    }
    fn on_end(&mut self, time: f64, m: &EpisodeMetrics, s: &BTreeMap<String, String>) -> Result<()> {
        self.as_mut().map_or(Ok(()), |o| o.on_end(time, m, s))
    }
    fn on_abort(&mut self, time: f64, error: &Error) -> Result<()> {
        self.as_mut().map_or(Ok(()), |o| o.on_abort(time, error))
    }
}

/// Two observers, each seeing every event (the first first).
impl<A: Observer, B: Observer> Observer for (A, B) {
    fn on_reset(&mut self, e: &ResetEvent) -> Result<()> {
        self.0.on_reset(e)?;
        self.1.on_reset(e)
    }
    fn on_step(&mut self, e: &StepEvent) -> Result<()> {
        self.0.on_step(e)?;
        self.1.on_step(e)
    }
    fn on_end(&mut self, time: f64, m: &EpisodeMetrics, s: &BTreeMap<String, String>) -> Result<()> {
        self.0.on_end(time, m, s)?;
        self.1.on_end(time, m, s)
    }
    fn on_abort(&mut self, time: f64, error: &Error) -> Result<()> {
        let first = self.0.on_abort(time, error);
        self.1.on_abort(time, error).and(first)
    }
}
