//! MCAP output for ROS tools (Foxglove, `ros2 bag play`, RViz): the
//! wrenches, the located contact points and markers that show them.
//!
//! The file has the `ros2` profile, `ros2msg` schemas and `cdr` messages
//! (CDR_LE), zstd chunks, and three topics, all in the sensor frame
//! `frame_id`:
//!
//! | topic            | type                                   | one message per          |
//! |------------------|----------------------------------------|--------------------------|
//! | `/ftloc/wrench`  | `geometry_msgs/msg/WrenchStamped`      | input sample             |
//! | `/ftloc/contact` | `geometry_msgs/msg/PointStamped`       | observable contact       |
//! | `/ftloc/markers` | `visualization_msgs/msg/MarkerArray`   | contact                  |
//!
//! Contacts and their markers are stamped (and logged) at the event's end,
//! `t_end`, when the estimate exists; markers have lifetime 0 (they stay).
//! Times are the log's own (a bag's stamps, a CSV's `t`), or shifted so
//! that the first sample is at [`McapOptions::start_time_ns`].
//! Contacts are numbered from 1 in time order, as in the table of `ftloc
//! locate`; the markers of contact `k` (all with `id = k`):
//! * `contact_point`: a sphere of [`POINT_DIAMETER_M`] at the point;
//! * `uncertainty_3sigma`: the 3-sigma ellipsoid of the covariance `Σ`: a
//!   sphere marker oriented by the eigenvectors of `Σ`, with diameters
//!   `2·3·√λᵢ` along them (the surface `xᵀΣ⁻¹x = 9`);
//! * `line_of_action`: the fitted line, a segment of [`LINE_HALF_LENGTH_M`]
//!   each side of the point nearest the contact;
//! * `sample_lines`: the lines of action of up to [`MAX_SAMPLE_LINES`]
//!   samples of the event (evenly spread, those with at least
//!   [`SAMPLE_LINE_MIN_FORCE_FRACTION`] of the peak force), a line list,
//!   each from the sample's wrench less the mean of the
//!   [`BASELINE_SAMPLES`] samples before the event (bias and tool gravity);
//! * `force`: an arrow along the mean force change ending at the point;
//! * `label`: a text with the contact's number and time.

use std::borrow::{Borrow, Cow};
use std::collections::{BTreeMap, VecDeque};
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use ftloc_core::{Sample, Wrench};
use mcap::records::MessageHeader;
use mcap::{Compression, WriteOptions, Writer};
use nalgebra::{Matrix3, Rotation3, SymmetricEigen, UnitQuaternion, Vector3};

use super::cdr::{CdrWriter, Encapsulation};
use super::error::BagError;
use super::msgs::{
    Header, MARKER_ARRAY, Marker, MarkerType, POINT_STAMPED, Time, WRENCH_STAMPED, WrenchStamped, encode_marker_array,
    encode_point_stamped, schema_text,
};
use crate::contact_json::ContactJson;

/// Diameter of the contact point sphere (m).
pub const POINT_DIAMETER_M: f64 = 0.006;
/// Half length of drawn lines of action (m).
pub const LINE_HALF_LENGTH_M: f64 = 0.15;
/// Most sample lines of action drawn per contact.
pub const MAX_SAMPLE_LINES: usize = 24;
/// Length of the force arrow (m).
pub const ARROW_LENGTH_M: f64 = 0.05;
/// Smallest drawn ellipsoid diameter (m), so a degenerate axis stays visible.
pub const MIN_ELLIPSOID_DIAMETER_M: f64 = 1e-5;
/// Sample lines are drawn for samples whose force change is at least this
/// fraction of the event's peak force (the weak ones are mostly noise).
pub const SAMPLE_LINE_MIN_FORCE_FRACTION: f64 = 0.25;
/// Samples before an event whose mean wrench (bias, tool gravity) is taken
/// off the event's samples for their drawn lines of action.
pub const BASELINE_SAMPLES: usize = 50;

/// The topics written by [`write_contacts_mcap`].
#[derive(Debug, Clone, Copy)]
pub struct ContactMarkers;

impl ContactMarkers {
    /// The wrench topic.
    pub const WRENCH_TOPIC: &'static str = "/ftloc/wrench";
    /// The contact point topic.
    pub const CONTACT_TOPIC: &'static str = "/ftloc/contact";
    /// The marker topic.
    pub const MARKER_TOPIC: &'static str = "/ftloc/markers";
}

fn write_error(path: &Path, e: impl std::fmt::Display) -> BagError {
    BagError::Write {
        path: path.to_path_buf(),
        reason: e.to_string(),
    }
}

/// How [`write_contacts_mcap_with`] writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct McapOptions<'a> {
    /// The sensor frame every message is in (`header.frame_id`).
    pub frame_id: &'a str,
    /// Wall-clock time (ns since the Unix epoch) of the first sample: every
    /// stamp and log time is shifted by the same amount. `None`: the log's
    /// own times (a CSV log whose times start at 0 then lands in 1970).
    pub start_time_ns: Option<i64>,
}

/// Time of `secs` for a message, shifted by `shift_ns`, and its log time
/// (ns, clamped at 0: MCAP log times are unsigned).
fn times(path: &Path, secs: f64, shift_ns: i64, what: &str) -> Result<(Time, u64), BagError> {
    let out_of_range = || write_error(path, format!("{what}: time {secs} s is out of range"));
    let time = Time::from_secs(secs).ok_or_else(out_of_range)?;
    let ns = time.to_nanos().checked_add(shift_ns).ok_or_else(out_of_range)?;
    let time = Time::from_nanos(ns).ok_or_else(out_of_range)?;
    Ok((time, u64::try_from(ns).unwrap_or(0)))
}

fn finite(v: &[f64], path: &Path, what: &str) -> Result<(), BagError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(write_error(path, format!("{what} is not finite")))
    }
}

/// The rotation whose columns are the eigenvectors of `covariance`, and
/// the 3-sigma diameters along them.
fn ellipsoid(covariance: &Matrix3<f64>) -> (UnitQuaternion<f64>, [f64; 3]) {
    let symmetric = (covariance + covariance.transpose()) * 0.5;
    let eigen = SymmetricEigen::new(symmetric);
    let mut axes = eigen.eigenvectors;
    if axes.determinant() < 0.0 {
        axes.set_column(2, &(-axes.column(2)));
    }
    let rotation = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix(&axes));
    let d = |l: f64| (2.0 * 3.0 * l.max(0.0).sqrt()).max(MIN_ELLIPSOID_DIAMETER_M);
    (
        rotation,
        [
            d(eigen.eigenvalues[0]),
            d(eigen.eigenvalues[1]),
            d(eigen.eigenvalues[2]),
        ],
    )
}

fn xyzw(q: &UnitQuaternion<f64>) -> [f64; 4] {
    [q.i, q.j, q.k, q.w]
}

/// Identity orientation `[x, y, z, w]`.
const IDENTITY_XYZW: [f64; 4] = [0.0, 0.0, 0.0, 1.0];

/// The line of action of a wrench: point nearest the origin
/// `(f × m) / |f|²` and unit direction `f / |f|` (from `m = p × f`).
fn sample_line(wrench: &Wrench) -> Option<(Vector3<f64>, Vector3<f64>)> {
    let f = wrench.force;
    let n2 = f.norm_squared();
    (n2 > 1e-12 && n2.is_finite()).then(|| (f.cross(&wrench.torque) / n2, f / n2.sqrt()))
}

/// A segment of the line `(point, direction)` centred at the point of the
/// line nearest `centre`.
fn segment(point: &Vector3<f64>, direction: &Vector3<f64>, centre: &Vector3<f64>) -> [[f64; 3]; 2] {
    let mid = point + direction * direction.dot(&(centre - point));
    let a = mid - direction * LINE_HALF_LENGTH_M;
    let b = mid + direction * LINE_HALF_LENGTH_M;
    [a.into(), b.into()]
}

/// One contact on its way out: the sample lines gathered over its event.
struct PendingContact<'c> {
    index: usize,
    contact: Cow<'c, ContactJson>,
    stride: usize,
    seen: usize,
    /// Mean wrench of the samples just before the event (bias, gravity).
    baseline: Wrench,
    lines: Vec<(Vector3<f64>, Vector3<f64>)>,
    force_sum: Vector3<f64>,
}

impl<'c> PendingContact<'c> {
    fn new(index: usize, contact: Cow<'c, ContactJson>) -> Self {
        Self {
            index,
            stride: contact.samples.div_ceil(MAX_SAMPLE_LINES).max(1),
            contact,
            seen: 0,
            baseline: Wrench::default(),
            lines: Vec::new(),
            force_sum: Vector3::zeros(),
        }
    }

    /// One sample of the event; `recent` holds the wrenches before it (the
    /// baseline is their mean, taken at the event's first sample).
    fn feed(&mut self, sample: &Sample, recent: &VecDeque<Wrench>) {
        if self.seen == 0 && !recent.is_empty() {
            let sum = recent.iter().fold(Wrench::default(), |a, w| a + *w);
            let n = recent.len() as f64;
            self.baseline = Wrench::new(sum.force / n, sum.torque / n);
        }
        let change = sample.wrench - self.baseline;
        if self.seen.is_multiple_of(self.stride)
            && change.force.norm() >= SAMPLE_LINE_MIN_FORCE_FRACTION * self.contact.peak_force
            && let Some(line) = sample_line(&change)
        {
            self.lines.push(line);
        }
        self.seen += 1;
        self.force_sum += change.force;
    }
}

/// The markers of contact `index` (numbered from 1), exactly as
/// [`write_contacts_mcap`] writes them (see the module docs): `before`
/// holds the wrenches just before the event (the last
/// [`BASELINE_SAMPLES`] of them are its baseline), `event` the samples
/// from `t_start` to `t_end`. For a live stream that keeps only the tail
/// of a long event, `event` may be that tail: the sample lines are then
/// drawn from it alone.
pub fn contact_markers<'s>(
    index: usize,
    contact: &ContactJson,
    before: &[Wrench],
    event: impl IntoIterator<Item = &'s Sample>,
    stamp: Time,
    frame_id: &str,
) -> Vec<Marker> {
    let recent: VecDeque<Wrench> = before[before.len().saturating_sub(BASELINE_SAMPLES)..]
        .iter()
        .copied()
        .collect();
    let mut pending = PendingContact::new(index, Cow::Borrowed(contact));
    for sample in event {
        pending.feed(sample, &recent);
    }
    markers_of(&pending, stamp, frame_id)
}

struct Out {
    writer: Writer<BufWriter<File>>,
    wrench_channel: u16,
    contact_channel: u16,
    marker_channel: u16,
    sequence: u32,
    /// Added to every time (ns); fixed at the first sample.
    shift_ns: Option<i64>,
}

impl Out {
    fn write(&mut self, path: &Path, channel_id: u16, log_time: u64, data: &[u8]) -> Result<(), BagError> {
        self.sequence = self.sequence.wrapping_add(1);
        let header = MessageHeader {
            channel_id,
            sequence: self.sequence,
            log_time,
            publish_time: log_time,
        };
        self.writer
            .write_to_known_channel(&header, data)
            .map_err(|e| write_error(path, e))
    }
}

fn markers_of(pending: &PendingContact<'_>, stamp: Time, frame_id: &str) -> Vec<Marker> {
    let c = &*pending.contact;
    let id = i32::try_from(pending.index).unwrap_or(i32::MAX);
    let base = |ns: &str, marker_type: MarkerType, color_rgba: [f32; 4]| Marker {
        stamp,
        frame_id: frame_id.to_string(),
        ns: ns.to_string(),
        id,
        marker_type,
        position: [0.0; 3],
        orientation_xyzw: IDENTITY_XYZW,
        scale: [1.0; 3],
        color_rgba,
        points: Vec::new(),
        text: String::new(),
    };
    let line_point = Vector3::from(c.line.point);
    let line_direction = Vector3::from(c.line.direction);
    let centre = c.point.map_or(line_point, Vector3::from);
    let mut markers = Vec::new();
    if let Some(point) = c.point {
        let mut m = base("contact_point", MarkerType::Sphere, [1.0, 0.1, 0.1, 1.0]);
        m.position = point;
        m.scale = [POINT_DIAMETER_M; 3];
        markers.push(m);
        if let Some(cov) = c.covariance {
            let covariance = Matrix3::from_fn(|i, j| cov[i][j]);
            let (rotation, diameters) = ellipsoid(&covariance);
            let mut m = base("uncertainty_3sigma", MarkerType::Sphere, [1.0, 0.6, 0.1, 0.35]);
            m.position = point;
            m.orientation_xyzw = xyzw(&rotation);
            m.scale = diameters;
            markers.push(m);
        }
    }
    let mut m = base("line_of_action", MarkerType::LineStrip, [0.1, 0.5, 1.0, 1.0]);
    m.scale = [0.0015, 0.0, 0.0];
    m.points = segment(&line_point, &line_direction, &centre).to_vec();
    markers.push(m);
    if !pending.lines.is_empty() {
        let mut m = base("sample_lines", MarkerType::LineList, [0.3, 0.8, 0.3, 0.6]);
        m.scale = [0.0007, 0.0, 0.0];
        for (p, d) in &pending.lines {
            m.points.extend(segment(p, d, &centre));
        }
        markers.push(m);
    }
    let mean_force = pending.force_sum;
    let direction = if mean_force.norm() > 1e-12 {
        mean_force.normalize()
    } else {
        line_direction
    };
    let mut m = base("force", MarkerType::Arrow, [1.0, 1.0, 0.2, 1.0]);
    m.scale = [0.002, 0.004, 0.008]; // shaft diameter, head diameter, head length
    m.points = vec![(centre - direction * ARROW_LENGTH_M).into(), centre.into()];
    markers.push(m);
    let mut m = base("label", MarkerType::TextViewFacing, [1.0, 1.0, 1.0, 1.0]);
    m.position = (centre + Vector3::new(0.0, 0.0, 0.02)).into();
    m.scale = [0.0, 0.0, 0.01];
    m.text = format!(
        "contact {} t={:.3}..{:.3} s{}",
        pending.index,
        c.t_start,
        c.t_end,
        if c.observable { "" } else { " (line only)" }
    );
    markers.push(m);
    markers
}

fn flush_contact(out: &mut Out, path: &Path, pending: &PendingContact<'_>, frame_id: &str) -> Result<(), BagError> {
    let c = &*pending.contact;
    let what = format!("contact {}", pending.index);
    let (stamp, log_time) = times(path, c.t_end, out.shift_ns.unwrap_or(0), &what)?;
    if let Some(point) = c.point {
        finite(&point, path, &format!("{what}: point"))?;
        let data = encode_point_stamped(CdrWriter::new(Encapsulation::CDR_LE), stamp, frame_id, point);
        out.write(path, out.contact_channel, log_time, &data)?;
    }
    finite(&c.line.point, path, &format!("{what}: line point"))?;
    finite(&c.line.direction, path, &format!("{what}: line direction"))?;
    if let Some(cov) = &c.covariance {
        finite(cov.as_flattened(), path, &format!("{what}: covariance"))?;
    }
    let markers = markers_of(pending, stamp, frame_id);
    let data = encode_marker_array(CdrWriter::new(Encapsulation::CDR_LE), &markers);
    out.write(path, out.marker_channel, log_time, &data)
}

/// Writes `path` (an MCAP file, replaced if it exists) with the wrench
/// `samples` (in time order), the `contacts` found in them (in time order)
/// and their markers, all in the sensor frame `frame_id` (see the module
/// docs for the topics).
///
/// `samples` may yield `Sample` or `&Sample`. The log's own times; see
/// [`write_contacts_mcap_with`] to place the first sample at a wall-clock
/// time.
pub fn write_contacts_mcap<S: Borrow<Sample>>(
    path: &Path,
    samples: impl IntoIterator<Item = S>,
    contacts: &[ContactJson],
    frame_id: &str,
) -> Result<(), BagError> {
    let options = McapOptions {
        frame_id,
        start_time_ns: None,
    };
    write_contacts_mcap_with(path, samples, contacts, &options)
}

/// [`write_contacts_mcap`] with [`McapOptions`].
pub fn write_contacts_mcap_with<S: Borrow<Sample>>(
    path: &Path,
    samples: impl IntoIterator<Item = S>,
    contacts: &[ContactJson],
    options: &McapOptions<'_>,
) -> Result<(), BagError> {
    let mut writer = ContactsMcapWriter::create(path, options)?;
    for contact in contacts {
        writer.queue_contact(contact.clone());
    }
    for sample in samples {
        writer.write_sample(sample.borrow())?;
    }
    writer.finish()
}

/// The MCAP file of [`write_contacts_mcap_with`] written as the samples
/// come, in one pass over a log: the contacts are added as they are
/// found, each before the first sample after its event's end is written
/// (a caller that finds them later holds those samples back: `ftloc locate
/// --out` holds the samples a contact still to come can reach). The bytes
/// are those of [`write_contacts_mcap_with`] on the same samples and
/// contacts.
pub struct ContactsMcapWriter {
    path: PathBuf,
    frame_id: String,
    start_time_ns: Option<i64>,
    out: Out,
    /// The contacts not written yet, in time order (of `t_start`).
    pending: VecDeque<PendingContact<'static>>,
    /// Contacts written so far.
    written_contacts: usize,
    /// The wrenches of the last [`BASELINE_SAMPLES`] samples.
    recent: VecDeque<Wrench>,
    /// Samples written so far.
    written_samples: usize,
}

impl ContactsMcapWriter {
    /// Creates `path` (replaced if it exists) with the schemas and the
    /// channels of the three topics.
    ///
    /// # Errors
    /// A file that cannot be created or written.
    pub fn create(path: &Path, options: &McapOptions<'_>) -> Result<Self, BagError> {
        let file = File::create(path).map_err(|e| BagError::io(path, e))?;
        let write_options = WriteOptions::new()
            .profile("ros2")
            .library(concat!("ftloc ", env!("CARGO_PKG_VERSION")))
            .compression(Some(Compression::Zstd))
            .compression_threads(0);
        let mut writer = write_options
            .create(BufWriter::new(file))
            .map_err(|e| write_error(path, e))?;
        let mut channel = |type_name: &str, topic: &str| -> Result<u16, BagError> {
            let schema = schema_text(type_name).unwrap_or_default();
            let schema_id = writer
                .add_schema(type_name, "ros2msg", schema.as_bytes())
                .map_err(|e| write_error(path, e))?;
            let mut metadata = BTreeMap::new();
            metadata.insert("offered_qos_profiles".to_string(), String::new());
            writer
                .add_channel(schema_id, topic, "cdr", &metadata)
                .map_err(|e| write_error(path, e))
        };
        let wrench_channel = channel(WRENCH_STAMPED, ContactMarkers::WRENCH_TOPIC)?;
        let contact_channel = channel(POINT_STAMPED, ContactMarkers::CONTACT_TOPIC)?;
        let marker_channel = channel(MARKER_ARRAY, ContactMarkers::MARKER_TOPIC)?;
        Ok(Self {
            path: path.to_path_buf(),
            frame_id: options.frame_id.to_owned(),
            start_time_ns: options.start_time_ns,
            out: Out {
                writer,
                wrench_channel,
                contact_channel,
                marker_channel,
                sequence: 0,
                shift_ns: options.start_time_ns.is_none().then_some(0),
            },
            pending: VecDeque::new(),
            written_contacts: 0,
            recent: VecDeque::with_capacity(BASELINE_SAMPLES),
            written_samples: 0,
        })
    }

    /// Adds a contact found in the samples, in its place by `t_start`
    /// (after those with the same start). Every sample from its `t_start`
    /// on must still be to write.
    pub fn add_contact(&mut self, contact: ContactJson) {
        let at = self.pending.partition_point(|p| p.contact.t_start <= contact.t_start);
        self.pending.insert(at, PendingContact::new(0, Cow::Owned(contact)));
    }

    /// Adds a contact after the others, whatever its time (the caller
    /// gives them in time order).
    fn queue_contact(&mut self, contact: ContactJson) {
        self.pending.push_back(PendingContact::new(0, Cow::Owned(contact)));
    }

    /// Writes one wrench sample (in time order), after the contacts whose
    /// event ended before it.
    ///
    /// # Errors
    /// A time out of range, a contact that is not finite, a failed write.
    pub fn write_sample(&mut self, sample: &Sample) -> Result<(), BagError> {
        let i = self.written_samples;
        self.written_samples += 1;
        let t = sample.time_secs;
        if self.out.shift_ns.is_none()
            && let Some(start) = self.start_time_ns
        {
            let first = Time::from_secs(t)
                .ok_or_else(|| write_error(&self.path, format!("sample {i}: time {t} s is out of range")))?;
            self.out.shift_ns = Some(start - first.to_nanos());
        }
        // Contacts whose event ended before this sample are complete.
        while self.pending.front().is_some_and(|p| p.contact.t_end < t) {
            self.flush_next()?;
        }
        for p in self
            .pending
            .iter_mut()
            .take_while(|p| p.contact.t_start <= t)
            .filter(|p| t <= p.contact.t_end)
        {
            p.feed(sample, &self.recent);
        }
        if self.recent.len() == BASELINE_SAMPLES {
            self.recent.pop_front();
        }
        self.recent.push_back(sample.wrench);
        let path = self.path.as_path();
        let (stamp, log_time) = times(path, t, self.out.shift_ns.unwrap_or(0), &format!("sample {i}"))?;
        let force: [f64; 3] = sample.wrench.force.into();
        let torque: [f64; 3] = sample.wrench.torque.into();
        let message = WrenchStamped {
            header: Header {
                stamp,
                frame_id: &self.frame_id,
            },
            force,
            torque,
        };
        let data = message.encode(CdrWriter::new(Encapsulation::CDR_LE));
        self.out.write(path, self.out.wrench_channel, log_time, &data)
    }

    /// Writes the first pending contact (numbered after those written).
    fn flush_next(&mut self) -> Result<(), BagError> {
        if let Some(mut p) = self.pending.pop_front() {
            self.written_contacts += 1;
            p.index = self.written_contacts;
            flush_contact(&mut self.out, &self.path, &p, &self.frame_id)?;
        }
        Ok(())
    }

    /// Writes the contacts left and ends the file.
    ///
    /// # Errors
    /// A contact that is not finite, a failed write.
    pub fn finish(mut self) -> Result<(), BagError> {
        while !self.pending.is_empty() {
            self.flush_next()?;
        }
        self.out.writer.finish().map_err(|e| write_error(&self.path, e))?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ellipsoid_axes_follow_the_covariance() {
        let rotation = UnitQuaternion::from_euler_angles(0.3, -0.2, 0.9);
        let r = rotation.to_rotation_matrix();
        let sigmas = Vector3::new(0.001, 0.002, 0.004);
        let cov = r.matrix() * Matrix3::from_diagonal(&sigmas.component_mul(&sigmas)) * r.matrix().transpose();
        let (q, diameters) = ellipsoid(&cov);
        // Each local axis of the marker, scaled to its semi-axis, lies on the 3-sigma surface.
        for (k, d) in diameters.iter().enumerate() {
            let axis = q * Vector3::ith(k, 1.0);
            let x = axis * (d / 2.0);
            let m = x.transpose() * cov.try_inverse().unwrap() * x;
            assert!((m[(0, 0)] - 9.0).abs() < 1e-6, "axis {k}: {}", m[(0, 0)]);
        }
        let mut sorted = diameters;
        sorted.sort_by(f64::total_cmp);
        for (d, s) in sorted.iter().zip(sigmas.iter()) {
            assert!((d - 6.0 * s).abs() < 1e-12);
        }
    }

    #[test]
    fn sample_line_passes_through_the_contact() {
        let p = Vector3::new(0.01, -0.02, 0.15);
        let f = Vector3::new(1.0, 2.0, -3.0);
        let (q, d) = sample_line(&Wrench::from_point_force(&nalgebra::Point3::from(p), &f)).unwrap();
        // p - q is parallel to d
        assert!((p - q).cross(&d).norm() < 1e-15);
        assert!(q.dot(&d).abs() < 1e-15);
    }
}
