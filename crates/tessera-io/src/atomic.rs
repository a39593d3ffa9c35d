//! Safe output: write to a temporary file beside the target, then rename into place.
//!
//! Guarantees: the target is either untouched (on any error, the temporary file is removed) or
//! replaced as a whole by a complete, flushed file (`rename` is atomic on one file system); an
//! output that is one of the inputs is refused before anything is written. O(1) besides the
//! writing itself.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};

use crate::error::IoError;

static COUNTER: AtomicUsize = AtomicUsize::new(0);

/// Fails with [`IoError::WouldOverwriteInput`] when `out` names the same file as one of
/// `inputs` (compared after canonicalizing; an `out` that does not exist yet never matches).
pub fn ensure_not_input(out: &Path, inputs: &[&Path]) -> Result<(), IoError> {
    let Ok(o) = out.canonicalize() else {
        return Ok(());
    };
    for i in inputs {
        if i.canonicalize().is_ok_and(|c| c == o) {
            return Err(IoError::WouldOverwriteInput {
                file: out.display().to_string(),
            });
        }
    }
    Ok(())
}

/// The temporary path used for `path`: `.NAME.tmp-PID-N` in the same directory.
fn temp_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned());
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let tmp = format!(".{name}.tmp-{}-{n}", std::process::id());
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.join(tmp),
        _ => PathBuf::from(tmp),
    }
}

/// Writes a file atomically: `f` writes into a buffered temporary file in the target's
/// directory, which is flushed, synced and renamed onto `path`. On any error the temporary
/// file is removed and `path` is left as it was. Errors from `f` without a file name get
/// `path`'s.
///
/// ```
/// use std::io::Write;
/// let dir = std::env::temp_dir().join(format!("tessera-io-doc-{}", std::process::id()));
/// std::fs::create_dir_all(&dir).unwrap();
/// let out = dir.join("hello.txt");
/// tessera_io::atomic_write(&out, |w| {
///     w.write_all(b"hi").map_err(|e| tessera_io::IoError::os("", "cannot write", &e))
/// })
/// .unwrap();
/// assert_eq!(std::fs::read(&out).unwrap(), b"hi");
/// std::fs::remove_dir_all(&dir).unwrap();
/// ```
pub fn atomic_write(
    path: &Path,
    f: impl FnOnce(&mut BufWriter<File>) -> Result<(), IoError>,
) -> Result<(), IoError> {
    let shown = path.display().to_string();
    if path.is_dir() {
        return Err(IoError::IsDirectory { file: shown });
    }
    let tmp = temp_path(path);
    let file = File::create(&tmp).map_err(|e| IoError::os(&shown, "cannot create", &e))?;
    let mut w = BufWriter::with_capacity(1 << 20, file);
    let result = f(&mut w)
        .map_err(|e| e.with_file(&shown))
        .and_then(|()| {
            w.flush()
                .map_err(|e| IoError::os(&shown, "cannot write", &e))
        })
        .and_then(|()| {
            w.get_ref()
                .sync_all()
                .map_err(|e| IoError::os(&shown, "cannot write", &e))
        });
    drop(w);
    let result = result.and_then(|()| {
        std::fs::rename(&tmp, path).map_err(|e| IoError::os(&shown, "cannot rename into place", &e))
    });
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(tag: &str) -> PathBuf {
        let d =
            std::env::temp_dir().join(format!("tessera-io-atomic-{tag}-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn failure_leaves_target_and_no_temp() {
        let d = dir("fail");
        let out = d.join("a.stl");
        std::fs::write(&out, b"old").unwrap();
        let r = atomic_write(&out, |w| {
            w.write_all(b"partial").unwrap();
            Err(IoError::TooLarge {
                file: String::new(),
                what: "x".into(),
            })
        });
        assert_eq!(r.unwrap_err().file(), out.display().to_string());
        assert_eq!(std::fs::read(&out).unwrap(), b"old");
        assert_eq!(std::fs::read_dir(&d).unwrap().count(), 1);
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn refuses_input() {
        let d = dir("input");
        let a = d.join("a.stl");
        std::fs::write(&a, b"x").unwrap();
        let alias = d.join(".").join("a.stl");
        assert!(matches!(
            ensure_not_input(&alias, &[Path::new("/nonexistent"), &a]),
            Err(IoError::WouldOverwriteInput { .. })
        ));
        assert!(ensure_not_input(&d.join("b.stl"), &[&a]).is_ok());
        std::fs::remove_dir_all(&d).unwrap();
    }
}
