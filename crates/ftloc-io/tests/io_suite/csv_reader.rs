//! The CSV wrench log reader on hand-made logs: every accepted layout, and
//! every fault with its place.

use ftloc_core::Sample;
use ftloc_io::csv_log::{CsvLogReader, CsvOptions, ForceUnit, TorqueUnit};
use ftloc_io::error::LogError;

fn read(text: &str, options: &CsvOptions) -> Result<(Vec<Sample>, Vec<String>), LogError> {
    let mut reader = CsvLogReader::from_reader("log.csv", text.as_bytes(), options)?;
    let samples = reader.by_ref().collect::<Result<Vec<_>, _>>()?;
    Ok((samples, reader.warnings().iter().map(ToString::to_string).collect()))
}

fn read_ok(text: &str) -> Vec<Sample> {
    read(text, &CsvOptions::default()).unwrap().0
}

fn read_err(text: &str) -> LogError {
    read(text, &CsvOptions::default()).unwrap_err()
}

/// `n` rows of a plain log (`t,fx,fy,fz,tx,ty,tz`) at 1 kHz.
fn rows(n: usize) -> String {
    (0..n)
        .map(|i| format!("{:.3},{},0,-5,0.5,0,0\n", i as f64 * 1e-3, i % 7))
        .collect()
}

#[test]
fn plain_log_with_comments_and_blank_lines() {
    let text = "# recorded 2024\n\n  \nt,fx,fy,fz,tx,ty,tz\n0.0,1,2,3,4,5,6\n# mid comment\n\n0.5,-1,-2,-3,-4,-5,-6\n";
    let s = read_ok(text);
    assert_eq!(s.len(), 2);
    assert_eq!(s[0].time_secs, 0.0);
    assert_eq!(s[1].time_secs, 0.5);
    assert_eq!(s[0].wrench.force, nalgebra::Vector3::new(1.0, 2.0, 3.0));
    assert_eq!(s[1].wrench.torque, nalgebra::Vector3::new(-4.0, -5.0, -6.0));
    assert!(s[0].world_from_sensor.is_none());
}

#[test]
fn indented_comment_lines_are_comments() {
    let text = "  # indented before the header\nt,fx,fy,fz,tx,ty,tz\n0.0,1,2,3,4,5,6\n\t# tab, \"quoted\", mid-log\n0.5,1,2,3,4,5,6\n";
    assert_eq!(read_ok(text).len(), 2);
}

#[test]
fn columns_in_any_order_and_case_with_extras_crlf_and_quotes() {
    let text = "TZ,Force_Z,\"note\",Mx,force_x,MY,FORCE_Y,Time\r\n6,3,\"a, b\",4,1,5,2,0.25\r\n";
    let s = read_ok(text);
    assert_eq!(s.len(), 1);
    assert_eq!(s[0].time_secs, 0.25);
    assert_eq!(s[0].wrench.force, nalgebra::Vector3::new(1.0, 2.0, 3.0));
    assert_eq!(s[0].wrench.torque, nalgebra::Vector3::new(4.0, 5.0, 6.0));
}

#[test]
fn rostopic_echo_layout_in_nanoseconds() {
    let text = "%time,field.header.seq,field.header.stamp,field.header.frame_id,field.wrench.force.x,\
                field.wrench.force.y,field.wrench.force.z,field.wrench.torque.x,field.wrench.torque.y,field.wrench.torque.z\n\
                1700000000000000000,0,1700000000000000000,ft,1,2,3,0.1,0.2,0.3\n\
                1700000000001000000,1,1700000000001000000,ft,1,2,3,0.1,0.2,0.3\n";
    let s = read_ok(text);
    assert_eq!(s.len(), 2);
    assert!((s[0].time_secs - 1.7e9).abs() < 1e-6);
    assert!((s[1].time_secs - s[0].time_secs - 1e-3).abs() < 1e-6);
    assert_eq!(s[1].wrench.torque.z, 0.3);
}

#[test]
fn units_are_converted_to_si() {
    let options = CsvOptions {
        torque_unit: TorqueUnit::NewtonMillimetre,
        force_unit: ForceUnit::Millinewton,
        rate_hz: None,
        ..CsvOptions::default()
    };
    let (s, _) = read("t,fx,fy,fz,tx,ty,tz\n0,1000,0,0,500,0,0\n", &options).unwrap();
    assert!((s[0].wrench.force.x - 1.0).abs() < 1e-15);
    assert!((s[0].wrench.torque.x - 0.5).abs() < 1e-15);
}

#[test]
fn rate_gives_times_when_there_is_no_time_column() {
    let options = CsvOptions {
        rate_hz: Some(500.0),
        ..CsvOptions::default()
    };
    let (s, w) = read("fx,fy,fz,tx,ty,tz\n1,0,0,0,0,0\n2,0,0,0,0,0\n3,0,0,0,0,0\n", &options).unwrap();
    assert_eq!(
        s.iter().map(|s| s.time_secs).collect::<Vec<_>>(),
        vec![0.0, 0.002, 0.004]
    );
    assert!(w.is_empty());
    // With a time column, the column wins and --rate is reported as ignored.
    let (s, w) = read("t,fx,fy,fz,tx,ty,tz\n7,1,0,0,0,0,0\n", &options).unwrap();
    assert_eq!(s[0].time_secs, 7.0);
    assert_eq!(w.len(), 1, "{w:?}");
}

#[test]
fn orientation_is_normalised_world_from_sensor() {
    // 90 degrees about z, written with a 1 % scale error.
    let h = std::f64::consts::FRAC_1_SQRT_2 * 1.01;
    let text = format!("t,fx,fy,fz,tx,ty,tz,qw,qx,qy,qz\n0,1,0,0,0,0,0,{h},0,0,{h}\n");
    let s = read_ok(&text);
    let q = s[0].world_from_sensor.expect("orientation columns present");
    let rotated = q * nalgebra::Vector3::x();
    assert!((rotated - nalgebra::Vector3::y()).norm() < 1e-12, "{rotated}");
}

fn assert_place(err: &LogError, line: Option<u64>, column: Option<&str>) {
    let place = err.place();
    assert_eq!(place.path, "log.csv", "{err}");
    assert_eq!(place.line, line, "{err}");
    assert_eq!(place.column.as_ref().map(|c| c.name.as_str()), column, "{err}");
    let msg = err.to_string();
    assert!(!msg.contains('\n'), "one line: {msg}");
    assert!(msg.contains(';'), "a fix follows the problem: {msg}");
}

#[test]
fn empty_and_comment_only_files() {
    for text in ["", "\n\n", "# only a comment\n\n# another\n"] {
        let err = read_err(text);
        assert!(matches!(err, LogError::Empty { .. }), "{err}");
        assert_place(&err, None, None);
    }
}

#[test]
fn header_only() {
    let err = read_err("# c\nt,fx,fy,fz,tx,ty,tz\n\n# c\n");
    assert!(matches!(err, LogError::NoData { .. }), "{err}");
    assert_place(&err, Some(2), None);
}

#[test]
fn missing_columns_name_what_was_found() {
    let err = read_err("time,fx,fy,fz,tx,ty\n0,1,2,3,4,5\n");
    assert!(matches!(err, LogError::MissingColumns { .. }), "{err}");
    assert_place(&err, Some(1), None);
    let msg = err.to_string();
    assert!(
        msg.contains("torque z") && msg.contains("found columns [time, fx, fy, fz, tx, ty]"),
        "{msg}"
    );
    let err = read_err("fx,fy,fz,tx,ty,tz\n1,2,3,4,5,6\n");
    assert!(err.to_string().contains("--rate"), "{err}");
}

#[test]
fn headerless_data_is_recognised() {
    let err = read_err("0,1,2,3,4,5,6\n");
    assert!(matches!(err, LogError::HeaderIsData { .. }), "{err}");
    assert_place(&err, Some(1), None);
}

#[test]
fn non_numeric_field_names_line_and_column() {
    let err = read_err(&format!("t,fx,fy,fz,tx,ty,tz\n{}0.1,1,2,abc,4,5,6\n", rows(3)));
    assert!(matches!(err, LogError::NotNumeric { .. }), "{err}");
    assert_place(&err, Some(5), Some("fz"));
    assert_eq!(err.place().column.as_ref().map(|c| c.index), Some(4));
    assert!(err.to_string().contains("\"abc\""), "{err}");
}

#[test]
fn short_row() {
    let err = read_err("t,fx,fy,fz,tx,ty,tz\n0,1,2,3,4,5,6\n0.1,1,2,3\n");
    assert!(
        matches!(
            err,
            LogError::ShortRow {
                got: 4,
                expected: 7,
                ..
            }
        ),
        "{err}"
    );
    assert_place(&err, Some(3), None);
}

#[test]
fn time_going_backwards_or_repeating() {
    let err = read_err("t,fx,fy,fz,tx,ty,tz\n0.0,1,2,3,4,5,6\n0.2,1,2,3,4,5,6\n0.1,1,2,3,4,5,6\n");
    assert!(
        matches!(err, LogError::TimeNotIncreasing { how: "is before", .. }),
        "{err}"
    );
    assert_place(&err, Some(4), Some("t"));
    let err = read_err("t,fx,fy,fz,tx,ty,tz\n0.0,1,2,3,4,5,6\n0.0,1,2,3,4,5,6\n");
    assert!(
        matches!(err, LogError::TimeNotIncreasing { how: "repeats", .. }),
        "{err}"
    );
    assert_place(&err, Some(3), Some("t"));
}

#[test]
fn invalid_utf8() {
    let mut bytes = b"t,fx,fy,fz,tx,ty,tz,note\n0,1,2,3,4,5,6,ok\n0.1,1,2,3,4,5,6,".to_vec();
    bytes.extend_from_slice(&[0xff, 0xfe, b'\n']);
    let mut reader = CsvLogReader::from_reader("log.csv", bytes.as_slice(), &CsvOptions::default()).unwrap();
    assert!(reader.next().unwrap().is_ok());
    let err = reader.next().unwrap().unwrap_err();
    assert!(matches!(err, LogError::NotUtf8 { .. }), "{err}");
    assert_place(&err, Some(3), Some("note"));
    assert!(reader.next().is_none(), "the reader stops after an error");

    let err =
        CsvLogReader::from_reader("log.csv", &[0x80u8, 0x81, b',', b'\n'][..], &CsvOptions::default()).unwrap_err();
    assert!(matches!(err, LogError::NotUtf8 { .. }), "{err}");
}

#[test]
fn absurd_magnitude_points_at_the_unit_flags() {
    let err = read_err("t,fx,fy,fz,tx,ty,tz\n0,1,2,3e7,4,5,6\n");
    assert!(
        matches!(err, LogError::AbsurdMagnitude { quantity: "force", .. }),
        "{err}"
    );
    assert_place(&err, Some(2), Some("fz"));
    assert!(err.to_string().contains("--force-unit"), "{err}");
    let err = read_err("t,fx,fy,fz,tx,ty,tz\n0,1,2,3,4,5,-6e9\n");
    assert!(
        matches!(err, LogError::AbsurdMagnitude { quantity: "torque", .. }),
        "{err}"
    );
}

#[test]
fn zero_or_far_from_unit_quaternion() {
    for q in ["0,0,0,0", "2,0,0,0", "0.5,0.5,0,0"] {
        let err = read_err(&format!("t,fx,fy,fz,tx,ty,tz,qw,qx,qy,qz\n0,1,2,3,4,5,6,{q}\n"));
        assert!(matches!(err, LogError::BadQuaternion { .. }), "{q}: {err}");
        assert_place(&err, Some(2), Some("qw"));
    }
}

#[test]
fn a_few_missing_values_are_skipped_with_a_warning() {
    let mut text = String::from("t,fx,fy,fz,tx,ty,tz\n");
    text.push_str(&rows(100));
    text.push_str("0.2,NaN,0,-5,0.5,0,0\n0.3,1,inf,-5,0.5,0,0\n0.4,1,0,,0.5,0,0\n0.5,1,0,-5,0.5,0,0\n");
    let (s, w) = read(&text, &CsvOptions::default()).unwrap();
    assert_eq!(s.len(), 101);
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(
        w[0].contains("skipped 3 of 104 rows") && w[0].contains("line 102"),
        "{w:?}"
    );
}

#[test]
fn many_missing_values_are_an_error() {
    let mut text = String::from("t,fx,fy,fz,tx,ty,tz\n");
    text.push_str(&rows(10));
    text.push_str("0.2,NaN,0,-5,0.5,0,0\n");
    let err = read_err(&text);
    assert!(
        matches!(
            err,
            LogError::TooManyBadRows {
                skipped: 1,
                rows: 11,
                ..
            }
        ),
        "{err}"
    );
    let err = read_err("t,fx,fy,fz,tx,ty,tz\n0,nan,nan,nan,nan,nan,nan\n");
    assert!(matches!(err, LogError::TooManyBadRows { .. }), "{err}");
}

#[test]
fn bad_rate_is_refused() {
    for rate in [0.0, -5.0, f64::NAN] {
        let options = CsvOptions {
            rate_hz: Some(rate),
            ..CsvOptions::default()
        };
        assert!(matches!(
            read("fx,fy,fz,tx,ty,tz\n1,2,3,4,5,6\n", &options),
            Err(LogError::BadOption { .. })
        ));
    }
}

#[test]
fn missing_file_and_directory() {
    let err = CsvLogReader::open("/nonexistent/dir/log.csv", &CsvOptions::default()).unwrap_err();
    assert!(matches!(err, LogError::Open { .. }), "{err}");
    assert!(err.to_string().contains("/nonexistent/dir/log.csv"), "{err}");
    let dir = tempfile::tempdir().unwrap();
    let err = CsvLogReader::open(dir.path(), &CsvOptions::default()).unwrap_err();
    assert!(matches!(err, LogError::Open { .. }), "{err}");
}

#[test]
fn stats_count_rows_samples_and_bytes() {
    let text = format!("t,fx,fy,fz,tx,ty,tz\n{}", rows(50));
    let mut reader = CsvLogReader::from_reader("log.csv", text.as_bytes(), &CsvOptions::default()).unwrap();
    assert_eq!(reader.by_ref().count(), 50);
    let stats = reader.stats();
    assert_eq!((stats.rows, stats.samples, stats.skipped), (50, 50, 0));
    assert_eq!(stats.bytes, text.len() as u64);
}

/// Found by cargo-fuzz: nanosecond stamps 1 ns apart at the 2023 epoch map
/// to the same f64 seconds; they are reported as repeated, never returned
/// as samples whose time does not increase.
#[test]
fn nanosecond_stamps_closer_than_f64_resolution() {
    let text =
        "%time,fx,fy,fz,tx,ty,tz\n1700000000001000000,1,2,3,0.1,0.2,0.3\n1700000000001000001,1,2,3,0.1,0.2,0.3\n";
    let err = read_err(text);
    assert!(
        matches!(err, LogError::TimeNotIncreasing { how: "repeats", .. }),
        "{err}"
    );
    assert_place(&err, Some(3), Some("%time"));
}

#[test]
fn byte_order_mark_and_padded_names() {
    let s = read_ok("\u{feff}t , fx, fy ,fz,tx,ty,tz\r\n0, 1 ,2,3,4,5,6\r\n");
    assert_eq!(s.len(), 1);
    assert_eq!(s[0].wrench.force.x, 1.0);
}

// --- logs as people have them (issue 10) ---

fn options() -> CsvOptions {
    CsvOptions::default()
}

fn names(list: &str) -> Option<Vec<String>> {
    Some(list.split(',').map(str::to_owned).collect())
}

#[test]
fn semicolon_and_tab_separated_logs_are_detected() {
    let text = rows(20);
    for d in [";", "\t"] {
        let s = format!("t{d}fx{d}fy{d}fz{d}tx{d}ty{d}tz\n{}", text.replace(',', d));
        let mut reader = CsvLogReader::from_reader("log.csv", s.as_bytes(), &options()).unwrap();
        assert_eq!(reader.delimiter(), d.as_bytes()[0]);
        let samples: Vec<Sample> = reader.by_ref().collect::<Result<_, _>>().unwrap();
        assert_eq!(samples.len(), 20);
        assert_eq!(samples[19].wrench.force.x, (19 % 7) as f64);
    }
    // Given explicitly, the delimiter is not detected: `|` is read as given.
    let s = format!("t|fx|fy|fz|tx|ty|tz\n{}", text.replace(',', "|"));
    let o = CsvOptions {
        delimiter: Some(b'|'),
        ..options()
    };
    assert_eq!(read(&s, &o).unwrap().0.len(), 20);
    let o = CsvOptions {
        delimiter: Some(b'x'),
        ..options()
    };
    let err = read(&s, &o).unwrap_err().to_string();
    assert!(err.contains("--delimiter"), "{err}");
}

#[test]
fn headerless_files_take_columns() {
    let o = CsvOptions {
        columns: names("t,fx,fy,fz,tx,ty,tz"),
        ..options()
    };
    let (s, _) = read(&rows(5), &o).unwrap();
    assert_eq!(s.len(), 5, "the first line is data");
    assert_eq!(s[1].time_secs, 0.001);
    // Unknown names are skipped; a `;` file with --columns is detected too.
    let o = CsvOptions {
        columns: names("time,note,fx,fy,fz,tx,ty,tz"),
        ..options()
    };
    let (s, _) = read("# c\n0.5;a;1;2;3;4;5;6\n0.6;b;1;2;3;4;5;6\n", &o).unwrap();
    assert_eq!(s.len(), 2);
    assert_eq!(s[0].wrench.torque.z, 6.0);
    // A file that has a header after all.
    let o = CsvOptions {
        columns: names("t,fx,fy,fz,tx,ty,tz"),
        ..options()
    };
    let err = read(&format!("t,fx,fy,fz,tx,ty,tz\n{}", rows(3)), &o)
        .unwrap_err()
        .to_string();
    assert!(err.starts_with("log.csv:1: this line looks like a header"), "{err}");
    assert!(err.contains("drop --columns"), "{err}");
    // Without --columns, a headerless file says how to name its columns.
    let err = read_err(&rows(3)).to_string();
    assert!(err.contains("--columns t,fx,fy,fz,tx,ty,tz"), "{err}");
}

#[test]
fn ros2_topic_echo_csv_is_recognised() {
    // `ros2 topic echo --csv /ft`: sec, nanosec, frame_id, force, torque; no header.
    let text = "1700000000,999000000,ft_sensor,1,2,3,0.1,0.2,0.3\n1700000001,0,ft_sensor,1,2,3,0.1,0.2,0.3\n\
                1700000001,1000000,ft_sensor,1,2,3,0.1,0.2,0.3\n";
    let mut reader = CsvLogReader::from_reader("echo.csv", text.as_bytes(), &options()).unwrap();
    assert_eq!(reader.header_source(), &ftloc_io::csv_log::HeaderSource::Ros2Echo);
    let s: Vec<Sample> = reader.by_ref().collect::<Result<_, _>>().unwrap();
    assert_eq!(s.len(), 3, "the first line is data");
    assert!((s[1].time_secs - s[0].time_secs - 1e-3).abs() < 1e-6);
    assert!((s[2].time_secs - s[1].time_secs - 1e-3).abs() < 1e-6);
    assert_eq!(s[0].wrench.torque.z, 0.3);
    assert_eq!(reader.time_column().as_deref(), Some("sec,nanosec"));
}

#[test]
fn sec_nanosec_pair_with_a_header() {
    let text = "header.stamp.sec,header.stamp.nanosec,header.frame_id,wrench.force.x,wrench.force.y,wrench.force.z,\
                wrench.torque.x,wrench.torque.y,wrench.torque.z\n\
                10,500000000,ft,1,2,3,4,5,6\n10,500001000,ft,1,2,3,4,5,6\n";
    let s = read_ok(text);
    assert_eq!(s.len(), 2);
    assert!((s[0].time_secs - 10.5).abs() < 1e-12);
    assert!((s[1].time_secs - 10.500001).abs() < 1e-9);
    let err = read_err("sec,nanosec,fx,fy,fz,tx,ty,tz\n10,2000000000,1,2,3,4,5,6\n").to_string();
    assert!(
        err.starts_with("log.csv:2, column 2 (nanosec): nanosec 2000000000 is outside"),
        "{err}"
    );
    let err = read_err("sec,nanosec,fx,fy,fz,tx,ty,tz\n10.5,0,1,2,3,4,5,6\n").to_string();
    assert!(err.contains("column 1 (sec): \"10.5\" is not a whole number"), "{err}");
    let err = read_err("sec,nanosec,fx,fy,fz,tx,ty,tz\n10,5,1,2,3,4,5,6\n10,5,1,2,3,4,5,6\n").to_string();
    assert!(err.contains("repeats"), "{err}");
}

#[test]
fn ros1_header_stamp_is_preferred_to_the_receive_time() {
    let head = "%time,field.header.seq,field.header.stamp,field.header.frame_id,field.wrench.force.x,\
                field.wrench.force.y,field.wrench.force.z,field.wrench.torque.x,field.wrench.torque.y,field.wrench.torque.z\n";
    // Received late and in bursts, stamped at 1 kHz.
    let text =
        format!("{head}2000000000,0,1000000000,ft,1,2,3,0.1,0.2,0.3\n2000000500,1,1001000000,ft,1,2,3,0.1,0.2,0.3\n");
    let mut reader = CsvLogReader::from_reader("ros1.csv", text.as_bytes(), &options()).unwrap();
    let s: Vec<Sample> = reader.by_ref().collect::<Result<_, _>>().unwrap();
    assert!((s[0].time_secs - 1.0).abs() < 1e-9);
    assert!((s[1].time_secs - 1.001).abs() < 1e-9);
    assert_eq!(reader.time_column().as_deref(), Some("field.header.stamp"));
    assert!(reader.warnings().is_empty(), "{:?}", reader.warnings());
    // Unstamped messages: the receive time, with a warning.
    let text = format!("{head}2000000000,0,0,ft,1,2,3,0.1,0.2,0.3\n2000000500,1,0,ft,1,2,3,0.1,0.2,0.3\n");
    let (s, w) = read(&text, &options()).unwrap();
    assert!((s[1].time_secs - 2.0000005).abs() < 1e-9);
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(
        w[0].contains("field.header.stamp is 0") && w[0].contains("%time"),
        "{w:?}"
    );
}

#[test]
fn time_units_convert_to_seconds() {
    let ms: String = (0..30).map(|i| format!("{i},1,2,3,4,5,6\n")).collect();
    let text = format!("t,fx,fy,fz,tx,ty,tz\n{ms}");
    // Read as seconds by default: refused, naming the unit it looks like.
    let err = read_err(&text).to_string();
    assert!(
        err.starts_with("log.csv:18, column 1 (t): the time advances by 1 per row"),
        "{err}"
    );
    assert!(err.contains("milliseconds (1000 Hz): pass --time-unit ms"), "{err}");
    for (unit, step) in [
        (ftloc_io::csv_log::TimeUnit::Millisecond, 1e-3),
        (ftloc_io::csv_log::TimeUnit::Second, 1.0),
    ] {
        let o = CsvOptions {
            time_unit: Some(unit),
            ..options()
        };
        let (s, w) = read(&text, &o).unwrap();
        assert_eq!(s.len(), 30);
        assert!((s[29].time_secs - 29.0 * step).abs() < 1e-12, "{unit}");
        assert!(w.is_empty());
    }
    // Epoch nanoseconds as integers keep their precision.
    let ns: String = (0..30)
        .map(|i| format!("{},1,2,3,4,5,6\n", 1_700_000_000_000_000_000i64 + i * 1_000_000))
        .collect();
    let text = format!("timestamp,fx,fy,fz,tx,ty,tz\n{ns}");
    let err = read_err(&text).to_string();
    assert!(err.contains("nanoseconds (1000 Hz): pass --time-unit ns"), "{err}");
    let o = CsvOptions {
        time_unit: Some(ftloc_io::csv_log::TimeUnit::Nanosecond),
        ..options()
    };
    let (s, _) = read(&text, &o).unwrap();
    assert!((s[1].time_secs - s[0].time_secs - 1e-3).abs() < 1e-6);
    // Microseconds at 1 kHz: a step of 1000.
    let us: String = (0..30).map(|i| format!("{},1,2,3,4,5,6\n", i * 1000)).collect();
    let err = read_err(&format!("t,fx,fy,fz,tx,ty,tz\n{us}")).to_string();
    assert!(err.contains("microseconds (1000 Hz)"), "{err}");
    // A short log is not judged; --time-unit with %time is ignored, with a warning.
    assert_eq!(read_ok("t,fx,fy,fz,tx,ty,tz\n0,1,2,3,4,5,6\n1,1,2,3,4,5,6\n").len(), 2);
    let o = CsvOptions {
        time_unit: Some(ftloc_io::csv_log::TimeUnit::Millisecond),
        ..options()
    };
    let (_, w) = read("%time,fx,fy,fz,tx,ty,tz\n1000,1,2,3,4,5,6\n", &o).unwrap();
    assert!(w[0].contains("the time unit ms is ignored"), "{w:?}");
    // The library names no flag: the CLI adds its own.
    assert!(!w[0].contains("--"), "{w:?}");
}

#[test]
fn a_last_line_cut_short_is_dropped_with_a_warning() {
    let text = format!("t,fx,fy,fz,tx,ty,tz\n{}0.020,1,0,-5,0.", rows(20));
    let (s, w) = read(&text, &options()).unwrap();
    assert_eq!(s.len(), 20);
    assert_eq!(w.len(), 1, "{w:?}");
    assert!(w[0].starts_with("log.csv:22: the last line is incomplete"), "{w:?}");
    assert!(w[0].contains("5 of 7 fields"), "{w:?}");
    let text = format!("t,fx,fy,fz,tx,ty,tz\n{}0.020,1,0,-5,0.5,0,1e", rows(20));
    let (s, w) = read(&text, &options()).unwrap();
    assert_eq!(s.len(), 20);
    assert!(w[0].contains("a broken number"), "{w:?}");
    // A complete last line without a line break is a row like any other,
    // and a short row before the end is still an error.
    let text = format!("t,fx,fy,fz,tx,ty,tz\n{}0.020,1,0,-5,0.5,0,0", rows(20));
    assert_eq!(read_ok(&text).len(), 21);
    let text = format!("t,fx,fy,fz,tx,ty,tz\n0.0,1,0\n{}", rows(20));
    assert!(matches!(read_err(&text), LogError::ShortRow { .. }));
}

#[test]
fn gzip_and_zstd_logs_are_read_transparently() {
    use std::io::Write as _;
    // Several zstd blocks (128 KiB each), so that a cut stream still decodes some.
    let text = format!("t,fx,fy,fz,tx,ty,tz\n{}", rows(30_000));
    let plain = read_ok(&text);
    let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
    gz.write_all(text.as_bytes()).unwrap();
    let gz = gz.finish().unwrap();
    let zst = zstd::encode_all(text.as_bytes(), 3).unwrap();
    for (bytes, name) in [(&gz, "gzip"), (&zst, "zstd")] {
        let mut reader = CsvLogReader::from_reader("log.csv.x", bytes.as_slice(), &options()).unwrap();
        assert_eq!(reader.compression(), Some(name));
        let s: Vec<Sample> = reader.by_ref().collect::<Result<_, _>>().unwrap();
        assert_eq!(s, plain);
        // Cut in the middle (a crash while writing): the complete rows, and a warning.
        let cut = &bytes[..bytes.len() * 2 / 3];
        let mut reader = CsvLogReader::from_reader("log.csv.x", cut, &options()).unwrap();
        let s: Vec<Sample> = reader.by_ref().collect::<Result<_, _>>().unwrap();
        assert!(!s.is_empty() && s.len() < plain.len(), "{name}: {}", s.len());
        assert_eq!(s[..], plain[..s.len()]);
        let w: Vec<String> = reader.warnings().iter().map(ToString::to_string).collect();
        let w = w.join("\n");
        assert!(
            w.contains(&format!("the {name} data ends early")) || w.contains(&format!("the {name} data is corrupt")),
            "{w}"
        );
    }
    // Only the start of a stream: an error, not an empty log.
    let err = CsvLogReader::from_reader("log.csv.gz", &gz[..12], &options()).unwrap_err();
    assert!(matches!(err, LogError::Read { .. }), "{err}");
}
