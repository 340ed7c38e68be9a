//! How faithfully a [`SimConfig`] simulates the robot: the two probes the tests and
//! `reachlab bench --settings` run on every candidate physics setting.

use super::{Sim, SimConfig};
use crate::error::Result;
use crate::model::RobotModel;

/// RMS of (achieved − commanded) joint velocity over the RMS of the command (the command
/// in force, as the simulator's limits let it through), sampled at
/// every control step of `seconds` (s) of sinusoidal commands on every joint from the
/// middle of the joint ranges: joint i at (0.3 + 0.1 i) Hz, swinging over the middle
/// half of its range at no more than half its velocity limit. Dimensionless (0.01 = 1 %).
pub fn velocity_tracking_error(model: &RobotModel, config: SimConfig, seconds: f64) -> Result<f64> {
    let mut sim = Sim::new(model, config)?;
    sim.reset(&model.mid_configuration())?;
    let n = model.dof();
    let (mut q, mut qd, mut command) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let (mut err2, mut cmd2) = (0.0, 0.0);
    let period = config.control_dt();
    for k in 0..(seconds / period) as usize {
        let t = k as f64 * period;
        for (i, (c, lim)) in command.iter_mut().zip(model.limits()).enumerate() {
            let w = 2.0 * std::f64::consts::PI * (0.3 + 0.1 * i as f64);
            let amplitude = (0.25 * (lim.upper - lim.lower) * w).min(0.5 * lim.velocity);
            *c = amplitude * (w * t).cos();
        }
        sim.apply(&command)?;
        sim.step()?;
        sim.observe(&mut q, &mut qd)?;
        // The command in force: the sinusoid as the limits let it through.
        for (v, c) in qd.iter().zip(sim.command()) {
            err2 += (v - c).powi(2);
            cmd2 += c.powi(2);
        }
    }
    Ok((err2 / cmd2).sqrt())
}

/// What [`limit_overshoot`] measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LimitProbe {
    /// The worst joint-limit violation of the robot's state, at control steps and
    /// between them (rad).
    pub overshoot_rad: f64,
    /// The largest distance a hard stop put a joint back (rad; 0 without
    /// [`SimConfig::hard_joint_stops`]): how far the solver's step alone would have gone.
    pub stop_correction_rad: f64,
}

/// Drives every joint at its full velocity limit toward its upper stop for `seconds`
/// (s), then toward its lower stop as long, from the middle of the ranges, and reports
/// how far joints went past their stops. Links collide on the way (self-collision), so
/// this also measures how far a contact kicks a joint past its stop.
pub fn limit_overshoot(model: &RobotModel, config: SimConfig, seconds: f64) -> Result<LimitProbe> {
    let mut sim = Sim::new(model, config)?;
    sim.reset(&model.mid_configuration())?;
    let n = model.dof();
    let (mut q, mut qd) = (vec![0.0; n], vec![0.0; n]);
    let mut worst = 0.0f64;
    for phase in [1.0, -1.0] {
        let command: Vec<f64> = model.limits().map(|l| phase * l.velocity).collect();
        for _ in 0..(seconds / config.control_dt()).round() as usize {
            sim.apply(&command)?;
            sim.step()?;
            sim.observe(&mut q, &mut qd)?;
            for (qi, lim) in q.iter().zip(model.limits()) {
                worst = worst.max(lim.violation(*qi));
            }
        }
        worst = worst.max(sim.max_limit_violation());
    }
    Ok(LimitProbe { overshoot_rad: worst, stop_correction_rad: sim.max_stop_correction() })
}
