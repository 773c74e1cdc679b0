//! The result of one contact event, the same for
//! [`crate::pipeline::ContactLocator`] and
//! [`crate::streaming::StreamingEstimator`]: times, the estimate, the
//! baseline it was measured against, what was removed, and flags.

use std::fmt;

use crate::estimate::Estimate;
use crate::events::BaselineModel;

/// Something worth knowing about one contact's estimate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ContactFlag {
    /// Reduced chi-square or mean pitch far above a single point contact's
    /// (see [`crate::pipeline`]): a second contact, a torsion (soft finger),
    /// a slip, or a noise model that is too optimistic.
    SecondContactOrTorsion,
    /// A raw axis reached 99 % of its configured limit.
    Saturated,
    /// Fewer than `few_samples` samples.
    FewSamples,
    /// The event was longer than the buffer and was decimated.
    Decimated,
    /// The log started inside this contact: it is measured against the quiet
    /// level after it.
    OpenAtStart,
    /// The log ended inside this contact: it is measured against the quiet
    /// level before it.
    OpenAtEnd,
    /// The robust method rejected more than `max_outlier_fraction` of the
    /// samples.
    Outliers,
    /// The residuals were far above the noise model for most samples
    /// (unmodelled inertia, sensor gain errors, a too optimistic noise
    /// model): the covariance was scaled by the residuals' robust scale.
    ModelMismatch,
    /// The wrench settled at a new level that is not this contact holding
    /// (a cable, a grasped part, a moved tool): the new level is the
    /// baseline from then on, and this event is measured against the level
    /// before it only.
    BaselineShift,
    /// This event is a part of a longer one that was split where the contact
    /// point changed (a slide, two touches with no quiet between).
    Split,
}

impl ContactFlag {
    /// Every flag, in output order.
    pub const ALL: [ContactFlag; 10] = [
        ContactFlag::SecondContactOrTorsion,
        ContactFlag::Saturated,
        ContactFlag::FewSamples,
        ContactFlag::Decimated,
        ContactFlag::OpenAtStart,
        ContactFlag::OpenAtEnd,
        ContactFlag::Outliers,
        ContactFlag::ModelMismatch,
        ContactFlag::BaselineShift,
        ContactFlag::Split,
    ];

    /// The JSON / CLI name.
    pub fn as_str(&self) -> &'static str {
        match self {
            ContactFlag::SecondContactOrTorsion => "second_contact_or_torsion",
            ContactFlag::Saturated => "saturated",
            ContactFlag::FewSamples => "few_samples",
            ContactFlag::Decimated => "decimated",
            ContactFlag::OpenAtStart => "open_at_start",
            ContactFlag::OpenAtEnd => "open_at_end",
            ContactFlag::Outliers => "outliers",
            ContactFlag::ModelMismatch => "model_mismatch",
            ContactFlag::BaselineShift => "baseline_shift",
            ContactFlag::Split => "split",
        }
    }

    fn bit(self) -> u16 {
        1 << (self as u16)
    }
}

impl fmt::Display for ContactFlag {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// A set of [`ContactFlag`]s (`Copy`, no allocation), iterated in the fixed
/// order of [`ContactFlag::ALL`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Hash)]
pub struct ContactFlags(u16);

impl ContactFlags {
    /// No flag.
    pub const fn empty() -> Self {
        Self(0)
    }

    /// Adds a flag.
    pub fn insert(&mut self, flag: ContactFlag) {
        self.0 |= flag.bit();
    }

    /// Whether the flag is set.
    pub fn contains(&self, flag: ContactFlag) -> bool {
        self.0 & flag.bit() != 0
    }

    /// Whether no flag is set.
    pub fn is_empty(&self) -> bool {
        self.0 == 0
    }

    /// The flags set, in output order.
    pub fn iter(&self) -> impl Iterator<Item = ContactFlag> + '_ {
        ContactFlag::ALL.into_iter().filter(|f| self.contains(*f))
    }
}

impl FromIterator<ContactFlag> for ContactFlags {
    fn from_iter<I: IntoIterator<Item = ContactFlag>>(iter: I) -> Self {
        let mut s = Self::empty();
        for f in iter {
            s.insert(f);
        }
        s
    }
}

/// One localised contact event.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactResult {
    /// Onset (s, the log's time base): the event's first sample.
    pub t_start: f64,
    /// The event's last sample (s).
    pub t_end: f64,
    /// The estimate, in the sensor frame; its covariance includes the
    /// baselines' uncertainty. `diagnostics.samples` is the number of
    /// samples used.
    pub estimate: Estimate,
    /// Largest force magnitude (N) of the estimated samples (of the
    /// baseline-subtracted force with differences).
    pub peak_force_n: f64,
    /// Flags.
    pub flags: ContactFlags,
    /// The quiet levels the event was measured against.
    pub baseline: BaselineModel,
    /// Samples of the event (before any decimation).
    pub event_samples: usize,
    /// Spikes removed inside the event.
    pub spikes: u64,
    /// Robust method: the fraction of samples it rejected.
    pub outlier_fraction: Option<f64>,
    /// Standard deviation (m) of the mean pitch from the noise model.
    pub pitch_std_m: f64,
    /// The mean wrench of the estimated samples with its covariance (the
    /// line of action's uncertainty, for a tool mesh); `None` from the
    /// streaming estimator.
    pub mean_wrench: Option<MeanWrench>,
}

/// The mean wrench of an event's estimated samples and its covariance under
/// the noise model: what fixes the event's line of action when the force
/// does not turn (the Plücker line of the mean wrench), with the
/// uncertainty a tool mesh needs to turn that line into a point
/// (crates/ftloc-mesh, docs/estimators.md).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeanWrench {
    /// The mean of the (baseline-subtracted, with differences) wrenches the
    /// estimate was computed from, unweighted.
    pub wrench: crate::wrench::Wrench,
    /// Its 6×6 covariance `[force; torque]` (N², N²·m, N²·m²): the sensor
    /// noise `Σ / n` of the `n` samples plus each baseline level's share
    /// `κ̄² Σ / n_level`, `κ̄` the mean weight of that level in the samples'
    /// baselines. Filtering (`--lowpass`) correlates samples and is not in it.
    pub covariance: nalgebra::Matrix6<f64>,
}

impl MeanWrench {
    /// The mean and covariance of `wrenches` (already baseline-subtracted,
    /// taken at `times`) under `noise`, with the uncertainty of `baseline`'s
    /// levels when `baseline` is given; `None` for no sample.
    pub fn of(
        wrenches: &[crate::wrench::Wrench],
        times: &[f64],
        noise: &crate::noise::NoiseModel,
        baseline: Option<&BaselineModel>,
    ) -> Option<Self> {
        let n = wrenches.len();
        if n == 0 {
            return None;
        }
        let sum = wrenches
            .iter()
            .fold(nalgebra::Vector6::zeros(), |acc, w| acc + w.to_vector());
        let mut covariance = *noise.covariance() / n as f64;
        if let Some(model) = baseline {
            let alpha_mean = times.iter().map(|t| model.after_weight(*t)).sum::<f64>() / n as f64;
            for (level, weight) in [(&model.before, 1.0 - alpha_mean), (&model.after, alpha_mean)] {
                if let Some(level) = level
                    && level.effective_samples > 0.0
                {
                    covariance += *noise.covariance() * (weight * weight / level.effective_samples);
                }
            }
        }
        Some(Self {
            wrench: crate::wrench::Wrench::from_vector(&(sum / n as f64)),
            covariance,
        })
    }
}
