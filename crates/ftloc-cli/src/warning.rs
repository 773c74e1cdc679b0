//! The CLI's warnings: [`Warning`], a kind and the line printed on stderr
//! (after `ftloc: warning: `), made from the libraries' structured
//! warnings ([`CsvWarning`], [`BagWarning`], [`LocatorWarning`],
//! [`MeshWarning`]) or by a command itself. The libraries' texts name no
//! flag; here the CLI's flags are added where the fix is one
//! (docs/locate.md, "Warnings").

use ftloc_core::pipeline::LocatorWarning;
use ftloc_io::bag::{BagWarning, MotionKind, NotUsedReason};
use ftloc_io::contact_json::WarningJson;
use ftloc_io::csv_log::{AccelUnit, CsvWarning, ImuGroup};
use ftloc_mesh::MeshWarning;

/// One warning as the CLI prints it and writes it into its JSON.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Warning {
    /// A stable snake_case name of the case (`skipped_rows`,
    /// `mesh_size`, ...): the libraries' `kind()`, or the command's own.
    pub kind: &'static str,
    /// The text, on one line, naming the file (and line) and the fix.
    pub text: String,
}

impl Warning {
    /// A warning of the command itself.
    pub fn new(kind: &'static str, text: impl Into<String>) -> Self {
        Self {
            kind,
            text: text.into().replace('\n', " "),
        }
    }

    /// The JSON form: `{"kind": ..., "message": ...}`.
    pub fn to_json(&self) -> WarningJson {
        WarningJson {
            kind: self.kind.to_owned(),
            message: self.text.clone(),
        }
    }

    /// The texts of `warnings`, for the JSON's `warnings` list.
    pub fn texts(warnings: &[Warning]) -> Vec<String> {
        warnings.iter().map(|w| w.text.clone()).collect()
    }

    /// The JSON forms of `warnings`, for the JSON's `warning_details`.
    pub fn details(warnings: &[Warning]) -> Vec<WarningJson> {
        warnings.iter().map(Warning::to_json).collect()
    }
}

impl std::fmt::Display for Warning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.text)
    }
}

impl From<&CsvWarning> for Warning {
    /// The reader's text, with the flag that fixes it (`--time-unit`,
    /// `--rate`, `--accel-unit`, `--gyro-unit`).
    fn from(w: &CsvWarning) -> Self {
        let text = match w {
            CsvWarning::TimeUnitIgnored {
                place,
                unit,
                times_from,
                rate_hz,
            } => {
                let from = match rate_hz {
                    Some(hz) => format!("the row number at --rate {hz} Hz"),
                    None => times_from.clone(),
                };
                format!("{place}: --time-unit {unit} is ignored: the times come from {from}")
            }
            CsvWarning::RateIgnored { place, times_from } => {
                format!("{place}: --rate is ignored because {times_from} gives the times")
            }
            CsvWarning::HalfImu {
                place,
                found: ImuGroup::Accelerometer,
                columns,
            } => format!(
                "{place}: accelerometer columns {columns} but no gyro columns (wx,wy,wz): an IMU reading needs both, \
                 so they are ignored; add the gyro's wx,wy,wz (rad/s, or --gyro-unit deg/s) to use them"
            ),
            CsvWarning::HalfImu {
                place,
                found: ImuGroup::Gyro,
                columns,
            } => format!(
                "{place}: gyro columns {columns} but no accelerometer columns (ax,ay,az): an IMU reading needs both, \
                 so they are ignored; add the accelerometer's ax,ay,az (m/s2, or --accel-unit g) to use them"
            ),
            CsvWarning::AccelUnitSuspect { read_as, .. } => match read_as {
                AccelUnit::MetrePerSecondSquared => format!("{w}: if it is, pass --accel-unit g"),
                AccelUnit::StandardGravity => format!("{w}: if it is, drop --accel-unit g"),
            },
            _ => w.to_string(),
        };
        Self::new(w.kind(), text)
    }
}

impl From<&BagWarning> for Warning {
    /// The reader's text, with the flag that picks a motion topic.
    fn from(w: &BagWarning) -> Self {
        let flag = |motion: &MotionKind| match motion {
            MotionKind::Imu => "--imu-topic",
            MotionKind::Pose => "--pose-topic",
        };
        let text = match w {
            BagWarning::SeveralMotionTopics {
                bag,
                motion,
                type_name,
                topics,
            } => format!(
                "{bag}: several {type_name} topics ({topics}): none is read as {}; choose one with {} NAME",
                motion.role(),
                flag(motion)
            ),
            BagWarning::MotionTopicNotUsed {
                motion,
                reason: NotUsedReason::FirstMessage(_),
                ..
            } => format!(
                "{w}; {} NAME picks another, {} none silences this",
                flag(motion),
                flag(motion)
            ),
            _ => w.to_string(),
        };
        Self::new(w.kind(), text)
    }
}

impl Warning {
    /// A locator's warning about the log `name` (its text prefixed by the
    /// name).
    pub fn from_locator(name: &str, w: &LocatorWarning) -> Self {
        Self::new(w.kind(), format!("{name}: {w}"))
    }
}

impl From<&MeshWarning> for Warning {
    /// The mesh's text, with `--mesh-unit` and `--mesh-pose`.
    fn from(w: &MeshWarning) -> Self {
        let text = match w {
            MeshWarning::ImplausibleSize { file, size_m, unit } => format!(
                "{file}: the mesh is {size_m:.3e} m across (read in {}), not the size of a tool: if its unit is \
                 wrong, pass --mesh-unit {}",
                unit.as_str(),
                MeshWarning::other_unit(*unit).as_str()
            ),
            MeshWarning::FarFromSensor { file, distance_m } => format!(
                "{file}: the mesh is {distance_m:.3} m from the sensor's origin: check --mesh-pose \
                 (sensor_from_mesh) and --mesh-unit"
            ),
            MeshWarning::NotClosed { .. } => w.to_string(),
        };
        Self::new(w.kind(), text)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ftloc_io::csv_log::TimeUnit;
    use ftloc_mesh::MeshUnit;

    /// The texts the CLI printed before the libraries' warnings were
    /// structured: the flags come back where the fix is one.
    #[test]
    fn the_cli_adds_its_flags_to_the_libraries_texts() {
        let w = CsvWarning::TimeUnitIgnored {
            place: "log.csv:1".into(),
            unit: TimeUnit::Millisecond,
            times_from: "column %time (integer ns, the receive time)".into(),
            rate_hz: None,
        };
        assert!(!w.to_string().contains("--"), "{w}");
        assert_eq!(
            Warning::from(&w),
            Warning::new(
                "time_unit_ignored",
                "log.csv:1: --time-unit ms is ignored: the times come from column %time (integer ns, the receive time)"
            )
        );
        let w = CsvWarning::TimeUnitIgnored {
            place: "log.csv:1".into(),
            unit: TimeUnit::Millisecond,
            times_from: "the row number at 100 Hz".into(),
            rate_hz: Some(100.0),
        };
        assert_eq!(
            Warning::from(&w).text,
            "log.csv:1: --time-unit ms is ignored: the times come from the row number at --rate 100 Hz"
        );
        let w = CsvWarning::RateIgnored {
            place: "log.csv:2".into(),
            times_from: "column t".into(),
        };
        assert!(!w.to_string().contains("--"), "{w}");
        assert_eq!(
            Warning::from(&w).text,
            "log.csv:2: --rate is ignored because column t gives the times"
        );
        let w = CsvWarning::AccelUnitSuspect {
            place: "log.csv:2".into(),
            read_as: AccelUnit::MetrePerSecondSquared,
            median_m_per_s2: 1.0,
            readings: 64,
        };
        assert!(!w.to_string().contains("--"), "{w}");
        assert!(Warning::from(&w).text.ends_with("pass --accel-unit g"), "{w}");
        let w = CsvWarning::HalfImu {
            place: "log.csv:1".into(),
            found: ImuGroup::Accelerometer,
            columns: "ax,ay,az".into(),
        };
        assert!(!w.to_string().contains("--"), "{w}");
        assert!(Warning::from(&w).text.contains("(rad/s, or --gyro-unit deg/s)"), "{w}");
        // Without a flag to add, the library's text as it is.
        let w = CsvWarning::SkippedRows {
            file: "run.csv".into(),
            skipped: 2,
            rows: 1500,
            first_line: 203,
            first_column: "column 2 (fx)".into(),
        };
        assert_eq!(Warning::from(&w).text, w.to_string());
        assert_eq!(Warning::from(&w).kind, "skipped_rows");
    }

    #[test]
    fn bag_and_mesh_warnings_get_their_flags() {
        let w = BagWarning::SeveralMotionTopics {
            bag: "b".into(),
            motion: MotionKind::Pose,
            type_name: "geometry_msgs/msg/PoseStamped".into(),
            topics: "/a, /b".into(),
        };
        assert!(!w.to_string().contains("--"), "{w}");
        assert_eq!(
            Warning::from(&w).text,
            "b: several geometry_msgs/msg/PoseStamped topics (/a, /b): none is read as the sensor pose; choose one \
             with --pose-topic NAME"
        );
        let w = BagWarning::MotionTopicNotUsed {
            bag: "b".into(),
            motion: MotionKind::Imu,
            type_name: "sensor_msgs/msg/Imu".into(),
            topic: "/imu".into(),
            reason: NotUsedReason::FirstMessage("it is empty".into()),
        };
        assert!(!w.to_string().contains("--"), "{w}");
        assert_eq!(
            Warning::from(&w).text,
            "b: the bag's sensor_msgs/msg/Imu topic /imu is not read as the sensor's IMU: its first message: it is \
             empty; --imu-topic NAME picks another, --imu-topic none silences this"
        );
        let w = MeshWarning::ImplausibleSize {
            file: "box_mm.stl".into(),
            size_m: 150.0,
            unit: MeshUnit::Metre,
        };
        assert!(!w.to_string().contains("--"), "{w}");
        assert_eq!(
            Warning::from(&w).text,
            "box_mm.stl: the mesh is 1.500e2 m across (read in m), not the size of a tool: if its unit is wrong, \
             pass --mesh-unit mm"
        );
        let w = MeshWarning::FarFromSensor {
            file: "t.stl".into(),
            distance_m: 3.0,
        };
        assert!(!w.to_string().contains("--"), "{w}");
        assert!(
            Warning::from(&w)
                .text
                .contains("check --mesh-pose (sensor_from_mesh) and --mesh-unit")
        );
    }

    #[test]
    fn the_json_form_carries_the_kind_and_the_text() {
        let w = Warning::from_locator("run.csv", &LocatorWarning::NonFiniteTotal { count: 5 });
        let j = serde_json::to_value(w.to_json()).unwrap();
        assert_eq!(
            j,
            serde_json::json!({"kind": "non_finite_samples_total", "message": "run.csv: 5 non-finite sample(s) skipped in total"})
        );
    }
}
