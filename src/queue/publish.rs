//! Moving a section's files from the worker's own staging directory into the job's output
//! directory in the shared store: each file by one rename (atomic: a reader sees the old
//! file or the new one, never half of one), under the same relative path, the section's
//! record last (a section counts as finished once its record is there, as in a local run).

use crate::output::{report, OutputError};
use std::path::{Path, PathBuf};

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> OutputError + '_ {
    move |source| OutputError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Every regular file under `dir`, as paths relative to it, sorted.
fn files_under(dir: &Path) -> Result<Vec<PathBuf>, OutputError> {
    let mut out = super::store::relative_files(dir)
        .map_err(|(path, source)| OutputError::Io { path, source })?;
    out.sort();
    Ok(out)
}

/// Moves every file `staging` holds (what `job::render_section_to_dir` wrote for section
/// `k`) to the same place under `out`, making folders as needed, section `k`'s record last;
/// then removes `staging`. Both must be on one file system (the store's).
pub fn publish(staging: &Path, out: &Path, k: usize) -> Result<(), OutputError> {
    let record = PathBuf::from(report::section_record_name(k));
    let mut files = files_under(staging)?;
    // the record last: stable sort on "is it the record"
    files.sort_by_key(|f| *f == record);
    for rel in &files {
        let (from, to) = (staging.join(rel), out.join(rel));
        if let Some(parent) = to.parent() {
            std::fs::create_dir_all(parent).map_err(io(parent))?;
        }
        std::fs::rename(&from, &to).map_err(io(&to))?;
    }
    std::fs::remove_dir_all(staging).map_err(io(staging))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_section_lands_under_the_same_names_and_replaces_what_was_there() {
        let root = std::env::temp_dir().join(format!("lsfm-publish-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let (staging, out) = (root.join("staging"), root.join("out"));
        let write = |p: PathBuf, b: &[u8]| {
            if let Some(d) = p.parent() {
                std::fs::create_dir_all(d).unwrap_or_else(|e| panic!("{e}"));
            }
            std::fs::write(p, b).unwrap_or_else(|e| panic!("{e}"));
        };
        write(staging.join("section-0003.exr"), b"exr");
        write(staging.join(report::section_record_name(3)), b"record");
        write(staging.join("stack.ome.zarr/0/c/0/3/0/0"), b"chunk");
        write(out.join("job.json"), b"old");
        write(staging.join("job.json"), b"new");
        let files = files_under(&staging).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(files.len(), 4);
        publish(&staging, &out, 3).unwrap_or_else(|e| panic!("{e}"));
        let read = |p: &str| std::fs::read(out.join(p)).unwrap_or_else(|e| panic!("{p}: {e}"));
        assert_eq!(read("section-0003.exr"), b"exr");
        assert_eq!(read(&report::section_record_name(3)), b"record");
        assert_eq!(read("stack.ome.zarr/0/c/0/3/0/0"), b"chunk");
        assert_eq!(read("job.json"), b"new");
        assert!(!staging.exists());
        let _ = std::fs::remove_dir_all(&root);
    }
}
