//! One task × controller summarised over its episodes.

use crate::engine::EpisodeMetrics;
use serde::Serialize;

/// What one controller did on one task over `episodes` seeded episodes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Cell {
    /// Task name.
    pub task: String,
    /// Controller name.
    pub controller: String,
    /// Episodes run (seeds S … S + episodes − 1).
    pub episodes: usize,
    /// Fraction of episodes that succeeded.
    pub success_rate: f64,
    /// Median simulated time to success over the successful episodes (s).
    pub median_time_to_success_s: Option<f64>,
    /// Median final task error, in `error_unit`.
    pub median_final_error: f64,
    /// Unit of the task error.
    pub error_unit: &'static str,
    /// Fraction of episodes with at least one step of a robot link touching the scene
    /// (expected in the contact tasks, a collision elsewhere).
    pub collision_rate: f64,
    /// Fraction of episodes with at least one step of two links touching.
    pub self_contact_rate: f64,
    /// Deepest penetration over all episodes (m).
    pub max_penetration_m: f64,
    /// Largest joint-limit violation over all episodes (rad).
    pub max_limit_violation_rad: f64,
    /// Largest distance the hard joint stops put a joint back over all episodes (rad).
    pub max_stop_correction_rad: f64,
    /// Mean hand path length (m).
    pub mean_path_length_m: f64,
    /// Mean fraction of control ticks whose command was saturated.
    pub mean_saturated_fraction: f64,
    /// Largest commanded joint acceleration over all episodes (rad/s² or m/s²; see
    /// [`EpisodeMetrics::peak_command_acceleration`]).
    pub max_command_acceleration: f64,
    /// Largest commanded joint acceleration as a fraction of the joint's limit (see
    /// [`EpisodeMetrics::peak_command_acceleration_ratio`]; ≤ 1 within the limits).
    pub max_command_acceleration_ratio: f64,
    /// Worst chatter over all episodes: command reversals per joint per second (see
    /// [`EpisodeMetrics::chatter_per_s`]).
    pub max_chatter_per_s: f64,
    /// Fraction of episodes that ended in a chatter stop (see
    /// [`EpisodeMetrics::chatter_stop_s`]).
    pub chatter_stop_rate: f64,
    /// Why the task could not be set up on this robot, from the first seed that failed
    /// (`seed S: …`); `None` for a cell that ran. An infeasible cell has no episodes.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub infeasible: Option<String>,
}

impl Cell {
    /// Summarises the episodes of one task × controller.
    pub fn from_episodes(task: &str, controller: &str, all: &[EpisodeMetrics]) -> Self {
        let n = all.len().max(1) as f64;
        let mean = |f: &dyn Fn(&EpisodeMetrics) -> f64| all.iter().map(f).sum::<f64>() / n;
        let max = |f: &dyn Fn(&EpisodeMetrics) -> f64| all.iter().map(f).fold(0.0, f64::max);
        let mut times: Vec<f64> = all.iter().filter_map(|m| m.time_to_success_s).collect();
        let mut errors: Vec<f64> = all.iter().map(|m| m.final_error).collect();
        Self {
            task: task.into(),
            controller: controller.into(),
            episodes: all.len(),
            success_rate: mean(&|m| f64::from(u8::from(m.success))),
            median_time_to_success_s: median(&mut times),
            median_final_error: median(&mut errors).unwrap_or(f64::NAN),
            error_unit: all.first().map_or("", |m| m.error_unit),
            collision_rate: mean(&|m| f64::from(u8::from(m.contact_steps > 0))),
            self_contact_rate: mean(&|m| f64::from(u8::from(m.self_contact_steps > 0))),
            max_penetration_m: max(&|m| m.max_penetration_m),
            max_limit_violation_rad: max(&|m| m.max_limit_violation_rad),
            max_stop_correction_rad: max(&|m| m.max_stop_correction_rad),
            mean_path_length_m: mean(&|m| m.path_length_m),
            mean_saturated_fraction: mean(&|m| m.saturated_fraction),
            max_command_acceleration: max(&|m| m.peak_command_acceleration),
            max_command_acceleration_ratio: max(&|m| m.peak_command_acceleration_ratio),
            max_chatter_per_s: max(&|m| m.chatter_per_s),
            chatter_stop_rate: mean(&|m| f64::from(u8::from(m.chatter_stop_s.is_some()))),
            infeasible: None,
        }
    }

    /// A cell whose task could not be set up: `why` (with the seed), no episodes, every
    /// figure 0 (success) or NaN.
    pub fn infeasible(task: &str, controller: &str, why: String) -> Self {
        Self { infeasible: Some(why), ..Self::from_episodes(task, controller, &[]) }
    }
}

/// The median of `v` (sorted in place): the middle value, or the mean of the middle two
/// for an even count; `None` when empty. The one median every reachlab figure uses.
pub fn median(v: &mut [f64]) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let mid = v.len() / 2;
    Some(if v.len() % 2 == 1 { v[mid] } else { 0.5 * (v[mid - 1] + v[mid]) })
}
