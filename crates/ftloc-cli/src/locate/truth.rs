//! `ftloc locate LOG --truth TRUTH.json`: each contact against the truth
//! file `ftloc simulate` writes beside its log (docs/simulator.md), so that
//! a result can be checked without a script.
//!
//! Each contact is paired with the truth contact event its time span
//! overlaps most (or, overlapping none, with the `cable` or `motion` event
//! it overlaps: a load caught or a move of the wrist, noted as not a
//! contact); the error is estimate minus true point and the NEES `eᵀ C⁻¹ e`
//! (χ² with 3 degrees of freedom, mean 3, when the covariance is honest).
//! The summary takes the contacts with a point whose event is a single
//! contact.

use std::path::Path;

use anyhow::Context as _;
use ftloc_io::contact_json::{ContactJson, TruthContactJson, TruthJson, TruthSummaryJson};
use nalgebra::{Matrix3, Vector3};
use serde_json::Value;

/// The first words of the `format` field of a simulator truth file.
const TRUTH_FORMAT_PREFIX: &str = "ftloc-sim truth";

/// Kinds of truth events that are not contacts, with what to call them.
const NOT_CONTACTS: [(&str, &str); 2] = [
    ("cable", "the catch of a cable (a persistent load), not a contact"),
    ("motion", "a move of the wrist (its inertial wrench), not a contact"),
];

/// One truth event, as far as the comparison needs it.
#[derive(Debug, Clone, PartialEq)]
pub struct TruthEvent {
    /// `index` in the file (0-based).
    pub index: usize,
    /// `kind` in the file (`press`, `impact`, `hold`: contacts; `cable`,
    /// `motion`: not).
    pub kind: String,
    /// Onset and end (s).
    pub t_start: f64,
    /// End (s).
    pub t_end: f64,
    /// The (first) contact's point (m, sensor frame).
    pub point: Vector3<f64>,
    /// Whether the force directions change enough to fix a point.
    pub observable: bool,
    /// Whether one contact acts alone.
    pub single_contact: bool,
}

/// A truth file: its events and the units its log was written in.
#[derive(Debug, Clone, PartialEq)]
pub struct TruthFile {
    /// The events.
    pub events: Vec<TruthEvent>,
    /// `torque_unit` of the log (`Nm`, `Nmm`), when the file says.
    pub torque_unit: Option<String>,
    /// `force_unit` of the log (`N`, `mN`), when the file says.
    pub force_unit: Option<String>,
}

/// Reads a truth file, with one-line errors naming it.
pub fn read(path: &Path) -> anyhow::Result<TruthFile> {
    let name = path.display();
    let text = std::fs::read_to_string(path).map_err(|e| crate::exit::FileError {
        kind: e.kind(),
        message: format!("{name}: cannot read the truth file: {e}; check the --truth path"),
    })?;
    let value: Value = serde_json::from_str(&text).map_err(|e| {
        anyhow::anyhow!(
            "{name}:{}: not JSON ({e}); --truth takes the truth.json that `ftloc simulate` writes",
            e.line()
        )
    })?;
    let format = value.get("format").and_then(Value::as_str).unwrap_or("");
    if !format.starts_with(TRUTH_FORMAT_PREFIX) {
        anyhow::bail!(
            "{name}: not a simulator truth file (its \"format\" is {format:?}, not \"{TRUTH_FORMAT_PREFIX} ...\"); \
             --truth takes the truth.json that `ftloc simulate` writes beside its log"
        );
    }
    let events = value
        .get("events")
        .and_then(Value::as_array)
        .with_context(|| format!("{name}: no \"events\" array; give a truth.json written by `ftloc simulate`"))?;
    let events = events
        .iter()
        .enumerate()
        .map(|(k, e)| {
            event(e).with_context(|| {
                format!("{name}: events[{k}] is incomplete; give a truth.json written by `ftloc simulate`")
            })
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    let text_field = |key: &str| value.get(key).and_then(Value::as_str).map(str::to_owned);
    Ok(TruthFile {
        events,
        torque_unit: text_field("torque_unit"),
        force_unit: text_field("force_unit"),
    })
}

fn event(e: &Value) -> Option<TruthEvent> {
    let number = |key: &str| e.get(key).and_then(Value::as_f64);
    let p = e.get("point_in_sensor")?.as_array()?;
    let p: Vec<f64> = p.iter().filter_map(Value::as_f64).collect();
    let [x, y, z] = p.as_slice() else { return None };
    Some(TruthEvent {
        index: e.get("index")?.as_u64()? as usize,
        t_start: number("t_start")?,
        t_end: number("t_end")?,
        point: Vector3::new(*x, *y, *z),
        observable: e.get("observable").and_then(Value::as_bool).unwrap_or(true),
        single_contact: e.get("single_contact").and_then(Value::as_bool).unwrap_or(true),
        kind: e.get("kind").and_then(Value::as_str).unwrap_or("press").to_owned(),
    })
}

impl TruthEvent {
    /// What the event is when it is not a contact; `None` for a contact.
    fn not_a_contact(&self) -> Option<&'static str> {
        NOT_CONTACTS
            .iter()
            .find(|(k, _)| *k == self.kind)
            .map(|(_, what)| *what)
    }
}

/// Compares `contacts` with the truth.
pub fn compare(file: &str, truth: &TruthFile, contacts: &[ContactJson]) -> TruthJson {
    let mut matched = vec![false; truth.events.len()];
    let mut rows = Vec::with_capacity(contacts.len());
    let mut errors = Vec::new();
    let mut nees_values = Vec::new();
    for (k, c) in contacts.iter().enumerate() {
        let overlapping = |contact_events: bool| {
            truth
                .events
                .iter()
                .enumerate()
                .filter(move |(_, e)| e.not_a_contact().is_none() == contact_events)
                .map(|(i, e)| (i, c.t_end.min(e.t_end) - c.t_start.max(e.t_start)))
                .filter(|(_, overlap)| *overlap > 0.0)
                .max_by(|a, b| a.1.total_cmp(&b.1))
        };
        let best = overlapping(true).or_else(|| overlapping(false));
        let mut row = TruthContactJson {
            contact: k + 1,
            event: None,
            true_point: None,
            error: None,
            error_m: None,
            nees: None,
            note: None,
        };
        let Some((i, _)) = best else {
            row.note = Some("no truth event at this time (a false detection?)".into());
            rows.push(row);
            continue;
        };
        matched[i] = true;
        let e = &truth.events[i];
        row.event = Some(e.index);
        if let Some(what) = e.not_a_contact() {
            row.note = Some(format!("{what} (left out of the summary)"));
            rows.push(row);
            continue;
        }
        row.true_point = Some(e.point.into());
        if let Some(p) = c.point {
            let error = Vector3::from(p) - e.point;
            row.error = Some(error.into());
            row.error_m = Some(error.norm());
            row.nees = c.covariance.and_then(|rows| nees(&error, &rows));
            if !e.single_contact {
                row.note =
                    Some("two contacts act in this event: no single true point (left out of the summary)".into());
            } else {
                errors.push(error.norm());
                if let Some(n) = row.nees {
                    nees_values.push(n);
                }
                if !e.observable && c.source.as_deref() == Some("mesh") {
                    row.note = Some(
                        "the truth says the force direction does not change enough to fix a point: the tool's mesh fixed it"
                            .into(),
                    );
                } else if !e.observable {
                    row.note = Some("the truth says the force direction does not change enough to fix a point".into());
                }
            }
        } else {
            row.note = Some("not observable: no point to compare".into());
        }
        rows.push(row);
    }
    let missed_events = truth
        .events
        .iter()
        .zip(&matched)
        .filter(|(e, m)| !**m && e.not_a_contact().is_none())
        .map(|(e, _)| e.index)
        .collect();
    TruthJson {
        file: file.to_owned(),
        events: truth.events.iter().filter(|e| e.not_a_contact().is_none()).count(),
        missed_events,
        contacts: rows,
        summary: summary(&errors, &nees_values),
    }
}

/// `eᵀ C⁻¹ e`, `None` for a singular covariance.
fn nees(error: &Vector3<f64>, covariance: &[[f64; 3]; 3]) -> Option<f64> {
    let c = Matrix3::from_fn(|i, j| covariance[i][j]);
    let inverse = c.try_inverse()?;
    let n = (error.transpose() * inverse * error)[(0, 0)];
    n.is_finite().then_some(n)
}

fn summary(errors: &[f64], nees_values: &[f64]) -> TruthSummaryJson {
    let mut sorted = errors.to_vec();
    sorted.sort_by(f64::total_cmp);
    let median = (!sorted.is_empty()).then(|| {
        let n = sorted.len();
        if n % 2 == 1 {
            sorted[n / 2]
        } else {
            0.5 * (sorted[n / 2 - 1] + sorted[n / 2])
        }
    });
    let n = nees_values.len();
    TruthSummaryJson {
        compared: errors.len(),
        median_error_m: median,
        max_error_m: sorted.last().copied(),
        rms_error_m: (!errors.is_empty())
            .then(|| (errors.iter().map(|e| e * e).sum::<f64>() / errors.len() as f64).sqrt()),
        mean_nees: (n > 0).then(|| nees_values.iter().sum::<f64>() / n as f64),
        mean_nees_band_99: (n > 0).then(|| mean_chi2_band(3 * n, n, 0.01)),
    }
}

/// The central `1 − alpha` band `[q(α/2), q(1 − α/2)] / n` of the mean of
/// `n` χ²(3) values, whose sum is χ²(`dof` = 3n).
fn mean_chi2_band(dof: usize, n: usize, alpha: f64) -> [f64; 2] {
    [
        chi2_quantile(dof, alpha / 2.0) / n as f64,
        chi2_quantile(dof, 1.0 - alpha / 2.0) / n as f64,
    ]
}

/// The `p` quantile of χ²(`dof`), by bisection on [`chi2_cdf`].
fn chi2_quantile(dof: usize, p: f64) -> f64 {
    let k = dof as f64;
    let (mut lo, mut hi) = (0.0, k + 20.0 * (2.0 * k).sqrt() + 50.0);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if chi2_cdf(dof, mid) < p {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// `P(χ²(dof) ≤ x)`: the regularised lower incomplete gamma `P(k/2, x/2)`
/// by its series, `e^{−y} y^a / Γ(a + 1) · Σₙ yⁿ / ((a + 1)…(a + n))`.
fn chi2_cdf(dof: usize, x: f64) -> f64 {
    if x <= 0.0 {
        return 0.0;
    }
    let a = dof as f64 / 2.0;
    let y = x / 2.0;
    // ln Γ(a + 1) for a whole or half-whole a, from Γ(1) = 1 or Γ(1/2) = √π.
    let mut ln_gamma = if dof.is_multiple_of(2) {
        0.0
    } else {
        0.5 * std::f64::consts::PI.ln()
    };
    let mut z = if dof.is_multiple_of(2) { 1.0 } else { 0.5 };
    while z < a + 1.0 - 1e-9 {
        ln_gamma += z.ln();
        z += 1.0;
    }
    let (mut sum, mut term, mut n) = (1.0, 1.0, 1.0);
    while term > sum * 1e-17 {
        term *= y / (a + n);
        sum += term;
        n += 1.0;
    }
    ((-y + a * y.ln() - ln_gamma).exp() * sum).min(1.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use ftloc_io::contact_json::LineJson;

    fn contact(t: (f64, f64), point: Option<[f64; 3]>, std_m: f64) -> ContactJson {
        let var = std_m * std_m;
        ContactJson {
            t_start: t.0,
            t_end: t.1,
            samples: 100,
            observable: point.is_some(),
            point,
            std: point.map(|_| [std_m; 3]),
            covariance: point.map(|_| [[var, 0.0, 0.0], [0.0, var, 0.0], [0.0, 0.0, var]]),
            line: LineJson {
                point: [0.0; 3],
                direction: [0.0, 0.0, 1.0],
            },
            residual_rms: 0.0,
            peak_force: 10.0,
            spread_deg: 20.0,
            reduced_chi_square: 1.0,
            mean_pitch_m: 0.0,
            flags: Vec::new(),
            spikes: 0,
            baseline: None,
            source: None,
            mesh: None,
        }
    }

    fn truth_event(index: usize, t: (f64, f64), point: [f64; 3], single: bool) -> TruthEvent {
        TruthEvent {
            index,
            kind: "press".into(),
            t_start: t.0,
            t_end: t.1,
            point: Vector3::from(point),
            observable: true,
            single_contact: single,
        }
    }

    #[test]
    fn contacts_pair_with_the_event_they_overlap_most() {
        let truth = TruthFile {
            events: vec![
                truth_event(0, (1.0, 2.0), [0.0, 0.0, 0.15], true),
                truth_event(1, (3.0, 4.0), [0.01, 0.0, 0.15], true),
                truth_event(2, (5.0, 6.0), [0.0, 0.0, 0.1], false),
                truth_event(3, (7.0, 8.0), [0.0, 0.0, 0.1], true),
            ],
            torque_unit: None,
            force_unit: None,
        };
        let contacts = vec![
            contact((1.01, 2.0), Some([0.001, 0.0, 0.15]), 0.001),
            contact((2.9, 4.1), Some([0.01, 0.002, 0.15]), 0.001),
            contact((5.0, 6.0), Some([0.0, 0.0, 0.2]), 0.001),
            contact((9.0, 9.5), None, 0.001),
        ];
        let t = compare("truth.json", &truth, &contacts);
        assert_eq!(t.missed_events, vec![3]);
        assert_eq!(t.contacts[0].event, Some(0));
        assert_eq!(t.contacts[1].event, Some(1));
        assert!((t.contacts[0].error_m.unwrap() - 0.001).abs() < 1e-12);
        // NEES of an error of one sigma on one axis is 1.
        assert!((t.contacts[0].nees.unwrap() - 1.0).abs() < 1e-9);
        assert!((t.contacts[1].nees.unwrap() - 4.0).abs() < 1e-9);
        assert!(t.contacts[2].note.as_deref().unwrap().contains("two contacts"));
        assert_eq!(t.contacts[3].event, None);
        let s = &t.summary;
        assert_eq!(s.compared, 2);
        assert!((s.median_error_m.unwrap() - 0.0015).abs() < 1e-12);
        assert!((s.max_error_m.unwrap() - 0.002).abs() < 1e-12);
        assert!((s.mean_nees.unwrap() - 2.5).abs() < 1e-9);
    }

    #[test]
    fn loads_and_moves_are_not_contacts() {
        let mut cable = truth_event(0, (0.5, 0.7), [0.0, 0.004, 0.07], true);
        cable.kind = "cable".into();
        cable.observable = false;
        let mut motion = truth_event(2, (2.0, 2.7), [0.0, 0.0, 0.07], true);
        motion.kind = "motion".into();
        let truth = TruthFile {
            events: vec![
                cable,
                truth_event(1, (1.0, 1.5), [0.0, 0.0, 0.15], true),
                motion,
                truth_event(3, (2.9, 3.3), [0.01, 0.0, 0.1], true),
            ],
            torque_unit: None,
            force_unit: None,
        };
        let contacts = vec![
            contact((0.55, 0.9), None, 0.001),
            contact((1.0, 1.5), Some([0.0, 0.0, 0.151]), 0.001),
            // Over the move and the next contact: paired with the contact.
            contact((2.6, 3.3), Some([0.01, 0.0, 0.1]), 0.001),
            contact((2.1, 2.4), Some([0.0, 0.0, 0.05]), 0.001),
        ];
        let t = compare("truth.json", &truth, &contacts);
        assert_eq!(t.events, 2, "two contact events");
        assert!(t.missed_events.is_empty());
        assert_eq!(t.contacts[0].event, Some(0));
        assert!(t.contacts[0].note.as_deref().unwrap().contains("cable"));
        assert_eq!(t.contacts[2].event, Some(3));
        assert_eq!(t.contacts[3].event, Some(2));
        assert!(t.contacts[3].note.as_deref().unwrap().contains("move of the wrist"));
        assert!(t.contacts[3].error.is_none());
        assert_eq!(t.summary.compared, 2);
        // A missed cable or move is not a missed contact.
        let t = compare("truth.json", &truth, &contacts[1..3]);
        assert!(t.missed_events.is_empty());
    }

    #[test]
    fn the_nees_band_matches_chi_square_quantiles() {
        // Tabulated 0.5 % and 99.5 % quantiles: χ²(3) 0.0717, 12.838;
        // χ²(30) 13.787, 53.672.
        let [lo, hi] = mean_chi2_band(3, 1, 0.01);
        assert!((lo - 0.0717).abs() < 1e-3 && (hi - 12.838).abs() < 1e-2, "{lo} {hi}");
        let [lo, hi] = mean_chi2_band(30, 10, 0.01);
        assert!((lo - 1.3787).abs() < 1e-3 && (hi - 5.3672).abs() < 1e-3, "{lo} {hi}");
        assert!((chi2_cdf(2, 2.0) - (1.0 - (-1.0f64).exp())).abs() < 1e-12);
    }
}
