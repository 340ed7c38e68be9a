//! Neck and eyes keep the line of sight on a point.

use super::clik::Clik;
use super::params::{param_methods, param_set};
use super::{ControlInput, ControlReport, Controller, Gaze};
use crate::error::Result;
use crate::model::RobotModel;

param_set! {
    /// The parameters of [`GazeController`].
    pub struct GazeParams {
        /// K in q̇ = J*(K e), e ≈ azimuth, elevation (rad).
        pub gain: f64, "1/s", Positive;
        /// Damping λ of J*.
        pub lambda: f64, "rad", NonNegative;
    }
}

/// Gaze control with the joints of the robot's gaze role only (the humanoid's neck and
/// eyes): the 2-D
/// [`Gaze`] objective solved by damped least squares, q̇ = J*(K e), every other joint
/// still. Follows a moving point, since the error is re-evaluated every tick. Use the
/// [`Gaze`] objective inside `priority` to gaze and reach at once.
#[derive(Debug)]
pub struct GazeController {
    /// The law's parameters.
    pub params: GazeParams,
    clik: Clik,
}

impl GazeController {
    /// A gaze controller for the gaze frame of `model`'s profile (an error without one).
    pub fn new(model: &RobotModel) -> Result<Self> {
        let frame = model.gaze_frame("controller 'gaze'")?;
        Ok(Self {
            params: GazeParams { gain: 10.0, lambda: 0.01 },
            clik: Clik::new(Box::new(Gaze::new(model, frame)?), model).with_mask(model.roles().gaze_joints.clone()),
        })
    }
}

impl Controller for GazeController {
    fn name(&self) -> &'static str {
        "gaze"
    }

    param_methods!();

    fn command(&mut self, input: &ControlInput, qdot: &mut [f64]) -> ControlReport {
        let lambda = self.params.lambda;
        self.clik.command(input, self.params.gain, 0.0, |_| lambda, 0.0, qdot)
    }
}
