//! [`Staged`]: a sample reader that reads ahead of its user on a thread of
//! its own once the first sample is asked for, and comes back at the end.

use ftloc_core::Sample;
use ftloc_io::read_ahead::ReadAhead;

/// A reader of samples: on this thread until the first sample is asked
/// for, then ahead of its user on a thread of its own ([`ReadAhead`]:
/// reading overlaps detection and the estimators), and back here when the
/// stream ends, with its warnings and the description of what was read.
pub struct Staged<I, E> {
    stage: Stage<I, E>,
    /// Where the reader's last sample came from (a CSV log's line).
    position: fn(&I) -> u64,
    /// The positions of the samples of the last batch.
    positions: Vec<u64>,
    /// The first item, read here by [`Self::look_ahead`] and not returned
    /// yet (`Some(None)`: the stream was empty), with its position.
    /// Boxed: a sample is large, and rarely there.
    #[allow(clippy::type_complexity)]
    first: Option<Box<(Option<Result<Sample, E>>, u64)>>,
}

enum Stage<I, E> {
    /// Not started (or no thread could be started): read here.
    Here(Box<I>),
    /// Read on the reader's thread; the reader is back once it has ended.
    Ahead(ReadAhead<I, E>),
    /// Moving from one stage to the other.
    Moving,
}

impl<I, E> Staged<I, E>
where
    I: Iterator<Item = Result<Sample, E>> + Send + 'static,
    E: Send + 'static,
{
    pub(crate) fn new(reader: I, position: fn(&I) -> u64) -> Self {
        Self {
            stage: Stage::Here(Box::new(reader)),
            position,
            positions: Vec::new(),
            first: None,
        }
    }

    /// Reads the first item on this thread (before the reader moves to its
    /// own), so that what the reader learns from it (a bag's frame id) can
    /// be asked here; the item is returned first. Nothing once reading has
    /// started.
    pub(crate) fn look_ahead(&mut self) {
        if self.first.is_none()
            && let Stage::Here(r) = &mut self.stage
        {
            let item = r.next();
            let position = (self.position)(r);
            self.first = Some(Box::new((item, position)));
        }
    }

    /// The item [`Self::look_ahead`] read, if not returned yet.
    fn take_first(&mut self) -> Option<Option<Result<Sample, E>>> {
        let (item, position) = *self.first.take()?;
        self.positions.clear();
        self.positions.push(position);
        Some(item)
    }

    /// The position of sample `index` of the last batch.
    pub(crate) fn batch_position(&self, index: usize) -> u64 {
        self.positions.get(index).copied().unwrap_or_else(|| self.position())
    }

    /// The reader, when it is on this thread (before the first sample and
    /// after the last).
    pub(crate) fn reader(&self) -> Option<&I> {
        match &self.stage {
            Stage::Here(r) => Some(r),
            Stage::Ahead(a) => a.finish(),
            Stage::Moving => None,
        }
    }

    /// The position of the last sample returned.
    pub(crate) fn position(&self) -> u64 {
        match &self.stage {
            Stage::Here(r) => (self.position)(r),
            Stage::Ahead(a) => a.position(),
            Stage::Moving => 0,
        }
    }

    /// Starts reading ahead, unless it has started or no thread can be
    /// started.
    fn start(&mut self) {
        if let Stage::Here(_) = self.stage
            && let Stage::Here(reader) = std::mem::replace(&mut self.stage, Stage::Moving)
        {
            self.stage = match ReadAhead::spawn(*reader, self.position) {
                Ok(ahead) => Stage::Ahead(ahead),
                // No thread: read on this one.
                Err((_, reader)) => Stage::Here(reader),
            };
        }
    }

    pub(crate) fn next(&mut self) -> Option<Result<Sample, E>> {
        if let Some(item) = self.take_first() {
            return item;
        }
        self.start();
        self.positions.clear();
        match &mut self.stage {
            Stage::Here(r) => r.next(),
            Stage::Ahead(a) => a.next(),
            Stage::Moving => None,
        }
    }

    /// The next samples (at least one) into `out`, or the error of the next
    /// one; `None` at the end.
    pub(crate) fn next_batch(&mut self, out: &mut Vec<Sample>) -> Option<Result<(), E>> {
        if let Some(item) = self.take_first() {
            return batch_of_one(item, out);
        }
        self.start();
        match &mut self.stage {
            Stage::Ahead(a) => a.next_batch(out, &mut self.positions),
            _ => {
                let item = self.next();
                batch_of_one(item, out)
            }
        }
    }
}

/// One item of a sample stream as a batch of one sample in `out` (for
/// the readers that run on this thread).
pub(crate) fn batch_of_one<E>(item: Option<Result<Sample, E>>, out: &mut Vec<Sample>) -> Option<Result<(), E>> {
    out.clear();
    match item? {
        Ok(sample) => {
            out.push(sample);
            Some(Ok(()))
        }
        Err(e) => Some(Err(e)),
    }
}
