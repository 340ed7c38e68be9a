//! What produces the joint-velocity command of a control step.

use crate::controllers::{ControlInput, ControlReport, Controller};
use crate::error::Result;
use std::collections::BTreeMap;

/// Writes the command of each control step: a controller, a gym action mode, or a
/// recording's commands.
pub trait CommandSource {
    /// Stable name: a controller's registry name, or what else commands (`joint_velocity`,
    /// `recorded`).
    fn source_name(&self) -> &str;
    /// Forgets any state at the start of an episode.
    fn restart(&mut self) {}
    /// Says, before an episode starts, why this source cannot command (a controller's
    /// parameters that do not go together); fine by default.
    fn check(&self) -> Result<()> {
        Ok(())
    }
    /// Writes the command q̇ (rad/s or m/s, n values, model order) for the state in
    /// `input` into `command`. Returns the controller's report when a controller
    /// produced it, `None` when the command came straight from an action or a recording.
    /// Must not allocate.
    fn write_command(&mut self, input: &ControlInput, command: &mut [f64]) -> Option<ControlReport>;
    /// Adds what rebuilds this source to an episode header (`controller`,
    /// `controller.PARAM`, `gym.action_mode`, …).
    fn describe(&self, header: &mut BTreeMap<String, String>);
    /// Adds the source's own figures to an episode's summary (a gym env's clipped actions).
    fn summarise(&self, _summary: &mut BTreeMap<String, String>) {}
    /// Entries of the last step's input clipped into their range (a gym action's into
    /// [−1, 1]); 0 for a source that clips nothing.
    fn clipped_now(&self) -> usize {
        0
    }
}

/// A controller commands through its law.
impl<C: Controller + ?Sized> CommandSource for C {
    fn source_name(&self) -> &str {
        Controller::name(self)
    }
    fn restart(&mut self) {
        Controller::reset(self)
    }
    fn check(&self) -> Result<()> {
        Controller::validate(self)
    }
    fn write_command(&mut self, input: &ControlInput, command: &mut [f64]) -> Option<ControlReport> {
        Some(Controller::command(self, input, command))
    }
    fn describe(&self, header: &mut BTreeMap<String, String>) {
        describe_controller(self, header);
    }
}

/// The header keys of a controller: `controller` (its name), `controller.inner` (what a
/// wrapper wraps) and `controller.PARAM` for each parameter.
pub fn describe_controller(controller: &(impl Controller + ?Sized), header: &mut BTreeMap<String, String>) {
    header.insert("controller".into(), controller.name().into());
    if let Some(inner) = controller.inner() {
        header.insert("controller.inner".into(), inner.into());
    }
    for p in controller.params() {
        header.insert(format!("controller.{}", p.name), p.value.to_string());
    }
}
