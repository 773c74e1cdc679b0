//! The three output formats of `ftloc locate`: a table for people, one JSON
//! object (docs/locate.md), and CSV (one row per contact).

use std::fmt::Write as _;
use std::io::{self, Write};

use ftloc_io::contact_json::{LocateJson, TruthContactJson};

use super::flags;
use crate::output::json_io_error;
use crate::text_table::{Align, TextTable};

/// `--format`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Format {
    /// Aligned columns for people (the default).
    #[default]
    Table,
    /// One JSON object.
    Json,
    /// CSV, one row per contact.
    Csv,
}

impl std::str::FromStr for Format {
    type Err = anyhow::Error;

    fn from_str(s: &str) -> anyhow::Result<Self> {
        match s.to_ascii_lowercase().as_str() {
            "table" => Ok(Self::Table),
            "json" => Ok(Self::Json),
            "csv" => Ok(Self::Csv),
            _ => anyhow::bail!("--format {s:?} is unknown; use --format table, json or csv"),
        }
    }
}

/// Times at or beyond this (s) are taken for epoch stamps: the table shows
/// times since the log's first sample instead, and says from when.
pub const EPOCH_SECS: f64 = 1e5;

/// What the table's first line says about the run besides the JSON object.
#[derive(Debug, Clone, Default)]
pub struct RunSummary {
    /// Where the times come from (`column t (s)`).
    pub time: String,
    /// Where the motion inputs come from (`IMU: topic /imu`), if any.
    pub motion: Vec<String>,
}

/// Writes `result` to `out` in `format`.
pub fn write(out: &mut dyn Write, format: Format, result: &LocateJson, summary: &RunSummary) -> io::Result<()> {
    match format {
        Format::Json => {
            serde_json::to_writer_pretty(&mut *out, result).map_err(json_io_error)?;
            writeln!(out)
        }
        Format::Csv => out.write_all(csv(result).as_bytes()),
        Format::Table => out.write_all(table(result, summary).as_bytes()),
    }
}

/// The CSV columns, in order.
pub const CSV_HEADER: &str = "event,t_start,t_end,samples,observable,x_m,y_m,z_m,std_x_m,std_y_m,std_z_m,\
line_point_x_m,line_point_y_m,line_point_z_m,line_dir_x,line_dir_y,line_dir_z,residual_rms_nm,peak_force_n,\
spread_deg,reduced_chi_square,mean_pitch_m,flags";

/// The CSV columns added with `--truth`.
pub const CSV_TRUTH_COLUMNS: &str = "truth_event,error_m,nees";

fn csv(result: &LocateJson) -> String {
    let mut s = String::from(CSV_HEADER);
    let truth = result.truth.as_ref();
    if truth.is_some() {
        s.push(',');
        s.push_str(CSV_TRUTH_COLUMNS);
    }
    s.push('\n');
    let opt = |v: Option<f64>| v.map_or(String::new(), |x| x.to_string());
    for (i, c) in result.contacts.iter().enumerate() {
        let opt3 = |v: &Option<[f64; 3]>| match v {
            Some(v) => format!("{},{},{}", v[0], v[1], v[2]),
            None => ",,".to_owned(),
        };
        let _ = write!(
            s,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            i + 1,
            c.t_start,
            c.t_end,
            c.samples,
            c.observable,
            opt3(&c.point),
            opt3(&c.std),
            c.line.point[0],
            c.line.point[1],
            c.line.point[2],
            c.line.direction[0],
            c.line.direction[1],
            c.line.direction[2],
            c.residual_rms,
            c.peak_force,
            c.spread_deg,
            c.reduced_chi_square,
            c.mean_pitch_m,
            c.flags.join(";"),
        );
        if let Some(t) = truth {
            let row = t.contacts.get(i);
            let _ = write!(
                s,
                ",{},{},{}",
                row.and_then(|r| r.event).map_or(String::new(), |e| e.to_string()),
                opt(row.and_then(|r| r.error_m)),
                opt(row.and_then(|r| r.nees)),
            );
        }
        s.push('\n');
    }
    s
}

/// A length in mm with `decimals` decimals.
fn mm(v: f64, decimals: usize) -> String {
    format!("{:.decimals$}", v * 1e3)
}

/// The contacts table's columns and rows (as the table output shows them;
/// `index.html` of `--plot` shows the same).
pub fn contact_rows(result: &LocateJson) -> (Vec<(&'static str, Align)>, Vec<Vec<String>>) {
    let t0 = result.log.as_ref().and_then(|l| l.t_first).unwrap_or(0.0);
    let epoch = t0.abs() >= EPOCH_SECS;
    let truth = result.truth.as_ref();
    let (start_head, end_head) = if epoch {
        ("start (s after t0)", "end (s after t0)")
    } else {
        ("start (s)", "end (s)")
    };
    let mut columns = vec![
        ("#", Align::Right),
        (start_head, Align::Right),
        (end_head, Align::Right),
        ("samples", Align::Right),
        ("x (mm)", Align::Right),
        ("y (mm)", Align::Right),
        ("z (mm)", Align::Right),
        ("± x", Align::Right),
        ("± y", Align::Right),
        ("± z", Align::Right),
        ("spread", Align::Right),
        ("peak (N)", Align::Right),
    ];
    let any_spikes = result.contacts.iter().any(|c| c.spikes > 0);
    if any_spikes {
        columns.push(("spikes", Align::Right));
    }
    let any_source = result.contacts.iter().any(|c| c.source.is_some());
    if any_source {
        columns.push(("source", Align::Left));
    }
    if truth.is_some() {
        columns.push(("error (mm)", Align::Right));
        columns.push(("NEES", Align::Right));
    }
    columns.push(("flags", Align::Left));
    let mut rows = Vec::new();
    for (i, c) in result.contacts.iter().enumerate() {
        let mut row = vec![
            (i + 1).to_string(),
            format!("{:.4}", c.t_start - if epoch { t0 } else { 0.0 }),
            format!("{:.4}", c.t_end - if epoch { t0 } else { 0.0 }),
            c.samples.to_string(),
        ];
        match (&c.point, &c.std) {
            (Some(p), Some(sd)) => {
                row.extend(p.iter().map(|v| mm(*v, 2)));
                row.extend(sd.iter().map(|v| mm(*v, 3)));
            }
            // Explained under the table, with the line the contact is on.
            _ => row.extend(std::iter::repeat_n("-".to_owned(), 6)),
        }
        row.push(format!("{:.1}°", c.spread_deg));
        row.push(format!("{:.2}", c.peak_force));
        if any_spikes {
            row.push(c.spikes.to_string());
        }
        if any_source {
            row.push(c.source.clone().unwrap_or_default());
        }
        if let Some(truth) = truth {
            let r: Option<&TruthContactJson> = truth.contacts.get(i);
            row.push(r.and_then(|r| r.error_m).map_or("-".into(), |e| mm(e, 3)));
            row.push(r.and_then(|r| r.nees).map_or("-".into(), |v| format!("{v:.2}")));
        }
        row.push(if c.flags.is_empty() {
            "-".to_owned()
        } else {
            c.flags.join(",")
        });
        rows.push(row);
    }
    (columns, rows)
}

fn table(result: &LocateJson, summary: &RunSummary) -> String {
    let mut s = String::new();
    let n = result.contacts.len();
    let log = result.log.as_ref();
    let t0 = log.and_then(|l| l.t_first).unwrap_or(0.0);
    let epoch = t0.abs() >= EPOCH_SECS;
    let samples = log.map_or(0, |l| l.samples);
    let duration = log.and_then(|l| Some(l.t_last? - l.t_first?)).unwrap_or(0.0);
    let rate = log
        .and_then(|l| l.rate_hz)
        .map_or(String::new(), |r| format!(" at {} Hz", rate_text(r)));
    let time = if summary.time.is_empty() {
        String::new()
    } else {
        format!(" (times from {})", summary.time)
    };
    let spikes = log.map_or(0, |l| l.spikes);
    let _ = writeln!(
        s,
        "{}: {} samples over {:.3} s{rate}{time}, method {}: {} contact{} found{}",
        log.map_or("", |l| l.file.as_str()),
        samples,
        duration,
        result.method,
        n,
        if n == 1 { "" } else { "s" },
        if spikes > 0 {
            format!(", {spikes} spike{} removed", if spikes == 1 { "" } else { "s" })
        } else {
            String::new()
        }
    );
    if !summary.motion.is_empty() {
        let _ = writeln!(s, "Motion inputs: {}.", summary.motion.join("; "));
    }
    if n == 0 {
        return s;
    }
    if epoch {
        let _ = writeln!(
            s,
            "Times are seconds after the log's first sample, t0 = {t0:.6} s (add t0 for the log's own time base, as in --format json)."
        );
    }
    let truth = result.truth.as_ref();
    let (columns, rows) = contact_rows(result);
    let mut t = TextTable::new(&columns);
    for row in rows {
        t.row(row);
    }
    s.push_str(&t.render(0));
    let _ = writeln!(
        s,
        "Points are in the sensor frame; ± is one standard deviation per axis (mm); spread is how much the force \
         direction turned during the contact."
    );
    if result.contacts.iter().any(|c| c.source.is_some()) {
        let _ = writeln!(
            s,
            "source: wrench (the wrench alone), mesh (where the line of action enters the tool's mesh), fused (the \
             wrench's point constrained to the mesh's surface)."
        );
    }
    for (i, c) in result.contacts.iter().enumerate() {
        if !c.observable {
            let p = c.line.point;
            let _ = writeln!(
                s,
                "{}: not observable: the force directions are too close to parallel (spread {:.1}°) to fix a point; \
                 the contact is on the line through ({} {} {}) mm along ({:.3} {:.3} {:.3})",
                i + 1,
                c.spread_deg,
                mm(p[0], 2),
                mm(p[1], 2),
                mm(p[2], 2),
                c.line.direction[0],
                c.line.direction[1],
                c.line.direction[2],
            );
        }
    }
    let legend = flags::legend(result.contacts.iter().flat_map(|c| c.flags.iter().map(String::as_str)));
    if !legend.is_empty() {
        let _ = writeln!(s, "Flags:");
        for line in legend {
            let _ = writeln!(s, "  {line}");
        }
    }
    if let Some(truth) = truth {
        s.push_str(&truth_text(truth));
    }
    s
}

/// The comparison with the truth, for the table.
fn truth_text(truth: &ftloc_io::contact_json::TruthJson) -> String {
    let mut s = String::new();
    let found = truth.events - truth.missed_events.len();
    let _ = write!(s, "Against {}: {found} of {} events found", truth.file, truth.events);
    if !truth.missed_events.is_empty() {
        let list: Vec<String> = truth.missed_events.iter().map(|e| e.to_string()).collect();
        let _ = write!(s, " (missed: event {})", list.join(", "));
    }
    let sm = &truth.summary;
    match (sm.median_error_m, sm.max_error_m, sm.rms_error_m) {
        (Some(median), Some(max), Some(rms)) => {
            let _ = write!(
                s,
                "; over {} contact{}, error median {} mm, max {} mm, RMS {} mm",
                sm.compared,
                if sm.compared == 1 { "" } else { "s" },
                mm(median, 3),
                mm(max, 3),
                mm(rms, 3)
            );
        }
        _ => {
            let _ = write!(s, "; no contact with a point to compare");
        }
    }
    if let (Some(mean), Some([lo, hi])) = (sm.mean_nees, sm.mean_nees_band_99) {
        let _ = write!(
            s,
            "; mean NEES {mean:.2} (3 for an honest uncertainty; 99 % of runs fall within {lo:.2}-{hi:.2})"
        );
    }
    s.push_str(".\n");
    for r in &truth.contacts {
        if let Some(note) = &r.note {
            let _ = writeln!(s, "{}: {note}", r.contact);
        }
    }
    s
}

/// A rate for people: whole Hz from 10 Hz, else three significant digits.
fn rate_text(rate_hz: f64) -> String {
    if rate_hz >= 10.0 {
        format!("{rate_hz:.0}")
    } else {
        format!("{rate_hz:.3}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ftloc_io::contact_json::{ContactJson, LineJson};

    fn contact(observable: bool) -> ContactJson {
        ContactJson {
            t_start: 1.203,
            t_end: 1.655,
            samples: 453,
            observable,
            point: observable.then_some([0.0123, -0.0045, 0.1502]),
            std: observable.then_some([0.00004, 0.00004, 0.0002]),
            covariance: observable.then_some([[1.6e-9, 0.0, 0.0], [0.0, 1.6e-9, 0.0], [0.0, 0.0, 4e-8]]),
            line: LineJson {
                point: [0.0, 0.0, 0.15],
                direction: [0.0, 0.0, 1.0],
            },
            residual_rms: 0.0011,
            peak_force: 18.4,
            spread_deg: 21.7,
            reduced_chi_square: 1.02,
            mean_pitch_m: 0.0001,
            flags: if observable {
                vec![]
            } else {
                vec!["second_contact_or_torsion".into()]
            },
            spikes: 0,
            baseline: None,
            source: None,
            mesh: None,
        }
    }

    #[test]
    fn csv_has_one_row_per_contact_and_empty_fields_for_null() {
        let result = LocateJson::new("lsq", vec![contact(true), contact(false)]);
        let text = csv(&result);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 3);
        let width = CSV_HEADER.split(',').count();
        assert!(lines.iter().all(|l| l.split(',').count() == width), "{text}");
        assert!(
            lines[1].starts_with("1,1.203,1.655,453,true,0.0123,-0.0045,0.1502,"),
            "{text}"
        );
        assert!(lines[2].contains(",false,,,,,,,"), "{text}");
        assert!(lines[2].ends_with("second_contact_or_torsion"), "{text}");
    }

    #[test]
    fn table_shows_millimetres_unobservable_lines_and_a_legend() {
        let result = LocateJson::new("robust", vec![contact(true), contact(false)]);
        let text = table(&result, &RunSummary::default());
        assert!(text.contains("2 contacts found"), "{text}");
        assert!(text.contains("12.30   -4.50  150.20"), "{text}");
        assert!(text.contains("2: not observable"), "{text}");
        assert!(text.contains("line through (0.00 0.00 150.00) mm"), "{text}");
        assert!(text.contains("Flags:\n  second_contact_or_torsion: "), "{text}");
        let none = table(&LocateJson::new("lsq", vec![]), &RunSummary::default());
        assert!(none.contains("0 contacts found"), "{none}");
    }

    #[test]
    fn epoch_times_are_shown_from_the_first_sample_and_stay_aligned() {
        let mut a = contact(true);
        a.t_start = 1_700_000_000.5;
        a.t_end = 1_700_000_001.25;
        let mut b = a.clone();
        b.t_start = 1_700_000_123.5;
        b.t_end = 1_700_000_124.0;
        let mut result = LocateJson::new("robust", vec![a, b]);
        result.log = Some(ftloc_io::contact_json::LogJson {
            file: "epoch.csv".into(),
            format: "csv".into(),
            header: None,
            delimiter: None,
            time_column: Some("t".into()),
            time_unit: Some("s".into()),
            samples: 10,
            t_first: Some(1_700_000_000.0),
            t_last: Some(1_700_000_200.0),
            rate_hz: Some(1000.0),
            spikes: 0,
            motion: None,
            motion_sources: Vec::new(),
        });
        let text = table(&result, &RunSummary::default());
        assert!(text.contains("t0 = 1700000000.000000 s"), "{text}");
        let rows: Vec<&str> = text
            .lines()
            .filter(|l| l.trim_start().starts_with(['1', '2']))
            .collect();
        assert_eq!(rows.len(), 2, "{text}");
        assert!(rows[0].contains("0.5000") && rows[1].contains("123.5000"), "{text}");
        // The columns end at the same place on both rows and the header.
        let header = text.lines().find(|l| l.contains("start (s after t0)")).unwrap();
        let end = |l: &str, what: &str| l.find(what).map(|k| k + what.len());
        assert_eq!(end(header, "start (s after t0)"), end(rows[1], "123.5000"), "{text}");
    }

    #[test]
    fn json_is_the_contract_object() {
        let result = LocateJson::new("lsq", vec![contact(false)]);
        let mut out = Vec::new();
        write(&mut out, Format::Json, &result, &RunSummary::default()).unwrap();
        let v: serde_json::Value = serde_json::from_slice(&out).unwrap();
        assert_eq!(v["frame"], "sensor");
        assert_eq!(v["units"]["torque"], "N*m");
        assert!(v["contacts"][0]["point"].is_null());
        assert!(v["contacts"][0]["std"].is_null());
        assert!(v["contacts"][0]["covariance"].is_null());
        assert_eq!(v["contacts"][0]["line"]["direction"][2], 1.0);
    }
}
