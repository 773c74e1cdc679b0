//! `ftloc locate LOG --out FILE.mcap`: an MCAP file for ROS tools and
//! Foxglove (docs/ros2.md) with the log's wrenches, the located contacts and
//! their markers, written during the one pass over the log
//! ([`McapPass`]); the log is read a second time only when a bag's
//! wrench messages turn out to disagree on their `header.frame_id`.

use std::collections::VecDeque;
use std::path::{Path, PathBuf};

use ftloc_core::Sample;
use ftloc_core::pipeline::{ContactLocator, ContactResult};
use ftloc_io::bag::{self, ContactsMcapWriter};
use ftloc_io::contact_json::ContactJson;
use ftloc_mesh::LoadedMesh;

use super::{LocateArgs, LocateReport};
use crate::exit::RuntimeFailure;
use crate::input::{self, InputArgs};

/// The MCAP of `--out` on its way: the samples are written as soon as no
/// contact still to come can reach them (before
/// [`ContactLocator::earliest_pending_secs`]), the others held; each
/// contact is added as the locator returns it (with `--tool-mesh`, on the
/// mesh, as the JSON has it). The bytes are those of
/// [`bag::write_contacts_mcap_with`] on the whole log and its contacts.
pub struct McapPass<'m> {
    path: PathBuf,
    writer: ContactsMcapWriter,
    /// The frame id written into every message.
    frame_id: String,
    held: VecDeque<Sample>,
    mesh: Option<&'m LoadedMesh>,
    /// The log's name, for the mesh's warnings (not kept: the report has them).
    name: String,
}

impl<'m> McapPass<'m> {
    /// Creates the file at `path` for the messages in the sensor frame
    /// `frame_id`, the first sample at `start_time_ns` when given.
    ///
    /// # Errors
    /// A file that cannot be created.
    pub fn create(
        path: &Path,
        frame_id: String,
        start_time_ns: Option<i64>,
        mesh: Option<&'m LoadedMesh>,
        name: String,
    ) -> anyhow::Result<Self> {
        let options = bag::McapOptions {
            frame_id: &frame_id,
            start_time_ns,
        };
        let writer = ContactsMcapWriter::create(path, &options).map_err(|e| RuntimeFailure(e.to_string()))?;
        Ok(Self {
            path: path.to_path_buf(),
            writer,
            frame_id,
            held: VecDeque::new(),
            mesh,
            name,
        })
    }

    /// The frame id the messages are written in.
    pub fn frame_id(&self) -> &str {
        &self.frame_id
    }

    /// After `locator` took `sample`: holds it, adds the contact `result`
    /// if one came, and writes the samples no contact still to come can
    /// reach.
    ///
    /// # Errors
    /// A failed write.
    pub fn after_push(
        &mut self,
        sample: &Sample,
        locator: &ContactLocator,
        result: Option<&ContactResult>,
    ) -> anyhow::Result<()> {
        self.held.push_back(*sample);
        if let Some(r) = result {
            self.add(r);
        }
        let Some(safe_secs) = locator.earliest_pending_secs() else {
            return Ok(());
        };
        while self.held.front().is_some_and(|s| s.time_secs < safe_secs) {
            if let Some(s) = self.held.pop_front() {
                self.writer
                    .write_sample(&s)
                    .map_err(|e| RuntimeFailure(e.to_string()))?;
            }
        }
        Ok(())
    }

    /// Adds a contact the locator returned (at the end of the log too).
    pub fn add(&mut self, result: &ContactResult) {
        let mut contact = ContactJson::from_result(result);
        if let Some(mesh) = self.mesh {
            super::mesh::apply(
                mesh,
                std::slice::from_ref(result),
                std::slice::from_mut(&mut contact),
                &self.name,
            );
        }
        self.writer.add_contact(contact);
    }

    /// Writes the samples held and the contacts left, and ends the file.
    ///
    /// # Errors
    /// A failed write.
    pub fn finish(mut self) -> anyhow::Result<()> {
        while let Some(s) = self.held.pop_front() {
            self.writer
                .write_sample(&s)
                .map_err(|e| RuntimeFailure(e.to_string()))?;
        }
        self.writer.finish().map_err(|e| RuntimeFailure(e.to_string()).into())
    }

    /// The file being written.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

/// With `--out FILE.mcap` (written during the pass): `on_warning` gets the
/// warning about its clock when the log's times are not wall-clock times
/// and `--start-time` is not given.
///
/// # Errors
/// A bad `--start-time`.
pub fn warn_about_mcap_clock(
    args: &LocateArgs,
    report: &LocateReport,
    on_warning: &mut dyn FnMut(String),
) -> anyhow::Result<()> {
    let Some(mcap) = &args.out else {
        return Ok(());
    };
    if args.start_time.is_some() {
        return Ok(());
    }
    let log = report.json.log.as_ref();
    let samples = log.map_or(0, |l| l.samples);
    let first_secs = log.and_then(|l| l.t_first).unwrap_or(f64::NAN);
    if samples > 0 && first_secs < SECS_2000_01_01 {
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
    Ok(())
}

/// 2000-01-01T00:00:00Z in Unix seconds: log times before it are not wall-clock times.
const SECS_2000_01_01: f64 = 946_684_800.0;

/// The MCAP of `--out` written again from a second pass over `log` (with
/// the same input flags), in the frame `frame_id`: for a bag whose wrench
/// messages turned out to disagree on their frame id (the pass wrote the
/// first one's), the located `contacts` and their markers, the first
/// sample at `start_time_ns` when given.
///
/// # Errors
/// A log that cannot be read again, an MCAP that cannot be written.
pub fn rewrite_mcap(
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
