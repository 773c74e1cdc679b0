//! The report's text: Markdown for `report.md`, plain text for the terminal.
//! Every number comes from the run's [`PaperResults`]; the source's
//! published numbers are always in columns of their own, labelled so.

use std::fmt::Write as _;

use ftloc_sim::experiment::{ComparedMethod, Condition, METHODS, PaperResults, Sweep, SweepPoint, published, trial};

use crate::text_table::{Align, TextTable};

/// The methods compared in the tables after Table 1 (the traditional one
/// needs a probe of known length and is only meaningful in Table 1 and 3).
const LOCALIZERS: [ComparedMethod; 4] = [
    ComparedMethod::Paper,
    ComparedMethod::PaperWide,
    ComparedMethod::Lsq,
    ComparedMethod::Robust,
];

/// A length in mm with a precision that suits it.
fn mm(v: Option<f64>) -> String {
    match v {
        None => "—".into(),
        Some(x) if x.abs() < 0.095 => format!("{x:.3}"),
        Some(x) if x.abs() < 99.5 => format!("{x:.2}"),
        Some(x) => format!("{x:.0}"),
    }
}

/// Three significant digits, no trailing zeros: 0.0156, 7.5, 102.
fn sig3(v: f64) -> String {
    if !(v > 0.0 && v.is_finite()) {
        return format!("{v}");
    }
    let decimals = (2.0 - v.log10().floor()).max(0.0) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

fn ratio(v: Option<f64>) -> String {
    v.map_or("—".into(), |x| {
        if x < 0.01 { format!("{x:.4}") } else { format!("{x:.2}") }
    })
}

fn quad(v: Option<[f64; 4]>) -> String {
    v.map_or("—".into(), |a| {
        format!(
            "{} / {} / {} / {}",
            mm(Some(a[0])),
            mm(Some(a[1])),
            mm(Some(a[2])),
            mm(Some(a[3]))
        )
    })
}

fn triple(v: Option<[f64; 3]>) -> String {
    v.map_or("—".into(), |a| {
        format!("{} / {} / {}", mm(Some(a[0])), mm(Some(a[1])), mm(Some(a[2])))
    })
}

fn rms(values: impl Iterator<Item = f64>) -> f64 {
    let v: Vec<f64> = values.collect();
    (v.iter().map(|x| x * x).sum::<f64>() / v.len().max(1) as f64).sqrt()
}

fn median(mut v: Vec<f64>) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    Some(if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    })
}

fn sweep_efficiencies(results: &PaperResults, m: ComparedMethod) -> Vec<f64> {
    [&results.spread_sweep, &results.samples_sweep, &results.noise_sweep]
        .iter()
        .flat_map(|s| s.points.iter())
        .filter_map(|p| p.summary.efficiency[m.index()])
        .collect()
}

/// The base point of the spread sweep (cone half-angle = the tables' cone).
fn base_point(results: &PaperResults) -> Option<&SweepPoint> {
    let cone = results.config.cone_half_angle_deg;
    results.spread_sweep.points.iter().find(|p| (p.x - cone).abs() < 1e-9)
}

fn describe_min(sweep: &Sweep, value: Option<f64>, unit: &str, digits: usize) -> String {
    let first = sweep.points.first().map(|p| p.x);
    let last = sweep.points.last().map(|p| p.x);
    match (value, first, last) {
        (None, _, Some(l)) => format!("not reached (up to {l:.digits$}{unit})"),
        (Some(v), Some(f), _) if (v - f).abs() < 1e-9 => format!("≤ {v:.digits$}{unit} (smallest tested)"),
        (Some(v), _, _) => format!("≥ {v:.digits$}{unit}"),
        _ => "—".into(),
    }
}

fn describe_max(sweep: &Sweep, value: Option<f64>, unit: &str) -> String {
    let first = sweep.points.first().map(|p| p.x);
    let last = sweep.points.last().map(|p| p.x);
    match (value, first, last) {
        (None, Some(f), _) => format!("not even at {f:.3}{unit} (smallest tested)"),
        (Some(v), _, Some(l)) if (v - l).abs() < 1e-12 => format!("≥ {v:.3}{unit} (largest tested)"),
        (Some(v), _, _) => format!("≤ {v:.3}{unit}"),
        _ => "—".into(),
    }
}

fn condition(results: &PaperResults, m: ComparedMethod, threshold_mm: f64) -> Option<&Condition> {
    results
        .conditions
        .iter()
        .find(|c| c.method == m && (c.threshold_mm - threshold_mm).abs() < 1e-12)
}

/// The Markdown report: the setting, the source's three tables, the
/// distance from the bound, when the claims hold, the sensors, the figures
/// and the caveats, in that order.
pub fn markdown(results: &PaperResults, wall_secs: f64, command: &str, plots: &[&str]) -> String {
    let mut s = String::new();
    intro(&mut s, results, wall_secs, command);
    what_was_simulated(&mut s, results);
    table1(&mut s, results);
    table2(&mut s, results);
    table3(&mut s, results);
    distance_from_bound(&mut s, results);
    conditions(&mut s, results);
    sensors(&mut s, results);
    figures(&mut s, results, plots);
    caveats(&mut s);
    s
}

/// A table of these column headers (the Markdown renderer ignores the
/// alignment).
fn md_table(columns: &[&str]) -> TextTable {
    let columns: Vec<(&str, Align)> = columns.iter().map(|c| (*c, Align::Left)).collect();
    TextTable::new(&columns)
}

/// The title, what the source and this report are, and how it was made.
fn intro(s: &mut String, results: &PaperResults, wall_secs: f64, command: &str) {
    let c = &results.config;
    let _ = writeln!(s, "# The source's experiments, reproduced in simulation\n");
    let _ = writeln!(
        s,
        "*The source* is the published method ftloc starts from: a self-constrained collision localization \
         for robot end-effectors from the sequential six-axis force/torque measurements of one collision. \
         Each measured wrench fixes a line of action; the source intersects pairs of lines projected on the \
         coordinate planes and keeps the candidate point with the least torque error over the collision \
         (a minimum-error search), with no model of the touched surface. This report runs its three \
         experiments in simulation with the source's method, the \"traditional\" known-geometry method it \
         compares against, and ftloc's estimators (least squares over all samples at the Cramér–Rao bound, \
         and a robust variant); `docs/experiments.md` in the ftloc repository explains the settings and \
         `docs/estimators.md` the methods.\n"
    );
    let _ = writeln!(
        s,
        "Produced by `{command}` (seed {}, {} mode): {} simulated presses in {:.1} s. \
         The simulation is deterministic: the same command gives the same numbers on any machine \
         (only this run time differs). Every number below comes from this run, except the columns \
         labelled **published (source, physical rig)**, which quote the source's own tables for \
         comparison. All errors are distances in millimetres between an estimate and the true \
         contact point.\n",
        c.seed,
        if c.quick { "quick" } else { "full" },
        results.trials,
        wall_secs
    );
}

/// The simulated sensor, probe, workpiece, press, preprocessing, methods
/// and bound.
fn what_was_simulated(s: &mut String, results: &PaperResults) {
    let c = &results.config;
    let (force_std, torque_std) = c.sensor.effective_noise_std();
    let _ = writeln!(s, "## What was simulated\n");
    let _ = writeln!(
        s,
        "* **Sensor**: {} at {} Hz; per-axis noise σ = {:.4} N and {:.5} N·m (the datasheet \
         resolution taken as one-sigma noise), a constant bias (σ {} N, {} N·m, new at every press), a drift of up \
         to {:.4} N/s, and a fixed calibration cross-talk of up to ±{:.1} % between axes (one \
         physical unit for all of Tables 1–3).",
        c.sensor.description,
        c.sensor.rate_hz,
        force_std.x,
        torque_std.x,
        c.sensor.bias_force_std_n,
        c.sensor.bias_torque_std_n_m,
        c.sensor.drift_force_n_per_s,
        100.0 * c.sensor.cross_talk
    );
    let _ = writeln!(
        s,
        "* **Probe**: {:.0} mm from the sensor origin to the end of a ball tip of radius {:.1} mm. \
         The traditional method believes the probe is {:.1} mm longer than it is and that the \
         contact is on the tip plane.",
        c.probe_length_m * 1e3,
        c.tip_radius_m * 1e3,
        c.nominal_length_error_m * 1e3
    );
    let _ = writeln!(
        s,
        "* **Workpiece**: a 100 mm cube. The probe touches a face tilted {:.0}–{:.0}° from its normal, \
         at a random azimuth and wrist roll, in a static pose (the tool's gravity is constant and \
         cancels in the differences).",
        c.tilt_range_deg.0, c.tilt_range_deg.1
    );
    let _ = writeln!(
        s,
        "* **Press**: 0.3 s raised-cosine ramp, 0.6 s hold (5 % ripple), 0.3 s release, {:.0} N \
         nominal ({:.0} N in Table 3); the force direction wanders inside a friction cone of \
         half-angle {:.0}° (μ = tan {:.0}° = {:.2}) at about 1.5 Hz.",
        c.peak_force_n,
        1.5 * c.peak_force_n,
        c.cone_half_angle_deg,
        c.cone_half_angle_deg,
        (c.cone_half_angle_deg.to_radians()).tan()
    );
    let _ = writeln!(
        s,
        "* **Preprocessing** (the source's, for every method alike): baseline `F0` = mean of the {:.1} s \
         before the onset; differences `dF = F − F0` over the press; the samples with \
         `|dF| ≥ {:.0} %` of the press's largest are used.",
        trial::BASELINE_SECS,
        100.0 * trial::FORCE_FRACTION
    );
    let _ = writeln!(
        s,
        "* **Methods**: *traditional* = known probe length, each line of action meets the tip plane \
         (`ftloc_core::surface::Probe`, |f|²-weighted mean); *source method* = projection + \
         minimum-error search over pairs of consecutive samples, as the source describes it \
         (`ftloc_core::paper`); *source, wide pairs* = the same search over pairs (i, i + N/8); \
         *ftloc lsq* = closed-form generalised least squares with errors-in-variables correction; \
         *ftloc robust* = RANSAC + IRLS, `ftloc locate`'s default."
    );
    let _ = writeln!(
        s,
        "* **Bound**: the Cramér–Rao bound of the point from the noise-free forces of the samples \
         used, plus the error the baseline's own noise adds (it is common to every difference); \
         \"Bound\" columns give its root-mean-square radius √trace. Efficiency = bound / observed \
         mean squared error (1 = at the bound).\n"
    );
}

/// Table 1: the error at 10 random points, its RMS and efficiency, and the
/// same with an ideal calibration.
fn table1(s: &mut String, results: &PaperResults) {
    let c = &results.config;
    let _ = writeln!(s, "## Table 1: accuracy at 10 random points\n");
    let mut t = md_table(&[
        "Point",
        "Face",
        "Tilt (°)",
        "Spread (°)",
        "Traditional",
        "Source method",
        "Source, wide pairs",
        "ftloc lsq",
        "ftloc robust",
        "Bound",
        "Published (source, physical rig): traditional",
        "Published (source, physical rig): proposed",
    ]);
    for r in &results.table1 {
        let mut row = vec![
            r.point.to_string(),
            r.face.clone(),
            format!("{:.1}", r.tilt_deg),
            format!("{:.1}", r.spread_deg),
        ];
        row.extend(METHODS.iter().map(|m| mm(r.error_mm[m.index()])));
        row.extend([
            mm(r.bound_rms_mm),
            format!("{:.2}", r.published_mm.0),
            format!("{:.2}", r.published_mm.1),
        ]);
        t.row(row);
    }
    let t1 = &results.table1_summary;
    let pub_trad = rms(published::TABLE1_MM.iter().map(|p| p.0));
    let pub_prop = rms(published::TABLE1_MM.iter().map(|p| p.1));
    let mut rms_row = vec!["**RMS**".to_owned(), String::new(), String::new(), String::new()];
    rms_row.extend(
        METHODS
            .iter()
            .map(|m| format!("**{}**", mm(t1.rms_error_mm[m.index()]))),
    );
    rms_row.extend([mm(t1.bound_rms_mm), format!("{pub_trad:.2}"), format!("{pub_prop:.2}")]);
    t.row(rms_row);
    let mut efficiency_row = vec!["**Efficiency**".to_owned(), String::new(), String::new(), String::new()];
    efficiency_row.extend(METHODS.iter().map(|m| ratio(t1.efficiency[m.index()])));
    efficiency_row.push("1".to_owned());
    t.row(efficiency_row);
    s.push_str(&t.render_markdown());
    s.push('\n');
    let ideal = &results.table1_ideal_summary;
    let _ = writeln!(
        s,
        "With an ideal calibration (no cross-talk, bias or drift; same presses otherwise) the RMS errors are \
         {} for traditional, source, source wide pairs, ftloc lsq and ftloc robust (bound {}): the \
         difference is the share of the ±{:.1} % cross-talk, a systematic error no estimator can remove.\n",
        METHODS
            .iter()
            .map(|m| mm(ideal.rms_error_mm[m.index()]))
            .collect::<Vec<_>>()
            .join(", "),
        mm(ideal.bound_rms_mm),
        100.0 * c.sensor.cross_talk
    );
}

/// Table 2: the repeatability at 6 points.
fn table2(s: &mut String, results: &PaperResults) {
    let _ = writeln!(s, "## Table 2: repeatability (10 presses at each of 6 points)\n");
    let _ = writeln!(
        s,
        "Standard deviation of the estimate over the 10 presses, per axis of the workpiece frame, \
         `x / y / z / overall` with overall = √(mean of the three variances). The force varies \
         from 6 to 14 N between presses. With 10 presses a standard deviation is itself uncertain \
         by about ±24 %.\n"
    );
    let mut t = md_table(&[
        "Point",
        "Face",
        "Source method",
        "Source, wide pairs",
        "ftloc lsq",
        "ftloc robust",
        "Bound",
        "Published (source, physical rig)",
    ]);
    for r in &results.table2 {
        let p = r.published_mm;
        let mut row = vec![r.point.clone(), r.face.clone()];
        row.extend(LOCALIZERS.iter().map(|m| quad(r.std_mm[m.index()])));
        row.extend([
            quad(r.bound_std_mm),
            format!("{:.2} / {:.2} / {:.2} / {:.2}", p.0, p.1, p.2, p.3),
        ]);
        t.row(row);
    }
    s.push_str(&t.render_markdown());
    let _ = writeln!(
        s,
        "\nThe traditional method's scatter is small because it does not estimate the position along the \
         line at all: it assumes it (and is biased by the wrong length, Table 1).\n"
    );
}

/// Table 3: a deforming workpiece.
fn table3(s: &mut String, results: &PaperResults) {
    let c = &results.config;
    let _ = writeln!(s, "## Table 3: deformation (5 sets of 10 presses)\n");
    let _ = writeln!(
        s,
        "The workpiece yields: while pressed, the contact point moves {:.1} mm into the tool (the \
         contact patch spreads over the ball) and slides {:.1} mm sideways, in proportion to the load. \
         The error is measured from the point at the nominal peak force. `max / mean / std` of the \
         error over each set.\n",
        c.deformation_m.0 * 1e3,
        c.deformation_m.1 * 1e3
    );
    let mut t = md_table(&[
        "Set",
        "Traditional",
        "Source method",
        "Source, wide pairs",
        "ftloc lsq",
        "ftloc robust",
        "Bound (RMS)",
        "Published (source, physical rig)",
    ]);
    for r in &results.table3 {
        let p = r.published_mm;
        let mut row = vec![r.set.to_string()];
        row.extend(METHODS.iter().map(|m| triple(r.stats_mm[m.index()])));
        row.extend([mm(r.bound_rms_mm), format!("{:.2} / {:.2} / {:.2}", p.0, p.1, p.2)]);
        t.row(row);
    }
    s.push_str(&t.render_markdown());
    s.push('\n');
}

/// Each method's efficiency in each table and sweep.
fn distance_from_bound(s: &mut String, results: &PaperResults) {
    let c = &results.config;
    let _ = writeln!(s, "## How far each method is from the Cramér–Rao bound\n");
    let _ = writeln!(
        s,
        "Efficiency = (mean trace of the bound) / (observed mean squared error); its square root \
         inverted is how many times the bound's RMS error a method makes. Table 1 includes the \
         calibration's systematic error (which the bound, knowing only the noise, does not); Table 2 \
         uses variances only (the systematic part cancels); the sweeps use an ideal calibration, \
         so there the bound is the right yardstick. Each sweep point has {} presses, so a single \
         efficiency is uncertain by roughly ±{:.0} %; the median over all {} sweep points is steadier.\n",
        c.sweep_trials,
        100.0 * (2.0 / c.sweep_trials as f64).sqrt(),
        results.spread_sweep.points.len() + results.samples_sweep.points.len() + results.noise_sweep.points.len()
    );
    let at_base_header = format!(
        "RMS error / bound at {:.0}° cone, ~{:.0} samples",
        c.cone_half_angle_deg,
        base_point(results).map_or(0.0, |p| p.mean_samples)
    );
    let mut t = md_table(&[
        "Method",
        "Table 1",
        "Table 1, ideal calibration",
        "Table 2 (mean over points)",
        "Sweeps: median [min, max]",
        &at_base_header,
    ]);
    for m in METHODS {
        t.row(efficiency_row(results, m));
    }
    s.push_str(&t.render_markdown());
    s.push('\n');
}

/// One method's row of [`distance_from_bound`].
fn efficiency_row(results: &PaperResults, m: ComparedMethod) -> Vec<String> {
    let t2: Vec<f64> = results.table2.iter().filter_map(|r| r.efficiency[m.index()]).collect();
    let t2_mean = (!t2.is_empty()).then(|| t2.iter().sum::<f64>() / t2.len() as f64);
    let sw = sweep_efficiencies(results, m);
    let range = if sw.is_empty() {
        "— (no probe length in the sweeps)".to_string()
    } else {
        let lo = sw.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = sw.iter().copied().fold(0.0, f64::max);
        format!(
            "{} [{}, {}]",
            ratio(median(sw.clone())),
            ratio(Some(lo)),
            ratio(Some(hi))
        )
    };
    let at_base = base_point(results).and_then(|p| Some(p.summary.rms_error_mm[m.index()]? / p.summary.bound_rms_mm?));
    vec![
        m.label().to_owned(),
        ratio(results.table1_summary.efficiency[m.index()]),
        ratio(results.table1_ideal_summary.efficiency[m.index()]),
        ratio(t2_mean),
        range,
        at_base.map_or("—".into(), |r| format!("{r:.2}×")),
    ]
}

/// When the source's sub-millimetre claims hold, and the verdict.
fn conditions(s: &mut String, results: &PaperResults) {
    let c = &results.config;
    let _ = writeln!(s, "## When the source's sub-millimetre claims hold\n");
    let _ = writeln!(
        s,
        "The source reports 0.36–0.53 mm (Table 1), 0.06–0.09 mm repeatability (Table 2) and at most \
         0.64 mm under deformation (Table 3). Starting from the base setting (Mini45 noise, ~1000 samples, \
         {:.0}° cone, ideal calibration) and changing one factor at a time, the RMS error stays below \
         the threshold:\n",
        c.cone_half_angle_deg
    );
    let mut t = md_table(&[
        "Method",
        "Threshold",
        "Friction-cone half-angle",
        "Samples per press",
        "Force noise σ",
    ]);
    for threshold in [1.0, 0.5] {
        for m in LOCALIZERS {
            if let Some(cond) = condition(results, m, threshold) {
                t.row(vec![
                    m.label().to_owned(),
                    format!("< {threshold} mm"),
                    describe_min(&results.spread_sweep, cond.min_cone_half_angle_deg, "°", 1),
                    describe_min(&results.samples_sweep, cond.min_samples, "", 0),
                    describe_max(&results.noise_sweep, cond.max_force_noise_n, " N"),
                ]);
            }
        }
    }
    s.push_str(&t.render_markdown());
    s.push('\n');
    let _ = writeln!(s, "{}\n", verdict(results));
}

/// The same press with each sensor preset.
fn sensors(s: &mut String, results: &PaperResults) {
    let c = &results.config;
    let _ = writeln!(s, "### The same press with each sensor preset\n");
    let _ = writeln!(
        s,
        "Ideal calibration, the sweeps' base press ({:.0}° cone); the Nano17 (0.25 N·m range) gets a \
         50 mm probe and 3 N so that it does not saturate. RMS error (mm) over {} presses.\n",
        c.cone_half_angle_deg, c.sweep_trials
    );
    let mut t = md_table(&[
        "Sensor",
        "Rate (Hz)",
        "Probe, force",
        "σ force (N)",
        "σ torque (N·m)",
        "Source method",
        "Source, wide pairs",
        "ftloc lsq",
        "ftloc robust",
        "Bound",
    ]);
    for r in &results.sensors {
        let sm = &r.point.summary;
        let mut row = vec![
            r.description.clone(),
            format!("{:.0}", r.rate_hz),
            format!("{:.0} mm, {:.0} N", r.probe_length_m * 1e3, r.peak_force_n),
            format!("{:.4}", r.force_noise_n),
            format!("{:.6}", r.torque_noise_n_m),
        ];
        row.extend(LOCALIZERS.iter().map(|m| mm(sm.rms_error_mm[m.index()])));
        row.push(mm(sm.bound_rms_mm));
        t.row(row);
    }
    s.push_str(&t.render_markdown());
    s.push('\n');
}

/// The plots with their captions, and each sweep's data as a table.
fn figures(s: &mut String, results: &PaperResults, plots: &[&str]) {
    let _ = writeln!(s, "## Figures\n");
    let captions = [
        "RMS error against the half-angle of the friction cone inside which the force direction wanders (the spread of the force directions; the measured spread is about 1.4× the half-angle).",
        "RMS error against the number of samples per press, at a 15° cone (sample rate 100 Hz to 4 kHz, same press).",
        "RMS error against the noise level (Mini45 noise × 0.25 … 8).",
    ];
    for (file, caption) in plots.iter().zip(captions) {
        let _ = writeln!(s, "![{caption}]({file})\n\n*{caption}*\n");
    }
    let _ = writeln!(
        s,
        "Sweep data (RMS error in mm per method; bound; efficiency lsq / robust):\n"
    );
    for sweep in [&results.spread_sweep, &results.samples_sweep, &results.noise_sweep] {
        let _ = writeln!(s, "**{}** ({})\n", sweep.name, sweep.x_label);
        let mut t = md_table(&[
            "x",
            "spread (°)",
            "Source method",
            "Source, wide pairs",
            "ftloc lsq",
            "ftloc robust",
            "Bound",
            "efficiency lsq",
            "efficiency robust",
        ]);
        for p in &sweep.points {
            let e = &p.summary;
            let mut row = vec![sig3(p.x), format!("{:.1}", p.mean_spread_deg)];
            row.extend(LOCALIZERS.iter().map(|m| mm(e.rms_error_mm[m.index()])));
            row.extend([
                mm(e.bound_rms_mm),
                ratio(e.efficiency[ComparedMethod::Lsq.index()]),
                ratio(e.efficiency[ComparedMethod::Robust.index()]),
            ]);
            t.row(row);
        }
        s.push_str(&t.render_markdown());
        s.push('\n');
    }
}

/// What the simulation cannot say.
fn caveats(s: &mut String) {
    let _ = writeln!(s, "## Caveats\n");
    let _ = writeln!(
        s,
        "* This is a simulation. The source's rig ({}) is described too briefly to copy: \
         its sensor, probe, forces and sample rate are not given, so the settings above are typical \
         values, justified in `docs/experiments.md`. The published columns are the source's, \
         measured with stereo-vision ground truth of 0.2 mm accuracy; ours use the exact simulated truth.",
        published::RIG
    );
    let _ = writeln!(
        s,
        "* The source method is implemented as its text reads (`ftloc_core::paper`); \"sequential \
         pairs\" is read as consecutive samples. Its accuracy depends strongly on that reading, hence \
         the wide-pairs column.\n* Re-run with `--seed N` for another draw of every random choice."
    );
}

/// One paragraph stating, from the run, when the claims hold.
fn verdict(results: &PaperResults) -> String {
    let c = &results.config;
    let t1 = &results.table1_summary;
    let paper = t1.rms_error_mm[ComparedMethod::Paper.index()];
    let robust = t1.rms_error_mm[ComparedMethod::Robust.index()];
    let trad = t1.rms_error_mm[ComparedMethod::Traditional.index()];
    let mut s = format!(
        "**In this run:** with {} and a {:.0}° friction cone, the traditional method errs by {} mm RMS \
         (the source: 2.5 mm), the source method read literally by {} mm, and ftloc's default by {} mm \
         (the bound: {} mm). ",
        c.sensor.description,
        c.cone_half_angle_deg,
        mm(trad),
        mm(paper),
        mm(robust),
        mm(t1.bound_rms_mm)
    );
    let sub_mm = |m: ComparedMethod| t1.rms_error_mm[m.index()].is_some_and(|e| e < 1.0);
    let verdict = |ok: bool| if ok { "reproduced" } else { "not reproduced" };
    s.push_str(&format!(
        "Sub-millimetre accuracy as in the source's Table 1 is {} for the literal source method, {} for the \
         same search over wide pairs ({} mm) and {} for ftloc's estimators. ",
        verdict(sub_mm(ComparedMethod::Paper)),
        verdict(sub_mm(ComparedMethod::PaperWide)),
        mm(t1.rms_error_mm[ComparedMethod::PaperWide.index()]),
        verdict(sub_mm(ComparedMethod::Robust) && sub_mm(ComparedMethod::Lsq))
    ));
    if let Some(cond) = condition(results, ComparedMethod::Lsq, 1.0) {
        s.push_str(&format!(
            "An estimator at the bound needs a cone half-angle of {} (a measured spread above about {}°) for 1 mm, ",
            describe_min(&results.spread_sweep, cond.min_cone_half_angle_deg, "°", 1),
            cond.min_cone_half_angle_deg
                .and_then(|x| results.spread_sweep.points.iter().find(|p| p.x == x))
                .map_or("—".into(), |p| format!("{:.0}", p.mean_spread_deg))
        ));
    }
    if let Some(cond) = condition(results, ComparedMethod::Lsq, 0.5) {
        s.push_str(&format!(
            "{} for 0.5 mm, and, for 0.5 mm at the base setting, force noise of {}. ",
            describe_min(&results.spread_sweep, cond.min_cone_half_angle_deg, "°", 1),
            describe_max(&results.noise_sweep, cond.max_force_noise_n, " N")
        ));
    }
    if let Some(cond) = condition(results, ComparedMethod::Paper, 1.0) {
        s.push_str(&format!(
            "The literal source method reaches 1 mm only with a cone of {} and noise {}: its \
             candidates come from pairs of consecutive samples, whose forces are nearly parallel, so \
             each candidate is poorly determined along the line and the minimum-error search can only \
             pick the least bad of them.",
            describe_min(&results.spread_sweep, cond.min_cone_half_angle_deg, "°", 1),
            describe_max(&results.noise_sweep, cond.max_force_noise_n, " N")
        ));
    }
    s
}

/// The tables for the terminal: aligned columns, full names (Tables 1-3
/// and when the error stays below 1 mm).
pub fn terminal(results: &PaperResults) -> String {
    let mut s = String::new();
    terminal_table1(&mut s, results);
    terminal_table2(&mut s, results);
    terminal_table3(&mut s, results);
    terminal_conditions(&mut s, results);
    s
}

/// Table 1 for the terminal, with its RMS row.
fn terminal_table1(s: &mut String, results: &PaperResults) {
    let r = Align::Right;
    let _ = writeln!(
        s,
        "Table 1: error at each of 10 points (mm). \"Published\" columns quote the source's own results, \
         measured on its physical rig at other points (compare their spread, not row by row)."
    );
    let mut t = TextTable::new(&[
        ("point", r),
        ("face", r),
        ("traditional", r),
        ("source method", r),
        ("source, wide pairs", r),
        ("ftloc lsq", r),
        ("ftloc robust", r),
        ("bound", r),
        ("published traditional", r),
        ("published source", r),
    ]);
    for row in &results.table1 {
        let e = |m: ComparedMethod| mm(row.error_mm[m.index()]);
        t.row(vec![
            row.point.to_string(),
            row.face.clone(),
            e(ComparedMethod::Traditional),
            e(ComparedMethod::Paper),
            e(ComparedMethod::PaperWide),
            e(ComparedMethod::Lsq),
            e(ComparedMethod::Robust),
            mm(row.bound_rms_mm),
            format!("{:.2}", row.published_mm.0),
            format!("{:.2}", row.published_mm.1),
        ]);
    }
    let t1 = &results.table1_summary;
    let pub_trad = rms(published::TABLE1_MM.iter().map(|p| p.0));
    let pub_prop = rms(published::TABLE1_MM.iter().map(|p| p.1));
    let mut summary = vec!["RMS".to_owned(), String::new()];
    summary.extend(METHODS.iter().map(|m| mm(t1.rms_error_mm[m.index()])));
    summary.extend([mm(t1.bound_rms_mm), format!("{pub_trad:.2}"), format!("{pub_prop:.2}")]);
    t.row(summary);
    s.push_str(&t.render(2));
    let _ = writeln!(
        s,
        "  (bound: the Cramér–Rao bound, the smallest RMS error any unbiased estimator can reach from these samples)"
    );
}

/// Table 2 for the terminal.
fn terminal_table2(s: &mut String, results: &PaperResults) {
    let r = Align::Right;
    let l = Align::Left;
    let _ = writeln!(
        s,
        "\nTable 2: repeatability at 6 points, standard deviation over 10 presses (mm), x / y / z / overall"
    );
    let mut t = TextTable::new(&[
        ("point", r),
        ("face", r),
        ("source method", l),
        ("ftloc robust", l),
        ("bound", l),
        ("published source", l),
    ]);
    for row in &results.table2 {
        let p = row.published_mm;
        t.row(vec![
            row.point.clone(),
            row.face.clone(),
            quad(row.std_mm[ComparedMethod::Paper.index()]),
            quad(row.std_mm[ComparedMethod::Robust.index()]),
            quad(row.bound_std_mm),
            format!("{:.2} / {:.2} / {:.2} / {:.2}", p.0, p.1, p.2, p.3),
        ]);
    }
    s.push_str(&t.render(2));
}

/// Table 3 for the terminal.
fn terminal_table3(s: &mut String, results: &PaperResults) {
    let r = Align::Right;
    let l = Align::Left;
    let _ = writeln!(
        s,
        "\nTable 3: a deforming workpiece, 5 sets of 10 presses: max / mean / standard deviation of the error (mm)"
    );
    let mut t = TextTable::new(&[
        ("set", r),
        ("source method", l),
        ("ftloc lsq", l),
        ("ftloc robust", l),
        ("published source", l),
    ]);
    for row in &results.table3 {
        let p = row.published_mm;
        t.row(vec![
            row.set.to_string(),
            triple(row.stats_mm[ComparedMethod::Paper.index()]),
            triple(row.stats_mm[ComparedMethod::Lsq.index()]),
            triple(row.stats_mm[ComparedMethod::Robust.index()]),
            format!("{:.2} / {:.2} / {:.2}", p.0, p.1, p.2),
        ]);
    }
    s.push_str(&t.render(2));
}

/// When the error stays below 1 mm, for the terminal.
fn terminal_conditions(s: &mut String, results: &PaperResults) {
    let l = Align::Left;
    let _ = writeln!(
        s,
        "\nWhen the error stays below 1 mm RMS (base setting, one factor varied at a time):"
    );
    let mut t = TextTable::new(&[
        ("method", l),
        ("friction-cone half-angle", l),
        ("samples per press", l),
        ("force noise", l),
    ]);
    for m in LOCALIZERS {
        if let Some(cond) = condition(results, m, 1.0) {
            t.row(vec![
                m.label().to_owned(),
                describe_min(&results.spread_sweep, cond.min_cone_half_angle_deg, "°", 1),
                describe_min(&results.samples_sweep, cond.min_samples, "", 0),
                describe_max(&results.noise_sweep, cond.max_force_noise_n, " N"),
            ]);
        }
    }
    s.push_str(&t.render(2));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn terminal_tables_use_full_names_and_line_up() {
        let results = ftloc_sim::experiment::run(&ftloc_sim::experiment::ExperimentConfig::smoke(1)).unwrap();
        let text = terminal(&results);
        for abbreviation in ["trad.", "src wide", "pub ", "prop."] {
            assert!(!text.contains(abbreviation), "{abbreviation:?} in:\n{text}");
        }
        // Table 1's rows are as long as its header (right-aligned columns).
        let lines: Vec<&str> = text.lines().collect();
        let header = lines
            .iter()
            .position(|l| l.trim_start().starts_with("point  face"))
            .unwrap();
        let width = lines[header].chars().count();
        for line in &lines[header + 1..header + 1 + results.table1.len() + 1] {
            assert_eq!(line.chars().count(), width, "{text}");
        }
    }
}
