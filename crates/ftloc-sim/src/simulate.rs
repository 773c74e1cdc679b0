//! Running a scenario: the sample stream, its noise-free twin and the truth.
//!
//! [`Simulator`] is an iterator of [`SimStep`]s (constant memory, for long
//! logs); [`simulate`] collects everything into a [`SimOutput`].
//!
//! # Per sample `i` (time `t = i / rate`)
//! 1. The wrist state from the [`Motion`]: orientation,
//!    `ω`, `α`, `a`.
//! 2. The contact wrench `Σ_k p_k(t) × f_k(t)` of the active event
//!    ([`crate::event`]), and the persistent loads ([`crate::load`]).
//! 3. Tool gravity and inertia ([`crate::payload`]).
//! 4. The sensor ([`crate::sensor`]): cross-talk, bias, drift, noise,
//!    low-pass, spike, saturation, quantisation.
//! 5. With IMU columns, the IMU's reading ([`crate::imu`], its own random
//!    stream `imu`); with position columns, the sensor origin's position.
//! 6. A dropped sample is generated (the filter and the random streams move
//!    on) but not emitted.
//!
//! The log's first sample is at `t = 0`; events may start before it (a
//! negative `lead_in_secs`: the log starts in contact).

use nalgebra::{Point3, UnitQuaternion, Vector3, Vector6};

use ftloc_core::{ImuReading, Sample, Wrench};

use crate::dmath::{atan2, degrees, wxyz};
use crate::error::Result;
use crate::event::{MAX_CONTACTS, Wander};
use crate::load::LoadSpec;
use crate::motion::Motion;
use crate::payload::{MassProperties, PayloadJson, rows};
use crate::rng::Rng;
use crate::scenario::{OutputTorqueUnit, Scenario, SpikeShape};
use crate::sensor::{SensorInstance, quantise};
use crate::truth::{ContactTruth, EventTruth, FaultTruth, NoiseTruth, SpikeTruth, TRUTH_FORMAT, Truth, arr};

/// A point force: where it acts and how large it is (sensor frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointForce {
    /// Point of application (m).
    pub point_in_sensor: Point3<f64>,
    /// Force on the tool (N).
    pub force: Vector3<f64>,
}

/// The noise-free quantities behind one sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CleanSample {
    /// Sample index (before drops).
    pub index: usize,
    /// Time (s).
    pub time_secs: f64,
    /// The contact wrench alone (sensor frame, torque about its origin).
    pub contact: Wrench,
    /// The point forces that make up `contact`.
    pub contacts: [Option<PointForce>; MAX_CONTACTS],
    /// The persistent loads (a cable), not part of `contact`.
    pub load: Wrench,
    /// Tool gravity.
    pub gravity: Wrench,
    /// Tool inertia (d'Alembert) wrench.
    pub inertial: Wrench,
    /// What the sensor would report with no noise, spike, saturation or
    /// quantisation: `(I + C)(contact + load + gravity + inertial) + bias +
    /// drift`, low-passed like the measurement.
    pub ideal_reading: Wrench,
    /// `world_from_sensor`.
    pub world_from_sensor: UnitQuaternion<f64>,
    /// What the IMU would read with no noise (its gyro bias included), when
    /// the log has IMU columns ([`crate::imu`]).
    pub ideal_imu: Option<ImuReading>,
    /// Index in the truth's `events` of the active contact event, if any.
    pub event: Option<usize>,
    /// A spike was added to this sample.
    pub spike: bool,
    /// At least one axis was clamped at the range.
    pub saturated: bool,
}

/// One emitted sample with its noise-free twin.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimStep {
    /// What the log holds (SI units; orientation only when the scenario
    /// writes orientation columns).
    pub sample: Sample,
    /// The noise-free quantities.
    pub clean: CleanSample,
}

/// Everything a simulation produced.
#[derive(Debug, Clone, PartialEq)]
pub struct SimOutput {
    /// The measured samples (what `wrench.csv` holds, in SI units).
    pub samples: Vec<Sample>,
    /// The noise-free twin of each sample, same order and length.
    pub clean: Vec<CleanSample>,
    /// The truth.
    pub truth: Truth,
}

/// Runs `scenario` with `seed` and collects the output.
///
/// # Errors
/// When the scenario is invalid.
pub fn simulate(scenario: &Scenario, seed: u64) -> Result<SimOutput> {
    let mut sim = Simulator::new(scenario, seed)?;
    let n = sim.samples_to_generate();
    let mut samples = Vec::with_capacity(n);
    let mut clean = Vec::with_capacity(n);
    for step in sim.by_ref() {
        samples.push(step.sample);
        clean.push(step.clean);
    }
    Ok(SimOutput {
        samples,
        clean,
        truth: sim.into_truth(),
    })
}

struct ScheduledEvent {
    t_start: f64,
    t_end: f64,
    spec: usize,
    wanders: Vec<Wander>,
    ripple_phase: f64,
}

/// The events of `s` one after the other from its lead-in (its list once,
/// or repeated to fill `duration_secs`), each with its wanders and ripple
/// phase drawn from the stream `event-K`.
fn schedule_events(s: &Scenario, seed: u64) -> Vec<ScheduledEvent> {
    let mut events = Vec::new();
    let mut t = s.lead_in_secs;
    let mut k = 0usize;
    if !s.events.is_empty() {
        loop {
            let spec_index = k % s.events.len();
            let spec = &s.events[spec_index];
            let d = spec.profile.duration_secs();
            let fits = match s.duration_secs {
                Some(total) => t + d + s.tail_secs <= total,
                None => k < s.events.len(),
            };
            if !fits {
                break;
            }
            let mut rng = Rng::stream(seed, &format!("event-{k}"));
            let wanders = spec.contacts.iter().map(|c| Wander::draw(c, &mut rng)).collect();
            events.push(ScheduledEvent {
                t_start: t,
                t_end: t + d,
                spec: spec_index,
                wanders,
                ripple_phase: rng.uniform_range(0.0, std::f64::consts::TAU),
            });
            t += d + spec.gap_after_secs.unwrap_or(s.gap_secs);
            k += 1;
        }
    }
    events
}

/// The log's length: the scenario's, or to the last event's end and the tail.
fn log_duration_secs(s: &Scenario, events: &[ScheduledEvent]) -> f64 {
    match (s.duration_secs, events.last()) {
        (Some(d), _) => d,
        (None, Some(last)) => last.t_end + s.tail_secs,
        (None, None) => s.lead_in_secs + s.tail_secs,
    }
}

/// The spikes (sample index, wrench added): a Poisson process over the log
/// (stream `spikes`), plus those at fixed times.
fn draw_spikes(s: &Scenario, seed: u64, duration_secs: f64, n_total: usize) -> Vec<(usize, Vector6<f64>)> {
    let rate = s.sensor.rate_hz;
    let mut spikes = Vec::new();
    if s.faults.spike_rate_hz > 0.0 {
        let mut rng = Rng::stream(seed, "spikes");
        let mut ts = rng.exponential(1.0 / s.faults.spike_rate_hz);
        let std6 = Vector6::new(
            s.sensor.force_noise_std_n.x,
            s.sensor.force_noise_std_n.y,
            s.sensor.force_noise_std_n.z,
            s.sensor.torque_noise_std_n_m.x,
            s.sensor.torque_noise_std_n_m.y,
            s.sensor.torque_noise_std_n_m.z,
        );
        while ts < duration_secs {
            let index = (ts * rate).floor() as usize;
            let mut w = Vector6::zeros();
            match s.faults.spike_shape {
                SpikeShape::EveryAxis => {
                    for a in 0..6 {
                        let sign = if rng.chance(0.5) { 1.0 } else { -1.0 };
                        w[a] = sign * s.faults.spike_sigmas * std6[a] * rng.uniform_range(0.5, 1.5);
                    }
                }
                SpikeShape::OneAxis { force_n, torque_n_m } => {
                    let a = ((rng.uniform() * 6.0) as usize).min(5);
                    let sign = if rng.chance(0.5) { 1.0 } else { -1.0 };
                    let [low, high] = if a < 3 { force_n } else { torque_n_m };
                    w[a] = sign * rng.uniform_range(low, high);
                }
            }
            if index < n_total && spikes.last().is_none_or(|(i, _)| *i < index) {
                spikes.push((index, w));
            }
            ts += rng.exponential(1.0 / s.faults.spike_rate_hz);
        }
    }
    for extra in &s.faults.extra_spikes {
        let index = (extra.t_secs * rate).round() as usize;
        if index >= n_total {
            continue;
        }
        let w = Vector6::from_column_slice(&extra.wrench);
        match spikes.binary_search_by_key(&index, |(i, _)| *i) {
            Ok(k) => spikes[k].1 += w,
            Err(k) => spikes.insert(k, (index, w)),
        }
    }

    spikes
}

/// The truth of a scheduled contact event (its index is set later).
fn contact_event_truth(s: &Scenario, e: &ScheduledEvent) -> EventTruth {
    let spec = &s.events[e.spec];
    let peak = spec.profile.peak_force_n();
    let contacts: Vec<ContactTruth> = spec
        .contacts
        .iter()
        .map(|c| ContactTruth {
            label: c.label.clone(),
            point_in_sensor: arr(&(c.point_in_sensor.coords + c.migration_m.unwrap_or_default())),
            point_at_zero_force: arr(&c.point_in_sensor.coords),
            push_direction: arr(&c.push_direction),
            share: c.share,
            cone_half_angle_deg: c.cone_half_angle_deg,
            migrates: c.migration_m.is_some(),
        })
        .collect();
    EventTruth {
        index: 0,
        kind: spec.profile.kind().into(),
        t_start: e.t_start,
        t_end: e.t_end,
        point_in_sensor: contacts[0].point_in_sensor,
        observable: spec
            .contacts
            .iter()
            .any(|c| c.cone_half_angle_deg > 0.0 && c.wander_hz > 0.0),
        single_contact: spec.contacts.len() == 1,
        peak_force_n: peak,
        max_force_n: 0.0,
        max_cone_angle_deg: 0.0,
        contacts,
        open_at_start: e.t_start < 0.0,
        hold_interval: spec
            .profile
            .hold_interval_secs()
            .map(|[a, b]| [e.t_start + a, e.t_start + b]),
        load_until_secs: None,
    }
}

/// The truth of a load (a cable catch) that lasts to the log's end.
fn load_event_truth(l: &LoadSpec, duration_secs: f64) -> EventTruth {
    EventTruth {
        index: 0,
        kind: "cable".into(),
        t_start: l.t_start_secs,
        t_end: l.t_caught_secs(),
        point_in_sensor: arr(&l.point_in_sensor.coords),
        observable: false,
        single_contact: true,
        peak_force_n: l.force_n,
        max_force_n: 0.0,
        max_cone_angle_deg: 0.0,
        contacts: vec![ContactTruth {
            label: l.label.clone(),
            point_in_sensor: arr(&l.point_in_sensor.coords),
            point_at_zero_force: arr(&l.point_in_sensor.coords),
            push_direction: arr(&l.direction),
            share: 1.0,
            cone_half_angle_deg: 0.0,
            migrates: false,
        }],
        open_at_start: false,
        hold_interval: None,
        load_until_secs: Some(duration_secs),
    }
}

/// The truth's events in one time line, and where each contact, load and
/// move landed in it.
struct TimeLine {
    event_truths: Vec<EventTruth>,
    contact_truth: Vec<usize>,
    load_truth: Vec<usize>,
    moves: Vec<([f64; 2], usize)>,
}

impl TimeLine {
    /// The contacts, loads and reported moves of `s`, sorted by onset.
    fn new(s: &Scenario, events: &[ScheduledEvent], duration_secs: f64) -> Self {
        let contact_truths = events.iter().map(|e| contact_event_truth(s, e));
        let load_truths = s.loads.iter().map(|l| load_event_truth(l, duration_secs));
        // The moves of a shuttling wrist or of a trajectory (a tool with
        // mass): their inertial wrench is in the reading.
        let reported_moves = s.payload.mass_kg > 0.0
            && match &s.motion {
                Motion::Shuttle { .. } => s.motion.shuttle_peak_acceleration().is_some_and(|a| a > 0.0),
                Motion::Trajectory { .. } => true,
                _ => false,
            };
        let move_intervals = if reported_moves {
            s.motion.move_intervals(duration_secs)
        } else {
            Vec::new()
        };
        let peak_inertial_n = |[t0, t1]: [f64; 2]| match s.motion.shuttle_peak_acceleration() {
            Some(a) => a * s.payload.mass_kg,
            None => peak_inertial_force_n(&s.payload, &s.motion, t0, t1),
        };
        let motion_truths = move_intervals.iter().map(|&[t0, t1]| EventTruth {
            index: 0,
            kind: "motion".into(),
            t_start: t0,
            t_end: t1,
            point_in_sensor: arr(&s.payload.com_m),
            observable: false,
            single_contact: true,
            peak_force_n: peak_inertial_n([t0, t1]),
            max_force_n: 0.0,
            max_cone_angle_deg: 0.0,
            contacts: Vec::new(),
            open_at_start: false,
            hold_interval: None,
            load_until_secs: None,
        });
        // One time line, sorted by onset (a stable sort: a contact first on
        // a tie); `position[k]` is where the k-th of contacts, loads, moves
        // (in that order) lands.
        let all: Vec<EventTruth> = contact_truths.chain(load_truths).chain(motion_truths).collect();
        let mut order: Vec<usize> = (0..all.len()).collect();
        order.sort_by(|&a, &b| all[a].t_start.total_cmp(&all[b].t_start));
        let mut position = vec![0; order.len()];
        for (new, &old) in order.iter().enumerate() {
            position[old] = new;
        }
        let (n_contacts, n_loads) = (events.len(), s.loads.len());
        let contact_truth: Vec<usize> = (0..n_contacts).map(|k| position[k]).collect();
        let load_truth: Vec<usize> = (0..n_loads).map(|k| position[n_contacts + k]).collect();
        let moves: Vec<([f64; 2], usize)> = move_intervals
            .iter()
            .enumerate()
            .map(|(k, m)| (*m, position[n_contacts + n_loads + k]))
            .collect();
        let event_truths: Vec<EventTruth> = order
            .iter()
            .enumerate()
            .map(|(index, &old)| EventTruth {
                index,
                ..all[old].clone()
            })
            .collect();

        Self {
            event_truths,
            contact_truth,
            load_truth,
            moves,
        }
    }
}

/// The truth file of the stream (its events in `event_truths`).
fn truth_of(
    s: &Scenario,
    seed: u64,
    duration_secs: f64,
    n_total: usize,
    instance: &SensorInstance,
    spikes: &[(usize, Vector6<f64>)],
    event_truths: Vec<EventTruth>,
) -> Truth {
    let rate = s.sensor.rate_hz;
    let (force_std, torque_std) = s.sensor.effective_noise_std();
    let columns = s.output.columns().into_iter().map(String::from).collect();
    Truth {
        format: TRUTH_FORMAT.into(),
        scenario: s.name.clone(),
        description: s.description.clone(),
        seed,
        rate_hz: rate,
        duration_secs,
        samples_generated: n_total,
        samples_written: 0,
        columns,
        force_unit: "N".into(),
        torque_unit: match s.output.torque_unit {
            OutputTorqueUnit::Nm => "Nm".into(),
            OutputTorqueUnit::Nmm => "Nmm".into(),
        },
        orientation_columns: s.output.orientation_columns,
        noise_std: NoiseTruth {
            force_n: arr(&force_std),
            torque_n_m: arr(&torque_std),
        },
        payload: PayloadJson {
            mass_kg: s.payload.mass_kg,
            com_m: arr(&s.payload.com_m),
            force_bias_n: arr(&instance.bias_force_n),
            torque_bias_n_m: arr(&instance.bias_torque_n_m),
            gravity_world: arr(&s.payload.gravity_world),
            inertia_kgm2: Some(rows(&s.payload.inertia_kgm2)),
        },
        imu: s.output.imu_columns.then_some(s.imu),
        sensor_instance: instance.clone(),
        still_intervals: s.motion.still_intervals(duration_secs),
        max_inertial_force_n: 0.0,
        events: event_truths,
        faults: FaultTruth {
            spikes: spikes
                .iter()
                .map(|(i, w)| SpikeTruth {
                    index: *i,
                    t: *i as f64 / rate,
                    wrench: [w[0], w[1], w[2], w[3], w[4], w[5]],
                    dropped: false,
                })
                .collect(),
            dropped_samples: 0,
            saturated_samples: 0,
        },
        settings: s.clone(),
    }
}

/// The sample stream of a scenario (an iterator of [`SimStep`]).
pub struct Simulator {
    scenario: Scenario,
    n_total: usize,
    next_index: usize,
    events: Vec<ScheduledEvent>,
    cursor: usize,
    /// Index in the truth's events of each scheduled contact event.
    contact_truth: Vec<usize>,
    /// Index in the truth's events of each load.
    load_truth: Vec<usize>,
    /// Each move of the wrist reported in the truth: its interval and
    /// index in the truth's events.
    moves: Vec<([f64; 2], usize)>,
    move_cursor: usize,
    instance: SensorInstance,
    noise_rng: Rng,
    drop_rng: Rng,
    imu_rng: Rng,
    spikes: Vec<(usize, Vector6<f64>)>,
    spike_cursor: usize,
    lp_a: f64,
    lp_measured: Option<Vector6<f64>>,
    lp_ideal: Option<Vector6<f64>>,
    truth: Truth,
}

impl Simulator {
    /// Validates `scenario` and prepares its stream for `seed`: the events
    /// scheduled, the sensor instance and the spikes drawn (each from its
    /// own seeded stream), the truth written out.
    ///
    /// # Errors
    /// When the scenario is invalid.
    pub fn new(scenario: &Scenario, seed: u64) -> Result<Self> {
        scenario.validate()?;
        let s = scenario.clone();
        let rate = s.sensor.rate_hz;
        let events = schedule_events(&s, seed);
        let duration_secs = log_duration_secs(&s, &events);
        let n_total = ((duration_secs * rate).floor() as usize).saturating_add(1);
        let instance = SensorInstance::draw(&s.sensor, &mut Rng::stream(seed, "sensor-instance"));
        let spikes = draw_spikes(&s, seed, duration_secs, n_total);
        let line = TimeLine::new(&s, &events, duration_secs);
        let truth = truth_of(&s, seed, duration_secs, n_total, &instance, &spikes, line.event_truths);
        Ok(Self {
            lp_a: s.sensor.low_pass_coefficient(),
            scenario: s,
            n_total,
            next_index: 0,
            events,
            cursor: 0,
            contact_truth: line.contact_truth,
            load_truth: line.load_truth,
            moves: line.moves,
            move_cursor: 0,
            instance,
            noise_rng: Rng::stream(seed, "noise"),
            drop_rng: Rng::stream(seed, "drops"),
            imu_rng: Rng::stream(seed, "imu"),
            spikes,
            spike_cursor: 0,
            lp_measured: None,
            lp_ideal: None,
            truth,
        })
    }

    /// How many samples the log has before drops.
    pub fn samples_to_generate(&self) -> usize {
        self.n_total
    }

    /// Samples generated so far (for a progress bar).
    pub fn position(&self) -> usize {
        self.next_index
    }

    /// The scenario being run.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// The truth so far; complete once the iterator is exhausted.
    pub fn truth(&self) -> &Truth {
        &self.truth
    }

    /// The truth, consuming the simulator (complete when it was run to the end).
    pub fn into_truth(self) -> Truth {
        self.truth
    }

    fn contact_at(&mut self, t: f64) -> (Option<usize>, [Option<PointForce>; MAX_CONTACTS]) {
        while self.cursor < self.events.len() && t > self.events[self.cursor].t_end {
            self.cursor += 1;
        }
        let mut out = [None; MAX_CONTACTS];
        let Some(e) = self.events.get(self.cursor) else {
            return (None, out);
        };
        if t < e.t_start {
            return (None, out);
        }
        let spec = &self.scenario.events[e.spec];
        let tau = t - e.t_start;
        let magnitude = spec.profile.magnitude(tau, e.ripple_phase);
        let fraction = magnitude / spec.profile.peak_force_n();
        let truth_index = self.contact_truth[self.cursor];
        let truth = &mut self.truth.events[truth_index];
        let tau_direction = spec.profile.direction_time_secs(tau);
        let mut total = Vector3::zeros();
        for (k, (c, w)) in spec.contacts.iter().zip(&e.wanders).enumerate() {
            let dir = w.direction(&c.push_direction, tau_direction);
            let force = dir * (c.share * magnitude);
            let point = c.point_in_sensor + c.migration_m.unwrap_or_default() * fraction;
            if k == 0 && magnitude > 0.0 {
                let angle = degrees(atan2(dir.cross(&c.push_direction).norm(), dir.dot(&c.push_direction)));
                truth.max_cone_angle_deg = truth.max_cone_angle_deg.max(angle);
            }
            total += force;
            out[k] = Some(PointForce {
                point_in_sensor: point,
                force,
            });
        }
        truth.max_force_n = truth.max_force_n.max(total.norm());
        (Some(truth_index), out)
    }

    /// The persistent loads' wrench at `t`, recording each load's force in
    /// the truth.
    fn load_at(&mut self, t: f64) -> Wrench {
        let mut sum = Wrench::default();
        for (load, &k) in self.scenario.loads.iter().zip(&self.load_truth) {
            let w = load.wrench(t);
            let truth = &mut self.truth.events[k];
            truth.max_force_n = truth.max_force_n.max(w.force.norm());
            sum = sum + w;
        }
        sum
    }

    /// Records the inertial force of the move under way at `t` (if any) in
    /// the truth.
    fn record_move(&mut self, t: f64, inertial_force_n: f64) {
        while self.move_cursor < self.moves.len() && t > self.moves[self.move_cursor].0[1] {
            self.move_cursor += 1;
        }
        if let Some(&([t0, _], k)) = self.moves.get(self.move_cursor)
            && t >= t0
        {
            let truth = &mut self.truth.events[k];
            truth.max_force_n = truth.max_force_n.max(inertial_force_n);
        }
    }

    fn step(&mut self, index: usize) -> (bool, SimStep) {
        let rate = self.scenario.sensor.rate_hz;
        let t = index as f64 / rate;
        let pose = self.scenario.motion.state(t);
        let (event, contacts) = self.contact_at(t);
        let mut contact = Wrench::default();
        for pf in contacts.iter().flatten() {
            contact = contact + Wrench::from_point_force(&pf.point_in_sensor, &pf.force);
        }
        let load = if self.scenario.loads.is_empty() {
            Wrench::default()
        } else {
            self.load_at(t)
        };
        let payload = &self.scenario.payload;
        let gravity_world = payload.gravity_world;
        let gravity = payload.gravity_wrench(&pose.world_from_sensor);
        let inertial = payload.inertial_wrench(&pose.omega, &pose.alpha, &pose.accel);
        self.truth.max_inertial_force_n = self.truth.max_inertial_force_n.max(inertial.force.norm());
        if !self.moves.is_empty() {
            self.record_move(t, inertial.force.norm());
        }
        let total = if self.scenario.loads.is_empty() {
            contact + gravity + inertial
        } else {
            contact + load + gravity + inertial
        };

        let sensor = &self.scenario.sensor;
        let inst = &self.instance;
        let f = inst.force_gain * total.force + inst.bias_force_n + inst.drift_force_n_per_s * t;
        let m = inst.torque_gain * total.torque + inst.bias_torque_n_m + inst.drift_torque_nm_per_s * t;
        let ideal = Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z);
        let mut noise = Vector6::zeros();
        for a in 0..3 {
            noise[a] = sensor.force_noise_std_n[a] * self.noise_rng.normal();
        }
        for a in 0..3 {
            noise[a + 3] = sensor.torque_noise_std_n_m[a] * self.noise_rng.normal();
        }
        let a = self.lp_a;
        let low_pass = |state: &mut Option<Vector6<f64>>, x: Vector6<f64>| -> Vector6<f64> {
            let y = match *state {
                Some(prev) => prev * a + x * (1.0 - a),
                None => x,
            };
            *state = Some(y);
            y
        };
        let ideal_lp = low_pass(&mut self.lp_ideal, ideal);
        let mut measured = low_pass(&mut self.lp_measured, ideal + noise);

        let mut spike = false;
        if let Some((i, w)) = self.spikes.get(self.spike_cursor)
            && *i == index
        {
            measured += w;
            spike = true;
            self.spike_cursor += 1;
        }
        let mut saturated = false;
        let ranges = [sensor.force_range_n, sensor.torque_range_n_m];
        let counts = [sensor.counts_per_force, sensor.counts_per_torque];
        for axis in 0..6 {
            let range = ranges[axis / 3][axis % 3];
            let v = measured[axis];
            let clamped = v.clamp(-range, range);
            if clamped != v {
                saturated = true;
            }
            measured[axis] = quantise(clamped, counts[axis / 3]);
        }
        if saturated {
            self.truth.faults.saturated_samples += 1;
        }
        let dropped =
            self.scenario.faults.drop_probability > 0.0 && self.drop_rng.chance(self.scenario.faults.drop_probability);
        let reading = Wrench::new(
            Vector3::new(measured[0], measured[1], measured[2]),
            Vector3::new(measured[3], measured[4], measured[5]),
        );
        let output = &self.scenario.output;
        let ideal_imu = output.imu_columns.then(|| {
            self.scenario
                .imu
                .ideal(&pose.world_from_sensor, &pose.accel, &pose.omega, &gravity_world)
        });
        let imu = ideal_imu.map(|ideal| self.scenario.imu.measure(&ideal, &mut self.imu_rng));
        let sample = Sample {
            time_secs: t,
            wrench: reading,
            world_from_sensor: output.orientation_columns.then_some(pose.world_from_sensor),
            sensor_position_in_world: output.position_columns.then_some(pose.position_in_world.into()),
            imu,
        };
        let clean = CleanSample {
            index,
            time_secs: t,
            contact,
            contacts,
            load,
            gravity,
            inertial,
            ideal_reading: Wrench::new(
                Vector3::new(ideal_lp[0], ideal_lp[1], ideal_lp[2]),
                Vector3::new(ideal_lp[3], ideal_lp[4], ideal_lp[5]),
            ),
            world_from_sensor: pose.world_from_sensor,
            ideal_imu,
            event,
            spike,
            saturated,
        };
        (dropped, SimStep { sample, clean })
    }
}

impl Iterator for Simulator {
    type Item = SimStep;

    fn next(&mut self) -> Option<SimStep> {
        while self.next_index < self.n_total {
            let index = self.next_index;
            self.next_index += 1;
            let (dropped, step) = self.step(index);
            if dropped {
                self.truth.faults.dropped_samples += 1;
                if step.clean.spike
                    && let Some(s) = self.truth.faults.spikes.iter_mut().find(|s| s.index == index)
                {
                    s.dropped = true;
                }
                continue;
            }
            self.truth.samples_written += 1;
            return Some(step);
        }
        None
    }
}

/// Samples per move at which [`peak_inertial_force_n`] looks for the peak.
const PEAK_SEARCH_STEPS: u32 = 400;

/// The largest inertial force `m |a_c|` (N) of the move `[t0, t1]`, over
/// [`PEAK_SEARCH_STEPS`] evenly spaced instants: the nominal peak of a
/// `motion` event of a [`Motion::Trajectory`].
fn peak_inertial_force_n(payload: &MassProperties, motion: &Motion, t0: f64, t1: f64) -> f64 {
    (0..=PEAK_SEARCH_STEPS)
        .map(|i| {
            let st = motion.state(t0 + (t1 - t0) * f64::from(i) / f64::from(PEAK_SEARCH_STEPS));
            payload.inertial_wrench(&st.omega, &st.alpha, &st.accel).force.norm()
        })
        .fold(0.0, f64::max)
}

/// `[w, x, y, z]` of a sample's orientation, for writers.
pub fn orientation_wxyz(sample: &Sample) -> Option<[f64; 4]> {
    sample.world_from_sensor.as_ref().map(wxyz)
}
