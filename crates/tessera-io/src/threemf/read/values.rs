//! 3MF attribute values, shared by the package, model and slicer readers: strict numbers
//! (`ST_Number`), non-negative integers, `#RRGGBB[AA]` colours, 4×3 transforms
//! ([`Affine`]), namespace tests and attribute lookup.
//!
//! Guarantees on bad input: a number that is not a finite 3MF number (`nan`, `1,5`, `0x10`,
//! `1e999`), an integer that does not fit `u32` and a transform without exactly twelve
//! numbers are errors; a malformed colour is `None` (colour is optional information).
//! Never panics. Complexity: O(length of the value).

use quick_xml::events::BytesStart;
use quick_xml::name::{Namespace, ResolveResult};

use crate::error::{IoError, Location};
use crate::threemf::ns;

/// A parse error of the 3MF reader with `message`.
pub(super) fn err(message: impl Into<String>) -> IoError {
    IoError::parse("3MF", Location::Unknown, message)
}

/// An affine map in 3MF's row-vector convention: `p' = p · m + t`, `m[row][col]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Affine {
    m: [[f64; 3]; 3],
    t: [f64; 3],
}

impl Affine {
    pub(super) const IDENTITY: Affine = Affine {
        m: [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        t: [0.0; 3],
    };

    /// `"m00 m01 m02 m10 m11 m12 m20 m21 m22 m30 m31 m32"`.
    pub(super) fn parse(s: &str) -> Result<Affine, IoError> {
        let v: Vec<&str> = s.split_ascii_whitespace().collect();
        if v.len() != 12 {
            return Err(err(format!(
                "transform \"{s}\" has {} numbers, 12 are required",
                v.len()
            )));
        }
        let mut n = [0.0; 12];
        for (k, x) in v.iter().enumerate() {
            n[k] = number(x.as_bytes())?;
        }
        Ok(Affine {
            m: [[n[0], n[1], n[2]], [n[3], n[4], n[5]], [n[6], n[7], n[8]]],
            t: [n[9], n[10], n[11]],
        })
    }

    pub(super) fn apply(&self, p: [f64; 3]) -> [f64; 3] {
        let m = &self.m;
        let mut o = [0.0; 3];
        for (c, oc) in o.iter_mut().enumerate() {
            *oc = p[0] * m[0][c] + p[1] * m[1][c] + p[2] * m[2][c] + self.t[c];
        }
        o
    }

    /// `self` first, then `outer`.
    pub(super) fn then(&self, outer: &Affine) -> Affine {
        let mut m = [[0.0; 3]; 3];
        for (r, row) in m.iter_mut().enumerate() {
            for (c, x) in row.iter_mut().enumerate() {
                *x = (0..3).map(|k| self.m[r][k] * outer.m[k][c]).sum();
            }
        }
        Affine {
            m,
            t: outer.apply(self.t),
        }
    }

    pub(super) fn det(&self) -> f64 {
        let m = &self.m;
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    }
}
pub(super) fn is_core(r: &ResolveResult) -> bool {
    match r {
        ResolveResult::Bound(Namespace(n)) => {
            *n == ns::CORE.as_bytes() || *n == ns::CORE_2013.as_bytes()
        }
        ResolveResult::Unbound => true,
        ResolveResult::Unknown(_) => false,
    }
}

pub(super) fn is_ns(r: &ResolveResult, uri: &str) -> bool {
    matches!(r, ResolveResult::Bound(Namespace(n)) if *n == uri.as_bytes())
}

/// A strict 3MF number (`ST_Number`: digits, sign, '.', exponent; finite).
pub(super) fn number(s: &[u8]) -> Result<f64, IoError> {
    let s = s.trim_ascii();
    let ok = !s.is_empty()
        && s.iter()
            .all(|c| c.is_ascii_digit() || matches!(c, b'+' | b'-' | b'.' | b'e' | b'E'));
    let v = if ok {
        std::str::from_utf8(s)
            .ok()
            .and_then(|t| t.parse::<f64>().ok())
    } else {
        None
    };
    match v {
        Some(v) if v.is_finite() => Ok(v),
        _ => Err(err(format!(
            "\"{}\" is not a 3MF number",
            String::from_utf8_lossy(s)
        ))),
    }
}

pub(super) fn uint(s: &[u8], what: &str) -> Result<u32, IoError> {
    std::str::from_utf8(s.trim_ascii())
        .ok()
        .and_then(|t| t.parse::<u32>().ok())
        .ok_or_else(|| {
            err(format!(
                "{what} \"{}\" is not a non-negative integer",
                String::from_utf8_lossy(s)
            ))
        })
}

/// The unescaped value of the unprefixed attribute `key`.
pub(super) fn attr_str(e: &BytesStart, key: &[u8]) -> Result<Option<String>, IoError> {
    for a in e.attributes() {
        let a = a.map_err(|x| err(format!("bad attribute: {x}")))?;
        if a.key.as_ref() == key {
            let v = a
                .unescape_value()
                .map_err(|x| err(format!("bad attribute value: {x}")))?;
            return Ok(Some(v.into_owned()));
        }
    }
    Ok(None)
}

/// `#RRGGBB` or `#RRGGBBAA` → sRGB (None when malformed: colour is optional information).
pub(super) fn parse_color(s: &str) -> Option<[u8; 3]> {
    let h = s.trim().strip_prefix('#')?;
    if !(h.len() == 6 || h.len() == 8) || !h.is_ascii() {
        return None;
    }
    let c = |i: usize| u8::from_str_radix(&h[i..i + 2], 16).ok();
    Some([c(0)?, c(2)?, c(4)?])
}
#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn affine_composition_matches_sequential_application() {
        let a = Affine::parse("0 1 0 -1 0 0 0 0 1 1 2 3").unwrap();
        let b = Affine::parse("2 0 0 0 2 0 0 0 2 10 0 0").unwrap();
        let p = [1.0, 0.5, -2.0];
        let seq = b.apply(a.apply(p));
        let comp = a.then(&b).apply(p);
        for k in 0..3 {
            assert!((seq[k] - comp[k]).abs() < 1e-12);
        }
        assert_eq!(a.apply([1.0, 0.0, 0.0]), [1.0, 3.0, 3.0]);
        assert!((b.det() - 8.0).abs() < 1e-12);
    }

    #[test]
    fn transform_needs_twelve_numbers() {
        assert!(Affine::parse("1 0 0 0 1 0 0 0 1").is_err());
        assert!(Affine::parse("1 0 0 0 1 0 0 0 1 0 0 nan").is_err());
    }

    #[test]
    fn numbers_are_strict() {
        assert_eq!(number(b"1.5e2").unwrap(), 150.0);
        assert_eq!(number(b"-0.25").unwrap(), -0.25);
        for bad in [&b"nan"[..], b"inf", b"1,5", b"", b"0x10", b"1e999"] {
            assert!(number(bad).is_err(), "{:?}", String::from_utf8_lossy(bad));
        }
    }

    #[test]
    fn colors_parse_with_and_without_alpha() {
        assert_eq!(parse_color("#C8102EFF"), Some([200, 16, 46]));
        assert_eq!(parse_color("#0033a0"), Some([0, 51, 160]));
        assert_eq!(parse_color("red"), None);
        assert_eq!(parse_color("#ÿÿÿ"), None);
    }
}
