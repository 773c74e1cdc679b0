//! Bad bags: truncated, corrupt, mistyped, undecodable, empty. Every one is
//! a `BagError` with a reason, never a panic and never a silent success.

use crate::bag_support;

use std::fs;
use std::path::Path;

use bag_support::{db3_in, make_bag, mcap_in, press_log, write_csv};
use ftloc_io::bag::{self, BagError, BagOptions};

const N: usize = 300;

/// Opens and reads the whole bag: `Ok(count)` or the first error.
fn read(path: &Path) -> Result<usize, BagError> {
    let mut n = 0;
    for sample in bag::open(path, &BagOptions::default())? {
        sample?;
        n += 1;
    }
    Ok(n)
}

fn bags(dir: &Path) -> (std::path::PathBuf, std::path::PathBuf, std::path::PathBuf) {
    let csv = dir.join("log.csv");
    write_csv(&csv, &press_log(N, 1000.0, 5), false);
    let plain = dir.join("plain");
    let zstd = dir.join("zstd");
    let sqlite = dir.join("sqlite");
    make_bag(&csv, &plain, &["--storage", "mcap"]);
    make_bag(&csv, &zstd, &["--storage", "mcap", "--compression", "zstd"]);
    make_bag(&csv, &sqlite, &["--storage", "sqlite3"]);
    (plain, zstd, sqlite)
}

#[test]
fn truncated_mcap_files_are_errors() {
    let dir = bag_support::temp_dir();
    let (plain, zstd, _) = bags(dir.path());
    for folder in [plain, zstd] {
        let file = mcap_in(&folder);
        let bytes = fs::read(&file).unwrap();
        assert_eq!(read(&file).unwrap(), N);
        let cut_file = dir.path().join("cut.mcap");
        // Every cut of the first and last 64 bytes, and 40 cuts in between.
        let len = bytes.len();
        let mut cuts: Vec<usize> = (0..64.min(len)).chain(len.saturating_sub(64)..len).collect();
        cuts.extend((1..40).map(|k| k * len / 40));
        for cut in cuts {
            fs::write(&cut_file, &bytes[..cut]).unwrap();
            match read(&cut_file) {
                Ok(n) => panic!(
                    "{}: cut at {cut} of {len} read {n} samples without error",
                    folder.display()
                ),
                Err(e) => {
                    let text = e.to_string();
                    assert!(text.contains("cut.mcap"), "cut {cut}: {text}");
                    assert!(!text.contains('\n'), "one line: {text}");
                }
            }
        }
    }
}

#[test]
fn corrupt_bytes_never_panic() {
    let dir = bag_support::temp_dir();
    let (plain, zstd, sqlite) = bags(dir.path());
    let mut rng = ftloc_seeded::SplitMix64::new(99);
    for (file, name) in [
        (mcap_in(&plain), "x.mcap"),
        (mcap_in(&zstd), "x.mcap"),
        (db3_in(&sqlite), "x.db3"),
    ] {
        let bytes = fs::read(&file).unwrap();
        let target = dir.path().join(name);
        for _ in 0..60 {
            let mut b = bytes.clone();
            for _ in 0..1 + rng.next_u64() % 8 {
                let i = (rng.next_u64() % b.len() as u64) as usize;
                b[i] ^= 1 << (rng.next_u64() % 8);
            }
            fs::write(&target, &b).unwrap();
            // Flipped bits in raw doubles are not detectable (rosbags writes no CRCs); the
            // rest must be errors. Either way: no panic, and at most the samples there were.
            if let Ok(n) = read(&target) {
                assert!(n <= N);
            }
            let _ = bag::list_topics(&target);
        }
    }
}

#[test]
fn not_bags() {
    let dir = bag_support::temp_dir();
    let d = dir.path();
    fs::write(d.join("empty.mcap"), b"").unwrap();
    fs::write(d.join("garbage.mcap"), b"this is not an mcap file at all").unwrap();
    fs::write(d.join("garbage.db3"), b"SQLite format 3\0 but then nonsense").unwrap();
    fs::write(d.join("empty.db3"), b"").unwrap();
    fs::write(d.join("log.txt"), b"t,fx\n").unwrap();
    for name in [
        "empty.mcap",
        "garbage.mcap",
        "garbage.db3",
        "empty.db3",
        "log.txt",
        "missing.mcap",
    ] {
        let err = read(&d.join(name)).expect_err(name);
        assert!(err.to_string().contains(name), "{name}: {err}");
    }
    // A folder without metadata.yaml, and metadata that is wrong.
    assert!(matches!(read(d), Err(BagError::NotABag { .. })));
    let bagdir = d.join("bag");
    fs::create_dir(&bagdir).unwrap();
    for (yaml, expect) in [
        ("key: [unclosed", "not valid YAML"),
        ("foo: 1\n", "no rosbag2_bagfile_information"),
        (
            "rosbag2_bagfile_information:\n  storage_identifier: mcap\n  relative_file_paths: [gone.mcap]\n",
            "gone.mcap which does not exist",
        ),
        (
            "rosbag2_bagfile_information:\n  storage_identifier: rosbag_v1\n  relative_file_paths: [x.bag]\n",
            "storage \"rosbag_v1\" is not supported",
        ),
    ] {
        fs::write(bagdir.join("metadata.yaml"), yaml).unwrap();
        let err = read(&bagdir).expect_err(yaml);
        assert!(err.to_string().contains(expect), "{yaml:?}: {err}");
        assert!(err.to_string().contains("metadata.yaml"), "{err}");
    }
}

#[test]
fn empty_topic_is_an_error() {
    let dir = bag_support::temp_dir();
    let csv = dir.path().join("empty.csv");
    write_csv(&csv, &[], false);
    for storage in ["mcap", "sqlite3"] {
        let out = dir.path().join(format!("empty_{storage}"));
        make_bag(&csv, &out, &["--storage", storage]);
        let err = read(&out).expect_err(storage);
        assert!(matches!(err, BagError::EmptyTopic { .. }), "{err}");
        assert!(err.to_string().contains("/ft_sensor/wrench has no messages"), "{err}");
    }
    let err = read(&mcap_in(&dir.path().join("empty_mcap"))).expect_err("lone mcap");
    assert!(matches!(err, BagError::EmptyTopic { .. }), "{err}");
}

#[test]
fn undecodable_messages_name_the_message() {
    let dir = bag_support::temp_dir();
    let (_, _, sqlite) = bags(dir.path());
    let db = db3_in(&sqlite);
    let conn = rusqlite::Connection::open(&db).unwrap();
    // Message 4 (0-based, row id 5) cut short; then one with a NaN force.
    conn.execute(
        "UPDATE messages SET data = X'000100000100000002000000' WHERE id = 5",
        [],
    )
    .unwrap();
    drop(conn);
    let err = read(&sqlite).expect_err("short message");
    let text = err.to_string();
    assert!(matches!(err, BagError::Decode { index: 4, .. }), "{text}");
    assert!(text.contains("message 4 on /ft_sensor/wrench"), "{text}");
    assert!(
        text.contains("not a valid geometry_msgs/msg/WrenchStamped: truncated"),
        "{text}"
    );

    let conn = rusqlite::Connection::open(&db).unwrap();
    let mut nan = Vec::from(&b"\x00\x01\x00\x00"[..]);
    nan.extend_from_slice(&1i32.to_le_bytes());
    nan.extend_from_slice(&0u32.to_le_bytes());
    nan.extend_from_slice(&1u32.to_le_bytes());
    nan.extend_from_slice(&[0, 0, 0, 0]); // "" + NUL, padding to 16
    for v in [1.0, f64::NAN, 0.0, 0.0, 0.0, 0.0] {
        nan.extend_from_slice(&f64::to_le_bytes(v));
    }
    conn.execute("UPDATE messages SET data = ?1 WHERE id = 5", [&nan])
        .unwrap();
    // A wrong encapsulation further on is not reached: the NaN comes first.
    conn.execute("UPDATE messages SET data = X'00020000' WHERE id = 9", [])
        .unwrap();
    drop(conn);
    let err = read(&sqlite).expect_err("NaN");
    assert!(err.to_string().contains("wrench.force.y is not finite"), "{err}");
}
