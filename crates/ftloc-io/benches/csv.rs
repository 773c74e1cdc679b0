//! CSV wrench log reading throughput (MB/s and samples/s) on a generated
//! one-hour 1 kHz log (3.6 M rows, about 240 MB, written to a temporary
//! file once). Goal: at least 100 MB/s. `_read_ahead`: the same samples
//! parsed on the reader's own thread ([`ReadAhead`]) and taken on this one.
//!
//! `cargo bench -p ftloc-io --bench csv`; set `FTLOC_BENCH_CSV_SECS` to
//! another log length (s) for a quicker run.

use std::hint::black_box;
use std::io::{BufWriter, Write};
use std::path::Path;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use ftloc_io::csv_log::{CsvLogReader, CsvOptions};
use ftloc_io::read_ahead::ReadAhead;

/// Writes a `secs`-long 1 kHz log in the sim's style (6 significant
/// decimals, noise-like digits); returns (bytes, rows).
fn write_log(path: &Path, secs: u64, orientation: bool) -> (u64, u64) {
    let file = std::fs::File::create(path).unwrap();
    let mut out = BufWriter::with_capacity(1 << 20, file);
    writeln!(out, "# ftloc bench log, 1 kHz").unwrap();
    write!(out, "t,fx,fy,fz,tx,ty,tz").unwrap();
    writeln!(out, "{}", if orientation { ",qw,qx,qy,qz" } else { "" }).unwrap();
    let mut x: u64 = 0x2545_f491_4f6c_dd1d;
    let mut noise = move || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x >> 11) as f64 / (1u64 << 53) as f64 - 0.5
    };
    let rows = secs * 1000;
    for i in 0..rows {
        let t = i as f64 * 1e-3;
        write!(
            out,
            "{t:.3},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6}",
            -0.45 + 0.1 * noise(),
            -1.22 + 0.1 * noise(),
            -0.91 + 5.0 * noise(),
            -0.063 + 0.002 * noise(),
            -0.031 + 0.002 * noise(),
            0.032 + 0.002 * noise()
        )
        .unwrap();
        if orientation {
            write!(out, ",0.707107,0.707107,0,0").unwrap();
        }
        out.write_all(b"\n").unwrap();
    }
    out.flush().unwrap();
    (std::fs::metadata(path).unwrap().len(), rows)
}

fn read_all(path: &Path) -> u64 {
    let reader = CsvLogReader::open(path, &CsvOptions::default()).unwrap();
    let mut n = 0u64;
    for s in reader {
        black_box(s.unwrap());
        n += 1;
    }
    n
}

/// The same through [`ReadAhead`]: parsed on the reader's thread, taken
/// on this one.
fn read_ahead_all(path: &Path) -> u64 {
    let reader = CsvLogReader::open(path, &CsvOptions::default()).unwrap();
    let ahead = ReadAhead::spawn(reader, CsvLogReader::line)
        .map_err(|(e, _)| e)
        .unwrap();
    let mut n = 0u64;
    for s in ahead {
        black_box(s.unwrap());
        n += 1;
    }
    n
}

fn bench(c: &mut Criterion) {
    let secs: u64 = std::env::var("FTLOC_BENCH_CSV_SECS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3600);
    let dir = tempfile::tempdir().unwrap();
    let mut group = c.benchmark_group("csv_read");
    group.sample_size(10);
    for (name, orientation) in [("wrench_1khz", false), ("wrench_orientation_1khz", true)] {
        let path = dir.path().join(format!("{name}.csv"));
        let (bytes, rows) = write_log(&path, secs, orientation);
        eprintln!("{name}: {secs} s log, {rows} rows, {:.1} MB", bytes as f64 / 1e6);
        group.throughput(Throughput::Bytes(bytes));
        group.bench_function(format!("{name}_{secs}s_bytes"), |b| {
            b.iter(|| assert_eq!(read_all(&path), rows))
        });
        group.throughput(Throughput::Elements(rows));
        group.bench_function(format!("{name}_{secs}s_samples"), |b| {
            b.iter(|| assert_eq!(read_all(&path), rows))
        });
        group.bench_function(format!("{name}_{secs}s_read_ahead"), |b| {
            b.iter(|| assert_eq!(read_ahead_all(&path), rows))
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
