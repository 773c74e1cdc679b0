//! Plain rows ([`RecordReader::read_plain`]) change nothing: a log read with
//! them gives the same samples, errors, warnings and counts as read line by
//! line through the general path, whatever it mixes in (comments, blank
//! lines, CRLF, exponents, spaces, quotes, empty and NaN cells, errors) and
//! however its bytes arrive (a reader handing them over in small pieces
//! leaves lines cut at the read buffer's end).

use std::io::Read;

use proptest::prelude::*;

use super::super::{CsvLogReader, CsvOptions};

/// Hands `bytes` over in pieces of the given sizes (cycled).
struct Pieces<'a> {
    bytes: &'a [u8],
    sizes: Vec<usize>,
    next: usize,
}

impl Read for Pieces<'_> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let size = self.sizes[self.next % self.sizes.len()].max(1);
        self.next += 1;
        let n = size.min(buf.len()).min(self.bytes.len());
        buf[..n].copy_from_slice(&self.bytes[..n]);
        self.bytes = &self.bytes[n..];
        Ok(n)
    }
}

/// Everything a read of the log shows: each item (errors as their
/// message), the counts, the warnings; and how many rows were plain.
fn read(bytes: &[u8], sizes: &[usize], options: &CsvOptions, plain: bool) -> (String, usize) {
    let input = Pieces {
        bytes,
        sizes: sizes.to_vec(),
        next: 0,
    };
    let mut reader = match CsvLogReader::from_reader("log.csv", input, options) {
        Ok(reader) => reader,
        Err(e) => return (format!("header: {e}"), 0),
    };
    reader.plain_allowed &= plain;
    let mut out = String::new();
    let mut plain_rows = 0;
    while let Some(item) = reader.next() {
        plain_rows += usize::from(reader.plain);
        match item {
            Ok(sample) => out.push_str(&format!("{sample:?}\n")),
            Err(e) => out.push_str(&format!("error: {e}\n")),
        }
    }
    out.push_str(&format!("{:?}\n{:?}\n", reader.stats(), reader.warnings()));
    (out, plain_rows)
}

/// One data row of a kind; `t` its time, `k` a number for its values.
fn row(kind: u8, t: f64, k: usize, columns: usize, d: char) -> String {
    let v = |j: usize| format!("{:.6}", ((k * 7 + j * 13) % 97) as f64 * 0.0371 - 1.7);
    let cells = |first: String| {
        let mut cells = vec![first];
        cells.extend((1..columns).map(v));
        cells
    };
    let join = |cells: Vec<String>| cells.join(&d.to_string());
    match kind {
        0..=9 => join(cells(format!("{t:.3}"))),
        10 => join(cells(format!("{t:e}"))),
        11 => {
            let mut c = cells(format!("{t:.3}"));
            c[2] = format!(" {} ", c[2]);
            join(c)
        }
        12 => {
            let mut c = cells(format!("{t:.3}"));
            c[1] = format!("\"{}\"", c[1]);
            join(c)
        }
        13 => {
            let mut c = cells(format!("{t:.3}"));
            c[3] = String::new();
            join(c)
        }
        14 => {
            let mut c = cells(format!("{t:.3}"));
            c[4] = "NaN".into();
            join(c)
        }
        15 => "# a comment, 1,2,3".into(),
        16 => String::new(),
        17 => format!("{}\r", join(cells(format!("{t:.3}")))),
        18 => format!("{}{d}5", join(cells(format!("{t:.3}")))),
        19 => {
            let mut c = cells(format!("{t:.3}"));
            c[1] = "1000000000".into();
            join(c)
        }
        20 => join(cells(format!("{:.3}", t - 5.0))),
        21 => {
            let mut c = cells(format!("{t:.3}"));
            c[5] = "x".into();
            join(c)
        }
        22 => join(cells(format!("{t:.3}"))[..3].to_vec()),
        _ => format!("+{}", join(cells(format!("{t:.3}")))),
    }
}

/// A log: `header` (or none, for `--columns`), then rows of `kinds`.
fn log(header: &str, columns: usize, d: char, kinds: &[u8], final_break: bool) -> Vec<u8> {
    let mut text = String::new();
    if !header.is_empty() {
        text.push_str(&header.replace(',', &d.to_string()));
        text.push('\n');
    }
    let lines: Vec<String> = kinds
        .iter()
        .enumerate()
        .map(|(k, &kind)| row(kind, 0.5 + k as f64 * 0.001, k, columns, d))
        .collect();
    text.push_str(&lines.join("\n"));
    if final_break {
        text.push('\n');
    }
    text.into_bytes()
}

fn same(bytes: &[u8], sizes: &[usize], options: &CsvOptions) -> usize {
    let (with, plain_rows) = read(bytes, sizes, options, true);
    let (without, none) = read(bytes, sizes, options, false);
    assert_eq!(none, 0);
    assert_eq!(with, without, "{}", String::from_utf8_lossy(bytes));
    plain_rows
}

#[test]
fn a_clean_log_is_read_as_plain_rows_with_the_same_samples() {
    let kinds = vec![0u8; 3000];
    let bytes = log("t,fx,fy,fz,tx,ty,tz", 7, ',', &kinds, true);
    // Whole reads, and reads in pieces that cut lines at the buffer's end.
    let plain = same(&bytes, &[1 << 20], &CsvOptions::default());
    // Only the first data row (the buffer is filled by the general path)
    // and those at a buffer's end take the general path.
    assert!(plain >= 2990, "{plain} of 3000 rows plain");
    let plain = same(&bytes, &[4093, 17, 611], &CsvOptions::default());
    assert!(plain > 2000, "{plain} of 3000 rows plain");
}

#[test]
fn errors_in_plain_rows_are_those_of_the_general_path() {
    for (kind, at, problem) in [
        (19u8, 2500usize, "is beyond any force/torque sensor"),
        (20, 10, "time"),
        (21, 1200, "not a number"),
        (22, 2999, "row has 3 fields, the header has 7"),
    ] {
        let mut kinds = vec![0u8; 3000];
        kinds[at] = kind;
        let bytes = log("t,fx,fy,fz,tx,ty,tz", 7, ',', &kinds, true);
        same(&bytes, &[1 << 20], &CsvOptions::default());
        let (text, _) = read(&bytes, &[1 << 20], &CsvOptions::default(), true);
        // The header is line 1.
        let error = text.lines().find(|l| l.starts_with("error")).unwrap_or("no error");
        assert!(error.starts_with(&format!("error: log.csv:{}", at + 2)), "{error}");
        assert!(error.contains(problem), "{error}");
        // The last line without its break, cut short.
        let bytes = log("t,fx,fy,fz,tx,ty,tz", 7, ',', &kinds, false);
        same(&bytes, &[333], &CsvOptions::default());
    }
}

#[test]
fn bytes_beyond_ascii_are_checked_on_the_general_path() {
    let kinds = vec![0u8; 300];
    let text = String::from_utf8(log("t,fx,fy,fz,tx,ty,tz,note", 7, ',', &kinds, true)).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    // A valid UTF-8 note in a column not read: the row is read.
    lines[100].push_str(",caf\u{e9}");
    let mut bytes = lines.join("\n").into_bytes();
    bytes.push(b'\n');
    let (clean, plain) = read(&bytes, &[1 << 20], &CsvOptions::default(), true);
    assert!(!clean.contains("error"), "{clean:.300}");
    assert_eq!(clean.matches("Sample {").count(), 300);
    assert!(plain >= 290, "{plain}");
    // A byte that is not UTF-8 in row 51 (line 52).
    let mut broken = bytes.clone();
    let row_51 = broken
        .iter()
        .enumerate()
        .filter(|(_, b)| **b == b'\n')
        .nth(50)
        .unwrap()
        .0
        + 3;
    broken.insert(row_51, 0xff);
    same(&broken, &[1 << 20], &CsvOptions::default());
    let (text, _) = read(&broken, &[1 << 20], &CsvOptions::default(), true);
    let error = text.lines().find(|l| l.starts_with("error")).unwrap_or("no error");
    assert!(
        error.starts_with("error: log.csv:52") && error.contains("UTF-8"),
        "{error}"
    );
}

#[test]
fn integer_stamps_take_the_general_path_and_read_the_same() {
    // `t_ns` (integer nanoseconds) and a ROS 2 stamp pair: never plain rows.
    for header in ["t_ns,fx,fy,fz,tx,ty,tz", "sec,nanosec,fx,fy,fz,tx,ty,tz"] {
        let text: String = (0..500u64)
            .map(|k| {
                let (sec, nanosec) = (1000 + k / 100, 10_000_000 * (k % 100));
                let time = if header.starts_with("t_ns") {
                    format!("{}", sec * 1_000_000_000 + nanosec)
                } else {
                    format!("{sec},{nanosec}")
                };
                format!("{time},-0.5,1.25,-3.0,0.01,0.02,0.03\n")
            })
            .collect();
        let bytes = format!("{header}\n{text}").into_bytes();
        let (with, plain) = read(&bytes, &[1 << 20], &CsvOptions::default(), true);
        let (without, _) = read(&bytes, &[1 << 20], &CsvOptions::default(), false);
        assert_eq!(plain, 0, "{header}");
        assert_eq!(with, without, "{header}");
        assert_eq!(with.matches("Sample {").count(), 500, "{header}: {with:.300}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn any_mix_of_rows_reads_the_same_with_and_without_plain_rows(
        kinds in proptest::collection::vec(prop_oneof![8 => Just(0u8), 3 => 0u8..24], 1..400),
        layout in 0usize..5,
        delimiter in proptest::sample::select(vec![',', ';', '\t']),
        sizes in proptest::collection::vec(1usize..300, 1..4),
        final_break in any::<bool>(),
    ) {
        let (header, columns, options) = match layout {
            0 => ("t,fx,fy,fz,tx,ty,tz", 7, CsvOptions::default()),
            1 => ("t,fx,fy,fz,tx,ty,tz,qw,qx,qy,qz", 11, CsvOptions::default()),
            2 => ("time,fx,fy,fz,tx,ty,tz,extra", 8, CsvOptions::default()),
            3 => ("", 7, CsvOptions {
                columns: Some(["t", "fx", "fy", "fz", "tx", "ty", "tz"].map(String::from).to_vec()),
                ..CsvOptions::default()
            }),
            _ => ("fx,fy,fz,tx,ty,tz,n", 7, CsvOptions { rate_hz: Some(1000.0), ..CsvOptions::default() }),
        };
        let options = CsvOptions { delimiter: Some(delimiter as u8), ..options };
        let bytes = log(header, columns, delimiter, &kinds, final_break);
        let (with, _) = read(&bytes, &sizes, &options, true);
        let (without, _) = read(&bytes, &sizes, &options, false);
        prop_assert_eq!(with, without);
    }
}
