//! The MCAP recorder as an observer: one file per episode, written on its own thread,
//! optionally served live.

use super::{EpisodeMetrics, Observer, ResetEvent, StepEvent};
use crate::error::{Error, Result};
use crate::record::{BackgroundWriter, Closing, LiveServer, RecordingFormat, StepFrame};
use crate::scene::ContactPoint;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Where the next episode goes.
enum Target {
    /// This file (each episode overwrites the one before: give one recorder per file).
    File(PathBuf),
    /// `DIR/STEM_epK.mcap`, K counting the episodes this recorder started.
    Folder { dir: PathBuf, stem: String, next: u64 },
}

/// Records each episode it watches to MCAP, or with [`Recorder::with_format`] to a ROS 2
/// bag made from that file as it closes ([`BackgroundWriter`]: the header, the
/// scene whenever it changes, `/log` lines for the start, every limit hit and the end,
/// every step, and the summary). With a live server the channels also go to its clients
/// and the episode runs in real time (one simulated second per wall second).
///
/// An episode's file is closed on its recorder thread while the next episode runs
/// ([`BackgroundWriter::finish_in_background`]); the end of the episode after it waits
/// for that close, so at most one is in flight (served live, each file closes at its
/// episode's end). [`Recorder::close`] waits for the last one and says how it went;
/// dropping the recorder waits for it too.
pub struct Recorder<'a> {
    target: Target,
    live: Option<&'a LiveServer>,
    format: RecordingFormat,
    current: Option<BackgroundWriter>,
    /// The last episode's file, being closed.
    closing: Option<Closing>,
    last_file: Option<PathBuf>,
    scene_recorded: u64,
    started: Instant,
    contacts: Vec<ContactPoint>,
}

impl<'a> Recorder<'a> {
    /// Records the next episode to `path`, served live on `live` if given.
    pub fn to_file(path: &Path, live: Option<&'a LiveServer>) -> Self {
        Self::new(Target::File(path.to_path_buf()), live)
    }

    /// Records every episode to `dir/STEM_epK.mcap` (K = 0, 1, … per recorder).
    pub fn to_folder(dir: &Path, stem: &str) -> Self {
        Self::new(Target::Folder { dir: dir.to_path_buf(), stem: stem.to_string(), next: 0 }, None)
    }

    fn new(target: Target, live: Option<&'a LiveServer>) -> Self {
        Self {
            target,
            live,
            format: RecordingFormat::default(),
            current: None,
            closing: None,
            last_file: None,
            scene_recorded: 0,
            started: Instant::now(),
            contacts: Vec::new(),
        }
    }

    /// This recorder writing `format` (each episode's `FILE.mcap` becomes the bag
    /// directory `FILE/` for [`RecordingFormat::Ros2`]).
    pub fn with_format(self, format: RecordingFormat) -> Self {
        Self { format, ..self }
    }

    /// The file (or, for a ROS 2 recorder, the bag directory) of the episode recorded
    /// last, or being recorded.
    pub fn last_file(&self) -> Option<&Path> {
        self.last_file.as_deref()
    }

    /// Records the next episode to `path` (a recorder made by [`Recorder::to_file`]
    /// goes on to another file, so one recorder serves a run of episodes and closes each
    /// file while the next one runs).
    pub fn record_next_to(&mut self, path: &Path) {
        self.target = Target::File(path.to_path_buf());
    }

    /// A run's recorder aimed at `path` for its next episode: the one in `slot`, or a
    /// new one there (served live on `live`, writing `format`) on the run's first episode.
    pub fn next_file(slot: &mut Option<Self>, path: &Path, live: Option<&'a LiveServer>, format: RecordingFormat) {
        match slot {
            Some(recorder) => recorder.record_next_to(path),
            None => *slot = Some(Self::to_file(path, live).with_format(format)),
        }
    }

    /// Waits until every episode's file is closed; the first error met closing one.
    pub fn close(&mut self) -> Result<()> {
        self.closing.take().map_or(Ok(()), |c| c.wait().map(drop))
    }

    /// [`Recorder::close`] for a run's recorder slot (see [`Recorder::next_file`]), if
    /// the run recorded anything.
    pub fn close_slot(slot: &mut Option<Self>) -> Result<()> {
        slot.as_mut().map_or(Ok(()), Self::close)
    }

    fn next_path(&mut self) -> PathBuf {
        match &mut self.target {
            Target::File(path) => path.clone(),
            Target::Folder { dir, stem, next } => {
                *next += 1;
                dir.join(format!("{stem}_ep{}.mcap", *next - 1))
            }
        }
    }
}

impl Observer for Recorder<'_> {
    fn on_reset(&mut self, e: &ResetEvent) -> Result<()> {
        // An episode its caller never ended is closed as it stands.
        drop(self.current.take());
        let path = self.next_path();
        let mut r = BackgroundWriter::create(&path, e.model, e.source, e.header, self.live, self.format)?;
        self.last_file = Some(self.format.output(&path));
        r.scene(0.0, e.objects)?;
        r.log(0.0, false, &format!("episode start: task {} source {} seed {}", e.task, e.source, e.seed))?;
        r.state(0.0, e.q, e.qd, e.command)?;
        // The header, the scene and the start reach the disk before the first step:
        // a crash keeps them.
        r.flush()?;
        self.current = Some(r);
        self.scene_recorded = e.scene_revision;
        self.started = Instant::now();
        Ok(())
    }

    fn on_step(&mut self, e: &StepEvent) -> Result<()> {
        let Some(r) = self.current.as_mut() else { return Ok(()) };
        let time = e.frame.time;
        for hit in e.limit_hits {
            let name = e.model.joint_names().nth(hit.joint).unwrap_or("?");
            let side = if hit.upper { "upper" } else { "lower" };
            r.log(time, false, &format!("limit hit: {name} at its {side} limit (q = {:.4})", hit.q))?;
        }
        if e.scene_revision != self.scene_recorded {
            r.scene(time, e.objects)?;
            self.scene_recorded = e.scene_revision;
        }
        e.sim.contact_points(&mut self.contacts);
        r.step(&StepFrame { contacts: &self.contacts, ..e.frame })?;
        if let Some(live) = self.live {
            live.broadcast_time(time);
            if let Some(wait) = Duration::from_secs_f64(time).checked_sub(self.started.elapsed()) {
                std::thread::sleep(wait);
            }
        }
        Ok(())
    }

    fn on_end(&mut self, time: f64, metrics: &EpisodeMetrics, summary: &BTreeMap<String, String>) -> Result<()> {
        let Some(mut r) = self.current.take() else { return Ok(()) };
        let line = match metrics.chatter_stop_reason() {
            Some(why) => why,
            None if metrics.success => "success".into(),
            None => "no success".into(),
        };
        r.log(time, !metrics.success, &format!("episode end: {line} after {time:.2} s ({} steps)", metrics.steps))?;
        let mut summary = summary.clone();
        summary.insert("file".into(), self.format.output(r.path()).display().to_string());
        if self.live.is_some() {
            // A live view runs in real time anyway: close now, so the next episode's
            // channels never meet this one's on the server.
            return r.finish(&summary).map(drop);
        }
        let closing = r.finish_in_background(&summary)?;
        // The episode before this one had this whole episode to close its file.
        self.closing.replace(closing).map_or(Ok(()), |c| c.wait().map(drop))
    }

    fn on_abort(&mut self, time: f64, error: &Error) -> Result<()> {
        // Dropping the recorder closes the file with everything up to the error.
        let Some(mut r) = self.current.take() else { return Ok(()) };
        r.log(time, true, &format!("episode aborted: {error}"))
    }
}
