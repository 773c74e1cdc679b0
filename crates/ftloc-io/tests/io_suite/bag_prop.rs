//! Property tests over arbitrary bytes: the CDR decoders and the MCAP path
//! return errors on garbage, never panic, and round-trip what they encode.

use crate::bag_support;

use std::path::Path;
use std::sync::OnceLock;

use ftloc_io::bag::cdr::{ByteOrder, CdrWriter, Encapsulation};
use ftloc_io::bag::msgs::{Header, OrientationStamped, Time, WrenchStamped};
use ftloc_io::bag::{self, BagOptions, write_contacts_mcap};
use proptest::prelude::*;

/// Reads the whole bag; any outcome but a panic is fine here.
fn read_everything(path: &Path) -> Result<usize, bag::BagError> {
    let _ = bag::list_topics(path);
    let options = BagOptions {
        orientation_topic: None,
        ..BagOptions::default()
    };
    let mut n = 0;
    for s in bag::open(path, &options)? {
        let s = s?;
        assert!(
            s.wrench
                .force
                .iter()
                .chain(s.wrench.torque.iter())
                .all(|v| v.is_finite())
        );
        assert!(s.time_secs.is_finite());
        n += 1;
    }
    Ok(n)
}

/// A valid MCAP (ftloc's writer: zstd chunks with CRCs) of 400 samples.
fn valid_mcap() -> &'static [u8] {
    static BYTES: OnceLock<Vec<u8>> = OnceLock::new();
    BYTES.get_or_init(|| {
        let dir = bag_support::temp_dir();
        let path = dir.path().join("v.mcap");
        let samples = bag_support::press_log(400, 1000.0, 3);
        write_contacts_mcap(&path, &samples, &[], "s").unwrap();
        std::fs::read(&path).unwrap()
    })
}

/// A valid MCAP with uncompressed chunks and no chunk CRCs (as rosbags
/// writes), written with the `mcap` crate directly: 300 wrenches.
fn valid_plain_mcap() -> &'static [u8] {
    static BYTES: OnceLock<Vec<u8>> = OnceLock::new();
    BYTES.get_or_init(|| {
        let mut cursor = std::io::Cursor::new(Vec::new());
        let mut w = mcap::WriteOptions::new()
            .compression(None)
            .calculate_chunk_crcs(false)
            .chunk_size(Some(4096))
            .create(&mut cursor)
            .unwrap();
        let schema = w.add_schema("geometry_msgs/msg/WrenchStamped", "ros2msg", b"").unwrap();
        let channel = w.add_channel(schema, "/w", "cdr", &Default::default()).unwrap();
        for (k, s) in bag_support::press_log(300, 1000.0, 4).iter().enumerate() {
            let msg = WrenchStamped {
                header: Header {
                    stamp: Time::from_secs(s.time_secs).unwrap(),
                    frame_id: "ft",
                },
                force: s.wrench.force.into(),
                torque: s.wrench.torque.into(),
            };
            let header = mcap::records::MessageHeader {
                channel_id: channel,
                sequence: k as u32,
                log_time: k as u64,
                publish_time: k as u64,
            };
            w.write_to_known_channel(&header, &msg.encode(CdrWriter::new(Encapsulation::CDR_LE)))
                .unwrap();
        }
        w.finish().unwrap();
        drop(w);
        cursor.into_inner()
    })
}

fn encapsulation(id: u8) -> Encapsulation {
    Encapsulation::from_id([0x0000, 0x0001, 0x0006, 0x0007][id as usize % 4]).unwrap()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    #[test]
    fn cdr_decoders_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..200)) {
        let _ = WrenchStamped::decode(&bytes);
        let _ = OrientationStamped::decode_pose_stamped(&bytes);
        let _ = OrientationStamped::decode_imu(&bytes);
    }

    #[test]
    fn cdr_decoders_never_panic_behind_a_valid_header(
        id in 0u8..4,
        body in proptest::collection::vec(any::<u8>(), 0..200),
    ) {
        let mut bytes = encapsulation(id).id().to_be_bytes().to_vec();
        bytes.extend_from_slice(&[0, 0]);
        bytes.extend_from_slice(&body);
        let _ = WrenchStamped::decode(&bytes);
        let _ = OrientationStamped::decode_pose_stamped(&bytes);
        let _ = OrientationStamped::decode_imu(&bytes);
    }

    #[test]
    fn wrench_stamped_round_trips(
        id in 0u8..4,
        sec in any::<i32>(),
        nanosec in any::<u32>(),
        frame in "[a-z_/]{0,20}",
        values in proptest::array::uniform6(any::<f64>()),
        cut in any::<prop::sample::Index>(),
    ) {
        let enc = encapsulation(id);
        let msg = WrenchStamped {
            header: Header { stamp: Time { sec, nanosec }, frame_id: &frame },
            force: [values[0], values[1], values[2]],
            torque: [values[3], values[4], values[5]],
        };
        let bytes = msg.encode(CdrWriter::new(enc));
        let back = WrenchStamped::decode(&bytes).unwrap();
        prop_assert_eq!(back.header, msg.header);
        for (a, b) in back.force.iter().chain(&back.torque).zip(msg.force.iter().chain(&msg.torque)) {
            prop_assert_eq!(a.to_bits(), b.to_bits());
        }
        // Byte order really is the one asked for.
        let sec_bytes = &bytes[4..8];
        match enc.byte_order {
            ByteOrder::Little => prop_assert_eq!(sec_bytes, &sec.to_le_bytes()[..]),
            ByteOrder::Big => prop_assert_eq!(sec_bytes, &sec.to_be_bytes()[..]),
        }
        // Every strict prefix is an error.
        let n = cut.index(bytes.len());
        prop_assert!(WrenchStamped::decode(&bytes[..n]).is_err());
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_bytes_as_an_mcap_file_are_errors(
        body in proptest::collection::vec(any::<u8>(), 0..2000),
        with_magic in any::<bool>(),
    ) {
        let dir = bag_support::temp_dir();
        let path = dir.path().join("x.mcap");
        let mut bytes = if with_magic { b"\x89MCAP0\r\n".to_vec() } else { Vec::new() };
        bytes.extend_from_slice(&body);
        std::fs::write(&path, &bytes).unwrap();
        prop_assert!(read_everything(&path).is_err());
    }

    #[test]
    fn mutated_mcap_files_never_panic(
        plain in any::<bool>(),
        flips in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..12),
        cut in proptest::option::of(any::<prop::sample::Index>()),
    ) {
        let mut bytes = if plain { valid_plain_mcap() } else { valid_mcap() }.to_vec();
        for (at, v) in &flips {
            let i = at.index(bytes.len());
            bytes[i] = *v;
        }
        if let Some(cut) = cut {
            bytes.truncate(cut.index(bytes.len()));
        }
        let dir = bag_support::temp_dir();
        let path = dir.path().join("m.mcap");
        std::fs::write(&path, &bytes).unwrap();
        if let Ok(n) = read_everything(&path) {
            prop_assert!(n <= 400);
        }
    }
}

#[test]
fn the_valid_mcap_reads() {
    let dir = bag_support::temp_dir();
    let path = dir.path().join("ok.mcap");
    std::fs::write(&path, valid_mcap()).unwrap();
    assert_eq!(read_everything(&path).unwrap(), 400);
    std::fs::write(&path, valid_plain_mcap()).unwrap();
    assert_eq!(read_everything(&path).unwrap(), 300);
}
