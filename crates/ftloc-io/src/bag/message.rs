//! The records the storage readers and their users share: which topic to
//! read ([`TopicRequest`]), when a message was recorded ([`MessageMeta`]),
//! one message as stored ([`RawMessage`]). A leaf of `bag/`, so that the
//! readers (`mcap_reader`, `sqlite_reader`) and `storage`, which picks one,
//! do not import each other.

use std::path::Path;

/// A topic to read, and the types it may have.
#[derive(Debug, Clone)]
pub(crate) struct TopicRequest {
    /// The topic name.
    pub topic: String,
    /// Accepted types (`pkg/msg/Type`).
    pub type_names: &'static [&'static str],
}

/// When a message (of one of the requested topics) was recorded.
#[derive(Debug, Clone, Copy)]
pub(crate) struct MessageMeta {
    /// Recording (log) time, ns since the epoch.
    pub log_time_ns: u64,
}

/// One message of a requested topic.
#[derive(Debug, Clone, Copy)]
pub(crate) struct RawMessage<'a> {
    /// Its recording time.
    pub meta: MessageMeta,
    /// The bytes as stored (still zstd-compressed under rosbag2 `MESSAGE` compression).
    pub data: &'a [u8],
    /// The data file holding it.
    pub file: &'a Path,
}
