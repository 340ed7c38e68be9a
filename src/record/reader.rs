//! Reading a recording back: channels, counts, metadata and damage, without panicking
//! on truncated or corrupt files.

use super::format::{HEADER_METADATA, MESH_ATTACHMENT_PREFIX, SUMMARY_METADATA, URDF_ATTACHMENT};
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
    let SummaryCheck { summary, damage: summary_damage, .. } = check_summary(&bytes);
    let complete = summary.is_some();
    let mut damage = summary_damage;
    let mut topics: BTreeMap<u16, usize> = BTreeMap::new(); // MCAP channel id → index in `channels`
    let mut schemas: BTreeMap<u16, String> = BTreeMap::new();
    let mut channels: Vec<ChannelInfo> = Vec::new();
    // A closed file lists every channel in its summary, so a channel defined in a chunk
    // that cannot be read still counts its messages in the chunks that can.
    for c in summary.as_ref().map(summary_channels).unwrap_or_default() {
        topics.insert(c.id, channels.len());
        channels.push(ChannelInfo {
            topic: c.topic.clone(),
            schema: c.schema.as_ref().map(|s| s.name.clone()).unwrap_or_default(),
            encoding: c.message_encoding.clone(),
            messages: 0,
        });
    }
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

/// The channels a summary lists, by id (the order a writer first used them in).
pub(super) fn summary_channels(summary: &mcap::Summary) -> Vec<&mcap::Channel<'static>> {
    let mut channels: Vec<_> = summary.channels.values().map(|c| &**c).collect();
    channels.sort_by_key(|c| c.id);
    channels
}

/// The bytes of an MCAP file; an error for a missing file or one without the MCAP magic.
pub(super) fn read_mcap(path: &Path) -> Result<Vec<u8>> {
    let file = bag_file(path);
    let path = file.as_deref().unwrap_or(path);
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

/// The MCAP file of the rosbag2 directory `dir` (the first file `metadata.yaml` lists
/// under `relative_file_paths`), or `None` if `dir` is not a bag directory: so every
/// reader (`inspect`, `replay`, `plot`) takes a bag as it takes a recording.
pub(crate) fn bag_file(dir: &Path) -> Option<PathBuf> {
    let yaml = std::fs::read_to_string(dir.join("metadata.yaml")).ok()?;
    let mut lines = yaml.lines().skip_while(|l| l.trim() != "relative_file_paths:");
    let first = lines.nth(1)?.trim().strip_prefix("- ")?;
    Some(dir.join(first.trim()))
}

/// What [`read_topics`] finds.
pub(crate) struct TopicData {
    /// Per topic asked for, in that order: (log time in ns, payload), in file order.
    pub messages: Vec<Vec<(u64, Vec<u8>)>>,
    /// The robot's URDF attachment, if the file has it.
    pub urdf: Option<Vec<u8>>,
    /// The robot's mesh attachments: (name without [`MESH_ATTACHMENT_PREFIX`], bytes).
    pub meshes: Vec<(String, Vec<u8>)>,
}

/// The messages of `topics` and the URDF attachment, in one pass over the file. Reads
/// up to the first damaged record and says in the error what was damaged.
pub(crate) fn read_topics(path: &Path, topics: &[&str]) -> Result<TopicData> {
    let bytes = read_mcap(path)?;
    let mut slot: BTreeMap<u16, usize> = BTreeMap::new(); // MCAP channel id → index in `topics`
    let mut messages = vec![Vec::new(); topics.len()];
    let mut urdf = None;
    let mut meshes = Vec::new();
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
        Record::Attachment { header, data, .. } if header.name.starts_with(MESH_ATTACHMENT_PREFIX) => {
            meshes.push((header.name[MESH_ATTACHMENT_PREFIX.len()..].to_string(), data.into_owned()));
        }
        _ => {}
    });
    if let Err(d) = read {
        let read: usize = messages.iter().map(Vec::len).sum();
        return Err(Error::Recording {
            path: path.to_path_buf(),
            why: format!("damaged after {read} messages on {}: {d}", topics.join(", ")),
        });
    }
    Ok(TopicData { messages, urdf, meshes })
}

/// A file's summary section as far as it can be trusted.
pub(super) struct SummaryCheck {
    /// The summary, if the file has one that passes its CRC.
    pub summary: Option<mcap::Summary>,
    /// What is wrong with the summary section, if its CRC fails.
    pub damage: Option<String>,
    /// Where the data section ends, when the summary is damaged and a DataEnd record
    /// confirms the footer's offset (what `recover` reads up to).
    pub data_end: Option<usize>,
}

/// The summary of `bytes` if it passes its CRC; otherwise none, with the damage.
pub(super) fn check_summary(bytes: &[u8]) -> SummaryCheck {
    match summary_crc_damage(bytes) {
        Some((data_end, why)) => SummaryCheck { summary: None, damage: Some(why), data_end },
        None => SummaryCheck { summary: mcap::Summary::read(bytes).ok().flatten(), damage: None, data_end: None },
    }
}

/// Where the summary section's bytes no longer match the CRC the footer keeps for them:
/// where the data section ends (when a DataEnd record confirms it) and what is wrong (`None` for a file without a footer or
/// whose writer stored no CRC): the MCAP
/// summary CRC covers the section up to and including the footer's
/// `summary_offset_start`. A flipped byte in a summary Schema record parses, so only
/// the CRC shows it.
fn summary_crc_damage(bytes: &[u8]) -> Option<(Option<usize>, String)> {
    // Footer: opcode, u64 length (20), summary_start u64, summary_offset_start u64,
    // summary_crc u32; then the closing magic.
    let footer = bytes.len().checked_sub(mcap::MAGIC.len() + 29)?;
    if bytes[footer] != mcap::records::op::FOOTER {
        return None;
    }
    let u64_at = |i: usize| bytes.get(i..i + 8).and_then(|b| b.try_into().ok()).map(u64::from_le_bytes);
    let start = usize::try_from(u64_at(footer + 9)?).ok()?;
    let saved = u32::from_le_bytes(bytes.get(footer + 25..footer + 29)?.try_into().ok()?);
    if saved == 0 || start == 0 || start > footer {
        return None;
    }
    let computed = crc32fast::hash(&bytes[start..footer + 25]);
    (computed != saved).then(|| {
        let why = format!(
            "corrupt summary section at bytes {start}–{} of {}: its CRC is {computed:#010x}, the footer says {saved:#010x}; the data before it is readable (`reachlab recover` rewrites it)",
            footer + 29,
            bytes.len()
        );
        // The footer's summary_start is not covered by the CRC: trust it as the end of
        // the data section only where a DataEnd record (opcode, length 4, CRC) ends there.
        let data_end = start.checked_sub(13).filter(|&d| {
            bytes[d] == mcap::records::op::DATA_END && u64_at(d + 1) == Some(4)
        });
        (data_end.map(|_| start), why)
    })
}

/// Largest record (or decompressed chunk) the reader accepts: a corrupt length field
/// must not make it allocate without bound.
const RECORD_LIMIT: usize = 256 << 20;

/// Calls `f` on every readable record in file order, chunks decompressed. A chunk whose
/// contents are corrupt (its CRC, its compressed bytes or the name of its compression)
/// but whose length field is intact is
/// skipped, and reading goes on with the record after it. At a corrupt length field,
/// reading goes on at the next whole chunk that checks out (its CRC and compression),
/// if there is one. Reading stops at the end or at damage it cannot step over (a
/// truncated last record). Returns what was damaged and where, every skipped span
/// included.
pub(super) fn for_each_record(bytes: &[u8], mut f: impl FnMut(Record)) -> std::result::Result<(), String> {
    let mut skipped: Vec<String> = Vec::new();
    let report = |skipped: &[String], last: Option<String>| {
        let all: Vec<&str> = skipped.iter().map(String::as_str).chain(last.as_deref()).collect();
        if all.is_empty() { Ok(()) } else { Err(all.join("; ")) }
    };
    let mut at = mcap::MAGIC.len();
    if bytes.len() < at || bytes[..at] != *mcap::MAGIC {
        return Err("not an MCAP file (it does not start with the MCAP magic)".into());
    }
    while at < bytes.len() {
        let rest = &bytes[at..];
        let Some(end) = framed_end(rest) else {
            if let Some(next) = next_chunk(bytes, at + 1) {
                skipped.push(format!(
                    "corrupt record length at byte {at} of {}: skipped bytes {at}–{next}, up to the next whole chunk; the records after it were read",
                    bytes.len()
                ));
                at = next;
                continue;
            }
            // Truncated, or a corrupt length with no whole chunk after it. The reader
            // says which, and where.
            let last = read_records(rest, &mut f).err().map(|(e, n)| describe_damage(&e, at + n, bytes.len()));
            return report(&skipped, last);
        };
        match read_records(&rest[..end], &mut f) {
            Ok(()) => {}
            Err((e, _)) if rest[0] == mcap::records::op::CHUNK && chunk_contents_damaged(&e) => {
                // A chunk starts with the log times of its first and last message.
                let time = |i: usize| {
                    rest.get(i..i + 8)
                        .map_or(f64::NAN, |t| u64::from_le_bytes(t.try_into().unwrap_or_default()) as f64 * 1e-9)
                };
                skipped.push(format!(
                    "corrupt chunk at bytes {at}–{} of {} ({e}): skipped it, with its messages from t = {:.3} to {:.3} s; the records after it were read",
                    at + end,
                    bytes.len(),
                    time(9),
                    time(17)
                ))
            }
            Err((e, n)) => return report(&skipped, Some(describe_damage(&e, at + n, bytes.len()))),
        }
        if rest[0] == mcap::records::op::FOOTER {
            break;
        }
        at += end;
    }
    report(&skipped, None)
}

/// Where the top-level record at the start of `rest` ends: every record is an opcode
/// byte, a u64 length and that many bytes. None if that length runs past the end of
/// `rest` or over [`RECORD_LIMIT`] (a truncated record or a corrupt length).
fn framed_end(rest: &[u8]) -> Option<usize> {
    let length = u64::from_le_bytes(rest.get(1..9)?.try_into().ok()?);
    let end = usize::try_from(length).ok()?.checked_add(9)?;
    (end <= rest.len() && end - 9 <= RECORD_LIMIT).then_some(end)
}

/// The offset of the first whole chunk at or after `from` that reads without error (its
/// CRC and compression check out), for going on after a corrupt length field.
fn next_chunk(bytes: &[u8], from: usize) -> Option<usize> {
    (from..bytes.len()).filter(|&k| bytes[k] == mcap::records::op::CHUNK).find(|&k| {
        let rest = &bytes[k..];
        framed_end(rest).is_some_and(|end| read_records(&rest[..end], &mut |_| {}).is_ok())
    })
}

/// Whether `e` is damage inside a chunk's payload (the chunk's length field is not at fault).
fn chunk_contents_damaged(e: &mcap::McapError) -> bool {
    use mcap::McapError as E;
    matches!(
        e,
        E::BadChunkCrc { .. }
            | E::DecompressionError(_)
            | E::UnsupportedCompression(_)
            | E::UnexpectedEoc
            | E::ChunkTooLarge(_)
    )
}

/// Reads the records in `records` (whole top-level records, or the rest of a file), calling
/// `f` on each; on damage, the error and how many of its bytes had been read.
fn read_records(records: &[u8], f: &mut impl FnMut(Record)) -> std::result::Result<(), (mcap::McapError, usize)> {
    let options = mcap::sans_io::LinearReaderOptions::default()
        .with_skip_end_magic(true)
        .with_prevalidate_chunk_crcs(true)
        .with_record_length_limit(RECORD_LIMIT);
    let mut reader = mcap::sans_io::LinearReader::new_with_options(options);
    // The reader expects the magic first; `records` comes after it.
    let mut magic: &[u8] = mcap::MAGIC;
    let mut rest = records;
    let mut read = || -> std::result::Result<(), mcap::McapError> {
        while let Some(event) = reader.next_event() {
            match event? {
                mcap::sans_io::LinearReadEvent::ReadRequest(need) => {
                    let source = if magic.is_empty() { &mut rest } else { &mut magic };
                    let n = need.min(source.len());
                    reader.insert(n).copy_from_slice(&source[..n]);
                    reader.notify_read(n);
                    *source = &source[n..];
                }
                mcap::sans_io::LinearReadEvent::Record { data, opcode } => f(mcap::parse_record(opcode, data)?),
            }
        }
        Ok(())
    };
    read().map_err(|e| (e, records.len() - rest.len()))
}

/// What a reading error means for the user, with the byte where reading stopped.
fn describe_damage(e: &mcap::McapError, at: usize, len: usize) -> String {
    use mcap::McapError as E;
    let hint = "records before it are readable (`reachlab recover` rewrites them as a valid file)";
    match e {
        E::UnexpectedEof | E::UnexpectedEoc => {
            format!("truncated: the file ({len} bytes) ends inside a record; {hint}")
        }
        E::BadChunkCrc { .. }
        | E::DecompressionError(_)
        | E::UnsupportedCompression(_)
        | E::BadAttachmentCrc { .. } => {
            format!("corrupt chunk or attachment near byte {at} of {len} ({e}); {hint}")
        }
        E::RecordTooLarge { .. } | E::ChunkTooLarge(_) => {
            format!("corrupt record length near byte {at} of {len} ({e}); {hint}")
        }
        _ => format!("corrupt record near byte {at} of {len} ({e}); {hint}"),
    }
}
