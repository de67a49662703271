//! The job's data directory: every file a job names (spectra, curves, morphologies, meshes,
//! volumes) is read through a [`DataDir`], and a failure names the JSON path of the field
//! that named it ([`BuildError`]).

use crate::physics::spectrum::Spectrum;
use std::path::{Component, Path, PathBuf};
use thiserror::Error;

/// A build failure, with the JSON path of the field at fault, and any further failures found
/// in the same pass (a tissue's bad files: every one is named, not only the first).
#[derive(Debug, Error, Clone, PartialEq)]
#[error("{path}: {message}{}", more_text(more))]
pub struct BuildError {
    pub path: String,
    pub message: String,
    /// Further (path, message) pairs, in the order found.
    pub more: Vec<(String, String)>,
}

/// The further failures of a [`BuildError`] (or of a specimen's error), as "; path: message".
pub fn more_text(more: &[(String, String)]) -> String {
    more.iter().map(|(p, m)| format!("; {p}: {m}")).collect()
}

pub fn err(path: impl Into<String>, message: impl Into<String>) -> BuildError {
    BuildError {
        path: path.into(),
        message: message.into(),
        more: Vec::new(),
    }
}

impl BuildError {
    /// Every (path, message) this error holds: the first, then the further ones.
    pub fn all(&self) -> Vec<(String, String)> {
        std::iter::once((self.path.clone(), self.message.clone()))
            .chain(self.more.iter().cloned())
            .collect()
    }
}

/// Where in a file a reader stopped, and what it expected there (every file reader's error:
/// SWC, CSV placements, meshes, volume headers and TIFFs). It holds positions and what was
/// expected, never the file's text: the file named may not be the job's own (a confined
/// service reads only inside its data directory, but the error goes back to the client).
#[derive(Debug, Error, Clone, PartialEq)]
#[error("{at}: expected {expected}")]
pub struct ParseError {
    pub at: Place,
    /// What the reader expected, in words; built from the format's rules and counts, never
    /// from a token of the file.
    pub expected: String,
}

/// A position in a file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Place {
    /// A 1-based line of a text file.
    Line(usize),
    /// A 1-based line and the 1-based whitespace- or comma-separated field on it.
    Field { line: usize, field: usize },
    /// A byte offset of a binary file.
    Byte(usize),
    /// The `index`-th (0-based) record of a binary file: `"triangle"`, `"page"`, …
    Item { what: &'static str, index: usize },
    /// The file as a whole.
    File,
}

impl std::fmt::Display for Place {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Place::Line(l) => write!(f, "line {l}"),
            Place::Field { line, field } => write!(f, "line {line}, field {field}"),
            Place::Byte(b) => write!(f, "byte {b}"),
            Place::Item { what, index } => write!(f, "{what} {index}"),
            Place::File => write!(f, "the file"),
        }
    }
}

impl ParseError {
    pub fn new(at: Place, expected: impl Into<String>) -> Self {
        Self {
            at,
            expected: expected.into(),
        }
    }
}

/// Where a job's files live. Paths in a spec are relative to `root`. With `confined` (the
/// service's rule) a path must stay inside `root`: an absolute path or one that climbs out
/// with `..` is refused as written, and a path that leads outside through a symbolic link
/// is refused once resolved. Whatever the rule, only regular files are read (a FIFO would
/// block the reader, a device never end), and errors name the path as the spec gave it,
/// never the server's absolute path, and never the file's contents.
#[derive(Clone, Debug)]
pub struct DataDir {
    pub root: PathBuf,
    pub confined: bool,
}

/// What a path named by a job must be.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    File,
    Directory,
}

impl DataDir {
    /// A data directory that refuses paths outside it.
    pub fn confined(root: impl Into<PathBuf>) -> Self {
        Self {
            root: root.into(),
            confined: true,
        }
    }

    /// Resolves a spec path to the file it names, naming `json_path` in errors: for a
    /// confined directory, the canonical path, checked to lie inside the canonical root.
    pub fn resolve(&self, json_path: &str, rel: &str) -> Result<PathBuf, BuildError> {
        self.resolve_kind(json_path, rel, Kind::File)
    }

    fn resolve_kind(&self, json_path: &str, rel: &str, kind: Kind) -> Result<PathBuf, BuildError> {
        let p = Path::new(rel);
        if self.confined {
            let bad = p.is_absolute()
                || p.components().any(|c| {
                    matches!(
                        c,
                        Component::ParentDir | Component::RootDir | Component::Prefix(_)
                    )
                });
            if bad {
                return Err(err(
                    json_path,
                    format!("must be a path inside the job's data directory (relative, without ..), got {rel:?}"),
                ));
            }
        }
        let joined = self.root.join(p);
        let unreadable =
            |e: std::io::Error| err(json_path, format!("cannot read {rel:?}: {}", io_reason(&e)));
        let path = if self.confined {
            let root = self.root.canonicalize().map_err(|e| {
                err(
                    json_path,
                    format!("the job's data directory cannot be read: {}", io_reason(&e)),
                )
            })?;
            let real = joined.canonicalize().map_err(unreadable)?;
            if !real.starts_with(&root) {
                return Err(err(
                    json_path,
                    format!("must be a path inside the job's data directory, but {rel:?} leads outside it through a symbolic link"),
                ));
            }
            real
        } else {
            joined
        };
        let meta = std::fs::metadata(&path).map_err(unreadable)?;
        let (ok, wanted) = match kind {
            Kind::File => (meta.is_file(), "a regular file"),
            Kind::Directory => (meta.is_dir(), "a directory"),
        };
        if !ok {
            return Err(err(
                json_path,
                format!("{rel:?} is not {wanted} (it is {})", file_type_name(&meta)),
            ));
        }
        Ok(path)
    }

    /// Reads a binary file named by the spec.
    pub fn read_bytes(&self, json_path: &str, rel: &str) -> Result<Vec<u8>, BuildError> {
        let path = self.resolve(json_path, rel)?;
        read_regular(&path).map_err(|e| err(json_path, format!("cannot read {rel:?}: {e}")))
    }

    /// Reads a text file named by the spec.
    pub fn read_text(&self, json_path: &str, rel: &str) -> Result<String, BuildError> {
        let bytes = self.read_bytes(json_path, rel)?;
        String::from_utf8(bytes).map_err(|e| {
            err(
                json_path,
                format!(
                    "{rel:?} is not UTF-8 text (byte {})",
                    e.utf8_error().valid_up_to()
                ),
            )
        })
    }

    /// The names of a directory's entries (not `.` or `..`), sorted; `rel` must be a
    /// directory inside the data directory, under the same rules as files.
    pub fn list_dir(&self, json_path: &str, rel: &str) -> Result<Vec<String>, BuildError> {
        let path = self.resolve_kind(json_path, rel, Kind::Directory)?;
        let unreadable =
            |e: std::io::Error| err(json_path, format!("cannot read {rel:?}: {}", io_reason(&e)));
        let mut names = Vec::new();
        for entry in std::fs::read_dir(&path).map_err(unreadable)? {
            let entry = entry.map_err(unreadable)?;
            names.push(entry.file_name().to_string_lossy().into_owned());
        }
        names.sort();
        Ok(names)
    }

    pub fn csv_points(&self, json_path: &str, rel: &str) -> Result<Vec<[f64; 2]>, BuildError> {
        let text = self.read_text(json_path, rel)?;
        Spectrum::parse_csv_points(&text).map_err(|e| err(json_path, format!("{rel}: {e}")))
    }
}

/// Opens without following a last symbolic link (the path was resolved already) and without
/// blocking on a FIFO, then reads only if the opened file is a regular file: what was
/// checked is what is read.
fn read_regular(path: &Path) -> Result<Vec<u8>, String> {
    use std::io::Read;
    use std::os::unix::fs::OpenOptionsExt;
    let mut f = std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NONBLOCK | libc::O_NOFOLLOW)
        .open(path)
        .map_err(|e| io_reason(&e))?;
    let meta = f.metadata().map_err(|e| io_reason(&e))?;
    if !meta.is_file() {
        return Err(format!(
            "it is {}, not a regular file",
            file_type_name(&meta)
        ));
    }
    let mut out = Vec::with_capacity(meta.len() as usize);
    f.read_to_end(&mut out).map_err(|e| io_reason(&e))?;
    Ok(out)
}

/// An I/O error's reason without the path the OS adds to some messages.
fn io_reason(e: &std::io::Error) -> String {
    match e.kind() {
        std::io::ErrorKind::NotFound => "no such file or directory".into(),
        std::io::ErrorKind::PermissionDenied => "permission denied".into(),
        _ => e.to_string(),
    }
}

fn file_type_name(meta: &std::fs::Metadata) -> &'static str {
    use std::os::unix::fs::FileTypeExt;
    let t = meta.file_type();
    if t.is_dir() {
        "a directory"
    } else if t.is_fifo() {
        "a FIFO"
    } else if t.is_socket() {
        "a socket"
    } else if t.is_char_device() || t.is_block_device() {
        "a device"
    } else if t.is_symlink() {
        "a symbolic link"
    } else if t.is_file() {
        "a regular file"
    } else {
        "not a regular file"
    }
}
