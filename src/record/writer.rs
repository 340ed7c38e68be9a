//! Writing one episode to one MCAP file.

use super::convert::{self, nanos, timestamp};
use super::format::{self, HEADER_METADATA, MESH_ATTACHMENT_PREFIX, SUMMARY_METADATA, URDF_ATTACHMENT};
use super::frame::StepFrame;
use super::gaze::GazeChannel;
use super::hand::HandChannels;
use super::live::{LateSubscribers, LiveServer};
use super::messages::{ControllerState, JointStates, RewardTerm, RewardTerms};
use super::topic::Topic;
use super::touch::ContactChannel;
use crate::error::Error;
use crate::model::{LinkPoses, RobotModel};
use crate::scene::SceneObject;
use foxglove::messages::{FrameTransform, FrameTransforms, Log, SceneUpdate, log};
use foxglove::{
    Channel, Context, McapCompression, McapWriteOptions, McapWriterHandle, PartialMetadata, RawChannel, Schema,
};
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// zstd worker threads per recording: none, zstd compresses on the writer's thread,
/// which for episodes and gym envs is already the recorder's own
/// ([`BackgroundWriter`](super::BackgroundWriter)); a further zstd thread per file
/// measured no better there.
const COMPRESSION_THREADS: u32 = 0;

/// zstd's level for the chunks: 1, where the `mcap` crate's default is 3. The files are
/// 2 % larger (a step's messages repeat from one to the next, which either level finds),
/// and the recorder thread takes 8–16 % less CPU: level 3's 768 kB of match tables are
/// reset at every chunk, every 0.5 s flush (docs/bench.md, "Recording").
const COMPRESSION_LEVEL: u32 = 1;

/// The most simulated time a killed process loses (s). Writers flush twice as often
/// (every 0.5 s) so that a [`BackgroundWriter`](super::BackgroundWriter) can
/// let one flush run while the simulation goes on and still keep this promise.
pub const FLUSH_PERIOD_S: f64 = 1.0;

/// How far apart flushes are in simulated time (s).
pub(crate) const FLUSH_EVERY_S: f64 = 0.5 * FLUSH_PERIOD_S;

/// Writes an episode to MCAP (zstd chunks, foxglove protobuf schemas). Log time is sim
/// time from 0. Dropping it without [`McapWriter::finish`] still finalises the file.
pub struct McapWriter {
    path: PathBuf,
    // Channels hold only a weak reference to their context: keep it alive.
    _context: Arc<Context>,
    handle: Option<McapWriterHandle<BufWriter<File>>>,
    tf: Topic<FrameTransforms>,
    scene: Topic<SceneUpdate>,
    joints: Topic<JointStates>,
    controller: Topic<ControllerState>,
    reward: Topic<RewardTerms>,
    log: Topic<Log>,
    hand: Option<HandChannels>,
    gaze: Option<GazeChannel>,
    contacts: ContactChannel,
    model: RobotModel,
    poses: LinkPoses,
    tf_msg: FrameTransforms,
    joint_msg: JointStates,
    controller_msg: ControllerState,
    reward_msg: RewardTerms,
    last_flush: f64,
    live: Option<LiveLink>,
}

/// What a recorder serving a live view needs to send the URDF and the robot's visuals
/// to clients that subscribe after their publication.
struct LiveLink {
    subscribers: LateSubscribers,
    description: Arc<RawChannel>,
    payload: Vec<u8>,
    robot: Channel<SceneUpdate>,
    robot_msg: SceneUpdate,
    /// The clients that have this episode's visuals (megabytes for a mesh robot: each
    /// gets them once, where the URDF is resent at every flush).
    robot_sent: Vec<foxglove::SinkId>,
}

/// A recording error naming the file: what `e` says, with the causes under it (an MCAP
/// error alone says only "I/O error from writing"), and a full disk said as one.
pub(crate) fn recording_error(path: &Path, e: impl std::error::Error + 'static) -> Error {
    let mut why = e.to_string();
    let mut cause: Option<&(dyn std::error::Error + 'static)> = Some(&e);
    while let Some(c) = cause {
        if let Some(io) = c.downcast_ref::<std::io::Error>()
            && io.kind() == std::io::ErrorKind::StorageFull
        {
            why = format!("the disk is full ({io}); what was written before is recoverable with `reachlab recover`");
            break;
        }
        if !std::ptr::addr_eq(c, &e) {
            why = format!("{why}: {c}");
        }
        cause = c.source();
    }
    Error::Recording { path: path.to_path_buf(), why }
}

impl McapWriter {
    /// Creates (or overwrites) `path`, making parent folders, and writes the header:
    /// the `reachlab` metadata record, the URDF as attachment and on
    /// `/robot_description` (ROS 2 `std_msgs/msg/String`, CDR) at t = 0.
    pub fn create(
        path: &Path,
        model: &RobotModel,
        controller: &str,
        header: &BTreeMap<String, String>,
    ) -> Result<Self, Error> {
        Self::create_in(create_file(path)?, Context::new(), None, path, model, controller, header)
    }

    /// [`McapWriter::create`], also publishing every channel to the clients of `live`
    /// (and resending the URDF to clients that subscribe to it later, at each flush).
    pub fn create_live(
        live: &LiveServer,
        path: &Path,
        model: &RobotModel,
        controller: &str,
        header: &BTreeMap<String, String>,
    ) -> Result<Self, Error> {
        let (context, subscribers) = (live.context().clone(), live.subscribers().clone());
        Self::create_in(create_file(path)?, context, Some(subscribers), path, model, controller, header)
    }

    /// The recording in `file`, already created at `path` (see [`create_file`]).
    pub(crate) fn create_in(
        file: File,
        context: Arc<Context>,
        live: Option<LateSubscribers>,
        path: &Path,
        model: &RobotModel,
        controller: &str,
        header: &BTreeMap<String, String>,
    ) -> Result<Self, Error> {
        let options = McapWriteOptions::new()
            .compression(Some(McapCompression::Zstd))
            .compression_level(COMPRESSION_LEVEL)
            .chunk_size(Some(512 * 1024))
            .compression_threads(COMPRESSION_THREADS);
        let handle = context
            .mcap_writer_with_options(options)
            .create(BufWriter::new(file))
            .map_err(|e| recording_error(path, e))?;
        handle.write_metadata(HEADER_METADATA, header.clone()).map_err(|e| recording_error(path, e))?;
        handle
            .attach(&foxglove::McapAttachment {
                log_time: 0,
                create_time: 0,
                name: URDF_ATTACHMENT.into(),
                media_type: "application/xml".into(),
                data: std::borrow::Cow::Borrowed(model.urdf().as_bytes()),
            })
            .map_err(|e| recording_error(path, e))?;
        for (key, mesh) in model.meshes() {
            handle
                .attach(&foxglove::McapAttachment {
                    log_time: 0,
                    create_time: 0,
                    name: format!("{MESH_ATTACHMENT_PREFIX}{key}"),
                    media_type: "application/zstd".into(),
                    data: std::borrow::Cow::Owned(
                        zstd::bulk::compress(&mesh.to_bytes(), 3).map_err(|e| recording_error(path, e))?,
                    ),
                })
                .map_err(|e| recording_error(path, e))?;
        }
        let description: Arc<RawChannel> = context
            .channel_builder(format::ROBOT_DESCRIPTION_TOPIC)
            .message_encoding("cdr")
            .schema(Schema::new("std_msgs/msg/String", "ros2msg", b"string data".to_vec()))
            .build_raw()
            .map_err(|e| recording_error(path, e))?;
        let payload = super::cdr::string_message(model.urdf());
        description.log_with_meta(&payload, PartialMetadata::with_log_time(0u64));
        let robot: Channel<SceneUpdate> = context.channel_builder(format::ROBOT_TOPIC).build();
        let robot_msg = convert::robot_update(model);
        robot.log_with_time(&robot_msg, 0);
        let live = live.map(|subscribers| {
            let robot_sent = subscribers.lock().map(|s| s.robot.clone()).unwrap_or_default();
            LiveLink { subscribers, description, payload, robot, robot_msg, robot_sent }
        });

        let names: Vec<String> = model.joint_names().map(String::from).collect();
        let mut transforms = vec![FrameTransform {
            timestamp: Some(timestamp(0.0)),
            parent_frame_id: "world".into(),
            child_frame_id: model.links()[0].name.clone(),
            translation: Some(convert::vector(&model.roles().base.translation.vector)),
            rotation: Some(convert::quaternion(&model.roles().base.rotation)),
        }];
        transforms.extend(model.joints().iter().map(|j| FrameTransform {
            timestamp: Some(timestamp(0.0)),
            parent_frame_id: model.links()[j.parent.0].name.clone(),
            child_frame_id: model.links()[j.child.0].name.clone(),
            translation: None,
            rotation: None,
        }));
        Ok(Self {
            path: path.to_path_buf(),
            tf: Topic::new(&context, format::TF_TOPIC),
            scene: Topic::new(&context, format::SCENE_TOPIC),
            joints: Topic::new(&context, format::JOINT_STATES_TOPIC),
            controller: Topic::new(&context, format::CONTROLLER_TOPIC),
            reward: Topic::new(&context, format::REWARD_TOPIC),
            log: Topic::new(&context, format::LOG_TOPIC),
            hand: HandChannels::new(&context, model),
            gaze: GazeChannel::new(&context, model),
            contacts: ContactChannel::new(&context),
            _context: context,
            handle: Some(handle),
            model: model.clone(),
            poses: model.new_link_poses(),
            tf_msg: FrameTransforms { transforms },
            joint_msg: JointStates { name: names, ..Default::default() },
            controller_msg: ControllerState { controller: controller.to_string(), ..Default::default() },
            reward_msg: RewardTerms::default(),
            last_flush: 0.0,
            live,
        })
    }

    /// The file being written.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Publishes the complete scene on `/scene` (every object, stable ids) at time `t` (s).
    /// Call it at the start and whenever an object moves.
    pub fn scene(&mut self, t: f64, objects: &[SceneObject]) {
        let update =
            SceneUpdate { deletions: vec![], entities: objects.iter().map(|o| convert::entity(o, t)).collect() };
        self.scene.log(&update, nanos(t));
    }

    /// Records the robot state on `/tf` and `/joint_states` at time `t` (s): positions
    /// (rad), velocities (rad/s) and the command in force (rad/s), n values each. Call it
    /// once after reset so viewers show the arm at t = 0; [`McapWriter::step`] calls it.
    pub fn state(&mut self, t: f64, q: &[f64], qd: &[f64], command: &[f64]) -> Result<(), Error> {
        let n = self.model.dof();
        if q.len() != n || qd.len() != n || command.len() != n {
            return Err(Error::Recording {
                path: self.path.clone(),
                why: format!("state of {}/{}/{} values for a robot with {n} joints", q.len(), qd.len(), command.len()),
            });
        }
        let (ns, stamp) = (nanos(t), timestamp(t));
        self.tf_msg.transforms[0].timestamp = Some(stamp);
        for (tf, joint) in self.tf_msg.transforms.iter_mut().skip(1).zip(self.model.joints()) {
            let x = joint.transform(q);
            tf.timestamp = Some(stamp);
            tf.translation = Some(convert::vector(&x.translation.vector));
            tf.rotation = Some(convert::quaternion(&x.rotation));
        }
        self.tf.log(&self.tf_msg, ns);
        let j = &mut self.joint_msg;
        j.timestamp = stamp;
        copy(&mut j.position, q);
        copy(&mut j.velocity, qd);
        copy(&mut j.command, command);
        j.limit_fraction.clear();
        j.limit_fraction.extend(q.iter().zip(self.model.limits()).map(|(q, l)| {
            let range = l.upper - l.lower;
            if range.is_finite() && range > 0.0 { (q - l.lower) / range } else { f64::NAN }
        }));
        self.joints.log(j, ns);
        Ok(())
    }

    /// Records one control step: the state (see [`McapWriter::state`]), `/controller`,
    /// `/reward`, `/contacts` and the hand's and gaze's channels, and flushes the file
    /// every 0.5 s of simulated time.
    pub fn step(&mut self, frame: &StepFrame) -> Result<(), Error> {
        self.state(frame.time, frame.q, frame.qd, frame.command)?;
        if self.model.forward_kinematics(frame.q, &mut self.poses).is_ok() {
            if let Some(h) = &mut self.hand {
                h.step(&self.model, frame.time, &self.poses, frame.hand_target.as_ref());
            }
            if let Some(g) = &mut self.gaze {
                g.step(frame.time, &self.poses);
            }
        }
        self.contacts.step(frame.time, frame.contacts);
        let (ns, stamp) = (nanos(frame.time), timestamp(frame.time));
        let c = &mut self.controller_msg;
        c.timestamp = stamp;
        let status = frame.report.status.as_str();
        if c.status != status {
            c.status = status.to_string(); // allocates only when the status changes
        }
        c.error_norm = frame.report.error_norm;
        c.manipulability = frame.report.manipulability;
        copy(&mut c.command, frame.command);
        self.controller.log(c, ns);

        let r = &mut self.reward_msg;
        r.timestamp = stamp;
        r.terms.resize_with(frame.rewards.len(), RewardTerm::default);
        for ((term, &name), &value) in r.terms.iter_mut().zip(frame.reward_names).zip(frame.rewards) {
            if term.name != name {
                term.name = name.to_string();
            }
            term.value = value;
        }
        r.total = frame.rewards.iter().sum();
        r.error = frame.task_error;
        self.reward.log(r, ns);

        if frame.time - self.last_flush >= FLUSH_EVERY_S - 1e-9 {
            self.last_flush = frame.time;
            self.flush()?;
        }
        Ok(())
    }

    /// Ends the current chunk and flushes it to disk, so a killed process keeps it. With a
    /// live view, also resends the URDF to the clients subscribed to it, and the robot's
    /// visuals to those that subscribed since they were sent.
    pub fn flush(&mut self) -> Result<(), Error> {
        if let Some(live) = &mut self.live {
            let late = live.subscribers.lock().map(|s| s.clone()).unwrap_or_default();
            let meta = PartialMetadata::with_log_time(nanos(self.last_flush));
            for sink in late.description {
                live.description.log_with_meta_to_sink(&live.payload, meta, Some(sink));
            }
            for sink in late.robot {
                if !live.robot_sent.contains(&sink) {
                    live.robot.log_with_meta_to_sink(&live.robot_msg, meta, Some(sink));
                    live.robot_sent.push(sink);
                }
            }
        }
        match &self.handle {
            Some(h) => h.flush().map_err(|e| recording_error(&self.path, e)),
            None => Ok(()),
        }
    }

    /// A line on `/log` (foxglove.Log) at time `t` (s).
    pub fn log(&mut self, t: f64, warning: bool, message: &str) {
        let level = if warning { log::Level::Warning } else { log::Level::Info };
        let msg = Log {
            timestamp: Some(timestamp(t)),
            level: level as i32,
            message: message.to_string(),
            name: "reachlab".into(),
            file: String::new(),
            line: 0,
        };
        self.log.log(&msg, nanos(t));
    }

    /// Writes the `episode_summary` metadata record and closes the file (summary and
    /// index), reporting any write error.
    pub fn finish(mut self, summary: &BTreeMap<String, String>) -> Result<PathBuf, Error> {
        let closed = || Error::Recording { path: self.path.clone(), why: "already closed".into() };
        let handle = self.handle.take().ok_or_else(closed)?;
        handle.write_metadata(SUMMARY_METADATA, summary.clone()).map_err(|e| recording_error(&self.path, e))?;
        handle.close().map_err(|e| recording_error(&self.path, e))?;
        Ok(self.path.clone())
    }
}

/// Creates (or truncates) the file a recording goes to, and its folder.
pub(crate) fn create_file(path: &Path) -> Result<File, Error> {
    crate::files::create_parent(path)?;
    File::create(path).map_err(|source| Error::Io {
        action: "cannot create recording",
        path: path.to_path_buf(),
        source,
    })
}

fn copy(dst: &mut Vec<f64>, src: &[f64]) {
    dst.clear();
    dst.extend_from_slice(src);
}
