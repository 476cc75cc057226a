//! Line and number helpers shared by the text parsers and writers, so that every format
//! numbers lines, rejects non-finite values and prints floats the same way.

use crate::error::{Error, Result};

/// Most joints a parsed skeleton may have (end sites included).
pub const MAX_JOINTS: u64 = 1024;
/// Most channels one joint may have.
pub const MAX_CHANNELS_PER_JOINT: u64 = 16;
/// Most frames a motion may have.
pub const MAX_FRAMES: u64 = 10_000_000;
/// Most samples (frames × channels) a motion may have (shared with the decoders).
pub use crate::model::motion::MAX_SAMPLES;

/// Non-empty lines of `text` with their 1-based numbers, trimmed, `\r` and any text after
/// `comment` removed.
pub fn content_lines(text: &str, comment: Option<char>) -> impl Iterator<Item = (usize, &str)> {
    text.lines().enumerate().filter_map(move |(i, line)| {
        let line = match comment.and_then(|c| line.find(c)) {
            Some(at) => &line[..at],
            None => line,
        };
        let line = line.trim();
        (!line.is_empty()).then_some((i + 1, line))
    })
}

/// A finite f64 from one token; the error names the field and line.
pub fn parse_f64(source: &str, line: usize, what: &str, token: &str) -> Result<f64> {
    match token.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => {
            Err(Error::malformed(source, line, format!("{what} `{token}` is not a finite number")))
        }
        Err(_) => Err(Error::malformed(source, line, format!("{what} `{token}` is not a number"))),
    }
}

/// A finite f32 from one token (rounded once from the decimal text, so printing it with
/// [`format_f32`] gives a token that parses back to the same value).
pub fn parse_f32(source: &str, line: usize, what: &str, token: &str) -> Result<f32> {
    match token.parse::<f32>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(Error::malformed(
            source,
            line,
            format!("{what} `{token}` is not a finite 32-bit number"),
        )),
        Err(_) => Err(Error::malformed(source, line, format!("{what} `{token}` is not a number"))),
    }
}

/// A non-negative integer from one token.
pub fn parse_count(source: &str, line: usize, what: &str, token: &str) -> Result<u64> {
    token.parse::<u64>().map_err(|_| {
        Error::malformed(source, line, format!("{what} `{token}` is not a non-negative integer"))
    })
}

/// Exactly `N` finite f64 values from `tokens`.
pub fn parse_vec<const N: usize>(
    source: &str,
    line: usize,
    what: &str,
    tokens: &[&str],
) -> Result<[f64; N]> {
    if tokens.len() != N {
        return Err(Error::malformed(
            source,
            line,
            format!("{what} needs {N} numbers, found {}", tokens.len()),
        ));
    }
    let mut out = [0.0; N];
    for (slot, token) in out.iter_mut().zip(tokens) {
        *slot = parse_f64(source, line, what, token)?;
    }
    Ok(out)
}

/// Shortest text that parses back to exactly `v` (Rust's round-trip formatting).
pub fn format_f32(v: f32) -> String {
    format!("{v}")
}

/// Shortest text that parses back to exactly `v`.
pub fn format_f64(v: f64) -> String {
    format!("{v}")
}

/// The decimal with the fewest significant digits that parses to a value `accept`ed, so that
/// derived numbers (a frame time from a rate, an angle from a quaternion) print as cleanly as
/// the file they came from; falls back to the exact shortest form of `v`.
pub fn shortest_decimal(v: f64, accept: impl Fn(f64) -> bool) -> String {
    if accept(0.0) {
        return "0".to_string();
    }
    for digits in 0..17 {
        if let Ok(candidate) = format!("{v:.digits$e}").parse::<f64>() {
            if accept(candidate) {
                return format_f64(candidate);
            }
        }
    }
    format_f64(v)
}

/// A derived value printed to 1e-12 relative precision (well below anything a file stores).
pub fn format_derived(v: f64) -> String {
    shortest_decimal(v, |candidate| (candidate - v).abs() <= 1e-12 * v.abs().max(1.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_are_numbered_trimmed_and_uncommented() {
        let lines: Vec<_> = content_lines("a # x\r\n\r\n  # only\r\n b\r\n", Some('#')).collect();
        assert_eq!(lines, vec![(1, "a"), (4, "b")]);
    }

    #[test]
    fn non_finite_numbers_are_refused() {
        assert!(parse_f32("t", 3, "value", "nan").is_err());
        assert!(parse_f32("t", 3, "value", "1e39").is_err());
        assert!(parse_f64("t", 3, "value", "inf").is_err());
        assert_eq!(parse_f32("t", 3, "value", "-1.6201e-014"), Ok(-1.6201e-14));
    }

    #[test]
    fn formatting_round_trips() {
        for v in [0.1f32, -1.6201e-14, 7.12502, 123.534, f32::MIN_POSITIVE, 3.0e38] {
            assert_eq!(format_f32(v).parse::<f32>(), Ok(v));
        }
        assert_eq!(format_derived(20.000000000000004), "20");
        assert_eq!(format_derived(7.62852e-16), "0");
        let rate = 1.0 / 0.0083333;
        assert_eq!(shortest_decimal(1.0 / rate, |t| 1.0 / t == rate), "0.0083333");
    }
}
