//! A [`McapWriter`] on a thread of its own: the simulation thread copies each step's
//! numbers into a recycled batch and goes on, and the recorder thread encodes and
//! writes them. On the simulation thread a recorded step then costs about one copy of
//! the state instead of the protobuf encoding, the MCAP writer and the hand's channels;
//! handing over [`BATCH`] steps at a time spares it a thread wake-up per step, and the
//! recording's header, URDF and channels are written on the recorder thread too.
//! The recorder flushes every [`FLUSH_EVERY_S`] (half of [`FLUSH_PERIOD_S`](super::FLUSH_PERIOD_S)); at each
//! flush the simulation thread first waits for the previous one, which has had half a
//! simulated second to finish, so a killed process still loses at most
//! [`FLUSH_PERIOD_S`](super::FLUSH_PERIOD_S) and the simulation rarely waits at all.

use super::format::RecordingFormat;
use super::frame::{OwnedFrame, StepFrame};
use super::live::LiveServer;
use super::writer::{FLUSH_EVERY_S, McapWriter, create_file};
use crate::error::{Error, Result};
use crate::model::RobotModel;
use crate::scene::SceneObject;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::thread::JoinHandle;

/// Messages that may wait for the recorder thread (a flush waits for all of them anyway).
const QUEUE: usize = 16;

/// Steps handed to the recorder thread at once (a flush or any other message sends
/// the steps so far first, so the order and the flush promise are kept). Waking the
/// recorder thread costs the simulation thread tens of µs on a VM, more than encoding a
/// step; a live view gets every step at once instead.
pub const BATCH: usize = 8;

/// One recorded entry, owned: a step's frame, a bare state (its frame's time, q, q̇
/// and command only) or the scene's objects at a time.
#[derive(Debug, Default)]
struct Step {
    kind: Kind,
    frame: OwnedFrame,
    objects: Vec<SceneObject>,
}

/// What a [`Step`] holds.
#[derive(Debug, Default, Clone, Copy)]
enum Kind {
    #[default]
    Frame,
    State,
    /// The scene at this time (s).
    Scene(f64),
}

/// Steps in order; the first `len` are in use, the rest are kept for reuse.
#[derive(Debug, Default)]
struct Batch {
    steps: Vec<Step>,
    len: usize,
}

impl Batch {
    /// The next free step slot.
    fn push(&mut self) -> &mut Step {
        if self.len == self.steps.len() {
            self.steps.push(Step::default());
        }
        self.len += 1;
        &mut self.steps[self.len - 1]
    }
}

enum Message {
    Steps(Box<Batch>),
    Log(f64, bool, String),
    /// Flush, then send the result back on the flush channel.
    Flush,
    Finish(BTreeMap<String, String>),
}

/// The recorder thread's handle. Calls return at once; an error the recorder thread met
/// (a full disk, say) is returned by the next call and by [`BackgroundWriter::finish`].
/// Dropping it without `finish` closes the file as a dropped [`McapWriter`] does, after
/// the queued steps are written.
pub struct BackgroundWriter {
    path: PathBuf,
    to_recorder: Option<SyncSender<Message>>,
    /// Steps not handed over yet.
    batch: Box<Batch>,
    /// Steps per hand-over: [`BATCH`], or 1 with a live view.
    batch_limit: usize,
    spare: Receiver<Box<Batch>>,
    worker: Option<JoinHandle<Result<Option<PathBuf>>>>,
    /// Simulated time of the last periodic flush (s), as the recorder counts it.
    last_flush: f64,
    /// Whether a flush is in flight; its result arrives on `flushed`.
    flushing: bool,
    flushed: Receiver<Result<()>>,
}

impl BackgroundWriter {
    /// Creates the file at `path` on this thread, so that a path that cannot be written
    /// fails here, then the recording in it on the recorder thread: as
    /// [`McapWriter::create`], or [`McapWriter::create_live`] with `live`. An error while
    /// writing the header is returned by the next call. Fails if the OS refuses the thread.
    /// In `format` [`RecordingFormat::Ros2`] the closed file becomes a ROS 2 bag, still on
    /// the recorder thread, and closing returns the bag's directory.
    pub fn create(
        path: &Path,
        model: &RobotModel,
        controller: &str,
        header: &BTreeMap<String, String>,
        live: Option<&LiveServer>,
        format: RecordingFormat,
    ) -> Result<Self> {
        let file = create_file(path)?;
        let (model, controller, header) = (model.clone(), controller.to_string(), header.clone());
        let live = live.map(|l| (l.context().clone(), l.subscribers().clone()));
        let (at, batch_limit) = (path.to_path_buf(), if live.is_some() { 1 } else { BATCH });
        let create = move || {
            let (context, subscribers) = live.map_or_else(|| (foxglove::Context::new(), None), |(c, s)| (c, Some(s)));
            McapWriter::create_in(file, context, subscribers, &at, &model, &controller, &header)
        };
        let (to_recorder, inbox) = sync_channel::<Message>(QUEUE);
        let (give_back, spare) = sync_channel::<Box<Batch>>(QUEUE + 2);
        // At most one flush is in flight, so one slot holds its result.
        let (report_flush, flushed) = sync_channel::<Result<()>>(1);
        let worker = std::thread::Builder::new()
            .name("reachlab-recorder".into())
            .spawn(move || match serve(create()?, &inbox, &give_back, &report_flush)? {
                Some(path) if format == RecordingFormat::Ros2 => super::ros2::convert_in_place(&path).map(Some),
                closed => Ok(closed),
            })
            .map_err(|e| Error::Recording {
                path: path.to_path_buf(),
                why: format!("cannot start the recorder thread: {e}"),
            })?;
        Ok(Self {
            path: path.to_path_buf(),
            to_recorder: Some(to_recorder),
            batch: Box::default(),
            batch_limit,
            spare,
            worker: Some(worker),
            last_flush: 0.0,
            flushing: false,
            flushed,
        })
    }

    /// The file being written.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// See [`McapWriter::scene`]. Tasks with moving objects call it every step, so it is
    /// batched like the steps.
    pub fn scene(&mut self, t: f64, objects: &[SceneObject]) -> Result<()> {
        let entry = self.batch.push();
        entry.kind = Kind::Scene(t);
        entry.objects.clear();
        entry.objects.extend_from_slice(objects);
        self.hand_over_if_full()
    }

    /// See [`McapWriter::log`].
    pub fn log(&mut self, t: f64, warning: bool, message: &str) -> Result<()> {
        self.send(Message::Log(t, warning, message.to_string()))
    }

    /// See [`McapWriter::state`].
    pub fn state(&mut self, t: f64, q: &[f64], qd: &[f64], command: &[f64]) -> Result<()> {
        let step = self.batch.push();
        step.kind = Kind::State;
        step.frame.copy_from(&StepFrame { time: t, q, qd, command, ..StepFrame::default() });
        self.hand_over_if_full()
    }

    /// See [`McapWriter::step`].
    pub fn step(&mut self, frame: &StepFrame) -> Result<()> {
        let step = self.batch.push();
        step.kind = Kind::Frame;
        step.frame.copy_from(frame);
        // The recorder flushes after this step. Wait for its previous flush (so
        // everything up to FLUSH_EVERY_S ago is on disk), then let this one run.
        if frame.time - self.last_flush >= FLUSH_EVERY_S - 1e-9 {
            self.last_flush = frame.time;
            return self.flush();
        }
        self.hand_over_if_full()
    }

    fn hand_over_if_full(&mut self) -> Result<()> {
        if self.batch.len < self.batch_limit {
            return Ok(());
        }
        self.hand_over()
    }

    /// Sends the steps so far (if any) and takes a recycled batch for the next ones.
    fn hand_over(&mut self) -> Result<()> {
        if self.batch.len == 0 {
            return Ok(());
        }
        let mut next = self.spare.try_recv().unwrap_or_default();
        next.len = 0;
        let full = std::mem::replace(&mut self.batch, next);
        self.deliver(Message::Steps(full))
    }

    /// See [`McapWriter::flush`]. It runs on the recorder thread after the steps queued
    /// before it; this call waits only for the flush before it (so at most one is in
    /// flight, and everything before that one is on disk).
    pub fn flush(&mut self) -> Result<()> {
        self.hand_over()?;
        self.wait_for_flush()?;
        self.deliver(Message::Flush)?;
        self.flushing = true;
        Ok(())
    }

    /// Waits for the flush in flight, if any; its error, or the recorder thread's.
    fn wait_for_flush(&mut self) -> Result<()> {
        if !std::mem::take(&mut self.flushing) {
            return Ok(());
        }
        match self.flushed.recv() {
            Ok(result) => result,
            // The recorder thread stopped: join it for its error.
            Err(_) => self.join().and_then(|_| Err(stopped_early(&self.path))),
        }
    }

    /// Writes the summary and closes the file (see [`McapWriter::finish`]), after every
    /// queued step; returns its path or the first error the recorder thread met.
    pub fn finish(self, summary: &BTreeMap<String, String>) -> Result<PathBuf> {
        self.finish_in_background(summary)?.wait()
    }

    /// [`BackgroundWriter::finish`] without waiting for it: the recorder thread writes
    /// the queued steps, the summary and the MCAP index, and closes the file while the
    /// caller goes on (simulating the next episode, say). The [`Closing`] says when it
    /// is done and how it went; dropping it waits for it.
    pub fn finish_in_background(mut self, summary: &BTreeMap<String, String>) -> Result<Closing> {
        self.send(Message::Finish(summary.clone()))?;
        self.to_recorder = None;
        Ok(Closing { path: self.path.clone(), worker: self.worker.take() })
    }

    /// Queues a message after the steps so far.
    fn send(&mut self, message: Message) -> Result<()> {
        self.hand_over()?;
        self.deliver(message)
    }

    /// Queues a message; if the recorder thread has stopped, returns why.
    fn deliver(&mut self, message: Message) -> Result<()> {
        let sent = self.to_recorder.as_ref().is_some_and(|tx| tx.send(message).is_ok());
        if sent {
            return Ok(());
        }
        match self.join() {
            Err(e) => Err(e),
            Ok(_) => Err(Error::Recording { path: self.path.clone(), why: "the recording is already closed".into() }),
        }
    }

    /// Closes the queue and waits for the recorder thread (once).
    fn join(&mut self) -> Result<Option<PathBuf>> {
        self.to_recorder = None;
        join(&self.path, self.worker.take())
    }
}

/// Waits for a recorder thread (if there is one): what it returned, or that it panicked.
fn join(path: &Path, worker: Option<JoinHandle<Result<Option<PathBuf>>>>) -> Result<Option<PathBuf>> {
    match worker {
        Some(worker) => worker.join().unwrap_or_else(|_| {
            Err(Error::Recording { path: path.to_path_buf(), why: "the recorder thread panicked".into() })
        }),
        None => Ok(None),
    }
}

fn stopped_early(path: &Path) -> Error {
    Error::Recording { path: path.to_path_buf(), why: "the recorder thread stopped early".into() }
}

/// A recording being closed on its recorder thread ([`BackgroundWriter::finish_in_background`]).
pub struct Closing {
    path: PathBuf,
    worker: Option<JoinHandle<Result<Option<PathBuf>>>>,
}

impl Closing {
    /// Waits until the file is closed: its path, or the first error the recorder thread
    /// met.
    pub fn wait(mut self) -> Result<PathBuf> {
        join(&self.path, self.worker.take())?.ok_or_else(|| stopped_early(&self.path))
    }
}

impl Drop for Closing {
    fn drop(&mut self) {
        let _ = join(&self.path, self.worker.take());
    }
}

impl Drop for BackgroundWriter {
    fn drop(&mut self) {
        let _ = self.hand_over();
        let _ = self.join();
    }
}

/// The recorder thread: writes messages until the queue closes or `Finish` arrives.
/// Returns the path after `Finish`, `None` if the queue closed first (the dropped
/// recorder still closes the file), or the first error.
fn serve(
    mut recorder: McapWriter,
    inbox: &Receiver<Message>,
    give_back: &SyncSender<Box<Batch>>,
    report_flush: &SyncSender<Result<()>>,
) -> Result<Option<PathBuf>> {
    while let Ok(message) = inbox.recv() {
        match message {
            Message::Steps(batch) => {
                for step in &batch.steps[..batch.len] {
                    let frame = step.frame.frame();
                    match step.kind {
                        Kind::Scene(t) => recorder.scene(t, &step.objects),
                        Kind::State => recorder.state(frame.time, frame.q, frame.qd, frame.command)?,
                        Kind::Frame => recorder.step(&frame)?,
                    }
                }
                let _ = give_back.try_send(batch);
            }
            Message::Log(t, warning, line) => recorder.log(t, warning, &line),
            Message::Flush => {
                let result = recorder.flush();
                let failed = result.as_ref().err().map(|e| e.to_string());
                let _ = report_flush.send(result);
                if let Some(why) = failed {
                    return Err(Error::Recording { path: recorder.path().to_path_buf(), why });
                }
            }
            Message::Finish(summary) => return recorder.finish(&summary).map(Some),
        }
    }
    Ok(None)
}
