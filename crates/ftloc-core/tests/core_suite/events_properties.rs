//! Seeded property tests of the spike filter and the event layer behind
//! [`ContactLocator`] (issue 9, item 1: a spike is not a contact): a spike of
//! any size (10⁻³ to 10⁴ times the axis' noise sd) on any axis at any sample
//! of a log with 2-3 contacts, or a burst of 2-3 such samples, changes
//! neither the number of events, nor any event's onset or end by more than
//! the debounce, nor any point by more than a fraction of its sigma, and it
//! is counted exactly when it exceeds the filter's threshold.
//!
//! # The fraction of sigma
//! The only difference the filter leaves between the log with the burst and
//! the log without is that the burst's samples are missing (removed as
//! spikes), or present with the burst added (too small to be removed). For
//! a generalised least-squares fit, `H = Σⱼ Jⱼᵀ W Jⱼ` (`Jⱼ = [fⱼ]×`, `W` the
//! inverse residual covariance), dropping sample `i` moves the point by
//! `δp = H₋ᵢ⁻¹ Jᵢᵀ W rᵢ`, whose size in the metric of the covariance `H⁻¹`
//! is at most `√hᵢ / (1 - hᵢ) · |rᵢ|_W`, with the leverage
//! `hᵢ = λmax(H^-½ Jᵢᵀ W Jᵢ H^-½)` (the `hᵢ` sum to at most 3, so
//! `hᵢ ≈ 3/N` for `N` alike samples: the `σ/√N` of one sample in `N`); a
//! sample kept but changed by `eᵢ` moves it by at most
//! `√hᵢ / (1 - hᵢ) · |eᵢ|_W`. The default (robust) estimator ends with a
//! least-squares fit of the samples whose whitened residual is at most 5
//! (Tukey `c = 5`, see [`ftloc_core::robust`]): a dropped sample had
//! `|rᵢ|_W ≤ 5`, and a kept one changed by at most `5 + 5`. So for each
//! contact
//!
//! ```text
//! |δp|_C ≤ F = L · R · √h_max / (1 - h_max),   R = 10,  L the burst's length,
//! ```
//!
//! with `h_max` from the contact's noise-free forces at its true point under
//! the true noise: 0.005-0.010 for these contacts of 300-400 samples, so
//! `F = 0.72-1.0 σ` for one spike. One sample crossing the rejection radius
//! as the point moves (another `5 √h`) stays inside `R`. What a burst does
//! to a baseline is smaller: one quiet sample of the `n_b ≳ 250` behind a
//! level moves it by at most `1.345 σ / n_b` per axis (Huber's bounded
//! influence), at most `√6 · 1.345 / √n_b ≈ 0.2` of the level's own share
//! of the covariance; a burst in the start-up window changes the estimated
//! noise by about one sample in a hundred (per-axis MAD), which rescales
//! the weights and the covariance by ~1 % and moves no point measurably.
//! `least_squares_too` holds plain least squares (no rejection) to the same
//! `F`: a spike the filter keeps enters it unbounded, and it fails
//! (ignored, with the measured failure).
//!
//! Measured (`PROPTEST_CASES=400 cargo test --release -p ftloc-core --test
//! events_properties`, 2-core shared Xeon): the robust point moved by a
//! median of 0.0008 σ, 0.15 σ at the 99th percentile and 0.37 σ at most
//! (0.23 of its `F`) over 2005 event comparisons.
//!
//! # Onset and end
//! A burst sample removed at an event's first or last sample moves that
//! edge by one sample, and near the onset the CUSUM refinement's change
//! point may move within its early window of 8 samples (`pipeline_events.rs`
//! derives it). A sample the filter keeps (below its threshold) is signal
//! to the detector: in the `min_quiet_secs` (15 ms) after an event's last
//! active sample it is an active sample and holds the end, and just before
//! an onset it can start the event; an end is the last active sample, and
//! an event's active samples lie less than `min_quiet_secs` apart. So each
//! edge moves by at most `max(8 samples, min_quiet_secs)` and one sample:
//! 16 ms here. Measured as above: onsets moved in 4 of the 2005
//! comparisons, by at most 9 samples, ends in 2, by at most 3; with 8 logs
//! instead of 6, one end moved by 11 samples (a 9 sd fz sample the filter
//! kept, its 7-sample MAD being high by chance, 10 ms after the end).
//!
//! # Counting
//! The filter's documented rule ([`ftloc_core::events::spikes`]): sample `i`
//! is a spike when on some axis `|xᵢ - med| > k · max(σₐ, 1.4826 · MAD)` over
//! the window `i-3 ..= i+3` (truncated at the ends of the log), `k = 6`,
//! `σₐ` the noise the locator estimated. The increase of
//! [`ContactLocator::spikes`] must equal the change of that rule's verdicts
//! over the samples whose window holds a burst sample: a burst sample beyond
//! the threshold is counted, one below it is not.
//!
//! Fixed seeds (`RngSeed::Fixed`), no failure persistence, 20 cases for one
//! spike and 12 for bursts (`PROPTEST_CASES` runs more); each of the 6 logs
//! is run clean once.

use crate::pipeline_common;

use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};

use ftloc_core::noise_estimate::MAD_TO_SIGMA;
use ftloc_core::{ContactLocator, ContactResult, EventConfig, LocateConfig, Method, NoiseModel, Sample, Wrench};
use nalgebra::{Matrix3, Point3, Vector3, Vector6};
use pipeline_common::{CHI2_3_Q9999, Contact, LogBuilder, Profile, Rng, Sensor};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

/// Logs to draw from (each built and run clean once).
const LOGS: u64 = 6;
/// Half-width of the spike filter at 1 kHz (`EventConfig` defaults: 3
/// samples, at most 5 ms).
const HALF_WIDTH: usize = 3;
/// `EventConfig::spike_sigma` default.
const SPIKE_SIGMA: f64 = 6.0;
/// Whitened residual of a sample kept by the robust fit: at most Tukey's
/// `c = 5`; a kept sample changed from one kept value to another: `5 + 5`.
const RESIDUAL_BOUND: f64 = 10.0;
/// How far a removed burst sample may move an event's onset (samples: the
/// CUSUM's early window); a kept one moves an edge by up to
/// `min_quiet_secs` (module docs).
const EDGE_SAMPLES: f64 = 8.0;

/// A log of 2-3 presses: a point in a 4 × 4 × (8..20) cm tool volume, a
/// force of 6-14 N whose direction sweeps a cone of 20-30° half-angle
/// 0.5-1.5 times over 0.3-0.4 s, 0.3-0.4 s of quiet between the presses,
/// 0.4 s before the first (the locator's 0.3 s start-up window is quiet)
/// and 0.5 s after the last (its after-level).
fn log_builder(seed: u64) -> LogBuilder {
    let mut rng = Rng::new(1000 + seed);
    let contacts = 2 + (seed % 2) as usize;
    let mut t = 0.4;
    let mut end = t;
    let mut presses = Vec::new();
    for _ in 0..contacts {
        let point = Point3::new(
            0.04 * (rng.uniform() - 0.5),
            0.04 * (rng.uniform() - 0.5),
            0.08 + 0.12 * rng.uniform(),
        );
        let duration = 0.3 + 0.1 * rng.uniform();
        let mut c = Contact::press(point, t, duration);
        c.profile = Profile::Press {
            peak_n: 6.0 + 8.0 * rng.uniform(),
            ramp_secs: 0.05,
        };
        c.axis = Vector3::new(rng.uniform() - 0.5, rng.uniform() - 0.5, -2.0).normalize();
        c.cone_rad = (20.0 + 10.0 * rng.uniform()).to_radians();
        c.turns = 0.5 + rng.uniform();
        presses.push(c);
        end = t + duration;
        t = end + 0.3 + 0.1 * rng.uniform();
    }
    presses
        .into_iter()
        .fold(LogBuilder::new(Sensor::default(), end + 0.5), LogBuilder::contact)
}

/// What a run of the locator gives.
#[derive(Debug, Clone)]
struct Run {
    results: Vec<ContactResult>,
    spikes: u64,
    noise: NoiseModel,
}

fn run(samples: &[Sample], method: Method) -> Run {
    let config = LocateConfig {
        method,
        ..LocateConfig::default()
    };
    let mut locator = ContactLocator::new(config).expect("default settings");
    let mut results = Vec::new();
    for s in samples {
        results.extend(locator.push(s).expect("clean input"));
    }
    results.extend(locator.finish().expect("clean input"));
    while let Some(r) = locator.pop_ready() {
        results.push(r);
    }
    results.sort_by(|a, b| a.t_start.total_cmp(&b.t_start));
    let noise = *locator.noise().expect("the noise is estimated from the quiet start");
    Run {
        results,
        spikes: locator.spikes(),
        noise,
    }
}

/// A log, its samples, its clean run and each contact's `h_max`.
struct Clean {
    builder: LogBuilder,
    samples: Vec<Sample>,
    run: Run,
    h_max: Vec<f64>,
}

/// Clean runs by (log, least squares?).
type CleanRuns = HashMap<(u64, bool), Arc<Clean>>;

/// The clean log `seed` for `method`, built and run once per test binary.
fn clean(seed: u64, method: Method) -> Arc<Clean> {
    static CACHE: OnceLock<Mutex<CleanRuns>> = OnceLock::new();
    let key = (seed, method == Method::Lsq);
    let cache = CACHE.get_or_init(|| Mutex::new(HashMap::new()));
    if let Some(c) = cache.lock().unwrap().get(&key) {
        return Arc::clone(c);
    }
    let builder = log_builder(seed);
    let samples = builder.build(seed);
    let run = run(&samples, method);
    assert_eq!(
        run.results.len(),
        builder.contacts.len(),
        "log {seed}: the clean log must give one event per contact: {:?}",
        run.results
    );
    let noise = builder.sensor.noise();
    let h_max = (0..builder.contacts.len())
        .map(|k| max_leverage(&builder.contact_forces(k, 0.0), &builder.contacts[k].point_m, &noise))
        .collect();
    let c = Arc::new(Clean {
        builder,
        samples,
        run,
        h_max,
    });
    cache.lock().unwrap().insert(key, Arc::clone(&c));
    c
}

/// `max_i λmax(H^-½ Jᵢᵀ W Jᵢ H^-½)`, `Jᵢ = [fᵢ]×`, `H = Σ Jᵢᵀ W Jᵢ`,
/// `W = Σr(p)⁻¹` (module docs).
fn max_leverage(forces: &[Vector3<f64>], point: &Point3<f64>, noise: &NoiseModel) -> f64 {
    let w = noise
        .residual_covariance(point)
        .try_inverse()
        .expect("a noise model is positive definite");
    let info = |f: &Vector3<f64>| -> Matrix3<f64> {
        let j = f.cross_matrix();
        j.transpose() * w * j
    };
    let h: Matrix3<f64> = forces.iter().map(info).sum();
    let eig = h.symmetric_eigen();
    let inv_sqrt = eig.eigenvectors
        * Matrix3::from_diagonal(&eig.eigenvalues.map(|l| 1.0 / l.sqrt()))
        * eig.eigenvectors.transpose();
    forces
        .iter()
        .map(|f| (inv_sqrt * info(f) * inv_sqrt).symmetric_eigen().eigenvalues.max())
        .fold(0.0, f64::max)
}

/// One sample of a burst: axis (0-5: fx..tz), log10 of the size in units of
/// the axis' noise sd, sign.
type Hit = (usize, f64, bool);

/// The filter's documented rule at sample `i` of `samples` (module docs).
fn rule_flags(samples: &[Sample], i: usize, sigma: &[f64; 6]) -> bool {
    let lo = i.saturating_sub(HALF_WIDTH);
    let hi = (i + HALF_WIDTH + 1).min(samples.len());
    if hi - lo < 3 {
        return false;
    }
    let x = samples[i].wrench.to_vector();
    (0..6).any(|a| {
        let mut v: Vec<f64> = samples[lo..hi].iter().map(|s| s.wrench.to_vector()[a]).collect();
        let med = median(&mut v);
        let mut dev: Vec<f64> = v.iter().map(|y| (y - med).abs()).collect();
        let mad = median(&mut dev);
        (x[a] - med).abs() > SPIKE_SIGMA * sigma[a].max(MAD_TO_SIGMA * mad)
    })
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn sigmas(noise: &NoiseModel) -> [f64; 6] {
    let f = noise.force_std_n();
    let m = noise.torque_std_n_m();
    [f.x, f.y, f.z, m.x, m.y, m.z]
}

/// Adds the burst `hits` at rows `first..` of log `seed` and checks every
/// property (module docs) against the clean run.
fn check_burst(seed: u64, first: usize, hits: &[Hit], method: Method) -> Result<(), TestCaseError> {
    let clean = clean(seed, method);
    let n = clean.samples.len();
    assert!(first + hits.len() <= n, "the burst lies in the log");
    let sd = [
        clean.builder.sensor.force_std_n,
        clean.builder.sensor.force_std_n,
        clean.builder.sensor.force_std_n,
        clean.builder.sensor.torque_std_n_m,
        clean.builder.sensor.torque_std_n_m,
        clean.builder.sensor.torque_std_n_m,
    ];
    let mut samples = clean.samples.clone();
    for (k, &(axis, log_size, positive)) in hits.iter().enumerate() {
        let mut v = Vector6::zeros();
        v[axis] = if positive { 1.0 } else { -1.0 } * 10f64.powf(log_size) * sd[axis];
        let s = &mut samples[first + k];
        s.wrench = s.wrench + Wrench::from_vector(&v);
    }
    let spiked = run(&samples, method);
    let dt = 1.0 / clean.builder.sensor.rate_hz;
    let what = format!(
        "log {seed}, burst at rows {first}.. (t = {:.3} s): {hits:?}",
        first as f64 * dt
    );

    // Counted exactly when the rule says so.
    let sigma = sigmas(&spiked.noise);
    let clean_sigma = sigmas(&clean.run.noise);
    let lo = first.saturating_sub(HALF_WIDTH);
    let hi = (first + hits.len() + HALF_WIDTH).min(n);
    let expected: i64 = (lo..hi)
        .map(|i| i64::from(rule_flags(&samples, i, &sigma)) - i64::from(rule_flags(&clean.samples, i, &clean_sigma)))
        .sum();
    let counted = spiked.spikes as i64 - clean.run.spikes as i64;
    prop_assert_eq!(counted, expected, "{}: spikes counted vs the filter's rule", what);

    // The same events, their ends within a few samples, their points within F sigma.
    prop_assert_eq!(
        spiked.results.len(),
        clean.run.results.len(),
        "{}: events {:?} vs {:?}",
        what,
        spiked.results.iter().map(|r| (r.t_start, r.t_end)).collect::<Vec<_>>(),
        clean
            .run
            .results
            .iter()
            .map(|r| (r.t_start, r.t_end))
            .collect::<Vec<_>>()
    );
    let edge = (EDGE_SAMPLES * dt).max(EventConfig::default().min_quiet_secs) + dt + 1e-9;
    for (k, (a, b)) in clean.run.results.iter().zip(&spiked.results).enumerate() {
        if std::env::var_os("FTLOC_PROPERTY_STATS").is_some() {
            let d = b.estimate.point().zip(a.estimate.point()).map(|(q, p)| q - p);
            let moved = d
                .zip(a.estimate.covariance())
                .map(|(d, c)| d.dot(&(c.try_inverse().unwrap() * d)).sqrt());
            let h = clean.h_max[k];
            eprintln!(
                "STATS {} {} moved {:.4} bound {:.4} dt0 {:.0} dt1 {:.0} counted {}",
                method,
                hits.len(),
                moved.unwrap_or(f64::NAN),
                hits.len() as f64 * RESIDUAL_BOUND * h.sqrt() / (1.0 - h),
                (b.t_start - a.t_start) / dt,
                (b.t_end - a.t_end) / dt,
                counted
            );
        }
        prop_assert!(
            (a.t_start - b.t_start).abs() <= edge && (a.t_end - b.t_end).abs() <= edge,
            "{}: event {} {:.4}-{:.4} s became {:.4}-{:.4} s",
            what,
            k,
            a.t_start,
            a.t_end,
            b.t_start,
            b.t_end
        );
        let (Some(p), Some(q), Some(c)) = (a.estimate.point(), b.estimate.point(), a.estimate.covariance()) else {
            prop_assert!(
                a.estimate.point().is_none() && b.estimate.point().is_none(),
                "{}: event {} observable in one run only",
                what,
                k
            );
            continue;
        };
        let d = q - p;
        let moved = d
            .dot(&(c.try_inverse().expect("a covariance is positive definite") * d))
            .sqrt();
        let h = clean.h_max[k];
        let bound = hits.len() as f64 * RESIDUAL_BOUND * h.sqrt() / (1.0 - h);
        prop_assert!(
            moved <= bound,
            "{}: event {} point moved {:.3} sigma ({:.2e} m), bound {:.3} (h_max {:.4})",
            what,
            k,
            moved,
            d.norm(),
            bound,
            h
        );
    }
    Ok(())
}

/// Fixed seed, no failure persistence; `PROPTEST_CASES` (default `cases`)
/// runs more.
/// The first row of a burst of `len` samples at `position` in log `seed`.
fn row(seed: u64, position: prop::sample::Index, len: usize) -> usize {
    let n = (log_builder(seed).duration_secs * Sensor::default().rate_hz).round() as usize;
    position.index(n - len + 1)
}

fn config(cases: u32) -> Config {
    Config {
        cases: std::env::var("PROPTEST_CASES")
            .ok()
            .and_then(|v| v.parse().ok())
            .unwrap_or(cases),
        failure_persistence: None,
        rng_seed: RngSeed::Fixed(0x5EED_0009),
        ..Config::default()
    }
}

fn hit() -> impl Strategy<Value = Hit> {
    (0usize..6, -3.0f64..=4.0, any::<bool>())
}

proptest! {
    #![proptest_config(config(20))]

    /// One spike, robust (the default method).
    #[test]
    fn a_spike_of_any_size_anywhere_changes_nothing_but_its_count(
        seed in 0..LOGS,
        position in any::<prop::sample::Index>(),
        spike in hit(),
    ) {
        check_burst(seed, row(seed, position, 1), &[spike], Method::Robust)?;
    }
}

proptest! {
    #![proptest_config(config(400))]

    /// One spike, plain least squares (no rejection in the estimator): 400
    /// cases, since what breaks it is rare among the drawn spikes (one inside
    /// a contact, on an axis that changes fast there, of 20-40 sd).
    #[test]
    #[ignore = "measured failure (main at 735cc5c; the minimal input proptest's shrinking finds): log 2, \
                row 1303 (t = 1.303 s, inside contact 1), fx - 10^1.4925 sd (-1.55 N, 31 sd): the filter keeps \
                it (fx turns fast there) and the lsq point moves 1.62 sigma (0.062 mm), bound 0.99 (h_max \
                0.0096); see least_squares_and_a_kept_27_sd_spike_in_a_contact"]
    fn least_squares_too(
        seed in 0..LOGS,
        position in any::<prop::sample::Index>(),
        spike in hit(),
    ) {
        check_burst(seed, row(seed, position, 1), &[spike], Method::Lsq)?;
    }
}

proptest! {
    #![proptest_config(config(12))]

    /// A burst of 2-3 consecutive samples, robust.
    #[test]
    fn a_burst_of_two_or_three_samples_changes_nothing_but_its_count(
        seed in 0..LOGS,
        position in any::<prop::sample::Index>(),
        hits in prop::collection::vec(hit(), 2..=3),
    ) {
        check_burst(seed, row(seed, position, hits.len()), &hits, Method::Robust)?;
    }
}

/// The logs themselves: one event per contact, each point within the
/// family-wise 0.9999 ellipsoid of its own covariance (the properties
/// compare against these runs, so they must be sound), and `h_max` in the
/// range the module docs use.
#[test]
fn the_clean_logs_are_located() {
    for seed in 0..LOGS {
        let c = clean(seed, Method::Robust);
        for (k, r) in c.run.results.iter().enumerate() {
            let truth = c.builder.contacts[k].point_m;
            let nees = r.estimate.nees(&truth).expect("observable");
            assert!(nees < CHI2_3_Q9999, "log {seed} contact {k}: NEES {nees}");
            assert!(r.flags.is_empty(), "log {seed} contact {k}: {:?}", r.flags);
            assert!(
                (0.004..0.012).contains(&c.h_max[k]),
                "log {seed} contact {k}: h_max {}",
                c.h_max[k]
            );
        }
    }
}

/// The smallest spike proptest's shrinking found that breaks the
/// least-squares bound (`least_squares_too`), as a plain regression test.
#[test]
#[ignore = "measured failure (main at 735cc5c): the filter keeps this 27 sd fx spike inside contact 0 \
            (1.4826 MAD of fx there is 3.3 sd) and the lsq point moves 1.17 sigma, bound 1.00"]
fn least_squares_and_a_kept_27_sd_spike_in_a_contact() {
    check_burst(4, 549, &[(0, 1.433_939_898_658_685_8, false)], Method::Lsq).unwrap();
}
