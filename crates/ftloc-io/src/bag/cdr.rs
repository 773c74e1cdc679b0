//! CDR, the wire format of ROS 2 messages, for the few types ftloc reads and
//! writes (decoded and encoded by hand: their layout is small and fixed).
//!
//! # Layout
//! A serialized message starts with a 4-byte encapsulation header: a
//! big-endian `u16` representation identifier and two option bytes. ftloc
//! reads the plain representations
//!
//! | id       | name    | byte order    | largest alignment |
//! |----------|---------|---------------|-------------------|
//! | `0x0000` | CDR_BE  | big endian    | 8                 |
//! | `0x0001` | CDR_LE  | little endian | 8                 |
//! | `0x0006` | CDR2_BE | big endian    | 4                 |
//! | `0x0007` | CDR2_LE | little endian | 4                 |
//!
//! (OMG DDS-XTypes 1.3, §7.4.3; ROS 2 middlewares write CDR_LE on x86 and
//! ARM). Every primitive of size `n` starts at an offset, counted from the
//! end of the 4-byte header, that is a multiple of `min(n, largest
//! alignment)`; the gap is padding. A `string` is a `u32` length that counts
//! its terminating NUL, then the bytes and the NUL. A sequence is a `u32`
//! element count, then the elements; a fixed array has no count.
//!
//! The parameter-list and delimited representations (`PL_CDR`, `D_CDR2`,
//! `PL_CDR2`) are for mutable or appendable types, which the ROS 2 message
//! types are not; they are refused with a clear error.

use std::fmt;

/// Bytes of the encapsulation header.
pub const ENCAPSULATION_HEADER_LEN: usize = 4;

/// Why a message does not decode.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum CdrError {
    /// The message is shorter than its layout needs.
    Truncated {
        /// What was being read.
        field: &'static str,
        /// Offset (after the encapsulation header) where it starts.
        offset: usize,
        /// Bytes it needs there (padding included).
        needed: usize,
        /// Bytes the message has after the header.
        available: usize,
    },
    /// Fewer than 4 bytes: no encapsulation header.
    NoEncapsulationHeader {
        /// Length of the message.
        len: usize,
    },
    /// An encapsulation ftloc does not read.
    UnsupportedEncapsulation {
        /// The representation identifier.
        id: u16,
    },
    /// A string without its terminating NUL, or not UTF-8.
    BadString {
        /// The field.
        field: &'static str,
        /// Offset of its length word.
        offset: usize,
        /// What is wrong with it.
        reason: &'static str,
    },
    /// A sequence length that cannot fit in the message.
    BadSequenceLength {
        /// The field.
        field: &'static str,
        /// The element count read.
        count: u32,
    },
}

impl fmt::Display for CdrError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CdrError::Truncated {
                field,
                offset,
                needed,
                available,
            } => write!(
                f,
                "truncated: {field} needs {needed} bytes at offset {offset} but the message has {available} bytes after its header"
            ),
            CdrError::NoEncapsulationHeader { len } => {
                write!(f, "{len} bytes is too short for the 4-byte CDR encapsulation header")
            }
            CdrError::UnsupportedEncapsulation { id } => write!(
                f,
                "encapsulation 0x{id:04x} is not plain CDR (0x0000/0x0001) or CDR2 (0x0006/0x0007)"
            ),
            CdrError::BadString { field, offset, reason } => {
                write!(f, "string {field} at offset {offset}: {reason}")
            }
            CdrError::BadSequenceLength { field, count } => {
                write!(
                    f,
                    "sequence {field} claims {count} elements, more than the message holds"
                )
            }
        }
    }
}

impl std::error::Error for CdrError {}

/// Byte order of a CDR stream.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ByteOrder {
    /// Little endian (CDR_LE, CDR2_LE).
    Little,
    /// Big endian (CDR_BE, CDR2_BE).
    Big,
}

/// The encapsulation of a CDR message: byte order and largest alignment.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Encapsulation {
    /// Byte order of the body.
    pub byte_order: ByteOrder,
    /// Largest alignment of any primitive (8 for CDR, 4 for CDR2).
    pub max_align: usize,
}

impl Encapsulation {
    /// CDR_LE, what ROS 2 writes.
    pub const CDR_LE: Self = Self {
        byte_order: ByteOrder::Little,
        max_align: 8,
    };
    /// CDR_BE.
    pub const CDR_BE: Self = Self {
        byte_order: ByteOrder::Big,
        max_align: 8,
    };

    /// Parses the representation identifier (big-endian `u16` in the first
    /// two header bytes).
    pub fn from_id(id: u16) -> Result<Self, CdrError> {
        let (byte_order, max_align) = match id {
            0x0000 => (ByteOrder::Big, 8),
            0x0001 => (ByteOrder::Little, 8),
            0x0006 => (ByteOrder::Big, 4),
            0x0007 => (ByteOrder::Little, 4),
            _ => return Err(CdrError::UnsupportedEncapsulation { id }),
        };
        Ok(Self { byte_order, max_align })
    }

    /// The representation identifier of this encapsulation.
    pub fn id(&self) -> u16 {
        match (self.byte_order, self.max_align) {
            (ByteOrder::Big, 8) => 0x0000,
            (ByteOrder::Little, 8) => 0x0001,
            (ByteOrder::Big, _) => 0x0006,
            (ByteOrder::Little, _) => 0x0007,
        }
    }
}

/// Reads primitives from one CDR message, checking every bound.
#[derive(Debug, Clone)]
pub struct CdrReader<'a> {
    body: &'a [u8],
    pos: usize,
    encapsulation: Encapsulation,
}

impl<'a> CdrReader<'a> {
    /// A reader over `message`, which starts with the encapsulation header.
    pub fn new(message: &'a [u8]) -> Result<Self, CdrError> {
        let (header, body) = message
            .split_first_chunk::<ENCAPSULATION_HEADER_LEN>()
            .ok_or(CdrError::NoEncapsulationHeader { len: message.len() })?;
        let encapsulation = Encapsulation::from_id(u16::from_be_bytes([header[0], header[1]]))?;
        Ok(Self {
            body,
            pos: 0,
            encapsulation,
        })
    }

    /// The message's encapsulation.
    pub fn encapsulation(&self) -> Encapsulation {
        self.encapsulation
    }

    /// Offset of the next byte, counted after the encapsulation header.
    pub fn position(&self) -> usize {
        self.pos
    }

    /// Bytes left after the current position.
    pub fn remaining(&self) -> usize {
        self.body.len() - self.pos
    }

    /// Takes `n` bytes aligned to `align` (capped at the largest alignment).
    /// Bytes of padding before a primitive of alignment `align` at the
    /// current offset (the alignment capped by the encapsulation's).
    #[inline]
    fn pad_for(&self, align: usize) -> usize {
        padding(self.pos, align.min(self.encapsulation.max_align).max(1))
    }

    fn take(&mut self, field: &'static str, size: usize, align: usize) -> Result<&'a [u8], CdrError> {
        let pad = self.pad_for(align);
        let start = self.pos + pad;
        let end = start.checked_add(size).filter(|&end| end <= self.body.len());
        match end {
            Some(end) => {
                self.pos = end;
                Ok(&self.body[start..end])
            }
            None => Err(CdrError::Truncated {
                field,
                offset: self.pos,
                needed: pad.saturating_add(size),
                available: self.body.len(),
            }),
        }
    }

    fn take_array<const N: usize>(&mut self, field: &'static str) -> Result<[u8; N], CdrError> {
        let bytes = self.take(field, N, N)?;
        let mut out = [0u8; N];
        out.copy_from_slice(bytes);
        Ok(out)
    }

    /// An `uint8` or `bool` or `char`.
    pub fn read_u8(&mut self, field: &'static str) -> Result<u8, CdrError> {
        Ok(self.take_array::<1>(field)?[0])
    }

    /// A `uint32`.
    pub fn read_u32(&mut self, field: &'static str) -> Result<u32, CdrError> {
        let b = self.take_array::<4>(field)?;
        Ok(match self.encapsulation.byte_order {
            ByteOrder::Little => u32::from_le_bytes(b),
            ByteOrder::Big => u32::from_be_bytes(b),
        })
    }

    /// An `int32`.
    pub fn read_i32(&mut self, field: &'static str) -> Result<i32, CdrError> {
        let b = self.take_array::<4>(field)?;
        Ok(match self.encapsulation.byte_order {
            ByteOrder::Little => i32::from_le_bytes(b),
            ByteOrder::Big => i32::from_be_bytes(b),
        })
    }

    /// A `float32`.
    pub fn read_f32(&mut self, field: &'static str) -> Result<f32, CdrError> {
        let b = self.take_array::<4>(field)?;
        Ok(match self.encapsulation.byte_order {
            ByteOrder::Little => f32::from_le_bytes(b),
            ByteOrder::Big => f32::from_be_bytes(b),
        })
    }

    /// A `float64`.
    pub fn read_f64(&mut self, field: &'static str) -> Result<f64, CdrError> {
        let b = self.take_array::<8>(field)?;
        Ok(match self.encapsulation.byte_order {
            ByteOrder::Little => f64::from_le_bytes(b),
            ByteOrder::Big => f64::from_be_bytes(b),
        })
    }

    /// `N` consecutive `float64` (a fixed array or a struct of doubles).
    pub fn read_f64_array<const N: usize>(&mut self, field: &'static str) -> Result<[f64; N], CdrError> {
        let mut out = [0.0; N];
        // Once the first is aligned, the next ones are too (8 is a multiple
        // of any alignment up to 8): one check for all, when they all fit.
        let start = self.pos + self.pad_for(8);
        if let Some(bytes) = self.body.get(start..start + 8 * N) {
            for (v, b) in out.iter_mut().zip(bytes.chunks_exact(8)) {
                let b: [u8; 8] = [b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]];
                *v = match self.encapsulation.byte_order {
                    ByteOrder::Little => f64::from_le_bytes(b),
                    ByteOrder::Big => f64::from_be_bytes(b),
                };
            }
            self.pos = start + 8 * N;
            return Ok(out);
        }
        // Cut short: one by one, so that the error names where.
        for v in &mut out {
            *v = self.read_f64(field)?;
        }
        Ok(out)
    }

    /// A `string`: `u32` length counting the NUL, the bytes, the NUL. A
    /// length of 0 (written by some middlewares for the empty string) reads
    /// as empty.
    pub fn read_string(&mut self, field: &'static str) -> Result<&'a str, CdrError> {
        let offset = self.pos;
        let len = self.read_u32(field)? as usize;
        if len == 0 {
            return Ok("");
        }
        let bytes = self.take(field, len, 1)?;
        let (last, text) = bytes.split_last().ok_or(CdrError::BadString {
            field,
            offset,
            reason: "empty",
        })?;
        if *last != 0 {
            return Err(CdrError::BadString {
                field,
                offset,
                reason: "no terminating NUL",
            });
        }
        std::str::from_utf8(text).map_err(|_| CdrError::BadString {
            field,
            offset,
            reason: "not UTF-8",
        })
    }

    /// The element count of a sequence whose elements take at least
    /// `min_element_size` bytes each; errors when they cannot fit.
    pub fn read_sequence_len(&mut self, field: &'static str, min_element_size: usize) -> Result<usize, CdrError> {
        let count = self.read_u32(field)?;
        let fits = (count as usize)
            .checked_mul(min_element_size.max(1))
            .is_some_and(|bytes| bytes <= self.remaining());
        if fits {
            Ok(count as usize)
        } else {
            Err(CdrError::BadSequenceLength { field, count })
        }
    }
}

/// Writes one CDR message (encapsulation header first).
#[derive(Debug, Clone)]
pub struct CdrWriter {
    buf: Vec<u8>,
    encapsulation: Encapsulation,
}

impl CdrWriter {
    /// A writer for a message in `encapsulation`.
    pub fn new(encapsulation: Encapsulation) -> Self {
        let mut buf = Vec::with_capacity(128);
        buf.extend_from_slice(&encapsulation.id().to_be_bytes());
        buf.extend_from_slice(&[0, 0]);
        Self { buf, encapsulation }
    }

    /// The finished message.
    pub fn into_bytes(self) -> Vec<u8> {
        self.buf
    }

    fn align(&mut self, align: usize) {
        let align = align.min(self.encapsulation.max_align).max(1);
        let pos = self.buf.len() - ENCAPSULATION_HEADER_LEN;
        let pad = padding(pos, align);
        self.buf.resize(self.buf.len() + pad, 0);
    }

    fn put<const N: usize>(&mut self, le: [u8; N], be: [u8; N]) {
        self.align(N);
        match self.encapsulation.byte_order {
            ByteOrder::Little => self.buf.extend_from_slice(&le),
            ByteOrder::Big => self.buf.extend_from_slice(&be),
        }
    }

    /// A `uint8` or `bool`.
    pub fn write_u8(&mut self, v: u8) {
        self.buf.push(v);
    }

    /// A `uint32`.
    pub fn write_u32(&mut self, v: u32) {
        self.put(v.to_le_bytes(), v.to_be_bytes());
    }

    /// An `int32`.
    pub fn write_i32(&mut self, v: i32) {
        self.put(v.to_le_bytes(), v.to_be_bytes());
    }

    /// A `float32`.
    pub fn write_f32(&mut self, v: f32) {
        self.put(v.to_le_bytes(), v.to_be_bytes());
    }

    /// A `float64`.
    pub fn write_f64(&mut self, v: f64) {
        self.put(v.to_le_bytes(), v.to_be_bytes());
    }

    /// A `string` (length counting the NUL, bytes, NUL).
    pub fn write_string(&mut self, s: &str) {
        // A string longer than u32::MAX cannot be a ROS field; ftloc writes short names only.
        let len = u32::try_from(s.len() + 1).unwrap_or(u32::MAX);
        self.write_u32(len);
        self.buf.extend_from_slice(s.as_bytes());
        self.buf.push(0);
    }

    /// The element count of a sequence.
    pub fn write_sequence_len(&mut self, count: usize) {
        self.write_u32(u32::try_from(count).unwrap_or(u32::MAX));
    }
}

/// Bytes of padding before offset `pos` to reach a multiple of `align`
/// (`>= 1`): `(align - pos % align) % align`, with a mask for the powers of
/// two that CDR's alignments are (a division per primitive read was a
/// tenth of a bag's decoding).
#[inline]
fn padding(pos: usize, align: usize) -> usize {
    if align.is_power_of_two() {
        pos.wrapping_neg() & (align - 1)
    } else {
        (align - pos % align) % align
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn padding_is_the_remainder_to_the_next_multiple() {
        for align in 1..=9 {
            for pos in 0..40 {
                assert_eq!(padding(pos, align), (align - pos % align) % align, "{pos} to {align}");
            }
        }
    }

    #[test]
    fn an_array_of_doubles_reads_as_its_doubles_and_a_short_one_names_where() {
        for enc in [Encapsulation::CDR_LE, Encapsulation::from_id(0x0006).unwrap()] {
            let mut w = CdrWriter::new(enc);
            w.write_u8(1);
            for k in 0..6 {
                w.write_f64(k as f64 * 0.25 - 1.0);
            }
            let bytes = w.into_bytes();
            let mut r = CdrReader::new(&bytes).unwrap();
            r.read_u8("a").unwrap();
            let array: [f64; 6] = r.read_f64_array("w").unwrap();
            let mut one = CdrReader::new(&bytes).unwrap();
            one.read_u8("a").unwrap();
            let singles: Vec<f64> = (0..6).map(|_| one.read_f64("w").unwrap()).collect();
            assert_eq!(array.to_vec(), singles);
            assert_eq!(array, [-1.0, -0.75, -0.5, -0.25, 0.0, 0.25]);
            assert_eq!(r.remaining(), 0);
            // Cut inside the fifth double: the error is the fifth's.
            let cut = &bytes[..bytes.len() - 12];
            let mut r = CdrReader::new(cut).unwrap();
            r.read_u8("a").unwrap();
            let mut one = CdrReader::new(cut).unwrap();
            one.read_u8("a").unwrap();
            let error = (0..6).map(|_| one.read_f64("w")).find_map(Result::err).unwrap();
            assert_eq!(r.read_f64_array::<6>("w").unwrap_err(), error);
            assert!(matches!(error, CdrError::Truncated { .. }));
        }
        // An array at the very start of the body (offset 0).
        let mut w = CdrWriter::new(Encapsulation::CDR_LE);
        for x in [0.5, -2.0, 8.25] {
            w.write_f64(x);
        }
        let bytes = w.into_bytes();
        let mut r = CdrReader::new(&bytes).unwrap();
        assert_eq!(r.read_f64_array::<3>("v").unwrap(), [0.5, -2.0, 8.25]);
        assert_eq!(r.remaining(), 0);
    }

    #[test]
    fn alignment_is_counted_after_the_header() {
        let mut w = CdrWriter::new(Encapsulation::CDR_LE);
        w.write_u8(7);
        w.write_f64(1.5);
        let bytes = w.into_bytes();
        // header (4) + u8 (1) + 7 padding + f64 (8)
        assert_eq!(bytes.len(), 4 + 1 + 7 + 8);
        assert_eq!(&bytes[..4], &[0, 1, 0, 0]);
        let mut r = CdrReader::new(&bytes).unwrap();
        assert_eq!(r.read_u8("a").unwrap(), 7);
        assert_eq!(r.read_f64("b").unwrap(), 1.5);
        assert_eq!(r.remaining(), 0);
    }

    #[test]
    fn cdr2_caps_alignment_at_four() {
        let enc = Encapsulation::from_id(0x0007).unwrap();
        let mut w = CdrWriter::new(enc);
        w.write_u32(3);
        w.write_f64(-2.25);
        let bytes = w.into_bytes();
        assert_eq!(bytes.len(), 4 + 4 + 8);
        let mut r = CdrReader::new(&bytes).unwrap();
        assert_eq!(r.read_u32("a").unwrap(), 3);
        assert_eq!(r.read_f64("b").unwrap(), -2.25);
    }

    #[test]
    fn big_endian_round_trips() {
        let mut w = CdrWriter::new(Encapsulation::CDR_BE);
        w.write_i32(-5);
        w.write_string("ft");
        w.write_f64(3.0);
        let bytes = w.into_bytes();
        assert_eq!(&bytes[..8], &[0, 0, 0, 0, 0xff, 0xff, 0xff, 0xfb]);
        let mut r = CdrReader::new(&bytes).unwrap();
        assert_eq!(r.read_i32("a").unwrap(), -5);
        assert_eq!(r.read_string("s").unwrap(), "ft");
        assert_eq!(r.read_f64("d").unwrap(), 3.0);
    }

    #[test]
    fn truncation_and_bad_strings_are_errors() {
        assert!(matches!(
            CdrReader::new(&[0, 1]),
            Err(CdrError::NoEncapsulationHeader { len: 2 })
        ));
        assert!(matches!(
            CdrReader::new(&[0, 2, 0, 0]),
            Err(CdrError::UnsupportedEncapsulation { id: 2 })
        ));
        let mut r = CdrReader::new(&[0, 1, 0, 0, 1, 2, 3]).unwrap();
        assert!(matches!(r.read_u32("x"), Err(CdrError::Truncated { needed: 4, .. })));
        // length 3 but no NUL at the end
        let mut r = CdrReader::new(&[0, 1, 0, 0, 3, 0, 0, 0, b'a', b'b', b'c']).unwrap();
        assert!(matches!(r.read_string("s"), Err(CdrError::BadString { .. })));
        // huge length
        let mut r = CdrReader::new(&[0, 1, 0, 0, 0xff, 0xff, 0xff, 0xff, 0]).unwrap();
        assert!(matches!(r.read_string("s"), Err(CdrError::Truncated { .. })));
        let mut r = CdrReader::new(&[0, 1, 0, 0, 0xff, 0xff, 0xff, 0xff, 0]).unwrap();
        assert!(matches!(
            r.read_sequence_len("q", 8),
            Err(CdrError::BadSequenceLength { .. })
        ));
    }
}
