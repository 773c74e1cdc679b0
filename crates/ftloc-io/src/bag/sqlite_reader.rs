//! The SQLite3 storage of rosbag2 (`.db3`, the default up to Humble):
//! tables `topics(id, name, type, serialization_format, ...)` and
//! `messages(id, topic_id, timestamp, data)`, with `timestamp` the recording
//! time in nanoseconds and `data` the CDR bytes.
//!
//! Messages are read in pages of [`PAGE_ROWS`] rows in `id` (insertion, so
//! recording) order, by keyset pagination on the primary key: memory stays
//! bounded by one page whatever the size of the bag.

use std::path::{Path, PathBuf};

use rusqlite::{Connection, OpenFlags};

use super::error::{BagError, TopicInfo};
use super::message::{MessageMeta, TopicRequest};
use super::msgs::same_type;

/// Rows fetched per query.
pub const PAGE_ROWS: usize = 4096;

fn sqlite_error(path: &Path, e: impl std::fmt::Display) -> BagError {
    BagError::Sqlite {
        path: path.to_path_buf(),
        reason: e.to_string(),
    }
}

fn open_read_only(path: &Path) -> Result<Connection, BagError> {
    let flags = OpenFlags::SQLITE_OPEN_READ_ONLY | OpenFlags::SQLITE_OPEN_NO_MUTEX;
    let conn = Connection::open_with_flags(path, flags).map_err(|e| sqlite_error(path, e))?;
    // A bag is not a database that changes: reading it must not wait on a lock.
    conn.busy_timeout(std::time::Duration::from_millis(100))
        .map_err(|e| sqlite_error(path, e))?;
    Ok(conn)
}

/// A row of the `topics` table.
#[derive(Debug, Clone)]
pub(crate) struct TopicRow {
    pub id: i64,
    pub info: TopicInfo,
    pub serialization_format: String,
}

fn topic_rows(conn: &Connection, path: &Path) -> Result<Vec<TopicRow>, BagError> {
    let mut stmt = conn
        .prepare("SELECT id, name, type, serialization_format FROM topics ORDER BY id")
        .map_err(|e| sqlite_error(path, e))?;
    let rows = stmt
        .query_map([], |row| {
            Ok(TopicRow {
                id: row.get(0)?,
                info: TopicInfo {
                    name: row.get(1)?,
                    type_name: row.get(2)?,
                    message_count: 0,
                },
                serialization_format: row.get(3)?,
            })
        })
        .map_err(|e| sqlite_error(path, e))?;
    rows.collect::<Result<Vec<_>, _>>().map_err(|e| sqlite_error(path, e))
}

/// The topics of a `.db3` file, with message counts (one pass over the
/// `messages` table).
pub(crate) fn list_topics(path: &Path) -> Result<Vec<(TopicInfo, String)>, BagError> {
    let conn = open_read_only(path)?;
    let mut topics = topic_rows(&conn, path)?;
    let mut stmt = conn
        .prepare("SELECT topic_id, COUNT(*) FROM messages GROUP BY topic_id")
        .map_err(|e| sqlite_error(path, e))?;
    let counts = stmt
        .query_map([], |row| Ok((row.get::<_, i64>(0)?, row.get::<_, i64>(1)?)))
        .map_err(|e| sqlite_error(path, e))?;
    for count in counts {
        let (id, n) = count.map_err(|e| sqlite_error(path, e))?;
        if let Some(t) = topics.iter_mut().find(|t| t.id == id) {
            t.info.message_count = u64::try_from(n).unwrap_or(0);
        }
    }
    Ok(topics.into_iter().map(|t| (t.info, t.serialization_format)).collect())
}

/// The messages of the requested topics of one `.db3` file, in `id` order.
pub(crate) struct SqliteMessages {
    path: PathBuf,
    conn: Connection,
    /// Ids of the requested topics present in the file.
    topic_ids: Vec<i64>,
    sql: String,
    last_id: i64,
    /// The current page: `(timestamp, start, end)` into `page_data`.
    page: Vec<(i64, usize, usize)>,
    page_data: Vec<u8>,
    next_row: usize,
    exhausted: bool,
}

impl SqliteMessages {
    /// Opens `path` for the `requests`, checking the topics' types.
    pub(crate) fn open(path: &Path, requests: &[TopicRequest]) -> Result<Self, BagError> {
        let conn = open_read_only(path)?;
        let topics = topic_rows(&conn, path)?;
        let mut topic_ids = Vec::new();
        for request in requests {
            for t in topics.iter().filter(|t| t.info.name == request.topic) {
                if !request.type_names.iter().any(|n| same_type(&t.info.type_name, n)) {
                    return Err(BagError::WrongType {
                        path: path.to_path_buf(),
                        topic: t.info.name.clone(),
                        found: t.info.type_name.clone(),
                        expected: request.type_names.join(" or "),
                    });
                }
                if t.serialization_format != "cdr" {
                    return Err(BagError::WrongEncoding {
                        path: path.to_path_buf(),
                        topic: t.info.name.clone(),
                        found: t.serialization_format.clone(),
                    });
                }
                topic_ids.push(t.id);
            }
        }
        let ids: Vec<String> = topic_ids.iter().map(|id| id.to_string()).collect();
        let sql = format!(
            "SELECT id, topic_id, timestamp, data FROM messages WHERE id > ?1 AND topic_id IN ({}) ORDER BY id LIMIT {PAGE_ROWS}",
            ids.join(",")
        );
        Ok(Self {
            path: path.to_path_buf(),
            conn,
            exhausted: topic_ids.is_empty(),
            topic_ids,
            sql,
            last_id: i64::MIN,
            page: Vec::with_capacity(PAGE_ROWS),
            page_data: Vec::new(),
            next_row: 0,
        })
    }

    fn fetch_page(&mut self) -> Result<(), BagError> {
        self.page.clear();
        self.page_data.clear();
        self.next_row = 0;
        let path = &self.path;
        let mut stmt = self.conn.prepare(&self.sql).map_err(|e| sqlite_error(path, e))?;
        let mut rows = stmt.query([self.last_id]).map_err(|e| sqlite_error(path, e))?;
        while let Some(row) = rows.next().map_err(|e| sqlite_error(path, e))? {
            let id: i64 = row.get(0).map_err(|e| sqlite_error(path, e))?;
            let topic_id: i64 = row.get(1).map_err(|e| sqlite_error(path, e))?;
            let timestamp: i64 = row.get(2).map_err(|e| sqlite_error(path, e))?;
            let data = row.get_ref(3).map_err(|e| sqlite_error(path, e))?;
            let bytes = data
                .as_blob()
                .map_err(|_| sqlite_error(path, format!("message id {id}: data is not a BLOB")))?;
            if !self.topic_ids.contains(&topic_id) {
                return Err(sqlite_error(
                    path,
                    format!("message id {id}: unexpected topic id {topic_id}"),
                ));
            }
            let start = self.page_data.len();
            self.page_data.extend_from_slice(bytes);
            self.page.push((timestamp, start, self.page_data.len()));
            self.last_id = id;
        }
        if self.page.len() < PAGE_ROWS {
            self.exhausted = true;
        }
        Ok(())
    }

    /// The next message, its bytes copied into `out`; `None` at the end.
    pub(crate) fn next_into(&mut self, out: &mut Vec<u8>) -> Option<Result<MessageMeta, BagError>> {
        if self.next_row >= self.page.len() {
            if self.exhausted {
                return None;
            }
            if let Err(e) = self.fetch_page() {
                self.exhausted = true;
                self.page.clear();
                return Some(Err(e));
            }
            if self.page.is_empty() {
                return None;
            }
        }
        let (timestamp, start, end) = self.page[self.next_row];
        self.next_row += 1;
        out.clear();
        out.extend_from_slice(&self.page_data[start..end]);
        let Ok(log_time_ns) = u64::try_from(timestamp) else {
            return Some(Err(sqlite_error(
                &self.path,
                format!("a message has a negative recording timestamp {timestamp}"),
            )));
        };
        Some(Ok(MessageMeta { log_time_ns }))
    }
}
