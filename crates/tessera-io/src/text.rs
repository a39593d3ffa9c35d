//! Small helpers shared by the text-format parsers: a whitespace tokenizer that tracks line
//! numbers, and number parsing with located errors.
//!
//! Invariant: never panics on any byte input; tokens are maximal runs of non-whitespace bytes
//! (whitespace = ASCII space, tab, CR, LF, vertical tab, form feed). O(n) in the input size.

use crate::error::{IoError, Location};

/// True for the bytes treated as whitespace.
#[inline]
pub(crate) fn is_ws(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\r' | b'\n' | 0x0b | 0x0c)
}

/// A whitespace tokenizer with 1-based line numbers.
pub(crate) struct Tokens<'a> {
    bytes: &'a [u8],
    pos: usize,
    line: usize,
}

impl<'a> Tokens<'a> {
    /// Tokenizes `bytes` starting at `pos`, whose line number is `line`.
    pub(crate) fn new(bytes: &'a [u8], pos: usize, line: usize) -> Self {
        Tokens { bytes, pos, line }
    }

    /// Line of the last token returned (or of the current position).
    pub(crate) fn line(&self) -> usize {
        self.line
    }

    /// Next token and its line.
    pub(crate) fn next_token(&mut self) -> Option<&'a [u8]> {
        let b = self.bytes;
        while self.pos < b.len() && is_ws(b[self.pos]) {
            if b[self.pos] == b'\n' {
                self.line += 1;
            }
            self.pos += 1;
        }
        if self.pos >= b.len() {
            return None;
        }
        let start = self.pos;
        while self.pos < b.len() && !is_ws(b[self.pos]) {
            self.pos += 1;
        }
        Some(&b[start..self.pos])
    }

    /// Skips the rest of the current line (up to and including its newline).
    pub(crate) fn skip_line(&mut self) {
        let b = self.bytes;
        while self.pos < b.len() && b[self.pos] != b'\n' {
            self.pos += 1;
        }
        if self.pos < b.len() {
            self.pos += 1;
            self.line += 1;
        }
    }
}

/// Shows a token for an error message (lossy UTF-8, shortened).
pub(crate) fn show(tok: &[u8]) -> String {
    let s = String::from_utf8_lossy(&tok[..tok.len().min(40)]).into_owned();
    if tok.len() > 40 {
        format!("\"{s}...\"")
    } else {
        format!("\"{s}\"")
    }
}

/// Parses an f64 token.
pub(crate) fn parse_f64(tok: &[u8], format: &str, line: usize) -> Result<f64, IoError> {
    std::str::from_utf8(tok)
        .ok()
        .and_then(|s| s.parse::<f64>().ok())
        .ok_or_else(|| {
            IoError::parse(
                format,
                Location::Line(line),
                format!("expected a number, found {}", show(tok)),
            )
        })
}

/// Parses an f32 token (correctly rounded).
pub(crate) fn parse_f32(tok: &[u8], format: &str, line: usize) -> Result<f32, IoError> {
    std::str::from_utf8(tok)
        .ok()
        .and_then(|s| s.parse::<f32>().ok())
        .ok_or_else(|| {
            IoError::parse(
                format,
                Location::Line(line),
                format!("expected a number, found {}", show(tok)),
            )
        })
}

/// Parses an integer token (optionally signed).
pub(crate) fn parse_i64(tok: &[u8], format: &str, line: usize) -> Result<i64, IoError> {
    std::str::from_utf8(tok)
        .ok()
        .and_then(|s| s.parse::<i64>().ok())
        .ok_or_else(|| {
            IoError::parse(
                format,
                Location::Line(line),
                format!("expected an integer, found {}", show(tok)),
            )
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tokens_track_lines() {
        let mut t = Tokens::new(b"a b\r\n\n c\td", 0, 1);
        assert_eq!(t.next_token(), Some(&b"a"[..]));
        assert_eq!(t.next_token(), Some(&b"b"[..]));
        assert_eq!(t.line(), 1);
        assert_eq!(t.next_token(), Some(&b"c"[..]));
        assert_eq!(t.line(), 3);
        assert_eq!(t.next_token(), Some(&b"d"[..]));
        assert_eq!(t.next_token(), None);
    }

    #[test]
    fn skip_line_moves_to_next_line() {
        let mut t = Tokens::new(b"solid my vertex name\nvertex", 0, 1);
        assert_eq!(t.next_token(), Some(&b"solid"[..]));
        t.skip_line();
        assert_eq!(t.next_token(), Some(&b"vertex"[..]));
        assert_eq!(t.line(), 2);
    }

    #[test]
    fn numbers() {
        assert_eq!(parse_f64(b"1e-3", "X", 1), Ok(1e-3));
        assert_eq!(parse_f64(b"-2.5E+2", "X", 1), Ok(-250.0));
        assert!(parse_f64(b"1,5", "X", 1).is_err());
        assert_eq!(parse_i64(b"-3", "X", 1), Ok(-3));
    }
}
