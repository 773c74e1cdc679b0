//! What the locator warns about: [`LocatorWarning`], one variant per
//! case, with its numbers as fields and its text as [`std::fmt::Display`]
//! (no command-line flag names: a caller adds its own advice).

use std::fmt;

/// A warning of [`super::ContactLocator`]: nothing that stops the run, but
/// something a user should know about its results.
#[derive(Debug, Clone, PartialEq)]
pub enum LocatorWarning {
    /// The first non-finite sample (NaN or infinite), skipped; further ones
    /// are only counted ([`Self::NonFiniteTotal`]).
    NonFinite {
        /// Its time (s).
        time_secs: f64,
    },
    /// The first sample not later than its predecessor, skipped; further
    /// ones are only counted ([`Self::NotLaterTotal`]).
    NotLater {
        /// Its time (s).
        time_secs: f64,
        /// The previous sample's time (s).
        previous_secs: f64,
    },
    /// At the end: how many non-finite samples were skipped.
    NonFiniteTotal {
        /// The count.
        count: usize,
    },
    /// At the end: how many samples not later than their predecessor were
    /// skipped.
    NotLaterTotal {
        /// The count.
        count: usize,
    },
    /// A low-pass filter was asked for but the log is too short to know
    /// its sample rate: not applied.
    LowpassWithoutRate,
    /// The quietest part of the start-up window is not stationary: the
    /// noise came from sample-to-sample differences.
    StartsInContact {
        /// The start-up window (s).
        window_secs: f64,
        /// The quietest stretch's non-stationarity ratio.
        ratio: f64,
    },
    /// No noise level could be had from the start-up window: no contact
    /// can be detected.
    NoNoiseLevel {
        /// The start-up window (s).
        window_secs: f64,
        /// The samples in it.
        samples: usize,
        /// Why the estimate failed.
        reason: String,
    },
    /// An event too short to localise, skipped.
    TooFewSamples {
        /// The event's start (s).
        t_start_secs: f64,
        /// Its samples.
        samples: usize,
    },
}

impl LocatorWarning {
    /// A stable snake_case name of the case, for machine-readable output.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::NonFinite { .. } => "non_finite_sample",
            Self::NotLater { .. } => "sample_not_later",
            Self::NonFiniteTotal { .. } => "non_finite_samples_total",
            Self::NotLaterTotal { .. } => "samples_not_later_total",
            Self::LowpassWithoutRate => "lowpass_without_rate",
            Self::StartsInContact { .. } => "starts_in_contact",
            Self::NoNoiseLevel { .. } => "no_noise_level",
            Self::TooFewSamples { .. } => "event_too_short",
        }
    }
}

impl fmt::Display for LocatorWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NonFinite { time_secs } => write!(
                f,
                "non-finite sample (NaN or infinite) at t = {time_secs} s skipped; further ones are counted"
            ),
            Self::NotLater {
                time_secs,
                previous_secs,
            } => write!(
                f,
                "sample at t = {time_secs} s is not later than the previous one ({previous_secs} s): skipped; \
                 further ones are counted"
            ),
            Self::NonFiniteTotal { count } => write!(f, "{count} non-finite sample(s) skipped in total"),
            Self::NotLaterTotal { count } => {
                write!(f, "{count} sample(s) not later than their predecessor skipped in total")
            }
            Self::LowpassWithoutRate => {
                write!(
                    f,
                    "the sample rate is unknown (fewer than 2 samples): low-pass filter not applied"
                )
            }
            Self::StartsInContact { window_secs, ratio } => write!(
                f,
                "the log seems to start inside a contact or with motion (the quietest part of the first \
                 {window_secs} s is not stationary: ratio {ratio:.1}); the noise was estimated from \
                 sample-to-sample differences instead: give the noise model explicitly if events look wrong"
            ),
            Self::NoNoiseLevel {
                window_secs,
                samples,
                reason,
            } => write!(
                f,
                "the noise level could not be estimated from the first {window_secs} s ({samples} samples): \
                 {reason}; no contact can be detected without it: give the noise model explicitly"
            ),
            Self::TooFewSamples { t_start_secs, samples } => write!(
                f,
                "the event at t = {t_start_secs:.6} s has {samples} sample(s): too few to localise, skipped"
            ),
        }
    }
}
