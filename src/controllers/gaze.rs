//! Neck and eyes keep the line of sight on a point.

use super::clik::Clik;
use super::{ControlInput, ControlReport, Controller, Gaze, Param};
use super::{positive, unknown_param};
use crate::error::Result;
use crate::model::RobotModel;

/// Gaze control with the joints of the robot's gaze role only (the humanoid's neck and
/// eyes): the 2-D
/// [`Gaze`] objective solved by damped least squares, q̇ = J*(K e), every other joint
/// still. Follows a moving point, since the error is re-evaluated every tick. Use the
/// [`Gaze`] objective inside `priority` to gaze and reach at once.
#[derive(Debug)]
pub struct GazeController {
    /// Error gain K (1/s).
    pub gain: f64,
    /// Damping λ (rad).
    pub lambda: f64,
    clik: Clik,
}

impl GazeController {
    /// A gaze controller for the gaze frame of `model`'s profile (an error without one).
    pub fn new(model: &RobotModel) -> Result<Self> {
        let frame = model.gaze_frame("controller 'gaze'")?;
        Ok(Self {
            gain: 10.0,
            lambda: 0.01,
            clik: Clik::new(Box::new(Gaze::new(model, frame)?), model).with_mask(model.roles().gaze_joints.clone()),
        })
    }
}

impl Controller for GazeController {
    fn name(&self) -> &'static str {
        "gaze"
    }

    fn params(&self) -> Vec<Param> {
        vec![
            Param {
                name: "gain",
                value: self.gain,
                unit: "1/s",
                doc: "K in q̇ = J*(K e), e ≈ azimuth, elevation (rad)",
            },
            Param { name: "lambda", value: self.lambda, unit: "rad", doc: "damping λ of J*" },
        ]
    }

    fn set_param(&mut self, name: &str, value: f64) -> Result<()> {
        match name {
            "gain" => self.gain = positive(name, value, false)?,
            "lambda" => self.lambda = positive(name, value, true)?,
            _ => return Err(unknown_param(&self.params(), name)),
        }
        Ok(())
    }

    fn command(&mut self, input: &ControlInput, qdot: &mut [f64]) -> ControlReport {
        let lambda = self.lambda;
        self.clik.command(input, self.gain, 0.0, |_| lambda, 0.0, qdot)
    }
}
