//! The work of `ftloc locate FILE` (the command, `cmd::locate`, prints it;
//! `ftloc demo` and the Python module call it too): find the contact
//! events in a wrench log and locate each one (user docs in
//! docs/locate.md).
//!
//! Raw flags → checked [`LocateConfig`] → one streaming pass of the log
//! through [`ContactLocator`] (with `--out`, the MCAP written during it) →
//! the JSON object and the warnings. Memory is flat in the log's length.

use std::path::PathBuf;

use anyhow::Context as _;
use ftloc_core::NoiseModel;
use ftloc_core::pipeline::{ContactLocator, ContactResult, LocateConfig, Method};
use ftloc_io::contact_json::{ContactJson, LocateJson, LogJson, NoiseJson};
use nalgebra::Vector3;

pub mod flags;
pub mod mcap;
pub mod mesh;
pub mod output;
pub mod truth;

pub use mcap::{McapPass, warn_about_mcap_clock};
use output::RunSummary;

use crate::input::{self, InputArgs, parse_positive};
use crate::report::{self, plot_data::PlotCollector, plot_data::PlotData};
use crate::warning::Warning;

/// Arguments of `ftloc locate`.
#[derive(Debug, clap::Args)]
#[command(
    after_help = "Examples (the formats, every output field, flag and warning: docs/locate.md):
  ftloc locate log.csv
  ftloc locate log.csv --format json --method lsq
  ftloc locate log.csv.gz --time-unit ms
  ftloc locate - --columns sec,nanosec,frame_id,fx,fy,fz,tx,ty,tz < echo.csv
  ftloc locate sim/wrench.csv --truth sim/truth.json
  ftloc locate log.csv --plot plots"
)]
pub struct LocateArgs {
    /// The wrench log: a CSV file (also .gz or .zst; - reads standard input), or a ROS 2 bag
    /// (folder, .mcap or .db3). Formats: docs/locate.md.
    #[arg(value_name = "FILE")]
    pub file: PathBuf,
    /// Estimator: robust (default: RANSAC + reweighting, near the bound on clean data and robust to spikes),
    /// lsq (closed-form least squares), paper (the source method).
    #[arg(long, value_name = "METHOD")]
    pub method: Option<String>,
    /// Output: table (default, for people), json (one object: the contacts and where they came from;
    /// fields in docs/locate.md) or csv (one row per contact).
    #[arg(long, value_name = "FORMAT", default_value = "table")]
    pub format: String,
    /// Payload JSON (mass, centre of mass, biases; e.g. from `ftloc calibrate`): with the log's
    /// orientation columns, tool gravity and bias are removed first.
    #[arg(long, value_name = "FILE")]
    pub payload: Option<PathBuf>,
    /// Force noise, 1-sigma per axis (N): one value or FX,FY,FZ. Default: estimated from the log's start.
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub noise_force: Option<String>,
    /// Torque noise, 1-sigma per axis (N*m): one value or TX,TY,TZ. Default: estimated from the log's start.
    #[arg(long, value_name = "NM", allow_hyphen_values = true)]
    pub noise_torque: Option<String>,
    /// Estimate on the raw (compensated) wrenches instead of their differences from the pre-contact baseline.
    #[arg(long)]
    pub no_differences: bool,
    /// Second-order low-pass filter cut-off (Hz) before detection and estimation.
    #[arg(long, value_name = "HZ", allow_hyphen_values = true)]
    pub lowpass: Option<String>,
    /// Event onset threshold: Mahalanobis radius of the wrench change, in noise sigmas (default 7).
    #[arg(long, value_name = "SIGMA", allow_hyphen_values = true)]
    pub onset_sigma: Option<String>,
    /// Event end threshold, in noise sigmas (default 5; below the onset threshold).
    #[arg(long, value_name = "SIGMA", allow_hyphen_values = true)]
    pub end_sigma: Option<String>,
    /// Quiet time (s) that ends an event (default 0.05).
    #[arg(long, value_name = "SECS", allow_hyphen_values = true)]
    pub min_quiet: Option<String>,
    /// With --payload and motion columns: length (s) of the window that differentiates the gyro (default
    /// 0.05) or the pose (default 0.03); shorter follows fast moves better, at more noise.
    #[arg(long, value_name = "SECS", allow_hyphen_values = true)]
    pub motion_window_secs: Option<String>,
    /// Also write an MCAP file for ROS tools and Foxglove: the wrenches, the contact points and their
    /// markers (point, 3-sigma ellipsoid, lines of action); see docs/ros2.md.
    #[arg(long, value_name = "FILE.mcap")]
    pub out: Option<PathBuf>,
    /// With --out: the wall-clock time of the log's first sample in the MCAP, as Unix seconds
    /// (1767225600.5) or RFC 3339 (2026-01-01T00:00:00Z); every time shifts with it. Default: the
    /// log's own times (a bag's stamps; a CSV's t, so a log from t = 0 lands in 1970).
    #[arg(long, value_name = "TIME", requires = "out")]
    pub start_time: Option<String>,
    /// The truth.json of a simulated log (`ftloc simulate`): prints each contact's error and NEES and
    /// their summary (median, max, mean NEES).
    #[arg(long, value_name = "TRUTH.json")]
    pub truth: Option<PathBuf>,
    /// Also draw what ftloc saw into the folder DIR (created if needed): timeline.png (the whole log,
    /// events shaded and numbered), contact-NN.png (one per contact, NN from 01 in time order) and
    /// index.html (the table and the pictures; opens in a browser). See docs/locate.md, "Pictures".
    #[arg(long, value_name = "DIR")]
    pub plot: Option<PathBuf>,
    /// The input flags shared with `calibrate` (units, CSV layout, bag topics).
    #[command(flatten)]
    pub input: InputArgs,
    /// `--tool-mesh`, `--mesh-unit`, `--mesh-pose`.
    #[command(flatten)]
    pub mesh: mesh::MeshArgs,
}

/// What a locate run found: the JSON object of `--format json` and what the
/// table adds to it.
#[derive(Debug, Clone)]
pub struct LocateReport {
    /// The object `--format json` prints (its `warnings` included).
    pub json: LocateJson,
    /// Where the times and the motion came from, for the table's first lines.
    pub summary: RunSummary,
    /// The warnings as they are printed on stderr (and in `json`).
    pub warnings: Vec<Warning>,
    /// With `--plot`: what the pictures are drawn from ([`write_plots`]).
    pub plot: Option<PlotData>,
    /// The contacts behind `json.contacts`, in the same order.
    pub results: Vec<ContactResult>,
}

impl LocateReport {
    /// The JSON's `warnings` and `warning_details` made again from
    /// [`Self::warnings`] (after a step added some).
    pub fn set_json_warnings(&mut self) {
        self.json.warnings = Some(Warning::texts(&self.warnings));
        self.json.warning_details = Some(Warning::details(&self.warnings));
    }
}

/// `ftloc locate FILE` without its output: checks the flags, reads the log
/// (CSV or bag), locates every contact and builds the JSON object, and
/// with `--out` writes the MCAP during that one pass. Prints nothing: the
/// warnings, `--format` and the MCAP's clock warning
/// ([`warn_about_mcap_clock`]) are left to the caller (`cmd::locate`).
///
/// # Errors
/// Bad flags, an unreadable or malformed log, settings the pipeline refuses:
/// the CLI's one-line messages ([`crate::exit::one_line`]).
pub fn locate_file(args: &LocateArgs) -> anyhow::Result<LocateReport> {
    locate_file_with(args, config_from_args(args)?)
}

/// [`locate_file`] with settings already made from `args` by
/// [`config_from_args`] (and changed: the Python module gives a payload
/// from a dict).
///
/// # Errors
/// As [`locate_file`].
pub fn locate_file_with(args: &LocateArgs, config: LocateConfig) -> anyhow::Result<LocateReport> {
    let start_time_ns = match &args.start_time {
        Some(t) => Some(crate::start_time::parse(t, "--start-time")?),
        None => None,
    };
    let truth_file = args.truth.as_deref().map(truth::read).transpose()?;
    let tool_mesh = args.mesh.load()?;
    if let Some(dir) = &args.plot {
        report::prepare_plot_dir(dir)?;
    }
    let mut collector = args.plot.as_ref().map(|_| PlotCollector::new(config.use_differences));
    let mut source = input::open(&args.file, &args.input)?;
    // With --out: the MCAP during the pass, in the frame of the first
    // wrench messages (a bag's; "sensor" for a CSV log).
    let mut mcap = match &args.out {
        Some(path) => {
            let frame = source.first_frame_id().unwrap_or_else(|| "sensor".into());
            Some(McapPass::create(
                path,
                frame,
                start_time_ns,
                tool_mesh.as_ref(),
                source.name(),
            )?)
        }
        None => None,
    };
    let located = locate_pass(
        source,
        config,
        &args.input.torque_unit,
        collector.as_mut(),
        mcap.as_mut(),
    );
    let mut report = match located {
        Ok(report) => report,
        Err(e) => {
            if let Some(m) = mcap {
                let path = m.path().to_path_buf();
                drop(m);
                let _ = std::fs::remove_file(path);
            }
            return Err(e);
        }
    };
    report.plot = collector.map(PlotCollector::finish);
    if let Some(m) = &tool_mesh {
        mesh::apply_to_report(m, &mut report);
    }
    if let Some(m) = mcap {
        let path = m.path().to_path_buf();
        let frame_written = m.frame_id().to_owned();
        if let Err(e) = m.finish() {
            let _ = std::fs::remove_file(&path);
            return Err(e);
        }
        if frame_written != report.json.frame {
            // The bag's messages disagree on their frame id: written again
            // in the frame the JSON names.
            mcap::rewrite_mcap(
                &args.file,
                &args.input,
                &report.json.contacts,
                &path,
                &report.json.frame,
                start_time_ns,
            )?;
        }
    }
    if let Some(t) = &truth_file {
        report.warnings.extend(truth_unit_warnings(t, &args.input, &args.truth));
        report.set_json_warnings();
    }
    if let (Some(t), Some(path)) = (&truth_file, &args.truth) {
        report.json.truth = Some(truth::compare(&path.display().to_string(), t, &report.json.contacts));
    }
    Ok(report)
}

/// With `--plot DIR`: draws `report`'s pictures and page into DIR
/// (docs/locate.md, "Pictures"); `None` without the flag.
///
/// # Errors
/// A folder or file that cannot be written, a drawing that fails.
pub fn write_plots(args: &LocateArgs, report: &LocateReport) -> anyhow::Result<Option<report::PlotFiles>> {
    match (&args.plot, &report.plot) {
        (Some(dir), Some(data)) => Ok(Some(report::write_locate_plots(dir, data, &report.json)?)),
        _ => Ok(None),
    }
}

/// Locates every contact in `source` with `config`: one streaming pass
/// through [`ContactLocator`], then the JSON object (`log`, `noise`,
/// `warnings`, the contacts in time order). `torque_unit` is the unit the
/// torques were read in, named in the warning about implausibly far points.
///
/// # Errors
/// A sample the reader or the pipeline refuses, named by its place.
pub fn locate(source: input::Input<'_>, config: LocateConfig, torque_unit: &str) -> anyhow::Result<LocateReport> {
    locate_with(source, config, torque_unit, None)
}

/// [`locate`], also collecting into `plot` what the pictures of `--plot`
/// are drawn from (the clean samples, per contact its data; memory flat in
/// the log's length).
///
/// # Errors
/// As [`locate`].
pub fn locate_with(
    source: input::Input<'_>,
    config: LocateConfig,
    torque_unit: &str,
    plot: Option<&mut PlotCollector>,
) -> anyhow::Result<LocateReport> {
    locate_pass(source, config, torque_unit, plot, None)
}

/// [`locate_with`], also writing the MCAP of `--out` into `mcap` during
/// the pass (the caller ends it with [`McapPass::finish`]).
///
/// # Errors
/// As [`locate`]; a failed write of the MCAP.
fn locate_pass(
    mut source: input::Input<'_>,
    config: LocateConfig,
    torque_unit: &str,
    mut plot: Option<&mut PlotCollector>,
    mut mcap: Option<&mut McapPass<'_>>,
) -> anyhow::Result<LocateReport> {
    let name = source.name();
    let motion = source.motion();
    if config.payload.is_some() && !source.has_orientation() && !motion.imu {
        anyhow::bail!(
            "{name}: --payload needs the sensor orientation (or an IMU: ax,ay,az with wx,wy,wz) to remove the tool's \
             gravity, and {}; {} or drop --payload",
            source.orientation_missing(),
            source.orientation_fix()
        );
    }
    let rotating = config.payload.is_some_and(|p| p.inertia_kgm2.is_none()) && (motion.imu || motion.pose);
    let mut locator = ContactLocator::new(config).context("invalid settings")?;
    if let Some(p) = plot.as_deref_mut() {
        p.attach(&mut locator);
    }
    // Detection goes on while the events are fitted (the plot collector
    // keeps the samples back to the earliest result still being fitted);
    // when no thread can be started, the fits stay on this one.
    locator.fit_in_background().unwrap_or(());
    let mut results: Vec<ContactResult> = Vec::new();
    let (mut samples, mut first_secs, mut last_secs) = (0u64, f64::NAN, f64::NAN);
    // The samples come in batches: no move of each one through the layers
    // of an iterator.
    let mut batch = Vec::new();
    while let Some(read) = source.next_batch(&mut batch) {
        read?;
        for (index, sample) in batch.iter().enumerate() {
            samples += 1;
            if samples == 1 {
                first_secs = sample.time_secs;
            }
            last_secs = sample.time_secs;
            // `feed`, a match, not `with_context`, and no `extend`: a result
            // is large (856 bytes), and moving one (or its absence) through
            // them for every sample costs more than the parsing of a field.
            // One result taken per sample, as `push` takes it.
            let pushed = match locator.feed(sample) {
                Ok(false) => None,
                Ok(true) => locator.pop_ready(),
                Err(e) => {
                    return Err(anyhow::Error::new(e).context(format!(
                        "{}: sample at t = {} s",
                        source.batch_position(index),
                        sample.time_secs
                    )));
                }
            };
            if let Some(p) = plot.as_deref_mut() {
                p.after_push(&mut locator, pushed.iter());
            }
            if let Some(m) = mcap.as_deref_mut() {
                m.after_push(sample, &locator, pushed.as_ref())?;
            }
            if let Some(result) = pushed {
                results.push(result);
            }
        }
    }
    if samples > 0 {
        let first_late = results.len();
        results.extend(
            locator
                .finish()
                .with_context(|| format!("{name}: at the end of the log"))?,
        );
        while let Some(r) = locator.pop_ready() {
            results.push(r);
        }
        if let Some(p) = plot {
            p.after_push(&mut locator, results[first_late..].iter());
        }
        if let Some(m) = mcap {
            for r in &results[first_late..] {
                m.add(r);
            }
        }
    }
    let mut warnings = source.warnings();
    if rotating {
        warnings.push(Warning::new(
            "payload_without_inertia",
            format!(
                "{name}: the payload has no inertia_kgm2, so its rotational terms (I α + ω × I ω) stay in the data; \
                 `ftloc calibrate` on a log of free motion with rotation identifies the inertia"
            ),
        ));
    }
    warnings.extend(unit_warnings(&results, torque_unit, &name));
    warnings.extend(locator.warnings().iter().map(|w| Warning::from_locator(&name, w)));

    results.sort_by(|a, b| a.t_start.total_cmp(&b.t_start));
    let contacts: Vec<ContactJson> = results.iter().map(ContactJson::from_result).collect();
    // A bag's header.frame_id when all its messages share one.
    let frame = source.frame_id().unwrap_or_else(|| "sensor".into());
    let description = source.description();
    let mut result = LocateJson::new(config.method.as_str(), contacts);
    result.ftloc_version = Some(env!("CARGO_PKG_VERSION").to_owned());
    result.log = Some(LogJson {
        file: name,
        format: description.format.clone(),
        header: description.header.clone(),
        delimiter: description.delimiter.clone(),
        time_column: description.time_column.clone(),
        time_unit: description.time_unit.map(str::to_owned),
        samples,
        t_first: (samples > 0).then_some(first_secs),
        t_last: (samples > 0).then_some(last_secs),
        // The median interval's float noise (999.9999999999991) is not information.
        rate_hz: locator.rate_hz().map(|r| (r * 1e6).round() / 1e6),
        spikes: locator.spikes(),
        motion: description.motion.map(str::to_owned),
        motion_sources: description.motion_sources.clone(),
    });
    result.noise = locator.noise().map(|n| NoiseJson {
        source: if config.noise.is_some() { "given" } else { "estimated" }.to_owned(),
        force_std_n: n.force_std_n().into(),
        torque_std_n_m: n.torque_std_n_m().into(),
    });
    result.frame = frame;
    result.warnings = Some(Warning::texts(&warnings));
    result.warning_details = Some(Warning::details(&warnings));
    Ok(LocateReport {
        json: result,
        summary: RunSummary {
            time: description.time,
            motion: description.motion_sources,
        },
        warnings,
        plot: None,
        results,
    })
}

/// A warning when the truth file says the log was written in other units
/// than the flags read it in.
fn truth_unit_warnings(t: &truth::TruthFile, args: &InputArgs, path: &Option<PathBuf>) -> Vec<Warning> {
    let name = path.as_ref().map_or(String::new(), |p| p.display().to_string());
    let mut out = Vec::new();
    let same = |a: &str, b: &str| a.eq_ignore_ascii_case(b);
    if let Some(unit) = &t.torque_unit
        && !same(unit, &args.torque_unit)
    {
        out.push(Warning::new(
            "truth_torque_unit",
            format!(
                "{name}: the truth says the log's torque is in {unit}, but it was read as {}: pass --torque-unit \
                 {unit}",
                args.torque_unit
            ),
        ));
    }
    if let Some(unit) = &t.force_unit
        && !same(unit, &args.force_unit)
    {
        out.push(Warning::new(
            "truth_force_unit",
            format!(
                "{name}: the truth says the log's force is in {unit}, but it was read as {}: pass --force-unit {unit}",
                args.force_unit
            ),
        ));
    }
    out
}

/// Contacts farther from the sensor than any tool reaches (a torque unit
/// mistake makes them 1000 times too far).
pub const MAX_PLAUSIBLE_LEVER_M: f64 = 3.0;

/// A warning when contacts lie implausibly far from the sensor: the point,
/// or for an unobservable event the line of action's point nearest the
/// sensor (the contact is at least that far).
fn unit_warnings(results: &[ContactResult], torque_unit: &str, name: &str) -> Option<Warning> {
    let far = results
        .iter()
        .map(|r| r.estimate.point().unwrap_or(r.estimate.line.point).coords.norm())
        .filter(|d| *d > MAX_PLAUSIBLE_LEVER_M)
        .count();
    (far > 0).then(|| {
        Warning::new(
            "implausibly_far_contacts",
            format!(
                "{name}: {far} contact point(s) more than {MAX_PLAUSIBLE_LEVER_M} m from the sensor (torque unit \
                 {torque_unit}): if the torque columns are in N*mm, pass --torque-unit Nmm; if the forces are in mN, \
                 --force-unit mN"
            ),
        )
    })
}

/// The checked pipeline settings of the flags (method, payload file, noise,
/// filter, event thresholds).
///
/// # Errors
/// A flag's value that is not valid, naming the flag and the fix.
pub fn config_from_args(args: &LocateArgs) -> anyhow::Result<LocateConfig> {
    let mut config = LocateConfig::default();
    if let Some(m) = &args.method {
        config.method = m
            .parse::<Method>()
            .map_err(|_| anyhow::anyhow!("--method {m:?} is unknown; use --method lsq, robust or paper"))?;
    }
    if let Some(path) = &args.payload {
        config.payload = Some(ftloc_io::payload_json::read_payload(path)?);
    }
    config.noise = match (&args.noise_force, &args.noise_torque) {
        (None, None) => None,
        (Some(f), Some(t)) => {
            let force = parse_std3(f, "--noise-force", "N")?;
            let torque = parse_std3(t, "--noise-torque", "N*m")?;
            Some(NoiseModel::per_axis(force, torque).context("--noise-force/--noise-torque")?)
        }
        _ => anyhow::bail!("--noise-force and --noise-torque go together; give both or neither"),
    };
    config.use_differences = !args.no_differences;
    if let Some(hz) = &args.lowpass {
        config.lowpass_hz = Some(parse_positive(hz, "--lowpass", "a cut-off frequency in Hz")?);
    }
    if let Some(s) = &args.onset_sigma {
        config.events.onset_sigma = parse_positive(s, "--onset-sigma", "a threshold in noise sigmas, e.g. 7")?;
    }
    if let Some(s) = &args.end_sigma {
        config.events.end_sigma = parse_positive(s, "--end-sigma", "a threshold in noise sigmas, e.g. 5")?;
    }
    if let Some(s) = &args.min_quiet {
        config.events.min_quiet_secs = parse_positive(s, "--min-quiet", "a duration in seconds, e.g. 0.05")?;
    }
    if let Some(s) = &args.motion_window_secs {
        let secs = parse_positive(s, "--motion-window-secs", "a duration in seconds, e.g. 0.05")?;
        config.motion.window_secs = secs;
        config.motion.pose_window_secs = secs;
    }
    if config.events.end_sigma >= config.events.onset_sigma {
        anyhow::bail!(
            "--end-sigma {} must be below --onset-sigma {}; lower --end-sigma or raise --onset-sigma",
            config.events.end_sigma,
            config.events.onset_sigma
        );
    }
    config.validate().context("invalid settings")?;
    Ok(config)
}

/// One standard deviation for all three axes, or three.
fn parse_std3(text: &str, flag: &str, unit: &str) -> anyhow::Result<Vector3<f64>> {
    let values: Option<Vec<f64>> = text
        .split(',')
        .map(|p| p.trim().parse::<f64>().ok().filter(|v| v.is_finite() && *v > 0.0))
        .collect();
    match values.as_deref() {
        Some([v]) => Ok(Vector3::repeat(*v)),
        Some([x, y, z]) => Ok(Vector3::new(*x, *y, *z)),
        _ => anyhow::bail!(
            "{flag} {text:?} is not one or three positive numbers; give the 1-sigma noise in {unit}, e.g. {flag} 0.05"
        ),
    }
}
