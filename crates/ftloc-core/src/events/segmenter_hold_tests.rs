//! Tests of the segmenter's settle and hold code (issue 19's mutants of
//! `samples_at_level`, `distance`, `settle_check`, `end_active`,
//! `close_held`, `holds` and `close_all`): the hold test's statistics in
//! each regime of its covariance, the settled stretch's count against the
//! detector's active rule, the return distance, and a hold at the end of a
//! stream.

use super::tests::{noise, off, point, press, press_then_shift, segment, segmenter, stream};
use super::*;
use crate::test_support::{NoiseSampler, Rng};
use nalgebra::{Point3, Vector3, Vector6};

/// A sensor bias: the hold test works on differences from the pre-contact
/// level, wherever that is.
fn bias() -> Wrench {
    Wrench::new(Vector3::new(30.0, -20.0, 50.0), Vector3::new(1.0, 0.5, -2.0))
}

/// A point near the sensor's origin (the model tolerance, 1 % of
/// `|p| |Δf|`, is small there).
fn near_point() -> Point3<f64> {
    Point3::new(0.01, -0.02, 0.03)
}

/// An event's way in with moments `moments` of the differences from
/// `reference`.
fn active(reference: Wrench, moments: WrenchMoments) -> Active {
    Active {
        id: 0,
        t_start: 0.0,
        pre: None,
        reference,
        moments,
        open_at_start: false,
        held: false,
        since_active: 0,
    }
}

/// A settled level of `n_eff` effective samples: `reference + offset` plus
/// the level's noise (the model's `Σ / n_eff`, times `noise_scale²`).
fn settled(rng: &mut Rng, reference: &Wrench, offset: &Wrench, n_eff: f64, noise_scale: f64) -> Settled {
    let sampler = NoiseSampler::new(&noise().scaled(noise_scale * noise_scale / n_eff));
    Settled {
        wrench: sampler.add(rng, &(*reference + *offset)),
        effective_samples: n_eff,
        start_secs: 0.0,
    }
}

/// One regime of the hold test: how the way in, the hold and the level are
/// drawn.
#[derive(Clone, Copy)]
struct Regime {
    point: Point3<f64>,
    axis: Vector3<f64>,
    cone_deg: f64,
    samples: usize,
    peak_n: f64,
    /// The held force (the offset from the pre-contact level).
    hold_n: Vector3<f64>,
    n_eff: f64,
    /// The true noise of the sensor, in units of the model's.
    noise_scale: f64,
}

impl Regime {
    /// How many of `trials` seeded copies hold when the held force acts at
    /// `point + shift` with an extra couple `couple` (a true hold: both 0).
    fn held(&self, seed: u64, trials: usize, shift: &Vector3<f64>, couple: &Vector3<f64>) -> usize {
        self.held_with(seed, trials, shift, couple, &|w| w)
    }

    /// [`Self::held`] on a sensor that reads `sensor(w)` for a wrench `w`.
    fn held_with(
        &self,
        seed: u64,
        trials: usize,
        shift: &Vector3<f64>,
        couple: &Vector3<f64>,
        sensor: &dyn Fn(Wrench) -> Wrench,
    ) -> usize {
        let seg = segmenter();
        let mut rng = Rng::new(seed);
        let reference = bias();
        let mut held = 0;
        for _ in 0..trials {
            let a = self.way_in(&mut rng, sensor);
            let hold =
                Wrench::from_point_force(&(self.point + shift), &self.hold_n) + Wrench::new(Vector3::zeros(), *couple);
            let level = settled(&mut rng, &reference, &sensor(hold), self.n_eff, self.noise_scale);
            if seg.holds(&a, &level) {
                held += 1;
            }
        }
        held
    }

    /// The way into the contact: `samples` point forces turning three
    /// times about `axis` on a cone of half-angle `cone_deg`, magnitudes
    /// ramping up to `peak_n`, read by `sensor` on top of the bias with the
    /// sensor's noise. The moments are of the differences from the bias,
    /// as the segmenter keeps them.
    fn way_in(&self, rng: &mut Rng, sensor: &dyn Fn(Wrench) -> Wrench) -> Active {
        let sampler = NoiseSampler::new(&noise().scaled(self.noise_scale * self.noise_scale));
        let reference = bias();
        let axis = self.axis.normalize();
        let e1 = axis.cross(&Vector3::new(0.3, 0.5, 0.8)).normalize();
        let e2 = axis.cross(&e1);
        let tan = self.cone_deg.to_radians().tan();
        let mut moments = WrenchMoments::new();
        for k in 0..self.samples {
            let s = k as f64 / self.samples as f64;
            let phi = 2.0 * std::f64::consts::PI * 3.0 * s;
            let dir = (axis + (e1 * phi.cos() + e2 * phi.sin()) * tan).normalize();
            let f = dir * self.peak_n * (0.2 + 0.8 * s);
            let w = sampler.add(rng, &(reference + sensor(Wrench::from_point_force(&self.point, &f))));
            moments.push(&(w - reference));
        }
        active(reference, moments)
    }

    /// This regime with a held force of 5 N across the point's weakest
    /// direction ([`Self::weakest`], drawn with `seed`), with that sd (m)
    /// and direction.
    fn held_across_weakest(self, seed: u64) -> (Self, f64, Vector3<f64>) {
        let (sd, dir) = self.weakest(seed);
        let hold_n = dir.cross(&Vector3::new(1.0, 0.0, 0.0)).normalize() * 5.0;
        (Regime { hold_n, ..self }, sd, dir)
    }

    /// The point's weakest direction (from one way in) and its sd (m)
    /// under the model's noise: the median of the sds the fits of 51 way
    /// ins report along it (they vary by a factor of about 2 on a narrow
    /// cone of 30 samples).
    fn weakest(&self, seed: u64) -> (f64, Vector3<f64>) {
        let mut rng = Rng::new(seed);
        let model = Regime {
            noise_scale: 1.0,
            ..*self
        };
        let fix = |rng: &mut Rng| {
            let a = model.way_in(rng, &|w| w);
            let e = lsq::solve(&a.moments, &LsqConfig::new(noise())).unwrap();
            assert!(e.observable(), "{:?}", e.diagnostics);
            e
        };
        let dir = fix(&mut rng).diagnostics.weakest_direction;
        let mut sds: Vec<f64> = (0..51)
            .map(|_| {
                let c = fix(&mut rng).covariance().unwrap();
                dir.dot(&(c * dir)).sqrt()
            })
            .collect();
        sds.sort_by(f64::total_cmp);
        (sds[25], dir)
    }
}

/// The hold test where the settled level's noise dominates (a point near
/// the origin well determined by 400 samples on a 40° cone, a held force of
/// 0.5 N, a level of 10 effective samples): true holds pass (χ²(3) > 25.9 has p = 10⁻⁵), and a couple of
/// 10 sd of the level's torque residual does not.
#[test]
fn a_hold_on_a_noisy_level_is_judged_by_the_level_noise() {
    let r = Regime {
        point: near_point(),
        axis: Vector3::new(0.2, -0.1, -1.0),
        cone_deg: 40.0,
        samples: 400,
        peak_n: 5.0,
        hold_n: Vector3::new(0.3, 0.2, -0.3),
        n_eff: 10.0,
        noise_scale: 1.0,
    };
    let trials = 300;
    let held = r.held(31, trials, &Vector3::zeros(), &Vector3::zeros());
    assert!(held >= trials - 1, "{held} of {trials} true holds held");
    // 10 sd of the level's torque residual (at the true point) along x.
    let sd = (noise().residual_covariance(&r.point)[(0, 0)] / r.n_eff).sqrt();
    let held = r.held(32, 100, &Vector3::zeros(), &Vector3::new(10.0 * sd, 0.0, 0.0));
    assert!(held <= 3, "{held} of 100 holds 10 level sd off held");
    // At 2 sd it is a hold.
    let held = r.held(33, 100, &Vector3::zeros(), &Vector3::new(2.0 * sd, 0.0, 0.0));
    assert!(held >= 99, "{held} of 100 holds 2 level sd off held");
}

/// The hold test where the point's uncertainty dominates (30 samples of up
/// to 4 N on a 3° cone: the point is known to a few mm along the force; the
/// held force turned across that direction; a level of 500 samples): true holds pass, a hold 10 sd off the point along its
/// weakest direction does not, one 2 sd off does.
#[test]
fn a_short_way_in_is_judged_by_the_points_covariance() {
    let r = Regime {
        point: near_point(),
        axis: Vector3::new(0.0, 0.0, -1.0),
        cone_deg: 3.0,
        samples: 30,
        peak_n: 4.0,
        hold_n: Vector3::zeros(),
        n_eff: 500.0,
        noise_scale: 1.0,
    };
    // A held force across the weakest direction.
    let (r, sd, dir) = r.held_across_weakest(40);
    let trials = 300;
    let held = r.held(41, trials, &Vector3::zeros(), &Vector3::zeros());
    assert!(
        held >= trials - 1,
        "{held} of {trials} true holds held (weakest sd {sd} m)"
    );
    let held = r.held(42, 100, &(dir * 10.0 * sd), &Vector3::zeros());
    assert!(held <= 3, "{held} of 100 holds 10 point sd off held");
    // (97 of 100 here: the fits of 30 samples on a narrow cone report sds
    // that vary about 2×, and their errors have heavier tails than a
    // Gaussian's.)
    let held = r.held(43, 100, &(dir * 2.0 * sd), &Vector3::zeros());
    assert!(held >= 94, "{held} of 100 holds 2 point sd off held");
}

/// The hold test where the model tolerance dominates (80 N, 0.34 m from the
/// sensor's origin, a well determined point): a sensor whose six gains are
/// off by up to 0.5 % still holds; a hold whose line misses the point by 10
/// times the tolerance (`0.01 |p| |Δf|`) does not.
#[test]
fn a_large_force_far_from_the_origin_is_judged_by_the_model_tolerance() {
    let r = Regime {
        point: Point3::new(0.2, 0.1, 0.25),
        axis: Vector3::new(-0.3, 0.2, -1.0),
        cone_deg: 30.0,
        samples: 300,
        peak_n: 60.0,
        hold_n: Vector3::new(-20.0, 10.0, -76.0),
        n_eff: 200.0,
        noise_scale: 1.0,
    };
    let mut rng = Rng::new(50);
    for trial in 0..20 {
        let gains: Vec<f64> = (0..6).map(|_| 1.0 + rng.range(-0.005, 0.005)).collect();
        let sensor = |w: Wrench| {
            let v = w.to_vector();
            Wrench::from_vector(&Vector6::from_fn(|i, _| v[i] * gains[i]))
        };
        let held = r.held_with(51 + trial, 10, &Vector3::zeros(), &Vector3::zeros(), &sensor);
        assert_eq!(held, 10, "gains {gains:?}");
    }
    // 10 tolerances off, across the force: the point moved by 0.1 |p|.
    let tolerance = HOLD_MODEL_TOLERANCE * r.point.coords.norm();
    let across = r.hold_n.cross(&Vector3::new(1.0, 0.0, 0.0)).normalize();
    let held = r.held(52, 100, &(across * 10.0 * tolerance), &Vector3::zeros());
    assert!(held <= 3, "{held} of 100 holds 10 tolerances off held");
    let held = r.held(53, 100, &(across * 2.0 * tolerance), &Vector3::zeros());
    assert!(held >= 99, "{held} of 100 holds 2 tolerances off held");
}

/// The hold test of a way in with model mismatch (a sensor 3× noisier than
/// its model: reduced chi-square about 9; 30 samples of up to 20 N on a 3°
/// cone, so that the point's covariance dominates): the point's covariance
/// is inflated by the fit's reduced chi-square, so true holds still pass,
/// and a hold 10 true sd (30 model sd) off the point does not. A way in 4×
/// quieter than its model (reduced chi-square about 1/16) is not deflated:
/// a hold 3 model sd off the point still passes.
#[test]
fn a_fit_with_model_mismatch_inflates_the_points_covariance_only_upwards() {
    let base = Regime {
        point: near_point(),
        axis: Vector3::new(0.0, 0.0, -1.0),
        cone_deg: 3.0,
        samples: 30,
        peak_n: 20.0,
        hold_n: Vector3::zeros(),
        n_eff: 500.0,
        noise_scale: 3.0,
    };
    let (r, sd, dir) = base.held_across_weakest(60);
    let trials = 300;
    let held = r.held(61, trials, &Vector3::zeros(), &Vector3::zeros());
    assert!(held >= trials - 2, "{held} of {trials} true holds held");
    let held = r.held(62, 100, &(dir * 30.0 * sd), &Vector3::zeros());
    assert!(held <= 3, "{held} of 100 holds 10 true sd off held");
    let quiet = Regime { noise_scale: 0.25, ..r };
    let held = quiet.held(63, 100, &(dir * 3.0 * sd), &Vector3::zeros());
    assert!(held >= 99, "{held} of 100 holds 3 model sd off held");
}

/// A way in with parallel forces fixes only a line: a hold passes when its
/// line crosses the way in's within 2 mm across it (anywhere along it), and
/// not 20 mm across it.
#[test]
fn without_a_point_the_hold_must_pass_near_the_line() {
    let seg = segmenter();
    let point = Point3::new(0.01, -0.02, 0.15);
    let u = Vector3::new(0.3, 0.1, -1.0).normalize();
    let across = u.cross(&Vector3::new(1.0, 0.0, 0.0)).normalize();
    let turned = (u + across.cross(&u) * 0.84).normalize() * 6.0; // 40° from u
    let mut rng = Rng::new(70);
    let sampler = NoiseSampler::new(&noise());
    let reference = bias();
    let cases = [
        // (point of the held force, held force, holds)
        (point, u * 6.0, true),
        (point + across * 0.002, u * 6.0, true),
        (point + across * 0.02, u * 6.0, false),
        (point + u * 0.05, turned, true),
        (point - u * 0.2, turned, true),
        (point + across * 0.02, turned, false),
    ];
    for trial in 0..40 {
        let mut moments = WrenchMoments::new();
        for k in 0..200 {
            let f = u * (0.5 + 5.5 * k as f64 / 200.0);
            let w = sampler.add(&mut rng, &(reference + Wrench::from_point_force(&point, &f)));
            moments.push(&(w - reference));
        }
        let a = active(reference, moments);
        assert!(
            lsq::solve(&a.moments, &LsqConfig::new(noise())).unwrap().fix.is_none(),
            "parallel forces fix no point"
        );
        for (i, (at, f, holds)) in cases.iter().enumerate() {
            let level = settled(&mut rng, &reference, &Wrench::from_point_force(at, f), 190.0, 1.0);
            assert_eq!(seg.holds(&a, &level), *holds, "trial {trial}, case {i}");
        }
    }
}

/// The settled stretch is counted back to the newest sample that is active
/// against the settled level by the detector's rule: above `onset_sigma`,
/// or above `end_sigma` with its older neighbour (random sequences of
/// whitened distances below `end_sigma`, between the two and above
/// `onset_sigma`, each after a sample at the level).
#[test]
fn the_settled_stretch_is_counted_back_to_the_newest_active_sample() {
    let mut seg = segmenter();
    let (onset, end) = (seg.config.onset_sigma, seg.config.end_sigma);
    let level = bias();
    let sd = noise().force_std_n().x;
    let at = |d: f64| level + Wrench::new(Vector3::new(d * sd, 0.0, 0.0), Vector3::zeros());
    let mut rng = Rng::new(80);
    let mut t = 0.0;
    for trial in 0..2000 {
        let n = 1 + rng.below(12);
        let oldest_first: Vec<f64> = (0..n)
            .map(|_| match rng.below(3) {
                0 => rng.range(0.0, end - 0.1),
                1 => rng.range(end + 0.1, onset - 0.1),
                _ => rng.range(onset + 0.1, 3.0 * onset),
            })
            .collect();
        for d in std::iter::once(0.0).chain(oldest_first.iter().copied()) {
            t += 1e-3;
            seg.detector.push(TimedWrench::new(t, at(d)));
        }
        let d: Vec<f64> = oldest_first.iter().rev().copied().collect();
        let active = |j: usize| d[j] > onset || (d[j] > end && j + 1 < n && d[j + 1] > end);
        let want = (0..n).find(|&j| active(j)).unwrap_or(n);
        assert_eq!(
            seg.samples_at_level(&level, n),
            want,
            "trial {trial}: distances newest first {d:?}"
        );
    }
    // At most `limit`.
    assert_eq!(seg.samples_at_level(&at(1000.0), 0), 0);
}

/// A press that turns on its way in and then holds still: held at the
/// plateau's start.
fn press_and_hold(t: f64, t0: f64) -> Wrench {
    let f_hold = Vector3::new(0.4, 0.0, -1.0).normalize() * 6.0;
    let s = ((t - t0) / 0.15).clamp(0.0, 1.0);
    let turn = (1.0 - s) * (30.0 * t).sin();
    let f = Vector3::new(f_hold.x * (1.0 + turn), f_hold.y + 2.0 * turn, f_hold.z) * s;
    Wrench::from_point_force(&point(), &f)
}

/// A stream that ends while a contact holds: the held event is closed at
/// the end, open at the end, held, with every sample from its onset to the
/// last, against the level before it.
#[test]
fn a_hold_at_the_end_of_the_stream_is_closed_open_at_the_end() {
    let samples = stream(2.0, 90, &[], |t| bias() + press_and_hold(t, 1.0));
    let mut seg = segmenter();
    let out = segment(&mut seg, &samples);
    assert_eq!(out.events.len(), 1, "{:?}", out.summary());
    let e = &out.events[0];
    assert!(
        e.held_at.is_some_and(|t| (t - 1.15).abs() < 0.01),
        "{:?}",
        out.summary()
    );
    assert_eq!(e.closed, Some((EndKind::OpenAtEnd, false, true)), "{:?}", out.summary());
    let last = out.clean.last().unwrap().time_secs;
    assert_eq!(e.t_end, Some(last));
    assert!((e.t_start - 1.0).abs() < 0.01, "{:?}", out.summary());
    let want: Vec<TimedWrench> = out.clean.iter().filter(|s| s.time_secs >= e.t_start).copied().collect();
    assert_eq!(e.samples, want);
    let b = e.baseline.unwrap();
    assert!(b.after.is_none());
    assert!(off(&seg, &b.before.unwrap(), &bias()) < 0.5);
}

/// A wrench that settles within `2 end_sigma` (10) of the level before the
/// event is a return (a small step, interpolated like a drift), one beyond
/// it a baseline shift: steps of pure couples of 8.5 and 11.5 whitened
/// (the settled level's noise is about 0.2 there), on a sensor bias.
#[test]
fn a_settled_level_within_twice_end_sigma_is_a_return() {
    let sd = noise().torque_std_n_m().x;
    for (step, kind) in [(8.5, EndKind::Returned), (11.5, EndKind::Shifted)] {
        let couple = Wrench::new(Vector3::zeros(), Vector3::new(step * sd, 0.0, 0.0));
        let samples = stream(2.5, 91, &[], |t| bias() + couple * ((t - 1.0) / 0.02).clamp(0.0, 1.0));
        let mut seg = segmenter();
        let out = segment(&mut seg, &samples);
        assert_eq!(out.events.len(), 1, "{step}: {:?}", out.summary());
        let e = &out.events[0];
        assert_eq!(e.closed, Some((kind, false, false)), "{step}: {:?}", out.summary());
        assert!((e.t_start - 1.0).abs() < 0.01, "{step}: {:?}", out.summary());
        let b = e.baseline.unwrap();
        assert!(off(&seg, &b.before.unwrap(), &bias()) < 0.5);
        if kind == EndKind::Returned {
            // Measured against the settled level after it.
            assert!(off(&seg, &b.after.unwrap(), &(bias() + couple)) < 0.5, "{b:?}");
        } else {
            assert!(b.after.is_none());
        }
    }
}

/// After a baseline shift the onset refinement looks back into the new
/// level: a slow press on top of it starts where it starts (its first
/// sample over `onset_sigma` is about 10 ms later).
#[test]
fn the_onset_after_a_shift_is_refined_back_to_its_start() {
    let twist = Wrench::new(Vector3::new(2.0, 0.0, 0.0), Vector3::new(0.06, 0.0, 0.0));
    let wrench = |t: f64| twist * ((t - 1.0) / 0.05).clamp(0.0, 1.0) + press(t, 2.0, 3.0, 8.0);
    let samples = stream(3.5, 92, &[], wrench);
    let mut seg = segmenter();
    let out = segment(&mut seg, &samples);
    assert_eq!(out.events.len(), 2, "{:?}", out.summary());
    assert_eq!(out.events[0].closed.map(|c| c.0), Some(EndKind::Shifted));
    let on_top = &out.events[1];
    assert!(on_top.t_start > 1.99 && on_top.t_start <= 2.003, "{:?}", out.summary());
}

/// Events waiting for their after-level when the quiet level moves are
/// closed with the level they had (a press, then a shift 0.2 s after it),
/// and those still waiting at the end of the stream are closed there.
#[test]
fn waiting_events_are_closed_when_the_level_moves_and_at_the_end() {
    let samples = press_then_shift(93);
    let mut seg = segmenter();
    let out = segment(&mut seg, &samples);
    assert_eq!(out.events.len(), 2, "{:?}", out.summary());
    let (first, shift) = (&out.events[0], &out.events[1]);
    assert_eq!(
        first.closed,
        Some((EndKind::Returned, false, false)),
        "{:?}",
        out.summary()
    );
    // Closed when the shift settled (with it), not 0.5 s of quiet later.
    assert!(first.closed_at <= shift.closed_at, "{:?}", out.summary());
    let b = first.baseline.unwrap();
    for level in [b.before.unwrap(), b.after.unwrap()] {
        assert!(off(&seg, &level, &Wrench::default()) < 0.5, "{level:?}");
    }
    let after = b.after.unwrap();
    assert!(
        after.start_secs > first.t_end.unwrap() && after.end_secs < shift.t_start,
        "{after:?}"
    );

    // A press 0.2 s before the end: closed at the end with the quiet
    // samples it has.
    let samples = stream(1.5, 94, &[], |t| press(t, 1.0, 1.3, 8.0));
    let mut seg = segmenter();
    let out = segment(&mut seg, &samples);
    assert_eq!(out.events.len(), 1, "{:?}", out.summary());
    let e = &out.events[0];
    assert_eq!(e.closed, Some((EndKind::Returned, false, false)), "{:?}", out.summary());
    let after = e.baseline.unwrap().after.unwrap();
    assert!((after.samples as f64 - 200.0).abs() <= 5.0, "{after:?}");
}
