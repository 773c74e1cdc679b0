//! The indexed PNG of a contact picture, written from its colour numbers
//! in one pass: each row through the palette's renumbering (most frequent
//! colour first), the Paeth filter, and the fast deflate the `png` crate
//! itself uses at `Compression::Fast` (`fdeflate`: fixed codes tuned for
//! filtered images, runs of zeros as back-references). The `png` crate's
//! encoder needs the renumbered picture whole and filters all of it; this
//! writes the same bytes with one 1.2 MB buffer fewer, and renumbers and
//! filters only the blocks of a row that differ from the row above (the
//! others filter to zeros). Measured: benches/RESULTS.md, "Pictures".

use std::cell::RefCell;
use std::io::Write;

/// The PNG file signature.
const SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', b'\r', b'\n', 0x1A, b'\n'];
/// The row filter byte of Paeth.
const PAETH: u8 = 4;
/// Pixels renumbered at a time where they are one colour.
const BLOCK: usize = 32;

thread_local! {
    /// The compressed stream of the last picture (its capacity kept).
    static STREAM: RefCell<Vec<u8>> = const { RefCell::new(Vec::new()) };
}

/// The Paeth predictor of a byte from its left (`a`), upper (`b`) and
/// upper left (`c`) neighbours, without branches (so that a row's loop
/// vectorises).
#[inline(always)]
fn paeth(a: u8, b: u8, c: u8) -> u8 {
    let (a16, b16, c16) = (i16::from(a), i16::from(b), i16::from(c));
    let pa = (b16 - c16).abs();
    let pb = (a16 - c16).abs();
    let pc = (a16 + b16 - 2 * c16).abs();
    let not_a = pa > pb || pa > pc;
    let b_or_c = if pb <= pc { b } else { c };
    if not_a { b_or_c } else { a }
}

/// `row` (one byte a pixel) filtered with Paeth against `prev` into `out`.
fn filter_row(row: &[u8], prev: &[u8], out: &mut [u8]) {
    if row == prev {
        // Each byte predicted by the one above (PNG specification: the
        // predictor picks b when b is exact and a is not nearer).
        out.fill(0);
        return;
    }
    filter_span(row, prev, 0..row.len(), out);
}

/// Bytes `span` of `row` filtered with Paeth against `prev` (the row
/// above) into the same bytes of `out`; left of the row's first byte is
/// zero (PNG specification).
#[inline(always)]
fn filter_span(row: &[u8], prev: &[u8], span: std::ops::Range<usize>, out: &mut [u8]) {
    let (mut from, end) = (span.start, span.end);
    if from >= end {
        return;
    }
    if from == 0 {
        out[0] = row[0].wrapping_sub(paeth(0, prev[0], 0));
        from = 1;
    }
    for ((o, (x, a)), (b, c)) in out[from..end]
        .iter_mut()
        .zip(row[from..end].iter().zip(&row[from - 1..end - 1]))
        .zip(prev[from..end].iter().zip(&prev[from - 1..end - 1]))
    {
        *o = x.wrapping_sub(paeth(*a, *b, *c));
    }
}

/// Row `row` of colour numbers (the row above: `prev`, renumbered:
/// `prev_renumbered`) renumbered through `lut` into `renumbered` and
/// filtered with Paeth into `out`, block by block: a block the same as
/// the one above it, with the same pixel before it, filters to zeros
/// (each byte predicted by the one above) and is renumbered as the one
/// above was, so that only the blocks that differ from the row above are
/// looked up and filtered (most of a picture is the same as the row
/// above: background, shading, vertical lines).
fn filter_ids_row(
    row: &[u8],
    prev: &[u8],
    prev_renumbered: &[u8],
    lut: &[u8; 256],
    renumbered: &mut [u8],
    out: &mut [u8],
) {
    let n = row.len();
    assert!(prev.len() == n && prev_renumbered.len() == n && renumbered.len() == n && out.len() == n);
    let mut start = 0;
    while start < n {
        let end = (start + BLOCK).min(n);
        let same = row[start..end] == prev[start..end] && (start == 0 || row[start - 1] == prev[start - 1]);
        if same {
            out[start..end].fill(0);
            renumbered[start..end].copy_from_slice(&prev_renumbered[start..end]);
        } else {
            for (r, &id) in renumbered[start..end].iter_mut().zip(&row[start..end]) {
                *r = lut[usize::from(id)];
            }
            filter_span(renumbered, prev_renumbered, start..end, out);
        }
        start = end;
    }
}

/// `ids` through `lut` into `out`.
fn renumber_row(ids: &[u8], lut: &[u8; 256], out: &mut [u8]) {
    for (out, block) in out.chunks_mut(BLOCK).zip(ids.chunks(BLOCK)) {
        let first = block[0];
        if block.iter().fold(0, |acc, &i| acc | (i ^ first)) == 0 {
            out.fill(lut[usize::from(first)]);
        } else {
            for (o, &i) in out.iter_mut().zip(block) {
                *o = lut[usize::from(i)];
            }
        }
    }
}

/// One PNG chunk: length, type, data, CRC of type and data.
fn chunk(out: &mut impl Write, kind: &[u8; 4], data: &[u8]) -> std::io::Result<()> {
    let mut crc = crc32fast::Hasher::new();
    crc.update(kind);
    crc.update(data);
    out.write_all(&(data.len() as u32).to_be_bytes())?;
    out.write_all(kind)?;
    out.write_all(data)?;
    out.write_all(&crc.finalize().to_be_bytes())
}

/// Writes an indexed PNG of `width` × `height` pixels, 8 bits each, from
/// colour numbers `ids` (row by row), each number `n` written as
/// `lut[n]`, with `palette` (RGB triples, at most 256; every written
/// number below its length).
///
/// # Errors
/// The output cannot be written.
pub fn write_indexed(
    out: &mut impl Write,
    (width, height): (u32, u32),
    ids: &[u8],
    lut: &[u8; 256],
    palette: &[u8],
) -> std::io::Result<()> {
    let w = width as usize;
    debug_assert_eq!(ids.len(), w * height as usize);
    STREAM.with(|stream| {
        let mut stream = stream.borrow_mut();
        stream.clear();
        let mut deflate = fdeflate::Compressor::new(&mut *stream)?;
        // The row renumbered, the previous one, the filtered one (its
        // filter byte first).
        let mut filtered = vec![0u8; w + 1];
        filtered[0] = PAETH;
        // This row and the one above, renumbered.
        let (mut renumbered, mut prev_renumbered) = (vec![0u8; w], vec![0u8; w]);
        let mut rows = ids.chunks_exact(w.max(1));
        if let Some(first) = rows.next() {
            // The first row against a row of zeros (PNG specification).
            renumber_row(first, lut, &mut prev_renumbered);
            filter_row(&prev_renumbered, &renumbered, &mut filtered[1..]);
            deflate.write_data(&filtered)?;
        }
        for (ids_row, prev) in rows.zip(ids.chunks_exact(w.max(1))) {
            filter_ids_row(
                ids_row,
                prev,
                &prev_renumbered,
                lut,
                &mut renumbered,
                &mut filtered[1..],
            );
            deflate.write_data(&filtered)?;
            std::mem::swap(&mut renumbered, &mut prev_renumbered);
        }
        deflate.finish()?;
        let mut header = Vec::with_capacity(13);
        header.extend_from_slice(&width.to_be_bytes());
        header.extend_from_slice(&height.to_be_bytes());
        // 8 bits, palette, deflate, adaptive filtering, no interlace.
        header.extend_from_slice(&[8, 3, 0, 0, 0]);
        out.write_all(&SIGNATURE)?;
        chunk(out, b"IHDR", &header)?;
        chunk(out, b"PLTE", palette)?;
        chunk(out, b"IDAT", &stream)?;
        chunk(out, b"IEND", &[])
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Paeth predictor as the PNG specification writes it.
    fn paeth_reference(a: u8, b: u8, c: u8) -> u8 {
        let p = i16::from(a) + i16::from(b) - i16::from(c);
        let (pa, pb, pc) = (
            (p - i16::from(a)).abs(),
            (p - i16::from(b)).abs(),
            (p - i16::from(c)).abs(),
        );
        if pa <= pb && pa <= pc {
            a
        } else if pb <= pc {
            b
        } else {
            c
        }
    }

    #[test]
    fn the_predictor_is_the_specifications() {
        for a in (0..=255u8).step_by(3) {
            for b in (0..=255u8).step_by(5) {
                for c in (0..=255u8).step_by(7) {
                    assert_eq!(paeth(a, b, c), paeth_reference(a, b, c), "{a} {b} {c}");
                }
            }
        }
        for (a, b, c) in [(0, 0, 0), (255, 0, 255), (0, 255, 0), (10, 10, 200), (200, 10, 10)] {
            assert_eq!(paeth(a, b, c), paeth_reference(a, b, c));
        }
    }

    #[test]
    fn a_written_picture_decodes_to_its_renumbered_pixels() {
        let (w, h) = (77u32, 41u32);
        // Runs, repeated rows, noise, and every number used.
        // Runs, repeated rows, noise, rows the same as the one above but
        // for the last pixel of each block (the next block the same, its
        // left neighbour not), and every number used.
        let mut ids: Vec<u8> = Vec::new();
        for y in 0..h {
            for x in 0..w {
                let i = y * w + x;
                let v = match y % 5 {
                    0 | 1 => (x / 10) as u8,
                    2 => (i.wrapping_mul(2_654_435_761) >> 24) as u8,
                    3 => (y * 3) as u8,
                    _ => {
                        let above = ids[(i - w) as usize];
                        if x as usize % BLOCK == BLOCK - 1 {
                            above ^ 0x5A
                        } else {
                            above
                        }
                    }
                };
                ids.push(v);
            }
        }
        let mut lut = [0u8; 256];
        for (i, l) in lut.iter_mut().enumerate() {
            *l = (255 - i) as u8;
        }
        let palette: Vec<u8> = (0..256 * 3).map(|i| (i * 7 % 256) as u8).collect();
        let mut file = Vec::new();
        write_indexed(&mut file, (w, h), &ids, &lut, &palette).unwrap();
        let mut decoder = png::Decoder::new(std::io::Cursor::new(file));
        decoder.set_transformations(png::Transformations::IDENTITY);
        let mut reader = decoder.read_info().unwrap();
        assert_eq!(reader.info().color_type, png::ColorType::Indexed);
        assert_eq!(reader.info().palette.as_deref(), Some(palette.as_slice()));
        let mut buf = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!((info.width, info.height), (w, h));
        let expected: Vec<u8> = ids.iter().map(|&i| lut[usize::from(i)]).collect();
        assert_eq!(&buf[..info.buffer_size()], expected.as_slice());
    }
}
