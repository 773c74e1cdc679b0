//! `ftloc._ftloc`: the native half of the Python package `ftloc`
//! (python/ftloc/__init__.py is the public API and its docs).
//!
//! Every function here runs the CLI's own code ([`ftloc_cli::cmd`]): the
//! options arrive as the CLI's flags and are parsed by its clap structs, the
//! JSON objects are the ones `ftloc locate|calibrate --format json` print
//! (handed to Python as compact JSON text, which `json.loads` turns into the
//! same numbers), and errors carry the CLI's one-line message, raised as
//! `OSError` (files) or `ValueError` (data, settings). The GIL is released
//! while a log is read and located; no Python code runs per sample.

use std::path::PathBuf;

use clap::{Args as _, Parser};
use ftloc_cli::cmd::calibrate::{self, CalibrateArgs};
use ftloc_cli::exit::{FileError, RuntimeFailure, one_line, usage_message};
use ftloc_cli::input::arrays::{ARRAYS_NAME, ArrayInput, ArrayLog};
use ftloc_cli::input::{self, Input, InputArgs};
use ftloc_cli::locate::{self, LocateArgs};
use ftloc_cli::report::plot_data::PlotCollector;
use ftloc_cli::warning::Warning;
use ftloc_core::streaming::{Status, StreamingConfig, StreamingEstimator};
use ftloc_core::{ContactResult, NoiseModel, Payload, Sample, Wrench};
use ftloc_io::contact_json::ContactJson;
use ftloc_io::error::LogError;
use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::{
    PyFileExistsError, PyFileNotFoundError, PyIsADirectoryError, PyNotADirectoryError, PyOSError, PyPermissionError,
    PyValueError,
};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

/// `ftloc locate`'s flags, parsed as the CLI parses them.
#[derive(Debug, Parser)]
#[command(name = "ftloc locate", no_binary_name = true)]
struct LocateCommand {
    #[command(flatten)]
    args: LocateArgs,
}

/// `ftloc calibrate`'s flags.
#[derive(Debug, Parser)]
#[command(name = "ftloc calibrate", no_binary_name = true)]
struct CalibrateCommand {
    #[command(flatten)]
    args: CalibrateArgs,
}

/// The input flags alone (`read_log`).
#[derive(Debug, Parser)]
#[command(name = "ftloc read", no_binary_name = true)]
struct ReadCommand {
    file: PathBuf,
    #[command(flatten)]
    input: InputArgs,
}

/// A CLI error as a Python exception: `OSError` (the subclass its I/O error
/// kind names) when the chain holds a file error, else `ValueError`; the
/// message is the CLI's line after `ftloc: error: `.
fn py_error(err: &anyhow::Error) -> PyErr {
    let message = one_line(err);
    for cause in err.chain() {
        let kind = if let Some(f) = cause.downcast_ref::<FileError>() {
            Some(f.kind)
        } else if let Some(e) = cause.downcast_ref::<LogError>() {
            match e {
                LogError::Open { kind, .. } => Some(*kind),
                LogError::Read { .. } => Some(std::io::ErrorKind::Other),
                _ => None,
            }
        } else if let Some(e) = cause.downcast_ref::<std::io::Error>() {
            Some(e.kind())
        } else if cause.downcast_ref::<RuntimeFailure>().is_some() {
            Some(std::io::ErrorKind::Other)
        } else {
            None
        };
        if let Some(kind) = kind {
            return os_error(kind, message);
        }
    }
    PyValueError::new_err(message)
}

/// The `OSError` subclass of an I/O error kind.
fn os_error(kind: std::io::ErrorKind, message: String) -> PyErr {
    use std::io::ErrorKind as K;
    match kind {
        K::NotFound => PyFileNotFoundError::new_err(message),
        K::PermissionDenied => PyPermissionError::new_err(message),
        K::IsADirectory => PyIsADirectoryError::new_err(message),
        K::NotADirectory => PyNotADirectoryError::new_err(message),
        K::AlreadyExists => PyFileExistsError::new_err(message),
        _ => PyOSError::new_err(message),
    }
}

fn usage_error(err: &clap::Error) -> PyErr {
    PyValueError::new_err(usage_message(err))
}

/// The options (flag names with `_` for `-`) a function takes, each with
/// whether it takes a value (`False`: a switch). `command` is one of
/// `locate`, `locate_arrays`, `read_log`, `calibrate`, `calibrate_arrays`.
#[pyfunction]
fn _options(command: &str) -> PyResult<Vec<(String, bool)>> {
    let input_ids: Vec<String> = InputArgs::augment_args(clap::Command::new("input"))
        .get_arguments()
        .map(|a| a.get_id().to_string())
        .collect();
    let (cmd, excluded): (clap::Command, Vec<&str>) = match command {
        "locate" => (
            LocateArgs::augment_args(clap::Command::new("locate")),
            vec!["file", "format"],
        ),
        "locate_arrays" => (
            LocateArgs::augment_args(clap::Command::new("locate")),
            vec!["file", "format", "out", "start_time", "truth"],
        ),
        "read_log" => (InputArgs::augment_args(clap::Command::new("read")), vec![]),
        "calibrate" => (
            CalibrateArgs::augment_args(clap::Command::new("calibrate")),
            vec!["file", "format"],
        ),
        "calibrate_arrays" => (
            CalibrateArgs::augment_args(clap::Command::new("calibrate")),
            vec!["file", "format"],
        ),
        other => return Err(PyValueError::new_err(format!("no options list for {other:?}"))),
    };
    let arrays = command.ends_with("_arrays");
    Ok(cmd
        .get_arguments()
        .filter(|a| !a.is_positional())
        .map(|a| (a.get_id().to_string(), a.get_action().takes_values()))
        .filter(|(id, _)| !excluded.contains(&id.as_str()))
        .filter(|(id, _)| !(arrays && input_ids.contains(id)))
        .collect())
}

/// The payload of a Python `dict` (its JSON text, from `json.dumps`).
fn payload_from_json(text: &str) -> PyResult<Payload> {
    ftloc_io::payload_json::parse_payload("<payload dict>", text).map_err(|e| py_error(&e.into()))
}

/// `ftloc locate FILE --format json` with `argv` as its arguments (the file
/// first): the JSON text and the warnings.
#[pyfunction]
#[pyo3(signature = (argv, payload_json=None))]
fn _locate(py: Python<'_>, argv: Vec<String>, payload_json: Option<String>) -> PyResult<(String, Vec<String>)> {
    let args = LocateCommand::try_parse_from(&argv).map_err(|e| usage_error(&e))?.args;
    let payload = payload_json.as_deref().map(payload_from_json).transpose()?;
    py.detach(move || {
        let run = || -> anyhow::Result<(String, Vec<String>)> {
            let mut config = locate::config_from_args(&args)?;
            if payload.is_some() {
                config.payload = payload;
                config.validate()?;
            }
            let report = locate::locate_file_with(&args, config)?;
            let mut late = Vec::new();
            locate::warn_about_mcap_clock(&args, &report, &mut |w| late.push(w))?;
            locate::write_plots(&args, &report)?;
            let mut warnings = Warning::texts(&report.warnings);
            warnings.extend(late);
            Ok((serde_json::to_string(&report.json)?, warnings))
        };
        run().map_err(|e| py_error(&e))
    })
}

/// A 2-D float64 array's rows as one slice, checked to have `width` columns
/// and `rows` rows.
fn rows<'a>(
    name: &str,
    array: &'a Option<PyReadonlyArray2<'_, f64>>,
    width: usize,
    rows: usize,
) -> PyResult<Option<&'a [f64]>> {
    let Some(array) = array else { return Ok(None) };
    let shape = array.shape();
    if shape != [rows, width] {
        return Err(PyValueError::new_err(format!(
            "{ARRAYS_NAME}: {name} has shape {shape:?}, not ({rows}, {width}) (one row of {width} per time)"
        )));
    }
    array
        .as_slice()
        .map(Some)
        .map_err(|_| PyValueError::new_err(format!("{ARRAYS_NAME}: {name} is not C-contiguous")))
}

/// The columns of an in-memory log, borrowed from the arrays.
#[allow(clippy::too_many_arguments)]
fn array_log<'a>(
    t: &'a PyReadonlyArray1<'_, f64>,
    wrench: &'a Option<PyReadonlyArray2<'_, f64>>,
    orientation: &'a Option<PyReadonlyArray2<'_, f64>>,
    position: &'a Option<PyReadonlyArray2<'_, f64>>,
    accel: &'a Option<PyReadonlyArray2<'_, f64>>,
    gyro: &'a Option<PyReadonlyArray2<'_, f64>>,
) -> PyResult<ArrayLog<'a>> {
    let t = t
        .as_slice()
        .map_err(|_| PyValueError::new_err(format!("{ARRAYS_NAME}: t is not contiguous")))?;
    let n = t.len();
    Ok(ArrayLog {
        t,
        wrench: rows("wrench", wrench, 6, n)?.unwrap_or(&[]),
        orientation: rows("orientation", orientation, 4, n)?,
        position: rows("position", position, 3, n)?,
        accel: rows("accel", accel, 3, n)?,
        gyro: rows("gyro", gyro, 3, n)?,
    })
}

/// `ftloc locate` on arrays: `argv` is `["<arrays>", flags...]`.
#[pyfunction]
#[pyo3(signature = (t, wrench, orientation, position, accel, gyro, argv, payload_json=None))]
#[allow(clippy::too_many_arguments)]
fn _locate_arrays(
    py: Python<'_>,
    t: PyReadonlyArray1<'_, f64>,
    wrench: PyReadonlyArray2<'_, f64>,
    orientation: Option<PyReadonlyArray2<'_, f64>>,
    position: Option<PyReadonlyArray2<'_, f64>>,
    accel: Option<PyReadonlyArray2<'_, f64>>,
    gyro: Option<PyReadonlyArray2<'_, f64>>,
    argv: Vec<String>,
    payload_json: Option<String>,
) -> PyResult<(String, Vec<String>)> {
    let args = LocateCommand::try_parse_from(&argv).map_err(|e| usage_error(&e))?.args;
    let payload = payload_json.as_deref().map(payload_from_json).transpose()?;
    let wrench = Some(wrench);
    let log = array_log(&t, &wrench, &orientation, &position, &accel, &gyro)?;
    py.detach(move || {
        let run = || -> anyhow::Result<(String, Vec<String>)> {
            let mut config = locate::config_from_args(&args)?;
            if payload.is_some() {
                config.payload = payload;
                config.validate()?;
            }
            let tool_mesh = args.mesh.load()?;
            let source = Input::Arrays(Box::new(ArrayInput::new(log)?));
            if let Some(dir) = &args.plot {
                ftloc_cli::report::prepare_plot_dir(dir)?;
            }
            let mut collector = args.plot.as_ref().map(|_| PlotCollector::new(config.use_differences));
            let mut report = locate::locate_with(source, config, &args.input.torque_unit, collector.as_mut())?;
            report.plot = collector.map(PlotCollector::finish);
            if let Some(m) = &tool_mesh {
                locate::mesh::apply_to_report(m, &mut report);
            }
            locate::write_plots(&args, &report)?;
            Ok((serde_json::to_string(&report.json)?, Warning::texts(&report.warnings)))
        };
        run().map_err(|e| py_error(&e))
    })
}

/// The columns read from a log.
#[derive(Default)]
struct Columns {
    t: Vec<f64>,
    wrench: Vec<f64>,
    orientation: Option<Vec<f64>>,
    position: Option<Vec<f64>>,
    accel: Option<Vec<f64>>,
    gyro: Option<Vec<f64>>,
}

/// Reads a log as `ftloc locate` does: `argv` is the file and the input flags.
#[pyfunction]
fn _read_log<'py>(py: Python<'py>, argv: Vec<String>) -> PyResult<(Bound<'py, PyDict>, Vec<String>)> {
    let args = ReadCommand::try_parse_from(&argv).map_err(|e| usage_error(&e))?;
    let (columns, warnings) = py.detach(move || {
        let run = || -> anyhow::Result<(Columns, Vec<String>)> {
            let mut source = input::open(&args.file, &args.input)?;
            let motion = source.motion();
            let mut c = Columns {
                orientation: source.has_orientation().then(Vec::new),
                position: motion.pose.then(Vec::new),
                accel: motion.imu.then(Vec::new),
                gyro: motion.imu.then(Vec::new),
                ..Columns::default()
            };
            const NAN3: [f64; 3] = [f64::NAN; 3];
            for sample in source.by_ref() {
                let s = sample?;
                c.t.push(s.time_secs);
                c.wrench.extend_from_slice(s.wrench.force.as_slice());
                c.wrench.extend_from_slice(s.wrench.torque.as_slice());
                if let Some(o) = &mut c.orientation {
                    o.extend_from_slice(&s.world_from_sensor.map_or([f64::NAN; 4], |q| [q.w, q.i, q.j, q.k]));
                }
                if let Some(p) = &mut c.position {
                    p.extend_from_slice(&s.sensor_position_in_world.map_or(NAN3, |p| [p.x, p.y, p.z]));
                }
                if let (Some(a), Some(w)) = (&mut c.accel, &mut c.gyro) {
                    let (av, wv) = s.imu.map_or((NAN3, NAN3), |r| {
                        let (a, w) = (r.specific_force_in_sensor, r.angular_velocity_in_sensor);
                        ([a.x, a.y, a.z], [w.x, w.y, w.z])
                    });
                    a.extend_from_slice(&av);
                    w.extend_from_slice(&wv);
                }
            }
            Ok((c, Warning::texts(&source.warnings())))
        };
        run().map_err(|e| py_error(&e))
    })?;
    let n = columns.t.len();
    let dict = PyDict::new(py);
    dict.set_item("t", PyArray1::from_vec(py, columns.t))?;
    dict.set_item("wrench", PyArray1::from_vec(py, columns.wrench).reshape([n, 6])?)?;
    let optional = [
        ("orientation", columns.orientation, 4),
        ("position", columns.position, 3),
        ("accel", columns.accel, 3),
        ("gyro", columns.gyro, 3),
    ];
    for (name, values, width) in optional {
        if let Some(v) = values {
            dict.set_item(name, PyArray1::from_vec(py, v).reshape([n, width])?)?;
        }
    }
    Ok((dict, warnings))
}

/// `ftloc calibrate FILE --format json`: the JSON text and the warnings.
#[pyfunction]
fn _calibrate(py: Python<'_>, argv: Vec<String>) -> PyResult<(String, Vec<String>)> {
    let args = CalibrateCommand::try_parse_from(&argv)
        .map_err(|e| usage_error(&e))?
        .args;
    py.detach(move || {
        let run = || -> anyhow::Result<(String, Vec<String>)> {
            let settings = calibrate::settings(&args)?;
            let source = input::open(&args.file, &args.input)?;
            let mut warnings = Vec::new();
            let result = calibrate::calibrate(&settings, source, &mut |w| warnings.extend(Warning::texts(w)))?;
            Ok((result.json_string()?, warnings))
        };
        run().map_err(|e| py_error(&e))
    })
}

/// `ftloc calibrate` on arrays: `argv` is `["<arrays>", flags...]`.
#[pyfunction]
#[pyo3(signature = (t, wrench, orientation, position, accel, gyro, argv))]
#[allow(clippy::too_many_arguments)]
fn _calibrate_arrays(
    py: Python<'_>,
    t: PyReadonlyArray1<'_, f64>,
    wrench: PyReadonlyArray2<'_, f64>,
    orientation: Option<PyReadonlyArray2<'_, f64>>,
    position: Option<PyReadonlyArray2<'_, f64>>,
    accel: Option<PyReadonlyArray2<'_, f64>>,
    gyro: Option<PyReadonlyArray2<'_, f64>>,
    argv: Vec<String>,
) -> PyResult<(String, Vec<String>)> {
    let args = CalibrateCommand::try_parse_from(&argv)
        .map_err(|e| usage_error(&e))?
        .args;
    let wrench = Some(wrench);
    let log = array_log(&t, &wrench, &orientation, &position, &accel, &gyro)?;
    py.detach(move || {
        let run = || -> anyhow::Result<(String, Vec<String>)> {
            let settings = calibrate::settings(&args)?;
            let source = Input::Arrays(Box::new(ArrayInput::new(log)?));
            let mut warnings = Vec::new();
            let result = calibrate::calibrate(&settings, source, &mut |w| warnings.extend(Warning::texts(w)))?;
            Ok((result.json_string()?, warnings))
        };
        run().map_err(|e| py_error(&e))
    })
}

/// The names of the statuses `StreamingEstimator.update` returns, by code.
const STATUS_NAMES: [&str; 4] = ["quiet", "onset", "in_contact", "closed"];

fn status_code(status: &Status) -> u8 {
    match status {
        Status::Quiet => 0,
        Status::Onset { .. } => 1,
        Status::InContact { .. } => 2,
        Status::Closed { .. } => 3,
    }
}

/// One or three positive standard deviations.
fn std3(py_value: &Bound<'_, PyAny>, name: &str) -> PyResult<Vector3<f64>> {
    if let Ok(v) = py_value.extract::<f64>() {
        return Ok(Vector3::repeat(v));
    }
    match py_value.extract::<Vec<f64>>() {
        Ok(v) if v.len() == 3 => Ok(Vector3::new(v[0], v[1], v[2])),
        _ => Err(PyValueError::new_err(format!(
            "{name} is not one or three numbers; give the 1-sigma noise per axis, e.g. {name}=0.05"
        ))),
    }
}

/// The online estimator of `ftloc live`, one sample (or one batch) at a
/// time; see `ftloc.StreamingEstimator` for the docs.
#[pyclass(module = "ftloc._ftloc", name = "StreamingEstimator")]
struct PyStreamingEstimator {
    inner: StreamingEstimator,
    /// Contacts closed by the last `update` or `finish` call.
    finished: Vec<ContactResult>,
    last_status: u8,
}

#[pymethods]
impl PyStreamingEstimator {
    #[new]
    #[pyo3(signature = (rate_hz, *, noise_force, noise_torque, payload_json=None, payload_path=None, forgetting_factor=1.0,
        solve_every=16, warm_start=true, onset_sigma=None, end_sigma=None, min_quiet=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        rate_hz: f64,
        noise_force: &Bound<'_, PyAny>,
        noise_torque: &Bound<'_, PyAny>,
        payload_json: Option<String>,
        payload_path: Option<PathBuf>,
        forgetting_factor: f64,
        solve_every: usize,
        warm_start: bool,
        onset_sigma: Option<f64>,
        end_sigma: Option<f64>,
        min_quiet: Option<f64>,
    ) -> PyResult<Self> {
        let value_error = |e: ftloc_core::CoreError| PyValueError::new_err(format!("invalid settings: {e}"));
        let noise = NoiseModel::per_axis(std3(noise_force, "noise_force")?, std3(noise_torque, "noise_torque")?)
            .map_err(value_error)?;
        let mut config = StreamingConfig::new(noise)
            .with_rate_hz(rate_hz)
            .with_warm_start(warm_start)
            .with_forgetting_factor(forgetting_factor)
            .and_then(|c| c.with_solve_every(solve_every))
            .map_err(value_error)?;
        if let Some(p) = payload_json.as_deref().map(payload_from_json).transpose()? {
            config = config.with_payload(p);
        }
        if let Some(path) = &payload_path {
            let p = ftloc_io::payload_json::read_payload(path).map_err(|e| py_error(&e.into()))?;
            config = config.with_payload(p);
        }
        if let Some(s) = onset_sigma {
            config.events.onset_sigma = s;
        }
        if let Some(s) = end_sigma {
            config.events.end_sigma = s;
        }
        if let Some(s) = min_quiet {
            config.events.min_quiet_secs = s;
        }
        let inner = StreamingEstimator::new(config).map_err(value_error)?;
        Ok(Self {
            inner,
            finished: Vec::new(),
            last_status: 0,
        })
    }

    /// One sample (`t` a number, `wrench` 6 numbers, `orientation` 4 or
    /// None): returns the status name. A batch (`t` shape (N,), `wrench`
    /// (N, 6), `orientation` (N, 4) or None, float64 C-contiguous): returns
    /// the status codes (uint8, N; names in `STATUS_NAMES`).
    #[pyo3(signature = (t, wrench, orientation=None))]
    fn update<'py>(
        &mut self,
        py: Python<'py>,
        t: &Bound<'py, PyAny>,
        wrench: &Bound<'py, PyAny>,
        orientation: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        if let Ok(time_secs) = t.extract::<f64>() {
            let w = six(wrench)?;
            let mut sample = Sample::new(
                time_secs,
                Wrench::new(Vector3::new(w[0], w[1], w[2]), Vector3::new(w[3], w[4], w[5])),
            );
            if let Some(o) = orientation {
                let q: [f64; 4] = o.extract()?;
                sample =
                    sample.with_orientation(UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3])));
            }
            let status = self.inner.update(&sample);
            self.finished.clear();
            self.finished.extend(self.inner.finished().copied());
            self.last_status = status_code(&status);
            return Ok(pyo3::types::PyString::new(py, STATUS_NAMES[self.last_status as usize]).into_any());
        }
        let t: PyReadonlyArray1<'py, f64> = float64(py, t)?.extract()?;
        let wrench: PyReadonlyArray2<'py, f64> = float64(py, wrench)?.extract()?;
        let orientation: Option<PyReadonlyArray2<'py, f64>> =
            orientation.map(|o| float64(py, o)?.extract()).transpose()?;
        let (wrench, no) = (Some(wrench), None);
        let log = array_log(&t, &wrench, &orientation, &no, &no, &no)?;
        let inner = &mut self.inner;
        let finished = &mut self.finished;
        let codes = py.detach(move || {
            finished.clear();
            let mut codes = Vec::with_capacity(log.t.len());
            for (i, &time_secs) in log.t.iter().enumerate() {
                let w = &log.wrench[6 * i..6 * i + 6];
                let mut sample = Sample::new(
                    time_secs,
                    Wrench::new(Vector3::new(w[0], w[1], w[2]), Vector3::new(w[3], w[4], w[5])),
                );
                if let Some(q) = log.orientation {
                    let q = &q[4 * i..4 * i + 4];
                    sample = sample
                        .with_orientation(UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3])));
                }
                let status = inner.update(&sample);
                finished.extend(inner.finished().copied());
                codes.push(status_code(&status));
            }
            codes
        });
        self.last_status = codes.last().copied().unwrap_or(self.last_status);
        Ok(PyArray1::from_vec(py, codes).into_any())
    }

    /// Ends the stream: closes the open events; returns the contacts that
    /// closed (also in `finished`).
    fn finish<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        self.finished.clear();
        while self.inner.finish() > 0 {
            self.finished.extend(self.inner.finished().copied());
        }
        contacts_list(py, &self.finished)
    }

    /// Whether a contact is in progress (or holds).
    #[getter]
    fn in_contact(&self) -> bool {
        self.inner.in_contact()
    }

    /// The running point (m, sensor frame) of the contact in progress, or
    /// None (no contact, not observable yet).
    #[getter]
    fn estimate<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        let p = self.inner.current_estimate()?.point()?;
        Some(PyArray1::from_vec(py, vec![p.x, p.y, p.z]))
    }

    /// The running point's 3x3 covariance (m²), or None.
    #[getter]
    fn covariance<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        let Some(c) = self.inner.current_estimate().and_then(|e| e.covariance()) else {
            return Ok(None);
        };
        let rows: Vec<f64> = (0..3).flat_map(|r| (0..3).map(move |k| c[(r, k)])).collect();
        Ok(Some(PyArray1::from_vec(py, rows).reshape([3, 3])?.into_any()))
    }

    /// The running line of action (point, direction) of the contact in
    /// progress, or None.
    #[getter]
    fn line<'py>(&self, py: Python<'py>) -> Option<PointAndDirection<'py>> {
        let l = self.inner.current_estimate()?.line;
        Some((
            PyArray1::from_vec(py, l.point.coords.as_slice().to_vec()),
            PyArray1::from_vec(py, l.direction.as_slice().to_vec()),
        ))
    }

    /// The contacts closed by the last `update` (single or batch) or
    /// `finish`, as dicts with the fields of a `contacts` entry of
    /// `ftloc locate --format json`.
    #[getter]
    fn finished<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        contacts_list(py, &self.finished)
    }

    /// The most recent closed contact (a dict), or None.
    #[getter]
    fn last_contact<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.inner.last_contact().map(|c| contact_dict(py, c)).transpose()
    }

    /// The name of the last status (`quiet`, `onset`, `in_contact`, `closed`).
    #[getter]
    fn status(&self) -> &'static str {
        STATUS_NAMES[self.last_status as usize]
    }

    /// Contacts closed so far.
    #[getter]
    fn contacts(&self) -> u64 {
        self.inner.contacts()
    }

    /// Spikes removed so far.
    #[getter]
    fn spikes(&self) -> u64 {
        self.inner.spikes()
    }

    /// Samples refused so far: (non-finite, time not increasing).
    #[getter]
    fn skipped(&self) -> (u64, u64) {
        self.inner.skipped()
    }
}

/// `value` as a C-contiguous float64 array (itself when it is one already).
fn float64<'py>(py: Python<'py>, value: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
    let kwargs = PyDict::new(py);
    kwargs.set_item("dtype", "float64")?;
    py.import("numpy")?
        .call_method("ascontiguousarray", (value,), Some(&kwargs))
}

/// A line of action for Python: its point and unit direction.
type PointAndDirection<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// Six numbers from a float64 array or any sequence.
fn six(value: &Bound<'_, PyAny>) -> PyResult<[f64; 6]> {
    if let Ok(a) = value.cast::<PyArray1<f64>>() {
        let a = a.readonly();
        if let Ok(s) = a.as_slice()
            && let Ok(w) = <[f64; 6]>::try_from(s)
        {
            return Ok(w);
        }
    }
    value
        .extract::<[f64; 6]>()
        .map_err(|_| PyValueError::new_err("wrench is not 6 numbers (fx, fy, fz, tx, ty, tz)"))
}

/// A contact as a dict (via its JSON text, so the numbers are the CLI's).
fn contact_dict<'py>(py: Python<'py>, c: &ContactResult) -> PyResult<Bound<'py, PyAny>> {
    let text = serde_json::to_string(&ContactJson::from_result(c)).map_err(|e| PyValueError::new_err(e.to_string()))?;
    py.import("json")?.call_method1("loads", (text,))
}

fn contacts_list<'py>(py: Python<'py>, contacts: &[ContactResult]) -> PyResult<Bound<'py, PyList>> {
    let items = contacts
        .iter()
        .map(|c| contact_dict(py, c))
        .collect::<PyResult<Vec<_>>>()?;
    PyList::new(py, items)
}

/// The native module.
#[pymodule]
#[pyo3(name = "_ftloc")]
fn ftloc_native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(_options, m)?)?;
    m.add_function(wrap_pyfunction!(_locate, m)?)?;
    m.add_function(wrap_pyfunction!(_locate_arrays, m)?)?;
    m.add_function(wrap_pyfunction!(_read_log, m)?)?;
    m.add_function(wrap_pyfunction!(_calibrate, m)?)?;
    m.add_function(wrap_pyfunction!(_calibrate_arrays, m)?)?;
    m.add_class::<PyStreamingEstimator>()?;
    m.add("STATUS_NAMES", STATUS_NAMES)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
