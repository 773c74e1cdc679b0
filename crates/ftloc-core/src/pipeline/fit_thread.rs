//! The fits of closed events, on the caller's thread or on one of their own
//! ([`super::ContactLocator::fit_in_background`]).
//!
//! A closed event is a [`CloseJob`]: its samples, its baseline and what the
//! event layer knew of it. [`CloseJob::run`] splits it where its point
//! changes, fits each part and flags it; it reads nothing else of the
//! locator, so it gives the same results on any thread. [`FitThread`] runs
//! the jobs in order on a thread of its own and hands the results back in
//! the same order. At most [`JOBS_IN_FLIGHT`] events wait for it: memory
//! stays flat in the log's length.

use std::collections::VecDeque;
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc::{Receiver, SyncSender, TryRecvError, channel, sync_channel};
use std::thread::JoinHandle;

use super::flags::{self, EventFacts};
use super::{EventBuffer, LocateConfig, fit};
use crate::contact::{ContactResult, MeanWrench};
use crate::error::Result;
use crate::events::split::find_parts;
use crate::events::{BaselineModel, EndKind};
use crate::moments::WrenchMoments;
use crate::noise::NoiseModel;
use crate::wrench::Wrench;

/// A closed event to fit.
#[derive(Debug)]
pub(super) struct CloseJob {
    /// Its samples (at least two).
    pub buffer: EventBuffer,
    /// The baseline the differences are taken from.
    pub baseline: BaselineModel,
    /// How it ended.
    pub kind: EndKind,
    /// Whether the log started inside it.
    pub open_at_start: bool,
    /// The noise model of the estimators.
    pub noise: NoiseModel,
    /// Whether a raw sample was saturated during it.
    pub saturated: bool,
}

impl CloseJob {
    /// The event's results: one per part, in time order.
    ///
    /// # Errors
    /// Estimator errors.
    pub fn run(self, config: &LocateConfig) -> Result<Vec<ContactResult>> {
        let Self {
            buffer,
            baseline,
            kind,
            open_at_start,
            noise,
            saturated,
        } = self;
        let differences = config.use_differences && baseline.is_some();
        let times: Vec<f64> = buffer.samples.iter().map(|s| s.time_secs).collect();
        let wrenches: Vec<Wrench> = buffer
            .samples
            .iter()
            .map(|s| {
                if differences {
                    s.wrench - baseline.at(s.time_secs)
                } else {
                    s.wrench
                }
            })
            .collect();
        let baseline_noise = (differences && config.baseline_uncertainty).then_some(&baseline);
        let parts = find_parts(&wrenches, &times, &noise, &config.split);
        let count = parts.len();
        let mut results = Vec::with_capacity(count);
        for (k, part) in parts.into_iter().enumerate() {
            let (lo, hi) = (part.start, part.end);
            let fit = fit::fit(&wrenches[lo..hi], &times[lo..hi], config.method, &noise, baseline_noise)?;
            let facts = EventFacts {
                saturated,
                decimated: buffer.decimated,
                open_at_start: (open_at_start || buffer.open_at_start) && k == 0,
                open_at_end: kind == EndKind::OpenAtEnd && k + 1 == count,
                baseline_shift: kind == EndKind::Shifted && k + 1 == count,
                split: count > 1,
                samples: hi - lo,
            };
            let moments = WrenchMoments::from_wrenches(&wrenches[lo..hi]);
            let (flags, pitch_std_m) = flags::flag(&fit, &moments, &noise, &facts, &config.flags, config.few_samples);
            let peak_force_n = wrenches[lo..hi].iter().map(|w| w.force.norm()).fold(0.0, f64::max);
            let t_start = if k == 0 { buffer.t_start } else { times[lo] };
            let t_end = if k + 1 == count { buffer.t_end } else { times[hi - 1] };
            let event_samples = if count == 1 {
                buffer.counter
            } else {
                (hi - lo) * buffer.stride.max(1)
            };
            // The spikes within the part's own span.
            let spikes = buffer
                .spike_times
                .iter()
                .filter(|t| **t >= t_start && **t <= t_end)
                .count() as u64;
            results.push(ContactResult {
                t_start,
                t_end,
                estimate: fit.estimate,
                peak_force_n,
                flags,
                baseline,
                event_samples,
                spikes,
                outlier_fraction: fit.outlier_fraction,
                pitch_std_m,
                mean_wrench: MeanWrench::of(&wrenches[lo..hi], &times[lo..hi], &noise, baseline_noise),
            });
        }
        Ok(results)
    }
}

/// Closed events queued for the fit thread at most (beyond, the caller
/// waits).
pub(super) const JOBS_IN_FLIGHT: usize = 8;

/// A thread that runs [`CloseJob`]s in order.
#[derive(Debug)]
pub(super) struct FitThread {
    jobs: Option<SyncSender<CloseJob>>,
    /// `None` only while dropping.
    results: Option<Receiver<Result<Vec<ContactResult>>>>,
    /// The onsets of the jobs sent and not collected, oldest first.
    in_flight: VecDeque<f64>,
    /// Jobs the thread has finished (a cheap look before the channel's).
    finished: Arc<AtomicUsize>,
    /// Jobs collected.
    collected: usize,
    thread: Option<JoinHandle<()>>,
}

impl FitThread {
    /// Starts the thread; it fits with `config`.
    pub fn spawn(config: LocateConfig) -> std::io::Result<Self> {
        // A bounded queue: when the fits fall behind, detection waits (the
        // memory of the queued events stays bounded, whatever the log).
        let (jobs, inbox) = sync_channel::<CloseJob>(JOBS_IN_FLIGHT);
        let (outbox, results) = channel();
        let finished = Arc::new(AtomicUsize::new(0));
        let count = Arc::clone(&finished);
        let thread = std::thread::Builder::new().name("ftloc-fits".into()).spawn(move || {
            for job in inbox {
                if outbox.send(job.run(&config)).is_err() {
                    return;
                }
                count.fetch_add(1, Ordering::Release);
            }
        })?;
        Ok(Self {
            jobs: Some(jobs),
            results: Some(results),
            in_flight: VecDeque::new(),
            finished,
            collected: 0,
            thread: Some(thread),
        })
    }

    /// Queues a job; gives it back (`Some`) when the thread is gone.
    pub fn send(&mut self, job: CloseJob) -> Option<CloseJob> {
        let t_start = job.buffer.t_start;
        let Some(jobs) = &self.jobs else {
            return Some(job);
        };
        match jobs.send(job) {
            Ok(()) => {
                self.in_flight.push_back(t_start);
                None
            }
            Err(std::sync::mpsc::SendError(job)) => Some(job),
        }
    }

    /// The onsets of the events being fitted.
    pub fn earliest_secs(&self) -> impl Iterator<Item = f64> + '_ {
        self.in_flight.iter().copied()
    }

    /// The results of the oldest job not collected yet, if it is done
    /// (`wait`: waiting for it); `None` when no job is left (or none is
    /// done and `wait` is false).
    pub fn next_done(&mut self, wait: bool) -> Option<Result<Vec<ContactResult>>> {
        let results = self.results.as_ref()?;
        if self.in_flight.is_empty() || (!wait && self.finished.load(Ordering::Acquire) == self.collected) {
            return None;
        }
        let received = if wait {
            results.recv().map_err(|_| TryRecvError::Disconnected)
        } else {
            results.try_recv()
        };
        match received {
            Ok(results) => {
                self.in_flight.pop_front();
                self.collected += 1;
                Some(results)
            }
            Err(TryRecvError::Empty) => None,
            Err(TryRecvError::Disconnected) => {
                // The thread ended without answering: it panicked in a fit.
                // The same panic as on the caller's thread.
                self.jobs = None;
                if let Some(thread) = self.thread.take()
                    && let Err(panic) = thread.join()
                {
                    std::panic::resume_unwind(panic);
                }
                self.in_flight.clear();
                None
            }
        }
    }
}

impl Drop for FitThread {
    fn drop(&mut self) {
        // Without the queue and the results, the thread ends after its
        // current job.
        self.jobs = None;
        self.results = None;
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}
