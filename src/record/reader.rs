//! Reading a recording back: channels, counts, metadata and damage, without panicking
//! on truncated or corrupt files.

use super::writer::{HEADER_METADATA, SUMMARY_METADATA, URDF_ATTACHMENT};
use crate::error::{Error, Result};
use mcap::records::Record;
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
        self.channels.iter().find(|c| c.topic == topic).map_or(0, |c| c.messages)
    }
}

/// Reads everything readable from an MCAP file. A missing file or one that is not MCAP
/// at all is an error; a truncated or partly corrupt one is reported in
/// [`RecordingInfo::damage`] with everything before the damage.
pub fn inspect(path: &Path) -> Result<RecordingInfo> {
    let bytes = read_mcap(path)?;
    let complete = matches!(mcap::Summary::read(&bytes), Ok(Some(_)));
    let mut damage = None;
    let mut topics: BTreeMap<u16, usize> = BTreeMap::new(); // MCAP channel id → index in `channels`
    let mut schemas: BTreeMap<u16, String> = BTreeMap::new();
    let mut channels: Vec<ChannelInfo> = Vec::new();
    let mut range: Option<[u64; 2]> = None;
    let mut metadata = BTreeMap::new();
    let mut attachments = Vec::new();
    let read = for_each_record(&bytes, |record| match record {
        Record::Schema { header, .. } => {
            schemas.insert(header.id, header.name);
        }
        Record::Channel(c) => {
            if let std::collections::btree_map::Entry::Vacant(slot) = topics.entry(c.id) {
                slot.insert(channels.len());
                channels.push(ChannelInfo {
                    topic: c.topic,
                    schema: schemas.get(&c.schema_id).cloned().unwrap_or_default(),
                    encoding: c.message_encoding,
                    messages: 0,
                });
            }
        }
        Record::Message { header, .. } => {
            if let Some(&i) = topics.get(&header.channel_id) {
                channels[i].messages += 1;
            }
            let r = range.get_or_insert([header.log_time, header.log_time]);
            r[0] = r[0].min(header.log_time);
            r[1] = r[1].max(header.log_time);
        }
        Record::Metadata(m) => {
            metadata.insert(m.name, m.metadata);
        }
        Record::Attachment { header, data, .. } => attachments.push((header.name, data.len() as u64)),
        _ => {}
    });
    if let Err(d) = read {
        damage = Some(d);
    }
    if !complete && damage.is_none() {
        damage = Some("no summary section: the writer did not close the file (killed or still running)".into());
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

/// The bytes of an MCAP file; an error for a missing file or one without the MCAP magic.
pub(super) fn read_mcap(path: &Path) -> Result<Vec<u8>> {
    let bytes = std::fs::read(path).map_err(|source| Error::Io {
        action: "cannot read recording",
        path: path.to_path_buf(),
        source,
    })?;
    if bytes.len() < 8 || &bytes[..8] != mcap::MAGIC {
        return Err(Error::Recording {
            path: path.to_path_buf(),
            why: format!("not an MCAP file (it does not start with the MCAP magic; {} bytes)", bytes.len()),
        });
    }
    Ok(bytes)
}

/// What [`read_topics`] finds.
pub(crate) struct TopicData {
    /// Per topic asked for, in that order: (log time in ns, payload), in file order.
    pub messages: Vec<Vec<(u64, Vec<u8>)>>,
    /// The robot's URDF attachment, if the file has it.
    pub urdf: Option<Vec<u8>>,
}

/// The messages of `topics` and the URDF attachment, in one pass over the file. Reads
/// up to the first damaged record and says in the error what was damaged.
pub(crate) fn read_topics(path: &Path, topics: &[&str]) -> Result<TopicData> {
    let bytes = read_mcap(path)?;
    let mut slot: BTreeMap<u16, usize> = BTreeMap::new(); // MCAP channel id → index in `topics`
    let mut messages = vec![Vec::new(); topics.len()];
    let mut urdf = None;
    let read = for_each_record(&bytes, |record| match record {
        Record::Channel(c) => {
            if let Some(i) = topics.iter().position(|t| *t == c.topic) {
                slot.insert(c.id, i);
            }
        }
        Record::Message { header, data } => {
            if let Some(&i) = slot.get(&header.channel_id) {
                messages[i].push((header.log_time, data.into_owned()));
            }
        }
        Record::Attachment { header, data, .. } if header.name == URDF_ATTACHMENT => urdf = Some(data.into_owned()),
        _ => {}
    });
    if let Err(d) = read {
        let read: usize = messages.iter().map(Vec::len).sum();
        return Err(Error::Recording {
            path: path.to_path_buf(),
            why: format!("damaged after {read} messages on {}: {d}", topics.join(", ")),
        });
    }
    Ok(TopicData { messages, urdf })
}

/// Largest record (or decompressed chunk) the reader accepts: a corrupt length field
/// must not make it allocate without bound.
const RECORD_LIMIT: usize = 256 << 20;

/// Calls `f` on every record of the data section in order, chunks decompressed, until
/// the end or the first damaged record; then returns what is damaged and where.
pub(super) fn for_each_record(bytes: &[u8], mut f: impl FnMut(Record)) -> std::result::Result<(), String> {
    let options = mcap::sans_io::LinearReaderOptions::default()
        .with_skip_end_magic(true)
        .with_prevalidate_chunk_crcs(true)
        .with_record_length_limit(RECORD_LIMIT);
    let mut reader = mcap::sans_io::LinearReader::new_with_options(options);
    let mut rest = bytes;
    let mut read = || -> std::result::Result<(), mcap::McapError> {
        while let Some(event) = reader.next_event() {
            match event? {
                mcap::sans_io::LinearReadEvent::ReadRequest(need) => {
                    let n = need.min(rest.len());
                    reader.insert(n).copy_from_slice(&rest[..n]);
                    reader.notify_read(n);
                    rest = &rest[n..];
                }
                mcap::sans_io::LinearReadEvent::Record { data, opcode } => f(mcap::parse_record(opcode, data)?),
            }
        }
        Ok(())
    };
    let result = read();
    result.map_err(|e| describe_damage(&e, bytes.len() - rest.len(), bytes.len()))
}

/// What a reading error means for the user, with the byte where reading stopped.
fn describe_damage(e: &mcap::McapError, at: usize, len: usize) -> String {
    use mcap::McapError as E;
    let hint = "records before it are readable (`reachlab recover` rewrites them as a valid file)";
    match e {
        E::UnexpectedEof | E::UnexpectedEoc => {
            format!("truncated: the file ({len} bytes) ends inside a record; {hint}")
        }
        E::BadChunkCrc { .. } | E::DecompressionError(_) | E::BadAttachmentCrc { .. } => {
            format!("corrupt chunk or attachment near byte {at} of {len} ({e}); {hint}")
        }
        E::RecordTooLarge { .. } | E::ChunkTooLarge(_) => {
            format!("corrupt record length near byte {at} of {len} ({e}); {hint}")
        }
        _ => format!("corrupt record near byte {at} of {len} ({e}); {hint}"),
    }
}
