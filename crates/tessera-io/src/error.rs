//! The crate's error type, [`IoError`].
//!
//! Every variant carries the file it is about (`file`, empty when unknown: readers working on
//! bytes get it from their `name_hint`, and [`IoError::with_file`] fills it in afterwards) and,
//! where it helps, a [`Location`] (line number for text formats, byte offset for binary ones).
//! `Display` messages are meant for an ordinary user, e.g.
//! `teapot.stl: file ends early: binary STL declaring 894 triangles needs 44,784 bytes but the
//! file has 1,000`.

use std::fmt;

/// Where in a file a problem was found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Location {
    /// Not known or not meaningful.
    Unknown,
    /// 1-based line number (text formats).
    Line(usize),
    /// 0-based byte offset (binary formats).
    Byte(u64),
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Location::Unknown => Ok(()),
            Location::Line(l) => write!(f, "line {}", thousands(*l as u64)),
            Location::Byte(b) => write!(f, "byte {}", thousands(*b)),
        }
    }
}

/// Errors of reading and writing mesh files.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum IoError {
    /// The operating system refused an operation (not found, permission denied, disk full...).
    /// How to fix: check the path and its permissions.
    #[error("{}{message}", pre(.file, &Location::Unknown))]
    Os {
        /// The file.
        file: String,
        /// The kind of OS error.
        kind: std::io::ErrorKind,
        /// The OS error message, with what was being done.
        message: String,
    },
    /// The path is a directory. How to fix: name a mesh file inside it.
    #[error("{}is a directory, not a mesh file", pre(.file, &Location::Unknown))]
    IsDirectory {
        /// The path.
        file: String,
    },
    /// The file has no bytes (or only whitespace).
    #[error("{}the file is empty", pre(.file, &Location::Unknown))]
    Empty {
        /// The file.
        file: String,
    },
    /// The content is not a mesh format Tessera knows.
    #[error(
        "{}not a mesh file: {seen} (Tessera reads STL, OBJ, PLY, OFF and 3MF)",
        pre(.file, &Location::Unknown)
    )]
    NotAMesh {
        /// The file.
        file: String,
        /// A description of what was found instead.
        seen: String,
    },
    /// The file ends before the data it declares. How to fix: the file was cut short (an
    /// interrupted download or copy); get it again.
    #[error(
        "{}file ends early: {what} needs {} bytes but the file has {}",
        pre(.file, &Location::Unknown), thousands(*.expected), thousands(*.got)
    )]
    Truncated {
        /// The file.
        file: String,
        /// What was being read.
        what: String,
        /// Bytes needed (at least).
        expected: u64,
        /// Bytes present.
        got: u64,
    },
    /// A binary STL's triangle count and its size disagree (more than one record's worth of
    /// extra bytes). How to fix: the file is corrupt or not an STL.
    #[error(
        "{}binary STL declares {} triangles ({} bytes) but the file has {} bytes",
        pre(.file, &Location::Unknown), thousands(*.triangles), thousands(*.expected),
        thousands(*.got)
    )]
    SizeMismatch {
        /// The file.
        file: String,
        /// Declared triangle count.
        triangles: u64,
        /// Size implied by the count.
        expected: u64,
        /// Actual size.
        got: u64,
    },
    /// A header count disagrees with the elements present (text formats).
    #[error(
        "{}{what} declares {} but the file has {}",
        pre(.file, .location), thousands(*.declared), thousands(*.found)
    )]
    CountMismatch {
        /// The file.
        file: String,
        /// What declares the count, e.g. "the OFF header" with the element name.
        what: String,
        /// Declared count.
        declared: u64,
        /// Count present.
        found: u64,
        /// Where the data ended.
        location: Location,
    },
    /// A coordinate is NaN or infinite. How to fix: the exporter is broken; re-export.
    #[error("{}{what} has a NaN or infinite coordinate", pre(.file, .location))]
    NonFinite {
        /// The file.
        file: String,
        /// Which vertex, e.g. "vertex 12" or "triangle 4, corner 2".
        what: String,
        /// Where.
        location: Location,
    },
    /// A face refers to a vertex that does not exist.
    #[error(
        "{}a face refers to vertex {index} but there are only {} vertices",
        pre(.file, .location), thousands(*.vertices as u64)
    )]
    IndexOutOfRange {
        /// The file.
        file: String,
        /// The index as written in the file (1-based or negative for OBJ).
        index: i64,
        /// Number of vertices available.
        vertices: usize,
        /// Where.
        location: Location,
    },
    /// The file is a valid mesh file of its format but holds no triangles.
    #[error("{}the {format} file contains no triangles", pre(.file, &Location::Unknown))]
    NoTriangles {
        /// The file.
        file: String,
        /// The format name, e.g. "STL-binary".
        format: String,
    },
    /// A format or a feature of it that Tessera does not read or write.
    #[error("{}unsupported: {what}", pre(.file, &Location::Unknown))]
    Unsupported {
        /// The file.
        file: String,
        /// What is not supported.
        what: String,
    },
    /// The content is malformed.
    #[error("{}malformed {format}: {message}", pre(.file, .location))]
    Parse {
        /// The file.
        file: String,
        /// The format, e.g. "ASCII STL".
        format: String,
        /// Where.
        location: Location,
        /// What is wrong.
        message: String,
    },
    /// An output path is one of the inputs. How to fix: choose another output path.
    #[error(
        "{}refusing to overwrite an input file; choose another output path",
        pre(.file, &Location::Unknown)
    )]
    WouldOverwriteInput {
        /// The output path.
        file: String,
    },
    /// A count exceeds what Tessera can index (u32 vertex indices) or allocate.
    #[error("{}too large: {what}", pre(.file, &Location::Unknown))]
    TooLarge {
        /// The file.
        file: String,
        /// What is too large.
        what: String,
    },
}

impl IoError {
    /// An [`IoError::Os`] from a `std::io::Error`, with what was being done (e.g. "cannot read").
    pub fn os(file: impl Into<String>, doing: &str, e: &std::io::Error) -> IoError {
        IoError::Os {
            file: file.into(),
            kind: e.kind(),
            message: format!("{doing}: {e}"),
        }
    }

    /// A [`IoError::Parse`] error.
    pub fn parse(format: &str, location: Location, message: impl Into<String>) -> IoError {
        IoError::Parse {
            file: String::new(),
            format: format.to_string(),
            location,
            message: message.into(),
        }
    }

    /// The file this error is about (empty when unknown).
    pub fn file(&self) -> &str {
        self.file_slot_ref()
    }

    /// Sets the file name when it is not yet known (used by `read_path` around readers that
    /// only see bytes).
    pub fn with_file(mut self, name: &str) -> IoError {
        let slot = self.file_slot();
        if slot.is_empty() {
            *slot = name.to_string();
        }
        self
    }

    fn file_slot(&mut self) -> &mut String {
        match self {
            IoError::Os { file, .. }
            | IoError::IsDirectory { file }
            | IoError::Empty { file }
            | IoError::NotAMesh { file, .. }
            | IoError::Truncated { file, .. }
            | IoError::SizeMismatch { file, .. }
            | IoError::CountMismatch { file, .. }
            | IoError::NonFinite { file, .. }
            | IoError::IndexOutOfRange { file, .. }
            | IoError::NoTriangles { file, .. }
            | IoError::Unsupported { file, .. }
            | IoError::Parse { file, .. }
            | IoError::WouldOverwriteInput { file }
            | IoError::TooLarge { file, .. } => file,
        }
    }

    fn file_slot_ref(&self) -> &str {
        match self {
            IoError::Os { file, .. }
            | IoError::IsDirectory { file }
            | IoError::Empty { file }
            | IoError::NotAMesh { file, .. }
            | IoError::Truncated { file, .. }
            | IoError::SizeMismatch { file, .. }
            | IoError::CountMismatch { file, .. }
            | IoError::NonFinite { file, .. }
            | IoError::IndexOutOfRange { file, .. }
            | IoError::NoTriangles { file, .. }
            | IoError::Unsupported { file, .. }
            | IoError::Parse { file, .. }
            | IoError::WouldOverwriteInput { file }
            | IoError::TooLarge { file, .. } => file,
        }
    }
}

/// `"file, line 3: "`, `"file: "`, `"line 3: "` or `""`.
fn pre(file: &str, loc: &Location) -> String {
    match (file.is_empty(), loc) {
        (true, Location::Unknown) => String::new(),
        (true, l) => format!("{l}: "),
        (false, Location::Unknown) => format!("{file}: "),
        (false, l) => format!("{file}, {l}: "),
    }
}

/// `1234567` -> `"1,234,567"`.
pub fn thousands(n: u64) -> String {
    let s = n.to_string();
    let mut out = String::with_capacity(s.len() + s.len() / 3);
    let first = match s.len() % 3 {
        0 => 3,
        r => r,
    };
    out.push_str(&s[..first]);
    for group in s.as_bytes()[first..].chunks(3) {
        out.push(',');
        out.push_str(std::str::from_utf8(group).unwrap_or(""));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thousands_groups() {
        assert_eq!(thousands(0), "0");
        assert_eq!(thousands(999), "999");
        assert_eq!(thousands(1000), "1,000");
        assert_eq!(thousands(42934), "42,934");
        assert_eq!(thousands(1234567), "1,234,567");
    }

    #[test]
    fn messages_name_file_and_place() {
        let e = IoError::Truncated {
            file: "teapot.stl".into(),
            what: "binary STL declaring 894 triangles".into(),
            expected: 44784,
            got: 1000,
        };
        assert_eq!(
            e.to_string(),
            "teapot.stl: file ends early: binary STL declaring 894 triangles needs 44,784 bytes \
             but the file has 1,000"
        );
        let e = IoError::parse("OBJ", Location::Line(12), "bad number \"x\"").with_file("a.obj");
        assert_eq!(
            e.to_string(),
            "a.obj, line 12: malformed OBJ: bad number \"x\""
        );
        assert_eq!(e.file(), "a.obj");
        // with_file does not replace a known name.
        assert_eq!(e.with_file("b.obj").file(), "a.obj");
    }
}
