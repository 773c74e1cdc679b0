//! What the pictures of `ftloc locate --plot DIR` are drawn from, collected
//! during the one streaming pass of the log: a min/max envelope of the
//! whole log (flat in its length), the spikes, and per contact the clean
//! samples around it, its lines of action and its residuals.
//!
//! The samples are the ones the event layer sees
//! ([`ContactLocator::set_tap`]): after payload compensation, spike removal
//! and the low-pass filter, so the baselines drawn over them are the levels
//! the events were measured against.

use std::collections::VecDeque;

use ftloc_core::pipeline::{ContactLocator, ContactResult, Tapped};
use ftloc_core::sample::TimedWrench;
use ftloc_core::{LineOfAction, NoiseModel, Wrench};

use super::plot_mesh::MeshOutline;

/// Most bins of the whole-log envelope: pairs merge beyond it.
pub const TIMELINE_MAX_BINS: usize = 4096;
/// Most bins of one contact's wrench and residual envelopes.
pub const CONTACT_MAX_BINS: usize = 512;
/// Most lines of action drawn per contact (evenly spaced over the event).
pub const MAX_LINES: usize = 150;
/// Lines of action are drawn for samples whose force is at least this
/// share of the event's peak (weaker ones point anywhere in the noise).
pub const LINE_MIN_FORCE_SHARE: f64 = 0.3;
/// Longest margin (s) shown before and after an event.
pub const MARGIN_MAX_SECS: f64 = 0.5;
/// Shortest margin (s) shown before and after an event.
pub const MARGIN_MIN_SECS: f64 = 0.02;
/// Most spike times kept (every other one beyond it, repeatedly).
pub const MAX_SPIKE_MARKS: usize = 8192;
/// Most clean samples kept for the pictures of events still to come (a
/// longer open event is thinned by 2, as the locator does).
pub const MAX_RECENT_SAMPLES: usize = 1 << 19;

/// One bin of an [`Envelope`]: the range of `N` channels over a run of
/// consecutive samples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bin<const N: usize> {
    /// Time (s) of the bin's first sample.
    pub t_first_secs: f64,
    /// Time (s) of its last sample.
    pub t_last_secs: f64,
    /// Smallest value of each channel.
    pub min: [f64; N],
    /// Largest value of each channel.
    pub max: [f64; N],
    /// Samples in the bin.
    pub count: usize,
}

impl<const N: usize> Bin<N> {
    fn merge(&mut self, other: &Self) {
        self.t_last_secs = other.t_last_secs;
        for k in 0..N {
            self.min[k] = self.min[k].min(other.min[k]);
            self.max[k] = self.max[k].max(other.max[k]);
        }
        self.count += other.count;
    }
}

/// Min/max of `N` channels per run of `per_bin` samples; when the bins
/// exceed `max_bins`, neighbours merge in pairs and `per_bin` doubles, so
/// the memory is bounded whatever the number of samples.
#[derive(Debug, Clone, PartialEq)]
pub struct Envelope<const N: usize> {
    bins: Vec<Bin<N>>,
    per_bin: usize,
    max_bins: usize,
}

impl<const N: usize> Envelope<N> {
    /// An empty envelope of at most `max_bins` bins (at least 2).
    pub fn new(max_bins: usize) -> Self {
        Self {
            bins: Vec::new(),
            per_bin: 1,
            max_bins: max_bins.max(2),
        }
    }

    /// Adds a sample at `time_secs` (after the previous one).
    pub fn push(&mut self, time_secs: f64, values: [f64; N]) {
        match self.bins.last_mut() {
            Some(last) if last.count < self.per_bin => last.merge(&Bin {
                t_first_secs: time_secs,
                t_last_secs: time_secs,
                min: values,
                max: values,
                count: 1,
            }),
            _ => {
                if self.bins.len() == self.max_bins {
                    self.halve();
                }
                self.bins.push(Bin {
                    t_first_secs: time_secs,
                    t_last_secs: time_secs,
                    min: values,
                    max: values,
                    count: 1,
                });
            }
        }
    }

    /// Merges neighbouring bins in pairs; doubles the samples per bin.
    fn halve(&mut self) {
        let kept = self.bins.len().div_ceil(2);
        for i in 0..kept {
            let mut bin = self.bins[2 * i];
            if let Some(next) = self.bins.get(2 * i + 1) {
                bin.merge(next);
            }
            self.bins[i] = bin;
        }
        self.bins.truncate(kept);
        self.per_bin *= 2;
    }

    /// Frees the room reserved for more bins (an envelope that is complete).
    pub fn shrink_to_fit(&mut self) {
        self.bins.shrink_to_fit();
    }

    /// The bins, in time order.
    pub fn bins(&self) -> &[Bin<N>] {
        &self.bins
    }

    /// Samples per full bin now.
    pub fn per_bin(&self) -> usize {
        self.per_bin
    }

    /// Smallest and largest value of channel `k` over all bins.
    pub fn range(&self, k: usize) -> Option<(f64, f64)> {
        self.bins.iter().fold(None, |acc, b| match acc {
            None => Some((b.min[k], b.max[k])),
            Some((lo, hi)) => Some((lo.min(b.min[k]), hi.max(b.max[k]))),
        })
    }
}

/// The eight channels of the timeline: `|f|`, `fx`, `fy`, `fz`, `|m|`,
/// `mx`, `my`, `mz` (N, N·m).
pub fn channels(w: &Wrench) -> [f64; 8] {
    let (f, m) = (w.force, w.torque);
    [f.norm(), f.x, f.y, f.z, m.norm(), m.x, m.y, m.z]
}

/// The six components of a wrench.
fn components(w: &Wrench) -> [f64; 6] {
    let v = w.to_vector();
    [v[0], v[1], v[2], v[3], v[4], v[5]]
}

/// What the picture of one contact is drawn from.
#[derive(Debug, Clone)]
pub struct ContactPlot {
    /// The locator's result: onset, end, estimate with covariance,
    /// baseline, flags.
    pub result: ContactResult,
    /// The time span (s) shown: the event and a margin on each side.
    pub window_secs: (f64, f64),
    /// The clean wrench over the window (not baseline-subtracted): `fx`,
    /// `fy`, `fz` (N), `mx`, `my`, `mz` (N·m).
    pub wrench: Envelope<6>,
    /// Lines of action of the estimated wrenches (baseline-subtracted with
    /// differences), evenly spaced over the event, the strong ones only.
    pub lines: Vec<LineOfAction>,
    /// The torque residual `|m - p × f|` (N·m) of every estimated sample at
    /// the estimate; empty when no point was estimated.
    pub residual_n_m: Envelope<1>,
    /// Whether the baseline was subtracted before the estimate.
    pub differences: bool,
}

/// The margin (s) shown on each side of an event lasting `duration_secs`.
pub fn margin_secs(duration_secs: f64) -> f64 {
    (0.25 * duration_secs).clamp(MARGIN_MIN_SECS, MARGIN_MAX_SECS)
}

/// Collects the pictures' data during a locate run (module docs); see
/// [`Self::after_push`] for how the run feeds it.
#[derive(Debug, Clone)]
pub struct PlotCollector {
    use_differences: bool,
    timeline: Envelope<8>,
    spikes: Vec<f64>,
    spike_stride: usize,
    spike_counter: u64,
    recent: VecDeque<TimedWrench>,
    recent_stride: usize,
    recent_counter: usize,
    contacts: Vec<ContactPlot>,
    noise: Option<NoiseModel>,
}

impl PlotCollector {
    /// A collector for a run that subtracts baselines (`use_differences`,
    /// the locator's setting) or not.
    pub fn new(use_differences: bool) -> Self {
        Self {
            use_differences,
            timeline: Envelope::new(TIMELINE_MAX_BINS),
            spikes: Vec::new(),
            spike_stride: 1,
            spike_counter: 0,
            recent: VecDeque::new(),
            recent_stride: 1,
            recent_counter: 0,
            contacts: Vec::new(),
            noise: None,
        }
    }

    /// Turns the locator's tap on; call before the first sample.
    pub fn attach(&self, locator: &mut ContactLocator) {
        locator.set_tap(true);
    }

    /// After each push (and after `finish`): takes the samples the locator
    /// saw, builds the data of the `results` it returned, and drops the
    /// samples no later result can need.
    pub fn after_push<'a>(
        &mut self,
        locator: &mut ContactLocator,
        results: impl IntoIterator<Item = &'a ContactResult>,
    ) {
        for item in locator.take_tapped() {
            match item {
                Tapped::Clean(s) => {
                    self.timeline.push(s.time_secs, channels(&s.wrench));
                    if self.recent_counter.is_multiple_of(self.recent_stride) {
                        self.recent.push_back(s);
                    }
                    self.recent_counter += 1;
                    if self.recent.len() > MAX_RECENT_SAMPLES {
                        let thinned: VecDeque<TimedWrench> = self.recent.iter().step_by(2).copied().collect();
                        self.recent = thinned;
                        self.recent_stride *= 2;
                    }
                }
                Tapped::Spike(s) => {
                    if self.spike_counter.is_multiple_of(self.spike_stride as u64) {
                        self.spikes.push(s.time_secs);
                    }
                    self.spike_counter += 1;
                    if self.spikes.len() > MAX_SPIKE_MARKS {
                        let thinned: Vec<f64> = self.spikes.iter().step_by(2).copied().collect();
                        self.spikes = thinned;
                        self.spike_stride *= 2;
                    }
                }
            }
        }
        self.noise = locator.noise().copied();
        for r in results {
            let plot = self.contact(r);
            self.contacts.push(plot);
        }
        if let Some(earliest) = locator.earliest_pending_secs() {
            let keep_from = earliest - MARGIN_MAX_SECS;
            while self.recent.front().is_some_and(|s| s.time_secs < keep_from) {
                self.recent.pop_front();
            }
            if self.recent.len() < MAX_RECENT_SAMPLES / 8 {
                self.recent_stride = 1;
            }
        }
    }

    /// Clean samples kept now for the pictures of results still to come.
    pub fn retained_samples(&self) -> usize {
        self.recent.len()
    }

    /// The data of one result from the samples kept.
    fn contact(&self, r: &ContactResult) -> ContactPlot {
        let margin = margin_secs(r.t_end - r.t_start);
        let window_secs = (r.t_start - margin, r.t_end + margin);
        let differences = self.use_differences && r.baseline.is_some();
        let estimated = |s: &TimedWrench| {
            if differences {
                s.wrench - r.baseline.at(s.time_secs)
            } else {
                s.wrench
            }
        };
        let in_window = || {
            self.recent
                .iter()
                .filter(move |s| s.time_secs >= window_secs.0 && s.time_secs <= window_secs.1)
        };
        let in_event = || {
            self.recent
                .iter()
                .filter(|s| s.time_secs >= r.t_start && s.time_secs <= r.t_end)
        };
        let mut wrench = Envelope::new(CONTACT_MAX_BINS);
        for s in in_window() {
            wrench.push(s.time_secs, components(&s.wrench));
        }
        let peak = in_event().map(|s| estimated(s).force.norm()).fold(0.0, f64::max);
        let strong = |s: &&TimedWrench| estimated(s).force.norm() >= LINE_MIN_FORCE_SHARE * peak;
        let count = in_event().filter(strong).count();
        let step = count.div_ceil(MAX_LINES).max(1);
        let lines = in_event()
            .filter(strong)
            .step_by(step)
            .filter_map(|s| LineOfAction::from_wrench(&estimated(s)).ok())
            .collect();
        let mut residual_n_m = Envelope::new(CONTACT_MAX_BINS);
        if let Some(p) = r.estimate.point() {
            for s in in_event() {
                let w = estimated(s);
                residual_n_m.push(s.time_secs, [w.torque_residual(&p).norm()]);
            }
        }
        wrench.shrink_to_fit();
        residual_n_m.shrink_to_fit();
        ContactPlot {
            result: *r,
            window_secs,
            wrench,
            lines,
            residual_n_m,
            differences,
        }
    }

    /// Ends the collection: the data in time order of the contacts (the
    /// order of the JSON's `contacts`).
    pub fn finish(mut self) -> PlotData {
        self.contacts
            .sort_by(|a, b| a.result.t_start.total_cmp(&b.result.t_start));
        PlotData {
            timeline: self.timeline,
            spikes_secs: self.spikes,
            spikes: self.spike_counter,
            contacts: self.contacts,
            noise: self.noise,
            mesh_outline: None,
        }
    }
}

/// Everything the pictures are drawn from.
#[derive(Debug, Clone)]
pub struct PlotData {
    /// The clean wrench over the whole log, [`channels`] per bin.
    pub timeline: Envelope<8>,
    /// Times (s) of the spikes removed (every one, or evenly thinned when
    /// there were more than [`MAX_SPIKE_MARKS`]).
    pub spikes_secs: Vec<f64>,
    /// Spikes removed in all.
    pub spikes: u64,
    /// Per contact, in time order.
    pub contacts: Vec<ContactPlot>,
    /// The noise model of one sample (for the residuals' expected level).
    pub noise: Option<NoiseModel>,
    /// With `--tool-mesh`: the mesh's silhouette on each plane, drawn in
    /// the contact pictures (set after the collection).
    pub mesh_outline: Option<MeshOutline>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_envelope_stays_bounded_and_keeps_the_extremes() {
        let mut e: Envelope<1> = Envelope::new(64);
        let n = 100_000;
        for i in 0..n {
            let v = if i == 77_777 { 50.0 } else { (i as f64 * 0.01).sin() };
            e.push(i as f64, [v]);
        }
        assert!(e.bins().len() <= 64 && e.bins().len() > 32, "{}", e.bins().len());
        assert_eq!(e.bins().iter().map(|b| b.count).sum::<usize>(), n);
        let (lo, hi) = e.range(0).unwrap();
        assert_eq!(hi, 50.0);
        assert!((lo + 1.0).abs() < 1e-6, "{lo}");
        // Bins are contiguous and in order.
        for w in e.bins().windows(2) {
            assert!(w[0].t_last_secs < w[1].t_first_secs);
        }
        assert_eq!(e.bins()[0].t_first_secs, 0.0);
        assert_eq!(e.bins().last().unwrap().t_last_secs, (n - 1) as f64);
    }

    /// Presses of 0.6 s every 2 s at 1 kHz about a fixed point, in
    /// deterministic pseudo-noise.
    fn presses(seconds: usize) -> Vec<ftloc_core::Sample> {
        let point = nalgebra::Vector3::new(0.01, -0.02, 0.15);
        let mut rng = ftloc_seeded::SplitMix64::new(99);
        let mut noise = move || 0.01 * rng.symmetric();
        (0..seconds * 1000)
            .map(|i| {
                let t = i as f64 * 1e-3;
                let phase = t % 2.0;
                let load = if (1.0..1.6).contains(&phase) {
                    (std::f64::consts::PI * (phase - 1.0) / 0.6).sin() * 8.0
                } else {
                    0.0
                };
                let angle = 3.0 * t;
                let f = nalgebra::Vector3::new(0.3 * angle.cos(), 0.3 * angle.sin(), -1.0).normalize() * load;
                let m = point.cross(&f);
                let mut v = nalgebra::Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z);
                for k in 0..6 {
                    v[k] += noise() * if k < 3 { 1.0 } else { 0.01 };
                }
                ftloc_core::Sample::new(t, Wrench::from_vector(&v))
            })
            .collect()
    }

    /// Locates `samples` with the collector attached (the fits on their
    /// own thread when `background`): the results, the most samples the
    /// collector kept at once, its data.
    fn collect(samples: &[ftloc_core::Sample], background: bool) -> (Vec<ContactResult>, usize, PlotData) {
        let config = ftloc_core::LocateConfig::default();
        let mut locator = ContactLocator::new(config).unwrap();
        let mut collector = PlotCollector::new(config.use_differences);
        collector.attach(&mut locator);
        if background {
            locator.fit_in_background().unwrap();
        }
        let (mut results, mut most) = (Vec::new(), 0);
        for s in samples {
            let r = locator.push(s).unwrap();
            collector.after_push(&mut locator, r.iter());
            results.extend(r);
            most = most.max(collector.retained_samples());
        }
        let late: Vec<_> = locator
            .finish()
            .unwrap()
            .into_iter()
            .chain(std::iter::from_fn(|| locator.pop_ready()))
            .collect();
        collector.after_push(&mut locator, late.iter());
        results.extend(late);
        (results, most, collector.finish())
    }

    #[test]
    fn the_collector_keeps_few_samples_and_one_plot_per_contact() {
        let samples = presses(60);
        let (results, most, data) = collect(&samples, false);
        // 30 presses; the samples kept are a few seconds' worth, not the log.
        assert_eq!(results.len(), 30);
        assert!(most < 6000, "{most} samples kept");
        assert_eq!(data.contacts.len(), 30);
        assert_eq!(
            data.timeline.bins().iter().map(|b| b.count).sum::<usize>(),
            samples.len()
        );
        for c in &data.contacts {
            // The window covers the event and its margins, the residuals the event.
            let span = c.wrench.bins();
            assert!(span[0].t_first_secs <= c.result.t_start && span.last().unwrap().t_last_secs >= c.result.t_end);
            assert!(!c.lines.is_empty() && c.lines.len() <= MAX_LINES);
            assert_eq!(
                c.residual_n_m.bins().iter().map(|b| b.count).sum::<usize>(),
                c.result.event_samples
            );
        }
    }

    #[test]
    fn fits_in_the_background_give_the_same_pictures_data() {
        let samples = presses(30);
        let ((_, _, here), (_, most, behind)) = (collect(&samples, false), collect(&samples, true));
        assert_eq!(here.contacts.len(), 15);
        assert_eq!(format!("{:?}", here.contacts), format!("{:?}", behind.contacts));
        assert_eq!(format!("{:?}", here.timeline), format!("{:?}", behind.timeline));
        // Kept back to the earliest fit in flight: at most the 8 events
        // waiting for the fit thread, the one it fits, one done but not yet
        // collected and the one being detected, a press every 2 s, and the
        // margins (a slow fit thread, as in a debug build on a busy
        // machine, fills the queue: 19 599 seen).
        let bound = (8 + 3) * 2000 + 1000;
        assert!(most <= bound, "{most} samples kept");
    }

    #[test]
    fn margins_grow_with_the_event_within_bounds() {
        assert_eq!(margin_secs(0.01), MARGIN_MIN_SECS);
        assert!((margin_secs(0.8) - 0.2).abs() < 1e-12);
        assert_eq!(margin_secs(100.0), MARGIN_MAX_SECS);
    }
}
