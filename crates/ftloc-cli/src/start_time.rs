//! `--start-time`: a wall-clock instant given on the command line, as Unix
//! seconds (`1767225600.25`) or an RFC 3339 date-time
//! (`2026-01-01T00:00:00.25Z`, `2026-01-01T01:00:00+01:00`), to integer
//! nanoseconds since the Unix epoch, exactly.

/// Nanoseconds since 1970-01-01T00:00:00Z of `text`.
///
/// # Errors
/// A one-line message naming the flag and the accepted forms.
pub fn parse(text: &str, flag: &str) -> anyhow::Result<i64> {
    let t = text.trim();
    let parsed = if t.contains('T') || t.contains('t') {
        rfc3339(t)
    } else {
        unix_seconds(t)
    };
    parsed.ok_or_else(|| {
        anyhow::anyhow!(
            "{flag} {text:?} is not a time; give Unix seconds (e.g. 1767225600.5) or an RFC 3339 date-time \
             (e.g. 2026-01-01T00:00:00Z)"
        )
    })
}

/// `[-]S[.F]` with up to 9 fraction digits.
fn unix_seconds(t: &str) -> Option<i64> {
    let (negative, body) = match t.strip_prefix('-') {
        Some(rest) => (true, rest),
        None => (false, t),
    };
    let (int, frac) = body.split_once('.').unwrap_or((body, ""));
    if int.is_empty() || !int.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    let ns = i64::try_from(int.parse::<u64>().ok()?)
        .ok()?
        .checked_mul(1_000_000_000)?
        + fraction_ns(frac)?;
    Some(if negative { -ns } else { ns })
}

/// Nanoseconds of the digits after a decimal point (at most 9).
fn fraction_ns(frac: &str) -> Option<i64> {
    if frac.len() > 9 || !frac.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    if frac.is_empty() {
        return Some(0);
    }
    Some(frac.parse::<i64>().ok()? * 10i64.pow(9 - frac.len() as u32))
}

/// `YYYY-MM-DDTHH:MM:SS[.F](Z|±HH:MM)`.
fn rfc3339(t: &str) -> Option<i64> {
    let b = t.as_bytes();
    if b.len() < 20 || b[4] != b'-' || b[7] != b'-' || !matches!(b[10], b'T' | b't') || b[13] != b':' || b[16] != b':' {
        return None;
    }
    let num = |range: std::ops::Range<usize>| -> Option<i64> {
        let s = t.get(range)?;
        s.bytes().all(|c| c.is_ascii_digit()).then(|| s.parse().ok())?
    };
    let (year, month, day) = (num(0..4)?, num(5..7)?, num(8..10)?);
    let (hour, minute, second) = (num(11..13)?, num(14..16)?, num(17..19)?);
    if !(1..=12).contains(&month) || !(1..=days_in_month(year, month)).contains(&day) {
        return None;
    }
    if hour > 23 || minute > 59 || second > 60 {
        return None;
    }
    let rest = &t[19..];
    let (frac, zone) = match rest.strip_prefix('.') {
        Some(r) => {
            let end = r.find(|c: char| !c.is_ascii_digit()).unwrap_or(r.len());
            (&r[..end], &r[end..])
        }
        None => ("", rest),
    };
    let offset_secs = match zone {
        "Z" | "z" => 0,
        z if z.len() == 6 && matches!(&z[..1], "+" | "-") && &z[3..4] == ":" => {
            let h: i64 = z.get(1..3)?.parse().ok()?;
            let m: i64 = z.get(4..6)?.parse().ok()?;
            let sign = if z.starts_with('-') { -1 } else { 1 };
            sign * (h * 3600 + m * 60)
        }
        _ => return None,
    };
    let days = days_from_civil(year, month, day);
    let secs = days * 86_400 + hour * 3600 + minute * 60 + second - offset_secs;
    secs.checked_mul(1_000_000_000)?.checked_add(fraction_ns(frac)?)
}

fn days_in_month(year: i64, month: i64) -> i64 {
    match month {
        4 | 6 | 9 | 11 => 30,
        2 if (year % 4 == 0 && year % 100 != 0) || year % 400 == 0 => 29,
        2 => 28,
        _ => 31,
    }
}

/// Days since 1970-01-01 of a proleptic Gregorian date (H. Hinnant,
/// "chrono-Compatible Low-Level Date Algorithms", `days_from_civil`).
fn days_from_civil(year: i64, month: i64, day: i64) -> i64 {
    let y = if month <= 2 { year - 1 } else { year };
    let era = y.div_euclid(400);
    let yoe = y - era * 400;
    let mp = (month + 9) % 12;
    let doy = (153 * mp + 2) / 5 + day - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    era * 146_097 + doe - 719_468
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unix_seconds_and_rfc3339_agree() {
        assert_eq!(parse("1767225600.25", "--t").unwrap(), 1_767_225_600_250_000_000);
        assert_eq!(
            parse("2026-01-01T00:00:00.25Z", "--t").unwrap(),
            1_767_225_600_250_000_000
        );
        assert_eq!(
            parse("2026-01-01T01:00:00.25+01:00", "--t").unwrap(),
            1_767_225_600_250_000_000
        );
        assert_eq!(parse("1970-01-01T00:00:00Z", "--t").unwrap(), 0);
        assert_eq!(parse("2024-02-29T12:00:00Z", "--t").unwrap(), 1_709_208_000_000_000_000);
        assert_eq!(parse("-1.5", "--t").unwrap(), -1_500_000_000);
    }

    #[test]
    fn malformed_times_are_refused_with_the_forms() {
        for bad in [
            "",
            "yesterday",
            "2026-13-01T00:00:00Z",
            "2025-02-29T00:00:00Z",
            "2026-01-01T00:00:00",
            "1.2345678901",
        ] {
            let e = parse(bad, "--start-time").unwrap_err().to_string();
            assert!(e.contains("--start-time") && e.contains("RFC 3339"), "{bad}: {e}");
        }
    }
}
