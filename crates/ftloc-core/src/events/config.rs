//! Settings of the event layer ([`super::Segmenter`], [`super::EventDetector`],
//! [`super::SpikeFilter`]).

use crate::error::{CoreError, Result};

/// Settings of contact event detection and segmentation.
///
/// The defaults are chosen for 100 Hz to 7 kHz sensors; the module docs of
/// [`crate::events`] give the reasons for each.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EventConfig {
    /// Mahalanobis radius (see [`super::detector`]: `d² ~ χ²(6)` when quiet)
    /// that starts an event. Default 7 (false-alarm rate `7.5·10⁻⁹` per
    /// sample, one per 37 h at 1 kHz, before the duration test).
    pub onset_sigma: f64,
    /// Mahalanobis radius above which a sample counts as in contact;
    /// `0 < end_sigma < onset_sigma`. Default 5 (`3.4·10⁻⁴` of quiet samples
    /// exceed it).
    pub end_sigma: f64,
    /// Events whose last active sample is less than this after the onset
    /// are dropped (bursts too long for the spike filter, too short for a
    /// contact). Default 0.005 s.
    pub min_duration_secs: f64,
    /// Debounce: an event ends after this long with no active sample.
    /// Default 0.015 s, so that contacts separated by 20 ms of quiet stay
    /// apart while the zero crossings of an impact's ringing (a few ms) do
    /// not split it.
    pub min_quiet_secs: f64,
    /// Time constant of the detector's drift tracking while quiet, and the
    /// length of the window before a candidate onset that gives the
    /// detector's reference level. Default 0.1 s. (The baselines subtracted
    /// for the estimate are longer and two-sided: `baseline_max_secs`.)
    pub baseline_secs: f64,
    /// Capacity of the detector's ring buffer of recent samples (onset
    /// refinement, the samples handed back with an onset, the settle
    /// window); `>= 2` for the detector alone, `>= 24` for the
    /// [`super::Segmenter`] (its settle window lies in it). Default 2048
    /// (0.29 s at 7 kHz, 2 s at 1 kHz).
    pub max_lookback_samples: usize,
    /// Longest quiet stretch, on each side of an event, from which its
    /// baselines are estimated (robustly). Default 1 s.
    pub baseline_max_secs: f64,
    /// How long to wait after an event's end for the quiet samples of its
    /// after-baseline (the wait stops earlier at the next onset). The event's
    /// result comes out this much after its end. Default 0.5 s.
    pub post_baseline_secs: f64,
    /// Capacity of the buffer of quiet samples for the baselines (caps
    /// `baseline_max_secs` at high rates). Default 8192.
    pub max_baseline_samples: usize,
    /// A wrench that stays at one level for this long during an event ends
    /// it (or, when the level is the contact still holding, suspends it):
    /// see [`super::Stationarity`]. Default 0.2 s.
    pub settle_secs: f64,
    /// Longest burst (samples) removed as a spike; 0 turns the spike filter
    /// off. Default 3. The filter delays the stream by this many samples.
    pub spike_max_samples: usize,
    /// Longest burst (s) removed as a spike: the half-width of the spike
    /// filter is `min(spike_max_samples, max(1, ⌊spike_max_secs · rate⌋))`,
    /// so that at low rates a short contact is not taken for a spike.
    /// Default 0.005 s.
    pub spike_max_secs: f64,
    /// A sample whose deviation from the local median exceeds this many
    /// local scales on any axis is a spike ([`super::SpikeFilter`]).
    /// Default 6.
    pub spike_sigma: f64,
}

impl Default for EventConfig {
    fn default() -> Self {
        Self {
            onset_sigma: 7.0,
            end_sigma: 5.0,
            min_duration_secs: 0.005,
            min_quiet_secs: 0.015,
            baseline_secs: 0.1,
            max_lookback_samples: 2048,
            baseline_max_secs: 1.0,
            post_baseline_secs: 0.5,
            max_baseline_samples: 8192,
            settle_secs: 0.2,
            spike_max_samples: 3,
            spike_max_secs: 0.005,
            spike_sigma: 6.0,
        }
    }
}

impl EventConfig {
    /// Checks the settings.
    ///
    /// # Errors
    /// [`CoreError::InvalidConfig`] naming the first bad setting.
    pub fn validate(&self) -> Result<()> {
        let bad = |name: &'static str, value: String, reason: &'static str| {
            Err(CoreError::InvalidConfig { name, value, reason })
        };
        if !(self.end_sigma.is_finite() && self.end_sigma > 0.0) {
            return bad("end_sigma", self.end_sigma.to_string(), "must be finite and > 0");
        }
        if !(self.onset_sigma.is_finite() && self.onset_sigma > self.end_sigma) {
            return bad(
                "onset_sigma",
                self.onset_sigma.to_string(),
                "must be finite and greater than end_sigma (hysteresis)",
            );
        }
        for (name, v) in [
            ("min_duration_secs", self.min_duration_secs),
            ("min_quiet_secs", self.min_quiet_secs),
            ("post_baseline_secs", self.post_baseline_secs),
            ("spike_max_secs", self.spike_max_secs),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(name, v.to_string(), "must be finite and >= 0");
            }
        }
        for (name, v) in [
            ("baseline_secs", self.baseline_secs),
            ("baseline_max_secs", self.baseline_max_secs),
            ("settle_secs", self.settle_secs),
            ("spike_sigma", self.spike_sigma),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return bad(name, v.to_string(), "must be finite and > 0");
            }
        }
        for (name, v, min) in [
            ("max_lookback_samples", self.max_lookback_samples, 2),
            ("max_baseline_samples", self.max_baseline_samples, 3),
        ] {
            if !(min..=(1 << 24)).contains(&v) {
                return bad(
                    name,
                    v.to_string(),
                    "must be in [2, 16777216] (3 for max_baseline_samples)",
                );
            }
        }
        if self.spike_max_samples > super::spikes::MAX_HALF_WIDTH {
            return bad(
                "spike_max_samples",
                self.spike_max_samples.to_string(),
                "must be at most 4 (longer bursts are events, not spikes)",
            );
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The name of the setting `validate` rejects, or `None` when it accepts.
    fn rejected(config: EventConfig) -> Option<&'static str> {
        match config.validate() {
            Ok(()) => None,
            Err(CoreError::InvalidConfig { name, .. }) => Some(name),
            Err(e) => panic!("not an InvalidConfig: {e}"),
        }
    }

    #[test]
    fn every_setting_is_checked_at_its_bounds_and_named() {
        let d = EventConfig::default();
        assert_eq!(rejected(d), None);
        let set = |f: fn(&mut EventConfig)| {
            let mut c = d;
            f(&mut c);
            c
        };
        let cases: Vec<(EventConfig, Option<&str>)> = vec![
            (set(|c| c.end_sigma = 0.0), Some("end_sigma")),
            (set(|c| c.end_sigma = -1.0), Some("end_sigma")),
            (set(|c| c.end_sigma = f64::NAN), Some("end_sigma")),
            (set(|c| c.end_sigma = 1e-9), None),
            (set(|c| c.onset_sigma = 5.0), Some("onset_sigma")),
            (set(|c| c.onset_sigma = 5.0 + 1e-9), None),
            (set(|c| c.onset_sigma = f64::INFINITY), Some("onset_sigma")),
            (set(|c| c.onset_sigma = f64::NAN), Some("onset_sigma")),
            (set(|c| c.min_duration_secs = 0.0), None),
            (set(|c| c.min_duration_secs = -1e-9), Some("min_duration_secs")),
            (set(|c| c.min_duration_secs = f64::INFINITY), Some("min_duration_secs")),
            (set(|c| c.min_quiet_secs = 0.0), None),
            (set(|c| c.min_quiet_secs = -1e-9), Some("min_quiet_secs")),
            (set(|c| c.post_baseline_secs = f64::NAN), Some("post_baseline_secs")),
            (set(|c| c.spike_max_secs = -1.0), Some("spike_max_secs")),
            (set(|c| c.baseline_secs = 0.0), Some("baseline_secs")),
            (set(|c| c.baseline_secs = 1e-9), None),
            (set(|c| c.baseline_secs = f64::INFINITY), Some("baseline_secs")),
            (set(|c| c.baseline_max_secs = -1.0), Some("baseline_max_secs")),
            (set(|c| c.settle_secs = 0.0), Some("settle_secs")),
            (set(|c| c.spike_sigma = f64::NAN), Some("spike_sigma")),
            (set(|c| c.max_lookback_samples = 1), Some("max_lookback_samples")),
            (set(|c| c.max_lookback_samples = 2), None),
            (set(|c| c.max_lookback_samples = 1 << 24), None),
            (
                set(|c| c.max_lookback_samples = (1 << 24) + 1),
                Some("max_lookback_samples"),
            ),
            (set(|c| c.max_baseline_samples = 2), Some("max_baseline_samples")),
            (set(|c| c.max_baseline_samples = 3), None),
            (
                set(|c| c.max_baseline_samples = (1 << 24) + 1),
                Some("max_baseline_samples"),
            ),
            (
                set(|c| c.spike_max_samples = super::super::spikes::MAX_HALF_WIDTH),
                None,
            ),
            (
                set(|c| c.spike_max_samples = super::super::spikes::MAX_HALF_WIDTH + 1),
                Some("spike_max_samples"),
            ),
            (set(|c| c.spike_max_samples = 0), None),
        ];
        for (config, expected) in cases {
            assert_eq!(rejected(config), expected, "{config:?}");
        }
    }
}
