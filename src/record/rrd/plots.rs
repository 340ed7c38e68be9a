//! The time series: the task's error and reward terms, joint positions and velocities
//! against their limits, and the `/log` lines.

use super::TIMELINE;
use crate::model::RobotModel;
use crate::record::{JointSample, RecordedEpisode};
use ::rerun::{EntityPath, RecordingStream, RecordingStreamResult, Scalars, SeriesLines, TextLog};

/// The limits' lines (grey).
const LIMIT_RGB: [u8; 3] = [150, 150, 150];

/// Entities of the per-joint series, logged every step.
pub(super) struct Plots {
    /// `plots/position/<joint>` for joints with a finite range.
    position: Vec<Option<EntityPath>>,
    /// `plots/velocity/<joint>` for joints with a positive velocity limit.
    velocity: Vec<Option<EntityPath>>,
    first_s: Option<f64>,
}

fn series(parts: &[&str]) -> EntityPath {
    EntityPath::from_iter(parts.iter().map(|p| (*p).into()))
}

impl Plots {
    /// Names every series (static `SeriesLines`).
    pub fn new(rec: &RecordingStream, episode: &RecordedEpisode) -> RecordingStreamResult<Self> {
        let model = &episode.model;
        let mut position = Vec::new();
        let mut velocity = Vec::new();
        for (name, l) in model.joint_names().zip(model.limits()) {
            let p = (l.upper - l.lower).is_finite().then(|| series(&["plots", "position", name]));
            let v = (l.velocity.is_finite() && l.velocity > 0.0).then(|| series(&["plots", "velocity", name]));
            for path in p.iter().chain(&v) {
                rec.log_static(path.clone(), &SeriesLines::new().with_names([name]))?;
            }
            position.push(p);
            velocity.push(v);
        }
        let unit = episode.header().get("task_error_unit").map_or("", String::as_str);
        let error_name = if unit.is_empty() { "task error".to_string() } else { format!("task error ({unit})") };
        rec.log_static("plots/task/error", &SeriesLines::new().with_names([error_name]))?;
        for name in &episode.reward_names {
            rec.log_static(
                series(&["plots", "task", "reward", name]),
                &SeriesLines::new().with_names([format!("reward: {name}")]),
            )?;
        }
        rec.log_static(
            "plots/task/reward/total",
            &SeriesLines::new().with_names(["reward: total"]).with_widths([2.0]),
        )?;
        for (path, name) in [
            ("plots/position/limit_lower", "lower limit"),
            ("plots/position/limit_upper", "upper limit"),
            ("plots/velocity/limit_lower", "−limit"),
            ("plots/velocity/limit_upper", "+limit"),
        ] {
            rec.log_static(path, &SeriesLines::new().with_names([name]).with_colors([LIMIT_RGB]))?;
        }
        Ok(Self { position, velocity, first_s: None })
    }

    /// Each joint's position as a fraction of its range and velocity over its limit, at
    /// the stream's current time, for the state `sample`.
    pub fn joints(
        &mut self,
        rec: &RecordingStream,
        model: &RobotModel,
        sample: &JointSample,
    ) -> RecordingStreamResult<()> {
        self.first_s.get_or_insert(sample.time_ns as f64 * 1e-9);
        for (i, l) in model.limits().enumerate() {
            if let (Some(path), Some(q)) = (&self.position[i], sample.position.get(i)) {
                rec.log(path.clone(), &Scalars::single((q - l.lower) / (l.upper - l.lower)))?;
            }
            if let (Some(path), Some(v)) = (&self.velocity[i], sample.velocity.get(i)) {
                rec.log(path.clone(), &Scalars::single(v / l.velocity))?;
            }
        }
        Ok(())
    }

    /// The limits' lines: 0 and 1 for positions, ±1 for velocities, from the first state
    /// to `last_s` (s).
    pub fn limits(&self, rec: &RecordingStream, last_s: f64) -> RecordingStreamResult<()> {
        for t in [self.first_s.unwrap_or(0.0), last_s] {
            rec.set_duration_secs(TIMELINE, t);
            rec.log("plots/position/limit_lower", &Scalars::single(0.0))?;
            rec.log("plots/position/limit_upper", &Scalars::single(1.0))?;
            rec.log("plots/velocity/limit_lower", &Scalars::single(-1.0))?;
            rec.log("plots/velocity/limit_upper", &Scalars::single(1.0))?;
        }
        Ok(())
    }

    /// The task error, each reward term and their total, every step up to `until_s` (s).
    pub fn task(&self, rec: &RecordingStream, episode: &RecordedEpisode, until_s: f64) -> RecordingStreamResult<()> {
        let terms: Vec<EntityPath> =
            episode.reward_names.iter().map(|n| series(&["plots", "task", "reward", n])).collect();
        for r in episode.rewards.iter().take_while(|r| r.time_s <= until_s + 1e-9) {
            rec.set_duration_secs(TIMELINE, r.time_s);
            rec.log("plots/task/error", &Scalars::single(r.error))?;
            for (path, v) in terms.iter().zip(&r.values) {
                rec.log(path.clone(), &Scalars::single(*v))?;
            }
            rec.log("plots/task/reward/total", &Scalars::single(r.total))?;
        }
        Ok(())
    }

    /// The `/log` lines up to `until_s` (s), on `log`.
    pub fn log_lines(
        &self,
        rec: &RecordingStream,
        episode: &RecordedEpisode,
        until_s: f64,
    ) -> RecordingStreamResult<()> {
        for line in episode.log.iter().take_while(|l| l.time_s <= until_s + 1e-9) {
            rec.set_duration_secs(TIMELINE, line.time_s);
            let level = if line.warning { ::rerun::TextLogLevel::WARN } else { ::rerun::TextLogLevel::INFO };
            rec.log("log", &TextLog::new(line.message.as_str()).with_level(level))?;
        }
        Ok(())
    }
}
