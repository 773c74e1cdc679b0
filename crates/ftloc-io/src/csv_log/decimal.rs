//! Decimal numbers of a CSV field, parsed straight from its bytes.
//!
//! Almost every number in a wrench log is a short plain decimal
//! (`-0.045312`, `3599.999`, `1.5e-3`): a sign, at most 19 significant
//! digits, a point and an exponent. For those [`parse_f64`] takes the
//! exact fast path of Clinger (1990): with the digits as an integer
//! `w < 2^53` and a decimal exponent `|q| <= 22`, both `w` and `10^|q|` are
//! exact doubles, so the one IEEE multiplication or division `w * 10^q`
//! (`w / 10^-q`) is correctly rounded, hence equal to the result of the
//! standard library's `f64::from_str` (itself correctly rounded, Eisel and
//! Lemire 2021). Everything else (more digits, larger exponents, `inf`,
//! `NaN`, text) goes to `f64::from_str` unchanged, so the accepted syntax
//! and every value are exactly the standard library's.
//!
//! W. D. Clinger, "How to read floating point numbers accurately", PLDI
//! 1990. The test `the_fast_path_equals_the_standard_library` compares both
//! on random and hand-picked fields.

/// `10^k` for `k` in `0..=22`: exact doubles.
const POWERS_OF_TEN: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20,
    1e21, 1e22,
];

/// Largest integer below which every integer is an exact double.
const MAX_EXACT_INTEGER: u64 = 1 << 53;

/// The number `bytes` spells (already trimmed), exactly as
/// `str::parse::<f64>` gives it; `None` when that refuses it (text, or
/// bytes that are not UTF-8).
#[inline]
pub(crate) fn parse_f64(bytes: &[u8]) -> Option<f64> {
    match fast_path(bytes) {
        Some(x) => Some(x),
        None => std::str::from_utf8(bytes).ok()?.parse::<f64>().ok(),
    }
}

/// The sign, digits and point of a decimal: `[+-]digits[.digits]`.
struct Mantissa {
    negative: bool,
    /// The digits as one integer (wrapped beyond 19 digits).
    value: u64,
    /// Digits before and after the point.
    integer_digits: usize,
    fraction_digits: usize,
    /// Index of the first byte after them.
    end: usize,
}

impl Mantissa {
    /// Reads `[+-]digits[.digits]` (each part possibly empty) at
    /// `bytes[start..]`.
    #[inline(always)]
    fn read(bytes: &[u8], start: usize) -> Self {
        let mut i = start;
        let negative = read_sign(bytes, &mut i);
        let mut value: u64 = 0;
        let integer_digits = read_digits(&bytes[i..], &mut value);
        i += integer_digits;
        let mut fraction_digits = 0usize;
        if bytes.get(i) == Some(&b'.') {
            i += 1;
            fraction_digits = read_digits(&bytes[i..], &mut value);
            i += fraction_digits;
        }
        Self {
            negative,
            value,
            integer_digits,
            fraction_digits,
            end: i,
        }
    }

    /// Whether Clinger's fast path can take these digits: 1 to 19 of them
    /// (19 always fit in a u64, 10^19 - 1 < 2^64; more may have wrapped).
    #[inline(always)]
    fn digits_fit(&self) -> bool {
        let digits = self.integer_digits + self.fraction_digits;
        digits != 0 && digits <= 19
    }
}

/// Clinger's fast path, or `None` when it does not apply (the caller then
/// asks the standard library).
#[inline]
fn fast_path(bytes: &[u8]) -> Option<f64> {
    let m = Mantissa::read(bytes, 0);
    if !m.digits_fit() {
        return None;
    }
    let (negative, mantissa, mut i) = (m.negative, m.value, m.end);
    let mut exponent: i64 = -(m.fraction_digits as i64);
    if let Some(&b) = bytes.get(i)
        && (b == b'e' || b == b'E')
    {
        i += 1;
        let exponent_negative = read_sign(bytes, &mut i);
        let start = i;
        let mut value: i64 = 0;
        while let Some(&b) = bytes.get(i) {
            let d = b.wrapping_sub(b'0');
            if d > 9 || i - start >= 4 {
                break;
            }
            value = value * 10 + i64::from(d);
            i += 1;
        }
        if i == start {
            return None;
        }
        exponent += if exponent_negative { -value } else { value };
    }
    if i != bytes.len() || mantissa > MAX_EXACT_INTEGER {
        return None;
    }
    let magnitude = if exponent >= 0 {
        mantissa as f64 * *POWERS_OF_TEN.get(exponent as usize)?
    } else {
        mantissa as f64 / *POWERS_OF_TEN.get(exponent.unsigned_abs() as usize)?
    };
    Some(if negative { -magnitude } else { magnitude })
}

/// An optional sign at `bytes[*i]` (`i` moved past it): whether it is `-`.
#[inline(always)]
fn read_sign(bytes: &[u8], i: &mut usize) -> bool {
    match bytes.get(*i) {
        Some(b'-') => {
            *i += 1;
            true
        }
        Some(b'+') => {
            *i += 1;
            false
        }
        _ => false,
    }
}

/// Appends the decimal digits at the start of `bytes` to `mantissa`
/// (wrapping: the caller refuses more than 19); returns how many.
#[inline]
fn read_digits(bytes: &[u8], mantissa: &mut u64) -> usize {
    let mut count = 0;
    for &b in bytes {
        let d = b.wrapping_sub(b'0');
        if d > 9 {
            break;
        }
        *mantissa = mantissa.wrapping_mul(10).wrapping_add(u64::from(d));
        count += 1;
    }
    count
}

/// Most fields a plain row may have (a longer row takes the general path).
pub(crate) const MAX_PLAIN_FIELDS: usize = 64;

/// Parses the line at the start of `bytes` when it is a *plain row*: every
/// field a plain decimal `[+-]digits[.digits]` (1 to 19 digits whose
/// integer is at most 2^53) directly between `delimiter`s, the line ended
/// by `\n` or `\r\n` within `bytes`, at most [`MAX_PLAIN_FIELDS`] fields.
/// The fields' values go to `values` (cleared first) and the length of
/// the line with its line break is returned; `None` for any other line
/// (an empty field, spaces, an exponent, quotes, text, a comment, a line
/// not complete in `bytes`), which the caller then reads the general way.
///
/// Each value is the one [`parse_f64`] gives the field (the same digits
/// through the same Clinger fast path, `w` or `w / 10^k`), so
/// reading a row this way changes no number; the test
/// `a_plain_row_reads_as_its_fields_do` holds it to that.
#[inline]
pub(crate) fn parse_plain_row(bytes: &[u8], delimiter: u8, values: &mut Vec<f64>) -> Option<usize> {
    values.clear();
    let mut i = 0usize;
    loop {
        let m = Mantissa::read(bytes, i);
        i = m.end;
        if !m.digits_fit() || m.value > MAX_EXACT_INTEGER || values.len() == MAX_PLAIN_FIELDS {
            return None;
        }
        // `w * 10^0` is `w` itself.
        let magnitude = if m.fraction_digits == 0 {
            m.value as f64
        } else {
            m.value as f64 / POWERS_OF_TEN[m.fraction_digits]
        };
        values.push(if m.negative { -magnitude } else { magnitude });
        match bytes.get(i) {
            Some(&b) if b == delimiter => i += 1,
            Some(b'\n') => return Some(i + 1),
            Some(b'\r') if bytes.get(i + 1) == Some(&b'\n') => return Some(i + 2),
            _ => return None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn same(text: &str) {
        let std = text.parse::<f64>().ok();
        let ours = parse_f64(text.as_bytes());
        match (std, ours) {
            (Some(a), Some(b)) => assert!(
                a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()),
                "{text:?}: std {a:e}, ours {b:e}"
            ),
            (None, None) => {}
            _ => panic!("{text:?}: std {std:?}, ours {ours:?}"),
        }
    }

    #[test]
    fn the_fast_path_equals_the_standard_library() {
        for text in [
            "0",
            "-0",
            "+0",
            "0.0",
            "-0.000",
            "1",
            "-1",
            "1.",
            ".5",
            "-.5",
            "+.5",
            ".",
            "-",
            "+",
            "",
            "1e5",
            "1E5",
            "1e+05",
            "1e-05",
            "1.e5",
            ".e5",
            "1e",
            "1e+",
            "1e-",
            "e5",
            "1.5e-3",
            "0.1",
            "0.2",
            "0.3",
            "3599.999",
            "-0.045312",
            "9007199254740992",
            "9007199254740993",
            "9007199254740993.0",
            "1e22",
            "1e23",
            "1e-22",
            "1e-23",
            "123456789012345678",
            "1234567890123456789",
            "12345678901234567890",
            "0.00000000000000000001",
            "1e00000000000000000005",
            "1e99999",
            "1e-99999",
            "inf",
            "-inf",
            "Infinity",
            "NaN",
            "nan",
            "1,5",
            "1 5",
            "--1",
            "+-1",
            "0x10",
            "1_000",
            "١",
            "1.5.5",
            "1e5.5",
            "4.9406564584124654e-324",
            "1.7976931348623157e308",
            "2.2250738585072011e-308",
            "0.000001",
            "123.456789e2",
            "123.456789e-2",
        ] {
            same(text);
        }
    }

    #[test]
    fn a_logs_numbers_take_the_fast_path() {
        for text in ["-0.045312", "3599.999", "1.5e-3", "0", "-12.5E+2", "123456.123456789"] {
            assert_eq!(fast_path(text.as_bytes()), text.parse::<f64>().ok(), "{text}");
        }
        for text in ["1e23", "9007199254740993", "12345678901234567890", "inf", "1e", "1.5x"] {
            assert_eq!(fast_path(text.as_bytes()), None, "{text}");
        }
    }

    /// What the general path reads from `line` (without its break): each
    /// field split at `delimiter` and parsed as [`parse_f64`] does.
    fn fields_read_one_by_one(line: &str, delimiter: char) -> Vec<Option<f64>> {
        line.split(delimiter).map(|f| parse_f64(f.as_bytes())).collect()
    }

    #[test]
    fn a_plain_row_reads_as_its_fields_do() {
        let mut values = Vec::new();
        for (text, delimiter) in [
            ("0,-0.897794,-1.04958,0.184947,-0.07961,-0.056903,0.031238\n", b','),
            ("3599.999;1.;-.5;+.25;0;-0;9007199254740992\r\nnext", b';'),
            ("1\t2\t3\n", b'\t'),
            ("0.000000000000000001,1234.56789012345\n", b','),
        ] {
            let taken = parse_plain_row(text.as_bytes(), delimiter, &mut values).unwrap_or_else(|| panic!("{text:?}"));
            let line_break = text.find('\n').unwrap();
            assert_eq!(taken, line_break + 1, "{text:?}");
            let line = text[..line_break].trim_end_matches('\r');
            let expected = fields_read_one_by_one(line, delimiter as char);
            let got: Vec<Option<f64>> = values.iter().map(|v| Some(*v)).collect();
            assert_eq!(
                got.iter().map(|v| v.map(f64::to_bits)).collect::<Vec<_>>(),
                expected.iter().map(|v| v.map(f64::to_bits)).collect::<Vec<_>>(),
                "{text:?}"
            );
        }
        // Anything else is left to the general path.
        for text in [
            "1,2",                      // no line break in the bytes
            "1,,2\n",                   // an empty field
            "1,2,\n",                   // an empty last field
            "\n",                       // a blank line
            "# 1,2\n",                  // a comment
            " 1,2\n",                   // a space
            "1 ,2\n",                   // a space
            "1e3,2\n",                  // an exponent
            "\"1\",2\n",                // a quote
            "1,2\r\r\n",                // a CR inside the line
            "1,2\r",                    // a lone CR
            "nan,2\n",                  // text
            "1,-\n",                    // a sign alone
            "1,.\n",                    // a point alone
            "12345678901234567890,1\n", // more than 19 digits
            "9007199254740993,1\n",     // an integer beyond 2^53
            "1;2\n",                    // another delimiter
            "1,2.3.4\n",                // two points
            "1,2\u{0}\n",               // a control byte
        ] {
            assert_eq!(parse_plain_row(text.as_bytes(), b',', &mut values), None, "{text:?}");
        }
        let wide = format!("{}\n", vec!["1"; MAX_PLAIN_FIELDS].join(","));
        assert_eq!(parse_plain_row(wide.as_bytes(), b',', &mut values), Some(wide.len()));
        assert_eq!(values.len(), MAX_PLAIN_FIELDS);
        let wider = format!("{}\n", vec!["1"; MAX_PLAIN_FIELDS + 1].join(","));
        assert_eq!(parse_plain_row(wider.as_bytes(), b',', &mut values), None);
    }

    proptest! {
        #[test]
        fn random_decimals_equal_the_standard_library(
            negative in any::<bool>(),
            int in 0u64..10_000_000_000,
            frac in 0u64..10_000_000_000,
            frac_width in 0usize..12,
            exponent in proptest::option::of(-40i32..40),
        ) {
            let sign = if negative { "-" } else { "" };
            let frac_text = format!("{frac:0>frac_width$}");
            let text = match exponent {
                Some(e) => format!("{sign}{int}.{frac_text}e{e}"),
                None => format!("{sign}{int}.{frac_text}"),
            };
            same(&text);
        }

        #[test]
        fn any_double_printed_reads_back_as_the_standard_library_reads_it(bits in any::<u64>(), precision in 0usize..20) {
            let x = f64::from_bits(bits);
            same(&format!("{x}"));
            same(&format!("{x:e}"));
            same(&format!("{x:.precision$}"));
        }

        #[test]
        fn a_plain_row_is_read_as_its_fields_or_left_alone(
            fields in proptest::collection::vec("[-+]?[0-9]{0,12}(\\.[0-9]{0,10})?|[-+0-9.eE ]{0,6}", 1..10),
            delimiter in proptest::sample::select(vec![',', ';', '\t']),
            crlf in any::<bool>(),
        ) {
            let line = fields.join(&delimiter.to_string());
            let text = format!("{line}{}", if crlf { "\r\n" } else { "\n" });
            let mut values = Vec::new();
            let expected = fields_read_one_by_one(&line, delimiter);
            let plain = fields.iter().all(|f| {
                let digits = f.bytes().filter(u8::is_ascii_digit).count();
                let body = f.strip_prefix(['-', '+']).unwrap_or(f);
                (1..=19).contains(&digits)
                    && body.bytes().all(|b| b.is_ascii_digit() || b == b'.')
                    && body.bytes().filter(|&b| b == b'.').count() <= 1
                    && body.replace('.', "").parse::<u64>().is_ok_and(|w| w <= MAX_EXACT_INTEGER)
            });
            match parse_plain_row(text.as_bytes(), delimiter as u8, &mut values) {
                Some(taken) => {
                    prop_assert!(plain, "{text:?} taken as plain");
                    prop_assert_eq!(taken, text.len());
                    let got: Vec<Option<u64>> = values.iter().map(|v| Some(v.to_bits())).collect();
                    let want: Vec<Option<u64>> = expected.iter().map(|v| v.map(f64::to_bits)).collect();
                    prop_assert_eq!(got, want, "{:?}", text);
                }
                None => prop_assert!(!plain, "{text:?} left to the general path"),
            }
        }

        #[test]
        fn arbitrary_ascii_is_refused_or_read_as_the_standard_library_does(text in "[-+0-9.eE ]{0,12}") {
            same(&text);
        }
    }
}
