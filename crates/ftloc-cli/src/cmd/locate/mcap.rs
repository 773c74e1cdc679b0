//! `ftloc locate LOG --out FILE.mcap`: an MCAP file for ROS tools and
//! Foxglove (docs/ros2.md) with the log's wrenches, the located contacts and
//! their markers.

use std::path::Path;

use ftloc_io::bag;
use ftloc_io::contact_json::ContactJson;

use super::{LocateArgs, LocateReport};
use crate::exit::RuntimeFailure;
use crate::input::{self, InputArgs};

/// With `--out FILE.mcap`: writes the MCAP of `report`'s contacts beside the
/// log's wrenches; `on_warning` gets the warning about its clock, before the
/// file is written, when the log's times are not wall-clock times and
/// `--start-time` is not given.
///
/// # Errors
/// A bad `--start-time`, a log that cannot be read again, an MCAP that
/// cannot be written.
pub fn write_mcap(args: &LocateArgs, report: &LocateReport, on_warning: &mut dyn FnMut(String)) -> anyhow::Result<()> {
    let Some(mcap) = &args.out else {
        return Ok(());
    };
    let start_time_ns = match &args.start_time {
        Some(t) => Some(crate::start_time::parse(t, "--start-time")?),
        None => None,
    };
    let log = report.json.log.as_ref();
    let samples = log.map_or(0, |l| l.samples);
    let first_secs = log.and_then(|l| l.t_first).unwrap_or(f64::NAN);
    if start_time_ns.is_none() && samples > 0 && first_secs < SECS_2000_01_01 {
        on_warning(format!(
            "{}: the log's times start at {first_secs} s, so the MCAP's times are in {}; give --start-time \
             (e.g. --start-time 2026-01-01T00:00:00Z) to place its first sample at a wall-clock time",
            mcap.display(),
            if first_secs < 31_536_000.0 {
                "1970"
            } else {
                "the last century"
            }
        ));
    }
    write_locate_mcap(
        &args.file,
        &args.input,
        &report.json.contacts,
        mcap,
        &report.json.frame,
        start_time_ns,
    )
}

/// 2000-01-01T00:00:00Z in Unix seconds: log times before it are not wall-clock times.
const SECS_2000_01_01: f64 = 946_684_800.0;

/// `ftloc locate LOG --out FILE.mcap`: writes an MCAP file for ROS tools
/// (docs/ros2.md) with the log's wrenches (read again from `log` with the
/// same input flags), the located `contacts` and their markers, in the
/// sensor frame `frame_id` (the bag's common `header.frame_id`, or
/// `sensor`), the first sample at `start_time_ns` when given.
fn write_locate_mcap(
    log: &Path,
    input_args: &InputArgs,
    contacts: &[ContactJson],
    out: &Path,
    frame_id: &str,
    start_time_ns: Option<i64>,
) -> anyhow::Result<()> {
    let mut source = input::open(log, input_args)?;
    let mut failure: Option<anyhow::Error> = None;
    let samples = std::iter::from_fn(|| match source.next()? {
        Ok(s) => Some(s),
        Err(e) => {
            failure = Some(e);
            None
        }
    });
    let options = bag::McapOptions {
        frame_id,
        start_time_ns,
    };
    let written = bag::write_contacts_mcap_with(out, samples, contacts, &options);
    if let Some(e) = failure {
        let _ = std::fs::remove_file(out);
        return Err(e);
    }
    written.map_err(|e| RuntimeFailure(e.to_string()).into())
}
