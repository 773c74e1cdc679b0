//! Splitting an event where its contact point changes: a slide to a new
//! place, or two touches with no quiet between them.
//!
//! # Test
//! For an event's (baseline-subtracted) samples `0..n`, a split keeps
//! `0..k₁` and `k₂..n` (`k₁ ≤ k₂`; the samples in between, at most
//! [`SplitConfig::max_gap_secs`], belong to neither: where two touches
//! overlap or the point slides, no single point explains them), each part
//! with its own point. Against the one-point fit of the kept samples
//! (chi-square `χ²₀`, `ν₀` degrees of freedom), the parts' fits give
//! `χ²₁ + χ²₂`, and the split is accepted when
//!
//! ```text
//! F = (Δ / 3) / ((χ²₁ + χ²₂) / ν),   Δ = χ²₀ - χ²₁ - χ²₂,   ν = ν₁ + ν₂
//! ```
//!
//! exceeds [`SplitConfig::min_f`] (default 15: with `ν` large, `3F` is
//! χ²(3) for a fixed split, and the maximum over the candidates needs a
//! Bonferroni-sized threshold, `P(χ²(3) > 45) ≈ 10⁻⁹`), and
//! * the split explains at least half of the one-point fit's excess
//!   `χ²₀ - ν₀` ([`SplitConfig::min_explained`]: a misfit spread over the
//!   whole event, such as an unmodelled inertia, is no change of point);
//! * both parts fix a point, more than [`SplitConfig::min_distance_m`] apart
//!   and distinct in their uncertainty ([`SplitConfig::min_separation_chi2`]);
//! * each part has [`SplitConfig::min_part_samples`] and lasts
//!   [`SplitConfig::min_part_secs`] (0.1 s: a shorter stretch is no contact
//!   of its own, and with little turn of the force it would claim a point it
//!   cannot fix);
//! * each part's wrench is a point contact's: its mean pitch within
//!   [`SplitConfig::pitch_sigma`] of its noise or under
//!   [`SplitConfig::max_part_pitch_m`] (two touches at once are a force and
//!   a couple);
//! * each part is explained by its point: reduced chi-square at most
//!   [`SplitConfig::max_part_reduced_chi_square`], or a quarter of the
//!   one-point fit's (two simultaneous contacts are no change of point).
//!
//! Normalising by the parts' own residual makes the test insensitive to a
//! noise model that is a little optimistic. Among the accepted candidates the
//! one with the largest `F` wins: leaving out samples that fit neither point
//! raises it, leaving out good ones lowers the evidence and it. The parts are split again (binary segmentation,
//! Vostrikova 1981) up to [`SplitConfig::max_parts`].
//!
//! The candidates are block boundaries (at most [`SplitConfig::max_blocks`]
//! blocks per part) and the fits come from prefix sums of the moments: every
//! prefix and suffix is solved once, and each gap candidate needs one more
//! solve of the kept samples (closed form, [`crate::lsq::solve`]). It runs
//! only for events whose one-point fit has a reduced chi-square above
//! [`SplitConfig::min_reduced_chi_square`]: a single contact is not tested.

//! # References
//! * L. Yu. Vostrikova, "Detecting 'disorder' in multidimensional random
//!   processes", Soviet Math. Dokl. 24, 1981 (binary segmentation).

use std::ops::Range;

use crate::lsq::{self, LsqConfig};
use crate::moments::WrenchMoments;
use crate::noise::NoiseModel;
use crate::wrench::Wrench;

/// Settings of [`find_parts`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SplitConfig {
    /// Smallest F-statistic that splits (module docs). Default 15.
    pub min_f: f64,
    /// Smallest distance (m) between the two parts' points. Default 0.002.
    pub min_distance_m: f64,
    /// Fewest samples per part. Default 20.
    pub min_part_samples: usize,
    /// Shortest part (s). Default 0.1 s: a stretch shorter than a tap is
    /// not a contact of its own (the moving stretch of a slide, the overlap
    /// of two touches), and a short part with little turn of the force would
    /// claim a point it cannot fix.
    pub min_part_secs: f64,
    /// Longest stretch (s) left out between two parts: where two touches
    /// overlap, or the point slides, the samples fit neither point. Default
    /// 0.2 s.
    pub max_gap_secs: f64,
    /// A part whose mean pitch exceeds `pitch_sigma` of its noise and
    /// `max_part_pitch_m` is a force with a couple (two contacts at once), not
    /// a point: it does not make a part. Defaults 5 and 0.002 m (the flags'
    /// thresholds).
    pub pitch_sigma: f64,
    /// See `pitch_sigma`.
    pub max_part_pitch_m: f64,
    /// Most parts per event. Default 2: a slide or two touches; a third part
    /// would be cut out of the stretch where the point moves, whose fit is
    /// not to be trusted.
    pub max_parts: usize,
    /// Most candidate blocks per tested part. Default 128.
    pub max_blocks: usize,
    /// Only events whose one-point fit has a larger reduced chi-square are
    /// tested. Default 1.5.
    pub min_reduced_chi_square: f64,
    /// Each part must be explained by its point: its reduced chi-square at
    /// most this, or a quarter of the unsplit one's if larger (a split that
    /// leaves both parts unexplained, e.g. two simultaneous contacts, is no
    /// change of point). Default 3.
    pub max_part_reduced_chi_square: f64,
    /// The split must explain at least this fraction of the unsplit fit's
    /// excess chi-square `χ²₀ - ν₀` (a misfit spread over the whole event, an
    /// unmodelled inertia, is no change of point). Default 0.5.
    pub min_explained: f64,
    /// The two points must differ by this much in their combined
    /// uncertainty: `(p₁ - p₂)ᵀ (C₁ + C₂)⁻¹ (p₁ - p₂)`. Default 25.
    pub min_separation_chi2: f64,
}

impl Default for SplitConfig {
    fn default() -> Self {
        Self {
            min_f: 15.0,
            min_distance_m: 0.002,
            min_part_samples: 20,
            min_part_secs: 0.1,
            max_gap_secs: 0.2,
            pitch_sigma: 5.0,
            max_part_pitch_m: 0.002,
            max_parts: 2,
            max_blocks: 128,
            min_reduced_chi_square: 1.5,
            max_part_reduced_chi_square: 3.0,
            min_explained: 0.5,
            min_separation_chi2: 25.0,
        }
    }
}

/// The parts (index ranges into `wrenches`, in order) of an event's
/// baseline-subtracted samples (at `times`) under `noise` (module docs): the
/// whole event when it is one contact. Samples between two parts (the
/// moving stretch of a slide, the overlap of two touches) belong to neither.
pub fn find_parts(wrenches: &[Wrench], times: &[f64], noise: &NoiseModel, config: &SplitConfig) -> Vec<Range<usize>> {
    let n = wrenches.len();
    let whole: Vec<Range<usize>> = std::iter::once(0..n).collect();
    let lsq = LsqConfig::new(*noise);
    // The shortest part and the longest gap in samples, from the event's
    // own rate.
    let span = match (times.first(), times.last()) {
        (Some(a), Some(b)) if n > 1 && b > a => b - a,
        _ => 0.0,
    };
    let per_sec = if span > 0.0 { (n - 1) as f64 / span } else { 0.0 };
    let config = &SplitConfig {
        min_part_samples: config
            .min_part_samples
            .max((config.min_part_secs * per_sec).ceil() as usize),
        ..*config
    };
    let max_gap = (config.max_gap_secs * per_sec).floor() as usize;
    if config.max_parts < 2 || n < 2 * config.min_part_samples.max(2) {
        return whole;
    }
    let Ok(one) = lsq::solve(&WrenchMoments::from_wrenches(wrenches), &lsq) else {
        return whole;
    };
    let red = one.diagnostics.reduced_chi_square();
    if !(red.is_finite() && red > config.min_reduced_chi_square) {
        return whole;
    }
    // Binary segmentation over a work list of parts.
    let mut work: Vec<Range<usize>> = std::iter::once(0..n).collect();
    let mut done: Vec<Range<usize>> = Vec::new();
    while let Some(part) = work.pop() {
        if done.len() + work.len() + 1 >= config.max_parts {
            done.push(part);
            continue;
        }
        match best_split(&wrenches[part.clone()], &lsq, config, max_gap) {
            Some((k1, k2)) => {
                work.push(part.start + k2..part.end);
                work.push(part.start..part.start + k1);
            }
            None => done.push(part),
        }
    }
    done.sort_unstable_by_key(|r| r.start);
    done
}

/// A candidate split of one part: `[0, k1)` and `[k2, n)`.
#[derive(Clone, Copy)]
struct Candidate {
    k1: usize,
    k2: usize,
    f: f64,
}

/// The accepted split of one part (`k1 <= k2`: the samples in between go to
/// neither side), if any: the one with the largest F-statistic (leaving out
/// samples that fit neither point raises it; leaving out good ones lowers
/// the evidence, and it).
fn best_split(wrenches: &[Wrench], lsq: &LsqConfig, config: &SplitConfig, max_gap: usize) -> Option<(usize, usize)> {
    let n = wrenches.len();
    let min_part = config.min_part_samples.max(2);
    if n < 2 * min_part {
        return None;
    }
    let blocks = config.max_blocks.clamp(2, n / min_part.max(1)).max(2);
    let bounds: Vec<usize> = (0..=blocks).map(|b| b * n / blocks).collect();
    // Prefix moments at the block boundaries.
    let mut prefix = Vec::with_capacity(blocks + 1);
    let mut acc = WrenchMoments::new();
    prefix.push(acc);
    for b in 0..blocks {
        for w in &wrenches[bounds[b]..bounds[b + 1]] {
            acc.push(w);
        }
        prefix.push(acc);
    }
    let total = prefix[blocks];
    let range = |i: usize, j: usize| {
        let mut m = prefix[j];
        m.subtract(&prefix[i]);
        m
    };
    // Fits of every prefix [0, bᵢ) and every suffix [bⱼ, n) once.
    // A part is a candidate only when its own wrench is a point contact:
    // a mean pitch within k σ (or under `max_part_pitch_m`) of none; a
    // superposition of two touches is a force and a couple.
    let fit = |m: &WrenchMoments| {
        let e = lsq::solve(m, lsq).ok()?;
        let h = e.diagnostics.mean_pitch_m.abs();
        let point_like = h <= config.max_part_pitch_m || h <= config.pitch_sigma * m.pitch_std(&lsq.noise);
        point_like.then_some(e)
    };
    let left: Vec<Option<crate::estimate::Estimate>> = (0..=blocks).map(|i| fit(&prefix[i])).collect();
    let right: Vec<Option<crate::estimate::Estimate>> = (0..=blocks).map(|j| fit(&range(j, blocks))).collect();
    let mut best: Option<Candidate> = None;
    for i in 1..blocks {
        if bounds[i] < min_part {
            continue;
        }
        for j in i..blocks {
            let gap = bounds[j] - bounds[i];
            if gap > max_gap || n - bounds[j] < min_part {
                break;
            }
            let (Some(l), Some(r)) = (&left[i], &right[j]) else {
                continue;
            };
            let mut kept = prefix[i];
            kept.merge(&range(j, blocks));
            let one = if j == i {
                lsq::solve(&total, lsq).ok()
            } else {
                lsq::solve(&kept, lsq).ok()
            };
            let Some(one) = one else { continue };
            let Some(f) = accepts(&one, l, r, config) else { continue };
            let better = best.is_none_or(|b| f > b.f);
            if better {
                best = Some(Candidate {
                    k1: bounds[i],
                    k2: bounds[j],
                    f,
                });
            }
        }
    }
    best.map(|c| (c.k1, c.k2))
}

/// Whether the two fits `l`, `r` split the one-point fit `one` of their
/// samples (module docs); the F-statistic when they do.
fn accepts(
    one: &crate::estimate::Estimate,
    l: &crate::estimate::Estimate,
    r: &crate::estimate::Estimate,
    config: &SplitConfig,
) -> Option<f64> {
    let (ld, rd, od) = (&l.diagnostics, &r.diagnostics, &one.diagnostics);
    let split_chi2 = ld.chi_square + rd.chi_square;
    let drop = od.chi_square - split_chi2;
    let dof = ld.dof + rd.dof;
    if !(drop.is_finite() && dof > 0.0 && split_chi2 > 0.0) {
        return None;
    }
    let f = (drop / 3.0) / (split_chi2 / dof);
    let part_limit = config.max_part_reduced_chi_square.max(0.25 * od.reduced_chi_square());
    let explained = ld.reduced_chi_square() <= part_limit && rd.reduced_chi_square() <= part_limit;
    let excess = od.chi_square - od.dof;
    let explains = excess > 0.0 && drop >= config.min_explained * excess;
    // Both parts must fix a point, distinctly.
    let far_enough = match (l.fix, r.fix) {
        (Some(a), Some(b)) => {
            let (ca, cb) = (a.covariance, b.covariance);
            let d = a.point - b.point;
            d.norm() > config.min_distance_m
                && (ca + cb)
                    .try_inverse()
                    .is_some_and(|w| d.dot(&(w * d)) >= config.min_separation_chi2)
        }
        _ => false,
    };
    (f > config.min_f && explains && far_enough && explained).then_some(f)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::test_support::{NoiseSampler, Rng};
    use nalgebra::{Point3, Vector3};

    fn noise() -> NoiseModel {
        NoiseModel::isotropic(0.05, 0.002).unwrap()
    }

    /// A 5 N force turning on a 20° cone (one turn in 50 samples) at the
    /// point `points[k]` for the `k`-th stretch of `lengths[k]` samples, with
    /// the model's noise; samples at `rate_hz`.
    fn contacts(points: &[Point3<f64>], lengths: &[usize], rate_hz: f64, seed: u64) -> (Vec<Wrench>, Vec<f64>) {
        let sampler = NoiseSampler::new(&noise());
        let mut rng = Rng::new(seed);
        let mut wrenches = Vec::new();
        for (p, &len) in points.iter().zip(lengths) {
            for _ in 0..len {
                let phi = std::f64::consts::TAU * wrenches.len() as f64 / 50.0;
                let theta = 20f64.to_radians();
                let f = 5.0 * Vector3::new(theta.sin() * phi.cos(), theta.sin() * phi.sin(), -theta.cos());
                wrenches.push(sampler.add(&mut rng, &Wrench::from_point_force(p, &f)));
            }
        }
        let times = (0..wrenches.len()).map(|i| i as f64 / rate_hz).collect();
        (wrenches, times)
    }

    fn p1() -> Point3<f64> {
        Point3::new(0.0, 0.0, 0.1)
    }

    fn p2() -> Point3<f64> {
        Point3::new(0.03, 0.01, 0.1)
    }

    /// The point of the least squares of a part, against its truth (5 sd).
    fn assert_locates(wrenches: &[Wrench], truth: &Point3<f64>) {
        let e = lsq::solve(&WrenchMoments::from_wrenches(wrenches), &LsqConfig::new(noise())).unwrap();
        assert!(e.nees(truth).unwrap() < 25.0, "{:?} {truth}", e.point());
    }

    /// A slide from one point to another 32 mm away, at a block boundary:
    /// two parts that meet there, each explained by its point.
    #[test]
    fn a_slide_is_split_where_the_point_changes() {
        let (w, t) = contacts(&[p1(), p2()], &[200, 200], 1000.0, 1);
        let parts = find_parts(&w, &t, &noise(), &SplitConfig::default());
        assert_eq!(parts, vec![0..200, 200..400]);
        assert_locates(&w[parts[0].clone()], &p1());
        assert_locates(&w[parts[1].clone()], &p2());
        // Between block boundaries (100 samples at 0.1 s): the stretch that
        // holds the change is left out, the rest kept.
        let (w, t) = contacts(&[p1(), p2()], &[150, 250], 1000.0, 2);
        assert_eq!(
            find_parts(&w, &t, &noise(), &SplitConfig::default()),
            vec![0..100, 200..400]
        );
        // With no gap allowed, a part that holds 50 samples of the other
        // point is not explained by its own: no split.
        let no_gap = SplitConfig {
            max_gap_secs: 0.0,
            ..SplitConfig::default()
        };
        assert_eq!(find_parts(&w, &t, &noise(), &no_gap), vec![0..400]);
        // At a block boundary no gap is needed.
        let (w, t) = contacts(&[p1(), p2()], &[200, 200], 1000.0, 1);
        assert_eq!(find_parts(&w, &t, &noise(), &no_gap), vec![0..200, 200..400]);
    }

    /// At 100 Hz the shortest part is `min_part_samples` (20), not 0.1 s'
    /// worth; the change at 75 lies in the gap between the parts.
    #[test]
    fn the_shortest_part_and_the_gap_follow_the_sample_rate() {
        // 7 blocks of 150 samples: 64 is a boundary.
        let (w, t) = contacts(&[p1(), p2()], &[64, 86], 100.0, 3);
        assert_eq!(
            find_parts(&w, &t, &noise(), &SplitConfig::default()),
            vec![0..64, 64..150]
        );
        // The same samples at 1 kHz are two parts of 64 and 86 ms: shorter
        // than a part (0.1 s).
        let t: Vec<f64> = t.iter().map(|x| x / 10.0).collect();
        assert_eq!(find_parts(&w, &t, &noise(), &SplitConfig::default()), vec![0..150]);
        // The rate is the span's, wherever the times start.
        let late: Vec<f64> = t.iter().map(|x| x + 100.0).collect();
        assert_eq!(find_parts(&w, &late, &noise(), &SplitConfig::default()), vec![0..150]);
        // Without times (or all at one time), by sample count alone.
        let none: Vec<f64> = vec![0.0; 150];
        assert_eq!(
            find_parts(&w, &none, &noise(), &SplitConfig::default()),
            vec![0..64, 64..150]
        );
        assert_eq!(
            find_parts(&w, &[], &noise(), &SplitConfig::default()),
            vec![0..64, 64..150]
        );
        assert_eq!(
            find_parts(&w[..39], &t[..39], &noise(), &SplitConfig::default()),
            vec![0..39]
        );
        assert_eq!(find_parts(&[], &[], &noise(), &SplitConfig::default()), vec![0..0]);
        // Two parts of exactly the shortest length (20 samples at 100 Hz).
        let (w, t) = contacts(&[p1(), p2()], &[20, 20], 100.0, 8);
        assert_eq!(
            find_parts(&w, &t, &noise(), &SplitConfig::default()),
            vec![0..20, 20..40]
        );
    }

    /// One contact, or a noise model too optimistic for the data (a misfit
    /// spread over the whole event): one part.
    #[test]
    fn one_contact_is_one_part() {
        let (w, t) = contacts(&[p1()], &[400], 1000.0, 4);
        assert_eq!(find_parts(&w, &t, &noise(), &SplitConfig::default()), vec![0..400]);
        let optimistic = NoiseModel::isotropic(0.02, 0.0008).unwrap();
        let e = lsq::solve(&WrenchMoments::from_wrenches(&w), &LsqConfig::new(optimistic)).unwrap();
        assert!(e.diagnostics.reduced_chi_square() > 4.0);
        assert_eq!(find_parts(&w, &t, &optimistic, &SplitConfig::default()), vec![0..400]);
    }

    /// Each condition of the test refuses the slide once it is set beyond
    /// what the slide gives; three points make three parts when allowed.
    #[test]
    fn each_condition_of_the_split_can_refuse_it() {
        let (w, t) = contacts(&[p1(), p2()], &[200, 200], 1000.0, 5);
        let fits: Vec<_> = [0..200, 200..400, 0..400]
            .into_iter()
            .map(|r| lsq::solve(&WrenchMoments::from_wrenches(&w[r]), &LsqConfig::new(noise())).unwrap())
            .collect();
        let (l, r, one) = (&fits[0], &fits[1], &fits[2]);
        assert!(
            accepts(one, l, r, &SplitConfig::default()).is_some(),
            "the slide is accepted"
        );
        // The F-statistic of the module docs, from the three fits.
        let (ld, rd, od) = (&l.diagnostics, &r.diagnostics, &one.diagnostics);
        let split_chi2 = ld.chi_square + rd.chi_square;
        let f = ((od.chi_square - split_chi2) / 3.0) / (split_chi2 / (ld.dof + rd.dof));
        let d = l.point().unwrap() - r.point().unwrap();
        let sep = d.dot(
            &((l.covariance().unwrap() + r.covariance().unwrap())
                .try_inverse()
                .unwrap()
                * d),
        );
        let part_red = l
            .diagnostics
            .reduced_chi_square()
            .max(r.diagnostics.reduced_chi_square());
        let one_red = one.diagnostics.reduced_chi_square();
        assert!(
            part_red < 2.0 && one_red > 10.0 && one_red < 150.0 && sep > 1000.0 && f > 100.0,
            "{part_red} {one_red} {sep} {f}"
        );
        let base = SplitConfig::default();
        let refusals = [
            SplitConfig { min_f: 2.0 * f, ..base },
            SplitConfig {
                min_distance_m: 2.0 * d.norm(),
                ..base
            },
            SplitConfig {
                min_separation_chi2: 2.0 * sep,
                ..base
            },
            SplitConfig {
                min_reduced_chi_square: 2.0 * one_red,
                ..base
            },
            SplitConfig {
                // The parts must explain more than the whole excess.
                min_explained: 2.0,
                ..base
            },
            SplitConfig {
                // A hundredth more than the whole excess of the one-point
                // fit: more than the slide explains.
                min_explained: 1.01,
                ..base
            },
            SplitConfig { max_parts: 1, ..base },
            SplitConfig {
                // Both limits below the parts' own fit.
                max_part_reduced_chi_square: 0.5 * part_red,
                ..base
            },
            SplitConfig {
                // Pitch bounds the force-and-couple test cannot pass.
                pitch_sigma: -1.0,
                max_part_pitch_m: -1.0,
                ..base
            },
            SplitConfig {
                // Only a pitch of a millionth of its noise would do.
                pitch_sigma: 1e-6,
                max_part_pitch_m: -1.0,
                ..base
            },
        ];
        for (k, c) in refusals.iter().enumerate() {
            let limit = c.max_part_reduced_chi_square.max(0.25 * one_red);
            if k == 7 {
                // The quarter of the unsplit fit's chi-square still admits them.
                assert!(limit > part_red);
                assert_eq!(find_parts(&w, &t, &noise(), c).len(), 2, "{k}");
                continue;
            }
            assert_eq!(find_parts(&w, &t, &noise(), c), vec![0..400], "{k}: {c:?}");
        }
        // Each at the slide's own value (halved): split.
        let accepted = [
            SplitConfig { min_f: 0.5 * f, ..base },
            SplitConfig {
                min_distance_m: 0.5 * d.norm(),
                ..base
            },
            SplitConfig {
                min_separation_chi2: 0.5 * sep,
                ..base
            },
            SplitConfig {
                min_reduced_chi_square: 0.5 * one_red,
                ..base
            },
            SplitConfig {
                min_explained: 0.9,
                ..base
            },
            SplitConfig {
                // The split explains the whole excess of the one-point fit
                // (its parts fit to their noise) but not its whole χ².
                min_explained: 0.99,
                ..base
            },
            SplitConfig {
                // A point part by its pitch's noise alone.
                max_part_pitch_m: -1.0,
                ..base
            },
        ];
        for c in &accepted {
            assert_eq!(find_parts(&w, &t, &noise(), c), vec![0..200, 200..400], "{c:?}");
        }
        // A third point 6 mm from the second: the first split (at the 30 mm
        // change) leaves a part of two points, explained within a quarter of
        // the unsplit misfit, that is split again. The middle contact is
        // longer than the longest gap (0.2 s).
        let p3 = p2() + Vector3::new(0.006, 0.0, 0.0);
        let (w, t) = contacts(&[p1(), p2(), p3], &[200, 300, 200], 1000.0, 6);
        let three = SplitConfig { max_parts: 3, ..base };
        let parts = find_parts(&w, &t, &noise(), &three);
        assert_eq!(parts.len(), 3, "{parts:?}");
        for ((part, truth), p) in parts.iter().zip([0..200, 200..500, 500..700]).zip([p1(), p2(), p3]) {
            assert!(
                part.start >= truth.start && part.end <= truth.end && part.len() >= 100,
                "{parts:?}"
            );
            assert_locates(&w[part.clone()], &p);
        }
        assert_eq!(find_parts(&w, &t, &noise(), &base).len(), 2);
    }
}
