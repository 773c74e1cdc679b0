//! What a bag is on disk (a rosbag2 folder, a lone `.mcap` or `.db3` file)
//! and the stream of its messages on chosen topics, file after file.

use std::path::{Path, PathBuf};

use super::error::{BagError, TopicInfo, TopicList};
use super::mcap_reader::{self, McapMessages};
use super::message::{MessageMeta, RawMessage, TopicRequest};
use super::metadata::{BagMetadata, FileCompression, METADATA_FILE};
use super::msgs::same_type;
use super::sqlite_reader::{self, SqliteMessages};

/// A storage backend.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum StorageKind {
    /// MCAP files.
    Mcap,
    /// SQLite3 `.db3` files.
    Sqlite,
}

/// A bag on disk.
#[derive(Debug, Clone)]
pub(crate) struct BagStorage {
    /// The path the user gave.
    pub path: PathBuf,
    /// The storage plugin.
    pub kind: StorageKind,
    /// The data files in order.
    pub files: Vec<PathBuf>,
    /// rosbag2 compression of the files or messages.
    pub compression: FileCompression,
    /// Topics from `metadata.yaml`, when the bag is a folder.
    pub metadata_topics: Option<Vec<(TopicInfo, String)>>,
}

fn has_extension(path: &Path, ext: &str) -> bool {
    path.extension().is_some_and(|e| e.eq_ignore_ascii_case(ext))
}

/// The storage of a data file from its name (`x.mcap`, `x.db3`, or either
/// with `.zstd` appended).
fn kind_of_file(path: &Path) -> Option<(StorageKind, bool)> {
    let (inner, zstd) = if has_extension(path, "zstd") {
        (path.file_stem().map(Path::new)?, true)
    } else {
        (path, false)
    };
    if has_extension(inner, "mcap") {
        Some((StorageKind::Mcap, zstd))
    } else if has_extension(inner, "db3") {
        Some((StorageKind::Sqlite, zstd))
    } else {
        None
    }
}

impl BagStorage {
    /// Recognizes the bag at `path`.
    pub(crate) fn open(path: &Path) -> Result<Self, BagError> {
        if path.is_dir() {
            let metadata_path = path.join(METADATA_FILE);
            if !metadata_path.is_file() {
                return Err(BagError::folder_without_metadata(path));
            }
            let meta = BagMetadata::read(path)?;
            let kind = match meta.storage_identifier.as_str() {
                "mcap" => StorageKind::Mcap,
                "sqlite3" => StorageKind::Sqlite,
                other => match meta.files.first().and_then(|f| kind_of_file(f)) {
                    Some((kind, _)) if other.is_empty() => kind,
                    _ => {
                        return Err(BagError::Unsupported {
                            path: metadata_path,
                            what: format!(
                                "storage {other:?} is not supported (only mcap and sqlite3); convert the bag with `ros2 bag convert`"
                            ),
                        });
                    }
                },
            };
            for file in &meta.files {
                if !file.is_file() {
                    return Err(BagError::Metadata {
                        path: metadata_path,
                        reason: format!("lists data file {} which does not exist", file.display()),
                    });
                }
            }
            let topics = meta
                .topics
                .into_iter()
                .map(|t| (t.info, t.serialization_format))
                .collect();
            return Ok(Self {
                path: path.to_path_buf(),
                kind,
                files: meta.files,
                compression: meta.compression,
                metadata_topics: Some(topics),
            });
        }
        let Some((kind, zstd)) = kind_of_file(path) else {
            return Err(BagError::NotABag {
                path: path.to_path_buf(),
                reason: "expected a rosbag2 folder (with metadata.yaml), a .mcap or a .db3 file".into(),
            });
        };
        if !path.is_file() {
            return Err(BagError::io(
                path,
                std::io::Error::new(std::io::ErrorKind::NotFound, "no such file"),
            ));
        }
        Ok(Self {
            path: path.to_path_buf(),
            kind,
            files: vec![path.to_path_buf()],
            compression: if zstd {
                FileCompression::ZstdFile
            } else {
                FileCompression::None
            },
            metadata_topics: None,
        })
    }

    /// The topics, with their serialization format: from `metadata.yaml`
    /// for a folder, else from the file.
    pub(crate) fn topics(&self) -> Result<Vec<(TopicInfo, String)>, BagError> {
        if let Some(topics) = &self.metadata_topics {
            return Ok(topics.clone());
        }
        let mut all: Vec<(TopicInfo, String)> = Vec::new();
        for file in &self.files {
            let topics = match (self.kind, self.compression) {
                (StorageKind::Mcap, FileCompression::ZstdFile) => with_cdr(mcap_reader::list_topics_zstd(file)?),
                (StorageKind::Mcap, _) => with_cdr(mcap_reader::list_topics(file)?),
                (StorageKind::Sqlite, FileCompression::ZstdFile) => {
                    let temp = TempDb::decompress(file)?;
                    sqlite_reader::list_topics(&temp.path)?
                }
                (StorageKind::Sqlite, _) => sqlite_reader::list_topics(file)?,
            };
            for (info, format) in topics {
                match all
                    .iter_mut()
                    .find(|(t, _)| t.name == info.name && t.type_name == info.type_name)
                {
                    Some((t, _)) => t.message_count += info.message_count,
                    None => all.push((info, format)),
                }
            }
        }
        Ok(all)
    }

    /// The topic `name` of `topics` (this bag's, from [`Self::topics`]): it
    /// must exist, have one of the `accepted` types, be CDR and have messages.
    pub(crate) fn find_topic(
        &self,
        topics: &[(TopicInfo, String)],
        name: &str,
        accepted: &[&str],
    ) -> Result<TopicInfo, BagError> {
        let all = || TopicList(topics.iter().map(|(t, _)| t.clone()).collect());
        let matching: Vec<&(TopicInfo, String)> = topics.iter().filter(|(t, _)| t.name == name).collect();
        let Some((first, _)) = matching.first() else {
            return Err(BagError::TopicNotFound {
                path: self.path.clone(),
                topic: name.to_string(),
                topics: all(),
            });
        };
        let Some((info, format)) = matching
            .iter()
            .find(|(t, _)| accepted.iter().any(|a| same_type(&t.type_name, a)))
        else {
            return Err(BagError::WrongType {
                path: self.path.clone(),
                topic: name.to_string(),
                found: first.type_name.clone(),
                expected: accepted.join(" or "),
            });
        };
        if format != "cdr" {
            return Err(BagError::WrongEncoding {
                path: self.path.clone(),
                topic: name.to_string(),
                found: format.clone(),
            });
        }
        if info.message_count == 0 {
            return Err(BagError::EmptyTopic {
                path: self.path.clone(),
                topic: name.to_string(),
            });
        }
        Ok(info.clone())
    }

    /// A stream of the messages of `requests`, file after file.
    pub(crate) fn messages(&self, requests: Vec<TopicRequest>) -> MessageStream {
        MessageStream {
            storage: self.clone(),
            requests,
            next_file: 0,
            current: None,
            current_file: PathBuf::new(),
            buf: Vec::new(),
            failed: false,
        }
    }
}

fn with_cdr(topics: Vec<TopicInfo>) -> Vec<(TopicInfo, String)> {
    // MCAP channels carry their encoding; it is checked when the channel is read.
    topics.into_iter().map(|t| (t, "cdr".to_string())).collect()
}

/// A decompressed copy of a zstd-compressed `.db3` (SQLite needs a file),
/// removed when dropped.
pub(crate) struct TempDb {
    /// The decompressed database.
    pub path: PathBuf,
}

impl TempDb {
    fn decompress(source: &Path) -> Result<Self, BagError> {
        use std::sync::atomic::{AtomicU64, Ordering};
        static COUNTER: AtomicU64 = AtomicU64::new(0);
        let n = COUNTER.fetch_add(1, Ordering::Relaxed);
        let path = std::env::temp_dir().join(format!("ftloc-bag-{}-{n}.db3", std::process::id()));
        let temp = Self { path };
        let input = std::fs::File::open(source).map_err(|e| BagError::io(source, e))?;
        let mut output = std::fs::File::create(&temp.path).map_err(|e| BagError::io(&temp.path, e))?;
        zstd::stream::copy_decode(input, &mut output).map_err(|e| BagError::Unsupported {
            path: source.to_path_buf(),
            what: format!("the zstd-compressed database does not decompress: {e}"),
        })?;
        Ok(temp)
    }
}

impl Drop for TempDb {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.path);
    }
}

enum FileReader {
    Mcap(Box<McapMessages>),
    Sqlite {
        reader: SqliteMessages,
        /// Kept alive (and removed on drop) while `reader` reads it.
        _temp: Option<TempDb>,
    },
}

impl FileReader {
    fn next_into(&mut self, out: &mut Vec<u8>) -> Option<Result<MessageMeta, BagError>> {
        match self {
            FileReader::Mcap(r) => r.next_into(out),
            FileReader::Sqlite { reader, .. } => reader.next_into(out),
        }
    }
}

/// The messages of the requested topics over all files of a bag, in file
/// order (and, within a file, storage order).
pub(crate) struct MessageStream {
    storage: BagStorage,
    requests: Vec<TopicRequest>,
    next_file: usize,
    current: Option<FileReader>,
    current_file: PathBuf,
    buf: Vec<u8>,
    failed: bool,
}

impl MessageStream {
    /// The requests this stream serves.
    pub(crate) fn requests(&self) -> &[TopicRequest] {
        &self.requests
    }

    /// The bag.
    pub(crate) fn storage(&self) -> &BagStorage {
        &self.storage
    }

    fn open_file(&self, file: &Path) -> Result<FileReader, BagError> {
        let zstd = self.storage.compression == FileCompression::ZstdFile;
        Ok(match self.storage.kind {
            StorageKind::Mcap => {
                let opened = if zstd {
                    mcap_reader::open_zstd_file(file)?
                } else {
                    mcap_reader::open_file(file)?
                };
                FileReader::Mcap(Box::new(McapMessages::new(file, opened, self.requests.clone())))
            }
            StorageKind::Sqlite => {
                if zstd {
                    let temp = TempDb::decompress(file)?;
                    FileReader::Sqlite {
                        reader: SqliteMessages::open(&temp.path, &self.requests)?,
                        _temp: Some(temp),
                    }
                } else {
                    FileReader::Sqlite {
                        reader: SqliteMessages::open(file, &self.requests)?,
                        _temp: None,
                    }
                }
            }
        })
    }

    /// The next message; after an error, `None`.
    pub(crate) fn next_message(&mut self) -> Option<Result<RawMessage<'_>, BagError>> {
        if self.failed {
            return None;
        }
        loop {
            let Some(reader) = self.current.as_mut() else {
                let file = self.storage.files.get(self.next_file)?.clone();
                self.next_file += 1;
                match self.open_file(&file) {
                    Ok(reader) => {
                        self.current = Some(reader);
                        self.current_file = file;
                    }
                    Err(e) => {
                        self.failed = true;
                        return Some(Err(e));
                    }
                }
                continue;
            };
            match reader.next_into(&mut self.buf) {
                Some(Ok(meta)) => {
                    return Some(Ok(RawMessage {
                        meta,
                        data: &self.buf,
                        file: &self.current_file,
                    }));
                }
                Some(Err(e)) => {
                    self.failed = true;
                    return Some(Err(e));
                }
                None => self.current = None,
            }
        }
    }
}
