//! Lines and fields of a CSV file, with exact line numbers.
//!
//! The reader does its own line splitting (rather than the `csv` crate's)
//! so that the line number of every record is exact even after comment and
//! blank lines, and so that no record can grow without bound: a line longer
//! than [`MAX_RECORD_BYTES`] is refused (binary data, or a file with no line
//! breaks). Fields may be quoted (`"a, b"`, `""` for a quote); a quoted field
//! may span lines. The field delimiter is `,` unless set otherwise
//! ([`detect_delimiter`] picks one among `,`, `;` and tab).

use std::io::{self, BufRead, BufReader, Read};

use super::decimal::parse_plain_row;

/// Longest record accepted, in bytes.
pub const MAX_RECORD_BYTES: usize = 1 << 20;

/// One record: its unquoted field bytes and where each field ends.
#[derive(Debug, Default)]
pub(crate) struct Record {
    /// The raw line (without its line break) as read.
    raw: Vec<u8>,
    /// Unquoted field bytes, used when the line has quotes.
    unquoted: Vec<u8>,
    /// Whether fields live in `unquoted` (else in `raw`).
    quoted: bool,
    /// End offset of each field; field `i` starts at `ends[i-1]` (+1 for
    /// the comma in `raw`).
    ends: Vec<usize>,
    /// 1-based line of the record's first line.
    pub line: u64,
    /// Whether the record's last line ended with a line break (false only
    /// for a last line cut short, or a file without a final line break).
    pub terminated: bool,
}

impl Record {
    /// Number of fields.
    pub fn len(&self) -> usize {
        self.ends.len()
    }

    /// Field `i` (0-based); empty when out of range.
    pub fn field(&self, i: usize) -> &[u8] {
        let Some(&end) = self.ends.get(i) else {
            return &[];
        };
        if self.quoted {
            let start = if i == 0 { 0 } else { self.ends[i - 1] };
            &self.unquoted[start..end]
        } else {
            let start = if i == 0 { 0 } else { self.ends[i - 1] + 1 };
            &self.raw[start..end]
        }
    }

    /// All fields.
    pub fn fields(&self) -> impl Iterator<Item = &[u8]> {
        (0..self.len()).map(|i| self.field(i))
    }

    /// The raw bytes of the record's text.
    pub fn raw(&self) -> &[u8] {
        &self.raw
    }

    /// A comment (`#` first, after optional spaces or tabs) or blank line.
    pub fn is_comment_or_blank(&self) -> bool {
        is_comment(&self.raw) || self.raw.iter().all(u8::is_ascii_whitespace)
    }
}

/// Whether a line is a comment: its first character other than spaces and
/// tabs is `#` (an indented comment is still a comment).
fn is_comment(raw: &[u8]) -> bool {
    raw.iter().find(|b| **b != b' ' && **b != b'\t') == Some(&b'#')
}

/// Why a record could not be read.
#[derive(Debug)]
pub(crate) enum RecordError {
    /// The input failed.
    Io(io::Error),
    /// A record longer than [`MAX_RECORD_BYTES`], starting at this line.
    TooLong(u64),
    /// A quoted field still open at the end of the input, opened on this line.
    UnclosedQuote(u64),
}

/// Reads records one at a time from a byte stream.
#[derive(Debug)]
pub(crate) struct RecordReader<R: Read> {
    input: BufReader<R>,
    /// Lines consumed so far.
    lines: u64,
    /// Bytes consumed so far.
    bytes: u64,
    scratch: Vec<u8>,
    /// The field delimiter.
    delimiter: u8,
}

/// The delimiters [`detect_delimiter`] chooses among.
pub const DELIMITERS: [u8; 3] = [b',', b';', b'\t'];

/// The delimiter of a line: the one of `,`, `;` and tab that occurs most
/// often outside quotes (`,` when none occurs or on a tie). On a data line
/// (`data_line`: a headerless file) a `;` wins whenever there is one, since
/// files separated by `;` write decimal commas.
pub fn detect_delimiter(raw: &[u8], data_line: bool) -> u8 {
    let mut counts = [0usize; 3];
    let mut in_quotes = false;
    for &b in raw {
        if b == b'"' {
            in_quotes = !in_quotes;
        } else if !in_quotes && let Some(k) = DELIMITERS.iter().position(|d| *d == b) {
            counts[k] += 1;
        }
    }
    if data_line && counts[1] > 0 {
        return b';';
    }
    let mut best = 0;
    for k in 1..3 {
        if counts[k] > counts[best] {
            best = k;
        }
    }
    DELIMITERS[best]
}

/// A delimiter for messages: `,`, `;` or `tab`.
pub fn delimiter_name(delimiter: u8) -> String {
    match delimiter {
        b'\t' => "tab".to_owned(),
        b' ' => "space".to_owned(),
        d => (d as char).to_string(),
    }
}

impl<R: Read> RecordReader<R> {
    /// A reader with a `capacity`-byte buffer, fields separated by `delimiter`.
    pub fn new(input: R, capacity: usize, delimiter: u8) -> Self {
        Self {
            input: BufReader::with_capacity(capacity, input),
            lines: 0,
            bytes: 0,
            scratch: Vec::new(),
            delimiter,
        }
    }

    /// Bytes consumed so far.
    pub fn bytes(&self) -> u64 {
        self.bytes
    }

    /// The input.
    pub fn get_ref(&self) -> &R {
        self.input.get_ref()
    }

    /// Uses `delimiter` from now on; `record` (read with the old one) is
    /// split again.
    pub fn set_delimiter(&mut self, delimiter: u8, record: &mut Record) -> Result<(), RecordError> {
        self.delimiter = delimiter;
        self.split(record)
    }

    /// Reads one physical line into `out` (line break removed). `Ok(false)`
    /// at the end of the input.
    fn read_line(&mut self, out: &mut Vec<u8>, start_line: u64) -> Result<(bool, bool), RecordError> {
        out.clear();
        // As `take(limit).read_until(b'\n', out)`, straight from the buffer.
        let limit = MAX_RECORD_BYTES + 1;
        let mut n = 0usize;
        while n < limit {
            let buffer = match self.input.fill_buf() {
                Ok(buffer) => buffer,
                Err(e) if e.kind() == io::ErrorKind::Interrupted => continue,
                Err(e) => return Err(RecordError::Io(e)),
            };
            if buffer.is_empty() {
                break;
            }
            let window = &buffer[..buffer.len().min(limit - n)];
            let (taken, done) = match memchr::memchr(b'\n', window) {
                Some(k) => (k + 1, true),
                None => (window.len(), false),
            };
            out.extend_from_slice(&window[..taken]);
            self.input.consume(taken);
            n += taken;
            if done {
                break;
            }
        }
        if n == 0 {
            return Ok((false, false));
        }
        if out.last() != Some(&b'\n') && n >= limit {
            return Err(RecordError::TooLong(start_line));
        }
        self.bytes += n as u64;
        self.lines += 1;
        if self.lines == 1 && out.starts_with(&[0xef, 0xbb, 0xbf]) {
            // A UTF-8 byte order mark.
            out.drain(..3);
        }
        let terminated = out.last() == Some(&b'\n');
        if terminated {
            out.pop();
            if out.last() == Some(&b'\r') {
                out.pop();
            }
        }
        Ok((true, terminated))
    }

    /// Reads the next line as a plain row of numbers straight from the read
    /// buffer, without copying or splitting it, when it is one
    /// ([`parse_plain_row`]: every field a plain decimal, the line complete
    /// in the buffer); its values go to `values`, and `record` gets its line
    /// number (its fields are cleared: the row is in `values`). `false`,
    /// consuming nothing, for any other line or when no complete line is
    /// buffered: the caller then calls [`read`](Self::read), which handles
    /// every line. Never used for the first line (its byte order mark).
    #[inline]
    pub fn read_plain(&mut self, values: &mut Vec<f64>, record: &mut Record) -> bool {
        if self.lines == 0 {
            return false;
        }
        let Some(taken) = parse_plain_row(self.input.buffer(), self.delimiter, values) else {
            return false;
        };
        self.input.consume(taken);
        self.lines += 1;
        self.bytes += taken as u64;
        record.line = self.lines;
        record.terminated = true;
        record.raw.clear();
        record.quoted = false;
        record.ends.clear();
        true
    }

    /// Reads the next record (comments and blank lines included: the caller
    /// skips them). `Ok(false)` at the end of the input.
    pub fn read(&mut self, record: &mut Record) -> Result<bool, RecordError> {
        let line = self.lines + 1;
        record.line = line;
        let (more, terminated) = self.read_line(&mut record.raw, line)?;
        record.terminated = terminated;
        if !more {
            record.ends.clear();
            return Ok(false);
        }
        self.split(record)?;
        Ok(true)
    }

    /// Splits `record.raw` into fields (reading on when a quoted field goes
    /// on past the line's end).
    #[inline]
    fn split(&mut self, record: &mut Record) -> Result<(), RecordError> {
        let line = record.line;
        let delimiter = self.delimiter;
        record.ends.clear();
        record.quoted = false;
        // One pass for the delimiters and a quote (a short line: a plain
        // loop beats `memchr` calls per field).
        let mut has_quote = false;
        for (i, &b) in record.raw.iter().enumerate() {
            if b == delimiter {
                record.ends.push(i);
            } else if b == b'"' {
                has_quote = true;
                break;
            }
        }
        if !has_quote {
            record.ends.push(record.raw.len());
            return Ok(());
        }
        if is_comment(&record.raw) {
            // A comment line: quotes in it mean nothing.
            record.ends.clear();
            record.ends.push(record.raw.len());
            return Ok(());
        }
        self.split_quoted(record, line)
    }

    /// The slow path: a line with quotes, possibly continued on further lines.
    fn split_quoted(&mut self, record: &mut Record, line: u64) -> Result<(), RecordError> {
        record.quoted = true;
        record.ends.clear();
        record.unquoted.clear();
        let delimiter = self.delimiter;
        let mut in_quotes = false;
        let mut field_start = 0usize;
        let mut pos = 0usize;
        loop {
            let raw = &record.raw;
            while pos < raw.len() {
                let b = raw[pos];
                if in_quotes {
                    if b == b'"' {
                        if raw.get(pos + 1) == Some(&b'"') {
                            record.unquoted.push(b'"');
                            pos += 1;
                        } else {
                            in_quotes = false;
                        }
                    } else {
                        record.unquoted.push(b);
                    }
                } else if b == delimiter {
                    record.ends.push(record.unquoted.len());
                    field_start = record.unquoted.len();
                } else if b == b'"' && record.unquoted[field_start..].iter().all(u8::is_ascii_whitespace) {
                    record.unquoted.truncate(field_start);
                    in_quotes = true;
                } else {
                    record.unquoted.push(b);
                }
                pos += 1;
            }
            if !in_quotes {
                record.ends.push(record.unquoted.len());
                return Ok(());
            }
            // The quoted field goes on on the next line.
            let mut next = std::mem::take(&mut self.scratch);
            let more = self.read_line(&mut next, line);
            let more = match more {
                Ok((m, terminated)) => {
                    record.terminated = terminated;
                    m
                }
                Err(e) => {
                    self.scratch = next;
                    return Err(e);
                }
            };
            if !more {
                self.scratch = next;
                return Err(RecordError::UnclosedQuote(line));
            }
            if record.raw.len() + next.len() > MAX_RECORD_BYTES {
                self.scratch = next;
                return Err(RecordError::TooLong(line));
            }
            record.raw.push(b'\n');
            record.unquoted.push(b'\n');
            pos = record.raw.len();
            record.raw.extend_from_slice(&next);
            self.scratch = next;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn records(text: &str) -> Vec<(u64, Vec<String>)> {
        let mut reader = RecordReader::new(text.as_bytes(), 16, b',');
        let mut record = Record::default();
        let mut out = Vec::new();
        while reader.read(&mut record).unwrap() {
            if record.is_comment_or_blank() {
                continue;
            }
            let fields = record
                .fields()
                .map(|f| String::from_utf8(f.to_vec()).unwrap())
                .collect();
            out.push((record.line, fields));
        }
        out
    }

    #[test]
    fn exact_line_numbers_after_comments_blank_lines_and_crlf() {
        let r = records("# c\n\n# d\nh1,h2\r\n1,2\n# e \"quoted\n\n3,4\n\"a\nb\",5\n6,7");
        let lines: Vec<u64> = r.iter().map(|(l, _)| *l).collect();
        assert_eq!(lines, vec![4, 5, 8, 9, 11]);
        assert_eq!(r[0].1, vec!["h1", "h2"]);
        assert_eq!(r[3].1, vec!["a\nb", "5"]);
        assert_eq!(r[4].1, vec!["6", "7"]);
    }

    #[test]
    fn delimiters_are_detected() {
        assert_eq!(detect_delimiter(b"t,fx,fy,fz,tx,ty,tz", false), b',');
        assert_eq!(detect_delimiter(b"t;fx;fy;fz;tx;ty;tz", false), b';');
        assert_eq!(detect_delimiter(b"t\tfx\tfy\tfz\ttx\tty\ttz", false), b'\t');
        assert_eq!(detect_delimiter(b"t,fx,\"a;b;c;d;e;f;g\",fz", false), b',');
        assert_eq!(detect_delimiter(b"time", false), b',');
        // Decimal commas in a `;`-separated data line.
        assert_eq!(detect_delimiter(b"0,001;1,25;0;-5,5;0,5;0;0", true), b';');
        assert_eq!(detect_delimiter(b"0.001,1.25,0,-5.5,0.5,0,0", true), b',');
    }

    #[test]
    fn other_delimiters_and_final_line_without_break() {
        let mut reader = RecordReader::new("a;\"b;c\";d\n1;2;3".as_bytes(), 16, b';');
        let mut record = Record::default();
        assert!(reader.read(&mut record).unwrap());
        assert!(record.terminated);
        let fields: Vec<&[u8]> = record.fields().collect();
        assert_eq!(fields, vec![&b"a"[..], b"b;c", b"d"]);
        assert!(reader.read(&mut record).unwrap());
        assert!(!record.terminated);
        assert_eq!(record.len(), 3);
        // A byte order mark is not part of the first field.
        let mut reader = RecordReader::new("\u{feff}t,fx\n".as_bytes(), 16, b',');
        assert!(reader.read(&mut record).unwrap());
        assert_eq!(record.field(0), b"t");
    }

    #[test]
    fn quotes_and_empty_fields() {
        let r = records("a,,\"b, c\",\"say \"\"hi\"\"\", \"d\" ,\n");
        assert_eq!(r[0].1, vec!["a", "", "b, c", "say \"hi\"", "d ", ""]);
    }

    #[test]
    fn unclosed_quote_and_overlong_line() {
        let mut reader = RecordReader::new("h\n\"abc\n".as_bytes(), 16, b',');
        let mut record = Record::default();
        assert!(reader.read(&mut record).unwrap());
        assert!(matches!(reader.read(&mut record), Err(RecordError::UnclosedQuote(2))));
        let long = vec![b'x'; MAX_RECORD_BYTES + 10];
        let mut reader = RecordReader::new(long.as_slice(), 1 << 16, b',');
        assert!(matches!(reader.read(&mut record), Err(RecordError::TooLong(1))));
    }
}
