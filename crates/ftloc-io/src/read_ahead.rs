//! A reader of samples on a thread of its own, reading ahead of its user.
//!
//! Reading a log (a CSV log: splitting lines, parsing numbers, checking
//! units and times; a bag: decompressing, decoding, joining topics) and
//! locating its contacts (event detection, the estimators) are sequential
//! jobs of about the same cost; on two cores they overlap: the reader
//! thread reads the next samples while the caller's thread works on the
//! previous ones. The samples come back in order, in batches through a
//! bounded channel ([`BATCHES_IN_FLIGHT`] batches of [`BATCH_SAMPLES`]:
//! memory stays flat whatever the log's length), each with its position
//! (a CSV log's line); an error comes at its place in the stream, exactly
//! as the reader itself gives it. When the stream ends the reader comes
//! back ([`ReadAhead::finish`]) with its warnings and counts. Dropping a
//! `ReadAhead` early stops the thread at its next batch.

use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::thread::JoinHandle;

use ftloc_core::Sample;

/// Samples per batch sent from the reader thread.
pub const BATCH_SAMPLES: usize = 2048;
/// Batches read ahead of the caller at most.
pub const BATCHES_IN_FLIGHT: usize = 4;

/// What the reader thread sends.
enum Message<I, E> {
    /// The next samples, in order, and their positions.
    Batch(Vec<Sample>, Vec<u64>),
    /// The reader's error, after the samples before it, with its position.
    Error(Box<E>, u64),
    /// The end of the stream: the reader, with its warnings and counts.
    Done(Box<I>),
}

/// What the next message brought.
enum Received<E> {
    /// A new current batch.
    Batch,
    /// The reader's error.
    Error(E),
    /// The end of the stream.
    End,
}

/// What [`ReadAhead::spawn`] gives back when no thread can be started: the
/// error and the reader, to be read on the caller's thread.
pub type NotSpawned<I> = (std::io::Error, Box<I>);

/// A reader of samples (an iterator of `Result<Sample, E>`, such as a
/// [`crate::csv_log::CsvLogReader`] or a bag's samples) running on its own
/// thread; iterate it as the reader.
pub struct ReadAhead<I, E> {
    receiver: Receiver<Message<I, E>>,
    /// The current batch, returned from `next` on.
    samples: Vec<Sample>,
    positions: Vec<u64>,
    next: usize,
    /// The position of the last item returned.
    position: u64,
    reader: Option<Box<I>>,
    thread: Option<JoinHandle<()>>,
}

impl<I, E> std::fmt::Debug for ReadAhead<I, E> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ReadAhead")
            .field("position", &self.position)
            .field("finished", &self.reader.is_some())
            .finish_non_exhaustive()
    }
}

impl<I, E> ReadAhead<I, E>
where
    I: Iterator<Item = Result<Sample, E>> + Send + 'static,
    E: Send + 'static,
{
    /// Moves `reader` to a new thread that reads ahead; `position` says
    /// where the reader's last item came from (a CSV log's line; a
    /// constant when there is nothing to say).
    ///
    /// # Errors
    /// When the operating system cannot start a thread; the reader is
    /// given back with the error so that it can be read on this thread.
    pub fn spawn(reader: I, position: fn(&I) -> u64) -> Result<Self, NotSpawned<I>> {
        let (sender, receiver) = sync_channel(BATCHES_IN_FLIGHT);
        // The reader goes to the thread through a one-place channel so that
        // it can be given back when the thread does not start.
        let (handoff, inbox) = sync_channel::<Box<I>>(1);
        let thread = std::thread::Builder::new().name("ftloc-reader".into()).spawn(move || {
            if let Ok(reader) = inbox.recv() {
                read(reader, position, &sender);
            }
        });
        let reader = Box::new(reader);
        match thread {
            Ok(thread) => {
                // The thread is alive and waits on `inbox`.
                if let Err(std::sync::mpsc::SendError(reader)) = handoff.send(reader) {
                    return Err((std::io::Error::other("the reader thread ended at once"), reader));
                }
                Ok(Self {
                    receiver,
                    samples: Vec::new(),
                    positions: Vec::new(),
                    next: 0,
                    position: 0,
                    reader: None,
                    thread: Some(thread),
                })
            }
            Err(e) => Err((e, reader)),
        }
    }

    /// The position of the last sample returned (for messages about it).
    pub fn position(&self) -> u64 {
        self.position
    }

    /// The reader, back from its thread once the stream has ended (the
    /// iterator returned `None`); `None` before.
    pub fn finish(&self) -> Option<&I> {
        self.reader.as_deref()
    }

    /// The next samples at once (at least one), into `samples`, with their
    /// positions, in place of that many calls of `next` (without moving
    /// each sample through them); `Some(Err)` for the reader's error, after
    /// the samples before it; `None` at the end.
    pub fn next_batch(&mut self, samples: &mut Vec<Sample>, positions: &mut Vec<u64>) -> Option<Result<(), E>> {
        loop {
            if self.next < self.samples.len() {
                if self.next == 0 {
                    std::mem::swap(samples, &mut self.samples);
                    std::mem::swap(positions, &mut self.positions);
                } else {
                    samples.clear();
                    samples.extend_from_slice(&self.samples[self.next..]);
                    positions.clear();
                    positions.extend_from_slice(&self.positions[self.next..]);
                }
                self.samples.clear();
                self.positions.clear();
                self.next = 0;
                self.position = positions.last().copied().unwrap_or(self.position);
                return Some(Ok(()));
            }
            match self.receive() {
                Received::Batch => {}
                Received::Error(e) => return Some(Err(e)),
                Received::End => return None,
            }
        }
    }

    /// Takes the next message: a batch becomes the current one.
    fn receive(&mut self) -> Received<E> {
        if self.reader.is_some() {
            return Received::End;
        }
        match self.receiver.recv() {
            Ok(Message::Batch(samples, positions)) => {
                self.samples = samples;
                self.positions = positions;
                self.next = 0;
                Received::Batch
            }
            Ok(Message::Error(error, position)) => {
                self.position = position;
                Received::Error(*error)
            }
            Ok(Message::Done(reader)) => {
                self.reader = Some(reader);
                if let Some(thread) = self.thread.take() {
                    // The thread has sent its last message and returns.
                    let _ = thread.join();
                }
                Received::End
            }
            Err(_) => {
                // The thread ended without its last message: the reader
                // panicked. The same panic as on the caller's thread.
                if let Some(thread) = self.thread.take()
                    && let Err(panic) = thread.join()
                {
                    std::panic::resume_unwind(panic);
                }
                Received::End
            }
        }
    }
}

/// The thread's work: batches of items until the reader's stream ends or
/// the receiving side is gone.
fn read<I, E>(mut reader: Box<I>, position: fn(&I) -> u64, sender: &SyncSender<Message<I, E>>)
where
    I: Iterator<Item = Result<Sample, E>>,
{
    loop {
        let mut batch = Vec::with_capacity(BATCH_SAMPLES);
        let mut positions = Vec::with_capacity(BATCH_SAMPLES);
        let mut error = None;
        let mut ended = false;
        while batch.len() < BATCH_SAMPLES {
            match reader.next() {
                Some(Ok(sample)) => {
                    batch.push(sample);
                    positions.push(position(&reader));
                }
                Some(Err(e)) => {
                    error = Some(Message::Error(Box::new(e), position(&reader)));
                    break;
                }
                None => {
                    ended = true;
                    break;
                }
            }
        }
        if !batch.is_empty() && sender.send(Message::Batch(batch, positions)).is_err() {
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

impl<I, E> Iterator for ReadAhead<I, E>
where
    I: Iterator<Item = Result<Sample, E>> + Send + 'static,
    E: Send + 'static,
{
    type Item = Result<Sample, E>;

    fn next(&mut self) -> Option<Self::Item> {
        loop {
            if let (Some(sample), Some(position)) = (self.samples.get(self.next), self.positions.get(self.next)) {
                self.next += 1;
                self.position = *position;
                return Some(Ok(*sample));
            }
            match self.receive() {
                Received::Batch => {}
                Received::Error(e) => return Some(Err(e)),
                Received::End => return None,
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::csv_log::{CsvLogReader, CsvOptions};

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

    /// The items of a stream, errors as text, with their positions.
    type Stream = Vec<(Result<Sample, String>, u64)>;

    fn both(text: &str) -> (Stream, Stream) {
        let options = CsvOptions::default();
        let mut direct = CsvLogReader::from_reader("a.csv", std::io::Cursor::new(text.to_owned()), &options).unwrap();
        let mut expected = Vec::new();
        while let Some(item) = direct.next() {
            expected.push((item.map_err(|e| e.to_string()), direct.line()));
        }
        let reader = CsvLogReader::from_reader("a.csv", std::io::Cursor::new(text.to_owned()), &options).unwrap();
        let mut ahead = ReadAhead::spawn(reader, CsvLogReader::line)
            .map_err(|(e, _)| e)
            .unwrap();
        let mut got = Vec::new();
        while let Some(item) = ahead.next() {
            got.push((item.map_err(|e| e.to_string()), ahead.position()));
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
    fn batches_give_the_same_samples_positions_and_error_as_one_by_one() {
        let text = log(BATCH_SAMPLES * 2 + 10, Some(BATCH_SAMPLES + 700));
        let open = || {
            let reader =
                CsvLogReader::from_reader("a.csv", std::io::Cursor::new(text.clone()), &CsvOptions::default()).unwrap();
            ReadAhead::spawn(reader, CsvLogReader::line)
                .map_err(|(e, _)| e)
                .unwrap()
        };
        let mut one = open();
        let mut expected = Vec::new();
        while let Some(item) = one.next() {
            expected.push((item.map(|s| s.time_secs).map_err(|e| e.to_string()), one.position()));
        }
        // Two samples one by one first, then batches: the rest of the first
        // batch comes out whole.
        let mut ahead = open();
        let mut got = Vec::new();
        for _ in 0..2 {
            got.push((
                ahead.next().unwrap().map(|s| s.time_secs).map_err(|e| e.to_string()),
                ahead.position(),
            ));
        }
        let (mut samples, mut positions) = (Vec::new(), Vec::new());
        let mut sizes = Vec::new();
        while let Some(batch) = ahead.next_batch(&mut samples, &mut positions) {
            match batch {
                Ok(()) => {
                    assert_eq!(samples.len(), positions.len());
                    assert_eq!(ahead.position(), *positions.last().unwrap());
                    sizes.push(samples.len());
                    got.extend(samples.iter().zip(&positions).map(|(s, p)| (Ok(s.time_secs), *p)));
                }
                Err(e) => got.push((Err(e.to_string()), ahead.position())),
            }
        }
        assert_eq!(got, expected);
        assert_eq!(sizes[0], BATCH_SAMPLES - 2);
        assert!(
            got.last()
                .unwrap()
                .0
                .as_ref()
                .unwrap_err()
                .contains(&format!("a.csv:{}", BATCH_SAMPLES + 700))
        );
        assert!(ahead.finish().is_some(), "the reader is back at the end");
    }

    #[test]
    fn dropping_it_early_stops_the_thread() {
        let text = log(BATCH_SAMPLES * (BATCHES_IN_FLIGHT + 4), None);
        let reader = CsvLogReader::from_reader("a.csv", std::io::Cursor::new(text), &CsvOptions::default()).unwrap();
        let mut ahead = ReadAhead::spawn(reader, CsvLogReader::line)
            .map_err(|(e, _)| e)
            .unwrap();
        assert!(ahead.next().unwrap().is_ok());
        assert!(ahead.finish().is_none(), "the reader is still on its thread");
        let thread = ahead.thread.take().unwrap();
        drop(ahead);
        // The thread's next send fails and it returns.
        thread.join().unwrap();
    }
}
