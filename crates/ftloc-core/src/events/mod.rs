//! Contact events in a wrench stream: which stretches of the log are one
//! contact, and what level each is measured against.
//!
//! One design serves whole logs ([`crate::pipeline::ContactLocator`]: CSV,
//! bags) and control loops ([`crate::streaming::StreamingEstimator`]: `ftloc
//! live`): the [`Segmenter`]. Its stages, per sample:
//!
//! 1. **Spikes** ([`SpikeFilter`]): a Hampel filter with a look-ahead of `H`
//!    samples (default up to 3, at most 5 ms) removes isolated outliers of
//!    one to `H` samples, any size, any axis, before anything else sees
//!    them. They are counted, per event and per log.
//! 2. **Low-pass** (optional, [`crate::preprocess::LowPass`]).
//! 3. **Onset and end** ([`EventDetector`]): a noise-normalised statistic
//!    against the current quiet level, hysteresis, a 5 ms duration test,
//!    CUSUM refinement of the onset, and an end after `min_quiet_secs` (15
//!    ms) with no active sample: contacts 20 ms apart stay apart.
//! 4. **Baselines from the quiet on both sides** ([`level`]): the level an
//!    event is measured against is the Huber M-estimate of the quiet samples
//!    before it (up to `baseline_max_secs`, since the last level change) and
//!    after it (up to `post_baseline_secs`, or the next onset), interpolated
//!    linearly in time across the event ([`BaselineModel`]: exact for a
//!    linear drift). Each side's uncertainty (`Σ / n_eff`) goes into the
//!    point's covariance ([`crate::lsq::baseline_covariance`], once per side
//!    with the side's weights `1 - α`, `α`).
//! 5. **Events end at a stationary level, whatever it is**
//!    ([`Stationarity`]): when the wrench sits still for `settle_secs` (0.2
//!    s) at a level that is not the pre-contact one, the event's own moments
//!    decide (the *hold test*): when the offset from the pre-contact level
//!    `Δ = L - b` is a wrench whose line of action passes through the
//!    event's estimated point (`Δm - p × Δf` within its uncertainty, with
//!    a 1 % model tolerance, χ²(3) at p = 10⁻⁵), the contact is **holding**
//!    (press and hold): the event stays open, and `L` becomes the quiet level
//!    against which new onsets are detected. A later event that brings the
//!    wrench back to `b` is the hold's release and is merged into it (one
//!    event until release); one that returns to `L` was a contact on top of
//!    the hold and stays separate. Otherwise (no point yet, or a line that
//!    misses it) the **baseline moved** (a cable, a grasped part, a bias
//!    jump): the event ends before the settled stretch, is flagged
//!    [`EndKind::Shifted`], and `L` is the baseline from then on, so
//!    contacts on top of a persistent load are located against the level
//!    just before them. A settled level within `2 end_sigma` of `b` is a
//!    return (a small step, interpolated like a drift).
//! 6. **A stream that starts in contact**: when its first 50 ms are not
//!    stationary, the stream starts inside an event, which ends when the
//!    wrench settles; it is measured against the quiet level after it and
//!    flagged open at the start. A stream that ends inside an event (or a
//!    hold) closes it, measured against the level before it.
//!
//! Splitting an event whose samples are explained by one point first and
//! another after is done on the event's moments ([`split`]).
//!
//! # Limits
//! * A stream that starts inside a *still* press is taken to start quiet:
//!   the press's release then looks like a contact that holds (at the
//!   unloaded level), later contacts are measured against the unloaded level
//!   (correctly), and the release is reported at the end of the log.
//! * A contact whose force never turns and then stays still (a straight push
//!   and hold) cannot be told from a cable that catches: both end as a
//!   baseline shift, with their line of action.
//! * A wrench that keeps changing slowly (a wandering hold, a swaying cable
//!   on a moving robot) never settles: it stays one event until it returns.

pub mod config;
pub mod detector;
pub mod level;
mod ring;
pub mod segmenter;
pub mod spikes;
pub mod split;
pub mod stationarity;

pub use config::EventConfig;
pub use detector::{DetectorStatus, EventDetector};
pub use level::{BaselineModel, Level, QuietRing};
pub use segmenter::{EndKind, EventId, Notice, Segmenter};
pub use spikes::{Filtered, SpikeFilter};
pub use stationarity::Stationarity;
