//! A gym action as the engine's command source.

use super::ActionMode;
use crate::controllers::{ControlInput, ControlReport, Controller, clamp_to_limits};
use crate::engine::{CommandSource, describe_controller};
use crate::error::{Error, Result};
use crate::scene::Goal;
use std::collections::BTreeMap;

/// Turns the action of the step into the joint command, as its [`ActionMode`] says:
/// the action is checked and clipped into [−1, 1] by [`ActionSource::set`], then
/// read by the engine's step.
pub(super) struct ActionSource {
    pub(super) mode: ActionMode,
    controller: Option<Box<dyn Controller>>,
    /// The action of the step, clipped into [−1, 1].
    clipped: Vec<f64>,
    /// Entries clipped at this step and since the reset.
    pub(super) clipped_now: usize,
    pub(super) clipped_total: usize,
}

impl ActionSource {
    /// The source for `mode` with its controller (if it runs one), for actions of `dim`
    /// entries.
    pub(super) fn new(mode: ActionMode, controller: Option<Box<dyn Controller>>, dim: usize) -> Self {
        Self { mode, controller, clipped: vec![0.0; dim], clipped_now: 0, clipped_total: 0 }
    }

    /// Takes the next action: the right length and finite, or an error saying what is
    /// valid; entries outside [−1, 1] are clipped and counted.
    pub(super) fn set(&mut self, action: &[f32]) -> Result<()> {
        let mode = self.mode.name();
        if action.len() != self.clipped.len() {
            return Err(Error::InvalidAction {
                mode,
                why: format!("it has {} entries; expected {}", action.len(), self.clipped.len()),
            });
        }
        if let Some((i, a)) = action.iter().enumerate().find(|(_, a)| !a.is_finite()) {
            return Err(Error::InvalidAction {
                mode,
                why: format!("action[{i}] = {a} is not finite; actions are in [-1, 1] (larger values are clipped)"),
            });
        }
        self.clipped_now = 0;
        for (c, &a) in self.clipped.iter_mut().zip(action) {
            self.clipped_now += usize::from(a.abs() > 1.0);
            *c = f64::from(a.clamp(-1.0, 1.0));
        }
        self.clipped_total += self.clipped_now;
        Ok(())
    }
}

impl CommandSource for ActionSource {
    fn source_name(&self) -> &str {
        self.controller.as_ref().map_or(self.mode.name(), |c| c.name())
    }

    fn check(&self) -> Result<()> {
        self.controller.as_ref().map_or(Ok(()), |c| c.validate())
    }

    fn restart(&mut self) {
        self.clipped_now = 0;
        self.clipped_total = 0;
        if let Some(c) = self.controller.as_mut() {
            c.reset();
        }
    }

    fn write_command(&mut self, input: &ControlInput, command: &mut [f64]) -> Option<ControlReport> {
        let (model, action) = (input.model, &self.clipped);
        match (&self.mode, self.controller.as_mut()) {
            (ActionMode::HandVelocity { max_speed, .. }, Some(c)) => {
                // The target is the hand itself (no position error), so the command is the
                // feed-forward alone: q̇ = J* v.
                let v = nalgebra::Vector3::from_fn(|i, _| action[i] * max_speed);
                let hand = input.poses.get(model.roles().hand).translation.vector;
                let goal = Goal { hand_position: Some(hand), hand_velocity: Some(v), ..input.goal.clone() };
                Some(c.command(&ControlInput { goal: &goal, ..*input }, command))
            }
            (ActionMode::Residual { scale, .. }, Some(c)) => {
                let report = c.command(input, command);
                for ((cmd, a), lim) in command.iter_mut().zip(action).zip(model.limits()) {
                    *cmd += a * scale * lim.velocity;
                }
                clamp_to_limits(model, input.q, input.dt, command);
                Some(report)
            }
            _ => {
                for ((cmd, a), lim) in command.iter_mut().zip(action).zip(model.limits()) {
                    *cmd = a * lim.velocity;
                }
                None
            }
        }
    }

    fn describe(&self, header: &mut BTreeMap<String, String>) {
        match &self.controller {
            Some(c) => describe_controller(c, header),
            None => {
                header.insert("controller".into(), "none".into());
            }
        }
        header.insert("gym.action_mode".into(), self.mode.name().into());
    }

    fn summarise(&self, summary: &mut BTreeMap<String, String>) {
        summary.insert("clipped_actions".into(), self.clipped_total.to_string());
    }
    fn clipped_now(&self) -> usize {
        self.clipped_now
    }
}
