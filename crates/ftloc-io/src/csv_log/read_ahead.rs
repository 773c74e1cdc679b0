//! A [`CsvLogReader`] on a thread of its own, parsing ahead of its user.
//!
//! Reading a log (splitting lines, parsing numbers, checking units and
//! times) and locating its contacts (event detection, the estimators) are
//! two sequential jobs of about the same cost; on two cores they overlap:
//! the reader thread parses the next samples while the caller's thread
//! works on the previous ones. The samples come back in order, in batches
//! through a bounded channel ([`BATCHES_IN_FLIGHT`] batches of
//! [`BATCH_SAMPLES`]: memory stays flat whatever the log's length), each
//! with the line it was read from; errors come at their place in the
//! stream, exactly as the reader itself gives them. When the stream ends
//! the reader comes back ([`ReadAhead::finish`]) with its warnings and
//! counts. Dropping a `ReadAhead` early stops the thread at its next
//! batch.

use std::io::Read;
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::thread::JoinHandle;

use ftloc_core::Sample;

use super::CsvLogReader;
use crate::error::LogError;

/// Samples per batch sent from the reader thread.
pub const BATCH_SAMPLES: usize = 2048;
/// Batches parsed ahead of the caller at most.
pub const BATCHES_IN_FLIGHT: usize = 4;

/// A sample and the line it was read from.
type Item = (Sample, u64);

/// What the reader thread sends.
enum Message<R: Read> {
    /// The next samples, in order.
    Batch(Vec<Item>),
    /// The reader's error, after the samples before it (the last item of
    /// the stream: the reader yields at most one), with its line.
    Error(Box<LogError>, u64),
    /// The end of the stream: the reader, with its warnings and counts.
    Done(Box<CsvLogReader<R>>),
}

/// A [`CsvLogReader`] running on its own thread; iterate it as the reader.
pub struct ReadAhead<R: Read + Send + 'static> {
    receiver: Receiver<Message<R>>,
    batch: std::vec::IntoIter<Item>,
    /// The line of the last item returned.
    line: u64,
    reader: Option<Box<CsvLogReader<R>>>,
    thread: Option<JoinHandle<()>>,
}

impl<R: Read + Send + 'static> std::fmt::Debug for ReadAhead<R> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ReadAhead")
            .field("line", &self.line)
            .field("finished", &self.reader.is_some())
            .finish_non_exhaustive()
    }
}

impl<R: Read + Send + 'static> ReadAhead<R> {
    /// Moves `reader` to a new thread that reads ahead.
    ///
    /// # Errors
    /// When the operating system cannot start a thread; the reader is
    /// given back with the error so that it can be read on this thread.
    pub fn spawn(reader: CsvLogReader<R>) -> Result<Self, (std::io::Error, Box<CsvLogReader<R>>)> {
        let (sender, receiver) = sync_channel(BATCHES_IN_FLIGHT);
        // The reader goes to the thread through a one-place channel so that
        // it can be given back when the thread does not start.
        let (handoff, inbox) = sync_channel::<Box<CsvLogReader<R>>>(1);
        let thread = std::thread::Builder::new().name("ftloc-csv".into()).spawn(move || {
            if let Ok(reader) = inbox.recv() {
                read(reader, &sender);
            }
        });
        let reader = Box::new(reader);
        match thread {
            Ok(thread) => {
                // The thread is alive and waits on `inbox`.
                if let Err(std::sync::mpsc::SendError(reader)) = handoff.send(reader) {
                    return Err((std::io::Error::other("the CSV reader thread ended at once"), reader));
                }
                Ok(Self {
                    receiver,
                    batch: Vec::new().into_iter(),
                    line: 0,
                    reader: None,
                    thread: Some(thread),
                })
            }
            Err(e) => Err((e, reader)),
        }
    }

    /// The line of the last sample returned (for messages about it).
    pub fn line(&self) -> u64 {
        self.line
    }

    /// The reader, back from its thread once the stream has ended (the
    /// iterator returned `None`); `None` before.
    pub fn finish(&self) -> Option<&CsvLogReader<R>> {
        self.reader.as_deref()
    }

    /// Takes the reader back once the stream has ended.
    pub fn into_reader(mut self) -> Option<Box<CsvLogReader<R>>> {
        self.reader.take()
    }
}

/// The thread's work: batches of items until the reader's stream ends or
/// the receiving side is gone.
fn read<R: Read>(mut reader: Box<CsvLogReader<R>>, sender: &SyncSender<Message<R>>) {
    loop {
        let mut batch = Vec::with_capacity(BATCH_SAMPLES);
        let mut error = None;
        let mut ended = false;
        while batch.len() < BATCH_SAMPLES {
            match reader.next() {
                Some(Ok(sample)) => batch.push((sample, reader.line())),
                Some(Err(e)) => {
                    error = Some(Message::Error(Box::new(e), reader.line()));
                    break;
                }
                None => {
                    ended = true;
                    break;
                }
            }
        }
        if !batch.is_empty() && sender.send(Message::Batch(batch)).is_err() {
            return;
        }
        if let Some(error) = error
            && sender.send(error).is_err()
        {
            return;
        }
        if ended {
            // A receiver gone by now has no use for the reader: ignore.
            let _ = sender.send(Message::Done(reader));
            return;
        }
    }
}

impl<R: Read + Send + 'static> Iterator for ReadAhead<R> {
    type Item = Result<Sample, LogError>;

    fn next(&mut self) -> Option<Self::Item> {
        loop {
            if let Some((sample, line)) = self.batch.next() {
                self.line = line;
                return Some(Ok(sample));
            }
            if self.reader.is_some() {
                return None;
            }
            match self.receiver.recv() {
                Ok(Message::Batch(batch)) => self.batch = batch.into_iter(),
                Ok(Message::Error(error, line)) => {
                    self.line = line;
                    return Some(Err(*error));
                }
                Ok(Message::Done(reader)) => {
                    self.reader = Some(reader);
                    if let Some(thread) = self.thread.take() {
                        // The thread has sent its last message and returns.
                        let _ = thread.join();
                    }
                    return None;
                }
                // The thread died (a panic in the reader: a bug); the stream ends.
                Err(_) => return None,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::CsvOptions;
    use super::*;

    fn log(rows: usize, bad_line: Option<usize>) -> String {
        let mut text = String::from("# a comment\nt,fx,fy,fz,tx,ty,tz\n");
        for i in 0..rows {
            if Some(i + 3) == bad_line {
                text.push_str("oops,1,2,3,4,5,6\n");
            } else {
                text.push_str(&format!("{}.{:03},{i},0,-5,0.5,0,0\n", i / 1000, i % 1000));
            }
        }
        text
    }

    fn both(text: &str) -> (Vec<(Result<Sample, String>, u64)>, Vec<(Result<Sample, String>, u64)>) {
        let options = CsvOptions::default();
        let mut direct = CsvLogReader::from_reader("a.csv", std::io::Cursor::new(text.to_owned()), &options).unwrap();
        let mut expected = Vec::new();
        while let Some(item) = direct.next() {
            expected.push((item.map_err(|e| e.to_string()), direct.line()));
        }
        let reader = CsvLogReader::from_reader("a.csv", std::io::Cursor::new(text.to_owned()), &options).unwrap();
        let mut ahead = ReadAhead::spawn(reader).map_err(|(e, _)| e).unwrap();
        let mut got = Vec::new();
        while let Some(item) = ahead.next() {
            got.push((item.map_err(|e| e.to_string()), ahead.line()));
        }
        let back = ahead.finish().expect("the reader comes back at the end");
        assert_eq!(back.stats(), direct.stats());
        assert_eq!(back.warnings(), direct.warnings());
        (expected, got)
    }

    #[test]
    fn the_samples_lines_and_errors_are_the_readers_own() {
        // Several batches, a last partial one; then an error mid-stream.
        for (rows, bad) in [
            (0, None),
            (1, None),
            (BATCH_SAMPLES * 3 + 7, None),
            (BATCH_SAMPLES + 5, Some(1500)),
        ] {
            let text = log(rows, bad);
            let (expected, got) = both(&text);
            assert_eq!(got.len(), expected.len());
            for ((a, la), (b, lb)) in expected.iter().zip(&got) {
                assert_eq!(la, lb);
                match (a, b) {
                    (Ok(a), Ok(b)) => assert_eq!(a.time_secs.to_bits(), b.time_secs.to_bits()),
                    (Err(a), Err(b)) => assert_eq!(a, b),
                    _ => panic!("{a:?} vs {b:?}"),
                }
            }
        }
        let (_, got) = both(&log(10, Some(7)));
        assert!(got.last().unwrap().0.as_ref().unwrap_err().contains("a.csv:7"));
    }

    #[test]
    fn dropping_it_early_stops_the_thread() {
        let text = log(BATCH_SAMPLES * (BATCHES_IN_FLIGHT + 4), None);
        let reader = CsvLogReader::from_reader("a.csv", std::io::Cursor::new(text), &CsvOptions::default()).unwrap();
        let mut ahead = ReadAhead::spawn(reader).map_err(|(e, _)| e).unwrap();
        assert!(ahead.next().unwrap().is_ok());
        assert!(ahead.finish().is_none(), "the reader is still on its thread");
        let thread = ahead.thread.take().unwrap();
        drop(ahead);
        // The thread's next send fails and it returns.
        thread.join().unwrap();
    }
}
