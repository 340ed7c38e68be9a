//! Reading a recording back: channels, counts, metadata and damage, without panicking
//! on truncated or corrupt files.

use super::writer::{HEADER_METADATA, SUMMARY_METADATA};
use crate::error::{Error, Result};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// One channel of a recording.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ChannelInfo {
    /// Topic, for example "/tf".
    pub topic: String,
    /// Schema name, for example "foxglove.FrameTransforms".
    pub schema: String,
    /// Message encoding ("protobuf", "cdr").
    pub encoding: String,
    /// Messages readable on it.
    pub messages: u64,
}

/// What `reachlab inspect` reports about a file.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RecordingInfo {
    /// The file.
    pub path: PathBuf,
    /// File size (bytes).
    pub bytes: u64,
    /// True when the file was closed properly (it has a summary section and end magic).
    pub complete: bool,
    /// What was damaged, if anything (messages before the damage are still counted).
    pub damage: Option<String>,
    /// Channels in order of first appearance.
    pub channels: Vec<ChannelInfo>,
    /// Log time of the first and last readable message (s).
    pub time_range_s: Option<[f64; 2]>,
    /// Metadata records by name (`reachlab` = header, `episode_summary`).
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    /// Attachments: name and size (bytes).
    pub attachments: Vec<(String, u64)>,
}

impl RecordingInfo {
    /// The episode header (`reachlab` metadata record), if present.
    pub fn header(&self) -> Option<&BTreeMap<String, String>> {
        self.metadata.get(HEADER_METADATA)
    }

    /// The episode summary, if the episode finished.
    pub fn summary(&self) -> Option<&BTreeMap<String, String>> {
        self.metadata.get(SUMMARY_METADATA)
    }

    /// Number of readable messages on a topic (0 if absent).
    pub fn count(&self, topic: &str) -> u64 {
        self.channels
            .iter()
            .find(|c| c.topic == topic)
            .map_or(0, |c| c.messages)
    }
}

/// Reads everything readable from an MCAP file. A missing file or one that is not MCAP
/// at all is an error; a truncated or partly corrupt one is reported in
/// [`RecordingInfo::damage`] with everything before the damage.
pub fn inspect(path: &Path) -> Result<RecordingInfo> {
    let bytes = std::fs::read(path).map_err(|source| Error::Io {
        action: "cannot read recording",
        path: path.to_path_buf(),
        source,
    })?;
    if bytes.len() < 8 || &bytes[..8] != mcap::MAGIC {
        return Err(Error::Recording {
            path: path.to_path_buf(),
            why: format!(
                "not an MCAP file (it does not start with the MCAP magic; {} bytes)",
                bytes.len()
            ),
        });
    }
    let complete = matches!(mcap::Summary::read(&bytes), Ok(Some(_)));
    let options = mcap::read::Options::IgnoreEndMagic.into();
    let mut damage = None;
    let mut channels: Vec<ChannelInfo> = Vec::new();
    let mut range: Option<[u64; 2]> = None;
    match mcap::MessageStream::new_with_options(&bytes, options) {
        Err(e) => damage = Some(format!("messages unreadable: {e}")),
        Ok(stream) => {
            for message in stream {
                let m = match message {
                    Ok(m) => m,
                    Err(e) => {
                        damage = Some(format!("messages readable up to a damaged record: {e}"));
                        break;
                    }
                };
                let topic = &m.channel.topic;
                match channels.iter_mut().find(|c| &c.topic == topic) {
                    Some(c) => c.messages += 1,
                    None => channels.push(ChannelInfo {
                        topic: topic.clone(),
                        schema: m
                            .channel
                            .schema
                            .as_ref()
                            .map_or(String::new(), |s| s.name.clone()),
                        encoding: m.channel.message_encoding.clone(),
                        messages: 1,
                    }),
                }
                let r = range.get_or_insert([m.log_time, m.log_time]);
                r[0] = r[0].min(m.log_time);
                r[1] = r[1].max(m.log_time);
            }
        }
    }
    let mut metadata = BTreeMap::new();
    let mut attachments = Vec::new();
    if let Ok(reader) = mcap::read::LinearReader::new_with_options(&bytes, options) {
        for record in reader {
            match record {
                Ok(mcap::records::Record::Metadata(m)) => {
                    metadata.insert(m.name, m.metadata);
                }
                Ok(mcap::records::Record::Attachment { header, data, .. }) => {
                    attachments.push((header.name, data.len() as u64))
                }
                Ok(_) => {}
                Err(_) => break,
            }
        }
    }
    if !complete && damage.is_none() {
        damage = Some(
            "no summary section: the writer did not close the file (killed or still running)"
                .into(),
        );
    }
    Ok(RecordingInfo {
        path: path.to_path_buf(),
        bytes: bytes.len() as u64,
        complete,
        damage,
        channels,
        time_range_s: range.map(|[a, b]| [a as f64 * 1e-9, b as f64 * 1e-9]),
        metadata,
        attachments,
    })
}
