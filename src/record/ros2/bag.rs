//! A rosbag2 directory (format version 9, as ROS 2 Jazzy writes it): one MCAP file of
//! the `ros2` profile, `cdr` messages and `ros2msg` schemas, and the `metadata.yaml`
//! that `ros2 bag info` and `ros2 bag play` read.

use super::schemas::{definition, schema_name};
use crate::error::{Error, Result};
use crate::record::writer::recording_error;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

/// A topic's durability: `volatile` (what a live subscriber gets) or `transient_local`
/// (latched: a late subscriber, RViz opened after `ros2 bag play` started, still gets
/// the last message, as for `/robot_description` and `/tf_static`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Durability {
    /// Only to subscribers present at publication.
    Volatile,
    /// The last message kept for late subscribers.
    TransientLocal,
}

/// One topic of a bag: its name, its ROS 2 type (`pkg/Type`) and its durability.
#[derive(Debug, Clone, Copy)]
pub struct Topic {
    /// The topic (`/joint_states`).
    pub name: &'static str,
    /// Its message type as `pkg/Type` (`sensor_msgs/JointState`).
    pub ty: &'static str,
    /// Its offered QoS durability.
    pub durability: Durability,
}

/// The offered QoS profile of a topic, as rosbag2 9 lists it (reliable, keep last).
fn qos_profile(durability: Durability, indent: &str) -> String {
    let durability = match durability {
        Durability::Volatile => "volatile",
        Durability::TransientLocal => "transient_local",
    };
    let zero = |key: &str| format!("{indent}  {key}:\n{indent}    sec: 0\n{indent}    nsec: 0\n");
    format!(
        "{indent}- history: keep_last\n{indent}  depth: 1\n{indent}  reliability: reliable\n{indent}  durability: {durability}\n{}{}{indent}  liveliness: automatic\n{}{indent}  avoid_ros_namespace_conventions: false\n",
        zero("deadline"),
        zero("lifespan"),
        zero("liveliness_lease_duration"),
    )
}

/// A bag being written, in `DIR.partial/` until [`BagWriter::finish`] renames it to
/// `DIR/` (dropped unfinished, the partial directory is removed): its MCAP file and, per
/// topic, its channel and message count.
pub struct BagWriter {
    dir: PathBuf,
    partial: PathBuf,
    file_name: String,
    file: PathBuf,
    finished: bool,
    writer: mcap::Writer<BufWriter<std::fs::File>>,
    topics: Vec<(Topic, u16, u64)>,
    first_ns: Option<u64>,
    last_ns: u64,
    sequence: u32,
}

impl BagWriter {
    /// A new bag in the directory `dir` (which must not exist: nothing is written over)
    /// with these topics.
    pub fn create(dir: &Path, topics: &[Topic]) -> Result<Self> {
        if dir.exists() {
            return Err(Error::InvalidValue {
                what: format!("ROS 2 bag directory {}", dir.display()),
                why: "it exists already; give a new directory (a bag is never written over)".into(),
            });
        }
        let name = dir.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "bag".into());
        let partial = dir.with_file_name(format!("{name}.partial"));
        let file_name = format!("{name}_0.mcap");
        let file = partial.join(&file_name);
        // A partial bag of the same name was left by a run that did not finish it.
        let _ = std::fs::remove_dir_all(&partial);
        std::fs::create_dir_all(&partial).map_err(|source| Error::Io {
            action: "cannot create the ROS 2 bag directory",
            path: partial.clone(),
            source,
        })?;
        let handle = crate::record::writer::create_file(&file)?;
        let mut writer = mcap::WriteOptions::new()
            .profile("ros2")
            .compression(Some(mcap::Compression::Zstd))
            .create(BufWriter::new(handle))
            .map_err(|e| recording_error(&file, e))?;
        let mut channels = Vec::new();
        for &topic in topics {
            let text = definition(topic.ty).ok_or_else(|| Error::InvalidValue {
                what: format!("ROS 2 topic {}", topic.name),
                why: format!("no message definition for {}", topic.ty),
            })?;
            let schema = writer
                .add_schema(&schema_name(topic.ty), "ros2msg", text.as_bytes())
                .map_err(|e| recording_error(&file, e))?;
            let metadata = BTreeMap::from([("offered_qos_profiles".to_string(), qos_profile(topic.durability, ""))]);
            let channel =
                writer.add_channel(schema, topic.name, "cdr", &metadata).map_err(|e| recording_error(&file, e))?;
            channels.push((topic, channel, 0));
        }
        Ok(Self {
            dir: dir.to_path_buf(),
            partial,
            file_name,
            file,
            finished: false,
            writer,
            topics: channels,
            first_ns: None,
            last_ns: 0,
            sequence: 0,
        })
    }

    /// Writes one CDR message on `topic` at `ns` (simulated nanoseconds).
    pub fn write(&mut self, topic: &str, ns: u64, data: &[u8]) -> Result<()> {
        let Some(slot) = self.topics.iter_mut().find(|(t, _, _)| t.name == topic) else {
            return Err(Error::InvalidValue {
                what: format!("ROS 2 topic {topic}"),
                why: "not one of the bag's".into(),
            });
        };
        slot.2 += 1;
        self.sequence += 1;
        let header = mcap::records::MessageHeader {
            channel_id: slot.1,
            sequence: self.sequence,
            log_time: ns,
            publish_time: ns,
        };
        self.writer.write_to_known_channel(&header, data).map_err(|e| recording_error(&self.file, e))?;
        self.first_ns = Some(self.first_ns.map_or(ns, |f| f.min(ns)));
        self.last_ns = self.last_ns.max(ns);
        Ok(())
    }

    /// Adds a metadata record (`name` → key/value pairs).
    pub fn metadata(&mut self, name: &str, values: BTreeMap<String, String>) -> Result<()> {
        let record = mcap::records::Metadata { name: name.to_string(), metadata: values };
        self.writer.write_metadata(&record).map_err(|e| recording_error(&self.file, e))
    }

    /// Adds an attachment at t = 0.
    pub fn attach(&mut self, name: &str, media_type: &str, data: &[u8]) -> Result<()> {
        let attachment = mcap::Attachment {
            log_time: 0,
            create_time: 0,
            name: name.to_string(),
            media_type: media_type.to_string(),
            data: std::borrow::Cow::Borrowed(data),
        };
        self.writer.attach(&attachment).map_err(|e| recording_error(&self.file, e))
    }

    /// Closes the MCAP file (with the bag's metadata also as its `rosbag2` record, as
    /// rosbag2 writes it) and writes `metadata.yaml`; returns the bag's directory, its
    /// file and the messages written.
    pub fn finish(mut self) -> Result<(PathBuf, PathBuf, u64)> {
        let yaml = self.metadata_yaml();
        let inner: String =
            yaml.lines().skip(1).map(|l| l.strip_prefix("  ").unwrap_or(l)).collect::<Vec<_>>().join("\n");
        self.metadata("rosbag2", BTreeMap::from([("serialized_metadata".to_string(), inner)]))?;
        self.writer.finish().map_err(|e| recording_error(&self.file, e))?;
        let path = self.partial.join("metadata.yaml");
        std::fs::write(&path, yaml).map_err(|source| Error::Io { action: "cannot write", path, source })?;
        std::fs::rename(&self.partial, &self.dir).map_err(|source| Error::Io {
            action: "cannot rename the finished bag to",
            path: self.dir.clone(),
            source,
        })?;
        self.finished = true;
        let count = self.topics.iter().map(|t| t.2).sum();
        Ok((self.dir.clone(), self.dir.join(&self.file_name), count))
    }

    /// `metadata.yaml`: version 9, storage `mcap`, the time span, and each topic with
    /// its type, `cdr`, its QoS and its message count.
    fn metadata_yaml(&self) -> String {
        let start = self.first_ns.unwrap_or(0);
        let duration = self.last_ns.saturating_sub(start);
        let count: u64 = self.topics.iter().map(|t| t.2).sum();
        let file = &self.file_name;
        let mut y = String::from("rosbag2_bagfile_information:\n  version: 9\n  storage_identifier: mcap\n");
        let _ = write!(
            y,
            "  duration:\n    nanoseconds: {duration}\n  starting_time:\n    nanoseconds_since_epoch: {start}\n  message_count: {count}\n  topics_with_message_count:\n"
        );
        for (topic, _, n) in &self.topics {
            let _ = write!(
                y,
                "    - topic_metadata:\n        name: {}\n        type: {}\n        serialization_format: cdr\n        offered_qos_profiles:\n{}        type_description_hash: {}\n      message_count: {n}\n",
                topic.name,
                schema_name(topic.ty),
                qos_profile(topic.durability, "          "),
                super::schemas::type_hash(topic.ty).unwrap_or(""),
            );
        }
        let _ = write!(
            y,
            "  compression_format: \"\"\n  compression_mode: \"\"\n  relative_file_paths:\n    - {file}\n  files:\n    - path: {file}\n      starting_time:\n        nanoseconds_since_epoch: {start}\n      duration:\n        nanoseconds: {duration}\n      message_count: {count}\n  custom_data: ~\n  ros_distro: jazzy\n"
        );
        y
    }
}

impl Drop for BagWriter {
    /// An unfinished bag leaves nothing behind under either name.
    fn drop(&mut self) {
        if !self.finished {
            let _ = std::fs::remove_dir_all(&self.partial);
        }
    }
}
