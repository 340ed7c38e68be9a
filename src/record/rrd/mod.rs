//! A recording as a Rerun `.rrd` file (cargo feature `rerun`): everything the episode
//! has, as Rerun archetypes on a `sim_time` timeline of simulated seconds, with a
//! blueprint that opens a 3D view beside the plots.
//!
//! Entities (world frame, z up, m):
//! - `world/robot/<link>`: each link's world pose every control step
//!   (`Transform3D`), its visuals under it (`visual<k>`: `Mesh3D` for meshes — from the
//!   recording's attachments, so nothing is read from disk — `Boxes3D`,
//!   `Ellipsoids3D`, `Cylinders3D`, `Capsules3D`, in their URDF colours);
//! - `world/scene/<id>/solid<k>`: the task's objects with their colours and motion, the
//!   target and its tolerance sphere among them;
//! - `world/hand/path` (`LineStrips3D`), `world/hand/manipulability` (`Ellipsoids3D`,
//!   as on `/ee/manipulability`), `world/gaze` (the line of sight);
//! - `world/contacts/points` and `world/contacts/forces` (`Points3D`, `Arrows3D`:
//!   force × [`FORCE_SCALE`](super::FORCE_SCALE));
//! - `plots/task/*` (the task error, each reward term and their total),
//!   `plots/position/<joint>` (q as a fraction of its range: 0 = lower limit, 1 =
//!   upper), `plots/velocity/<joint>` (q̇ over its velocity limit, ±1 = the limit),
//!   `log` (`TextLog`).

mod blueprint;
mod geometry;
mod plots;
mod robot;
mod scene;

use super::RecordedEpisode;
use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// The timeline every entity is logged on: simulated time (a duration, s).
pub const TIMELINE: &str = "sim_time";

/// What [`export_rrd`] writes.
#[derive(Debug, Clone, PartialEq)]
pub struct RrdOptions {
    /// Stop at this simulated time (s): the file ends with the state then. `None`: the
    /// whole episode.
    pub until_s: Option<f64>,
    /// How fast the viewer plays the episode when it opens it, × real time (> 0).
    /// Viewers since 0.37 open a file playing from its start and ignore a recorded
    /// play state, so a picture taken right after loading shows the last state only if
    /// the file plays fast: `reachlab view --screenshot` plays its file at 10,000×.
    pub playback_speed: f64,
}

impl Default for RrdOptions {
    fn default() -> Self {
        Self { until_s: None, playback_speed: 1.0 }
    }
}

/// What [`export_rrd`] wrote.
#[derive(Debug, Clone, PartialEq)]
pub struct RrdSummary {
    /// The file written.
    pub path: PathBuf,
    /// Control steps written.
    pub steps: usize,
    /// Simulated time of the last one (s).
    pub duration_s: f64,
    /// Entities with geometry in the 3D view (robot visuals, scene objects, …).
    pub geometry_entities: usize,
    /// Size of the file (bytes).
    pub bytes: u64,
}

/// Writes the recording `recording` to `out` as a Rerun `.rrd` (see the [module
/// docs](self)). The file appears only when complete (it is written beside `out` first
/// and renamed); `out` must not be the recording itself.
pub fn export_rrd(recording: &Path, out: &Path, options: &RrdOptions) -> Result<RrdSummary> {
    crate::files::check_not_input(recording, out, "the .rrd output")?;
    if let Some(t) = options.until_s.filter(|t| !t.is_finite() || *t < 0.0) {
        return Err(Error::InvalidValue { what: "export end time".into(), why: format!("{t} s: give a time ≥ 0") });
    }
    if !(options.playback_speed.is_finite() && options.playback_speed > 0.0) {
        return Err(Error::InvalidValue {
            what: "playback speed".into(),
            why: format!("{}: give a positive factor", options.playback_speed),
        });
    }
    let episode = RecordedEpisode::load(recording)?;
    crate::files::create_parent(out)?;
    let partial = partial_path(out);
    let failed = |why: String| Error::Recording { path: out.to_path_buf(), why };
    let task = episode.header().get("task").map_or("episode", String::as_str);
    let application = ::rerun::ApplicationId::new_or_unknown(format!("reachlab_{task}"));
    let rec = ::rerun::RecordingStreamBuilder::new(application)
        .with_blueprint(blueprint::layout(options.playback_speed))
        .save(&partial)
        .map_err(|e| failed(e.to_string()))?;
    let written = write(&rec, &episode, options).map_err(|e| failed(e.to_string()));
    let flushed = rec.flush_blocking().map_err(|e| failed(e.to_string()));
    drop(rec);
    let (steps, geometry_entities) = match written.and_then(|w| flushed.map(|()| w)) {
        Ok(w) => w,
        Err(e) => {
            let _ = std::fs::remove_file(&partial);
            return Err(e);
        }
    };
    std::fs::rename(&partial, out).map_err(|source| Error::Io {
        action: "cannot move the finished .rrd into place",
        path: out.to_path_buf(),
        source,
    })?;
    let bytes = std::fs::metadata(out).map(|m| m.len()).unwrap_or(0);
    let duration_s = episode.joints.get(steps.saturating_sub(1)).map_or(0.0, |s| s.time_ns as f64 * 1e-9);
    Ok(RrdSummary { path: out.to_path_buf(), steps, duration_s, geometry_entities, bytes })
}

/// Where the file is written before it is complete: `OUT.partial` beside it.
fn partial_path(out: &Path) -> PathBuf {
    let mut name = out.file_name().unwrap_or_default().to_os_string();
    name.push(".partial");
    out.with_file_name(name)
}

/// Logs the episode; returns the number of joint states written and of geometry entities.
fn write(
    rec: &::rerun::RecordingStream,
    episode: &RecordedEpisode,
    options: &RrdOptions,
) -> ::rerun::RecordingStreamResult<(usize, usize)> {
    let until_ns = options.until_s.map_or(u64::MAX, |t| (t.max(0.0) * 1e9).round() as u64);
    let until_s = until_ns as f64 * 1e-9;
    rec.log_static("world", &::rerun::ViewCoordinates::RIGHT_HAND_Z_UP())?;
    let mut robot = robot::RobotEntities::new(rec, &episode.model)?;
    let mut plots = plots::Plots::new(rec, episode)?;
    let mut steps: usize = 0;
    for sample in episode.joints.iter().take_while(|s| s.time_ns <= until_ns) {
        rec.set_duration_secs(TIMELINE, sample.time_ns as f64 * 1e-9);
        robot.log(rec, &episode.model, sample)?;
        plots.joints(rec, &episode.model, sample)?;
        steps += 1;
    }
    let last_s = episode.joints.get(steps.saturating_sub(1)).map_or(0.0, |s| s.time_ns as f64 * 1e-9);
    plots.task(rec, episode, until_s)?;
    plots.limits(rec, last_s)?;
    plots.log_lines(rec, episode, until_s)?;
    let scene_entities = scene::log(rec, episode, until_s)?;
    rec.reset_time();
    Ok((steps, robot.geometry_entities() + scene_entities))
}
