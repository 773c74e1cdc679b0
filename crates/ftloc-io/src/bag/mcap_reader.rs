//! Streaming MCAP reading: the messages of chosen topics in file order,
//! and topic listing from the summary section (or a linear scan when a
//! file has none).
//!
//! MCAP: <https://mcap.dev/spec>. A ROS 2 file has `ros2msg` (or `ros2idl`)
//! schemas named `pkg/msg/Type` and channels with message encoding `cdr`.
//!
//! The `mcap` crate's sans-io [`LinearReader`] walks the top-level records,
//! handing over whole chunk records; ftloc opens the chunks itself (zstd,
//! lz4 or none), with every length checked against the chunk and its CRC
//! verified when the writer stored one, so a corrupt file is an error and
//! never an arithmetic overflow. Memory is bounded by one chunk (about 1 MiB
//! for rosbag2 writers), not the file.

use std::collections::HashMap;
use std::fs::File;
use std::io::{BufReader, ErrorKind, Read, Seek};
use std::path::{Path, PathBuf};

use mcap::records::{Record, op};
use mcap::sans_io::linear_reader::{LinearReadEvent, LinearReader, LinearReaderOptions};
use mcap::sans_io::summary_reader::{SummaryReadEvent, SummaryReader};

use super::error::{BagError, TopicInfo};
use super::message::{MessageMeta, TopicRequest};
use super::msgs::same_type;

/// Bytes of a Message record before its payload: channel id (2), sequence
/// (4), log time (8), publish time (8).
const MESSAGE_HEADER_LEN: usize = 22;

/// Opcode and length of a record.
const OPCODE_LEN_SIZE: usize = 9;

/// Limits on record sizes for a file of `file_len` bytes: a guard against
/// corrupt lengths. A record in the file cannot exceed the file; a
/// decompressed chunk is allowed 64 times the file (at least 64 MiB, at
/// most 4 GiB).
#[derive(Debug, Clone, Copy)]
struct Limits {
    record: usize,
    decompressed_chunk: u64,
}

impl Limits {
    fn for_file(file_len: Option<u64>, decompressed_stream: bool) -> Self {
        const MIN: u64 = 64 << 20;
        const MAX: u64 = 4 << 30;
        let chunk = file_len.map_or(MAX, |n| n.saturating_mul(64).clamp(MIN, MAX));
        let record = match (file_len, decompressed_stream) {
            (Some(n), false) => n.max(1),
            _ => chunk,
        };
        Self {
            record: usize::try_from(record).unwrap_or(usize::MAX),
            decompressed_chunk: chunk,
        }
    }
}

fn mcap_error(path: &Path, e: impl std::fmt::Display) -> BagError {
    BagError::Mcap {
        path: path.to_path_buf(),
        reason: e.to_string(),
    }
}

/// A source of MCAP bytes: a file, or a zstd stream of one.
pub(crate) type ByteSource = Box<dyn Read + Send>;

/// An opened MCAP byte stream.
pub(crate) struct OpenedSource {
    source: ByteSource,
    limits: Limits,
}

/// Opens an MCAP file as a byte source.
pub(crate) fn open_file(path: &Path) -> Result<OpenedSource, BagError> {
    let file = File::open(path).map_err(|e| BagError::io(path, e))?;
    let len = file.metadata().ok().map(|m| m.len());
    Ok(OpenedSource {
        source: Box::new(BufReader::with_capacity(1 << 18, file)),
        limits: Limits::for_file(len, false),
    })
}

/// Opens a zstd-compressed MCAP file (rosbag2 `FILE` compression) as a
/// stream of the decompressed bytes.
pub(crate) fn open_zstd_file(path: &Path) -> Result<OpenedSource, BagError> {
    let file = File::open(path).map_err(|e| BagError::io(path, e))?;
    let len = file.metadata().ok().map(|m| m.len());
    let decoder = zstd::stream::read::Decoder::new(file).map_err(|e| BagError::io(path, e))?;
    Ok(OpenedSource {
        source: Box::new(decoder),
        limits: Limits::for_file(len, true),
    })
}

/// Little-endian reads with bounds checks over a record's bytes.
struct Cursor<'a> {
    data: &'a [u8],
    pos: usize,
}

impl<'a> Cursor<'a> {
    fn bytes(&mut self, n: u64, what: &str) -> Result<&'a [u8], String> {
        let end = usize::try_from(n)
            .ok()
            .and_then(|n| self.pos.checked_add(n))
            .filter(|&end| end <= self.data.len())
            .ok_or_else(|| format!("{what}: {n} bytes at offset {} overrun the record", self.pos))?;
        let out = &self.data[self.pos..end];
        self.pos = end;
        Ok(out)
    }
    fn u32(&mut self, what: &str) -> Result<u32, String> {
        let b = self.bytes(4, what)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }
    fn u64(&mut self, what: &str) -> Result<u64, String> {
        let b = self.bytes(8, what)?;
        let mut a = [0u8; 8];
        a.copy_from_slice(b);
        Ok(u64::from_le_bytes(a))
    }
}

/// Decompresses the chunk record `data` into `out` (checking sizes and CRC).
fn open_chunk(data: &[u8], out: &mut Vec<u8>, limits: Limits) -> Result<(), String> {
    let mut c = Cursor { data, pos: 0 };
    let _start = c.u64("chunk start time")?;
    let _end = c.u64("chunk end time")?;
    let uncompressed_size = c.u64("chunk uncompressed size")?;
    let crc = c.u32("chunk CRC")?;
    let compression_len = c.u32("chunk compression")?;
    let compression = c.bytes(u64::from(compression_len), "chunk compression")?;
    let compressed_size = c.u64("chunk compressed size")?;
    let records = c.bytes(compressed_size, "chunk records")?;
    if uncompressed_size > limits.decompressed_chunk {
        return Err(format!(
            "a chunk claims {uncompressed_size} bytes uncompressed, beyond the {} allowed",
            limits.decompressed_chunk
        ));
    }
    out.clear();
    let bound = uncompressed_size.saturating_add(1);
    let result = match compression {
        b"" => {
            out.extend_from_slice(records);
            Ok(())
        }
        b"zstd" => zstd::stream::read::Decoder::with_buffer(records)
            .and_then(|d| d.take(bound).read_to_end(out))
            .map(|_| ()),
        b"lz4" => lz4::Decoder::new(records)
            .and_then(|d| d.take(bound).read_to_end(out))
            .map(|_| ()),
        other => {
            return Err(format!(
                "chunk compression {:?} is not supported (zstd, lz4 or none)",
                String::from_utf8_lossy(other)
            ));
        }
    };
    result.map_err(|e| format!("a chunk does not decompress: {e}"))?;
    if out.len() as u64 != uncompressed_size {
        return Err(format!(
            "a chunk decompresses to {} bytes, its header says {uncompressed_size}",
            out.len()
        ));
    }
    if crc != 0 {
        let calculated = crc32fast::hash(out);
        if calculated != crc {
            return Err(format!(
                "chunk CRC mismatch (stored {crc:#010x}, computed {calculated:#010x})"
            ));
        }
    }
    Ok(())
}

/// Walks the records of an MCAP stream, those inside chunks included.
struct RecordWalker {
    path: PathBuf,
    source: ByteSource,
    reader: LinearReader,
    limits: Limits,
    chunk: Vec<u8>,
    chunk_pos: usize,
    done: bool,
}

impl RecordWalker {
    fn new(path: &Path, opened: OpenedSource) -> Self {
        let options = LinearReaderOptions::default()
            .with_emit_chunks(true)
            .with_record_length_limit(opened.limits.record);
        Self {
            path: path.to_path_buf(),
            source: opened.source,
            reader: LinearReader::new_with_options(options),
            limits: opened.limits,
            chunk: Vec::new(),
            chunk_pos: 0,
            done: false,
        }
    }

    /// Calls `visit(opcode, body)` on each record in turn until it returns
    /// `Some` (then returns that); `None` at the end of the stream. After an
    /// error, `None`.
    fn walk<T>(
        &mut self,
        mut visit: impl FnMut(u8, &[u8]) -> Result<Option<T>, BagError>,
    ) -> Option<Result<T, BagError>> {
        if self.done {
            return None;
        }
        let result = self.walk_inner(&mut visit);
        if !matches!(result, Some(Ok(_))) {
            self.done = true;
        }
        result
    }

    fn walk_inner<T>(
        &mut self,
        visit: &mut impl FnMut(u8, &[u8]) -> Result<Option<T>, BagError>,
    ) -> Option<Result<T, BagError>> {
        loop {
            // Records of the open chunk first.
            if self.chunk_pos < self.chunk.len() {
                let rest = &self.chunk[self.chunk_pos..];
                let Some((head, body)) = rest.split_first_chunk::<OPCODE_LEN_SIZE>() else {
                    return Some(Err(mcap_error(&self.path, "a record header overruns its chunk")));
                };
                let mut len = [0u8; 8];
                len.copy_from_slice(&head[1..]);
                let len = u64::from_le_bytes(len);
                let Some(body) = usize::try_from(len).ok().and_then(|n| body.get(..n)) else {
                    return Some(Err(mcap_error(
                        &self.path,
                        format!("a record of {len} bytes overruns its chunk"),
                    )));
                };
                self.chunk_pos += OPCODE_LEN_SIZE + body.len();
                match visit(head[0], body) {
                    Ok(Some(t)) => return Some(Ok(t)),
                    Ok(None) => continue,
                    Err(e) => return Some(Err(e)),
                }
            }
            let event = match self.reader.next_event()? {
                Ok(event) => event,
                Err(e) => return Some(Err(mcap_error(&self.path, e))),
            };
            match event {
                LinearReadEvent::ReadRequest(need) => {
                    let buf = self.reader.insert(need);
                    let read = loop {
                        match self.source.read(buf) {
                            Ok(n) => break n,
                            Err(e) if e.kind() == ErrorKind::Interrupted => continue,
                            Err(e) => return Some(Err(BagError::io(&self.path, e))),
                        }
                    };
                    self.reader.notify_read(read);
                }
                LinearReadEvent::Record { opcode, data } => {
                    if opcode == op::CHUNK {
                        self.chunk_pos = 0;
                        if let Err(e) = open_chunk(data, &mut self.chunk, self.limits) {
                            self.chunk.clear();
                            return Some(Err(mcap_error(&self.path, e)));
                        }
                        continue;
                    }
                    match visit(opcode, data) {
                        Ok(Some(t)) => return Some(Ok(t)),
                        Ok(None) => {}
                        Err(e) => return Some(Err(e)),
                    }
                }
            }
        }
    }
}

/// The schema names and channels seen so far, and which channels are read.
struct ChannelTable {
    path: PathBuf,
    requests: Vec<TopicRequest>,
    schema_names: HashMap<u16, String>,
    /// Per channel id: 0 not seen, 1 seen and not read, 2 read.
    channel_state: Vec<u8>,
}

const CHANNEL_UNSEEN: u8 = 0;
const CHANNEL_SKIPPED: u8 = 1;
const CHANNEL_READ: u8 = 2;

impl ChannelTable {
    /// Registers a channel record, after checking type and encoding of a
    /// requested one.
    fn on_channel(&mut self, channel: mcap::records::Channel) -> Result<(), BagError> {
        let request = self.requests.iter().find(|r| r.topic == channel.topic);
        let wanted = request.is_some();
        if let Some(request) = request {
            // A channel without schema (schema id 0) has its type from metadata.yaml, checked there.
            let type_name = self.schema_names.get(&channel.schema_id).cloned().unwrap_or_default();
            if !type_name.is_empty() && !request.type_names.iter().any(|t| same_type(&type_name, t)) {
                return Err(BagError::WrongType {
                    path: self.path.clone(),
                    topic: channel.topic,
                    found: type_name,
                    expected: request.type_names.join(" or "),
                });
            }
            if channel.message_encoding != "cdr" {
                return Err(BagError::WrongEncoding {
                    path: self.path.clone(),
                    topic: channel.topic,
                    found: channel.message_encoding,
                });
            }
        }
        let id = usize::from(channel.id);
        if self.channel_state.len() <= id {
            self.channel_state.resize(id + 1, CHANNEL_UNSEEN);
        }
        self.channel_state[id] = if wanted { CHANNEL_READ } else { CHANNEL_SKIPPED };
        Ok(())
    }

    /// Handles one record: a requested message is copied into `out`.
    fn on_record(&mut self, opcode: u8, data: &[u8], out: &mut Vec<u8>) -> Result<Option<MessageMeta>, BagError> {
        match opcode {
            op::MESSAGE => {
                let Some(header) = data.first_chunk::<MESSAGE_HEADER_LEN>() else {
                    return Err(mcap_error(&self.path, "a message record shorter than its header"));
                };
                let channel_id = u16::from_le_bytes([header[0], header[1]]);
                match self.channel_state.get(usize::from(channel_id)).copied() {
                    Some(CHANNEL_READ) => {}
                    Some(CHANNEL_SKIPPED) => return Ok(None),
                    _ => {
                        return Err(mcap_error(
                            &self.path,
                            format!("a message on channel {channel_id}, which has no channel record before it"),
                        ));
                    }
                }
                let mut log_time = [0u8; 8];
                log_time.copy_from_slice(&header[6..14]);
                out.clear();
                out.extend_from_slice(&data[MESSAGE_HEADER_LEN..]);
                Ok(Some(MessageMeta {
                    log_time_ns: u64::from_le_bytes(log_time),
                }))
            }
            op::SCHEMA | op::CHANNEL => {
                let parsed = match mcap::parse_record(opcode, data) {
                    Ok(Record::Schema { header, .. }) => Ok(Some((header.id, header.name))),
                    Ok(Record::Channel(channel)) => Err(Some(channel)),
                    Ok(_) => Ok(None),
                    Err(e) => return Err(mcap_error(&self.path, e)),
                };
                match parsed {
                    Ok(Some((id, name))) => {
                        self.schema_names.insert(id, name);
                    }
                    Err(Some(channel)) => self.on_channel(channel)?,
                    _ => {}
                }
                Ok(None)
            }
            _ => Ok(None),
        }
    }
}

/// The messages of the requested topics in one MCAP stream, in file order.
pub(crate) struct McapMessages {
    walker: RecordWalker,
    table: ChannelTable,
}

impl McapMessages {
    /// Reads the MCAP bytes of `path` for the `requests`.
    pub(crate) fn new(path: &Path, opened: OpenedSource, requests: Vec<TopicRequest>) -> Self {
        Self {
            walker: RecordWalker::new(path, opened),
            table: ChannelTable {
                path: path.to_path_buf(),
                requests,
                schema_names: HashMap::new(),
                channel_state: Vec::new(),
            },
        }
    }

    /// The next message of a requested topic, its payload copied into `out`;
    /// `None` at the end of the file.
    pub(crate) fn next_into(&mut self, out: &mut Vec<u8>) -> Option<Result<MessageMeta, BagError>> {
        let table = &mut self.table;
        self.walker.walk(|opcode, data| table.on_record(opcode, data, out))
    }
}

/// The topics of an MCAP file with their message counts: from the summary
/// section (channels, schemas and statistics) when the file has one,
/// otherwise by reading the whole file.
pub(crate) fn list_topics(path: &Path) -> Result<Vec<TopicInfo>, BagError> {
    if let Some(topics) = topics_from_summary(path)? {
        return Ok(topics);
    }
    topics_by_scan(path, open_file(path)?)
}

/// Topics of a zstd-compressed MCAP file (always by a scan).
pub(crate) fn list_topics_zstd(path: &Path) -> Result<Vec<TopicInfo>, BagError> {
    topics_by_scan(path, open_zstd_file(path)?)
}

fn topics_from_summary(path: &Path) -> Result<Option<Vec<TopicInfo>>, BagError> {
    let mut file = File::open(path).map_err(|e| BagError::io(path, e))?;
    let mut reader = SummaryReader::new();
    while let Some(event) = reader.next_event() {
        let event = match event {
            Ok(event) => event,
            // No usable summary (a truncated recording, or an old writer): fall back to a scan,
            // which reports the damage itself if the data section is bad too.
            Err(_) => return Ok(None),
        };
        match event {
            SummaryReadEvent::ReadRequest(need) => {
                let read = file.read(reader.insert(need)).map_err(|e| BagError::io(path, e))?;
                reader.notify_read(read);
            }
            SummaryReadEvent::SeekRequest(to) => {
                // A file shorter than the footer cannot be seeked to it
                // (EINVAL): no summary; the scan reports what is wrong.
                let Ok(pos) = file.seek(to) else {
                    return Ok(None);
                };
                reader.notify_seeked(pos);
            }
        }
    }
    let Some(summary) = reader.finish() else {
        return Ok(None);
    };
    let Some(stats) = summary.stats.as_ref() else {
        return Ok(None);
    };
    let mut channels: Vec<_> = summary.channels.values().collect();
    channels.sort_by_key(|c| c.id);
    let mut topics: Vec<TopicInfo> = Vec::new();
    for channel in channels {
        let count = stats.channel_message_counts.get(&channel.id).copied().unwrap_or(0);
        let type_name = channel.schema.as_ref().map(|s| s.name.clone()).unwrap_or_default();
        merge_topic(&mut topics, &channel.topic, &type_name, count);
    }
    Ok(Some(topics))
}

/// Adds `count` messages of `topic` (several channels may share a topic).
fn merge_topic(topics: &mut Vec<TopicInfo>, topic: &str, type_name: &str, count: u64) {
    match topics.iter_mut().find(|t| t.name == topic && t.type_name == type_name) {
        Some(t) => t.message_count += count,
        None => topics.push(TopicInfo {
            name: topic.to_string(),
            type_name: type_name.to_string(),
            message_count: count,
        }),
    }
}

fn topics_by_scan(path: &Path, opened: OpenedSource) -> Result<Vec<TopicInfo>, BagError> {
    let mut walker = RecordWalker::new(path, opened);
    let mut schema_names: HashMap<u16, String> = HashMap::new();
    let mut channels: Vec<(u16, String, String)> = Vec::new();
    let mut counts: HashMap<u16, u64> = HashMap::new();
    let visit = |opcode: u8, data: &[u8]| -> Result<Option<()>, BagError> {
        match opcode {
            op::MESSAGE => {
                let id = data
                    .first_chunk::<2>()
                    .map(|b| u16::from_le_bytes(*b))
                    .ok_or_else(|| mcap_error(path, "a message record shorter than its header"))?;
                *counts.entry(id).or_insert(0) += 1;
            }
            op::SCHEMA | op::CHANNEL => match mcap::parse_record(opcode, data).map_err(|e| mcap_error(path, e))? {
                Record::Schema { header, .. } => {
                    schema_names.insert(header.id, header.name);
                }
                Record::Channel(c) if !channels.iter().any(|(id, _, _)| *id == c.id) => {
                    let type_name = schema_names.get(&c.schema_id).cloned().unwrap_or_default();
                    channels.push((c.id, c.topic, type_name));
                }
                _ => {}
            },
            _ => {}
        }
        Ok(None)
    };
    if let Some(Err(e)) = walker.walk(visit) {
        return Err(e);
    }
    let mut topics = Vec::new();
    for (id, topic, type_name) in &channels {
        merge_topic(&mut topics, topic, type_name, counts.get(id).copied().unwrap_or(0));
    }
    Ok(topics)
}
