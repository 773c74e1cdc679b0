//! Reading ROS 2 bags written by the independent `rosbags` library: every
//! storage and compression kind gives back exactly the samples of the CSV
//! the bag was made from.

use crate::bag_support;

use std::path::Path;

use bag_support::{db3_in, make_bag, mcap_in, press_log, write_csv};
use ftloc_core::Sample;
use ftloc_io::bag::{self, BagError, BagOptions};

const N: usize = 600;
const RATE_HZ: f64 = 1000.0;
const TOPIC: &str = "/ft_sensor/wrench";

fn read_all(path: &Path, options: &BagOptions) -> Vec<Sample> {
    bag::open(path, options)
        .unwrap_or_else(|e| panic!("open {}: {e}", path.display()))
        .collect::<Result<Vec<_>, _>>()
        .unwrap_or_else(|e| panic!("read {}: {e}", path.display()))
}

/// Times equal to the nanosecond (the stamps are integer ns of the CSV
/// decimals, which have 6 decimals: so exactly equal as f64), wrenches bit
/// for bit.
fn assert_same_wrenches(got: &[Sample], expected: &[Sample]) {
    assert_eq!(got.len(), expected.len());
    for (k, (g, e)) in got.iter().zip(expected).enumerate() {
        assert_eq!(g.time_secs, e.time_secs, "time of sample {k}");
        assert_eq!(g.wrench, e.wrench, "wrench of sample {k}");
    }
}

fn setup(with_orientation: bool) -> (tempfile::TempDir, std::path::PathBuf, Vec<Sample>) {
    let dir = bag_support::temp_dir();
    let samples = press_log(N, RATE_HZ, 7);
    let csv = dir.path().join("log.csv");
    write_csv(&csv, &samples, with_orientation);
    (dir, csv, samples)
}

#[test]
fn every_storage_and_compression_gives_the_csv_samples() {
    let (dir, csv, samples) = setup(false);
    let cases: &[(&str, &[&str])] = &[
        ("mcap_plain", &["--storage", "mcap"]),
        ("mcap_zstd", &["--storage", "mcap", "--compression", "zstd"]),
        ("mcap_lz4", &["--storage", "mcap", "--compression", "lz4"]),
        (
            "mcap_be_jazzy",
            &["--storage", "mcap", "--big-endian", "--distro", "jazzy"],
        ),
        ("sqlite", &["--storage", "sqlite3"]),
        ("sqlite_be", &["--storage", "sqlite3", "--big-endian"]),
        (
            "mcap_filezstd",
            &[
                "--storage",
                "mcap",
                "--compression",
                "zstd",
                "--compression-mode",
                "file",
            ],
        ),
        (
            "mcap_msgzstd",
            &[
                "--storage",
                "mcap",
                "--compression",
                "zstd",
                "--compression-mode",
                "message",
            ],
        ),
        (
            "sqlite_filezstd",
            &[
                "--storage",
                "sqlite3",
                "--compression",
                "zstd",
                "--compression-mode",
                "file",
            ],
        ),
        (
            "sqlite_msgzstd",
            &[
                "--storage",
                "sqlite3",
                "--compression",
                "zstd",
                "--compression-mode",
                "message",
            ],
        ),
    ];
    for (name, args) in cases {
        let out = dir.path().join(name);
        make_bag(&csv, &out, args);
        let got = read_all(&out, &BagOptions::default());
        assert_same_wrenches(&got, &samples);
        assert!(got.iter().all(|s| s.world_from_sensor.is_none()));
        let topics = bag::list_topics(&out).unwrap();
        assert_eq!(topics.len(), 1, "{name}");
        assert_eq!(topics[0].name, TOPIC);
        assert_eq!(topics[0].type_name, "geometry_msgs/msg/WrenchStamped");
        assert_eq!(topics[0].message_count, N as u64);
    }
    // The lone data files too (no metadata.yaml): MCAP and SQLite.
    for (folder, file) in [
        ("mcap_plain", mcap_in(&dir.path().join("mcap_plain"))),
        ("mcap_zstd", mcap_in(&dir.path().join("mcap_zstd"))),
        ("mcap_lz4", mcap_in(&dir.path().join("mcap_lz4"))),
        ("sqlite", db3_in(&dir.path().join("sqlite"))),
    ] {
        assert!(bag::is_bag_path(&file), "{folder}");
        let got = read_all(&file, &BagOptions::default());
        assert_same_wrenches(&got, &samples);
        let topics = bag::list_topics(&file).unwrap();
        assert_eq!(topics[0].message_count, N as u64, "{folder}");
    }
    assert!(bag::is_bag_path(&dir.path().join("sqlite")));
    assert!(!bag::is_bag_path(&csv));
    assert!(!bag::is_bag_path(dir.path()));
}

#[test]
fn recording_time_on_request() {
    let (dir, csv, samples) = setup(false);
    let out = dir.path().join("offset");
    let offset_ns: i64 = 1_700_000_000_250_000_000;
    make_bag(
        &csv,
        &out,
        &["--storage", "mcap", "--record-offset-ns", &offset_ns.to_string()],
    );
    let stamped = read_all(&out, &BagOptions::default());
    assert_same_wrenches(&stamped, &samples);
    let recorded = read_all(
        &out,
        &BagOptions {
            use_record_time: true,
            ..BagOptions::default()
        },
    );
    assert_eq!(recorded.len(), samples.len());
    for (r, s) in recorded.iter().zip(&samples) {
        let stamp_ns = (s.time_secs * 1e9).round() as i64;
        let expected = bag::msgs::nanos_to_secs(stamp_ns + offset_ns);
        assert_eq!(r.time_secs, expected);
        assert_eq!(r.wrench, s.wrench);
    }
}

#[test]
fn header_stamps_out_of_file_order_come_out_sorted() {
    let (dir, csv, samples) = setup(false);
    for storage in ["mcap", "sqlite3"] {
        let out = dir.path().join(format!("shuffled_{storage}"));
        make_bag(
            &csv,
            &out,
            &["--storage", storage, "--shuffle-window", "50", "--seed", "3"],
        );
        let got = read_all(&out, &BagOptions::default());
        assert_same_wrenches(&got, &samples);
        // In recording time order the wrenches are in the shuffled file order.
        let recorded = read_all(
            &out,
            &BagOptions {
                use_record_time: true,
                ..BagOptions::default()
            },
        );
        assert_ne!(
            recorded.iter().map(|s| s.wrench).collect::<Vec<_>>(),
            samples.iter().map(|s| s.wrench).collect::<Vec<_>>()
        );
    }
}

#[test]
fn topic_choice() {
    let (dir, csv, samples) = setup(false);
    let two = dir.path().join("two");
    make_bag(
        &csv,
        &two,
        &[
            "--storage",
            "mcap",
            "--extra-wrench-topic",
            "/other/wrench",
            "--extra-string-topic",
            "/chatter",
        ],
    );
    let err = bag::open(&two, &BagOptions::default())
        .err()
        .expect("two wrench topics");
    assert!(matches!(err, BagError::SeveralWrenchTopics { .. }), "{err}");
    let text = err.to_string();
    assert!(
        text.contains(TOPIC) && text.contains("/other/wrench") && text.contains("--topic"),
        "{text}"
    );
    assert!(!text.contains("/chatter"), "{text}");

    for topic in [TOPIC, "/other/wrench"] {
        let got = read_all(
            &two,
            &BagOptions {
                topic: Some(topic.into()),
                ..BagOptions::default()
            },
        );
        assert_same_wrenches(&got, &samples);
    }
    let missing = bag::open(
        &two,
        &BagOptions {
            topic: Some("/nope".into()),
            ..BagOptions::default()
        },
    )
    .err()
    .expect("missing topic");
    assert!(matches!(missing, BagError::TopicNotFound { .. }), "{missing}");
    assert!(missing.to_string().contains("/chatter"), "{missing}");
    let wrong = bag::open(
        &two,
        &BagOptions {
            topic: Some("/chatter".into()),
            ..BagOptions::default()
        },
    )
    .err()
    .expect("wrong type");
    assert!(matches!(wrong, BagError::WrongType { .. }), "{wrong}");
    assert!(wrong.to_string().contains("std_msgs/msg/String"), "{wrong}");

    let none = dir.path().join("none");
    make_bag(
        &csv,
        &none,
        &[
            "--storage",
            "sqlite3",
            "--no-wrench",
            "--extra-string-topic",
            "/chatter",
        ],
    );
    let err = bag::open(&none, &BagOptions::default()).err().expect("no wrench topic");
    assert!(matches!(err, BagError::NoWrenchTopic { .. }), "{err}");
    assert!(err.to_string().contains("/chatter (std_msgs/msg/String"), "{err}");
    let err = bag::open(&db3_in(&none), &BagOptions::default())
        .err()
        .expect("no wrench topic");
    assert!(matches!(err, BagError::NoWrenchTopic { .. }), "{err}");
}

/// Orientation every 7th sample, slerped to the others. The truth rotates
/// about a fixed axis at a constant rate, where slerp is exact: errors are
/// rounding only (1e-12 rad is ~10⁴ ulps of margin).
#[test]
fn orientation_is_interpolated_to_the_wrench_stamps() {
    let (dir, csv, samples) = setup(true);
    for (name, kind, storage) in [
        ("pose_mcap", "pose", "mcap"),
        ("imu_sqlite", "imu", "sqlite3"),
        ("pose_sqlite_be", "pose", "sqlite3"),
    ] {
        let out = dir.path().join(name);
        let mut args = vec![
            "--storage",
            storage,
            "--orientation-topic",
            "/sensor/orientation",
            "--orientation-type",
            kind,
            "--orientation-every",
            "7",
        ];
        if name.ends_with("_be") {
            args.push("--big-endian");
        }
        make_bag(&csv, &out, &args);
        // Without the option, and with the automatic pick of the bag's only
        // pose (or IMU) topic turned off, there is no orientation.
        let off = BagOptions {
            pose_topic: bag::MotionTopic::Off,
            imu_topic: bag::MotionTopic::Off,
            ..BagOptions::default()
        };
        assert!(
            read_all(&out, &off)
                .iter()
                .all(|s| s.world_from_sensor.is_none() && !s.has_motion())
        );
        // The automatic pick: the only PoseStamped topic is the sensor pose,
        // the only Imu topic the sensor's IMU (not its orientation).
        let auto = read_all(&out, &BagOptions::default());
        assert_same_wrenches(&auto, &samples);
        if kind == "pose" {
            assert!(
                auto.iter()
                    .all(|s| s.world_from_sensor.is_some() && s.sensor_position_in_world.is_some())
            );
        } else {
            assert!(auto.iter().all(|s| s.world_from_sensor.is_none() && s.imu.is_some()));
        }
        let got = read_all(
            &out,
            &BagOptions {
                orientation_topic: Some("/sensor/orientation".into()),
                ..BagOptions::default()
            },
        );
        assert_same_wrenches(&got, &samples);
        for (k, (g, s)) in got.iter().zip(&samples).enumerate() {
            let q = g
                .world_from_sensor
                .unwrap_or_else(|| panic!("{name}: no orientation at sample {k}"));
            let truth = s.world_from_sensor.unwrap();
            assert!(q.angle_to(&truth) < 1e-12, "{name} sample {k}: {}", q.angle_to(&truth));
        }
    }
    // A wrench topic is not an orientation topic; an IMU without orientation is refused.
    let out = dir.path().join("pose_mcap");
    let err = bag::open(
        &out,
        &BagOptions {
            orientation_topic: Some(TOPIC.into()),
            ..BagOptions::default()
        },
    )
    .err()
    .expect("wrong orientation type");
    assert!(matches!(err, BagError::WrongType { .. }), "{err}");
    let noimu = dir.path().join("imu_without_orientation");
    make_bag(
        &csv,
        &noimu,
        &[
            "--storage",
            "mcap",
            "--orientation-topic",
            "/imu",
            "--orientation-type",
            "imu",
            "--imu-without-orientation",
        ],
    );
    let result: Result<Vec<_>, _> = bag::open(
        &noimu,
        &BagOptions {
            orientation_topic: Some("/imu".into()),
            ..BagOptions::default()
        },
    )
    .unwrap()
    .collect();
    let err = result.expect_err("IMU without orientation");
    assert!(err.to_string().contains("orientation_covariance[0] is -1"), "{err}");
}

/// Disorder beyond the reorder window is an error, not a silent reorder;
/// the recording time of the same bag is in order.
#[test]
fn stamps_later_than_the_reorder_window_are_an_error() {
    let dir = bag_support::temp_dir();
    let n = bag::REORDER_WINDOW * 2 + 100;
    let samples = press_log(n, RATE_HZ, 8);
    let csv = dir.path().join("long.csv");
    write_csv(&csv, &samples, false);
    let out = dir.path().join("shuffled");
    let window = n.to_string();
    make_bag(&csv, &out, &["--storage", "mcap", "--shuffle-window", &window]);
    let result: Result<Vec<_>, _> = bag::open(&out, &BagOptions::default()).unwrap().collect();
    let err = result.expect_err("disorder beyond the window");
    assert!(matches!(err, BagError::OutOfOrder { .. }), "{err}");
    assert!(err.to_string().contains("recording time"), "{err}");
    let recorded = read_all(
        &out,
        &BagOptions {
            use_record_time: true,
            ..BagOptions::default()
        },
    );
    assert_eq!(recorded.len(), n);
}

/// A bag split into two files (`ros2 bag record --max-bag-size`): its
/// metadata.yaml lists both, read one after the other.
#[test]
fn split_bags_are_read_file_after_file() {
    let (dir, _, samples) = setup(false);
    let (first, second) = samples.split_at(samples.len() / 2);
    for (storage, ext) in [("mcap", "mcap"), ("sqlite3", "db3")] {
        let mut parts = Vec::new();
        for (k, part) in [first, second].iter().enumerate() {
            let csv = dir.path().join(format!("part{k}.csv"));
            write_csv(&csv, part, false);
            let out = dir.path().join(format!("{storage}_part{k}"));
            make_bag(&csv, &out, &["--storage", storage]);
            parts.push(out);
        }
        let split = dir.path().join(format!("split_{storage}"));
        std::fs::create_dir(&split).unwrap();
        for (k, part) in parts.iter().enumerate() {
            let name = part.file_name().unwrap().to_string_lossy().to_string();
            std::fs::copy(
                part.join(format!("{name}.{ext}")),
                split.join(format!("split_{k}.{ext}")),
            )
            .unwrap();
        }
        let metadata = std::fs::read_to_string(parts[0].join("metadata.yaml")).unwrap();
        let name = parts[0].file_name().unwrap().to_string_lossy().to_string();
        let metadata = metadata
            .replace(
                &format!("relative_file_paths:\n  - {name}.{ext}"),
                &format!("relative_file_paths:\n  - split_0.{ext}\n  - split_1.{ext}"),
            )
            .replace(
                &format!("message_count: {}", first.len()),
                &format!("message_count: {}", samples.len()),
            );
        assert!(metadata.contains("split_1"), "{metadata}");
        std::fs::write(split.join("metadata.yaml"), metadata).unwrap();
        let got = read_all(&split, &BagOptions::default());
        assert_same_wrenches(&got, &samples);
        assert_eq!(bag::list_topics(&split).unwrap()[0].message_count, samples.len() as u64);
    }
}
